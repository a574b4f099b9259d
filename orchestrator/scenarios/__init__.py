"""The registry of named, parametrised co-simulation scenarios.

A scenario is a function that builds a :class:`~orchestrator.system.System` (with its
system-level parameters, run settings and recorded outputs), plus a function that
computes the scenario's key figures for ``summary.json`` and one that draws its plots.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, List

from ..errors import unknown_name
from ..recorder import Results
from ..system import System


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    build: Callable[[], System]
    summarize: Callable[[System, Results], dict]
    plot: Callable[[System, Results, Path], List[Path]]


SCENARIOS: Dict[str, Scenario] = {}


def register(scenario: Scenario) -> Scenario:
    SCENARIOS[scenario.name] = scenario
    return scenario


def get(name: str) -> Scenario:
    try:
        return SCENARIOS[name]
    except KeyError:
        raise unknown_name("scenario", name, SCENARIOS) from None


from . import surface_probe  # noqa: E402,F401  (registers itself)
