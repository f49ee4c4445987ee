"""The built-in scene library: YAML files shipped inside the package (``bugnav/scenes/library/``).

Every scene carries ``meta.description`` and ``meta.reachable`` (the ground truth, also checked by the
tests against an independent free-space computation). Files are read through
:mod:`importlib.resources`, so the library works from a wheel or a zip as well as from a checkout.
Nothing is cached: each call reads and validates the file again.
"""

from __future__ import annotations

import os
from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path

from bugnav.errors import SceneError, did_you_mean
from bugnav.io.files import missing_reason
from bugnav.io.scene_file import load_scene, parse_scene_text
from bugnav.world.scene import Scene

__all__ = ["builtin_names", "load_builtin", "builtin_scenes", "resolve_scene"]

_SUFFIX = ".yaml"


def _folder() -> Traversable:
    return resources.files("bugnav.scenes").joinpath("library")


def builtin_names() -> list[str]:
    """The names of the built-in scenes, sorted."""
    return sorted(f.name[: -len(_SUFFIX)] for f in _folder().iterdir()
                  if f.is_file() and f.name.endswith(_SUFFIX))


def load_builtin(name: str) -> Scene:
    """The built-in scene ``name`` (validated). Unknown names raise :class:`SceneError` listing them all."""
    names = builtin_names()
    if name not in names:
        raise SceneError(f"{name}: no such built-in scene (built-in scenes: {', '.join(names)})")
    res = _folder().joinpath(name + _SUFFIX)
    return parse_scene_text(res.read_bytes(), source=f"<builtin>/{name}{_SUFFIX}", fmt="yaml",
                            default_name=name)


def builtin_scenes() -> list[Scene]:
    """Every built-in scene, in :func:`builtin_names` order."""
    return [load_builtin(n) for n in builtin_names()]


def _near_file(text: str, limit: int = 2000) -> str | None:
    """A scene file in the folder of ``text`` whose name is close to it (``my_scene.yml`` ->
    ``my_scene.yaml``), as a path spelled like ``text``; None if there is none or the folder cannot be
    listed. Only names are compared (at most ``limit`` entries; nothing is opened)."""
    import itertools

    p = Path(text)
    folder = p.parent
    try:
        with os.scandir(folder) as it:
            entries = [e.name for e in itertools.islice(it, limit)
                       if e.name.lower().endswith((".yaml", ".yml", ".json")) and e.name != p.name]
    except OSError:
        return None
    hint = did_you_mean(p.name, entries, cutoff=0.8)
    if not hint:
        return None
    name = hint.split("'")[1]
    return name if str(folder) in ("", ".") and not text.startswith("./") else str(folder / name)


def resolve_scene(arg: str | os.PathLike[str] | Scene) -> Scene:
    """A Scene (returned as is), a path to an existing scene file (YAML or JSON; or a map scene file
    referencing a ROS map_server map or a MovingAI map, see docs/maps.md), or a built-in scene name.

    A path that names an existing file wins over a built-in of the same name. Anything else raises
    :class:`SceneError` saying that it is neither.
    """
    if isinstance(arg, Scene):
        return arg
    text = os.fspath(arg)
    if Path(text).is_file():
        return load_scene(text)  # a map scene file (ROS map_server or MovingAI map) too
    names = builtin_names()
    if text in names:
        return load_builtin(text)
    if Path(text).exists():  # a directory, a device...
        from bugnav.io.files import describe_mode

        raise SceneError(f"{text}: is {describe_mode(os.stat(text).st_mode)}, not a scene file")
    why = missing_reason(text)
    if why is not None and why != "does not exist":  # a symlink loop, a broken link, ...: not "no such file"
        raise SceneError(f"{text}: {why}")
    near = _near_file(text)
    if near:  # `my_scene.yml` for `my_scene.yaml`: the file beside it, before any built-in name
        raise SceneError(f"{text}: no such scene file (did you mean '{near}'?)")
    hint = did_you_mean(text, names)
    if hint:
        raise SceneError(f"{text}: no such scene file and no built-in scene of that name{hint}; built-in "
                         f"scenes: {', '.join(names)}")
    raise SceneError(f"{text}: no such scene file and no built-in scene of that name "
                     f"(built-in scenes: {', '.join(names)})")
