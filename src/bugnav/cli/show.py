"""``bugnav show SCENE [-o FILE]``: a picture of a scene alone (no planner), zoomed to its free area."""

from __future__ import annotations

import os
from pathlib import Path

import typer

from bugnav.cli.app import app, atomic_output, cli_errors
from bugnav.errors import BugnavError

#: the picture formats ``show`` writes (matplotlib picks the format from the extension)
FORMATS = (".png", ".svg", ".pdf")


def default_out(scene_arg: str) -> str:
    """The picture's default name: the scene file's stem (or the built-in scene's name) + .png, in the
    current folder."""
    stem = Path(scene_arg).stem if Path(scene_arg).is_file() else Path(scene_arg).name
    keep = "".join(c if c.isalnum() or c in "-_." else "_" for c in stem)
    return (keep or "scene") + ".png"


def check_out(out: str) -> str:
    ext = os.path.splitext(out)[1].lower()
    if ext not in FORMATS:
        shown = f"'{ext}'" if ext else "no extension"
        raise BugnavError(f"{out}: --out must end in {', '.join(FORMATS[:-1])} or {FORMATS[-1]} "
                          f"(got {shown})")
    if os.path.isdir(out):
        raise BugnavError(f"{out}: is a folder; give a file name for --out")
    parent = os.path.dirname(out)
    p = parent
    while p and not os.path.exists(p):
        p = os.path.dirname(p)
    if p and not os.path.isdir(p):
        raise BugnavError(f"{out}: cannot write there: {p} is a file, not a folder")
    if parent:
        os.makedirs(parent, exist_ok=True)
    return out


@app.command("show")
def show_command(
    scene: str = typer.Argument(..., help="A scene file (YAML/JSON, or a map scene file) or a built-in "
                                          "scene name."),
    out: str | None = typer.Option(None, "--out", "-o",
                                   help="Picture to write: .png, .svg or .pdf (default: SCENE's name "
                                        "+ .png in the current folder)."),
) -> None:
    """Draw a scene alone - obstacles, S, T and the M-line - zoomed to the free space around S and T."""
    with cli_errors():
        from bugnav.scenes.library import resolve_scene

        target = check_out(out if out is not None else default_out(scene))
        sc = resolve_scene(scene)
        from bugnav.viz.plot import free_area, plot_scene, save, scene_title

        free = free_area(sc)
        fig = plot_scene(sc, free=free)
        with atomic_output(target) as tmp:
            save(fig, tmp)
        xmin, xmax, ymin, ymax = fig.axes[0].get_xlim() + fig.axes[0].get_ylim()
        typer.echo(f"wrote {target} - {scene_title(sc, free)}")
        typer.echo(f"  view x {xmin:.4g} .. {xmax:.4g}, y {ymin:.4g} .. {ymax:.4g}")
