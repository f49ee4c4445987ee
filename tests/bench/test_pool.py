"""bugnav.bench.pool: the sweep's own worker processes (the faults - SIGKILL of the parent, killed
workers, signals - are tested through the command line in tests/bench/test_runner_faults.py)."""

from __future__ import annotations

import os
import signal
import sys
from pathlib import Path

import pytest

from bugnav.bench import pool as P
from bugnav.bench import results as R
from bugnav.bench.jobs import PlannedRun, SceneJob, died_record
from bugnav.bench.pool import WorkerPool
from bugnav.bench.runner import run_sweep
from bugnav.bench.suites import Suite, SuiteScene
from bugnav.world.scene import Scene
from tests.bench.fake_backend import FAKE_NAME, FakeBackend

LINUX = sys.platform.startswith("linux")
METHODS = ["fork", "forkserver"] if LINUX else [P.START_METHOD]


def _job(i: int) -> SceneJob:
    sc = Scene((0, 0), (10 + i, 0), [], name=f"sc{i}")
    r = PlannedRun(key=f"k{i}", suite="s", scene=sc.name, group="hand", scene_index=i, planner="greedy",
                   label="greedy", robot="point", complete=False, params={})
    return SceneJob(sc, [r])


@pytest.mark.parametrize("method", METHODS)
def test_the_pool_runs_every_task_once_in_other_processes_and_shuts_down(method):
    pool = WorkerPool(2, FAKE_NAME, died_record=died_record, start_method=method)
    truths, records = [], []
    try:
        pool.run([[_job(0), _job(1)], [_job(2)]], lambda job, info: truths.append(job.scene.name), records.append)
        pids = pool.pids()
        assert len(pids) == 2 and os.getpid() not in pids
    finally:
        pool.shutdown()
    assert sorted(truths) == ["sc0", "sc1", "sc2"]
    assert sorted(r["key"] for r in records) == ["k0", "k1", "k2"]
    assert all(type(r) is R.EncodedRecord for r in records)  # encoded by the workers
    records = [r.full() for r in records]
    assert {r["path_length"] for r in records} == {10.0, 11.0, 12.0}  # the fake's greedy: D, no obstacle
    assert not pool.deaths


def test_linux_forks_its_workers_from_the_sweep():
    assert P.START_METHOD == ("fork" if LINUX else P.START_METHOD)
    with pytest.raises(P.PoolError, match="'nonsense' is not available"):
        WorkerPool(1, FAKE_NAME, start_method="nonsense")


def test_the_status_word_round_trips_and_names_its_task():
    for forked in (True, False):
        st = P._Status(P._Status.new(P._context("spawn"), forked))
        assert st.get(0) is None  # never set
        st.set(7, 3, P.RUN, 5)
        assert st.get(7) == (3, P.RUN, 5)
        assert st.get(8) is None  # about another task
        st.set(2**20 + 7, 0xFFFF, P.LOAD, 0xFFFFFF)
        assert st.get(7) == (0xFFFF, P.LOAD, 0xFFFFFF)


class FdBackend(FakeBackend):
    """FAKE, whose runs also say which files the worker process has open (``/proc/self/fd``) and
    which signal handlers it has."""

    def run_point(self, scene, planner, **params):
        res = super().run_point(scene, planner, **params)
        fds = {}
        for fd in os.listdir("/proc/self/fd"):
            try:
                fds[fd] = os.readlink(f"/proc/self/fd/{fd}")
            except OSError:
                pass
        res.reason = repr((fds, signal.getsignal(signal.SIGTERM) == signal.SIG_DFL,
                           signal.getsignal(signal.SIGINT) == signal.SIG_IGN, os.getpid()))
        return res


FD_BACKEND = FdBackend()


@pytest.mark.skipif(not LINUX, reason="the fork start and /proc are Linux's")
def test_a_forked_worker_holds_neither_the_results_file_nor_its_lock(tmp_path):
    """The workers are forks of the sweep, which holds the results file and its lock open: a worker
    has let both go (they point at /dev/null), holds no file of the sweep's, and has default SIGTERM
    (the sweep's handler would raise in it) with SIGINT ignored."""
    out = tmp_path / "r.jsonl"
    extra = open(tmp_path / "other-file.txt", "w")  # a file the sweep has open: not the workers'
    try:
        suite = Suite("s", "s", tuple(SuiteScene(Scene((0, 0), (10 + i, 0), [], name=f"sc{i}"), f"sc{i}", "hand")
                                      for i in range(4)))
        run_sweep([suite], out, planners="greedy", jobs=2, backend="tests.bench.test_pool:FD_BACKEND",
                  chunk_runs=1)
    finally:
        extra.close()
    recs = R.read_results(out).records
    assert len(recs) == 4
    pids = set()
    for rec in recs:
        fds, term_default, int_ignored, pid = eval(rec["reason"])  # noqa: S307 - our own repr
        pids.add(pid)
        targets = set(fds.values())
        assert str(out) not in targets and str(R.lock_path(out)) not in targets
        assert str(tmp_path / "other-file.txt") not in targets
        assert not any(t.startswith(str(tmp_path)) for t in targets), targets
        # besides stdio: its two pipes, its exit sentinel, /dev/null and what it opened itself
        others = [t for fd, t in fds.items() if int(fd) > 2 and not t.startswith(("pipe:", "socket:", "/dev/null",
                                                                                    "anon_inode:", "/proc/"))]
        assert not [t for t in others if not t.startswith(str(Path(sys.prefix)))], others
        assert term_default and int_ignored
    assert os.getpid() not in pids and len(pids) >= 1


def test_every_preloaded_module_exists_and_the_point_warm_up_is_only_for_point_sweeps():
    """preload_here skips a module that fails to import (a worker then loads what it needs), so a
    misspelt name would go unnoticed: each one must import. "imports" leaves the kernels' warm-up
    (bugnav.bench.preload) out; "point" runs it - in a fresh process, where neither has been done."""
    import importlib
    import subprocess

    for name in P.PRELOAD:
        importlib.import_module(name)
    code = ("import sys; from bugnav.bench.pool import preload_here; preload_here('imports'); "
            "a = 'bugnav.bench.preload' in sys.modules; v = 'bugnav.sim.vehicle' in sys.modules; "
            "preload_here('point'); print(a, v, 'bugnav.bench.preload' in sys.modules)")
    got = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True)
    assert got.stdout.split() == ["False", "True", "True"], got.stderr


def _planned(scene: str, i: int, planner: str) -> PlannedRun:
    return PlannedRun(key=f"{scene}-{planner}", suite="s", scene=scene, group="hand", scene_index=i,
                      planner=planner, label=planner, robot="point", complete=False, params={})


def test_a_death_is_put_on_the_item_the_status_word_names_and_unsent_runs_are_redone():
    """Hand-built: a task of two decided scenes (two runs each); the sweep got sc0's truth and its
    first run. The word says what the worker was on; everything not received is redone, and only the
    named item is counted against (and, at the last attempt, recorded failed)."""
    jobs = [SceneJob(Scene((0, 0), (10 + i, 0), [], name=f"sc{i}"), [_planned(f"sc{i}", i, p) for p in ("a", "b")])
            for i in range(2)]
    pool = WorkerPool(1, FAKE_NAME, died_record=died_record, max_attempts=2)
    try:
        def task():
            t = P._Task(5, list(jobs))
            t.truth[0] = {"reachable": True, "optimal_length": 10.0}
            t.got[0] = 1
            return t

        def todo(rest):
            return [(j.source.name, [r.planner for r in j.runs]) for j in rest]

        failed: list[dict] = []
        # loading sc1: sc0's second run was finished but not sent - redone, not blamed
        rest = pool._after_death(task(), -9, failed.append, (1, P.LOAD, 0))
        assert todo(rest) == [("sc0", ["b"]), ("sc1", ["a", "b"])] and not failed
        assert pool.deaths[-1].endswith("during the loading of s/sc1 (attempt 1: retried)")
        rest = pool._after_death(task(), -9, failed.append, (1, P.LOAD, 0))  # again: both of sc1's runs fail
        assert todo(rest) == [("sc0", ["b"])]
        assert [r["scene"] for r in failed] == ["sc1", "sc1"]
        assert failed[0]["reason"] == ("error: the worker process died while loading the scene "
                                       "(killed by SIGKILL; 2 attempts)")
        failed.clear()
        # on run b of sc0, twice: only that run fails, with sc0's truth
        for _ in range(2):
            rest = pool._after_death(task(), -9, failed.append, (0, P.RUN, 1))
        assert todo(rest) == [("sc1", ["a", "b"])] and [r["planner"] for r in failed] == ["b"]
        assert failed[0]["reachable"] is True and failed[0]["optimal_length"] == 10.0
        # no word about this task (it died before its first item): the first run not received
        rest = pool._after_death(task(), -9, failed.append, None)
        assert pool.deaths[-1].endswith("during the run b on s/sc0 (attempt 3: recorded as failed)")
    finally:
        pool.shutdown()
