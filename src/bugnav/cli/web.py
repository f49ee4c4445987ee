"""``bugnav view`` (a self-contained HTML viewer of runs) and ``bugnav serve`` (the editor in the
browser); the viewers and ``index.html`` that ``bugnav demo`` and ``bugnav report`` write."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import typer

from bugnav.cli.app import app, choose, cli_errors, names, num, output_file, write_output
from bugnav.errors import BugnavError

DIRECTIONS = ("left", "right")


def _spec(name: str):
    from bugnav import planners

    try:
        return planners().get(name)
    except KeyError as exc:
        raise BugnavError(exc.args[0]) from None


def view_runs(scene: Any, planner_names: list[str], directions: list[str], seed: int = 0) -> list[Any]:
    """Each planner in each direction on ``scene`` (vehicle planners with poses and LIDAR scans)."""
    import inspect

    import bugnav

    out = []
    for name in planner_names:
        spec = _spec(name)
        try:
            takes = "direction" in inspect.signature(spec.factory).parameters
        except (TypeError, ValueError):
            takes = True
        for d in directions if takes else [None]:
            if spec.robot == "vehicle":  # bugnav.run drives the vehicle; the viewer wants poses and scans
                out.append(bugnav.run(scene, spec.name, direction=d, seed=seed, record_poses=True,
                                      record_scans=True))
            else:
                out.append(bugnav.run(scene, spec.name, direction=d))
    return out


@app.command("view")
def view_cmd(
    scene: str = typer.Argument(..., metavar="SCENE", help="A scene file (YAML/JSON) or a built-in scene name."),
    planner: list[str] = typer.Option(..., "--planner", "-p", help="Planner names (repeat or comma-separate)."),
    direction: list[str] = typer.Option(["left"], "--direction", "-d",
                                        help="Local direction: left or right (repeat or comma-separate: each "
                                             "planner runs in each)."),
    out: str = typer.Option("run.html", "--out", "-o", help="The HTML file to write."),
    seed: int = typer.Option(0, "--seed", help="Vehicle planners: seed of the LIDAR noise."),
    optimal: bool = typer.Option(True, "--optimal/--no-optimal", help="Compute and draw the exact shortest path."),
) -> None:
    """Write ONE self-contained HTML file (opens offline) that plays back the runs on the scene."""
    with cli_errors():
        from bugnav.scenes.library import resolve_scene
        from bugnav.viz.viewer import html

        output_file(out, "--out", (".html", ".htm"))
        if seed < 0:  # numpy's default_rng: `expected non-negative integer`
            raise BugnavError(f"--seed must be >= 0, got {seed}")
        dirs = [choose("--direction", d, DIRECTIONS) for d in names(direction)] or ["left"]
        specs = [_spec(p) for p in names(planner)]  # unknown names fail before any run
        sc = resolve_scene(scene)
        results = view_runs(sc, [s.name for s in specs], dirs, seed)
        text = html(results, sc, optimal=optimal)
        write_output(out, text)
        for r in results:
            typer.echo(f"{r.planner}{f' ({r.direction})' if r.direction else ''}: {r.outcome}"
                       f"{f' - {r.reason}' if r.reason else ''}, length {num(r.path_length)}")
        typer.echo(f"wrote {out} ({len(text.encode('utf-8')) / 1e6:.2f} MB, {len(results)} run(s))")


@app.command("serve")
def serve_cmd(
    scene: str | None = typer.Argument(None, metavar="[SCENE]",
                                       help="A scene to open first (a file in the served folder or a built-in name)."),
    host: str = typer.Option("127.0.0.1", "--host", help="Address to listen on (default: loopback only)."),
    port: int = typer.Option(8000, "--port", help="TCP port."),
    root: Path | None = typer.Option(None, "--root",
                                     help="The served folder: the page opens and saves scene files only inside "
                                          "it (default: SCENE's folder if SCENE is a file, else the current "
                                          "folder)."),
) -> None:
    """Start the editor: draw a scene, run planners, watch and compare them, save the scene as YAML."""
    with cli_errors():
        if not 0 < port < 65536:
            raise BugnavError(f"--port must be between 1 and 65535, got {port}")
        if root is None:
            root = Path(scene).resolve().parent if scene and Path(scene).is_file() else Path(".")
        if not root.is_dir():
            raise BugnavError(f"{root}: --root must be an existing folder")
        import uvicorn

        from bugnav.web.app import LOOPBACK_HOSTS, create_app

        loopback = host in ("127.0.0.1", "localhost", "::1")
        hosts = LOOPBACK_HOSTS if loopback else (None if host in ("0.0.0.0", "::") else (*LOOPBACK_HOSTS, host))
        application = create_app(root, scene, hosts=hosts)
        import socket

        try:  # bind here, so that a port in use is one line and exit code 2
            family = socket.AF_INET6 if ":" in host else socket.AF_INET
            infos = socket.getaddrinfo(host, port, family, socket.SOCK_STREAM)
            sock = socket.socket(family, socket.SOCK_STREAM)
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            sock.bind(infos[0][4])
        except OSError as exc:
            raise BugnavError(f"--host {host} --port {port}: cannot listen there ({exc.strerror or exc})") from None
        if not loopback:
            typer.echo(f"warning: listening on {host}: anyone who can reach this address can use the editor "
                       "and read or write scene files in the served folder", err=True)
        typer.echo(f"bugnav serve: http://{host if ':' not in host else f'[{host}]'}:{port}/  "
                   f"(serving {os.path.realpath(root)}; Ctrl-C stops)")
        server = uvicorn.Server(uvicorn.Config(application, log_level="warning"))
        try:
            server.run(sockets=[sock])
        finally:
            sock.close()


# ------------------------------------------------------------------------ demo and report hooks


def demo_viewers(out: str, rows: list[tuple[str, str, Any]]) -> Path:
    """``bugnav demo``: one viewer per built-in scene (all its runs) and ``index.html``."""
    from bugnav.scenes.library import builtin_scenes
    from bugnav.viz.viewer import write_viewers

    by_name = {s.name: s for s in builtin_scenes()}
    groups: dict[str, list[Any]] = {}
    for scene_name, _, result in rows:
        groups.setdefault(scene_name, []).append(result)
    return write_viewers(out, [(by_name[n], rs) for n, rs in groups.items() if n in by_name],
                         title="bugnav demo: every point planner on the built-in scenes")


def report_viewers(results_path: str | os.PathLike[str], out: str | os.PathLike[str]) -> tuple[Path, list[str]]:
    """``bugnav report``: a viewer per scene of the results file and ``index.html``.

    A record with its path (``bench --keep-paths``) is shown as recorded; a point run without one is
    run again through :func:`bugnav.run` with its parameters (same scene, same planner: the same
    deterministic run); a vehicle run without a path is listed, not shown. Optimum lengths come from
    the records (the shortest path itself is not drawn). A scene is found again
    from its suite spec; a suite whose scenes cannot be rebuilt is listed with the reason.
    """
    import json

    import bugnav
    from bugnav.bench.results import display_text, read_results
    from bugnav.bench.suites import resolve_suite
    from bugnav.viz.viewer import run_data, write_viewers

    rf = read_results(results_path)
    order: list[tuple[str, str]] = []
    recs: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in rf.records:
        key = (str(r.get("suite")), str(r.get("scene")))
        if key not in recs:
            order.append(key)
            recs[key] = []
        recs[key].append(r)
    suites: dict[str, Any] = {}
    notes: list[str] = []
    groups = []
    skipped = []
    for suite, scene_name in order:
        if suite not in suites:
            try:
                suites[suite] = resolve_suite(suite).load()  # each map read once
            except (BugnavError, OSError, ValueError) as exc:
                suites[suite] = None
                notes.append(f"suite {suite!r}: its scenes cannot be rebuilt from the results file ({exc})")
        scenes = suites[suite]
        label = f"{suite}/{scene_name}"
        if scenes is None or scene_name not in scenes:
            skipped.append((label, "scene not found again"))
            continue
        sc = scenes[scene_name]
        runs = []
        missing = 0
        for r in recs[(suite, scene_name)]:
            try:
                if r.get("path"):
                    d = dict(r)
                    d["planner"] = r.get("result_planner", r.get("planner"))
                    # a recorded path is data from the file: drawn only if the viewer can take it
                    json.dumps(run_data(d), allow_nan=False)
                    runs.append(d)
                elif r.get("robot") != "vehicle" and not r.get("error"):
                    raw = r.get("params") or {}
                    if not isinstance(raw, dict):
                        raise ValueError(f"'params' must be an object, got {type(raw).__name__}")
                    params = dict(raw)
                    direction = params.pop("direction", None)
                    res = bugnav.run(sc, str(r.get("planner")), direction=direction, **params)
                    res.optimal_length, res.ratio = r.get("optimal_length"), r.get("ratio")  # as the sweep found
                    runs.append(res)
                else:
                    missing += 1
            except (BugnavError, ValueError, TypeError, KeyError, IndexError, AttributeError) as exc:
                # a record that cannot be shown (edited by hand, from another version): named, not fatal
                why = " ".join(str(exc).split()) or type(exc).__name__
                notes.append(display_text(f"{Path(results_path).name}: {label} {r.get('label') or r.get('planner')}: "
                                          f"not shown ({why})"))
        if missing:
            notes.append(f"{label}: {missing} run(s) without a recorded path not shown (a vehicle run needs "
                         "bench --keep-paths; a run that raised has no path)")
        if runs:
            groups.append((sc.replace(name=label) if len(suites) > 1 else sc, runs))
        else:
            skipped.append((label, "no run with a path"))
    # The optimum's length comes from the records (the sweep computed it); its path is not drawn.
    index = write_viewers(out, groups, title=f"bugnav report: {Path(results_path).name}", notes=notes,
                          skipped=skipped, optimal=False, pages="viewers")
    return index, notes
