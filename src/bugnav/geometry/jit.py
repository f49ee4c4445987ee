"""Optional numba for the geometry kernels, and what the user sees of it.

numba is a dependency of the package, but the ray caster's numpy backend must work without it. With
numba importable, :func:`jit` is ``numba.njit(cache=True)``, :func:`jit_parallel` the same with
``parallel=True`` and :data:`prange` ``numba.prange``; without it they leave the function as it is
(plain Python) and ``prange`` is ``range``. :data:`HAVE_NUMBA` says which.

Every kernel is cached on disk (``cache=True``; numba keeps the cache beside the module, or in its
user cache directory when the package folder is not writable), so it is compiled once per install
(``make install`` compiles them all: ``python -m bugnav.sim.warm``). When a kernel does compile, one
line says so on stderr (:class:`CompileNotice`, once per process; ``BUGNAV_QUIET=1`` silences it), and
:func:`compile_watch` measures the time numba spends compiling or loading kernels inside a block, so
that the run loops keep it out of a Result's ``wall_time`` (it goes to ``extra["compile_time"]``).
"""

from __future__ import annotations

import contextlib
import os
import stat
import sys
import time

try:
    import numba

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only where numba is missing
    numba = None
    HAVE_NUMBA = False


def _cache_probe():  # pragma: no cover - never called: numba's cache locators are asked about its file
    pass


def ensure_cache_dir(probe=_cache_probe) -> str | None:
    """Give numba a cache folder if it has none for bugnav's kernels (every kernel is ``cache=True``).

    numba keeps a kernel's cache in ``__pycache__`` beside its module, else in the user's cache folder
    (``$XDG_CACHE_HOME`` or ``~/.cache``), else in ``$NUMBA_CACHE_DIR``. A read-only install run by a
    user without a writable home has none of them, and numba then refuses every ``cache=True`` kernel
    at import (``RuntimeError: cannot cache function ...: no locator available``). Then this points
    ``numba.config.CACHE_DIR`` at a private folder of the user's in the temporary folder,
    ``bugnav-numba-<uid>``: created with mode 0700, and used only if it is a real folder (not a link)
    owned by the user that no one else can write; otherwise a fresh private folder for this process.
    Returns the folder chosen, or None when numba had one (or numba is missing)."""
    if not HAVE_NUMBA:
        return None
    import tempfile

    from numba.core.caching import FunctionCache

    try:
        FunctionCache(probe)
        return None
    except RuntimeError:
        pass
    uid = os.getuid() if hasattr(os, "getuid") else 0
    path = os.path.join(tempfile.gettempdir(), f"bugnav-numba-{uid}")
    try:
        os.mkdir(path, 0o700)
    except FileExistsError:
        pass
    except OSError:
        path = ""
    if path:
        try:
            st = os.lstat(path)  # the folder itself, never what a link points at
            safe = stat.S_ISDIR(st.st_mode) and st.st_uid == uid and not st.st_mode & 0o022
        except OSError:
            safe = False
        if not safe:
            path = ""
    if not path:
        path = tempfile.mkdtemp(prefix="bugnav-numba-")
    numba.config.CACHE_DIR = path
    return path


#: the cache folder bugnav gave numba at import, or None (numba had one: see :func:`ensure_cache_dir`)
FALLBACK_CACHE_DIR = ensure_cache_dir() if HAVE_NUMBA else None

if HAVE_NUMBA:
    jit = numba.njit(cache=True)
    jit_parallel = numba.njit(cache=True, parallel=True)
    prange = numba.prange
else:  # pragma: no cover
    def jit(f):
        return f

    jit_parallel = jit
    prange = range


if HAVE_NUMBA:
    from numba.core import event as _event

    _Listener = _event.Listener
else:  # pragma: no cover
    _event = None
    _Listener = object


class CompileNotice(_Listener):
    """A numba event listener: at the first kernel compilation of the process (a cache miss, never a
    cache load) it writes one line to stderr, and when that outermost compilation ends, how long it
    took. Registered once, when this module is imported."""

    def __init__(self, stream=None):
        self._stream = stream
        self._depth = 0
        self._t0 = 0.0
        self.compiled = 0

    def on_start(self, event) -> None:
        if self._depth == 0:
            self._t0 = time.perf_counter()
            if self.compiled == 0 and not os.environ.get("BUGNAV_QUIET"):
                self._write("bugnav: compiling numba kernels (once; later runs load them from the cache) ...")
        self._depth += 1

    def on_end(self, event) -> None:
        self._depth -= 1
        if self._depth == 0:
            self.compiled += 1

    def _write(self, text: str) -> None:
        stream = self._stream or sys.stderr
        try:
            print(text, file=stream, flush=True)
        except (OSError, ValueError):  # a closed stderr: the notice is a courtesy
            pass


class _Watch(_Listener):
    """Seconds numba held its compiler lock (compiling or loading kernels) inside a :func:`compile_watch`."""

    def __init__(self):
        self._depth = 0
        self._t0 = 0.0
        self.seconds = 0.0

    def on_start(self, event) -> None:
        if self._depth == 0:
            self._t0 = time.perf_counter()
        self._depth += 1

    def on_end(self, event) -> None:
        self._depth -= 1
        if self._depth == 0:
            self.seconds += time.perf_counter() - self._t0


@contextlib.contextmanager
def compile_watch():
    """``with compile_watch() as w: ...``: ``w.seconds`` is the time numba spent compiling or loading
    kernels from its cache inside the block (0.0 without numba)."""
    w = _Watch()
    if not HAVE_NUMBA:
        yield w
        return
    with _event.install_listener("numba:compiler_lock", w):
        yield w


#: the process's compile notice (registered with numba once, here)
NOTICE = CompileNotice()
if HAVE_NUMBA:
    _event.register("numba:compile", NOTICE)
