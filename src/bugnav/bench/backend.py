"""What a sweep calls to do its work, behind one small interface.

A sweep names its backend by an import path (``"module:attribute"``), so the name travels to worker
processes and Dask workers as a plain string and each worker resolves it itself. The default backend
is :data:`REAL` (the library's planners, ground truth and shortest path); tests pass their own.
"""

from __future__ import annotations

import importlib
from typing import Any, Protocol


class Backend(Protocol):
    def registry(self) -> Any:
        """The planner registry (``names(robot=...)``, ``get(name) -> PlannerSpec``)."""

    def run_point(self, scene: Any, planner: str, **params: Any) -> Any:
        """One run of a point-automaton planner -> Result."""

    def run_vehicle(self, scene: Any, planner: str, **params: Any) -> Any:
        """One run of a vehicle planner -> Result."""

    def validate(self, scene: Any) -> None:
        """Raise (a SceneError) if the scene is invalid; checked once per scene, before its runs
        (by a backend without ``prepare``)."""

    # Optional: prepare(scene, validate=True) -> what every other call then takes instead of the
    # scene, built once per scene (validated unless validate=False: raise a SceneError if invalid).

    def reachable(self, scene: Any) -> bool:
        """Ground truth: are S and T in one component of free space?"""

    def shortest_path(self, scene: Any) -> tuple[float, Any]:
        """The exact Euclidean shortest path ``(length, path)`` (only asked for reachable scenes)."""


class RealBackend:
    """bugnav itself."""

    def registry(self) -> Any:
        from bugnav.planners.registry import default_registry

        return default_registry()

    def prepare(self, scene: Any, validate: bool = True) -> Any:
        """A :class:`~bugnav.sim.prepared.PreparedScene`: validated, its World and metrics built once
        for the ground truth, the shortest path and every run on the scene."""
        from bugnav.sim.prepared import prepare

        return prepare(scene, validate=validate)

    def run_point(self, scene: Any, planner: str, **params: Any) -> Any:
        from bugnav.sim.run import run

        # validated once per scene by the sweep (prepare() or validate()), not once per run
        return run(scene, planner=planner, validate=False, **params)

    def run_vehicle(self, scene: Any, planner: str, **params: Any) -> Any:
        from bugnav.sim.run import run

        return run(scene, planner=planner, validate=False, **params)  # the one entry point, any robot

    def validate(self, scene: Any) -> None:
        from bugnav.world.validate import validate_scene

        scene = _plain(scene)
        validate_scene(scene, source=f"scene {scene.name!r}")

    def reachable(self, scene: Any) -> bool:
        from bugnav.sim.prepared import PreparedScene
        from bugnav.world.reachability import reachable

        if isinstance(scene, PreparedScene):
            return bool(scene.reachable())  # not validated again if prepare() validated it
        return bool(reachable(scene))

    def shortest_path(self, scene: Any) -> tuple[float, Any]:
        from bugnav import shortest_path

        return shortest_path(scene)  # a PreparedScene keeps its shortest-path preparation


def _plain(scene: Any) -> Any:
    from bugnav.sim.prepared import PreparedScene

    return scene.scene if isinstance(scene, PreparedScene) else scene


REAL = RealBackend()
DEFAULT_BACKEND = "bugnav.bench.backend:REAL"


def load_backend(name: str) -> Backend:
    """Resolve ``"module:attribute"`` to a backend object."""
    mod, _, attr = name.partition(":")
    if not mod or not attr:
        raise ValueError(f"backend {name!r}: expected 'module:attribute'")
    return getattr(importlib.import_module(mod), attr)
