"""``bugnav experiment mbug``: the M-Bug paper's experiment (:mod:`bugnav.bench.experiments.mbug`)."""

from __future__ import annotations

import time
from pathlib import Path

import typer

from bugnav.cli.app import app, cli_errors, staged_folder
from bugnav.errors import BugnavError

experiment_app = typer.Typer(help="Experiments from the papers, reproduced on bugnav's robots.",
                             no_args_is_help=True)
app.add_typer(experiment_app, name="experiment")


@experiment_app.command("mbug")
def mbug_cmd(
    out: Path = typer.Option(Path("out/experiment-mbug"), "--out", "-o",
                             help="Folder for results.json, table.md and the PNGs."),
    seed: int = typer.Option(0, "--seed", help="LIDAR-noise seed of the first run of each cell."),
    runs: int = typer.Option(1, "--runs", help="Runs per planner per environment (seeds seed..seed+runs-1)."),
    planners: list[str] | None = typer.Option(
        None, "--planners", "-p",
        help="Planners (repeat or comma-separate): M-Bug, Bug2, VFH, VFH+, VFH*, TangentBug, DistBug; default all."
    ),
    envs: list[str] | None = typer.Option(
        None, "--envs", "-e",
        help="Environments 1, 1w, 2, 3, 4, 5 (repeat or comma-separate; 1w: the first version of environment 1, "
             "its walls notches of the room). Default all."),
    direction: str = typer.Option("left", "--direction", "-d",
                                  help="Local direction of Bug2 / DistBug / TangentBug: left or right."),
    dt: float = typer.Option(0.1, "--dt", help="Control period, s."),
    figures: bool = typer.Option(True, "--figures/--no-figures", help="Write the PNGs."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Do not print the tables."),
) -> None:
    """Run M-Bug, Bug2, VFH, VFH+, VFH*, TangentBug and DistBug on the vehicle in the paper's five environments
    (and the first version of environment 1);
    print path length and time per planner per environment, M-Bug's rates of decrease against Bug2 and VFH
    (the paper's Table 1) beside the paper's numbers, and the optimal path lengths."""
    with cli_errors():
        from bugnav.bench.experiments.mbug import resolve_envs, resolve_planners, run_experiment

        names = resolve_planners(planners)
        env_list = resolve_envs(envs)
        if runs < 1:
            raise BugnavError(f"--runs must be at least 1, got {runs}")
        if seed < 0:
            raise BugnavError(f"--seed must be >= 0, got {seed}")
        if out.exists() and not out.is_dir():  # before the runs, not after
            raise BugnavError(f"{out}: --out must be a folder, and this is a file")
        t0 = time.perf_counter()
        exp = run_experiment(envs=env_list, planners=names, seed=seed, runs=runs, dt=dt, direction=direction)
        with staged_folder(out) as stage:  # the files of an earlier run stay whole whatever happens
            written = exp.write(stage.path)
            t_runs = time.perf_counter() - t0
            if figures:
                from bugnav.viz.experiment import write_figures

                written += write_figures(exp, stage.path)
        written = [stage.final(p) for p in written]
        total = time.perf_counter() - t0
        if not quiet:
            typer.echo(exp.markdown())
        typer.echo(f"wall time: experiment {exp.wall_time:.2f} s (runs and optima), total {total:.2f} s"
                   f"{' (figures ' + format(total - t_runs, '.2f') + ' s)' if figures else ''}")
        for p in written:
            typer.echo(f"wrote {p}")
