"""Core commands: ``bugnav run``, ``bugnav planners``, ``bugnav demo``, ``bugnav animate``.

Each command is a thin layer over the API (``bugnav.sim.run.run``, the planner registry, the scene
library and ``bugnav.viz``); matplotlib is imported only when a picture is asked for.
"""

from __future__ import annotations

import json
import math
import os
import time
from typing import Any

import typer

from bugnav.cli.app import (
    PICTURES,
    app,
    atomic_output,
    cli_errors,
    dump_json,
    jsonable,
    names,
    num,
    output_file,
    output_folder,
    print_table,
    progress_bar,
    staged_folder,
    write_output,
)
from bugnav.errors import BugnavError

DIRECTIONS = ("left", "right", "auto")
DIRECTION_HELP = ("Local direction: left, right, or auto (DistBug, TangentBug); default: each planner's own "
                  "(left for most, auto for DistBug and TangentBug).")


def _registry():
    from bugnav.planners.registry import default_registry

    return default_registry()


def planner_spec(name: str):
    """The registry's spec of ``name``; an unknown name is an UnknownPlannerError (a one-line BugnavError
    listing the known ones)."""
    return _registry().get(name)


def _check_direction(direction: str | None) -> str | None:
    """None (each planner's own default) or one of :data:`DIRECTIONS`."""
    if direction is None:
        return None
    d = direction.lower()
    if d not in DIRECTIONS:
        raise BugnavError(f"--direction must be 'left', 'right' or 'auto', not {direction!r}")
    return d


def resolve(scene_arg: str):
    """A Scene from a file path or a built-in scene name."""
    from bugnav.scenes.library import resolve_scene

    return resolve_scene(scene_arg)


def run_planner(scene, spec, direction: str | None = None, record_scans: bool = False, optimal: bool = False):
    """Run ``spec`` on ``scene`` through :func:`bugnav.run`; ``direction`` None keeps the planner's own
    default. A vehicle run for an animation records its poses and the LIDAR scans. ``optimal`` also
    computes the exact shortest path (``optimal_length``, ``ratio``; :mod:`bugnav.optimal`)."""
    from bugnav.sim.run import run

    kw: dict[str, Any] = {}
    if record_scans and spec.robot == "vehicle":
        kw = {"record_poses": True, "record_scans": True}
    result = run(scene, planner=spec.name, direction=direction, optimal=optimal, **kw)
    if record_scans:
        replay_scans(scene, result)
    return result


def replay_scans(scene, result) -> bool:
    """Fill ``result.extra['scans']`` of a vehicle run that recorded its poses but not its scans.

    The LIDAR of ``extra['lidar']`` (same beams, range, noise and seed) is cast again at every recorded
    pose, in order, so the noise generator yields the same sequence the run's own LIDAR did: the scans
    are the ones the planner received (the last pose, where the run ended, gets one more scan). Angles are
    in the robot frame. Returns True if scans were added (marked by ``extra['scans_replayed']``).
    """
    ex = result.extra
    if ex.get("scans") or "poses" not in ex or not isinstance(ex.get("lidar"), dict):
        return False
    from bugnav.sensing.lidar import Lidar, LidarSpec
    from bugnav.world.world import World

    fields = ("beams", "fov", "max_range", "noise_std", "seed")
    spec = LidarSpec(**{k: ex["lidar"][k] for k in fields if k in ex["lidar"]})
    lidar = Lidar(World(scene), spec)
    rel = spec.beam_angles
    ex["scans"] = [(rel, lidar.scan(p).distances) for p in ex["poses"]]
    ex["scans_replayed"] = True
    return True


def result_json(result) -> str:
    """The full Result as strict JSON (non-finite numbers as null)."""
    return json.dumps(jsonable(result.to_dict()), allow_nan=False)


def _pts(points) -> str:
    def f(v: float) -> str:
        return f"{round(float(v), 6) + 0.0:.6g}"  # display only: -4e-16 prints as 0

    shown = ", ".join(f"({f(p[0])}, {f(p[1])})" for p in points[:6]) or "-"
    return shown + (f", ... ({len(points)} in all)" if len(points) > 6 else "")


def summary_lines(result, optimal: bool = False) -> list[str]:
    """The summary ``bugnav run`` prints; ``optimal``: the line with the shortest path's length and the
    ratio is there even when there is none (T unreachable)."""
    d = f" ({result.direction})" if result.direction else ""
    lines = [
        f"{result.planner}{d} on {result.scene}: {result.outcome}"
        + (f" - {result.reason}" if result.reason else ""),
        f"  path length {num(result.path_length)}   D {num(result.D)}   bound {num(result.bound)}",
        f"  hit points  H_i: {_pts(result.hit_points)}",
        f"  leave points L_i: {_pts(result.leave_points)}",
        f"  {len(result.path)} path vertices, wall time {result.wall_time * 1e3:.2f} ms",
    ]
    if result.optimal_length is not None or optimal:
        none = " (no path: T is unreachable)" if result.optimal_length is None else ""
        lines.insert(2, f"  optimal length {num(result.optimal_length)}   ratio {num(result.ratio)}{none}")
    return lines


RUN_OUT = (".json", *PICTURES)


@app.command("run")
def run_cmd(
    scene: str = typer.Argument(..., metavar="SCENE", help="A scene file (YAML/JSON) or a built-in scene name."),
    planner: str = typer.Option(..., "--planner", "-p", help="Planner name (see `bugnav planners`)."),
    direction: str | None = typer.Option(None, "--direction", "-d", help=DIRECTION_HELP),
    as_json: bool = typer.Option(False, "--json", help="Print the full Result as JSON."),
    out: str | None = typer.Option(None, "--out", "-o",
                                   help="Write the run to this file: the Result as JSON (.json) or a picture "
                                        "(.png, .svg, .pdf)."),
    plot: str | None = typer.Option(None, "--plot", help="Also write a picture of the run (.png, .svg or .pdf)."),
    optimal: bool = typer.Option(False, "--optimal", help="Also compute the exact shortest path: its length "
                                 "and the ratio path length / optimal length."),
) -> None:
    """Run one planner on one scene and print a summary (or the Result as JSON).

    bound is the planner's proven worst-case path length on this scene (none for heuristic planners).
    The JSON's universal_lower_bound (D + the perimeters of the obstacles within D of T) is what SOME
    scene forces on ANY Bug algorithm (Lumelsky & Stepanov): not a lower bound on this run - that is the
    optimal length."""
    with cli_errors():
        if "," in planner:
            raise BugnavError(f"--planner {planner!r}: bugnav run runs one planner; bugnav demo -p and "
                              "bugnav view -p take several")
        pictures = [output_file(plot, "--plot", PICTURES)] if plot else []
        data_file = None
        if out is not None:
            o = output_file(out, "--out", RUN_OUT)
            if o.suffix.lower() == ".json":
                data_file = o
            else:
                pictures.append(o)
        spec = planner_spec(planner)
        d = _check_direction(direction)
        sc = resolve(scene)
        result = run_planner(sc, spec, d, optimal=optimal)
        written = []
        for pic in pictures:
            from bugnav.viz.plot import plot_run

            with atomic_output(pic) as tmp:
                plot_run(sc, result, out=tmp)
            written.append(pic)
        if data_file is not None:
            write_output(data_file, result_json(result) + "\n")
            written.append(data_file)
        if as_json:
            typer.echo(result_json(result))
        else:
            for line in summary_lines(result, optimal=optimal):
                typer.echo(line)
        for w in written:  # with --json the notes go to stderr, so that stdout stays pure JSON
            typer.echo(f"wrote {w}", err=as_json)


def _planner_rows() -> list[dict[str, Any]]:
    return [{"name": s.name, "paper": s.paper, "sensors": s.sensors, "complete": bool(s.complete),
             "bound": s.bound_text or None, "robot": s.robot, "description": s.description,
             "parameters": s.parameters()} for s in _registry()]


@app.command("planners")
def planners_cmd(
    as_json: bool = typer.Option(False, "--json", help="Print the planners as JSON (a list of objects, with "
                                 "each planner's description and parameters)."),
    out: str | None = typer.Option(None, "--out", "-o", help="Write the table (or the JSON) to this file."),
) -> None:
    """List the planners: name, robot, complete?, path-length bound, paper, sensors needed."""
    with cli_errors():
        rows = _planner_rows()
        if as_json:
            dump_json(rows, out)
            return
        print_table("bugnav planners", [("name", "left"), ("robot", "left"), ("complete", "left"),
                                        ("path-length bound", "text"), ("paper", "text"), ("sensors", "text")],
                    [(r["name"], r["robot"], "yes" if r["complete"] else "no", r["bound"] or "-", r["paper"],
                      r["sensors"]) for r in rows], out=out)


def _builtin_scenes() -> list:
    """Every built-in scene, as Scenes, in the library's order."""
    from bugnav.scenes.library import builtin_scenes

    return builtin_scenes()


def _safe_filename(name: str) -> str:
    keep = "".join(c if c.isalnum() or c in "-_." else "_" for c in name)
    return keep or "scene"


#: the built-in scenes the demo runs the vehicle planners on: the M-Bug paper's five environments
#: (in metres, at the vehicle's scale; the other built-in scenes are tens of units across)
VEHICLE_DEMO_PREFIX = "mbug_env"


def demo_runs(out: str, planners: list[str] | None = None, direction: str | None = None, plots: bool = True,
              progress=None):
    """Every point planner on every built-in scene, and every vehicle planner on the M-Bug scenes
    (``mbug_env1`` ... ``mbug_env5`` and ``mbug_env1_walls``); one comparison PNG per scene in ``out``.
    ``planners`` restricts the planners (point or vehicle).

    ``progress(k, n, scene_name)``, if given, is called before each scene's runs (k from 1).
    Returns ``(rows, pngs)``: rows of (scene, planner, Result) and the PNG paths written.
    """
    specs = [s for s in _registry() if planners is None or s.name in planners]
    rows = []
    pngs = []
    if plots:
        os.makedirs(out, exist_ok=True)
    todo = [(sc, [s for s in specs if s.robot == "point" or sc.name.startswith(VEHICLE_DEMO_PREFIX)])
            for sc in _builtin_scenes()]
    todo = [(sc, here) for sc, here in todo if here]
    for k, (sc, here) in enumerate(todo, 1):
        if progress is not None:
            progress(k, len(todo), sc.name)
        results = [run_planner(sc, spec, direction) for spec in here]
        rows.extend((sc.name, spec.name, r) for spec, r in zip(here, results, strict=True))
        if plots:
            from bugnav.viz.plot import plot_scene_comparison

            png = os.path.join(out, _safe_filename(sc.name) + ".png")
            with atomic_output(png) as tmp:  # an earlier picture survives a full disk or a kill
                plot_scene_comparison(sc, results, out=str(tmp))
            pngs.append(png)
    return rows, pngs


@app.command("demo")
def demo_cmd(
    out: str = typer.Option("out", "--out", "-o", help="Folder for the PNGs (one per built-in scene)."),
    direction: str | None = typer.Option(None, "--direction", "-d", help=DIRECTION_HELP),
    planner: list[str] | None = typer.Option(None, "--planner", "-p",
                                             help="Only these planners (repeat or comma-separate; default: every "
                                                  "point planner, and the vehicle planners on the M-Bug scenes)."),
) -> None:
    """Every point planner on every built-in scene, the vehicle planners on the M-Bug scenes: a table
    (with the reason of every run that failed), and one PNG per scene with all paths."""
    with cli_errors():
        d = _check_direction(direction)
        chosen = [planner_spec(name).name for name in names(planner)] or None
        output_folder(out)
        t0 = time.perf_counter()
        def said(k: int, n: int, name: str) -> None:  # one line per scene on stderr: never a silent minute
            typer.echo(f"demo: [{k}/{n}] {name}: running, drawing", err=True)

        rows, pngs = demo_runs(out, planners=chosen, direction=d, progress=said)
        typer.echo("demo: writing the viewers", err=True)
        from bugnav.cli.web import demo_viewers

        with staged_folder(out) as stage:  # earlier viewers stay whole whatever happens
            index = stage.final(demo_viewers(str(stage.path), rows))
        elapsed = time.perf_counter() - t0
        which = d or "each planner's default"
        print_table(f"bugnav demo ({which} direction)",
                  [("scene", "left"), ("planner", "left"), ("outcome", "left"), ("length", "right"),
                   ("bound", "right"), ("time ms", "right"), ("reason", "text")],
                  [(scene_name, name, r.outcome, num(r.path_length), num(r.bound), f"{r.wall_time * 1e3:.2f}",
                    r.reason or "") for scene_name, name, r in rows],
                  styles=[None if r.outcome in ("reached", "unreachable") else "bold red" for *_, r in rows])
        scenes = len({r[0] for r in rows})
        typer.echo(f"{len(rows)} runs on {scenes} scenes in {elapsed:.1f} s; pictures in {out}/, viewers: {index}")
        odd = [(sn, name, r) for sn, name, r in rows if r.outcome not in ("reached", "unreachable")]
        if odd:  # the reasons in full (the table's column may cut them)
            typer.echo(f"{len(odd)} run(s) neither reached T nor proved it unreachable:")
            for sn, name, r in odd:
                typer.echo(f"  {name} on {sn}: {r.outcome}" + (f" - {r.reason}" if r.reason else ""))


@app.command("animate")
def animate_cmd(
    scene: str = typer.Argument(..., help="A scene file (YAML/JSON) or a built-in scene name."),
    planner: str = typer.Option(..., "--planner", "-p", help="Planner name (see `bugnav planners`)."),
    out: str = typer.Option("run.gif", "--out", "-o", help="Output file: .gif or .mp4."),
    fps: float = typer.Option(10.0, "--fps", help="Frames per second of the video."),
    direction: str | None = typer.Option(None, "--direction", "-d", help=DIRECTION_HELP),
    speed: float | None = typer.Option(
        None, "--speed", help="Simulated seconds (vehicle) or path length (point automaton) per second of video; "
        "default: real time for a vehicle, 10 s of video for a point run, sped up to at most 30 s."),
    duration: float | None = typer.Option(None, "--duration", help="Length of the video in seconds (any planner)."),
    max_frames: int | None = typer.Option(None, "--max-frames", help="At most this many frames (sped up to fit)."),
    progress: bool = typer.Option(True, "--progress/--no-progress", help="Show progress on stderr."),
) -> None:
    """Run a planner and animate the run (point automaton or LIDAR vehicle) to a GIF or MP4.

    The video is at most 30 s long unless --speed or --duration says otherwise; the output says the
    frames, the fps and the speed-up.
    """
    with cli_errors():
        ext = os.path.splitext(out)[1].lower()
        if ext not in (".gif", ".mp4"):
            raise BugnavError(f"{out}: --out must end in .gif or .mp4")
        for name, v in (("--fps", fps), ("--speed", speed), ("--duration", duration)):
            if v is not None and not (v > 0 and math.isfinite(v)):
                raise BugnavError(f"{name} must be a positive number, not {v}")
        if speed is not None and duration is not None:
            raise BugnavError("give --speed or --duration, not both (--duration sets the speed)")
        if max_frames is not None and max_frames < 2:
            raise BugnavError(f"--max-frames must be at least 2, not {max_frames}")
        target = output_file(out, "--out", (".gif", ".mp4"))  # a folder, a device: before the run
        spec = planner_spec(planner)
        d = _check_direction(direction)
        sc = resolve(scene)
        display = _AnimateDisplay(progress)
        try:
            display.phase(f"running {spec.name} on {sc.name}")
            result = run_planner(sc, spec, d, record_scans=True)
            display.phase("drawing the scene")
            from bugnav.viz.animate import animate

            t0 = time.perf_counter()
            with atomic_output(target) as tmp:  # an earlier video survives a full disk or a kill
                anim = animate(sc, result, out=tmp, fps=fps, speed=speed, duration=duration,
                               max_frames=max_frames, progress=display.frames)
                size = os.path.getsize(tmp)
            elapsed = time.perf_counter() - t0
        finally:
            display.stop()
        for line in summary_lines(result)[:2]:
            typer.echo(line)
        typer.echo(f"wrote {target}: {anim.describe()}; {anim.width}x{anim.height}, {size / 1e6:.1f} MB, "
                   f"rendered in {elapsed:.1f} s")


class _AnimateDisplay:
    """What ``bugnav animate`` shows on stderr while it works: on a terminal a spinner for the run and a
    bar for the frames (rich, refreshed from its own thread, so never still for a second); elsewhere (a
    log, a pipe) one line per phase and a status line every 5 s while frames are rendered."""

    def __init__(self, enabled: bool, interval: float = 5.0):
        from rich.console import Console

        self.enabled = enabled
        self.console = Console(stderr=True, highlight=False)
        self.live = enabled and self.console.is_terminal
        self.interval = interval
        self._p = None
        self._task = None
        self._t0 = time.monotonic()
        self._last = 0.0
        if self.live:
            self._p = progress_bar(self.console, transient=True)
            self._p.start()

    def _line(self, text: str) -> None:
        try:
            typer.echo(f"animate: {text}", err=True)
        except (OSError, ValueError):  # stderr is gone
            self.enabled = False

    def phase(self, description: str) -> None:
        if not self.enabled:
            return
        if self._p is not None:
            if self._task is not None:
                self._p.remove_task(self._task)
            self._task = self._p.add_task(description, total=None, count="")
        else:
            self._line(description)

    def frames(self, done: int, total: int) -> None:
        """The ``progress`` callback of :func:`bugnav.viz.animate.animate`: ``done`` of ``total`` written."""
        if not self.enabled:
            return
        if self._p is not None:
            if done == 0 or self._task is None:
                if self._task is not None:
                    self._p.remove_task(self._task)
                self._task = self._p.add_task(f"rendering {total} frames", total=total, count="")
            self._p.update(self._task, completed=done, count=f"{done}/{total}")
            return
        now = time.monotonic()
        if done == 0:
            self._t0 = self._last = now
            self._line(f"rendering {total} frames")
        elif done < total and now - self._last >= self.interval:
            self._last = now
            self._line(f"{done}/{total} frames ({now - self._t0:.0f} s)")

    def stop(self) -> None:
        if self._p is not None:
            self._p.stop()
            self._p = None
