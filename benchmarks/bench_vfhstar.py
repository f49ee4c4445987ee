"""VFH* against VFH+: CPU time per run and per control step, measured in the same process, interleaved.

On scenes both reach the goal in (the box, environments 4 and 5, seed 0) each planner runs ``--repeat``
times, VFH+ and VFH* alternately; the table shows the median CPU time (``time.process_time``: the
machine is shared, wall time is noisier) per run and per step, and their ratio. Warm: the numba
kernels are compiled (or loaded from numba's cache) by a run before the measured ones. Cold: one run in
a fresh process with an empty numba cache directory, so that it compiles everything it calls.

    .venv/bin/python benchmarks/bench_vfhstar.py [--repeat 5] [--no-cold]
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time

from bugnav.sim.run import run
from bugnav.world.scene import Scene

sys.path.insert(0, os.path.dirname(__file__))

from common import ArgumentParser, positive_int  # noqa: E402

SCENES = {"box": Scene((0, 0), (6, 0), [[(2.5, -1), (3.5, -1), (3.5, 1), (2.5, 1)]], name="box"),
          "mbug_env4": "mbug_env4", "mbug_env5": "mbug_env5"}
PLANNERS = ("vfh+", "vfhstar")


def cold(planner: str) -> tuple[float, float]:
    """(CPU s, wall s) of ``import bugnav; one run on the box`` in a fresh process with no numba cache."""
    code = ("import time; t=time.process_time(); w=time.perf_counter(); import bugnav; "
            "from bugnav.world.scene import Scene; "
            "bugnav.run(Scene((0, 0), (6, 0), [[(2.5, -1), (3.5, -1), (3.5, 1), (2.5, 1)]]), "
            f"{planner!r}); print(time.process_time()-t, time.perf_counter()-w)")
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "NUMBA_CACHE_DIR": tmp}
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    cpu, wall = map(float, out.stdout.split())
    return cpu, wall


def main(argv: list[str] | None = None) -> int:
    ap = ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=positive_int, default=5)
    ap.add_argument("--no-cold", action="store_true")
    args = ap.parse_args(argv)
    print(f"{'scene':10s} {'planner':8s} {'outcome':8s} {'steps':>6s} {'CPU s/run':>10s} {'ms/step':>8s}"
          f" {'x VFH+':>7s}")
    for name, scene in SCENES.items():
        for p in PLANNERS:  # warm-up: compile or load the kernels
            run(scene, planner=p, seed=0)
        times: dict[str, list[float]] = {p: [] for p in PLANNERS}
        steps: dict[str, int] = {}
        outcome: dict[str, str] = {}
        for _ in range(args.repeat):
            for p in PLANNERS:
                t0 = time.process_time()
                r = run(scene, planner=p, seed=0)
                times[p].append(time.process_time() - t0)
                steps[p], outcome[p] = r.extra["steps"], r.outcome
        base = statistics.median(times["vfh+"])
        for p in PLANNERS:
            med = statistics.median(times[p])
            print(f"{name:10s} {p:8s} {outcome[p]:8s} {steps[p]:6d} {med:10.3f} {1e3 * med / steps[p]:8.2f}"
                  f" {med / base:7.1f}")
    if not args.no_cold:
        for p in PLANNERS:
            cpu, wall = cold(p)
            print(f"cold (import + first run on the box, empty numba cache): {p:8s} CPU {cpu:6.1f} s, "
                  f"wall {wall:6.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
