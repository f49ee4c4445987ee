"""Maps: import time of real maps (grid -> polygons), generator throughput, and how far each generator's
optimal path bends (mean L*/D, L* = bugnav.shortest_path, D = |ST|).

    .venv/bin/python benchmarks/bench_maps.py            # import times + generator speed
    .venv/bin/python benchmarks/bench_maps.py --ratio 50 # also mean L*/D over 50 scenes per generator

Needs the shared data folder (``$BUGNAV_DATA`` or ``<project>/../shared/data``) for the import rows.
"""

from __future__ import annotations

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))

from common import ArgumentParser, data_dir, median_time, nonneg_int, positive_int, table  # noqa: E402

from bugnav.io import movingai, rosmap  # noqa: E402
from bugnav.io.grid import grid_to_obstacles  # noqa: E402
from bugnav.scenes.generators import GENERATORS, generate  # noqa: E402


def import_rows(repeat: int) -> list[list]:
    rows = []
    d = data_dir()
    for name in ("random512-10-0", "16room_000", "maze-100-1"):
        p = d / "movingai" / f"{name}.map"
        if not p.is_file():
            continue
        m = movingai.read_map(p)
        t_parse = median_time(lambda p=p: movingai.read_map(p), repeat=repeat)
        t_poly = median_time(lambda m=m: grid_to_obstacles(m.blocked), repeat=repeat)
        obs = grid_to_obstacles(m.blocked)
        verts = sum(len(r) for o in obs for r in o.rings)
        rows.append([f"movingai {name}", f"{m.width}x{m.height}", len(obs), verts, t_parse, t_poly])
    for name in ("tb3_sandbox", "willow-full", "warehouse"):
        p = d / "ros" / f"{name}.yaml"
        if not p.is_file():
            continue
        m = rosmap.load_ros_map(p)
        t_parse = median_time(lambda p=p: rosmap.load_ros_map(p), repeat=repeat)
        t_poly = median_time(lambda m=m: m.obstacles(), repeat=repeat)
        obs = m.obstacles()
        verts = sum(len(r) for o in obs for r in o.rings)
        h, w = m.shape
        rows.append([f"ros {name}", f"{w}x{h}", len(obs), verts, t_parse, t_poly])
    return rows


def generator_rows(n: int, ratio: int) -> list[list]:
    rows = []
    sp = None
    if ratio:
        from bugnav.optimal import shortest_path as sp
    for kind in GENERATORS:
        t = median_time(lambda kind=kind: generate(kind, 0, n), repeat=3, warmup=0) / n
        scenes = generate(kind, 0, max(ratio, 1))
        row = [kind, t * 1e3, float(np.mean([len(s.obstacles) for s in scenes])),
               float(np.mean([sum(len(r) for o in s.obstacles for r in o.rings) for s in scenes]))]
        if sp is not None:
            r = np.array([sp(s)[0] / s.D for s in scenes])
            fin = r[np.isfinite(r)]
            row += [f"{fin.mean():.3f}" if fin.size else "inf (unreachable)",
                    f"{np.median(fin):.3f}" if fin.size else "-",
                    f"{fin.max():.3f}" if fin.size else "-",
                    int((~np.isfinite(r)).sum())]
        rows.append(row)
    return rows


def main() -> None:
    ap = ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=positive_int, default=5, help="timing repeats (median reported)")
    ap.add_argument("--gen", type=positive_int, default=20, help="scenes per generator for the speed column")
    ap.add_argument("--ratio", type=nonneg_int, default=0, help="scenes per generator for mean L*/D (0: skip)")
    args = ap.parse_args()
    rows = import_rows(args.repeat)
    if rows:
        print("Map import (median of", args.repeat, "runs; seconds)\n")
        print(table(["map", "size", "obstacles", "vertices", "read+decode s", "grid->polygons s"], rows))
        print()
    head = ["generator", "ms/scene", "obstacles", "vertices"]
    if args.ratio:
        head += [f"mean L*/D (n={args.ratio})", "median", "max", "unreachable"]
    print("Generators (seed 0)\n")
    print(table(head, generator_rows(args.gen, args.ratio)))


if __name__ == "__main__":
    main()
