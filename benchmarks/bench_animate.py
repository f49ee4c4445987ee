"""Memory and time of ``bugnav.viz.animate.animate``: a short and a long animation, GIF and MP4.

The run is synthetic and fixed: a vehicle crossing the built-in ``cluttered`` scene for 600 simulated
seconds (6001 samples at dt 0.1) with a 360-beam scan drawn in every frame, H_i and L_i on the way,
640 x 480 pixels. ``--max-frames`` picks the short and the long animation from it (default 60 and 600
frames). Each measurement runs in a fresh Python process, so that its peak resident set size
(``resource.getrusage(RUSAGE_SELF).ru_maxrss``) is its own:

* ``base RSS``: the process after the imports, the Result and one warm-up animation of 2 frames (the
  matplotlib, numba and ffmpeg set-up every animation pays once);
* ``peak RSS``: the process's peak after the measured animation; ``growth`` = peak - base;
* ``traced peak``: the peak of Python and numpy allocations during the animation (``tracemalloc``,
  a second, separate run: tracing slows rendering down, so its time is not reported);
* ``time``: the median wall time of ``--repeat`` untraced runs, and per frame.

``--before REV`` measures the animate module of a git revision too, in the same run, interleaved
(``git show REV:src/bugnav/viz/animate.py`` loaded as a module; it must accept ``frames=``), e.g. the
commit before the streaming writer: ``--before a01a989``.

    .venv/bin/python benchmarks/bench_animate.py [--max-frames 60 600] [--repeat 1] [--before REV]
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))

from common import ArgumentParser, positive_int  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

CHILD = r'''
import importlib.util, json, math, os, resource, sys, time, tracemalloc
import numpy as np
from bugnav.scenes.library import load_builtin
from bugnav.sim.result import Result

module_path, out, frames, traced = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4] == "1"
if module_path == "-":
    from bugnav.viz import animate as A
else:
    spec = importlib.util.spec_from_file_location("animate_before", module_path)
    A = importlib.util.module_from_spec(spec)
    sys.modules["animate_before"] = A
    spec.loader.exec_module(A)

def rss_kb():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") // 1024

scene = load_builtin("cluttered")
n = 6001
(sx, sy), (gx, gy) = scene.start, scene.goal
path = [(sx + (gx - sx) * k / (n - 1), sy + (gy - sy) * k / (n - 1)) for k in range(n)]
beams = np.linspace(-math.pi, math.pi, 360, endpoint=False)
scan = (beams, np.full(360, 3.0))
r = Result("mbug", scene.name, "reached", path, scene.D, [path[2000]], [path[4000]], scene.D, None, scene.D,
           0.0, extra={"robot": "vehicle", "dt": 0.1, "headings": [math.atan2(gy - sy, gx - sx)] * n,
                       "robot_radius": 0.25, "scans": [scan] * n, "lidar_range": 3.5})
A.animate(scene, r, out=out, frames=2)  # warm-up: imports, fonts, ffmpeg
base = rss_kb()
if traced:
    tracemalloc.start()
t0 = time.perf_counter()
anim = A.animate(scene, r, out=out, frames=frames)
wall = time.perf_counter() - t0
traced_peak = tracemalloc.get_traced_memory()[1] if traced else None
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"frames": anim.frames, "wall": wall, "base_kb": base, "peak_kb": peak,
                  "traced_peak": traced_peak, "bytes": os.path.getsize(out)}))
'''


def measure(module: str, out: str, frames: int, traced: bool) -> dict:
    res = subprocess.run([sys.executable, "-c", CHILD, module, out, str(frames), "1" if traced else "0"],
                         capture_output=True, text=True, cwd=ROOT, check=False)
    if res.returncode != 0:
        raise SystemExit(f"measurement failed ({module}, {out}, {frames}):\n{res.stderr}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--max-frames", type=positive_int, nargs="+", default=[60, 600])
    ap.add_argument("--repeat", type=positive_int, default=1, help="untraced runs per cell (median wall time)")
    ap.add_argument("--formats", nargs="+", default=["gif", "mp4"])
    ap.add_argument("--before", default=None, help="also measure the animate module of this git revision")
    args = ap.parse_args()

    tmp = tempfile.mkdtemp(prefix="bench-animate-")
    versions = [("this tree", "-")]
    if args.before:
        src = subprocess.run(["git", "show", f"{args.before}:src/bugnav/viz/animate.py"], cwd=ROOT,
                             capture_output=True, text=True, check=True).stdout
        before = os.path.join(tmp, "animate_before.py")
        with open(before, "w") as f:
            f.write(src)
        versions.append((f"before ({args.before})", before))

    rows = []
    for fmt in args.formats:
        for frames in args.max_frames:
            for name, module in versions:  # interleaved: the versions share the machine's state
                out = os.path.join(tmp, f"x.{fmt}")
                runs = [measure(module, out, frames, False) for _ in range(args.repeat)]
                traced = measure(module, out, frames, True)
                wall = statistics.median(r["wall"] for r in runs)
                m = runs[0]
                rows.append((name, fmt, m["frames"], m["base_kb"] / 1024, m["peak_kb"] / 1024,
                             (m["peak_kb"] - m["base_kb"]) / 1024, traced["traced_peak"] / 2**20, wall,
                             1e3 * wall / m["frames"], m["bytes"] / 1e6))
                print(".", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    head = ("version", "format", "frames", "base RSS MB", "peak RSS MB", "growth MB", "traced peak MB",
            "time s", "ms/frame", "file MB")
    print("| " + " | ".join(head) + " |")
    print("|" + "|".join("---" for _ in head) + "|")
    for r in rows:
        name, fmt, frames, base, peak, growth, tpeak, wall, per, size = r
        print(f"| {name} | {fmt} | {frames} | {base:.0f} | {peak:.0f} | {growth:.0f} | {tpeak:.1f} | "
              f"{wall:.1f} | {per:.0f} | {size:.1f} |")
    print(f"\n{os.cpu_count()} CPUs, load average {', '.join(f'{x:.1f}' for x in os.getloadavg())}; "
          f"{args.repeat} untraced run(s) per cell{'' if args.repeat > 1 else ' (no median)'}; "
          "frames from one 600 s synthetic vehicle run (360-beam scans), 640x480.")


if __name__ == "__main__":
    main()
