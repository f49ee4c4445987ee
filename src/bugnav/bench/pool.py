"""The local worker processes of a sweep: they die with the sweep, and a worker's death is put on
the one item it was doing.

``concurrent.futures.ProcessPoolExecutor`` forks its workers (so they inherit every open descriptor,
the results file's lock included), keeps them alive when its parent is killed with SIGKILL, and
breaks the whole pool without saying which task killed a worker. This pool instead:

* on Linux *forks* each worker from the sweep itself (:data:`START_METHOD` ``"fork"``): the worker
  starts in milliseconds with every module the sweep has imported, so no second interpreter imports
  bugnav and numba (the forkserver's 1.2-1.3 s of CPU, which made ``-j 2`` slower than two cores and
  its first result late). A fork copies the sweep's descriptors and only its calling thread, so the
  worker first makes itself clean (:func:`_clean_after_fork`): every descriptor but its two pipes and
  stdio is pointed at ``/dev/null`` (the results file and its lock are not held by any worker; a
  stale object that closes an old descriptor closes a ``/dev/null``, never a file the worker opened
  since), SIGTERM/SIGHUP go back to their defaults and the signal mask is emptied, and
  ``sys.stdout``/``sys.stderr`` are new objects (a lock that the sweep's progress thread held at the
  fork is not the worker's). Nothing else of the sweep's other threads is touched by a worker: it
  runs only :func:`worker_main` (the planners and numba's kernels, loaded from numba's on-disk cache
  by the worker itself; bugnav starts no numba thread pool before a sweep's workers) and leaves by
  ``os._exit`` (no inherited ``atexit`` handler, no second flush of the sweep's buffers). The sweep's
  objects are frozen out of the garbage collector while it forks (``gc.freeze``), so a worker's
  collections do not copy the sweep's memory page by page;
* elsewhere starts workers with the ``forkserver`` (or ``spawn``) method: a fresh interpreter that
  inherits no descriptor but the two pipes it is given (its preload, :data:`PRELOAD`, imports bugnav
  and warms the point sweep's kernels once);
* makes every worker die with the sweep: on Linux a parent-death signal (``prctl(PR_SET_PDEATHSIG,
  SIGKILL)`` through ctypes, from the kernel, even while the worker is deep in a computation) and,
  everywhere, a watchdog thread that waits on a *lifeline* pipe whose only write end the parent holds:
  when the parent dies (by any signal), the pipe reads EOF and the worker exits at once;
* ignores SIGINT in the workers (a Ctrl-C reaches the whole process group; the parent stops them);
* loads each scene itself (a task holds scene *sources*; one :class:`~bugnav.bench.sources.SceneLoader`
  per worker, so each map is read once per worker), sends the runs' keys and waits for the parent's
  answer - which runs are left to do (``on_keys``) - before it computes anything on that scene;
* sends each ground truth as soon as it is done and the finished runs in batches (one message per
  scene, at least every :data:`BATCH_SECONDS`, a worker's first run at once), so the parent writes
  results as they come and shows progress without waking up for every run; before each item (loading
  a scene, its ground truth, a run) the worker writes what it is doing into a word of memory shared
  with the parent (:class:`_Status`), so when a worker dies the parent knows exactly which item it was
  on: that item is retried on a fresh worker, and after ``max_attempts`` deaths it is recorded
  ``failed`` with the reason; the rest of the task - the runs finished but not yet sent included - is
  redone.
"""

from __future__ import annotations

import contextlib
import gc
import math
import multiprocessing
import os
import signal
import sys
import threading
import time
import warnings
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


BATCH_SECONDS = 0.1  # a worker sends its finished runs at least this often (and at each scene's end)

LOAD, TRUTH, RUN = 1, 2, 3  # what a worker is doing (see _Status)


class _Status:
    """What a worker is doing now - ``(task id, job index, stage, run index)`` - in one 64-bit word
    of memory shared with the parent, written before each item: a single aligned store, so a worker
    killed at any instant leaves a whole word. The worker sends its finished runs in batches (one
    message per scene, or per ``BATCH_SECONDS``), so when it dies the parent cannot tell from the
    records it got which item killed it; this word says, and the runs finished but not yet sent are
    redone without being blamed. ``mem``: a ctypes ``c_int64`` array of one (shared)."""

    def __init__(self, mem: Any):
        self.mem = mem

    @staticmethod
    def new(ctx: Any, forked: bool) -> Any:
        if forked:  # anonymous shared memory, inherited by the fork
            import ctypes
            import mmap

            return (ctypes.c_int64 * 1).from_buffer(mmap.mmap(-1, 8))
        return ctx.RawArray("q", 1)  # passed to a spawned / forkserver worker

    def set(self, tid: int, ji: int, stage: int, ri: int) -> None:
        if self.mem is not None:
            self.mem[0] = ((tid & 0xFFFFF) << 42) | (min(ji, 0xFFFF) << 26) | (stage << 24) | min(ri, 0xFFFFFF)

    def get(self, tid: int) -> tuple[int, int, int] | None:
        """``(job index, stage, run index)`` if the word is about task ``tid``, else None."""
        if self.mem is None:
            return None
        v = int(self.mem[0])
        if v == 0 or (v >> 42) != (tid & 0xFFFFF):
            return None
        return (v >> 26) & 0xFFFF, (v >> 24) & 0x3, v & 0xFFFFFF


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


def _clean_after_fork(keep: Sequence[int]) -> None:
    """In a worker forked from the sweep: hold no descriptor of the sweep's but stdio and ``keep``
    (each other one now refers to ``/dev/null``), default SIGTERM/SIGHUP, an empty signal mask, and
    stdout/stderr objects of its own (see the module docstring)."""
    for s in (signal.SIGTERM, getattr(signal, "SIGHUP", None)):
        if s is not None:
            signal.signal(s, signal.SIG_DFL)
    with contextlib.suppress(AttributeError, OSError, ValueError):
        signal.pthread_sigmask(signal.SIG_SETMASK, set())
    keep_set = {0, 1, 2, *keep}
    try:
        fds = sorted(int(x) for x in os.listdir("/proc/self/fd"))
    except OSError:  # pragma: no cover - no /proc: every descriptor up to the soft limit
        import resource

        fds = list(range(3, min(resource.getrlimit(resource.RLIMIT_NOFILE)[0], 4096)))
    null = os.open(os.devnull, os.O_RDWR | os.O_CLOEXEC)
    for fd in fds:
        if fd in keep_set or fd == null:
            continue
        try:
            os.fstat(fd)
        except OSError:  # not open (the listing's own descriptor, already closed)
            continue
        with contextlib.suppress(OSError):
            os.dup2(null, fd, inheritable=False)  # the file it was (results, lock, a pipe) is let go
    for name, fd in (("stdout", 1), ("stderr", 2)):
        old = getattr(sys, name, None)
        enc = getattr(old, "encoding", None) or "utf-8"
        with contextlib.suppress(OSError, ValueError):
            setattr(sys, name, open(fd, "w", encoding=enc, errors="backslashreplace", closefd=False,
                                    buffering=1))


def worker_main(conn: Any, lifeline: Any, parent_pid: int, backend_name: str, keep_paths: bool,
                status_mem: Any = None, forked_keep: Sequence[int] | None = None) -> None:
    """A worker process: take tasks ``(task_id, [SceneJob])`` from ``conn`` until ``None``.
    ``forked_keep``: started by a plain fork of the sweep (:class:`_ForkedProcess`), which needs these
    descriptors kept besides the pipes; everything else it inherited is cleaned up first."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent = os.getppid()
    if forked_keep is not None:
        _clean_after_fork([conn.fileno(), lifeline.fileno(), *forked_keep])
    _set_parent_death_signal()
    if os.getppid() != parent:  # the parent died before the death signal was set
        os._exit(70)
    if parent != parent_pid:  # started by a forkserver: let it die with the sweep
        _leave_forkserver_alive_pipe()
    threading.Thread(target=_watch_lifeline, args=(lifeline,), daemon=True, name="lifeline").start()
    status = _Status(status_mem)
    from bugnav.bench.backend import load_backend
    from bugnav.bench.jobs import _error_text, decided_runs, iter_runs, job_keys
    from bugnav.bench.results import EncodedRecord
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
    buf: list[tuple[int, dict[str, Any]]] = []  # finished runs not sent yet: (job index, record)
    t_buf = -math.inf  # the worker's first run is sent at once (the sweep's first result)

    def flush(tid: int) -> None:
        if buf:
            send(("runs", tid, list(buf)))
            buf.clear()

    while True:
        msg = recv()
        if msg is None:
            return
        tid, jobs = msg
        for ji, job in enumerate(jobs):
            status.set(tid, ji, LOAD, 0)
            scene, error, keys = job_keys(job, loader)
            runs = job.runs
            if not job.decided:  # the parent says which runs are left to do
                flush(tid)  # the runs of the jobs before first, so it is never waiting for them
                send(("keys", tid, ji, keys))
                answer = recv()
                if answer is None:
                    return
                runs = decided_runs(job, keys, answer[3])
            if not runs:
                continue
            status.set(tid, ji, TRUTH, 0)

            def truth(info: dict[str, Any], ji: int = ji, tid: int = tid) -> None:
                flush(tid)
                send(("truth", tid, ji, info))  # at once: a run that kills the worker has it
                status.set(tid, ji, RUN, 0)

            for ri, rec in enumerate(iter_runs(scene, error, runs, backend, keep_paths, on_truth=truth,
                                               validated=job.source.validated_on_load)):
                status.set(tid, ji, RUN, ri + 1)
                if not buf and t_buf != -math.inf:
                    t_buf = time.monotonic()
                buf.append((ji, EncodedRecord.of(rec)))  # encoded here, on the worker's core
                if time.monotonic() - t_buf >= BATCH_SECONDS:
                    flush(tid)
                    t_buf = 0.0
        flush(tid)
        send(("done", tid))


# ------------------------------------------------------------------------------------------- parent


class _ForkedProcess:
    """A worker started by ``os.fork()`` of the sweep (Linux), with the part of the
    ``multiprocessing.Process`` interface the pool uses. ``sentinel`` reads EOF when the worker has
    exited (the write end of its pipe is the worker's only); the worker leaves by ``os._exit``."""

    def __init__(self, target: Callable[..., None], args: tuple[Any, ...]):
        self._target, self._args = target, args
        self.pid: int | None = None
        self.sentinel: int | None = None
        self.exitcode: int | None = None

    def start(self) -> None:
        r, w = os.pipe()
        for stream in (sys.stdout, sys.stderr):  # nothing buffered here is written twice
            with contextlib.suppress(Exception):
                stream.flush()
        pid = os.fork()
        if pid == 0:  # the worker
            code = 1
            try:
                os.close(r)
                self._target(*self._args, [w])
                code = 0
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else 1
            except BaseException:
                with contextlib.suppress(Exception):
                    import traceback

                    traceback.print_exc()
                    sys.stderr.flush()
            finally:
                os._exit(code)
        os.close(w)
        self.pid, self.sentinel = pid, r

    def _reap(self, flags: int) -> bool:
        if self.exitcode is not None:
            return True
        if self.pid is None:
            return False
        try:
            pid, status = os.waitpid(self.pid, flags)
        except ChildProcessError:  # reaped elsewhere: its status is lost
            self.exitcode = -1
            return True
        if pid == 0:
            return False
        self.exitcode = os.waitstatus_to_exitcode(status)
        return True

    def join(self, timeout: float | None = None) -> None:
        if self.sentinel is None or self._reap(os.WNOHANG):
            return
        if wait_any([self.sentinel], timeout):
            self._reap(0)

    def is_alive(self) -> bool:
        return self.pid is not None and not self._reap(os.WNOHANG)

    def _signal(self, sig: int) -> None:
        if self.pid is not None and not self._reap(os.WNOHANG):
            with contextlib.suppress(ProcessLookupError):
                os.kill(self.pid, sig)

    def terminate(self) -> None:
        self._signal(signal.SIGTERM)

    def kill(self) -> None:
        self._signal(signal.SIGKILL)

    def close(self) -> None:
        if self.sentinel is not None:
            with contextlib.suppress(OSError):
                os.close(self.sentinel)
            self.sentinel = None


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
    status: _Status = field(default_factory=lambda: _Status(None))
    ready: bool = False
    task: _Task | None = None


PRELOAD = ["bugnav.bench.pool", "bugnav.bench.runner", "bugnav.bench.backend", "bugnav.sim.run",
           "bugnav.sim.vehicle", "bugnav.optimal", "bugnav.world.reachability", "bugnav.world.validate",
           "bugnav.bench.sources", "bugnav.scenes.generators", "bugnav.scenes.library", "bugnav.io.scene_file",
           "bugnav.io.movingai", "bugnav.bench.preload"]  # the last one loads the point sweep's numba kernels


#: how the pool starts its workers by default: ``"fork"`` on Linux (see the module docstring),
#: else ``"forkserver"`` where there is one, else ``"spawn"``
START_METHOD = ("fork" if sys.platform.startswith("linux") else
                "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn")


def _context(method: str) -> Any:
    """The multiprocessing context of ``method``: ``fork`` (Linux: a fork of the sweep, which the
    worker cleans up), ``forkserver`` (a fresh process that imports bugnav once, then forks each
    worker from that clean state: no inherited descriptor, no import of the caller's ``__main__``)
    or ``spawn``."""
    if method not in multiprocessing.get_all_start_methods():
        raise PoolError(f"worker start method {method!r} is not available here")
    ctx = multiprocessing.get_context("spawn" if method == "fork" else method)  # fork: for its Pipe only
    if method == "forkserver":
        ctx.set_forkserver_preload(PRELOAD)  # only used when this process starts its forkserver
    return ctx


def preload_here(what: str = "point") -> None:
    """Before the first fork: import :data:`PRELOAD` in the sweep itself and, for ``"point"``, warm the
    point sweep's kernels (:mod:`bugnav.bench.preload`), so that every worker forked from it starts
    with them instead of loading its own copy (``"imports"``: the modules only, e.g. for a sweep of
    vehicle planners alone). A module that fails to import is left to the workers."""
    import importlib

    for name in PRELOAD if what == "point" else PRELOAD[:-1]:
        with contextlib.suppress(Exception):
            importlib.import_module(name)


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
    ``max_attempts`` times), in the calling thread - a run's record as a
    :class:`~bugnav.bench.results.EncodedRecord` (the fields the sweep reads, and the whole record
    encoded by the worker: ``record.full()``); ``on_idle()`` is called about every ``tick``
    seconds while waiting. It returns when every task is done.

    ``start_method``: ``fork``, ``forkserver`` or ``spawn`` (default :data:`START_METHOD`).
    ``preload``: what a forking pool loads in this process before its first fork (see
    :func:`preload_here`): ``"point"``, ``"imports"``, None, or ``"auto"`` - ``"point"`` for the real
    backend, nothing for another.
    """

    def __init__(self, workers: int, backend_name: str, keep_paths: bool = False, *,
                 max_attempts: int = MAX_ATTEMPTS, tick: float = 0.25,
                 died_record: Callable[[Any, Any, dict[str, Any] | None, str], dict[str, Any]] | None = None,
                 note: Callable[[str], None] | None = None, start_method: str | None = None,
                 preload: str | None = "auto"):
        self.n = max(1, int(workers))
        if preload == "auto":  # the real backend's point kernels; nothing for another backend
            from bugnav.bench.backend import DEFAULT_BACKEND

            preload = "point" if backend_name == DEFAULT_BACKEND else None
        self.preload = preload
        self.backend_name = backend_name
        self.keep_paths = keep_paths
        self.max_attempts = max(1, int(max_attempts))
        self.tick = tick
        self.died_record = died_record
        self.note = note
        self.start_method = start_method or START_METHOD
        self.ctx = _context(self.start_method)
        self._lifeline_r, self._lifeline_w = self.ctx.Pipe(duplex=False)
        self._workers: list[_Worker] = []
        self._startup_deaths = 0
        self.deaths: list[str] = []  # one line per worker death (for the sweep's notes)
        self.attempts: dict[tuple, int] = {}
        self._on_keys: Callable[[Any, list[str]], list[int]] | None = None
        self._preloaded = False

    # -- processes

    def _spawn(self) -> _Worker:
        parent_end, child_end = self.ctx.Pipe(duplex=True)
        forked = self.start_method == "fork"
        mem = _Status.new(self.ctx, forked)
        args = (child_end, self._lifeline_r, os.getpid(), self.backend_name, self.keep_paths, mem)
        proc: Any
        if forked:
            proc = _ForkedProcess(worker_main, args)
        else:
            proc = self.ctx.Process(target=worker_main, name="bugnav-bench-worker", daemon=True, args=args)
        # SIGINT ignored while a worker (or the forkserver, on the first start) is started: the
        # disposition is inherited through exec and fork, so a Ctrl-C that reaches the whole process
        # group while a worker is still starting does not print a traceback from it
        restore = None
        if threading.current_thread() is threading.main_thread():
            restore = signal.signal(signal.SIGINT, signal.SIG_IGN)
        try:
            froze = forked and gc.get_freeze_count() == 0
            if froze:
                gc.freeze()  # the sweep's objects are left out of the worker's collections
            try:
                with warnings.catch_warnings():
                    # Python 3.12+ warns of a fork while other threads run (the CLI's progress
                    # thread): the worker does not touch what they hold (see the module docstring)
                    warnings.filterwarnings("ignore", category=DeprecationWarning, message=".*fork")
                    proc.start()
            finally:
                if froze:
                    gc.unfreeze()
        finally:
            if restore is not None:
                signal.signal(signal.SIGINT, restore)
        child_end.close()
        w = _Worker(proc, parent_end, _Status(mem))
        self._workers.append(w)
        return w

    def start(self) -> None:
        if self.start_method == "fork" and self.preload and not self._preloaded:
            self._preloaded = True
            preload_here(self.preload)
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
                with contextlib.suppress(Exception):  # its sentinel's descriptor
                    w.proc.close()
                self._workers.remove(w)
                if not w.ready:
                    self._startup_deaths += 1
                    if self._startup_deaths >= MAX_STARTUP_DEATHS:
                        raise PoolError(
                            f"bench worker processes die at start-up ({_death_text(code)}); a script that "
                            "runs a sweep with jobs > 1 must keep its top level under `if __name__ == "
                            "'__main__':` (each worker starts fresh and imports it)")
                if w.task is not None:
                    rest = self._after_death(w.task, code, on_record, w.status.get(w.task.id))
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
            elif kind == "runs":
                t = w.task
                for ji, rec in msg[2]:
                    if t is not None:
                        t.got[ji] = t.got.get(ji, 0) + 1
                    on_record(rec)
            elif kind == "done":
                w.task = None

    def _after_death(self, t: _Task, code: int | None, on_record: Callable,
                     status: tuple[int, int, int] | None = None) -> list[Any]:
        """The task ``t`` lost its worker: retry or fail the item it was on; return what remains.

        ``status``: what the worker said it was doing (:class:`_Status`): ``(job index, stage, run
        index)``. The item is that one; the runs before it that were finished but not yet sent are
        redone without blame. Without a status (it died before its first item of the task), the item
        is the first run not received."""
        why = _death_text(code)
        for ji, job in enumerate(t.jobs):
            done = t.got.get(ji, 0)
            if done < len(job.runs):
                break
        else:
            return []
        # what is left: every run not received, from the first such job on
        remaining = [j.with_runs(list(j.runs[t.got.get(k, 0):])) for k, j in enumerate(t.jobs) if k >= ji]
        remaining = [j for j in remaining if j.runs]
        cji, cdone = ji, done
        loading = not job.decided  # it died loading the scene (before the parent's answer)
        truth_done = ji in t.truth
        if status is not None:
            sji, stage_code, sri = status
            if sji < len(t.jobs) and (sji > ji or (sji == ji and (stage_code != RUN or sri >= done))):
                cji = sji
                cjob = t.jobs[sji]
                cdone = t.got.get(sji, 0)
                loading = stage_code == LOAD
                truth_done = stage_code == RUN or (stage_code == TRUTH and sji in t.truth)
                if stage_code == RUN and sri < len(cjob.runs):
                    cdone = max(cdone, sri)
                elif stage_code == RUN:  # past its last run: the next item had not begun
                    cji, cdone, loading, truth_done = ji, done, not job.decided, ji in t.truth
        job = t.jobs[cji]
        rest_runs = job.runs[cdone:]
        culprit = rest_runs[0]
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
        if n < self.max_attempts:
            return remaining
        # give up on the culprit: a failed record with the reason; the rest is redone
        reason_item = {"run": "while running it", "truth": "while computing the scene's ground truth",
                       "load": "while loading the scene"}[stage]
        reason = f"error: the worker process died {reason_item} ({why}; {n} attempts)"
        failed_runs = [culprit] if truth_done else list(rest_runs)
        for r in failed_runs:
            if self.died_record is not None:
                on_record(self.died_record(r, job.source, t.truth.get(cji), reason))
        out = []
        for j in remaining:
            if j.source is job.source:
                j = j.with_runs([x for x in j.runs if x not in failed_runs])
            if j.runs:
                out.append(j)
        return out
