"""What this machine's cores give at all: the same pure-Python CPU-bound loop in one process, then in
two (or ``--procs N``) processes at once - the ceiling a ``-j 2`` sweep is judged against.

    .venv/bin/python benchmarks/bench_cores.py                 # 2 processes, 5 rounds
    .venv/bin/python benchmarks/bench_cores.py --procs 2 --work 2e7 --repeat 7
    .venv/bin/python benchmarks/bench_cores.py --memory 20     # a working set beyond each core's L2

Each round runs one process alone, then N processes together (interleaved rounds, so a change in the
machine's load hits both). Every process is started first and the work begins only when all of them
are ready (a barrier on a pipe), so interpreter start-up is not timed. Columns: the wall time of the
work, alone and together; the throughput ratio N x alone / together (N.00x = N perfect cores); each
process's CPU time, which the load does not stretch (more CPU per process together than alone means
the cores slow each other: shared caches, or hyperthreads of one host core); and the ratio that
gives on otherwise idle cores, N x CPU alone / CPU together. The machine is shared: the script prints
the load average before and after; read the ratio against it.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(__file__))
from common import ArgumentParser, nonneg_float, positive_float, positive_int, table  # noqa: E402

CHILD = r"""
import random, sys, time
n, mb = int(float(sys.argv[1])), float(sys.argv[2])
data = list(range(int(mb * 1e6 / 36))) if mb else []  # about 36 bytes per int and its list slot
random.Random(0).shuffle(data)  # the walk below jumps about memory
sys.stdout.write("ready\n"); sys.stdout.flush()
sys.stdin.readline()  # the barrier: every process is up
c0 = time.process_time(); t0 = time.perf_counter()
x = 0
if data:
    m = len(data)
    for i in range(n):
        x = data[(x + i) % m]
else:
    for i in range(n):
        x = (x * 31 + i) & 0xFFFFFFFF
t1 = time.perf_counter(); c1 = time.process_time()
print(t0, t1, c1 - c0, x)
"""


def together(n_procs: int, work: float, mb: float = 0.0) -> tuple[float, list[float]]:
    """Run ``n_procs`` copies of the loop at once: (wall from the first start to the last end, CPUs)."""
    procs = [subprocess.Popen([sys.executable, "-c", CHILD, str(work), str(mb)], stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, text=True) for _ in range(n_procs)]
    for p in procs:
        assert p.stdout is not None and p.stdout.readline().strip() == "ready"
    for p in procs:
        assert p.stdin is not None
        p.stdin.write("go\n")
        p.stdin.flush()
    outs = [p.communicate()[0].split() for p in procs]
    starts = [float(o[0]) for o in outs]
    ends = [float(o[1]) for o in outs]
    return max(ends) - min(starts), [float(o[2]) for o in outs]


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def main() -> None:
    ap = ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--procs", type=positive_int, default=2, help="processes run together (default 2)")
    ap.add_argument("--work", type=positive_float, default=1e7, help="loop iterations per process (default 1e7)")
    ap.add_argument("--repeat", type=positive_int, default=5, help="rounds (default 5)")
    ap.add_argument("--memory", type=nonneg_float, default=0.0, metavar="MB",
                    help="instead of a register-bound loop, a random walk over a list of about MB megabytes "
                         "per process (beyond the 1 MB L2 of each core, within the shared L3 at 20)")
    a = ap.parse_args()
    print(f"load average before: {load()}  ({os.cpu_count()} cores)")
    alone, tog, ratios, cpu1, cpun = [], [], [], [], []
    for _ in range(a.repeat):
        w1, c1 = together(1, a.work, a.memory)
        wn, cn = together(a.procs, a.work, a.memory)
        alone.append(w1)
        tog.append(wn)
        ratios.append(a.procs * w1 / wn)
        cpu1 += c1
        cpun += cn
    rows = [[f"1 process, then {a.procs} together",
             f"{statistics.median(alone):.3f} ({min(alone):.3f}-{max(alone):.3f})",
             f"{statistics.median(tog):.3f} ({min(tog):.3f}-{max(tog):.3f})",
             f"{statistics.median(ratios):.2f}x ({min(ratios):.2f}-{max(ratios):.2f})",
             f"{statistics.median(cpu1):.3f} / {statistics.median(cpun):.3f}",
             f"{a.procs * statistics.median(cpu1) / statistics.median(cpun):.2f}x"]]
    what = f"a random walk over {a.memory:g} MB" if a.memory else "a register-bound loop"
    print(f"\n{a.work:.0e} iterations of pure Python ({what}) per process; median (min-max) of {a.repeat} rounds")
    print(table(["", "wall alone s", f"wall {a.procs} together s", "throughput ratio",
                 "CPU s per process alone / together", "ratio if CPU-bound"], rows))
    print(f"\nload average after: {load()}")


if __name__ == "__main__":
    main()
