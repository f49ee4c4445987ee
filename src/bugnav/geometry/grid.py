"""A uniform grid of square cells over a set of segments: the spatial index of the ray caster
(:mod:`bugnav.geometry.raycast`) and of the reduced visibility graph (:mod:`bugnav.optimal.visibility`).

A grid is a box origin ``(gx0, gy0)``, a cell side ``cs`` and ``nx`` x ``ny`` cells; cell ``(ix, iy)``
covers ``[gx0 + ix cs, gx0 + (ix + 1) cs] x [gy0 + iy cs, gy0 + (iy + 1) cs]`` and has the flat index
``iy * nx + ix``. Each user chooses its own box and cell size (see :class:`SegmentGrid`).

* :func:`register_segments` - the CSR cell -> segment lists: a segment is listed in every cell that
  it meets once widened by ``pad`` (column by column: the segment's y-range inside each column slab,
  padded), so a segment along a cell's side or through its corner is in every cell it touches; the
  segments of a cell are in increasing index order. Vectorised numpy (the ray caster's numpy
  backend runs without numba).
* :func:`slab_cols` / :func:`slab_rows` - the same cells for ONE segment, as compiled scalar code for
  the walks inside numba kernels: the visibility graph's segment test visits exactly the cells that
  its padded segment meets, column by column.
* :func:`chebyshev_skip` - per cell, the Chebyshev distance to the nearest occupied cell (the ray
  walk jumps over empty squares with it).

The walks themselves stay with their users, because they answer different questions with the
hit test fused into the loop: the ray caster walks a half-line cell by cell (Amanatides & Woo,
"A fast voxel traversal algorithm for ray tracing", Eurographics 1987) and stops at the nearest hit;
the visibility graph visits every cell a padded segment meets and stops at the first blocking edge.

>>> import numpy as np
>>> g = SegmentGrid(np.array([[0.5, 0.5, 2.5, 0.5]]), 0.0, 0.0, 1.0, 3, 2, pad=0.0)
>>> [g.segments_in(g.cell_of(x, 0.2)).tolist() for x in (0.2, 1.5, 2.9)], g.segments_in(4).tolist()
([[0], [0], [0]], [])
"""

from __future__ import annotations

import math

import numpy as np

from bugnav.geometry.jit import HAVE_NUMBA, jit


def register_segments(edges: np.ndarray, keep: np.ndarray, gx0: float, gy0: float, cs: float, nx: int,
                      ny: int, pad: float) -> tuple[np.ndarray, np.ndarray]:
    """CSR lists ``(cstart, cseg)``: the segments of cell ``k`` are ``cseg[cstart[k]:cstart[k + 1]]``.

    ``edges`` is (E, 4) ``[x0, y0, x1, y1]``; only the rows ``keep`` (increasing indices) are listed,
    each in every cell the segment widened by ``pad`` meets (clipped to the grid).
    """
    if HAVE_NUMBA and len(keep) and np.isfinite(edges).all():  # the same lists, compiled (register_once)
        e = np.ascontiguousarray(edges, dtype=np.float64)
        k = np.ascontiguousarray(keep, dtype=np.int64)
        return register_once(e, k, float(gx0), float(gy0), float(cs), int(nx), int(ny), float(pad))
    x0, y0, x1, y1 = edges[:, 0], edges[:, 1], edges[:, 2], edges[:, 3]
    ex, ey = x1 - x0, y1 - y0
    xmin, xmax = np.minimum(x0, x1), np.maximum(x0, x1)
    ymin, ymax = np.minimum(y0, y1), np.maximum(y0, y1)
    inv = 1.0 / cs
    k = keep
    # columns each edge's (padded) x-range covers
    ixa = np.clip(np.floor((xmin[k] - pad - gx0) * inv), 0, nx - 1).astype(np.int64)
    ixb = np.clip(np.floor((xmax[k] + pad - gx0) * inv), 0, nx - 1).astype(np.int64)
    ncol = ixb - ixa + 1
    pe = np.repeat(np.arange(len(k)), ncol)  # position in keep, one row per (edge, column)
    first = np.cumsum(ncol) - ncol
    col = ixa[pe] + (np.arange(len(pe)) - np.repeat(first, ncol))
    e_id = k[pe]
    sx0 = np.maximum(gx0 + col * cs - pad, xmin[e_id])
    sx1 = np.minimum(gx0 + (col + 1) * cs + pad, xmax[e_id])
    dxe = ex[e_id]
    vertical = dxe == 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = np.where(vertical, 0.0, ey[e_id] / np.where(vertical, 1.0, dxe))
    ya = y0[e_id] + (sx0 - x0[e_id]) * slope
    yb = y0[e_id] + (sx1 - x0[e_id]) * slope
    lo = np.where(vertical, ymin[e_id], np.maximum(np.minimum(ya, yb), ymin[e_id])) - pad
    hi = np.where(vertical, ymax[e_id], np.minimum(np.maximum(ya, yb), ymax[e_id])) + pad
    iya = np.clip(np.floor((lo - gy0) * inv), 0, ny - 1).astype(np.int64)
    iyb = np.clip(np.floor((hi - gy0) * inv), 0, ny - 1).astype(np.int64)
    nrow = iyb - iya + 1
    pc = np.repeat(np.arange(len(col)), nrow)  # one row per (edge, cell)
    first = np.cumsum(nrow) - nrow
    row = iya[pc] + (np.arange(len(pc)) - np.repeat(first, nrow))
    cell = row * nx + col[pc]
    pair_edge = e_id[pc]
    order = np.argsort(cell, kind="stable")  # grouped by cell, edges ascending inside a cell
    counts = np.bincount(cell[order], minlength=nx * ny)
    cstart = np.zeros(nx * ny + 1, dtype=np.int64)
    np.cumsum(counts, out=cstart[1:])
    return cstart, np.ascontiguousarray(pair_edge[order], dtype=np.int64)


@jit
def register_once(e, k, gx0, gy0, cs, nx, ny, pad):
    """register_segments' CSR lists, compiled, with the numpy version's float expressions, in one pass
    (the cells of every edge kept in a buffer, then placed by a counting sort): the same lists."""
    inv = 1.0 / cs
    cap = max(16, 4 * len(k))
    buf = np.empty(cap, dtype=np.int64)  # cell of each (edge, cell) entry, edge after edge
    own = np.empty(cap, dtype=np.int64)
    counts = np.zeros(nx * ny, dtype=np.int64)
    m = 0
    for p in range(len(k)):
        j = k[p]
        x0, y0, x1, y1 = e[j, 0], e[j, 1], e[j, 2], e[j, 3]
        ex, ey = x1 - x0, y1 - y0
        xmin, xmax = min(x0, x1), max(x0, x1)
        ymin, ymax = min(y0, y1), max(y0, y1)
        ixa = int(min(max(math.floor((xmin - pad - gx0) * inv), 0.0), nx - 1.0))
        ixb = int(min(max(math.floor((xmax + pad - gx0) * inv), 0.0), nx - 1.0))
        vertical = ex == 0.0
        slope = 0.0 if vertical else ey / ex
        for col in range(ixa, ixb + 1):
            fc = float(col)
            sx0 = max(gx0 + fc * cs - pad, xmin)
            sx1 = min(gx0 + (fc + 1.0) * cs + pad, xmax)
            if vertical:
                lo = ymin - pad
                hi = ymax + pad
            else:
                ya = y0 + (sx0 - x0) * slope
                yb = y0 + (sx1 - x0) * slope
                lo = max(min(ya, yb), ymin) - pad
                hi = min(max(ya, yb), ymax) + pad
            iya = int(min(max(math.floor((lo - gy0) * inv), 0.0), ny - 1.0))
            iyb = int(min(max(math.floor((hi - gy0) * inv), 0.0), ny - 1.0))
            for row in range(iya, iyb + 1):
                if m == cap:
                    cap *= 2
                    nb = np.empty(cap, dtype=np.int64)
                    nb[:m] = buf[:m]
                    buf = nb
                    no = np.empty(cap, dtype=np.int64)
                    no[:m] = own[:m]
                    own = no
                cell = row * nx + col
                buf[m] = cell
                own[m] = j
                counts[cell] += 1
                m += 1
    cstart = np.zeros(nx * ny + 1, dtype=np.int64)
    for c in range(nx * ny):
        cstart[c + 1] = cstart[c] + counts[c]
    nexts = cstart[:-1].copy()
    out = np.empty(m, dtype=np.int64)
    for q in range(m):
        c = buf[q]
        out[nexts[c]] = own[q]
        nexts[c] += 1
    return cstart, out


class SegmentGrid:
    """Segments registered in a uniform grid (see the module docstring).

    ``edges`` (E, 4); the box origin ``(gx0, gy0)``, cell side ``cs`` and ``nx`` x ``ny`` cells are
    the caller's; ``pad`` widens every segment when it is registered; ``keep`` (default: every row)
    lists the rows to register.

    Attributes: ``gx0, gy0, cs, nx, ny, pad``; ``cstart`` (nx ny + 1,) and ``cseg`` the CSR lists.
    """

    __slots__ = ("gx0", "gy0", "cs", "nx", "ny", "pad", "cstart", "cseg")

    def __init__(self, edges: np.ndarray, gx0: float, gy0: float, cs: float, nx: int, ny: int, pad: float,
                 keep: np.ndarray | None = None):
        edges = np.asarray(edges, dtype=np.float64).reshape(-1, 4)
        keep = np.arange(len(edges)) if keep is None else np.asarray(keep, dtype=np.int64)
        self.gx0, self.gy0, self.cs, self.nx, self.ny, self.pad = gx0, gy0, cs, nx, ny, pad
        self.cstart, self.cseg = register_segments(edges, keep, gx0, gy0, cs, nx, ny, pad)

    def cell_of(self, x: float, y: float) -> int:
        """Flat index of the cell containing (x, y), clamped to the grid."""
        ix = min(max(int(math.floor((x - self.gx0) / self.cs)), 0), self.nx - 1)
        iy = min(max(int(math.floor((y - self.gy0) / self.cs)), 0), self.ny - 1)
        return iy * self.nx + ix

    def segments_in(self, cell: int) -> np.ndarray:
        """The indices of the segments registered in ``cell``, increasing."""
        return self.cseg[self.cstart[cell]:self.cstart[cell + 1]]

    def occupied(self) -> np.ndarray:
        """(ny, nx) bool: the cells with at least one segment."""
        return (np.diff(self.cstart) > 0).reshape(self.ny, self.nx)


def chebyshev_skip(occupied: np.ndarray) -> np.ndarray:
    """Per cell, the Chebyshev distance (in cells) to the nearest occupied cell (0 on occupied cells).

    A cell with value k >= 2 is the centre of a (2k-1) x (2k-1) square of empty cells, which a ray may
    cross in one jump. With no occupied cell at all, every cell gets a value above the grid's size.
    """
    ny, nx = occupied.shape
    big = nx + ny + 2
    dist = np.where(occupied, 0, big).astype(np.int64)
    if not occupied.any():
        return dist
    reached = occupied.copy()
    k = 0
    while not reached.all():
        k += 1
        grown = reached.copy()
        grown[1:, :] |= reached[:-1, :]
        grown[:-1, :] |= reached[1:, :]
        g2 = grown.copy()
        g2[:, 1:] |= grown[:, :-1]
        g2[:, :-1] |= grown[:, 1:]
        dist[g2 & ~reached] = k
        reached = g2
    return dist


@jit
def slab_rows(px, py, qx, qy, c, gx0, gy0, cs, ny, pad):
    """Rows of grid column c met by the segment pq widened by pad: (first, last), first > last if none."""
    xmin = min(px, qx)
    xmax = max(px, qx)
    lo = max(gx0 + c * cs - pad, xmin)
    hi = min(gx0 + (c + 1) * cs + pad, xmax)
    dx = qx - px
    if lo > hi:
        return 1, 0
    if dx == 0.0:
        y0 = min(py, qy)
        y1 = max(py, qy)
    else:
        t0 = min(1.0, max(0.0, (lo - px) / dx))
        t1 = min(1.0, max(0.0, (hi - px) / dx))
        ya = py + t0 * (qy - py)
        yb = py + t1 * (qy - py)
        y0 = min(ya, yb)
        y1 = max(ya, yb)
    r0 = max(0, int(math.floor((y0 - pad - gy0) / cs)))
    r1 = min(ny - 1, int(math.floor((y1 + pad - gy0) / cs)))
    return r0, r1


@jit
def slab_cols(px, qx, gx0, cs, nx, pad):
    """Columns met by the segment from x = px to x = qx widened by pad: (first, last), clipped."""
    c0 = max(0, int(math.floor((min(px, qx) - pad - gx0) / cs)))
    c1 = min(nx - 1, int(math.floor((max(px, qx) + pad - gx0) / cs)))
    return c0, c1
