"""DistBug (Kamon & Rivlin, IEEE T-RA 1997) on the vehicle."""

from __future__ import annotations

from dataclasses import dataclass

from bugnav.planners.rules import distbug_leave
from bugnav.planners.spec import VEHICLE, PlannerSpec
from bugnav.planners.vehicle.following import FollowingBug
from bugnav.planners.vehicle.planner import SENSORS, Scan, dist
from bugnav.sensing.observation import SensorData
from bugnav.types import Point


class DistBugVehicle(FollowingBug):
    """DistBug (Kamon & Rivlin 1997) on the vehicle.

    Motion to goal: straight toward T from the last leave point. H_i: an obstacle within clearance
    ahead; d_min(T) := d(H_i, T). Boundary following in the local direction, updating d_min(T) with
    every position. F is the free range toward T: how far the disk (r + c/2) can move toward T as far
    as the scan shows (at most the sensor's range less r + c/2). Leave when d(x, T) - F <= 0 (T in
    free reach) or d(x, T) - F <= d_min(T) - Step. Unreachable: back at H_i.
    """

    name = "distbug-vehicle"
    #: its state at a hit also holds the earlier hit and leave points (rule (r)): a hit at an earlier
    #: one's place may lead elsewhere (two such runs reached T in the family sweep), so no RepeatWatch
    repeat_rule = False

    def __init__(self, direction: str = "left", lookahead: float = 0.5, clearance: float = 0.15,
                 revisit_tol: float = 0.25, step: float = 0.5, reverse: bool = True, guard: bool = True):
        super().__init__(direction, lookahead, clearance, revisit_tol, guard)
        self.reverse = bool(reverse)
        if not step > 0:
            raise ValueError(f"DistBug Step must be > 0, got {step}")
        self.Step = float(step)

    def _begin(self) -> None:
        super()._begin()
        self.marks: list[Mark] = []  # H_1, L_1, H_2, ...: where each was defined, and the wall followed

    def _hit(self, x: Point, obs: SensorData) -> None:
        super()._hit(x, obs)
        self.d_min = self.dH
        self.reversed = not self.reverse  # rule (r) fires at most once per hit point
        self.meet = [Mark(m.name, m.x, m.wall) for m in self.marks]  # H_j, L_j for j < i
        self.marks.append(Mark(f"H_{len(self.marks) // 2 + 1}", x, None))

    def _leave_rule(self, obs: SensorData, sc: Scan, x: Point) -> str | None:
        dT = obs.goal_distance()
        self.d_min = min(self.d_min, dT)
        if self.marks[-1].wall is None:  # the wall followed at H_i (the first step of following)
            self.marks[-1].wall = self.track.p
        F, _ = sc.free(obs.goal_bearing(), self.hw, min(dT, self._horizon(obs)))
        if not distbug_leave(dT, F, self.d_min, self.Step):  # the rule the point DistBug uses
            return None
        self.marks.append(Mark(f"L_{len(self.marks) // 2 + 1}", x, self.track.p))
        if dT - F <= 0.0:
            return "d(x,T) - F <= 0"
        return f"d(x,T) - F = {dT - F:.3f} <= d_min(T) - Step = {self.d_min - self.Step:.3f}"

    def _reverse_rule(self, obs: SensorData, sc: Scan, x: Point) -> str | None:
        """Rule (r) of the point DistBug, at its first condition: the robot meets a hit or leave point
        defined before H_i - within ``revisit_tol`` of where the robot was, after having been more
        than 2 ``revisit_tol`` away since H_i, following a wall point within 2 ``revisit_tol`` of the
        one it followed there (the same part of the boundary, not the opposite wall of a corridor).
        It is going round a boundary it has walked before: reverse, once per hit point."""
        if self.reversed:
            return None
        tol, wall = self.revisit_tol, self.track.p
        for m in self.meet:
            d = dist(x, m.x)
            if d > 2.0 * tol:
                m.away = True
            elif (m.away and d < tol and
                  (m.wall is None or wall is None or dist(wall, m.wall) <= 2.0 * tol)):
                self.reversed = True
                return f"met {m.name} ({m.x[0]:.2f}, {m.x[1]:.2f}): this boundary was walked before"
        return None


@dataclass
class Mark:
    """A hit or leave point of the run: its name, the robot's position, the wall point it followed."""

    name: str
    x: Point
    wall: Point | None
    away: bool = False


SPEC = PlannerSpec(
    name="distbug-vehicle", factory=DistBugVehicle, paper="Kamon & Rivlin, IEEE T-RA 1997 (DistBug)",
    sensors=SENSORS, complete=True, robot=VEHICLE,
    description="DistBug on the vehicle: leave when d(x,T) - F <= d_min(T) - Step")
