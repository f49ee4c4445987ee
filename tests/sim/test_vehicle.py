"""bugnav.sim.vehicle: the vehicle's run loop: limits, collisions, stalls, time limits, seeds."""

from __future__ import annotations

import math

import pytest

import bugnav
from bugnav.sim.run import run
from bugnav.sim.vehicle import simulate
from tests.hand_scenes import box_scene
from tests.scripted_planners import Scripted


def test_run_loop_enforces_the_limits():
    plan = Scripted(10.0, 10.0)  # far above the limits
    r = simulate(bugnav.Scene((0, 0), (50, 0), []), plan, name="scripted", time_limit=2.0, stall_time=100)
    steps = [math.dist(a, b) for a, b in zip(r.path, r.path[1:], strict=False)]
    assert max(steps) <= 0.75 * 0.1 + 1e-12
    assert r.extra["final_pose"][2] == pytest.approx(math.atan2(0, 50) + 1.5 * r.extra["sim_time"], abs=1e-9)
    assert r.outcome == "timeout" and r.extra["sim_time"] == pytest.approx(2.0, abs=1e-9)


def test_collision_ends_the_run_with_the_contact_point():
    scene = bugnav.Scene((0, 0), (6, 0), [[(2, -1), (3, -1), (3, 1), (2, 1)]], name="wall")
    r = simulate(scene, Scripted(0.75, 0.0), name="scripted")
    assert r.outcome == "collided"
    assert r.extra["contact"] == pytest.approx([2.0, 0.0], abs=1e-9)
    assert r.path[-1] == pytest.approx((1.75, 0.0), abs=1e-9)
    assert r.path_length == pytest.approx(1.75, abs=1e-9)
    assert [e.kind for e in r.events] == ["collision"]


def test_start_overlapping_an_obstacle_is_a_collision():
    scene = bugnav.Scene((1.9, 0), (6, 0), [[(2, -1), (3, -1), (3, 1), (2, 1)]])
    r = simulate(scene, Scripted(0.0, 0.0), name="scripted")
    assert r.outcome == "collided" and r.extra["contact"] == pytest.approx([2.0, 0.0])


def test_path_length_is_the_distance_travelled():
    r = run(box_scene(), planner="mbug")
    chords = sum(math.dist(a, b) for a, b in zip(r.path, r.path[1:], strict=False))
    assert chords <= r.path_length <= chords * (1 + 1e-3)


def test_no_run_hangs_and_stalls_fail():
    # a planner that never moves is stopped by the stall rule; a circling one by the time limit
    r = simulate(box_scene(), Scripted(0.0, 0.0), name="scripted", stall_time=2.0)
    assert r.outcome == "failed" and r.reason.startswith("stalled")
    assert r.extra["sim_time"] == pytest.approx(2.0)
    r = simulate(box_scene(), Scripted(0.3, 1.0), name="scripted", time_limit=5.0)
    assert r.outcome == "timeout" and r.extra["sim_time"] == pytest.approx(5.0, abs=1e-9)


def test_determinism_per_seed():
    a = run("mbug_env4", planner="mbug", seed=3)
    b = run("mbug_env4", planner="mbug", seed=3)
    c = run("mbug_env4", planner="mbug", seed=4)
    assert a.path == b.path and a.events == b.events and a.path_length == b.path_length
    assert c.path != a.path  # the noise differs
    assert a.to_dict()["extra"]["seed"] == 3
# ------------------------------------------------------------------------------ runs end honestly


def _lap_poses(n_laps: float, steps_per_lap: int, radius: float = 1.0, grow: float = 0.0):
    import math

    out = []
    for k in range(int(n_laps * steps_per_lap) + 1):
        a = 2 * math.pi * k / steps_per_lap
        r = radius + grow * k / steps_per_lap
        out.append((r * math.cos(a), r * math.sin(a), a + math.pi / 2))
    return out


def _watch(poses, dt=0.1):
    import math

    from bugnav.sim.vehicle import LoopWatch

    w = LoopWatch(dt)
    travelled = 0.0
    for i, p in enumerate(poses):
        if i:
            travelled += math.hypot(p[0] - poses[i - 1][0], p[1] - poses[i - 1][1])
        period = w.update(p, travelled)
        if period:
            return i, period
    return None


def _to_and_fro(turns, goal=(5.0, 0.0), v=0.075, approach=0.0):
    """A robot going up and down the line x = 0 (0.075 m per 0.1 s step), turning at y = +-t for each
    t of ``turns``; with ``approach``, each pass runs that much nearer the goal (x grows)."""
    out, x = [], 0.0
    y, up = 0.0, True
    for t in turns:
        target = t if up else -t
        while (y < target) if up else (y > target):
            y += v if up else -v
            out.append((x, y, math.pi / 2 if up else -math.pi / 2))
        up = not up
        x += approach
    return out


def _retrace(poses, goal=(5.0, 0.0), dt=0.1):
    from bugnav.sim.vehicle import LoopWatch, RetraceWatch

    w = LoopWatch(dt)
    r = RetraceWatch(w)
    travelled = 0.0
    for i, p in enumerate(poses):
        if i:
            travelled += math.hypot(p[0] - poses[i - 1][0], p[1] - poses[i - 1][1])
        lap = w.update(p, travelled)
        period = r.update(math.hypot(p[0] - goal[0], p[1] - goal[1]))
        if lap or period:
            return i, lap, period
    return None


def test_to_and_fro_turning_at_other_places_ends_as_a_loop_within_two_periods():
    """VFH in a slot of concave_pocket, VFH* along u_trap's base: to and fro along one line, turning at
    a different place each time (2.5 + 0.37 k mod 1 m), so no two laps agree and the loop watch never
    fires; the retrace rule ends it once a whole period was driven over earlier poses in the same
    direction, no closer to T - within two periods of the first pass over old ground."""
    turns = [2.5 + (0.37 * k) % 1.0 for k in range(40)]
    poses = _to_and_fro(turns)
    assert _watch(poses) is None  # the loop watch alone: to the time limit
    got = _retrace(poses)
    assert got is not None
    i, lap, period = got
    assert lap == 0 and period > 0
    first_repeat = round((turns[0] + turns[0] + turns[1]) / 0.075)  # the second pass up begins
    assert first_repeat < i <= first_repeat + 2 * period
    assert abs(period - round((turns[1] + turns[2] + turns[2] + turns[3]) / 0.075)) <= 0.2 * period


def test_to_and_fro_that_gets_closer_to_t_or_goes_once_is_no_retrace():
    turns = [2.5 + (0.37 * k) % 1.0 for k in range(40)]
    assert _retrace(_to_and_fro(turns, approach=0.1)) is None  # 0.1 m nearer T each pass: progress
    assert _retrace(_to_and_fro([3.0, 3.0])) is None  # up and down once: out and back, no repeat
    assert _retrace(_lap_poses(5, 80, grow=0.5)) is None


def test_the_retrace_rule_ends_the_heuristic_planners_timeouts_of_the_survey():
    """VFH in concave_pocket ran to the time limit on LIDAR seed 4 (145 m, 332 s), to and fro in the
    slot between the blocks; it now ends ``failed`` ("loop") there, long before the limit. Only the
    planners that declare ``retrace_rule`` get the rule: VFH, VFH+, VFH*."""
    r = bugnav.run("concave_pocket", "vfh", seed=4)
    assert r.outcome == "failed" and r.reason.startswith("loop: drove only over its own earlier poses")
    assert r.extra["sim_time"] < 0.5 * r.extra["time_limit"]
    with_rule = {s.name for s in bugnav.planners() if s.robot == "vehicle"
                 and getattr(s.factory(), "retrace_rule", False)}
    assert with_rule == {"vfh", "vfh+", "vfhstar"}


def test_a_circle_driven_round_ends_as_a_loop_within_two_periods():
    lap = 80  # 8 s per lap at dt = 0.1
    got = _watch(_lap_poses(5, lap))
    assert got is not None
    i, period = got
    assert abs(period - lap) <= 1 and i <= 2 * lap + 1


def test_a_spiral_making_progress_and_a_creeping_robot_are_not_loops():
    assert _watch(_lap_poses(5, 80, grow=0.5)) is None  # each lap 0.5 m wider: progress
    assert _watch([(0.001 * k, 0.0, 0.0) for k in range(2000)]) is None  # 2 m in 200 s: the stall rule's


def test_an_out_and_back_corridor_is_not_a_loop():
    import math

    out = [(0.05 * k, 0.0, 0.0) for k in range(100)] + [(5 - 0.05 * k, 0.0, math.pi) for k in range(100)]
    assert _watch(out) is None


def test_vfh_circling_in_environment_2_ends_failed_loop_not_at_the_time_limit():
    r = bugnav.run("mbug_env2", "vfh", seed=0)
    assert r.outcome == "failed" and r.reason.startswith("loop")
    loop = [e for e in r.events if e.kind == "loop"]
    assert len(loop) == 1 and r.extra["sim_time"] < 60.0 < r.extra["time_limit"]


def test_no_vehicle_planner_runs_to_the_time_limit_on_the_builtin_scenes():
    """Every timeout of a heuristic planner was a loop; the last one, DistBug (right) in the spiral,
    made progress every lap (its hit points moved 0.4 m toward T each time, 75 m apart) and now
    reverses at its first hit point as the point DistBug does, and reaches T. (The golden runs are
    rerun bit for bit by test_golden.py; the seeds 0-4 survey is in docs/vehicle.md.)"""
    import json
    from pathlib import Path

    runs = json.loads((Path(__file__).resolve().parents[1] / "golden" / "runs.json").read_text())
    heuristic = {s.name for s in bugnav.planners() if s.robot == "vehicle" and not s.complete}
    timeouts = [(e["scene"], e["planner"]) for e in runs if e["outcome"] == "timeout"]
    assert heuristic and not [t for t in timeouts if t[1] in heuristic]
    assert timeouts == []


def test_mbug_in_the_spiral_ends_as_a_loop_not_at_the_time_limit():
    """M-Bug creeps round the spiral's corridors (hit and leave points 0.15-0.3 m apart) and came back
    to its second hit point, from the same place and on the same side, 280 m later: its decisions
    repeat. It used to run to the time limit (726 m, 1014 s); it now ends ``failed`` ("loop") when the
    decision repeats - one period after the loop began, well within two."""
    for seed in (0, 1):
        r = bugnav.run("spiral", "mbug", seed=seed)
        assert r.outcome == "failed" and r.reason.startswith("loop: hit point"), (seed, r.reason)
        (loop,) = [e for e in r.events if e.kind == "loop"]
        assert loop.path_index == len(r.path) - 1
        assert r.extra["sim_time"] < 0.6 * r.extra["time_limit"]
