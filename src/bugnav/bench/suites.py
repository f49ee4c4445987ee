"""Benchmark suites: named lists of scenes, described by a small spec language.

Grammar (one suite per command-line argument)::

    SUITE  := [NAME "="] SOURCE ("+" SOURCE)*
    SOURCE := "builtin"                          every scene of the built-in library
            | "gen:" KIND (":" KEY "=" VALUE)*   a seeded generator; keys seed (0), count (100),
                                                 any other key is passed to the generator
            | "movingai:" PATH (":" KEY "=" VALUE)*
                                                 a MovingAI .map (its .scen beside it) or a folder of
                                                 them; keys limit (scenarios per map, 10, spread
                                                 evenly over the .scen file), maps=a,b (folder:
                                                 only these maps), missing=skip (a note instead of
                                                 an error when PATH does not exist)
            | "dir:" PATH | PATH                 a folder of scene files (*.yaml, *.yml, *.json) or
                                                 one scene file
            | "default" | "smoke" | "vehicle"    a named suite (see NAMED_SUITES)

``NAME`` (letters, digits, ``_.-``) names the suite in the results and the report; without it the
suite is called by its spec text. ``$BUGNAV_DATA`` in a path is the shared data folder, looked for in
this order (:func:`find_data_dir`): the folder given explicitly (``resolve_suite(..., data_dir=)``, what
a command line's ``--data`` passes), the environment variable ``BUGNAV_DATA``, then
``../shared/data`` beside the bugnav checkout this code runs from (an editable install), then beside
the checkout that holds the current folder (a ``pip install .`` run from its clone). When none is
found the error (or, with ``missing=skip``, the note) says how to point at it.

Examples: ``builtin``, ``gen:maze:seed=1:count=200``, ``mazes=gen:maze:count=50+gen:spiral:count=50``,
``movingai:$BUGNAV_DATA/movingai/den009d.map:limit=20``, ``scenes/``.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bugnav.bench.sources import (
    BuiltinSource,
    FileSource,
    GeneratedSource,
    MovingAISource,
    SceneLoader,
    absolute,
    map_edges,
    source_of,
)
from bugnav.errors import BugnavError
from bugnav.io.movingai import spread_indices  # noqa: F401  (re-exported)


class SuiteError(BugnavError, ValueError):
    """A suite spec is invalid or names something that does not exist (one line, names the spec)."""


@dataclass(frozen=True)
class SuiteScene:
    """One scene of a suite: its :class:`~bugnav.bench.sources.SceneSource` (a Scene is wrapped), not the
    scene itself - a sweep's workers load it. ``name`` is unique in the suite; ``group`` is the source
    it came from (``builtin``, ``gen:maze``, ``movingai:den009d``, ``dir:<path>``). ``scene`` loads it
    here (and keeps it)."""

    source: Any
    name: str
    group: str

    def __post_init__(self) -> None:
        object.__setattr__(self, "source", source_of(self.source))

    @property
    def scene(self) -> Any:
        got = self.__dict__.get("_scene")
        if got is None:
            got = self.source.load(SceneLoader(maps=1))
            object.__setattr__(self, "_scene", got)
        return got

    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k != "_scene"}


@dataclass(frozen=True)
class Suite:
    name: str
    spec: str
    scenes: tuple[SuiteScene, ...]
    notes: tuple[str, ...] = ()

    def __len__(self) -> int:
        return len(self.scenes)

    def load(self, loader: SceneLoader | None = None) -> dict[str, Any]:
        """Every scene of the suite, built here, by name (one loader: each map read once)."""
        ld = loader if loader is not None else SceneLoader()
        return {s.name: s.source.load(ld) for s in self.scenes}

    def groups(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for s in self.scenes:
            out[s.group] = out.get(s.group, 0) + 1
        return out


# The generators' kinds used by the default suite, with the scene count of each. The default suite is
# dense and concave on purpose: sparse convex fields are nearly straight lines for every planner.
DEFAULT_GENERATED = (
    ("random_convex", 150),
    ("random_nonconvex", 150),
    ("maze", 150),
    ("rooms", 150),
    ("spiral", 150),
    ("u_trap", 150),
    ("goal_walled", 50),
    ("start_walled", 50),
)
# The MovingAI sample: the small maps (40-400 polygon vertices each), 5 scenarios each, 3 of maze-100-1
# (3 746 vertices, one-cell corridors: the hardest real map here, ~30 s for all nine point planners on
# its three), and 2 each of the 512 x 512 maps 16room_000 (~10 000 vertices) and random512-10-0
# (~100 000), whose exact shortest paths the lazy visibility graph answers in about a second
# (docs/optimal.md).
DEFAULT_MOVINGAI_MAPS = ("arena", "den009d", "den020d", "den101d", "ht_store", "lak110d", "orz106d")
DEFAULT_MOVINGAI_BIG_MAPS = ("16room_000", "random512-10-0")
_DEFAULT_SPEC = "+".join(
    ["builtin"]
    + [f"gen:{kind}:seed=1:count={count}" for kind, count in DEFAULT_GENERATED]
    + [f"movingai:$BUGNAV_DATA/movingai:limit=5:maps={','.join(DEFAULT_MOVINGAI_MAPS)}:missing=skip",
       "movingai:$BUGNAV_DATA/movingai/maze-100-1.map:limit=3:missing=skip",
       f"movingai:$BUGNAV_DATA/movingai:limit=2:maps={','.join(DEFAULT_MOVINGAI_BIG_MAPS)}:missing=skip"]
)

# The vehicle suite: the library plus generated scenes at the vehicle's scale (metres; the robot is a
# 0.5 m disk at 0.75 m/s), small enough that every vehicle planner runs it in minutes.
_VEHICLE_SPEC = "+".join([
    "builtin",
    "gen:random_convex:seed=2:count=10:size=30:n=12:r_min=1:r_max=3:gap=1.0",
    "gen:maze:seed=2:count=10:rows=4:cols=4",
    "gen:rooms:seed=2:count=10:width=24:height=18",
    "gen:u_trap:seed=2:count=5",
])

# Named suites: name -> spec.
NAMED_SUITES: Mapping[str, str] = {
    "default": _DEFAULT_SPEC,
    "vehicle": _VEHICLE_SPEC,
    "smoke": "builtin+gen:random_nonconvex:seed=1:count=5+gen:maze:seed=1:count=5",
}

_NAME_RE = re.compile(r"^([A-Za-z0-9_.-]+)=(?=.)")
_OPTION_RE = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)=(.*)$")
SCENE_SUFFIXES = (".yaml", ".yml", ".json")


DATA_HINT = ("set BUGNAV_DATA=/path/to/data (the folder holding movingai/ and ros/) or run from a bugnav "
             "checkout that has ../shared/data")


class DataNotFound(SuiteError):
    """No shared data folder was found (the message says how to point at one)."""


def _is_checkout(root: Path) -> bool:
    """``root`` is a bugnav source checkout (its pyproject.toml names the project bugnav)."""
    try:
        text = (root / "pyproject.toml").read_text(encoding="utf-8", errors="replace")[:4000]
    except OSError:
        return False
    return bool(re.search(r'(?m)^name\s*=\s*"bugnav"\s*$', text)) and (root / "src" / "bugnav").is_dir()


def _checkout_roots(package_file: Path, cwd: Path) -> list[Path]:
    """Candidate checkouts: the one holding ``package_file`` (src/bugnav/bench/suites.py, an editable
    install), then the one holding ``cwd`` (cwd or a parent)."""
    out: list[Path] = []
    parents = package_file.resolve().parents
    if len(parents) > 3 and _is_checkout(parents[3]):
        out.append(parents[3])
    for d in (cwd, *cwd.parents):
        if _is_checkout(d):
            if d not in out:
                out.append(d)
            break
    return out


def find_data_dir(explicit: str | os.PathLike[str] | None = None, *, package_file: str | None = None,
                  cwd: str | None = None) -> tuple[Path | None, str]:
    """``(folder, how it was found)``, or ``(None, why not)``; see the module docstring for the order.
    An explicit folder or ``$BUGNAV_DATA`` is returned even if it does not exist (the caller's error
    then names it)."""
    if explicit is not None:
        return Path(os.path.expanduser(os.fspath(explicit))), "given explicitly"
    env = os.environ.get("BUGNAV_DATA")
    if env:
        return Path(os.path.expanduser(env)), "from $BUGNAV_DATA"
    roots = _checkout_roots(Path(package_file or __file__), Path(cwd or os.getcwd()))
    for root in roots:
        cand = root.parent / "shared" / "data"
        if cand.is_dir():
            return cand, f"beside the checkout {root}"
    if roots:
        return None, f"no ../shared/data beside the checkout {roots[0]}"
    return None, "BUGNAV_DATA is not set and bugnav is not run from a checkout"


def bugnav_data_dir(explicit: str | os.PathLike[str] | None = None) -> Path:
    """The shared data folder (see :func:`find_data_dir`); :class:`DataNotFound` (one line, with
    how to point at it) if there is none."""
    d, why = find_data_dir(explicit)
    if d is None:
        raise DataNotFound(f"shared data folder not found ({why}): {DATA_HINT}")
    return d


def _expand(path: str, data_dir: str | os.PathLike[str] | None = None) -> Path:
    if "$BUGNAV_DATA" in path or "${BUGNAV_DATA}" in path:
        d = str(bugnav_data_dir(data_dir))
        path = path.replace("${BUGNAV_DATA}", d).replace("$BUGNAV_DATA", d)
    return Path(os.path.expanduser(path))


def _value(text: str) -> Any:
    try:
        return json.loads(text)
    except (ValueError, RecursionError):  # not JSON (or nested deeper than the stack): the text itself
        return text


def _int_option(spec: str, opts: dict[str, str], key: str, default: int, minimum: int = 0) -> int:
    if key not in opts:
        return default
    raw = opts.pop(key)
    try:
        v = int(raw)
    except ValueError:
        raise SuiteError(f"suite {spec!r}: {key}={raw!r} is not an integer") from None
    if v < minimum:
        raise SuiteError(f"suite {spec!r}: {key}={v} must be >= {minimum}")
    return v


def _split_options(spec: str, tokens: list[str]) -> dict[str, str]:
    opts: dict[str, str] = {}
    for t in tokens:
        m = _OPTION_RE.match(t)
        if not m:
            raise SuiteError(f"suite {spec!r}: {t!r} is not KEY=VALUE")
        if m.group(1) in opts:
            raise SuiteError(f"suite {spec!r}: option {m.group(1)!r} given twice")
        opts[m.group(1)] = m.group(2)
    return opts


def _no_more(spec: str, opts: Mapping[str, str], what: str) -> None:
    if opts:
        raise SuiteError(f"suite {spec!r}: unknown option(s) for {what}: {', '.join(sorted(opts))}")


def _scene_list(obj: Any) -> list[Any]:
    if isinstance(obj, Mapping):
        return list(obj.values())
    return list(obj)


# ------------------------------------------------------------------------------------------ sources


def _builtin(spec: str, opts: dict[str, str]) -> list[SuiteScene]:
    _no_more(spec, opts, "builtin")
    from bugnav.scenes.library import builtin_names

    return [SuiteScene(BuiltinSource(n), n, "builtin") for n in builtin_names()]


def _generated(spec: str, kind: str, opts: dict[str, str]) -> list[SuiteScene]:
    seed = _int_option(spec, opts, "seed", 0)
    count = _int_option(spec, opts, "count", 100, minimum=1)
    if count > 1_000_000:  # as `bugnav generate --count`; count=99999999999 generated for ever, even --dry-run
        raise SuiteError(f"suite {spec!r}: count={count} must be <= 1000000")
    kwargs = {k: _value(v) for k, v in opts.items()}
    from bugnav.scenes import generators
    from bugnav.scenes.placement import reference_rule

    try:  # the first scene is built here, so that a bad kind or option is one line now, not later
        with reference_rule():  # the same scene without numba: a parent that only hands out work loads none
            generators.generate(kind, seed, 1, **kwargs)
    except BugnavError as exc:
        raise SuiteError(f"suite {spec!r}: {exc}") from None
    except (TypeError, ValueError, KeyError) as exc:
        raise SuiteError(f"suite {spec!r}: generator {kind!r} rejected its options: {exc}") from None
    params = tuple(sorted(kwargs.items()))
    return [SuiteScene(GeneratedSource(f"{kind}-s{seed}-{i:03d}", kind, seed, i, params), f"{kind}-s{seed}-{i:03d}",
                       f"gen:{kind}") for i in range(count)]


def _folder_files(path: Path, wanted: Callable[[Path], bool],
                  what: str = "scene file") -> tuple[list[Path], list[tuple[Path, str]]]:
    """The regular files of the folder ``path`` that ``wanted`` (``*.yaml``, ``*.yml``, ``*.json``; or
    ``*.map``), and ``(entry, why)`` for every other entry named like one: a folder, a FIFO, a
    socket, a device (never opened: opening a FIFO waits for a writer forever), a symlink loop or a
    broken link. Such an entry is skipped with a note saying which and why: a sweep of the rest goes
    on, and nobody wonders where a scene went."""
    import stat

    from bugnav.io.files import describe_mode, missing_reason

    files: list[Path] = []
    skipped: list[tuple[Path, str]] = []
    for p in sorted(path.iterdir()):
        if not wanted(p):
            continue
        try:
            mode = os.stat(p).st_mode  # follows a symlink; opens nothing
        except OSError:
            why = missing_reason(p) or "cannot be read"
        else:
            if stat.S_ISREG(mode):
                files.append(p)
                continue
            why = f"is {describe_mode(mode)}, not a {what}" + ("" if stat.S_ISDIR(mode) else " (not opened)")
        skipped.append((p, why))
    return files, skipped


def _scene_files(spec: str, path: Path) -> tuple[list[SuiteScene], list[str]]:
    notes: list[str] = []
    if path.is_dir():
        files, skipped = _folder_files(path, lambda p: p.suffix.lower() in SCENE_SUFFIXES)
        if not files:
            first = f"{skipped[0][0]}: {skipped[0][1]}" if skipped else ""
            more = f" (skipped {len(skipped)}: {first}{' ...' if len(skipped) > 1 else ''})" if skipped else ""
            raise SuiteError(f"suite {spec!r}: no scene files (*.yaml, *.yml, *.json) in {path}{more}")
        notes = [f"suite {spec!r}: skipped {entry}: {why}" for entry, why in skipped]
    elif path.is_file():
        files = [path]
    elif path.exists():  # a FIFO, a socket, a device: never opened
        from bugnav.io.files import describe_mode

        raise SuiteError(f"suite {spec!r}: {path} is {describe_mode(path.stat().st_mode)}, not a scene file "
                         f"or a folder of them")
    else:
        from bugnav.io.files import missing_reason

        why = missing_reason(path) or "does not exist"
        if why == "does not exist":
            why += " (nor is it a known suite or source)"
        raise SuiteError(f"suite {spec!r}: {path} {why}")
    from bugnav.io.scene_file import scene_file_name

    group = f"dir:{path}"
    out = []
    for f in files:  # named here, loaded (and validated) by the worker that runs it
        name = scene_file_name(f)
        out.append(SuiteScene(FileSource(name, absolute(f), f.stat().st_size), name, group))
    return out, notes


def _movingai(spec: str, path_text: str, opts: dict[str, str],
              data_dir: str | os.PathLike[str] | None = None) -> tuple[list[SuiteScene], list[str]]:
    limit = _int_option(spec, opts, "limit", 10, minimum=1)
    wanted = [m for m in opts.pop("maps", "").split(",") if m]
    missing = opts.pop("missing", "error")
    if missing not in ("error", "skip"):
        raise SuiteError(f"suite {spec!r}: missing={missing!r}: use missing=skip or missing=error")
    _no_more(spec, opts, "movingai")
    try:
        path = _expand(path_text, data_dir)
    except DataNotFound as exc:
        if missing == "skip":
            return [], [f"suite {spec!r}: MovingAI scenes skipped: {exc}"]
        raise DataNotFound(f"suite {spec!r}: {exc}") from None
    uses_data = "BUGNAV_DATA" in path_text
    if not path.exists():
        from bugnav.io.files import missing_reason

        why = missing_reason(path) or "does not exist"
        hint = f" ({DATA_HINT})" if uses_data and why == "does not exist" else ""
        if missing == "skip":
            found = "not found" if why == "does not exist" else why
            return [], [f"suite {spec!r}: MovingAI data {path} {found}; its scenes are skipped{hint}"]
        raise SuiteError(f"suite {spec!r}: MovingAI map or folder {path} {why}{hint}")
    notes: list[str] = []
    if path.is_dir():
        maps, skipped = _folder_files(path, lambda p: p.suffix == ".map", "map file")
        notes = [f"suite {spec!r}: skipped {entry}: {why}" for entry, why in skipped]
        if wanted:  # only the maps named matter: one of them not a regular file is an error
            by_stem = {p.stem: p for p in maps}
            unusable = {p.stem: f"{p}: {why}" for p, why in skipped}
            bad = [unusable[w] for w in wanted if w in unusable]
            if bad:
                raise SuiteError(f"suite {spec!r}: map {bad[0]}")
            absent = [w for w in wanted if w not in by_stem]
            if absent:
                raise SuiteError(f"suite {spec!r}: no map {', '.join(absent)}.map in {path}")
            maps = [by_stem[w] for w in wanted]
            notes = []
        if not maps:
            raise SuiteError(f"suite {spec!r}: no .map files in {path}")
    else:
        if wanted:
            raise SuiteError(f"suite {spec!r}: maps= is for a folder, not for the single map {path}")
        maps = [path]
    out: list[SuiteScene] = []
    for m in maps:
        scen = _scen_for(m)
        if scen is None:
            raise SuiteError(f"suite {spec!r}: no scenario file {m.name}.scen (or {m.stem}.scen) beside {m}")
        out += movingai_sources(m, scen, limit)
    return out, notes


def movingai_sources(map_path: Path, scen_path: Path, limit: int) -> list[SuiteScene]:
    """``limit`` scenarios of a MovingAI map (see :func:`movingai_scenes`) as suite scenes whose
    polygons are traced by the worker that runs them (the map and its scenarios are read and checked
    here: a scenario that does not fit the map is an error now)."""
    from bugnav.io import movingai

    m = movingai.read_map(map_path)
    scen = movingai.read_scen(scen_path)
    picked = [scen[i] for i in spread_indices(len(scen), limit)]
    for s in picked:
        movingai.check_scenario(m, s, str(scen_path))
    edges = map_edges(m.blocked)
    full = absolute(map_path)
    return [SuiteScene(MovingAISource(movingai.scenario_name(m, s), full, s, True, edges),
                       movingai.scenario_name(m, s), f"movingai:{m.name}") for s in picked]


def _scen_for(map_path: Path) -> Path | None:
    for cand in (map_path.with_name(map_path.name + ".scen"), map_path.with_suffix(".scen")):
        if cand.is_file():
            return cand
    return None


def movingai_scenes(map_path: Path, scen_path: Path, limit: int) -> list[Any]:
    """``limit`` scenarios of a MovingAI map as scenes, spread evenly over the scenario file (whose
    buckets grow in difficulty), so a small sample covers short and long paths alike."""
    from bugnav.io import movingai

    m = movingai.read_map(map_path)
    scen = movingai.read_scen(scen_path)
    picked = [scen[i] for i in spread_indices(len(scen), limit)]
    return list(movingai.scenario_scenes(m, picked, source=str(scen_path)))


# ------------------------------------------------------------------------------------------ parsing


def _split_name(text: str) -> tuple[str | None, str]:
    m = _NAME_RE.match(text)
    if m and m.group(1) not in ("gen", "movingai", "dir", "builtin"):
        return m.group(1), text[m.end():]
    return None, text


Source = tuple[str, str, dict[str, str]]  # (kind, argument, options)


def _parse(spec: str, body: str, depth: int = 0) -> list[Source]:
    """The sources of ``body`` (named suites expanded), checked for syntax before anything is built."""
    out: list[Source] = []
    for part in body.split("+"):
        text = part.strip()
        if not text:
            raise SuiteError(f"suite {spec!r}: empty source (two '+' in a row, or a '+' at an end)")
        head, _, rest = text.partition(":")
        if head in NAMED_SUITES and not rest:
            if depth > 4:
                raise SuiteError(f"suite {spec!r}: named suites nest too deeply")
            out += _parse(spec, NAMED_SUITES[head], depth + 1)
        elif head == "builtin":
            out.append(("builtin", "", _split_options(spec, rest.split(":") if rest else [])))
        elif head == "gen":
            kind, *tokens = rest.split(":") if rest else [""]
            if not kind:
                raise SuiteError(f"suite {spec!r}: gen needs a generator kind, e.g. gen:maze:seed=1:count=50")
            out.append(("gen", kind, _split_options(spec, tokens)))
        elif head == "movingai":
            tokens = rest.split(":")
            # the path is everything up to the first KEY=VALUE token (a path may itself hold a colon)
            cut = next((i for i, t in enumerate(tokens) if i > 0 and _OPTION_RE.match(t)), len(tokens))
            path = ":".join(tokens[:cut])
            if not path:
                raise SuiteError(f"suite {spec!r}: movingai needs a .map file or a folder of them")
            out.append(("movingai", path, _split_options(spec, tokens[cut:])))
        elif head == "dir":
            out.append(("files", rest, {}))
        else:
            out.append(("files", text, {}))
    return out


def _build(spec: str, source: Source,
           data_dir: str | os.PathLike[str] | None = None) -> tuple[list[SuiteScene], list[str]]:
    kind, arg, opts = source
    opts = dict(opts)
    if kind == "builtin":
        return _builtin(spec, opts), []
    if kind == "gen":
        return _generated(spec, arg, opts), []
    if kind == "movingai":
        return _movingai(spec, arg, opts, data_dir)
    try:
        path = _expand(arg, data_dir)
    except DataNotFound as exc:
        raise DataNotFound(f"suite {spec!r}: {exc}") from None
    return _scene_files(spec, path)


def resolve_suite(spec: str, data_dir: str | os.PathLike[str] | None = None) -> Suite:
    """Build the suite a spec describes. Raises :class:`SuiteError` (one line) on a bad spec.
    ``data_dir``: the shared data folder for ``$BUGNAV_DATA`` (default: :func:`find_data_dir`)."""
    text = spec.strip()
    if not text:
        raise SuiteError("suite '': empty suite spec")
    name, body = _split_name(text)
    scenes: list[SuiteScene] = []
    notes: list[str] = []
    for source in _parse(spec, body):
        s, n = _build(spec, source, data_dir)
        scenes += s
        notes += n
    if not scenes:
        raise SuiteError(f"suite {spec!r} has no scenes" + (f" ({'; '.join(notes)})" if notes else ""))
    return Suite(name=name or text, spec=text, scenes=tuple(_unique_names(scenes)), notes=tuple(notes))


def resolve_suites(specs: Iterable[str], data_dir: str | os.PathLike[str] | None = None) -> list[Suite]:
    suites = [resolve_suite(s, data_dir) for s in specs]
    seen: dict[str, str] = {}
    for s in suites:
        if s.name in seen:
            raise SuiteError(f"suite {s.spec!r}: name {s.name!r} is already used by {seen[s.name]!r}")
        seen[s.name] = s.spec
    return suites


def _unique_names(scenes: list[SuiteScene]) -> list[SuiteScene]:
    counts: dict[str, int] = {}
    for s in scenes:
        counts[s.name] = counts.get(s.name, 0) + 1
    used: set[str] = set()
    out = []
    for s in scenes:
        name = s.name
        if counts[name] > 1:
            name = f"{s.group}/{s.name}"
            k = 2
            base = name
            while name in used:
                name = f"{base}~{k}"
                k += 1
        used.add(name)
        out.append(SuiteScene(s.source, name, s.group) if name != s.name else s)
    return out
