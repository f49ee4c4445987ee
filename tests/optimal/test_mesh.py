"""bugnav.optimal.mesh: Polyanya over the triangulated free space against the reduced visibility graph
(FullVisibilityGraph, the pair-by-pair reference; the lazy VisibilityGraph where the full one is out of
reach) and against shapely: the same verdict, lengths to 1e-9, every path admissible."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Polygon

from bugnav.geometry.segments import polyline_length
from bugnav.optimal import FullVisibilityGraph, NavMesh, VisibilityGraph, prepare_shortest_paths
from bugnav.world.scene import Obstacle, Scene
from bugnav.world.validate import validate_scene
from tests.adversarial import adversarial_scenes
from tests.optimal.test_visibility import (
    _grid_scene,
    _query_sequence,
    _random_room_scene,
    _random_scene,
    _square,
    _with_collinear_vertices,
)
from tests.real_data import map_files
from tests.strategies import generated_scenes, hard_scenes, scenes

SQRT2 = math.sqrt(2.0)


def _same_length(got: float, want: float) -> bool:
    if math.isinf(want) or math.isinf(got):
        return got == want
    return abs(got - want) <= 1e-9 * max(1.0, want)


def _assert_admissible(scene: Scene, s, t, length: float, path: list) -> None:
    """S..T, the stated length, and no segment meets an obstacle shrunk by 1e-7 x scale (shapely)."""
    assert path[0] == s and path[-1] == t
    assert length == pytest.approx(polyline_length(path), rel=1e-12, abs=1e-12)
    scale = max(1.0, max(abs(c) for p in scene.points() for c in p))
    cores = [c for c in (Polygon(o.shell, o.holes).buffer(-1e-7 * scale) for o in scene.obstacles) if not c.is_empty]
    for a, b in zip(path, path[1:], strict=False):
        seg = LineString([a, b])
        assert not any(seg.intersects(c) for c in cores), f"segment {a}->{b} enters an obstacle"


def assert_mesh_equals_full(scene: Scene, seed: int = 0) -> NavMesh:
    """Every query of a random sequence (S <-> T, to and from vertices, random points, some inside
    obstacles, some repeated) on one NavMesh: the full graph's verdict and length (1e-9), a valid path."""
    mesh = NavMesh(scene)
    full = FullVisibilityGraph(scene)
    for s, t in _query_sequence(scene, np.random.default_rng(seed)):
        want = full.query(s, t)
        got = mesh.query(s, t)
        assert _same_length(got[0], want[0]), (scene.name, s, t, got[0], want[0])
        if math.isfinite(got[0]):
            _assert_admissible(scene, (float(s[0]), float(s[1])), (float(t[0]), float(t[1])), *got)
        else:
            assert got == (math.inf, [])
    return mesh


@settings(max_examples=120, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 14), p_convex=st.sampled_from([0.0, 0.5, 1.0]))
def test_mesh_equals_full_graph_on_random_polygons(seed, n, p_convex):
    sc = _random_scene(seed, n, p_convex)
    if sc is not None:
        assert assert_mesh_equals_full(sc, seed).mesh


@settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1))
def test_mesh_equals_full_graph_in_rooms_with_holes_and_islands(seed):
    assert assert_mesh_equals_full(_random_room_scene(seed), seed).mesh


@settings(max_examples=80, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1))
def test_mesh_equals_full_graph_on_degenerate_integer_grids(seed):
    # paths along edges and through vertices, S/T on boundaries and at vertices
    assert_mesh_equals_full(_grid_scene(seed), seed)


@settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1))
def test_mesh_equals_full_graph_with_collinear_vertices(seed):
    # a vertex in the middle of every edge: straight vertices, passed straight through, never kept in a path
    sc = _with_collinear_vertices(_grid_scene(seed))
    mesh = assert_mesh_equals_full(sc, seed)
    _, path = mesh.query(sc.start, sc.goal)
    mids = {v for o in sc.obstacles for r in o.rings for v in r[1::2]}
    assert not mids.intersection(path[1:-1])


@settings(max_examples=80, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(sc=adversarial_scenes(), seed=st.integers(0, 2**32 - 1))
def test_mesh_equals_full_graph_on_adversarial_scenes(sc, seed):
    # hooks, holes with S or T inside, combs, zigzags, nested cups; mirrored, rotated, scaled by
    # 1e-3..1e3 and shifted up to 1e6
    if sc is not None:
        assert_mesh_equals_full(sc, seed)


@settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(sc=st.one_of(scenes(), hard_scenes(), generated_scenes()), seed=st.integers(0, 2**32 - 1))
def test_mesh_equals_full_graph_on_the_shared_strategies(sc, seed):
    assert_mesh_equals_full(sc, seed)


def test_hand_computed_paths():
    obstacles = [Obstacle.of(_square(1, -1, 3, 1)), Obstacle.of(_square(5, -3, 6, 3))]
    mesh = NavMesh(obstacles)
    assert mesh.mesh and mesh.triangles > 0
    length, path = mesh.query((0, 0), (4, 0))  # over or under the square: the same length
    assert length == pytest.approx(2 + 2 * SQRT2, rel=1e-14)
    assert path in ([(0.0, 0.0), (1.0, 1.0), (3.0, 1.0), (4.0, 0.0)],
                    [(0.0, 0.0), (1.0, -1.0), (3.0, -1.0), (4.0, 0.0)])
    assert mesh.last_expanded > 0
    # S -> (1,1) -> (5,3) [clears (3,1): y = 2 there] -> (6,3) -> T = (7,0)
    expected = SQRT2 + math.hypot(4, 2) + 1 + math.hypot(1, 3)
    assert mesh.query((0, 0), (7, 0))[0] == pytest.approx(expected, rel=1e-14)
    # along an edge, from a vertex, to a point on an edge
    assert mesh.query((1, -1), (3, 1))[0] == pytest.approx(4.0, rel=1e-14)
    assert mesh.query((0, 1), (4, 1)) == (4.0, [(0.0, 1.0), (4.0, 1.0)])
    assert mesh.query((2, 1), (2, -1))[0] == pytest.approx(4.0, rel=1e-14)  # along three edges
    assert mesh.query((2, 0), (4, 0)) == (math.inf, [])  # S inside an obstacle


def test_rooms_islands_and_unreachable_goals():
    room = Obstacle.of(_square(0, 0, 10, 10), [_square(1, 1, 9, 9)])
    island = Obstacle.of(_square(4, 4, 6, 6))
    mesh = NavMesh([room, island])
    assert mesh.query((2, 5), (8, 5))[0] == pytest.approx(2 + 2 * math.sqrt(5), rel=1e-14)  # round the island
    assert mesh.query((2, 5), (12, 5)) == (math.inf, [])  # out of the room
    assert mesh.query((0.5, 5), (12, 5)) == (math.inf, [])  # S inside the wall
    assert mesh.query((-1, -1), (11, 11))[0] == pytest.approx(2 * math.sqrt(122), rel=1e-14)  # round a corner


def test_without_a_mesh_the_visibility_graph_answers():
    # obstacles that cross (no valid scene has them) cannot be triangulated: the lazy graph answers;
    # so does a query outside the meshed box
    crossing = [Obstacle.of(_square(0, 0, 2, 2)), Obstacle.of(_square(1, 1, 3, 3))]
    mesh = NavMesh(crossing)
    assert not mesh.mesh
    assert mesh.query((-1, 0), (4, 3)) == VisibilityGraph(crossing).query((-1, 0), (4, 3))
    ok = NavMesh([Obstacle.of(_square(0, 0, 1, 1))])
    far = ((-1e4, 0.5), (1e4, 0.5))
    assert ok.mesh and ok.query(*far) == VisibilityGraph([Obstacle.of(_square(0, 0, 1, 1))]).query(*far)


def test_the_mesh_covers_the_free_space_exactly():
    # the free triangles' area is the box's less the obstacles' (shapely), and none overlaps an obstacle
    sc = _random_room_scene(3)
    mesh = NavMesh(sc)
    tri = mesh._P[mesh._TV[mesh._free]]
    area = 0.5 * np.abs((tri[:, 1, 0] - tri[:, 0, 0]) * (tri[:, 2, 1] - tri[:, 0, 1])
                        - (tri[:, 1, 1] - tri[:, 0, 1]) * (tri[:, 2, 0] - tri[:, 0, 0]))
    x0, y0, x1, y1 = mesh._mbox
    material = shapely.union_all([Polygon(o.shell, o.holes) for o in sc.obstacles])
    assert area.sum() == pytest.approx((x1 - x0) * (y1 - y0) - material.area, rel=1e-9)
    cents = shapely.points(tri.mean(axis=1))
    assert not shapely.contains(material, cents).any()


def _assert_convex_partition(sc: Scene, mesh: NavMesh) -> None:
    """The merged polygons: counter-clockwise and strictly convex (every vertex turns left; no merge
    makes a vertex within the merge's sine of straight: there are no more such vertices in polygons
    than the triangles had), their areas adding up to the box's less the obstacles' (shapely), none overlapping
    an obstacle; each edge's neighbour has the same edge reversed, with this polygon across it; every
    free triangle lies in its polygon; and the polygons are fewer than the triangles they came from."""
    from bugnav.optimal.mesh import MERGE_MIN_SIN

    P, PS, PV, PN = mesh._P, mesh._PS, mesh._PV, mesh._PN
    min_sin = max(MERGE_MIN_SIN, 1e3 * mesh.tol.angle)
    edge_of = {}
    area = 0.0
    polys = []
    flat = 0
    for p in range(mesh.polygons):
        ids = PV[PS[p]:PS[p + 1]]
        ring = P[ids]
        n = len(ids)
        assert n >= 3
        for k in range(n):
            y, a, x = ring[k - 1], ring[k], ring[(k + 1) % n]
            u, w = a - y, x - a
            turn = u[0] * w[1] - u[1] * w[0]
            assert turn > 0.0, (p, k)
            if n > 3 and u @ w > 0.0 and turn <= min_sin * math.hypot(*u) * math.hypot(*w):
                flat += 1  # a vertex within the merge's sine of straight: only one a triangle already had
            edge_of[(int(ids[k]), int(ids[(k + 1) % n]))] = (p, int(PN[PS[p] + k]))
        poly = Polygon(ring)
        assert poly.is_valid and poly.exterior.is_ccw
        area += poly.area
        polys.append(poly)
    for (a, b), (p, q) in edge_of.items():
        if q >= 0:
            assert edge_of[(b, a)] == (q, p), (a, b)
        else:
            assert (b, a) not in edge_of or edge_of[(b, a)][1] == -1
    x0, y0, x1, y1 = mesh._mbox
    material = shapely.union_all([Polygon(o.shell, o.holes) for o in sc.obstacles])
    assert area == pytest.approx((x1 - x0) * (y1 - y0) - material.area, rel=1e-9)
    assert not any(shapely.contains(material, pg.representative_point()) for pg in polys)
    for t in np.flatnonzero(mesh._free):
        c = shapely.Point(P[mesh._TV[t]].mean(axis=0))
        assert polys[mesh._tri_poly[t]].buffer(1e-9 * max(1.0, x1 - x0)).contains(c)
    assert mesh.polygons <= mesh.triangles
    tri = P[mesh._TV[mesh._free]]
    u, w = tri - np.roll(tri, 1, axis=1), np.roll(tri, -1, axis=1) - tri
    turn = u[..., 0] * w[..., 1] - u[..., 1] * w[..., 0]
    tri_flat = ((turn <= min_sin * np.hypot(u[..., 0], u[..., 1]) * np.hypot(w[..., 0], w[..., 1]))
                & ((u * w).sum(axis=2) > 0)).sum()
    assert flat <= tri_flat


def _collinear_comb(seed: int) -> Scene:
    """Teeth standing on one line (every bottom vertex collinear: a merge there would leave a 180
    degree vertex), slits between them from 1e-2 down to 1e-7 wide, a long thin bar above them
    (slivers), a room round it all, and an island whose corner comes within 1e-7 of the room's inner
    wall; rotated, scaled and shifted by the seed."""
    rng = np.random.default_rng(seed)
    widths = [10.0 ** -int(rng.integers(2, 8)) for _ in range(6)]
    teeth, x = [], 0.0
    for k, gap in enumerate(widths):
        w = float(rng.uniform(0.3, 1.0))
        teeth.append(_square(x, 0.0, x + w, float(rng.uniform(0.5, 2.0))) if k % 2 else
                     [(x, 0.0), (x + w, 0.0), (x + w / 2, float(rng.uniform(0.5, 2.0)))])
        x += w + gap
    bar = _square(0.0, 2.5, x, 2.5 + 10.0 ** -int(rng.integers(2, 5)))
    room = (_square(-3.0, -3.0, x + 3.0, 6.0), _square(-2.0, -2.0, x + 2.0, 5.0))
    island = [(x + 1.0, 3.0), (x + 2.0 - 1e-7, 3.5), (x + 1.0, 4.0)]
    ang, scale, shift = float(rng.uniform(0, 2 * math.pi)), 10.0 ** float(rng.uniform(-1, 2)), rng.uniform(-1e2, 1e2, 2)
    c, s_ = math.cos(ang), math.sin(ang)

    def f(p):
        return (scale * (c * p[0] - s_ * p[1]) + shift[0], scale * (s_ * p[0] + c * p[1]) + shift[1])

    obstacles = [Obstacle.of([f(v) for v in r]) for r in [*teeth, bar, island]]
    obstacles.append(Obstacle.of([f(v) for v in room[0]], [[f(v) for v in room[1]]]))
    sc = Scene(f((-1.0, 1.0)), f((x + 1.0, 1.0)), obstacles, name=f"collinear-comb-{seed}")
    validate_scene(sc)  # a valid scene: every slit wider than the tolerance
    return sc


@settings(max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1))
def test_merged_polygons_partition_the_free_space(seed):
    for sc in (_random_room_scene(seed), _with_collinear_vertices(_grid_scene(seed)), _collinear_comb(seed)):
        mesh = NavMesh(sc)
        assert mesh.mesh
        _assert_convex_partition(sc, mesh)


@settings(max_examples=30, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1))
def test_collinear_teeth_slits_and_slivers_equal_the_full_graph(seed):
    assert_mesh_equals_full(_collinear_comb(seed), seed)


@settings(max_examples=30, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(sc=st.one_of(adversarial_scenes(), hard_scenes()), seed=st.integers(0, 2**32 - 1))
def test_merged_and_unmerged_meshes_give_the_same_lengths(sc, seed):
    # the search over the merged polygons and over the bare triangles (one polygon each) agree
    if sc is None:
        return
    merged, bare = NavMesh(sc), NavMesh(sc, merge=False)
    assert bare.polygons == bare.triangles and merged.polygons <= bare.polygons
    for s, t in _query_sequence(sc, np.random.default_rng(seed), n_random=4):
        assert _same_length(merged.query(s, t)[0], bare.query(s, t)[0]), (sc.name, s, t)


def test_merging_cuts_the_polygons_and_the_search():
    # a field of squares: the free triangles merge into about half as many polygons; the same length
    # with fewer search nodes expanded
    sc = Scene((-1, 0.5), (20, 9.5), [_square(2 * i, 2 * j, 2 * i + 1, 2 * j + 1) for i in range(10) for j in range(5)])
    merged, bare = NavMesh(sc), NavMesh(sc, merge=False)
    assert merged.polygons < 0.75 * merged.triangles
    a, b = merged.query(sc.start, sc.goal), bare.query(sc.start, sc.goal)
    assert a[0] == pytest.approx(b[0], rel=1e-12)
    assert merged.last_expanded < bare.last_expanded


def test_prepared_scene_and_shortest_path_use_the_mesh():
    sc = Scene((0, 0), (7, 0), [_square(1, -1, 3, 1), _square(5, -3, 6, 3)])
    sp = prepare_shortest_paths(sc)
    assert isinstance(sp, NavMesh) and sp.mesh
    import bugnav

    assert bugnav.shortest_path(bugnav.prepare(sc)) == bugnav.shortest_path(sc) == sp.query(sc.start, sc.goal)


# --------------------------------------------------------------------------------------------------
# Real maps (skipped without the shared data folder)
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name,limit", [("arena", 20), ("den009d", 20), ("maze-100-1", 10), ("16room_000", 10)])
def test_mesh_equals_full_graph_on_movingai_maps(name, limit):
    from bugnav.io.movingai import load_movingai

    m, s = map_files(name)
    scenes_ = load_movingai(m, s, limit=limit)
    mesh = NavMesh(scenes_[0])
    full = FullVisibilityGraph(scenes_[0])
    assert mesh.mesh and mesh.polygons < 0.7 * mesh.triangles
    if mesh.polygons < 2000:  # arena, den009d: the merged polygons checked one by one
        _assert_convex_partition(scenes_[0], mesh)
    for sc in scenes_:
        got = mesh.query(sc.start, sc.goal)
        assert _same_length(got[0], full.query(sc.start, sc.goal)[0]), sc.name
        assert sc.D - 1e-9 <= got[0] <= sc.meta["octile_optimal"] + 1e-3


def test_random512_lengths_equal_the_lazy_graph():
    # too big for the full graph: the lazy visibility graph is the reference; paths checked with shapely
    from bugnav.io.movingai import load_movingai

    m, s = map_files("random512-10-0")
    scenes_ = load_movingai(m, s, limit=4)
    mesh = NavMesh(scenes_[0])
    lazy = VisibilityGraph(scenes_[0])
    tree = shapely.STRtree([Polygon(o.shell, o.holes).buffer(-1e-7) for o in scenes_[0].obstacles])
    for sc in scenes_:
        length, path = mesh.query(sc.start, sc.goal)
        assert _same_length(length, lazy.query(sc.start, sc.goal)[0]), sc.name
        assert path[0] == sc.start and path[-1] == sc.goal
        for a, b in zip(path, path[1:], strict=False):
            assert not len(tree.query(LineString([a, b]), predicate="intersects")), (sc.name, a, b)
