"""Ray-casting throughput: rays per second for 360-ray scans from many random free origins.

Scenes: random convex polygons (8-24 vertices, inscribed in circles) scattered over a square grid of
1 m cells, one polygon per occupied cell; ``dense`` occupies 50 % of the cells, ``sparse`` 10 %
(rays travel far and walk many cells). The world grows with the edge count, so the obstacle density
stays the same. Origins are uniform in the free space; each run casts a 360-ray scan from every origin
in one call (``RayCaster.scan_many``). The table shows the median of several runs.

Backends: numba on one thread (wall clock, and CPU time of the thread, which other processes on a
shared machine do not inflate), numba with ``parallel=True`` (prange over numba's default thread
count, all cores: 2 here), numpy (the lock-step fallback, fewer origins).

    .venv/bin/python benchmarks/bench_raycast.py [--repeat 7] [--origins 1000] [--edges 1000 4000 40000]
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time

import numpy as np

from bugnav.geometry.raycast import RayCaster, scan_angles, warm_up

sys.path.insert(0, os.path.dirname(__file__))

from common import ArgumentParser, positive_int  # noqa: E402


def random_field(n_edges: int, fill: float, seed: int) -> tuple[np.ndarray, np.ndarray, float]:
    """Edges (E, 4) of disjoint convex polygons; their circumcircles (P, 3) [cx, cy, r]; world side."""
    rng = np.random.default_rng(seed)
    ks = []
    while sum(ks) < n_edges:
        ks.append(int(rng.integers(8, 25)))
    ks[-1] -= sum(ks) - n_edges
    if ks[-1] < 3:
        ks[-2] += ks.pop()
    n_poly = len(ks)
    g = max(1, math.ceil(math.sqrt(n_poly / fill)))
    cells = rng.choice(g * g, size=n_poly, replace=False)
    edges, circles = [], []
    for k, c in zip(ks, cells, strict=True):
        r = rng.uniform(0.2, 0.45)
        cx = (c % g) + rng.uniform(r, 1 - r)
        cy = (c // g) + rng.uniform(r, 1 - r)
        th = np.sort(rng.uniform(0, 2 * np.pi, k))
        ring = np.stack([cx + r * np.cos(th), cy + r * np.sin(th)], axis=1)
        edges.append(np.hstack([ring, np.roll(ring, -1, axis=0)]))
        circles.append((cx, cy, r))
    return np.vstack(edges), np.array(circles), float(g)


def free_origins(circles: np.ndarray, side: float, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed + 1)
    out = []
    cell_of = {(int(cx), int(cy)): (cx, cy, r) for cx, cy, r in circles}
    while len(out) < n:
        x, y = rng.uniform(0, side, 2)
        c = cell_of.get((int(x), int(y)))
        if c is None or math.hypot(x - c[0], y - c[1]) > c[2]:
            out.append((x, y))
    return np.array(out)


def rays_per_second(rc: RayCaster, origins: np.ndarray, angles: np.ndarray, backend: str,
                    repeat: int, clock=time.perf_counter) -> float:
    times = []
    for _ in range(repeat):
        t = clock()
        rc.scan_many(origins, angles, backend=backend)
        times.append(clock() - t)
    return origins.shape[0] * angles.shape[0] / statistics.median(times)


def main() -> None:
    ap = ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--edges", type=positive_int, nargs="+", default=[1000, 4000, 40000])
    ap.add_argument("--origins", type=positive_int, default=1000)
    ap.add_argument("--numpy-origins", type=positive_int, default=40)
    ap.add_argument("--repeat", type=positive_int, default=7)
    ap.add_argument("--no-numpy", action="store_true")
    args = ap.parse_args()
    warm_up()
    angles = scan_angles(360)
    rows = []
    for fill, label in ((0.5, "dense"), (0.1, "sparse")):
        for n in args.edges:
            edges, circles, side = random_field(n, fill, seed=n)
            t = time.perf_counter()
            rc = RayCaster(edges)
            build = time.perf_counter() - t
            rcp = RayCaster(edges, parallel=True)
            origins = free_origins(circles, side, args.origins, seed=n)
            rcp.scan_many(origins[:2], angles)  # compile/load the parallel kernel
            r1 = rays_per_second(rc, origins, angles, "numba", args.repeat)
            r1c = rays_per_second(rc, origins, angles, "numba", args.repeat, clock=time.thread_time)
            r2 = rays_per_second(rcp, origins, angles, "numba", args.repeat)
            r3 = math.nan
            if not args.no_numpy:
                few = origins[: args.numpy_origins]
                r3 = rays_per_second(rc, few, angles, "numpy", max(1, args.repeat // 2))
            nx, ny = rc.grid_shape
            rows.append((label, len(edges), f"{side:.0f} m", f"{nx}x{ny}", rc.cell_entries / len(edges),
                         build * 1e3, r1, r1c, r2, r3))
    head = ("scene", "edges", "world", "grid", "entries/edge", "build ms", "numba 1 thread",
            "numba 1 thread (CPU time)", "numba prange (2 threads)", "numpy")
    print("| " + " | ".join(head) + " |")
    print("|" + "|".join("---" for _ in head) + "|")
    for label, e, w, grid, cpe, b, r1, r1c, r2, r3 in rows:
        print(f"| {label} | {e} | {w} | {grid} | {cpe:.2f} | {b:.1f} | {r1 / 1e6:.2f} M/s "
              f"| {r1c / 1e6:.2f} M/s | {r2 / 1e6:.2f} M/s | {r3 / 1e6:.3f} M/s |")
    print()
    print("| one 360-ray scan per call (like a LIDAR) | edges | us per scan | us per scan (CPU time) |")
    print("|---|---|---|---|")
    for n in (1000, 4000):
        edges, circles, side = random_field(n, 0.5, seed=n)
        rc = RayCaster(edges)
        origins = free_origins(circles, side, 500, seed=n)
        res = []
        for clock in (time.perf_counter, time.thread_time):
            per = []
            for _ in range(args.repeat):
                t = clock()
                for o in origins:
                    rc.cast(o, angles, 10.0)
                per.append((clock() - t) / len(origins))
            res.append(statistics.median(per) * 1e6)
        print(f"| RayCaster.cast(origin, 360 angles, max_range=10) | {len(edges)} | {res[0]:.1f} "
              f"| {res[1]:.1f} |")
    print(f"\n360-ray scans from {args.origins} free origins per call (numpy: {args.numpy_origins}); "
          f"median of {args.repeat} calls. Wall clock unless marked CPU time (thread_time of the calling "
          f"thread: insensitive to other processes on the machine).")


if __name__ == "__main__":
    main()
