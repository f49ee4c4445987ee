"""What VFH (Borenstein & Koren 1991) and VFH+ (Ulrich & Borenstein 1998) share: the polar histogram's
sectors, its free valleys, the speed law and the end of a run blocked for ``stuck_time``."""

from __future__ import annotations

import math

import numpy as np

from bugnav.planners.vehicle.planner import Decision, VehiclePlanner
from bugnav.robots.vehicle.kinematics import wrap_angle
from bugnav.sensing.observation import SensorData
from bugnav.types import FAILED

__all__ = ["HistogramPlanner", "circular_runs", "sector_distance"]


def circular_runs(free: np.ndarray) -> list[tuple[int, int]]:
    """Circular runs of True in ``free``: (first sector, length). A fully free histogram is one run
    of length n starting at 0."""
    n = len(free)
    if free.all():
        return [(0, n)]
    if not free.any():
        return []
    start = int(np.argmin(free))  # a blocked sector: runs do not wrap past it
    out = []
    k = 0
    while k < n:
        i = (start + k) % n
        if free[i]:
            j = k
            while j < n and free[(start + j) % n]:
                j += 1
            out.append((i, j - k))
            k = j
        else:
            k += 1
    return out


def sector_distance(a: float, b: float, n: int) -> float:
    """Circular distance between sector positions a and b (in sectors, real-valued)."""
    d = abs(a - b) % n
    return min(d, n - d)


class HistogramPlanner(VehiclePlanner):
    """Histogram construction and speed law shared by VFH and VFH+."""

    #: the run loop's retrace watch applies (:class:`bugnav.sim.vehicle.RetraceWatch`): the decisions
    #: depend on the pose, the scan and the last steps' choices only, so driving a whole period over
    #: its own earlier poses without getting closer to T repeats them (M-Bug keeps memory - gaps found
    #: closed - and has its own repeated-decision rule; the complete Bugs have theirs)
    retrace_rule = True

    def __init__(self, sector_deg: float, window: float, s_max: int, h_m: float, lookahead: float,
                 k_turn: float, stuck_time: float, guard: bool):
        super().__init__(lookahead=lookahead, clearance=0.15, guard=guard)
        n = 360.0 / sector_deg
        if abs(n - round(n)) > 1e-9 or n < 8:
            raise ValueError(f"sector_deg must divide 360 into at least 8 sectors, got {sector_deg}")
        self.n = int(round(n))
        self.alpha = 2.0 * math.pi / self.n
        self.window = float(window)
        self.s_max = int(s_max)
        self.h_m = float(h_m)
        self.k_turn = float(k_turn)
        self.stuck_time = float(stuck_time)

    def _begin(self) -> None:
        self.blocked_since: float | None = None
        self.prev_sector: float | None = None
        self.prev_binary = np.zeros(self.n, dtype=bool)

    def _beams_per_sector(self, obs: SensorData) -> float:
        return max(1.0, len(obs.ranges) * (self.alpha / (2 * math.pi)))

    def _drive(self, obs: SensorData, theta: float | None, h_current: float) -> tuple[float, float]:
        """Steer toward ``theta`` (world), speed v_max (1 - min(h_c, h_m)/h_m) (1 - |w|/w_max) with a floor
        of 10 % of v_max; rotate in place when theta is more than 90 degrees off the heading."""
        th = obs.pose[2]
        pp = self.pp
        if theta is None:  # no free direction: turn toward the goal on the spot
            err = wrap_angle(obs.goal_bearing() - th)
            return 0.0, math.copysign(pp.w_max, err if err != 0 else 1.0)
        err = wrap_angle(theta - th)
        w = max(-pp.w_max, min(pp.w_max, self.k_turn * err))
        if abs(err) > math.pi / 2:
            return 0.0, max(-pp.w_max, min(pp.w_max, err / pp.dt))
        v = pp.v_max * (1.0 - min(h_current, self.h_m) / self.h_m) * (1.0 - abs(w) / pp.w_max)
        v = max(v, 0.1 * pp.v_max) * max(0.0, math.cos(err))
        return v, w

    def _finish(self, obs: SensorData, theta: float | None, h_current: float) -> Decision:
        if theta is None:
            if self.blocked_since is None:
                self.blocked_since = obs.t
            elif obs.t - self.blocked_since >= self.stuck_time:
                return Decision(0.0, 0.0, status=FAILED, mode="blocked",
                                reason=f"{self.name}: no free valley for {self.stuck_time:g} s")
        else:
            self.blocked_since = None
        v, w = self._drive(obs, theta, h_current)
        aim = None
        if theta is not None:
            aim = (obs.pose[0] + self.lookahead * math.cos(theta),
                   obs.pose[1] + self.lookahead * math.sin(theta))
        return Decision(v, w, mode="vfh" if theta is not None else "blocked", aim=aim)
