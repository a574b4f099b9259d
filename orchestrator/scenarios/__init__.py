"""The registry of named, parametrised co-simulation scenarios.

A scenario is a function that builds a :class:`~orchestrator.system.System` (with its
system-level parameters and run settings), plus a function that computes the scenario's
key figures for ``summary.json`` and one that draws its plots.

Two kinds of parameters: the built system's *system parameters* fan one value out to
component parameters (and survive an SSP export as such); a scenario's *design
parameters* are arguments of its build function, for values from which the build derives
others (e.g. a trajectory designed from ``Td`` and ``vP``). ``mcosim run --set`` takes
both; an exported SSP holds the system built with the design parameters given.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, List, Tuple

from ..errors import ConfigurationError, unknown_name
from ..recorder import Results
from ..system import System


@dataclass(frozen=True)
class DesignParameter:
    """An argument of a scenario's build function, with its default and unit."""

    name: str
    default: float
    unit: str
    description: str


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    build: Callable[..., System]
    summarize: Callable[[System, Results], dict]
    plot: Callable[[System, Results, Path], List[Path]]
    design_parameters: Tuple[DesignParameter, ...] = ()

    def system(self, **values) -> System:
        """The system built with the given design parameters (the others at default)."""
        names = {p.name for p in self.design_parameters}
        for name in values:
            if name not in names:
                raise unknown_name("design parameter", name, names, f"of scenario {self.name!r}")
        try:
            arguments = {p.name: float(values.get(p.name, p.default))
                         for p in self.design_parameters}
            system = self.build(**arguments)
        except ValueError as error:
            raise ConfigurationError(f"scenario {self.name}: {error}") from None
        system.design = arguments
        return system


SCENARIOS: Dict[str, Scenario] = {}


def register(scenario: Scenario) -> Scenario:
    SCENARIOS[scenario.name] = scenario
    return scenario


def get(name: str) -> Scenario:
    try:
        return SCENARIOS[name]
    except KeyError:
        raise unknown_name("scenario", name, SCENARIOS) from None


from . import flexlink, force_control, ider, surface_probe  # noqa: E402,F401  (they register)
