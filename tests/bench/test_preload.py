"""bugnav.bench.preload: the warm-up of the point sweep's numba kernels before the workers start."""

from __future__ import annotations

import math

from bugnav.bench import pool


def test_the_forkserver_imports_it_last_and_it_warms_the_point_sweep(monkeypatch):
    from bugnav.bench import preload
    from bugnav.bench.backend import REAL
    from bugnav.geometry.jit import HAVE_NUMBA, compile_watch

    assert pool.PRELOAD[-1] == "bugnav.bench.preload"
    assert math.isfinite(preload.WARM_SECONDS) and preload.WARM_SECONDS >= 0.0
    assert math.isfinite(preload.warm())
    if HAVE_NUMBA:  # after it, a point sweep's scene loads no kernel
        from bugnav.scenes.polygon_fields import random_convex

        with compile_watch() as w:
            prep = REAL.prepare(random_convex(5))
            REAL.reachable(prep)
            REAL.shortest_path(prep)
            for name in REAL.registry().names(robot="point"):
                REAL.run_point(prep, name)
        assert w.seconds == 0.0


def test_a_failing_warm_up_is_not_fatal(monkeypatch):
    from bugnav.bench import preload
    from bugnav.bench.backend import REAL

    def boom(*a, **k):
        raise RuntimeError("no")

    monkeypatch.setattr(REAL, "prepare", boom)
    assert math.isnan(preload.warm())
