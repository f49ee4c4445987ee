"""M-Bug (Mohsen & Sharkas, ICCTA 2019) on the vehicle.

The paper's three steps (its flow chart, Fig. 5), as this module names them:

1. ``motion-to-goal``: move from the current start S_i toward T along the line S_i -> T (the M-line).
2. When the LIDAR shows an obstacle on that line (a *hit*; H_i is where the ray along the line meets
   it), take the obstacle's two boundary endpoints and the angles alpha_1, alpha_2 between the lines
   to them and the line to T (eqs. 6-7); the smaller decides the side. The robot then ``passes`` that
   endpoint at the offset L/2 + ``margin``, keeping to the chosen side (the decision is kept).
3. Where the line to T no longer meets that obstacle, the robot's position is the leave point L_i
   and the new start S_{i+1}: a new M-line from it (``leave``). Repeat until T.

The decision is kept until the paper's conditions change it: the chosen side is re-examined every
step (the endpoint is re-found from the same obstacle, which the robot sees better as it nears it),
and is given up only when that side closes (a gap narrower than the robot, or no visible way out:
a ``switch`` to the other side) or when another obstacle stands in the way (a new hit). With both
sides closed the paper's robot "sleeps until the conditions change"; here the run ends ``failed``.

Gaps. Two obstacles closer than ``2 (r + gap_margin)`` (the disk's width plus a safety margin on each
side) are one obstacle for the boundary walk: the gap is closed. A wider gap is a way out; when it is
narrower than ``2 offset`` the endpoint cannot be passed at the offset, and the robot goes through
the gap's middle, square to it (``gap``). There the gap is decided once, on the median of its width
in ``width_scans`` scans (:func:`~bugnav.planners.vehicle.gaps.passage_width`): at least
``2 (r + gap_margin) + width_tol`` and free on its axis ``gap_beyond`` past it, it is driven with a
3 cm guard (``gap_guard``); else it is closed. A gap found closed (the side closes at it, the estimate
is under the rule, or the robot makes no headway there for ``gap_time``) is remembered, and no later
walk takes it as a way out.

A run ends ``failed`` ("loop") when a decision repeats: a hit taken from where an earlier one was, at
the same hit point, on the same side, with no gap found closed since (:meth:`MBug._repeats`).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from bugnav.planners.spec import VEHICLE, PlannerSpec
from bugnav.planners.vehicle.gaps import GAP_MARGIN, GAP_NOISE, closed_gap, passage_width
from bugnav.planners.vehicle.planner import SENSORS, Decision, Scan, VehiclePlanner, bearing, dist, positive
from bugnav.robots.vehicle.kinematics import wrap_angle
from bugnav.sensing.endpoints import enlarged_extreme
from bugnav.sensing.observation import SensorData
from bugnav.sensing.scan import arc_clearance
from bugnav.types import FAILED, Point

__all__ = ["MBug", "SPEC", "walk_obstacle", "pass_heading"]


@nb.njit(cache=True)
def _at_edge(ranges, hit, labels, X, back, n, cyclic, max_range, visited):
    """Does the boundary seen at beam X leave the sensor's range just beyond it? Its range, carried
    on by one beam at its rate of change from the beam before it (``back``: the side of the run; a
    return of X's run, or of a run the walk took - ``visited``, None for none: seen at a grazing
    angle every return may be a run of its own), is within 5 cm (the noise) of ``max_range``."""
    P = X + back
    if cyclic:
        P %= n
    slope = 0.0
    if 0 <= P < n and hit[P] and (labels[P] == labels[X] or (visited is not None and visited[labels[P]])):
        slope = abs(ranges[X] - ranges[P])
    return ranges[X] + slope + 0.05 >= max_range


@nb.njit(cache=True)
def walk_obstacle(px, py, hit, ranges, labels, run_start, run_end, full, b0, s, gap, cyclic, visited, far, ox, oy,
                  narrow, depth, cx, cy, kx, ky):
    """:func:`bugnav.sensing.endpoints.boundary_endpoint` that also marks, in ``visited`` (one flag per
    run), the runs the walk took as the same obstacle, and reports what lies beyond the endpoint.

    One rule more than there: beams without a return between two returns where the boundary leaves
    the sensor's range ``far`` (:func:`_at_edge`) do not open a way out - the boundary may go on
    beyond the range there - and the walk goes on into the next return's run, as across an occlusion.

    And the next return, on the line of the last two returns of the run, further along it and at
    most 2.5 times their spacing (+ 0.1 m) away, is
    the same face seen at a grazing angle (its returns spread wider than ``gap`` apart; no beam sees
    through there), not a way out.

    And an opening narrower than ``narrow`` to the nearest return beyond it is a way out only when
    the scan sees through it: some beam between its two sides returns nothing, or a point beyond the
    line joining them (seen from the sensor at (ox, oy)) and more than ``depth`` from both. A pocket (the slot
    between two teeth of a comb, a tip and the face behind it seen in two beams) is not seen through:
    it is part of the obstacle. So is an opening narrower than 1.5 ``narrow`` whose middle is within
    0.3 m of a point of (cx, cy), or whose near side (the run's end) is within 0.15 m of the point of
    (kx, ky) of the same row: the gaps the robot found closed (too narrow seen from near, or no
    headway through them) - seen from afar and obliquely, a gap's far side shows its returns farther
    on than its corner and the gap looks wider than it is.

    And an end seen through a closed gap (the ray to it crosses the segment from a run's end to the
    nearest return of another run closer than ``gap``) closes the side: the robot cannot get there.

    Returns (endpoint beam or -1 when the side is closed, the beam of the nearest return of another
    run beyond the endpoint within half a turn (-1: none), its distance to the endpoint, the first
    return after which the walk went on past beams beyond the range (rule c; -1: none) - where a
    side that closes may still open, out of the sensor's sight).
    """
    n = px.shape[0]
    if b0 < 0 or not hit[b0] or full:
        return -1, -1, math.inf, -1
    nruns = run_start.shape[0]
    cur = labels[b0]
    visited[cur] = True
    edge = -1  # the first return after which the walk went on past beams beyond the range (rule c)
    for _ in range(nruns + 1):
        X = run_end[cur] if s > 0 else run_start[cur]
        Y = -1
        empty_between = False
        for k in range(1, n):
            jj = X + s * k
            if cyclic:
                jj %= n
            elif jj < 0 or jj >= n:
                break
            if hit[jj]:
                Y = jj
                break
            empty_between = True
        q = -1
        near = -1
        dnear = math.inf
        for k in range(1, n // 2 + 1):
            jj = X + s * k
            if cyclic:
                jj %= n
            elif jj < 0 or jj >= n:
                break
            if hit[jj] and labels[jj] != cur:
                d = math.hypot(px[jj] - px[X], py[jj] - py[X])
                if d < gap:
                    q = jj
                if d < dnear and not visited[labels[jj]]:
                    dnear = d
                    near = jj
        if q >= 0:
            nxt = labels[q]
            if visited[nxt]:
                return -1, -1, math.inf, edge
            visited[nxt] = True
            cur = nxt
            continue
        grazing = False
        if Y >= 0 and not empty_between and ranges[Y] > ranges[X]:
            # a face seen at a grazing angle: Y lies on the line of the last two returns, further on
            P = X - s
            if cyclic:
                P %= n
            if 0 <= P < n and hit[P] and labels[P] == cur:
                ux = px[X] - px[P]
                uy = py[X] - py[P]
                lu = math.hypot(ux, uy)
                if lu > 0.0:
                    wx = px[Y] - px[X]
                    wy = py[Y] - py[X]
                    lw = math.hypot(wx, wy)
                    along = (wx * ux + wy * uy) / lu
                    lat = abs(wx * uy - wy * ux) / lu
                    grazing = along > 0.0 and lw <= 2.5 * lu + 0.1 and lat <= 0.03 + 0.05 * lw
        if Y >= 0 and ((not empty_between and ranges[Y] < ranges[X]) or grazing
                       or (empty_between and _at_edge(ranges, hit, labels, X, -s, n, cyclic, far, visited)
                           and _at_edge(ranges, hit, labels, Y, s, n, cyclic, far, None))):
            if empty_between and edge < 0:
                edge = X
            nxt = labels[Y]
            if visited[nxt]:
                return -1, -1, math.inf, edge
            visited[nxt] = True
            cur = nxt
            continue
        if near >= 0 and dnear < 1.5 * narrow:
            mx = 0.5 * (px[X] + px[near])
            my = 0.5 * (py[X] + py[near])
            shut = False
            for c in range(cx.shape[0]):
                if math.hypot(mx - cx[c], my - cy[c]) < 0.3 or math.hypot(px[X] - kx[c], py[X] - ky[c]) < 0.15:
                    shut = True  # a gap this robot found closed
            if shut:
                nxt = labels[near]
                if visited[nxt]:
                    return -1, -1, math.inf, edge
                visited[nxt] = True
                cur = nxt
                continue
        if near >= 0 and dnear < narrow:
            # is the opening seen through? the beams strictly between X and near
            nx = -(py[near] - py[X])
            ny = px[near] - px[X]
            ln = math.hypot(nx, ny)
            nx /= ln
            ny /= ln
            if (px[X] - ox) * nx + (py[X] - oy) * ny < 0.0:
                nx = -nx
                ny = -ny
            through = False
            k = 1
            while k < n:
                jj = X + s * k
                if cyclic:
                    jj %= n
                elif jj < 0 or jj >= n:
                    break
                if jj == near:
                    break
                if not hit[jj] or (min(math.hypot(px[jj] - px[X], py[jj] - py[X]),
                                       math.hypot(px[jj] - px[near], py[jj] - py[near])) > depth
                                   and (px[jj] - px[X]) * nx + (py[jj] - py[X]) * ny > 0.0):
                    through = True
                    break
                k += 1
            if not through:
                nxt = labels[near]
                if visited[nxt]:
                    return -1, -1, math.inf, edge
                visited[nxt] = True
                cur = nxt
                continue
        if _through_closed(px, py, hit, labels, run_start, run_end, X, ox, oy, gap, n, cyclic):
            # an end seen through a closed gap: the robot cannot get there on this side (the room's
            # wall seen through the slit between it and a wall's end)
            return -1, -1, math.inf, edge
        return X, near, dnear, edge
    return -1, -1, math.inf, edge


@nb.njit(cache=True)
def _through_closed(px, py, hit, labels, run_start, run_end, X, ox, oy, gap, n, cyclic):
    """Is the return X seen through a closed gap: does the ray to it cross, short of it, the segment
    from a run's end to the nearest return of another run within ``gap`` of it (within half a turn
    beyond the end)?"""
    for r in range(run_start.shape[0]):
        for side in (1, -1):
            A = run_end[r] if side > 0 else run_start[r]
            best = gap
            B = -1
            for k in range(1, n // 2 + 1):
                jj = A + side * k
                if cyclic:
                    jj %= n
                elif jj < 0 or jj >= n:
                    break
                if hit[jj] and labels[jj] != r:
                    d = math.hypot(px[jj] - px[A], py[jj] - py[A])
                    if d < best:
                        best = d
                        B = jj
            if B >= 0 and A != X and B != X and _behind(ox, oy, px[X], py[X], px[A], py[A], px[B], py[B]):
                return True
    return False


@nb.njit(cache=True)
def _behind(ox, oy, x, y, ax, ay, bx, by):
    """Does the ray from (ox, oy) to (x, y) cross the segment (ax, ay)-(bx, by) short of (x, y) (more
    than 5 cm, the noise, before it)?"""
    dx, dy = x - ox, y - oy
    ex, ey = bx - ax, by - ay
    den = dx * ey - dy * ex
    if den == 0.0:
        return False
    t = ((ax - ox) * ey - (ay - oy) * ex) / den  # along the ray (1: the point)
    u = ((ax - ox) * dy - (ay - oy) * dx) / den  # along the segment
    return 0.0 < t and 0.0 <= u <= 1.0 and (1.0 - t) * math.hypot(dx, dy) > 0.05


def pass_heading(x: Point, q: Point, offset: float, side: int, k: float = 3.0, phi_max: float = math.pi / 3
                 ) -> float:
    """The heading that passes the point ``q`` at distance ``offset`` on ``side`` (+1: q's
    counter-clockwise side as seen from x, so q stays on the robot's right; -1: the mirror image).

    Farther than ``offset`` from q it is the tangent from x to the circle of radius ``offset`` about q;
    closer, the direction square to q turned away from it by ``k (offset - d)`` (at most ``phi_max``),
    so the robot goes round q and regains the offset - the rule a wall follower applies to its wall.
    """
    d = dist(x, q)
    b = bearing(x, q)
    if d > offset:
        return wrap_angle(b + side * math.asin(offset / d))
    return wrap_angle(b + side * (math.pi / 2 + min(phi_max, k * (offset - d))))


class MBug(VehiclePlanner):
    """M-Bug: go to the goal along the current M-line; when the LIDAR shows an obstacle on it, take the
    obstacle's two boundary endpoints, choose the one whose direction makes the smaller angle with the
    line to the goal, pass it at half the robot's width plus ``margin``, and where the line to the goal
    is clear of that obstacle make the robot's position the new start (a new M-line). See the module
    docstring for the rules of the decision, gaps and the end of a run.

    margin : added to the offset L/2 (= r) at which endpoints are passed; also the detection
        half-width r + margin/2 of the M-line, m
    lookahead : pure-pursuit look-ahead, m (paper: 0.5)
    reach_tol : a gap's approach point counts as reached this close, m
    gap_margin : the free space kept on each side of the disk in a gap: gaps narrower than
        2 (r + gap_margin) are closed (default 0.05 m, the guard's ``guard_gap``: in a wider gap the
        guard lets the robot through at its speed), m
    """

    name = "mbug"

    def __init__(self, margin: float = 0.15, lookahead: float = 0.5, reach_tol: float = 0.1,
                 gap_margin: float = GAP_MARGIN, guard: bool = True):
        super().__init__(lookahead=lookahead, clearance=positive("margin", margin), guard=guard)
        self.margin = float(margin)
        self.reach_tol = positive("reach_tol", reach_tol)
        self.gap_time = 3.0  # no headway in a gap for this long shuts it, s
        self.jump_steps = 5  # an endpoint more than 1 m from the one tracked is taken after this many steps
        self.gap_margin = positive("gap_margin", gap_margin)
        self.repeat_dist = 0.3  # a hit point this close to an earlier one, same side: a repeat, m
        self.repeat_lap = 2.0  # ... once the robot has driven this far since, m
        self.gap_guard = 0.03  # the guard's clearance in a gap found wide enough (3 noise deviations), m
        self.gap_floor = 0.01  # ... and the least it lets the disk keep there (one deviation), m
        self.width_scans = 8  # a gap's width is the median of its width in this many scans, ...
        self.width_before = 0.15  # ... over the passage from this far in front of its middle to B, m
        self.width_tol = 0.005  # ... and must be at least the gap rule's plus this (its error), m
        self.gap_beyond = 1.0  # ... and the way through it must be free this far beyond it, m
        self.width_k = 2  # ... its width in one scan: the k-th smallest distance across (passage_width)

    def _begin(self) -> None:
        self.offset = self.r + self.margin  # L/2 + margin
        self.gap = closed_gap(self.r, self.gap_margin)  # the narrowest gap driven through
        self.hw_leave = self.hw + 0.25 * self.margin  # the line to T must be clear this wide to leave
        self.state = "motion-to-goal"
        self.start: Point | None = None  # S_i, the start of the current M-line
        self.side = 0  # the decision: +1 pass the CCW endpoint (obstacle on the right), -1 the CW one
        self.track: Point | None = None  # the endpoint being passed (world frame), re-found every step
        self.gate: tuple[Point, Point, Point, Point] | None = None  # a gap being driven: A, M, B, n
        self.decisions = 0  # hits and switches: how many times the side was chosen
        self.n_lines = 0
        self.far = math.inf
        self.depth = self.offset + 0.2  # a narrow gap must be seen through this deep, m
        self.jumps = 0
        # the gaps found closed: rows (middle x, y, near side's corner x, y)
        self.closed = np.zeros((0, 4))
        self.edge: tuple[Point, Point] | None = None  # this side's endpoint and the return beyond it
        self.gate_since: tuple[Point, float] | None = None  # (where, when) the robot last moved in a gap
        self.widths: list[float] = []  # the gap's width in each scan since its gate opened
        self.gate_open = False  # the width estimate found the gap wide enough
        self.pass_since: tuple[Point, float] | None = None  # ... and while passing
        self.g = self.gap  # the gap of this step's walks: ``gap + 0.02`` to decide, ``gap`` to keep to it
        self.switched: tuple[Point, int] | None = None  # where the last switch was made, the side closed
        self.odometer = 0.0  # distance driven so far (from the odometry poses), m
        self.last: Point | None = None
        # the decisions taken: (robot's position, H_i, side, odometer, gaps known closed) - ``_repeats``
        self.hits: list[tuple[Point, Point, int, float, int]] = []

    def _guard(self, sc: Scan, obs: SensorData, v: float, w: float) -> float:
        """The shared guard, except in a gap whose width estimate passed the gap rule (at least
        2 (r + gap_margin), so the disk has ``gap_margin`` on each side in its middle): there it keeps
        the disk ``gap_guard`` (3 cm) clear of every return, or, when it already is closer, no closer
        than it is and never within ``gap_floor`` (1 cm). The shared guard's 5 cm (and its 3 cm floor,
        which the nearest of many noisy returns in a 0.61 m gap undercuts) would leave the disk no
        room to be off the middle by the controller's error, and stop it for good in the gap."""
        if self.state != "gap" or not self.gate_open:
            return super()._guard(sc, obs, v, w)
        need = self.r + self.gap_guard
        now = sc.nearest()
        if now < need:
            need = max(self.r + self.gap_floor, now - 0.005)
        for frac in (1.0, 0.5, 0.25, 0.1):
            vv = v * frac
            if arc_clearance(sc.px, sc.py, sc.hit, sc.x, sc.y, sc.th, vv, w, self.guard_time, 10) >= need:
                return vv
        return 0.0

    # the scan seen as obstacles ----------------------------------------------------------------
    def _walk(self, sc: Scan, beam: int, s: int):
        labels, rs, re, full = sc.runs(self.g)
        vis = np.zeros(len(rs), dtype=np.bool_)
        e, yb, yd, edge = walk_obstacle(sc.px, sc.py, sc.hit, sc.ranges, labels, rs, re, full, beam, s, self.g,
                                        sc.cyclic, vis, self.far, sc.x, sc.y, 2.0 * self.offset, self.depth,
                                        self.closed[:, 0], self.closed[:, 1], self.closed[:, 2],
                                        self.closed[:, 3])
        return int(e), int(yb), float(yd), vis, int(edge)

    def _same_obstacle(self, sc: Scan, b: int, s: int, label: int) -> bool:
        """Is the return of beam ``b`` on the obstacle whose side-s endpoint is in run ``label``: does
        the walk from it toward side s take that run as the same obstacle?"""
        labels = sc.runs(self.g)[0]
        if labels[b] == label:
            return True
        vis = self._walk(sc, b, s)[3]
        return bool(vis[label])

    def _nearest_beam(self, sc: Scan, p: Point, within: float) -> int:
        if not sc.hit.any():
            return -1
        d = np.where(sc.hit, np.hypot(sc.px - p[0], sc.py - p[1]), np.inf)
        i = int(np.argmin(d))
        return i if d[i] <= within else -1

    # the steps ---------------------------------------------------------------------------------
    def decide(self, obs: SensorData, sc: Scan) -> Decision:
        x = obs.position
        if self.start is None:
            self.start = x
        if self.last is not None:
            self.odometer += dist(self.last, x)
        self.last = x
        self.far = obs.max_range
        events: list[tuple[str, Point, str]] = []
        if self.state == "gap":
            dec = self._through_gap(obs, sc, events)
            if dec is not None:
                return dec
        if self.state == "passing":
            dec = self._pass(obs, sc, events)
            if dec is not None:
                return dec
        # motion to goal along the M-line S_i -> T
        f, bi = sc.free(obs.goal_bearing(), self.hw, obs.goal_distance())
        if bi >= 0:
            return self._hit(obs, sc, bi, events, "obstacle on the M-line")
        v, w = self.pp.follow_segment(obs.pose, self.start, obs.goal)
        return Decision(v, w, events=tuple(events), mode="motion-to-goal", aim=obs.goal)

    def _sleep(self, events: list) -> Decision:
        return Decision(0.0, 0.0, status=FAILED, events=tuple(events), mode="sleep",
                        reason="M-Bug: no visible way out wider than the robot (the paper's robot "
                               "sleeps until the conditions change)")

    def _hit(self, obs: SensorData, sc: Scan, beam: int, events: list, why: str) -> Decision:
        """Step 2: the obstacle seen by ``beam`` is on the way; choose the endpoint nearer in angle to
        the line to T (the paper's alpha_1, alpha_2) and pass it."""
        x = obs.position
        # a gap is chosen only when wider than the narrowest by the noise of its two returns (2 cm)
        self.g = self.gap + GAP_NOISE
        to_goal = obs.goal_bearing()
        best = None
        beyond = None
        for s in (1, -1):
            e, _, _, _, edge = self._walk(sc, beam, s)
            if e < 0 and edge >= 0:
                # this side closed only past beams beyond the range: its way out may lie out of sight
                # there; the return before them is where the boundary leaves the range
                e, far_side = edge, True
            else:
                far_side = False
            if e >= 0:
                a = abs(wrap_angle(math.atan2(sc.py[e] - x[1], sc.px[e] - x[0]) - to_goal))
                if far_side:
                    if beyond is None or a < beyond[0]:
                        beyond = (a, s, e)
                elif best is None or a < best[0]:
                    best = (a, s, e)
        if best is None:
            best = beyond  # both sides look closed: the one that may open beyond the range
        if best is None:
            if sc.runs(self.g)[3]:  # one run closes the whole scan: no way out anywhere
                return self._sleep(events)
            best = (0.0, self.side or 1, beam)  # both ends look closed from here: keep the side
        _, s, e = best
        E = (float(sc.px[e]), float(sc.py[e]))
        # H_i: where the LIDAR ray along the way meets the obstacle (the paper: "until the LIDAR sensor
        # rays hit the first obstacle in this path") - on the obstacle, never the robot's position
        H = (float(sc.px[beam]), float(sc.py[beam]))
        events.append(("hit", H, f"{why}, seen from ({x[0]:.3f}, {x[1]:.3f}); endpoint ({E[0]:.3f}, "
                                 f"{E[1]:.3f}), side {'ccw' if s > 0 else 'cw'}"))
        self.decisions += 1
        rep = self._repeats(x, H, s)
        if rep is not None:
            events.append(("loop", x, rep))
            return Decision(0.0, 0.0, status=FAILED, events=tuple(events), mode="loop", reason=f"loop: {rep}")
        self.hits.append((x, H, s, self.odometer, len(self.closed)))
        self.side = s
        self.track = E
        self.edge = None
        self.gate = None
        self.state = "passing"
        dec = self._pass(obs, sc, events, beam)
        if dec is None:  # the line to T is already clear of it (cannot happen: it was on the line)
            self.state = "motion-to-goal"
            v, w = self.pp.follow_segment(obs.pose, self.start, obs.goal)
            return Decision(v, w, events=tuple(events), mode="motion-to-goal", aim=obs.goal)
        return dec

    def _repeats(self, x: Point, H: Point, s: int) -> str | None:
        """Is this decision one taken before? M-Bug's state at a hit is where the robot is, the
        obstacle met at H_i on its line to T, the side chosen and the gaps it knows closed - nothing
        else is kept. A hit taken within ``repeat_dist`` of where an earlier one was taken, with H_i
        within ``repeat_dist`` of that H_j, on the same side, no gap found closed since and after
        driving at least ``repeat_lap`` since, starts the same decisions again: the run is a loop of
        decisions (the robot would repeat them), and ends ``failed`` ("loop") at once - one period
        after the loop began."""
        for j, (xj, Hj, sj, odo, nclosed) in enumerate(self.hits):
            if (sj == s and nclosed == len(self.closed) and dist(x, xj) <= self.repeat_dist
                    and dist(H, Hj) <= self.repeat_dist and self.odometer - odo >= self.repeat_lap):
                k = len(self.hits) + 1
                return (f"hit point H_{k} repeats H_{j + 1} ({Hj[0]:.2f}, {Hj[1]:.2f}), taken from the same "
                        f"place on the same side {self.odometer - odo:.1f} m before: M-Bug's decisions repeat")
        return None

    def _remember_closed(self) -> None:
        """The side has closed at the narrow opening last seen beyond its endpoint: remember that gap as
        closed (its middle and its near side), so that no later walk takes it as a way out again."""
        if self.edge is not None:
            (ex, ey), (yx, yy) = self.edge
            self.closed = np.vstack([self.closed, [[0.5 * (ex + yx), 0.5 * (ey + yy), ex, ey]]])
            self.edge = None

    def _leave(self, x: Point, events: list, note: str) -> None:
        events.append(("leave", x, note))
        self.start = x
        self.state = "motion-to-goal"
        self.track = None
        self.edge = None
        self.gate = None
        self.n_lines += 1

    def _pass(self, obs: SensorData, sc: Scan, events: list, beam: int = -1) -> Decision | None:
        """Pass the tracked endpoint on the chosen side; None once the robot has left (step 3)."""
        x = obs.position
        # a gap found open stays open unless it is narrower than the narrowest driven through
        self.g = self.gap
        if beam < 0:
            beam = self._nearest_beam(sc, self.track, 0.3 + sc.spread * dist(x, self.track))
            if beam < 0:
                # the endpoint is out of sight: walk, on the same side, from the obstacle on the
                # line to T; the line clear of everything is the leave point
                beam = sc.free(obs.goal_bearing(), self.hw_leave, obs.goal_distance())[1]
                if beam < 0:
                    self._leave(x, events, "new M-line start")
                    return None
        s = self.side
        # no headway on this side for ``gap_time`` (the guard stops the robot: a dead end, a pocket
        # taken for a gap): the side has closed, as when the walk finds it closed
        if self.pass_since is None or dist(x, self.pass_since[0]) > 0.05:
            self.pass_since = (x, obs.t)
        stuck = obs.t - self.pass_since[1] > self.gap_time
        e, yb, yd, _, _ = (-1, -1, math.inf, None, -1) if stuck else self._walk(sc, beam, s)
        if e < 0:  # the chosen side has closed: the conditions changed, take the other side
            if stuck and self.edge is None and self.track is not None:
                self.edge = (self.track, self.track)
            self._remember_closed()
            self.pass_since = None
            e, yb, yd, _, _ = self._walk(sc, beam, -s)
            if e >= 0 and self.switched is not None and self.switched[1] == -s and dist(x, self.switched[0]) < 0.3:
                # the other side closed here a moment ago (within 0.3 m): it has not opened again
                # because this one closed - no change of the conditions; both sides are closed from here
                e = -1
            if e < 0:
                if sc.runs(self.g)[3]:  # one run closes the whole scan: no way out anywhere
                    return self._sleep(events)
                # both ends of this obstacle look closed from here, but the scan is not: keep passing
                # the point tracked, on the same side, until a way out shows again
                return self._drive_pass(obs, sc, events, beam, s, None)
            self.switched = (x, s)  # where the side s closed
            s = self.side = -s
            self.decisions += 1
            events.append(("switch", x, f"the {'cw' if s > 0 else 'ccw'} side closed"
                                        f"{' (no headway)' if stuck else ''}; now {'ccw' if s > 0 else 'cw'}"))
        # step 3: the line to T is clear of this obstacle -> leave point, new M-line
        dT = obs.goal_distance()
        f, bi = sc.free(obs.goal_bearing(), self.hw_leave, dT)
        labels = sc.runs(self.g)[0]
        label = int(labels[e])
        gate = yb >= 0 and yd < 2.0 * self.offset  # the endpoint is one side of a narrow gap
        if gate and bi >= 0 and (labels[bi] == labels[yb] or self._same_obstacle(sc, bi, -s, int(labels[yb]))):
            bi_other = True  # the line to T meets the gap's other side: not clear yet
        else:
            bi_other = False
        if bi < 0 or not (bi_other or self._same_obstacle(sc, bi, s, label)):
            self._leave(x, events, "new M-line start")
            return None
        E = (float(sc.px[e]), float(sc.py[e]))
        if dist(E, self.track) > 1.0:
            # the endpoint jumped: a gap beyond it measures about the threshold and the walk goes on
            # past it in some scans, not in others; keep to the point tracked until the jump has held
            # for ``jump_steps`` steps
            self.jumps += 1
            if self.jumps < self.jump_steps:
                return self._drive_pass(obs, sc, events, beam, s, label)
        self.jumps = 0
        self.track = E
        self.edge = (E, (float(sc.px[yb]), float(sc.py[yb]))) if yb >= 0 and yd < 2.0 * self.offset else None
        if gate:
            # the endpoint is one side of a gap the disk fits through but cannot pass at the offset
            Y = (float(sc.px[yb]), float(sc.py[yb]))
            M = (0.5 * (E[0] + Y[0]), 0.5 * (E[1] + Y[1]))
            if dist(x, M) <= 1.0 + self.offset:
                self._open_gate(x, E, Y)
                return self._through_gap(obs, sc, events)
            a = self.offset + 0.1
            t = ((Y[0] - E[0]) / yd, (Y[1] - E[1]) / yd)
            n = (-t[1], t[0])
            if (M[0] - x[0]) * n[0] + (M[1] - x[1]) * n[1] < 0:
                n = (-n[0], -n[1])
            A = (M[0] - a * n[0], M[1] - a * n[1])
            v, w = self.pp.to_point(obs.pose, A)
            return Decision(v, w, events=tuple(events), mode="to-gap", aim=A)
        # the point to pass: the silhouette, grown by the offset, of the obstacle from the line to T
        # to the endpoint (every return of that span is passed at least the offset away)
        p = enlarged_extreme(sc.px, sc.py, sc.hit, sc.x, sc.y, bi, e, s, self.offset)
        return self._drive_pass(obs, sc, events, p, s, label)

    def _drive_pass(self, obs: SensorData, sc: Scan, events: list, p: int, s: int, label: int | None
                    ) -> Decision:
        """Head past the return ``p`` at the offset on side s (:func:`pass_heading`); another obstacle
        (not of run ``label``'s) within clearance on that heading is the next hit."""
        x = obs.position
        Q = (float(sc.px[p]), float(sc.py[p]))
        psi = pass_heading(x, Q, self.offset, s)
        fa, ba = sc.free(psi, self.hw, 1.0)
        if (label is not None and ba >= 0 and fa < self.clearance
                and not self._same_obstacle(sc, ba, s, label)):
            return self._hit(obs, sc, ba, events, "another obstacle on the way to the leave point")
        L = self.lookahead
        aim = (x[0] + L * math.cos(psi), x[1] + L * math.sin(psi))
        v, w = self.pp.toward(obs.pose, aim)
        return Decision(v, w, events=tuple(events), mode="passing", aim=aim)

    @staticmethod
    def _seen_through(sc: Scan, e: int, yb: int, s: int) -> bool:
        """Does a beam between the endpoint's and the return beyond it pass through the opening (no
        return, or one farther than both)? Without one the opening is not seen, only sampled."""
        n = len(sc.ranges)
        k = (yb - e) * s % n
        far = max(sc.ranges[e], sc.ranges[yb]) + 0.1
        for j in range(1, k):
            b = (e + s * j) % n
            if not sc.hit[b] or sc.ranges[b] > far:
                return True
        return False

    def _square_gate(self, x: Point, M: Point, t: Point) -> None:
        """The gate through the middle M of a gap whose sides lie along the unit direction t: from A,
        offset + 0.1 before M, to B as far beyond, square to the gap (away from the robot at x)."""
        n = (-t[1], t[0])
        if (M[0] - x[0]) * n[0] + (M[1] - x[1]) * n[1] < 0:
            n = (-n[0], -n[1])
        a = self.offset + 0.1
        self.gate = ((M[0] - a * n[0], M[1] - a * n[1]), M, (M[0] + a * n[0], M[1] + a * n[1]), n)

    def _open_gate(self, x: Point, E: Point, Y: Point) -> None:
        M = (0.5 * (E[0] + Y[0]), 0.5 * (E[1] + Y[1]))
        w = dist(E, Y)
        self._square_gate(x, M, ((Y[0] - E[0]) / w, (Y[1] - E[1]) / w))
        self.gate_since = None
        self.widths = []  # the gap's width in each scan since the gate opened (``passage_width``)
        self.gate_open = False  # the width estimate said the gap is wide enough: committed
        self.state = "gap"

    def _blocked_beyond(self, sc: Scan, M: Point, n: Point, reach: float) -> bool:
        """Is there a return within r - 0.05 of the line from M along n, between M and ``reach``
        beyond it?"""
        x = sc.px[sc.hit] - M[0]
        y = sc.py[sc.hit] - M[1]
        along = x * n[0] + y * n[1]
        lat = np.abs(-x * n[1] + y * n[0])
        return bool(np.any((along > 0.0) & (along <= reach) & (lat < self.r - 0.05)))

    def _through_gap(self, obs: SensorData, sc: Scan, events: list) -> Decision | None:
        """Drive square through the gap's middle M (from A, offset + 0.1 before it, to B as far
        beyond); past B go on passing the endpoint (None: back to the passing step)."""
        x = obs.position
        A, M, B, n = self.gate
        along = (x[0] - M[0]) * n[0] + (x[1] - M[1]) * n[1]
        if along >= dist(M, B) - self.reach_tol:
            self.gate = None
            self.state = "passing"
            return None
        # the gap's width, from several scans: the median of its width in the first ``width_scans``
        # scans since the gate opened (the passage from ``before`` in front of M to B:
        # ``passage_width``); narrower than the gap rule's 2 (r + gap_margin), or no headway in it for
        # ``gap_time``: this side has closed after all - remember the gap as shut. Once the estimate
        # has found the gap wide enough, the decision is kept (only no headway undoes it).
        if self.gate_since is None or dist(x, self.gate_since[0]) > 0.05:
            self.gate_since = (x, obs.t)
        narrow = False
        why = "no headway in the gap"
        if not self.gate_open:
            if len(self.widths) < self.width_scans:
                row = passage_width(sc.px, sc.py, sc.hit, M, n, self.width_before, dist(M, B), k=self.width_k)
                self.widths.append(row)
            if len(self.widths) >= self.width_scans or along > -self.width_before:
                rows = np.array(self.widths)
                width = float(np.median(rows[:, 0]))
                narrow = width < self.gap + self.width_tol
                self.gate_open = not narrow
                if self.gate_open:
                    # drive the middle of the throat the scans showed: the median of the narrowest
                    # pairs' middles, square to the median of their directions
                    ok = np.isfinite(rows[:, 0])
                    mid = np.median(0.5 * (rows[ok, 1:3] + rows[ok, 3:5]), axis=0)
                    ang = np.median(np.arctan2(rows[ok, 2] - rows[ok, 4], rows[ok, 1] - rows[ok, 3]))
                    self._square_gate(x, (float(mid[0]), float(mid[1])), (math.cos(ang), math.sin(ang)))
                    A, M, B, n = self.gate
                why = (f"the gap measures {width:.3f} m < {self.gap:.2f} + {self.width_tol:g} m over "
                       f"{len(self.widths)} scans")
                # and it must lead somewhere: no return within r - 5 cm of the line square through its
                # middle, from M to ``gap_beyond`` past B (a comb's slot is a gap with a bottom)
                if self.gate_open and self._blocked_beyond(sc, M, n, dist(M, B) + self.gap_beyond):
                    narrow, self.gate_open = True, False
                    why = f"the way through the gap is blocked within {self.gap_beyond:g} m beyond it"
        if narrow or obs.t - self.gate_since[1] > self.gap_time:
            self.closed = np.vstack([self.closed, [[M[0], M[1], self.track[0], self.track[1]]]])
            self.gate_since = None
            self.gate = None
            self.state = "passing"
            self.switched = (x, self.side)
            self.side = -self.side
            self.decisions += 1
            events.append(("switch", x, f"{why}: the other side"))
            return None
        v, w = self.pp.follow_segment(obs.pose, A, B)
        return Decision(v, w, events=tuple(events), mode="gap", aim=M)


SPEC = PlannerSpec(
    name="mbug", factory=MBug, paper="Mohsen & Sharkas, ICCTA 2019 (M-Bug)", sensors=SENSORS,
    complete=False, robot=VEHICLE,
    description="pass the boundary endpoint nearest in angle to the goal line, offset by half the "
                "width; where the goal line is clear of that obstacle, a new M-line starts")
