"""The one YAML loader of bugnav: scene files, map scene files and map_server YAML all use it.

PyYAML implements YAML 1.1, whose implicit number rules differ from YAML 1.2 (what nav2's yaml-cpp,
most other tools and JSON do). This loader reads numbers the YAML 1.2 / JSON way and refuses the
forms on which the two versions disagree, instead of silently reading something surprising:

* decimal integers ``12``, ``-3`` and floats ``0.05``, ``5e-2``, ``-1e1``, ``1.5E+3``, ``.5``, ``2.``
  are numbers (YAML 1.1 reads ``5e-2`` and ``-1e1`` as strings);
* ``.inf``, ``-.inf``, ``.nan`` are the floats infinity and NaN (where a finite number is required they
  are refused as non-finite by the reader of that item);
* sexagesimal ``1:20`` (YAML 1.1: 80), hexadecimal ``0x10`` (16), octal ``0o17`` (YAML 1.2: 15) and
  ``017`` (YAML 1.1: 15, YAML 1.2: 17), binary ``0b101``, and digits with underscores ``1_000``
  become an :class:`AmbiguousNumber`: a string that remembers why it is not a number, so the reader of
  a coordinate can say so (``start: x: '1:20' is a YAML 1.1 sexagesimal number (80 in YAML 1.1, a
  string in YAML 1.2): write the number in decimal``); where any string is allowed (``meta``,
  ``name``) it is just that string, as in YAML 1.2.

It is PyYAML's *safe* loader (the C-accelerated ``CSafeLoader`` when available): no tag can build a
Python object. It also rejects duplicate keys in a mapping. Errors are one line
(:func:`load_yaml` raises :class:`~bugnav.errors.SceneError` ``<source>: not valid YAML: line L,
column C: <problem>``).
"""

from __future__ import annotations

import re
from typing import Any

import yaml

from bugnav.errors import SceneError

__all__ = ["AmbiguousNumber", "YamlLoader", "load_yaml", "yaml_error_line", "plain"]

_INT = "tag:yaml.org,2002:int"
_BOOL = "tag:yaml.org,2002:bool"
_FLOAT = "tag:yaml.org,2002:float"
_AMBIGUOUS = "tag:bugnav,2026:ambiguous-number"


class AmbiguousNumber(str):
    """A plain YAML scalar that YAML 1.1 and YAML 1.2 read differently (``1:20``, ``0x10``, ``1_000``).
    It is the string as written; ``reason`` explains it in a few words."""

    __slots__ = ("reason",)

    def __new__(cls, text: str, reason: str) -> AmbiguousNumber:
        obj = super().__new__(cls, text)
        obj.reason = reason
        return obj

    def __reduce__(self):  # pickles (bench workers) as the plain string
        return (str, (str(self),))


def _yaml11_int(text: str) -> int | None:
    """What PyYAML's YAML 1.1 int rule makes of ``text`` (None if it is not one of its ints)."""
    try:
        return yaml.safe_load(text) if re.fullmatch(r"[-+0-9a-fA-FxXob_:.]+", text) else None
    except yaml.YAMLError:
        return None


def _why(text: str) -> str:
    if text.lower() in ("yes", "no", "on", "off"):
        v = text.lower() in ("yes", "on")
        return f"{text!r} is a YAML 1.1 boolean ({str(v).lower()} in YAML 1.1, a string in YAML 1.2)"
    t = text.lstrip("+-")
    sign = -1 if text.startswith("-") else 1
    v = _yaml11_int(text)
    v11 = f"{v!r} in YAML 1.1" if isinstance(v, int | float) and not isinstance(v, bool) else "a string in YAML 1.1"
    if ":" in t:
        return f"{text!r} is a YAML 1.1 sexagesimal (base 60) number ({v11}, a string in YAML 1.2)"
    if t[:2].lower() == "0x":
        return f"{text!r} is a hexadecimal number ({v11})"
    if t[:2].lower() == "0o":
        try:
            return f"{text!r} is a YAML 1.2 octal number ({sign * int(t[2:], 8)} in YAML 1.2, {v11})"
        except ValueError:
            return f"{text!r} is a YAML 1.2 octal number (a string in YAML 1.1)"
    if t[:2].lower() == "0b":
        return f"{text!r} is a binary number ({v11}, a string in YAML 1.2)"
    if "_" in t:
        return f"{text!r} has digit separators ({v11}, a string in YAML 1.2)"
    return f"{text!r} has a leading zero ({v11}, {sign * int(t)} in YAML 1.2)"


_BaseLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class YamlLoader(_BaseLoader):  # type: ignore[misc, valid-type]
    """PyYAML's safe loader with YAML 1.2 numbers (see the module docstring) and no duplicate keys."""


# Start from the safe resolvers without PyYAML's int and float rules, then add ours.
YamlLoader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in rules if tag not in (_INT, _FLOAT)]
    for first, rules in yaml.resolver.Resolver.yaml_implicit_resolvers.items()
}
# Booleans: YAML 1.2's true/false; YAML 1.1's yes/no/on/off are strings in YAML 1.2 (refused where a
# boolean belongs, with the reason; plain strings in name and meta).
YamlLoader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in rules if tag != _BOOL]
    for first, rules in YamlLoader.yaml_implicit_resolvers.items()
}
YamlLoader.add_implicit_resolver(_BOOL, re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF"))
_DIGITS = list("-+0123456789")
# The forms the two YAML versions disagree on first (resolvers are tried in the order added).
YamlLoader.add_implicit_resolver(
    _AMBIGUOUS,
    re.compile(r"""^[-+]?(?:
        [0-9][0-9_]*(?::[0-5]?[0-9])+(?:\.[0-9_]*)?   # sexagesimal 1:20, 1:20.5
      | 0[xX][0-9a-fA-F_]+                            # hexadecimal
      | 0[oO][0-7_]+                                  # YAML 1.2 octal
      | 0[bB][01_]+                                   # binary
      | 0[0-9_]+                                      # a leading zero: YAML 1.1 octal
      | [0-9][0-9_]*_[0-9_]*(?:\.[0-9_]*)?(?:[eE][-+]?[0-9]+)?   # digit separators 1_000
      | [0-9]*\.[0-9]*_[0-9_]*(?:[eE][-+]?[0-9]+)?
    )$""", re.X),
    _DIGITS)
YamlLoader.add_implicit_resolver(
    _AMBIGUOUS, re.compile(r"^(?:yes|Yes|YES|no|No|NO|on|On|ON|off|Off|OFF)$"), list("yYnNoO"))
YamlLoader.add_implicit_resolver(_INT, re.compile(r"^[-+]?(?:0|[1-9][0-9]*)$"), _DIGITS)
YamlLoader.add_implicit_resolver(
    _FLOAT, re.compile(r"^[-+]?(?:[0-9]+\.[0-9]*|\.[0-9]+|[0-9]+)(?:[eE][-+]?[0-9]+)?$"), _DIGITS + ["."])
YamlLoader.add_implicit_resolver(
    _FLOAT, re.compile(r"^(?:[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"), list("-+."))


def _construct_float(loader: Any, node: yaml.ScalarNode) -> float:
    text = loader.construct_scalar(node)
    low = text.lower()
    if low.endswith("inf"):
        return float("-inf") if low.startswith("-") else float("inf")
    if low == ".nan":
        return float("nan")
    return float(text)


def _construct_ambiguous(loader: Any, node: yaml.ScalarNode) -> AmbiguousNumber:
    text = loader.construct_scalar(node)
    return AmbiguousNumber(text, _why(text))


def _construct_mapping_no_duplicates(loader: Any, node: yaml.MappingNode, deep: bool = False) -> Any:
    seen: dict[Any, int] = {}
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":  # '<<: *anchor' may be overridden by own keys
            continue
        key = loader.construct_object(key_node, deep=deep)
        try:
            hash(key)
        except TypeError:
            raise yaml.constructor.ConstructorError(
                None, None, "a mapping key must be a plain value", key_node.start_mark) from None
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r} (first at line {seen[key] + 1})", key_node.start_mark)
        seen[key] = key_node.start_mark.line
    return yaml.constructor.SafeConstructor.construct_mapping(loader, node, deep=deep)


def _construct_yaml_map(loader: Any, node: yaml.MappingNode) -> Any:
    data: dict[Any, Any] = {}
    yield data
    data.update(_construct_mapping_no_duplicates(loader, node))


def _refuse_tag(loader: Any, node: yaml.Node) -> Any:
    tag = node.tag.replace("tag:yaml.org,2002:", "!!")
    raise yaml.constructor.ConstructorError(
        None, None, f"tag '{tag}' is not allowed (bugnav files hold JSON's types: mappings, lists, strings, "
                    f"numbers, booleans, null)", node.start_mark)


YamlLoader.add_constructor("tag:yaml.org,2002:map", _construct_yaml_map)
for _tag in ("set", "omap", "pairs"):
    YamlLoader.add_constructor(f"tag:yaml.org,2002:{_tag}", _refuse_tag)
YamlLoader.add_constructor(_FLOAT, _construct_float)
YamlLoader.add_constructor(_AMBIGUOUS, _construct_ambiguous)


def yaml_error_line(exc: yaml.YAMLError) -> str:
    """A PyYAML error as one line: ``not valid YAML: line L, column C: <problem>``."""
    if isinstance(exc, yaml.MarkedYAMLError):
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or exc.context or "syntax error"
        m = re.search(r"constructor for the tag '([^']*)'", problem)
        if m:
            tag = m.group(1).replace("tag:yaml.org,2002:", "!!")
            problem = f"tag '{tag}' is not allowed (bugnav loads YAML safely: no tag can create objects)"
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        return f"not valid YAML: {where}{' '.join(problem.split())}"
    return "not valid YAML: " + " ".join(str(exc).split())


#: aliases may expand the data to at most this many values, or MAX_ALIAS_RATIO times the values written
MAX_ALIAS_VALUES = 1_000_000
MAX_ALIAS_RATIO = 4


def _check_aliases(data: Any, source: str) -> None:
    """Refuse data whose aliases refer to themselves (a cycle: every reader would recurse forever) or
    expand it to far more values than the file holds (an alias bomb: ``a: &a [x, x], b: &b [*a, *a],
    ...`` is 2^n values in n lines). Both are found in one pass over the distinct objects."""
    sizes: dict[int, int] = {}
    on_path: set[int] = set()
    distinct = 0
    stack: list[tuple[Any, bool]] = [(data, False)]
    while stack:
        v, done = stack.pop()
        if not isinstance(v, dict | list):
            continue
        k = id(v)
        children = list(v.values()) if isinstance(v, dict) else v
        if done:
            on_path.discard(k)
            sizes[k] = 1 + sum(sizes.get(id(c), 1) for c in children)
            continue
        if k in sizes:
            continue
        if k in on_path:
            raise SceneError(f"{source}: not valid YAML: an alias refers to the mapping or list that "
                             f"contains it (a cycle)")
        on_path.add(k)
        distinct += 1 + len(children)
        stack.append((v, True))
        stack.extend((c, False) for c in children if isinstance(c, dict | list))
    total = sizes.get(id(data), 1)
    if total > max(MAX_ALIAS_VALUES, MAX_ALIAS_RATIO * distinct):
        raise SceneError(f"{source}: not valid YAML: its aliases expand {distinct:,} values to {total:,} "
                         f"(more than {MAX_ALIAS_RATIO} x and more than {MAX_ALIAS_VALUES:,}: an alias bomb?)")


def load_yaml(text: str, source: str) -> Any:
    """Parse YAML text with :class:`YamlLoader`; a one-line :class:`SceneError` naming ``source``.
    Aliases that form a cycle or expand the data enormously are refused (:func:`_check_aliases`)."""
    try:
        data = yaml.load(text, Loader=YamlLoader)  # noqa: S506 (a SafeLoader subclass)
    except yaml.YAMLError as e:
        raise SceneError(f"{source}: {yaml_error_line(e)}") from None
    except RecursionError:
        raise SceneError(f"{source}: not valid YAML: nested too deeply") from None
    except ValueError as e:  # a scalar a constructor could not convert
        raise SceneError(f"{source}: not valid YAML: {' '.join(str(e).split())}") from None
    if "*" in text:  # aliases
        _check_aliases(data, source)
    return data


def plain(v: Any) -> Any:
    """``v`` with every :class:`AmbiguousNumber` turned into a plain ``str`` (for free-form data)."""
    if isinstance(v, AmbiguousNumber):
        return str(v)
    if isinstance(v, dict):
        return {plain(k): plain(x) for k, x in v.items()}
    if isinstance(v, list):
        return [plain(x) for x in v]
    return v
