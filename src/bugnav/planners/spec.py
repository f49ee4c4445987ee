"""PlannerSpec: what the registry knows of a planner, and the one way a planner is built.

A planner's parameters and their defaults come from one place, its constructor's signature;
:meth:`PlannerSpec.build` is how the API, the command line and the benchmarks make a planner, and it
refuses an unknown parameter with a message naming the planner and the parameters it has.

>>> from bugnav.planners.registry import default_registry
>>> spec = default_registry().get("bug2")
>>> spec.parameters()
{'direction': 'left'}
>>> spec.build(direction="right").direction
'right'
>>> try:
...     spec.build(dirction="right")
... except PlannerParameterError as exc:
...     print(exc)
planner bug2 has no parameter 'dirction' (did you mean 'direction'?); its parameters: direction
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cached_property
from typing import Any

from bugnav.errors import BugnavError, did_you_mean
from bugnav.types import POINT, VEHICLE

__all__ = ["PlannerSpec", "PlannerParameterError", "POINT", "VEHICLE"]


class PlannerParameterError(BugnavError, ValueError):
    """A planner was given a parameter it does not have, or a value it refuses (one line)."""


@dataclass(frozen=True)
class PlannerSpec:
    """What the registry knows of a planner.

    name : registry key (lower case), e.g. ``"bug2"``
    factory : the planner's class; ``factory(**params)`` makes a planner for ``robot``
    paper : short citation of the defining paper
    sensors : what the planner needs, e.g. ``"position, contact (tactile)"``
    complete : True if it provably reaches T or reports that T is unreachable
    bound_text : the worst-case path-length bound as text ("" if none is known)
    bound : ``bound(metrics) -> float | None``, the bound on a scene (see :mod:`bugnav.planners.bounds`)
    run_bound : ``run_bound(metrics, hits) -> float``, for a bound stated in terms of the run's hit
        points per obstacle (``hits[i]`` on obstacle i); the Result carries it instead of ``bound``.
        A built planner may carry its own ``run_bound`` (read after its run; None: the spec's), for a
        bound that depends on its parameters - TangentBug's with R = 0 is Alg2's
    robot : :data:`~bugnav.types.POINT` or :data:`~bugnav.types.VEHICLE`
    description : one line: what the planner does
    """

    name: str
    factory: Callable[..., Any]
    paper: str
    sensors: str
    complete: bool
    bound_text: str = ""
    bound: Callable[[Any], float | None] | None = None
    run_bound: Callable[[Any, Any], float] | None = None
    robot: str = POINT
    description: str = ""

    def parameters(self) -> dict[str, Any]:
        """The planner's parameters and their defaults, read from the constructor's signature."""
        return dict(self._signature_defaults)

    @cached_property
    def _signature_defaults(self) -> dict[str, Any]:  # read once per spec (inspect.signature is slow)
        out: dict[str, Any] = {}
        for p in inspect.signature(self.factory).parameters.values():
            if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
                continue
            out[p.name] = None if p.default is p.empty else p.default
        return out

    def takes(self, name: str) -> bool:
        """Does the planner have a parameter ``name``?"""
        return name in self.parameters()

    def check_parameters(self, params: Mapping[str, Any]) -> None:
        """Raise :class:`PlannerParameterError` if a name in ``params`` is not one of the planner's."""
        known = self.parameters()
        for key in params:
            if key not in known:
                raise PlannerParameterError(self._unknown(key, known))

    def build(self, **overrides: Any) -> Any:
        """The planner, its defaults overridden by ``overrides``.

        An unknown parameter, or a value the planner refuses, raises :class:`PlannerParameterError`
        naming the planner (a one-line message)."""
        self.check_parameters(overrides)
        defaults = self.parameters()
        for key, value in overrides.items():  # a word where a number belongs: say so, not the float() error
            d = defaults.get(key)
            if isinstance(value, str) and isinstance(d, (int, float)) and not isinstance(d, bool):
                try:
                    float(value)  # '0.5', 'inf' (how a results file keeps an infinite range) are numbers
                except ValueError:
                    raise PlannerParameterError(f"planner {self.name}: {key} must be a number, "
                                                f"got {value!r}") from None
        try:
            return self.factory(**overrides)
        except (TypeError, ValueError) as exc:
            text = str(exc)
            if text.startswith(("could not convert", "invalid literal", "must be real number")):
                # Python's own conversion message: name the parameter whose word it could not read
                for key, value in overrides.items():
                    if isinstance(value, str) and repr(value) in text:
                        text = f"{key} must be a number, got {value!r}"
                        break
            raise PlannerParameterError(f"planner {self.name}: {text}") from None

    def resolved(self, **overrides: Any) -> dict[str, Any]:
        """The full parameter set a build with ``overrides`` uses (defaults, then the overrides)."""
        self.check_parameters(overrides)
        return {**self.parameters(), **overrides}

    def _unknown(self, key: str, known: Mapping[str, Any]) -> str:
        hint = did_you_mean(key, list(known))
        names = ", ".join(known) or "none"
        return f"planner {self.name} has no parameter {key!r}{hint}; its parameters: {names}"
