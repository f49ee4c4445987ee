"""Where a straight motion first enters an obstacle: the contact query of the point automaton, through
a uniform grid (:mod:`bugnav.geometry.grid`), so that its cost follows the cells the motion crosses
and the edges listed there - not the number of edges in the world.

:class:`ContactIndex` registers a world's edges (interior on the left, as :class:`bugnav.world.world.World`
stores them) in a grid, each widened by twice the length tolerance, and :meth:`ContactIndex.query`
walks the cells that the motion's segment meets (column by column, :func:`~bugnav.geometry.grid.slab_cols`
and :func:`~bugnav.geometry.grid.slab_rows`) in one compiled kernel. Every listed edge is tested with
the same float expressions, in the same order, as :func:`first_contact_all` (the vectorised test of
every edge, kept as the fallback without numba and as the tests' reference): the answer is bit for
bit the same, ties included (the smallest distance, then the lowest edge index).

An edge the motion can enter (a proper crossing of its interior) or a vertex on the motion's line
within the tolerance lies within the tolerance of the segment, so it is listed in a cell the walk
visits: the widening (twice the tolerance) covers the rounding of the cell arithmetic.

>>> import numpy as np
>>> sq = np.array([[4.0, -1, 6, -1], [6, -1, 6, 1], [6, 1, 4, 1], [4, 1, 4, -1]])  # CCW square
>>> idx = ContactIndex(sq, 1e-9)
>>> idx.query((0.0, 0.0), (10.0, 0.0), 1e-9, 1e-10, *_derived(sq))  # enters edge 3 at x = 4
(1, 3, 4.0, 1.0)
"""

from __future__ import annotations

import math
import os

import numpy as np

from bugnav.geometry.grid import register_once, register_segments, slab_cols, slab_rows
from bugnav.geometry.jit import HAVE_NUMBA, numba

__all__ = ["ContactIndex", "first_contact_all", "scan", "HAVE_KERNEL"]

TWO_PI = 2.0 * math.pi

#: the compiled kernel is used (numba importable and ``BUGNAV_NO_NUMBA`` unset)
HAVE_KERNEL = HAVE_NUMBA and os.environ.get("BUGNAV_NO_NUMBA", "") in ("", "0")

NONE, CROSSING, VERTEX = 0, 1, 2


def _derived(edges: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(edge_len, vert_out_angle, vert_wedge) of a flat array of ONE ring's edges (for the doctest)."""
    dx, dy = edges[:, 2] - edges[:, 0], edges[:, 3] - edges[:, 1]
    prev = np.roll(np.arange(len(edges)), 1)
    out = np.arctan2(dy, dx)
    return np.hypot(dx, dy), out, np.mod(np.arctan2(-dy[prev], -dx[prev]) - out, TWO_PI)


def first_contact_all(px: float, py: float, dx: float, dy: float, dist: float, tl: float, tang: float,
                      edges: np.ndarray, edge_len: np.ndarray, vert_out: np.ndarray, vert_wedge: np.ndarray
                      ) -> tuple[int, int, float, float]:
    """Every edge at once (numpy): ``(kind, edge, t, s)`` of the first entry into an interior along
    the motion from (px, py) by (dx, dy) (length ``dist``), ignoring contacts within ``tl`` of either
    end. ``kind`` is 0 (none), 1 (a proper crossing of edge ``edge``'s interior, at distance ``s``
    along it) or 2 (through vertex ``edge``, the start of that edge; ``s`` = 0); ``t`` is the distance
    along the motion."""
    e = edges
    ax, ay = e[:, 0], e[:, 1]
    ex, ey = e[:, 2] - ax, e[:, 3] - ay
    wx, wy = ax - px, ay - py
    ux, uy = dx / dist, dy / dist
    best = math.inf
    kind, best_j, best_s = NONE, -1, 0.0
    lo, hi = tl, dist - tl  # ignore contacts at p (decided by the caller) and at q
    # 1) proper crossings of edge interiors, entering (direction to the left of the edge)
    denom = ux * ey - uy * ex  # cross(u, e)
    with np.errstate(divide="ignore", invalid="ignore"):
        cr = -denom / edge_len  # cross(edge unit, u): > 0 means u points to the interior side
        t = (wx * ey - wy * ex) / denom  # distance along the motion
        s = (wx * uy - wy * ux) / denom * edge_len  # distance along the edge
    m = (cr > tang) & (t > lo) & (t < hi) & (s > tl) & (s < edge_len - tl)
    if m.any():
        idx = np.flatnonzero(m)
        j = idx[np.argmin(t[idx])]
        best = float(t[j])
        kind, best_j, best_s = CROSSING, int(j), float(s[j])
    # 2) vertices on the motion line, where the direction lies inside the interior wedge
    tv = wx * ux + wy * uy
    off = np.abs(wx * uy - wy * ux)
    mv = (off <= tl) & (tv > lo) & (tv < min(hi, best))
    if mv.any():
        rho = np.mod(math.atan2(dy, dx) - vert_out, TWO_PI)
        mv &= (rho > tang) & (rho < vert_wedge - tang)
        if mv.any():
            idx = np.flatnonzero(mv)
            j = idx[np.argmin(tv[idx])]
            if tv[j] < best:
                best = float(tv[j])
                kind, best_j, best_s = VERTEX, int(j), 0.0
    return kind, best_j, best, best_s


def _kernel(f):
    return numba.njit(cache=True, error_model="numpy")(f) if HAVE_KERNEL else f


@_kernel
def _edges_best(ids, k0, k1, direct, px, py, ux, uy, lo, hi, ang, tl, tang, gated, edges, edge_len, vert_out,
                vert_wedge, best, best_j, best_s, vbest, vbest_j):
    """Edges ``k0 .. k1 - 1`` (``direct``) or ``ids[k0:k1]`` against the motion p -> p + dist u, for
    :func:`_query` (a grid cell's list) and :func:`_scan` (every edge): the best crossing and the best
    vertex so far, updated (ties: the smallest distance, then the lowest edge).

    The crossing test is first_contact_all's (cr = -denom / ln > tang, lo < t = tn / denom < hi,
    tl < s = sn / denom * ln < ln - tl), its divisions made only where it can pass: with tang,
    tl >= 0 (``gated``) it needs cr > 0, t > 0 and s > 0, so denom < 0 (ln > 0), tn < 0 and
    sn < 0 - signs, which no rounding of the quotients can change. The floats compared are the
    same, so the answer is the same bits. Both gates are taken as bits, with no branch between their
    comparisons: most edges fail both, and a branch per sign mispredicts on half of them (the pass is
    two to three times faster so). The test is written inline in this one loop: as a function called
    per edge, even one numba inlines, it was three times slower."""
    for k in range(k0, k1):
        j = k if direct else ids[k]
        ax = edges[j, 0]
        ay = edges[j, 1]
        ex = edges[j, 2] - ax
        ey = edges[j, 3] - ay
        wx = ax - px
        wy = ay - py
        denom = ux * ey - uy * ex
        tn = wx * ey - wy * ex
        sn = wx * uy - wy * ux
        tv = wx * ux + wy * uy
        cross = (denom < 0.0) & (tn < 0.0) & (sn < 0.0)
        vert = (abs(sn) <= tl) & (tv > lo) & (tv < hi)
        if not (cross | vert | (not gated)):
            continue
        if cross or not gated:
            ln = edge_len[j]
            cr = -denom / ln
            if cr > tang:
                t = tn / denom
                if t > lo and t < hi:
                    s = sn / denom * ln
                    if s > tl and s < ln - tl:
                        if t < best or (t == best and j < best_j):
                            best = t
                            best_j = j
                            best_s = s
        if vert:
            rho = (ang - vert_out[j]) % (2.0 * math.pi)
            if rho > tang and rho < vert_wedge[j] - tang:
                if tv < vbest or (tv == vbest and j < vbest_j):
                    vbest = tv
                    vbest_j = j
    return best, best_j, best_s, vbest, vbest_j


@_kernel
def _query(px, py, qx, qy, dx, dy, dist, ang, tl, tang, edges, edge_len, vert_out, vert_wedge, grid, cstart,
           cseg):
    """The grid walk of :meth:`ContactIndex.query` (see the module docstring); returns
    ``(kind, edge, t, s)`` as :func:`first_contact_all` does."""
    gx0, gy0, cs = grid[0], grid[1], grid[2]
    nx, ny = int(grid[3]), int(grid[4])
    ux = dx / dist
    uy = dy / dist
    lo = tl
    hi = dist - tl
    best = math.inf
    best_j = -1
    best_s = 0.0
    vbest = math.inf
    vbest_j = -1
    gated = tang >= 0.0 and tl >= 0.0
    c0, c1 = slab_cols(px, qx, gx0, cs, nx, 0.0)
    for c in range(c0, c1 + 1):
        r0, r1 = slab_rows(px, py, qx, qy, c, gx0, gy0, cs, ny, 0.0)
        for r in range(r0, r1 + 1):
            cell = r * nx + c
            best, best_j, best_s, vbest, vbest_j = _edges_best(
                cseg, cstart[cell], cstart[cell + 1], False, px, py, ux, uy, lo, hi, ang, tl, tang, gated, edges,
                edge_len, vert_out, vert_wedge, best, best_j, best_s, vbest, vbest_j)
    # the vertex test of first_contact_all keeps vertices strictly before the best crossing
    if vbest_j >= 0 and vbest < best:
        return 2, vbest_j, vbest, 0.0
    if best_j >= 0:
        return 1, best_j, best, best_s
    return 0, -1, math.inf, 0.0


@_kernel
def _scan(px, py, qx, qy, dx, dy, dist, ang, tl, tang, edges, edge_len, vert_out, vert_wedge):
    """Every edge in one compiled pass, with :func:`_query`'s float expressions and ties (the
    smallest distance, then the lowest edge index): ``(kind, edge, t, s)`` as :func:`first_contact_all`
    gives it. What a world's first queries use, before its grid is worth building (:func:`scan`)."""
    ux = dx / dist
    uy = dy / dist
    best, best_j, best_s, vbest, vbest_j = _edges_best(
        np.empty(0, dtype=np.int64), 0, edges.shape[0], True, px, py, ux, uy, tl, dist - tl, ang, tl, tang,
        tang >= 0.0 and tl >= 0.0, edges, edge_len, vert_out, vert_wedge, math.inf, -1, 0.0, math.inf, -1)
    if vbest_j >= 0 and vbest < best:
        return 2, vbest_j, vbest, 0.0
    if best_j >= 0:
        return 1, best_j, best, best_s
    return 0, -1, math.inf, 0.0


def scan(p, q, tl: float, tang: float, edges: np.ndarray, edge_len: np.ndarray, vert_out: np.ndarray,
         vert_wedge: np.ndarray) -> tuple[int, int, float, float]:
    """:meth:`ContactIndex.query` without an index: every edge tested in one compiled pass (``edges``
    C-contiguous float64), bit for bit :func:`first_contact_all`'s answer. A one-off run makes a few
    contact queries; a pass over E edges costs about a sixteenth of building the grid
    (:class:`bugnav.world.world.World` scans until the scans have cost about that, then builds it)."""
    px, py = float(p[0]), float(p[1])
    qx, qy = float(q[0]), float(q[1])
    dx, dy = qx - px, qy - py
    dist = math.hypot(dx, dy)
    if not HAVE_KERNEL:
        return first_contact_all(px, py, dx, dy, dist, tl, tang, edges, edge_len, vert_out, vert_wedge)
    kind, j, t, s = _scan(px, py, qx, qy, dx, dy, dist, math.atan2(dy, dx), tl, tang, edges, edge_len, vert_out,
                          vert_wedge)
    return int(kind), int(j), float(t), float(s)


@_kernel
def _build(e, pad):
    """ContactIndex's grid (origin, cell side, columns, rows) and CSR lists, as __init__ computes them."""
    n = e.shape[0]
    lox = min(e[:, 0].min(), e[:, 2].min())
    loy = min(e[:, 1].min(), e[:, 3].min())
    hix = max(e[:, 0].max(), e[:, 2].max())
    hiy = max(e[:, 1].max(), e[:, 3].max())
    gx0 = lox - pad
    gy0 = loy - pad
    spx = hix + pad - gx0
    spy = hiy + pad - gy0
    length = np.empty(n)
    for i in range(n):
        length[i] = np.hypot(e[i, 2] - e[i, 0], e[i, 3] - e[i, 1])
    cs = max(max(2.0 * np.median(length), math.sqrt(spx * spy / (4.0 * max(n, 1)))),
             max(max(spx, spy) / 4096.0, 8.0 * pad))
    nx = max(1, int(math.ceil(spx / cs)))
    ny = max(1, int(math.ceil(spy / cs)))
    cstart, cseg = register_once(e, np.arange(n), gx0, gy0, cs, nx, ny, pad)
    grid = np.array([gx0, gy0, cs, float(nx), float(ny)])
    return grid, cstart, cseg


class ContactIndex:
    """A world's edges in a uniform grid, for :meth:`query` (see the module docstring).

    ``edges`` (E, 4) ``[x0, y0, x1, y1]``; ``tl`` the length tolerance. The cell side is the larger of
    twice the median edge length and the side that gives about 4 E cells over the edges' box.
    """

    __slots__ = ("edges", "grid", "cstart", "cseg", "shape")

    def __init__(self, edges: np.ndarray, tl: float):
        e = np.ascontiguousarray(edges, dtype=np.float64).reshape(-1, 4)
        self.edges = e
        n = len(e)
        pad = 2.0 * tl
        if HAVE_KERNEL and n and np.isfinite(e).all():  # the same grid and lists in one compiled pass
            self.grid, self.cstart, self.cseg = _build(e, pad)
            self.shape = (int(self.grid[3]), int(self.grid[4]))
            return
        if n == 0:
            lo = np.zeros(2)
            span = np.ones(2)
        else:
            xy = np.concatenate([e[:, :2], e[:, 2:]])
            lo = xy.min(axis=0) - pad
            span = xy.max(axis=0) + pad - lo
        length = np.hypot(e[:, 2] - e[:, 0], e[:, 3] - e[:, 1]) if n else np.ones(1)
        cs = max(2.0 * float(np.median(length)), math.sqrt(float(span[0] * span[1]) / (4.0 * max(n, 1))),
                 float(max(span[0], span[1])) / 4096.0, 8.0 * pad)
        nx = max(1, int(math.ceil(float(span[0]) / cs)))
        ny = max(1, int(math.ceil(float(span[1]) / cs)))
        self.shape = (nx, ny)
        self.grid = np.array([float(lo[0]), float(lo[1]), cs, nx, ny], dtype=np.float64)
        self.cstart, self.cseg = register_segments(e, np.arange(n), float(lo[0]), float(lo[1]), cs, nx, ny, pad)

    def query(self, p, q, tl: float, tang: float, edge_len: np.ndarray, vert_out: np.ndarray,
              vert_wedge: np.ndarray) -> tuple[int, int, float, float]:
        """``(kind, edge, t, s)`` of the motion p -> q, bit for bit :func:`first_contact_all`'s."""
        px, py = float(p[0]), float(p[1])
        qx, qy = float(q[0]), float(q[1])
        dx, dy = qx - px, qy - py
        dist = math.hypot(dx, dy)
        if not HAVE_KERNEL:
            return first_contact_all(px, py, dx, dy, dist, tl, tang, self.edges, edge_len, vert_out, vert_wedge)
        kind, j, t, s = _query(px, py, qx, qy, dx, dy, dist, math.atan2(dy, dx), tl, tang, self.edges, edge_len,
                               vert_out, vert_wedge, self.grid, self.cstart, self.cseg)
        return int(kind), int(j), float(t), float(s)
