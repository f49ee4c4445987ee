"""bugnav: exact Bug-family sensor-based motion planners, a LIDAR vehicle, and benchmarks.

>>> import bugnav
>>> scene = bugnav.Scene(start=(0, 0), goal=(10, 0), obstacles=[[(4, -1), (6, -1), (6, 1), (4, 1)]])
>>> bugnav.run(scene, planner="bug1").outcome
'reached'
"""

import bugnav.geometry.jit  # noqa: F401 - first: numba's cache folder (ensure_cache_dir) before any kernel
from bugnav.errors import BugnavError, SceneError
from bugnav.sim.prepared import PreparedScene, prepare
from bugnav.sim.result import Result
from bugnav.sim.run import run
from bugnav.world.scene import Obstacle, Scene

__version__ = "0.1.0"


def load_scene(path):
    """Load and validate a scene file (YAML or JSON). Raises SceneError with a one-line message."""
    from bugnav.io.scene_file import load_scene as _load

    return _load(path)


def validate_scene(scene, source: str = "<scene>") -> None:
    """Validate a Scene; raises SceneError naming the item and the reason."""
    from bugnav.world.validate import validate_scene as _validate

    _validate(scene, source)


def shortest_path(scene):
    """The exact Euclidean shortest path among the obstacles: ``(length, path)``; (inf, []) if none.

    ``scene``: a Scene, or a PreparedScene (:func:`prepare`), which keeps the shortest-path
    preparation for the next query on it."""
    if isinstance(scene, PreparedScene):
        return scene.shortest_path()
    from bugnav.optimal import shortest_path as _sp

    return _sp(scene)


def reachable(scene) -> bool:
    """Ground truth: do S and T lie in one connected component of free space? (A Scene, or a
    PreparedScene, whose validation is not repeated; see :mod:`bugnav.world.reachability`.)"""
    from bugnav.world.reachability import reachable as _reachable

    if isinstance(scene, PreparedScene):
        return scene.reachable()
    return _reachable(scene)


def planners():
    """The default planner registry (name -> spec with metadata)."""
    from bugnav.planners.registry import default_registry

    return default_registry()


__all__ = [
    "BugnavError", "SceneError", "Result", "run", "reachable", "Obstacle", "Scene", "load_scene",
    "validate_scene", "shortest_path", "planners", "prepare", "PreparedScene",
]
