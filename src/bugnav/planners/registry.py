"""The planner registry: names -> :class:`~bugnav.planners.spec.PlannerSpec`, from one explicit list.

:data:`PLANNER_MODULES` names every planner module; each defines ``SPEC``. Adding a planner is one
module plus one line here (see ``docs/contributing.md``). A module that cannot be imported or has no
``SPEC`` is an error, never skipped. The registry is immutable: :meth:`Registry.with_planner` returns
a new one.

>>> reg = default_registry()
>>> reg.get("bug2").paper
'Lumelsky & Stepanov, Algorithmica 1987'
>>> "mbug" in reg, reg.get("mbug").robot
(True, 'vehicle')
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping
from functools import cache
from types import MappingProxyType

from bugnav.errors import BugnavError, did_you_mean
from bugnav.planners.spec import POINT, VEHICLE, PlannerSpec

__all__ = ["PLANNER_MODULES", "Registry", "UnknownPlannerError", "default_registry", "POINT", "VEHICLE",
           "PlannerSpec"]

#: every built-in planner, in the order tables list them: point planners, then vehicle planners
PLANNER_MODULES: tuple[str, ...] = (
    "bugnav.planners.point.bug1",
    "bugnav.planners.point.bug2",
    "bugnav.planners.point.alg1",
    "bugnav.planners.point.alg2",
    "bugnav.planners.point.bug0",
    "bugnav.planners.point.distbug",
    "bugnav.planners.point.tangentbug",
    "bugnav.planners.point.kbug",
    "bugnav.planners.point.pointbug",
    "bugnav.planners.vehicle.mbug",
    "bugnav.planners.vehicle.vfh",
    "bugnav.planners.vehicle.vfhplus",
    "bugnav.planners.vehicle.vfhstar",
    "bugnav.planners.vehicle.bug2",
    "bugnav.planners.vehicle.distbug",
    "bugnav.planners.vehicle.tangentbug",
)


class UnknownPlannerError(BugnavError, KeyError):
    """No planner of that name (the message suggests the closest name and lists them all)."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


def load_specs(modules: tuple[str, ...] = PLANNER_MODULES) -> dict[str, PlannerSpec]:
    """Import each module and collect its ``SPEC``; a missing module, a missing SPEC or a name
    registered twice raises."""
    out: dict[str, PlannerSpec] = {}
    for modname in modules:
        mod = importlib.import_module(modname)  # an ImportError here is a bug: never skipped
        spec = getattr(mod, "SPEC", None)
        if not isinstance(spec, PlannerSpec):
            raise TypeError(f"planner module {modname} has no SPEC (a PlannerSpec)")
        if spec.name in out:
            raise ValueError(f"planner {spec.name!r} registered twice")
        out[spec.name] = spec
    return out


class Registry:
    """An immutable name -> PlannerSpec mapping. :func:`default_registry` holds every built-in planner."""

    def __init__(self, specs: Mapping[str, PlannerSpec]):
        self._specs = MappingProxyType(dict(specs))

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and name.lower() in self._specs

    def __iter__(self) -> Iterator[PlannerSpec]:
        return iter(self._specs.values())

    def __len__(self) -> int:
        return len(self._specs)

    def names(self, robot: str | None = None) -> list[str]:
        """Planner names, all or those of one robot kind (``point`` / ``vehicle``)."""
        return [s.name for s in self._specs.values() if robot is None or s.robot == robot]

    def get(self, name: str) -> PlannerSpec:
        """The spec of ``name`` (case-insensitive); :class:`UnknownPlannerError` if there is none."""
        try:
            return self._specs[name.lower()]
        except KeyError:
            hint = did_you_mean(name, list(self._specs))  # the one suggestion rule (bugnav.errors)
            raise UnknownPlannerError(f"unknown planner {name!r}{hint}; known planners: "
                                      f"{', '.join(self._specs)}") from None

    def with_planner(self, spec: PlannerSpec) -> Registry:
        """A new registry with ``spec`` added (this one is unchanged)."""
        return Registry({**self._specs, spec.name: spec})


@cache
def default_registry() -> Registry:
    """The registry of every built-in planner (built once; it is immutable)."""
    return Registry(load_specs())
