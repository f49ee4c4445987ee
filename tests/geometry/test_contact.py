"""bugnav.geometry.contact: the contact query through the grid is bit for bit the test of every edge,
and both agree with shapely on where a motion enters an obstacle."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bugnav.geometry import contact
from bugnav.world.world import World
from tests.hand_scenes import BOX
from tests.scene_variants import transformed, variant_scenes
from tests.strategies import random_scene

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _queries(world: World, rng: np.random.Generator, n: int):
    """Motions that stress the index: random, vertex to vertex (along edges, through vertices), from a
    vertex through another and beyond, from a boundary point, and short ones."""
    pts = np.vstack([np.array(world.scene.points()), world.edges[:, :2],
                     0.5 * (world.edges[:, :2] + world.edges[:, 2:])])
    lo, hi = pts.min(0), pts.max(0)
    span = float(np.hypot(*(hi - lo))) or 1.0
    lo, hi = lo - 0.1 * span, hi + 0.1 * span
    for _ in range(n):
        kind = int(rng.integers(5))
        a, b = pts[rng.integers(len(pts))], pts[rng.integers(len(pts))]
        if kind == 0:
            p, q = rng.uniform(lo, hi), rng.uniform(lo, hi)
        elif kind == 1:
            p, q = a, b
        elif kind == 2:
            p, q = a, a + 3.0 * (b - a)
        elif kind == 3:
            p, q = a, rng.uniform(lo, hi)
        else:
            p, q = a, a + rng.normal(0.0, 1e-3 * span, 2)
        yield (float(p[0]), float(p[1])), (float(q[0]), float(q[1]))


def _same_answers(world: World, seed: int, n: int = 150) -> None:
    """The compiled scan of every edge (a world's first queries), then the grid index (forced, whatever
    the world's size), and the numpy test of every edge give the same bits."""
    import bugnav.world.world as W

    rng = np.random.default_rng(seed)
    small, W.SMALL_WORLD_EDGES = W.SMALL_WORLD_EDGES, -1
    args = (world.tol.length, world.tol.angle, world.edges, world.edge_len, world.vert_out_angle, world.vert_wedge)
    try:
        world._scans_left = n // 3  # about a third of the queries scan, then the index is built
        moves = 0
        for p, q in _queries(world, rng, n):
            want = world.first_contact_all(p, q)
            assert repr(world.first_contact(p, q)) == repr(want), (p, q)
            dist = math.hypot(q[0] - p[0], q[1] - p[1])
            moves += dist > world.tol.length  # a query that tests edges (else: None, nothing tested)
            assert ("_contact_index" in world.__dict__) == (moves > n // 3), moves
            if dist > world.tol.length:  # the scan itself, past the point where the world stopped using it
                hit = world._contact(*contact.scan(p, q, *args))
                assert repr(hit) == repr(want), (p, q)
    finally:
        W.SMALL_WORLD_EDGES = small


@pytest.mark.skipif(not contact.HAVE_KERNEL, reason="the grid walk is the compiled kernel")
@SETTINGS
@given(variant_scenes(), st.integers(0, 2**31))
def test_the_index_answers_bit_for_bit_as_every_edge_does(scene, seed):
    _same_answers(World(scene), seed)


@pytest.mark.parametrize("seed", range(8))
def test_random_scenes_at_every_scale_and_offset(seed):
    for kw in ({}, {"scale": 1e-6}, {"scale": 1e6, "shift": (1e9, -1e9)}, {"collinear": True, "angle": 1.0}):
        _same_answers(World(transformed(random_scene(seed), **kw)), seed, 80)


def test_hand_computed_entries_and_grazes():
    w = World(BOX)  # the square [2.5, 3.5] x [-1, 1], S (0, 0), T (6, 0)
    d, bp = w.first_contact((0.0, 0.0), (6.0, 0.0))
    assert d == 2.5 and w.point_of(bp) == (2.5, 0.0) and bp.s == 1.0  # mid left edge
    assert w.first_contact((0.0, 1.0), (6.0, 1.0)) is None  # along the top edge: free motion
    assert w.first_contact((2.5, 2.0), (2.5, -2.0)) is None  # along the left edge
    assert w.first_contact((1.5, 0.0), (3.5, 2.0)) is None  # grazes the corner (2.5, 1)
    d, bp = w.first_contact((1.5, 2.0), (3.5, 0.0))  # into the interior through that corner
    assert math.isclose(d, math.sqrt(2.0), rel_tol=1e-15) and bp.s == 0.0 and w.point_of(bp) == (2.5, 1.0)
    assert w.first_contact((0.0, 0.0), (2.5 - 2e-10, 0.0)) is None  # ends within the tolerance of it


def test_entries_agree_with_shapely():
    """Where the query says a motion enters an obstacle, a point just after it lies inside the
    obstacle and the motion up to just before it stays out; where it says free, the motion never goes
    deeper than 1e-6 into any obstacle (motions from free space)."""
    for seed in range(10):
        sc = random_scene(seed)
        w = World(sc)
        polys = shapely.MultiPolygon([shapely.Polygon(o.shell, o.holes) for o in sc.obstacles])
        inner = polys.buffer(-1e-6, join_style="mitre")
        shapely.prepare(polys)
        shapely.prepare(inner)
        rng = np.random.default_rng(seed)
        for p, q in _queries(w, rng, 100):
            if polys.boundary.distance(shapely.Point(p)) < 1e-6 or polys.contains(shapely.Point(p)):
                continue  # from the boundary the caller passes the boundary point (blocked() decides)
            hit = w.first_contact(p, q)
            L = math.dist(p, q)
            if L <= 1e-5:
                continue
            ux, uy = (q[0] - p[0]) / L, (q[1] - p[1]) / L
            if hit is None:
                assert not inner.intersects(shapely.LineString([p, q])), (p, q)
                continue
            d, bp = hit
            assert math.dist(w.point_of(bp), (p[0] + d * ux, p[1] + d * uy)) < 1e-9 * (1 + L)
            if d > 2e-6:
                assert not inner.intersects(shapely.LineString([p, (p[0] + (d - 1e-6) * ux, p[1] + (d - 1e-6) * uy)]))
            if d + 1e-5 < L:
                assert polys.contains(shapely.Point(p[0] + (d + 1e-7) * ux, p[1] + (d + 1e-7) * uy)), (p, q, d)


def test_a_world_scans_its_first_queries_then_builds_the_index_once():
    """A one-off run of a few straight moves builds no grid (World.SCAN_QUERIES scans of every edge);
    the next query builds it, once, and every later query walks it."""
    import bugnav.world.world as W

    w = World(random_scene(9))
    assert len(w.edges) > W.SMALL_WORLD_EDGES and W.SCAN_QUERIES >= 4
    w.warm_contact()  # loads the scan's kernel, builds nothing
    rng = np.random.default_rng(9)
    qs = [q for q in _queries(w, rng, 400) if math.dist(*q) > w.tol.length][:W.SCAN_QUERIES + 3]
    for p, q in qs[:W.SCAN_QUERIES]:
        w.first_contact(p, q)
    assert "_contact_index" not in w.__dict__
    w.first_contact(*qs[W.SCAN_QUERIES])
    index = w.__dict__["_contact_index"]
    for p, q in qs[W.SCAN_QUERIES + 1:]:
        w.first_contact(p, q)
    assert w.__dict__["_contact_index"] is index
    w2 = World(random_scene(9))
    w2.build_contact_index()  # a world about to answer many queries: built up front, walked from the first
    assert "_contact_index" in w2.__dict__ and w2._scans_left == W.SCAN_QUERIES
    w2.warm_contact()
    assert repr(w2.first_contact(*qs[0])) == repr(World(random_scene(9)).first_contact(*qs[0]))


def test_without_numba_the_index_falls_back_to_every_edge(monkeypatch):
    monkeypatch.setattr(contact, "HAVE_KERNEL", False)
    w = World(random_scene(3))
    _same_answers(w, 3, 60)


def test_the_grid_is_small_for_many_small_far_apart_edges():
    sq = np.array([[0.0, 0, 1, 0], [1, 0, 1, 1], [1, 1, 0, 1], [0, 1, 0, 0]])
    far = np.vstack([sq, sq + [1e6, 1e6, 1e6, 1e6]])
    idx = contact.ContactIndex(far, 1e-4)
    nx, ny = idx.shape
    assert nx * ny <= 4096 * 4096 and idx.cstart[-1] >= len(far)


@pytest.mark.skipif(not contact.HAVE_KERNEL, reason="the compiled build needs numba")
def test_the_compiled_build_is_the_numpy_grid(monkeypatch):
    """ContactIndex's one-pass build gives the grid (origin, cell, shape) and the cell lists that the
    numpy construction gives, on random, hard and far-shifted worlds."""
    from tests.scene_variants import transformed
    from tests.strategies import random_hard_scene

    for seed in range(12):
        for sc in (random_scene(seed, enclose="both"), random_hard_scene(seed),
                   transformed(random_scene(seed), scale=1e-4, shift=(1e7, -1e7), angle=0.3)):
            w = World(sc)
            fast = contact.ContactIndex(w.edges, w.tol.length)
            with monkeypatch.context() as m:
                m.setattr(contact, "HAVE_KERNEL", False)
                slow = contact.ContactIndex(w.edges, w.tol.length)
            assert fast.grid.tolist() == slow.grid.tolist() and fast.shape == slow.shape
            assert fast.cstart.tolist() == slow.cstart.tolist() and fast.cseg.tolist() == slow.cseg.tolist()
