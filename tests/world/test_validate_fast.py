"""The fast certificate of bugnav.world.validate (every rule of a valid scene in one compiled pass): it
may fail to certify a valid scene (then the other paths decide), but it must never certify a scene the
exact path rejects, and every verdict and message with it equals the exact path's."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bugnav.errors import SceneError
from bugnav.geometry.tolerance import Tolerance
from bugnav.world import validate as V
from bugnav.world.arrays import SceneArrays
from bugnav.world.scene import Obstacle, Scene
from tests.scene_variants import transformed, variant_scenes
from tests.strategies import random_hard_scene, random_scene

pytestmark = pytest.mark.skipif(not V._HAVE_NUMBA, reason="the fast certificate needs numba")


def exact_verdict(scene: Scene, monkeypatch) -> str:
    with monkeypatch.context() as m:
        m.setattr(V, "FAST_CERTIFICATE", False)
        m.setattr(V, "SWEEP_MIN_VERTICES", 10**12)
        m.setattr(V, "GRID_MIN_VERTICES", 10**12)
        try:
            V.validate_scene(scene, "s")
            return "ok"
        except SceneError as exc:
            return str(exc)


def verdict(scene: Scene) -> str:
    try:
        V.validate_scene(scene, "s")
        return "ok"
    except SceneError as exc:
        return str(exc)


def certifies(scene: Scene) -> bool:
    """The fast certificate alone (after rules 0-1, as validation calls it)."""
    a = SceneArrays.of(scene)
    try:
        V._check_finite(scene, a)
        V._check_range(scene, a)
    except V._Problem:
        return False
    return V.fast_certifies(scene, a)


def check(scene: Scene, monkeypatch) -> bool:
    """The certificate never accepts a scene the exact path rejects; the verdicts are the same."""
    exact = exact_verdict(scene, monkeypatch)
    cert = certifies(scene)
    if cert:
        assert exact == "ok", f"the fast certificate accepted {scene.name}: {exact}"
    assert verdict(scene) == exact, scene.name
    return cert


def moved(o: Obstacle, dx: float, dy: float, k: float = 1.0, about=(0.0, 0.0)) -> Obstacle:
    def f(p):
        return (about[0] + k * (p[0] - about[0]) + dx, about[1] + k * (p[1] - about[1]) + dy)

    return Obstacle.of([f(p) for p in o.shell], [[f(p) for p in h] for h in o.holes])


def probes_near_boundary(scene: Scene, k: int, tl: float):
    """Points on, near and off obstacle k's boundary: a vertex, an edge's midpoint and points at
    0.5, 1.5 and 3 tolerances from it on both sides, the shell's centroid."""
    o = scene.obstacles[k]
    (ax, ay), (bx, by) = o.shell[0], o.shell[1]
    mx, my = (ax + bx) / 2, (ay + by) / 2
    ln = math.hypot(bx - ax, by - ay)
    nx, ny = -(by - ay) / ln, (bx - ax) / ln
    out = [(ax, ay), (mx, my)]
    for d in (0.5, 1.5, 3.0):
        out += [(mx + d * tl * nx, my + d * tl * ny), (mx - d * tl * nx, my - d * tl * ny)]
    c = shapely.Polygon(o.shell).centroid
    out.append((c.x, c.y))
    return out


def test_valid_scenes_are_certified_and_broken_ones_never(monkeypatch):
    certified = 0
    for seed in range(16):
        for sc in (random_scene(seed, enclose=[None, "start", "goal", "both"][seed % 4]), random_hard_scene(seed)):
            certified += check(sc, monkeypatch)
            obs = list(sc.obstacles)
            if len(obs) > 1:  # overlaps, touches, near contacts and crossings between two obstacles
                (ax, ay), (bx, by) = obs[0].shell[0], obs[1].shell[0]
                for f in (0.3, 0.9, 1.0, 1.02):
                    o2 = obs[:]
                    o2[0] = moved(obs[0], (bx - ax) * f, (by - ay) * f)
                    check(Scene(sc.start, sc.goal, o2, name=f"{sc.name}-push{f}"), monkeypatch)
                # obstacle 1 shrunk into obstacle 0 (inside it: rejected unless in a hole)
                c = shapely.Polygon(obs[0].shell).representative_point()
                c1 = shapely.Polygon(obs[1].shell).centroid
                inner = moved(obs[1], c.x - c1.x, c.y - c1.y, k=0.01, about=(c1.x, c1.y))
                check(Scene(sc.start, sc.goal, [obs[0], inner, *obs[2:]], name=f"{sc.name}-inside"), monkeypatch)
                check(Scene(sc.start, sc.goal, [inner, obs[0], *obs[2:]], name=f"{sc.name}-inside-r"), monkeypatch)
            tl = Tolerance.for_points(sc.points()).length
            for k in range(min(2, len(obs))):  # S and T on, near and off a boundary, and inside
                for p in probes_near_boundary(sc, k, tl):
                    check(Scene(p, sc.goal, obs, name=f"{sc.name}-S{p}"), monkeypatch)
                    check(Scene(sc.start, p, obs, name=f"{sc.name}-T{p}"), monkeypatch)
    assert certified >= 26  # the valid scenes are certified: the fast path is taken


def test_holes_inside_outside_and_nested(monkeypatch):
    """A frame's hole inside its shell, outside it, crossing it, holes inside each other, side by side,
    an obstacle in a hole (allowed) and one inside the frame's solid part (rejected)."""
    shell = [(0, 0), (10, 0), (10, 10), (0, 10)]

    def sq(x0, y0, x1, y1):
        return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]

    cases = {
        "hole inside": ([Obstacle.of(shell, [sq(2, 2, 8, 8)])], True),
        "two holes": ([Obstacle.of(shell, [sq(1, 1, 4, 4), sq(6, 6, 9, 9)])], True),
        "hole outside": ([Obstacle.of(shell, [sq(12, 2, 14, 4)])], False),
        "hole crossing": ([Obstacle.of(shell, [sq(8, 2, 12, 4)])], False),
        "hole in hole": ([Obstacle.of(shell, [sq(1, 1, 9, 9), sq(3, 3, 5, 5)])], False),
        "hole in hole, reversed": ([Obstacle.of(shell, [sq(3, 3, 5, 5), sq(1, 1, 9, 9)])], False),
        "furniture": ([Obstacle.of(shell, [sq(2, 2, 8, 8)]), Obstacle.of(sq(4, 4, 6, 6))], True),
        "furniture first": ([Obstacle.of(sq(4, 4, 6, 6)), Obstacle.of(shell, [sq(2, 2, 8, 8)])], True),
        "in the wall": ([Obstacle.of(shell, [sq(2, 2, 8, 8)]), Obstacle.of(sq(0.5, 4, 1.5, 6))], False),
        "around": ([Obstacle.of(sq(4, 4, 6, 6)), Obstacle.of(sq(3, 3, 7, 7))], False),
    }
    for name, (obs, ok) in cases.items():
        for S, T in (((-3, 5), (13, 5)), ((5, 5), (3, 5)), ((-3, 5), (5, 5))):
            for t in (dict(), dict(scale=1e-3, shift=(1e5, -1e5)), dict(angle=0.7, scale=3.0), dict(angle=math.pi)):
                sc = transformed(Scene(S, T, obs, name=name), **t)
                cert = check(sc, monkeypatch)
                if ok and S == (-3, 5) and T == (13, 5):
                    assert cert, name  # the valid cases are certified
                if not ok:
                    assert not cert and verdict(sc) != "ok", name


def test_closing_repeats_and_duplicates_go_the_other_paths(monkeypatch):
    """A ring closed by a repeat of its first vertex (which validation drops) or with a doubled vertex
    is not certified here; the other paths give the verdict (and the messages) as before."""
    for seed in range(8):
        sc = random_scene(seed)
        for kw in (dict(closing=True), dict(duplicates=True), dict(collinear=True)):
            t = transformed(sc, **kw)
            cert = check(t, monkeypatch)
            if "closing" in kw or "duplicates" in kw:
                assert not cert


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(scene=variant_scenes())
def test_the_fast_certificate_agrees_with_the_exact_path_on_transformed_scenes(monkeypatch, scene):
    check(scene, monkeypatch)


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 10**6), n=st.integers(3, 40), px=st.floats(-2, 2), py=st.floats(-2, 2))
def test_the_point_in_polygon_kernel_is_shapely_s(seed, n, px, py):
    """_pip against shapely's contains_xy on random star polygons with a hole, where it decides."""
    rng = np.random.default_rng(seed)
    ang = np.sort(rng.uniform(0, 2 * math.pi, n))
    r = rng.uniform(0.5, 1.5, n)
    shell = np.c_[r * np.cos(ang), r * np.sin(ang)]
    hole = 0.2 * np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])
    poly = shapely.Polygon(shell, [hole])
    if not poly.is_valid:
        return
    P = np.ascontiguousarray(np.vstack([shell, hole]))
    nxt = np.r_[np.arange(1, n), 0, n + 1, n + 2, n + 3, n].astype(np.int64)
    got = V._pip(px, py, P, nxt, 0, n + 4)
    if shapely.distance(poly.boundary, shapely.Point(px, py)) > 1e-9:
        assert got == int(shapely.contains_xy(poly, px, py))
    assert V._pip(px, py, P, nxt, 0, n) in (-1, int(shapely.contains_xy(shapely.Polygon(shell), px, py))) or \
        shapely.distance(shapely.Polygon(shell).boundary, shapely.Point(px, py)) <= 1e-9


def test_the_real_maps_are_certified_and_agree_with_the_path_before(monkeypatch):
    """MovingAI's 16room_000 (a frame whose hole holds 600 rooms' walls) and random512-10-0 (16 542
    obstacles): certified in the one pass; the certified path before it (grid, shapely nesting) also
    says valid; a copy with S moved inside an obstacle is refused by both with the same message."""
    from bugnav.io import movingai
    from tests.real_data import movingai_dir

    d = movingai_dir()
    for name in ("16room_000", "random512-10-0"):
        p = d / f"{name}.map"
        if not p.is_file():
            pytest.skip(f"{p} not found")
        sc = movingai.load_movingai(p, limit=1)[0]
        assert certifies(sc), name
        inside = shapely.Polygon(sc.obstacles[1].shell).representative_point()
        bad = Scene((inside.x, inside.y), sc.goal, sc.obstacles, name=f"{name}-S-inside")
        assert not certifies(bad)
        for s in (sc, bad):
            with monkeypatch.context() as m:
                m.setattr(V, "FAST_CERTIFICATE", False)
                before = verdict(s)
            assert verdict(s) == before
        assert verdict(sc) == "ok" and "inside obstacle" in verdict(bad)


def test_a_spent_budget_leaves_the_verdict_to_the_paths_before(monkeypatch):
    """The nesting checks stop at FAST_MAX_PIP_TESTS edge tests (a frame around many obstacles could
    cost more than the paths before): no certificate then, and the same verdict."""
    for seed in range(4):
        sc = random_scene(seed, enclose="both")  # a frame whose hole holds S, T and the obstacles
        assert certifies(sc), sc.name
        with monkeypatch.context() as m:
            m.setattr(V, "FAST_MAX_PIP_TESTS", 3)
            assert not certifies(sc)
            assert verdict(sc) == "ok"


def test_s_and_t_near_the_outermost_vertices_and_far_outside_the_grid(monkeypatch):
    """Rule 5 measures the edges the certificate's grid lists near S and T: a point just outside the
    grid (beside the extreme vertices, 0.5-3 tolerances off) and one far outside it get the exact
    path's verdict, and the far one is certified."""
    for seed in range(6):
        sc = random_scene(seed)
        tl = Tolerance.for_points(sc.points()).length
        pts = [p for o in sc.obstacles for p in o.shell]
        for pick in (min, max):
            for axis in (0, 1):
                v = pick(pts, key=lambda p: p[axis])
                out = -1.0 if pick is min else 1.0
                for d in (0.0, 0.5, 1.5, 3.0):
                    p = (v[0] + out * d * tl, v[1]) if axis == 0 else (v[0], v[1] + out * d * tl)
                    check(Scene(p, sc.goal, sc.obstacles, name=f"{sc.name}-S{p}"), monkeypatch)
                    check(Scene(sc.start, p, sc.obstacles, name=f"{sc.name}-T{p}"), monkeypatch)
        far = Scene((-1e4, 3e4), sc.goal, sc.obstacles, name=f"{sc.name}-far")
        assert check(far, monkeypatch)
