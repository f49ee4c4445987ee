"""Scene files (YAML or JSON): load, validate at the edge, save atomically.

The format (see ``docs/file-formats.md``)::

    name: square                       # optional; default: the file's stem
    start: [0, 0]                      # required
    goal: [10, 0]                      # required
    obstacles:                         # optional; default: none
      - [[4, -1], [6, -1], [6, 1], [4, 1]]                    # a simple polygon, either orientation
      - {shell: [[-20, -20], [30, -20], [30, 20], [-20, 20]],
         holes: [[[-10, -10], [20, -10], [20, 10], [-10, 10]]]}  # a polygon with holes
      - {circle: {center: [3, 4], radius: 1.5}}               # a regular 32-gon inscribed in the circle
    meta: {reachable: true, description: "..."}               # optional, free-form

Every failure is one line ``<file>: <item>: <reason>`` in a :class:`~bugnav.errors.SceneError`.
The structure is checked by pydantic models (unknown keys are errors, numbers must be numbers), the
geometry by :func:`bugnav.world.validate.validate_scene`.

YAML is read by :func:`bugnav.io.yaml_load.load_yaml` (PyYAML's *safe* loader, C-accelerated when
available, with YAML 1.2 numbers and no duplicate keys): no tag can build a Python object, ``5e-2`` is a
number, and ``1:20``, ``0x10``, ``1_000`` in a coordinate are refused with the reason.
"""

from __future__ import annotations

import gc
import json
import math
import os
import re
import secrets
import stat
from pathlib import Path
from typing import Annotated, Any

import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    Strict,
    Tag,
    ValidationError,
    field_validator,
)

from bugnav.errors import BugnavError, SceneError, did_you_mean
from bugnav.geometry.tolerance import Tolerance
from bugnav.io.files import read_regular
from bugnav.io.yaml_load import AmbiguousNumber, YamlLoader, load_yaml, plain
from bugnav.world.scene import CIRCLE_VERTICES, Obstacle, Scene
from bugnav.world.validate import default_max_vertices, strip_closing_repeat, validate_scene, vertex_limit_reason

__all__ = ["load_scene", "save_scene", "scene_from_data", "parse_scene_text", "map_scene_from_data",
           "map_scene_data", "dump_map_scene_text", "scene_file_name", "CIRCLE_VERTICES"]

YAML_SUFFIXES = (".yaml", ".yml")
JSON_SUFFIXES = (".json",)

# ----------------------------------------------------------------------------------------------------
# The schema
# ----------------------------------------------------------------------------------------------------

Coordinate = Annotated[float, Strict(), Field(allow_inf_nan=False)]
PointData = Annotated[list[Coordinate], Field(min_length=2, max_length=2)]
RingData = list[PointData]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class PolygonData(_Model):
    """``{shell: [[x, y], ...], holes: [[[x, y], ...], ...]}``."""

    shell: RingData
    holes: list[RingData] = []


class CircleSpec(_Model):
    center: PointData
    radius: Annotated[float, Strict(), Field(gt=0, allow_inf_nan=False)]


class CircleData(_Model):
    """``{circle: {center: [x, y], radius: r}}``: a regular polygon of ``CIRCLE_VERTICES`` vertices."""

    circle: CircleSpec


def _obstacle_kind(v: Any) -> str | None:
    if isinstance(v, dict):
        return "circle" if "circle" in v else "polygon"
    if isinstance(v, list | tuple):
        return "vertices"
    return None


ObstacleData = Annotated[
    Annotated[RingData, Tag("vertices")] | Annotated[PolygonData, Tag("polygon")]
    | Annotated[CircleData, Tag("circle")],
    Discriminator(
        _obstacle_kind,
        custom_error_type="obstacle_kind",
        custom_error_message="an obstacle is a vertex list [[x, y], ...], {shell: ..., holes: ...} "
                             "or {circle: {center: [x, y], radius: r}}",
    ),
]


class SceneData(_Model):
    """The top level of a scene file."""

    name: Annotated[str, Strict()] | None = None
    start: PointData
    goal: PointData
    obstacles: list[ObstacleData] = []
    meta: dict[Annotated[str, Strict()], Any] = {}

    @field_validator("name")
    @classmethod
    def _name_one_line(cls, v: str | None) -> str | None:
        bad = _control_character(v)
        if bad is not None:
            raise ValueError(f"control character {bad} (a name is one line of printable text: it is "
                             f"printed in summaries and tables)")
        return v

    @field_validator("meta")
    @classmethod
    def _meta_known_keys(cls, v: dict[str, Any]) -> dict[str, Any]:
        if isinstance(v.get("reachable"), AmbiguousNumber):
            raise ValueError(f"meta.reachable must be true or false: {v['reachable'].reason}")
        if "reachable" in v and not isinstance(v["reachable"], bool):
            raise ValueError(f"meta.reachable must be true or false, not {_kind(v['reachable'])}")
        if "description" in v and not isinstance(v["description"], str):
            raise ValueError(f"meta.description must be a string, not {_kind(v['description'])}")
        bad = _control_character(v.get("description", "").replace("\n", " ").replace("\t", " "))
        if bad is not None:
            raise ValueError(f"meta.description: control character {bad} (line breaks and tabs are fine)")
        _check_free_form(v)
        return v


#: how deep ``meta`` may nest (a JSON file 900 levels deep crashed the loader with a RecursionError)
MAX_META_DEPTH = 64


def _check_free_form(meta: dict[str, Any]) -> None:
    """``meta`` nests at most :data:`MAX_META_DEPTH` levels and its strings (keys too) are text that can
    be written as UTF-8: a JSON escape ``"\\ud800"`` (a lone surrogate) made every later write of the
    scene - a summary, a results line, ``save_scene`` - fail with a bare UnicodeEncodeError."""
    stack: list[tuple[Any, str, int]] = [(meta, "meta", 1)]
    while stack:
        v, where, depth = stack.pop()
        if isinstance(v, str):
            bad = _surrogate(v)
            if bad is not None:
                raise ValueError(f"{where}: {bad}")
        elif isinstance(v, dict | list | tuple):
            if depth > MAX_META_DEPTH:
                raise ValueError(f"{where}: nested more than {MAX_META_DEPTH} levels deep")
            items = v.items() if isinstance(v, dict) else enumerate(v)
            for k, x in items:
                if isinstance(k, str) and _surrogate(k) is not None:
                    raise ValueError(f"{where}: key {k!r}: {_surrogate(k)}")
                here = where if depth > 2 else f"{where}.{k}" if isinstance(v, dict) else f"{where}[{k}]"
                stack.append((x, here, depth + 1))


def _surrogate(v: str) -> str | None:
    """'a lone surrogate U+D800 at position 3 (not text: ...)' for a string that is not valid Unicode."""
    for i, ch in enumerate(v):
        if 0xD800 <= ord(ch) <= 0xDFFF:
            return f"a lone surrogate U+{ord(ch):04X} at position {i} (not Unicode text; cannot be written as UTF-8)"
    return None


def _control_character(v: str | None) -> str | None:
    """'U+001B at position 3' for the first control character of ``v`` (C0, DEL, C1), or the first lone
    surrogate (a JSON ``\\ud800`` escape: not text), else None."""
    for i, ch in enumerate(v or ""):
        if ord(ch) < 0x20 or 0x7F <= ord(ch) < 0xA0:
            return f"U+{ord(ch):04X} at position {i}"
        if 0xD800 <= ord(ch) <= 0xDFFF:
            return f"U+{ord(ch):04X} at position {i} (a lone surrogate: not Unicode text)"
    return None


_ALLOWED = {
    SceneData: "name, start, goal, obstacles, meta",
    PolygonData: "shell, holes",
    CircleData: "circle",
    CircleSpec: "center, radius",
}

# ----------------------------------------------------------------------------------------------------
# Pydantic error -> one line
# ----------------------------------------------------------------------------------------------------


def _kind(v: Any) -> str:
    if isinstance(v, AmbiguousNumber):
        return f"{v.reason}"
    if v is None:
        return "null"
    if isinstance(v, bool):
        return f"a boolean ({str(v).lower()})"
    if isinstance(v, int | float):
        text = repr(v)
        return f"a number ({text if len(text) <= 20 else text[:17] + '...'})"
    if isinstance(v, str):
        short = v if len(v) <= 20 else v[:17] + "..."
        return f"a string ({short!r})"
    if isinstance(v, dict):
        return "a mapping"
    if isinstance(v, list | tuple):
        return "a list"
    return type(v).__name__


def _describe_loc(loc: tuple[Any, ...]) -> tuple[str, type | None]:
    """('obstacles', 3, 'polygon', 'holes', 1, 2, 0) -> ('obstacle 3: hole 1: vertex 2: x', PolygonData)."""
    parts: list[str] = []
    model: type | None = SceneData
    i = 0
    in_point = False
    while i < len(loc):
        item = loc[i]
        if model is SceneData and item == "obstacles":
            if i + 1 < len(loc):
                parts.append(f"obstacle {loc[i + 1]}")
                i += 2
                if i < len(loc):  # the discriminator tag
                    tag = loc[i]
                    model = {"polygon": PolygonData, "circle": CircleData}.get(tag)
                    if tag == "vertices":
                        model = None
                        if i + 1 < len(loc):
                            parts.append(f"vertex {loc[i + 1]}")
                            in_point = True
                            i += 1
                    i += 1
                else:
                    model = None
                continue
            parts.append("obstacles")
            model = None
        elif model is SceneData and item in ("start", "goal"):
            parts.append(str(item))
            in_point, model = True, None
        elif model is SceneData and item == "meta":
            parts.append("meta" + "".join(f".{k}" for k in loc[i + 1:]))
            return ": ".join(parts), None
        elif model is PolygonData and item == "shell":
            parts.append("shell")
            model = None
            if i + 1 < len(loc):
                parts.append(f"vertex {loc[i + 1]}")
                in_point = True
                i += 1
        elif model is PolygonData and item == "holes":
            model = None
            if i + 1 < len(loc):
                parts.append(f"hole {loc[i + 1]}")
                i += 1
                if i + 1 < len(loc):
                    parts.append(f"vertex {loc[i + 1]}")
                    in_point = True
                    i += 1
            else:
                parts.append("holes")
        elif model is CircleData and item == "circle":
            parts.append("circle")
            model = CircleSpec
        elif model is CircleSpec and item in ("center", "radius"):
            parts.append(str(item))
            in_point, model = item == "center", None
        elif in_point and item in (0, 1):
            parts.append("xy"[item])
            in_point = False
        else:
            parts.append(str(item))
            model = None
        i += 1
    return ": ".join(parts), model


def _error_line(err: dict[str, Any], missing_here: tuple[str, ...] = ()) -> str:
    """One error as ``where: reason``. ``missing_here``: the keys missing beside an unknown key (a typo
    of one of them is suggested first)."""
    loc = tuple(err.get("loc", ()))
    typ = err.get("type", "")
    inp = err.get("input")
    if "[key]" in loc:  # a mapping key of the wrong type (meta: {1: ...})
        where, _ = _describe_loc(loc[:loc.index("[key]") - 1])
        return f"{where}: keys must be strings, got {_kind(inp)}"
    if typ == "invalid_key":
        where, _ = _describe_loc(loc[:-1])
        reason = f"unknown key {inp!r} (keys are strings)"
        return f"{where}: {reason}" if where else reason
    if typ in ("extra_forbidden", "missing"):
        where, model = _describe_loc(loc[:-1])
        key = loc[-1] if loc else "?"
        allowed = _ALLOWED.get(model) if model is not None else None
        if typ == "extra_forbidden":
            hint = did_you_mean(key, missing_here) or did_you_mean(key, (allowed or "").split(", "))
            reason = f"unknown key {key!r}" + (hint or (f" (allowed: {allowed})" if allowed else ""))
        else:
            reason = f"missing key {key!r}"
        return f"{where}: {reason}" if where else reason
    where, _ = _describe_loc(loc)
    if typ in ("float_type", "float_parsing", "int_type") and type(inp) is int:
        reason = f"{_kind(inp)[2:]} is too large for a coordinate"
    elif typ in ("float_type", "float_parsing", "int_type") and isinstance(inp, AmbiguousNumber):
        reason = f"{inp.reason}: write the number in decimal"
    elif typ in ("float_type", "float_parsing", "int_type"):
        reason = f"expected a number, got {_kind(inp)}"
    elif typ == "finite_number":
        reason = f"non-finite coordinate {inp!r}"
    elif typ == "greater_than":
        reason = f"must be > {err.get('ctx', {}).get('gt', 0):g}, got {inp!r}"
    elif typ in ("too_short", "too_long") and isinstance(inp, list | tuple):  # only points have a length
        reason = f"a point is [x, y], got {len(inp)} number{'s' if len(inp) != 1 else ''}"
    elif typ == "list_type":
        reason = f"expected a list, got {_kind(inp)}"
    elif typ in ("model_type", "dict_type", "model_attributes_type"):
        reason = f"expected a mapping, got {_kind(inp)}"
    elif typ in ("string_type", "str_type"):
        reason = f"expected a string, got {_kind(inp)}"
    elif typ == "obstacle_kind":
        reason = f"{err.get('msg')}; got {_kind(inp)}"
    elif typ == "value_error":
        reason = str(err.get("ctx", {}).get("error", err.get("msg", "")))
        where = "" if where == "meta" else where
    else:
        reason = str(err.get("msg", typ))
    return f"{where}: {reason}" if where else reason


def _pydantic_to_scene_error(exc: ValidationError, source: str) -> SceneError:
    errors = exc.errors(include_url=False)
    # A misspelt key ('centre') is an unknown key AND a missing one ('center'): report the cause, the
    # unknown key with its suggestion, where the missing key would be; the missing key is not counted
    # as another problem.
    def parent(e: dict[str, Any]) -> tuple[Any, ...]:
        return tuple(e.get("loc", ()))[:-1]

    for m in [e for e in errors if e.get("type") == "missing"]:
        typo = next((e for e in errors if e.get("type") == "extra_forbidden" and parent(e) == parent(m)
                     and did_you_mean(e["loc"][-1], [str(m["loc"][-1])])), None)
        if typo is not None:
            errors.remove(typo)
            errors[errors.index(m)] = typo
    first = errors[0]
    missing_here: tuple[str, ...] = ()
    if first.get("type") == "extra_forbidden":
        missing_here = tuple(str(e["loc"][-1]) for e in errors
                             if e.get("type") == "missing" and parent(e) == parent(first))
    line = _error_line(first, missing_here)
    more = f" (and {len(errors) - 1} more problem{'s' if len(errors) > 2 else ''})" if len(errors) > 1 else ""
    return SceneError(f"{source}: {line}{more}")


# ----------------------------------------------------------------------------------------------------
# Parsing text
# ----------------------------------------------------------------------------------------------------

def _json_no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in pairs:
        if k in out:
            raise ValueError(f"duplicate key {k!r}")
        out[k] = v
    return out


def _decode(raw: bytes, source: str) -> str:
    if not raw.strip():
        raise SceneError(f"{source}: empty file")
    if raw[:2] in (b"\xff\xfe", b"\xfe\xff"):  # a UTF-16 byte-order mark (Windows' "Unicode" text)
        raise SceneError(f"{source}: UTF-16 text; a scene file is UTF-8 (save it as UTF-8)")
    nul = raw.find(b"\x00")
    if nul >= 0:
        raise SceneError(f"{source}: binary file (NUL byte at offset {nul}), not a YAML or JSON scene")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise SceneError(f"{source}: binary file (byte 0x{raw[e.start]:02x} at offset {e.start} is not "
                         f"UTF-8 text), not a YAML or JSON scene") from None


def _format_of(source: str, text: str, fmt: str | None) -> str:
    if fmt is not None:
        if fmt not in ("yaml", "json"):
            raise ValueError(f"format must be 'yaml' or 'json', not {fmt!r}")
        return fmt
    suffix = Path(source).suffix.lower()
    if suffix in JSON_SUFFIXES:
        return "json"
    if suffix in YAML_SUFFIXES:
        return "yaml"
    return "json" if text.lstrip().startswith("{") else "yaml"


def _parse(text: str, source: str, fmt: str) -> Any:
    if fmt == "json":
        try:
            return json.loads(text, object_pairs_hook=_json_no_duplicates)
        except json.JSONDecodeError as e:
            where = f"line {e.lineno}, column {e.colno}"
            raise SceneError(f"{source}: not valid JSON: {where}: {e.msg}") from None
        except ValueError as e:  # duplicate key
            raise SceneError(f"{source}: not valid JSON: {e}") from None
        except RecursionError:
            raise SceneError(f"{source}: not valid JSON: nested too deeply") from None
    if len(text) >= _FAST_MIN_CHARS:
        fast = _fast_yaml(text)
        if fast is not None:
            return fast
    return load_yaml(text, source)


# Big YAML scene files (maps: a million vertices) take PyYAML minutes, nearly all in its Python
# constructor. Their obstacle block, as save_scene writes it, is a list of flow sequences of numbers,
# which is also JSON: _fast_yaml reads that block with the json module and the rest (a few lines) with
# the YAML loader. It gives up (None: the whole text goes to the YAML loader, whose result and error
# messages are the reference) on anything else: comments, anchors, tags, circles, documents markers,
# NaN/Infinity, numbers JSON and YAML 1.2 would read differently, a YAML error anywhere.
_FAST_MIN_CHARS = 200_000


def _no_constant(name: str) -> Any:
    raise ValueError(name)


def _json_ring(text: str) -> list | None:
    try:
        v = json.loads(text, parse_constant=_no_constant)
    except ValueError:
        return None
    if not isinstance(v, list) or not all(
            isinstance(p, list) and len(p) == 2 and all(type(c) in (int, float) for c in p) for p in v):
        return None
    return v


def _fast_yaml(text: str) -> dict[str, Any] | None:
    lines = text.split("\n")
    starts = [i for i, ln in enumerate(lines) if ln.startswith("obstacles:")]
    if len(starts) != 1 or lines[starts[0]].rstrip() != "obstacles:":
        return None
    a = starts[0]
    b = next((i for i in range(a + 1, len(lines)) if lines[i][:1] not in (" ", "-", "")), len(lines))
    rest = lines[:a] + lines[b:]
    if any(ln.startswith(("---", "...", "%")) for ln in rest):
        return None
    # logical lines: continuation lines of a wrapped flow sequence start with spaces and '['
    logical: list[str] = []
    for ln in lines[a + 1:b]:
        if not ln.strip():
            continue
        if ln[:1] == " " and ln.lstrip().startswith("[") and not ln.startswith("  - ") and logical:
            logical[-1] += " " + ln.strip()
        else:
            logical.append(ln)
    items: list[Any] = []
    for ln in logical:
        if ln.startswith("- ["):
            ring = _json_ring(ln[2:])
            if ring is None:
                return None
            items.append(ring)
        elif ln.startswith("- shell: ["):
            ring = _json_ring(ln[len("- shell: "):])
            if ring is None:
                return None
            items.append({"shell": ring})
        elif ln == "  holes:" and items and isinstance(items[-1], dict) and "holes" not in items[-1]:
            items[-1]["holes"] = []
        elif ln.startswith("  - [") and items and isinstance(items[-1], dict) and "holes" in items[-1]:
            ring = _json_ring(ln[4:])
            if ring is None:
                return None
            items[-1]["holes"].append(ring)
        else:
            return None
    try:
        head = yaml.load("\n".join(rest), Loader=YamlLoader)  # noqa: S506 (a SafeLoader subclass)
    except (yaml.YAMLError, ValueError, RecursionError):
        return None
    if not isinstance(head, dict) or "obstacles" in head:
        return None
    data = dict(head)
    data["obstacles"] = items
    return data


def parse_scene_text(text: str | bytes, source: str = "<text>", fmt: str | None = None,
                     default_name: str | None = None) -> Scene:
    """Parse and validate the text of a scene file. ``fmt`` is ``"yaml"``, ``"json"`` or ``None``
    (from ``source``'s extension; otherwise JSON if the text starts with ``{``, else YAML)."""
    if isinstance(text, bytes):
        text = _decode(text, source)
    elif not text.strip():
        raise SceneError(f"{source}: empty file")
    data = _parse(text, source, _format_of(source, text, fmt))
    if data is None:
        raise SceneError(f"{source}: empty file (no scene in it)")
    return scene_from_data(data, source=source, default_name=default_name)


# ----------------------------------------------------------------------------------------------------
# Data -> Scene
# ----------------------------------------------------------------------------------------------------


def _count_vertices(obstacles: Any) -> int:
    """Vertices in the obstacle data (before the structure is checked; odd shapes count 0)."""
    if not isinstance(obstacles, list | tuple):
        return 0
    n = 0
    for o in obstacles:
        if isinstance(o, list | tuple):
            n += len(o)
        elif isinstance(o, dict):
            holes = o.get("holes")
            rings = [o.get("shell")] + (list(holes) if isinstance(holes, list | tuple) else [])
            n += sum(len(r) for r in rings if isinstance(r, list | tuple))
            n += CIRCLE_VERTICES if "circle" in o else 0
    return n


def scene_from_data(data: Any, source: str = "<data>", *, default_name: str | None = None) -> Scene:
    """Validate plain data (as parsed from YAML/JSON) and build the :class:`Scene`.

    Raises :class:`SceneError` with one line ``<source>: <item>: <reason>``. A closing vertex that
    repeats the first one is dropped; circles become ``CIRCLE_VERTICES``-gons.
    """
    if not isinstance(data, dict):
        raise SceneError(f"{source}: the top level must be a mapping with keys name, start, goal, "
                         f"obstacles (and optionally meta), not {_kind(data)}")
    limit = default_max_vertices()
    count = _count_vertices(data.get("obstacles"))
    if count > limit:
        raise SceneError(f"{source}: obstacles: {vertex_limit_reason(count, limit)}")
    try:
        model = SceneData.model_validate(data)
    except ValidationError as exc:
        raise _pydantic_to_scene_error(exc, source) from None
    # The tolerance must come from finite points: pydantic has checked every coordinate.
    pts: list[tuple[float, float]] = [tuple(model.start), tuple(model.goal)]  # type: ignore[list-item]
    for o in model.obstacles:
        if isinstance(o, PolygonData):
            pts.extend(map(tuple, o.shell))  # type: ignore[arg-type]
            for h in o.holes:
                pts.extend(map(tuple, h))  # type: ignore[arg-type]
        elif isinstance(o, CircleData):
            c, r = o.circle.center, o.circle.radius
            pts.extend([(c[0] - r, c[1] - r), (c[0] + r, c[1] + r)])
        else:
            pts.extend(map(tuple, o))  # type: ignore[arg-type]
    if not all(math.isfinite(v) for p in pts for v in p):  # e.g. center + radius overflowing
        raise SceneError(f"{source}: coordinates too large (the scene's extent is not finite)")
    tl = Tolerance.for_points(pts).length
    obstacles = []
    for o in model.obstacles:
        if isinstance(o, PolygonData):
            obstacles.append(Obstacle.of(strip_closing_repeat(o.shell, tl),
                                         [strip_closing_repeat(h, tl) for h in o.holes]))
        elif isinstance(o, CircleData):
            obstacles.append(Obstacle.circle(tuple(o.circle.center), o.circle.radius))  # type: ignore[arg-type]
        else:
            obstacles.append(Obstacle.of(strip_closing_repeat(o, tl)))
    name = str(model.name) if model.name is not None else (default_name or "scene")
    scene = Scene(start=model.start, goal=model.goal, obstacles=obstacles, name=name, meta=plain(dict(model.meta)))
    validate_scene(scene, source=source)
    return scene


def load_scene(path: str | os.PathLike[str], *, maps: Any = None) -> Scene:
    """Load and validate a scene file (``.yaml``/``.yml``/``.json``; other names: by content).

    A *map scene file* - ``map:`` instead of ``obstacles:`` - takes its obstacles from the map it
    names (see :func:`map_scene_from_data`); ``maps`` (a :class:`bugnav.io.movingai.MapCache`) keeps
    the maps read, so that the scenarios of one map read and trace it once.
    """
    source = os.fspath(path)
    p = Path(source)
    raw = read_regular(source, "scene file")
    if len(raw) < _FAST_MIN_CHARS or not gc.isenabled():
        return _load_data(raw, source, p.stem, maps)
    # A big file builds millions of small lists and tuples; the cyclic garbage collector would
    # rescan them again and again (none of them is garbage).
    gc.disable()
    try:
        return _load_data(raw, source, p.stem, maps)
    finally:
        gc.enable()


def _load_data(raw: bytes, source: str, stem: str, maps: Any) -> Scene:
    text = _decode(raw, source)
    data = _parse(text, source, _format_of(source, text, None))
    if data is None:
        raise SceneError(f"{source}: empty file (no scene in it)")
    if is_map_scene_data(data):
        return map_scene_from_data(data, source, default_name=stem, maps=maps)
    return scene_from_data(data, source=source, default_name=stem)


def is_map_scene_data(data: Any) -> bool:
    """Parsed file data of a map scene file: a mapping with ``map`` and without ``obstacles``."""
    return isinstance(data, dict) and "map" in data and "obstacles" not in data


MAP_SCENE_KEYS = ("name", "map", "frame", "start", "goal", "meta")


def map_scene_from_data(data: dict[str, Any], source: str, *, default_name: str | None = None,
                        maps: Any = None) -> Scene:
    """A scene whose obstacles are a map's: ``map`` (a MovingAI ``.map``, relative to the file's folder
    unless absolute), optional ``frame`` (true: the map is enclosed by a frame obstacle), ``start``,
    ``goal``, optional ``name`` and ``meta``, as in a scene file. A ``map`` that is not a ``.map`` is a
    ROS map scene file (:func:`bugnav.io.rosmap.load_ros_scene`). Validated like any scene; errors are
    one line naming ``source``."""
    mp = data.get("map")
    if not isinstance(mp, str) or not mp.strip():
        raise SceneError(f"{source}: map: expected the path of a map (a MovingAI .map or a map_server "
                         f".yaml), got {_kind(mp)}")
    if "\0" in mp:  # os.path and open() raise a bare ValueError on it
        raise SceneError(f"{source}: map: {mp!r}: a path cannot contain a NUL character")
    if not mp.strip().lower().endswith(".map"):
        from bugnav.io.rosmap import load_ros_scene

        return load_ros_scene(source)
    extra = [k for k in data if k not in MAP_SCENE_KEYS]
    if extra:
        raise SceneError(f"{source}: unknown key {extra[0]!r} (allowed in a map scene file: "
                         f"{', '.join(MAP_SCENE_KEYS)})")
    frame = data.get("frame", True)
    if not isinstance(frame, bool):
        if isinstance(frame, AmbiguousNumber):
            raise SceneError(f"{source}: frame: expected true or false: {frame.reason}")
        raise SceneError(f"{source}: frame: expected true or false, got {_kind(frame)}")
    try:
        model = SceneData.model_validate({k: data[k] for k in ("name", "start", "goal", "meta") if k in data})
    except ValidationError as exc:
        raise _pydantic_to_scene_error(exc, source) from None
    from bugnav.io.movingai import MapCache

    cache = maps if maps is not None else MapCache(1)
    where = mp.strip()
    full = where if os.path.isabs(where) else os.path.join(os.path.dirname(source), where)
    try:
        entry = cache.get(full, frame=frame)
    except SceneError as exc:
        raise SceneError(f"{source}: map: {exc}") from None
    name = str(model.name) if model.name is not None else (default_name or "scene")
    scene = Scene(start=model.start, goal=model.goal, obstacles=entry.obstacles, name=name,
                  meta=plain(dict(model.meta)))
    validate_scene(scene, source=source)
    return scene


def map_scene_data(scene: Scene, map_path: str, frame: bool = True) -> dict[str, Any]:
    """What a map scene file holds for ``scene`` on the map at ``map_path`` (as it is to be written)."""
    d: dict[str, Any] = {"name": scene.name, "map": map_path, "frame": bool(frame),
                         "start": list(scene.start), "goal": list(scene.goal)}
    if scene.meta:
        d["meta"] = dict(scene.meta)
    return d


def dump_map_scene_text(data: dict[str, Any], fmt: str = "yaml") -> str:
    """The text of a map scene file (``fmt`` ``"yaml"`` or ``"json"``)."""
    if fmt == "json":
        return _json_text(data)
    if fmt == "yaml":
        return yaml.dump(data, Dumper=_SceneYamlDumper, sort_keys=False, allow_unicode=True, width=100)
    raise ValueError(f"format must be 'yaml' or 'json', not {fmt!r}")


_TOP_KEY = re.compile(r"[A-Za-z_][A-Za-z0-9_]*[ \t]*:(?:[ \t]|$)")
_NAME_KEY = re.compile(r"name[ \t]*:(?:[ \t]|$)")


def scene_file_name(path: str | os.PathLike[str]) -> str:
    """The name of the scene in a scene file - its ``name``, else the file's stem - read without
    building or validating the scene (a sweep names its scenes before any is loaded).

    JSON is parsed; in YAML a block mapping's top-level ``name:`` line is read alone, and anything
    less plain (flow or complex keys, documents, a name continued on the next line) is parsed whole.
    A file that cannot be read or parsed gives its stem (its loader reports the error).
    """
    source = os.fspath(path)
    stem = Path(source).stem
    try:
        text = _decode(read_regular(source, "scene file"), source)
    except SceneError:
        return stem
    if _format_of(source, text, None) == "json":
        try:
            data = json.loads(text)
        except (ValueError, RecursionError):
            return stem
        return _name_of(data, stem)
    lines = text.split("\n")
    top = [(i, ln) for i, ln in enumerate(lines) if ln[:1] not in ("", " ", "\t", "#", "\r")]
    if all(_TOP_KEY.match(ln) for _, ln in top):
        named = [(i, ln) for i, ln in top if _NAME_KEY.match(ln)]
        if not named:
            return stem
        if len(named) == 1:
            i, ln = named[0]
            nxt = next((x for x in lines[i + 1:] if x.strip() and not x.lstrip().startswith("#")), "")
            if not nxt[:1].isspace():  # not continued on the next line
                try:
                    return _name_of(yaml.load(ln, Loader=YamlLoader), stem)  # noqa: S506 (safe)
                except (yaml.YAMLError, ValueError, RecursionError):
                    pass
    try:
        return _name_of(_parse(text, source, "yaml"), stem)
    except SceneError:
        return stem


def _name_of(data: Any, stem: str) -> str:
    name = data.get("name") if isinstance(data, dict) else None
    # a name the loader refuses (an escape sequence, a lone surrogate) names nothing: the stem does
    return str(name) if isinstance(name, str) and _control_character(name) is None else stem


# ----------------------------------------------------------------------------------------------------
# Saving
# ----------------------------------------------------------------------------------------------------


class _SceneYamlDumper(yaml.SafeDumper):
    """Points and vertex lists in flow style (``[[4.0, -1.0], [6.0, -1.0], ...]``), the rest in block."""


def _is_point(v: Any) -> bool:
    return isinstance(v, list) and len(v) == 2 and all(isinstance(c, int | float) for c in v)


def _represent_list(dumper: yaml.SafeDumper, data: list[Any]) -> yaml.Node:
    flow = bool(data) and (_is_point(data) or all(_is_point(p) for p in data))
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_SceneYamlDumper.add_representer(list, _represent_list)


def _json_text(data: dict[str, Any]) -> str:
    """JSON with one top-level key per line and one obstacle per line."""
    def one(v: Any) -> str:
        return json.dumps(v, allow_nan=False, ensure_ascii=False)

    lines = []
    for k, v in data.items():
        if k == "obstacles" and v:
            items = ",\n".join(f"    {one(o)}" for o in v)
            lines.append(f"  {one(k)}: [\n{items}\n  ]")
        else:
            lines.append(f"  {one(k)}: {one(v)}")
    return "{\n" + ",\n".join(lines) + "\n}\n"


def _yaml_float(v: float) -> str:
    """A float as PyYAML's safe representer writes it (``1.0e+16``, ``.inf``), read back exactly."""
    if v != v:
        return ".nan"
    if v in (math.inf, -math.inf):
        return ".inf" if v > 0 else "-.inf"
    text = repr(v).lower()
    if "." not in text and "e" in text:
        text = text.replace("e", ".0e", 1)
    return text


def _yaml_ring(ring: Any, indent: str, width: int = 100) -> str:
    """``[[x, y], [x, y], ...]`` in flow style, wrapped at ``width`` columns (continuations indented)."""
    def num(v: float) -> str:  # the common case (no exponent, finite) without the special cases
        t = repr(float(v))
        return t if "e" not in t and "n" not in t else _yaml_float(float(v))

    items = [f"[{num(x)}, {num(y)}]" for x, y in ring]
    lines: list[str] = []
    line = "["
    col = len(indent) + 1
    for k, it in enumerate(items):
        piece = it + ("]" if k == len(items) - 1 else ",")
        if col + len(piece) + 1 > width and line not in ("[", ""):
            lines.append(line)
            line, col = indent + "  ", len(indent) + 2
        elif line not in ("[", "") and not line.endswith(" "):
            line += " "
            col += 1
        line += piece
        col += len(piece)
    if not items:
        line += "]"
    lines.append(line)
    return "\n".join(lines)


def _yaml_obstacles(obstacles: Any) -> str:
    """The ``obstacles:`` block, written directly (PyYAML's pure-Python emitter needs minutes for a
    map of a million vertices; this takes seconds and loads back to the same floats)."""
    if not obstacles:
        return "obstacles: []\n"
    out = ["obstacles:\n"]
    for o in obstacles:
        if not o.holes:
            out.append("- " + _yaml_ring(o.shell, "") + "\n")
        else:
            out.append("- shell: " + _yaml_ring(o.shell, "  ") + "\n  holes:\n")
            for h in o.holes:
                out.append("  - " + _yaml_ring(h, "  ") + "\n")
    return "".join(out)


def dump_scene_text(scene: Scene, fmt: str = "yaml") -> str:
    """The scene as the text of a scene file (``fmt`` ``"yaml"`` or ``"json"``); no validation."""
    try:
        if fmt == "json":
            return _json_text(scene.to_data())
        if fmt == "yaml":
            data = scene.replace(obstacles=()).to_data()
            meta = data.pop("meta", None)
            data.pop("obstacles")
            head = yaml.dump(data, Dumper=_SceneYamlDumper, sort_keys=False, allow_unicode=True, width=100)
            tail = (yaml.dump({"meta": meta}, Dumper=_SceneYamlDumper, sort_keys=False, allow_unicode=True,
                              width=100) if meta else "")
            return head + _yaml_obstacles(scene.obstacles) + tail
    except (TypeError, ValueError, yaml.YAMLError) as e:
        why = " ".join(str(e).split())
        raise SceneError(f"{scene.name}: cannot be written as {fmt.upper()}: {why}") from None
    raise ValueError(f"format must be 'yaml' or 'json', not {fmt!r}")


def save_scene(scene: Scene, path: str | os.PathLike[str]) -> None:
    """Validate ``scene`` and write it to ``path`` (YAML for ``.yaml``/``.yml``, JSON for ``.json``).

    Atomic: the text goes to a temporary file in the same folder, is flushed to disk, and then
    replaces ``path`` in one ``os.replace``. An invalid scene or a failed write leaves an existing
    file untouched (and no temporary file behind). Raises :class:`SceneError` for an invalid scene or
    an unknown extension, :class:`BugnavError` when the file cannot be written.
    """
    target = os.fspath(path)
    suffix = Path(target).suffix.lower()
    if suffix in YAML_SUFFIXES:
        fmt = "yaml"
    elif suffix in JSON_SUFFIXES:
        fmt = "json"
    else:
        raise SceneError(f"{target}: unknown scene file extension {suffix!r} (use .yaml, .yml or .json)")
    validate_scene(scene, source=target)
    payload = dump_scene_text(scene, fmt).encode("utf-8")
    real = os.path.realpath(target)  # write through a symlink, do not replace it
    folder = os.path.dirname(real) or "."
    try:
        st = os.stat(real)
        mode = stat.S_IMODE(st.st_mode)
    except FileNotFoundError:
        mode = st = None
    except OSError as e:
        raise BugnavError(f"{target}: cannot write ({e.strerror or e})") from None
    if st is not None and not stat.S_ISREG(st.st_mode):  # /dev/full, a FIFO: never replaced by a file
        from bugnav.io.files import describe_mode

        raise BugnavError(f"{target}: cannot write: it is {describe_mode(st.st_mode)}, not a regular file")
    tmp = os.path.join(folder, f".{os.path.basename(real)}.{secrets.token_hex(6)}.tmp")
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)  # the umask applies
    except OSError as e:
        raise BugnavError(f"{target}: cannot write ({e.strerror or e})") from None
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(payload)
            f.flush()
            os.fsync(f.fileno())
        if mode is not None:
            os.chmod(tmp, mode)
        os.replace(tmp, real)
    except BaseException as e:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(e, OSError):
            raise BugnavError(f"{target}: cannot write ({e.strerror or e})") from e
        raise
    try:  # make the rename itself durable
        dfd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(dfd)
    except OSError:
        pass
    finally:
        os.close(dfd)
