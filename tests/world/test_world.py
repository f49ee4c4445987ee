"""bugnav.world.world: the prepared geometry (oriented rings, edges, perimeters, the tolerance)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bugnav.geometry.polygons import clean_ring, signed_area
from bugnav.world.scene import Obstacle, Scene
from bugnav.world.world import World


def test_signed_area_and_clean_ring():
    sq = np.array([(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)])
    assert signed_area(sq) == 4.0 and signed_area(sq[::-1]) == -4.0
    far = sq + 1e9  # relative to the first vertex: exact far from the origin too
    assert signed_area(far) == 4.0
    ring = clean_ring([(0, 0), (1, 0), (1, 0), (1, 1), (0, 0)], 1e-9)  # a duplicate and a closing repeat
    assert ring.tolist() == [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]


def test_rings_are_oriented_shells_ccw_holes_cw():
    frame = Obstacle.of([(0, 0), (0, 4), (4, 4), (4, 0)], [[(1, 1), (3, 1), (3, 3), (1, 3)]])  # shell CW, hole CCW
    w = World(Scene((-1, 0), (2, 2), [frame]))
    shell, hole = w.rings
    assert signed_area(shell) > 0 and signed_area(hole) < 0
    assert [(i.obstacle, i.is_hole, i.first_edge, i.n) for i in w.ring_info] == [(0, False, 0, 4), (0, True, 4, 4)]
    assert [i.perimeter for i in w.ring_info] == pytest.approx([16.0, 8.0])
    assert w.edges.shape == (8, 4) and w.edge_ring.tolist() == [0, 0, 0, 0, 1, 1, 1, 1]
    assert (w.edges[:4, 2:] == np.roll(w.edges[:4, :2], -1, axis=0)).all()  # each edge ends where the next starts


def test_the_tolerance_follows_the_scene():
    small, big = World(Scene((0, 0), (10, 0))), World(Scene((0, 0), (1e7, 0)))
    assert 0 < small.tol.length < big.tol.length
    assert World(Scene((0, 0), (1, 0))).edges.shape == (0, 4)


# ---------------------------------------------------------------------------------------------------
# The vectorised construction against the ring-by-ring one it replaced (the reference), and shapely
# ---------------------------------------------------------------------------------------------------

def reference_world(scene: Scene):
    """The World's arrays built ring by ring with the scalar functions (the construction before it was
    vectorised): (rings, edges, perimeters)."""
    import math

    from bugnav.geometry.polygons import oriented
    from bugnav.geometry.tolerance import Tolerance

    tol = Tolerance.for_points(scene.points())
    rings, edges, perims = [], [], []
    for obs in scene.obstacles:
        for ri, raw in enumerate(obs.rings):
            ring = oriented(clean_ring(raw, tol.length), hole=ri > 0)
            nxt = np.concatenate([ring[1:], ring[:1]])
            rings.append(ring)
            edges.append(np.hstack([ring, nxt]))
            perims.append(float(math.fsum(np.hypot(nxt[:, 0] - ring[:, 0], nxt[:, 1] - ring[:, 1]))))
    return rings, (np.vstack(edges) if edges else np.zeros((0, 4))), perims


def _same_as_reference(scene: Scene) -> World:
    w = World(scene)
    rings, edges, perims = reference_world(scene)
    assert w.edges.tobytes() == edges.tobytes() and w.edges.shape == edges.shape
    assert len(w.rings) == len(rings) and all(a.tobytes() == b.tobytes() for a, b in zip(w.rings, rings, strict=True))
    assert [i.perimeter for i in w.ring_info] == perims == w.perimeters
    assert w.total_perimeter == __import__("math").fsum(perims)
    owners = [(oi, ri > 0) for oi, o in enumerate(scene.obstacles) for ri in range(len(o.rings))]
    assert [(i.obstacle, i.is_hole) for i in w.ring_info] == owners
    assert [i.first_edge for i in w.ring_info] == list(np.cumsum([0] + [len(r) for r in rings])[:-1])
    for r, ring in enumerate(rings):
        n = len(ring)
        if n == 0:
            continue
        assert [w.ring_vertex(r, k) for k in range(-1, n + 1)] == [tuple(ring[k % n]) for k in range(-1, n + 1)]
    return w


from hypothesis import HealthCheck, given, settings  # noqa: E402

from tests.scene_variants import transformed, variant_scenes  # noqa: E402
from tests.strategies import random_scene  # noqa: E402


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(variant_scenes())
def test_the_vectorised_world_is_the_ring_by_ring_one_bit_for_bit(scene):
    """Random, hard and adversarial scenes, scaled (1e-6 to 1e6), rotated, shifted to 1e9, with
    collinear vertices, doubled vertices and closing repeats (which both constructions drop)."""
    _same_as_reference(scene)


def test_the_world_agrees_with_shapely():
    """Shells counter-clockwise, holes clockwise (shapely's is_ccw), and each obstacle's rings bound
    the obstacle's polygon (same area, Hausdorff distance within the tolerance), at every scale and
    offset."""
    import shapely

    from bugnav.errors import SceneError
    from bugnav.world.validate import validate_scene

    checked = 0
    for seed in range(12):
        for kw in ({}, {"scale": 1e-6, "shift": (1e6, -1e6)}, {"collinear": True, "angle": 1.0}):
            sc = transformed(random_scene(seed, enclose=[None, "start", "goal", "both"][seed % 4]), **kw)
            try:
                validate_scene(sc)
            except SceneError:  # vertices closer than the tolerance far from the origin: not a scene
                continue
            w = World(sc)
            for r, info in zip(w.rings, w.ring_info, strict=True):
                assert shapely.is_ccw(shapely.LinearRing(r)) == (not info.is_hole)
            for oi, obs in enumerate(sc.obstacles):
                mine = [r for r, i in zip(w.rings, w.ring_info, strict=True) if i.obstacle == oi]
                a, b = shapely.Polygon(mine[0], mine[1:]), shapely.Polygon(obs.shell, obs.holes)
                assert a.hausdorff_distance(b) <= 10 * w.tol.length and abs(a.area - b.area) <= 1e-9 * b.area
            checked += 1
    assert checked >= 24


def test_degenerate_rings_take_the_scalar_path():
    """Rings the vectorised path cannot decide (fewer than 3 vertices, duplicates within the
    tolerance, a near-zero area) are built by the scalar functions: still the reference's bits."""
    tiny = 1e-11
    for obstacles in (
        [[(0, 0), (1, 0), (1, 0), (1, 1)], [(3, 3), (4, 3), (4, 4), (3, 3 + tiny)]],  # a duplicate; a near-dup close
        [[(0, 0), (1, 0), (2, 0)]],  # collinear: zero area
        [[(0, 0), (1, 0)]], [[(5, 5)]], [[]],  # too few vertices
        [[(0, 0), (1e-300, 0), (0, 1e-300)]],  # an area far below the rounding of the coordinates
    ):
        _same_as_reference(Scene((-1, -1), (9, 9), obstacles))


def test_ring_infos_are_made_on_first_access():
    w = World(random_scene(1))
    assert len(w.ring_info) == len(w.rings) and w.ring_info[-1] == w.ring_info[len(w.rings) - 1]
    assert w.ring_info[0:2] == [w.ring_info[0], w.ring_info[1]] and w.ring_info == list(w.ring_info)


def test_the_compiled_and_the_numpy_construction_are_both_the_reference(monkeypatch):
    """World's compiled passes (vertex order, edges) and its numpy fallback give the reference's bits,
    scalar rings included; the compiled pass is the one taken when numba is there."""
    from bugnav.world import world as W

    calls = []
    if W.HAVE_KERNEL:
        real = W._order_pass
        monkeypatch.setattr(W, "_order_pass", lambda *a: calls.append(1) or real(*a))
    variants = ({}, {"duplicates": True, "closing": True}, {"angle": 2.0, "shift": (1e9, 0)})
    scenes = [transformed(random_scene(seed, enclose=[None, "both"][seed % 2]), **kw)
              for seed in range(6) for kw in variants]
    scenes.append(Scene((-1, -1), (9, 9), [[(0, 0), (1, 0), (1, 0), (1, 1)], [(3, 3), (4, 3), (4, 4)], [(5, 5)]]))
    names = ("edges", "edge_ring", "edge_len", "edge_u", "vert_out_angle", "vert_wedge", "edge_prev")
    for sc in scenes:
        fast = _same_as_reference(sc)
        with monkeypatch.context() as m:
            m.setattr(W, "HAVE_KERNEL", False)
            slow = _same_as_reference(sc)
        for name in names:  # every array the queries read, bit for bit
            a, b = getattr(fast, name), getattr(slow, name)
            assert a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes(), name
    assert bool(calls) == W.HAVE_KERNEL


def test_the_ray_caster_is_built_once_per_world_and_is_the_world_s():
    """World.ray_caster: one caster per world (every robot and sensor on it shares it), casting what a
    caster built from the world's edges casts."""
    from bugnav.geometry.raycast import RayCaster

    w = World(Scene((0.0, 0.0), (10.0, 0.0), [Obstacle.of([(4.0, -1.0), (6.0, -1.0), (6.0, 1.0), (4.0, 1.0)])]))
    assert w.ray_caster is w.ray_caster
    angles = np.linspace(-0.5, 0.5, 7)
    got = w.ray_caster.cast((0.0, 0.0), angles)
    want = RayCaster.for_world(w).cast((0.0, 0.0), angles)
    assert np.array_equal(got, want) and got[3] == 4.0


def test_the_edges_pass_values_are_numpy_s_at_every_magnitude():
    """The compiled edges pass computes lengths, directions, out angles and wedges with libm's hypot
    and atan2 and numba's float %, where the numpy construction calls np.hypot, np.arctan2 and np.mod:
    the same bits on random rings from 1e-300 to 1e300, thin and wide."""
    from bugnav.world import world as W

    if not W.HAVE_KERNEL:
        pytest.skip("the compiled pass needs numba")
    rng = np.random.default_rng(7)
    for scale in (1e-300, 1e-9, 1.0, 1e6, 1e150, 1e300):
        sizes = rng.integers(3, 12, 40)
        pts = rng.normal(size=(int(sizes.sum()), 2)) * scale * rng.choice([1e-8, 1.0, 1e4], (int(sizes.sum()), 1))
        idx = np.arange(len(pts), dtype=np.int64)
        _, edges, prev, _, first, hot, perims, ok = W._edges_pass(pts, idx, sizes.astype(np.int64))
        dx, dy = edges[:, 2] - edges[:, 0], edges[:, 3] - edges[:, 1]
        ln = np.hypot(dx, dy)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            want = [edges[:, 0], edges[:, 1], dx / ln, dy / ln, ln, np.arctan2(dy, dx),
                    np.mod(np.arctan2(-dy[prev], -dx[prev]) - np.arctan2(dy, dx), W.TWO_PI)]
        for row, w in enumerate(want):
            assert hot[row].tobytes() == w.tobytes(), (scale, row)
        if ok:
            sums = [math.fsum(ln[a:a + n].tolist()) for a, n in zip(first.tolist(), sizes.tolist(), strict=True)]
            assert perims.tolist() == sums, scale
