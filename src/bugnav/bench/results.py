"""The results file: one JSON object per line, keyed by a hash of (scene content, planner, parameters).

The file is append-only. A sweep writes each finished run as one line, flushes and fsyncs after every
small batch, so a process killed with SIGKILL loses at most the runs that were in flight. What such a
kill can leave behind is a torn last line (bytes without a terminating newline):

* :func:`read_results` never raises on bad content: it skips every line that is not a complete JSON
  record (torn tail, garbage, an object without one of :data:`REQUIRED_FIELDS`) and reports it in
  ``ResultsFile.malformed`` (line number and reason, e.g. ``missing field 'suite'``);
* :class:`ResultsWriter` repairs the tail before it appends: a torn fragment is truncated away (its run
  is then missing from the file, so the next sweep redoes it); a complete record that only lost its
  newline gets the newline back.

Keys (see :func:`run_key`) are the sha256 of a canonical JSON text, so they are stable across
processes, machines and Python versions; they do not include the bugnav version (start a new results
file after changing a planner's code).

Size: one module because the file format, its lock and its crash-safe writer are one contract
(what a reader may find is what the writer and the lock allow); splitting them would spread it.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bugnav.errors import BugnavError

KEY_VERSION = "bugnav-run/1"
RECORD_VERSION = 1


class ResultsError(BugnavError):
    """The results file cannot be used (locked by another sweep, not a regular file, ...)."""


# --------------------------------------------------------------------------------------------- keys


def _canon(obj: Any) -> Any:
    """Plain JSON data with one spelling per value: numbers as floats (``-0.0`` as ``0.0``),
    non-finite floats as the strings ``"inf"``, ``"-inf"``, ``"nan"``, tuples as lists, mapping keys
    as strings."""
    if obj is None or isinstance(obj, bool | str):
        return obj
    if isinstance(obj, int | float):
        x = float(obj)
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return 0.0 if x == 0.0 else x
    if isinstance(obj, Mapping):
        return {str(k): _canon(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_canon(v) for v in obj]
    if hasattr(obj, "item") and callable(obj.item):  # numpy scalars
        return _canon(obj.item())
    raise TypeError(f"cannot put {type(obj).__name__} into a run key")


def canonical_json(obj: Any) -> str:
    """The canonical JSON text of ``obj`` (sorted keys, no spaces, ASCII, floats by ``repr``)."""
    return json.dumps(_canon(obj), sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False)


def scene_content(scene: Any) -> dict[str, Any]:
    """What a run's outcome depends on in a scene: start, goal and obstacle rings (not name or meta)."""
    return {"start": list(scene.start), "goal": list(scene.goal),
            "obstacles": scene_content_obstacles(scene.obstacles)}


def run_key(scene: Any, planner: str, params: Mapping[str, Any]) -> str:
    """sha256 (hex) of the canonical JSON of ``{v, scene content, planner, params}``.

    ``params`` are the planner's resolved parameters (its defaults overridden by the sweep's), so
    spelling a default out explicitly gives the same key, and so does ``1`` for ``1.0``.
    """
    return run_key_from(scene_json(scene), planner, params)


def run_key_from(scene_text: str, planner: str, params: Mapping[str, Any]) -> str:
    """:func:`run_key` from the scene's canonical JSON (:func:`scene_json`), computed once per scene.

    The text is assembled in sorted-key order, so it is byte for byte
    ``canonical_json({"v": KEY_VERSION, "scene": scene_content(scene), "planner": ..., "params": ...})``.
    """
    text = (f'{{"params":{canonical_json(dict(params))},"planner":{json.dumps(planner.lower())},'
            f'"scene":{scene_text},"v":{json.dumps(KEY_VERSION)}}}')
    return hashlib.sha256(text.encode("ascii")).hexdigest()


def _ring_data(ring: Any) -> list[list[float]]:
    return [[float(x) + 0.0, float(y) + 0.0] for x, y in ring]  # + 0.0 turns -0.0 into 0.0


def obstacles_json(obstacles: Any) -> str:
    """The canonical JSON of a scene's obstacle list (a fast path for finite float coordinates)."""
    data = [{"holes": [_ring_data(h) for h in o.holes], "shell": _ring_data(o.shell)} for o in obstacles]
    try:
        return json.dumps(data, separators=(",", ":"), ensure_ascii=True, allow_nan=False)
    except ValueError:  # non-finite coordinates: the general (slow) canonical form
        return canonical_json(scene_content_obstacles(obstacles))


def scene_content_obstacles(obstacles: Any) -> list[dict[str, Any]]:
    return [{"shell": [list(p) for p in o.shell], "holes": [[list(p) for p in h] for h in o.holes]}
            for o in obstacles]


def scene_json(scene: Any, obstacles_text: str | None = None) -> str:
    """The canonical JSON of :func:`scene_content` (``obstacles_text`` if already computed)."""
    obs = obstacles_json(scene.obstacles) if obstacles_text is None else obstacles_text
    return (f'{{"goal":{canonical_json(list(scene.goal))},"obstacles":{obs},'
            f'"start":{canonical_json(list(scene.start))}}}')


def encode_record(rec: Mapping[str, Any]) -> str:
    """A record's line in a results file (without the newline): :func:`jsonable`, then compact JSON."""
    return json.dumps(jsonable(rec), ensure_ascii=False, allow_nan=False, separators=(",", ":"))


#: the fields of a record a sweep's parent reads (counting, progress, copies under other names)
ENCODED_FIELDS = ("key", "outcome", "error", "suite", "scene", "label")


class EncodedRecord(dict):
    """A record as a sweep's worker sends it to the parent: the fields the parent reads
    (:data:`ENCODED_FIELDS`) and, in ``line``, the whole record already encoded
    (:func:`encode_record`), so the parent writes it as it is instead of converting every record
    itself while the workers wait for the cores. :meth:`full` decodes the whole record (for a copy
    under another suite or scene: the same line as the record itself would give, since decoding
    and encoding again changes nothing)."""

    __slots__ = ("line",)

    def __init__(self, fields: Mapping[str, Any], line: str):
        super().__init__(fields)
        self.line = line

    @staticmethod
    def of(rec: Mapping[str, Any]) -> EncodedRecord:
        return EncodedRecord({k: rec[k] for k in ENCODED_FIELDS if k in rec}, encode_record(rec))

    def full(self) -> dict[str, Any]:
        return json.loads(self.line)

    def __reduce__(self) -> tuple[Any, ...]:
        return (EncodedRecord, (dict(self), self.line))


def jsonable(obj: Any) -> Any:
    """``obj`` as JSON-ready data for a record: like the canonical form but ints stay ints."""
    t = type(obj)  # the exact built-in types first (a sweep converts every record): the same answers
    if t is float:
        return obj if obj - obj == 0.0 else _canon(obj)  # finite as it is
    if t is str or t is int or t is bool or obj is None:
        return obj
    if t is dict:
        return {k if type(k) is str else str(k): jsonable(v) for k, v in obj.items()}
    if t is list or t is tuple:
        return [jsonable(v) for v in obj]
    return _jsonable(obj)


def _jsonable(obj: Any) -> Any:
    if obj is None or isinstance(obj, bool | str | int):
        return obj
    if isinstance(obj, float):
        return _canon(obj) if not math.isfinite(obj) else obj
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if hasattr(obj, "item") and callable(obj.item):
        return jsonable(obj.item())
    return str(obj)


# ---------------------------------------------------------------------------------- displaying text

#: the invisible characters that reorder the text around them (bidirectional embeddings, overrides,
#: isolates and marks): a name holding one can show as another
_BIDI_CONTROLS = frozenset([0x061C, 0x200E, 0x200F, *range(0x202A, 0x202F), *range(0x2066, 0x206A)])


def display_text(value: Any) -> str:
    """``value`` as text that is safe to render anywhere (a terminal, a Markdown or HTML table, a chart
    title): every control character (C0, DEL, C1), line or paragraph separator, lone surrogate and
    bidirectional control is written as its escape (``\\x1b``, ``\\n``, ``\\u2028``, ...). Printable text
    comes back unchanged.

    A results file is data from outside: its suite, scene, planner, label, group and outcome strings
    go through this on their way into every report (bench.report, viz.report, the report's viewers),
    so a hostile line cannot break a table row or send escape sequences to a terminal."""
    text = value if isinstance(value, str) else str(value)
    if text.isprintable():  # the fast path; every character it lets through is safe
        return text
    import unicodedata

    out = []
    for ch in text:
        o = ord(ch)
        if o in _BIDI_CONTROLS or unicodedata.category(ch) in ("Cc", "Cs", "Zl", "Zp"):
            out.append(ch.encode("unicode_escape").decode("ascii"))
        else:
            out.append(ch)
    return "".join(out)


# ------------------------------------------------------------------------------------------ reading


@dataclass
class ResultsFile:
    """What :func:`read_results` found.

    records: the valid records in file order (the first record of each entry; see ``entry_id``)
    malformed: ``(line number, reason)`` for every line that was skipped
    duplicates: how many valid lines repeated an entry already seen (ignored)
    torn_tail: the file's last line has no newline (a killed writer; the next writer repairs it)
    """

    records: list[dict[str, Any]] = field(default_factory=list)
    malformed: list[tuple[int, str]] = field(default_factory=list)
    duplicates: int = 0
    torn_tail: bool = False

    def keys(self) -> set[str]:
        return {r["key"] for r in self.records}

    def entries(self) -> set[tuple[str, str, str]]:
        return {entry_id(r) for r in self.records}

    def notes(self, path: Any) -> list[str]:
        out = []
        if self.malformed:
            lines = ", ".join(str(n) for n, _ in self.malformed[:10])
            more = " ..." if len(self.malformed) > 10 else ""
            out.append(f"{path}: skipped {len(self.malformed)} malformed line(s): {lines}{more} "
                       f"(first: {self.malformed[0][1]})")
        if self.duplicates:
            out.append(f"{path}: ignored {self.duplicates} duplicate record(s)")
        return out


def entry_id(record: Mapping[str, Any]) -> tuple[str, str, str]:
    """A record's identity in the file: its run key plus the suite and scene it was run for (the
    same computation listed under two suites is two entries with one key)."""
    return (str(record["key"]), str(record.get("suite", "")), str(record.get("scene", "")))


#: the fields every record has (``bugnav bench`` writes them all, a run that raised or whose worker died
#: too) and that the readers need: the run key, where it ran (suite, scene), what ran, how it ended.
#: A line without one of them is not a record but a damaged line (reported, never used).
REQUIRED_FIELDS = ("key", "suite", "scene", "planner", "outcome")
#: optional fields that a reader uses as they are, when present: their type is checked too
_OPTIONAL_TYPES: dict[str, tuple[type, ...]] = {"label": (str,), "group": (str,), "robot": (str,),
                                                "scene_index": (int,)}


def _record_problem(obj: Mapping[str, Any]) -> str:
    """Why the JSON object ``obj`` is not a usable record ("" if it is one)."""
    for name in REQUIRED_FIELDS:
        if name not in obj:
            return f"missing field '{name}'"
        v = obj[name]
        if not isinstance(v, str):
            return f"field '{name}' must be a string, got {json.dumps(v)[:40]}"
        if not v and name in ("key", "planner", "outcome"):
            return f"field '{name}' is empty"
    for name, types in _OPTIONAL_TYPES.items():
        v = obj.get(name)
        if v is not None and (not isinstance(v, types) or isinstance(v, bool)):
            want = "an integer" if types == (int,) else "a string"
            return f"field '{name}' must be {want}, got {json.dumps(v)[:40]}"
    return ""


def _parse_line(raw: bytes, complete: bool = True) -> tuple[dict[str, Any] | None, str]:
    """The record on one line, or (None, why not). ``complete=False``: any JSON object with a key
    (what :func:`repair_tail` keeps: a whole line is never cut away, only a torn one)."""
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        return None, "not UTF-8"
    if not text.strip():
        return None, "empty line"
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as exc:
        return None, f"not JSON ({exc.msg} at column {exc.colno})"
    except RecursionError:  # [[[[... nested deeper than the interpreter's stack
        return None, "not JSON that can be read (nested too deeply)"
    except ValueError as exc:  # an integer of more than 4300 digits, ...
        return None, f"not JSON that can be read ({' '.join(str(exc).split(':')[0].split())[:100]})"
    if not isinstance(obj, dict):
        return None, "not a JSON object"
    key = obj.get("key")
    if not isinstance(key, str) or not key:
        return None, "no 'key'"
    why = _record_problem(obj) if complete else ""
    return (None, why) if why else (obj, "")


def read_results(path: str | os.PathLike[str]) -> ResultsFile:
    """Read a results file; a missing file reads as empty. Never raises on bad content."""
    out = ResultsFile()
    p = Path(path)
    if not p.exists():
        return out
    data = p.read_bytes()
    if not data:
        return out
    lines = data.split(b"\n")
    if lines[-1] == b"":
        lines.pop()
    else:
        out.torn_tail = True
    seen: set[tuple[str, str, str]] = set()
    for n, raw in enumerate(lines, start=1):
        rec, why = _parse_line(raw)
        if rec is None:
            if n == len(lines) and out.torn_tail:
                why = f"torn last line ({why})"
            if why != "empty line":
                out.malformed.append((n, why))
            continue
        eid = entry_id(rec)
        if eid in seen:
            out.duplicates += 1
            continue
        seen.add(eid)
        out.records.append(rec)
    return out


# ------------------------------------------------------------------------------------------ writing


def repair_tail(path: str | os.PathLike[str]) -> str:
    """Make ``path`` end at a line boundary before appending. Returns what was done ("" if nothing).

    A last line without a newline is parsed: if it is a complete record it gets its newline; otherwise
    (a torn write) it is truncated away.
    """
    p = Path(path)
    if not p.exists():
        return ""
    with open(p, "r+b") as f:
        size = f.seek(0, os.SEEK_END)
        if size == 0:
            return ""
        f.seek(size - 1)
        if f.read(1) == b"\n":
            return ""
        # find the start of the last line
        pos, block, start = size, 1 << 16, 0
        while pos > 0:
            lo = max(0, pos - block)
            f.seek(lo)
            chunk = f.read(pos - lo)
            i = chunk.rfind(b"\n")
            if i >= 0:
                start = lo + i + 1
                break
            pos = lo
        f.seek(start)
        tail = f.read(size - start)
        rec, _ = _parse_line(tail, complete=False)
        if rec is not None:
            f.seek(size)
            f.write(b"\n")
            f.flush()
            os.fsync(f.fileno())
            return f"{p}: added the missing newline after the last record"
        f.truncate(start)
        f.flush()
        os.fsync(f.fileno())
        return f"{p}: removed a torn last line ({size - start} bytes); its run will be redone"


class ResultsWriteError(ResultsError):
    """Appending to the results file failed (full disk, quota, I/O error); the file was cut back to
    the last complete batch, so nothing written before is damaged."""

    def __init__(self, path: Any, exc: OSError):
        self.path = Path(path)
        self.errno = exc.errno
        self.strerror = exc.strerror or str(exc)
        super().__init__(f"{self.path}: {self.strerror}")


def _write_all(fd: int, data: bytes) -> None:
    """``os.write`` until every byte is written (a write may be short)."""
    view = memoryview(data)
    while view:
        n = os.write(fd, view)
        view = view[n:]


_HELD: dict[str, Any] = {"depth": 0, "pending": None}  # see signals_held() and raise_when_safe()


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """A section that an interrupt must not split (a batch written and counted).

    SIGINT, SIGTERM and SIGHUP are blocked in this thread, and a handler that calls
    :func:`raise_when_safe` (``bugnav bench`` installs one for the three) keeps its exception until
    the section ends: blocking alone is not enough, because the kernel may hand a signal to another
    thread (numpy's BLAS threads, for one) and Python then runs the handler in the main thread anyway.
    """
    import signal

    sigs = {signal.SIGINT, signal.SIGTERM} | ({signal.SIGHUP} if hasattr(signal, "SIGHUP") else set())
    try:
        old = signal.pthread_sigmask(signal.SIG_BLOCK, sigs)
    except (AttributeError, OSError, ValueError):  # pragma: no cover - not POSIX
        old = None
    _HELD["depth"] += 1
    try:
        yield
    finally:
        _HELD["depth"] -= 1
        if old is not None:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)
        pending = _HELD["pending"]
        if _HELD["depth"] == 0 and pending is not None:
            _HELD["pending"] = None
            raise pending


def raise_when_safe(exc: BaseException) -> None:
    """For a signal handler: raise ``exc`` now, or at the end of the current :func:`signals_held`."""
    if _HELD["depth"] > 0:
        if _HELD["pending"] is None:
            _HELD["pending"] = exc
        return
    raise exc


def lock_path(path: str | os.PathLike[str]) -> Path:
    """The lock file of a results file: ``<results>.lock`` beside the real file (symlinks resolved)."""
    return Path(os.path.realpath(path) + ".lock")


def _proc_start(pid: int) -> int | None:
    """A process's start time (clock ticks since boot, Linux), to tell a pid from a reused one."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            data = f.read()
    except OSError:
        return None
    fields = data[data.rfind(b")") + 2:].split()
    try:
        if fields[0] == b"Z":  # a zombie: dead, only not reaped yet
            return -1
        return int(fields[19])
    except (IndexError, ValueError):
        return None


def _owner_alive(owner: Mapping[str, Any]) -> bool:
    """Is the process named by a lock file still running? (Another host's: assumed so.)"""
    import socket

    if owner.get("host") not in (None, socket.gethostname()):
        return True
    pid = owner.get("pid")
    if not isinstance(pid, int) or pid <= 0:
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    start = _proc_start(pid)
    if start == -1:
        return False
    return start is None or owner.get("start") in (None, start)


def _owner_text(owner: Mapping[str, Any] | None) -> str:
    if not owner:
        return "owner unknown"
    started = f", started {owner['started']}" if owner.get("started") else ""
    return f"pid {owner.get('pid')} on {owner.get('host')}{started}"


def _lock_holders(path: Path) -> list[int]:
    """Pids of the processes that have ``path`` open (Linux ``/proc/*/fd``; empty elsewhere). The
    flock of an inherited descriptor belongs to every process that has it, so this names them."""
    try:
        st = os.stat(path)
        pids = [int(d) for d in os.listdir("/proc") if d.isdigit()]
    except OSError:
        return []
    out = []
    for pid in pids:
        if pid == os.getpid():
            continue
        try:
            fds = os.listdir(f"/proc/{pid}/fd")
        except OSError:
            continue
        for fd in fds:
            try:
                s = os.stat(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            if (s.st_ino, s.st_dev) == (st.st_ino, st.st_dev):
                out.append(pid)
                break
    return out


class ResultsLock:
    """The lock that makes one sweep the only writer of a results file.

    ``<results>.lock`` holds the owner (pid, host, process start time, start date) and an exclusive
    ``flock``. It is opened close-on-exec and the sweep's workers are started fresh (``spawn``), so no
    worker ever holds it. Taking it:

    * the flock is free: it is ours; if the file still names another owner, that sweep died without
      releasing it (SIGKILL, power cut): a *stale* lock, taken over with a note;
    * the flock is busy and its owner runs: another sweep is writing, :class:`ResultsError`;
    * the flock is busy but its owner is dead: processes it left behind hold the descriptor (an older
      bugnav's orphaned workers, which never write to the file): the lock file is replaced by a new
      one (the old one's holders keep a lock on a deleted file) with a note naming them.

    Released (and the lock file removed) by :meth:`release`; a killed sweep leaves the file behind,
    which the next sweep takes over as above.
    """

    def __init__(self, results: str | os.PathLike[str]):
        self.results = Path(results)
        self.path = lock_path(results)
        self.fd: int | None = None
        self.notes: list[str] = []

    def _read_owner(self, fd: int) -> dict[str, Any] | None:
        try:
            data = os.pread(fd, 4096, 0)
            owner = json.loads(data.decode("utf-8")) if data.strip() else None
        except (OSError, ValueError):
            return None
        return owner if isinstance(owner, dict) else None

    def acquire(self) -> None:
        import fcntl
        import socket
        import sys
        import time

        for _ in range(8):
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
            except OSError as exc:
                raise ResultsError(f"{self.path}: cannot create the lock file: {exc.strerror}") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                owner = self._read_owner(fd)
                ino = os.fstat(fd).st_ino
                os.close(fd)
                if owner is None or _owner_alive(owner):
                    raise ResultsError(f"{self.results}: another sweep is writing to this file "
                                       f"({_owner_text(owner)}); wait for it to finish or stop it, then rerun "
                                       "(this sweep computed nothing)") from None
                holders = _lock_holders(self.path)
                try:
                    if os.stat(self.path).st_ino == ino:
                        os.unlink(self.path)
                except FileNotFoundError:
                    pass
                who = f" (still held by its leftover process(es) {', '.join(map(str, holders))}, which do not " \
                      "write to the file)" if holders else ""
                self.notes.append(f"{self.results}: took over the lock of a sweep that is no longer running "
                                  f"({_owner_text(owner)}){who}")
                continue
            st = os.fstat(fd)
            try:
                cur = os.stat(self.path)
            except FileNotFoundError:
                cur = None
            if cur is None or (cur.st_ino, cur.st_dev) != (st.st_ino, st.st_dev):
                os.close(fd)  # removed or replaced while we waited: try again on the current file
                continue
            owner = self._read_owner(fd)
            if owner and not self.notes:
                self.notes.append(f"{self.results}: took over the stale lock of a sweep that is no longer "
                                  f"running ({_owner_text(owner)})")
            me = {"pid": os.getpid(), "host": socket.gethostname(), "start": _proc_start(os.getpid()),
                  "started": time.strftime("%Y-%m-%d %H:%M:%S"), "argv": " ".join(sys.argv)[:300]}
            try:
                os.ftruncate(fd, 0)
                _write_all(fd, (json.dumps(me) + "\n").encode("utf-8"))
                os.fsync(fd)
            except OSError as exc:
                with contextlib.suppress(OSError):
                    os.unlink(self.path)
                os.close(fd)
                raise ResultsError(f"{self.path}: cannot write the lock file: {exc.strerror}") from None
            self.fd = fd
            return
        raise ResultsError(f"{self.path}: cannot take the lock (it keeps changing)")

    def release(self) -> None:
        if self.fd is None:
            return
        try:
            cur = os.stat(self.path)
            st = os.fstat(self.fd)
            if (cur.st_ino, cur.st_dev) == (st.st_ino, st.st_dev):
                os.unlink(self.path)
        except OSError:
            pass
        os.close(self.fd)
        self.fd = None


class ResultsWriter:
    """Appends records to a results file, one line each; ``write(batch)`` writes and fsyncs.

    While open it holds the file's :class:`ResultsLock`, so two sweeps cannot append to one file at
    once. A failed write (full disk, ...) cuts the file back to where the batch began and raises
    :class:`ResultsWriteError`: the file never holds a partial line written by this writer.
    """

    def __init__(self, path: str | os.PathLike[str]):
        self.path = Path(path)
        self.notes: list[str] = []
        self._fd: int | None = None
        self._lock: ResultsLock | None = None

    @property
    def note(self) -> str:
        return "; ".join(self.notes)

    def __enter__(self) -> ResultsWriter:
        self.open()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def open(self) -> None:
        if self.path.exists() and not self.path.is_file():
            raise ResultsError(f"{self.path}: not a regular file")
        if self.path.parent and not self.path.parent.exists():
            self.path.parent.mkdir(parents=True, exist_ok=True)
        lock = ResultsLock(self.path)
        lock.acquire()
        try:
            fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT | os.O_CLOEXEC, 0o644)
        except OSError as exc:
            lock.release()
            raise ResultsError(f"{self.path}: {exc.strerror}") from None
        try:
            repaired = repair_tail(self.path)
        except OSError as exc:
            os.close(fd)
            lock.release()
            raise ResultsError(f"{self.path}: cannot repair its last line: {exc.strerror}") from None
        self._lock, self._fd = lock, fd
        self.notes = list(lock.notes) + ([repaired] if repaired else [])

    def write(self, records: Iterable[Mapping[str, Any]]) -> int:
        """Append ``records`` (one line each), then fsync. Returns the number written."""
        if self._fd is None:
            raise RuntimeError("ResultsWriter is not open")
        n = 0
        buf = bytearray()
        for r in records:
            buf += (r.line if type(r) is EncodedRecord else encode_record(r)).encode("utf-8") + b"\n"
            n += 1
        if n:
            with signals_held():
                start = os.fstat(self._fd).st_size
                try:
                    _write_all(self._fd, bytes(buf))
                    os.fsync(self._fd)
                except OSError as exc:
                    with contextlib.suppress(OSError):
                        os.ftruncate(self._fd, start)
                        os.fsync(self._fd)
                    raise ResultsWriteError(self.path, exc) from None
        return n

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
        if self._lock is not None:
            self._lock.release()
            self._lock = None
