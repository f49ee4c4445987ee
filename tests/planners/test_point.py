"""The point planners (bugnav.planners.point), as a package.

Hand-computed exact paths and lengths (the tactile Bugs in both local directions, the range-sensing
Bugs and Bug0); hypothesis properties over random scenes for every planner in the registry (complete
planners: the verdict equals the ground truth (free-space connectivity), the path never enters an
obstacle's interior (shapely, independent of bugnav), its length respects the planner's bound;
heuristic planners: they end - reached, unreachable only when truly so, or failed with a reason -
never at the safety cap)."""

from __future__ import annotations

import math

import pytest
import shapely
from hypothesis import HealthCheck, assume, example, given, settings
from shapely.geometry import Point as ShPoint

import bugnav
from bugnav.geometry.segments import polyline_length
from bugnav.planners.registry import default_registry
from bugnav.world.scene import Obstacle, Scene
from bugnav.world.shapes import scene_polygons
from tests.adversarial import adversarial_scenes, degenerate_scenes
from tests.hand_scenes import (
    ALONG_EDGE,
    BLOCK,
    DIAMOND,
    GOAL_IN,
    GRAZE,
    INF,
    R2,
    R17,
    R26,
    START_IN,
    TALL,
    U_TRAP,
    WALL,
)
from tests.oracles import path_enters_obstacle
from tests.planner_lists import COMPLETE_CASES, COMPLETE_POINT_PLANNERS, HEURISTIC_CASES, TACTILE
from tests.strategies import generated_scenes, hard_scenes, scenes

# (scene, planner, direction) -> (outcome, exact length)
CASES = {
    (BLOCK, "bug1", "left"): ("reached", 20.0),
    (BLOCK, "bug1", "right"): ("reached", 20.0),
    (BLOCK, "bug2", "left"): ("reached", 12.0),
    (BLOCK, "bug2", "right"): ("reached", 12.0),
    (BLOCK, "alg1", "left"): ("reached", 12.0),
    (BLOCK, "alg1", "right"): ("reached", 12.0),
    (BLOCK, "alg2", "left"): ("reached", 7 + R17),
    (BLOCK, "alg2", "right"): ("reached", 7 + R17),
    # tall block: left turns up (the long way round), right turns down
    (TALL, "bug1", "left"): ("reached", 4 + 12 + 4 + 4),
    (TALL, "bug1", "right"): ("reached", 4 + 12 + 4 + 4),
    (TALL, "bug2", "left"): ("reached", 4 + 3 + 2 + 3 + 4),
    (TALL, "bug2", "right"): ("reached", 4 + 1 + 2 + 1 + 4),
    (TALL, "alg1", "left"): ("reached", 16.0),
    (TALL, "alg1", "right"): ("reached", 12.0),
    (TALL, "alg2", "left"): ("reached", 4 + 3 + 2 + 5),
    (TALL, "alg2", "right"): ("reached", 7 + R17),
    # the M-line hits a vertex and leaves through the opposite vertex
    (DIAMOND, "bug1", "left"): ("reached", 8 + 6 * R2),
    (DIAMOND, "bug1", "right"): ("reached", 8 + 6 * R2),
    (DIAMOND, "bug2", "left"): ("reached", 8 + 2 * R2),
    (DIAMOND, "bug2", "right"): ("reached", 8 + 2 * R2),
    (DIAMOND, "alg1", "left"): ("reached", 8 + 2 * R2),
    (DIAMOND, "alg1", "right"): ("reached", 8 + 2 * R2),
    (DIAMOND, "alg2", "left"): ("reached", 4 + R2 + R26),
    (DIAMOND, "alg2", "right"): ("reached", 4 + R2 + R26),
}


for _p in ("bug1", "bug2", "alg1", "alg2"):
    for _d in ("left", "right"):
        # sliding along an edge and grazing a corner are free motion, not contacts
        CASES[(ALONG_EDGE, _p, _d)] = ("reached", 10.0)
        CASES[(GRAZE, _p, _d)] = ("reached", 10.0)
        # T walled in: hit at (8, 0), one loop of the 16-long shell, verdict at H_1
        CASES[(GOAL_IN, _p, _d)] = ("unreachable", 8 + 16.0)
        # S walled in: hit at (1, 0), one loop of the 8-long hole
        CASES[(START_IN, _p, _d)] = ("unreachable", 1 + 8.0)


@pytest.mark.parametrize(("scene", "planner", "direction"), list(CASES), ids=lambda v: getattr(v, "name", v))
def test_exact_length(scene, planner, direction):
    outcome, length = CASES[(scene, planner, direction)]
    r = bugnav.run(scene, planner, direction)
    assert r.outcome == outcome, r.reason
    assert r.path_length == pytest.approx(length, rel=1e-9, abs=0)
    assert r.path[0] == scene.start
    if outcome == "reached":
        assert r.path[-1] == scene.goal
    assert r.path_length <= r.bound + 1e-9


def test_unknown_direction_is_rejected():
    with pytest.raises(ValueError, match="left"):
        bugnav.run(BLOCK, "bug2", "up")


def check_run(scene, planner, direction, truth, optimal=None):
    r = bugnav.run(scene, planner, direction, validate=False)
    assert r.outcome in ("reached", "unreachable"), (planner, direction, r.reason)
    assert (r.outcome == "reached") == truth, (planner, direction, r.outcome)
    assert r.path[0] == scene.start
    if r.outcome == "reached":
        assert r.path[-1] == scene.goal
    assert r.path_length == pytest.approx(polyline_length(r.path), rel=1e-12)
    assert r.path_length <= r.bound * (1 + 1e-9), (planner, direction, r.path_length, r.bound)
    assert r.path_length >= r.D - 1e-9 or r.outcome == "unreachable"
    assert not path_enters_obstacle(scene, r.path, 1e-7), (planner, direction)
    if optimal is not None:
        # the true shortest path is never longer than any planner's path; unreachable <=> infinite
        assert math.isfinite(optimal) == truth
        if r.outcome == "reached":
            assert optimal <= r.path_length * (1 + 1e-9), (planner, direction, optimal, r.path_length)
    return r


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenes())
def test_tactile_planners_on_random_scenes(scene):
    truth = bugnav.reachable(scene)
    optimal, _ = bugnav.shortest_path(scene)
    for planner in TACTILE:
        for direction in ("left", "right"):
            check_run(scene, planner, direction, truth, optimal)


@settings(max_examples=40, deadline=None)
@given(scenes(enclose_probability=1.0))
def test_tactile_planners_when_start_or_goal_is_walled_in(scene):
    truth = bugnav.reachable(scene)
    for planner in TACTILE:
        check_run(scene, planner, "left", truth)


def test_the_path_checker_catches_a_path_through_an_obstacle():
    scene = bugnav.Scene((0, 0), (10, 0), [[(4, -1), (6, -1), (6, 1), (4, 1)]])
    assert path_enters_obstacle(scene, [(0, 0), (10, 0)], 1e-7)
    assert not path_enters_obstacle(scene, [(0, 0), (4, 0), (4, 1), (6, 1), (6, 0), (10, 0)], 1e-7)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(generated_scenes())
def test_tactile_planners_on_generated_mazes_rooms_spirals(scene):
    truth = bugnav.reachable(scene)
    for planner in TACTILE:
        for direction in ("left", "right"):
            check_run(scene, planner, direction, truth)


@pytest.mark.parametrize("planner", ["alg1", "alg2"])
def test_rule_c_switches_direction_and_still_reaches(planner):
    """On the built-in spiral the right-hand walk meets an earlier hit/leave point: rule (c)."""
    r = bugnav.run("spiral", planner, "right")
    assert any(e.kind == "reverse" for e in r.events)
    assert r.outcome == "reached"
    assert r.path_length <= r.bound


def _shifted(scene, offset: float):
    from bugnav.world.scene import Obstacle

    def mv(ring):
        return [(x + offset, y + offset) for x, y in ring]

    return bugnav.Scene(mv([scene.start])[0], mv([scene.goal])[0],
                        [Obstacle.of(mv(o.shell), [mv(h) for h in o.holes]) for o in scene.obstacles],
                        name=scene.name + "-shifted")


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenes())
def test_a_scene_far_from_the_origin_behaves_like_the_scene(scene):
    """A small scene at 1e9 carries rounding errors far above 1e-10 of its extent: the tolerance
    follows the float spacing there, so verdicts, paths and bounds stay right."""
    far = _shifted(scene, 1e9)
    truth = bugnav.reachable(scene)
    for planner in TACTILE:
        r = bugnav.run(far, planner, "left", validate=False)
        assert r.outcome == ("reached" if truth else "unreachable"), (planner, r.reason)
        assert r.path_length <= r.bound * (1 + 1e-6)
        assert not path_enters_obstacle(far, r.path, 1e-3)
        if truth:
            assert r.path[-1] == far.goal and r.path_length >= r.D * (1 - 1e-9)


def test_orientation_is_found_far_from_the_origin():
    O = 1e9
    quad = bugnav.Scene((O, O), (O + 10, O), [[(O + 4, O - 1), (O + 6.3, O - 0.7), (O + 5.9, O + 1.1),
                                                (O + 4.2, O + 0.9)]])
    r = bugnav.run(quad, "bug2")
    assert r.outcome == "reached"
    assert r.hit_points[0][0] - O == pytest.approx(4.1052631, abs=1e-4)  # the left edge, not the right


def near(p, q, tol=1e-9) -> bool:
    return math.hypot(p[0] - q[0], p[1] - q[1]) <= tol


def _path(*pts):
    return [(float(x), float(y)) for x, y in pts]


HAND = [
    # DistBug: F toward T decides; on every face of the block T lies behind the face (F = 0) until
    # the far corner, where T is in sight.
    ("distbug", BLOCK, "left", INF, "reached", 7 + R17, _path((0, 0), (4, 0), (4, 1), (6, 1), (10, 0))),
    ("distbug", BLOCK, "right", INF, "reached", 7 + R17, _path((0, 0), (4, 0), (4, -1), (6, -1), (10, 0))),
    # auto at H = (4, 0): the visible ends (4, 1), (4, -1) tie, the wall is perpendicular to the way to T:
    # the default (left)
    ("distbug", BLOCK, "auto", INF, "reached", 7 + R17, _path((0, 0), (4, 0), (4, 1), (6, 1), (10, 0))),
    ("distbug", TALL, "left", INF, "reached", 14.0, _path((0, 0), (4, 0), (4, 3), (6, 3), (10, 0))),
    ("distbug", TALL, "right", INF, "reached", 7 + R17, None),
    # auto: d(H,(4,-1)) + d((4,-1),T) = 1 + sqrt 37 < 3 + sqrt 45: down
    ("distbug", TALL, "auto", INF, "reached", 7 + R17, _path((0, 0), (4, 0), (4, -1), (6, -1), (10, 0))),
    # R = 2: the lower end is the corner (4,-1), the upper one the range point (4, 2): still down
    ("distbug", TALL, "auto", 2.0, "reached", 7 + R17, None),
    # R = 0.5: both ends are range points (4, +-0.5): a tie, the default: up
    ("distbug", TALL, "auto", 0.5, "reached", 14.0, None),
    ("distbug", U_TRAP, "left", INF, "reached", 14 + 3 * R2,
     _path((0, 0), (6, 0), (6, 2), (4, 2), (4, 3), (7, 3), (10, 0))),
    ("distbug", GOAL_IN, "auto", INF, "unreachable", 8 + 16.0, None),
    ("distbug", START_IN, "auto", INF, "unreachable", 1 + 8.0, None),
    # TangentBug, R = inf: straight to the tangent vertex, boundary following of zero length at the
    # corner (the next node (6,1) is closer than d_followed), then T: the shortest path
    ("tangentbug", BLOCK, "left", INF, "reached", 2 + 2 * R17, _path((0, 0), (4, 1), (6, 1), (10, 0))),
    ("tangentbug", BLOCK, "auto", INF, "reached", 2 + 2 * R17, _path((0, 0), (4, 1), (6, 1), (10, 0))),
    ("tangentbug", BLOCK, "right", INF, "reached", 2 + 2 * R17, _path((0, 0), (4, -1), (6, -1), (10, 0))),
    ("tangentbug", TALL, "left", INF, "reached", 2 + 2 * R17, _path((0, 0), (4, -1), (6, -1), (10, 0))),
    ("tangentbug", U_TRAP, "left", INF, "reached", 8 + 3 * R2, _path((0, 0), (4, 3), (7, 3), (10, 0))),
    ("tangentbug", U_TRAP, "right", INF, "reached", 8 + 3 * R2, _path((0, 0), (4, -3), (7, -3), (10, 0))),
    ("tangentbug", WALL, "left", INF, "reached", math.sqrt(124.01) + 0.1 + math.sqrt(125.0),
     _path((0, 0), (-10, 4.9), (-10, 5), (0, 10))),
    # R = 2: advance until the face is 2 away, on to the contact (the circle touches the face: no
    # endpoint), follow up to the corner, where the node (6, 1) is closer than d_followed = 6
    ("tangentbug", BLOCK, "left", 2.0, "reached", 7 + R17,
     _path((0, 0), (2, 0), (4, 0), (4, 1), (6, 1), (10, 0))),
    # R = 0: tactile; leave at (6, 1), the first point closer than d_followed with the way free
    ("tangentbug", BLOCK, "left", 0.0, "reached", 7 + R17, _path((0, 0), (4, 0), (4, 1), (6, 1), (10, 0))),
    ("tangentbug", GOAL_IN, "left", INF, "unreachable", math.sqrt(68.0) + 16.0, None),
    ("tangentbug", GOAL_IN, "left", 0.0, "unreachable", 8 + 16.0, None),
    ("tangentbug", START_IN, "auto", INF, "unreachable", 1 + 8.0, None),
    # the baseline and the vertex-jumping Bugs
    ("bug0", BLOCK, "left", None, "reached", 7 + R17, _path((0, 0), (4, 0), (4, 1), (6, 1), (10, 0))),
    ("bug0", GOAL_IN, "left", None, "unreachable", 8 + 16.0, None),
    ("kbug", BLOCK, "left", INF, "reached", 2 + 2 * R17, _path((0, 0), (4, 1), (6, 1), (10, 0))),
    ("kbug", BLOCK, "right", INF, "reached", 2 + 2 * R17, _path((0, 0), (4, -1), (6, -1), (10, 0))),
    ("kbug", U_TRAP, "left", INF, "reached", 8 + 3 * R2, _path((0, 0), (4, 3), (7, 3), (10, 0))),
    ("pointbug", BLOCK, "left", INF, "reached", 2 + 2 * R17, _path((0, 0), (4, 1), (6, 1), (10, 0))),
    ("pointbug", U_TRAP, "right", INF, "reached", 8 + 3 * R2, _path((0, 0), (4, -3), (7, -3), (10, 0))),
]


@pytest.mark.parametrize(("planner", "scene", "direction", "R", "outcome", "length", "path"), HAND,
                         ids=lambda v: getattr(v, "name", v))
def test_exact_paths(planner, scene, direction, R, outcome, length, path):
    kw = {} if R is None else {"max_range": R}
    r = bugnav.run(scene, planner, direction, **kw)
    assert r.outcome == outcome, r.reason
    assert r.path_length == pytest.approx(length, rel=1e-9, abs=0)
    if path is not None:
        assert len(r.path) == len(path) and all(near(p, q) for p, q in zip(r.path, path, strict=True)), r.path
    assert r.path_length == pytest.approx(polyline_length(r.path), rel=1e-12)


@pytest.mark.parametrize(("planner", "R", "why"), [
    ("bug0", None, "loop detected"),  # leaves at the reflex corner, hits the wall again right there
    ("kbug", 2.0, "loop detected"),
    ("pointbug", 2.0, "no unvisited sudden point"),
])
def test_heuristics_end_failed_in_the_u_trap(planner, R, why):
    kw = {} if R is None else {"max_range": R}
    for direction in ("left", "right"):
        r = bugnav.run(U_TRAP, planner, direction, **kw)
        assert r.outcome == "failed" and why in r.reason, r.reason
        assert not path_enters_obstacle(U_TRAP, r.path, 1e-7)


def test_registry_specs():
    reg = default_registry()
    for name, complete in [("bug0", False), ("distbug", True), ("tangentbug", True), ("kbug", False),
                           ("pointbug", False)]:
        spec = reg.get(name)
        assert spec.complete is complete
        assert spec.paper and spec.sensors and spec.description
    assert reg.get("distbug").parameters()["max_range"] == INF
    assert reg.get("tangentbug").parameters() == {"direction": "auto", "max_range": INF}
    with pytest.raises(ValueError, match="range sensor"):
        bugnav.run(BLOCK, "distbug", max_range=0.0)
    with pytest.raises(ValueError):
        bugnav.run(BLOCK, "tangentbug", "sideways")


def local_minima(ring, T) -> int:
    """Local minima of d(., T) along a closed polygonal ring: feet of T inside edges, and vertices
    that are closer than the boundary on both sides."""
    ring = [p for i, p in enumerate(ring) if tuple(p) != tuple(ring[i - 1])]  # a repeated vertex is no edge
    n = len(ring)
    count = 0
    for k in range(n):
        a, b = ring[k], ring[(k + 1) % n]
        ux, uy = b[0] - a[0], b[1] - a[1]
        L2 = ux * ux + uy * uy
        s = ((T[0] - a[0]) * ux + (T[1] - a[1]) * uy) / L2
        if 1e-12 < s < 1 - 1e-12:
            count += 1
        # vertex b: d decreases arriving along (a, b) and increases leaving along (b, c)
        c = ring[(k + 2) % n]
        arriving = (T[0] - b[0]) * (a[0] - b[0]) + (T[1] - b[1]) * (a[1] - b[1]) <= 0.0
        leaving = (T[0] - b[0]) * (c[0] - b[0]) + (T[1] - b[1]) * (c[1] - b[1]) <= 0.0
        if arriving and leaving:
            count += 1
    return count


def tangentbug_bound(scene: Scene) -> float:
    """D + sum (1 + m_i) p_i over the obstacles meeting the disc of radius D about T."""
    T = ShPoint(scene.goal)
    total = scene.D
    for obs, poly in zip(scene.obstacles, scene_polygons(scene), strict=True):
        if shapely.distance(T, poly) <= scene.D + 1e-9:
            m = sum(local_minima(ring, scene.goal) for ring in obs.rings)
            total += (1 + m) * poly.length
    return total


def test_local_minima_count():
    # the feet of T on the back face and on the front face (where d along that face is least)
    assert local_minima([(4, -1), (6, -1), (6, 1), (4, 1)], (10, 0)) == 2
    assert local_minima([(4, 0), (5, 1), (6, 0), (5, -1)], (10, 0)) == 1  # the vertex (6, 0)
    u = U_TRAP.obstacles[0].shell
    assert local_minima(u, (10, 0)) == 2  # the back face and the bottom of the cavity
    assert tangentbug_bound(BLOCK) == pytest.approx(10 + 3 * 8)


def check_complete(scene, planner, direction, R, truth):
    r = bugnav.run(scene, planner, direction, validate=False, max_range=R)
    assert r.outcome in ("reached", "unreachable"), (planner, direction, R, r.reason)
    assert (r.outcome == "reached") == truth, (planner, direction, R, r.outcome, r.reason)
    assert r.path[0] == scene.start
    if r.outcome == "reached":
        assert r.path[-1] == scene.goal
        assert r.path_length >= r.D - 1e-9
    assert r.path_length == pytest.approx(polyline_length(r.path), rel=1e-12)
    assert not path_enters_obstacle(scene, r.path, 1e-7), (planner, direction, R)
    return r


def _check_all_complete(scene):
    truth = bugnav.reachable(scene)
    bound = tangentbug_bound(scene)
    from bugnav.planners.bounds import tangentbug_bound as library_bound
    from bugnav.world.metrics import scene_metrics

    assert library_bound(scene_metrics(scene)) == pytest.approx(bound, rel=1e-12)  # two independent counts
    for planner, direction, R in COMPLETE_CASES:
        r = check_complete(scene, planner, direction, R, truth)
        if planner == "tangentbug" and R > 0:
            assert r.path_length <= bound * (1 + 1e-9), (direction, R, r.path_length, bound)
        if planner == "tangentbug" and R == 0:  # tactile: Alg2, with Alg2's bound (tactile_tangentbug_bound)
            assert r.bound == pytest.approx(tactile_tangentbug_bound(scene, r), rel=1e-12)
            assert r.path_length <= r.bound * (1 + 1e-9), (direction, R, r.path_length, r.bound)


def tactile_tangentbug_bound(scene: Scene, r) -> float:
    """Alg2's D + Σh_i·p_i, counted here: h_i the run's hit points nearest obstacle i (shapely)."""
    polys = scene_polygons(scene)
    hits = [0] * len(polys)
    for h in r.hit_points:
        hits[min(range(len(polys)), key=lambda i: polys[i].distance(ShPoint(h)))] += 1
    return scene.D + sum(k * p.length for k, p in zip(hits, polys, strict=True))


# A room whose door is a slit 1e-6 wide, S inside, T outside (tests/adversarial.py, kind "gap"): the
# ray toward T from the slit's inner corner meets the slit's far face 0.0085 in. Tactile TangentBug
# without Alg2's rule (c) walked round the room and left 2e-5 further in, thousands of times, and
# ended at the safety cap (length 694 against its bound 503).
SLIT_ROOM = Scene((8.49977278692326, 0.700448703967385), (0.0, 0.0), [[
    (5.865586472130326, -8.09020765463706), (5.865586472130326, 0.32839864922906165),
    (6.311171933492181, 0.32839864922906165), (6.311171933492181, -7.644622193275206),
    (10.49977278692326, -7.644622193275206), (10.49977278692326, 7.644622193275206),
    (6.311171933492181, 7.644622193275206), (6.311171933492181, 0.3283996492290617),
    (5.865586472130326, 0.3283996492290617), (5.865586472130326, 8.09020765463706),
    (10.945358248285116, 8.09020765463706), (10.945358248285116, -8.09020765463706)]], name="slit_room")


@pytest.mark.parametrize("direction", ["auto", "left", "right"])
@pytest.mark.parametrize("R", [0.0, 1e-12])
def test_tactile_tangentbug_through_a_slit_door(direction, R):
    """R = 0 (and R below the length tolerance) is Alg2: rule (c) turns the robot back at L_1."""
    from bugnav.world.validate import validate_scene

    validate_scene(SLIT_ROOM)
    for sc in (SLIT_ROOM, mirrored(SLIT_ROOM), shifted_scaled(SLIT_ROOM, 1e3, (1e6, -1e6))):
        r = bugnav.run(sc, "tangentbug", direction, max_range=R)
        a = bugnav.run(sc, "alg2", "right" if direction == "right" else "left")
        assert r.outcome == "reached", r.reason
        assert r.path == a.path and r.bound == a.bound  # the same run as Alg2's
        assert r.path_length <= r.bound
        assert not path_enters_obstacle(sc, r.path, 1e-7 * sc.D)
    assert bugnav.run(SLIT_ROOM, "tangentbug", direction, max_range=2.0).bound > 500  # R > 0: TangentBug's


def mirrored(sc: Scene) -> Scene:
    from bugnav.world.scene import Obstacle

    return Scene((-sc.start[0], sc.start[1]), (-sc.goal[0], sc.goal[1]),
                 [Obstacle.of([(-x, y) for x, y in o.shell], [[(-x, y) for x, y in h] for h in o.holes])
                  for o in sc.obstacles], name=sc.name + "-mirror")


def shifted_scaled(sc: Scene, k: float, off) -> Scene:
    from bugnav.world.scene import Obstacle

    def f(p):
        return (p[0] * k + off[0], p[1] * k + off[1])

    return Scene(f(sc.start), f(sc.goal), [Obstacle.of([f(p) for p in o.shell], [[f(p) for p in h] for h in o.holes])
                                           for o in sc.obstacles], name=sc.name + "-far")


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenes())
def test_complete_range_planners_on_random_scenes(scene):
    _check_all_complete(scene)


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenes(enclose_probability=1.0))
def test_complete_range_planners_when_start_or_goal_is_walled_in(scene):
    _check_all_complete(scene)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(hard_scenes())
def test_complete_range_planners_on_bending_walls(scene):
    _check_all_complete(scene)


# found by this test (unseeded) before PointBug's progress rule needed a real gain: T sealed in a
# square room, PointBug (right, R = 2) ran to the safety cap gaining ever less each cycle
_SEALED_T = Scene(
    (2.4115556471357835, 1.380612998503985), (18.243805503572524, 13.624061330457591),
    [Obstacle.of(((16.513267628411516, 11.893523455296583), (19.974343378733533, 11.893523455296583),
               (19.974343378733533, 15.3545992056186), (16.513267628411516, 15.3545992056186)),
              (((17.48120300040523, 12.861458827290297), (19.006408006739818, 12.861458827290297),
                (19.006408006739818, 14.386663833624885), (17.48120300040523, 14.386663833624885)),)),
     Obstacle.of(((19.055747, 18.479112), (20.016072, 19.364388), (17.354705, 20.91323), (17.373206, 18.935681),
               (15.53387, 17.026083), (19.237219, 17.249818)))])


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenes(enclose_probability=0.2))
@example(_SEALED_T)
def test_heuristic_planners_end_with_a_sound_verdict_or_a_reason(scene):
    truth = bugnav.reachable(scene)
    for planner, direction, R in HEURISTIC_CASES:
        kw = {} if R is None else {"max_range": R}
        r = bugnav.run(scene, planner, direction, validate=False, **kw)
        assert "safety cap" not in r.reason, (planner, direction, R, r.reason)
        if r.outcome == "reached":
            assert truth and r.path[-1] == scene.goal
        elif r.outcome == "unreachable":
            assert not truth, (planner, direction, R, r.reason)
        else:
            assert r.outcome == "failed" and r.reason, (planner, direction, R)
        assert not path_enters_obstacle(scene, r.path, 1e-7), (planner, direction, R)


COMPLETE_POINT = COMPLETE_POINT_PLANNERS


def check_adversarial_run(scene, planner, direction, truth):
    """check_run with tolerances that follow the scene's scale and its distance from the origin."""
    pts = scene.points()
    far = max(abs(v) for p in pts for v in p)
    extent = math.dist(*(min(pts), max(pts))) if len(pts) > 1 else 1.0
    extent = max(math.hypot(max(p[0] for p in pts) - min(p[0] for p in pts),
                            max(p[1] for p in pts) - min(p[1] for p in pts)), extent)
    r = bugnav.run(scene, planner, direction, validate=False)
    assert r.outcome in ("reached", "unreachable"), (planner, direction, r.reason)
    assert (r.outcome == "reached") == truth, (planner, direction, r.outcome, r.reason)
    if r.outcome == "reached":
        assert r.path[-1] == scene.goal
    if r.bound is not None:
        assert r.path_length <= r.bound * (1 + 1e-9) + 1e4 * 2.2e-16 * far, (planner, direction, r.path_length,
                                                                             r.bound)
    depth = max(1e-7 * extent, 1e4 * 2.2e-16 * far)
    assert not path_enters_obstacle(scene, r.path, depth), (planner, direction)


def _check_valid_scene_all_complete(scene) -> bool:
    """A drawn scene that validates: every complete point planner, both local directions, holds the
    verdict, a free path and its bound (check_adversarial_run). Returns the ground truth."""
    from bugnav.world.validate import validate_scene

    assume(scene is not None)
    try:
        validate_scene(scene)
    except bugnav.SceneError:
        assume(False)
    truth = bugnav.reachable(scene)
    for planner in COMPLETE_POINT:
        for direction in ("left", "right"):
            check_adversarial_run(scene, planner, direction, truth)
    return truth


@settings(max_examples=150, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(adversarial_scenes())
def test_complete_point_planners_on_adversarial_scenes(scene):
    """Hooks and pockets by S or T, S or T in small holes, combs, zigzags, cups; mirrored, rotated,
    scaled and shifted (tests/adversarial.py): every complete point planner of the registry, both
    local directions, holds the verdict, a free path and its bound."""
    _check_valid_scene_all_complete(scene)


def _extent(scene) -> float:
    pts = scene.points()
    return math.hypot(max(p[0] for p in pts) - min(p[0] for p in pts), max(p[1] for p in pts) - min(p[1] for p in pts))


@settings(max_examples=80, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(degenerate_scenes())
def test_every_point_planner_on_degenerate_scenes(scene):
    """Spirals with S or T inside (or sealed), box edges lying on the M-line, vertices exactly on it
    (diamonds, chevrons, stars), serpentines crossed many times, slits 1e-2 to 1e-8 of the scene wide,
    integer grids (M-lines along edges and through vertices), rooms whose hit point is met again from
    inside; exact quarter turns and mirrors, scaled, shifted to 1e6 (tests/adversarial.py). Every
    complete planner, both directions, with R = inf, a tenth of the scene and (TangentBug) 0: the
    verdict, a free path, its bound; every heuristic one: a sound verdict or a reason, never the cap."""
    truth = _check_valid_scene_all_complete(scene)
    R = 0.1 * _extent(scene)
    for planner, direction, r0 in COMPLETE_CASES + HEURISTIC_CASES:
        if r0 is None or math.isinf(r0):
            continue  # R = inf, and the tactile planners: above
        kw = {"max_range": R if r0 > 0 else 0.0}
        r = bugnav.run(scene, planner, direction, validate=False, **kw)
        assert "safety cap" not in r.reason, (planner, direction, kw, r.reason)
        if (planner, direction, r0) in COMPLETE_CASES:
            assert (r.outcome == "reached") == truth, (planner, direction, kw, r.outcome, r.reason)
            if r.bound is not None:
                far = max(abs(v) for p in scene.points() for v in p)
                assert r.path_length <= r.bound * (1 + 1e-9) + 1e4 * 2.2e-16 * far, (planner, kw, r.path_length)
        else:
            assert r.outcome != "reached" or truth
            assert r.outcome != "unreachable" or not truth, (planner, direction, kw, r.reason)
    for planner, direction, r0 in HEURISTIC_CASES:
        if r0 is None or math.isinf(r0):
            r = bugnav.run(scene, planner, direction, validate=False)
            assert "safety cap" not in r.reason, (planner, direction, r.reason)
            assert r.outcome != "reached" or truth
            assert r.outcome != "unreachable" or not truth, (planner, direction, r.reason)
