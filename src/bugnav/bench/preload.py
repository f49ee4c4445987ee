"""What a sweep loads before its first worker starts: the numba kernels of a point sweep, so that
every worker starts with them in memory.

The local worker pool (:mod:`bugnav.bench.pool`) imports :data:`bugnav.bench.pool.PRELOAD` once
before its first worker: on Linux in the sweep itself, which then forks each worker from that state
(:func:`bugnav.bench.pool.preload_here`), elsewhere in the forkserver it forks them from. This module
is the last of that list, and importing it runs :func:`warm` - one small generated scene prepared,
its ground truth and shortest path, and every point planner on it - so that numba initialises itself
and loads its kernels from the on-disk cache (or compiles them, once per install, with the notice of
:mod:`bugnav.geometry.jit`) once, instead of in each worker (about 0.65 s of CPU per worker on a
quiet core, half of it numba's own first-dispatch start-up). A failure here is never fatal: a worker
then loads what it needs itself. Nothing else imports this module.
"""

from __future__ import annotations

import time

__all__ = ["warm", "WARM_SECONDS"]


def warm() -> float:
    """Run what a point sweep runs, on one small scene; returns the seconds it took (``nan`` if it
    failed: the workers then load the kernels themselves)."""
    t0 = time.perf_counter()
    try:
        from bugnav.bench.backend import REAL
        from bugnav.scenes.polygon_fields import random_convex

        prep = REAL.prepare(random_convex(0, n=8, blockers=2, name="warm-up"))
        REAL.reachable(prep)
        REAL.shortest_path(prep)
        for name in REAL.registry().names(robot="point"):
            REAL.run_point(prep, name).to_dict()
    except Exception:  # noqa: BLE001 - a warm-up that fails only costs the workers their own loading
        return float("nan")
    return time.perf_counter() - t0


#: what :func:`warm` took when the module was imported (by the sweep or its forkserver)
WARM_SECONDS = warm()
