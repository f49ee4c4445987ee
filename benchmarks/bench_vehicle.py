"""Vehicle control steps per second: the differential-drive robot with a 360-beam LIDAR.

Scene: a 20 x 20 m room (the border: 8 edges) with 31 discs (32-gons, radius 0.35 m) on a jittered
6 x 6 grid - exactly 1000 edges. Start (1, 1), goal (19, 19). Each planner drives the vehicle from the
start until it stops (reached, or the 60 s simulated-time limit) and the loop's wall time is divided
by the number of control steps: a step is one LIDAR scan (360 beams, 8 m, noisy), one planner
decision, one exact swept-disk collision check against the 1000 edges and one exact motion update.
The table shows the median (and min / max) over ``--repeat`` runs of each planner; a warm-up run
compiles the numba kernels first. A second table breaks a step into its parts (median time per call).

    .venv/bin/python benchmarks/bench_vehicle.py [--repeat 5]
"""

from __future__ import annotations

import math
import os
import statistics
import sys
import time

import numpy as np

from bugnav.planners.registry import VEHICLE, default_registry
from bugnav.robots.vehicle.collision import Footprint
from bugnav.robots.vehicle.kinematics import DiffDrive
from bugnav.sensing.lidar import Lidar
from bugnav.sensing.observation import SensorData
from bugnav.sim.run import run
from bugnav.sim.vehicle import DEFAULT_LIDAR
from bugnav.world.scene import Obstacle, Scene
from bugnav.world.world import World

sys.path.insert(0, os.path.dirname(__file__))

from common import ArgumentParser, positive_int  # noqa: E402

TARGET = 2000.0  # control steps per second (issue 4, section 5)


def thousand_edge_scene() -> Scene:
    rng = np.random.default_rng(7)
    border = Obstacle.of([(-0.5, -0.5), (20.5, -0.5), (20.5, 20.5), (-0.5, 20.5)],
                         [[(0, 0), (20, 0), (20, 20), (0, 20)]])
    discs = []
    for i in range(6):
        for j in range(6):
            if len(discs) == 31:
                break
            if (i, j) in ((0, 0), (5, 5), (2, 3), (3, 2), (4, 4)):
                continue  # keep the start, the goal and a few passages open
            cx = 2.5 + 3.0 * i + rng.uniform(-0.6, 0.6)
            cy = 2.5 + 3.0 * j + rng.uniform(-0.6, 0.6)
            discs.append(Obstacle.circle((cx, cy), 0.35, 32))
    while len(discs) < 31:  # (not reached with this grid; keeps the count exact if edited)
        discs.append(Obstacle.circle((10.0 + len(discs), 10.0), 0.1, 32))
    sc = Scene(start=(1.0, 1.0), goal=(19.0, 19.0), obstacles=[border, *discs], name="bench-1000-edges")
    assert len(World(sc).edges) == 1000
    return sc


def _median_time(fn, n: int) -> float:
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def main() -> None:
    ap = ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=positive_int, default=5)
    args = ap.parse_args()
    sc = thousand_edge_scene()
    world = World(sc)
    names = default_registry().names(VEHICLE)
    print(f"scene: {sc.name}, {len(world.edges)} edges; LIDAR {DEFAULT_LIDAR.beams} beams, "
          f"{DEFAULT_LIDAR.max_range:g} m; dt 0.1 s; {args.repeat} runs per planner (median)")
    print()
    print(f"{'planner':20s} {'outcome':9s} {'steps':>6s} {'path m':>7s} {'steps/s':>8s} {'min':>7s} "
          f"{'max':>7s}  >= {TARGET:.0f}")
    for name in names:
        run(sc, planner=name, time_limit=60.0)  # warm-up (numba compilation, caches)
        rates, last = [], None
        for _ in range(args.repeat):
            r = run(sc, planner=name, time_limit=60.0)
            rates.append(r.extra["steps"] / r.wall_time)
            last = r
        med = statistics.median(rates)
        ok = "yes" if med >= TARGET else "NO"
        print(f"{name:20s} {last.outcome:9s} {last.extra['steps']:6d} {last.path_length:7.2f} {med:8.0f} "
              f"{min(rates):7.0f} {max(rates):7.0f}  {ok}")

    # the parts of one step, at a pose in the middle of the field
    print()
    lidar = Lidar(world, DEFAULT_LIDAR)
    drive = DiffDrive()
    foot = Footprint(world.edges, drive.radius, world.tol.length)
    pose = (7.0, 8.5, 0.6)
    n = 2000
    t_scan = _median_time(lambda: lidar.scan(pose), n)
    rd = lidar.scan(pose)
    t_obs = _median_time(lambda: SensorData.make(0.0, pose, (0.5, 0.1), DEFAULT_LIDAR.beam_angles,
                                                 rd.distances, 8.0, True, sc.goal), n)
    t_col = _median_time(lambda: foot.first_contact(pose, 0.75, 0.5, 0.1), n)
    print(f"{'part of a step':34s} {'median us':>10s}")
    print(f"{'LIDAR scan (360 beams, 1000 edges)':34s} {t_scan * 1e6:10.1f}")
    print(f"{'sensor data for the planner':34s} {t_obs * 1e6:10.1f}")
    print(f"{'swept-disk collision check':34s} {t_col * 1e6:10.1f}")
    obs = SensorData.make(0.0, pose, (0.5, 0.1), DEFAULT_LIDAR.beam_angles, rd.distances, 8.0, True, sc.goal)
    reg = default_registry()
    from bugnav.planners.vehicle.planner import VehicleInfo

    for name in names:
        spec = reg.get(name)
        plan = spec.build()
        plan.reset(VehicleInfo())
        plan.step(obs)
        t = _median_time(lambda plan=plan: plan.step(obs), n // 4)
        print(f"{'planner step: ' + name:34s} {t * 1e6:10.1f}")
    assert math.isfinite(t_scan)


if __name__ == "__main__":
    main()
