"""A scene's vertices as flat arrays, read once: what validation, the World and the metrics share.

``SceneArrays.of(scene)`` makes one pass over the obstacles and keeps every ring's vertices (as given:
orientation, closing repeats and duplicates untouched) in one ``(N, 2)`` float array, with the rings in
CSR form (ring ``k`` is ``points[ring_start[k]:ring_start[k] + ring_count[k]]``, ring ``ring_index[k]``
(0 = shell) of obstacle ``ring_owner[k]``), and the scene's :class:`~bugnav.geometry.tolerance.Tolerance`
(bit for bit ``Tolerance.for_points(scene.points())``).

>>> from bugnav.world.scene import Scene
>>> sc = Scene((0, 0), (9, 0), [[(1, 1), (2, 1), (2, 2)], {"shell": [(4, 0), (8, 0), (8, 4)],
...                                                        "holes": [[(6, 1), (7, 1), (7, 2)]]}])
>>> a = SceneArrays.of(sc)
>>> a.ring_start.tolist(), a.ring_count.tolist(), a.ring_owner.tolist(), a.ring_index.tolist()
([0, 3, 6], [3, 3, 3], [0, 1, 1], [0, 0, 1])
>>> a.points[3].tolist(), a.tol == Tolerance.for_points(sc.points())
([4.0, 0.0], True)
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass
from itertools import chain

import numpy as np

from bugnav.geometry.jit import HAVE_NUMBA, jit
from bugnav.geometry.tolerance import Tolerance
from bugnav.types import Point
from bugnav.world.scene import Scene

__all__ = ["SceneArrays", "tolerance_of"]


@jit
def _extent_pass(pts, sx, sy, tx, ty):
    """(all finite, min x, min y, max x, max y, max |coordinate|) over S, T and the points."""
    finite = math.isfinite(sx) and math.isfinite(sy) and math.isfinite(tx) and math.isfinite(ty)
    lox = min(sx, tx)
    hix = max(sx, tx)
    loy = min(sy, ty)
    hiy = max(sy, ty)
    mag = max(max(abs(sx), abs(sy)), max(abs(tx), abs(ty)))
    for i in range(pts.shape[0]):
        x = pts[i, 0]
        y = pts[i, 1]
        if not (math.isfinite(x) and math.isfinite(y)):
            finite = False
        lox = min(lox, x)
        hix = max(hix, x)
        loy = min(loy, y)
        hiy = max(hiy, y)
        mag = max(mag, max(abs(x), abs(y)))
    return finite, lox, loy, hix, hiy, mag


def _extent(start: Point, goal: Point, pts: np.ndarray) -> tuple[bool, float, float]:
    """(finite, scale, magnitude) of S, T and ``pts`` as Tolerance.for_points reads them (scale: the
    larger of 1 and the box's diagonal; magnitude: the largest |coordinate|); NaN where not finite."""
    if HAVE_NUMBA:
        finite, lox, loy, hix, hiy, mag = _extent_pass(pts, float(start[0]), float(start[1]), float(goal[0]),
                                                       float(goal[1]))
        if not finite:
            return False, math.nan, math.nan
    else:
        ends = np.array([start, goal], dtype=np.float64)
        if not (np.isfinite(pts).all() and np.isfinite(ends).all()):
            return False, math.nan, math.nan
        allp = np.concatenate([ends, pts]) if len(pts) else ends
        (lox, loy), (hix, hiy) = allp.min(axis=0).tolist(), allp.max(axis=0).tolist()
        mag = float(np.abs(allp).max())
    return True, max(1.0, math.hypot(float(hix) - float(lox), float(hiy) - float(loy))), float(mag)


def tolerance_of(start: Point, goal: Point, points: np.ndarray) -> Tolerance:
    """``Tolerance.for_points([start, goal, *points])``, bit for bit, from an (N, 2) float array."""
    pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
    finite, scale, magnitude = _extent(start, goal, pts)
    if finite:
        return Tolerance.from_extent(scale, magnitude)
    return Tolerance.for_points([start, goal, *map(tuple, pts.tolist())])  # non-finite: the list rule decides


def _flat_points(rings: list, n: int) -> np.ndarray:
    """(n, 2) float64: the rings' vertices, one after the other. ``struct`` packs the coordinates into
    the array's buffer in one C loop (a quarter faster than ``numpy.fromiter``, the same doubles: a
    Python float, int or bool as ``float()`` makes it); anything it refuses (a vertex of other than 2
    coordinates, a value that is not a number) goes to ``numpy.fromiter``, which raises its own error."""
    if not n:
        return np.zeros((0, 2))
    pts = np.empty((n, 2))
    try:
        struct.pack_into(f"{2 * n}d", pts, 0, *chain.from_iterable(chain.from_iterable(rings)))
        return pts
    except (struct.error, TypeError, OverflowError):
        return np.fromiter(chain.from_iterable(chain.from_iterable(rings)), dtype=np.float64, count=2 * n).reshape(n, 2)


@dataclass(frozen=True, eq=False)
class SceneArrays:
    """Every ring of a scene, flat (see the module docstring)."""

    points: np.ndarray
    ring_start: np.ndarray
    ring_count: np.ndarray
    ring_owner: np.ndarray
    ring_index: np.ndarray
    n_obstacles: int
    tol: Tolerance
    #: every coordinate of S, T and the vertices is finite; if so, ``scale`` (the larger of 1 and the
    #: diagonal of their box) and ``magnitude`` (their largest |coordinate|), from which ``tol`` is made
    finite: bool = True
    scale: float = math.nan
    magnitude: float = math.nan

    @staticmethod
    def of(scene: Scene) -> SceneArrays:
        obs = scene.obstacles
        n_obs = len(obs)
        if any(o.holes for o in obs):
            rings = [r for o in obs for r in o.rings]
            owner = np.repeat(np.arange(n_obs, dtype=np.int64),
                              np.fromiter((1 + len(o.holes) for o in obs), dtype=np.int64, count=n_obs))
            index = np.arange(len(rings), dtype=np.int64) - start_of_owner(owner)
        else:  # shells only: ring k is obstacle k's
            rings = [o.shell for o in obs]
            owner = np.arange(n_obs, dtype=np.int64)
            index = np.zeros(n_obs, dtype=np.int64)
        count = np.fromiter(map(len, rings), dtype=np.int64, count=len(rings))
        start = np.zeros(len(rings), dtype=np.int64)
        if len(rings) > 1:
            np.cumsum(count[:-1], out=start[1:])
        n = int(count.sum())
        pts = _flat_points(rings, n)
        finite, scale, magnitude = _extent(scene.start, scene.goal, pts)
        tol = (Tolerance.from_extent(scale, magnitude) if finite
               else Tolerance.for_points([scene.start, scene.goal, *map(tuple, pts.tolist())]))
        return SceneArrays(pts, start, count, owner, index, n_obs, tol, finite, scale, magnitude)

    def vertex_ring(self) -> np.ndarray:
        """(N,) the ring of every vertex."""
        return np.repeat(np.arange(len(self.ring_start), dtype=np.int64), self.ring_count)


def start_of_owner(owner: np.ndarray) -> np.ndarray:
    """For rings listed obstacle after obstacle, the position of each ring's obstacle's first ring."""
    if len(owner) == 0:
        return owner
    first = np.flatnonzero(np.r_[True, owner[1:] != owner[:-1]])
    return first[np.cumsum(np.r_[True, owner[1:] != owner[:-1]]) - 1]
