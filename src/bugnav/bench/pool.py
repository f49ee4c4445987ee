"""The local worker processes of a sweep: they die with the sweep, and a worker's death is noticed
run by run.

``concurrent.futures.ProcessPoolExecutor`` forks its workers (so they inherit every open descriptor,
the results file's lock included), keeps them alive when its parent is killed with SIGKILL, and
breaks the whole pool without saying which task killed a worker. This pool instead:

* starts workers with the ``spawn`` method: a fresh interpreter that inherits no descriptor but the
  two pipes it is given (no lock, no results file);
* makes every worker die with the sweep: on Linux a parent-death signal (``prctl(PR_SET_PDEATHSIG,
  SIGKILL)`` through ctypes, from the kernel, even while the worker is deep in a computation) and,
  everywhere, a watchdog thread that waits on a *lifeline* pipe whose only write end the parent holds:
  when the parent dies (by any signal), the pipe reads EOF and the worker exits at once;
* ignores SIGINT in the workers (a Ctrl-C reaches the whole process group; the parent stops them);
* loads each scene itself (a task holds scene *sources*; one :class:`~bugnav.bench.sources.SceneLoader`
  per worker, so each map is read once per worker), sends the runs' keys and waits for the parent's
  answer - which runs are left to do (``on_keys``) - before it computes anything on that scene;
* streams one message per finished ground truth and per finished run, so the parent writes results
  as they come, shows progress run by run, and knows, when a worker dies, exactly which item it was
  doing: that item (loading a scene, a run, or a scene's ground truth) is retried on a fresh worker,
  and after ``max_attempts`` deaths it is recorded ``failed`` with the reason; the rest of the task is
  redone.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from multiprocessing.connection import wait as wait_any
from typing import Any

from bugnav.errors import BugnavError

MAX_ATTEMPTS = 2  # deaths of a worker on one item before that item is recorded as failed
MAX_STARTUP_DEATHS = 3  # workers that die before they are ready: the environment is broken


class PoolError(BugnavError):
    """The worker processes cannot run (they fail to start or to load the backend)."""


# ------------------------------------------------------------------------------------------- worker


def _set_parent_death_signal() -> None:
    """Linux: ask the kernel to SIGKILL this process when its parent dies (no-op elsewhere)."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        PR_SET_PDEATHSIG = 1
        libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
    except (OSError, AttributeError):  # pragma: no cover - no libc / no prctl
        pass


def _watch_lifeline(lifeline: Any) -> None:
    """Block until the parent's end of the lifeline closes (the parent died), then exit at once."""
    try:
        lifeline.poll(None)
    except (OSError, EOFError):
        pass
    os._exit(70)


def _leave_forkserver_alive_pipe() -> None:
    """A forkserver child inherits the write end of the pipe by which the forkserver learns that the
    sweep is gone; closing it lets the forkserver exit with the sweep, and its exit kills this worker
    through the parent-death signal. (CPython internals: skipped if they are not there.)"""
    try:
        from multiprocessing import forkserver

        fs = forkserver._forkserver
        fd = fs._forkserver_alive_fd
    except (ImportError, AttributeError):
        return
    if isinstance(fd, int):
        with contextlib.suppress(OSError):
            os.close(fd)
        fs._forkserver_alive_fd = None


def worker_main(conn: Any, lifeline: Any, parent_pid: int, backend_name: str, keep_paths: bool) -> None:
    """A worker process: take tasks ``(task_id, [SceneJob])`` from ``conn`` until ``None``."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent = os.getppid()
    _set_parent_death_signal()
    if os.getppid() != parent:  # the parent died before the death signal was set
        os._exit(70)
    if parent != parent_pid:  # started by a forkserver: let it die with the sweep
        _leave_forkserver_alive_pipe()
    threading.Thread(target=_watch_lifeline, args=(lifeline,), daemon=True, name="lifeline").start()
    from bugnav.bench.backend import load_backend
    from bugnav.bench.jobs import _error_text, decided_runs, iter_runs, job_keys
    from bugnav.bench.sources import SceneLoader

    def send(msg: Any) -> None:
        try:
            conn.send(msg)
        except OSError:  # the parent is gone (its end of the pipe closed): leave without a word
            os._exit(70)

    try:
        backend = load_backend(backend_name)
    except Exception as exc:
        send(("fatal", f"cannot load the backend {backend_name!r}: {_error_text(exc)}"))
        return
    def recv() -> Any:
        try:
            return conn.recv()
        except (EOFError, OSError):
            os._exit(70)

    loader = SceneLoader()
    send(("ready", os.getpid()))
    while True:
        msg = recv()
        if msg is None:
            return
        tid, jobs = msg
        for ji, job in enumerate(jobs):
            scene, error, keys = job_keys(job, loader)
            runs = job.runs
            if not job.decided:  # the parent says which runs are left to do
                send(("keys", tid, ji, keys))
                answer = recv()
                if answer is None:
                    return
                runs = decided_runs(job, keys, answer[3])
            if not runs:
                continue

            def truth(info: dict[str, Any], ji: int = ji, tid: int = tid) -> None:
                send(("truth", tid, ji, info))

            for rec in iter_runs(scene, error, runs, backend, keep_paths, on_truth=truth,
                                 validated=job.source.validated_on_load):
                send(("run", tid, ji, rec))
        send(("done", tid))


# ------------------------------------------------------------------------------------------- parent


@dataclass
class _Task:
    id: int
    jobs: list[Any]  # SceneJob
    truth: dict[int, dict[str, Any]] = field(default_factory=dict)  # job index -> ground truth info
    got: dict[int, int] = field(default_factory=dict)  # job index -> records received


@dataclass
class _Worker:
    proc: Any
    conn: Any
    ready: bool = False
    task: _Task | None = None


PRELOAD = ["bugnav.bench.pool", "bugnav.bench.runner", "bugnav.bench.backend", "bugnav.sim.run",
           "bugnav.vehicle", "bugnav.optimal", "bugnav.world.reachability", "bugnav.world.validate",
           "bugnav.bench.sources", "bugnav.scenes.generators", "bugnav.scenes.library", "bugnav.io.scene_file",
           "bugnav.io.movingai", "bugnav.bench.preload"]  # the last one loads the point sweep's numba kernels


def _context() -> Any:
    """``forkserver`` where there is one (a fresh process that imports bugnav once, then forks each
    worker from that clean state: fast starts, no inherited descriptor, no import of the caller's
    ``__main__``), else ``spawn``."""
    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(PRELOAD)  # only used when this process starts its forkserver
        return ctx
    return multiprocessing.get_context("spawn")  # pragma: no cover - Windows


def _death_text(code: int | None) -> str:
    if code is None:
        return "it vanished"
    if code < 0:
        try:
            return f"killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit code {code}"


class WorkerPool:
    """``workers`` processes running scene jobs; see the module docstring.

    ``run(tasks, on_truth, on_record, on_idle, on_keys)`` calls ``on_keys(job, keys) -> indices``
    when a worker has loaded a job's scene whose runs have no keys yet (the indices of the runs left
    to do; default: all), ``on_truth(job, info)`` once per scene whose ground truth is done and
    ``on_record(record)`` once per run (a synthesized ``failed`` record when the run killed its worker
    ``max_attempts`` times), in the calling thread; ``on_idle()`` is called about every ``tick``
    seconds while waiting. It returns when every task is done.
    """

    def __init__(self, workers: int, backend_name: str, keep_paths: bool = False, *,
                 max_attempts: int = MAX_ATTEMPTS, tick: float = 0.25,
                 died_record: Callable[[Any, Any, dict[str, Any] | None, str], dict[str, Any]] | None = None,
                 note: Callable[[str], None] | None = None):
        self.n = max(1, int(workers))
        self.backend_name = backend_name
        self.keep_paths = keep_paths
        self.max_attempts = max(1, int(max_attempts))
        self.tick = tick
        self.died_record = died_record
        self.note = note
        self.ctx = _context()
        self._lifeline_r, self._lifeline_w = self.ctx.Pipe(duplex=False)
        self._workers: list[_Worker] = []
        self._startup_deaths = 0
        self.deaths: list[str] = []  # one line per worker death (for the sweep's notes)
        self.attempts: dict[tuple, int] = {}
        self._on_keys: Callable[[Any, list[str]], list[int]] | None = None

    # -- processes

    def _spawn(self) -> _Worker:
        parent_end, child_end = self.ctx.Pipe(duplex=True)
        proc = self.ctx.Process(target=worker_main, name="bugnav-bench-worker", daemon=True,
                                args=(child_end, self._lifeline_r, os.getpid(), self.backend_name,
                                      self.keep_paths))
        # SIGINT ignored while a worker (or the forkserver, on the first start) is started: the
        # disposition is inherited through exec and fork, so a Ctrl-C that reaches the whole process
        # group while a worker is still starting does not print a traceback from it
        restore = None
        if threading.current_thread() is threading.main_thread():
            restore = signal.signal(signal.SIGINT, signal.SIG_IGN)
        try:
            proc.start()
        finally:
            if restore is not None:
                signal.signal(signal.SIGINT, restore)
        child_end.close()
        w = _Worker(proc, parent_end)
        self._workers.append(w)
        return w

    def start(self) -> None:
        while len(self._workers) < self.n:
            self._spawn()

    def shutdown(self, graceful: bool = True) -> None:
        """Stop every worker: ask politely when ``graceful``, then SIGTERM, then SIGKILL."""
        workers, self._workers = self._workers, []
        if graceful:
            for w in workers:
                with contextlib.suppress(OSError, ValueError):
                    w.conn.send(None)
            deadline = time.monotonic() + 2.0
            for w in workers:
                w.proc.join(max(0.0, deadline - time.monotonic()))
        for w in workers:
            if w.proc.is_alive():
                with contextlib.suppress(OSError):
                    w.proc.terminate()
        deadline = time.monotonic() + 2.0
        for w in workers:
            w.proc.join(max(0.0, deadline - time.monotonic()))
            if w.proc.is_alive():
                with contextlib.suppress(OSError):
                    w.proc.kill()
                w.proc.join(1.0)
            with contextlib.suppress(OSError):
                w.conn.close()
            with contextlib.suppress(Exception):
                w.proc.close()
        with contextlib.suppress(OSError):
            self._lifeline_w.close()
        with contextlib.suppress(OSError):
            self._lifeline_r.close()

    def pids(self) -> list[int]:
        return [w.proc.pid for w in self._workers if w.proc.pid is not None]

    # -- running

    def run(self, tasks: Sequence[list[Any]], on_truth: Callable[[Any, dict[str, Any]], None],
            on_record: Callable[[dict[str, Any]], None], on_idle: Callable[[], None] | None = None,
            on_keys: Callable[[Any, list[str]], list[int]] | None = None) -> None:
        self._on_keys = on_keys
        queue: deque[_Task] = deque(_Task(i, list(jobs)) for i, jobs in enumerate(tasks) if jobs)
        next_id = len(tasks)
        self.start()
        while queue or any(w.task is not None for w in self._workers):
            for w in self._workers:
                if w.ready and w.task is None and queue:
                    t = queue.popleft()
                    try:
                        w.conn.send((t.id, t.jobs))
                        w.task = t
                    except OSError:  # it died meanwhile: its sentinel says so below
                        queue.appendleft(t)
            waitables = {}
            for w in self._workers:
                waitables[w.conn] = w
                waitables[w.proc.sentinel] = w
            ready = wait_any(list(waitables), timeout=self.tick)
            dead: list[_Worker] = []
            for obj in ready:
                w = waitables[obj]
                if w in dead:
                    continue
                if obj is w.conn:
                    if not self._drain(w, on_truth, on_record):
                        dead.append(w)
                else:
                    dead.append(w)
            for w in dead:
                self._drain(w, on_truth, on_record)  # what it sent before it died
                w.proc.join(1.0)
                if w.proc.is_alive():  # closed its pipe but lives on: make sure
                    w.proc.kill()
                    w.proc.join(1.0)
                code = w.proc.exitcode
                with contextlib.suppress(OSError):
                    w.conn.close()
                self._workers.remove(w)
                if not w.ready:
                    self._startup_deaths += 1
                    if self._startup_deaths >= MAX_STARTUP_DEATHS:
                        raise PoolError(
                            f"bench worker processes die at start-up ({_death_text(code)}); a script that "
                            "runs a sweep with jobs > 1 must keep its top level under `if __name__ == "
                            "'__main__':` (each worker starts fresh and imports it)")
                if w.task is not None:
                    rest = self._after_death(w.task, code, on_record)
                    if rest:
                        queue.appendleft(_Task(next_id, rest))
                        next_id += 1
                if queue or any(x.task is not None for x in self._workers):
                    self._spawn()
            if on_idle is not None:
                on_idle()

    def _drain(self, w: _Worker, on_truth: Callable, on_record: Callable) -> bool:
        """Handle every message waiting on ``w``'s pipe. False when the pipe is closed."""
        while True:
            try:
                if not w.conn.poll():
                    return True
                msg = w.conn.recv()
            except (EOFError, OSError):
                return False
            kind = msg[0]
            if kind == "keys":
                _, tid, ji, keys = msg
                t = w.task
                if t is None:
                    continue
                job = t.jobs[ji]
                todo = self._on_keys(job, keys) if self._on_keys is not None else list(range(len(keys)))
                from bugnav.bench.jobs import decided_runs

                t.jobs[ji] = job.with_runs(decided_runs(job, keys, todo))  # a retry needs no answer
                try:
                    w.conn.send(("todo", tid, ji, list(todo)))
                except OSError:  # it died meanwhile: its sentinel says so
                    return False
            elif kind == "ready":
                w.ready = True
            elif kind == "fatal":
                raise PoolError(msg[1])
            elif kind == "truth":
                _, _tid, ji, info = msg
                t = w.task
                if t is not None:
                    t.truth[ji] = info
                    on_truth(t.jobs[ji], info)
            elif kind == "run":
                _, _tid, ji, rec = msg
                t = w.task
                if t is not None:
                    t.got[ji] = t.got.get(ji, 0) + 1
                on_record(rec)
            elif kind == "done":
                w.task = None

    def _after_death(self, t: _Task, code: int | None, on_record: Callable) -> list[Any]:
        """The task ``t`` lost its worker: retry or fail the item it was on; return what remains."""
        why = _death_text(code)
        for ji, job in enumerate(t.jobs):
            done = t.got.get(ji, 0)
            if done < len(job.runs):
                break
        else:
            return []
        rest_runs = job.runs[done:]
        truth_done = ji in t.truth
        culprit = rest_runs[0]
        loading = not job.decided  # it died loading the scene (before the parent's answer)
        stage = "run" if truth_done else ("load" if loading else "truth")
        item = (stage, culprit.key, culprit.suite, culprit.scene)
        n = self.attempts[item] = self.attempts.get(item, 0) + 1
        what = {"run": f"run {culprit.label} on {culprit.suite}/{culprit.scene}",
                "truth": f"ground truth of {culprit.suite}/{culprit.scene}",
                "load": f"loading of {culprit.suite}/{culprit.scene}"}[stage]
        then = "retried" if n < self.max_attempts else "recorded as failed"
        text = f"a worker process died ({why}) during the {what} (attempt {n}: {then})"
        self.deaths.append(text)
        if self.note is not None:
            self.note(text)
        remaining = [job.with_runs(list(rest_runs))] + [
            j.with_runs(list(j.runs[t.got.get(k, 0):])) for k, j in enumerate(t.jobs) if k > ji]
        remaining = [j for j in remaining if j.runs]
        if n < self.max_attempts:
            return remaining
        # give up on the culprit: a failed record with the reason; the rest is redone
        reason_item = {"run": "while running it", "truth": "while computing the scene's ground truth",
                       "load": "while loading the scene"}[stage]
        reason = f"error: the worker process died {reason_item} ({why}; {n} attempts)"
        failed_runs = [culprit] if truth_done else list(rest_runs)
        for r in failed_runs:
            if self.died_record is not None:
                on_record(self.died_record(r, job.source, t.truth.get(ji), reason))
        first = remaining[0]
        left = [x for x in first.runs if x not in failed_runs]
        remaining = ([first.with_runs(left)] if left else []) + remaining[1:]
        return remaining
