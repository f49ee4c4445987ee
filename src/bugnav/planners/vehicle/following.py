"""Motion to goal and wall following with a hit point H_i: the base of the vehicle's Bug2 and
DistBug, the boundary tracker all three vehicle Bugs follow with (:class:`WallTrack`), and the loop
test that ends a complete planner's run ``unreachable`` - or ``failed`` ("loop") when the lap passed a
gap the disk fits through but did not drive (:mod:`bugnav.planners.vehicle.gaps`)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from bugnav.planners.vehicle.gaps import GapWatch
from bugnav.planners.vehicle.planner import Decision, Scan, VehiclePlanner, dist
from bugnav.robots.vehicle.controllers import wall_side
from bugnav.robots.vehicle.kinematics import wrap_angle
from bugnav.sensing.observation import SensorData
from bugnav.types import FAILED, UNREACHABLE, Point

__all__ = ["LoopCheck", "WallTrack", "RepeatWatch", "FollowingBug", "lap_consistent", "lap_end", "repeat_end"]


#: heading within this of the bearing to T: the robot heads toward T (10 degrees), rad
ALIGNED = math.radians(10.0)

#: a point is in sight when no return comes within this of the ray to it: three deviations of the
#: LIDAR's range noise (1 cm), m
SIGHT = 0.03


class LoopCheck:
    """Has the robot come back to the point ``p`` (a hit point H_i) along the boundary it follows?

    Yes when it is within ``tol`` of p, after having been more than 2 tol away, moving within 90
    degrees of the heading it had when it first left p's neighbourhood (tol / 2), and - when the
    followed wall point is given - following the wall within 2 tol of the one it followed at p. The
    heading test keeps a pass along the opposite wall of a narrow corridor, which may come near p in
    the other direction, from counting as a closed loop; the wall test keeps a pass by the other side
    of a gap next to p (H_i at a gap's mouth: the lap comes back round the gap's other corner, on its
    way into the gap) from counting: H_i is a point of the boundary, and that is another part of it.
    """

    def __init__(self, p: Point, tol: float):
        self.p = p
        self.tol = tol
        self.away = False
        self.heading: float | None = None
        self.wall: Point | None = None
        self.trace: list[Point] = [p]  # the lap's positions (odometry), for lap_consistent

    def update(self, pose, wall: Point | None = None) -> bool:
        self.trace.append((pose[0], pose[1]))
        d = math.hypot(pose[0] - self.p[0], pose[1] - self.p[1])
        if self.wall is None and wall is not None and not self.away:
            self.wall = wall
        if self.heading is None and d > 0.5 * self.tol:
            self.heading = pose[2]
        if d > 2.0 * self.tol:
            self.away = True
        same_wall = (wall is None or self.wall is None
                     or math.hypot(wall[0] - self.wall[0], wall[1] - self.wall[1]) <= 2.0 * self.tol)
        return (self.away and d < self.tol and self.heading is not None and same_wall
                and abs(wrap_angle(pose[2] - self.heading)) < math.pi / 2)


def throat_normal(p: Point, q: Point, x: Point, side: int, through: tuple[float, float, float, float] | None,
                  same: float, on_line: float) -> tuple[float, float]:
    """The unit normal of the throat pq (p the followed return, q the other obstacle's) that the robot at
    x, following with the wall on ``side``, drives along through the throat's middle m.

    * x within ``on_line`` of the throat's line - the robot is in the gap, or in a corridor narrower
      than the follower's width whose cross-section is beside it: the way the robot travels along the
      followed wall, the wall follower's tangent (bearing of p - side x 90 deg). A remembered
      orientation, or the sign of so small a distance, would be the noise's: a robot in bug2_worst's
      0.75 m corridors turned to and fro on the spot there until it stalled;
    * else, the throat remembered (``through``: middle and normal of the last step's, its middle
      within ``same`` of m): that one's orientation (the noise moves p and q a little);
    * else away from the robot: the throat is ahead or beside it, to be passed from its side.
    """
    w = math.hypot(q[0] - p[0], q[1] - p[1])
    nx, ny = -(q[1] - p[1]) / w, (q[0] - p[0]) / w
    mx, my = 0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])
    across = (mx - x[0]) * nx + (my - x[1]) * ny
    if abs(across) <= on_line:
        tang = math.atan2(p[1] - x[1], p[0] - x[0]) - side * (0.5 * math.pi)
        sx, sy = math.cos(tang), math.sin(tang)
    elif through is not None and math.hypot(mx - through[0], my - through[1]) < same:
        sx, sy = through[2], through[3]
    else:
        sx, sy = nx * across, ny * across
    if nx * sx + ny * sy < 0.0:
        nx, ny = -nx, -ny
    return nx, ny


class WallTrack:
    """Follow *one* obstacle's boundary, and drive the gaps next to it that the disk passes with the margin.

    The wall follower alone takes the nearest return on its side, whatever it belongs to: rounding
    a corner 1 m from another obstacle it overshoots a little, the other obstacle becomes the nearest,
    and it goes on round that one (the room's wall in ``mbug_env1``; a gap's far side in the gap
    family) - a Bug then follows a boundary it never hit, and its lap proves nothing. The tracker
    keeps to the followed obstacle, by the shared gap rule (:func:`~bugnav.planners.vehicle.gaps.closed_gap`):

    1. the followed obstacle is the run of returns (runs joined below ``closed_gap``) holding the return
       nearest to the point followed at the previous step (the nearest on the side at the start);
       any other run that comes closer than ``closed_gap`` to it, near the robot, is part of it (a gap
       the rule closes);
    2. the follower takes the nearest return on its side among those runs only;
    3. a gap narrower than the follower's width: w, the distance from the followed return p to the
       nearest return q of another obstacle near the robot and not behind it, with
       ``closed_gap`` <= w < 2 (r + c). If it is an opening (the disk, moved from the robot along the
       throat's normal, is free to 2 (r + c) beyond the throat - not a pocket such as a comb's slot),
       until the robot is past the throat pq it drives square through
       its middle (pure pursuit on the throat's normal through (p + q) / 2, oriented by
       :func:`throat_normal`: away from the robot's side, kept while the throat's middle stays within
       0.3 m, and the way the robot travels along the wall when it is on the throat's line); beyond
       it, the set distance from the wall is w / 2. The disk is then ``w / 2 - r`` >= GAP_MARGIN clear
       of each side. A throat whose middle the robot does not see (a return within ``SIGHT`` of the
       ray to it) crosses an obstacle and is no gap: seen from beside a comb's tooth, the nearest
       return past its tip made a "throat" through the tooth, and the robot drove into the tooth
       until the guard stopped it for good.

    ``near``: how far from the robot another obstacle's returns count (r + c + 1 m, the gap watch's).
    """

    def __init__(self, planner: VehiclePlanner, near: float | None = None):
        self.wf = planner.wf
        self.gap = planner.gap
        self.r = planner.r
        self.near = self.wf.d_ref + 1.0 if near is None else float(near)
        self.p: tuple[float, float] | None = None  # the point followed at the last step
        self.d_set = self.wf.d_ref
        self.through: tuple[float, float, float, float] | None = None  # the gap being driven: middle, normal
        self.same = 0.3  # throats whose middles are this close are the same gap, m

    def reset(self) -> None:
        self.p = None

    def followed(self, sc: Scan, side: int) -> np.ndarray:
        """Mask of the returns of the followed obstacle (step 1); also keeps the returns of the other
        obstacles near the robot for :meth:`command` (step 3)."""
        labels = sc.runs(self.gap)[0]
        hit = sc.hit
        self.others = None
        if self.p is None:
            j = self.wf.nearest((sc.x, sc.y, sc.th), sc.px, sc.py, hit, side)
        else:
            d2 = np.where(hit, (sc.px - self.p[0]) ** 2 + (sc.py - self.p[1]) ** 2, np.inf)
            j = int(np.argmin(d2)) if hit.any() else -1
        if j < 0:
            return hit
        own = hit & (labels == labels[j])
        r2 = (sc.px - sc.x) ** 2 + (sc.py - sc.y) ** 2
        near = hit & ~own & (r2 <= self.near ** 2)
        mine = own & (r2 <= (self.near + self.gap) ** 2)
        if not near.any() or not mine.any():
            return own
        qx, qy = sc.px[near], sc.py[near]
        fx, fy = sc.px[mine], sc.py[mine]
        g = np.sqrt(np.min((qx[:, None] - fx[None, :]) ** 2 + (qy[:, None] - fy[None, :]) ** 2, axis=1))
        ql = labels[near]
        closed = ql[g < self.gap]
        if closed.size:  # another obstacle closer than the gap rule allows: one obstacle with this one
            own = own | (hit & np.isin(labels, np.unique(closed)))
            keep = ~np.isin(ql, closed)
            qx, qy = qx[keep], qy[keep]
        ahead = (qx - sc.x) * math.cos(sc.th) + (qy - sc.y) * math.sin(sc.th) >= -self.r  # not behind
        if ahead.any():
            self.others = (qx[ahead], qy[ahead])
        return own

    @staticmethod
    def _seen(sc: Scan, mx: float, my: float) -> bool:
        """Is the throat's middle in the robot's sight? (no return within ``SIGHT`` of the ray to it).
        A throat is a way through free space; when its middle is hidden the segment crosses an
        obstacle - the followed one's far side, seen past its tip (a comb's tooth) - and is no gap."""
        d = math.hypot(mx - sc.x, my - sc.y)
        if d <= SIGHT:
            return True
        return sc.free(math.atan2(my - sc.y, mx - sc.x), SIGHT, d)[1] < 0

    def command(self, obs: SensorData, sc: Scan, side: int) -> tuple[float, float, int]:
        """(v, w, index of the followed return): the wall follower on the followed obstacle, its set
        distance half the gap across from the followed return when that gap is under 2 (r + c)."""
        mask = self.followed(sc, side)
        wf = self.wf
        i = wf.nearest(obs.pose, sc.px, sc.py, mask, side)
        if i < 0 and mask is not sc.hit:  # the followed obstacle is out of the follower's view
            mask = sc.hit
            i = wf.nearest(obs.pose, sc.px, sc.py, mask, side)
            self.others = None
        self.d_set = wf.d_ref
        if i >= 0 and self.others is not None:
            qx, qy = self.others
            dq = (qx - sc.px[i]) ** 2 + (qy - sc.py[i]) ** 2
            k = int(np.argmin(dq))
            w = float(np.sqrt(dq[k]))
            px_, py_, qx_, qy_ = float(sc.px[i]), float(sc.py[i]), float(qx[k]), float(qy[k])
            mx, my = 0.5 * (px_ + qx_), 0.5 * (py_ + qy_)
            if w < 2.0 * wf.d_ref and self._seen(sc, mx, my):
                self.d_set = max(0.5 * w, 0.5 * self.gap)
                # a gap narrower than the follower's width: drive square through the middle of its
                # throat (the segment from the followed return to the nearest of the other obstacle),
                # on the throat's normal, away from the side the robot is on
                nx, ny = throat_normal((px_, py_), (qx_, qy_), (sc.x, sc.y), side, self.through, self.same,
                                       0.5 * self.r)
                self.through = (mx, my, nx, ny)
                ahead_of = (mx - sc.x) * nx + (my - sc.y) * ny  # how far the throat is, along its normal
                # an opening, not a pocket (a comb's slot): the disk can go on 2 (r + c) beyond the throat
                f, j = sc.free(math.atan2(ny, nx), self.r, ahead_of + 2.0 * wf.d_ref)
                if ahead_of > 0.0 and j < 0:  # not past the throat yet
                    L = wf.pursuit.lookahead
                    a, b = (mx - L * nx, my - L * ny), (mx + L * nx, my + L * ny)
                    v, w_cmd = wf.pursuit.follow_segment(obs.pose, a, b)
                    self.p = (px_, py_)
                    return v, w_cmd, i
                wf = dataclasses.replace(wf, clearance=self.d_set - self.r)
        v, w_cmd, i = wf.command(obs.pose, sc.px, sc.py, mask, side)
        if i >= 0:
            self.p = (float(sc.px[i]), float(sc.py[i]))
        return v, w_cmd, i


class RepeatWatch:
    """Do the planner's decisions repeat? The rule M-Bug's ``_repeats`` applies, for the vehicle Bugs.

    A Bug's state when it takes a hit point is where the robot is, the side it follows on and how
    close to T it has come (its progress register: d_min(T) of DistBug; Bug2's d(H_i, T) and
    TangentBug's d_followed only fall with it). A hit taken within ``dist`` of where an earlier one
    was, on the same side, after driving at least ``lap`` since and without having come more than
    ``progress`` closer to T since, starts the same decisions again: the robot would only repeat them
    (a run with progress - hit points that move toward T, however slowly - is no loop). The run then
    ends ``failed`` ("loop") at that hit, one period after the loop began.

    ``update(x, T, odometer)`` every step; ``hit(x, side)`` at every hit point: None, or the reason.
    """

    def __init__(self, dist: float = 0.3, lap: float = 2.0, progress: float = 0.05):
        self.dist, self.lap, self.progress = dist, lap, progress
        self.best = math.inf  # the least distance to T so far
        self.odometer = 0.0
        self.hits: list[tuple[Point, int, float, float]] = []  # (x, side, odometer, best) per hit

    def update(self, x: Point, T: Point, odometer: float) -> None:
        self.best = min(self.best, dist(x, T))
        self.odometer = odometer

    def hit(self, x: Point, side: int) -> str | None:
        for j, (xj, sj, odo, best) in enumerate(self.hits):
            if (sj == side and dist(x, xj) <= self.dist and self.odometer - odo >= self.lap
                    and self.best >= best - self.progress):
                k = len(self.hits) + 1
                return (f"hit point H_{k} repeats H_{j + 1} ({xj[0]:.2f}, {xj[1]:.2f}), taken from the same place "
                        f"on the same side {self.odometer - odo:.1f} m before, no closer to T since "
                        f"(d = {self.best:.2f} m): the decisions repeat")
        self.hits.append((x, side, self.odometer, self.best))
        return None


def repeat_end(planner: VehiclePlanner, x: Point, events: list, why: str) -> Decision:
    """The run's end when its decisions repeat (:class:`RepeatWatch`): ``failed``, reason "loop"."""
    events.append(("loop", x, why))
    return Decision(0.0, 0.0, status=FAILED, events=tuple(events), mode="loop",
                    reason=f"loop: {planner.name}: {why}")


def lap_consistent(trace: list[Point], side: int, goal: Point) -> bool:
    """Does a closed lap (the robot's own positions, from H_i round to H_i) agree with "T is
    unreachable"? A lap with the wall on ``side`` (-1 right, +1 left) that turns the way that puts the
    wall inside it (signed area of the sign of ``side``) went round an obstacle from outside: the
    obstacle blocks T from S only if the lap encloses T. A lap turning the other way went round the
    inside of a boundary (a room): it blocks T only if T is outside the lap. A lap that does neither
    followed some other boundary than the one that blocks the way (e.g. a neighbouring obstacle's,
    taken over at a corner): the verdict would have no proof."""
    n = len(trace)
    if n < 3:
        return True
    area = 0.0
    wind = 0
    gx, gy = goal
    for i in range(n):
        x0, y0 = trace[i]
        x1, y1 = trace[(i + 1) % n]
        area += x0 * y1 - x1 * y0
        if y0 <= gy < y1 or y1 <= gy < y0:  # the edge crosses T's horizontal line
            cross = (x1 - x0) * (gy - y0) - (gx - x0) * (y1 - y0)
            if cross != 0.0 and (cross > 0.0) == (y1 > y0):
                wind += 1 if y1 > y0 else -1
    if area == 0.0:
        return True
    outside_lap = (area > 0.0) == (side > 0)
    return (wind != 0) if outside_lap else (wind == 0)


def lap_end(planner: VehiclePlanner, x: Point, mode: str, why: str, goal: Point | None = None) -> Decision:
    """The end of a lap round the followed boundary: ``unreachable``, unless the lap passed a gap the
    disk fits through (``planner.fit_seen`` > 0, its width), or the lap does not agree with the verdict
    (:func:`lap_consistent`, given ``goal``): then the verdict would be wrong or unproven, and the run
    ends ``failed`` with reason "loop"."""
    if planner.fit_seen > 0.0:
        return Decision(0.0, 0.0, status=FAILED, events=(("loop", x, ""),), mode=mode,
                        reason=f"loop: {planner.name}: {why}, past a {planner.fit_seen:.2f} m gap the disk fits "
                               "through but wall following does not drive (no proof that T is unreachable)")
    loop = getattr(planner, "loop", None)
    if goal is not None and loop is not None and not lap_consistent(loop.trace, planner.side, goal):
        return Decision(0.0, 0.0, status=FAILED, events=(("loop", x, ""),), mode=mode,
                        reason=f"loop: {planner.name}: {why}, but the lap neither encloses T from outside an "
                               "obstacle nor leaves it outside a room (it followed another boundary than the "
                               "one in the way: no proof that T is unreachable)")
    return Decision(0.0, 0.0, status=UNREACHABLE, events=(("unreachable", x, ""),), mode=mode,
                    reason=f"{planner.name}: {why}")


def watch_gaps(planner: VehiclePlanner, sc: Scan) -> None:
    """Add this scan's gaps (within 1 m beyond the wall following distance) to the lap's
    ``planner.gaps``, mark those the robot drove through, and set ``planner.fit_seen`` to the
    narrowest the disk fits through that the lap has not driven (-1: none)."""
    planner.gaps.update(sc.px, sc.py, sc.hit, sc.ranges, sc.cyclic, sc.x, sc.y)
    planner.gaps.moved((sc.x, sc.y))
    planner.fit_seen = planner.gaps.fit()


def new_watch(planner: VehiclePlanner) -> GapWatch:
    d_ref = planner.wf.d_ref
    return GapWatch(planner.r, 2.0 * d_ref, d_ref + 1.0)


class FollowingBug(VehiclePlanner):
    """Motion to goal and wall following with a hit point H_i; the leave rule is the subclass's."""

    #: end the run when a hit repeats without progress (:class:`RepeatWatch`) - sound only when the
    #: planner's state at a hit is (position, side, progress); DistBug's also holds its earlier hit and
    #: leave points (rule (r)), so it turns the rule off
    repeat_rule = True

    def __init__(self, direction: str = "left", lookahead: float = 0.5, clearance: float = 0.15,
                 revisit_tol: float = 0.25, guard: bool = True):
        super().__init__(lookahead=lookahead, clearance=clearance, guard=guard)
        self.direction = direction
        self.side = wall_side(direction)
        self.revisit_tol = float(revisit_tol)

    def _begin(self) -> None:
        self.state = "motion-to-goal"
        self.S: Point | None = None
        self.line_start: Point | None = None
        self.H: Point | None = None
        self.prev: Point | None = None
        self.aligning = False  # just left: turning toward T (see decide)
        self.odometer = 0.0
        self.repeats = RepeatWatch()

    def _hit(self, x: Point, obs: SensorData) -> None:
        self.H = x
        self.dH = dist(x, obs.goal)
        self.loop = LoopCheck(x, self.revisit_tol)
        self.gaps = new_watch(self)  # the gaps seen this lap
        self.fit_seen = -1.0  # the narrowest the disk fits (-1: none)
        self.state = "boundary-following"
        self.track = WallTrack(self)
        self.i_wall = -1
        self.turning: float | None = None  # reversing: the heading to turn to (see _reverse)

    def _follow(self, obs: SensorData, sc: Scan, events: list) -> Decision:
        v, w, self.i_wall = self.track.command(obs, sc, self.side)
        return Decision(v, w, events=tuple(events), mode=self.state)

    def _reverse_rule(self, obs: SensorData, sc: Scan, x: Point) -> str | None:
        """Reverse the local direction here? (the subclass's rule; None: no)."""
        return None

    def _reverse(self, obs: SensorData, sc: Scan, x: Point, events: list, note: str) -> Decision:
        """Reverse the local direction at x: turn on the spot (the disk's footprint does not change)
        until heading the other way along the wall, then follow it with the wall on the other side.
        "Back at H_i" becomes "back here": the lap from here round to here walks the whole boundary."""
        events.append(("reverse", x, note))
        self.side = -self.side
        self.turning = wrap_angle(obs.pose[2] + math.pi)
        self.loop = LoopCheck(x, self.revisit_tol)
        self.gaps = new_watch(self)  # the lap now starts here
        self.fit_seen = -1.0
        dec = self._turn(obs, events)
        return dec if dec is not None else self._follow(obs, sc, events)

    def _turn(self, obs: SensorData, events: list) -> Decision | None:
        err = wrap_angle(self.turning - obs.pose[2])
        if abs(err) <= ALIGNED:
            self.turning = None
            return None
        w = math.copysign(self.pp.w_max, err) if abs(err) > 0.5 else 2.0 * err
        return Decision(0.0, w, events=tuple(events), mode="reversing")


    def _leave_rule(self, obs: SensorData, sc: Scan, x: Point) -> str | None:  # pragma: no cover
        raise NotImplementedError

    def _line_start_after_leave(self, x: Point) -> Point:
        """Where the straight path of the next motion to goal starts (DistBug: the leave point)."""
        return x

    def decide(self, obs: SensorData, sc: Scan) -> Decision:
        x = obs.position
        if self.S is None:
            self.S = self.line_start = self.prev = x
        self.odometer += abs(obs.velocity[0]) * self.info.dt
        self.repeats.update(x, obs.goal, self.odometer)
        events: list[tuple[str, Point, str]] = []
        if self.state == "boundary-following":
            if self.turning is not None:
                dec = self._turn(obs, events)
                if dec is not None:
                    self.prev = x
                    return dec
            watch_gaps(self, sc)
            if self.loop.update(obs.pose, self.track.p):
                return lap_end(self, x, self.state, "back at H_i without a leave point", obs.goal)
            note = self._leave_rule(obs, sc, x)
            if note is None:
                self.prev = x
                rev = self._reverse_rule(obs, sc, x)
                if rev is not None:
                    return self._reverse(obs, sc, x, events, rev)
                return self._follow(obs, sc, events)
            events.append(("leave", x, note))
            self.state = "motion-to-goal"
            self.aligning = True
            self.line_start = self._line_start_after_leave(x)
        self.prev = x
        # "an obstacle within clearance ahead" along the heading counts only once the robot heads toward
        # T: just after a leave the heading still runs along the wall it followed (into it at a concave
        # corner, or grazing it), while the leave rule found the way to T free - the robot turns toward T
        # first (pure pursuit), and only the way to T can make a hit point meanwhile
        err = abs(wrap_angle(obs.goal_bearing() - sc.th))
        if self.aligning and err <= ALIGNED:
            self.aligning = False
        moving = 0.0 if self.aligning or err > math.pi / 4 else obs.velocity[0]
        if self._blocked_ahead(sc, obs, moving):
            self._hit(x, obs)
            events.append(("hit", x, ""))
            rep = self.repeats.hit(x, self.side) if self.repeat_rule else None
            if rep is not None:
                return repeat_end(self, x, events, rep)
            return self._follow(obs, sc, events)
        v, w = self.pp.follow_segment(obs.pose, self.line_start, obs.goal)
        return Decision(v, w, events=tuple(events), mode=self.state, aim=obs.goal)
