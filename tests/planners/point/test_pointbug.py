"""bugnav.planners.point.pointbug."""

from __future__ import annotations

import math

import pytest

import bugnav
from tests.adversarial import adversarial_scene
from tests.strategies import random_scene


def test_pointbug_does_not_hang_where_an_obstacle_is_exactly_at_range():
    """Regression: PointBug (R = 2) converged onto a point from which the next obstacle on the ray
    toward T lay exactly R away; advancing then moved nothing, and the run spun for ever."""
    scene = random_scene(219, enclose="goal")
    r = bugnav.run(scene, "pointbug", "right", validate=False, max_range=2.0)
    assert r.outcome == "failed" and "sudden point" in r.reason


CUP_U = [0.27369502632327725, 0.07051450593066766, 0.8534490052249033, 0.5973765813714473, 0.5780423862004199,
         0.5868013067081527, 0.76068347874877, 0.8712945498605572, 0.7255097408168926, 0.7841690123210329,
         0.21728433407619863, 0.3018679701586403]
HOOK_U = [0.26720483466680145, 0.08519619548134882, 0.0629175876349315, 0.9421661572572092, 0.3330515974953665,
          0.4293361826143115, 0.06870461254071047, 0.4052583403978358, 0.48669111020038214, 0.12337502719508586,
          0.12235649093413425, 0.6145555052588687]


@pytest.mark.parametrize("kind, u, where", [("cup", CUP_U, 0), ("hook", HOOK_U, 1)])
@pytest.mark.parametrize("scale, shift, angle", [(1.0, (0.0, 0.0), 0.0), (1e3, (1e6, -1e6), math.pi / 2),
                                                 (1e-3, (13.0, -7.0), 1.0)])
def test_pointbug_ends_before_the_safety_cap_in_a_limit_cycle(kind, u, where, scale, shift, angle):
    """Regression (adversarial review): with a finite range (a tenth of the scene) PointBug jumped
    between range-circle sudden points on the two sides of a cup round S; each cycle of 4 jumps (4.7 m)
    set a new least distance to T by ever less (0.09 mm, 0.19 mm, 0.12 mm, ... 4e-8), so "no progress"
    never came and the run ended at the safety cap. A new least distance now counts only when it is
    at least 1e-3 of the path walked since the last one."""
    sc = adversarial_scene(kind, u, where=where, mirror=True, angle=angle, scale=scale, shift=shift)
    pts = sc.points()
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    R = 0.1 * math.hypot(max(xs) - min(xs), max(ys) - min(ys))
    truth = bugnav.reachable(sc)
    for direction in ("left", "right"):
        r = bugnav.run(sc, "pointbug", direction, max_range=R)
        assert "safety cap" not in r.reason, (direction, r.reason)
        assert r.outcome in ("reached", "failed") and (r.outcome != "reached" or truth), (direction, r.outcome)
