"""The run loop of the point automaton: a built planner on a scene -> Result.

The loop owns the stop rules: the planner ends the run ``reached`` or ``unreachable``; the safety
caps (path length and number of boundary pieces, both far above every planner's bound) end it
``failed`` - a capped run is a bug to fix, never an expected outcome.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import shapely

from bugnav.geometry.jit import compile_watch
from bugnav.planners import bounds
from bugnav.planners.spec import PlannerSpec
from bugnav.robots.point import PointAutomaton, SafetyCap
from bugnav.sim.prepared import PreparedScene, prepare
from bugnav.sim.result import Result
from bugnav.types import FAILED
from bugnav.world.metrics import SceneMetrics
from bugnav.world.scene import Scene
from bugnav.world.world import World

__all__ = ["simulate_point", "safety_caps"]


def safety_caps(world: World, metrics: SceneMetrics) -> tuple[float, int]:
    """Caps far above every planner's bound: 4 x (D + max(2, max n_i / 2) x all perimeters) in length;
    a generous number of boundary pieces."""
    total = world.total_perimeter  # math.fsum of the ring perimeters
    factor = max(2.0, 0.5 * max(metrics.crossings, default=0))
    max_length = 4.0 * (metrics.D + factor * total) + 1.0
    max_pieces = 50 * (len(world.edges) + 8) * (len(world.ring_info) + 2)
    return max_length, max_pieces


def hits_per_obstacle(scene: Scene | PreparedScene, events) -> tuple[int, ...]:
    """How many hit points the run defined on each obstacle (each hit lies on the nearest one)."""
    if isinstance(scene, PreparedScene):
        polys = scene.polygons
    else:
        from bugnav.world.shapes import scene_polygons

        polys = scene_polygons(scene)
    counts = [0] * len(polys)
    hits = [e.point for e in events if e.kind == "hit"]
    if hits and len(polys):
        arr = np.asarray(polys, dtype=object)
        for q in hits:  # the first of the nearest, as min() over the obstacles in order gives
            counts[int(np.argmin(shapely.distance(arr, shapely.Point(q))))] += 1
    return tuple(counts)


def _bound(spec: PlannerSpec, scene: Scene | PreparedScene, metrics: SceneMetrics, events,
           plan: Any = None) -> float | None:
    run_bound = getattr(plan, "run_bound", None) or spec.run_bound  # a planner's own, for its parameters
    if run_bound is not None:
        return run_bound(metrics, hits_per_obstacle(scene, events))
    return spec.bound(metrics) if spec.bound else None


def simulate_point(scene: Scene | PreparedScene, spec: PlannerSpec, plan: Any, params: dict[str, Any]) -> Result:
    """Run the built planner ``plan`` of ``spec`` on ``scene`` with the exact point automaton.

    ``scene``: a Scene (its World and metrics are built here) or a PreparedScene (they are reused).
    A planner that needs more than touch names its robot class (``robot_class``, e.g. a point
    automaton with a range sensor) and the keyword arguments that configure its sensors
    (``robot_kwargs``)."""
    prep = scene if isinstance(scene, PreparedScene) else prepare(scene, validate=False)
    scene, world, metrics = prep.scene, prep.world, prep.metrics
    max_length, max_pieces = safety_caps(world, metrics)
    world.warm_contact()  # the next contact query's kernel loaded before the clock starts
    robot_cls = getattr(plan, "robot_class", PointAutomaton)
    robot = robot_cls(world, scene.start, scene.goal, max_length=max_length, max_pieces=max_pieces,
                      **getattr(plan, "robot_kwargs", {}))
    with compile_watch() as compiling:  # kernels compiled or loaded on first use stay off the clock
        t0 = time.perf_counter()
        try:
            outcome, reason = plan.run(robot)
        except SafetyCap as cap:
            outcome, reason = FAILED, f"safety cap: {cap}"
        wall = time.perf_counter() - t0
    wall = max(0.0, wall - compiling.seconds)
    trace = robot._trace  # the run loop reads the robot's record; planners do not
    return Result(
        planner=spec.name,
        scene=scene.name,
        outcome=outcome,
        path=list(trace.path),
        path_length=trace.length,
        hit_points=[e.point for e in trace.events if e.kind == "hit"],
        leave_points=[e.point for e in trace.events if e.kind == "leave"],
        D=metrics.D,
        bound=_bound(spec, prep, metrics, trace.events, plan),
        universal_lower_bound=bounds.universal_lower_bound(metrics),
        wall_time=wall,
        direction=params.get("direction"),
        reason=reason,
        params=dict(params),
        events=list(trace.events),
        extra={"compile_time": compiling.seconds} if compiling.seconds > 0.0 else {},
    )
