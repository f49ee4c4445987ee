"""PointBug (Buniyamin, Wan Ngah, Sariff & Mohamad, 2011): a point-to-point range-sensor Bug
(heuristic, not complete).

The robot moves from "sudden point" to "sudden point": the points where its range reading changes
suddenly as the sensor turns - with an ideal sensor on polygons, the endpoints of the intervals of
continuity of the reading (the obstacle vertices where a ray grazes the boundary, and, for finite R,
where an obstacle leaves the range circle).

1. If T is in sight within R, move to T: stop.
2. If the ray toward T is free up to R, move toward T until an obstacle on it comes within R.
3. Otherwise move to the sudden point nearest to T among those not stood on before (``direction``:
   on equal distances, the one met first turning the sensor from the direction of T to the left or
   to the right). Go to 1.

The primary paper could not be retrieved with the search tool; this is bugnav's reading of the
PointBug idea as the M-Bug paper and the PointBug-vs-TangentBug comparison describe it (move from
sudden point to sudden point, the one closest to the target). Unlike K-Bug it considers every sudden
point in view, not only the two ends of the obstacle in the way.

The run ends ``failed`` when no new sudden point is in sight ("no unvisited sudden point") or when
the best distance to T has not improved for 64 consecutive jumps ("no progress"; an improvement
counts when it is at least 1e-3 of the path walked since the last one, and 1e-6 of the scene's
extent).
"""

from __future__ import annotations

import math

from bugnav.planners.point.kbug import advance
from bugnav.planners.rules import angle_offset, rank_distance
from bugnav.planners.spec import PlannerSpec
from bugnav.robots.point import direction_step
from bugnav.robots.ranging import RangingPointAutomaton, sensor_range
from bugnav.types import FAILED, REACHED, Point

PATIENCE = 64  # jumps without a new least distance to T before the run is declared stuck
#: a new least distance to T counts as progress when it beats the previous one by at least this
#: fraction of the path walked since then (and by 1e-6 of the scene's extent): with a finite range the
#: sudden points on the range circle move with the robot, and a cycle among them can approach a limit
#: cycle by ever smaller steps, each a "new least distance" (in a cup around S: 0.09 mm, 0.19 mm,
#: 0.12 mm, ... per 4.7 m walked, until the safety cap)
PROGRESS = 1e-3


class PointBug:
    name = "pointbug"
    robot_class = RangingPointAutomaton

    def __init__(self, direction: str = "left", max_range: float = math.inf):
        direction_step(direction)  # validates: 'left' or 'right' (the tie-break)
        R = sensor_range("PointBug", max_range)
        self.direction = direction
        self.max_range = R
        self.robot_kwargs = {"max_range": R}

    def run(self, robot: RangingPointAutomaton) -> tuple[str, str]:
        T = robot.goal
        tl = robot.tolerance.length
        step = max(robot.tolerance.scaled(1e4), tl)
        walked = 0.0  # since the last progress
        visited: list[Point] = [robot.position]
        d_min = robot.distance_to(T)
        stale = 0
        sign = 1.0 if self.direction == "left" else -1.0
        while True:
            x = robot.position
            if robot.sees(T) and robot.move_toward(T) is None:  # 1
                return REACHED, ""
            if robot.free_range(T) >= robot.max_range:  # 2
                if advance(robot, T) == "reached":
                    return REACHED, ""
                if robot.position != x:
                    visited.append(robot.position)
                    continue
                # no motion: the way was blocked at once (a grazed corner); jump instead
            fresh = robot.endpoints(rank=rank_distance(T, visited, tl), ties=tl)  # 3: nearest to T, new
            if not fresh:
                robot.mark("stuck", "no unvisited sudden point in sight")
                return FAILED, "no unvisited sudden point in sight"

            def turn(e, x=x):  # equal distances: the first met turning to the `direction` side
                return (angle_offset(x, T, e.angle) * sign) % (2.0 * math.pi)

            P = min(fresh, key=turn).point
            robot.mark("vertex")
            walked += math.dist(x, P)
            robot.move_toward(P)
            visited.append(robot.position)
            d = robot.distance_to(T)
            if d < d_min - max(step, PROGRESS * walked):
                d_min, stale, walked = d, 0, 0.0
            else:
                stale += 1
                if stale >= PATIENCE:
                    robot.mark("stuck", "no progress")
                    return FAILED, f"no progress: no new least distance to T in {PATIENCE} jumps"


SPEC = PlannerSpec(
    name="pointbug",
    factory=PointBug,
    paper="Buniyamin, Wan Ngah, Sariff & Mohamad, 2011",
    sensors="position, range sensor (sudden points of the reading)",
    complete=False,
    bound_text="",
    bound=None,
    description="Jump to the sudden point of the range reading nearest to T; no wall following.",
)
