"""Opening the files a user names: regular files only, with a size limit, errors as one line.

Every path a user gives (scene files, map scene files, map_server YAML files and their images,
MovingAI ``.map`` and ``.scen`` files) is opened through :func:`open_regular` or read through
:func:`read_regular`. The file is opened with ``O_NONBLOCK`` first, so that opening a FIFO (named
pipe) returns at once instead of waiting for a writer, and then checked with ``fstat`` on the open
descriptor (no race between a check and the open): a FIFO, a socket, a device or a folder is refused
with one line (``<path>: is a FIFO (named pipe), not a regular file``). Symbolic links are followed.

Size limits (see ``docs/file-formats.md``): a file larger than ``max_bytes`` is refused before it is
read, with the limit and how to raise it in the message. The default for text files (scene files,
map YAML, ``.map``/``.scen``) is :data:`MAX_FILE_BYTES`, overridden by the environment variable
``BUGNAV_MAX_FILE_MB`` (megabytes, 10^6 bytes) or a ``max_bytes`` argument.
"""

from __future__ import annotations

import os
import stat
from typing import BinaryIO

from bugnav.errors import SceneError

__all__ = ["MAX_FILE_BYTES", "max_file_bytes", "open_regular", "read_regular", "describe_mode", "missing_reason"]

# The largest text file read by default: 64 MB. A scene at the vertex limit (1 000 000 vertices, see
# bugnav.world.validate.MAX_VERTICES) written by save_scene is about 45 MB.
MAX_FILE_BYTES = 64_000_000
ENV_MAX_FILE_MB = "BUGNAV_MAX_FILE_MB"


def max_file_bytes() -> int:
    """The text-file size limit in force: ``$BUGNAV_MAX_FILE_MB`` megabytes if set, else 64 MB."""
    env = os.environ.get(ENV_MAX_FILE_MB, "").strip()
    if env:
        try:
            mb = float(env)
        except ValueError:
            raise SceneError(f"{ENV_MAX_FILE_MB}={env!r}: expected a number of megabytes") from None
        if not mb > 0:
            raise SceneError(f"{ENV_MAX_FILE_MB}={env!r}: must be a positive number of megabytes")
        return int(mb * 1e6)
    return MAX_FILE_BYTES


def describe_mode(mode: int) -> str:
    """'a FIFO (named pipe)', 'a directory', ... for a non-regular ``st_mode``."""
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    return "not a regular file"


def missing_reason(path: str | os.PathLike[str]) -> str | None:
    """Why nothing can be found at ``path``, in words for a one-line error, or ``None`` if something is
    there (``os.stat`` succeeds: a file, a folder, a FIFO, ...).

    ``"does not exist"``, ``"cannot be resolved: symlink loop"`` (a symbolic link that leads back to
    itself, or a path through one), ``"is a broken symbolic link (to 'x')"``, ``"cannot be reached:
    permission denied"`` (a folder on the way that cannot be searched), ``"cannot be reached: a part
    of it is a file, not a folder"``, ``"cannot be reached: name too long"``. ``Path.exists()`` says
    False to all of them; a user who made a symlink loop needs to hear that it is one."""
    import errno

    p = os.fspath(path)
    if "\0" in p:
        return "cannot be reached: a path cannot contain a NUL character"
    try:
        os.stat(p)
        return None
    except OSError as exc:
        code = exc.errno
    if code == errno.ELOOP:
        return "cannot be resolved: symlink loop"
    if code == errno.ENOENT and os.path.islink(p):
        try:
            return f"is a broken symbolic link (to {os.readlink(p)!r}, which does not exist)"
        except OSError:
            return "is a broken symbolic link"
    if code in (errno.EACCES, errno.EPERM):
        return "cannot be reached: permission denied"
    if code == errno.ENOTDIR:
        return "cannot be reached: a part of it is a file, not a folder"
    if code == errno.ENAMETOOLONG:
        return "cannot be reached: name too long"
    if code == errno.ENOENT:
        return "does not exist"
    return f"cannot be reached: {os.strerror(code) if code else 'unknown error'}"


def _size(n: int) -> str:
    return f"{n / 1e6:.1f} MB" if n >= 100_000 else f"{n} bytes"


def open_regular(path: str | os.PathLike[str], what: str = "file", *, max_bytes: int | None = None,
                 limit_hint: str = "") -> BinaryIO:
    """Open ``path`` for reading in binary mode if it is a regular file (following symlinks).

    Raises :class:`SceneError` (one line naming the path) when it does not exist, is not a regular
    file, cannot be opened, or is larger than ``max_bytes`` (``None``: no size limit). ``what`` names
    the kind of file in the messages ("scene file", "map image", ...); ``limit_hint`` says how to
    raise the size limit.
    """
    p = os.fspath(path)
    if "\0" in p:  # os.open raises a bare ValueError on it
        raise SceneError(f"{p!r}: a path cannot contain a NUL character")
    try:
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        why = missing_reason(p) or "does not exist"
        raise SceneError(f"{p}: no such file" if why == "does not exist" else f"{p}: {why}") from None
    except IsADirectoryError:
        raise SceneError(f"{p}: is a directory, not a {what}") from None
    except OSError as exc:
        why = missing_reason(p)
        if why is not None:  # a symlink loop, a folder on the way that cannot be searched, ...
            raise SceneError(f"{p}: {why}") from None
        raise SceneError(f"{p}: cannot open the {what} ({exc.strerror or exc})") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise SceneError(f"{p}: is {describe_mode(st.st_mode)}, not a regular file (a {what} must be one)")
        if max_bytes is not None and st.st_size > max_bytes:
            hint = f"; {limit_hint}" if limit_hint else ""
            raise SceneError(f"{p}: the {what} is {_size(st.st_size)}, larger than the limit of "
                             f"{_size(max_bytes)}{hint}")
        os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_regular(path: str | os.PathLike[str], what: str = "file", *, max_bytes: int | None = -1,
                 limit_hint: str | None = None) -> bytes:
    """The bytes of a regular file (see :func:`open_regular`). ``max_bytes=-1`` (the default) means
    :func:`max_file_bytes`; ``None`` means no limit. A file that grows past the limit while it is
    read is refused too."""
    if max_bytes == -1:
        max_bytes = max_file_bytes()
        if limit_hint is None:
            limit_hint = f"set {ENV_MAX_FILE_MB} to raise it"
    p = os.fspath(path)
    with open_regular(p, what, max_bytes=max_bytes, limit_hint=limit_hint or "") as f:
        try:
            data = f.read() if max_bytes is None else f.read(max_bytes + 1)
        except OSError as exc:
            raise SceneError(f"{p}: cannot read the {what} ({exc.strerror or exc})") from None
    if max_bytes is not None and len(data) > max_bytes:
        hint = f"; {limit_hint}" if limit_hint else ""
        raise SceneError(f"{p}: the {what} is larger than the limit of {_size(max_bytes)}{hint}")
    return data

