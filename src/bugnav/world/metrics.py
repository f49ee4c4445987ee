"""What the path-length bounds are computed from: a scene's metrics (the planners never see them).

D = |ST|; p_i the perimeter of obstacle i (every ring: shell and holes); whether obstacle i meets the
closed disc of radius D about T; n_i the number of times the segment ST meets obstacle i's boundary
(a crossing counts 1; a touching point - the segment grazes a vertex without entering - counts 2, as a
double intersection; a stretch along an edge counts 2); m_i the number of local minima of d(., T)
along obstacle i's boundary (computed on first use). The bounds themselves are in
:mod:`bugnav.planners.bounds`.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from functools import cached_property
from itertools import compress

import numpy as np
import shapely
from shapely.geometry import LineString, Point

from bugnav.geometry.jit import HAVE_NUMBA, numba
from bugnav.geometry.tolerance import Tolerance
from bugnav.world.arrays import SceneArrays
from bugnav.world.scene import Scene
from bugnav.world.shapes import obstacle_polygon, scene_polygons


def ring_local_minima(ring, T, tl: float) -> int:
    """The number of strict local minima of d(x, T) as x walks round a closed polygonal ring: feet of
    T inside edges, and vertices from which the distance grows along both edges. A repeated vertex
    (a file may repeat one, or close the ring with its first) is one vertex: it makes no edge."""
    ring = [p for i, p in enumerate(ring) if tuple(p) != tuple(ring[i - 1])] or list(ring[:1])
    n = len(ring)
    count = 0
    tx, ty = T
    for k in range(n):
        ax, ay = ring[k]
        bx, by = ring[(k + 1) % n]
        ux, uy = bx - ax, by - ay
        length = math.hypot(ux, uy)
        s = ((tx - ax) * ux + (ty - ay) * uy) / length  # T's foot, as a distance along the edge
        if tl < s < length - tl:
            count += 1
        cx, cy = ring[(k + 2) % n]
        arriving = (tx - bx) * (ax - bx) + (ty - by) * (ay - by) <= 0.0  # d falls toward b
        leaving = (tx - bx) * (cx - bx) + (ty - by) * (cy - by) <= 0.0  # d grows after b
        if arriving and leaving:
            count += 1
    return count


@dataclass(frozen=True)
class SceneMetrics:
    D: float
    perimeters: tuple[float, ...]
    meets_disc: tuple[bool, ...]
    crossings: tuple[int, ...]
    scene: Scene | None = field(default=None, compare=False, repr=False)

    @property
    def disc_perimeter(self) -> float:
        if len(self.perimeters) != len(self.meets_disc):
            raise ValueError("perimeters and meets_disc differ in length")
        return math.fsum(compress(self.perimeters, self.meets_disc))

    @cached_property
    def local_minima(self) -> tuple[int, ...]:
        """m_i for the obstacles meeting the disc (0 for the others); computed on first use."""
        if self.scene is None:
            raise ValueError("local minima need the scene")
        tl = Tolerance.for_points(self.scene.points()).length
        T = self.scene.goal
        return tuple(sum(ring_local_minima(r, T, tl) for r in o.rings) if m else 0
                     for o, m in zip(self.scene.obstacles, self.meets_disc, strict=True))


def _crossings(seg: LineString, poly, tol: Tolerance) -> int:
    inter = seg.intersection(poly.boundary)
    if inter.is_empty:
        return 0
    parts = getattr(inter, "geoms", [inter])
    (sx, sy), (tx, ty) = seg.coords
    length = seg.length
    ux, uy = (tx - sx) / length, (ty - sy) / length
    delta = max(1e3 * tol.length, 1e-7 * length)
    n = 0
    for g in parts:
        if g.geom_type != "Point":
            n += 2
            continue
        along = (g.x - sx) * ux + (g.y - sy) * uy
        before = Point(sx + (along - delta) * ux, sy + (along - delta) * uy)
        after = Point(sx + (along + delta) * ux, sy + (along + delta) * uy)
        n += 1 if poly.contains(before) != poly.contains(after) else 2
    return n


def scene_metrics_reference(scene: Scene) -> SceneMetrics:
    """:func:`scene_metrics` as one shapely polygon per obstacle computes it (the oracle of the tests)."""
    tol = Tolerance.for_points(scene.points())
    polys = scene_polygons(scene)
    D = scene.D
    T = Point(scene.goal)
    seg = LineString([scene.start, scene.goal]) if D > tol.length else None
    arr = np.array(polys, dtype=object)
    perims = tuple(float(v) for v in shapely.length(arr))  # a polygon's length: all its rings
    meets = tuple(bool(v) for v in shapely.distance(T, arr) <= D + tol.length)
    if seg is None:
        cross = (0,) * len(polys)
    else:
        touched = shapely.intersects(seg, arr)
        cross = tuple(_crossings(seg, p, tol) if t else 0 for p, t in zip(polys, touched, strict=True))
    return SceneMetrics(D, perims, meets, cross, scene)


def _sequential_sums(values: np.ndarray, start: np.ndarray, count: np.ndarray, columns: int = 64) -> np.ndarray:
    """Per ring, the sum of ``values[start:start + count]`` added left to right (as GEOS does; numpy's
    sums are pairwise): the first ``columns`` terms of every ring one column at a time, vectorised over
    the rings, the rest of the longer rings in a plain loop."""
    out = np.zeros(len(start))
    if len(start) == 0:
        return out
    for j in range(min(columns, int(count.max()))):
        live = np.flatnonzero(count > j)
        out[live] += values[start[live] + j]
    for k in np.flatnonzero(count > columns).tolist():
        acc = float(out[k])
        for v in values[int(start[k]) + columns:int(start[k] + count[k])].tolist():
            acc += v
        out[k] = acc
    return out


def _point_segment_distances(px: float, py: float, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances from (px, py) to the segments a[i]-b[i] (numpy; for screening, not for verdicts)."""
    d = b - a
    den = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((px - a[:, 0]) * d[:, 0] + (py - a[:, 1]) * d[:, 1]) / den
    t = np.where(den > 0.0, np.clip(t, 0.0, 1.0), 0.0)
    return np.hypot(a[:, 0] + t * d[:, 0] - px, a[:, 1] + t * d[:, 1] - py)


def scene_metrics(scene: Scene, arrays: SceneArrays | None = None, polygons=None) -> SceneMetrics:
    """The scene's :class:`SceneMetrics`, bit for bit :func:`scene_metrics_reference`'s.

    Vectorised over the flat vertex arrays (``arrays``, read here if not given): the perimeters are
    summed as GEOS sums a polygon's length (segment by segment, ring after ring), and shapely is asked
    only about the obstacles that the float screening cannot decide - those within the tolerance of
    the segment ST (their crossings), and those whose distance from T is near D or whose bounding box
    holds T (whether they meet the disc). ``polygons``: the obstacles' shapely polygons, if at hand
    (as :func:`bugnav.world.shapes.scene_polygons` builds them); else the few needed are built.
    """
    a = SceneArrays.of(scene) if arrays is None else arrays
    tol = a.tol
    n_obs = a.n_obstacles
    D = scene.D
    if n_obs == 0:
        return SceneMetrics(D, (), (), (), scene)
    if HAVE_KERNEL and len(a.points) and (a.finite or np.isfinite(a.points).all()) and (a.ring_count > 0).all():
        return _scene_metrics_compiled(scene, a, polygons)
    pts = a.points
    rid = a.vertex_ring()
    last = a.ring_start + a.ring_count - 1
    nxt = np.arange(len(pts), dtype=np.int64) + 1
    nxt[last] = a.ring_start  # the closing edge of every ring
    seg_a, seg_b = pts, pts[nxt]
    dx = seg_b[:, 0] - seg_a[:, 0]
    dy = seg_b[:, 1] - seg_a[:, 1]
    ring_len = _sequential_sums(np.sqrt(dx * dx + dy * dy), a.ring_start, a.ring_count)
    perims = ring_len[a.ring_index == 0].tolist()
    for k in np.flatnonzero(a.ring_index > 0).tolist():  # holes: added to the shell's, in order
        perims[int(a.ring_owner[k])] += float(ring_len[k])

    def poly(i: int):
        return polygons[i] if polygons is not None else obstacle_polygon(scene.obstacles[i])

    owner = a.ring_owner[rid]
    # meets the closed disc of radius D about T: distance(T, polygon) <= D + tol
    tx, ty = scene.goal
    limit = D + tol.length
    dist = _per_obstacle(np.minimum, _point_segment_distances(tx, ty, seg_a, seg_b), a, owner, np.inf)
    lo = _per_obstacle(np.minimum, pts, a, owner, np.inf)
    hi = _per_obstacle(np.maximum, pts, a, owner, -np.inf)
    in_box = (lo[:, 0] <= tx) & (tx <= hi[:, 0]) & (lo[:, 1] <= ty) & (ty <= hi[:, 1])
    slack = 1e-9 * (limit + float(np.abs(pts).max()) + abs(tx) + abs(ty))
    meets = dist <= limit
    unsure = in_box | (np.abs(dist - limit) <= slack) | ~np.isfinite(dist)
    T = Point(scene.goal)
    for i in np.flatnonzero(unsure).tolist():
        meets[i] = bool(shapely.distance(T, poly(i)) <= limit)
    cross = [0] * n_obs
    if D > tol.length:
        (sx, sy) = scene.start
        # edges within the tolerance of ST (screened by boxes, then by distance): only those
        # obstacles can meet ST's boundary; the others count 0 whether or not ST lies inside them
        bx0, bx1 = min(sx, tx) - tol.length, max(sx, tx) + tol.length
        by0, by1 = min(sy, ty) - tol.length, max(sy, ty) + tol.length
        box = ((np.minimum(seg_a[:, 0], seg_b[:, 0]) <= bx1) & (np.maximum(seg_a[:, 0], seg_b[:, 0]) >= bx0)
               & (np.minimum(seg_a[:, 1], seg_b[:, 1]) <= by1) & (np.maximum(seg_a[:, 1], seg_b[:, 1]) >= by0))
        cand = np.flatnonzero(box)
        if cand.size:
            ca, cb = seg_a[cand], seg_b[cand]
            near = _segments_near(sx, sy, tx, ty, ca, cb, tol.length)
            cand, ca, cb = cand[near], ca[near], cb[near]
            clean, t = _clean_crossings(sx, sy, tx, ty, ca, cb, max(1e3 * tol.length, 1e-7 * D))
            seg = None
            cown = owner[cand]
            for i in np.unique(cown).tolist():
                mine = cown == i
                ti = np.sort(t[mine])
                if clean[mine].all() and (np.diff(ti) > 4.0 * max(1e3 * tol.length, 1e-7 * D)).all():
                    cross[i] = int(mine.sum())  # transversal crossings, well apart: 1 each
                    continue
                seg = seg or LineString([scene.start, scene.goal])
                p = poly(i)
                if shapely.intersects(seg, p):
                    cross[i] = _crossings(seg, p, tol)
    return SceneMetrics(D, tuple(perims), tuple(meets.tolist()), tuple(cross), scene)


def _per_obstacle(op, values: np.ndarray, a: SceneArrays, owner: np.ndarray, empty: float) -> np.ndarray:
    """``op`` (np.minimum or np.maximum) of ``values`` (one row per vertex) over each obstacle's vertices."""
    first = a.ring_start[a.ring_index == 0]
    n_vert = np.diff(np.append(first, len(values)))
    if len(values) and (n_vert > 0).all():
        return op.reduceat(values, first, axis=0)
    out = np.full((a.n_obstacles, *values.shape[1:]), empty)
    op.at(out, owner, values)
    return out


def _segments_near(sx: float, sy: float, tx: float, ty: float, a: np.ndarray, b: np.ndarray,
                   margin: float) -> np.ndarray:
    """Which segments a[i]-b[i] come within ``margin`` of the segment (sx, sy)-(tx, ty), or cross it
    (float screening: a segment that truly meets ST always passes)."""
    ex, ey = tx - sx, ty - sy
    d = b - a
    o1 = ex * (a[:, 1] - sy) - ey * (a[:, 0] - sx)
    o2 = ex * (b[:, 1] - sy) - ey * (b[:, 0] - sx)
    o3 = d[:, 0] * (sy - a[:, 1]) - d[:, 1] * (sx - a[:, 0])
    o4 = d[:, 0] * (ty - a[:, 1]) - d[:, 1] * (tx - a[:, 0])
    crossing = (np.sign(o1) * np.sign(o2) <= 0) & (np.sign(o3) * np.sign(o4) <= 0)
    st = np.array([[sx, sy]]), np.array([[tx, ty]])
    dmin = np.minimum(
        np.minimum(_point_segment_distances(sx, sy, a, b), _point_segment_distances(tx, ty, a, b)),
        np.minimum(_point_segment_distances_many(a, *st), _point_segment_distances_many(b, *st)))
    return crossing | (dmin <= margin)


def _clean_crossings(sx: float, sy: float, tx: float, ty: float, a: np.ndarray, b: np.ndarray,
                     delta: float) -> tuple[np.ndarray, np.ndarray]:
    """For segments a[i]-b[i] near ST: whether each crosses ST transversally, far (relative to the
    float error and to ``delta``, the probe step of :func:`_crossings`) from its own ends, from S and
    T and from running along ST; and the distance along ST of the crossing. Anything else is left to
    shapely."""
    ex, ey = tx - sx, ty - sy
    L = math.hypot(ex, ey)
    d = b - a
    ln = np.hypot(d[:, 0], d[:, 1])
    den = ex * d[:, 1] - ey * d[:, 0]  # cross(ST, edge)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((a[:, 0] - sx) * d[:, 1] - (a[:, 1] - sy) * d[:, 0]) / den  # along ST, in [0, 1]
        u = ((a[:, 0] - sx) * ey - (a[:, 1] - sy) * ex) / den  # along the edge, in [0, 1]
        sin = np.abs(den) / (L * ln)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        along = t * L
        edge_margin = 1e-6 * ln + 2.0 * delta / np.maximum(sin, 1e-300)
        ok = ((sin > 1e-3) & np.isfinite(t) & np.isfinite(u)
              & (u * ln > edge_margin) & ((1.0 - u) * ln > edge_margin)
              & (along > 4.0 * delta) & (L - along > 4.0 * delta))
    return ok, np.where(ok, along, 0.0)


def _point_segment_distances_many(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances from each point p[i] to the one segment a[0]-b[0]."""
    d = b[0] - a[0]
    den = float(d[0] * d[0] + d[1] * d[1])
    if den == 0.0:
        return np.hypot(p[:, 0] - a[0, 0], p[:, 1] - a[0, 1])
    t = np.clip(((p[:, 0] - a[0, 0]) * d[0] + (p[:, 1] - a[0, 1]) * d[1]) / den, 0.0, 1.0)
    return np.hypot(a[0, 0] + t * d[0] - p[:, 0], a[0, 1] + t * d[1] - p[:, 1])


# ----------------------------------------------------------------------------------------------------
# The same metrics with the per-edge work in one compiled pass (numba): the same float expressions
# where a value is kept (the perimeters, summed left to right from 0 as GEOS sums them), the same
# screens (with their margins, far above a rounding difference) where shapely decides the doubtful
# obstacles; bit for bit the numpy version's SceneMetrics.
# ----------------------------------------------------------------------------------------------------

#: the compiled pass is used (numba importable and ``BUGNAV_NO_NUMBA`` unset)
HAVE_KERNEL = HAVE_NUMBA and os.environ.get("BUGNAV_NO_NUMBA", "") in ("", "0")


def _kernel(f):
    return numba.njit(cache=True, error_model="numpy")(f) if HAVE_KERNEL else f


@_kernel
def _metrics_pass(P, start, count, index, owner, n_obs, sx, sy, tx, ty, tl, cross_st, delta, limit):
    """Per obstacle: perimeter (GEOS's order), whether its float distance from T is at most ``limit``
    (``meets``) and whether that screen is in doubt (``unsure``: its box holds T, or the distance is
    within the slack of ``limit``, or not finite); how many are in doubt; and (``cross_st``) its
    crossings with ST where the edges near ST (see _segments_near) all cross it cleanly and well apart
    (_clean_crossings), else -1."""
    n = P.shape[0]
    perim = np.zeros(n_obs)
    dist = np.full(n_obs, np.inf)
    lox = np.full(n_obs, np.inf)
    loy = np.full(n_obs, np.inf)
    hix = np.full(n_obs, -np.inf)
    hiy = np.full(n_obs, -np.inf)
    big = 0.0
    ex = tx - sx
    ey = ty - sy
    L = math.hypot(ex, ey)
    bx0 = min(sx, tx) - tl
    bx1 = max(sx, tx) + tl
    by0 = min(sy, ty) - tl
    by1 = max(sy, ty) + tl
    cand = np.empty(n, dtype=np.int64)
    clean = np.empty(n, dtype=np.bool_)
    along = np.empty(n)
    m = 0
    far = 2.0 * tl * L
    owner_of = np.empty(n, dtype=np.int64)  # the obstacle of every vertex
    for r in range(start.shape[0]):
        o = owner[r]
        owner_of[start[r]:start[r] + count[r]] = o
        s0 = start[r]
        c = count[r]
        acc = 0.0
        for q in range(c):
            i = s0 + q
            j = s0 if q == c - 1 else i + 1
            ax = P[i, 0]
            ay = P[i, 1]
            bx = P[j, 0]
            by = P[j, 1]
            dx = bx - ax
            dy = by - ay
            acc += math.sqrt(dx * dx + dy * dy)
            big = max(big, abs(ax), abs(ay))
            lox[o] = min(lox[o], ax)
            loy[o] = min(loy[o], ay)
            hix[o] = max(hix[o], ax)
            hiy[o] = max(hiy[o], ay)
            dist[o] = min(dist[o], _pseg2(tx, ty, ax, ay, dx, dy))
            if not cross_st:
                continue
            if not (min(ax, bx) <= bx1 and max(ax, bx) >= bx0 and min(ay, by) <= by1 and max(ay, by) >= by0):
                continue
            o1 = ex * (ay - sy) - ey * (ax - sx)
            o2 = ex * (by - sy) - ey * (bx - sx)
            if (o1 > far and o2 > far) or (o1 < -far and o2 < -far):
                continue  # both ends over 2 tol from the line ST (the float error is far below): not near
            o3 = dx * (sy - ay) - dy * (sx - ax)
            o4 = dx * (ty - ay) - dy * (tx - ax)
            crossing = _sign(o1) * _sign(o2) <= 0.0 and _sign(o3) * _sign(o4) <= 0.0
            if not crossing:
                dmin = min(min(_pseg(sx, sy, ax, ay, dx, dy), _pseg(tx, ty, ax, ay, dx, dy)),
                           min(_pseg(ax, ay, sx, sy, ex, ey), _pseg(bx, by, sx, sy, ex, ey)))
                if not dmin <= tl:
                    continue
            ln = math.hypot(dx, dy)
            den = ex * dy - ey * dx
            t = ((ax - sx) * dy - (ay - sy) * dx) / den
            u = ((ax - sx) * ey - (ay - sy) * ex) / den
            sin = abs(den) / (L * ln)
            at = t * L
            margin = 1e-6 * ln + 2.0 * delta / max(sin, 1e-300)
            ok = (sin > 1e-3 and math.isfinite(t) and math.isfinite(u) and u * ln > margin
                  and (1.0 - u) * ln > margin and at > 4.0 * delta and L - at > 4.0 * delta)
            cand[m] = i
            clean[m] = ok
            along[m] = at if ok else 0.0
            m += 1
        if index[r] == 0:
            perim[o] = acc
        else:
            perim[o] += acc
    dist = np.sqrt(dist)
    in_box = (lox <= tx) & (tx <= hix) & (loy <= ty) & (ty <= hiy)
    slack = 1e-9 * (limit + big + abs(tx) + abs(ty))
    meets = dist <= limit
    unsure = in_box | (np.abs(dist - limit) <= slack) | ~np.isfinite(dist)
    n_unsure = 0
    for o in range(n_obs):
        if unsure[o]:
            n_unsure += 1
    # per obstacle (its candidate edges are consecutive): the number of clean crossings if all of its
    # candidates cross cleanly and well apart (sorted along ST), else -1 (shapely decides)
    cross = np.zeros(n_obs, dtype=np.int64)
    k = 0
    while k < m:
        o = owner_of[cand[k]]
        e = k
        ok = True
        while e < m and owner_of[cand[e]] == o:
            ok = ok and clean[e]
            e += 1
        if ok:
            ts = np.sort(along[k:e])
            for q in range(e - k - 1):
                if not ts[q + 1] - ts[q] > 4.0 * delta:
                    ok = False
        cross[o] = e - k if ok else -1
        k = e
    return perim, meets, unsure, n_unsure, cross


@_kernel
def _sign(v):
    """np.sign of a float (nan for nan)."""
    if v > 0.0:
        return 1.0
    if v < 0.0:
        return -1.0
    return v


@_kernel
def _pseg2(px, py, ax, ay, dx, dy):
    """The square of _pseg (its float distances from T are only screened, with a margin)."""
    den = dx * dx + dy * dy
    t = 0.0
    if den > 0.0:
        t = min(1.0, max(0.0, ((px - ax) * dx + (py - ay) * dy) / den))
    ex = ax + t * dx - px
    ey = ay + t * dy - py
    return ex * ex + ey * ey


@_kernel
def _pseg(px, py, ax, ay, dx, dy):
    """Float distance from (px, py) to the segment from (ax, ay) by (dx, dy) (as _point_segment_distances)."""
    den = dx * dx + dy * dy
    t = 0.0
    if den > 0.0:
        t = min(1.0, max(0.0, ((px - ax) * dx + (py - ay) * dy) / den))
    return math.hypot(ax + t * dx - px, ay + t * dy - py)


def _scene_metrics_compiled(scene: Scene, a: SceneArrays, polygons=None) -> SceneMetrics:
    """:func:`scene_metrics` with :func:`_metrics_pass` (rings of at least one vertex each)."""
    tol = a.tol
    D = scene.D
    sx, sy = scene.start
    tx, ty = scene.goal
    delta = max(1e3 * tol.length, 1e-7 * D)
    limit = D + tol.length
    perim, meets, unsure, n_unsure, fast_cross = _metrics_pass(
        a.points, a.ring_start, a.ring_count, a.ring_index, a.ring_owner, a.n_obstacles, float(sx), float(sy),
        float(tx), float(ty), tol.length, D > tol.length, delta, limit)

    def poly(i: int):
        return polygons[i] if polygons is not None else obstacle_polygon(scene.obstacles[i])

    if n_unsure:
        T = Point(scene.goal)
        for i in np.flatnonzero(unsure).tolist():
            meets[i] = bool(shapely.distance(T, poly(i)) <= limit)
    cross = fast_cross.tolist()  # transversal crossings, well apart: 1 each
    seg = None
    for i in [i for i, c in enumerate(cross) if c < 0]:
        seg = seg or LineString([scene.start, scene.goal])
        p = poly(i)
        cross[i] = _crossings(seg, p, tol) if shapely.intersects(seg, p) else 0
    return SceneMetrics(D, tuple(perim.tolist()), tuple(meets.tolist()), tuple(cross), scene)
