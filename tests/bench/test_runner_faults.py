"""Sweeps that survive faults: signals, killed parents and workers, two sweeps on one file, stale
locks, a full disk, Dask workers that die or never come; and the bench CLI's conventions (progress,
closed pipes, --jobs above the core count, a suite called `index`).

Subprocess tests run ``bugnav bench`` on the fake backend of ``tests.bench.fake_backend`` (``$BUGNAV_FAKE_DELAY``
seconds per run), in a session of their own, so that every process a sweep starts (its forkserver,
its workers) can be found afterwards. Waits poll with generous deadlines (a noisy 2-core machine).
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from bugnav.bench import results as R
from bugnav.bench.runner import SweepError, SweepProgress, SweepStats, run_sweep
from bugnav.bench.suites import Suite, SuiteScene
from bugnav.world.scene import Scene
from tests.bench.fake_backend import FAKE_NAME, FakeBackend, fake_suite, lines  # noqa: F401

TESTS = Path(__file__).resolve().parents[2]  # the checkout: workers import tests.bench.* from it
MAIN = "import sys; from bugnav.cli.app import main; sys.argv[0] = 'bugnav'; main()"
LINUX = sys.platform.startswith("linux")


class FaultyBackend(FakeBackend):
    """FAKE, plus: a scene with meta ``kill=PATH`` makes its ``walker`` run SIGKILL its own worker
    process the first time (PATH marks that it happened); with ``always=True`` every time. With
    ``$BUGNAV_FAKE_GATE`` set, every run first waits until that file exists."""

    def run_point(self, scene, planner, **params):
        gate = os.environ.get("BUGNAV_FAKE_GATE")  # runs wait until this file exists
        if gate:
            deadline = time.monotonic() + 120
            while not os.path.exists(gate) and time.monotonic() < deadline:
                time.sleep(0.01)
        kill = scene.meta.get("kill")
        if kill and planner == "walker":
            marker = Path(kill)
            if scene.meta.get("always") or not marker.exists():
                marker.touch()
                os.kill(os.getpid(), signal.SIGKILL)
        return super().run_point(scene, planner, **params)


FAULTY = FaultyBackend()
FAULTY_NAME = "tests.bench.test_runner_faults:FAULTY"


# ------------------------------------------------------------------------------------------ helpers


def session_processes(sid: int) -> list[int]:
    """Live (not zombie) processes of session ``sid`` (Linux /proc)."""
    out = []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            data = Path(f"/proc/{d}/stat").read_bytes()
        except OSError:
            continue
        rest = data[data.rfind(b")") + 2:].split()
        if len(rest) > 3 and int(rest[3]) == sid and rest[0] != b"Z":
            out.append(int(d))
    return out


def wait_until(cond, timeout: float, step: float = 0.02) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(step)
    return bool(cond())


def assert_no_process_left(sid: int, timeout: float = 15.0) -> None:
    ok = wait_until(lambda: not session_processes(sid), timeout, 0.1)
    left = session_processes(sid)
    if not ok:
        for pid in left:  # do not leave them to the next test
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)
    assert ok, f"processes left behind: {left}"


def tiny_movingai(tmp_path: Path, n: int = 16) -> str:
    """A small MovingAI map with ``n`` scenarios -> a suite spec."""
    mapfile = tmp_path / "tiny.map"
    rows = ["........", "........", "..@@@@..", "........", "........", "........"]
    mapfile.write_text("type octile\nheight 6\nwidth 8\nmap\n" + "\n".join(rows) + "\n")
    scen = ["version 1"] + [f"0\ttiny.map\t8\t6\t{x}\t0\t{(x * 3) % 8}\t5\t5.0" for x in range(8)] + \
           [f"0\ttiny.map\t8\t6\t{x}\t5\t{(x + 5) % 8}\t0\t5.0" for x in range(8)]
    (tmp_path / "tiny.map.scen").write_text("\n".join(scen) + "\n")
    return f"tiny=movingai:{mapfile}:limit={n}"


def bench_cmd(spec: str, out: Path, *extra: str, backend: str = FAKE_NAME) -> list[str]:
    return [sys.executable, "-c", MAIN, "bench", spec, "--planners", "walker,greedy", "--directions", "both",
            "--out", str(out), "--jobs", "2", "--chunk", "1", "--no-progress", "--backend", backend, *extra]


def env_with(delay: float) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(TESTS), "BUGNAV_FAKE_DELAY": str(delay)}


def start_and_wait_for_lines(cmd, env, out: Path, n: int, timeout: float = 60.0) -> subprocess.Popen:
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    got = wait_until(lambda: proc.poll() is not None or (out.exists() and out.read_bytes().count(b"\n") >= n),
                     timeout)
    if proc.poll() is not None or not got:
        os.killpg(proc.pid, signal.SIGKILL)
        stdout, stderr = proc.communicate()
        pytest.fail(f"the sweep did not get to {n} lines while running: rc={proc.returncode} {stderr}")
    return proc


def assert_complete_once(out: Path, n: int) -> list[dict]:
    rf = R.read_results(out)
    assert not rf.malformed and not rf.torn_tail and rf.duplicates == 0
    raw = [json.loads(x) for x in out.read_text().splitlines()]  # every line parses
    ids = [(r["key"], r["suite"], r["scene"]) for r in raw]
    assert len(ids) == len(set(ids)) == n
    return raw


def resume(cmd, out: Path, n: int):
    """The same bench command again, in this process with one job (no second start-up: the machine
    may be slow); it must complete the file with every run once."""
    from typer.testing import CliRunner

    from bugnav.cli import app

    args = list(cmd[3:])
    args[args.index("--jobs") + 1] = "1"
    done = CliRunner().invoke(app, args)
    assert done.exit_code == 0, done.output
    assert_complete_once(out, n)
    return done


# ------------------------------------------------------------------------------------------ signals

pytestmark_linux = pytest.mark.skipif(not LINUX, reason="reads /proc to find left-over processes")


@pytestmark_linux
def test_sigkill_of_the_parent_leaves_no_process_and_the_rerun_completes(tmp_path):
    """kill -9 of the bench process alone (not its group): its forkserver and workers are gone
    within seconds (parent-death signal, lifeline pipe), the lock it left is taken over with a note,
    and the rerun adds exactly the missing runs."""
    out = tmp_path / "r.jsonl"
    cmd = bench_cmd(tiny_movingai(tmp_path), out)
    proc = start_and_wait_for_lines(cmd, env_with(0.1), out, 8)
    assert len(session_processes(proc.pid)) >= 3  # the bench, its forkserver and its workers
    os.kill(proc.pid, signal.SIGKILL)
    proc.communicate()
    assert_no_process_left(proc.pid)
    before = R.read_results(out)
    assert 8 <= len(before.records) < 48
    assert R.lock_path(out).exists()  # a killed sweep cannot remove its lock file
    done = resume(cmd, out, 48)
    assert f"{len(before.records)} already in" in done.stdout
    after = R.read_results(out)
    assert [r["key"] for r in after.records[: len(before.records)]] == [r["key"] for r in before.records]
    assert "took over the stale lock of a sweep that is no longer running (pid" in done.stderr
    assert str(proc.pid) in done.stderr
    assert not R.lock_path(out).exists()


@pytestmark_linux
@pytest.mark.parametrize("sig, group", [(signal.SIGINT, True), (signal.SIGTERM, False), (signal.SIGHUP, False)],
                         ids=["SIGINT-to-the-group", "SIGTERM", "SIGHUP"])
def test_a_signal_stops_the_sweep_cleanly_and_it_resumes(tmp_path, sig, group):
    """Ctrl-C (SIGINT to the whole process group, as a terminal sends it), SIGTERM or SIGHUP to the
    bench: exit 128 + signal with a one-line resume hint, the finished runs saved, no process left,
    the lock released, and the rerun completes."""
    out = tmp_path / "r.jsonl"
    cmd = bench_cmd(tiny_movingai(tmp_path), out)
    proc = start_and_wait_for_lines(cmd, env_with(0.1), out, 6)
    (os.killpg if group else os.kill)(proc.pid, sig)
    try:
        stdout, stderr = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        pytest.fail(f"the sweep did not stop on {sig.name}: {proc.communicate()}")
    assert proc.returncode == 128 + sig, stderr
    assert "Traceback" not in stderr, stderr
    hint = [ln for ln in stderr.splitlines() if ln.startswith("interrupted")]
    assert len(hint) == 1 and f"interrupted ({sig.name}):" in hint[0], stderr
    assert "rerun the same command to resume" in hint[0]
    assert_no_process_left(proc.pid)
    assert not R.lock_path(out).exists()
    saved = R.read_results(out)
    assert not saved.malformed and not saved.torn_tail and len(saved.records) >= 6
    n_saved = int(hint[0].split(": ", 1)[1].split(" runs")[0])
    assert n_saved == len(saved.records)
    done = resume(cmd, out, 48)
    assert f"{len(saved.records)} already in" in done.stdout
    assert "stale" not in done.stderr  # a clean stop releases its lock


# ------------------------------------------------------------------------------------------ workers


def test_a_killed_worker_is_replaced_its_run_retried_or_recorded_failed(tmp_path):
    """A run that SIGKILLs its worker once is retried on a fresh worker and succeeds; one that does so
    every time is recorded failed with the reason after two attempts; no run is lost or doubled."""
    scenes = []
    for i in range(6):
        meta = {}
        if i == 1:
            meta = {"kill": str(tmp_path / "once")}
        if i == 4:
            meta = {"kill": str(tmp_path / "always"), "always": True}
        scenes.append(SuiteScene(Scene((0, 0), (10 + i, 0), [], name=f"sc{i}", meta=meta), f"sc{i}", "hand"))
    suite = Suite("k", "k", tuple(scenes))
    out = tmp_path / "r.jsonl"
    st = run_sweep([suite], out, planners="walker,greedy", jobs=2, backend=FAULTY_NAME, chunk_runs=2)
    assert st.computed == 12
    recs = {(r["scene"], r["planner"]): r for r in assert_complete_once(out, 12)}
    assert recs[("sc1", "walker")]["outcome"] == "reached"  # retried
    dead = recs[("sc4", "walker")]
    assert dead["outcome"] == "failed" and dead["worker_died"] is True
    assert dead["reason"] == "error: the worker process died while running it (killed by SIGKILL; 2 attempts)"
    assert dead["reachable"] is True and dead["optimal_length"] == 14.0  # the truth came before the run
    assert recs[("sc4", "greedy")]["outcome"] == "reached"  # the rest of its scene was redone
    assert st.failed == 1 and st.errors == 1
    died = [n for n in st.notes if n.startswith("a worker process died (killed by SIGKILL)")]
    assert len(died) == 3 and sum("recorded as failed" in n for n in died) == 1


def test_a_worker_killed_after_unsent_runs_blames_only_the_run_it_was_on(tmp_path):
    """A worker sends its finished runs in batches, so when it dies some finished runs have not
    reached the sweep: they are redone, not blamed. Here the killing run is the second of its scene
    (greedy finished before it, unsent) in a task of several scenes: only walker on sc3 is recorded
    failed (after 2 deaths), greedy on sc3 and every earlier scene are reached, each run once."""
    scenes = [SuiteScene(Scene((0, 0), (10 + i, 0), [], name=f"sc{i}",
                               meta={"kill": str(tmp_path / "always"), "always": True} if i == 3 else {}),
                         f"sc{i}", "hand") for i in range(5)]
    out = tmp_path / "r.jsonl"
    st = run_sweep([Suite("k", "k", tuple(scenes))], out, planners="greedy,walker", jobs=2, backend=FAULTY_NAME,
                   chunk_runs=10)
    recs = {(r["scene"], r["planner"]): r for r in assert_complete_once(out, 10)}
    assert st.computed == 10 and st.failed == 1
    dead = recs[("sc3", "walker")]
    assert dead["worker_died"] is True and dead["reachable"] is True and dead["optimal_length"] == 13.0
    assert dead["reason"] == "error: the worker process died while running it (killed by SIGKILL; 2 attempts)"
    assert all(r["outcome"] == "reached" for k, r in recs.items() if k != ("sc3", "walker")), recs
    died = [n for n in st.notes if n.startswith("a worker process died")]
    assert len(died) == 2 and all("during the run walker on k/sc3" in n for n in died), died


# ------------------------------------------------------------------------------------------- locks


@pytestmark_linux
def test_two_sweeps_on_one_file_never_both_compute(tmp_path):
    """A second sweep on a file that a running sweep holds refuses at once, naming the owner, and
    computes nothing; the first completes with every run once; a rerun then says nothing is left."""
    out = tmp_path / "r.jsonl"
    gate = tmp_path / "gate"
    cmd = bench_cmd(tiny_movingai(tmp_path), out, backend=FAULTY_NAME)
    first = subprocess.Popen(cmd, env={**env_with(0), "BUGNAV_FAKE_GATE": str(gate)}, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        def first_holds_the_lock():
            try:
                return json.loads(R.lock_path(out).read_text())["pid"] == first.pid
            except (OSError, ValueError, KeyError):
                return False

        assert wait_until(lambda: first.poll() is not None or first_holds_the_lock(), 60), "no lock"
        assert first.poll() is None, first.communicate()
        t0 = time.monotonic()
        second = subprocess.run(cmd, env=env_with(0), capture_output=True, text=True, timeout=60)
    finally:
        gate.touch()  # the first sweep's runs go on
    assert second.returncode == 2, second.stderr
    assert second.stderr.strip().splitlines() == [
        f"error: {out}: another sweep is writing to this file (pid {first.pid} on {socket.gethostname()}, "
        f"started {second.stderr.split('started ', 1)[1].split(')', 1)[0]}); wait for it to finish or stop "
        "it, then rerun (this sweep computed nothing)"]
    assert time.monotonic() - t0 < 30
    stdout, stderr = first.communicate(timeout=120)
    assert first.returncode == 0, stderr
    assert_complete_once(out, 48)
    again = resume(cmd, out, 48)
    assert "note: all 48 runs are already in" in again.stderr and "48 already in" in again.stdout


def test_lock_is_taken_before_the_file_is_read(tmp_path, monkeypatch):
    """A sweep reads the results only once it holds the lock: while another writer holds it, the
    sweep fails before reading anything (so it can never recompute what the other one writes)."""
    out = tmp_path / "r.jsonl"
    reads = []
    real_read = R.read_results
    import bugnav.bench.runner as runner

    monkeypatch.setattr(runner, "read_results", lambda p: reads.append(p) or real_read(p))
    with R.ResultsWriter(out):
        with pytest.raises(R.ResultsError, match=f"another sweep is writing to this file \\(pid {os.getpid()}"):
            run_sweep([fake_suite(n=2)], out, planners="walker", jobs=1, backend=FAKE_NAME)
    assert reads == []
    run_sweep([fake_suite(n=2)], out, planners="walker", jobs=1, backend=FAKE_NAME)
    assert reads == [out] and len(R.read_results(out).records) == 2


def test_a_stale_lock_is_taken_over_with_a_note(tmp_path):
    out = tmp_path / "r.jsonl"
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()  # a pid that ran and is gone
    R.lock_path(out).write_text(json.dumps({"pid": dead.pid, "host": socket.gethostname(),
                                            "started": "2026-01-01 00:00:00"}))
    with R.ResultsWriter(out) as w:
        assert w.notes == [f"{out}: took over the stale lock of a sweep that is no longer running "
                           f"(pid {dead.pid} on {socket.gethostname()}, started 2026-01-01 00:00:00)"]
        owner = json.loads(R.lock_path(out).read_text())
        assert owner["pid"] == os.getpid()
    assert not R.lock_path(out).exists()
    with R.ResultsWriter(out) as w:  # a clean release leaves nothing to take over
        assert w.notes == []


@pytestmark_linux
def test_a_lock_held_by_leftovers_of_a_dead_sweep_is_taken_over(tmp_path):
    """The old failure: orphaned workers that inherited the lock's descriptor keep its flock after
    their sweep died. The owner named in the lock file is dead, so the lock is taken over (a new lock
    file) with a note naming the holders, instead of 'another sweep is writing' forever."""
    out = tmp_path / "r.jsonl"
    orphan_pid = tmp_path / "orphan.pid"
    code = f"""
import os, sys, time
from bugnav.bench import results as R
w = R.ResultsWriter({str(out)!r}); w.open()
if os.fork() == 0:          # an orphan that inherits the lock's descriptor, like a forked worker
    os.setsid()
    open({str(orphan_pid)!r}, "w").write(str(os.getpid()))
    time.sleep(60); os._exit(0)
os._exit(0)                 # the sweep dies without releasing anything
"""
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)
    assert wait_until(lambda: orphan_pid.exists() and orphan_pid.read_text().strip() != "", 20)
    orphan = int(orphan_pid.read_text())
    try:
        import fcntl

        fd = os.open(R.lock_path(out), os.O_RDWR)
        try:
            with pytest.raises(OSError):
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        finally:
            os.close(fd)
        with R.ResultsWriter(out) as w:
            assert len(w.notes) == 1
            assert w.notes[0].startswith(f"{out}: took over the lock of a sweep that is no longer running (pid ")
            assert w.notes[0].endswith(f"(still held by its leftover process(es) {orphan}, which do not write "
                                       "to the file)")
            w.write([{"key": "k1", "suite": "s", "scene": "x", "planner": "p", "outcome": "reached"}])
        assert [r["key"] for r in R.read_results(out).records] == ["k1"]
    finally:
        with contextlib.suppress(OSError):
            os.kill(orphan, signal.SIGKILL)


# --------------------------------------------------------------------------------------- full disk


class _DiskFullAfter:
    """Stands in for results._write_all: the first ``ok`` batches are written; the next one writes
    half of its bytes (a short write, like a disk that fills up mid-way), then fails with ENOSPC."""

    def __init__(self, ok: int):
        self.ok = ok
        self.size_ok = 0

    def __call__(self, fd, data):
        if self.ok > 0:
            self.ok -= 1
            os.write(fd, data)
            self.size_ok = os.fstat(fd).st_size
            return
        os.write(fd, data[: len(data) // 2])
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def test_full_disk_one_line_nothing_corrupted_then_resume(tmp_path, monkeypatch):
    """Simulated ENOSPC (the write is monkeypatched to fill the disk part-way through a batch): one
    error naming the file, the file cut back to its last complete batch, the rerun after 'freeing
    space' completes with every run once."""
    from typer.testing import CliRunner

    from bugnav.cli import app

    out = tmp_path / "r.jsonl"
    args = ["bench", tiny_movingai(tmp_path), "--planners", "walker,greedy", "--directions", "both", "--out",
            str(out), "--jobs", "1", "--no-progress", "--backend", FAKE_NAME]
    monkeypatch.setenv("BUGNAV_FAKE_DELAY", "0.04")
    disk = _DiskFullAfter(2)  # the lock file, the first batch of records
    monkeypatch.setattr(R, "_write_all", disk)
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 2, res.output
    err = res.stderr.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {out}: No space left on device; ")
    assert "the file is intact" in err[0] and "free some space and rerun the same command to resume" in err[0]
    assert "?" not in err[0].split(";")[0]
    assert 0 < out.stat().st_size == disk.size_ok and out.read_bytes().endswith(b"\n")  # cut back
    saved = R.read_results(out)
    assert not saved.malformed and not saved.torn_tail and 0 < len(saved.records) < 48
    assert f"{len(saved.records)} runs of this sweep were saved" in err[0]
    assert not R.lock_path(out).exists()
    monkeypatch.undo()  # space freed
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    assert f"{len(saved.records)} already in" in res.stdout
    assert_complete_once(out, 48)


def _can_mount_tmpfs(where: Path) -> bool:
    if not LINUX or os.geteuid() != 0:
        return False
    where.mkdir(exist_ok=True)
    ok = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(where)],
                        capture_output=True).returncode == 0
    return ok


def test_full_disk_for_real_on_a_small_tmpfs(tmp_path):
    """The same on a real full file system: a 64 KB tmpfs (needs root to mount; skipped otherwise)."""
    disk = tmp_path / "disk"
    if not _can_mount_tmpfs(disk):
        pytest.skip("cannot mount a tmpfs here (needs root on Linux)")
    try:
        out = disk / "r.jsonl"
        suite = tiny_movingai(tmp_path, 16)
        cmd = [sys.executable, "-c", MAIN, "bench", suite, suite.replace("tiny=", "tiny2="), "--planners",
               "walker,greedy", "--directions", "both", "--out", str(out), "--jobs", "1", "--no-progress",
               "--backend", FAKE_NAME, "--keep-paths"]
        env = env_with(0.02)
        (disk / "filler").write_bytes(b"x" * (40 * 1024))  # leave about 20 KB: room for some records
        res = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
        assert res.returncode == 2, res.stderr
        err = res.stderr.strip().splitlines()
        assert len(err) == 1 and err[0].startswith(f"error: {out}: No space left on device; "), res.stderr
        saved = R.read_results(out) if out.exists() else R.ResultsFile()
        assert not saved.malformed and not saved.torn_tail
        (disk / "filler").unlink()  # free the space
        subprocess.run(["mount", "-o", "remount,size=4m", str(disk)], check=True)
        done = resume(cmd, out, 96)
        assert f"{len(saved.records)} already in" in done.stdout
    finally:
        subprocess.run(["umount", "-l", str(disk)], capture_output=True)


# -------------------------------------------------------------------------------------------- dask


def test_dask_without_workers_says_so_with_the_address(tmp_path):
    distributed = pytest.importorskip("distributed")
    notes = []

    class P(SweepProgress):
        def note(self, text):
            notes.append(text)

    with distributed.LocalCluster(n_workers=0, processes=False, dashboard_address=None) as c:
        t0 = time.monotonic()
        with pytest.raises(SweepError) as err:
            run_sweep([fake_suite(n=2)], tmp_path / "r.jsonl", planners="walker", executor="dask",
                      scheduler=c.scheduler_address, backend=FAKE_NAME, dask_wait=1.0, progress=P())
        assert time.monotonic() - t0 < 30
    addr = c.scheduler_address
    assert notes == [f"the Dask scheduler at {addr} has no workers: waiting up to 1 s for one "
                     f"(start one with `dask worker {addr}`)"]
    assert str(err.value) == (f"--scheduler {addr}: no Dask worker connected within 1 s; start workers with "
                              f"`dask worker {addr}` and rerun")
    assert not R.lock_path(tmp_path / "r.jsonl").exists()


def test_dask_worker_killed_mid_sweep(tmp_path):
    """A Dask worker process SIGKILLed by its run mid-sweep: Dask moves the task to another worker
    (its nanny restarts the dead one), and every run is in the file once."""
    distributed = pytest.importorskip("distributed")
    scenes = []
    for i in range(6):
        meta = {"kill": str(tmp_path / "killed")} if i == 2 else {}
        scenes.append(SuiteScene(Scene((0, 0), (10 + i, 0), [], name=f"sc{i}", meta=meta), f"sc{i}", "hand"))
    suite = Suite("d", "d", tuple(scenes))
    out = tmp_path / "r.jsonl"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=50) as c:
        st = run_sweep([suite], out, planners="walker,greedy", executor="dask", scheduler=c.scheduler_address,
                       backend=FAULTY_NAME, chunk_runs=2)
    assert (tmp_path / "killed").exists()  # a worker did die
    assert st.computed == 12
    recs = {(r["scene"], r["planner"]): r for r in assert_complete_once(out, 12)}
    assert all(r["outcome"] == "reached" for r in recs.values())


# --------------------------------------------------------------------------------------- progress


class Recorder(SweepProgress):
    def __init__(self):
        self.events = []

    def phase(self, name, description, total=None, cost=None):
        self.events.append(("phase", name, total))

    def advance(self, name, n=1, cost=None):
        self.events.append(("advance", name, n))

    def note(self, text):
        self.events.append(("note", text))


@pytest.mark.parametrize("jobs", [1, 2])
def test_progress_for_every_phase_and_a_complete_file_says_so_at_once(tmp_path, jobs):
    out = tmp_path / "r.jsonl"
    suite = fake_suite(n=5)
    rec = Recorder()
    run_sweep([suite], out, planners="walker,greedy", jobs=jobs, backend=FAKE_NAME, progress=rec)
    phases = [(e[1], e[2]) for e in rec.events if e[0] == "phase"]
    assert phases == [("plan", None), ("read", None), ("truth", 5), ("runs", 10)]
    adv = {}
    for e in rec.events:
        if e[0] == "advance":
            adv[e[1]] = adv.get(e[1], 0) + e[2]
    assert adv == {"truth": 5, "runs": 10}
    first_run = next(i for i, e in enumerate(rec.events) if e[:2] == ("advance", "runs"))
    assert ("advance", "truth", 1) in rec.events[:first_run]  # a scene's truth shows before its runs
    rec2 = Recorder()
    st = run_sweep([suite], out, planners="walker,greedy", jobs=jobs, backend=FAKE_NAME, progress=rec2)
    assert st.computed == 0
    assert rec2.events == [("phase", "plan", None), ("phase", "read", None),
                           ("note", f"all 10 runs are already in {out}: nothing to compute")]


@pytestmark_linux
def test_bench_on_a_terminal_shows_each_phase(tmp_path):
    """On a terminal (a pty here) the live display names scene generation, the ground truth and the
    runs; the first of it appears before any run is written."""
    import pty

    out = tmp_path / "r.jsonl"
    cmd = bench_cmd(tiny_movingai(tmp_path), out)
    cmd.remove("--no-progress")
    master, slave = pty.openpty()
    proc = subprocess.Popen(cmd, env={**env_with(0.02), "COLUMNS": "160"}, stdout=subprocess.PIPE,
                            stderr=slave, text=True, start_new_session=True)
    os.close(slave)
    chunks: list[bytes] = []
    first_output_lines = []

    def reader():
        while True:
            try:
                data = os.read(master, 4096)
            except OSError:
                return
            if not data:
                return
            if not chunks:
                first_output_lines.append(out.read_bytes().count(b"\n") if out.exists() else 0)
            chunks.append(data)

    t = threading.Thread(target=reader, daemon=True)
    t.start()
    stdout, _ = proc.communicate(timeout=120)
    t.join(5)
    os.close(master)
    text = b"".join(chunks).decode("utf-8", "replace")
    assert proc.returncode == 0, text
    assert "generating scenes: tiny=movingai:" in text
    assert "ground truth and shortest paths" in text and "16/16" in text
    assert "48/48" in text
    assert first_output_lines and first_output_lines[0] == 0
    assert "48 runs planned: 0 already in" in stdout


# ------------------------------------------------------------------------------------------- CLI


def test_jobs_above_the_cores_are_capped_unless_forced(tmp_path):
    from typer.testing import CliRunner

    from bugnav.cli import app
    from bugnav.cli.bench import _cores

    cores = _cores()
    args = ["bench", "s=gen:u_trap:seed=1:count=1", "--planners", "walker", "--out", str(tmp_path / "r.jsonl"),
            "--no-progress", "--backend", FAKE_NAME, "--dry-run"]
    res = CliRunner().invoke(app, [*args, "-j", "99"])
    assert res.exit_code == 0, res.output
    assert f"note: --jobs 99 is more than the {cores} core(s) here: using {cores} (--force-jobs to use 99)" \
        in res.stderr
    res = CliRunner().invoke(app, [*args, "-j", str(cores + 1), "--force-jobs"])
    assert res.exit_code == 0 and "more than" not in res.stderr
    res = CliRunner().invoke(app, [*args, "-j", str(cores)])
    assert res.exit_code == 0 and "more than" not in res.stderr


@pytest.mark.parametrize("spec", ["gen:maze:count=0", "gen:maze:seed=1:count=-3", "movingai:{map}:limit=0"])
def test_bench_refuses_zero_counts_and_limits(tmp_path, spec):
    from typer.testing import CliRunner

    from bugnav.cli import app

    spec = spec.format(map=tiny_movingai(tmp_path).split("movingai:", 1)[1].split(":limit")[0])
    res = CliRunner().invoke(app, ["bench", spec, "--out", str(tmp_path / "r.jsonl"), "--backend", FAKE_NAME])
    assert res.exit_code == 2, res.output
    assert res.stderr.count("\n") == 1 and res.stderr.startswith("error: suite ")
    assert not (tmp_path / "r.jsonl").exists()


@pytest.mark.parametrize("args", [
    ["run", "block", "-p", "bug2"], ["scenes"],
    ["bench", "s=gen:u_trap:seed=1:count=1", "--planners", "bug1", "-o", "{out}", "--dry-run", "--no-progress"]])
def test_a_closed_pipe_exits_quietly(tmp_path, args):
    """`bugnav ... | head -1`: the reader goes away; no message, no traceback, exit 1 (as click and
    rich do)."""
    args = [a.replace("{out}", str(tmp_path / "r.jsonl")) for a in args]
    r, w = os.pipe()
    os.close(r)  # the reader is gone before anything is written
    proc = subprocess.run([sys.executable, "-c", MAIN, *args], stdout=w, stderr=subprocess.PIPE, text=True,
                          timeout=120)
    os.close(w)
    assert proc.stderr == ""
    assert proc.returncode == 1


def test_a_suite_called_index_keeps_its_page(tmp_path):
    from bugnav.viz.report import write_report

    out = tmp_path / "r.jsonl"
    run_sweep([fake_suite("index", n=2), fake_suite("Index", n=3)], out, planners="walker", jobs=1,
              backend=FAKE_NAME)
    files = write_report(out, tmp_path / "rep", charts=False)
    assert files.index == tmp_path / "rep" / "index.md"
    assert files.suites == {"index": tmp_path / "rep" / "index-2.md", "Index": tmp_path / "rep" / "Index-3.md"}
    index = files.index.read_text()
    assert index.startswith("# Benchmark report")
    assert "[`index`](index-2.md)" in index and "[`Index`](Index-3.md)" in index
    assert "| `walker` | 2 |" in (tmp_path / "rep" / "index-2.md").read_text()
    assert "| `walker` | 3 |" in (tmp_path / "rep" / "Index-3.md").read_text()


def test_interrupt_stats_are_kept(tmp_path):
    """run_sweep fills the stats it is given as it goes, and a KeyboardInterrupt from a progress
    callback saves the finished runs before it goes on."""
    out = tmp_path / "r.jsonl"
    stats = SweepStats()

    class Stop(SweepProgress):
        n = 0

        def advance(self, name, n=1, cost=None):
            if name == "runs":
                self.n += n
                if self.n == 4:
                    raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep([fake_suite(n=5)], out, planners="walker,greedy", jobs=1, backend=FAKE_NAME, progress=Stop(),
                  stats=stats)
    assert stats.planned == 10 and stats.computed == 4  # the 4 finished runs are saved
    assert len(R.read_results(out).records) == 4 and not R.lock_path(out).exists()


def test_report_on_a_full_disk_names_its_folder(tmp_path, monkeypatch):
    from typer.testing import CliRunner

    import bugnav.bench.report as report
    from bugnav.cli import app

    out = tmp_path / "r.jsonl"
    run_sweep([fake_suite(n=2)], out, planners="walker", jobs=1, backend=FAKE_NAME)

    def full(*_a, **_k):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(report, "suite_markdown", full)
    res = CliRunner().invoke(app, ["report", str(out), "--out", str(tmp_path / "rep"), "--no-charts"])
    assert res.exit_code == 2
    assert res.stderr == f"error: {tmp_path / 'rep'}: No space left on device (writing the report)\n"


def test_a_broken_executor_passed_in_stops_with_one_error(tmp_path):
    """An Executor given by the caller whose worker dies (a ProcessPoolExecutor breaks for good):
    the finished runs are saved and the error says how to resume."""
    from concurrent.futures import ProcessPoolExecutor
    from multiprocessing import get_context

    from bugnav.errors import BugnavError

    scenes = [SuiteScene(Scene((0, 0), (10 + i, 0), [], name=f"sc{i}",
                               meta={"kill": str(tmp_path / "k"), "always": True} if i == 3 else {}),
                         f"sc{i}", "hand") for i in range(4)]
    out = tmp_path / "r.jsonl"
    with ProcessPoolExecutor(1, mp_context=get_context("forkserver")) as ex:
        with pytest.raises(BugnavError, match="the executor takes no more work.*rerun the same command"):
            run_sweep([Suite("x", "x", tuple(scenes))], out, planners="walker,greedy", executor=ex,
                      backend=FAULTY_NAME, chunk_runs=2)
    rf = R.read_results(out)
    assert not rf.malformed and not rf.torn_tail
    assert not R.lock_path(out).exists()


def test_an_executor_task_that_keeps_killing_workers_is_split_then_its_run_recorded_failed(tmp_path):
    """What the sweep does with Dask's KilledWorker (a task that killed too many workers), with a
    stand-in executor: the task is split into single runs, the innocent ones are done, the guilty one
    is recorded failed with the reason; every run once."""
    from concurrent.futures import Executor, Future

    from bugnav.bench.runner import run_chunk

    class KilledWorker(Exception):  # the name is what the sweep looks at (distributed's class)
        pass

    class Killing(Executor):
        def submit(self, fn, *args, **kwargs):
            f = Future()
            chunk = args[0]
            if fn is run_chunk and any(j.scene.meta.get("poison") and any(r.planner == "walker" for r in j.runs)
                                       for j in chunk):
                f.set_exception(KilledWorker("Attempted to run task run_chunk-123 on 4 different workers"))
            else:  # the tasks that load the scenes (their keys first) and the others run
                f.set_result(fn(*args, **kwargs))
            return f

    scenes = [SuiteScene(Scene((0, 0), (10 + i, 0), [], name=f"sc{i}", meta={"poison": i == 2}), f"sc{i}", "hand")
              for i in range(4)]
    out = tmp_path / "r.jsonl"
    st = run_sweep([Suite("x", "x", tuple(scenes))], out, planners="walker,greedy", executor=Killing(),
                   backend=FAKE_NAME, chunk_runs=4)
    recs = {(r["scene"], r["planner"]): r for r in assert_complete_once(out, 8)}
    bad = recs[("sc2", "walker")]
    assert bad["outcome"] == "failed" and bad["worker_died"] is True
    assert bad["reason"].startswith("error: the worker process died while running it (error: KilledWorker: ")
    assert recs[("sc2", "greedy")]["outcome"] == "reached"
    assert sum(r["outcome"] == "failed" for r in recs.values()) == 1
    assert any("retrying its runs one by one" in n for n in st.notes)
