"""Static pictures: time to draw and save the demo's pictures, `bugnav show` on big maps, and the free
area (bugnav.viz.plot.free_area, from the obstacles' rings) against the shapely overlay it replaced.

    .venv/bin/python benchmarks/bench_plots.py            # median of 3 runs per row
    .venv/bin/python benchmarks/bench_plots.py --repeat 5

The overlay and the ring method are timed interleaved in one run (the ratio is the number to read on a
shared machine). The big-map rows need the shared data folder ($BUGNAV_DATA or <project>/../shared/data)
and are left out without it; the polygon-field rows need nothing.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, os.path.dirname(__file__))

from common import ArgumentParser, median_time, polygon_field, positive_int, table  # noqa: E402

import bugnav  # noqa: E402
from bugnav.scenes.library import load_builtin  # noqa: E402
from bugnav.viz.plot import free_area, plot_scene, plot_scene_comparison, save  # noqa: E402


def data_dir() -> Path:
    env = os.environ.get("BUGNAV_DATA")
    return Path(env) if env else Path(__file__).resolve().parents[1].parent / "shared" / "data"


def overlay_bounds(scene):
    """The old way: overlay the box with every obstacle (shapely), find the S and T components."""
    import shapely
    from shapely.geometry import Point

    from bugnav.world.shapes import free_space

    free = free_space(scene)
    comps = list(getattr(free, "geoms", [free]))
    cs = next(c for c in comps if c.covers(Point(scene.start)))
    ct = next(c for c in comps if c.covers(Point(scene.goal)))
    return shapely.union_all([cs, ct]).bounds


def interleaved(f, g, repeat: int) -> tuple[float, float]:
    """Medians of f and g, timed alternately (f, g, f, g, ...) after one warm-up each."""
    f(), g()
    tf, tg = [], []
    for _ in range(repeat):
        for fn, ts in ((f, tf), (g, tg)):
            t0 = time.perf_counter()
            fn()
            ts.append(time.perf_counter() - t0)
    return sorted(tf)[len(tf) // 2], sorted(tg)[len(tg) // 2]


def big_scenes() -> list:
    out = [polygon_field(n_edges=n) for n in (1000, 10000)]
    d = data_dir() / "movingai"
    if (d / "random512-10-0.map").is_file():
        from bugnav.io.movingai import load_movingai

        out.append(load_movingai(d / "random512-10-0.map", limit=1)[0])
    return out


def main() -> None:
    ap = ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=positive_int, default=3)
    args = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="bench-plots-")
    specs = [s for s in bugnav.planners() if s.robot == "point"]

    rows = []
    for name in ("block", "maze", "bug2_worst"):
        sc = load_builtin(name)
        results = [bugnav.run(sc, s.name) for s in specs]
        for k in (3, len(results)):
            t = median_time(lambda sc=sc, r=results[:k], f=f"{tmp}/{name}.png": plot_scene_comparison(sc, r, out=f),
                            repeat=args.repeat)
            rows.append([name, f"{k} runs ({'one map' if k <= 3 else 'panels'})", t * 1e3])
    print("Demo pictures: plot_scene_comparison + save (PNG), ms, median of", args.repeat)
    print(table(["scene", "picture", "ms"], rows))

    rows = []
    for sc in big_scenes():
        n_vertices = sum(len(r) for o in sc.obstacles for r in o.rings)
        t_rings, t_overlay = interleaved(lambda sc=sc: free_area(sc), lambda sc=sc: overlay_bounds(sc), args.repeat)
        t_show = median_time(lambda sc=sc: save(plot_scene(sc), f"{tmp}/show.png"), repeat=args.repeat, warmup=0)
        rows.append([sc.name, len(sc.obstacles), n_vertices, t_rings * 1e3, t_overlay * 1e3, t_overlay / t_rings,
                     t_show * 1e3])
    print()
    print("Big scenes: free area from the rings vs the shapely overlay (interleaved), and the whole "
          "`show` picture, ms")
    print(table(["scene", "obstacles", "vertices", "free_area ms", "overlay ms", "overlay / rings",
                 "show ms"], rows))


if __name__ == "__main__":
    main()
