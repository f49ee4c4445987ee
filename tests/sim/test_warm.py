"""bugnav.sim.warm: every kernel compiled once where the user sees it; compile time off the clock."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

import bugnav
from bugnav.geometry import jit
from bugnav.sim.warm import warm_kernels

pytestmark = pytest.mark.skipif(not jit.HAVE_NUMBA, reason="numba kernels")


def test_warm_runs_every_planner_and_kernel():
    times = warm_kernels()
    assert set(bugnav.planners().names()) <= set(times) and {"shortest_path", "validation sweep",
                                                              "ray caster", "scene generation"} <= set(times)


def test_a_fresh_cache_compiles_with_one_notice_and_keeps_it_off_the_wall_time(tmp_path):
    """With an empty numba cache, the first grid-indexed run compiles its kernel: one line on stderr,
    and not in wall_time - loaded before the clock, or, when the kernel first runs inside the loop
    (warm_contact disabled here), measured and moved to extra["compile_time"]; the next process loads
    the cache and prints nothing."""
    code = ("import bugnav, sys\n"
            "from bugnav.sim.warm import _scene\n"
            "from bugnav.world.world import World\n"
            "if sys.argv[1] == 'in-loop':\n"
            "    World.warm_contact = lambda self: None\n"
            "r = bugnav.run(_scene(), 'bug2')\n"
            "print(r.outcome, r.wall_time, r.extra.get('compile_time', 0.0))\n")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    env.pop("BUGNAV_QUIET", None)

    def child(mode):
        return subprocess.run([sys.executable, "-c", code, mode], capture_output=True, text=True, env=env,
                              check=True, timeout=900)

    first = child("in-loop")
    outcome, wall, compile_time = first.stdout.split()
    assert outcome == "reached" and float(compile_time) > 10 * float(wall) >= 0.0
    assert first.stderr.count("compiling numba kernels") == 1, first.stderr
    second = child("before-the-clock")
    assert "compiling" not in second.stderr and second.stdout.split()[0] == "reached"
    assert float(second.stdout.split()[2]) == 0.0  # loaded before the clock: nothing to move


def test_compile_watch_measures_a_compilation():
    import random

    src = f"def f_{random.randrange(10**9)}(x):\n    return x * 2.5 + {random.random()}\n"
    ns: dict = {}
    exec(src, ns)
    fn = jit.numba.njit(next(v for k, v in ns.items() if k.startswith("f_")))  # no cache: always compiles
    before = jit.NOTICE.compiled
    with jit.compile_watch() as w:
        fn(1.0)
    assert w.seconds > 0.0 and jit.NOTICE.compiled == before + 1
    with jit.compile_watch() as w2:
        fn(2.0)
    assert w2.seconds == 0.0
