"""TangentBug (Kamon, Rivlin & Rimon 1998) on the vehicle."""

from __future__ import annotations

import math

import numpy as np

from bugnav.planners.rules import heuristic
from bugnav.planners.spec import VEHICLE, PlannerSpec
from bugnav.planners.vehicle.following import (
    LoopCheck,
    RepeatWatch,
    WallTrack,
    lap_end,
    new_watch,
    repeat_end,
    watch_gaps,
)
from bugnav.planners.vehicle.planner import SENSORS, Decision, Scan, VehiclePlanner, bearing, dist
from bugnav.robots.vehicle.controllers import wall_side
from bugnav.sensing.endpoints import tangent_point
from bugnav.sensing.observation import SensorData
from bugnav.sensing.scan import free_distances
from bugnav.types import Point


class TangentBugVehicle(VehiclePlanner):
    """TangentBug on the vehicle, in the configuration space of the disk (obstacles grown by r + c/2).

    Motion to goal: if the way to T is free, go to T. Otherwise the obstacle blocking the way has
    boundary endpoints (discontinuity points) O_i; each is offset to pass it at r + c; go toward the
    O_i minimising d(x, O_i) + d(O_i, T) while that heuristic distance does not grow (by more than
    ``h_tol``). When it grows - a local minimum - or the robot is within clearance of an obstacle,
    switch to boundary following, in the direction of the endpoint last headed for. Boundary following
    follows the obstacle that blocks the way to T (the one whose endpoints define h), as the point
    TangentBug does from the local minimum M on that obstacle's boundary: a local minimum detected in
    free space (the endpoints' h can grow before the robot reaches the obstacle) is first followed by
    a straight approach toward T until the nearest return (all round) belongs to that obstacle, or it
    is within clearance; otherwise the wall follower would take whatever wall is nearest on its side
    (e.g. one behind the robot).

    Boundary following: d_followed = the smallest d(p, T) - (r + c/2) over the sensed points p of the
    followed obstacle so far; d_reach = the smallest distance to T of the points the disk can reach in
    a straight line (``n_reach`` directions, within the sensor's range). Leave when
    d_reach < d_followed - leave_tol: go straight to the point achieving d_reach, then motion to goal.
    Unreachable: back, without leaving, at the point where boundary following reached the wall (within
    clearance + 0.15 m of it; see :class:`LoopCheck`) - ``failed`` ("loop") instead if the lap passed a
    gap the disk fits through (:mod:`bugnav.planners.vehicle.gaps`).
    """

    name = "tangentbug-vehicle"

    def __init__(self, direction: str = "left", lookahead: float = 0.5, clearance: float = 0.15,
                 h_tol: float = 0.1, leave_tol: float = 0.05, revisit_tol: float = 0.25, n_reach: int = 90,
                 guard: bool = True):
        super().__init__(lookahead=lookahead, clearance=clearance, guard=guard)
        self.direction = direction
        self.default_side = wall_side(direction)
        self.h_tol = float(h_tol)
        self.leave_tol = float(leave_tol)
        self.revisit_tol = float(revisit_tol)
        self.n_reach = int(n_reach)

    def _begin(self) -> None:
        self.offset = self.r + self.clearance
        self.state = "motion-to-goal"
        self.h_best = math.inf
        self.aim_side = 0  # the side of the endpoint headed for (0: none yet)
        self.side = self.default_side
        self.B: Point | None = None  # where boundary following started
        self.d_followed = math.inf
        self.leave_target: Point | None = None
        self.why = ""
        self._reach_angles = np.linspace(-math.pi, math.pi, self.n_reach, endpoint=False)
        self.odometer = 0.0
        self.repeats = RepeatWatch()

    def decide(self, obs: SensorData, sc: Scan) -> Decision:
        x = obs.position
        self.odometer += abs(obs.velocity[0]) * self.info.dt
        self.repeats.update(x, obs.goal, self.odometer)
        events: list[tuple[str, Point, str]] = []
        if self.state == "boundary-following":
            dec = self._boundary(obs, sc, x, events)
            if dec is not None:
                return dec
        if self.state == "to-obstacle":
            dec = self._approach(obs, sc, x, events)
            if dec is not None:
                return dec
        if self.state == "to-leave-point":
            L = self.leave_target
            dL = dist(x, L)
            f, i = sc.free(bearing(x, L), self.hw, dL)
            fT, iT = sc.free(obs.goal_bearing(), self.hw, obs.goal_distance())
            if dL > 0.1 and not (i >= 0 and f <= self.clearance) and iT >= 0:
                v, w = self.pp.to_point(obs.pose, L)
                return Decision(v, w, events=tuple(events), mode=self.state, aim=L)
            self.state = "motion-to-goal"
            self.h_best = math.inf
            self.aim_side = 0
        return self._motion(obs, sc, x, events)

    def _motion(self, obs: SensorData, sc: Scan, x: Point, events: list) -> Decision:
        T = obs.goal
        dT = obs.goal_distance()
        horizon = self._horizon(obs)
        f, bi = sc.free(obs.goal_bearing(), self.hw, min(dT, horizon))
        if bi < 0:
            aim = T  # T visible (or nothing in the way up to the horizon): move toward T
            h = dT
        else:
            ends = sc.endpoints(bi, self.gap, self.offset)
            if not ends:
                return self._to_obstacle(obs, sc, x, events, "no endpoint: obstacle closes the view")
            best = None
            cands = []
            for _, side, beam in ends:
                O = tangent_point(x[0], x[1], float(sc.px[beam]), float(sc.py[beam]), self.offset, side)
                h_i = heuristic(x, O, T)  # d(x, O_i) + d(O_i, T), as the point TangentBug
                cands.append((h_i, O, side))
                if best is None or h_i < best[0]:
                    best = (h_i, O, side)
            # keep the endpoint headed for unless another is better by more than h_tol: two endpoints
            # whose h differ by less than the noise made the choice flip every step, the robot turned
            # to and fro on the spot and stalled (vehicle-comb-s0-056)
            for c in cands:
                if c[2] == self.aim_side and c[0] <= best[0] + self.h_tol:
                    best = c
            h, aim, side = best
            self.aim_side = side
            if h > self.h_best + self.h_tol:
                self.side = -side  # CCW endpoint (+1): obstacle on the right -> wall on the right (-1)
                return self._to_obstacle(obs, sc, x, events, "local minimum of d(x,O_i) + d(O_i,T)")
            self.side = -side
        fa, ia = sc.free(bearing(x, aim), self.hw, dist(x, aim))
        if ia >= 0 and fa <= self.clearance:
            return self._start_boundary(obs, sc, x, events, "obstacle within clearance")
        self.h_best = min(self.h_best, h)
        v, w = self.pp.to_point(obs.pose, aim)
        return Decision(v, w, events=tuple(events), mode="motion-to-goal", aim=aim)

    def _followed_min(self, obs: SensorData, sc: Scan, i: int) -> float:
        run = sc.run_of(i, self.gap)
        T = obs.goal
        d = np.hypot(sc.px[run] - T[0], sc.py[run] - T[1])
        return float(d.min()) - self.hw

    def _to_obstacle(self, obs: SensorData, sc: Scan, x: Point, events: list, why: str) -> Decision:
        """Boundary following is due: first approach the obstacle blocking the way to T."""
        self.state = "to-obstacle"
        self.why = why
        dec = self._approach(obs, sc, x, events)
        if dec is None:  # the way to T opened at once: motion to goal again
            return self._motion(obs, sc, x, events)
        return dec

    def _approach(self, obs: SensorData, sc: Scan, x: Point, events: list) -> Decision | None:
        """Move straight toward T until the nearest return (all round) belongs to the obstacle
        blocking that way, or that obstacle is within clearance - then boundary following begins (the
        wall follower takes the nearest return on its side); None if the way to T is free again."""
        f, i = sc.free(obs.goal_bearing(), self.hw, min(obs.goal_distance(), self._horizon(obs)))
        if i < 0:
            self.state = "motion-to-goal"
            self.h_best = math.inf
            self.aim_side = 0
            return None
        j = int(np.argmin(np.where(sc.hit, sc.ranges, np.inf)))  # the nearest return, all round
        if f <= self.clearance or bool(sc.run_of(i, self.gap)[j]):
            return self._start_boundary(obs, sc, x, events, self.why)
        v, w = self.pp.to_point(obs.pose, obs.goal)
        return Decision(v, w, events=tuple(events), mode=self.state, aim=obs.goal)

    def _start_boundary(self, obs: SensorData, sc: Scan, x: Point, events: list, why: str) -> Decision:
        self.state = "boundary-following"
        self.B = None  # set once the robot is at the wall (the switch may come from farther away)
        self.loop = None
        self.gaps = new_watch(self)  # the gaps seen this lap
        self.fit_seen = -1.0  # the narrowest the disk fits (-1: none)
        self.d_followed = math.inf
        self.track = WallTrack(self)  # follow this one obstacle (see WallTrack)
        events.append(("hit", x, why))
        rep = self.repeats.hit(x, self.side)
        if rep is not None:
            return repeat_end(self, x, events, rep)
        v, w, i = self.track.command(obs, sc, self.side)
        if i >= 0:
            self.d_followed = self._followed_min(obs, sc, i)
        return Decision(v, w, events=tuple(events), mode=self.state)

    def _boundary(self, obs: SensorData, sc: Scan, x: Point, events: list) -> Decision | None:
        watch_gaps(self, sc)
        if self.loop is not None and self.loop.update(obs.pose, self.track.p):
            return lap_end(self, x, self.state, "followed the obstacle back to where following began", obs.goal)
        v, w, i = self.track.command(obs, sc, self.side)
        at_wall = i >= 0 and math.hypot(sc.px[i] - x[0], sc.py[i] - x[1]) <= self.wf.d_ref + 0.15
        if self.loop is None and at_wall:
            self.B = x
            self.loop = LoopCheck(x, self.revisit_tol)
        if i >= 0:
            self.d_followed = min(self.d_followed, self._followed_min(obs, sc, i))
        # d_reach: the closest point to T the disk can reach in a straight line
        T = obs.goal
        horizon = self._horizon(obs)
        angs = self._reach_angles + sc.th
        f = free_distances(sc.px, sc.py, sc.hit, sc.x, sc.y, angs, self.hw, horizon, sc.spread)
        ux, uy = np.cos(angs), np.sin(angs)
        s = np.clip((T[0] - sc.x) * ux + (T[1] - sc.y) * uy, 0.0, f)
        qx, qy = sc.x + s * ux, sc.y + s * uy
        dq = np.hypot(T[0] - qx, T[1] - qy)
        k = int(np.argmin(dq))
        d_reach = float(dq[k])
        fT, iT = sc.free(obs.goal_bearing(), self.hw, min(obs.goal_distance(), horizon))
        if iT < 0 and obs.goal_distance() <= horizon:
            d_reach = 0.0
        if d_reach < self.d_followed - self.leave_tol:
            events.append(("leave", x, f"d_reach = {d_reach:.3f} < d_followed = {self.d_followed:.3f}"))
            self.state = "to-leave-point"
            self.leave_target = T if d_reach == 0.0 else (float(qx[k]), float(qy[k]))
            return None
        return Decision(v, w, events=tuple(events), mode=self.state)


SPEC = PlannerSpec(
    name="tangentbug-vehicle", factory=TangentBugVehicle,
    paper="Kamon, Rivlin & Rimon, ICRA 1996 / IJRR 1998 (TangentBug)", sensors=SENSORS, complete=True,
    robot=VEHICLE,
    description="TangentBug on the vehicle: endpoints minimising d(x,O)+d(O,T), d_followed/d_reach")
