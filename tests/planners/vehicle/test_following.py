"""bugnav.planners.vehicle.following: boundary following, loop check."""

from __future__ import annotations

import math

import numpy as np

from bugnav.planners.vehicle.following import LoopCheck


def test_loop_check_ignores_the_opposite_wall_of_a_corridor():
    lc = LoopCheck((0.0, 0.0), 0.25)
    for x in np.linspace(0.0, 2.0, 21):  # away along +x
        assert not lc.update((x, 0.0, 0.0))
    assert not lc.update((0.1, 0.2, math.pi))  # back along the other side, opposite heading
    assert lc.update((0.1, 0.05, 0.1))  # same heading: a closed loop


def test_loop_check_wants_the_same_wall_back_at_h():
    """H_i is a point of the boundary: coming back near H_i while following another part of it (the
    other side of a gap at H_i's mouth, 0.7 m from the wall point followed at H_i) is not a lap."""
    lc = LoopCheck((0.0, 0.0), 0.25)
    wall = (0.4, 0.0)
    assert not lc.update((0.0, 0.0, math.pi / 2), wall)
    for y in np.linspace(0.0, 2.0, 21):
        assert not lc.update((0.0, y, math.pi / 2), (0.4, y))
    assert not lc.update((0.0, 0.1, math.pi / 2), (0.4, 0.8))  # another wall point: no loop
    assert lc.update((0.0, 0.1, math.pi / 2), (0.42, 0.05))  # the same wall: a loop
