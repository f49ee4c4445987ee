"""bugnav.planners.vehicle.following: boundary following, loop check."""

from __future__ import annotations

import math

import numpy as np

from bugnav.planners.vehicle.following import LoopCheck, RepeatWatch, lap_consistent, throat_normal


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


def _turned(p, a, shift):
    c, s = math.cos(a), math.sin(a)
    return (c * p[0] - s * p[1] + shift[0], s * p[0] + c * p[1] + shift[1])


def test_a_throat_on_the_robots_line_is_driven_the_way_the_robot_travels():
    """A 0.75 m corridor, its cross-section p q beside the robot (on the throat's line): the normal is
    the way the robot travels along the followed wall - whatever orientation a throat remembered from
    an earlier step had (it made the robot in bug2_worst turn to and fro on the spot until it
    stalled). Wall on the right (side -1) travelling +x; the same mirrored (wall on the left), and
    every copy turned and shifted."""
    for a, shift in ((0.0, (0.0, 0.0)), (1.0, (3.0, -2.0)), (-2.5, (-40.0, 7.0)), (math.pi / 2, (0.0, 0.0))):
        def f(p, a=a, shift=shift):
            return _turned(p, a, shift)

        fwd = (math.cos(a), math.sin(a))
        back = (-fwd[0], -fwd[1])
        for side, p, q in ((-1, (0.0, -0.375), (0.0, 0.375)), (1, (0.0, 0.375), (0.0, -0.375))):
            for x in ((0.0, 0.0), (0.02, 0.1), (-0.03, -0.1)):  # on the line, within r / 2 of it
                m = f((0.0, 0.0))
                n = throat_normal(f(p), f(q), f(x), side, (m[0], m[1], back[0], back[1]), 0.3, 0.125)
                assert math.isclose(n[0], fwd[0], abs_tol=1e-12) and math.isclose(n[1], fwd[1], abs_tol=1e-12)
                n = throat_normal(f(p), f(q), f(x), side, None, 0.3, 0.125)
                assert math.isclose(n[0], fwd[0], abs_tol=1e-12) and math.isclose(n[1], fwd[1], abs_tol=1e-12)


def test_a_throat_ahead_is_driven_away_from_the_robot_and_keeps_its_orientation():
    """A 0.6 m gap in line with the followed wall (p its end at the origin, q at (0.6, 0)), the robot
    0.4 m below: the normal points up, away from the robot's side; a remembered throat (middle within
    0.3 m) keeps its own orientation; one farther away does not count."""
    p, q, x = (0.0, 0.0), (0.6, 0.0), (-0.5, -0.4)
    assert throat_normal(p, q, x, 1, None, 0.3, 0.125) == (0.0, 1.0)
    assert throat_normal(q, p, x, -1, None, 0.3, 0.125) == (-0.0, 1.0)
    assert throat_normal(p, q, x, 1, (0.35, 0.05, 0.0, -1.0), 0.3, 0.125) == (-0.0, -1.0)
    assert throat_normal(p, q, x, 1, (1.0, 0.05, 0.0, -1.0), 0.3, 0.125) == (0.0, 1.0)


def test_repeat_watch_ends_only_decisions_that_repeat_without_progress():
    """Hand-made hits: the same place (within 0.3 m) and side after >= 2 m driven, no more than 5 cm
    closer to T since: a repeat. Another side, a short lap, or progress toward T: none."""
    T = (10.0, 0.0)
    w = RepeatWatch()
    w.update((0.0, 0.0), T, 0.0)
    assert w.hit((0.0, 0.0), -1) is None  # H_1, d = 10
    w.update((0.1, 0.0), T, 1.0)
    assert w.hit((0.1, 0.0), -1) is None  # 1 m since: too short for a lap (recorded as H_2)
    w.update((0.0, 3.0), T, 5.0)  # a lap round something, never closer than 9.9
    assert w.hit((0.2, 0.1), 1) is None  # the other side: another decision (H_3)
    why = w.hit((0.2, 0.1), -1)
    # not H_1: the robot has come 0.1 m closer to T since (10 -> 9.9); H_2, 4 m back, with none since
    assert why is not None and why.startswith("hit point H_4 repeats H_2 (0.10, 0.00)")
    assert "4.0 m before" in why

    w = RepeatWatch()
    w.update((0.0, 0.0), T, 0.0)
    assert w.hit((0.0, 0.0), -1) is None
    w.update((9.0, 0.5), T, 20.0)  # came within 1.1 of T on the way round: progress
    w.update((0.0, 0.1), T, 30.0)
    assert w.hit((0.0, 0.1), -1) is None  # progress since H_1: no loop proved
    w.update((0.0, 0.0), T, 50.0)
    assert w.hit((0.05, 0.0), -1) is not None  # but none since H_2: a repeat of H_2


def _square_lap(cx, cy, h, clockwise, n=40):
    """A closed lap of n points round the square of half-side h about (cx, cy)."""
    corners = [(cx - h, cy - h), (cx + h, cy - h), (cx + h, cy + h), (cx - h, cy + h)]
    if clockwise:
        corners = corners[::-1]
    pts = []
    for k in range(4):
        (x0, y0), (x1, y1) = corners[k], corners[(k + 1) % 4]
        pts += [(x0 + (x1 - x0) * t / 10, y0 + (y1 - y0) * t / 10) for t in range(10)]
    return pts[:n]


def _transform(pts, angle, scale, dx, dy, mirror):
    c, s = math.cos(angle), math.sin(angle)
    out = []
    for x, y in pts:
        if mirror:
            x = -x
        out.append((scale * (c * x - s * y) + dx, scale * (s * x + c * y) + dy))
    return out


def test_a_lap_agrees_with_unreachable_only_when_it_blocks_the_way():
    """Wall on the right (side -1): a clockwise lap went round an obstacle's outside - T must be inside
    it (T walled in); a counter-clockwise lap went round a room's inside - T must be outside it. The
    mirror image swaps the turn and the side. Checked on turned, scaled, shifted and mirrored copies."""
    for angle, scale, dx, dy in [(0.0, 1.0, 0.0, 0.0), (0.7, 3.0, 5.0, -2.0), (2.9, 0.01, -7.0, 9.0)]:
        for mirror in (False, True):
            side = 1 if mirror else -1  # a mirror image walks with the wall on the other side
            for clockwise, t_inside, ok in [(True, True, True), (True, False, False),
                                            (False, False, True), (False, True, False)]:
                lap = _transform(_square_lap(0.0, 0.0, 1.0, clockwise), angle, scale, dx, dy, mirror)
                t = _transform([(0.3, -0.2) if t_inside else (3.0, 0.4)], angle, scale, dx, dy, mirror)[0]
                assert lap_consistent(lap, side, t) is ok, (angle, mirror, clockwise, t_inside)


def test_a_lap_too_short_to_tell_does_not_block_the_verdict():
    assert lap_consistent([(0.0, 0.0), (1.0, 0.0)], -1, (5.0, 5.0))
    assert lap_consistent([(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)], -1, (5.0, 5.0))  # no area


def test_loop_check_keeps_the_lap_it_watches():
    lc = LoopCheck((0.0, 0.0), 0.25)
    for k in range(5):
        lc.update((0.1 * k, 0.0, 0.0))
    assert lc.trace == [(0.0, 0.0)] + [(0.1 * k, 0.0) for k in range(5)]
