"""Values given by name, as ``--set`` and ``--grid`` give them: parsing, and setting them on
a scenario's system (design parameters into its build, the rest on the built system)."""
from __future__ import annotations

from typing import Callable, Dict, Iterable, Optional, Tuple

from ..build import BUILDS, NativeFmus, fmus_of_build
from ..core.errors import ConfigurationError
from ..core.system import System


def parse_value(text: str):
    """A command-line value (``--set``, ``--grid``): an int, a float, else the text."""
    try:
        number = float(text)
    except ValueError:
        return text
    return int(text) if text.strip().lstrip("+-").isdigit() else number  # exact integers


def parse_assignment(text: str) -> Tuple[str, object]:
    """``"NAME=VALUE"`` as ``(NAME, parse_value(VALUE))``."""
    name, eq, value = text.partition("=")
    if not eq or not name:
        raise ConfigurationError(f"--set expects NAME=VALUE, got {text!r}")
    return name, parse_value(value)


def apply_run_settings(system: System, step: Optional[float] = None,
                       stop: Optional[float] = None, algorithm: Optional[str] = None) -> None:
    """Override the system's step, stop time and algorithm where given."""
    if step is not None:
        system.step = step
    if stop is not None:
        system.stop = stop
    if algorithm is not None:
        system.algorithm = algorithm


def apply_overrides(system: System, values: Iterable[Tuple[str, object]]) -> None:
    """Set ``values`` on an imported (exported) system, whose design parameters are fixed."""
    for name, value in values:
        if name in system.design:
            raise ConfigurationError(
                f"{name} is a design parameter of scenario {system.scenario!r}: it is fixed "
                f"in an exported system; export again with --set {name}=VALUE")
        system.set(name, value)


def scenario_system(scenario, values: Dict[str, object], fmi_version: int = 2,
                    replace: Optional[Callable[[System], None]] = None,
                    build: str = BUILDS[0]) -> System:
    """The resolved system of ``scenario`` with ``values`` set as ``--set`` sets them:
    design parameters into the build, the others (system or component parameters) by
    :meth:`~orchestrator.core.system.System.set`; ``replace(system)`` swaps components
    before the system is resolved; our FMU types are taken from ``build`` (one of
    :data:`~orchestrator.build.BUILDS`; for ``native`` a note says which types had a
    native build)."""
    design = {p.name for p in scenario.design_parameters}
    system = scenario.system(**{n: v for n, v in values.items() if n in design})
    system.fmi_version = fmi_version
    if build != BUILDS[0]:
        system.resolver = fmus_of_build(build)
    if replace is not None:
        replace(system)
    system.resolve()
    if isinstance(system.resolver, NativeFmus):
        system.notes.append(system.resolver.note())
    for name, value in values.items():
        if name not in design:
            system.set(name, value)
    return system
