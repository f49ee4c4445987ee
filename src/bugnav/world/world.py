"""World: the prepared geometry of a scene. The only object that knows where the obstacles are.

Robots and sensors hold a World privately and answer planners' questions from it; planners never
receive one (see ``bugnav.robots`` and ``bugnav.sensing``).

Rings are stored oriented so that the obstacle's interior lies on the LEFT of every edge when the
ring is walked forward: shells counter-clockwise, holes clockwise.

The queries here are exact on polygons up to the one tolerance policy (:mod:`bugnav.geometry.tolerance`):

* :meth:`World.first_contact` - where a straight motion first *enters* an obstacle's interior;
* :meth:`World.blocked` - whether a motion from a boundary point in a direction enters the interior;
* boundary locations (:class:`BoundaryPoint`) and the walk from one to the next vertex.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from bugnav.geometry.contact import HAVE_KERNEL, ContactIndex, first_contact_all, scan
from bugnav.geometry.jit import numba
from bugnav.geometry.polygons import _fsum, clean_ring_indices, ring_fsums, ring_neighbours, signed_area
from bugnav.world.arrays import SceneArrays
from bugnav.world.scene import Point, Scene

TWO_PI = 2.0 * math.pi
#: worlds with at most this many edges (a box or two) test every edge per contact query (numpy, no kernel:
#: a fresh process starts faster); bigger ones walk the grid index (the same answers, bit for bit)
SMALL_WORLD_EDGES = 16
#: a bigger world's first contact queries test every edge in one compiled pass (contact.scan); after this
#: many the grid index is built and walked (a pass costs about a sixteenth of the build: a one-off run
#: of a few straight moves never builds it, and a long run pays at most about twice the build)
SCAN_QUERIES = 16


def _world_order(a: SceneArrays) -> tuple[np.ndarray, np.ndarray]:
    """Indices into ``a.points`` of the vertices the World keeps, ring after ring, each ring cleaned
    (:func:`~bugnav.geometry.polygons.clean_ring`) and oriented (shells counter-clockwise, holes
    clockwise, :func:`~bugnav.geometry.polygons.oriented`); and the kept size of every ring.

    Vectorised over all rings; a ring is handed to the scalar functions whenever a float decision
    could differ from theirs (a distance within 1e-9 of the tolerance, an area near 0): the result is
    bit for bit theirs."""
    pts, start, count = a.points, a.ring_start, a.ring_count
    tl = a.tol.length
    n_rings = len(start)
    if n_rings == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    hole = a.ring_index > 0
    if HAVE_KERNEL:  # the same decisions in one compiled pass (_order_pass)
        fwd, scalar = _order_pass(np.ascontiguousarray(pts, dtype=np.float64), start, count, hole, tl)
        if not scalar.any():
            return fwd, count.copy()
        return _splice_scalar_rings(pts, start, count, hole, tl, fwd, scalar)
    rid = a.vertex_ring()
    last = start + count - 1
    # consecutive vertices (no wrap) and the closing pair (last, first) of each ring
    step = np.hypot(np.diff(pts[:, 0]), np.diff(pts[:, 1])) if len(pts) > 1 else np.zeros(0)
    same_ring = rid[1:] == rid[:-1] if len(pts) > 1 else np.zeros(0, dtype=bool)
    near = 1.0 + 1e-9
    scalar = count < 3
    np.logical_or.at(scalar, rid[1:][same_ring], step[same_ring] <= tl * near)
    ok = count > 0
    closing = np.full(n_rings, np.inf)
    closing[ok] = np.hypot(pts[last[ok], 0] - pts[start[ok], 0], pts[last[ok], 1] - pts[start[ok], 1])
    scalar |= closing <= tl * near
    # signed areas relative to each ring's first vertex (the wrap term vanishes there)
    x = pts[:, 0] - pts[start[rid], 0]
    y = pts[:, 1] - pts[start[rid], 1]
    if len(pts) > 1:
        t1 = np.where(same_ring, x[:-1] * y[1:], 0.0)
        t2 = np.where(same_ring, x[1:] * y[:-1], 0.0)
        area2 = np.bincount(rid[:-1], weights=t1 - t2, minlength=n_rings)
        size = np.bincount(rid[:-1], weights=np.abs(t1) + np.abs(t2), minlength=n_rings)
    else:
        area2 = size = np.zeros(n_rings)
    scalar |= ~(np.abs(area2) > 1e-8 * size)  # the sign could differ from signed_area's: ask it
    flip = (area2 < 0) != hole
    # fast rings: their own vertices, reversed where flipped
    pos = np.arange(len(pts), dtype=np.int64) - start[rid]
    fwd = np.where(flip[rid], last[rid] - pos, np.arange(len(pts), dtype=np.int64))
    if not scalar.any():
        return fwd, count.copy()
    return _splice_scalar_rings(pts, start, count, hole, tl, fwd, scalar)


def _splice_scalar_rings(pts: np.ndarray, start: np.ndarray, count: np.ndarray, hole: np.ndarray, tl: float,
                         fwd: np.ndarray, scalar: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """_world_order's result: ``fwd`` (every ring's own vertices, reversed where flipped) with the
    ``scalar`` rings cleaned and oriented by the scalar functions instead."""
    sizes = count.copy()
    pieces: dict[int, np.ndarray] = {}
    for k in np.flatnonzero(scalar).tolist():
        lo = int(start[k])
        raw = pts[lo:lo + int(count[k])]
        keep = clean_ring_indices(raw, tl)
        ring = raw[keep]
        rev = (signed_area(ring) < 0) != bool(hole[k])
        pieces[k] = lo + (keep[::-1] if rev else keep)
        sizes[k] = len(keep)
    take = ~np.repeat(scalar, count)
    out = []
    bounds = np.append(start, len(pts)).tolist()
    k0 = 0
    for k in sorted(pieces):  # splice the scalar rings in, in ring order
        out.append(fwd[bounds[k0]:bounds[k]][take[bounds[k0]:bounds[k]]])
        out.append(pieces[k])
        k0 = k + 1
    out.append(fwd[bounds[k0]:][take[bounds[k0]:]])
    return np.concatenate(out).astype(np.int64), sizes


def _kernel(f):
    return numba.njit(cache=True, error_model="numpy")(f) if HAVE_KERNEL else f


@_kernel
def _order_pass(pts, start, count, hole, tl):
    """_world_order's vectorised decisions, ring by ring with the same float expressions: the forward
    (or reversed, where the ring must be flipped) vertex order, and the rings for the scalar functions."""
    n_rings = start.shape[0]
    near = tl * (1.0 + 1e-9)
    scalar = np.zeros(n_rings, dtype=np.bool_)
    fwd = np.empty(pts.shape[0], dtype=np.int64)
    for r in range(n_rings):
        s0 = start[r]
        c = count[r]
        if c < 3:
            scalar[r] = True
        if c == 0:
            continue
        fx = pts[s0, 0]
        fy = pts[s0, 1]
        area2 = 0.0
        size = 0.0
        for q in range(c - 1):
            i = s0 + q
            if math.hypot(pts[i + 1, 0] - pts[i, 0], pts[i + 1, 1] - pts[i, 1]) <= near:
                scalar[r] = True
            t1 = (pts[i, 0] - fx) * (pts[i + 1, 1] - fy)
            t2 = (pts[i + 1, 0] - fx) * (pts[i, 1] - fy)
            area2 += t1 - t2
            size += abs(t1) + abs(t2)
        last = s0 + c - 1
        if math.hypot(pts[last, 0] - fx, pts[last, 1] - fy) <= near:
            scalar[r] = True
        if not abs(area2) > 1e-8 * size:
            scalar[r] = True
        flip = (area2 < 0.0) != hole[r]
        for q in range(c):
            fwd[s0 + q] = last - q if flip else s0 + q
    return fwd, scalar


@_kernel
def _edges_pass(pts, idx, sizes):
    """For the kept vertices ``pts[idx]``, rings one after the other: those vertices, the (E, 4) edges,
    each vertex's previous vertex, each edge's ring, each ring's first edge; the (7, E) array ``hot``
    of the rows x, y, ux, uy, edge length, out angle, wedge (what :meth:`World._prepare` computes with
    numpy: ``math.hypot`` and ``math.atan2`` are libm's ``hypot`` and ``atan2``, which numpy's loops
    call, and ``%`` is numpy's ``mod``; the tests hold the two to the same bits); and the ring
    perimeters (``math.fsum`` of their lengths, :func:`~bugnav.geometry.polygons.ring_fsums`) with
    ``ok`` True, or ``ok`` False (a length not finite or not below 1e300: the caller sums them)."""
    n = idx.shape[0]
    ring_pts = np.empty((n, 2))
    for i in range(n):
        ring_pts[i, 0] = pts[idx[i], 0]
        ring_pts[i, 1] = pts[idx[i], 1]
    edges = np.empty((n, 4))
    prev = np.empty(n, dtype=np.int64)
    edge_ring = np.empty(n, dtype=np.int64)
    first = np.empty(sizes.shape[0], dtype=np.int64)
    dx = np.empty(n)
    dy = np.empty(n)
    hot = np.empty((7, n))
    ok = True
    s0 = 0
    for r in range(sizes.shape[0]):
        c = sizes[r]
        first[r] = s0
        for q in range(c):
            i = s0 + q
            j = s0 if q == c - 1 else i + 1
            edges[i, 0] = ring_pts[i, 0]
            edges[i, 1] = ring_pts[i, 1]
            edges[i, 2] = ring_pts[j, 0]
            edges[i, 3] = ring_pts[j, 1]
            ex = ring_pts[j, 0] - ring_pts[i, 0]
            ey = ring_pts[j, 1] - ring_pts[i, 1]
            dx[i] = ex
            dy[i] = ey
            prev[i] = s0 + c - 1 if q == 0 else i - 1
            edge_ring[i] = r
            ln = math.hypot(ex, ey)
            hot[0, i] = ring_pts[i, 0]
            hot[1, i] = ring_pts[i, 1]
            hot[2, i] = ex / ln
            hot[3, i] = ey / ln
            hot[4, i] = ln
            hot[5, i] = math.atan2(ey, ex)
            if not ln < 1e300:
                ok = False
        s0 += c
    for i in range(n):
        hot[6, i] = (math.atan2(-dy[prev[i]], -dx[prev[i]]) - hot[5, i]) % TWO_PI
    perims = np.empty(sizes.shape[0])
    if ok:
        partials = np.empty(128)
        for r in range(sizes.shape[0]):
            perims[r] = _fsum(hot[4], first[r], first[r] + sizes[r], partials)
    return ring_pts, edges, prev, edge_ring, first, hot, perims, ok


@dataclass(frozen=True)
class RingInfo:
    obstacle: int  # index of the obstacle in the scene
    is_hole: bool
    first_edge: int  # index of this ring's first edge in World.edges
    n: int  # number of vertices (= edges)
    perimeter: float


class RingInfos(Sequence):
    """The :class:`RingInfo` of every ring, made on first access (a map has thousands of rings and a
    run touches a few)."""

    __slots__ = ("_cols", "_made")

    def __init__(self, owner: np.ndarray, index: np.ndarray, first: list[int], n: list[int], perimeter: list[float]):
        """``owner``, ``index``: each ring's obstacle and its place in it (0: the shell), as arrays."""
        self._cols = (owner, index, first, n, perimeter)
        self._made: list[RingInfo | None] = [None] * len(owner)

    def __len__(self) -> int:
        return len(self._made)

    def __getitem__(self, k):
        if isinstance(k, slice):
            return [self[i] for i in range(*k.indices(len(self)))]
        info = self._made[k]
        if info is None:
            owner, index, first, n, perimeter = self._cols
            info = RingInfo(int(owner[k]), bool(index[k] > 0), first[k], n[k], perimeter[k])
            self._made[k] = info
        return info

    def __eq__(self, other) -> bool:
        return isinstance(other, Sequence) and len(self) == len(other) and all(
            a == b for a, b in zip(self, other, strict=True))

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return repr(list(self))


@dataclass(frozen=True, slots=True)
class BoundaryPoint:
    """A point on a ring: edge ``k`` of ring ``ring`` (local index), at distance ``s`` from its start
    vertex, 0 <= s < edge length. ``s == 0`` means the point is vertex ``k``."""

    ring: int
    k: int
    s: float


class World:
    """Prepared geometry: oriented rings, a flat edge array, ring perimeters, the tolerance.

    Attributes
    ----------
    scene : the Scene it was built from
    tol : the :class:`Tolerance` for this scene
    rings : list of (n, 2) float arrays, interior on the left
    ring_info : list of :class:`RingInfo`
    edges : (E, 4) float array of [x0, y0, x1, y1], ring after ring, in ring order
    edge_ring : (E,) int array, the ring of each edge
    """

    def __init__(self, scene: Scene, arrays: SceneArrays | None = None):
        """``arrays``: the scene's :class:`~bugnav.world.arrays.SceneArrays` if already read (a
        prepared scene shares them with validation and the metrics)."""
        self.scene = scene
        a = SceneArrays.of(scene) if arrays is None else arrays
        self.tol = a.tol
        idx, sizes = _world_order(a)  # the kept vertices of every ring, interior on the left
        n_rings = len(sizes)
        if HAVE_KERNEL and len(idx):
            ring_pts, self.edges, self.edge_prev, self.edge_ring, first, hot, perims, ok = _edges_pass(
                np.ascontiguousarray(a.points, dtype=np.float64), idx, sizes)
            self.edge_len = hot[4]
            self.edge_u = hot[2:4].T
            self.vert_out_angle = hot[5]
            self.vert_wedge = hot[6]
        else:
            ring_pts = a.points[idx]
            first = np.zeros(n_rings, dtype=np.int64)
            if n_rings > 1:
                np.cumsum(sizes[:-1], out=first[1:])
            nxt, prev = ring_neighbours(sizes)
            self.edges = np.hstack([ring_pts, ring_pts[nxt]]) if len(ring_pts) else np.zeros((0, 4))
            self.edge_ring = np.repeat(np.arange(n_rings, dtype=np.int64), sizes)
            self._prepare(prev)
            hot = np.vstack([ring_pts.T, self.edge_u.T, self.edge_len, self.vert_out_angle, self.vert_wedge])
            ok = False
        first_py = first.tolist()
        bounds = first_py + [len(ring_pts)]
        self._ring_pts = ring_pts
        self._bounds = bounds
        #: per ring, its perimeter (math.fsum of its edge lengths); their fsum is total_perimeter
        self.perimeters: list[float] = (perims if ok else ring_fsums(self.edge_len, first, sizes)).tolist()
        self.total_perimeter = math.fsum(self.perimeters)
        self._first_py = first_py
        self._n_py = sizes.tolist()
        self.ring_info: Sequence[RingInfo] = RingInfos(a.ring_owner, a.ring_index, self._first_py, self._n_py,
                                                            self.perimeters)
        # python-float copies for the scalar hot paths, made ring by ring on first use (_fill: a run reads
        # the few rings it meets) from ``_hot``, the (7, E) rows x, y, ux, uy, length, out angle, wedge:
        # _rc[r] is [xs, ys, uxs, uys, lengths, outs, wedges] of ring r (vertex k at index k), or None
        self._hot = hot
        self._scans_left = SCAN_QUERIES
        self._rc: list[list[list[float]] | None] = [None] * n_rings

    def _fill(self, ring: int) -> list[list[float]]:
        """The python-float copies of ring ``ring``'s vertices, directions, lengths and wedges."""
        c = self._hot[:, self._bounds[ring]:self._bounds[ring + 1]].tolist()
        self._rc[ring] = c
        return c

    # ------------------------------------------------------------------ preparation
    def _prepare(self, prev: np.ndarray) -> None:
        e = self.edges
        dx = e[:, 2] - e[:, 0]
        dy = e[:, 3] - e[:, 1]
        self.edge_len = np.hypot(dx, dy)
        with np.errstate(invalid="ignore", divide="ignore"):
            self.edge_u = np.stack([dx / self.edge_len, dy / self.edge_len], axis=1)
        # Per vertex (= start of each edge): the interior wedge, from the out-edge direction
        # counter-clockwise to the reversed in-edge direction.
        self.vert_out_angle = np.arctan2(dy, dx)
        self.edge_prev = prev  # rings are stored one after the other
        back = np.arctan2(-dy[prev], -dx[prev])  # direction from the vertex back along the in-edge
        self.vert_wedge = np.mod(back - self.vert_out_angle, TWO_PI)

    # ------------------------------------------------------------------ locations
    @cached_property
    def rings(self) -> list[np.ndarray]:
        """Per ring, its (n, 2) vertices, interior on the left (views of one flat array)."""
        b = self._bounds
        return [self._ring_pts[b[k]:b[k + 1]] for k in range(len(b) - 1)]

    def ring_vertex(self, ring: int, k: int) -> Point:
        c = self._rc[ring] or self._fill(ring)
        k %= self._n_py[ring]
        return (c[0][k], c[1][k])

    def point_of(self, bp: BoundaryPoint) -> Point:
        c = self._rc[bp.ring] or self._fill(bp.ring)
        k = bp.k % self._n_py[bp.ring]
        if bp.s == 0.0:
            return (c[0][k], c[1][k])
        return (c[0][k] + bp.s * c[2][k], c[1][k] + bp.s * c[3][k])

    def snap(self, ring: int, k: int, s: float) -> BoundaryPoint:
        """A boundary point on edge k at distance s, snapped to a vertex within the tolerance."""
        c = self._rc[ring] or self._fill(ring)
        n = self._n_py[ring]
        k %= n
        length = c[4][k]
        if s <= self.tol.length:
            return BoundaryPoint(ring, k, 0.0)
        if length - s <= self.tol.length:
            return BoundaryPoint(ring, (k + 1) % n, 0.0)
        return BoundaryPoint(ring, k, s)

    def edge_length(self, ring: int, k: int) -> float:
        c = self._rc[ring] or self._fill(ring)
        return c[4][k % self._n_py[ring]]

    def edge_dir(self, ring: int, k: int) -> tuple[float, float]:
        c = self._rc[ring] or self._fill(ring)
        k %= self._n_py[ring]
        return (c[2][k], c[3][k])

    # ------------------------------------------------------------------ local tests
    def vertex_blocks(self, ring: int, k: int, dx: float, dy: float) -> bool:
        """True if direction (dx, dy) from vertex k of ring points strictly into the interior."""
        c = self._rc[ring] or self._fill(ring)
        k %= self._n_py[ring]
        if dx == 0.0 and dy == 0.0:
            return False
        rho = (math.atan2(dy, dx) - c[5][k]) % TWO_PI
        a = self.tol.angle
        return a < rho < c[6][k] - a

    def edge_blocks(self, ring: int, k: int, qx: float, qy: float) -> bool:
        """True if, from an interior point of edge k, the direction toward q enters the interior
        (q lies strictly on the interior side of the edge's line)."""
        c = self._rc[ring] or self._fill(ring)
        k %= self._n_py[ring]
        return c[2][k] * (qy - c[1][k]) - c[3][k] * (qx - c[0][k]) > self.tol.length

    def blocked(self, bp: BoundaryPoint, dx: float, dy: float) -> bool:
        """Does motion from boundary point ``bp`` in direction (dx, dy) enter the obstacle?"""
        if bp.s == 0.0:
            return self.vertex_blocks(bp.ring, bp.k, dx, dy)
        c = self._rc[bp.ring] or self._fill(bp.ring)
        k = bp.k % self._n_py[bp.ring]
        ux, uy = c[2][k], c[3][k]
        n = math.hypot(dx, dy)
        if n == 0.0:
            return False
        return (ux * dy - uy * dx) / n > self.tol.angle

    # ------------------------------------------------------------------ straight motion
    def first_contact(self, p: Point, q: Point, start: BoundaryPoint | None = None
                      ) -> tuple[float, BoundaryPoint] | None:
        """The first point of segment p->q at which the motion enters an obstacle's interior.

        Returns ``(distance from p, boundary point)`` or None if the segment is free up to q. Contacts
        within the tolerance of q are ignored (the motion ends at q). If the motion starts on the
        boundary (``start``), whether it is blocked at p itself is decided by :meth:`blocked`.
        """
        px, py = p
        dx, dy = q[0] - px, q[1] - py
        dist = math.hypot(dx, dy)
        if dist <= self.tol.length:
            return None
        if start is not None and self.blocked(start, dx, dy):
            return 0.0, start
        if len(self.edges) <= SMALL_WORLD_EDGES:  # every edge at once: no compiled kernel to load
            return self._contact(*first_contact_all(px, py, dx, dy, dist, self.tol.length, self.tol.angle,
                                                    self.edges, self.edge_len, self.vert_out_angle, self.vert_wedge))
        if self._scans_left > 0 and "_contact_index" not in self.__dict__:  # no index yet: every edge
            self._scans_left -= 1
            return self._contact(*scan(p, q, self.tol.length, self.tol.angle, self.edges, self.edge_len,
                                       self.vert_out_angle, self.vert_wedge))
        kind, j, t, s = self._contact_index.query(p, q, self.tol.length, self.tol.angle, self.edge_len,
                                                  self.vert_out_angle, self.vert_wedge)
        return self._contact(kind, j, t, s)

    def first_contact_all(self, p: Point, q: Point, start: BoundaryPoint | None = None
                          ) -> tuple[float, BoundaryPoint] | None:
        """:meth:`first_contact` by testing every edge (the reference the index is checked against)."""
        px, py = p
        dx, dy = q[0] - px, q[1] - py
        dist = math.hypot(dx, dy)
        if dist <= self.tol.length:
            return None
        if start is not None and self.blocked(start, dx, dy):
            return 0.0, start
        if len(self.edges) == 0:
            return None
        return self._contact(*first_contact_all(px, py, dx, dy, dist, self.tol.length, self.tol.angle, self.edges,
                                                self.edge_len, self.vert_out_angle, self.vert_wedge))

    def warm_contact(self) -> None:
        """Load the kernel of the next contact query (numba loads a kernel on its first call), so that a
        run loop started afterwards does not pay for it: the scan's (on no edges) while the world
        scans, else the index (built here if it is not yet) and its walk's."""
        if len(self.edges) <= SMALL_WORLD_EDGES:
            return
        p = (float(self.edges[0, 0]), float(self.edges[0, 1]))
        if self._scans_left > 0 and "_contact_index" not in self.__dict__:
            scan(p, (p[0] + 1.0, p[1]), self.tol.length, self.tol.angle, self.edges[:0], self.edge_len,
                 self.vert_out_angle, self.vert_wedge)
            return
        self._contact_index.query(p, (p[0] + 1.0, p[1]), self.tol.length, self.tol.angle, self.edge_len,
                                  self.vert_out_angle, self.vert_wedge)

    def build_contact_index(self) -> None:
        """Build the grid index of the contact queries now (else the first :data:`SCAN_QUERIES` queries
        scan every edge and the next one builds it): for a world about to answer many queries."""
        if len(self.edges) > SMALL_WORLD_EDGES:
            self._contact_index  # noqa: B018 - the cached property, built here

    @cached_property
    def ray_caster(self):
        """The ray caster over the edges (:meth:`~bugnav.geometry.raycast.RayCaster.for_world`: oriented,
        the world's tolerance), built on first use and shared by every sensor and robot on this world
        (a query does not change it)."""
        from bugnav.geometry.raycast import RayCaster

        return RayCaster.for_world(self)

    @cached_property
    def _contact_index(self) -> ContactIndex:
        """The edges in a grid (:mod:`bugnav.geometry.contact`), built on the first contact query."""
        return ContactIndex(self.edges, self.tol.length)

    def _contact(self, kind: int, j: int, t: float, s: float) -> tuple[float, BoundaryPoint] | None:
        if kind == 0:
            return None
        ring = int(self.edge_ring[j])
        return t, BoundaryPoint(ring, int(j - self._first_py[ring]), s)

