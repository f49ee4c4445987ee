"""Compile (or load from numba's cache) every numba kernel bugnav has, once, where the user sees it.

``python -m bugnav.sim.warm`` (run by ``make install`` and ``make demo``) runs every registered planner
briefly on a small scene - the point planners with the grid-indexed contact query, the ranging robots'
ray casts, the vehicle's LIDAR and collision kernels - plus the shortest path and the validation
sweep, so that each kernel is compiled into numba's on-disk cache (the one-line notice of
:mod:`bugnav.geometry.jit` says when that happens). Later processes only load them; and no run counts
that either in its ``wall_time`` (``extra["compile_time"]``).
"""

from __future__ import annotations

import sys
import time

import numpy as np

from bugnav.geometry.jit import HAVE_NUMBA, NOTICE, compile_watch
from bugnav.world.scene import Obstacle, Scene

__all__ = ["warm_kernels", "main"]


def _scene() -> Scene:
    """A small scene with a few hundred edges (above the World's all-edges threshold, so the contact
    queries take the compiled scan, then the grid) and a wall across the M-line."""
    obstacles = [Obstacle.of([(4.0, -1.0), (6.0, -1.0), (6.0, 1.0), (4.0, 1.0)])]
    for k in range(70):  # small squares far below the M-line: 280 more edges
        x, y = 0.5 * (k % 35), -6.0 - 0.5 * (k // 35)
        obstacles.append(Obstacle.of([(x, y), (x + 0.2, y), (x + 0.2, y + 0.2), (x, y + 0.2)]))
    return Scene((0.0, 0.0), (10.0, 0.0), obstacles, name="warm-up")


def warm_kernels() -> dict[str, float]:
    """Run every kernel once; returns seconds per part (compiling or loading included)."""
    import bugnav
    from bugnav.geometry.tolerance import Tolerance
    from bugnav.world import validate as V

    times: dict[str, float] = {}
    prep = bugnav.prepare(_scene())
    t0 = time.perf_counter()
    scanning = bugnav.prepare(_scene())  # a world's first contact queries scan every edge
    scanning.world.warm_contact()
    prep.world.build_contact_index()  # then the grid: its build and walk
    prep.world.warm_contact()
    times["contact queries"] = time.perf_counter() - t0
    reg = bugnav.planners()
    for name in reg.names():
        t0 = time.perf_counter()
        kw = {"time_limit": 2.0} if reg.get(name).robot == "vehicle" else {}
        bugnav.run(prep, name, **kw)
        times[name] = time.perf_counter() - t0
    t0 = time.perf_counter()
    bugnav.shortest_path(prep)
    times["shortest_path"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    sc = _scene()
    tol = Tolerance.for_points(sc.points())
    V.sweep_certifies(V._Rings.of(sc, tol), tol)
    times["validation sweep"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    from bugnav.geometry.raycast import RayCaster

    RayCaster.for_world(prep.world).cast((0.0, 3.0), np.linspace(0.0, 6.0, 8))
    times["ray caster"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    from bugnav.scenes.generators import generate

    generate("random_convex", 0, 1)  # the placement kernel of the generators
    times["scene generation"] = time.perf_counter() - t0
    return times


def main(argv: list[str] | None = None) -> int:
    if not HAVE_NUMBA:
        print("bugnav: numba is not installed; the kernels run as numpy/Python", file=sys.stderr)
        return 0
    t0 = time.perf_counter()
    with compile_watch() as w:
        warm_kernels()
    total = time.perf_counter() - t0
    how = f"{NOTICE.compiled} compiled" if NOTICE.compiled else "all loaded from the cache"
    print(f"bugnav: numba kernels ready ({how}; {total:.1f} s, {w.seconds:.1f} s of it in numba)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
