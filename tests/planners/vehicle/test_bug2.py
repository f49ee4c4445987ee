"""bugnav.planners.vehicle.bug2."""

from __future__ import annotations

import math

from bugnav.sim.run import run
from tests.hand_scenes import box_scene


def test_bug2_leaves_on_the_m_line_closer_to_the_goal():
    scene = box_scene()
    r = run(scene, planner="bug2-vehicle", direction="right")
    assert r.outcome == "reached"
    (H,), (L,) = r.hit_points, r.leave_points
    assert abs(H[1]) < 1e-6  # on the M-line (y = 0), before the box
    assert abs(L[1]) < 0.1 and L[0] > 3.5  # back on the M-line behind the box
    assert math.dist(L, scene.goal) < math.dist(H, scene.goal)
    assert min(p[1] for p in r.path) < -1.0  # direction right: around the lower side


def test_bug2_keeps_to_the_block_it_hit_in_environment_1():
    """mbug_env1: Bug2 hits the lower-left block 1 m from the room's wall. Its wall follower used to
    overshoot the block's corner, take the room's wall (then the nearest return) for the wall and go
    round the room until the loop rule ended the run (106 m). Following the block it hit, it reaches T
    on a Bug2 path (the exact point Bug2: 30.65 m), on every seed tried and on the copy mirrored in
    the diagonal y = x (with the mirrored local direction: the same run)."""
    from bugnav.scenes.library import load_builtin

    sc = load_builtin("mbug_env1")
    swap = sc.replace(start=sc.start[::-1], goal=sc.goal[::-1], name="mbug_env1-transposed",
                      obstacles=tuple(type(o).of([p[::-1] for p in o.shell], [[p[::-1] for p in h] for h in o.holes])
                                      if o.holes else type(o).of([p[::-1] for p in o.shell]) for o in sc.obstacles))
    for scene, direction in ((sc, "left"), (swap, "right")):
        for seed in (0, 1):
            r = run(scene, planner="bug2-vehicle", direction=direction, seed=seed)
            assert r.outcome == "reached", (scene.name, seed, r.reason)
            assert r.path_length < 40.0, (scene.name, seed, r.path_length)
            assert len(r.hit_points) >= 2  # it left the first block on the M-line and hit the next


def test_bug2_does_not_claim_unreachable_after_a_lap_round_the_wrong_obstacle():
    """vehicle-convex-s0-067 (the disk reaches T): Bug2 (left) leaves between two blocks, meets the
    other at once, and its tracker follows the block it had just left, back to H_i. That lap goes
    round an obstacle from outside without enclosing T, so it proves nothing: the run ends `failed`
    ("loop"), never `unreachable` (it said `unreachable` before the lap check)."""
    import numpy as np

    from bugnav.scenes.vehicle_families import disk_reaches, draw

    sc = draw("convex", np.random.default_rng([0, 67]), "vehicle-convex-s0-067")
    assert disk_reaches(sc, 0.25)
    for d in ("left", "right"):
        r = run(sc, "bug2-vehicle", seed=67, direction=d)
        assert r.outcome != "unreachable", (d, r.reason)
