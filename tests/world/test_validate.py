"""bugnav.world.validate: scene validation against an exact integer oracle."""

from __future__ import annotations

import math
from itertools import combinations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bugnav.errors import SceneError
from bugnav.world.scene import Scene
from bugnav.world.validate import validate_scene


def test_validate_scene_for_python_users():
    good = Scene((0, 0), (10, 0), [[(4, -1), (6, -1), (6, 1), (4, 1)]])
    assert validate_scene(good) is None
    bad = Scene((0, 0), (10, 0), [[(4, -1), (6, -1), (6, 1), (4, 1)], [(6, 1), (8, 1), (7, 3)]])
    with pytest.raises(SceneError, match=r"^my scene: obstacles 0 and 1 touch near \(6, 1\)$"):
        validate_scene(bad, source="my scene")
    with pytest.raises(SceneError, match=r"^<scene>: goal: non-finite coordinate \(nan, 0\)$"):
        validate_scene(Scene((0, 0), (math.nan, 0)))
    with pytest.raises(SceneError, match=r"^<scene>: obstacle 0: vertex 1: non-finite coordinate"):
        validate_scene(Scene((0, 0), (1, 0), [[(4, -1), (math.inf, -1), (6, 1)]]))


def _orient(a, b, c) -> int:
    v = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    return (v > 0) - (v < 0)


def _on_segment(a, b, p) -> bool:
    return min(a[0], b[0]) <= p[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= p[1] <= max(a[1], b[1])


def _segments_meet(a, b, c, d) -> bool:
    """Exact (integer) closed-segment intersection test."""
    o1, o2, o3, o4 = _orient(a, b, c), _orient(a, b, d), _orient(c, d, a), _orient(c, d, b)
    if o1 != o2 and o3 != o4:
        return True
    return ((o1 == 0 and _on_segment(a, b, c)) or (o2 == 0 and _on_segment(a, b, d))
            or (o3 == 0 and _on_segment(c, d, a)) or (o4 == 0 and _on_segment(c, d, b)))


def _oracle_valid_ring(pts) -> bool:
    """An independent rule for a valid polygon ring with integer vertices."""
    if len(pts) > 1 and pts[-1] == pts[0]:  # a closing repeat is allowed and dropped
        pts = pts[:-1]
    n = len(pts)
    if n < 3:
        return False
    if len(set(pts)) < n:  # a repeated vertex: zero-length edge or the ring touches itself
        return False
    if all(_orient(pts[0], pts[1], p) == 0 for p in pts):
        return False  # all on one line
    edges = [(pts[i], pts[(i + 1) % n]) for i in range(n)]
    for i, j in combinations(range(n), 2):
        (a, b), (c, d) = edges[i], edges[j]
        if j == i + 1 or (i == 0 and j == n - 1):  # adjacent: must not fold back onto each other
            shared = b if j == i + 1 else a
            other_i = a if j == i + 1 else b
            other_j = d if j == i + 1 else c
            if _orient(other_i, shared, other_j) == 0 and (
                    _on_segment(shared, other_i, other_j) or _on_segment(shared, other_j, other_i)):
                return False
            continue
        if _segments_meet(a, b, c, d):
            return False
    return True


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 4), st.integers(0, 4)), min_size=3, max_size=6))
def test_ring_validity_agrees_with_exact_integer_oracle(pts):
    scene = Scene((-10, -10), (-10, 10), [pts])
    expected = _oracle_valid_ring(pts)
    try:
        validate_scene(scene)
        got = True
    except SceneError as e:
        got = False
        assert str(e).startswith("<scene>: obstacle 0")
    assert got == expected, pts


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(0, 6), min_size=4, max_size=4),
       st.lists(st.integers(0, 6), min_size=4, max_size=4))
def test_two_boxes_rejected_iff_they_meet(a, b):
    def box(v):
        x0, x1 = sorted(v[:2])
        y0, y1 = sorted(v[2:])
        return x0, x1 + 1, y0, y1 + 1  # non-degenerate

    (ax0, ax1, ay0, ay1), (bx0, bx1, by0, by1) = box(a), box(b)
    meet = ax0 <= bx1 and bx0 <= ax1 and ay0 <= by1 and by0 <= ay1  # closed boxes intersect
    ring = lambda x0, x1, y0, y1: [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]  # noqa: E731
    scene = Scene((-5, -5), (-5, 5), [ring(ax0, ax1, ay0, ay1), ring(bx0, bx1, by0, by1)])
    if meet:
        with pytest.raises(SceneError, match=r"obstacles 0 and 1 (touch|overlap)"):
            validate_scene(scene)
    else:
        validate_scene(scene)


def test_a_bad_first_ring_before_a_good_one_is_a_scene_error_not_a_crash():
    import bugnav

    sc = bugnav.Scene((0, 0), (10, 0), [[(6, 1), (7, 1), (7, 1), (7, 2)], [(4, 1), (5, 1), (5, 2)]])
    with pytest.raises(bugnav.SceneError, match="obstacle 0"):
        bugnav.validate_scene(sc)


# ---------------------------------------------------------------------------------------------------
# The grid certificate (rules 2 and 3 in about linear time): never certifies a bad scene, and the
# verdicts and messages are the exact path's
# ---------------------------------------------------------------------------------------------------

from hypothesis import HealthCheck, given, settings  # noqa: E402

import bugnav.world.validate as V  # noqa: E402
from bugnav.geometry.tolerance import Tolerance  # noqa: E402
from bugnav.world.scene import Obstacle  # noqa: E402
from tests.scene_variants import transformed, variant_scenes  # noqa: E402
from tests.strategies import random_hard_scene, random_scene  # noqa: E402
from tests.world.test_validate_sweep import rings_and_contacts_ok  # noqa: E402


def _verdict(scene, monkeypatch, grid: bool) -> str:
    with monkeypatch.context() as m:
        m.setattr(V, "GRID_MIN_VERTICES", 0 if grid else 10**12)
        m.setattr(V, "SWEEP_MIN_VERTICES", 10**12)
        try:
            V.validate_scene(scene, "s")
            return "ok"
        except SceneError as exc:
            return str(exc)




def _check_grid(scene, monkeypatch) -> bool:
    tol = Tolerance.for_points(scene.points())
    r = V._Rings.of(scene, tol)
    cert = not V._suspicious_rings(r, tol, simple=False).any() and V.grid_certifies(r, tol)
    if cert:
        assert rings_and_contacts_ok(scene), f"the grid certified a bad scene: {scene.name}"
    assert _verdict(scene, monkeypatch, True) == _verdict(scene, monkeypatch, False), scene.name
    return bool(cert)


def _nudged(scene, k: int, by: float):
    """Obstacle k moved by ``by`` toward obstacle k + 1 (to make them touch, cross or nearly touch)."""
    import math as _m

    obs = list(scene.obstacles)
    a, b = obs[k], obs[(k + 1) % len(obs)]
    (ax, ay), (bx, by_) = a.shell[0], b.shell[0]
    d = _m.hypot(bx - ax, by_ - ay) or 1.0
    dx, dy = (bx - ax) / d * by, (by_ - ay) / d * by
    obs[k] = Obstacle.of([(x + dx, y + dy) for x, y in a.shell], [[(x + dx, y + dy) for x, y in h] for h in a.holes])
    return Scene(scene.start, scene.goal, obs, name=f"{scene.name}-nudged")


def test_the_grid_certifies_valid_scenes_and_refuses_touching_ones(monkeypatch):
    certified = 0
    for seed in range(25):
        for sc in (random_scene(seed, enclose=[None, "start", "both"][seed % 3]), random_hard_scene(seed)):
            certified += _check_grid(sc, monkeypatch)
            for by in (0.5, 1.0, 3.0):  # overlaps, touches and crossings, with the exact messages
                if len(sc.obstacles) > 1:
                    _check_grid(_nudged(sc, seed % len(sc.obstacles), by), monkeypatch)
    assert certified >= 40  # valid scenes are certified (the fast path is actually taken)


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])  # context() per use
@given(scene=variant_scenes())
def test_the_grid_agrees_with_the_exact_path_on_transformed_scenes(monkeypatch, scene):
    _check_grid(scene, monkeypatch)


def test_a_gap_just_above_and_just_below_the_tolerance():
    tol = Tolerance.for_points([(0, 0), (10, 0), (4, 1), (6, 3)])
    for gap, ok in ((3 * tol.length, True), (0.5 * tol.length, False)):
        sc = Scene((0, 0), (10, 0), [[(4, 1), (6, 1), (6, 2), (4, 2)], [(4, 2 + gap), (6, 2 + gap), (6, 3), (4, 3)]])
        tl = Tolerance.for_points(sc.points())
        r = V._Rings.of(sc, tl)
        assert bool(V.grid_certifies(r, tl)) == (gap > 2 * tl.length)
        if ok:
            validate_scene(sc)
        else:
            with pytest.raises(SceneError, match="obstacles 0 and 1 are .* apart, closer than the tolerance"):
                validate_scene(sc)
    far = transformed(random_scene(4), scale=1e-3, shift=(1e5, 1e5))
    validate_scene(far)


def test_the_compiled_grid_test_agrees_with_the_numpy_pairs(monkeypatch):
    """grid_certifies' numba loop over the pairs of each cell gives the numpy pair arrays' answer:
    valid scenes, hard ones and the same scenes with one obstacle pushed onto another."""
    if not V._HAVE_NUMBA:
        pytest.skip("numba not installed")
    seen = set()
    for seed in range(30):
        for sc in (random_scene(seed), random_hard_scene(seed)):
            scenes = [sc]
            if len(sc.obstacles) > 1:  # obstacle 1 moved onto obstacle 0's first vertex: they touch
                (x0, y0), (x1, y1) = sc.obstacles[0].shell[0], sc.obstacles[1].shell[0]
                moved = Obstacle([(x + x0 - x1, y + y0 - y1) for x, y in sc.obstacles[1].shell])
                scenes.append(Scene(sc.start, sc.goal, [sc.obstacles[0], moved, *sc.obstacles[2:]]))
            for s in scenes:
                tol = Tolerance.for_points(s.points())
                r = V._Rings.of(s, tol)
                fast = V.grid_certifies(r, tol)
                with monkeypatch.context() as m:
                    m.setattr(V, "_HAVE_NUMBA", False)
                    slow = V.grid_certifies(r, tol)
                assert fast == slow
                seen.add(fast)
    assert {True, False} <= seen  # both answers exercised


def test_the_screened_free_space_check_gives_the_unscreened_verdicts():
    """Rule 5 with the float screen (only obstacles within reach of S or T go to shapely) names the
    same obstacle with the same reason as shapely over every obstacle: S or T on a vertex, on an edge,
    just off it (0.5 and 2 tolerances), inside, and in free space."""
    seen = set()
    for seed in range(20):
        sc = random_scene(seed)
        tol = Tolerance.for_points(sc.points())
        r = V._Rings.of(sc, tol)
        polys = V._check_containment(r)
        k = seed % len(sc.obstacles)
        (ax, ay), (bx, by) = sc.obstacles[k].shell[0], sc.obstacles[k].shell[1]
        ux, uy = (bx - ax) / math.hypot(bx - ax, by - ay), (by - ay) / math.hypot(bx - ax, by - ay)
        mx, my = (ax + bx) / 2, (ay + by) / 2
        probes = [(ax, ay), (mx, my), sc.start, sc.goal]
        probes += [(mx - uy * f * tol.length, my + ux * f * tol.length) for f in (-2, -0.5, 0.5, 2, 50)]
        for p in probes:
            for s in (Scene(p, sc.goal, sc.obstacles), Scene(sc.start, p, sc.obstacles)):
                out = []
                for rr in (r, None):
                    try:
                        V._check_free(s, polys, tol, rr)
                        out.append("ok")
                    except V._Problem as exc:
                        out.append(str(exc))
                assert out[0] == out[1]
                seen.add("boundary" if "boundary" in out[0] else "inside" if "inside" in out[0] else out[0])
    assert {"ok", "boundary", "inside"} <= seen
