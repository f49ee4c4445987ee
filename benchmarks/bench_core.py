"""Speed of the exact point automaton: Bug2 against the Robotics Toolbox's grid Bug2 (cold and on a
prepared scene), the planner loop as the edge count grows at a fixed number of events, the
preparation of big maps, each tactile planner on polygon fields of growing size, and a 1000-scene
sweep of the four tactile planners on 2 processes.

    .venv/bin/python benchmarks/bench_core.py                   # everything (RTB if installed)
    .venv/bin/python benchmarks/bench_core.py --only rtb,edges  # some sections: rtb edges maps fields sweep

RTB is roboticstoolbox-python (``pip install -e '.[bench]'``). Peers are timed in the same run,
interleaved with bugnav (rotating order), medians reported; the ratio is RTB's median over bugnav's.
Cold start (fresh processes, numba's cache) is benchmarks/bench_cold.py.
"""

from __future__ import annotations

import os
import pickle
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor

sys.path.insert(0, os.path.dirname(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))

from common import (  # noqa: E402
    ArgumentParser,
    data_dir,
    median_time,
    occupancy_grid,
    polygon_field,
    positive_int,
    rectangle_field,
    table,
)
from peers import have_rtb, rtb_bug2  # noqa: E402

import bugnav  # noqa: E402
from bugnav.world import world as world_module  # noqa: E402

PLANNERS = ["bug1", "bug2", "alg1", "alg2"]


def _timed(fn, cpu: list | None = None) -> tuple[float, object]:
    """Wall time of ``fn()`` and its result; with ``cpu``, the process CPU time is appended to it."""
    c0 = time.process_time()
    t0 = time.perf_counter()
    out = fn()
    dt = time.perf_counter() - t0
    if cpu is not None:
        cpu.append(time.process_time() - c0)
    return dt, out


def rtb_rows(repeat: int) -> list[list]:
    """Bug2, 1000 x 1000 world, 10 and 300 random rectangles: bugnav cold run() (a plain Scene, a fresh
    copy each time - new objects, so nothing an earlier run made is reused: validation, World,
    metrics, contact queries, planner), run() on a prepared scene, the planner loop alone
    (Result.wall_time) and RTB's grid Bug2 (planner built on the grid + run), interleaved."""
    rows = []
    rtb = have_rtb()
    for n in (10, 300):
        sc = rectangle_field(n)
        grid = occupancy_grid(sc)
        prep = bugnav.prepare(sc)
        bugnav.run(prep, "bug2")  # kernels loaded: process start-up is bench_cold.py's
        r = bugnav.run(sc, "bug2")
        t = {"cold": [], "prepared": [], "loop": [], "prepare": [], "rtb": [], "cold_cpu": [], "rtb_cpu": [],
             "prepared_cpu": []}
        rtb_hits = None
        for k in range(repeat):
            jobs = ["cold", "prepared", "prepare"] + (["rtb"] if rtb else [])
            jobs = jobs[k % len(jobs):] + jobs[:k % len(jobs)]
            for job in jobs:
                if job == "cold":  # a fresh copy of the scene (new objects, nothing of an earlier run's)
                    fresh = pickle.loads(pickle.dumps(sc))
                    t["cold"].append(_timed(lambda fresh=fresh: bugnav.run(fresh, "bug2"), t["cold_cpu"])[0])
                elif job == "prepared":
                    dt, res = _timed(lambda prep=prep: bugnav.run(prep, "bug2"), t["prepared_cpu"])
                    t["prepared"].append(dt)
                    t["loop"].append(res.wall_time)
                elif job == "prepare":
                    t["prepare"].append(_timed(lambda sc=sc: bugnav.prepare(sc))[0])
                else:
                    dt, (cells, rtb_hits) = _timed(lambda g=grid: rtb_bug2(g, (10, 10), (990, 990)), t["rtb_cpu"])
                    t["rtb"].append(dt)
        med = {k: statistics.median(v) if v else float("nan") for k, v in t.items()}
        row = [n, len(prep.world.edges), f"{r.outcome}, {len(r.hit_points)} H", f"{med['cold'] * 1e3:.2f}",
               f"{med['prepare'] * 1e3:.2f}", f"{med['prepared'] * 1e3:.2f}", f"{med['loop'] * 1e3:.2f}"]
        if rtb:
            row += [f"{med['rtb'] * 1e3:.0f} ({rtb_hits} H)", f"{med['rtb'] / med['cold']:.0f}x",
                    f"{med['rtb'] / med['prepared']:.0f}x", f"{med['cold_cpu'] * 1e3:.2f}",
                    f"{med['rtb_cpu'] * 1e3:.0f}", f"{med['rtb_cpu'] / med['cold_cpu']:.0f}x",
                    f"{med['rtb_cpu'] / med['prepared_cpu']:.0f}x"]
        rows.append(row)
    return rows


def edge_rows(repeat: int) -> list[list]:
    """The 300-rectangle scene with decoy squares added below it (where the run never goes): the
    same events, E growing; the planner loop with the grid index (built first) and with every edge
    tested by numpy."""
    rows = []
    bugnav.run(rectangle_field(10), "bug2")  # numba's start-up and kernel loads: bench_cold.py's
    for decoys in (0, 700, 2700, 10700):
        sc = rectangle_field(300, decoys=decoys)
        preps = [_timed(lambda sc=sc: bugnav.prepare(sc)) for _ in range(3)]
        t_prep, prep = statistics.median(t for t, _ in preps), preps[-1][1]
        prep.world.build_contact_index()  # the grid walk timed (a world's first queries scan every edge)
        r = bugnav.run(prep, "bug2")
        loops = [bugnav.run(prep, "bug2").wall_time for _ in range(repeat)]
        indexed = prep.world.first_contact
        try:
            prep.world.first_contact = prep.world.first_contact_all  # instance attribute: this world only
            every = [bugnav.run(prep, "bug2").wall_time for _ in range(max(3, repeat // 2))]
        finally:
            del prep.world.first_contact
        assert prep.world.first_contact == indexed
        rows.append([len(prep.world.edges), f"{len(r.hit_points)} H, {len(r.path)} vertices",
                     f"{statistics.median(loops) * 1e3:.2f}", f"{statistics.median(every) * 1e3:.2f}",
                     f"{t_prep * 1e3:.1f}"])
    return rows


def map_rows(repeat: int = 3) -> list[list]:
    """Preparation of MovingAI maps (scenario 0 of each): the flat arrays and World, validation,
    ground truth, metrics, prepare() - medians of ``repeat`` runs (seconds; validation + reachability
    also in CPU time) - and the first validation of the process (its first map also pays numba's
    start-up and its kernels' loads from the cache)."""
    from bugnav.io import movingai
    from bugnav.world.arrays import SceneArrays
    from bugnav.world.metrics import scene_metrics
    from bugnav.world.reachability import reachable_valid
    from bugnav.world.validate import validate_scene
    from bugnav.world.world import World

    rows = []
    for name in ("random512-10-0", "16room_000"):
        p = data_dir() / "movingai" / f"{name}.map"
        if not p.is_file():
            continue
        sc = movingai.load_movingai(p, limit=1)[0]
        t_first, _ = _timed(lambda sc=sc: validate_scene(sc))
        t = {k: [] for k in ("world", "val", "reach", "both", "both_cpu", "met", "prep")}
        for _ in range(repeat):
            t["world"].append(_timed(lambda sc=sc: World(sc, SceneArrays.of(sc)))[0])
            t["val"].append(_timed(lambda sc=sc: validate_scene(sc))[0])
            t["reach"].append(_timed(lambda sc=sc: reachable_valid(sc))[0])
            t["both"].append(_timed(lambda sc=sc: (validate_scene(sc), reachable_valid(sc)), t["both_cpu"])[0])
            t["met"].append(_timed(lambda sc=sc: scene_metrics(sc))[0])
            t["prep"].append(_timed(lambda sc=sc: bugnav.prepare(sc))[0])
        med = {k: statistics.median(v) for k, v in t.items()}
        verts = sum(len(r) for o in sc.obstacles for r in o.rings)
        rows.append([name, len(sc.obstacles), verts, f"{med['world']:.3f}", f"{med['val']:.3f}",
                     f"{med['reach']:.3f}", f"{med['both']:.3f} ({med['both_cpu']:.3f} CPU)", f"{med['met']:.3f}",
                     f"{med['prep']:.3f}", f"{t_first:.2f}"])
    return rows


def _sweep_chunk(seeds: list[int]) -> int:
    from strategies import random_scene

    n = 0
    for seed in seeds:
        enclose = [None, "start", "goal", "both"][seed % 4] if seed % 5 == 0 else None
        sc = bugnav.prepare(random_scene(seed, enclose=enclose), validate=False)
        for p in PLANNERS:
            bugnav.run(sc, p)
            n += 1
    return n


def field_rows() -> list[list]:
    rows = []
    for n_edges in (100, 1000, 4000):
        sc = polygon_field(n_edges)
        row = [n_edges]
        for p in PLANNERS:
            r = bugnav.run(sc, p, validate=False)
            t = median_time(lambda p=p, sc=sc: bugnav.run(sc, p, validate=False), repeat=7)
            row += [f"{t * 1e3:.2f} ms ({r.outcome[0]}, {len(r.hit_points)} H)"]
        rows.append(row)
    return rows


def main() -> None:
    ap = ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=positive_int, default=7, help="timed runs per cell (median reported)")
    ap.add_argument("--only", default="rtb,edges,maps,fields,sweep", help="comma-separated sections")
    args = ap.parse_args()
    only = set(args.only.split(","))
    sections = {"rtb", "edges", "maps", "fields", "sweep"}
    if not only <= sections:
        ap.error(f"--only: unknown section {sorted(only - sections)[0]!r}; choose from {', '.join(sorted(sections))}")
    if "rtb" in only:
        print(f"Bug2, 1000 x 1000 world, random rectangles; medians of {args.repeat} interleaved runs (ms)"
              + ("" if have_rtb() else " - RTB not installed: pip install -e '.[bench]'") + ":")
        head = ["rectangles", "edges", "bugnav result", "cold run()", "prepare()", "run(prepared)", "planner loop"]
        if have_rtb():
            head += ["RTB Bug2", "ratio cold", "ratio prepared", "cold run() CPU", "RTB CPU", "ratio cold (CPU)",
                     "ratio prepared (CPU)"]
        print(table(head, rtb_rows(args.repeat)))
        print()
    if "edges" in only:
        print(f"Bug2 planner loop (Result.wall_time, ms, median of {args.repeat}) as E grows at fixed events:")
        print(table(["edges E", "events", "grid index", "every edge", "prepare() ms"], edge_rows(args.repeat)))
        print(f"(worlds of at most {world_module.SMALL_WORLD_EDGES} edges always test every edge)\n")
    if "maps" in only:
        rows = map_rows()
        if rows:
            print("Preparing MovingAI maps (scenario 0; seconds, medians of 3 runs; the last column is the "
                  "process's first validation of the map, incl. numba's start-up for the first map):")
            print(table(["map", "obstacles", "vertices", "World", "validation", "reachability",
                         "validation + reachability", "metrics", "prepare()", "first validation"], rows))
            print()
        else:
            print("Preparing MovingAI maps: skipped (no shared data folder with movingai/ found; see BUGNAV_DATA)\n")
    if "fields" in only:
        print("Median wall time of one run (run() incl. World preparation and bounds), 7 runs:")
        print(table(["edges"] + PLANNERS, field_rows()))
        sc = polygon_field(1000)
        walls = sorted(bugnav.run(sc, "bug2", validate=False).wall_time for _ in range(9))
        print(f"\nBug2, 1000 edges, planner time only (Result.wall_time), median of 9: {walls[4] * 1e3:.2f} ms\n")
    if "sweep" in only:
        seeds = list(range(1000))
        chunks = [seeds[i::16] for i in range(16)]
        t0 = time.perf_counter()
        with ProcessPoolExecutor(max_workers=2) as ex:
            n = sum(ex.map(_sweep_chunk, chunks))
        dt = time.perf_counter() - t0
        print(f"Sweep: 1000 random scenes x {len(PLANNERS)} planners = {n} runs on 2 processes "
              f"(one prepared scene per 4 runs): {dt:.1f} s")


if __name__ == "__main__":
    main()
