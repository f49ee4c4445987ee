"""bugnav.optimal.visibility: the exact shortest path: hand-computed cases, extremitypathfinder and brute-force
shapely oracles."""

from __future__ import annotations

import heapq
import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon

from bugnav.geometry.segments import polyline_length
from bugnav.optimal import FullVisibilityGraph, VisibilityGraph, prepare_shortest_paths, shortest_path
from bugnav.world.scene import Obstacle, Scene
from tests.adversarial import adversarial_scenes
from tests.real_data import map_files
from tests.strategies import generated_scenes, hard_scenes, scenes

SQRT2 = math.sqrt(2.0)


def _square(x0, y0, x1, y1):
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def _room(outer, inner):
    """A square wall: shell ``outer`` with the hole ``inner`` (both (x0, y0, x1, y1))."""
    return Obstacle.of(_square(*outer), [_square(*inner)])


def _polygons(scene: Scene) -> list[Polygon]:
    return [Polygon(o.shell, o.holes) for o in scene.obstacles]


def assert_valid_path(scene: Scene, length: float, path: list) -> None:
    """S..T, length = polyline length, and no segment enters an obstacle's interior (shapely)."""
    assert path[0] == scene.start and path[-1] == scene.goal
    assert length == pytest.approx(polyline_length(path), rel=1e-12, abs=1e-12)
    scale = max(1.0, max(abs(c) for p in scene.points() for c in p))
    cores = [p.buffer(-1e-7 * scale) for p in _polygons(scene)]
    for a, b in zip(path, path[1:], strict=False):
        seg = LineString([a, b])
        for core in cores:
            assert not seg.intersects(core), f"segment {a}->{b} enters an obstacle"


def test_empty_scene_is_the_straight_line():
    sc = Scene((1, 2), (4, 6), [])
    assert shortest_path(sc) == (5.0, [(1.0, 2.0), (4.0, 6.0)])


def test_same_start_and_goal():
    sc = Scene((0, 0), (0, 0), [_square(1, 1, 2, 2)])
    length, path = shortest_path(sc)
    assert length == 0.0 and path[0] == path[-1] == (0.0, 0.0)


def test_square_across_the_line_symmetric():
    # around either pair of corners: sqrt(2) + 2 + sqrt(2)
    sc = Scene((0, 0), (4, 0), [_square(1, -1, 3, 1)])
    length, path = shortest_path(sc)
    assert length == pytest.approx(2 + 2 * SQRT2, rel=1e-14)
    assert len(path) == 4 and {path[1], path[2]} in ({(1.0, -1.0), (3.0, -1.0)}, {(1.0, 1.0), (3.0, 1.0)})
    assert_valid_path(sc, length, path)


def test_square_across_the_line_asymmetric():
    # the lower corners are nearer: 2*sqrt(1 + 0.25) + 2 = 2 + sqrt(5)  (upper: 2*sqrt(5) + 2)
    sc = Scene((0, 0), (4, 0), [_square(1, -0.5, 3, 2)])
    length, path = shortest_path(sc)
    assert length == pytest.approx(2 + math.sqrt(5), rel=1e-14)
    assert path == [(0.0, 0.0), (1.0, -0.5), (3.0, -0.5), (4.0, 0.0)]


def test_clockwise_input_ring_is_the_same_obstacle():
    sc = Scene((0, 0), (4, 0), [list(reversed(_square(1, -0.5, 3, 2)))])
    assert shortest_path(sc)[0] == pytest.approx(2 + math.sqrt(5), rel=1e-14)


def test_grazing_a_vertex_and_sliding_along_edges_is_free():
    # a triangle touching the line at its apex, a square whose bottom edge lies on the line and one
    # whose top edge does: the straight segment is admissible.
    obstacles = [[(2, 0), (3, -1), (1, -1)], _square(4, 0, 5, 1), _square(6, -1, 7, 0)]
    sc = Scene((0, 0), (10, 0), obstacles)
    assert shortest_path(sc) == (10.0, [(0.0, 0.0), (10.0, 0.0)])


def test_start_and_goal_on_obstacle_boundaries():
    # S on the left edge of a square (leaving outward is free), T on the left edge of another:
    # up the edge to (1, 1), along the top to (2, 1), then straight to T
    sc = Scene((1, 0.5), (5, 0.5), [_square(1, 0, 2, 1), _square(5, 0, 6, 1)])
    length, path = shortest_path(sc)
    assert length == pytest.approx(0.5 + 1 + math.hypot(3, 0.5), rel=1e-14)
    assert_valid_path(sc, length, path)
    # S on the right edge, T on the left edge of the other: straight
    sc = Scene((2, 0.5), (5, 0.5), [_square(1, 0, 2, 1), _square(5, 0, 6, 1)])
    assert shortest_path(sc)[0] == pytest.approx(3.0, rel=1e-14)


def test_start_at_a_vertex():
    # S at the square's corner (1, 1), T below-right of the square
    sc = Scene((1, 1), (2.5, -0.5), [_square(1, 0, 2, 1)])
    length, path = shortest_path(sc)
    # via (2, 1) then down to T: 1 + hypot(0.5, 1.5); or via (1, 0): 1 + hypot(1.5, 0.5) - equal
    assert length == pytest.approx(1 + math.hypot(0.5, 1.5), rel=1e-14)
    assert_valid_path(sc, length, path)


def test_path_wraps_a_nonconvex_obstacle():
    # a U open to the left, S inside the U: out of the mouth and around the outside corners
    u = [(0, 0), (4, 0), (4, 4), (0, 4), (0, 3), (3, 3), (3, 1), (0, 1)]
    sc = Scene((2, 1.8), (6, 2), [u])
    length, path = shortest_path(sc)
    # S -> (0, 1) [the mouth's lower lip] -> (0, 0) -> (4, 0) -> T (the top way is 0.4 longer at S)
    expected = math.hypot(2, 0.8) + 1 + 4 + math.hypot(2, 2)
    assert length == pytest.approx(expected, rel=1e-14)
    assert path == [(2.0, 1.8), (0.0, 1.0), (0.0, 0.0), (4.0, 0.0), (6.0, 2.0)]
    assert_valid_path(sc, length, path)


def test_room_with_a_pillar():
    # S and T inside the hole of a wall; a pillar leaves gaps of 0.1 at top and bottom
    room = _room((-5, -5, 5, 5), (-4, -4, 4, 4))
    pillar = _square(-1, -3.9, 1, 3.9)
    sc = Scene((-3, 0), (3, 0), [room, pillar])
    length, path = shortest_path(sc)
    assert length == pytest.approx(2 + 2 * math.hypot(2, 3.9), rel=1e-14)
    assert_valid_path(sc, length, path)


def test_room_with_a_centre_block():
    room = _room((-5, -5, 5, 5), (-4, -4, 4, 4))
    sc = Scene((-3, 0), (3, 0), [room, _square(-1, -1, 1, 1)])
    assert shortest_path(sc)[0] == pytest.approx(2 + 2 * math.sqrt(5), rel=1e-14)


def test_l_shaped_room_bends_at_its_inner_corner():
    # the hole is an L; its inner corner (3, 1) is convex seen from the wall
    hole = [(0, 0), (4, 0), (4, 4), (3, 4), (3, 1), (0, 1)]
    sc = Scene((0.5, 0.5), (3.5, 3.5), [Obstacle.of(_square(-1, -1, 5, 5), [hole])])
    length, path = shortest_path(sc)
    assert length == pytest.approx(2 * math.hypot(2.5, 0.5), rel=1e-14)
    assert path == [(0.5, 0.5), (3.0, 1.0), (3.5, 3.5)]


def test_unreachable_goal_outside_a_closed_room():
    room = _room((-5, -5, 5, 5), (-4, -4, 4, 4))
    assert shortest_path(Scene((0, 0), (10, 0), [room])) == (math.inf, [])
    assert shortest_path(Scene((10, 0), (0, 0), [room])) == (math.inf, [])


def test_unreachable_goal_walled_in_by_a_ring_of_blocks_touching_nothing():
    # T inside a room made of one obstacle with a hole, S outside, plus clutter
    room = _room((4, -2, 8, 2), (5, -1, 7, 1))
    sc = Scene((0, 0), (6, 0), [room, _square(1, -1, 2, 1)])
    assert shortest_path(sc) == (math.inf, [])


def test_start_inside_an_obstacle_is_unreachable():
    sc = Scene((1.5, 0.5), (5, 0.5), [_square(1, 0, 2, 1)])
    assert shortest_path(sc) == (math.inf, [])
    # both inside the same obstacle with a clear line between: still no path
    sc = Scene((1.2, 0.5), (1.8, 0.5), [_square(1, 0, 2, 1)])
    assert shortest_path(sc) == (math.inf, [])
    # inside an island that sits in a room's hole
    sc = Scene((0, 0), (3, 0), [_room((-5, -5, 5, 5), (-4, -4, 4, 4)), _square(-1, -1, 1, 1)])
    assert shortest_path(sc) == (math.inf, [])


def test_graph_is_reusable_for_many_queries():
    obstacles = [Obstacle.of(_square(1, -1, 3, 1)), Obstacle.of(_square(5, -3, 6, 3))]
    vg = VisibilityGraph(obstacles)
    assert len(vg.nodes) == 8
    for s, t in [((0, 0), (4, 0)), ((4, 0), (0, 0)), ((0, 0), (7, 0)), ((4, 0), (4, 5))]:
        sc = Scene(s, t, obstacles)
        assert vg.query(s, t)[0] == pytest.approx(shortest_path(sc)[0], rel=1e-14)
    assert vg.query((0, 0), (4, 0))[0] == pytest.approx(2 + 2 * SQRT2, rel=1e-14)
    # S -> (1,1) -> (5,3) [clears (3,1): y = 2 there] -> (6,3) -> T=(7,0)
    expected = SQRT2 + math.hypot(4, 2) + 1 + math.hypot(1, 3)
    assert vg.query((0, 0), (7, 0))[0] == pytest.approx(expected, rel=1e-14)


def test_segment_free_predicate():
    vg = VisibilityGraph(Scene((0, 0), (1, 1), [_square(1, 0, 2, 1)]))
    assert vg.segment_free((0, 0), (3, 0))  # along the bottom edge
    assert vg.segment_free((0, 2), (2, 1))  # touches the corner (2, 1)... from above
    assert not vg.segment_free((0, 0.5), (3, 0.5))  # straight through
    assert not vg.segment_free((1, 0), (2, 1))  # the diagonal
    assert vg.segment_free((1, 0), (2, 0))  # an edge
    assert not vg.segment_free((0, -1), (3, 2))  # enters through (1, 0) and leaves through (2, 1)
    assert vg.segment_free((0, 1), (3, 1))  # along the top edge
    assert not vg.segment_free((1.5, 0), (1.5, 1))  # a chord between two edges
    assert not vg.segment_free((1.5, 1), (1.5, 0))
    assert vg.segment_free((1.5, 1), (1.5, 3))  # from an edge outward
    assert not vg.segment_free((1.5, 0.5), (1.5, 3))  # from inside


def _random_polygon(rng: np.random.Generator, convex: bool) -> Polygon:
    c = rng.uniform(0, 10, 2)
    r = rng.uniform(0.5, 2.5)
    if convex:
        pts = c + rng.uniform(-r, r, (8, 2))
        poly = shapely.convex_hull(shapely.MultiPoint(pts))
    else:  # a star-shaped polygon with random radii: non-convex, simple
        k = int(rng.integers(5, 10))
        ang = np.sort(rng.uniform(0, 2 * np.pi, k))
        rad = rng.uniform(0.3 * r, r, k)
        poly = Polygon(np.c_[c[0] + rad * np.cos(ang), c[1] + rad * np.sin(ang)])
    return shapely.set_precision(poly, 0) if poly.is_valid else Polygon()


def _random_scene(seed: int, n_obstacles: int, p_convex: float) -> Scene | None:
    rng = np.random.default_rng(seed)
    polys: list[Polygon] = []
    for _ in range(n_obstacles * 4):
        if len(polys) == n_obstacles:
            break
        p = _random_polygon(rng, bool(rng.random() < p_convex))
        if p.is_empty or not p.is_valid or p.area < 0.05 or min(
            (p.distance(q) for q in polys), default=1.0
        ) < 0.05:
            continue
        polys.append(p)
    pts = []  # S on the left, T on the right, so that the obstacles are in the way
    for _ in range(100):
        q = (float(rng.uniform(-1, 2) if not pts else rng.uniform(8, 11)), float(rng.uniform(0, 10)))
        if min((Point(q).distance(p) for p in polys), default=1.0) > 0.05:
            pts.append(q)
        if len(pts) == 2:
            break
    if len(pts) < 2:
        return None
    obstacles = [Obstacle.of(list(p.exterior.coords)[:-1]) for p in polys]
    return Scene(pts[0], pts[1], obstacles, name=f"random-{seed}")


def _extremity_length(scene: Scene) -> float:
    from extremitypathfinder import PolygonEnvironment

    env = PolygonEnvironment()
    boundary = [(-50.0, -50.0), (60.0, -50.0), (60.0, 60.0), (-50.0, 60.0)]  # CCW
    holes = [list(shapely.geometry.polygon.orient(Polygon(o.shell), -1.0).exterior.coords)[:-1]
             for o in scene.obstacles]  # clockwise
    env.store(boundary, holes, validate=False)  # its self-intersection check has false alarms
    path, length = env.find_shortest_path(scene.start, scene.goal)
    return math.inf if length is None else float(length)


@settings(max_examples=150, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 14), p_convex=st.sampled_from([0.0, 0.5, 1.0]))
def test_random_scenes_agree_with_extremitypathfinder(seed, n, p_convex):
    sc = _random_scene(seed, n, p_convex)
    if sc is None:
        return
    length, path = shortest_path(sc)
    expected = _extremity_length(sc)
    assert length == pytest.approx(expected, rel=1e-9)
    assert_valid_path(sc, length, path)


def _brute_force_length(scene: Scene) -> float:
    """Dijkstra over ALL vertices + S + T with shapely visibility: a segment is free iff it misses
    every obstacle shrunk by a hair (so grazing and running along edges are free)."""
    polys = _polygons(scene)
    for p in polys:
        if p.buffer(-1e-9).contains(Point(scene.start)) or p.buffer(-1e-9).contains(Point(scene.goal)):
            return math.inf
    cores = [p.buffer(-1e-7) for p in polys]
    shapely.prepare(cores)
    pts = [scene.start, scene.goal] + [v for o in scene.obstacles for r in o.rings for v in r]
    n = len(pts)

    def free(a, b):
        seg = LineString([a, b])
        return not any(c.intersects(seg) for c in cores)

    dist = [math.inf] * n
    dist[0] = 0.0
    done = [False] * n
    heap = [(0.0, 0)]
    while heap:
        d, u = heapq.heappop(heap)
        if done[u]:
            continue
        done[u] = True
        if u == 1:
            return d
        for v in range(n):
            if not done[v]:
                nd = d + math.dist(pts[u], pts[v])
                if nd < dist[v] and free(pts[u], pts[v]):
                    dist[v] = nd
                    heapq.heappush(heap, (nd, v))
    return math.inf


def _random_room_scene(seed: int) -> Scene:
    """A square wall with a hole (maybe with a door cut, making it a C), islands in and out."""
    rng = np.random.default_rng(seed)
    x0, y0 = rng.uniform(-1, 1, 2)
    w, h = rng.uniform(5, 8, 2)
    t = rng.uniform(0.3, 0.8)
    outer = Polygon(_square(x0, y0, x0 + w, y0 + h))
    inner = Polygon(_square(x0 + t, y0 + t, x0 + w - t, y0 + h - t))
    wall = outer.difference(inner)
    if rng.random() < 0.5:  # a door in the bottom wall
        dx = rng.uniform(x0 + 1, x0 + w - 2)
        wall = wall.difference(Polygon(_square(dx, y0 - 1, dx + rng.uniform(0.5, 1.5), y0 + t + 0.1)))
        wall = shapely.set_precision(wall, 0)
    polys = [wall]
    for _ in range(12):
        c = rng.uniform(x0 - 3, x0 + w + 3, 2)
        r = rng.uniform(0.3, 1.2)
        p = shapely.convex_hull(shapely.MultiPoint(c + rng.uniform(-r, r, (6, 2))))
        if p.area > 0.05 and min(p.distance(q) for q in polys) > 0.05:
            polys.append(p)
    pts = []
    while len(pts) < 2:
        q = (float(rng.uniform(x0 - 3, x0 + w + 3)), float(rng.uniform(y0 - 3, y0 + h + 3)))
        if min(Point(q).distance(p) for p in polys) > 0.05:
            pts.append(q)
    obstacles = [Obstacle.of(list(p.exterior.coords)[:-1], [list(i.coords)[:-1] for i in p.interiors])
                 for p in polys]
    return Scene(pts[0], pts[1], obstacles, name=f"room-{seed}")


@settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1))
def test_rooms_and_islands_agree_with_brute_force(seed):
    sc = _random_room_scene(seed)
    length, path = shortest_path(sc)
    expected = _brute_force_length(sc)
    if math.isinf(expected):
        assert length == math.inf and path == []
    else:
        assert length == pytest.approx(expected, rel=1e-9)
        assert_valid_path(sc, length, path)


def _grid_scene(seed: int) -> Scene:
    """Integer rectangles and diamonds, S and T on integer points (possibly on an obstacle's boundary):
    full of degeneracies - paths along edges, through vertices, collinear with edges."""
    rng = np.random.default_rng(seed)
    polys: list[Polygon] = []
    for _ in range(30):
        x, y = (int(v) for v in rng.integers(0, 9, 2))
        if rng.random() < 0.7:
            w, h = (int(v) for v in rng.integers(1, 4, 2))
            p = Polygon(_square(x, y, x + w, y + h))
        else:
            p = Polygon([(x + 1, y), (x + 2, y + 1), (x + 1, y + 2), (x, y + 1)])
        if min((p.distance(q) for q in polys), default=1.0) > 0:
            polys.append(p)
        if len(polys) == 8:
            break
    pts = []
    while len(pts) < 2:
        q = (float(rng.integers(-1, 12)), float(rng.integers(-1, 12)))
        if not any(p.buffer(-1e-9).contains(Point(q)) for p in polys):
            pts.append(q)
    obstacles = [Obstacle.of(list(p.exterior.coords)[:-1]) for p in polys]
    return Scene(pts[0], pts[1], obstacles, name=f"grid-{seed}")


@settings(max_examples=100, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1))
def test_degenerate_grid_scenes_agree_with_brute_force(seed):
    sc = _grid_scene(seed)
    length, path = shortest_path(sc)
    expected = _brute_force_length(sc)
    assert length == pytest.approx(expected, rel=1e-9)
    assert_valid_path(sc, length, path)


def test_room_scenes_cover_both_verdicts():
    # the generator above must produce reachable and unreachable scenes, or the test proves little
    verdicts = {math.isinf(shortest_path(_random_room_scene(s))[0]) for s in range(40)}
    assert verdicts == {True, False}


def test_query_is_symmetric_and_deterministic():
    for seed in range(10):
        sc = _random_scene(seed, 6, 0.5)
        if sc is None:
            continue
        vg = VisibilityGraph(sc)
        a = vg.query(sc.start, sc.goal)
        b = vg.query(sc.goal, sc.start)
        assert a == vg.query(sc.start, sc.goal)
        assert a[0] == pytest.approx(b[0], rel=1e-12)


# --------------------------------------------------------------------------------------------------
# The lazy graph (VisibilityGraph) against the full one built pair by pair (FullVisibilityGraph, the
# implementation before the lazy graph, kept as the reference): the same edges, the same answers -
# bit for bit, which is stronger than the 1e-9 the lengths must keep.
# --------------------------------------------------------------------------------------------------



def _full_adjacency(fg: FullVisibilityGraph, k: int) -> tuple[list[int], list[float]]:
    e = fg.edges
    other = np.concatenate([e[e[:, 0] == k, 1], e[e[:, 1] == k, 0]])
    w = np.concatenate([fg.weights[e[:, 0] == k], fg.weights[e[:, 1] == k]])
    order = np.argsort(other, kind="stable")
    return other[order].tolist(), w[order].tolist()


def _queries(scene: Scene, rng: np.random.Generator) -> list[tuple]:
    """S -> T, T -> S, S -> each of a few vertices (a start or goal ON a vertex, collinear with edges),
    and a few random points of the box (some inside obstacles: both must say unreachable)."""
    pts = [v for o in scene.obstacles for r in o.rings for v in r]
    xs = [p[0] for p in pts + [scene.start, scene.goal]]
    ys = [p[1] for p in pts + [scene.start, scene.goal]]
    out = [(scene.start, scene.goal), (scene.goal, scene.start)]
    for k in rng.choice(len(pts), min(4, len(pts)), replace=False) if pts else []:
        out.append((scene.start, pts[int(k)]))
        out.append((pts[int(k)], scene.goal))
    for _ in range(3):
        q = (float(rng.uniform(min(xs), max(xs))), float(rng.uniform(min(ys), max(ys))))
        out.append((scene.start, q))
    return out


def assert_same_as_full(scene: Scene, seed: int = 0) -> None:
    """Every query of :func:`_queries` gives the same (length, path) on both graphs, asked in one
    sequence on one lazy graph (its cache grows between the queries), and every node's neighbours
    are the full graph's."""
    lazy = VisibilityGraph(scene)
    untaut = VisibilityGraph(scene, taut=False)
    full = FullVisibilityGraph(scene)
    assert np.array_equal(lazy.nodes, full.nodes)
    for s, t in _queries(scene, np.random.default_rng(seed)):
        want = full.query(s, t)
        assert lazy.query(s, t) == want, (scene.name, s, t)
        assert untaut.query(s, t) == want, (scene.name, s, t)
    for k in range(len(lazy.nodes)):
        nb, w = lazy.neighbours(k)
        assert (nb.tolist(), w.tolist()) == _full_adjacency(full, k), (scene.name, k)


@settings(max_examples=120, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 14), p_convex=st.sampled_from([0.0, 0.5, 1.0]))
def test_lazy_graph_equals_full_graph_on_random_polygons(seed, n, p_convex):
    sc = _random_scene(seed, n, p_convex)
    if sc is not None:
        assert_same_as_full(sc, seed)


@settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1))
def test_lazy_graph_equals_full_graph_in_rooms_with_holes_and_islands(seed):
    assert_same_as_full(_random_room_scene(seed), seed)


@settings(max_examples=80, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1))
def test_lazy_graph_equals_full_graph_on_degenerate_integer_grids(seed):
    # paths along edges and through vertices, S/T on boundaries and vertices, many collinear vertices
    assert_same_as_full(_grid_scene(seed), seed)


def _with_collinear_vertices(scene: Scene) -> Scene:
    """The same obstacles with a vertex inserted in the middle of every edge (straight vertices)."""
    def split(ring):
        out = []
        for a, b in zip(ring, list(ring[1:]) + [ring[0]], strict=True):
            out += [a, ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)]
        return out
    return scene.replace(obstacles=tuple(Obstacle.of(split(o.shell), [split(h) for h in o.holes])
                                         for o in scene.obstacles))


@settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1))
def test_lazy_graph_equals_full_graph_with_collinear_vertices(seed):
    sc = _with_collinear_vertices(_grid_scene(seed))
    assert_same_as_full(sc, seed)
    # the midpoints are straight vertices, never nodes: the same length as without them
    assert shortest_path(sc)[0] == pytest.approx(shortest_path(_grid_scene(seed))[0], rel=1e-12)


@settings(max_examples=80, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(sc=adversarial_scenes())
def test_lazy_graph_equals_full_graph_on_adversarial_scenes(sc):
    # hooks, holes with S or T inside, combs, zigzags, nested cups; mirrored, rotated, scaled by
    # 1e-3..1e3 and shifted up to 1e6 (the tolerance grows with the coordinates)
    if sc is not None:
        assert_same_as_full(sc)


@settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(sc=st.one_of(scenes(), hard_scenes(), generated_scenes()))
def test_lazy_graph_equals_full_graph_on_the_shared_strategies(sc):
    # random fields with walled-in S or T (unreachable: both say inf), thin walls, the generators
    assert_same_as_full(sc)


def test_unreachable_verdicts_are_the_same():
    # the generators above must reach both verdicts, or the equality proves little about "unreachable"
    verdicts = set()
    for seed in range(40):
        sc = _random_room_scene(seed)
        a = VisibilityGraph(sc).query(sc.start, sc.goal)
        assert a == FullVisibilityGraph(sc).query(sc.start, sc.goal)
        verdicts.add(math.isinf(a[0]))
    assert verdicts == {True, False}


def test_copies_of_a_scene_scale_the_length():
    # mirrored, rotated by 90 degrees, scaled by 1000 and shifted: the same path, scaled
    sc = _random_room_scene(7)
    base = shortest_path(sc)[0]

    def f(p):
        return (-1000.0 * p[1] + 12345.0, -1000.0 * p[0] - 678.0)

    moved = Scene(f(sc.start), f(sc.goal),
                  [Obstacle.of([f(v) for v in o.shell], [[f(v) for v in h] for h in o.holes]) for o in sc.obstacles])
    assert shortest_path(moved)[0] == pytest.approx(1000.0 * base, rel=1e-9)


def test_prepare_shortest_paths_answers_many_queries():
    obstacles = [Obstacle.of(_square(1, -1, 3, 1)), Obstacle.of(_square(5, -3, 6, 3))]
    sp = VisibilityGraph(obstacles)
    assert sp.last_expanded == 0
    assert sp.query((0, 0), (4, 0))[0] == pytest.approx(2 + 2 * SQRT2, rel=1e-14)
    assert sp.last_expanded > 0
    # S -> (1,1) -> (5,3) [clears (3,1): y = 2 there] -> (6,3) -> T = (7,0)
    expected = SQRT2 + math.hypot(4, 2) + 1 + math.hypot(1, 3)
    assert sp.query((0, 0), (7, 0))[0] == pytest.approx(expected, rel=1e-14)
    # a World is accepted too, with the same answer
    from bugnav.world.world import World
    sc = Scene((0, 0), (7, 0), obstacles)
    assert VisibilityGraph(World(sc)).query((0, 0), (7, 0)) == sp.query((0, 0), (7, 0))
    # the mesh: the same length; of the two mirror-image paths (a tie) it may pick the other one
    got = prepare_shortest_paths(World(sc)).query((0, 0), (7, 0))
    assert got == prepare_shortest_paths(sc).query((0, 0), (7, 0))
    assert got[0] == sp.query((0, 0), (7, 0))[0]
    assert got[1] in (sp.query((0, 0), (7, 0))[1], [(x, -y) for x, y in sp.query((0, 0), (7, 0))[1]])
    assert shortest_path(World(sc)) == shortest_path(sc)


def test_untaut_search_keeps_the_neighbours_it_computed():
    # taut=False: every expanded node's whole neighbour list is computed once and kept for later queries
    obstacles = [Obstacle.of(_square(1, -1, 3, 1)), Obstacle.of(_square(5, -3, 6, 3))]
    sp = VisibilityGraph(obstacles, taut=False)
    assert sp.expanded == 0 and sp.links == 0
    a = sp.query((0, 0), (7, 0))
    first, links = sp.expanded, sp.links
    assert first > 0 and links > 0
    assert sp.query((0, 0), (7, 0)) == a and sp.links == links  # nothing recomputed
    assert a == VisibilityGraph(obstacles).query((0, 0), (7, 0))


def test_taut_search_keeps_its_windows_for_later_queries():
    # taut (the default): each expanded node's taut-window flood is kept; asking again floods nothing
    obstacles = [Obstacle.of(_square(1, -1, 3, 1)), Obstacle.of(_square(5, -3, 6, 3)),
                 Obstacle.of(_square(8, -1, 9, 2))]
    sp = VisibilityGraph(obstacles)
    assert sp.expanded == 0 and sp.links == 0
    a = sp.query((0, 0), (10, 0))
    kept, links = sp.expanded, sp.links
    assert kept == sp.last_expanded > 0 and links > 0
    assert sp.query((0, 0), (10, 0)) == a and (sp.expanded, sp.links) == (kept, links)  # all reused
    b = sp.query((10, 0.5), (0, -0.5))  # other windows, partly new floods
    fresh = VisibilityGraph(obstacles)
    assert b == fresh.query((10, 0.5), (0, -0.5)) == FullVisibilityGraph(obstacles).query((10, 0.5), (0, -0.5))
    assert sp.query((0, 0), (10, 0)) == a


def _query_sequence(scene: Scene, rng: np.random.Generator, n_random: int = 8) -> list[tuple]:
    """:func:`_queries` plus random point pairs of the box (either end possibly inside an obstacle),
    shuffled, then the first few again (the second time everything they need is kept)."""
    pts = [v for o in scene.obstacles for r in o.rings for v in r] + [scene.start, scene.goal]
    x0, x1 = min(p[0] for p in pts), max(p[0] for p in pts)
    y0, y1 = min(p[1] for p in pts), max(p[1] for p in pts)
    qs = _queries(scene, rng)
    for _ in range(n_random):
        a = (float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)))
        b = pts[int(rng.integers(len(pts)))] if rng.random() < 0.3 else (float(rng.uniform(x0, x1)),
                                                                         float(rng.uniform(y0, y1)))
        qs.append((a, b) if rng.random() < 0.5 else (b, a))
    order = rng.permutation(len(qs))
    qs = [qs[int(k)] for k in order]
    return qs + qs[: max(1, len(qs) // 3)]


def assert_sequence_equals_fresh(scene: Scene, seed: int) -> None:
    """Queries asked in a random order on one prepared graph (its kept floods growing between them)
    give, each, the answer of a freshly prepared graph and of the full graph, bit for bit."""
    sp = VisibilityGraph(scene)
    full = FullVisibilityGraph(scene)
    for s, t in _query_sequence(scene, np.random.default_rng(seed)):
        got = sp.query(s, t)
        assert got == VisibilityGraph(scene).query(s, t), (scene.name, s, t)
        assert got == full.query(s, t), (scene.name, s, t)


@settings(max_examples=80, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 14), p_convex=st.sampled_from([0.0, 0.5, 1.0]))
def test_query_sequences_equal_fresh_graphs_on_random_polygons(seed, n, p_convex):
    sc = _random_scene(seed, n, p_convex)
    if sc is not None:
        assert_sequence_equals_fresh(sc, seed)


@settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1))
def test_query_sequences_equal_fresh_graphs_in_rooms_and_on_degenerate_grids(seed):
    assert_sequence_equals_fresh(_random_room_scene(seed), seed)
    assert_sequence_equals_fresh(_grid_scene(seed), seed)
    assert_sequence_equals_fresh(_with_collinear_vertices(_grid_scene(seed)), seed)


@settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(sc=st.one_of(adversarial_scenes(), scenes(), hard_scenes()), seed=st.integers(0, 2**32 - 1))
def test_query_sequences_equal_fresh_graphs_on_adversarial_and_shared_scenes(sc, seed):
    if sc is not None:  # adversarial_scenes() gives None when its parameters make no valid scene
        assert_sequence_equals_fresh(sc, seed)


def test_start_outside_the_grid_box():
    # S and T far outside the obstacles' box (the flood starts inside it; outside, every node is tried)
    sc = Scene((-50, 0.5), (60, 0.25), [_square(0, 0, 1, 1), _square(3, -2, 4, 3)])
    assert_same_as_full(sc)
    assert VisibilityGraph(sc).query(sc.start, sc.goal) == FullVisibilityGraph(sc).query(sc.start, sc.goal)
    assert shortest_path(sc)[0] == pytest.approx(FullVisibilityGraph(sc).query(sc.start, sc.goal)[0], rel=1e-12)


# --------------------------------------------------------------------------------------------------
# Real maps (skipped without the shared data folder)
# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name,limit", [("arena", 20), ("den009d", 20), ("maze-100-1", 10), ("16room_000", 8)])
def test_lazy_graph_equals_full_graph_on_movingai_maps(name, limit):
    from bugnav.io.movingai import load_movingai

    m, s = map_files(name)
    scenes_ = load_movingai(m, s, limit=limit)
    lazy = VisibilityGraph(scenes_[0])
    full = FullVisibilityGraph(scenes_[0])
    for sc in scenes_:
        got = lazy.query(sc.start, sc.goal)
        assert got == full.query(sc.start, sc.goal), sc.name
        # any-angle Euclidean: between the straight line and the file's octile length (rounded)
        assert sc.D - 1e-9 <= got[0] <= sc.meta["octile_optimal"] + 1e-3
    # the same scenarios again, shuffled, on the graph that kept the floods above: the same answers
    rng = np.random.default_rng(0)
    for k in rng.permutation(len(scenes_)):
        sc = scenes_[int(k)]
        assert lazy.query(sc.start, sc.goal) == full.query(sc.start, sc.goal), sc.name
    for k in rng.choice(len(full.nodes), 40, replace=False):
        nb, w = lazy.neighbours(int(k))
        assert (nb.tolist(), w.tolist()) == _full_adjacency(full, int(k))


def test_random512_paths_are_valid_and_bounded():
    # too big for the full graph (minutes, gigabytes): each path is checked with shapely instead
    from bugnav.io.movingai import load_movingai

    m, s = map_files("random512-10-0")
    scenes_ = load_movingai(m, s, limit=3)
    sp = VisibilityGraph(scenes_[0])
    polys = [Polygon(o.shell, o.holes).buffer(-1e-7) for o in scenes_[0].obstacles]
    tree = shapely.STRtree(polys)
    for sc in scenes_:
        length, path = sp.query(sc.start, sc.goal)
        assert sc.D - 1e-9 <= length <= sc.meta["octile_optimal"] + 1e-3
        assert path[0] == sc.start and path[-1] == sc.goal
        assert length == pytest.approx(polyline_length(path), rel=1e-12)
        for a, b in zip(path, path[1:], strict=False):
            assert not len(tree.query(LineString([a, b]), predicate="intersects")), (sc.name, a, b)


@settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1))
def test_in_obstacle_through_the_grid_equals_the_scan_of_every_edge(seed):
    # the grid's point-in-material test against the plain scan of every edge, on random points and on
    # points at 0, 0.5, 0.99, 1.01 and 3 tolerances from vertices and edge midpoints (the boundary rule)
    from bugnav.optimal.visibility import _in_material

    rng = np.random.default_rng(seed)
    sc = (_random_room_scene, _grid_scene, lambda s: _with_collinear_vertices(_grid_scene(s)))[seed % 3](seed)
    g = VisibilityGraph(sc)
    v, nxt, tol = g._verts, g._nxt, g.tol.length
    lo, hi = v.min(axis=0), v.max(axis=0)
    pts = [rng.uniform(lo - 1, hi + 1) for _ in range(100)]
    for k in rng.integers(0, len(v), 60):
        a, b = v[k], v[nxt[k]]
        for d in (0.0, 0.5 * tol, 0.99 * tol, 1.01 * tol, 3 * tol):
            off = rng.normal(size=2)
            off /= np.hypot(*off)
            pts += [a + d * off, (a + b) / 2 + d * off, np.array([a[0], a[1] + d])]
    for p in pts:
        x, y = float(p[0]), float(p[1])
        assert g.in_obstacle((x, y)) == _in_material(x, y, v, nxt, tol), (sc.name, x, y)
