"""Speed of a sweep: ``random_convex`` scenes x the 9 point planners through ``run_sweep`` - runs per
second on one core and on two, the time to the first result, and where a run's time goes.

    .venv/bin/python benchmarks/bench_sweep.py                      # 200 scenes, median of 3
    .venv/bin/python benchmarks/bench_sweep.py --compare /work/main/src   # the same, interleaved, for
                                                                   # another checkout's code (before/after)
    .venv/bin/python benchmarks/bench_sweep.py --profile            # cProfile of a -j 1 sweep
    .venv/bin/python benchmarks/bench_sweep.py --phases 30 --compare /work/main/src   # where a run's
                                                                   # CPU time goes, part by part

Every measurement is a fresh process (``PYTHONPATH`` = the code measured), so the sweep pays its
imports and worker start-up as a user's does; each runs a warm-up sweep first (numba's on-disk cache
filled), then the measured ones. Columns:

* runs/s: runs computed / wall time of ``run_sweep`` (suite resolution included), median of the repeats;
* machine: in each round, after the sweeps, ``bench_cores.py``'s pure-Python loop in one process and
  then in two at once - the throughput two processes get from this machine's two cores in the same
  minutes (1.00x-2.00x; a host that runs other guests gives less), and "-j 2 / -j 1 of the machine's"
  the sweep's ratio over that one, round by round (what the sweep loses to its own serial parts and
  bookkeeping, with the machine's own loss divided out);
* after the first result: the ratio of the runs/s from each sweep's first finished run to its end
  (the start-up left out: what a long sweep approaches; the "-j 2 / -j 1" column is the target's);
* runs per CPU s: -j 1, the process's CPU time; -j 2, the CPU time of every process of the sweep (the
  parent, the workers and - where one is used, not on Linux since the workers are forks of the sweep -
  the forkserver, read from ``/proc`` before the workers stop); "if CPU-bound" is 2 x CPU(-j 1) /
  CPU(-j 2), the ratio two idle cores would give if the start-up overlapped the work (an upper bound:
  the kernels' loading before the first fork is serial);
* CPU s: the whole sweep's CPU time, -j 1 / -j 2 (all processes; of it, the -j 2 parent's own);
* first result: from the ``run_sweep`` call to the first finished run (the progress callback; -j 1 also
  in the process's CPU time, which the machine's load does not stretch), and
  ``bugnav bench`` from process start to the first line in the results file (which is written at most
  0.5 s after the run finished);
* per run (-j 1): the planner's own loop (``Result.wall_time``), the scene's ground truth and shortest
  path (``truth_time`` / 9), and the rest (loading, preparation, bounds, records, writing).

The machine is shared: the script prints the load average before and after.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, os.path.dirname(__file__))
from bench_cores import load, together  # noqa: E402
from common import ArgumentParser, positive_int, table  # noqa: E402

HERE = Path(__file__).resolve().parent
SRC = HERE.parent / "src"

CHILD = r"""
import json, os, sys, tempfile, time
t_import = time.perf_counter()
from bugnav.bench.results import read_results
from bugnav.bench.runner import SweepProgress, run_sweep
from bugnav.bench.suites import resolve_suite
from bugnav.bench import pool as _pool
spec, jobs, profile = sys.argv[1], int(sys.argv[2]), sys.argv[3]

def proc_cpu(pid):
    # utime + stime of a process (Linux /proc), seconds; nan where unreadable
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return float("nan")

helpers = {}
_shutdown = _pool.WorkerPool.shutdown
def shutdown(self, graceful=True):  # the workers' and the forkserver's CPU, read before they go
    for pid in self.pids():
        helpers[pid] = proc_cpu(pid)
    try:
        from multiprocessing import forkserver
        fs = forkserver._forkserver._forkserver_pid
        if fs:
            helpers[fs] = proc_cpu(fs)
    except (ImportError, AttributeError):
        pass
    return _shutdown(self, graceful)
_pool.WorkerPool.shutdown = shutdown

class First(SweepProgress):
    def __init__(self):
        self.first = None
        self.first_cpu = None
    def advance(self, name, n=1, cost=None):
        if name == "runs" and self.first is None:
            self.first = time.perf_counter()
            self.first_cpu = time.process_time()

out = os.path.join(tempfile.mkdtemp(), "r.jsonl")
p = First()
prof = None
if profile:
    import cProfile
    prof = cProfile.Profile()
    prof.enable()
c0 = time.process_time()
t0 = time.perf_counter()
st = run_sweep([resolve_suite(spec)], out, planners="point", jobs=jobs, progress=p)
t1 = time.perf_counter()
c1 = time.process_time()
if prof is not None:
    prof.disable()
    import pstats
    ps = pstats.Stats(prof, stream=sys.stderr)
    ps.sort_stats("tottime").print_stats(30)
    ps.sort_stats("cumulative").print_stats(40)
recs = read_results(out).records
truth = {}
for r in recs:
    truth[r["scene"]] = r.get("truth_time") or 0.0
print(json.dumps({"runs": st.computed, "elapsed": t1 - t0, "cpu": c1 - c0, "first": p.first - t0,
                  "first_cpu": p.first_cpu - c0, "helpers_cpu": sum(helpers.values()),
                  "planner": sum(r.get("wall_time") or 0.0 for r in recs), "truth": sum(truth.values()),
                  "scenes": len(truth)}))
"""


PHASES = r"""
import collections, json, sys, time
from bugnav.bench.backend import REAL
from bugnav.bench.results import run_key_from, scene_json
from bugnav.bench.sources import generated_scene
tt = time.thread_time
n_scenes = int(sys.argv[1])
names = REAL.registry().names(robot="point")
for i in range(2):  # warm-up: numba's kernels loaded, caches filled
    p = REAL.prepare(generated_scene("random_convex", 1, 900 + i, {}))
    REAL.reachable(p), REAL.shortest_path(p)
    for n in names:
        REAL.run_point(p, n).to_dict()
acc = collections.defaultdict(float)
runs = 0
t_all = tt()
for i in range(n_scenes):
    t = tt(); sc = generated_scene("random_convex", 1, i, {}); acc["generate"] += tt() - t
    t = tt(); text = scene_json(sc); [run_key_from(text, n, {}) for n in names]; acc["keys"] += tt() - t
    t = tt(); p = REAL.prepare(sc); acc["prepare"] += tt() - t
    t = tt(); REAL.reachable(p); acc["ground truth"] += tt() - t
    t = tt(); REAL.shortest_path(p); acc["shortest path"] += tt() - t
    for n in names:
        t = tt(); r = REAL.run_point(p, n); d = tt() - t
        acc["run"] += d; acc["run: " + n] += d
        t = tt(); r.to_dict(); acc["record"] += tt() - t
        runs += 1
total = tt() - t_all
print(json.dumps({"runs": runs, "total": total, "parts": acc}))
"""


GENERATE = r"""
import json, sys, time
import numpy as np
from bugnav.scenes.generators import GENERATORS
n = int(sys.argv[1])
out = {}
for kind, fn in GENERATORS.items():
    fn(np.random.default_rng([9, 9]))  # warm-up (numba's kernel loaded)
    t = time.thread_time()
    for i in range(n):
        fn(np.random.default_rng([0, i]))
    out[kind] = (time.thread_time() - t) / n
print(json.dumps(out))
"""


def generation(src: Path, n: int) -> dict:
    p = subprocess.run([sys.executable, "-c", GENERATE, str(n)], env=_env(src), capture_output=True, text=True,
                       check=False)
    if p.returncode:
        raise SystemExit(f"generation failed ({src}):\n{p.stderr[-3000:]}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def phases(src: Path, n_scenes: int) -> dict:
    p = subprocess.run([sys.executable, "-c", PHASES, str(n_scenes)], env=_env(src), capture_output=True,
                       text=True, check=False)
    if p.returncode:
        raise SystemExit(f"phases failed ({src}):\n{p.stderr[-3000:]}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def _env(src: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(src)
    return env


def sweep(src: Path, spec: str, jobs: int, profile: bool = False) -> dict:
    p = subprocess.run([sys.executable, "-c", CHILD, spec, str(jobs), "1" if profile else ""], env=_env(src),
                       capture_output=True, text=True, check=False)
    if p.returncode:
        raise SystemExit(f"sweep failed ({src}, -j {jobs}):\n{p.stderr[-3000:]}")
    if profile:
        print(p.stderr)
    return json.loads(p.stdout.strip().splitlines()[-1])


def cli_first_line(src: Path, spec: str, jobs: int) -> float:
    """``bugnav bench`` from process start to the first line in its results file."""
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "r.jsonl"
        code = "import sys; from bugnav.cli.app import main; sys.argv[0] = 'bugnav'; main()"
        t0 = time.perf_counter()
        proc = subprocess.Popen([sys.executable, "-c", code, "bench", spec, "--planners", "point", "--jobs",
                                 str(jobs), "--no-progress", "--out", str(out)], env=_env(src),
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        first = float("nan")
        try:
            while proc.poll() is None:
                if out.exists() and out.stat().st_size > 0:
                    first = time.perf_counter() - t0
                    break
                time.sleep(0.005)
            if first != first and out.exists() and out.stat().st_size > 0:
                first = time.perf_counter() - t0
        finally:
            proc.kill()
            proc.wait()
        return first


def main() -> None:
    ap = ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--count", type=positive_int, default=200, help="random_convex scenes (default 200)")
    ap.add_argument("--repeat", type=positive_int, default=3, help="measured sweeps per configuration (default 3)")
    ap.add_argument("--compare", type=Path, help="another checkout's src/ folder, measured interleaved")
    ap.add_argument("--profile", action="store_true", help="print a cProfile of one -j 1 sweep and stop")
    ap.add_argument("--phases", type=int, metavar="SCENES",
                    help="where a run's CPU time goes (thread_time per part, per run) over SCENES scenes, "
                         "for this code and --compare, then stop")
    ap.add_argument("--generators", type=int, metavar="SCENES",
                    help="ms of CPU per scene of every generator (SCENES each), for this code and --compare, "
                         "then stop")
    a = ap.parse_args()
    spec = f"gen:random_convex:seed=1:count={a.count}"
    codes = [("this", SRC)] + ([("compare", a.compare.resolve())] if a.compare else [])
    if a.profile:
        sweep(SRC, f"gen:random_convex:seed=1:count={min(a.count, 60)}", 1, profile=True)
        return
    if a.generators:
        print(f"load average before: {load()}  ({os.cpu_count()} cores)")
        got = {name: [] for name, _ in codes}
        for _ in range(a.repeat):
            for name, src in codes:
                got[name].append(generation(src, a.generators))
        kinds = list(got[codes[0][0]][0])

        def med(name: str, k: str) -> float:
            return statistics.median(g[k] for g in got[name])

        rows = [[k] + [f"{med(n, k) * 1e3:.1f}" for n, _ in codes]
                + ([f"{med(codes[1][0], k) / med(codes[0][0], k):.1f}x"] if len(codes) > 1 else []) for k in kinds]
        print(f"\nms of thread CPU time per scene (seed 0, {a.generators} scenes each), median of {a.repeat}")
        print(table(["generator"] + [n for n, _ in codes] + (["speed-up"] if len(codes) > 1 else []), rows))
        print(f"\nload average after: {load()}")
        return
    if a.phases:
        print(f"load average before: {load()}  ({os.cpu_count()} cores)")
        got = {name: [] for name, _ in codes}
        for _ in range(a.repeat):
            for name, src in codes:  # interleaved
                got[name].append(phases(src, a.phases))
        keys = sorted({k for g in got.values() for x in g for k in x["parts"]},
                      key=lambda k: (k.startswith("run: "), -statistics.median(
                          x["parts"].get(k, 0.0) / x["runs"] for x in got[codes[0][0]])))
        rows = [[k] + [f"{statistics.median(x['parts'].get(k, 0.0) / x['runs'] for x in got[n]) * 1e3:.3f}"
                       for n, _ in codes] for k in keys]
        rows.append(["total (CPU, ms per run)"]
                    + [f"{statistics.median(x['total'] / x['runs'] for x in got[n]) * 1e3:.3f}" for n, _ in codes])
        rows.append(["runs per CPU second"] + [f"{statistics.median(x['runs'] / x['total'] for x in got[n]):.0f}"
                                               for n, _ in codes])
        print(f"\nrandom_convex seed 1, {a.phases} scenes x 9 point planners: ms of thread CPU time per run "
              f"(a scene's parts / 9), median of {a.repeat}, interleaved")
        print(table(["part"] + [n for n, _ in codes], rows))
        print(f"\nload average after: {load()}")
        return
    print(f"load average before: {load()}  ({os.cpu_count()} cores)")
    for _name, src in codes:  # warm-up: numba's cache, the OS's file cache
        sweep(src, "gen:random_convex:seed=1:count=3", 1)
        sweep(src, "gen:random_convex:seed=1:count=3", 2)
    got: dict[tuple[str, int], list[dict]] = {}
    firsts: dict[tuple[str, int], list[float]] = {}
    machine: list[float] = []  # two CPU loops' throughput over one loop's, one per round
    for _ in range(a.repeat):
        for name, src in codes:  # interleaved
            for jobs in (1, 2):
                got.setdefault((name, jobs), []).append(sweep(src, spec, jobs))
                firsts.setdefault((name, jobs), []).append(cli_first_line(src, spec, jobs))
        w1, _cpu = together(1, 1e7)
        w2, _cpu = together(2, 1e7)
        machine.append(2 * w1 / w2)
    rows = []
    for name, _src in codes:
        r1 = [g["runs"] / g["elapsed"] for g in got[(name, 1)]]
        r2 = [g["runs"] / g["elapsed"] for g in got[(name, 2)]]
        cpu1 = [g["runs"] / g["cpu"] for g in got[(name, 1)]]
        ratio = statistics.median(b / a_ for a_, b in zip(r1, r2, strict=True))
        of_machine = statistics.median(b / a_ / m for a_, b, m in zip(r1, r2, machine, strict=True))
        # from each sweep's first result to its end: the pool's throughput without the start-up
        s1 = [(g["runs"] - 1) / (g["elapsed"] - g["first"]) for g in got[(name, 1)]]
        s2 = [(g["runs"] - 1) / (g["elapsed"] - g["first"]) for g in got[(name, 2)]]
        steady = statistics.median(b / a_ for a_, b in zip(s1, s2, strict=True))
        g1 = got[(name, 1)]
        runs = g1[0]["runs"]
        def per(key: str, g1: list[dict] = g1, runs: int = runs) -> float:
            return statistics.median(g[key] for g in g1) / runs * 1e3

        total = statistics.median(g["elapsed"] for g in g1) / runs * 1e3
        g2 = got[(name, 2)]
        cpu2 = [g["cpu"] + g["helpers_cpu"] for g in g2]  # parent + workers + forkserver
        bound = statistics.median(2 * g["cpu"] / c for g, c in zip(g1, cpu2, strict=True))
        rows.append([name, runs, f"{statistics.median(r1):.0f} ({min(r1):.0f}-{max(r1):.0f})",
                     f"{statistics.median(cpu1):.0f}",
                     f"{statistics.median(r2):.0f} ({min(r2):.0f}-{max(r2):.0f})", f"{ratio:.2f}x",
                     f"{statistics.median(machine):.2f}x ({min(machine):.2f}-{max(machine):.2f})",
                     f"{of_machine:.0%}", f"{steady:.2f}x",
                     f"{statistics.median(runs / c for c in cpu2):.0f}", f"{bound:.2f}x",
                     f"{statistics.median(g['cpu'] for g in g1):.2f} / {statistics.median(cpu2):.2f} "
                     f"({statistics.median(g['cpu'] for g in g2):.2f})",
                     f"{statistics.median(g['first'] for g in g1):.2f} / "
                     f"{statistics.median(g['first_cpu'] for g in g1):.2f} / "
                     f"{statistics.median(g['first'] for g in g2):.2f} s",
                     f"{statistics.median(firsts[(name, 1)]):.2f} / {statistics.median(firsts[(name, 2)]):.2f} s",
                     f"{total:.2f} = {per('planner'):.2f} + {per('truth'):.2f} + "
                     f"{total - per('planner') - per('truth'):.2f}"])
    print(f"\n{spec} x 9 point planners; median (min-max) of {a.repeat} sweeps per column, interleaved")
    print(table(["code", "runs", "-j 1 runs/s", "-j 1 runs per CPU s", "-j 2 runs/s", "-j 2 / -j 1",
                 "machine: 2 CPU loops / 1", "-j 2 / -j 1 of the machine's", "-j 2 / -j 1 after the first result",
                 "-j 2 runs per CPU s (all processes)", "-j 2 / -j 1 if CPU-bound", "CPU s -j 1 / -j 2 (parent)",
                 "first result -j 1 wall / CPU / -j 2 wall (API)", "first line (bugnav bench)",
                 "ms per run -j 1 = planner + truth + rest"], rows))
    print(f"\nload average after: {load()}")


if __name__ == "__main__":
    main()
