"""Validation time against the vertex count, and the import of big maps (time and peak memory).

    .venv/bin/python benchmarks/bench_validate.py                 # validation + imports, 3 runs each
    .venv/bin/python benchmarks/bench_validate.py --runs 5 --max-n 1000000
    .venv/bin/python benchmarks/bench_validate.py --skip-import    # validation only
    .venv/bin/python benchmarks/bench_validate.py --skip-validation  # imports only

Validation: ``bugnav.validate_scene`` on four families of scenes, each at growing vertex counts:
``star`` (one star polygon with alternating radii 0.1 and 1: long thin edges whose bounding boxes all
overlap, the worst case of a bounding-box index), ``ngon`` (one regular polygon), ``field`` (octagons
on a grid) and ``grid`` (the polygons of a random occupancy grid with 10 % blocked cells, as MovingAI
maps give). Each cell is the median of ``--runs`` runs after one warm-up (numba kernels loaded).
The column "exact path" times the exact (pre-sweep) path where it finishes in reasonable time.

Imports: the command line itself (``bugnav import movingai`` on random maps written to a temporary
folder, ``bugnav import ros`` on a 12000 x 12000 PNG of 0.05 m pixels), each in a subprocess, wall
time and peak resident memory (from ``wait4``, through a small launcher process); median of ``--runs``.
"""

from __future__ import annotations

import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))

from common import ArgumentParser, positive_int, table  # noqa: E402

from bugnav.io.grid import grid_to_obstacles  # noqa: E402
from bugnav.world import validate as V  # noqa: E402
from bugnav.world.scene import Obstacle, Scene  # noqa: E402


def star(n: int) -> Scene:
    pts = [((1.0 if k % 2 else 0.1) * math.cos(2 * math.pi * k / n),
            (1.0 if k % 2 else 0.1) * math.sin(2 * math.pi * k / n)) for k in range(n)]
    return Scene((-2.0, 0.0), (2.0, 0.0), [Obstacle.of(pts)], name=f"star-{n}")


def ngon(n: int) -> Scene:
    pts = [(math.cos(2 * math.pi * k / n), math.sin(2 * math.pi * k / n)) for k in range(n)]
    return Scene((-2.0, 0.0), (2.0, 0.0), [Obstacle.of(pts)], name=f"ngon-{n}")


def field(n: int) -> Scene:
    k = max(1, int(math.sqrt(n / 8)))
    ang = np.linspace(0, 2 * math.pi, 8, endpoint=False)
    obs = [Obstacle.of([(3 * i + math.cos(a), 3 * j + math.sin(a)) for a in ang]) for i in range(k) for j in range(k)]
    return Scene((-2.0, -2.0), (-2.0, -3.0), obs, name=f"field-{8 * k * k}")


def grid(n: int) -> Scene:
    side = max(4, int(math.sqrt(n / 0.4)))  # about 0.4 polygon vertices per cell at 10 % blocked
    rng = np.random.default_rng(0)
    g = rng.random((side, side)) < 0.1
    g[0, 0] = g[-1, -1] = False
    return Scene((0.5, side - 0.5), (side - 0.5, 0.5), grid_to_obstacles(g), name=f"grid-{side}")


FAMILIES = {"star": star, "ngon": ngon, "field": field, "grid": grid}


def vertices(scene: Scene) -> int:
    return sum(len(r) for o in scene.obstacles for r in o.rings)


def timed(fn, runs: int) -> float:
    fn()  # warm-up
    ts = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def exact_time(scene: Scene) -> float:
    saved = V.SWEEP_MIN_VERTICES
    V.SWEEP_MIN_VERTICES = 10**18
    try:
        t0 = time.perf_counter()
        V.validate_scene(scene)
        return time.perf_counter() - t0
    finally:
        V.SWEEP_MIN_VERTICES = saved


def validation_rows(sizes: list[int], runs: int, exact_max: dict[str, int]) -> list[list]:
    rows = []
    limit = max(sizes) + 10
    for fam, make in FAMILIES.items():
        for n in sizes:
            scene = make(n)
            nv = vertices(scene)
            t = timed(lambda s=scene, m=max(limit, nv): V.validate_scene(s, max_vertices=m), runs)
            ex = f"{exact_time(scene):.3g} s" if nv <= exact_max.get(fam, 0) else "-"
            rows.append([fam, nv, f"{t:.3g} s", f"{1e6 * t / nv:.2f}", ex])
            print(f"  {fam} {nv} {t:.3g} s", file=sys.stderr, flush=True)
    return rows


# A small launcher starts the measured command and reports its wall time, peak RSS and exit code. The
# command must not be forked from this (big) process: on Linux a child's peak RSS includes what it
# inherited at fork, even across exec.
_LAUNCHER = """
import os, subprocess, sys, time
t0 = time.perf_counter()
p = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
_, status, usage = os.wait4(p.pid, 0)
print(time.perf_counter() - t0, usage.ru_maxrss, os.waitstatus_to_exitcode(status))
"""


def run_measured(cmd: list[str], env: dict[str, str]) -> tuple[float, float, int]:
    """(wall seconds, peak RSS in MB, exit code) of one run of ``cmd``."""
    out = subprocess.run([sys.executable, "-c", _LAUNCHER, *cmd], env=env, capture_output=True, text=True,
                         check=True).stdout.split()
    return float(out[0]), float(out[1]) / 1024.0, int(out[2])


def write_random_map(folder: Path, side: int) -> Path:
    rng = np.random.default_rng(0)
    g = np.where(rng.random((side, side)) < 0.1, "@", ".")
    g[0, 0] = g[-1, -1] = "."
    p = folder / f"random{side}.map"
    p.write_text(f"type octile\nheight {side}\nwidth {side}\nmap\n" + "\n".join("".join(r) for r in g) + "\n")
    Path(str(p) + ".scen").write_text(f"version 1\n0\t{p.name}\t{side}\t{side}\t0\t0\t{side - 1}\t{side - 1}\t1.0\n")
    return p


def write_big_png(folder: Path, side: int) -> Path:
    from PIL import Image

    a = np.full((side, side), 254, np.uint8)
    a[side // 3: side // 3 + 20, side // 10: side - side // 10] = 0
    Image.fromarray(a).save(folder / f"big{side}.png", optimize=True)
    y = folder / f"big{side}.yaml"
    y.write_text(f"image: big{side}.png\nresolution: 0.05\norigin: [0, 0, 0]\n"
                 "occupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\n")
    return y


def import_rows(runs: int, sides: list[int], png_side: int) -> list[list]:
    bugnav = [sys.executable, "-c", "from bugnav.cli import main; main()"]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        cases = []
        for side in sides:
            m = write_random_map(folder, side)
            cases.append((f"movingai random {side}x{side} (10 %)", [*bugnav, "import", "movingai", str(m),
                                                                   "--out", str(folder / f"o{side}")], {}))
            cases.append(("  same, BUGNAV_MAX_VERTICES=3000000", [*bugnav, "import", "movingai", str(m),
                          "--out", str(folder / f"o{side}b")], {"BUGNAV_MAX_VERTICES": "3000000"}))
        y = write_big_png(folder, png_side)
        size = (folder / f"big{png_side}.png").stat().st_size
        ros = [*bugnav, "import", "ros", str(y), "--start", "1", "1", "--goal", "2", "2"]
        big = str(png_side * png_side + 1)
        cases.append((f"ros {png_side}x{png_side} PNG ({size // 1000} KB)",
                      [*ros, "--out", str(folder / "r.yaml")], {}))
        cases.append(("  same, --max-pixels", [*ros, "--max-pixels", big, "--out", str(folder / "r.yaml")], {}))
        cases.append(("  same, --max-pixels --downsample 4",
                      [*ros, "--max-pixels", big, "--downsample", "4", "--out", str(folder / "r4.yaml")], {}))
        for label, cmd, extra in cases:
            env = dict(os.environ, **extra)
            meas = [run_measured(cmd, env) for _ in range(runs)]
            wall = statistics.median(m[0] for m in meas)
            rss = statistics.median(m[1] for m in meas)
            code = meas[-1][2]
            rows.append([label, f"{wall:.3g} s", f"{rss:.0f} MB", "written" if code == 0 else f"refused (exit {code})"])
            print(f"  {label}: {wall:.3g} s {rss:.0f} MB exit {code}", file=sys.stderr, flush=True)
    return rows


def main() -> None:
    ap = ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=positive_int, default=3)
    ap.add_argument("--max-n", type=positive_int, default=1_000_000, help="largest vertex count validated")
    ap.add_argument("--skip-import", action="store_true")
    ap.add_argument("--skip-validation", action="store_true")
    ap.add_argument("--sides", default="1000,2000", help="random MovingAI map sides (comma-separated)")
    ap.add_argument("--png", type=positive_int, default=12000, help="side of the big ROS PNG")
    args = ap.parse_args()
    sizes = [n for n in (5_000, 25_000, 100_000, 250_000, 1_000_000) if n <= args.max_n]
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = float("nan")
    print(f"machine: {os.cpu_count()} cores, load average {load:.1f}; median of {args.runs} runs\n")
    if not args.skip_validation:
        rows = validation_rows(sizes, args.runs, {"star": 6000, "ngon": 100_000, "field": 100_000, "grid": 100_000})
        print("validation (bugnav.validate_scene)")
        print(table(["family", "vertices", "time", "us/vertex", "exact path"], rows))
    if not args.skip_import:
        sides = [int(s) for s in args.sides.split(",") if s]
        rows = import_rows(args.runs, sides, args.png)
        print("\nimport (the command line, one subprocess per run)")
        print(table(["input", "wall time", "peak memory", "result"], rows))


if __name__ == "__main__":
    main()
