"""The typer application and the conventions every command shares.

Feature modules add their commands to ``app``; this module adds none. What it holds is what keeps
the commands alike:

* :class:`BugnavGroup`: a usage error (a missing option or argument, a bad option value, an unknown
  option) is one ``error:`` line on stderr and exit code 2, like every other error - not click's box;
* :func:`cli_errors`: a :class:`~bugnav.errors.BugnavError` or an operating-system error inside a
  command is one ``error:`` line and exit code 2; a closed stdout ends the command quietly;
* :func:`names`: a list option takes repeated values, comma-separated values, or both
  (``-p bug1,bug2 -p alg1``);
* :func:`num`: the one way a number is printed (``1.000e+300``, not 300 digits);
* :func:`console` and :func:`table`: one rule for every table;
* :func:`output_file` / :func:`output_folder`: what ``-o/--out`` accepts, checked before any work.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import sys
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import typer
from typer.core import TyperGroup

from bugnav.errors import BugnavError

#: the width of a table when stdout is not a terminal and $COLUMNS is not set
PIPE_WIDTH = 100

# a closed stdout ends a command quietly with status 1, as click and rich do for the commands that
# print through them (the Python documentation's advice for SIGPIPE too)
EXIT_PIPE = 1
EXIT_USAGE = 2


def _click_exceptions() -> list[Any]:
    """The click exception modules in play: typer >= 0.2x raises its vendored copy of click's
    (``typer._click``), older ones click's own."""
    mods = []
    with contextlib.suppress(ImportError):
        from typer._click import exceptions as vendored  # type: ignore[attr-defined]

        mods.append(vendored)
    with contextlib.suppress(ImportError):
        from click import exceptions as upstream

        mods.append(upstream)
    return mods


_CX = _click_exceptions()
_NO_ARGS = tuple(m.NoArgsIsHelpError for m in _CX if hasattr(m, "NoArgsIsHelpError"))
_CLICK_ERRORS = tuple(m.ClickException for m in _CX if hasattr(m, "ClickException"))
_ABORT = tuple(m.Abort for m in _CX if hasattr(m, "Abort")) or (KeyboardInterrupt,)


def usage_line(exc: Any, command_path: str | None = None) -> str:
    """One line for a click usage error: ``error: bugnav run: missing option '--planner' / '-p'
    (bugnav run -h for help)``. ``command_path``: the command's path when the error carries no context
    (click's parser raises "option '-p' requires an argument" without one)."""
    msg = " ".join(exc.format_message().split())
    option, offered = getattr(exc, "option_name", None), getattr(exc, "possibilities", None)
    if isinstance(option, str) and offered and "no such option" in msg.lower():
        # click offers what difflib finds among '--x' spellings ('--nosuch' -> '--out': the dashes match);
        # the one suggestion rule of bugnav compares the names without them
        from bugnav.errors import did_you_mean

        names = {str(o).lstrip("-"): str(o) for o in offered}
        hint = did_you_mean(option.lstrip("-"), list(names))
        msg = f"no such option: {option}" + (f" (did you mean '{names[hint.split(chr(39))[1]]}'?)" if hint else "")
    cause = exc.__cause__
    if cause is not None and callable(getattr(cause, "errors", None)):  # typer's pydantic coercion
        with contextlib.suppress(Exception):
            err = cause.errors()[0]
            kind = {"int_parsing": "an integer", "int_type": "an integer", "float_parsing": "a number",
                    "float_type": "a number", "bool_parsing": "true or false"}.get(err.get("type"))
            head = msg.split(":", 1)[0] if msg.lower().startswith("invalid value") else "invalid value"
            if kind is not None:
                msg = f"{head}: expected {kind}, got {err.get('input')!r}"
            else:
                msg = f"{head}: {err.get('msg', '')[:1].lower()}{err.get('msg', '')[1:]}, got {err.get('input')!r}"
    msg = msg[:1].lower() + msg[1:]
    msg = msg.rstrip(".")
    ctx = getattr(exc, "ctx", None)
    path = ctx.command_path if ctx is not None else command_path
    if path:
        return f"error: {path}: {msg} ({path} -h for help)"
    return f"error: {msg}"


class BugnavGroup(TyperGroup):
    """The root command group: click's usage errors become one ``error:`` line and exit code 2.

    The whole command line runs through here, so this holds for every command and sub-command,
    whether run as ``bugnav`` or through typer's ``CliRunner``."""

    def main(self, args: Sequence[str] | None = None, prog_name: str | None = None,
             complete_var: str | None = None, standalone_mode: bool = True, **extra: Any) -> Any:
        prog_name = prog_name or "bugnav"  # also under `python -c`, `python -m`
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        try:
            rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except _NO_ARGS:  # `bugnav`, `bugnav import`: the help is printed
            sys.exit(EXIT_USAGE)
        except _CLICK_ERRORS as exc:  # UsageError, BadParameter, FileError, ...
            argv = list(sys.argv[1:] if args is None else args)
            typer.echo(usage_line(exc, self._command_path(prog_name, argv)), err=True)
            sys.exit(EXIT_USAGE)
        except _ABORT:  # an aborted prompt; there are none today
            typer.echo("error: aborted", err=True)
            sys.exit(1)
        except BrokenPipeError:
            _quiet_broken_pipe()
        sys.exit(rv if isinstance(rv, int) and not isinstance(rv, bool) else 0)


    def _command_path(self, prog_name: str, args: Sequence[str]) -> str:
        """``bugnav import ros`` for ``import ros x.yaml --start``: the (sub)commands named in ``args``."""
        path, cmd = [prog_name], self
        for a in args:
            sub = getattr(cmd, "commands", None)
            if sub is None:
                break
            if a in sub:
                path.append(a)
                cmd = sub[a]
            elif not a.startswith("-"):
                break
        return " ".join(path)


app = typer.Typer(
    name="bugnav",
    cls=BugnavGroup,
    help="Bug-family sensor-based motion planners: run, compare, benchmark.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


def _version(value: bool) -> None:
    if value:
        from bugnav import __version__

        typer.echo(f"bugnav {__version__}")
        raise typer.Exit()


@app.callback()
def _root(version: bool = typer.Option(False, "--version", "-V", callback=_version, is_eager=True,
                                       help="Print the version and exit.")) -> None:
    """Bug-family sensor-based motion planners: run, compare, benchmark."""


@contextlib.contextmanager
def cli_errors():
    """Turn user-facing errors into one line on stderr and exit code 2 (no traceback)."""
    try:
        yield
    except BugnavError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from None
    except BrokenPipeError as exc:
        if exc.filename is None:  # stdout/stderr went away (`bugnav ... | head -1`): exit quietly
            _silence_stdout()
            raise typer.Exit(EXIT_PIPE) from None
        typer.echo(f"error: {exc.filename}: {exc.strerror or exc}", err=True)
        raise typer.Exit(2) from None
    except OSError as exc:  # a path that cannot be read or written: missing, a file as a folder, ...
        what = exc.strerror or str(exc) or type(exc).__name__
        typer.echo(f"error: {exc.filename}: {what}" if exc.filename is not None else f"error: {what}", err=True)
        raise typer.Exit(2) from None
    except ValueError as exc:  # a bad value that got past the option checks (e.g. a generator parameter)
        first = next((line.strip() for line in str(exc).splitlines() if line.strip()), type(exc).__name__)
        typer.echo(f"error: {first}", err=True)  # the first line that says something (not a blank one)
        raise typer.Exit(2) from None


def _silence_stdout() -> None:
    """The reader of our output is gone: point stdout at /dev/null, so that the interpreter's flush
    at exit does not print a second error."""
    with contextlib.suppress(OSError, ValueError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())


def _quiet_broken_pipe() -> None:
    _silence_stdout()
    sys.exit(EXIT_PIPE)


def main() -> None:
    import bugnav.cli  # noqa: F401  (registers every command module)

    try:
        try:
            app()
        finally:
            sys.stdout.flush()  # a closed pipe shows here, not at interpreter exit
    except KeyboardInterrupt:
        sys.exit(130)
    except BrokenPipeError:
        _quiet_broken_pipe()


# ------------------------------------------------------------------------------------------ lists
def names(values: Iterable[str] | None) -> list[str]:
    """A list option's values: repeated, comma-separated, or both; blanks dropped, repeats kept once.

    >>> names(["bug1,bug2", "alg1", " bug1 ", ""])
    ['bug1', 'bug2', 'alg1']
    >>> names(None)
    []
    """
    out: list[str] = []
    for v in values or ():
        for part in str(v).split(","):
            part = part.strip()
            if part and part not in out:
                out.append(part)
    return out


_PARAM_SPLIT = re.compile(r",(?=\s*[A-Za-z_][\w.+-]*\s*=)")


def key_values(values: Iterable[str] | None) -> list[str]:
    """``KEY=VALUE`` options: repeated or comma-separated (``--param rows=4,cols=5``); a comma inside a
    value (``--param x=[1,2]``) stays in the value.

    >>> key_values(["rows=4,cols=5", "bug2.direction=right", "x=[1,2]"])
    ['rows=4', 'cols=5', 'bug2.direction=right', 'x=[1,2]']
    """
    out: list[str] = []
    for v in values or ():
        out.extend(p.strip() for p in _PARAM_SPLIT.split(str(v)) if p.strip())
    return out


def choose(option: str, value: str, choices: Sequence[str]) -> str:
    """``value`` if it is one of ``choices`` (case-insensitive), else a one-line error with a suggestion.

    >>> choose("--direction", "Left", ["left", "right"])
    'left'
    """
    from bugnav.errors import did_you_mean

    v = value.strip().lower()
    if v in choices:
        return v
    raise BugnavError(f"{option} {value!r}: use one of {', '.join(choices)}{did_you_mean(v, choices)}")


# ------------------------------------------------------------------------------------------ numbers
def num(x: float | None, nd: int = 3) -> str:
    """The one way bugnav's command line prints a number: ``nd`` decimals; a magnitude of 1e7 or more
    (or a non-zero one below the last decimal) in scientific notation with ``nd`` decimals; ``-`` for
    none (None, NaN) and ``inf`` / ``-inf`` for the infinities.

    >>> num(25.507603670738945), num(1e300), num(-2.5e-9), num(0.0), num(None), num(float("inf"))
    ('25.508', '1.000e+300', '-2.500e-09', '0.000', '-', 'inf')
    >>> num(12345678.9, 1), num(9999999.4, 1)
    ('1.2e+07', '9999999.4')
    """
    if x is None:
        return "-"
    try:
        v = float(x)
    except (TypeError, ValueError):
        return str(x)
    if math.isnan(v):
        return "-"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    if abs(v) >= 1e7 or (v != 0 and abs(v) < 0.5 * 10.0 ** -nd):
        return f"{v:.{nd}e}"
    return f"{v:.{nd}f}"


# ------------------------------------------------------------------------------------------ tables
def console(stderr: bool = False):
    """A rich console that follows the one table rule: as wide as the terminal; when the output is not
    a terminal (a pipe, a file), ``$COLUMNS`` columns if that is set, else :data:`PIPE_WIDTH`."""
    from rich.console import Console

    con = Console(highlight=False, stderr=stderr)
    if not con.is_terminal:
        width = PIPE_WIDTH
        with contextlib.suppress(ValueError):
            width = max(20, int(os.environ.get("COLUMNS", "")))
        con = Console(highlight=False, stderr=stderr, width=width)
    return con


def table(title: str | None, columns: Sequence[tuple[str, str]], rows: Iterable[Sequence[Any]] = (),
          styles: Iterable[str | None] | None = None, width: int | None = None):
    """A rich Table by the table rule, laid out for ``width`` columns (default: :func:`console`'s):
    every cell is one line. ``columns``: (header, how) where how is ``left`` / ``right`` (a column that
    keeps its full width) or ``text`` (free text that gives way when the table is too wide: a cell too
    long for its share ends in an ellipsis; the full text is in the command's ``--json``)."""
    from rich.table import Table

    rows = [[" ".join(str(c).split()) for c in r] for r in rows]  # one line per cell
    styles = list(styles) if styles is not None else [None] * len(rows)
    width = console().width if width is None else width
    natural = [max([len(h), *(len(r[i]) for r in rows)]) for i, (h, _) in enumerate(columns)]
    text = [i for i, (_, how) in enumerate(columns) if how == "text"]
    room = width - (3 * len(columns) + 1) - sum(n for i, n in enumerate(natural) if i not in text)
    share = _fair_shares([natural[i] for i in text], max(room, 0),
                         [min(len(columns[i][0]), natural[i], 4) for i in text])
    widths = dict(zip(text, share, strict=True))
    t = Table(title=title, title_justify="left")
    for i, (header, how) in enumerate(columns):
        w = widths.get(i, natural[i])
        t.add_column(header, justify="left" if how == "text" else how, no_wrap=True,  # type: ignore[arg-type]
                     overflow="ellipsis", width=w, min_width=w, max_width=w)
    for r, st in zip(rows, styles, strict=True):
        t.add_row(*r, style=st)
    return t


def _fair_shares(wants: list[int], room: int, least: list[int] | None = None) -> list[int]:
    """Split ``room`` among columns that want ``wants``: none gets more than it wants, the rest is shared
    evenly (water filling); none gets less than ``least``, even when that overflows.

    >>> _fair_shares([5, 40, 40], 50)
    [5, 22, 23]
    >>> _fair_shares([30, 30], 10, [8, 8])
    [8, 8]
    """
    least = least or [1] * len(wants)
    out = _water(wants, room)
    return [max(o, m) for o, m in zip(out, least, strict=True)]


def _water(wants: list[int], room: int) -> list[int]:
    out = [0] * len(wants)
    left = list(range(len(wants)))
    while left:
        each = room // len(left)
        small = [i for i in left if wants[i] <= each]
        if not small:
            for k, i in enumerate(left):
                out[i] = each + (1 if k >= len(left) - room % len(left) else 0)
            return out
        for i in small:
            out[i] = wants[i]
            room -= wants[i]
            left.remove(i)
    return out


def print_table(title: str | None, columns: Sequence[tuple[str, str]], rows: Iterable[Sequence[Any]],
                styles: Iterable[str | None] | None = None, out: str | os.PathLike[str] | None = None) -> None:
    """Print a table by the table rule (:func:`table`), or write it to the file ``out`` as plain text,
    every cell in full."""
    if out is None:
        con = console()
        con.print(table(title, columns, rows, styles, width=con.width))
        return
    import io

    from rich.console import Console

    buf = io.StringIO()
    Console(highlight=False, width=100_000, file=buf, color_system=None).print(
        table(title, columns, rows, styles, width=100_000))
    emit("\n".join(line.rstrip() for line in buf.getvalue().splitlines()), out)


def emit(text: str, out: str | os.PathLike[str] | None) -> None:
    """Print ``text``, or write it to the file ``out`` (and say so on stderr)."""
    if out is None:
        typer.echo(text)
        return
    p = output_file(out, "--out", None)
    write_output(p, text if text.endswith("\n") else text + "\n")
    typer.echo(f"wrote {p}", err=True)


def _not_regular(p: Path) -> str | None:
    """How an existing ``p`` (followed through symlinks) is not a regular file, or None."""
    import errno
    import stat

    from bugnav.io.files import describe_mode

    try:
        st = os.stat(p)
    except OSError as exc:  # missing: fine; a loop of symlinks: replacing it would replace a link
        return "a loop of symbolic links" if exc.errno == errno.ELOOP else None
    return None if stat.S_ISREG(st.st_mode) else describe_mode(st.st_mode)


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike[str]):
    """Write a command's output file atomically: yields a temporary path beside the target (with the
    target's suffix, so that a picture's format is the same); when the block ends, the file is flushed
    to disk and replaces the target in one ``os.replace`` - through a symlink, whose target is
    replaced, never the link. A failure (``No space left on device``, ...) leaves an existing file
    exactly as it was, removes the temporary file, and is one line naming the file. An existing
    target that is not a regular file (a device such as /dev/full, a FIFO) is refused, not replaced."""
    import secrets
    import stat

    p = Path(path)
    why = _not_regular(p)
    if why is not None:
        raise BugnavError(f"{p}: is {why}, not a regular file (bugnav writes its output only to regular files)")
    real = Path(os.path.realpath(p))
    tmp = real.with_name(f".{real.stem}.{secrets.token_hex(6)}.tmp{real.suffix}")
    try:
        mode = stat.S_IMODE(os.stat(real).st_mode)
    except OSError:
        mode = None
    try:
        yield tmp
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        if mode is not None:
            os.chmod(tmp, mode)
        os.replace(tmp, real)
    except OSError as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise BugnavError(f"{p}: {exc.strerror or exc}") from None
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


class StagedFolder:
    """What :func:`staged_folder` yields: ``path``, the staging folder to write into, and
    :meth:`final`, where a path written there ends up."""

    def __init__(self, out: Path, path: Path):
        self.out, self.path = out, path

    def final(self, p: str | os.PathLike[str]) -> Path:
        """The place in ``out`` of ``p`` (a path in the staging folder; any other path is returned as is)."""
        p = Path(p)
        try:
            return self.out / p.relative_to(self.path)
        except ValueError:
            return p

    def text(self, s: str) -> str:
        """``s`` (a message) with the staging folder's path replaced by ``out``."""
        return s.replace(str(self.path), str(self.out))


@contextlib.contextmanager
def staged_folder(out: str | os.PathLike[str]):
    """Write a command's output folder so that every file in it stays whole: the command writes into a
    hidden staging folder inside ``out`` (yielded as a :class:`StagedFolder`); when the block ends, each
    file is flushed to disk and then moved over its place in ``out`` (``os.replace``, through a symlink
    as :func:`atomic_output` does). A failure (a full disk, ...) removes the staging folder and leaves the
    files ``out`` held before exactly as they were, and is one line naming the file; a kill leaves them
    whole too (with a hidden ``.bugnav-staging-*`` folder, which a later run does not read)."""
    import shutil
    import stat
    import tempfile

    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        stage = StagedFolder(out, Path(tempfile.mkdtemp(prefix=".bugnav-staging-", dir=out)))
    except OSError as exc:
        raise BugnavError(f"{out}: cannot write there ({exc.strerror or exc})") from None
    try:
        try:
            yield stage
            files = sorted(p for p in stage.path.rglob("*") if p.is_file())
            for f in files:
                dest = stage.final(f)
                why = _not_regular(dest)
                if why is not None:
                    raise BugnavError(f"{dest}: is {why}, not a regular file (bugnav writes its output only to "
                                      f"regular files)")
                try:
                    fd = os.open(f, os.O_RDONLY)
                    try:
                        os.fsync(fd)
                    finally:
                        os.close(fd)
                except OSError as exc:
                    raise BugnavError(f"{dest}: {exc.strerror or exc}") from None
            for f in files:
                dest = stage.final(f)
                try:
                    dest.parent.mkdir(parents=True, exist_ok=True)
                    real = Path(os.path.realpath(dest))
                    with contextlib.suppress(OSError):
                        os.chmod(f, stat.S_IMODE(os.stat(real).st_mode))
                    os.replace(f, real)
                except OSError as exc:
                    raise BugnavError(f"{dest}: {exc.strerror or exc}") from None
        except OSError as exc:
            where = stage.final(exc.filename) if exc.filename is not None else out
            raise BugnavError(f"{where}: {exc.strerror or exc}") from None
        except BugnavError as exc:
            raise BugnavError(stage.text(str(exc))) from None
    finally:
        shutil.rmtree(stage.path, ignore_errors=True)


def write_output(path: str | os.PathLike[str], text: str) -> None:
    """``text`` (UTF-8) to the file ``path``, atomically (:func:`atomic_output`)."""
    with atomic_output(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def dump_json(data: Any, out: str | os.PathLike[str] | None = None) -> None:
    """Strict JSON (non-finite numbers as null) on stdout, or to the file ``out``."""
    emit(json.dumps(jsonable(data), allow_nan=False, ensure_ascii=False), out)


def jsonable(x: Any) -> Any:
    """Plain JSON data: numpy arrays and scalars become lists and numbers; NaN and +-inf become null."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if hasattr(x, "tolist") and not isinstance(x, (str, bytes)):  # numpy array or scalar
        return jsonable(x.tolist())
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


# ------------------------------------------------------------------------------------------ outputs
PICTURES = (".png", ".svg", ".pdf")


def output_file(path: str | os.PathLike[str], option: str = "--out",
                suffixes: Sequence[str] | None = None) -> Path:
    """The file ``option`` names, checked before any work: its suffix one of ``suffixes`` (when given),
    not a folder, its folder created if missing - or a one-line error naming the real problem."""
    p = Path(path)
    if p.is_dir():
        raise BugnavError(f"{option} {p}: is a folder; give a file name")
    why = _not_regular(p)
    if why is not None:  # a device (/dev/full), a FIFO: never replaced by a regular file
        raise BugnavError(f"{option} {p}: is {why}, not a regular file (bugnav writes its output only to "
                          f"regular files)")
    if suffixes is not None and p.suffix.lower() not in suffixes:
        got = f"'{p.suffix}'" if p.suffix else "no extension"
        raise BugnavError(f"{option} {p}: the file name must end in {_or(suffixes)} (it has {got})")
    _make_parent(p, option)
    return p


def _or(words: Sequence[str]) -> str:
    """``a``, ``a or b``, ``a, b or c``."""
    words = list(words)
    return words[0] if len(words) == 1 else f"{', '.join(words[:-1])} or {words[-1]}"


def output_folder(path: str | os.PathLike[str], option: str = "--out") -> Path:
    """The folder ``option`` names, created if missing; a file there (or above) is a one-line error."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise BugnavError(f"{option} {p}: is a file; {option} takes a folder")
    _make_parent(p / "x", option, shown=p)
    return p


def _make_parent(p: Path, option: str, shown: Path | None = None) -> None:
    """Create ``p``'s folder; errors name ``shown`` (default ``p``), the path the user gave."""
    folder = p.parent
    shown = p if shown is None else shown
    for above in (folder, *folder.parents):
        if above.exists() or above.is_symlink():
            if not above.exists():  # a symlink to nothing, or a loop of them
                raise BugnavError(f"{option} {shown}: cannot create it: {above} is a symbolic link to nothing "
                                  f"(or a loop of them)")
            if not above.is_dir():
                raise BugnavError(f"{option} {shown}: cannot create it: {above} is a file, not a folder")
            break
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise BugnavError(f"{option} {shown}: cannot create the folder {folder} ({exc.strerror or exc})") from None


def progress_bar(console, *, transient: bool):
    """The rich bar the long commands (bench, animate) show on a terminal: spinner, phase, bar, count
    (a ``count`` field of the task), elapsed and remaining time."""
    from rich.progress import BarColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    return Progress(SpinnerColumn(), TextColumn("{task.description}"), BarColumn(),
                    TextColumn("{task.fields[count]}"), TimeElapsedColumn(), TimeRemainingColumn(),
                    console=console, transient=transient, refresh_per_second=8)
