"""The vehicle's run loop: it owns the clock and the stop rules, and turns a run into a Result.

Each control step (period ``dt``):

1. stop ``reached`` if the robot's centre is within ``goal_radius`` of the goal;
   stop ``timeout`` if the simulated time has reached ``time_limit``;
   stop ``failed`` ("stalled") if the robot has stayed within ``stall_distance`` of one point for
   ``stall_time`` seconds (a heuristic planner stuck in place; a complete planner never is);
   stop ``failed`` ("loop") when the robot has driven the same closed loop twice over (see
   :class:`LoopWatch`): it would only go on round it until the time limit; or, for VFH, VFH+ and
   VFH*, when it has driven only over its own earlier poses for a whole period, no closer to T
   (:class:`RetraceWatch`: to and fro along a wall, turning at a different place each time);
2. the LIDAR scans from the true pose; the planner receives a
   :class:`~bugnav.sensing.observation.SensorData` (odometry pose, scan, goal) and returns a
   :class:`~bugnav.planners.vehicle.planner.Decision`; a decision with ``status`` (``unreachable`` or
   ``failed``) ends the run;
3. the command is clipped to the vehicle's limits and held for ``dt``; the disk footprint's swept
   motion is checked against the World's edges - the first contact ends the run ``collided`` at the
   contact pose, with the contact point; if the motion passes within ``goal_radius`` of the goal the
   run ends ``reached`` where it first does (located to 1/16 of a step, then by bisection);
4. otherwise the pose is advanced by the exact arc formula.

``path`` is the trajectory of the centre (one point per step, plus the final point);
``path_length`` is the exact distance travelled (sum of |v| x time; the path's chords are shorter by
at most ~(w dt)^2 / 24 relative). ``extra`` holds the simulated time, the number of steps, the robot,
LIDAR and loop settings, the contact point of a collision, and the poses when ``record_poses``.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import asdict
from typing import Any

from bugnav.errors import BugnavError
from bugnav.planners.spec import PlannerSpec
from bugnav.planners.vehicle.planner import VehicleInfo
from bugnav.robots.vehicle.collision import Footprint
from bugnav.robots.vehicle.kinematics import DiffDrive, Pose, integrate
from bugnav.sensing.lidar import Lidar, LidarSpec
from bugnav.sensing.observation import SensorData
from bugnav.sim.result import Result
from bugnav.types import COLLIDED, FAILED, REACHED, TIMEOUT, Event
from bugnav.world.scene import Scene
from bugnav.world.world import World

#: Default LIDAR of the vehicle: 360 beams all around, 6 m range (the paper does not give its
#: sensor's range; 8 m sees across most of its 10 x 10 m world), 1 cm Gaussian noise.
DEFAULT_LIDAR = LidarSpec(beams=360, max_range=8.0, noise_std=0.01)


def default_time_limit(scene: Scene, drive: DiffDrive, world: World | None = None) -> float:
    """60 s plus three times the time to drive D + the perimeters of all the obstacles at v_max - well
    above what a complete Bug needs (Bug2's bound is D + sum n_i p_i / 2), so that a timeout means a
    planner went round in circles."""
    world = world or World(scene)
    perimeters = math.fsum(info.perimeter for info in world.ring_info)
    return 60.0 + 3.0 * (scene.D + perimeters) / drive.v_max


def _goal_entry(pose: Pose, v: float, w: float, dt: float, goal: tuple[float, float], radius: float
                ) -> float | None:
    """The first time in (0, dt] at which the centre comes within ``radius`` of the goal, or None."""
    gx, gy = goal
    n = 16
    prev = 0.0
    for k in range(1, n + 1):
        t = dt * k / n
        p = integrate(pose, v, w, t)
        if math.hypot(p[0] - gx, p[1] - gy) <= radius:
            lo, hi = prev, t
            for _ in range(50):
                mid = 0.5 * (lo + hi)
                q = integrate(pose, v, w, mid)
                if math.hypot(q[0] - gx, q[1] - gy) <= radius:
                    hi = mid
                else:
                    lo = mid
            return hi
        prev = t
    return None


class LoopWatch:
    """Has the robot gone round one loop twice over?

    Every pose is kept in a grid of ``cell``-sized cells. At step i the watch looks for the latest
    earlier step i2 at least ``min_period`` seconds back where the robot was within ``distance`` of
    its position with a heading within ``heading`` radians. With a period k = i - i2 steps, it is a
    loop when step i2 had such a match i1 too, with i2 - i1 within ``period_tol`` of k, and the poses
    along the two laps agree: at every eighth of the lap, the pose of the second lap is within
    ``distance`` and ``heading`` of the pose at the same fraction of the first lap. The run then ends
    at the end of the second lap - within two periods of the loop's start. A lap must be at least
    ``min_lap`` metres long: a robot creeping on the spot is stalled (the stall rule), not looping. A
    complete planner that
    follows an obstacle once round and ends ``unreachable`` drives one lap, never two; a robot making
    progress does not repeat a whole lap of poses.
    """

    def __init__(self, dt: float, distance: float = 0.15, heading: float = math.radians(20.0),
                 min_period: float = 4.0, period_tol: float = 0.1, cell: float = 0.25, min_lap: float = 1.0):
        self.distance = distance
        self.heading = heading
        self.min_steps = max(2, int(round(min_period / dt)))
        self.period_tol = period_tol
        self.cell = cell
        self.min_lap = min_lap
        self.travelled: list[float] = []  # distance driven up to each step
        self.xs: list[float] = []
        self.ys: list[float] = []
        self.ths: list[float] = []
        self.match: list[int] = []  # per step: the latest earlier step at the same pose, or -1
        self.grid: dict[tuple[int, int], list[int]] = {}

    def _near(self, i: int, j: int) -> bool:
        if math.hypot(self.xs[i] - self.xs[j], self.ys[i] - self.ys[j]) > self.distance:
            return False
        d = abs(self.ths[i] - self.ths[j]) % (2.0 * math.pi)
        return min(d, 2.0 * math.pi - d) <= self.heading

    def update(self, pose: Pose, travelled: float) -> int:
        """Record the next pose (``travelled``: the distance driven so far); return the loop's period in
        steps if it has been driven twice, else 0."""
        i = len(self.xs)
        self.travelled.append(travelled)
        self.xs.append(pose[0])
        self.ys.append(pose[1])
        self.ths.append(pose[2])
        cx, cy = int(math.floor(pose[0] / self.cell)), int(math.floor(pose[1] / self.cell))
        best = -1
        for gx in (cx - 1, cx, cx + 1):
            for gy in (cy - 1, cy, cy + 1):
                for j in self.grid.get((gx, gy), ()):
                    if j > best and i - j >= self.min_steps and self._near(i, j):
                        best = j
        self.match.append(best)
        self.grid.setdefault((cx, cy), []).append(i)
        if best < 0 or self.match[best] < 0:
            return 0
        i2, i1 = best, self.match[best]
        k, k1 = i - i2, i2 - i1
        if abs(k1 - k) > self.period_tol * k + 1:
            return 0
        if min(travelled - self.travelled[i2], self.travelled[i2] - self.travelled[i1]) < self.min_lap:
            return 0
        for f in range(1, 8):  # the laps agree all along, not only where they start
            a = i2 + (f * k) // 8
            b = i1 + (f * k1) // 8
            if not self._near(a, b):
                return 0
        return k


class RetraceWatch:
    """Has a heuristic planner driven only over its own old poses for a whole period, no closer to T?

    The loop watch wants two laps that agree all along; a planner going to and fro along a wall (VFH
    in a slot of ``concave_pocket``, VFH* along the base of ``u_trap``) turns at a slightly different
    place each time, its laps differ, and it ran to the time limit. This rule uses the loop watch's
    matches (the latest earlier step at the same pose, heading included, at least ``min_period``
    back): at step i with a match i - k, it is a loop when at least ``share`` of the steps in
    (i - k, i] had a match - the whole period was driven over poses driven before, in the same
    direction - the robot drove at least ``min_lap`` metres in it, and its least distance to T has not
    fallen by more than ``progress`` since step i - k. The first pass over new ground has no matches,
    so the rule fires at the earliest at the end of the second pass: within two periods of the loop.
    The complete Bugs have their own loop and repeat rules and proofs, and M-Bug its repeated-decision
    rule (its decisions also depend on the gaps it found closed); ``run_vehicle`` applies this one to
    the planners that declare ``retrace_rule`` (VFH, VFH+, VFH*).
    """

    def __init__(self, loops: LoopWatch, share: float = 0.9, progress: float = 0.05):
        self.loops = loops
        self.share = share
        self.progress = progress
        self.repeats = [0]  # repeats[i]: how many of the steps before i had a match
        self.best: list[float] = []  # least distance to T up to each step

    def update(self, d_goal: float) -> int:
        """After ``loops.update`` for step i; ``d_goal``: the distance to T there. The period (steps)
        when the rule fires, else 0."""
        lw = self.loops
        i = len(self.best)
        self.best.append(min(d_goal, self.best[-1]) if self.best else d_goal)
        self.repeats.append(self.repeats[-1] + (lw.match[i] >= 0))
        j = lw.match[i]
        if j < 0:
            return 0
        k = i - j
        if self.repeats[i + 1] - self.repeats[j + 1] < self.share * k:
            return 0
        if lw.travelled[i] - lw.travelled[j] < lw.min_lap or self.best[j] - self.best[i] > self.progress:
            return 0
        return k


def simulate(scene: Scene, planner: Any, *, name: str, drive: DiffDrive | None = None, dt: float = 0.1,
             lidar: LidarSpec | None = None, time_limit: float | None = None, goal_radius: float = 0.05,
             stall_time: float = 10.0, stall_distance: float = 0.05, heading: float | None = None,
             record_poses: bool = False, record_scans: bool = False, params: dict[str, Any] | None = None,
             world: World | None = None, retrace: bool = True) -> Result:
    """Run ``planner`` (an object with ``reset(info)`` and ``step(obs) -> Decision``) on ``scene``.

    heading : the initial heading; default the direction from the start to the goal.
    record_poses : keep every pose in ``extra["poses"]`` (one per path point)
    record_scans : keep every scan the planner received in ``extra["scans"]`` as (beam angles in the
        robot frame, ranges) pairs, with ``extra["scan_index"]`` the path point each was taken at
    world : a prepared World of ``scene`` (built if not given).
    retrace : apply :class:`RetraceWatch` (``run_vehicle``: for the planners whose ``retrace_rule`` is
        true - VFH, VFH+, VFH*)
    """
    drive = drive or DiffDrive()
    if not (dt > 0 and math.isfinite(dt)):
        raise ValueError(f"dt must be a positive number, got {dt}")
    spec = lidar or DEFAULT_LIDAR
    world = world or World(scene)
    limit = default_time_limit(scene, drive, world) if time_limit is None else float(time_limit)
    foot = Footprint(world.edges, drive.radius, world.tol.length)
    sensor = Lidar(world, spec)
    rel_angles = spec.beam_angles
    full = abs(spec.fov - 2 * math.pi) <= 1e-12
    goal = scene.goal
    th0 = (math.atan2(goal[1] - scene.start[1], goal[0] - scene.start[0]) if heading is None
           else float(heading))
    pose: Pose = (scene.start[0], scene.start[1], th0)
    planner.reset(VehicleInfo(drive=drive, dt=dt))

    path = [(pose[0], pose[1])]
    poses = [pose] if record_poses else None
    scans: list[tuple[Any, Any]] | None = [] if record_scans else None
    scan_index: list[int] = []
    events: list[Event] = []
    length = 0.0
    t = 0.0
    steps = 0
    vel = (0.0, 0.0)
    outcome, reason = "", ""
    contact: tuple[float, float] | None = None
    anchor = (pose[0], pose[1], 0.0)  # where the robot last moved stall_distance away from, and when
    loops = LoopWatch(dt)
    loops.update(pose, 0.0)
    retraced = RetraceWatch(loops) if retrace else None
    if retraced is not None:
        retraced.update(math.hypot(pose[0] - goal[0], pose[1] - goal[1]))
    t0 = time.perf_counter()

    touching = foot.overlaps(pose)
    if touching is not None:
        outcome, reason, contact = COLLIDED, "the start pose overlaps an obstacle", touching
    while not outcome:
        if math.hypot(pose[0] - goal[0], pose[1] - goal[1]) <= goal_radius:
            outcome = REACHED
            break
        if t >= limit - 1e-9:
            outcome, reason = TIMEOUT, f"simulated time limit {limit:g} s reached"
            break
        if math.hypot(pose[0] - anchor[0], pose[1] - anchor[1]) >= stall_distance:
            anchor = (pose[0], pose[1], t)
        elif t - anchor[2] >= stall_time - 1e-9:
            outcome = FAILED
            reason = f"stalled: stayed within {stall_distance:g} m of one point for {stall_time:g} s"
            break
        reading = sensor.scan(pose)
        if scans is not None:
            scans.append((rel_angles, reading.distances))
            scan_index.append(len(path) - 1)
        obs = SensorData.make(t, pose, vel, rel_angles, reading.distances, spec.max_range, full, goal)
        dec = planner.step(obs)
        for kind, point, note in dec.events:
            events.append(Event(kind, (float(point[0]), float(point[1])), len(path) - 1, note))
        if dec.status:
            outcome, reason = dec.status, dec.reason
            break
        v, w = drive.clamp(dec.v, dec.w)
        hit = foot.first_contact(pose, v, w, dt)
        if hit is not None:
            tc, pose, contact = hit
            length += abs(v) * tc
            t += tc
            path.append((pose[0], pose[1]))
            if poses is not None:
                poses.append(pose)
            outcome = COLLIDED
            reason = f"contact at ({contact[0]:.4f}, {contact[1]:.4f})"
            events.append(Event("collision", contact, len(path) - 1, ""))
            break
        te = _goal_entry(pose, v, w, dt, goal, goal_radius)
        step_t = dt if te is None else te
        pose = integrate(pose, v, w, step_t)
        length += abs(v) * step_t
        t += step_t
        steps += 1
        vel = (v, w)
        path.append((pose[0], pose[1]))
        if poses is not None:
            poses.append(pose)
        if te is not None:
            outcome = REACHED
            break
        period = loops.update(pose, length)
        if period:
            outcome = FAILED
            reason = f"loop: drove the same {period * dt:.1f} s loop twice"
            events.append(Event("loop", (pose[0], pose[1]), len(path) - 1, f"period {period * dt:.1f} s"))
        elif retraced is not None:
            period = retraced.update(math.hypot(pose[0] - goal[0], pose[1] - goal[1]))
            if period:
                outcome = FAILED
                reason = (f"loop: drove only over its own earlier poses for {period * dt:.1f} s, a whole "
                          "period, no closer to T")
                events.append(Event("loop", (pose[0], pose[1]), len(path) - 1, f"period {period * dt:.1f} s"))
    wall = time.perf_counter() - t0

    extra: dict[str, Any] = {
        "sim_time": t,
        "steps": steps,
        "dt": dt,
        "goal_radius": goal_radius,
        "time_limit": limit,
        "robot": asdict(drive),
        "lidar": {"beams": spec.beams, "fov": spec.fov, "max_range": spec.max_range,
                  "noise_std": spec.noise_std, "seed": spec.seed},
        "final_pose": list(pose),
    }
    if contact is not None:
        extra["contact"] = [float(contact[0]), float(contact[1])]
    if poses is not None:
        extra["poses"] = [list(p) for p in poses]
    if scans is not None:
        extra["scans"] = scans
        extra["scan_index"] = scan_index
        extra["scan_frame"] = "robot"
    return Result(
        planner=name,
        scene=scene.name,
        outcome=outcome,
        path=path,
        path_length=length,
        hit_points=[e.point for e in events if e.kind == "hit"],
        leave_points=[e.point for e in events if e.kind == "leave"],
        D=scene.D,
        bound=None,
        universal_lower_bound=None,  # a statement about point Bug algorithms
        wall_time=wall,
        direction=getattr(planner, "direction", None),
        reason=reason,
        params=dict(params or {}),
        events=events,
        extra=extra,
    )


#: the run options of the vehicle (besides ``seed`` and ``direction``, which every planner takes)
VEHICLE_OPTIONS: tuple[str, ...] = ("dt", "drive", "lidar", "time_limit", "goal_radius", "record_poses",
                                    "record_scans", "heading")


def run_vehicle(scene: Scene, spec: PlannerSpec, plan: Any, *, seed: int = 0, params: dict[str, Any] | None = None,
                dt: float = 0.1, drive: DiffDrive | None = None, lidar: LidarSpec | dict[str, Any] | None = None,
                time_limit: float | None = None, goal_radius: float = 0.05, record_poses: bool = False,
                record_scans: bool = False, heading: float | None = None, world: World | None = None) -> Result:
    """Run the built vehicle planner ``plan`` of ``spec`` on ``scene`` (reached through :func:`bugnav.run`).

    seed : seed of the LIDAR noise (the only randomness: same inputs and seed, same Result)
    dt : control period, s
    drive : the robot (default :class:`~bugnav.robots.vehicle.kinematics.DiffDrive`: the paper's robot,
        disk radius 0.25 m)
    lidar : a :class:`~bugnav.sensing.lidar.LidarSpec` or a dict of its fields (default
        :data:`DEFAULT_LIDAR`); its seed is replaced by ``seed``
    time_limit : simulated-time limit, s (default 60 s + 3 (D + all perimeters) / v_max)
    goal_radius : the run is ``reached`` when the centre comes this close to the goal, m
    record_poses : keep every pose (x, y, theta) in ``extra["poses"]``
    record_scans : keep every scan the planner received in ``extra["scans"]`` ((angles in the robot
        frame, ranges) per step; ``extra["scan_index"]``: the path point of each)
    heading : initial heading (default toward the goal)
    world : a prepared World of ``scene`` (a PreparedScene's; built if not given)
    """
    if lidar is None:
        lspec = DEFAULT_LIDAR
    elif isinstance(lidar, LidarSpec):
        lspec = lidar
    else:
        lspec = LidarSpec(**{**asdict(DEFAULT_LIDAR), **dict(lidar)})
    lspec = dataclasses.replace(lspec, seed=int(seed))
    if not (math.isfinite(dt) and dt > 0):
        raise BugnavError(f"dt must be a positive number of seconds, got {dt}")
    result = simulate(scene, plan, name=spec.name, drive=drive, dt=dt, lidar=lspec, time_limit=time_limit,
                      goal_radius=goal_radius, record_poses=record_poses, record_scans=record_scans,
                      heading=heading, params=params, world=world,
                      retrace=bool(getattr(plan, "retrace_rule", False)))
    result.extra["seed"] = int(seed)
    return result
