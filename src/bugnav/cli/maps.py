"""Map commands: ``bugnav generate`` (seeded scene suites) and ``bugnav import movingai|ros``.

Scene files are written atomically (a temporary file in the target folder, then one rename). A
generated or ROS scene goes through :func:`bugnav.io.scene_file.save_scene`, which validates it.
The scenarios of one MovingAI map share their obstacles: by default each is written as a *map scene
file* that names the map (``map: ../maps/arena.map``) instead of copying its polygons, so a scenario
file is a few lines and loading many of them reads the map once; the first scene is validated in
full. ``--inline`` writes self-contained scene files instead (the first validated and written in
full, its obstacle block reused for the others).
"""

from __future__ import annotations

import os
import secrets
from pathlib import Path
from typing import Any

import typer
import yaml

from bugnav.cli.app import app, cli_errors, key_values, num, output_file, output_folder
from bugnav.errors import BugnavError, SceneError

import_app = typer.Typer(help="Import real maps (MovingAI grids, ROS map_server maps) as scene files.",
                         no_args_is_help=True)
app.add_typer(import_app, name="import")


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{secrets.token_hex(6)}.tmp")
    try:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise BugnavError(f"{path}: cannot write ({exc.strerror or exc})") from None


def _out_dir(out: Path) -> Path:
    return output_folder(out, "--out")


def _check_input(path: Path) -> None:
    """A map path that does not exist: say so, and when it looks like ``$BUGNAV_DATA/...`` with the
    variable unset (``/movingai/arena.map``), how to set it."""
    if path.exists():
        return
    from bugnav.io.files import missing_reason

    why = missing_reason(path)
    if why is not None and why != "does not exist":  # a symlink loop, a broken link, ...
        raise BugnavError(f"{path}: {why}")
    hint = ""
    if not os.environ.get("BUGNAV_DATA") and path.parts[1:2] in (("movingai",), ("ros",)):
        hint = (" (is $BUGNAV_DATA set? export BUGNAV_DATA=/path/to/shared/data, the folder holding movingai/ "
                "and ros/)")
    raise BugnavError(f"{path}: no such file{hint}")


def _param(text: str) -> tuple[str, Any]:
    key, sep, raw = text.partition("=")
    if not sep or not key.strip():
        raise BugnavError(f"--param {text!r}: expected KEY=VALUE (e.g. --param rows=12)")
    try:
        value = yaml.safe_load(raw) if raw.strip() else None
    except yaml.YAMLError:
        value = raw
    if isinstance(value, (list, dict)):
        raise BugnavError(f"--param {text!r}: the value must be a number, a word or true/false")
    return key.strip(), value


def save_scenes_sharing_obstacles(scenes: list, folder: Path) -> list[Path]:
    """Write scenes that share one obstacle tuple (a map's scenarios) as ``<folder>/<name>.yaml``.

    The first scene is validated and written by ``save_scene``; the others reuse its obstacle block.
    """
    from bugnav.io.scene_file import dump_scene_text, save_scene

    paths: list[Path] = []
    if not scenes:
        return paths
    first = scenes[0]
    if any(s.obstacles is not first.obstacles and s.obstacles != first.obstacles for s in scenes[1:]):
        raise ValueError("save_scenes_sharing_obstacles: the scenes must share their obstacles")
    p0 = folder / f"{first.name}.yaml"
    save_scene(first, p0)
    paths.append(p0)
    if len(scenes) == 1:
        return paths
    lines = p0.read_text(encoding="utf-8").splitlines(keepends=True)
    at = [i for i, ln in enumerate(lines) if ln.startswith("obstacles:")]
    if len(at) != 1:  # the dumper's layout changed: fall back to writing each scene in full
        for s in scenes[1:]:
            p = folder / f"{s.name}.yaml"
            save_scene(s, p)
            paths.append(p)
        return paths
    end = next((i for i in range(at[0] + 1, len(lines)) if lines[i][:1] not in (" ", "-", "")), len(lines))
    block = "".join(lines[at[0]:end])
    for s in scenes[1:]:
        head = dump_scene_text(s.replace(obstacles=()))
        hl = head.splitlines(keepends=True)
        k = hl.index("obstacles: []\n")
        text = "".join(hl[:k]) + block + "".join(hl[k + 1:])
        p = folder / f"{s.name}.yaml"
        _write_atomic(p, text)
        paths.append(p)
    return paths


def save_map_scenes(scenes: list, map_path: Path, folder: Path, fmt: str = "yaml", frame: bool = True) -> list[Path]:
    """Write a map's scenarios as map scene files ``<folder>/<name>.<fmt>`` naming ``map_path``
    (relative to the folder when it can be). The first scene is validated in full (the others differ
    only in S and T, centres of free cells)."""
    from bugnav.io.scene_file import dump_map_scene_text, map_scene_data
    from bugnav.world.validate import validate_scene

    if not scenes:
        return []
    target = os.path.abspath(map_path)
    try:
        ref = os.path.relpath(target, os.path.abspath(folder))
    except ValueError:  # another drive (Windows)
        ref = target
    validate_scene(scenes[0], source=str(folder / f"{scenes[0].name}.{fmt}"))
    paths = []
    for s in scenes:
        p = folder / f"{s.name}.{fmt}"
        _write_atomic(p, dump_map_scene_text(map_scene_data(s, ref.replace(os.sep, "/"), frame), fmt))
        paths.append(p)
    return paths


def _format(fmt: str) -> str:
    f = fmt.lower().lstrip(".")
    if f not in ("yaml", "json"):
        raise BugnavError(f"--format must be yaml or json, got {fmt!r}")
    return f


MAX_COUNT = 1_000_000


@app.command("generate")
def generate_cmd(
    kind: str = typer.Argument(..., metavar="KIND", help="Generator: random_convex, random_nonconvex, maze, rooms, "
                               "spiral, u_trap, goal_walled, start_walled."),
    seed: int = typer.Option(0, "--seed", help="Seed, an integer >= 0: scene i is drawn from numpy "
                             "default_rng((seed, i)), so a scene does not depend on COUNT."),
    count: int = typer.Option(1, "--count", help="Number of scenes."),
    out: Path = typer.Option(..., "--out", "-o", help="Folder for the scene files (created if missing)."),
    param: list[str] = typer.Option([], "--param",
                                    help="Generator parameter KEY=VALUE (repeat or comma-separate), e.g. "
                                         "--param rows=12,cols=8."),
    fmt: str = typer.Option("yaml", "--format", help="Scene file format: yaml or json."),
) -> None:
    """Write COUNT seeded scenes of generator KIND to OUT/<kind>-s<seed>-<i>.yaml (or .json)."""
    with cli_errors():
        fmt = _format(fmt)
        from bugnav.io.scene_file import save_scene
        from bugnav.scenes.generators import generate, generator_params

        if count < 1 or count > MAX_COUNT:
            raise BugnavError(f"--count must be between 1 and {MAX_COUNT}, got {count}")
        params = dict(_param(p) for p in key_values(param))
        generator_params(kind)  # an unknown generator: one line with a suggestion, before anything else
        folder = _out_dir(out)
        from shapely.errors import GEOSException

        try:
            scenes = generate(kind, seed, count, **params)
        except BugnavError:
            raise
        except (TypeError, ValueError, KeyError, ArithmeticError, GEOSException) as exc:
            shown = ", ".join(f"{k}={v}" for k, v in params.items())
            text = str(exc.args[0]) if isinstance(exc, KeyError) and exc.args else str(exc)  # no quotes
            raise BugnavError(f"generator {kind} refused its parameters ({shown}): "
                              f"{text or type(exc).__name__}") from None
        for s in scenes:
            save_scene(s, folder / f"{s.name}.{fmt}")
        typer.echo(f"wrote {len(scenes)} {kind} scene(s) to {folder}")


@import_app.command("movingai")
def import_movingai(
    map_path: Path = typer.Argument(..., metavar="MAP", help="MovingAI .map file."),
    scen: Path = typer.Option(None, "--scen", help="Scenario file (default: MAP.scen beside the map)."),
    limit: int = typer.Option(None, "--limit", help="Import N scenarios spread evenly over the file (as bench "
                              "suites do)."),
    out: Path = typer.Option(..., "--out", "-o", help="Folder for the scene files (created if missing)."),
    frame: bool = typer.Option(True, "--frame/--no-frame", help="Enclose the map in a frame obstacle."),
    max_cells: int = typer.Option(None, "--max-cells", help="Largest map accepted, in cells (default 25000000)."),
    fmt: str = typer.Option("yaml", "--format", help="Scene file format: yaml or json."),
    inline: bool = typer.Option(False, "--inline", help="Copy the map's polygons into every scene file "
                                "(default: each file names the map, `map: <path to MAP>`)."),
) -> None:
    """Write one scene per scenario of MAP to OUT/<map>-<k>.yaml (cell centres, corner contacts block);
    each file names MAP (relative to OUT) instead of copying its polygons, unless --inline."""
    with cli_errors():
        from bugnav.io import movingai

        fmt = _format(fmt)
        if limit is not None and limit < 1:
            raise BugnavError(f"--limit must be >= 1, got {limit}")
        _check_input(map_path)
        if scen is None:
            scen = Path(str(map_path) + ".scen")
            if not scen.exists() and map_path.with_suffix(".scen").exists():
                scen = map_path.with_suffix(".scen")
        if max_cells is not None and max_cells < 1:
            raise BugnavError(f"--max-cells must be >= 1, got {max_cells}")
        m = movingai.read_map(map_path, max_cells=max_cells if max_cells is not None else movingai.MAX_CELLS)
        scenarios = movingai.read_scen(scen)
        if limit is not None:
            scenarios = [scenarios[i] for i in movingai.spread_indices(len(scenarios), limit)]
        scenes = movingai.scenario_scenes(m, scenarios, source=str(scen), frame=frame)
        folder = _out_dir(out)
        if inline and fmt == "yaml":
            save_scenes_sharing_obstacles(scenes, folder)
        elif inline:
            from bugnav.io.scene_file import save_scene

            for s in scenes:
                save_scene(s, folder / f"{s.name}.{fmt}")
        else:
            save_map_scenes(scenes, map_path, folder, fmt, frame)
        how = "" if inline else f", each naming {map_path}"
        typer.echo(f"wrote {len(scenes)} scene(s) of {m.name} ({m.width}x{m.height}) to {folder}{how}")


@import_app.command("ros")
def import_ros(
    map_path: Path = typer.Argument(..., metavar="MAP.yaml",
                                    help="map_server YAML, or a map scene file (keys map, start, goal)."),
    start: tuple[float, float] = typer.Option(None, "--start", help="Start X Y in metres (world frame)."),
    goal: tuple[float, float] = typer.Option(None, "--goal", help="Goal X Y in metres (world frame)."),
    out: Path = typer.Option(..., "--out", "-o", help="Scene file to write (.yaml, .yml or .json)."),
    unknown: str = typer.Option(None, "--unknown",
                                help="Unknown cells: blocked or free (default: blocked, or the file's)."),
    name: str = typer.Option(None, "--name", help="Scene name (default: the map's or the scene file's)."),
    frame: bool = typer.Option(None, "--frame/--no-frame",
                               help="Enclose the map in a frame obstacle (default: yes, or the file's)."),
    max_pixels: int = typer.Option(None, "--max-pixels",
                                   help="Largest image accepted, in pixels (default 25000000)."),
    downsample: int = typer.Option(None, "--downsample",
                                   help="Plan on blocks of K x K pixels (a block is blocked if any pixel is; "
                                        "default 1, or the file's)."),
) -> None:
    """Write a scene on a ROS map: occupied (and, by default, unknown) cells become polygons in metres."""
    with cli_errors():
        from bugnav.io import rosmap
        from bugnav.io.scene_file import save_scene

        if unknown is not None and unknown not in ("blocked", "free"):
            raise BugnavError(f"--unknown must be 'blocked' or 'free', got {unknown!r}")
        if max_pixels is not None and max_pixels < 1:
            raise BugnavError(f"--max-pixels must be >= 1, got {max_pixels}")
        if downsample is not None and downsample < 1:
            raise BugnavError(f"--downsample must be >= 1, got {downsample}")
        output_file(out, "--out", (".yaml", ".yml", ".json"))  # before the map is read
        _check_input(map_path)
        limits = {"max_pixels": max_pixels if max_pixels is not None else rosmap.MAX_PIXELS}
        if rosmap.is_map_scene_file(map_path):
            d = rosmap.read_ros_scene_file(map_path)
            scene = rosmap.ros_scene(d["map"], start or d["start"], goal or d["goal"],
                                     name=name or d["name"], unknown=unknown or d["unknown"],
                                     frame=d["frame"] if frame is None else frame, source=str(map_path),
                                     downsample=downsample or d["downsample"], **limits)
        else:
            missing = [opt for opt, v in (("--start", start), ("--goal", goal)) if v is None]
            if missing:
                raise SceneError(f"{map_path}: {' and '.join(missing)} required for a map_server YAML "
                                 "(or give a map scene file with start and goal)")
            scene = rosmap.ros_scene(map_path, start, goal, name=name, unknown=unknown or "blocked",
                                     frame=True if frame is None else frame, downsample=downsample or 1,
                                     **limits)
        save_scene(scene, out)
        typer.echo(f"wrote {out} ({len(scene.obstacles)} obstacle(s), D = {num(scene.D)} m)")
