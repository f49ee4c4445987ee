"""Cold start: what a fresh process pays before and during its first run, and what a second run in the
same process costs (warm). Each figure is the median over fresh processes.

    .venv/bin/python benchmarks/bench_cold.py               # numba's cache as installed (make install warms it)
    .venv/bin/python benchmarks/bench_cold.py --compile     # also: every kernel compiled into an empty cache

Columns: ``first run()`` is the whole first call in the process (scene preparation, loading numba's
kernels from its cache, the planner); ``wall_time`` is that Result's planner loop (numba's time is never
in it); ``compile_time`` is Result.extra["compile_time"] (numba compiling or loading kernels during
the run); ``second run()`` is the same call again in the same process (warm).
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))

from common import ArgumentParser, positive_int, table  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))

CHILD = r"""
import json, sys, time
t0 = time.perf_counter()
import bugnav
t_import = time.perf_counter() - t0
sys.path.insert(0, {here!r})
from common import rectangle_field
scene = {scene}
t0 = time.perf_counter(); r = bugnav.run(scene, {planner!r}); first = time.perf_counter() - t0
t0 = time.perf_counter(); r2 = bugnav.run(scene, {planner!r}); second = time.perf_counter() - t0
print(json.dumps(dict(t_import=t_import, first=first, wall=r.wall_time, compile=r.extra.get("compile_time", 0.0),
                      second=second, wall2=r2.wall_time, outcome=r.outcome)))
"""

CASES = [
    ("bug2, built-in 'block' (5 edges: no kernel)", "'block'", "bug2"),
    ("bug2, 300 rectangles (1200 edges: compiled contact scans)", "rectangle_field(300)", "bug2"),
    ("tangentbug, built-in 'block' (ray casts)", "'block'", "tangentbug"),
    ("vfh, built-in 'block' (the LIDAR vehicle)", "'block'", "vfh"),
]


def child(scene: str, planner: str, env=None) -> dict:
    code = CHILD.format(here=HERE, scene=scene, planner=planner)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--processes", type=positive_int, default=3, help="fresh processes per case (median reported)")
    ap.add_argument("--compile", action="store_true", help="also compile every kernel into an empty cache")
    args = ap.parse_args()
    rows = []
    for label, scene, planner in CASES:
        runs = [child(scene, planner) for _ in range(args.processes)]
        med = {k: statistics.median(r[k] for r in runs) for k in ("t_import", "first", "wall", "compile", "second",
                                                                   "wall2")}
        rows.append([label, runs[0]["outcome"], f"{med['t_import']:.2f}", f"{med['first'] * 1e3:.0f}",
                     f"{med['wall'] * 1e3:.2f}", f"{med['compile'] * 1e3:.0f}", f"{med['second'] * 1e3:.2f}",
                     f"{med['wall2'] * 1e3:.2f}"])
    print(f"Fresh processes (median of {args.processes}), numba's cache warm:")
    print(table(["case", "outcome", "import bugnav s", "first run() ms", "its wall_time ms", "its compile_time ms",
                 "second run() ms", "its wall_time ms"], rows))
    if args.compile:
        with tempfile.TemporaryDirectory() as tmp:
            env = {**os.environ, "NUMBA_CACHE_DIR": tmp}
            t0 = time.perf_counter()
            p = subprocess.run([sys.executable, "-m", "bugnav.sim.warm"], capture_output=True, text=True, env=env,
                               check=True)
            t_compile = time.perf_counter() - t0
            after = child(CASES[1][1], CASES[1][2], env)
        print(f"\nEvery kernel compiled into an empty cache (python -m bugnav.sim.warm): {t_compile:.1f} s")
        print("  its output: " + " | ".join(line for line in p.stderr.strip().splitlines()))
        print(f"  then a fresh process, bug2 on 300 rectangles: first run() {after['first'] * 1e3:.0f} ms "
              f"(wall_time {after['wall'] * 1e3:.2f} ms, compile_time {after['compile'] * 1e3:.0f} ms)")


if __name__ == "__main__":
    main()
