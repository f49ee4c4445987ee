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

from bugnav.geometry.contact import ContactIndex, first_contact_all
from bugnav.geometry.polygons import clean_ring_indices, ring_neighbours, signed_area
from bugnav.world.arrays import SceneArrays
from bugnav.world.scene import Point, Scene

TWO_PI = 2.0 * math.pi
#: worlds with at most this many edges (a box or two) test every edge per contact query (numpy, no kernel:
#: a fresh process starts faster); bigger ones walk the grid index (the same answers, bit for bit)
SMALL_WORLD_EDGES = 16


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
    hole = a.ring_index > 0
    flip = (area2 < 0) != hole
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
    # fast rings: their own vertices, reversed where flipped
    pos = np.arange(len(pts), dtype=np.int64) - start[rid]
    fwd = np.where(flip[rid], last[rid] - pos, np.arange(len(pts), dtype=np.int64))
    if not pieces:
        return fwd, sizes
    take = ~scalar[rid]
    out = []
    bounds = np.append(start, len(pts)).tolist()
    k0 = 0
    for k in sorted(pieces):  # splice the scalar rings in, in ring order
        out.append(fwd[bounds[k0]:bounds[k]][take[bounds[k0]:bounds[k]]])
        out.append(pieces[k])
        k0 = k + 1
    out.append(fwd[bounds[k0]:][take[bounds[k0]:]])
    return np.concatenate(out).astype(np.int64), sizes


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

    def __init__(self, owner: list[int], hole: list[bool], first: list[int], n: list[int], perimeter: list[float]):
        self._cols = (owner, hole, first, n, perimeter)
        self._made: list[RingInfo | None] = [None] * len(owner)

    def __len__(self) -> int:
        return len(self._made)

    def __getitem__(self, k):
        if isinstance(k, slice):
            return [self[i] for i in range(*k.indices(len(self)))]
        info = self._made[k]
        if info is None:
            info = RingInfo(*(c[k] for c in self._cols))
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
        ring_pts = a.points[idx]
        n_rings = len(sizes)
        first = np.zeros(n_rings, dtype=np.int64)
        if n_rings > 1:
            np.cumsum(sizes[:-1], out=first[1:])
        nxt, prev = ring_neighbours(sizes)
        self.edges = np.hstack([ring_pts, ring_pts[nxt]]) if len(ring_pts) else np.zeros((0, 4))
        self.edge_ring = np.repeat(np.arange(n_rings, dtype=np.int64), sizes)
        self._prepare(prev)
        bounds = np.append(first, len(ring_pts)).tolist()
        lens = self.edge_len.tolist()
        owner = a.ring_owner.tolist()
        hole = (a.ring_index > 0).tolist()
        self._ring_pts = ring_pts
        self._bounds = bounds
        fsum = math.fsum
        #: per ring, its perimeter (math.fsum of its edge lengths); their fsum is total_perimeter
        self.perimeters: list[float] = [fsum(lens[bounds[k]:bounds[k + 1]]) for k in range(n_rings)]
        self.total_perimeter = fsum(self.perimeters)
        self._first_py = bounds[:-1]
        self._n_py = np.diff(bounds).tolist() if n_rings else []
        self.ring_info: Sequence[RingInfo] = RingInfos(owner, hole, self._first_py, self._n_py, self.perimeters)
        # python-float copies for the scalar hot paths, flat (vertex k of ring r: _first_py[r] + k)
        self._pts_py = list(zip(ring_pts[:, 0].tolist(), ring_pts[:, 1].tolist(), strict=True))
        self._u_flat = list(zip(self.edge_u[:, 0].tolist(), self.edge_u[:, 1].tolist(), strict=True))
        self._len_flat = lens
        self._out_py = self.vert_out_angle.tolist()
        self._wedge_py = self.vert_wedge.tolist()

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
        return self._pts_py[self._first_py[ring] + k % self._n_py[ring]]

    def point_of(self, bp: BoundaryPoint) -> Point:
        g = self._first_py[bp.ring] + bp.k % self._n_py[bp.ring]
        x, y = self._pts_py[g]
        if bp.s == 0.0:
            return (x, y)
        ux, uy = self._u_flat[g]
        return (x + bp.s * ux, y + bp.s * uy)

    def snap(self, ring: int, k: int, s: float) -> BoundaryPoint:
        """A boundary point on edge k at distance s, snapped to a vertex within the tolerance."""
        n = self._n_py[ring]
        k %= n
        length = self._len_flat[self._first_py[ring] + k]
        if s <= self.tol.length:
            return BoundaryPoint(ring, k, 0.0)
        if length - s <= self.tol.length:
            return BoundaryPoint(ring, (k + 1) % n, 0.0)
        return BoundaryPoint(ring, k, s)

    def edge_length(self, ring: int, k: int) -> float:
        return self._len_flat[self._first_py[ring] + k % self._n_py[ring]]

    def edge_dir(self, ring: int, k: int) -> tuple[float, float]:
        return self._u_flat[self._first_py[ring] + k % self._n_py[ring]]

    # ------------------------------------------------------------------ local tests
    def vertex_blocks(self, ring: int, k: int, dx: float, dy: float) -> bool:
        """True if direction (dx, dy) from vertex k of ring points strictly into the interior."""
        g = self._first_py[ring] + (k % self._n_py[ring])
        if dx == 0.0 and dy == 0.0:
            return False
        rho = (math.atan2(dy, dx) - self._out_py[g]) % TWO_PI
        a = self.tol.angle
        return a < rho < self._wedge_py[g] - a

    def edge_blocks(self, ring: int, k: int, qx: float, qy: float) -> bool:
        """True if, from an interior point of edge k, the direction toward q enters the interior
        (q lies strictly on the interior side of the edge's line)."""
        g = self._first_py[ring] + k % self._n_py[ring]
        x, y = self._pts_py[g]
        ux, uy = self._u_flat[g]
        return ux * (qy - y) - uy * (qx - x) > self.tol.length

    def blocked(self, bp: BoundaryPoint, dx: float, dy: float) -> bool:
        """Does motion from boundary point ``bp`` in direction (dx, dy) enter the obstacle?"""
        if bp.s == 0.0:
            return self.vertex_blocks(bp.ring, bp.k, dx, dy)
        ux, uy = self._u_flat[self._first_py[bp.ring] + bp.k % self._n_py[bp.ring]]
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
        """Build the contact index and run its kernel once (numba loads it on its first call), so that
        a run loop started afterwards pays for neither."""
        if len(self.edges) > SMALL_WORLD_EDGES:
            p = (float(self.edges[0, 0]), float(self.edges[0, 1]))
            self._contact_index.query(p, (p[0] + 1.0, p[1]), self.tol.length, self.tol.angle, self.edge_len,
                                      self.vert_out_angle, self.vert_wedge)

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

