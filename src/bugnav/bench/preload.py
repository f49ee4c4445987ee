"""What the sweep's forkserver loads before it forks its first worker: the numba kernels of a point
sweep, so that every worker starts with them in memory.

The local worker pool (:mod:`bugnav.bench.pool`) starts its workers from a forkserver that imports
:data:`bugnav.bench.pool.PRELOAD` once; this module is the last of that list, and importing it runs
:func:`warm` - one small generated scene prepared, its ground truth and shortest path, and every point
planner on it - so that numba loads its kernels from the on-disk cache (or compiles them, once per
install, with the notice of :mod:`bugnav.geometry.jit`) in the forkserver, once, instead of in each
worker (about half a second of CPU per worker on a quiet core). A failure here is never fatal: a
worker then loads what it needs itself. Nothing else imports this module.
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


#: what :func:`warm` took when the module was imported (by the forkserver)
WARM_SECONDS = warm()
