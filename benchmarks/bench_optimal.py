"""Speed of the exact shortest path: preparation + queries, beside extremitypathfinder, and on MovingAI maps.

1. Random convex obstacles (hulls of 8 random points, radius 1-4; or 32-gon circles) in a square field
   sized for roughly 25 % coverage, S on the left edge and T on the right edge: bugnav's preparation
   (``prepare_shortest_paths``) and one query, numba warm; the 100-obstacle row also with
   extremitypathfinder (``PolygonEnvironment.store`` + ``prepare``, then ``find_shortest_path``) on the
   same scenes, interleaved seed by seed, and the ratio of the medians (the lengths are compared too).
2. The first call in a fresh process (numba compiling into an empty cache, then loading it).
3. MovingAI maps (from the shared data folder; skipped if absent), each in a fresh process: load the
   scenes (every scenario of the ``.scen`` file unless ``--queries N``), prepare (the navigation mesh),
   the first query (cold: everything the first answer costs except reading the file; the longest
   scenario), then every other scenario on the same prepared map (median and max), and the process's
   peak memory (``resource.getrusage``; the baseline after the imports is printed beside it). In the
   first process ``--check N`` scenarios' lengths are compared with the lazy visibility graph
   (``VisibilityGraph``), or with the full one (``FullVisibilityGraph``, every node pair tested) on the
   maps small enough with ``--full``.

    .venv/bin/python benchmarks/bench_optimal.py [--runs 7] [--peer-runs 3] [--maps ...] [--full] [--maps-only]
        [--queries N] [--check N] [--skip-cold]
"""

from __future__ import annotations

import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time

import numpy as np
import shapely
from shapely.geometry import MultiPoint, Point

from bugnav.optimal import prepare_shortest_paths, shortest_path
from bugnav.world.scene import Obstacle, Scene

sys.path.insert(0, os.path.dirname(__file__))
from common import ArgumentParser, data_dir, nonneg_int, positive_int  # noqa: E402


def random_convex_scene(n: int, seed: int, circles: bool = False) -> Scene:
    """n disjoint random convex hulls (or, with ``circles``, 32-gon circles of radius 1-4)."""
    rng = np.random.default_rng(seed)
    side = math.sqrt(n * math.pi * 2.5**2 / 0.25) * 0.6  # hulls fill ~60 % of their disc
    polys: list = []
    tree_geoms: list = []
    while len(polys) < n:
        c = rng.uniform(0, side, 2)
        r = rng.uniform(1.0, 4.0)
        if circles:
            p = shapely.Polygon(Obstacle.circle((c[0], c[1]), r).shell)
        else:
            p = shapely.convex_hull(MultiPoint(c + rng.uniform(-r, r, (8, 2))))
        if p.area < 0.5:
            continue
        if tree_geoms:
            tree = shapely.STRtree(tree_geoms)
            if len(tree.query(p, predicate="dwithin", distance=0.05)):
                continue
        polys.append(p)
        tree_geoms.append(p)
    tree = shapely.STRtree(polys)
    pts = []
    for x in (-1.0, side + 1.0):
        while True:
            q = Point(x, rng.uniform(0, side))
            if not len(tree.query(q, predicate="dwithin", distance=0.05)):
                pts.append((q.x, q.y))
                break
    obstacles = [Obstacle.of(list(p.exterior.coords)[:-1]) for p in polys]
    return Scene(pts[0], pts[1], obstacles, name=f"{'circles' if circles else 'convex'}-{n}-{seed}")


_FIRST_CALL = textwrap.dedent("""
    import time
    t0 = time.perf_counter()
    from bugnav.optimal import shortest_path
    from bugnav.world.scene import Scene
    t1 = time.perf_counter()
    shortest_path(Scene((0, 0), (4, 0), [[(1, -1), (3, -1), (3, 1), (1, 1)]]))
    t2 = time.perf_counter()
    print(t1 - t0, t2 - t1)
""")


def first_call_times() -> tuple[float, float]:
    """(seconds for the first call with an empty numba cache, with the cache populated)."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        out = []
        for _ in range(2):
            r = subprocess.run([sys.executable, "-c", _FIRST_CALL], env=env, capture_output=True, text=True,
                               check=True)
            out.append(float(r.stdout.split()[1]))
    return out[0], out[1]


def extremity_environment(scene: Scene, margin: float = 10.0):
    """extremitypathfinder's environment of the scene: a box around everything as the boundary, the
    obstacles as its holes (clockwise). Built, not yet prepared."""
    from extremitypathfinder import PolygonEnvironment

    pts = np.array(scene.points())
    x0, y0 = pts.min(axis=0) - margin
    x1, y1 = pts.max(axis=0) + margin
    env = PolygonEnvironment()
    holes = [list(shapely.geometry.polygon.orient(shapely.Polygon(o.shell), -1.0).exterior.coords)[:-1]
             for o in scene.obstacles]
    env.store([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], holes, validate=False)
    return env


def bench_peer(n: int, runs: int) -> None:
    """bugnav vs extremitypathfinder on the n-obstacle scenes, interleaved seed by seed."""
    try:
        import extremitypathfinder  # noqa: F401
    except ImportError:
        print("\nextremitypathfinder not installed: peer row skipped")
        return
    rows: dict[str, list] = {"bp": [], "bq": [], "ep": [], "eq": []}
    worst = 0.0
    for seed in range(runs):
        sc = random_convex_scene(n, seed)
        t0 = time.perf_counter()
        sp = prepare_shortest_paths(sc)
        t1 = time.perf_counter()
        length, _ = sp.query(sc.start, sc.goal)
        t2 = time.perf_counter()
        env = extremity_environment(sc)
        if not env.prepared:  # store() prepares the graph itself in recent versions
            env.prepare()
        t3 = time.perf_counter()
        _, elen = env.find_shortest_path(sc.start, sc.goal)
        t4 = time.perf_counter()
        rows["bp"].append(t1 - t0)
        rows["bq"].append(t2 - t1)
        rows["ep"].append(t3 - t2)
        rows["eq"].append(t4 - t3)
        worst = max(worst, abs(length - elen) / length)
    med = {k: statistics.median(v) for k, v in rows.items()}
    print(f"\n{n} convex obstacles, bugnav vs extremitypathfinder, interleaved, median of {runs} seeds (ms)")
    hdr = f"{'':>12} {'bugnav':>10} {'extremity':>12} {'ratio':>8}"
    print(hdr)
    print("-" * len(hdr))
    for label, b, e in (("prep", "bp", "ep"), ("query", "bq", "eq")):
        print(f"{label:>12} {1e3 * med[b]:>10.2f} {1e3 * med[e]:>12.1f} {med[e] / med[b]:>7.0f}x")
    tb, te = med["bp"] + med["bq"], med["ep"] + med["eq"]
    print(f"{'prep+query':>12} {1e3 * tb:>10.2f} {1e3 * te:>12.1f} {te / tb:>7.0f}x")
    print(f"largest relative length difference: {worst:.1e}")


_MAP_RUN = textwrap.dedent("""
    import json, math, resource, statistics, sys, time
    from bugnav.io.movingai import load_movingai
    from bugnav.optimal import FullVisibilityGraph, VisibilityGraph, prepare_shortest_paths
    from bugnav.world.scene import Scene

    path, n_queries, check, full = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4] == "1"
    tiny = Scene((0, 0), (4, 0), [[(1, -1), (3, -1), (3, 1), (1, 1)]])
    prepare_shortest_paths(tiny).query((0, 0), (4, 0))  # numba kernels loaded: not part of the timings
    if check:
        (FullVisibilityGraph if full else VisibilityGraph)(tiny).query((0, 0), (4, 0))
    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0 = time.perf_counter()
    scenes = load_movingai(path, limit=n_queries + 1 if n_queries else None)
    scenes.sort(key=lambda sc: -sc.D)  # the first query is the longest: the cold figure is the worst case
    t1 = time.perf_counter()
    sp = prepare_shortest_paths(scenes[0])
    t2 = time.perf_counter()
    first = sp.query(scenes[0].start, scenes[0].goal)
    t3 = time.perf_counter()
    later, lengths, expanded = [], [first[0]], [sp.last_expanded]
    for sc in scenes[1:]:
        a = time.perf_counter()
        lengths.append(sp.query(sc.start, sc.goal)[0])
        later.append(time.perf_counter() - a)
        expanded.append(sp.last_expanded)
    out = dict(vertices=sum(len(r) for o in scenes[0].obstacles for r in o.rings), nodes=len(sp.nodes),
               triangles=sp.triangles, polygons=sp.polygons, load=t1 - t0, prep=t2 - t1, first=t3 - t2,
               later_median=statistics.median(later), later_max=max(later), queries=len(scenes),
               exp_median=statistics.median(expanded), exp_max=max(expanded),
               base_mb=base / 1024, peak_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
    if check:  # lengths against the visibility graph (the full one with --full, else the lazy one)
        a = time.perf_counter()
        ref = (FullVisibilityGraph if full else VisibilityGraph)(scenes[0])
        step = max(1, len(scenes) // check)
        picked = list(range(0, len(scenes), step))[:check]
        worst, same = 0.0, 0
        for k in picked:
            want = ref.query(scenes[k].start, scenes[k].goal)[0]
            same += want == lengths[k]
            worst = max(worst, 0.0 if want == lengths[k] else abs(want - lengths[k]) / want)
        out.update(ref="full" if full else "lazy", ref_time=time.perf_counter() - a, checked=len(picked),
                   same_bits=same, worst_rel=worst)
    print(json.dumps(out))
""")

# maps small enough for the full graph (the old implementation) in --full mode
_FULL_OK = ("arena.map", "maze-100-1.map", "16room_000.map", "den009d.map")


def bench_maps(names: list[str], n_queries: int, runs: int, full: bool, check: int) -> None:
    folder = data_dir() / "movingai"
    if not folder.is_dir():
        print(f"\nMovingAI maps: skipped ({folder} not found)")
        return
    which = "every scenario of the .scen file" if not n_queries else f"{n_queries} scenarios spread over the file"
    print(f"\nMovingAI maps, each run in a fresh process (median of {runs} processes); the first query is the "
          f"longest of {which}, 'later' = median and max over the others on the same prepared map; 'exp.' = "
          f"search nodes expanded (median, max); seconds unless marked")
    hdr = (f"{'map':>15} {'vertices':>8} {'tris':>6} {'polys':>6} {'queries':>7} {'load':>6} {'prep':>6} "
           f"{'1st query':>9} "
           f"{'prep+1st':>8} {'later ms':>9} {'(max)':>7} {'exp.':>6} {'(max)':>6} {'peak MB':>7} {'(base)':>6} "
           f"{'checked vs':>14} {'same bits':>9} {'worst rel':>9}")
    print(hdr)
    print("-" * len(hdr))
    for name in names:
        path = folder / name
        if not path.exists():
            print(f"{name:>15} (not found)")
            continue
        res = []
        for k in range(runs):
            do_full = full and name in _FULL_OK
            r = subprocess.run([sys.executable, "-c", _MAP_RUN, str(path), str(n_queries), str(check if k == 0 else 0),
                                "1" if do_full else "0"], capture_output=True, text=True, check=True)
            res.append(json.loads(r.stdout.strip().splitlines()[-1]))

        def med(key, res=res):
            return statistics.median(x[key] for x in res)

        line = (f"{name.removesuffix('.map'):>15} {res[0]['vertices']:>8} {res[0]['triangles']:>6} "
                f"{res[0]['polygons']:>6} "
                f"{res[0]['queries']:>7} {med('load'):>6.2f} {med('prep'):>6.2f} {med('first'):>9.3f} "
                f"{med('prep') + med('first'):>8.2f} {1e3 * med('later_median'):>9.2f} {1e3 * med('later_max'):>7.1f} "
                f"{int(med('exp_median')):>6} {int(med('exp_max')):>6} {med('peak_mb'):>7.0f} {med('base_mb'):>6.0f}")
        if "checked" in res[0]:
            c = res[0]
            line += f" {str(c['checked']) + ' ' + c['ref']:>14} {c['same_bits']:>9} {c['worst_rel']:>9.1e}"
        print(line)


def main() -> None:
    ap = ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=positive_int, default=7)
    ap.add_argument("--sizes", type=positive_int, nargs="+", default=[25, 100, 400])
    ap.add_argument("--circle-sizes", type=positive_int, nargs="*", default=[100])
    ap.add_argument("--peer-runs", type=nonneg_int, default=3, help="seeds for the extremitypathfinder row (0: skip)")
    ap.add_argument("--maps", nargs="*", default=["arena.map", "maze-100-1.map", "16room_000.map",
                                                  "random512-10-0.map"])
    ap.add_argument("--map-runs", type=positive_int, default=3)
    ap.add_argument("--queries", type=nonneg_int, default=0,
                    help="scenarios per map (0: every scenario of the .scen file)")
    ap.add_argument("--check", type=nonneg_int, default=50,
                    help="scenarios whose lengths are compared with the visibility graph (first process; 0: none)")
    ap.add_argument("--full", action="store_true", help="also time the old full graph on the smaller maps")
    ap.add_argument("--maps-only", action="store_true", help="only the MovingAI rows (no first call, no fields)")
    ap.add_argument("--skip-cold", action="store_true", help="no first-call (empty numba cache) measurement")
    args = ap.parse_args()
    print("load average (1, 5, 15 min): " + ", ".join(f"{x:.2f}" for x in os.getloadavg())
          + f" on {os.cpu_count()} cores")
    if args.maps_only:
        bench_maps(args.maps, args.queries, args.map_runs, args.full, args.check)
        return
    if not args.skip_cold:
        cold, cached = first_call_times()
        print(f"numba first call: {cold:.2f} s with an empty cache (compile), {cached:.2f} s from the cache")
    shortest_path(random_convex_scene(10, 0))  # warm in this process

    print()
    print(f"median of {args.runs} runs (each run a different seed); times in ms")
    hdr = (f"{'kind':>7} {'obstacles':>9} {'vertices':>8} {'nodes':>6} {'expanded':>8} {'prep':>8} "
           f"{'query':>8} {'prep+query':>10} {'(min)':>8} {'bends':>5}")
    print(hdr)
    print("-" * len(hdr))
    rows = [(n, False) for n in args.sizes] + [(n, True) for n in args.circle_sizes]
    for n, circles in rows:
        prep, query, total, stats = [], [], [], []
        for seed in range(args.runs):
            sc = random_convex_scene(n, seed, circles)
            t0 = time.perf_counter()
            vg = prepare_shortest_paths(sc)
            t1 = time.perf_counter()
            length, path = vg.query(sc.start, sc.goal)
            t2 = time.perf_counter()
            prep.append(t1 - t0)
            query.append(t2 - t1)
            total.append(t2 - t0)
            stats.append((sum(len(o.shell) for o in sc.obstacles), len(vg.nodes), vg.last_expanded, len(path) - 2))
        med = [int(statistics.median(s[k] for s in stats)) for k in range(4)]
        kind = "circles" if circles else "convex"
        print(f"{kind:>7} {n:>9} {med[0]:>8} {med[1]:>6} {med[2]:>8} {1e3 * statistics.median(prep):>8.2f} "
              f"{1e3 * statistics.median(query):>8.2f} {1e3 * statistics.median(total):>10.2f} "
              f"{1e3 * min(total):>8.2f} {med[3]:>5}")
    if args.peer_runs:
        bench_peer(100, args.peer_runs)
    if args.maps:
        bench_maps(args.maps, args.queries, args.map_runs, args.full, args.check)


if __name__ == "__main__":
    main()
