"""The one gap rule of the vehicle planners, and the watch that keeps a complete planner from calling
a scene ``unreachable`` past a gap the disk fits through.

The rule (``docs/vehicle.md``, "Gaps"): the disk of radius r fits through a gap wider than 2r. A
planner keeps ``GAP_MARGIN`` (the guard's ``guard_gap``, 0.05 m) free on each side, so a gap narrower
than :func:`closed_gap` = 2 (r + GAP_MARGIN) (0.60 m for r = 0.25) is *closed*: two returns closer than
that belong to one obstacle (:func:`bugnav.sensing.endpoints.label_runs`). A gap is *chosen* as a way
out only when it measures at least ``closed_gap + GAP_NOISE`` (2 cm: the noise of its two returns).

Gaps between 2r and the width the wall follower drives through (2 (r + c)) are ones the disk fits but
a wall-following Bug does not drive (a gap counts as one the disk fits when its smallest measured
width over the lap is at least 2r): coming back to H_i after passing one proves nothing about T.
:class:`GapWatch` keeps the gaps seen on a lap (:func:`gaps_seen`); Bug2, DistBug and TangentBug on
the vehicle then end the lap ``failed`` ("loop"), never ``unreachable``.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from bugnav.sensing.endpoints import label_runs

__all__ = ["GAP_MARGIN", "GAP_NOISE", "closed_gap", "gaps_seen", "GapWatch", "fit_gap", "passage_width"]

#: free space kept on each side of the disk in a gap, m (= the guard's ``guard_gap``)
GAP_MARGIN = 0.05
#: a measured gap must exceed a threshold by this much to count (noise of its two returns), m
GAP_NOISE = 0.02


def closed_gap(radius: float, margin: float = GAP_MARGIN) -> float:
    """The narrowest gap driven through: gaps narrower than ``2 (radius + margin)`` are closed."""
    return 2.0 * (radius + margin)


@nb.njit(cache=True)
def _gaps(px, py, hit, ranges, labels, x, y, hi, near, depth, cyclic):
    n = px.shape[0]
    out = np.empty((2 * n, 7))
    m = 0
    for i in range(n):
        if not hit[i] or ranges[i] > near:
            continue
        for s in (1, -1):
            k = i + s
            if cyclic:
                k %= n
            elif k < 0 or k >= n:
                continue
            # a run's end where the robot sees past the corner: no return, or one farther by ``depth``
            if hit[k] and (labels[k] == labels[i] or ranges[k] <= ranges[i] + depth):
                continue
            w = math.inf
            q = -1
            j = i
            for _ in range(n // 2):  # the other side of the opening: within half a turn beyond i
                j += s
                if cyclic:
                    j %= n
                elif j < 0 or j >= n:
                    break
                if hit[j] and labels[j] != labels[i]:
                    d = math.hypot(px[j] - px[i], py[j] - py[i])
                    if d < w:
                        w = d
                        q = j
            if q < 0 or w >= hi:
                continue
            # an opening: some beam between the two sides has no return or one beyond the segment
            ex, ey = px[q] - px[i], py[q] - py[i]
            through = False
            k = i
            while not through:
                k += s
                if cyclic:
                    k %= n
                if k == q or k < 0 or k >= n:
                    break
                if not hit[k]:
                    through = True
                    break
                dx, dy = px[k] - x, py[k] - y
                den = dx * ey - dy * ex
                if den == 0.0:
                    continue
                # the ray x + t (dx, dy) meets the segment at t (t = 1: the return itself)
                t = ((px[i] - x) * ey - (py[i] - y) * ex) / den
                if t > 0.0 and ranges[k] * (1.0 - t) > 0.05:
                    through = True
            if through:
                out[m, 0] = w
                out[m, 1] = 0.5 * (px[i] + px[q])
                out[m, 2] = 0.5 * (py[i] + py[q])
                out[m, 3] = px[i]
                out[m, 4] = py[i]
                out[m, 5] = px[q]
                out[m, 6] = py[q]
                m += 1
    return out[:m]


def gaps_seen(px, py, hit, ranges, cyclic: bool, x: float, y: float, radius: float, follow_width: float,
              near: float) -> np.ndarray:
    """The gaps of the scan narrower than ``follow_width + GAP_NOISE``: rows (width, middle x, middle y,
    then the two sides' returns: x_a, y_a, x_b, y_b).

    A gap is a run's end (runs joined below ``radius``) within ``near`` of the robot past which the
    robot sees (the next beam has no return or one at least ``radius`` farther); its width is the
    distance from that return to the nearest return of another run within half a turn beyond it, and
    it is an opening only if a beam between the two returns has none or one more than 5 cm beyond the
    segment joining them (not the breaks of a surface seen at a grazing angle). The
    two sides' returns are never closer than the sides, so a width is never below the gap (but the
    noise); seen obliquely, a thick gap's nearest corners may be hidden and the width overstated, so
    :class:`GapWatch` keeps each gap's smallest width over the lap.
    """
    labels = label_runs(px, py, hit, radius, cyclic)[0]
    return _gaps(px, py, hit, np.ascontiguousarray(ranges), labels, float(x), float(y),
                 follow_width + GAP_NOISE, near, radius, cyclic)


def _drives_through(a, b, c, d, radius: float) -> bool:
    """Does the centre's move ab cross the gap's throat cd at least ``radius`` from both its sides (the
    whole disk between them)?"""
    ex, ey = b[0] - a[0], b[1] - a[1]
    fx, fy = d[0] - c[0], d[1] - c[1]
    den = ex * fy - ey * fx
    if den == 0.0:
        return False
    # a + s e = c + t f
    s = ((c[0] - a[0]) * fy - (c[1] - a[1]) * fx) / den
    t = ((c[0] - a[0]) * ey - (c[1] - a[1]) * ex) / den
    length = math.hypot(fx, fy)
    return 0.0 <= s <= 1.0 and length > 0.0 and radius / length <= t <= 1.0 - radius / length


class GapWatch:
    """The gaps seen over one lap, each with its smallest measured width (gaps are told apart by their
    middles: within ``same`` m is the same gap), and whether the robot drove through it (its centre
    crossed the throat - the segment joining the two sides of the narrowest measure - at least r from
    both sides: :meth:`moved`)."""

    def __init__(self, radius: float, follow_width: float, near: float, same: float = 0.4):
        self.radius, self.follow_width, self.near, self.same = radius, follow_width, near, same
        self.gaps: list[list[float]] = []  # [width, x, y, xa, ya, xb, yb, driven (0/1)]
        self.last: tuple[float, float] | None = None  # the robot's centre at the last update

    def update(self, px, py, hit, ranges, cyclic: bool, x0: float, y0: float) -> None:
        for w, x, y, xa, ya, xb, yb in gaps_seen(px, py, hit, ranges, cyclic, x0, y0, self.radius,
                                                 self.follow_width, self.near):
            for g in self.gaps:
                if math.hypot(g[1] - x, g[2] - y) < self.same:
                    if w <= g[0]:  # the narrowest measure: its two sides are the gap's throat
                        g[0] = float(w)
                        g[3:7] = [float(xa), float(ya), float(xb), float(yb)]
                    break
            else:
                self.gaps.append([float(w), float(x), float(y), float(xa), float(ya), float(xb), float(yb), 0.0])

    def moved(self, p) -> None:
        """The robot's centre is now at ``p``: mark the gaps it drove through since the last call."""
        p0, self.last = self.last, (float(p[0]), float(p[1]))
        if p0 is None:
            return
        for g in self.gaps:
            if not g[7] and _drives_through(p0, self.last, (g[3], g[4]), (g[5], g[6]), self.radius):
                g[7] = 1.0

    def fit(self) -> float:
        """The narrowest gap of the lap the disk fits (smallest width over the lap >= 2 radius: the
        smallest of many noisy measures is below the gap rather than above it) that the robot did not
        drive through, or -1."""
        ws = [g[0] for g in self.gaps if g[0] >= 2.0 * self.radius and not g[7]]
        return min(ws) if ws else -1.0


def fit_gap(px, py, hit, ranges, cyclic: bool, x: float, y: float, radius: float, follow_width: float,
            near: float) -> float:
    """The narrowest gap in one scan that the disk fits through but a wall follower does not drive:
    measured width in [2 radius, follow_width + GAP_NOISE), or -1.0 if none
    (see :func:`gaps_seen`)."""
    w = GapWatch(radius, follow_width, near, same=0.0)
    w.update(px, py, hit, ranges, cyclic, x, y)
    return w.fit()



def passage_width(px, py, hit, m, n, before: float, beyond: float, side: float = 1.0, k: int = 3
                  ) -> tuple[float, float, float, float, float]:
    """The width of the passage through the point ``m`` along the unit direction ``n`` (a gap's
    middle and its normal), as one scan shows it: the returns whose coordinate along n (from m) is in
    [-before, beyond] and whose lateral offset (along n turned by +90 degrees) is within ``side`` of m
    are split into the two sides of the line m + s n (lateral >= 0 and < 0); the width is the k-th
    smallest distance between a return of one side and a return of the other. The k-th rather than
    the smallest: the smallest of many noisy distances is biased low by the noise; the distance does
    not depend on how well m and n are known (only the split does).

    Returns (width, then that pair of returns: xa, ya on the side lateral >= 0, xb, yb on the other);
    (inf, nan, nan, nan, nan) when a side shows no return."""
    hit = np.asarray(hit, dtype=bool)
    x = np.asarray(px)[hit] - m[0]
    y = np.asarray(py)[hit] - m[1]
    along = x * n[0] + y * n[1]
    lat = -x * n[1] + y * n[0]
    keep = (along >= -before) & (along <= beyond) & (np.abs(lat) <= side)
    x, y, lat = x[keep], y[keep], lat[keep]
    a, b = lat >= 0.0, lat < 0.0
    if not a.any() or not b.any():
        return math.inf, math.nan, math.nan, math.nan, math.nan
    xa, ya, xb, yb = x[a], y[a], x[b], y[b]
    d = np.hypot(xa[:, None] - xb[None, :], ya[:, None] - yb[None, :])
    flat = np.argsort(d, axis=None, kind="stable")[min(k, d.size) - 1]
    i, j = divmod(int(flat), d.shape[1])
    return (float(d[i, j]), float(xa[i] + m[0]), float(ya[i] + m[1]), float(xb[j] + m[0]), float(yb[j] + m[1]))
