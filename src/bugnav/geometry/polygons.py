"""Polygon rings as arrays: signed area, orientation, and the cleaning of raw vertex lists.

A ring is an (n, 2) sequence of vertices with no closing repeat; edge k runs from vertex k to vertex
k + 1 (mod n). Positive signed area means counter-clockwise. Every function here is pure.

* :func:`signed_area` - the shoelace formula, relative to the first vertex;
* :func:`ring_signed_areas` - the same for every ring of a flat ring array (``offsets`` as CSR);
* :func:`oriented` - the ring counter-clockwise (a shell) or clockwise (a hole);
* :func:`ring_neighbours` - the next and previous vertex of every vertex of a flat ring array;
* :func:`strip_closing_repeat` - a final vertex repeating the first one removed (validation keeps
  every other vertex, so that it can report zero-length edges);
* :func:`clean_ring` - closing repeats and consecutive duplicates removed (what a World stores);
  :func:`clean_ring_indices` - the indices of the vertices it keeps;
* :func:`ring_fsums` - ``math.fsum`` of each ring's values (e.g. its perimeter from the edge lengths),
  bit for bit, in one compiled pass.

>>> sq = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
>>> signed_area(sq), signed_area(sq[::-1])
(4.0, -4.0)
>>> oriented(sq, hole=True).tolist()
[[0.0, 2.0], [2.0, 2.0], [2.0, 0.0], [0.0, 0.0]]
>>> ring_signed_areas(np.vstack([sq, sq[::-1] + 5.0]), np.array([0, 4, 8])).tolist()
[4.0, -4.0]
>>> [a.tolist() for a in ring_neighbours([3, 2])]
[[1, 2, 0, 4, 3], [2, 0, 1, 4, 3]]
>>> strip_closing_repeat([(0, 0), (1, 0), (1, 1), (0, 0)], 1e-9)
[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)]
>>> clean_ring([(0, 0), (1, 0), (1, 0), (1, 1), (0, 0)], 1e-9).tolist()
[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]
>>> ring_fsums(np.array([0.1] * 10 + [1e16, 1.0, -1e16]), np.array([0, 10]), np.array([10, 3])).tolist()
[1.0, 1.0]
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from bugnav.geometry.jit import HAVE_NUMBA, jit


def signed_area(ring) -> float:
    """Signed area of an (n, 2) ring (positive = counter-clockwise; 0 for fewer than 3 vertices).

    Computed relative to the first vertex: far from the origin the products of absolute coordinates
    would cancel catastrophically.
    """
    ring = np.asarray(ring, dtype=float)
    if len(ring) < 3:
        return 0.0
    x, y = ring[:, 0] - ring[0, 0], ring[:, 1] - ring[0, 1]
    return 0.5 * float(np.dot(x[:-1], y[1:]) - np.dot(x[1:], y[:-1]) + x[-1] * y[0] - x[0] * y[-1])


def ring_signed_areas(xy: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """(m,) signed areas of the rings of a flat array: ring k is ``xy[offsets[k]:offsets[k + 1]]``.

    Each entry is :func:`signed_area` of that ring (bit for bit).
    """
    return np.array([signed_area(xy[a:b]) for a, b in zip(offsets[:-1], offsets[1:], strict=True)],
                    dtype=float)


def oriented(ring, hole: bool) -> np.ndarray:
    """The (n, 2) ring as a float array, reversed if needed so that the obstacle's interior lies on
    the left of every edge: counter-clockwise for a shell, clockwise for a hole. An unreversed ring
    is returned as a float array of the input (no copy if it already is one)."""
    ring = np.asarray(ring, dtype=float)
    if (signed_area(ring) < 0) != hole:
        return ring[::-1].copy()
    return ring


def ring_neighbours(sizes) -> tuple[np.ndarray, np.ndarray]:
    """``(nxt, prv)``: for a flat array of rings of the given sizes, one after the other, the index
    of the next and of the previous vertex of every vertex along its ring (int64)."""
    sizes = np.asarray(sizes, dtype=np.int64).reshape(-1)
    start = np.repeat(np.cumsum(sizes) - sizes, sizes)
    last = start + np.repeat(sizes, sizes) - 1
    idx = np.arange(int(sizes.sum()), dtype=np.int64)
    return np.where(idx == last, start, idx + 1), np.where(idx == start, last, idx - 1)


def _near(p, q, tol: float) -> bool:
    return math.hypot(p[0] - q[0], p[1] - q[1]) <= tol


def strip_closing_repeat(ring: Sequence[Sequence[float]], tol: float) -> list[tuple[float, float]]:
    """The ring's vertices as float pairs, without a final vertex repeating the first one (within
    ``tol``). Only that one vertex is dropped; repeated vertices elsewhere stay."""
    pts = [(float(p[0]), float(p[1])) for p in ring]
    if len(pts) > 1 and _near(pts[0], pts[-1], tol):
        pts.pop()
    return pts


def clean_ring(points, tol: float) -> np.ndarray:
    """(n, 2) float array of ``points`` without consecutive duplicates (a vertex within ``tol`` of
    the one kept before it) and without closing repeats (final vertices within ``tol`` of the first)."""
    pts = [(float(p[0]), float(p[1])) for p in points]
    return np.asarray([pts[i] for i in clean_ring_indices(pts, tol)], dtype=float).reshape(-1, 2)


def clean_ring_indices(points, tol: float) -> np.ndarray:
    """The indices (int64, increasing) of the vertices :func:`clean_ring` keeps."""
    keep: list[int] = []
    last = None
    for i, p in enumerate(points):
        if last is None or math.hypot(p[0] - last[0], p[1] - last[1]) > tol:
            keep.append(i)
            last = p
    while len(keep) > 1 and _near(points[keep[0]], points[keep[-1]], tol):
        keep.pop()
    return np.asarray(keep, dtype=np.int64)


@jit
def _fsum(v, lo, hi, partials):
    """CPython's ``math.fsum`` (Shewchuk's partials, then its half-even correction) of the finite
    values v[lo:hi]; ``partials`` is scratch space (a double sum needs at most about 40)."""
    n = 0
    for k in range(lo, hi):
        x = v[k]
        i = 0
        for j in range(n):
            y = partials[j]
            if abs(x) < abs(y):
                x, y = y, x
            s = x + y
            lo_ = y - (s - x)
            if lo_ != 0.0:
                partials[i] = lo_
                i += 1
            x = s
        n = i
        if x != 0.0:
            partials[n] = x
            n += 1
    s = 0.0
    if n > 0:
        n -= 1
        s = partials[n]
        lo_ = 0.0
        while n > 0:
            x = s
            n -= 1
            y = partials[n]
            s = x + y
            lo_ = y - (s - x)
            if lo_ != 0.0:
                break
        if n > 0 and ((lo_ < 0.0 and partials[n - 1] < 0.0) or (lo_ > 0.0 and partials[n - 1] > 0.0)):
            y = lo_ * 2.0
            x = s + y
            if y == x - s:
                s = x
    return s


@jit
def _fsums(v, first, sizes):
    out = np.empty(first.shape[0])
    partials = np.empty(128)
    for r in range(first.shape[0]):
        out[r] = _fsum(v, first[r], first[r] + sizes[r], partials)
    return out


def ring_fsums(values: np.ndarray, first: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """(m,) ``math.fsum(values[first[k]:first[k] + sizes[k]])`` for every ring k, bit for bit (compiled
    when numba is there and every value is finite, else ``math.fsum`` itself)."""
    v = np.ascontiguousarray(values, dtype=np.float64)
    if HAVE_NUMBA and np.isfinite(v).all() and float(np.abs(v).max(initial=0.0)) < 1e300:
        return _fsums(v, np.ascontiguousarray(first, dtype=np.int64), np.ascontiguousarray(sizes, dtype=np.int64))
    vals = v.tolist()
    return np.array([math.fsum(vals[a:a + b]) for a, b in zip(np.asarray(first).tolist(),
                                                              np.asarray(sizes).tolist(), strict=True)], dtype=float)
