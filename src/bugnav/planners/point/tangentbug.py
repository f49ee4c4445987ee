"""TangentBug (Kamon, Rivlin & Rimon, Int. J. Robotics Research 17(9):934-953, 1998), in the form
of Choset et al., "Principles of Robot Motion", ch. 2.

The robot carries a range sensor of range R (``max_range``; inf by default, 0 = tactile). Its reading
is split into intervals of continuity; their endpoints O_i (the tangent vertices where a ray grazes an
obstacle, and, for finite R, the visible points where an obstacle leaves the range circle) are the
nodes of the *local tangent graph*. ``h(x, n) = d(x, n) + d(n, T)`` is the heuristic distance through
a node n.

Motion to goal
    If T is in sight within R, move to T. Otherwise the candidate nodes are the endpoints O_i and,
    when the ray toward T is free up to R, the point at distance R toward T (the "T-node"). Move
    straight to the node n minimising h(x, n) (a leg of the local tangent graph), then decide again.
    When the robot stands on an obstacle (at a tangent vertex, or stopped by contact) and the best
    heuristic distance h(x, n) exceeds d(x, T) - the value it had on arrival - the heuristic distance
    would increase: x is a local minimum M; switch to boundary following.

Boundary following
    Follow the obstacle from M in the direction of the last motion to goal (``direction="auto"``:
    the side of the direction toward T on which the last node lay; a straight approach uses the side
    whose visible endpoint gives the shorter heuristic path). Keep
    ``d_followed`` = the least distance to T over the boundary of the followed obstacle observed so
    far in this episode - the points walked and the sensed part of that boundary (Choset et al.: "the
    shortest distance between the sensed boundary and the goal"; bugnav senses the boundary's
    vertices and the feet of T on its edges that are in sight within R, at M and at every vertex
    walked) - and ``d_reach`` = the least distance to T over the places the
    robot can head for from x: T itself, the point of the free segment toward T closest to T
    (``d(x, T) - min(F, R)``), and the nodes O_i. Leave when ``d_reach < d_followed``: move to the
    chosen place (T; along the ray toward T; or the best node, by h, among those closer to T than
    d_followed) and resume motion to goal. Until the next boundary following, motion to goal only
    heads for nodes closer to T than this ``d_followed`` (so that every boundary-following episode
    starts closer to T than the previous one ended: the algorithm cannot cycle). If the robot
    returns to M, a closed curve, T is not reachable.

With R = 0 the reading is empty and TangentBug is tactile: it is Alg2 (Sankaranarayanan & Vidyasagar
1990, ``alg2.py``) in the local direction (``auto``: left): move toward T until contact, follow the
boundary, leave at the first point closer to T than every point visited before from which the way
toward T is free (the tactile limit of the rule above), and - Alg2's rules (c) and (d) - switch
direction where a hit or leave point defined before is met, report unreachable on return to H_i.
Without rules (c) and (d) (bugnav before this) the tactile limit is not complete in bounded length:
in a room whose door is a slit 1e-6 wide, the ray toward T from the slit's corner meets the slit's
far face 0.0085 in, the walk round the room comes back to the slit and leaves 2e-5 further in, and so
on, thousands of loops (``tests/planners/test_point.py``). Its bound is then Alg2's, D + Σh_i·p_i with
h_i the hit points on obstacle i (``run_bound``): TangentBug's own is proved for R > 0 only.

Exactness: legs are straight and exact. With finite R the endpoints on the range circle move as the
robot moves; the robot moves straight to the endpoint chosen at the decision point and decides again
there (a polyline instead of the pursuit curve). Along a boundary piece, the ray part of ``d_reach``
(through F) is evaluated at the parameters where the ray toward T sweeps over a vertex, at the foot of
T and the piece's end (plus midpoints), and its first event located by bisection to ``tol.length``; the
node part is evaluated at the piece's end (the vertices, where the view of the boundary changes most).

Path-length bound (Kamon, Rivlin & Rimon, as quoted by LaValle): D + Σ p_i + Σ m_i·p_i over the
obstacles meeting the disc of radius D about T, m_i the number of local minima of d(·, T) along the
boundary of obstacle i.
"""

from __future__ import annotations

import math

from bugnav.geometry.segments import closest_to, locate
from bugnav.planners import bounds
from bugnav.planners.point.alg2 import Alg2
from bugnav.planners.point.watchers import LEAVE, RETURNED
from bugnav.planners.rules import (
    best_node,
    choose_side,
    dist,
    first_ray_event,
    local_minimum,
    rank_distance,
    rank_heuristic,
    side_ends,
    side_of,
    tangentbug_ray_reach,
)
from bugnav.planners.spec import PlannerSpec
from bugnav.robots.point import Piece, direction_step
from bugnav.robots.ranging import RangingPointAutomaton, sensor_range
from bugnav.types import FAILED, REACHED, UNREACHABLE, Point

AUTO = "auto"
_BF = "boundary-following"


class TangentBugWatch:
    """Boundary following with TangentBug's leaving rule on one piece (R > 0)."""

    def __init__(self, robot: RangingPointAutomaton, T: Point, M: Point, d_followed: float):
        self.robot, self.T, self.M = robot, T, M
        self.d_followed = d_followed
        self.tl = robot.tolerance.length
        self.event = ""

    def scan(self, piece: Piece) -> float | None:
        tl, T, robot = self.tl, self.T, self.robot
        R = robot.max_range
        L = piece.length
        lo = tl if piece.first else 0.0
        best, event = None, ""
        tau_m = locate(piece.a, piece.b, L, self.M, tl)
        if tau_m is not None and tau_m > tl:
            best, event = tau_m, RETURNED
        foot = closest_to(piece.a, piece.b, L, T)
        d0 = self.d_followed

        def d_followed_at(t: float) -> float:
            return min(d0, dist(piece.point_at(min(t, foot)), T))

        def ray_leaves(t: float, F: float | None = None) -> bool:
            if F is None:
                F = robot.probe(piece, t).free_range(T, past_followed=True)
            return tangentbug_ray_reach(dist(piece.point_at(t), T), F, R) < d_followed_at(t) - tl

        t = first_ray_event(robot, piece, T, lo, L if best is None else best, foot, ray_leaves, tl,
                            past_followed=True)
        if t is not None and (best is None or t < best - tl):
            best, event = t, LEAVE
        if best is None:
            probe = robot.probe(piece, L)
            level = min(d_followed_at(L), probe.followed_boundary_min(T))
            if probe.endpoints(rank=rank_distance(T), below=level - tl):
                best, event = L, LEAVE
            self.d_followed = level
        else:
            self.d_followed = d_followed_at(best)
        if best is not None:
            self.event = event
        return best


class TangentBug:
    name = "tangentbug"
    robot_class = RangingPointAutomaton

    def __init__(self, direction: str = AUTO, max_range: float = math.inf):
        if direction != AUTO:
            direction_step(direction)  # validates: 'left', 'right' or 'auto'
        R = sensor_range("TangentBug", max_range, tactile_ok=True)
        self.direction = direction
        self.max_range = R
        self.robot_kwargs = {"max_range": R}
        self._prefer = "left" if direction == AUTO else direction  # ties between equal nodes
        self._tactile = False  # set by run(): R within the scene's length tolerance

    # ------------------------------------------------------------------ nodes, directions, motions
    def _nodes(self, robot: RangingPointAutomaton, T: Point, level: float, tl: float
               ) -> tuple[list[Point], Point | None]:
        """The best candidate nodes (by h, closer to T than ``level``) and the T-node (or None)."""
        x = robot.position
        R = robot.max_range
        nodes = [e.point for e in robot.endpoints(rank=rank_heuristic(x, T, level - tl), ties=tl)]
        tnode = None
        d = dist(x, T)
        if math.isfinite(R) and d > R and robot.free_range(T) >= R:
            f = R / d
            tnode = (x[0] + f * (T[0] - x[0]), x[1] + f * (T[1] - x[1]))
            nodes.append(tnode)
        return nodes, tnode

    def _bf_direction(self, robot: RangingPointAutomaton, T: Point, side: str | None, tl: float) -> str:
        if self.direction != AUTO:
            return self.direction
        if side is not None:
            return side
        x = robot.position
        left, right = side_ends(robot, x, T)
        return choose_side(x, T, left, right, "left", tl)

    def _leave_target(self, robot: RangingPointAutomaton, T: Point, d_followed: float, tl: float):
        """Where to go when d_reach < d_followed at the current point: ('target'|'ray', None) or
        ('node', n); None if the condition does not hold here."""
        x = robot.position
        F = robot.free_range(T, past_followed=robot.touching)
        r = tangentbug_ray_reach(dist(x, T), F, robot.max_range)
        if r <= 0.0:
            return "target", None
        if r < d_followed - tl:
            return "ray", None
        ends = robot.endpoints(rank=rank_heuristic(x, T, d_followed - tl), ties=tl)
        choice = best_node(x, T, [e.point for e in ends], below=d_followed, tol=tl, prefer=self._prefer)
        if choice is not None:
            return "node", choice[0]
        return None

    def _head_for_target(self, robot: RangingPointAutomaton, T: Point, to_contact: bool = False) -> str:
        """Move along the ray toward T: to T or to the contact, or - when the ray is free up to R and
        not ``to_contact`` - until an obstacle on it comes within R. Always moves unless blocked."""
        if not to_contact and math.isfinite(robot.max_range) and robot.free_range(T) >= robot.max_range:
            x = robot.position
            got = robot.advance_toward(T)
            if got != "in_range" or robot.position != x:
                return got
        return "reached" if robot.move_toward(T) is None else "contact"

    # ------------------------------------------------------------------ motion to goal
    def _motion_to_goal(self, robot: RangingPointAutomaton, T: Point, level: float, tl: float,
                        side: str | None) -> tuple[str, str | None]:
        """Returns ('reached', _) or (_BF, side of the last leg)."""
        seen: list[Point] = []
        while True:
            if robot.sees(T) and robot.move_toward(T) is None:
                return REACHED, side
            x = robot.position  # (a contact can stop a move toward T seen past a grazed corner)
            d = dist(x, T)
            nodes, tnode = self._nodes(robot, T, level, tl)
            choice = best_node(x, T, nodes, below=level, tol=tl, prefer=self._prefer)
            if robot.touching and (choice is None or local_minimum(choice[1], d, tl)):
                return _BF, side
            if any(dist(x, s) <= tl for s in seen):
                # a decision point met again in this motion-to-goal phase: head for T and follow there
                if self._head_for_target(robot, T, to_contact=True) == "reached":
                    return REACHED, side
                if robot.touching:
                    return _BF, None
                continue
            seen.append(x)
            if choice is None or choice[0] == tnode:
                if choice is None:
                    side = None
                if self._head_for_target(robot, T) == "reached":
                    return REACHED, side
                continue
            n = choice[0]
            side = side_of(x, T, n, side or "left")
            robot.move_toward(n)

    # ------------------------------------------------------------------ the algorithm
    def run(self, robot: RangingPointAutomaton) -> tuple[str, str]:
        T = robot.goal
        tl = robot.tolerance.length
        self._tactile = robot.max_range <= tl
        if self._tactile:
            return self._run_tactile(robot, T, tl)
        level = math.inf
        side: str | None = None
        while True:
            got, side = self._motion_to_goal(robot, T, level, tl, side)
            if got == REACHED:
                return REACHED, ""
            M = robot.position  # a local minimum: boundary following
            robot.mark("hit")
            way = self._bf_direction(robot, T, side, tl)
            d_followed = min(dist(M, T), robot.followed_boundary_min(T))
            leave = self._leave_target(robot, T, d_followed, tl)
            tries = 0
            while leave is None:
                watch = TangentBugWatch(robot, T, M, d_followed)
                robot.follow(way, watch)
                d_followed = watch.d_followed
                if watch.event == RETURNED:
                    robot.mark("unreachable", "returned to M")
                    return UNREACHABLE, "returned to M without d_reach < d_followed"
                leave = self._leave_target(robot, T, d_followed, tl)
                tries += 1
                if tries > 1000:  # pragma: no cover - a located event that never holds: a bug
                    return FAILED, "boundary following: the located leave event does not hold"
            robot.mark("leave")
            level = d_followed
            kind, n = leave
            side = None
            if kind == "node":
                side = side_of(robot.position, T, n, way)
                robot.move_toward(n)
            elif self._head_for_target(robot, T) == "reached":
                return REACHED, ""

    def _run_tactile(self, robot: RangingPointAutomaton, T: Point, tl: float) -> tuple[str, str]:
        """R = 0: Alg2 in the local direction (``auto``: left) - its leaving rule, and its rules (c)
        and (d) over the hit and leave points met before (see the module docstring)."""
        return Alg2("left" if self.direction == AUTO else self.direction).run(robot)

    @property
    def run_bound(self):
        """The bound the Result carries instead of the spec's: Alg2's D + Σh_i·p_i after a tactile run
        (R within the scene's length tolerance), else None (the spec's TangentBug bound)."""
        return bounds.alg2_bound if getattr(self, "_tactile", False) else None


SPEC = PlannerSpec(
    name="tangentbug",
    factory=TangentBug,
    paper="Kamon, Rivlin & Rimon, Int. J. Robotics Research 1998",
    sensors="position, range sensor of range R (tangent endpoints, free range toward T)",
    complete=True,
    bound_text="D + Σp_i + Σm_i·p_i, obstacles meeting the disc of radius D about T; "
               "m_i = local minima of d(·,T) along obstacle i (R = 0: Alg2's D + Σh_i·p_i)",
    bound=bounds.tangentbug_bound,
    description="Move along the local tangent graph; boundary-follow from local minima until "
                "d_reach < d_followed.",
)
