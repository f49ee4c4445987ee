"""bugnav.sim.point: the point robot's run loop: a built planner on a scene -> Result; the safety caps."""

from __future__ import annotations

import pytest

from bugnav.planners.registry import default_registry
from bugnav.sim.point import safety_caps, simulate_point
from bugnav.world.metrics import scene_metrics
from bugnav.world.world import World
from tests.hand_scenes import BLOCK


class Pacer:
    """A broken planner: walks S <-> T for ever (until the safety cap stops it)."""

    direction = "left"

    def run(self, robot):
        while True:
            robot.move_toward((0.0, 0.0))
            robot.move_toward((0.0, 5.0))


def test_safety_caps_by_hand():
    # the block's perimeter is 8, the M-line crosses it twice: 4 (10 + 2 x 8) + 1; 50 (4 + 8) (1 + 2) pieces
    assert safety_caps(World(BLOCK), scene_metrics(BLOCK)) == (105.0, 1800)


def test_the_loop_records_the_run():
    spec = default_registry().get("bug2")
    r = simulate_point(BLOCK, spec, spec.build(), {"direction": "left"})
    assert (r.planner, r.scene, r.outcome, r.path_length) == ("bug2", "block", "reached", 12.0)
    assert r.hit_points == [(4.0, 0.0)] and r.leave_points == [(6.0, 0.0)]
    assert [e.kind for e in r.events] == ["hit", "leave"] and r.direction == "left"
    assert r.bound == pytest.approx(18.0) and r.D == 10.0


def test_a_capped_run_fails_with_the_reason():
    spec = default_registry().get("bug2")
    r = simulate_point(BLOCK, spec, Pacer(), {})
    assert r.outcome == "failed" and r.reason.startswith("safety cap: path length")
    assert 105.0 < r.path_length <= 105.0 + 5.0


def test_hits_are_counted_on_the_first_nearest_obstacle():
    """hits_per_obstacle: each hit point on the obstacle nearest to it (the first of equally near ones,
    as min() over the obstacles in order), for a Scene and for its PreparedScene alike."""
    import shapely

    from bugnav.sim.point import hits_per_obstacle
    from bugnav.sim.prepared import prepare
    from bugnav.types import Event
    from bugnav.world.scene import Obstacle, Scene

    sq = lambda x, y: Obstacle.of([(x, y), (x + 1, y), (x + 1, y + 1), (x, y + 1)])  # noqa: E731
    scene = Scene((0.0, 0.0), (20.0, 0.0), [sq(2, -0.5), sq(4, -0.5), sq(6, -0.5)])
    pts = [(3.0, 0.0), (3.5, 0.0), (4.0, 0.2), (6.5, 0.5), (7.0, 3.0), (5.5, 0.0), (5.0, 0.0)]
    events = [Event("hit", p, 0, "") for p in pts] + [Event("leave", (0.0, 9.0), 0, "")]
    polys = [shapely.Polygon(o.shell) for o in scene.obstacles]
    want = [0, 0, 0]
    for p in pts:
        want[min(range(3), key=lambda i, p=p: polys[i].distance(shapely.Point(p)))] += 1
    assert hits_per_obstacle(scene, events) == hits_per_obstacle(prepare(scene), events) == tuple(want)
    assert want == [2, 3, 2]  # (3.5, 0) is 0.5 from the first two: the first; (5.5, 0) likewise
    assert hits_per_obstacle(Scene((0.0, 0.0), (1.0, 0.0)), events) == ()
