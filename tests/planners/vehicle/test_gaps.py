"""bugnav.planners.vehicle.gaps: the shared gap rule, and no ``unreachable`` past a gap the disk fits."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, Polygon, box

import bugnav
from bugnav.planners.vehicle.gaps import GAP_MARGIN, GAP_NOISE, closed_gap, fit_gap
from bugnav.sim.run import run

R = 0.25  # the default vehicle's radius


def test_the_gap_rule_is_the_one_mbug_and_the_bugs_use():
    from bugnav.planners.vehicle.bug2 import Bug2Vehicle
    from bugnav.planners.vehicle.mbug import MBug
    from bugnav.planners.vehicle.planner import VehicleInfo

    assert closed_gap(R) == 2.0 * (R + 0.05) == pytest.approx(0.60)
    assert GAP_MARGIN == 0.05 and GAP_NOISE == 0.02
    info = VehicleInfo()
    for p in (MBug(), Bug2Vehicle()):
        p.reset(info)
        assert p.gap == 2.0 * (info.radius + 0.05)  # bit for bit M-Bug's former rule
    m = MBug(gap_margin=0.1)
    m.reset(info)
    assert m.gap == 2.0 * (info.radius + 0.1)


def _scan(width: float, dist: float, n: int = 360, noise: float = 0.0, seed: int = 0, rot: float = 0.0):
    """The returns of a 360-beam scan from the origin (sensor range 10 m) of a wall at x = ``dist``
    (y from -3 to 3) with a gap of ``width`` from y = 0.1, rotated by ``rot`` (shapely ray casting)."""
    wall = shapely.union(box(dist, -3, dist + 0.2, 0.1), box(dist, 0.1 + width, dist + 0.2, 3))
    wall = shapely.affinity.rotate(wall, rot, origin=(0, 0), use_radians=True)
    rng = np.random.default_rng(seed)
    ang = np.linspace(-math.pi, math.pi, n, endpoint=False)
    ranges = np.full(n, np.inf)
    for k, a in enumerate(ang):
        ray = LineString([(0, 0), (10 * math.cos(a), 10 * math.sin(a))])
        hit = ray.intersection(wall)
        if not hit.is_empty:
            ranges[k] = shapely.Point(0, 0).distance(hit) + noise * rng.standard_normal()
    hit = np.isfinite(ranges)
    r = np.where(hit, ranges, 10.0)
    return np.cos(ang) * r, np.sin(ang) * r, hit, r


@pytest.mark.parametrize("rot", [0.0, 0.7, -2.0, math.pi])
def test_fit_gap_measures_the_gap_the_disk_fits_and_only_that(rot):
    follow = 2 * (R + 0.15)
    for width in (0.55, 0.62, 0.7):
        px, py, hit, r = _scan(width, 0.6, rot=rot)
        w = fit_gap(px, py, hit, r, True, 0.0, 0.0, R, follow, 1.4)
        # never below the gap (the two sides' returns are never closer than the sides), and within
        # the spacing of the returns at its corners (1 degree beams, seen obliquely: <= 5 cm) of it
        assert width - 1e-9 <= w <= width + 0.05, (width, rot, w)
    for width in (0.3, 0.42):  # narrower than the disk by more than the 5 cm a scan can overstate
        px, py, hit, r = _scan(width, 0.6, rot=rot)
        assert fit_gap(px, py, hit, r, True, 0.0, 0.0, R, follow, 1.4) == -1.0, (width, rot)
    for width in (0.9, 1.5):  # wide enough for the wall follower: driven, not watched
        px, py, hit, r = _scan(width, 0.6, rot=rot)
        assert fit_gap(px, py, hit, r, True, 0.0, 0.0, R, follow, 1.4) == -1.0, (width, rot)
    px, py, hit, r = _scan(0.6, 3.0, rot=rot)  # too far from the robot
    assert fit_gap(px, py, hit, r, True, 0.0, 0.0, R, follow, 1.4) == -1.0


def test_fit_gap_with_noise_and_nothing_seen():
    for seed in range(5):
        px, py, hit, r = _scan(0.6, 0.6, noise=0.01, seed=seed)
        assert 0.57 <= fit_gap(px, py, hit, r, True, 0.0, 0.0, R, 0.8, 1.4) <= 0.66
    n = 90
    z = np.zeros(n)
    assert fit_gap(z, z, np.zeros(n, np.bool_), z + 10, True, 0.0, 0.0, R, 0.8, 1.4) == -1.0


def room(width: float, mirror: bool, flip: bool) -> bugnav.Scene:
    """T = (5, 5) in a closed square room (walls 0.3 m thick, 2..8) whose left wall has one gap of
    ``width`` (y from 4.8 to 4.8 + width); S = (0, 5) outside. ``mirror``: x -> 10 - x; ``flip``:
    y -> 10 - y. The only way to T is the gap."""
    ring = box(2, 2, 8, 8).difference(box(2.3, 2.3, 7.7, 7.7))
    c = ring.difference(box(1.9, 4.8, 2.4, 4.8 + width))
    assert isinstance(c, Polygon)
    if mirror:
        c = shapely.affinity.scale(c, -1, 1, origin=(5, 5))
    if flip:
        c = shapely.affinity.scale(c, 1, -1, origin=(5, 5))
    shell = [tuple(p) for p in list(c.exterior.coords)[:-1]]
    s = (10.0, 5.0) if mirror else (0.0, 5.0)
    return bugnav.Scene(start=s, goal=(5.0, 5.0), obstacles=[shell], name=f"room-gap-{width:g}")


PLANNERS = ["bug2-vehicle", "distbug-vehicle", "tangentbug-vehicle"]


@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("width", [0.55, 0.58, 0.62, 0.7])
def test_never_unreachable_through_a_gap_the_disk_fits(planner, width):
    for mirror in (False, True):
        for flip in (False, True):
            sc = room(width, mirror, flip)
            for seed in range(2):
                r = run(sc, planner, seed=seed)
                assert r.outcome != "unreachable", (planner, width, mirror, flip, seed, r.reason)
                if r.outcome == "failed":
                    assert r.reason.split(":")[0] in ("loop", "stalled", "timeout"), r.reason


@pytest.mark.parametrize("planner", PLANNERS)
def test_unreachable_when_the_gap_is_narrower_than_the_disk(planner):
    for mirror in (False, True):
        for flip in (False, True):
            sc = room(0.45, mirror, flip)
            for seed in range(2):
                r = run(sc, planner, seed=seed)
                assert r.outcome == "unreachable", (planner, mirror, flip, seed, r.reason)


@pytest.mark.parametrize("rot", [0.0, 0.7, 2.5, -1.9])
def test_gap_watch_forgets_a_gap_the_robot_drove_through(rot):
    """A gap counts against ``unreachable`` only if the lap did not drive it: the centre crossing its
    throat at least r from both sides marks it driven; passing in front of its mouth, or crossing the
    throat's line beside a side, does not (hand-built moves, rotated)."""
    from bugnav.planners.vehicle.gaps import GapWatch

    c, s = math.cos(rot), math.sin(rot)

    def rt(x, y):
        return (c * x - s * y, s * x + c * y)

    for width in (0.55, 0.7):
        px, py, hit, r = _scan(width, 0.6, rot=rot)
        gw = GapWatch(R, 0.8, 1.4)
        gw.update(px, py, hit, r, True, 0.0, 0.0)
        assert gw.fit() == pytest.approx(width, abs=0.05)
        mid = 0.1 + width / 2  # the gap spans y in [0.1, 0.1 + width] at x = 0.6
        for a, b in [((0.3, -0.5), (0.3, 1.5)),  # along the mouth, in front of it
                     ((0.4, 0.1 + width - 0.1), (0.8, 0.1 + width - 0.1))]:  # through the line, 0.1 from a side
            gw.last = None
            gw.moved(rt(*a))
            gw.moved(rt(*b))
            assert gw.fit() == pytest.approx(width, abs=0.05), (width, a, b)
        gw.last = None
        gw.moved(rt(0.4, mid))
        gw.moved(rt(0.75, mid))  # square through the middle
        assert gw.fit() == -1.0, width


def slabs(rot: float, mirror: bool) -> bugnav.Scene:
    """``vehicle-gap-s0-021`` rebuilt by hand: a 10 x 10 m room, two 0.15 m slabs in one line with a
    0.97 m gap between their ends, the M-line through the gap 0.12 m from one end - the vehicle Bug2
    hit that end, its wall follower took the other slab's end for the wall (rounding the corner 1 m
    from it), went round the room and said ``unreachable``. Rotated about the room's centre by
    ``rot`` (multiples of 90 degrees keep the room), mirrored x -> 10 - x."""
    from bugnav.scenes.vehicle_families import draw

    sc = draw("gap", np.random.default_rng([0, 21]), "vehicle-gap-s0-021")

    def tf(p):
        x, y = p
        if mirror:
            x = 10.0 - x
        dx, dy = x - 5.0, y - 5.0
        c, s = round(math.cos(rot)), round(math.sin(rot))
        return (5.0 + c * dx - s * dy, 5.0 + s * dx + c * dy)

    obstacles = []
    for o in sc.obstacles:
        shell = [tf(p) for p in o.shell]
        holes = [[tf(p) for p in h] for h in o.holes]
        obstacles.append(bugnav.Obstacle.of(shell, holes) if holes else bugnav.Obstacle.of(shell))
    return bugnav.Scene(tf(sc.start), tf(sc.goal), obstacles, name=f"slabs-{rot:g}-{mirror}")


@pytest.mark.parametrize("planner", PLANNERS)
def test_bugs_reach_through_a_gap_next_to_the_m_line(planner):
    """The wall follower keeps to the obstacle it hit (WallTrack): the Bugs reach T through the 0.97 m
    gap (an independent check: the disk oracle says T is reachable), never ``unreachable``; a mirrored
    copy runs with the mirrored local direction, so it is the same run, and as short."""
    from bugnav.optimal.disk import disk_shortest_path

    for rot, mirror in ((0.0, False), (math.pi / 2, True), (math.pi, False), (-math.pi / 2, True)):
        sc = slabs(rot, mirror)
        assert math.isfinite(disk_shortest_path(sc)[0])
        for seed in (0, 21):
            r = run(sc, planner, direction="right" if mirror else "left", seed=seed)
            assert r.outcome == "reached", (planner, rot, mirror, seed, r.outcome, r.reason)
            assert r.path_length < 15.0, (planner, rot, mirror, seed, r.path_length)  # not round the room


# --- passage_width: a gap's width in one scan (M-Bug's gap estimate) ---------------------------------
def test_passage_width_is_the_kth_distance_across_the_passage():
    from bugnav.planners.vehicle.gaps import passage_width

    # m = (0, 0), n = +x: lateral = y. Side y >= 0: (0, 0.30), (0.1, 0.31); side y < 0: (0, -0.31),
    # (0.05, -0.30); out of the window: (-0.3, 0) (along < -before), (1.0, 0) (beyond), (0, 1.5) (side)
    px = np.array([0.0, 0.1, 0.0, 0.05, -0.3, 1.0, 0.0, 0.2])
    py = np.array([0.30, 0.31, -0.31, -0.30, 0.0, 0.0, 1.5, 0.0])
    hit = np.array([True] * 7 + [False])  # the last beam has no return
    sides = ([(0, 0.3), (0.1, 0.31)], [(0, -0.31), (0.05, -0.3)])
    d = sorted(math.hypot(a[0] - b[0], a[1] - b[1]) for a in sides[0] for b in sides[1])
    w1, xa, ya, xb, yb = passage_width(px, py, hit, (0.0, 0.0), (1.0, 0.0), 0.15, 0.5, k=1)
    assert w1 == pytest.approx(d[0]) and (xa, ya, xb, yb) == (0.0, 0.30, 0.05, -0.30)  # 0.6021 m
    assert passage_width(px, py, hit, (0.0, 0.0), (1.0, 0.0), 0.15, 0.5, k=2)[0] == pytest.approx(d[1])
    assert passage_width(px, py, hit, (0.0, 0.0), (1.0, 0.0), 0.15, 0.5, k=9)[0] == pytest.approx(d[-1])
    # a window from 0.35 m before m takes (-0.3, 0) (lateral 0: the side y >= 0); nearest across it:
    # (0, -0.31), hypot(0.3, 0.31) = 0.431 m
    assert passage_width(px, py, hit, (0.0, 0.0), (1.0, 0.0), 0.35, 0.5, k=1)[0] == pytest.approx(math.hypot(0.3, 0.31))
    # one side empty: inf
    assert passage_width(px[:2], py[:2], hit[:2], (0.0, 0.0), (1.0, 0.0), 0.15, 0.5)[0] == math.inf


@pytest.mark.parametrize("a", [0.0, 0.7, 2.0, -2.6])
@pytest.mark.parametrize("shift", [(0.0, 0.0), (3.5, -7.25)])
def test_passage_width_does_not_depend_on_the_frame(a, shift):
    """Rotated and shifted with its middle and normal, a noisy scan of a 0.61 m gap gives the same
    width; the middle known 2 cm off and the normal 3 degrees off give the same width too (the split
    of the sides does not change)."""
    from bugnav.planners.vehicle.gaps import passage_width

    rng = np.random.default_rng(1)
    y = np.concatenate([rng.uniform(0.305, 0.9, 20), -rng.uniform(0.305, 0.9, 20)])
    x = rng.uniform(-0.1, 0.2, 40)
    hit = np.ones(40, dtype=bool)
    ref = passage_width(x, y, hit, (0.0, 0.0), (1.0, 0.0), 0.15, 0.5)[0]
    c, s = math.cos(a), math.sin(a)
    X, Y = c * x - s * y + shift[0], s * x + c * y + shift[1]
    assert passage_width(X, Y, hit, shift, (c, s), 0.15, 0.5)[0] == pytest.approx(ref, abs=1e-12)
    b = a + math.radians(3)
    m = (shift[0] - 0.02 * s, shift[1] + 0.02 * c)
    assert passage_width(X, Y, hit, m, (math.cos(b), math.sin(b)), 0.15, 0.5)[0] == pytest.approx(ref, abs=1e-12)
    assert ref >= 0.61
