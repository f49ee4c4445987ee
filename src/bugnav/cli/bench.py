"""``bugnav bench``, ``bugnav report`` and ``bugnav suites``: thin layers over :mod:`bugnav.bench`."""

from __future__ import annotations

import contextlib
import os
import re
import signal
import threading
import time
from pathlib import Path

import typer

from bugnav.cli.app import (
    app,
    choose,
    cli_errors,
    dump_json,
    emit,
    key_values,
    names,
    output_file,
    output_folder,
    progress_bar,
    staged_folder,
)
from bugnav.errors import BugnavError, did_you_mean

GROUPS = ("all", "point", "vehicle")


def _planner_names(backend: str, planners: list[str] | None) -> list[str]:
    """The planners of ``-p`` (names, or the groups all / point / vehicle), each once, in order; an
    unknown name is a one-line error with a suggestion."""
    from bugnav.bench.backend import load_backend

    registry = load_backend(backend).registry()
    known = list(registry.names())
    out: list[str] = []
    for item in names(planners) or ["all"]:
        key = item.lower()
        if key in GROUPS:
            found = known if key == "all" else list(registry.names(robot=key))
        else:
            try:
                found = [registry.get(key).name]
            except KeyError:
                raise BugnavError(f"--planner: unknown planner {item!r}{did_you_mean(key, [*known, *GROUPS])}; "
                                  f"known planners: {', '.join(known)} (or all, point, vehicle)") from None
        out.extend(n for n in found if n not in out)
    if not out:
        raise BugnavError("--planner: no planner selected")
    return out


def _directions(values: list[str] | None) -> str:
    """``-d``: default, left, right, both; ``left,right`` is both."""
    given = [choose("--directions", v, ("default", "left", "right", "both")) for v in names(values)]
    if not given:
        return "default"
    if set(given) == {"left", "right"}:
        return "both"
    if len(given) > 1:
        raise BugnavError(f"--directions {','.join(given)}: give one of default, left, right, both "
                          "(or left,right)")
    return given[0]


def _check_suite_names(specs: list[str]) -> None:
    """A bare word that is neither a named suite, a source, nor an existing path is a typo of a suite
    name: say so with a suggestion (the suite parser would report a missing file)."""
    from bugnav.bench.suites import NAMED_SUITES

    words = [*NAMED_SUITES, "builtin"]
    for spec in specs:
        body = spec.split("=", 1)[1] if re.match(r"^[A-Za-z0-9_.-]+=(?=.)", spec) else spec
        for part in body.split("+"):
            word = part.strip()
            if re.fullmatch(r"[A-Za-z0-9_-]+", word or "-") and word not in words and not Path(word).exists():
                raise BugnavError(f"suite {spec!r}: unknown suite {word!r}{did_you_mean(word, words)}; named "
                                  f"suites: {', '.join(words)}; or a scene file, a folder of them, gen:KIND or "
                                  "movingai:PATH (bugnav suites shows the syntax)")


@app.command("bench")
def bench_cmd(
    suites: list[str] = typer.Argument(..., metavar="SUITE...", help="Suite specs (see `bugnav suites`)."),
    out: Path = typer.Option(..., "--out", "-o", help="Results file (JSON lines); appended to, resumable."),
    planners: list[str] | None = typer.Option(None, "--planner", "--planners", "-p",
                                              help="Planners: names, or all, point, vehicle (repeat or "
                                                   "comma-separate; default all)."),
    jobs: int = typer.Option(0, "--jobs", "-j", help="Local worker processes (0 = one per core; at most the "
                             "number of cores unless --force-jobs)."),
    force_jobs: bool = typer.Option(False, "--force-jobs", help="Use --jobs N even when N exceeds the cores."),
    executor: str = typer.Option("local", help="local | dask"),
    scheduler: str = typer.Option(None, help="Dask scheduler address, e.g. tcp://127.0.0.1:8786."),
    dask_wait: float = typer.Option(60.0, "--dask-wait", help="Seconds to wait for a first Dask worker."),
    directions: list[str] | None = typer.Option(None, "--directions", "--direction", "-d",
                                                help="default, left, right or both (left,right) for the "
                                                     "planners that take a direction; default: default."),
    param: list[str] = typer.Option([], "--param", help="PLANNER.KEY=VALUE or KEY=VALUE (repeat or "
                                    "comma-separate)."),
    seed: int = typer.Option(0, help="Seed for the vehicle planners (sensor noise)."),
    keep_paths: bool = typer.Option(False, "--keep-paths", help="Store each run's path in the results."),
    chunk: int = typer.Option(None, help="Runs per task (default: automatic)."),
    progress: bool = typer.Option(True, "--progress/--no-progress", help="Show progress on stderr."),
    dry_run: bool = typer.Option(False, "--dry-run", help="Print the plan; run nothing."),
    backend: str = typer.Option("bugnav.bench.backend:REAL", hidden=True),
    data: Path = typer.Option(None, "--data", help="The shared data folder ($BUGNAV_DATA in suite specs; "
                              "default: $BUGNAV_DATA, else ../shared/data beside the checkout)."),
) -> None:
    """Run planners x scenes into a results file (one JSON line per run; a rerun skips finished runs)."""
    from bugnav.bench.runner import SweepInterrupted, SweepStats, parse_param_overrides, run_sweep
    from bugnav.bench.suites import DataNotFound, resolve_suites

    display = _Display(progress)
    stats = SweepStats()
    with cli_errors(), _stop_signals():
        try:
            if data is not None:
                if not data.is_dir():
                    raise BugnavError(f"--data {data}: no such folder")
            if jobs < 0 or jobs > MAX_JOBS:
                raise BugnavError(f"--jobs must be between 0 (one per core) and {MAX_JOBS}, got {jobs}")
            if dask_wait < 0:
                raise BugnavError(f"--dask-wait must be >= 0, got {dask_wait:g}")
            if seed < 0:  # numpy's default_rng: `expected non-negative integer` in every vehicle run
                raise BugnavError(f"--seed must be >= 0, got {seed}")
            if chunk is not None and chunk < 1:  # also with --dry-run
                raise BugnavError(f"--chunk {chunk}: must be >= 1")
            if out.is_dir():
                raise BugnavError(f"--out {out}: is a folder, not a results file")
            output_file(out, "--out")
            _refuse_foreign_file(out)
            overrides = parse_param_overrides(key_values(param))
            planners = _planner_names(backend, planners)
            directions = _directions(directions)
            _check_suite_names(suites)
            _check_point_planner_params(backend, planners, overrides)  # before any scene is built
            cores = _cores()
            if jobs > cores and not force_jobs and executor == "local":
                display.note(f"--jobs {jobs} is more than the {cores} core(s) here: using {cores} "
                             f"(--force-jobs to use {jobs})")
                jobs = cores
            display.start()
            display.phase("scenes", f"generating scenes: {', '.join(suites)}")
            try:
                resolved = resolve_suites(suites, data_dir=data)  # suites hold absolute paths: workers need no env
            except DataNotFound as exc:
                raise BugnavError(f"{exc}; or pass --data DIR to bugnav bench") from None
            shown: set[str] = set()
            for s in resolved:
                for note in s.notes:
                    if "shared data folder not found" in note:
                        note += "; or pass --data DIR to bugnav bench"
                    if note not in shown:  # two sources of one suite may skip for one reason
                        shown.add(note)
                        display.note(note)
            if dry_run:
                display.stop()
                _dry_run(resolved, out, planners, directions, overrides, seed, backend)
                return
            stats = run_sweep(
                resolved, out, planners=planners, directions=directions, params=overrides, seed=seed,
                jobs=jobs or cores, executor=executor, scheduler=scheduler, backend=backend,
                keep_paths=keep_paths, chunk_runs=chunk, progress=display, stats=stats, dask_wait=dask_wait)
        except KeyboardInterrupt as exc:
            display.stop()
            signum = exc.signum if isinstance(exc, SweepInterrupted) else signal.SIGINT
            name = signal.Signals(signum).name
            if stats.planned:
                saved = stats.computed + stats.copied
                left = stats.planned - stats.skipped - saved
                typer.echo(f"interrupted ({name}): {saved} runs of this sweep are saved in {out} "
                           f"({stats.skipped + saved} of {stats.planned} done, {left} to do); "
                           "rerun the same command to resume", err=True)
            else:
                typer.echo(f"interrupted ({name}) before any run was computed; rerun the same command to "
                           "start again", err=True)
            raise typer.Exit(128 + int(signum)) from None
        finally:
            display.stop()
        failed = f" ({stats.failed} failed, {stats.errors} raised)" if stats.failed else ""
        typer.echo(f"{stats.planned} runs planned: {stats.skipped} already in {out}, {stats.copied} copied, "
                   f"{stats.computed} computed{failed} in {stats.elapsed:.1f} s")


def _cores() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


@contextlib.contextmanager
def _stop_signals():
    """SIGINT, SIGTERM and SIGHUP stop the sweep (finished runs saved, workers stopped) as
    :class:`~bugnav.bench.runner.SweepInterrupted`, a KeyboardInterrupt; the exit code is then 128 +
    the signal number."""
    from bugnav.bench.results import raise_when_safe
    from bugnav.bench.runner import SweepInterrupted

    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum, _frame):
        raise_when_safe(SweepInterrupted(signum))  # never between a batch's write and its count

    sigs = [signal.SIGINT, signal.SIGTERM] + ([signal.SIGHUP] if hasattr(signal, "SIGHUP") else [])
    old = {s: signal.signal(s, stop) for s in sigs}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


MAX_JOBS = 256


def _check_point_planner_params(backend: str, planners: str, overrides) -> None:
    """Build each selected point planner with its parameters once, so that a bad value is one error
    line before the sweep rather than a failed record per run."""
    from bugnav.bench.backend import load_backend
    from bugnav.bench.runner import select_planners
    from bugnav.planners.registry import POINT

    registry = load_backend(backend).registry()
    for name in select_planners(registry, planners):
        spec = registry.get(name)
        if getattr(spec, "robot", None) != POINT or not callable(getattr(spec, "build", None)):
            continue  # vehicle planners (checked per run), or a test backend's stand-in
        known = spec.parameters()
        params = {k: v for k, v in overrides.get("*", {}).items() if k in known}
        params.update(overrides.get(name, {}))
        try:
            spec.build(**params)
        except BugnavError as exc:
            raise BugnavError(f"--param for {name}: {exc}") from None


def _refuse_foreign_file(path: Path) -> None:
    """A non-empty file with no valid result line is not a results file: never append to it."""
    from bugnav.bench.results import read_results

    if path.is_file() and path.stat().st_size > 0:
        got = read_results(path)
        if not got.records:
            first = f"; line {got.malformed[0][0]}: {got.malformed[0][1]}" if got.malformed else ""
            raise BugnavError(f"{path}: not a bugnav results file (no valid result line{first}); "
                              "refusing to write to it")


def _duration(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.0f} min"


class _Display:
    """What ``bugnav bench`` shows on stderr while it works, from its first second.

    On a terminal: a live display (rich) with a spinner for each phase that has no count (scene
    generation, planning, reading the results file) and bars for the ground truth (scenes) and the
    runs; the runs' bar and its time-left estimate move by each run's cost estimate, so big scenes
    first do not make the estimate lie. Elsewhere (a log file, a pipe): one line per phase that lasts
    over 2 s and then a status line every 15 s. Notes are printed at once in both cases, also with
    ``--no-progress``.
    """

    def __init__(self, enabled: bool, interval: float = 15.0):
        from rich.console import Console

        self.enabled = enabled
        self.console = Console(stderr=True, highlight=False)
        self.live = enabled and self.console.is_terminal
        self.interval = interval
        self._p = None
        self._tasks: dict[str, object] = {}
        self._open: list[str] = []  # phases shown as a spinner
        self._lock = threading.Lock()
        self._phase: tuple[str, str, float] | None = None  # name, description, start
        self._counts: dict[str, list] = {}  # name -> [done, total, description]
        self._thread: threading.Thread | None = None
        self._stopped = threading.Event()
        self._last_line = 0.0

    def start(self) -> None:
        if not self.enabled or self._p is not None or self._thread is not None:
            return
        if self.live:
            self._p = progress_bar(self.console, transient=False)
            self._p.start()
        else:
            self._thread = threading.Thread(target=self._tick, daemon=True, name="bench-progress")
            self._thread.start()

    def _finish_open_phases(self) -> None:
        """Phases without a count end when the next one starts: their spinner becomes a full bar."""
        if self._p is None:
            return
        for name in list(self._open):
            self._p.update(self._tasks[name], total=1, completed=1, count="done")
        self._open.clear()

    def phase(self, name: str, description: str, total: int | None = None, cost: float | None = None) -> None:
        with self._lock:
            self._phase = (name, description, time.monotonic())
            if total is not None:
                self._counts[name] = [0, total, description, cost or float(total), 0.0]
            if self._p is not None:
                self._finish_open_phases()
                count = f"0/{total}" if total is not None else ""
                bar_total = (cost or float(total)) if total is not None else None
                self._tasks[name] = self._p.add_task(description, total=bar_total, count=count)
                if total is None:
                    self._open.append(name)

    def advance(self, name: str, n: int = 1, cost: float | None = None) -> None:
        with self._lock:
            c = self._counts.get(name)
            if c is None:
                return
            c[0] += n
            step = cost if cost is not None else float(n)
            c[4] += step
            if self._p is not None and name in self._tasks:
                self._p.update(self._tasks[name], advance=step, count=f"{c[0]}/{c[1]}")

    def note(self, text: str) -> None:
        with self._lock:
            if self._p is not None:
                self._p.console.print(f"note: {text}", markup=False, highlight=False, soft_wrap=True)
            else:
                typer.echo(f"note: {text}", err=True)

    def _status(self) -> str:
        name, description, t0 = self._phase or ("", "", time.monotonic())
        if name in ("truth", "runs"):
            parts = [f"{c[2]} {c[0]}/{c[1]}" for k, c in self._counts.items() if k in ("truth", "runs")]
            elapsed = time.monotonic() - t0
            left = ""
            runs = self._counts.get("runs")
            if runs and 0 < runs[4] < runs[3]:  # by cost, like the live bar's estimate
                left = f", about {_duration(elapsed * (runs[3] - runs[4]) / runs[4])} left"
            return "bench: " + ", ".join(parts) + f" ({elapsed:.0f} s{left})"
        return f"bench: {description} ({time.monotonic() - t0:.0f} s)"

    def _tick(self) -> None:
        shown: str | None = None
        while not self._stopped.wait(0.5):
            with self._lock:
                if self._phase is None:
                    continue
                name, _d, t0 = self._phase
                now = time.monotonic()
                due = (shown != name and now - t0 >= 2.0) or now - self._last_line >= self.interval
                if due and now - t0 >= 2.0:
                    try:
                        typer.echo(self._status(), err=True)
                    except (OSError, ValueError):  # stderr is gone: no more status lines
                        return
                    shown, self._last_line = name, now

    def stop(self) -> None:
        self._stopped.set()
        if self._thread is not None:
            self._thread.join(2.0)
            self._thread = None
        with self._lock:
            if self._p is not None:
                self._finish_open_phases()
                self._p.stop()
                self._p = None


def _dry_run(resolved, out, planners, directions, overrides, seed, backend) -> None:
    from bugnav.bench.backend import load_backend
    from bugnav.bench.results import read_results
    from bugnav.bench.runner import plan_sweep, select_planners

    be = load_backend(backend)
    registry = be.registry()
    names = select_planners(registry, planners)
    plan = plan_sweep(resolved, registry, names, directions=directions, params=overrides, seed=seed)
    done = read_results(out).entries()
    for s in resolved:
        groups = ", ".join(f"{g} {n}" for g, n in s.groups().items())
        typer.echo(f"suite {s.name}: {len(s)} scenes ({groups})")
    runs = [r for j in plan for r in j.runs]
    todo = sum(1 for r in runs if (r.key, r.suite, r.scene) not in done)
    typer.echo(f"planners: {', '.join(names)}")
    typer.echo(f"{len(runs)} runs planned, {len(runs) - todo} already in {out}, {todo} to do")


@app.command("report")
def report_cmd(
    results: Path = typer.Argument(..., help="A results file written by `bugnav bench`."),
    out: Path = typer.Option(..., "--out", "-o", help="Output folder (index.md, one .md per suite, PNGs)."),
    charts: bool = typer.Option(True, "--charts/--no-charts", help="Write the PNG charts."),
    max_scene_bars: int = typer.Option(24, help="Per-scene tables up to N scenes."),
    viewers: bool = typer.Option(True, "--viewers/--no-viewers", help="Write index.html and an HTML viewer per scene."),
) -> None:
    """Markdown tables and PNG charts per suite from a results file; index.html with a viewer per scene."""
    from bugnav.viz.report import write_report

    with cli_errors():
        if results.is_dir():
            raise BugnavError(f"{results}: is a folder, not a results file")
        if not results.is_file():
            from bugnav.io.files import describe_mode, missing_reason

            why = missing_reason(results)
            if why is None:  # a FIFO, a socket, a device: never opened (a FIFO would block)
                why = f"is {describe_mode(results.stat().st_mode)}, not a results file"
            raise BugnavError(f"{results}: {'no such file' if why == 'does not exist' else why}")
        if max_scene_bars < 0:
            raise BugnavError(f"--max-scene-bars must be >= 0, got {max_scene_bars}")
        from bugnav.bench.results import read_results

        got = read_results(results)
        if not got.records:
            first = f" (line {got.malformed[0][0]}: {got.malformed[0][1]})" if got.malformed else ""
            raise BugnavError(f"{results}: no valid result line{first}: not a results file written by bugnav bench")
        output_folder(out)
        # every file of an earlier report stays whole, whatever happens (a full disk, a kill)
        with staged_folder(out) as stage:
            try:
                files = write_report(results, stage.path, charts=charts, max_scene_bars=max_scene_bars)
            except OSError as exc:
                if exc.filename is not None or isinstance(exc, BrokenPipeError):
                    raise
                # a write that failed mid-way (a full disk) does not name its file: name the folder
                raise BugnavError(f"{out}: {exc.strerror or exc} (writing the report)") from None
            index = None
            if viewers:
                from bugnav.cli.web import report_viewers

                index, _ = report_viewers(results, stage.path)
        from bugnav.bench.results import display_text

        for note in files.notes:
            typer.echo(f"note: {display_text(stage.text(note))}", err=True)
        typer.echo(f"wrote {stage.final(files.index)} ({len(files.suites)} suite page(s), "
                   f"{len(files.charts)} chart(s))")
        if index is not None:
            typer.echo(f"wrote {stage.final(index)} (a viewer per scene in {out / 'viewers'})")


SUITE_SYNTAX = """\
A suite spec names a list of scenes (one suite per argument of bugnav bench):

    SUITE  := [NAME=] SOURCE (+ SOURCE)...
    SOURCE := builtin                        every built-in scene (bugnav scenes)
            | gen:KIND(:KEY=VALUE)...        a seeded generator: keys seed (0), count (100), and the
                                             generator's own parameters (bugnav generate -h)
            | movingai:PATH(:KEY=VALUE)...   a MovingAI .map (its .scen beside it) or a folder of them:
                                             keys limit (scenarios per map, 10, spread evenly over the
                                             .scen file), maps=a,b (only these maps of a folder),
                                             missing=skip (a note instead of an error when PATH is absent)
            | dir:PATH | PATH                a folder of scene files (*.yaml, *.yml, *.json), or one file
            | a named suite (below)

NAME (letters, digits, _ . -) names the suite in the results and the report. $BUGNAV_DATA in a path
is the shared data folder: bugnav bench --data DIR, else the environment variable BUGNAV_DATA, else
../shared/data beside the bugnav checkout.

Examples: builtin   gen:maze:seed=1:count=200   mazes=gen:maze:count=50+gen:spiral:count=50
          movingai:$BUGNAV_DATA/movingai/den009d.map:limit=20   scenes/"""


@app.command("suites")
def suites_cmd(
    as_json: bool = typer.Option(False, "--json", help="Print the named suites as JSON (name -> spec)."),
    out: str | None = typer.Option(None, "--out", "-o", help="Write the listing (or the JSON) to this file."),
) -> None:
    """List the named suites and the suite spec syntax."""
    with cli_errors():
        from bugnav.bench.suites import NAMED_SUITES

        if as_json:
            dump_json([{"name": n, "spec": spec} for n, spec in NAMED_SUITES.items()], out)
            return
        lines = [SUITE_SYNTAX, "", "Named suites:"]
        lines += [f"  {name}: {spec}" for name, spec in NAMED_SUITES.items()]
        emit("\n".join(lines), out)
