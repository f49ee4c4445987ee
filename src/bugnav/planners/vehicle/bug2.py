"""Bug2 (Lumelsky & Stepanov, Algorithmica 1987) on the vehicle."""

from __future__ import annotations

from bugnav.planners.spec import VEHICLE, PlannerSpec
from bugnav.planners.vehicle.following import FollowingBug
from bugnav.planners.vehicle.planner import SENSORS, Scan, dist
from bugnav.sensing.observation import SensorData
from bugnav.sensing.scan import free_distance
from bugnav.types import Point


class Bug2Vehicle(FollowingBug):
    """Bug2 (Lumelsky & Stepanov 1987) on the vehicle.

    Motion to goal tracks the M-line S -> T with pure pursuit. H_i: an obstacle within clearance
    ahead. Boundary following in the local direction. Leave at Q where the robot crosses the M-line
    with d(Q, T) < d(H_i, T) - leave_tol and the way to T is free of the followed obstacle (the disk
    can move ``free_ahead`` toward T before coming near the run of returns it follows, or reach T) -
    the vehicle's form of "the line (Q, T) does not cross the current obstacle at Q" - or where T is
    within ``free_ahead`` and the way to it is free for the disk (radius r): T lies beside the boundary,
    passed at up to c off it by the follower (Bug2's "T reached"). Unreachable: back at H_i without
    leaving (see :class:`LoopCheck`).
    """

    name = "bug2-vehicle"

    def __init__(self, direction: str = "left", lookahead: float = 0.5, clearance: float = 0.15,
                 revisit_tol: float = 0.25, leave_tol: float = 0.05, free_ahead: float = 0.5,
                 guard: bool = True):
        super().__init__(direction, lookahead, clearance, revisit_tol, guard)
        self.leave_tol = float(leave_tol)
        self.free_ahead = float(free_ahead)

    def _line_start_after_leave(self, x: Point) -> Point:
        return self.S  # motion to goal always tracks the M-line from S

    def _leave_rule(self, obs: SensorData, sc: Scan, x: Point) -> str | None:
        S, T, p = self.S, obs.goal, self.prev
        dT = obs.goal_distance()
        # step (a), "T is reached": following at r + c, the centre passes a T that lies near the wall
        # up to c off it, and the M-line ends at T: T within free_ahead with the way to it free
        if dT <= self.free_ahead and dT < self.dH - self.leave_tol:
            f, i = sc.free(obs.goal_bearing(), self.r, dT)
            if i < 0:
                return f"T within {dT:.3f} m, way to T free"
        ux, uy = T[0] - S[0], T[1] - S[1]
        s0 = ux * (p[1] - S[1]) - uy * (p[0] - S[0])
        s1 = ux * (x[1] - S[1]) - uy * (x[0] - S[0])
        if s0 * s1 > 0.0 or (s0 == 0.0 and s1 == 0.0):
            return None
        lam = s0 / (s0 - s1) if s0 != s1 else 1.0
        Q = (p[0] + lam * (x[0] - p[0]), p[1] + lam * (x[1] - p[1]))
        l2 = ux * ux + uy * uy
        t = ((Q[0] - S[0]) * ux + (Q[1] - S[1]) * uy) / l2 if l2 > 0 else 1.0
        if not (0.0 <= t <= 1.0):
            return None
        if dist(Q, T) >= self.dH - self.leave_tol:
            return None
        # the way to T is free of the followed obstacle (another obstacle ahead makes the next H_i)
        mask = self.track.followed(sc, self.side)  # the followed obstacle's returns
        f, i = free_distance(sc.px, sc.py, mask, sc.x, sc.y, obs.goal_bearing(), self.hw, dT, sc.spread)
        if i >= 0 and f < min(self.free_ahead, dT):
            return None
        return f"M-line crossed at ({Q[0]:.3f}, {Q[1]:.3f}), way to T free"


SPEC = PlannerSpec(
    name="bug2-vehicle", factory=Bug2Vehicle, paper="Lumelsky & Stepanov, Algorithmica 1987 (Bug2)",
    sensors=SENSORS, complete=True, robot=VEHICLE,
    description="Bug2 on the vehicle: M-line, wall following, leave on the M-line closer to T")
