"""bugnav.planners.vehicle.distbug."""

from __future__ import annotations

import math

from bugnav.scenes.library import load_builtin
from bugnav.sim.run import run
from bugnav.world.scene import Obstacle, Scene
from tests.hand_scenes import box_scene


def test_distbug_leaves_as_soon_as_the_goal_is_in_free_reach():
    r = run(box_scene(), planner="distbug-vehicle")
    assert r.outcome == "reached"
    notes = [e.note for e in r.events if e.kind == "leave"]
    assert notes and ("d(x,T) - F" in notes[0])
    # it leaves before getting back onto the M-line behind the box (which Bug2 would wait for)
    assert r.leave_points[0][0] < 4.0


def _mirrored(sc: Scene) -> Scene:
    def f(p):
        return (-p[0], p[1])

    obs = [Obstacle.of([f(p) for p in o.shell], [[f(p) for p in h] for h in o.holes]) for o in sc.obstacles]
    return Scene(f(sc.start), f(sc.goal), obs, name=sc.name + "-mirror")


def test_distbug_reverses_at_an_earlier_hit_point_and_reaches_the_spiral_centre():
    """Rule (r), as the point DistBug: in the spiral (direction right) the lap from H_2 goes round the
    outside, over H_1; without the reversal each such lap (75 m) brought the next hit point only
    0.4 m closer and the run went to the time limit (742 m; 2147 m to reach T with no limit). It now
    reverses once, at H_1, and reaches T - the point DistBug's events (hit, leave, hit, reverse at
    H_1, leave) and length (150.4 m) within 10 %. The mirrored spiral with direction left: the same."""
    point = run("spiral", planner="distbug", direction="right")
    assert [e.kind for e in point.events] == ["hit", "leave", "hit", "reverse", "leave"]
    spiral = load_builtin("spiral")
    for sc, direction in ((spiral, "right"), (_mirrored(spiral), "left")):
        r = run(sc, planner="distbug-vehicle", direction=direction, seed=0)
        assert r.outcome == "reached", (direction, r.reason)
        assert [e.kind for e in r.events] == ["hit", "leave", "hit", "reverse", "leave"]
        rev = r.events[3]
        assert "met H_1" in rev.note and math.dist(rev.point, r.hit_points[0]) < 0.25
        assert r.path_length < 1.1 * point.path_length


def test_distbug_without_rule_r_never_reverses():
    r = run("spiral", planner="distbug-vehicle", direction="right", seed=0, reverse=False, time_limit=120)
    assert not [e for e in r.events if e.kind == "reverse"] and r.outcome == "timeout"


def test_distbug_has_no_repeat_rule_and_reaches_where_it_would_have_ended():
    """DistBug's state at a hit also holds its earlier hit and leave points (rule (r)): a hit at an
    earlier one's place can lead elsewhere. With the vehicle Bugs' repeated-decision rule it ended
    ``vehicle-convex-s0-018`` "loop" (H_3 at H_1); without it, it reaches T."""
    from bugnav.planners.vehicle.distbug import DistBugVehicle
    from bugnav.planners.vehicle.following import FollowingBug
    from bugnav.scenes.vehicle_families import family

    assert FollowingBug.repeat_rule and not DistBugVehicle.repeat_rule
    r = run(family("convex", 0, 19)[18], planner="distbug-vehicle", seed=18)
    assert r.outcome == "reached", r.reason
