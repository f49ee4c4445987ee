"""Validation of a :class:`~bugnav.world.scene.Scene`: the geometric rules every world must obey.

:func:`validate_scene` raises :class:`~bugnav.errors.SceneError` with ONE line naming the source, the
item (obstacle index, ring, vertex) and the reason, for the first problem found; it returns ``None``
for a valid scene. Loading a scene file always calls it; Python users who build a ``Scene`` by hand
call it themselves.

Every comparison uses the scene's tolerance, ``Tolerance.for_points(scene.points())``
(see :mod:`bugnav.geometry.tolerance`); shapely 2 answers the exact predicates.

Rules, checked in this order (indices count from 0, in the order of ``scene.obstacles``):

0. at most ``max_vertices`` vertices in all (default :data:`MAX_VERTICES`, 1 000 000, or
   ``$BUGNAV_MAX_VERTICES``; see :func:`default_max_vertices`);
1. every coordinate of S, T and every vertex is finite, and within the supported range: |x|, |y| <=
   1e50 and <= 4.5e8 x the scene's extent (``MAX_COORDINATE``, ``MAX_OFFSET_RATIO``);
2. per ring (a closing repeat of the first vertex is dropped first): at least 3 distinct vertices,
   no zero-length edge, non-zero area, no spike (the boundary doubling back on itself), simple
   (``LinearRing.is_simple``; the reason comes from ``shapely.validation.explain_validity``);
3. no two edges of different places (a ring with itself at non-adjacent edges, a hole with its
   shell, two holes, two obstacles) come within ``tol.length`` of each other;
4. every hole lies inside its shell, no hole lies inside another hole, no obstacle lies inside
   another (an obstacle inside another's hole is allowed: a room's furniture);
5. S and T lie in free space: not inside an obstacle and not within ``tol.length`` of its boundary.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Sequence
from functools import cached_property

import numpy as np
import shapely
from shapely.geometry import LinearRing, Point, Polygon
from shapely.validation import explain_validity

from bugnav.errors import SceneError
from bugnav.geometry.grid import register_once
from bugnav.geometry.polygons import ring_neighbours, strip_closing_repeat
from bugnav.geometry.tolerance import MAX_COORDINATE, MAX_FLOAT_TOL, MAX_OFFSET_RATIO, Tolerance
from bugnav.world.arrays import SceneArrays
from bugnav.world.scene import Scene

# strip_closing_repeat (from bugnav.geometry.polygons) is exported here too: the scene file reader
# drops closing repeats by the same rule as the validation.
__all__ = ["validate_scene", "strip_closing_repeat", "MAX_VERTICES", "default_max_vertices"]
# The largest scene validated by default (vertices of every ring, in all).
MAX_VERTICES = 1_000_000
ENV_MAX_VERTICES = "BUGNAV_MAX_VERTICES"


def default_max_vertices() -> int:
    """The vertex limit in force: ``$BUGNAV_MAX_VERTICES`` if set, else :data:`MAX_VERTICES`."""
    env = os.environ.get(ENV_MAX_VERTICES, "").strip()
    if not env:
        return MAX_VERTICES
    try:
        v = int(env)
    except ValueError:
        raise SceneError(f"{ENV_MAX_VERTICES}={env!r}: expected a whole number") from None
    if v < 1:
        raise SceneError(f"{ENV_MAX_VERTICES}={env!r}: must be >= 1")
    return v


def vertex_limit_reason(n: int, limit: int) -> str:
    return (f"{n:,} vertices in all, more than the limit of {limit:,} "
            f"(set {ENV_MAX_VERTICES} or pass max_vertices= to raise it)")


class _Problem(Exception):
    """Internal: the first problem found (message without the source)."""


def _num(v: float) -> str:
    return f"{v:.10g}"


def _pt(p: Sequence[float]) -> str:
    return f"({_num(p[0])}, {_num(p[1])})"


def _ring_label(oi: int, ri: int, has_holes: bool) -> str:
    if ri == 0:
        return f"obstacle {oi}: shell" if has_holes else f"obstacle {oi}"
    return f"obstacle {oi}: hole {ri - 1}"


def _point_label(scene: Scene, k: int) -> str:
    """The item of flat point ``k`` of ``scene.points()`` (start, goal, then every ring's vertices)."""
    if k == 0:
        return "start"
    if k == 1:
        return "goal"
    k -= 2
    for oi, obs in enumerate(scene.obstacles):
        for ri, ring in enumerate(obs.rings):
            if k < len(ring):
                return f"{_ring_label(oi, ri, bool(obs.holes))}: vertex {k}"
            k -= len(ring)
    raise IndexError(k)


def _check_count(scene: Scene, limit: int, arrays: SceneArrays | None = None) -> int:
    n = len(arrays.points) if arrays is not None else sum(len(r) for o in scene.obstacles for r in o.rings)
    if n > limit:
        raise _Problem(f"obstacles: {vertex_limit_reason(n, limit)}")
    return n


def _all_points(scene: Scene, arrays: SceneArrays | None) -> np.ndarray:
    """(2 + N, 2): S, T and every vertex, in the order of ``scene.points()``."""
    if arrays is None:
        return np.array(scene.points(), dtype=float).reshape(-1, 2)
    return np.concatenate([np.array([scene.start, scene.goal], dtype=float), arrays.points])


def _check_finite(scene: Scene, arrays: SceneArrays | None = None) -> None:
    """Rule 1: finite coordinates (vectorised); the range is :func:`_check_range`."""
    pts = _all_points(scene, arrays)
    fin = np.isfinite(pts).all(axis=1)
    if not fin.all():
        k = int(np.flatnonzero(~fin)[0])
        raise _Problem(f"{_point_label(scene, k)}: non-finite coordinate {_pt(pts[k])}")


def _check_range(scene: Scene, arrays: SceneArrays | None = None) -> None:
    """Rule 1b: the supported coordinate range (:mod:`bugnav.geometry.tolerance`): every |coordinate|
    at most MAX_COORDINATE, and at most MAX_OFFSET_RATIO x the scene's extent (further from the origin
    the float spacing is coarser than 1e-4 of the scene). Names the item with the largest |coordinate|."""
    a = _all_points(scene, arrays)
    k = int(np.argmax(np.abs(a).max(axis=1)))
    p = (float(a[k, 0]), float(a[k, 1]))
    big = float(np.abs(a[k]).max())
    if big > MAX_COORDINATE:
        raise _Problem(f"{_point_label(scene, k)}: coordinate {_pt(p)} outside the supported range "
                       f"|x|, |y| <= {MAX_COORDINATE:g}")
    extent = max(1.0, float(np.hypot(*(a.max(axis=0) - a.min(axis=0)))))
    if big > MAX_OFFSET_RATIO * extent:
        raise _Problem(f"{_point_label(scene, k)}: coordinate {_pt(p)} too far from the origin for a scene of extent "
                       f"{_num(extent)}: |x|, |y| <= {MAX_OFFSET_RATIO:.3g} x extent = "
                       f"{_num(MAX_OFFSET_RATIO * extent)} (beyond it the float spacing is coarser than "
                       f"{MAX_FLOAT_TOL:g} of the extent; move the scene nearer the origin)")


def _explain(reason: str) -> str:
    """shapely's 'Self-intersection[2 3]' -> 'Self-intersection at (2, 3)'."""
    m = re.fullmatch(r"\s*(.*?)\s*\[\s*(\S+)\s+(\S+)\s*\]\s*", reason)
    if not m:
        return reason
    try:
        return f"{m.group(1)} at {_pt((float(m.group(2)), float(m.group(3))))}"
    except ValueError:
        return reason


def _check_ring(label: str, pts: list[tuple[float, float]], tol: Tolerance) -> None:
    distinct = len(set(pts))
    if distinct < 3:
        raise _Problem(f"{label}: fewer than 3 distinct vertices (got {distinct})")
    a = np.asarray(pts, dtype=float)
    n = len(a)
    nxt = np.roll(a, -1, axis=0)
    d = nxt - a
    seg_len = np.hypot(d[:, 0], d[:, 1])
    short = np.flatnonzero(seg_len <= tol.length)
    if short.size:
        j = int(short[0])
        raise _Problem(f"{label}: zero-length edge between vertices {j} and {(j + 1) % n} "
                       f"(repeated vertex {_pt(pts[j])})")
    # All vertices on one line (within the tolerance): the ring encloses nothing.
    far = int(np.argmax(np.hypot(a[:, 0] - a[0, 0], a[:, 1] - a[0, 1])))
    axis = a[far] - a[0]
    off = np.abs(axis[0] * (a[:, 1] - a[0, 1]) - axis[1] * (a[:, 0] - a[0, 0])) / math.hypot(*axis)
    if float(off.max()) <= tol.length:
        raise _Problem(f"{label}: zero area (all vertices on one line)")
    # Spike: at vertex j the boundary turns back on itself (incoming and outgoing edges antiparallel).
    d_in = np.roll(d, 1, axis=0)  # edge (j-1 -> j)
    len_in = np.roll(seg_len, 1)
    cross = d_in[:, 0] * d[:, 1] - d_in[:, 1] * d[:, 0]
    dot = d_in[:, 0] * d[:, 0] + d_in[:, 1] * d[:, 1]
    spike = np.flatnonzero((np.abs(cross) <= math.sin(tol.angle) * len_in * seg_len) & (dot < 0))
    if spike.size:
        j = int(spike[0])
        raise _Problem(f"{label}: self-intersecting ring (the boundary doubles back on itself at "
                       f"vertex {j} {_pt(pts[j])})")
    ring = LinearRing(a)
    if not ring.is_simple:
        raise _Problem(f"{label}: self-intersecting ring ({_explain(explain_validity(Polygon(a)))})")


class _Rings:
    """Every ring of the scene (closing repeats dropped), flat: ring k's vertices are
    ``pts[start[k] : start[k] + count[k]]``; it is ring ``index[k]`` (0 = shell) of obstacle ``owner[k]``.
    ``stripped``: whether any closing repeat was dropped (if not, the rings are the scene's own)."""

    def __init__(self, pts: np.ndarray, start: np.ndarray, count: np.ndarray, owner: np.ndarray,
                 index: np.ndarray, n_obstacles: int, stripped: bool):
        self.pts, self.start, self.count, self.owner, self.index = pts, start, count, owner, index
        self.n_obstacles = n_obstacles
        self.stripped = stripped
        self.rings_of = np.bincount(owner, minlength=n_obstacles) if len(owner) else np.zeros(n_obstacles, int)

    @staticmethod
    def of(scene: Scene, tol: Tolerance, arrays: SceneArrays | None = None) -> _Rings:
        """The rings of ``scene`` without closing repeats (:func:`strip_closing_repeat`'s rule,
        vectorised: a ring whose closing distance is within 1e-9 of the tolerance asks it)."""
        a = SceneArrays.of(scene) if arrays is None else arrays
        pts, start, count = a.points, a.ring_start, a.ring_count
        drop = np.zeros(len(start), dtype=bool)
        two = np.flatnonzero(count > 1)
        if two.size:
            f, last = start[two], start[two] + count[two] - 1
            d = np.hypot(pts[f, 0] - pts[last, 0], pts[f, 1] - pts[last, 1])
            drop[two] = d <= tol.length
            for j in np.flatnonzero(np.abs(d - tol.length) <= 1e-9 * tol.length).tolist():
                p, q = pts[f[j]], pts[last[j]]
                drop[two[j]] = math.hypot(float(p[0]) - float(q[0]), float(p[1]) - float(q[1])) <= tol.length
        if drop.any():
            keep = np.ones(len(pts), dtype=bool)
            keep[(start + count - 1)[drop]] = False
            pts = pts[keep]
            count = count - drop
            start = np.zeros(len(count), dtype=np.int64)
            if len(count) > 1:
                np.cumsum(count[:-1], out=start[1:])
        return _Rings(pts, start, count, a.ring_owner, a.ring_index, a.n_obstacles, bool(drop.any()))

    @cached_property
    def cleaned(self) -> list[list[list[tuple[float, float]]]]:
        """Per obstacle, its rings as lists of (x, y) (for the messages and the one-by-one checks)."""
        out: list[list[list[tuple[float, float]]]] = [[] for _ in range(self.n_obstacles)]
        for k in range(len(self.start)):
            out[int(self.owner[k])].append(self.ring_points(k))
        return out

    def ring_points(self, k: int) -> list[tuple[float, float]]:
        a = int(self.start[k])
        return [(x, y) for x, y in self.pts[a:a + int(self.count[k])].tolist()]

    def vertex_ring(self) -> np.ndarray:
        return np.repeat(np.arange(len(self.start)), self.count)

    def next_vertex(self) -> np.ndarray:
        return ring_neighbours(self.count)[0]

    def label(self, k: int) -> str:
        oi = int(self.owner[k])
        return _ring_label(oi, int(self.index[k]), int(self.rings_of[oi]) > 1)


def _per_ring_reducer(start: np.ndarray, count: np.ndarray, rid: np.ndarray, n_rings: int):
    """``reduce(op, values, empty)``: ``op`` over each ring's values (rings stored one after the
    other), ``empty`` for a ring without vertices (reduceat where every ring has one, else ufunc.at)."""
    def reduce(op, values, empty):
        if (count > 0).all():
            return op.reduceat(values, start)
        out = np.full(n_rings, empty, dtype=values.dtype)
        op.at(out, rid, values)
        return out

    return reduce


def _suspicious_rings(r: _Rings, tol: Tolerance, simple: bool = True) -> np.ndarray:
    """A vectorised screen over all rings at once: True for every ring :func:`_check_ring` might reject
    (a superset: the same tests with doubled thresholds), so only those are checked one by one.
    ``simple=False`` leaves out shapely's is_simple (quadratic on long thin edges): the cheap tests only."""
    start, count, pts = r.start, r.count, r.pts
    n_rings = len(start)
    bad = count < 3
    if n_rings == 0 or pts.size == 0:
        return bad
    rid = r.vertex_ring()
    idx = np.arange(len(pts))
    pos = idx - start[rid]
    nxt_i = r.next_vertex()
    prv_i = np.where(pos == 0, start[rid] + count[rid] - 1, idx - 1)
    d = pts[nxt_i] - pts
    seg_len = np.hypot(d[:, 0], d[:, 1])
    per_ring = _per_ring_reducer(start, count, rid, n_rings)
    bad |= per_ring(np.logical_or, seg_len <= 2 * tol.length, False)
    d_in = pts - pts[prv_i]
    len_in = seg_len[prv_i]
    cross = d_in[:, 0] * d[:, 1] - d_in[:, 1] * d[:, 0]
    dot = d_in[:, 0] * d[:, 0] + d_in[:, 1] * d[:, 1]
    bad |= per_ring(np.logical_or, (np.abs(cross) <= 2 * math.sin(tol.angle) * len_in * seg_len) & (dot < 0), False)
    # collinear: the distance of every vertex from the line through the first and the farthest vertex
    first = pts[start[rid]]
    d0 = np.hypot(pts[:, 0] - first[:, 0], pts[:, 1] - first[:, 1])
    order = np.lexsort((-d0, rid))  # stable: the first farthest vertex of each ring, as np.argmax picks
    nonempty = count > 0
    far = np.zeros(n_rings, dtype=np.int64)
    far[nonempty] = order[start[nonempty]]
    axis = pts[far[rid]] - first
    alen = np.hypot(axis[:, 0], axis[:, 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        off = np.abs(axis[:, 0] * (pts[:, 1] - first[:, 1]) - axis[:, 1] * (pts[:, 0] - first[:, 0])) / alen
    off = np.where(alen > 0, off, 0.0)
    off_max = per_ring(np.maximum, off, 0.0)
    bad |= off_max <= 2 * tol.length
    ok = np.flatnonzero(~bad)
    if ok.size and simple:
        keep = np.isin(rid, ok)
        kept, dense = np.unique(rid[keep], return_inverse=True)  # shapely wants indices 0..k-1
        rings = shapely.linearrings(pts[keep], indices=dense)
        simple = shapely.is_simple(rings)
        bad[kept[~simple]] = True
    return bad


def _check_rings(r: _Rings, tol: Tolerance) -> _Rings:
    """Rule 2 for every ring."""
    for k in np.flatnonzero(_suspicious_rings(r, tol)):
        _check_ring(r.label(int(k)), r.ring_points(int(k)), tol)
    return r


def _check_proximity(r: _Rings, tol: Tolerance) -> None:
    """Rule 3: edges of different places never come within ``tol.length`` of each other."""
    if len(r.pts) == 0:
        return
    rid = r.vertex_ring()
    ob, rg = r.owner[rid], r.index[rid]
    ix = np.arange(len(r.pts)) - r.start[rid]
    rn = r.count[rid]
    segs = shapely.linestrings(np.stack([r.pts, r.pts[r.next_vertex()]], axis=1))
    tree = shapely.STRtree(segs)
    i, j = tree.query(segs, predicate="dwithin", distance=tol.length)
    keep = i < j
    i, j = i[keep], j[keep]
    same_ring = rid[i] == rid[j]
    gap = np.abs(ix[i] - ix[j])
    adjacent = same_ring & ((gap == 1) | (gap == rn[i] - 1))
    i, j = i[~adjacent], j[~adjacent]
    if i.size == 0:
        return
    same_ring = rid[i] == rid[j]
    same_obs = ob[i] == ob[j]
    # Report order: lowest obstacle first; within one obstacle before between obstacles.
    key = np.where(same_obs, 0, 1) + 2 * np.minimum(ob[i], ob[j])
    k = int(np.lexsort((np.maximum(ob[i], ob[j]), key))[0])
    a, b = int(i[k]), int(j[k])
    where = shapely.shortest_line(segs[a], segs[b])
    near = _pt(shapely.get_coordinates(where)[0])
    dist = float(shapely.distance(segs[a], segs[b]))
    how = "touch" if dist == 0.0 else f"are {_num(dist)} apart, closer than the tolerance {_num(tol.length)}"
    oa, ob_ = int(ob[a]), int(ob[b])
    cleaned = r.cleaned
    if same_ring[k]:
        raise _Problem(f"{r.label(int(rid[a]))}: self-intersecting ring (edges {int(ix[a])} and {int(ix[b])} "
                       f"{how} near {near})")
    if same_obs[k]:
        ra, rb = sorted((int(rg[a]), int(rg[b])))
        pa, pb = Polygon(cleaned[oa][ra]), Polygon(cleaned[oa][rb])
        if ra == 0:
            if dist == 0.0 and not pa.covers(pb):
                raise _Problem(f"obstacle {oa}: hole {rb - 1} crosses the shell near {near}")
            raise _Problem(f"obstacle {oa}: hole {rb - 1} and the shell {how} near {near}")
        if dist == 0.0 and shapely.relate_pattern(pa, pb, "T********"):
            how = "overlap"
        raise _Problem(f"obstacle {oa}: holes {ra - 1} and {rb - 1} {how} near {near}")
    lo, hi = sorted((oa, ob_))
    if dist == 0.0:
        pa, pb = _polygon(cleaned[lo]), _polygon(cleaned[hi])
        if shapely.relate_pattern(pa, pb, "T********"):
            how = "overlap"
    raise _Problem(f"obstacles {lo} and {hi} {how} near {near}")


def _polygon(rings: list[list[tuple[float, float]]]) -> Polygon:
    return Polygon(rings[0], rings[1:])


def _first_pair(geoms: np.ndarray, probes: np.ndarray | None = None) -> tuple[int, int] | None:
    """The lowest pair (i < j) of intersecting geometries, if any.

    ``probes``: one vertex of each geometry (an (n, 2) array), given when no two boundaries touch (the
    sweep certified it): then two polygons intersect exactly when one contains the other's probe, a
    point-in-polygon test on prepared polygons instead of GEOS's general 'intersects' (which, for a
    big polygon, such as a map's frame, against thousands of small ones, costs minutes)."""
    if len(geoms) < 2:
        return None
    tree = shapely.STRtree(geoms)
    if probes is None:
        a, b = tree.query(geoms, predicate="intersects")
    else:
        a, b = tree.query(geoms)  # bounding boxes only
        keep = a < b
        a, b = a[keep], b[keep]
        shapely.prepare(geoms)
        hit = (shapely.contains_xy(geoms[a], probes[b, 0], probes[b, 1])
               | shapely.contains_xy(geoms[b], probes[a, 0], probes[a, 1]))
        a, b = a[hit], b[hit]
    keep = a < b
    if not keep.any():
        return None
    a, b = a[keep], b[keep]
    k = int(np.lexsort((b, a))[0])
    return int(a[k]), int(b[k])


def _check_containment(r: _Rings, certified: bool = False) -> np.ndarray:
    """Rule 4 (edges are already known not to come near each other, so 'intersects' means 'inside').
    Returns the obstacles as an array of shapely polygons. ``certified``: the sweep has shown that no
    two rings touch and every ring is simple, so a hole lies inside its shell when its first vertex
    does, and every polygon is valid (GEOS's validity test, quadratic on long thin edges, is skipped)."""
    n_obs = r.n_obstacles
    rings = shapely.linearrings(r.pts, indices=r.vertex_ring()) if len(r.pts) else np.array([], dtype=object)
    shells = rings[r.index == 0] if len(rings) else rings
    polys = shapely.polygons(shells) if n_obs else np.array([], dtype=object)
    for oi in np.flatnonzero(np.bincount(r.owner, minlength=n_obs) > 1) if n_obs else ():
        oi = int(oi)
        holes = rings[(r.owner == oi) & (r.index > 0)]
        hole_polys = shapely.polygons(holes)
        if certified:
            shapely.prepare(polys[oi])
            first = r.pts[r.start[(r.owner == oi) & (r.index > 0)]]
            inside = shapely.contains_xy(polys[oi], first[:, 0], first[:, 1])
        else:
            inside = shapely.contains(polys[oi], hole_polys)
        if not inside.all():
            raise _Problem(f"obstacle {oi}: hole {int(np.flatnonzero(~inside)[0])} is not inside the shell")
        pair = _first_pair(hole_polys, r.pts[r.start[(r.owner == oi) & (r.index > 0)]] if certified else None)
        if pair:
            x, y = pair
            inner, outer = (x, y) if hole_polys[y].contains(hole_polys[x]) else (y, x)
            raise _Problem(f"obstacle {oi}: holes {x} and {y} overlap "
                           f"(hole {inner} lies inside hole {outer})")
        polys[oi] = shapely.polygons(shells[oi], holes=holes)
    valid = np.ones(len(polys), dtype=bool) if certified else shapely.is_valid(polys)
    if not valid.all():
        oi = int(np.flatnonzero(~valid)[0])
        raise _Problem(f"obstacle {oi}: invalid polygon ({_explain(explain_validity(polys[oi]))})")
    pair = _first_pair(polys, r.pts[r.start[r.index == 0]] if certified else None)
    if pair:
        x, y = pair
        inner, outer = (x, y) if polys[y].contains(polys[x]) else (y, x)
        raise _Problem(f"obstacles {x} and {y} overlap (obstacle {inner} lies inside obstacle {outer})")
    return polys


def _check_free(scene: Scene, polys: np.ndarray, tol: Tolerance, r: _Rings | None = None) -> None:
    """Rule 5: S and T in free space, not on a boundary. ``r``: the rings ``polys`` were built from;
    given, shapely sees only the obstacles within float reach of S or T (the same verdicts)."""
    if len(polys) == 0:
        return
    every = np.arange(len(polys))
    screen = r is not None and len(r.pts) > 0
    if screen:  # float screening over the rings' edges: shapely is asked only where it may say yes
        P = r.pts
        Q = P[r.next_vertex()]
        owner = r.owner[r.vertex_ring()]
        lo = np.full((len(polys), 2), np.inf)
        hi = np.full((len(polys), 2), -np.inf)
        np.minimum.at(lo, owner, P)
        np.maximum.at(hi, owner, P)
        big = float(np.abs(P).max())
    bounds = None if screen else shapely.boundary(polys)
    for label, p in (("start", scene.start), ("goal", scene.goal)):
        near = inbox = every
        if screen:
            px, py = float(p[0]), float(p[1])
            d = np.full(len(polys), np.inf)
            np.minimum.at(d, owner, _point_segment_distances(px, py, P, Q))
            slack = 1e-9 * (tol.length + big + abs(px) + abs(py))
            near = np.flatnonzero(~(d > tol.length + slack))  # GEOS's distance is within rounding of d
            inbox = np.flatnonzero((lo[:, 0] <= px) & (px <= hi[:, 0]) & (lo[:, 1] <= py) & (py <= hi[:, 1]))
        bnd = bounds[near] if bounds is not None else shapely.boundary(polys[near])
        on = near[shapely.distance(bnd, Point(p)) <= tol.length]
        if on.size:
            raise _Problem(f"{label} {_pt(p)} is on the boundary of obstacle {int(on[0])}")
        inside = inbox[shapely.contains_xy(polys[inbox], p[0], p[1])]
        if inside.size:
            raise _Problem(f"{label} {_pt(p)} is inside obstacle {int(inside[0])}")


def _point_segment_distances(px: float, py: float, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Float distances from (px, py) to the segments a[i]-b[i] (for screening, not for verdicts)."""
    d = b - a
    den = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((px - a[:, 0]) * d[:, 0] + (py - a[:, 1]) * d[:, 1]) / den
    t = np.where(den > 0.0, np.clip(t, 0.0, 1.0), 0.0)
    return np.hypot(a[:, 0] + t * d[:, 0] - px, a[:, 1] + t * d[:, 1] - py)


def validate_scene(scene: Scene, source: str = "<scene>", *, max_vertices: int | None = None) -> None:
    """Raise :class:`SceneError` (``"<source>: <item>: <reason>"``) if ``scene`` breaks a rule.

    ``max_vertices``: the largest number of vertices accepted (default: :func:`default_max_vertices`).

    >>> from bugnav.world.scene import Scene
    >>> validate_scene(Scene((0, 0), (10, 0), [[(4, -1), (6, -1), (6, 1), (4, 1)]]))
    >>> validate_scene(Scene((5, 0), (10, 0), [[(4, -1), (6, -1), (6, 1), (4, 1)]]), "demo")
    Traceback (most recent call last):
    ...
    bugnav.errors.SceneError: demo: start (5, 0) is inside obstacle 0
    """
    scene_polygons_checked(scene, source, max_vertices=max_vertices)


def scene_polygons_checked(scene: Scene, source: str = "<scene>", *, max_vertices: int | None = None,
                           arrays: SceneArrays | None = None) -> tuple[np.ndarray | None, bool]:
    """:func:`validate_scene`, returning what it built: the obstacles as shapely polygons (an object
    array) and whether they are the scene's own rings (no closing repeat was dropped), in which case
    they are :func:`bugnav.world.shapes.scene_polygons` (the bounds' metrics reuse them). A scene the
    fast certificate accepts builds no polygon: ``(None, False)``.
    ``arrays``: the scene's :class:`~bugnav.world.arrays.SceneArrays`, if already read."""
    limit = default_max_vertices() if max_vertices is None else max_vertices
    try:
        _check_count(scene, limit, arrays)
        a = SceneArrays.of(scene) if arrays is None else arrays
        if not (a.finite and a.magnitude <= MAX_COORDINATE
                and a.magnitude <= (1.0 - 1e-12) * MAX_OFFSET_RATIO * a.scale):  # else ask the checks
            _check_finite(scene, a)
            _check_range(scene, a)
        tol = a.tol
        if FAST_CERTIFICATE and _HAVE_NUMBA and len(a.points) >= max(3, GRID_MIN_VERTICES) and fast_certifies(scene, a):
            return None, False  # valid (certified in one compiled pass, see "The fast certificate" below)
        rings = _Rings.of(scene, tol, a)
        certified: bool | None = False
        if not _suspicious_rings(rings, tol, simple=False).any():
            if len(rings.pts) >= GRID_MIN_VERTICES:
                certified = grid_certifies(rings, tol)
            if not certified and len(rings.pts) >= SWEEP_MIN_VERTICES:
                certified = sweep_certifies(rings, tol)
        if certified:
            # rules 2 and 3 hold (certified in about linear time); see "The grid" and "The sweep" below
            polys = _check_containment(rings, certified=True)
        else:  # the exact path: every verdict and message comes from it
            _check_rings(rings, tol)
            _check_proximity(rings, tol)
            polys = _check_containment(rings)
        _check_free(scene, polys, tol, rings)
    except _Problem as p:
        raise SceneError(f"{source}: {p}") from None
    return polys, not rings.stripped


# ----------------------------------------------------------------------------------------------------
# The grid: a certificate of rules 2 and 3 for scenes of any size, in time about linear in the edges
# ----------------------------------------------------------------------------------------------------
#
# The edges are registered in a uniform grid (each widened by 2 tol.length, bugnav.geometry.grid), and
# every pair of edges sharing a cell that are not neighbours on one ring is measured in floats (a
# proper crossing, or the least endpoint-to-segment distance). If every pair is farther apart than
# 2 tol.length, no two such edges come within tol.length (the float error is far below the tolerance,
# which is at least 1000 machine epsilons of the largest coordinate): rules 2 and 3 hold, given the
# vectorised screen of _suspicious_rings (no spike, no zero-length edge, non-zero area). Otherwise,
# or when the cells hold too many pairs (long edges crossing crowded cells), it does not certify and
# validation takes the sweep or the exact path, so verdicts and messages stay the exact path's.

GRID_MIN_VERTICES = 0  # tests raise it to force the exact path
GRID_MAX_PAIRS_PER_EDGE = 64


def _pairs_sharing_cells(cstart: np.ndarray, cseg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every pair (i, j) of segments listed in one cell (i before j in the cell's list)."""
    cell_of = np.repeat(np.arange(len(cstart) - 1), np.diff(cstart))
    after = cstart[cell_of + 1] - np.arange(len(cseg)) - 1  # entries after each entry in its cell
    left = np.repeat(np.arange(len(cseg)), after)
    first = np.cumsum(after) - after
    right = left + 1 + (np.arange(len(left)) - np.repeat(first, after))
    return cseg[left], cseg[right]


def _seg_distances(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Float distances between segments a[i]-b[i] and c[i]-d[i] (0 for a proper crossing)."""
    def orient(p, q, r):
        return (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])

    def pseg(p, s, e):
        v = e - s
        den = v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((p[:, 0] - s[:, 0]) * v[:, 0] + (p[:, 1] - s[:, 1]) * v[:, 1]) / den
        t = np.where(den > 0.0, np.clip(t, 0.0, 1.0), 0.0)
        return np.hypot(s[:, 0] + t * v[:, 0] - p[:, 0], s[:, 1] + t * v[:, 1] - p[:, 1])

    o1, o2 = np.sign(orient(a, b, c)), np.sign(orient(a, b, d))
    o3, o4 = np.sign(orient(c, d, a)), np.sign(orient(c, d, b))
    crossing = (o1 * o2 < 0) & (o3 * o4 < 0)
    dist = np.minimum(np.minimum(pseg(a, c, d), pseg(b, c, d)), np.minimum(pseg(c, a, b), pseg(d, a, b)))
    return np.where(crossing, 0.0, dist)


def grid_certifies(r: _Rings, tol: Tolerance) -> bool | None:
    """True if no two edges that are not neighbours on one ring come within 2 tol.length (see "The
    grid" above); False if some pair may; None if the grid holds too many pairs to decide cheaply."""
    from bugnav.geometry.grid import register_segments

    P = r.pts
    n = len(P)
    if n < 3:
        return False
    nxt = r.next_vertex()
    Q = P[nxt]
    near = 2.0 * tol.length
    lo, hi = P.min(axis=0), P.max(axis=0)
    span = np.maximum(hi - lo, near)
    length = np.hypot(Q[:, 0] - P[:, 0], Q[:, 1] - P[:, 1])
    cs = max(float(np.median(length)), math.sqrt(float(span[0] * span[1]) / n), 4.0 * near)
    nx = int(min(max(1, math.ceil(float(span[0]) / cs) + 1), 1 << 12))
    ny = int(min(max(1, math.ceil(float(span[1]) / cs) + 1), 1 << 12))
    cs = max(cs, float(span[0]) / (nx - 1) if nx > 1 else cs, float(span[1]) / (ny - 1) if ny > 1 else cs)
    edges = np.hstack([P, Q])
    cstart, cseg = register_segments(edges, np.arange(n), float(lo[0]) - near, float(lo[1]) - near, cs, nx, ny,
                                     near)
    per_cell = np.diff(cstart)
    if float((per_cell * (per_cell - 1) // 2).sum()) > GRID_MAX_PAIRS_PER_EDGE * n:
        return None
    if _HAVE_NUMBA:  # the same pairs and test, one compiled loop (no pair arrays)
        return bool(cells_apart(cstart, cseg, np.ascontiguousarray(P, dtype=np.float64),
                                np.ascontiguousarray(nxt, dtype=np.int64), near))
    i, j = _pairs_sharing_cells(cstart, cseg)
    keep = (nxt[i] != j) & (nxt[j] != i)
    i, j = i[keep], j[keep]
    if i.size == 0:
        return True
    return bool((_seg_distances(P[i], Q[i], P[j], Q[j]) > near).all())


# ----------------------------------------------------------------------------------------------------
# The sweep: an O(n log n) certificate that no two edges of different places come near each other
# ----------------------------------------------------------------------------------------------------
#
# Rules 2 (simple rings) and 3 (no contacts) are answered exactly by shapely: GEOS's is_simple and
# an STRtree 'dwithin' query over all edges. Both test every pair of edges whose bounding boxes
# overlap, which is quadratic for long thin edges (a star polygon of 25 000 vertices: 350 s). For
# big scenes a sweep line first tries to certify, in O(n log n), that no two edges that are not
# neighbours on one ring come within 2 tol.length of each other; only when it cannot (the scene has
# a problem, or is within twice the tolerance of having one) does validation take the exact path, so
# verdicts and messages are the exact path's. The certificate is the conjunction of
#
# 1. a Shamos-Hoey sweep in x (segments in a treap ordered along the sweep line; each new pair of
#    neighbours is tested): no two non-neighbouring edges intersect or come within 2 tol;
# 2. at every vertex v, during that sweep, the nearest edges above and below v (v's own edges are
#    not in the tree then) are farther than 2 tol; the same in a sweep in y;
# 3. no two vertices are within 2 tol (a uniform hash of cells of side 2 tol).
#
# If an edge s and a non-neighbouring edge t are within d <= tol, the closest points include an
# endpoint w of one of them; then the vertical or the horizontal line through w meets the other edge
# within sqrt(2) d of w (caught by 2. in the x or the y sweep: the nearest edge in that direction is
# at most that far), or an endpoint of the other edge is within sqrt(2) d of w (caught by 3.).
# Comparisons that the float arithmetic cannot decide involve points within 2 tol of a segment:
# they end the sweep with "not certified" (a false alarm costs only time).

SWEEP_MIN_VERTICES = 4000  # smaller scenes take the exact path directly (it is fast there)

try:
    import numba as _numba

    _HAVE_NUMBA = not os.environ.get("BUGNAV_NO_NUMBA")
except ImportError:  # pragma: no cover
    _numba = None
    _HAVE_NUMBA = False


def _jit(f):
    return _numba.njit(cache=True)(f) if _HAVE_NUMBA else f


@_jit
def orient(ax, ay, bx, by, px, py):
    return (bx - ax) * (py - ay) - (by - ay) * (px - ax)

@_jit
def pseg(px, py, ax, ay, bx, by):
    dx, dy = bx - ax, by - ay
    den = dx * dx + dy * dy
    t = 0.0
    if den > 0.0:
        t = ((px - ax) * dx + (py - ay) * dy) / den
        t = min(1.0, max(0.0, t))
    ex, ey = ax + t * dx - px, ay + t * dy - py
    return math.sqrt(ex * ex + ey * ey)

@_jit
def segdist(ax, ay, bx, by, cx, cy, dx, dy):
    o1 = orient(ax, ay, bx, by, cx, cy)
    o2 = orient(ax, ay, bx, by, dx, dy)
    o3 = orient(cx, cy, dx, dy, ax, ay)
    o4 = orient(cx, cy, dx, dy, bx, by)
    if ((o1 > 0 and o2 < 0) or (o1 < 0 and o2 > 0)) and ((o3 > 0 and o4 < 0) or (o3 < 0 and o4 > 0)):
        return 0.0
    return min(min(pseg(ax, ay, cx, cy, dx, dy), pseg(bx, by, cx, cy, dx, dy)),
               min(pseg(cx, cy, ax, ay, bx, by), pseg(dx, dy, ax, ay, bx, by)))

@_jit
def side(seg, px, py, qx, qy, L, R, near):
    """+1 if point p lies above segment seg at the sweep position, -1 below, 0 undecidable
    (p within `near` of seg). (qx, qy): the other end of the segment being placed, for ties at a
    shared left endpoint; NaN when p is a lone vertex."""
    ax, ay, bx, by = L[seg, 0], L[seg, 1], R[seg, 0], R[seg, 1]
    length = math.sqrt((bx - ax) ** 2 + (by - ay) ** 2)
    o = orient(ax, ay, bx, by, px, py)
    if o > near * length:
        return 1
    if o < -near * length:
        return -1
    if px == ax and py == ay and not math.isnan(qx):  # a shared left endpoint: compare directions
        o2 = orient(ax, ay, bx, by, qx, qy)
        qlen = math.sqrt((qx - px) ** 2 + (qy - py) ** 2)
        if o2 > 1e-12 * length * qlen:
            return 1
        if o2 < -1e-12 * length * qlen:
            return -1
        return 0
    if pseg(px, py, ax, ay, bx, by) <= 2.0 * near:
        return 0
    # within `near` of the line but over 2 near from the segment: p lies beyond one end of a steep
    # segment (its x inside the segment's x range), so its height alone orders it
    return 1 if py > max(ay, by) else -1

@_jit
def rotate_up(x, lc, rc, par, root):
    p = par[x]
    g = par[p]
    if lc[p] == x:
        lc[p] = rc[x]
        if rc[x] >= 0:
            par[rc[x]] = p
        rc[x] = p
    else:
        rc[p] = lc[x]
        if lc[x] >= 0:
            par[lc[x]] = p
        lc[x] = p
    par[p] = x
    par[x] = g
    if g < 0:
        root[0] = x
    elif lc[g] == p:
        lc[g] = x
    else:
        rc[g] = x

@_jit
def neighbour(x, lc, rc, par, up):
    """In-order successor (up=True) or predecessor of node x, or -1."""
    a = rc if up else lc
    b = lc if up else rc
    if a[x] >= 0:
        y = a[x]
        while b[y] >= 0:
            y = b[y]
        return y
    y = x
    p = par[y]
    while p >= 0 and a[p] == y:
        y = p
        p = par[y]
    return p

@_jit
def adjacent(s, t, nxt):
    return nxt[s] == t or nxt[t] == s

@_jit
def sweep(P, nxt, near, seed):
    """True if the x sweep certifies rules 1 and 2 of the comment above (for this axis)."""
    n = P.shape[0]
    L = np.empty((n, 2))
    R = np.empty((n, 2))
    for k in range(n):
        a0, a1 = P[k, 0], P[k, 1]
        b0, b1 = P[nxt[k], 0], P[nxt[k], 1]
        if a0 < b0 or (a0 == b0 and a1 < b1):
            L[k, 0], L[k, 1], R[k, 0], R[k, 1] = a0, a1, b0, b1
        else:
            L[k, 0], L[k, 1], R[k, 0], R[k, 1] = b0, b1, a0, a1
    # events: (x, y, kind, id); kind 0 = delete segment, 1 = vertex query, 2 = insert segment
    m = 3 * n
    ex = np.empty(m)
    ey = np.empty(m)
    ek = np.empty(m, dtype=np.int64)
    eid = np.empty(m, dtype=np.int64)
    for k in range(n):
        ex[3 * k], ey[3 * k], ek[3 * k], eid[3 * k] = R[k, 0], R[k, 1], 0, k
        ex[3 * k + 1], ey[3 * k + 1], ek[3 * k + 1], eid[3 * k + 1] = P[k, 0], P[k, 1], 1, k
        ex[3 * k + 2], ey[3 * k + 2], ek[3 * k + 2], eid[3 * k + 2] = L[k, 0], L[k, 1], 2, k
    order = np.argsort(ek, kind="mergesort")
    order = order[np.argsort(ey[order], kind="mergesort")]
    order = order[np.argsort(ex[order], kind="mergesort")]
    lc = np.full(n, -1, dtype=np.int64)
    rc = np.full(n, -1, dtype=np.int64)
    par = np.full(n, -1, dtype=np.int64)
    pri = np.empty(n, dtype=np.uint64)
    state = np.uint64(seed) | np.uint64(1)
    for k in range(n):  # xorshift64
        state ^= state << np.uint64(13)
        state ^= state >> np.uint64(7)
        state ^= state << np.uint64(17)
        pri[k] = state
    root = np.full(1, -1, dtype=np.int64)
    nan = math.nan
    for e in order:
        kind, i = ek[e], eid[e]
        if kind == 0:  # delete segment i; its neighbours become neighbours
            lo = neighbour(i, lc, rc, par, False)
            hi = neighbour(i, lc, rc, par, True)
            while lc[i] >= 0 or rc[i] >= 0:  # rotate down to a leaf
                if lc[i] < 0:
                    c = rc[i]
                elif rc[i] < 0:
                    c = lc[i]
                else:
                    c = lc[i] if pri[lc[i]] < pri[rc[i]] else rc[i]
                rotate_up(c, lc, rc, par, root)
            p = par[i]
            if p < 0:
                root[0] = -1
            elif lc[p] == i:
                lc[p] = -1
            else:
                rc[p] = -1
            par[i] = -1
            if lo >= 0 and hi >= 0 and not adjacent(lo, hi, nxt):
                if segdist(L[lo, 0], L[lo, 1], R[lo, 0], R[lo, 1],
                           L[hi, 0], L[hi, 1], R[hi, 0], R[hi, 1]) <= near:
                    return False
        elif kind == 1:  # vertex i: the nearest edges above and below are far
            px, py = P[i, 0], P[i, 1]
            x = root[0]
            below, above = -1, -1  # v's in-order neighbours: the last turns of the search path
            while x >= 0:
                sd = side(x, px, py, nan, nan, L, R, near)
                if sd == 0:
                    return False
                if sd > 0:
                    below = x
                    x = rc[x]
                else:
                    above = x
                    x = lc[x]
            for j in (below, above):
                if j >= 0 and pseg(px, py, L[j, 0], L[j, 1], R[j, 0], R[j, 1]) <= near:
                    return False
        else:  # insert segment i
            px, py, qx, qy = L[i, 0], L[i, 1], R[i, 0], R[i, 1]
            x = root[0]
            if x < 0:
                root[0] = i
                continue
            while True:
                sd = side(x, px, py, qx, qy, L, R, near)
                if sd == 0:
                    return False
                if sd > 0:
                    if rc[x] < 0:
                        rc[x] = i
                        break
                    x = rc[x]
                else:
                    if lc[x] < 0:
                        lc[x] = i
                        break
                    x = lc[x]
            par[i] = x
            while par[i] >= 0 and pri[i] < pri[par[i]]:
                rotate_up(i, lc, rc, par, root)
            for up in (False, True):
                j = neighbour(i, lc, rc, par, up)
                if j >= 0 and not adjacent(i, j, nxt):
                    if segdist(px, py, qx, qy, L[j, 0], L[j, 1], R[j, 0], R[j, 1]) <= near:
                        return False
    return True

@_jit
def vertices_apart(P, near):
    """True if no two vertices are within `near` (cells of side `near`, sorted)."""
    n = P.shape[0]
    if n < 2:
        return True
    x0 = P[:, 0].min()
    y0 = P[:, 1].min()
    cx = np.floor((P[:, 0] - x0) / near).astype(np.int64)
    cy = np.floor((P[:, 1] - y0) / near).astype(np.int64)
    order = np.argsort(cy, kind="mergesort")
    order = order[np.argsort(cx[order], kind="mergesort")]
    sx = cx[order]
    sy = cy[order]
    for a in range(n):
        i = order[a]
        for dx in range(0, 2):
            tx = sx[a] + dx
            for dy in range(-1, 2):
                if dx == 0 and dy < 0:
                    continue
                ty = sy[a] + dy
                # binary search for the first (tx, ty) in the lexicographic order
                lo, hi = 0, n
                while lo < hi:
                    mid = (lo + hi) // 2
                    if sx[mid] < tx or (sx[mid] == tx and sy[mid] < ty):
                        lo = mid + 1
                    else:
                        hi = mid
                b = lo
                while b < n and sx[b] == tx and sy[b] == ty:
                    j = order[b]
                    if j != i and (dx > 0 or dy > 0 or b > a):
                        ddx = P[i, 0] - P[j, 0]
                        ddy = P[i, 1] - P[j, 1]
                        if math.sqrt(ddx * ddx + ddy * ddy) <= near:
                            return False
                    b += 1
    return True


@_jit
def cells_apart(cstart, cseg, P, nxt, near):
    """grid_certifies' test in one loop: every pair of segments sharing a cell that are not neighbours
    on one ring is farther apart than ``near`` (segment i is P[i]-P[nxt[i]])."""
    far = near * (1.0 + 1e-9)
    for c in range(len(cstart) - 1):
        for u in range(cstart[c], cstart[c + 1]):
            i = cseg[u]
            ni = nxt[i]
            for w in range(u + 1, cstart[c + 1]):
                j = cseg[w]
                nj = nxt[j]
                if ni == j or nj == i:
                    continue
                # boxes apart by more than `near` (with a margin far above the rounding): far apart
                gap = max(max(min(P[j, 0], P[nj, 0]) - max(P[i, 0], P[ni, 0]),
                              min(P[i, 0], P[ni, 0]) - max(P[j, 0], P[nj, 0])),
                          max(min(P[j, 1], P[nj, 1]) - max(P[i, 1], P[ni, 1]),
                              min(P[i, 1], P[ni, 1]) - max(P[j, 1], P[nj, 1])))
                if gap > far:
                    continue
                d = segdist(P[i, 0], P[i, 1], P[ni, 0], P[ni, 1], P[j, 0], P[j, 1], P[nj, 0], P[nj, 1])
                if not d > near:
                    return False
    return True


def _sweep_kernels():
    """The compiled sweep kernels (numba compiles them once into its cache); None without numba."""
    return (sweep, vertices_apart) if _HAVE_NUMBA else None




def sweep_certifies(r: _Rings, tol: Tolerance) -> bool:
    """True if the sweeps certify that no two edges that are not neighbours on one ring come within
    2 tol.length of each other (see the comment above); False if they cannot (or numba is missing)."""
    kernels = _sweep_kernels()
    if kernels is None or len(r.pts) < 3:
        return False
    sweep, vertices_apart = kernels
    pts = np.ascontiguousarray(r.pts, dtype=np.float64)
    nxt = np.ascontiguousarray(r.next_vertex(), dtype=np.int64)
    near = 2.0 * tol.length
    if not vertices_apart(pts, near):
        return False
    if not sweep(pts, nxt, near, 0x9E3779B97F4A7C15):
        return False
    return bool(sweep(np.ascontiguousarray(pts[:, ::-1]), nxt, near, 0xD1B54A32D192ED03))


# ----------------------------------------------------------------------------------------------------
# The fast certificate: every rule of a valid scene in one compiled pass (no shapely object built)
# ----------------------------------------------------------------------------------------------------
#
# Most scenes are valid, and most are far from breaking any rule. For them :func:`fast_certifies`
# answers "valid" from the flat vertex arrays in one numba kernel; when it cannot (a rule is broken,
# or a float decision is too close to call) validation takes the paths above, so every verdict and
# message is theirs. Given the checks of rules 0-1 (vectorised, above), it requires:
#
# * rule 2 and the closing repeats: every ring has at least 3 vertices, its closing distance (first
#   to last vertex) and every edge longer than 2 tol.length (so no closing repeat is dropped and no
#   edge is zero-length), no spike and non-zero area by the screen of _suspicious_rings (doubled
#   thresholds);
# * rules 2-3: the grid certificate (grid_certifies: no two edges that are not neighbours on one ring
#   within 2 tol.length, measured in floats; the same cell-pair budget);
# * rule 4 (given that no two boundaries come near each other, nesting is point-in-polygon): every
#   hole's first vertex inside its shell, no hole's first vertex inside another hole of its obstacle,
#   no obstacle's first vertex inside another obstacle (shell minus holes); the crossing-number test
#   with the half-open rule, each edge's side decided by the sign of a float orientation whose
#   rounding error (below 1e-12 of its terms) cannot flip it, else no certificate;
# * rule 5: the float distance from S and from T to every edge above tol.length by the slack of
#   _check_free (GEOS's distance is within rounding of it), and neither inside an obstacle. The
#   edges measured are those the grid lists in the cells meeting the box of twice that distance
#   about the point (any edge nearer crosses the box, so it is listed there); a point outside the
#   grid measures the edges of the border cells nearest to it (more than needed, never fewer).
#
# Each requirement implies the corresponding check of the certified path above (which implies the
# exact path's), so a certified scene is one the exact path accepts.

FAST_CERTIFICATE = True  # tests switch it off to compare
FAST_MAX_PIP_TESTS = 200_000_000  # edge tests of the nesting checks before giving up (then the paths above)


@_jit
def _pip(px, py, P, nxt, lo, hi):
    """Point (px, py) against the rings stored in P[lo:hi] (closed by nxt): 1 inside (odd crossings),
    0 outside, -1 if an edge's side is too close to call in floats."""
    inside = False
    for k in range(lo, hi):
        ax = P[k, 0]
        ay = P[k, 1]
        j = nxt[k]
        bx = P[j, 0]
        by = P[j, 1]
        if (ay > py) != (by > py):
            t1 = (bx - ax) * (py - ay)
            t2 = (by - ay) * (px - ax)
            o = t1 - t2
            if abs(o) <= 1e-12 * (abs(t1) + abs(t2)):
                return -1
            if (o > 0.0) == (by > ay):
                inside = not inside
    return 1 if inside else 0


@_jit
def _fast_kernel(P, start, count, owner, index, n_obs, sx, sy, tx, ty, tl, sin2, max_pairs, max_pip):
    """The fast certificate (see the comment above): True if the scene is certainly valid."""
    n = P.shape[0]
    n_rings = start.shape[0]
    if n < 3 or n_obs == 0:
        return False
    near = 2.0 * tl
    nxt = np.empty(n, dtype=np.int64)
    for r in range(n_rings):  # rule 2's screen, ring by ring
        s = start[r]
        c = count[r]
        if c < 3:
            return False
        for q in range(c - 1):
            nxt[s + q] = s + q + 1
        nxt[s + c - 1] = s
        fx = P[s, 0]
        fy = P[s, 1]
        if math.sqrt((P[s + c - 1, 0] - fx) ** 2 + (P[s + c - 1, 1] - fy) ** 2) <= near:
            return False  # a closing repeat (or nearly): the exact path strips it
        far = s
        dfar = -1.0
        for q in range(c):
            i = s + q
            j = nxt[i]
            p = s + c - 1 if q == 0 else i - 1
            dx = P[j, 0] - P[i, 0]
            dy = P[j, 1] - P[i, 1]
            ln = math.sqrt(dx * dx + dy * dy)
            if not ln > near:
                return False
            ix = P[i, 0] - P[p, 0]
            iy = P[i, 1] - P[p, 1]
            lin = math.sqrt(ix * ix + iy * iy)
            if abs(ix * dy - iy * dx) <= sin2 * lin * ln and ix * dx + iy * dy < 0.0:
                return False  # a spike, or nearly
            d0 = math.sqrt((P[i, 0] - fx) ** 2 + (P[i, 1] - fy) ** 2)
            if d0 > dfar:
                dfar = d0
                far = i
        ax = P[far, 0] - fx
        ay = P[far, 1] - fy
        alen = math.sqrt(ax * ax + ay * ay)
        if not alen > 0.0:
            return False
        off = 0.0
        for q in range(c):
            i = s + q
            off = max(off, abs(ax * (P[i, 1] - fy) - ay * (P[i, 0] - fx)) / alen)
        if not off > near:
            return False  # all vertices on one line, or nearly
    # rules 2-3: the grid certificate (as grid_certifies)
    lox = P[:, 0].min()
    loy = P[:, 1].min()
    hix = P[:, 0].max()
    hiy = P[:, 1].max()
    spx = max(hix - lox, near)
    spy = max(hiy - loy, near)
    length = np.empty(n)
    edges = np.empty((n, 4))
    for i in range(n):
        j = nxt[i]
        edges[i, 0] = P[i, 0]
        edges[i, 1] = P[i, 1]
        edges[i, 2] = P[j, 0]
        edges[i, 3] = P[j, 1]
        length[i] = math.sqrt((P[j, 0] - P[i, 0]) ** 2 + (P[j, 1] - P[i, 1]) ** 2)
    cs = max(np.median(length), math.sqrt(spx * spy / n), 4.0 * near)
    nx = min(max(1, int(math.ceil(spx / cs)) + 1), 1 << 12)
    ny = min(max(1, int(math.ceil(spy / cs)) + 1), 1 << 12)
    if nx > 1:
        cs = max(cs, spx / (nx - 1))
    if ny > 1:
        cs = max(cs, spy / (ny - 1))
    cstart, cseg = register_once(edges, np.arange(n), lox - near, loy - near, cs, nx, ny, near)
    pairs = 0.0
    for c in range(nx * ny):
        k = cstart[c + 1] - cstart[c]
        pairs += k * (k - 1) // 2
    if pairs > max_pairs * n:
        return False
    if not cells_apart(cstart, cseg, P, nxt, near):
        return False
    # rule 4: nesting by point in polygon (no two boundaries come near each other)
    olo = np.empty(n_obs, dtype=np.int64)  # the vertices of obstacle o: P[olo[o]:ohi[o]]
    ohi = np.empty(n_obs, dtype=np.int64)
    for r in range(n_rings):
        o = owner[r]
        if index[r] == 0:
            olo[o] = start[r]
        ohi[o] = start[r] + count[r]
    budget = max_pip
    for r in range(n_rings):
        if index[r] == 0:
            continue
        o = owner[r]
        sh = olo[o]
        shell_end = sh + count[r - index[r]]
        hx = P[start[r], 0]
        hy = P[start[r], 1]
        budget -= shell_end - sh
        if budget < 0:
            return False
        if _pip(hx, hy, P, nxt, sh, shell_end) != 1:
            return False  # not inside its shell (or too close to call)
        r2 = r + 1
        while r2 < n_rings and owner[r2] == o:  # the later holes of the same obstacle
            budget -= count[r] + count[r2]
            if budget < 0:
                return False
            if _pip(P[start[r2], 0], P[start[r2], 1], P, nxt, start[r], start[r] + count[r]) != 0:
                return False
            if _pip(hx, hy, P, nxt, start[r2], start[r2] + count[r2]) != 0:
                return False
            r2 += 1
    bx0 = np.full(n_obs, np.inf)
    bx1 = np.full(n_obs, -np.inf)
    by0 = np.full(n_obs, np.inf)
    by1 = np.full(n_obs, -np.inf)
    for o in range(n_obs):
        for i in range(olo[o], ohi[o]):
            bx0[o] = min(bx0[o], P[i, 0])
            bx1[o] = max(bx1[o], P[i, 0])
            by0[o] = min(by0[o], P[i, 1])
            by1[o] = max(by1[o], P[i, 1])
    probe_x = np.empty(n_obs)
    for o in range(n_obs):
        probe_x[o] = P[olo[o], 0]
    order = np.argsort(probe_x)
    sorted_x = probe_x[order]
    for o in range(n_obs):  # the first vertices of the other obstacles inside obstacle o's box
        a = np.searchsorted(sorted_x, bx0[o], side="left")
        b = np.searchsorted(sorted_x, bx1[o], side="right")
        for u in range(a, b):
            i = order[u]
            if i == o:
                continue
            px = P[olo[i], 0]
            py = P[olo[i], 1]
            if py < by0[o] or py > by1[o]:
                continue
            budget -= ohi[o] - olo[o]
            if budget < 0:
                return False
            if _pip(px, py, P, nxt, olo[o], ohi[o]) != 0:
                return False
    # rule 5: S and T in free space, off every boundary
    big = 0.0
    for i in range(n):
        big = max(big, abs(P[i, 0]), abs(P[i, 1]))
    gx0 = lox - near
    gy0 = loy - near
    for w in range(2):
        px = sx if w == 0 else tx
        py = sy if w == 0 else ty
        slack = 1e-9 * (tl + big + abs(px) + abs(py))
        # the edges listed in the grid's cells that meet the box of radius 2 (tl + slack) about the point:
        # an edge within tl + slack of it crosses that box, and is listed in every cell it meets
        rr = 2.0 * (tl + slack)
        c0 = int(min(max(math.floor((px - rr - gx0) / cs), 0.0), nx - 1.0))
        c1 = int(min(max(math.floor((px + rr - gx0) / cs), 0.0), nx - 1.0))
        r0 = int(min(max(math.floor((py - rr - gy0) / cs), 0.0), ny - 1.0))
        r1 = int(min(max(math.floor((py + rr - gy0) / cs), 0.0), ny - 1.0))
        for row in range(r0, r1 + 1):
            for col in range(c0, c1 + 1):
                cell = row * nx + col
                for k in range(cstart[cell], cstart[cell + 1]):
                    i = cseg[k]
                    j = nxt[i]
                    if not pseg(px, py, P[i, 0], P[i, 1], P[j, 0], P[j, 1]) > tl + slack:
                        return False
        for o in range(n_obs):
            if bx0[o] <= px <= bx1[o] and by0[o] <= py <= by1[o]:
                if _pip(px, py, P, nxt, olo[o], ohi[o]) != 0:
                    return False
    return True


def fast_certifies(scene: Scene, a: SceneArrays) -> bool:
    """True if the fast certificate (see the comment above) shows ``scene`` valid; False if it cannot
    (then the other paths decide). Needs numba; rules 0-1 must have been checked."""
    if not _HAVE_NUMBA or len(a.points) < 3:
        return False
    tl = a.tol.length
    return bool(_fast_kernel(np.ascontiguousarray(a.points, dtype=np.float64), a.ring_start, a.ring_count,
                             a.ring_owner, a.ring_index, a.n_obstacles, float(scene.start[0]),
                             float(scene.start[1]), float(scene.goal[0]), float(scene.goal[1]), tl,
                             2.0 * math.sin(a.tol.angle), float(GRID_MAX_PAIRS_PER_EDGE),
                             FAST_MAX_PIP_TESTS))
