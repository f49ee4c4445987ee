"""What the seeded scene generators (:mod:`bugnav.scenes.generators`) build with: seeds, obstacle
shapes in local coordinates, disjoint placement in a field, S and T across it, and the Scene with its
``meta`` (``generator``, ``params``, ``reachable``).
"""

from __future__ import annotations

import contextlib
import contextvars
import math
from collections.abc import Callable, Iterator, Sequence

import numpy as np
import shapely

from bugnav.errors import SceneError
from bugnav.geometry.jit import jit
from bugnav.geometry.tolerance import ULPS
from bugnav.world.scene import Obstacle, Scene

#: A generator's seed: an integer >= 0, or a numpy Generator used as it is.
Seed = int | np.random.Generator


def as_rng(seed: Seed) -> np.random.Generator:
    """The Generator ``seed`` is, or ``default_rng(seed)`` for an integer seed >= 0."""
    if isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise SceneError(f"generator: seed must be an integer >= 0 or a numpy Generator, got {seed!r}")
    return np.random.default_rng(int(seed))


def rotation(a: float) -> np.ndarray:
    """The 2 x 2 matrix of the rotation by ``a`` radians."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s], [s, c]])


def place_shape(local: np.ndarray, center: Sequence[float], angle: float) -> np.ndarray:
    """A local shape (n, 2) rotated by ``angle`` about its origin, then moved to ``center``."""
    return local @ rotation(angle).T + np.asarray(center, dtype=float)


def as_obstacle(xy: np.ndarray, holes: Sequence[np.ndarray] = ()) -> Obstacle:
    """An Obstacle with every coordinate rounded to 9 decimals."""
    return Obstacle(_ring_tuple(np.round(xy, 9)), tuple(_ring_tuple(np.round(h, 9)) for h in holes))


def _ring_tuple(xy: np.ndarray) -> tuple[tuple[float, float], ...]:
    return tuple(map(tuple, np.asarray(xy, dtype=float).tolist()))


def spread_angles(rng: np.random.Generator, k: int, min_gap: float) -> np.ndarray:
    """``k`` sorted angles in [0, 2 pi), consecutive ones (cyclically) at least ``min_gap`` apart."""
    slack = 2 * math.pi - k * min_gap
    cuts = rng.uniform(0.0, slack, size=k)
    cuts.sort()
    return cuts + min_gap * np.arange(k) + rng.uniform(0, 2 * math.pi)


# ---------------------------------------------------------------- shapes (local coordinates)

def convex_shape(rng: np.random.Generator, radius: float, elongation: float = 1.0) -> np.ndarray:
    """A convex polygon: 4..9 points on an ellipse with semi-axes (radius, radius / elongation)."""
    k = int(rng.integers(4, 10))
    t = spread_angles(rng, k, 2 * math.pi / (2.5 * k))
    out = np.empty((k, 2))
    out[:, 0] = radius * np.cos(t)
    out[:, 1] = radius / elongation * np.sin(t)
    return out


def star_shape(rng: np.random.Generator, radius: float) -> np.ndarray:
    """A star-shaped, concave polygon: 6..12 vertices with alternating long and short radii."""
    k = int(rng.integers(3, 7)) * 2
    t = spread_angles(rng, k, 2 * math.pi / (2.5 * k))
    r = np.where(np.arange(k) % 2 == 0, rng.uniform(0.8, 1.0, k), rng.uniform(0.3, 0.6, k)) * radius
    return np.stack([r * np.cos(t), r * np.sin(t)], axis=1)


def u_shape(length: float, width: float, thickness: float) -> np.ndarray:
    """A U opening toward +x: base on the left at x = -length/2, arms to x = +length/2, centred at 0."""
    L, W, t = length, width, thickness
    pts = np.array([[0, -W / 2], [L, -W / 2], [L, -W / 2 + t], [t, -W / 2 + t],
                    [t, W / 2 - t], [L, W / 2 - t], [L, W / 2], [0, W / 2]], dtype=float)
    pts[:, 0] -= L / 2
    return pts


def l_shape(a: float, b: float, thickness: float) -> np.ndarray:
    t = thickness
    pts = np.array([[0, 0], [a, 0], [a, t], [t, t], [t, b], [0, b]], dtype=float)
    return pts - np.array([a / 3, b / 3])


_REFERENCE = contextvars.ContextVar("bugnav_placement_reference", default=False)


@contextlib.contextmanager
def reference_rule() -> Iterator[None]:
    """Within the block, :meth:`Field.fits` is decided by the shapely rule alone (no numba kernel is
    loaded): the same scenes, slower per scene. For a process that builds one scene and should not
    pay numba's start-up for it (a sweep's parent checks a generator's options on the first scene)."""
    token = _REFERENCE.set(True)
    try:
        yield
    finally:
        _REFERENCE.reset(token)


class Field:
    """Disjoint placement: a new polygon must stay ``gap`` away from the others and the keep-outs.

    :meth:`fits` is the rule below, written with shapely (:meth:`fits_shapely`, the reference); it
    is decided by :func:`_certify`, a kernel that computes the same quantities in floats and answers
    only when every comparison clears its threshold by more than a margin far above the float error
    of either computation (``_margin``); otherwise - never seen in practice - the shapely rule itself
    decides. So the generators' scenes are bit for bit those of the shapely rule, at a fraction of
    its cost (no shapely object per attempt). A shape fits iff

    * it is a valid polygon (shapely's ``is_valid``);
    * for each keep-out disc (centre k, radius r): k is not covered by it, and it is not closer than
      r to k while its circumcircle about its vertex mean comes within r of k;
    * for each placed polygon whose circumcircle comes within ``gap`` of its own: they are at least
      ``gap`` apart.
    """

    def __init__(self, gap: float, keep_out: Sequence[tuple[Sequence[float], float]] = ()):
        self.gap = gap
        self.circles: list[tuple[float, float, float]] = []  # centre x, y, circumradius
        self.obstacles: list[Obstacle] = []
        self.keep_out = [(np.asarray(c, dtype=float), float(r)) for c, r in keep_out]
        self._shapes: list[tuple[np.ndarray, tuple[np.ndarray, ...]]] = []  # each placed xy, holes
        self._polys: list[shapely.Polygon] = []  # shapely polygons of _shapes, built for the reference
        # the placed rings, flat: vertices, ring starts (and the end), each ring's polygon; circles
        self._pts = np.empty((256, 2))
        self._npts = 0
        self._ring_start = np.zeros(64, dtype=np.int64)
        self._ring_owner = np.zeros(64, dtype=np.int64)
        self._nrings = 0
        self._circ = np.empty((64, 3))
        self._scale = abs(float(gap))  # the largest |coordinate| placed (and the gap), for the margin
        self._starts: dict[int, np.ndarray] = {}

    @property
    def polys(self) -> list[shapely.Polygon]:
        """The placed obstacles as shapely polygons."""
        while len(self._polys) < len(self._shapes):
            xy, holes = self._shapes[len(self._polys)]
            self._polys.append(shapely.Polygon(xy, holes))
        return self._polys

    def fits(self, xy: np.ndarray, holes: Sequence[np.ndarray] = ()) -> bool:
        """Whether the polygon ``xy`` (with ``holes``) may be placed: the rule of :meth:`fits_shapely`."""
        if type(xy) is not np.ndarray or xy.dtype != np.float64 or not xy.flags.c_contiguous:
            xy = np.ascontiguousarray(xy, dtype=float)
        if _REFERENCE.get():
            return self.fits_shapely(xy, holes)
        if holes:
            rings = [xy, *(np.asarray(h, dtype=float) for h in holes)]
            new = np.concatenate(rings)
            starts = np.cumsum([0] + [len(r) for r in rings])
        else:
            new = xy
            starts = self._starts.get(len(xy))
            if starts is None:
                starts = self._starts[len(xy)] = np.array([0, len(xy)])
        keep = np.array([(c[0], c[1], r) for c, r in self.keep_out], dtype=float).reshape(-1, 3)
        n = len(self.circles)
        verdict = _certify(new, starts, self._pts[:self._npts], self._ring_start[:self._nrings + 1],
                           self._ring_owner[:self._nrings], self._circ[:n], keep, float(self.gap),
                           self._scale)
        if verdict == _UNSURE:
            return self.fits_shapely(xy, holes)
        return verdict == _FITS

    def fits_shapely(self, xy: np.ndarray, holes: Sequence[np.ndarray] = ()) -> bool:
        """The placement rule with shapely (the reference :meth:`fits` follows)."""
        c = xy.mean(axis=0)
        rad = float(np.hypot(*(xy - c).T).max())
        poly = shapely.Polygon(xy, holes)
        if not poly.is_valid:
            return False
        for kc, kr in self.keep_out:
            if np.hypot(*(c - kc)) <= rad + kr and poly.distance(shapely.Point(kc)) < kr:
                return False
            if poly.covers(shapely.Point(kc)):
                return False
        for (cx, cy, cr), p in zip(self.circles, self.polys, strict=True):
            if math.hypot(c[0] - cx, c[1] - cy) > rad + cr + self.gap:
                continue
            if p.distance(poly) < self.gap:
                return False
        return True

    def add(self, xy: np.ndarray, holes: Sequence[np.ndarray] = ()) -> bool:
        """Place the polygon if it :meth:`fits`; whether it was placed."""
        if not self.fits(xy, holes):
            return False
        xy = np.array(xy, dtype=float)  # copies: the caller may reuse its arrays
        holes = tuple(np.array(h, dtype=float) for h in holes)
        c = xy.mean(axis=0)
        circle = (float(c[0]), float(c[1]), float(np.hypot(*(xy - c).T).max()))
        self.circles.append(circle)
        self._circ = _grown(self._circ, len(self.circles))
        self._circ[len(self.circles) - 1] = circle
        owner = len(self._shapes)
        self._shapes.append((xy, holes))
        for ring in (xy, *holes):
            end = self._npts + len(ring)
            self._pts = _grown(self._pts, end)
            self._pts[self._npts:end] = ring
            self._npts = end
            self._nrings += 1
            self._ring_start = _grown(self._ring_start, self._nrings + 1)
            self._ring_owner = _grown(self._ring_owner, self._nrings)
            self._ring_start[self._nrings] = end
            self._ring_owner[self._nrings - 1] = owner
            self._scale = max(self._scale, float(np.abs(ring).max(initial=0.0)))
        self.obstacles.append(as_obstacle(xy, holes))
        return True


def _grown(buf: np.ndarray, size: int) -> np.ndarray:
    """``buf``, or a copy twice as long (or more) when it is shorter than ``size``."""
    if len(buf) >= size:
        return buf
    out = np.empty((max(size, 2 * len(buf)),) + buf.shape[1:], dtype=buf.dtype)
    out[:len(buf)] = buf
    return out


# -------------------------------------------------------------- the placement rule, certified in floats

_FITS, _NOT, _UNSURE = 1, 0, 2


@jit
def _margin(scale: float) -> float:
    """How far a computed distance must clear a threshold for :func:`_certify` to answer: a million
    machine epsilons of the field's largest coordinate (the distances of either computation, GEOS's or
    the kernel's, are within a few tens of epsilons of the exact value). This is no geometric
    tolerance: a comparison inside the margin is handed to the shapely rule."""
    return 1e3 * ULPS * max(1.0, scale)


@jit
def _seg_dist(px, py, ax, ay, bx, by):
    """Distance from (px, py) to the segment (a, b)."""
    dx = bx - ax
    dy = by - ay
    l2 = dx * dx + dy * dy
    if l2 == 0.0:
        return math.hypot(px - ax, py - ay)
    u = ((px - ax) * dx + (py - ay) * dy) / l2
    if u <= 0.0:
        return math.hypot(px - ax, py - ay)
    if u >= 1.0:
        return math.hypot(px - bx, py - by)
    return abs((ax - px) * dy - (ay - py) * dx) / math.sqrt(l2)


@jit
def _ring_dist(px, py, pts, lo, hi):
    """Distance from (px, py) to the closed ring pts[lo:hi]."""
    d = math.inf
    for i in range(lo, hi):
        j = i + 1 if i + 1 < hi else lo
        d = min(d, _seg_dist(px, py, pts[i, 0], pts[i, 1], pts[j, 0], pts[j, 1]))
    return d


@jit
def _ring_parity(px, py, pts, lo, hi):
    """Crossings of the ray from (px, py) toward +x with the closed ring pts[lo:hi], mod 2 (exact
    for a point farther than the float error from the ring)."""
    inside = False
    for i in range(lo, hi):
        j = i + 1 if i + 1 < hi else lo
        yi = pts[i, 1]
        yj = pts[j, 1]
        if (yi > py) != (yj > py):
            x = pts[i, 0] + (py - yi) * (pts[j, 0] - pts[i, 0]) / (yj - yi)
            if px < x:
                inside = not inside
    return inside


@jit
def _crossing(pts, i, j, qts, k, h, m):
    """Whether the segments pts[i]-pts[j] and qts[k]-qts[h] meet: 1 they cross (each has its
    endpoints on either side of the other's line, farther than ``m``), 0 they are apart (one's
    endpoints farther than ``m`` on one side of the other's line, or their shadows on the direction of
    one more than ``m`` apart: these separate whatever the float error), 2 unsure."""
    ax, ay, bx, by = pts[i, 0], pts[i, 1], pts[j, 0], pts[j, 1]
    cx, cy, dx, dy = qts[k, 0], qts[k, 1], qts[h, 0], qts[h, 1]
    ux, uy = bx - ax, by - ay
    vx, vy = dx - cx, dy - cy
    lab = math.hypot(ux, uy)
    lcd = math.hypot(vx, vy)
    o1 = ux * (cy - ay) - uy * (cx - ax)  # C, D against the line AB, times |AB|
    o2 = ux * (dy - ay) - uy * (dx - ax)
    o3 = vx * (ay - cy) - vy * (ax - cx)  # A, B against the line CD, times |CD|
    o4 = vx * (by - cy) - vy * (bx - cx)
    t1 = m * lab
    t2 = m * lcd
    if (abs(o1) > t1 and abs(o2) > t1 and (o1 > 0.0) == (o2 > 0.0)) or \
            (abs(o3) > t2 and abs(o4) > t2 and (o3 > 0.0) == (o4 > 0.0)):
        return 0
    if abs(o1) > t1 and abs(o2) > t1 and abs(o3) > t2 and abs(o4) > t2:
        return 1  # opposite sides both ways
    pc = ux * (cx - ax) + uy * (cy - ay)  # the shadows on AB's direction (A at 0, B at |AB|^2) ...
    pd = ux * (dx - ax) + uy * (dy - ay)
    if max(pc, pd) < -t1 or min(pc, pd) > lab * lab + t1:
        return 0
    pa = vx * (ax - cx) + vy * (ay - cy)  # ... and on CD's
    pb = vx * (bx - cx) + vy * (by - cy)
    if max(pa, pb) < -t2 or min(pa, pb) > lcd * lcd + t2:
        return 0
    return 2


@jit
def _edges_dist(pts, a, a2, qts, b, b2):
    """Least distance between the endpoints of either segment and the other segment."""
    return min(_seg_dist(pts[a, 0], pts[a, 1], qts[b, 0], qts[b, 1], qts[b2, 0], qts[b2, 1]),
               _seg_dist(pts[a2, 0], pts[a2, 1], qts[b, 0], qts[b, 1], qts[b2, 0], qts[b2, 1]),
               _seg_dist(qts[b, 0], qts[b, 1], pts[a, 0], pts[a, 1], pts[a2, 0], pts[a2, 1]),
               _seg_dist(qts[b2, 0], qts[b2, 1], pts[a, 0], pts[a, 1], pts[a2, 0], pts[a2, 1]))


@jit
def _valid(pts, starts, m):
    """1 if the polygon (rings pts[starts[r]:starts[r + 1]], the first the shell) is certainly valid:
    every ring of 3 or more vertices; two edges that are neighbours on a ring (p -> v, v -> q) with
    neither far endpoint within ``m`` of the other edge (they meet at v only); every other two edges
    farther apart than ``m``; each hole inside the shell and outside the other holes. Else 2 (unsure:
    the shapely rule decides)."""
    nr = len(starts) - 1
    for r in range(nr):
        if starts[r + 1] - starts[r] < 3:
            return 2
    for r in range(nr):
        lo, hi = starts[r], starts[r + 1]
        for i in range(lo, hi):  # edge i -> i + 1 and the next edge i + 1 -> i + 2: neighbours
            v = i + 1 if i + 1 < hi else lo
            q = v + 1 if v + 1 < hi else lo
            if (_seg_dist(pts[q, 0], pts[q, 1], pts[i, 0], pts[i, 1], pts[v, 0], pts[v, 1]) <= m
                    or _seg_dist(pts[i, 0], pts[i, 1], pts[v, 0], pts[v, 1], pts[q, 0], pts[q, 1]) <= m):
                return 2
    for r in range(nr):
        lo, hi = starts[r], starts[r + 1]
        for a in range(lo, hi):
            a2 = a + 1 if a + 1 < hi else lo
            for s in range(r, nr):
                slo, shi = starts[s], starts[s + 1]
                for b in range(a + 1 if s == r else slo, shi):
                    b2 = b + 1 if b + 1 < shi else slo
                    if s == r and (b == a2 or b2 == a):
                        continue  # neighbours: checked above
                    if _edges_dist(pts, a, a2, pts, b, b2) <= m or _crossing(pts, a, a2, pts, b, b2, m) != 0:
                        return 2
    for h in range(1, nr):
        px, py = pts[starts[h], 0], pts[starts[h], 1]
        if not _ring_parity(px, py, pts, starts[0], starts[1]):
            return 2
        for g in range(1, nr):
            if g != h and _ring_parity(px, py, pts, starts[g], starts[g + 1]):
                return 2
    return 1


@jit
def _certify(new, starts, placed, ring_start, ring_owner, circ, keep, gap, scale):
    """The placement rule of :meth:`Field.fits_shapely` for the polygon ``new`` (rings
    new[starts[r]:starts[r + 1]]) against the placed rings (placed[ring_start[r]:ring_start[r + 1]],
    of polygon ring_owner[r]; circles circ[i] = centre x, y, circumradius) and the keep-out discs
    keep[i] = x, y, r: _FITS, _NOT, or _UNSURE when a comparison the answer depends on is within the
    margin ``m`` (:func:`_margin` of the largest |coordinate|, at least ``scale``). The rule is a
    conjunction, so one comparison that fails by more than ``m`` answers _NOT."""
    unsure = False
    for i in range(len(new)):
        scale = max(scale, abs(new[i, 0]), abs(new[i, 1]))
    for i in range(len(keep)):
        scale = max(scale, abs(keep[i, 0]), abs(keep[i, 1]))
    m = _margin(scale)
    k = starts[1]
    cx = 0.0
    cy = 0.0
    for i in range(k):
        cx += new[i, 0]
        cy += new[i, 1]
    cx /= k
    cy /= k
    rad = 0.0
    for i in range(k):
        rad = max(rad, math.hypot(new[i, 0] - cx, new[i, 1] - cy))
    if _valid(new, starts, m) != 1:
        return 2
    nr = len(starts) - 1
    # the keep-out discs
    for q in range(len(keep)):
        kx, ky, kr = keep[q, 0], keep[q, 1], keep[q, 2]
        db = math.inf
        for r in range(nr):
            db = min(db, _ring_dist(kx, ky, new, starts[r], starts[r + 1]))
        if db <= m:
            unsure = True  # on the boundary, or nearly: covered or not is the reference's call
            continue
        inside = False
        for r in range(nr):
            if _ring_parity(kx, ky, new, starts[r], starts[r + 1]):
                inside = not inside
        if inside:
            return 0  # covered
        near = math.hypot(cx - kx, cy - ky) - (rad + kr)
        if near > m:
            continue  # the circumcircle test skips the distance
        if abs(db - kr) <= m:
            unsure = True
        elif db < kr:
            if near < -m:
                return 0
            unsure = True
    # the placed polygons
    if gap <= 0.0:
        return 2 if unsure else 1  # no distance is below a gap <= 0
    nring = len(ring_owner)
    r0 = 0
    for j in range(len(circ)):
        r1 = r0
        while r1 < nring and ring_owner[r1] == j:
            r1 += 1
        near = math.hypot(cx - circ[j, 0], cy - circ[j, 1]) - (rad + circ[j, 2] + gap)
        if near > m:
            r0 = r1
            continue
        sure = near < -m  # the reference measures this pair
        if gap <= 4.0 * m:  # a gap within the float error: "closer than the gap" is shapely's call
            unsure = True
            r0 = r1
            continue
        # least distance between a vertex of one and an edge of the other
        d = math.inf
        for r in range(r0, r1):
            lo, hi = ring_start[r], ring_start[r + 1]
            for i in range(lo, hi):
                for s in range(nr):
                    d = min(d, _ring_dist(placed[i, 0], placed[i, 1], new, starts[s], starts[s + 1]))
        for i in range(len(new)):
            for r in range(r0, r1):
                d = min(d, _ring_dist(new[i, 0], new[i, 1], placed, ring_start[r], ring_start[r + 1]))
        if d < gap - m:
            if sure:
                return 0
            unsure = True
            r0 = r1
            continue
        if d <= gap + m:
            unsure = True
        # farther than gap - m at every vertex: apart unless the edges cross or one holds the other
        meet = 0
        for s in range(nr):
            lo, hi = starts[s], starts[s + 1]
            for a in range(lo, hi):
                a2 = a + 1 if a + 1 < hi else lo
                for r in range(r0, r1):
                    blo, bhi = ring_start[r], ring_start[r + 1]
                    for b in range(blo, bhi):
                        b2 = b + 1 if b + 1 < bhi else blo
                        c = _crossing(new, a, a2, placed, b, b2, m)
                        if c == 1:
                            meet = 1
                        elif c == 2 and meet == 0:
                            meet = 2
        if meet == 0:
            inside = False  # the new shell's first vertex in the placed polygon
            for r in range(r0, r1):
                if _ring_parity(new[0, 0], new[0, 1], placed, ring_start[r], ring_start[r + 1]):
                    inside = not inside
            if inside:
                meet = 1
        if meet == 0:
            for r in range(r0, r1):  # each placed ring's first vertex in the new polygon
                px, py = placed[ring_start[r], 0], placed[ring_start[r], 1]
                inside = False
                for s in range(nr):
                    if _ring_parity(px, py, new, starts[s], starts[s + 1]):
                        inside = not inside
                if inside:
                    meet = 1
        if meet == 1:
            if sure:
                return 0
            unsure = True
        elif meet == 2:
            unsure = True
        r0 = r1
    return 2 if unsure else 1


def endpoints_across(rng: np.random.Generator, size: float) -> tuple[np.ndarray, np.ndarray, float]:
    """S and T across a square field [0, size]^2: on a random diameter, 0.85 size apart."""
    theta = float(rng.uniform(0, 2 * math.pi))
    u = np.array([math.cos(theta), math.sin(theta)])
    c = np.array([size / 2, size / 2]) + rng.uniform(-0.05, 0.05, 2) * size
    return c - 0.425 * size * u, c + 0.425 * size * u, theta


def make_scene(kind: str, start, goal, obstacles, params: dict, reachable: bool, name: str | None) -> Scene:
    """The Scene with ``meta = {generator, params, reachable}``; named ``name`` or ``kind``."""
    meta = {"generator": kind, "params": params, "reachable": reachable}
    return Scene(start=[float(v) for v in start], goal=[float(v) for v in goal], obstacles=obstacles,
                 name=name or kind, meta=meta)


def fill_field(rng: np.random.Generator, fld: Field, n: int, size: float, make: Callable[[], np.ndarray],
          tries: int = 30) -> None:
    """Up to ``n`` shapes from ``make`` at uniform positions and angles in [0, size]^2, at most
    ``n * tries`` attempts; each kept only if it fits in ``fld``."""
    placed = 0
    for _ in range(n * tries):
        if placed >= n:
            break
        shape = make()
        xy = place_shape(shape, rng.uniform(0, size, 2), float(rng.uniform(0, 2 * math.pi)))
        placed += fld.add(xy)


def place_blockers(rng: np.random.Generator, fld: Field, s: np.ndarray, t: np.ndarray, k: int,
              make: Callable[[], np.ndarray], face_start: bool = False) -> None:
    """Up to ``k`` obstacles centred near the segment ST (at 15..85 % of it, shifted sideways by up to
    a quarter of their extent), turned across it - or, with ``face_start``, opening toward S."""
    d = t - s
    n = np.array([-d[1], d[0]]) / np.hypot(*d)
    ang = math.atan2(d[1], d[0])
    for f in np.sort(rng.uniform(0.15, 0.85, size=k)):
        for _ in range(20):
            a = ang + math.pi if face_start else ang + math.pi / 2 + rng.uniform(-0.35, 0.35)
            shape = place_shape(make(), (0.0, 0.0), a)
            ext = float(np.ptp(shape @ n))
            if fld.add(shape + s + f * d + n * rng.uniform(-0.25, 0.25) * ext):
                break

