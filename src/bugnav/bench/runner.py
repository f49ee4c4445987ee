"""The sweep: planners x scenes -> one JSON line per run in a results file, resumable.

:func:`run_sweep` plans every run (suite, scene, planner, parameters), takes the results file's lock,
reads the file, groups the scenes into chunks and runs the chunks: in this process (``jobs=1``), on
bugnav's own local worker processes (:mod:`bugnav.bench.pool`), or on an Executor (Dask). Scenes
travel as sources (:mod:`bugnav.bench.sources`) and are loaded where they run: the worker loads a
scene, computes its runs' keys (a hash of the scene's content) and asks the sweep which runs are left
to do (:class:`_Decider`: the entries the file holds are skipped, a computation the file or this
sweep already has is copied); then it computes the ground truth (:func:`bugnav.reachable`) and the
shortest path once, then every planner run left on that scene, and streams the finished records
back; the parent alone writes them (in batches, each one write + fsync), counts them and reports
progress phase by phase (:class:`SweepProgress`).

Size: one module because a sweep is one state machine over one results file - lock, read, plan,
executor, signals, progress and the sink share its state; the per-scene work is in
:mod:`bugnav.bench.jobs` and the worker processes in :mod:`bugnav.bench.pool`.
"""

from __future__ import annotations

import contextlib
import math
import os
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import Executor, Future
from dataclasses import dataclass, field
from typing import Any

from bugnav.bench.backend import DEFAULT_BACKEND, load_backend
from bugnav.bench.jobs import (  # noqa: F401  (re-exported: what a sweep is made of)
    FAILED,
    REACHED,
    PlannedRun,
    SceneJob,
    _error_text,
    decided_runs,
    died_record,
    iter_runs,
    iter_scene_job,
    job_keys,
    keys_chunk,
    run_chunk,
    run_scene_job,
)
from bugnav.bench.results import (
    EncodedRecord,
    ResultsError,
    ResultsWriteError,
    ResultsWriter,
    read_results,
    signals_held,
)
from bugnav.bench.sources import SceneLoader
from bugnav.bench.suites import Suite
from bugnav.errors import BugnavError

POINT = "point"
VEHICLE = "vehicle"
DIRECTIONS = ("default", "left", "right", "both")
# run_vehicle's own parameters that --param may set for a vehicle planner besides its defaults
VEHICLE_RUN_PARAMS = ("dt", "time_limit", "goal_radius")


class SweepError(BugnavError, ValueError):
    """The sweep's options are invalid (unknown planner or parameter, bad executor, ...)."""


@dataclass
class SweepStats:
    planned: int = 0  # runs the suites x planners describe
    skipped: int = 0  # already in the results file
    copied: int = 0  # the same computation was in the file (or this sweep) under another suite/scene
    computed: int = 0  # runs done now
    failed: int = 0  # of the computed runs: outcome failed (errors included)
    errors: int = 0  # of the failed: the planner raised an exception
    chunks: int = 0
    elapsed: float = 0.0
    notes: list[str] = field(default_factory=list)


# ------------------------------------------------------------------------------------------ planning


def takes_direction(spec: Any) -> bool:
    """A planner takes a local direction if its constructor has a ``direction`` parameter."""
    return "direction" in spec.parameters()


def select_planners(registry: Any, planners: str | Sequence[str]) -> list[str]:
    """``all`` | ``point`` | ``vehicle`` | ``a,b,c`` (or a sequence of names) -> registry names."""
    if isinstance(planners, str):
        text = planners.strip().lower()
        if text in ("all", ""):
            return list(registry.names())
        if text in (POINT, VEHICLE):
            return list(registry.names(robot=text))
        names = [p.strip() for p in text.split(",") if p.strip()]
    else:
        names = [p.strip().lower() for p in planners]
    out: list[str] = []
    for n in names:
        try:
            spec = registry.get(n)
        except KeyError:
            known = ", ".join(registry.names())
            raise SweepError(f"--planners: unknown planner {n!r}; known planners: {known}") from None
        if spec.name not in out:
            out.append(spec.name)
    if not out:
        raise SweepError("--planners: no planner selected")
    return out


def parse_param_overrides(items: Iterable[str]) -> dict[str, dict[str, Any]]:
    """``PLANNER.KEY=VALUE`` (or ``KEY=VALUE`` for every planner that has KEY) -> nested dict.
    VALUE is read as JSON when it parses (``3``, ``0.5``, ``true``, ``"x"``), else as a string."""
    import json

    out: dict[str, dict[str, Any]] = {}
    for item in items:
        lhs, eq, rhs = item.partition("=")
        if not eq or not lhs.strip():
            raise SweepError(f"--param {item!r}: expected PLANNER.KEY=VALUE or KEY=VALUE")
        planner, dot, key = lhs.strip().rpartition(".")
        if not dot:
            planner = "*"
        try:
            value = json.loads(rhs)
        except ValueError:
            value = rhs
        if isinstance(value, float) and not math.isfinite(value):
            value = float(value)
        out.setdefault(planner.lower(), {})[key] = value
    return out


def _label(name: str, params: Mapping[str, Any], defaults: Mapping[str, Any]) -> str:
    diff = [f"{k}={params[k]}" for k in sorted(params) if k not in defaults or params[k] != defaults[k]]
    return f"{name}[{','.join(diff)}]" if diff else name


def _label_defaults(spec: Any) -> dict[str, Any]:
    """The parameters a label leaves out when they have these values (a vehicle's seed 0 included)."""
    d = spec.parameters()
    if spec.robot == VEHICLE:
        d.setdefault("seed", 0)
    return d


def plan_sweep(
    suites: Sequence[Suite],
    registry: Any,
    planners: Sequence[str],
    *,
    directions: str = "default",
    params: Mapping[str, Mapping[str, Any]] | None = None,
    seed: int = 0,
    keys: bool = True,
) -> list[SceneJob]:
    """Every run the suites x planners describe, grouped by (suite, scene).

    directions: ``default`` (each planner's default local direction), ``left``, ``right`` or ``both``;
    it applies to the planners that take a direction. params: overrides by planner name (``"*"`` for
    every planner that has the key). Vehicle planners get ``seed``. ``keys``: load every scene here
    and give each run its key; ``False`` leaves the scenes to whoever runs them (``key`` None).
    """
    if directions not in DIRECTIONS:
        raise SweepError(f"--directions {directions!r}: use one of {', '.join(DIRECTIONS)}")
    params = {k.lower(): dict(v) for k, v in (params or {}).items()}
    for pname, over in params.items():
        if pname == "*":
            for k in over:
                if not any(k in registry.get(n).parameters() for n in planners):
                    raise SweepError(f"--param {k}=...: no planner in this sweep has a parameter {k!r}")
            continue
        if pname not in planners:
            raise SweepError(f"--param {pname}.{next(iter(over))}: planner {pname!r} is not in this sweep")
        spec = registry.get(pname)
        defaults = spec.parameters()
        run_level = VEHICLE_RUN_PARAMS if spec.robot == VEHICLE else ()
        for k in over:
            if k not in defaults and k != "direction" and k not in run_level:
                known = ", ".join(sorted(defaults)) or "none"
                raise SweepError(f"--param {pname}.{k}: {pname} has no parameter {k!r} "
                                 f"(its parameters: {known})")
    variants: list[tuple[Any, dict[str, Any]]] = []
    for name in planners:
        spec = registry.get(name)
        defaults = spec.parameters()
        base = dict(defaults)
        for k, v in params.get("*", {}).items():
            if k in defaults:
                base[k] = v
        base.update(params.get(name, {}))
        if spec.robot == VEHICLE and "seed" not in params.get(name, {}):
            base["seed"] = int(seed)
        if takes_direction(spec) and directions != "default" and "direction" not in params.get(name, {}):
            dirs = ["left", "right"] if directions == "both" else [directions]
            for d in dirs:
                variants.append((spec, {**base, "direction": d}))
        else:
            variants.append((spec, base))
    jobs: list[SceneJob] = []
    labels = [_label(spec.name, p, _label_defaults(spec)) for spec, p in variants]
    for suite in suites:
        for i, ss in enumerate(suite.scenes):
            runs = [PlannedRun(key=None, suite=suite.name, scene=ss.name, group=ss.group, scene_index=i,
                               planner=spec.name, label=label, robot=spec.robot, complete=bool(spec.complete),
                               params=p) for (spec, p), label in zip(variants, labels, strict=True)]
            jobs.append(SceneJob(ss.source, runs))
    if keys:
        loader = SceneLoader()
        for k, job in enumerate(jobs):
            scene, _error, ks = job_keys(job, loader)
            job = jobs[k] = job.with_runs(decided_runs(job, ks, range(len(ks))))
            job._scene = scene
    return jobs


def make_chunks(jobs: Sequence[SceneJob], workers: int,
                chunk_runs: int | None = None) -> list[list[SceneJob]]:
    """Group scene jobs into chunks, largest first (so no core idles on a big scene at the end).

    ``chunk_runs`` fixes the number of runs per chunk. By default a chunk holds about 1/(16 x workers)
    of the total cost, at most 64 runs, and never splits a scene. Towards the end the chunks shrink
    (guided scheduling): a chunk holds at most 1/(4 x workers) of the cost still to be grouped, so the
    last chunks are single scenes and the workers finish within about one scene of each other
    instead of one whole chunk (half a chunk's time, on average, with one core idle).
    """
    order = sorted(jobs, key=lambda j: -j.cost())
    chunks: list[list[SceneJob]] = []
    cur: list[SceneJob] = []
    if chunk_runs is not None:
        if chunk_runs < 1:
            raise SweepError(f"--chunk {chunk_runs}: must be >= 1")
        n = 0
        for j in order:
            cur.append(j)
            n += len(j.runs)
            if n >= chunk_runs:
                chunks.append(cur)
                cur, n = [], 0
    else:
        w = max(1, workers)
        total = sum(j.cost() for j in order)
        left = total  # the cost not yet in a closed chunk
        c = 0.0
        n = 0
        for j in order:
            cur.append(j)
            c += j.cost()
            n += len(j.runs)
            if c >= min(total / (16 * w), left / (4 * w)) or n >= 64:
                chunks.append(cur)
                left -= c
                cur, c, n = [], 0.0, 0
    if cur:
        chunks.append(cur)
    return chunks


# ------------------------------------------------------------------------------------------ working


class SweepProgress:
    """What a sweep tells about itself while it runs (every method may be left as a no-op).

    Phases, in order: ``plan`` (the runs' keys), ``read`` (the results file, under its lock),
    ``truth`` (scenes whose ground truth and shortest path are done; ``total`` = scenes to do) and
    ``runs`` (``total`` = runs to compute, ``cost`` = their summed cost estimate, which moves the bar
    more evenly than the count when big scenes go first). ``note`` is a one-line message to show now.
    """

    def phase(self, name: str, description: str, total: int | None = None, cost: float | None = None) -> None:
        pass

    def advance(self, name: str, n: int = 1, cost: float | None = None) -> None:
        pass

    def note(self, text: str) -> None:
        pass


class SweepInterrupted(KeyboardInterrupt):
    """The sweep was stopped by a signal (SIGINT, SIGTERM, SIGHUP); what was finished is saved."""

    def __init__(self, signum: int = 2):
        super().__init__(signum)
        self.signum = signum


class _InlineExecutor(Executor):
    """Runs each task when it is submitted: no processes."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        f: Future = Future()
        try:
            f.set_result(fn(*args, **kwargs))
        except BaseException as exc:
            f.set_exception(exc)
        return f


@dataclass
class _Runner:
    """How the chunks are run: in this process, on local worker processes, or on an Executor."""

    kind: str  # "inline" | "pool" | "executor"
    workers: int
    executor: Executor | None = None
    close: Callable[[], None] = lambda: None
    count_workers: Callable[[], int] | None = None  # Dask: workers connected now
    where: str = ""


def _open_runner(executor: Any, jobs: int, scheduler: str | None, *, dask_wait: float,
                 note: Callable[[str], None]) -> _Runner:
    if isinstance(executor, Executor):
        return _Runner("executor", max(1, jobs), executor)
    if executor == "local":
        if scheduler:
            raise SweepError("--scheduler is only for --executor dask")
        if jobs <= 1:
            return _Runner("inline", 1)
        return _Runner("pool", jobs)
    if executor == "dask":
        if not scheduler:
            raise SweepError("--executor dask needs --scheduler ADDRESS (e.g. tcp://127.0.0.1:8786)")
        try:
            from distributed import Client
        except ImportError:  # pragma: no cover - distributed is a dependency
            raise SweepError("--executor dask needs the 'distributed' package") from None
        try:
            client = Client(scheduler, timeout="10s")
        except OSError as exc:
            raise SweepError(f"--scheduler {scheduler}: cannot connect ({exc})") from None

        def count() -> int:
            try:
                return len(client.scheduler_info()["workers"])
            except Exception:  # the scheduler is gone: the futures will say so
                return -1

        if count() == 0:
            note(f"the Dask scheduler at {scheduler} has no workers: waiting up to {dask_wait:g} s for one "
                 f"(start one with `dask worker {scheduler}`)")
            try:
                client.wait_for_workers(1, timeout=dask_wait)
            except Exception:
                client.close()
                raise SweepError(f"--scheduler {scheduler}: no Dask worker connected within {dask_wait:g} s; "
                                 f"start workers with `dask worker {scheduler}` and rerun") from None
        workers = max(1, sum(int(w.get("nthreads", 1)) for w in client.scheduler_info()["workers"].values()))
        return _Runner("executor", workers, client.get_executor(), client.close, count, scheduler)
    raise SweepError(f"--executor {executor!r}: use local or dask")


def _lost_worker(exc: BaseException) -> bool:
    """An executor's way of saying that the process running the task died (not the task's own error)."""
    from concurrent.futures import BrokenExecutor, CancelledError

    return isinstance(exc, BrokenExecutor | CancelledError) or type(exc).__name__ in ("KilledWorker",)


class _Sink:
    """Finished records on their way to the results file: buffered, written (flush + fsync) at most
    every ``every`` seconds and at the end, each record's copies for other suites/scenes added."""

    def __init__(self, writer: ResultsWriter, out: Any, stats: SweepStats, progress: SweepProgress,
                 cost: Mapping[tuple[str, str, str], float], total: int,
                 on_progress: Callable[[int], None] | None, every: float):
        self.writer, self.out, self.stats = writer, out, stats
        self.progress, self.cost, self.total, self.on_progress, self.every = progress, cost, total, on_progress, every
        self.pending: dict[str, list[PlannedRun]] = {}  # key -> runs waiting for a computation in this sweep
        self.by_key: dict[str, dict[str, Any]] = {}  # key -> a record of that computation (file or sweep)
        self.buf: list[dict[str, Any]] = []
        self.n_buf = 0  # computed records in buf
        self.t_first = 0.0
        self.broken = False
        self.scenes_done: set[int] = set()

    def truth(self, job: SceneJob) -> None:
        if id(job.source) not in self.scenes_done:
            self.scenes_done.add(id(job.source))
            self.progress.advance("truth", 1)

    def _push(self, rec: dict[str, Any]) -> None:
        if not self.buf:
            self.t_first = time.monotonic()
        self.buf.append(rec)

    def copy(self, rec: dict[str, Any]) -> None:
        """A record copied from the same computation under another suite or scene."""
        self._push(rec)
        if len(self.buf) >= 512:
            self.flush()

    def add(self, rec: dict[str, Any]) -> None:
        self._push(rec)
        self.by_key.setdefault(rec["key"], rec)
        self.buf += [_relabel(rec, r) for r in self.pending.pop(rec["key"], [])]
        self.n_buf += 1
        if rec.get("outcome") == FAILED:
            self.stats.failed += 1
            self.stats.errors += bool(rec.get("error"))
        self.progress.advance("runs", 1, cost=self.cost.get((rec.get("suite"), rec.get("scene"), rec.get("label"))))
        if len(self.buf) >= 512:
            self.flush()

    def maybe_flush(self) -> None:
        if self.buf and time.monotonic() - self.t_first >= self.every:
            self.flush()

    def flush(self) -> None:
        if not self.buf or self.broken:
            return
        with signals_held():  # an interrupt waits until the batch is taken, written and counted
            batch, n = self.buf, self.n_buf
            self.buf, self.n_buf = [], 0  # taken: never written twice
            try:
                self.writer.write(batch)
            except ResultsWriteError as exc:
                self.broken = True
                left = self.total - self.stats.computed
                raise ResultsError(
                    f"{exc.path}: {exc.strerror}; {self.stats.computed} runs of this sweep were saved before "
                    f"it and the file is intact ({left} runs not saved); free some space and rerun the same "
                    "command to resume") from None
            self.stats.computed += n
            self.stats.copied += len(batch) - n
        if self.on_progress:
            self.on_progress(n)


class _Decider:
    """What is left to do on a scene once its runs' keys are known (the worker that loaded it asks):
    an entry (key, suite, scene) the results file holds is skipped; a computation the file or this
    sweep already has is copied under the new suite/scene; one that is being computed for another
    entry waits for it; the rest is computed, each key once."""

    def __init__(self, done: set[tuple[str, str, str]], sink: _Sink, stats: SweepStats):
        self.done, self.sink, self.stats = done, sink, stats

    def __call__(self, job: SceneJob, keys: Sequence[str]) -> list[int]:
        todo = []
        for i, (r, k) in enumerate(zip(job.runs, keys, strict=True)):
            eid = (k, r.suite, r.scene)
            if eid in self.done:
                self.stats.skipped += 1
                continue
            self.done.add(eid)
            planned = r if r.key is not None else decided_runs(job, keys, [i])[0]
            if k in self.sink.by_key:
                self.sink.copy(_relabel(self.sink.by_key[k], planned))
            elif k in self.sink.pending:
                self.sink.pending[k].append(planned)
            else:
                self.sink.pending[k] = []
                todo.append(i)
        if not todo:
            self.sink.truth(job)
        return todo


def run_sweep(
    suites: Sequence[Suite],
    out: str | os.PathLike[str],
    *,
    planners: str | Sequence[str] = "all",
    directions: str = "default",
    params: Mapping[str, Mapping[str, Any]] | None = None,
    seed: int = 0,
    jobs: int | None = None,
    executor: str | Executor = "local",
    scheduler: str | None = None,
    backend: str = DEFAULT_BACKEND,
    keep_paths: bool = False,
    chunk_runs: int | None = None,
    on_start: Callable[[int], None] | None = None,
    on_progress: Callable[[int], None] | None = None,
    progress: SweepProgress | None = None,
    stats: SweepStats | None = None,
    dask_wait: float = 60.0,
    flush_every: float = 0.5,
) -> SweepStats:
    """Run planners x suites into the results file ``out``, skipping what it already holds.

    The file's lock is taken before the file is read (so two sweeps on one file never both compute).
    Scenes are loaded by the workers, not here. on_start(runs to compute: the planned runs whose
    suite/scene/label the file does not hold, an estimate until each scene's keys are known) is called
    once before the work starts, on_progress(runs) after each batch is written; ``progress`` gets the
    phases (see :class:`SweepProgress`). ``stats`` (if given) is filled in as the sweep goes, so that
    a caller still has the counts when it is interrupted. Finished runs are written at most
    ``flush_every`` seconds after they finish; on an interrupt (KeyboardInterrupt,
    :class:`SweepInterrupted`) the runs finished so far are written and the workers are stopped
    before the exception goes on. Returns the counts.
    """
    t_start = time.perf_counter()
    stats = stats if stats is not None else SweepStats()
    prog = progress if progress is not None else SweepProgress()

    def note(text: str) -> None:
        stats.notes.append(text)
        prog.note(text)

    be = load_backend(backend)
    registry = be.registry()
    names = select_planners(registry, planners)
    prog.phase("plan", "planning runs")
    plan = plan_sweep(suites, registry, names, directions=directions, params=params, seed=seed, keys=False)
    stats.planned = sum(len(j.runs) for j in plan)

    with ResultsWriter(out) as writer:  # the lock first, then the file's content
        for n in writer.notes:
            note(n)
        prog.phase("read", f"reading {out}")
        existing = read_results(out)
        for n in existing.notes(out):
            note(n)
        done = existing.entries()
        named = {(rec.get("suite"), rec.get("scene"), rec.get("label")) for rec in existing.records}
        cost = {(r.suite, r.scene, r.label): j.cost() / len(j.runs) for j in plan for r in j.runs}
        left = [(r.suite, r.scene, r.label) for j in plan for r in j.runs if (r.suite, r.scene, r.label) not in named]
        total = len(left)

        workers_wanted = jobs if jobs is not None else (os.cpu_count() or 1)
        if not total and executor == "local":
            # every entry is in the file: only the keys are to be checked, here (no worker to start);
            # a scene whose content changed since has its runs done here too
            runner = _Runner("inline", 1)
        else:
            runner = _open_runner(executor, workers_wanted, scheduler, dask_wait=dask_wait, note=note)
        chunks = make_chunks(plan, runner.workers, chunk_runs)
        stats.chunks = len(chunks)
        # a file that holds every planned entry: the scenes are still loaded (by the workers) to check
        # that their content - the keys - did not change, but there is nothing to show progress of
        shown = prog if total else SweepProgress()
        shown.phase("truth", "ground truth and shortest paths", total=len(plan))
        shown.phase("runs", "runs", total=total, cost=sum(cost[k] for k in left))
        if on_start:
            on_start(total)
        sink = _Sink(writer, out, stats, shown, cost, total, on_progress, flush_every)
        for rec in existing.records:
            sink.by_key.setdefault(rec["key"], rec)
        decide = _Decider(done, sink, stats)
        pool = None
        ok = False
        try:
            if runner.kind == "inline":
                loader = SceneLoader()
                for chunk in chunks:
                    for job in chunk:
                        scene, error, keys = job_keys(job, loader)
                        runs = decided_runs(job, keys, decide(job, keys))
                        if runs:
                            for rec in iter_runs(scene, error, runs, be, keep_paths,
                                                 on_truth=lambda _info, j=job: sink.truth(j),
                                                 validated=job.source.validated_on_load):
                                sink.add(rec)
                                sink.maybe_flush()
                        sink.maybe_flush()
            elif runner.kind == "pool":
                from bugnav.bench.pool import WorkerPool

                # the real backend's modules (and, with point runs, its kernels) are loaded here once,
                # before the workers are forked from this process (see bugnav.bench.pool)
                preload = None
                if backend == DEFAULT_BACKEND:
                    preload = "point" if any(r.robot == POINT for j in plan for r in j.runs) else "imports"
                pool = WorkerPool(runner.workers, backend, keep_paths, died_record=died_record, note=note,
                                  preload=preload)
                pool.run(chunks, on_truth=lambda job, _info: sink.truth(job), on_record=sink.add,
                         on_idle=sink.maybe_flush, on_keys=decide)
            else:
                _run_on_executor(runner, chunks, backend, keep_paths, sink, decide, note)
            ok = True
        finally:
            try:
                if ok:
                    sink.flush()  # before the workers are stopped: an interrupt then loses nothing
            finally:
                try:
                    if pool is not None:
                        pool.shutdown(graceful=ok)
                    runner.close()
                finally:
                    if not ok:  # interrupted or failed: save what is finished, then let it go on
                        with contextlib.suppress(Exception):
                            sink.flush()
    if stats.planned and stats.computed == 0 and stats.copied == 0 and stats.skipped == stats.planned:
        note(f"all {stats.planned} runs are already in {out}: nothing to compute")
    stats.elapsed = time.perf_counter() - t_start
    return stats


def _run_on_executor(runner: _Runner, chunks: list[list[SceneJob]], backend: str, keep_paths: bool,
                     sink: _Sink, decide: _Decider, note: Callable[[str], None]) -> None:
    """Chunks as tasks of an Executor (Dask's, or one passed in): first a task that loads the chunk's
    scenes and returns their runs' keys, then, once the sweep has decided what is left, a task that
    runs it. A run task whose worker died is split into single runs and resubmitted; a single run
    whose worker died is recorded as failed (a keys task is retried once, then its scenes' runs are)."""
    from concurrent.futures import FIRST_COMPLETED
    from concurrent.futures import wait as wait_futures

    ex = runner.executor
    assert ex is not None
    futures: dict[Future, tuple[str, list[SceneJob]]] = {}
    keys_tries: dict[int, int] = {}

    def submit_keys(c: list[SceneJob]) -> None:
        futures[ex.submit(keys_chunk, c)] = ("keys", c)

    def submit_runs(c: list[SceneJob]) -> None:
        try:
            futures[ex.submit(run_chunk, c, backend, keep_paths)] = ("runs", c)
        except Exception as sub:  # e.g. a ProcessPoolExecutor is broken for good
            raise BugnavError(f"the executor takes no more work ({_error_text(sub)}); finished runs are saved in "
                              f"{sink.out}; rerun the same command to resume") from sub

    for c in chunks:
        submit_keys(c)
    alone = False
    while futures:
        done, _ = wait_futures(list(futures), timeout=2.0, return_when=FIRST_COMPLETED)
        if not done:
            sink.maybe_flush()
            if runner.count_workers is not None:
                n = runner.count_workers()
                if n == 0 and not alone:
                    note(f"no Dask worker is connected to the scheduler at {runner.where}: waiting for one "
                         f"(start one with `dask worker {runner.where}`)")
                alone = n == 0
            continue
        for f in done:
            kind, chunk = futures.pop(f)
            try:
                got = f.result()
            except Exception as exc:
                if not _lost_worker(exc):
                    raise BugnavError(f"a worker failed ({_error_text(exc)}); finished runs are saved in "
                                      f"{sink.out}; rerun the same command to resume") from exc
                if kind == "keys":
                    n = keys_tries[id(chunk)] = keys_tries.get(id(chunk), 0) + 1
                    if n < 2:
                        note(f"a worker died loading {len(chunk)} scene(s) ({_error_text(exc)}); retrying")
                        submit_keys(chunk)
                        continue
                    for j in chunk:
                        for r in j.runs:
                            sink.add(died_record(r, j.source, None, "error: the worker process died while "
                                                 f"loading the scene ({_error_text(exc)})"))
                    continue
                singles = [(j, r) for j in chunk for r in j.runs]
                if len(singles) > 1:
                    note(f"a worker died running a task of {len(singles)} runs ({_error_text(exc)}); "
                         "retrying its runs one by one")
                    for j, r in singles:
                        submit_runs([j.with_runs([r])])
                else:
                    j, r = singles[0]
                    note(f"the run {r.label} on {r.suite}/{r.scene} killed its worker; recorded as failed")
                    sink.add(died_record(r, j.source, None,
                                         f"error: the worker process died while running it ({_error_text(exc)})"))
                continue
            if kind == "keys":
                todo = [j.with_runs(decided_runs(j, ks, decide(j, ks))) for j, ks in zip(chunk, got, strict=True)]
                todo = [j for j in todo if j.runs]
                if todo:
                    submit_runs(todo)
                continue
            for j in chunk:
                sink.truth(j)
            for rec in got:
                sink.add(rec)
            sink.maybe_flush()


def _relabel(rec: Mapping[str, Any], r: PlannedRun) -> dict[str, Any]:
    """A copy of a record for the same computation listed under another suite or scene name."""
    d = rec.full() if isinstance(rec, EncodedRecord) else dict(rec)
    d.update(suite=r.suite, scene=r.scene, group=r.group, scene_index=r.scene_index, label=r.label,
             copied_from=[rec.get("suite"), rec.get("scene")])
    return d
