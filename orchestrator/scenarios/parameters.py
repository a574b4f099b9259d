"""Values given by name, as ``--set`` and ``--grid`` give them: parsing, and setting them on
a scenario's system (design parameters into its build, the rest on the built system)."""
from __future__ import annotations

import math
from typing import Callable, Dict, Iterable, Optional, Tuple

from ..build import BUILDS, NativeFmus, fmus_of_build
from ..core.errors import ConfigurationError
from ..core.system import System, split_port
from ..core.values import checked, shortened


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
        raise ConfigurationError(f"--set expects NAME=VALUE, got {shortened(repr(text))}")
    return name, parse_value(value)


def _setting(name: str, value) -> str:
    return f"--set {shortened(name)}={shortened(str(value))}"


def design_value(scenario, name: str, value) -> float:
    """A design parameter's value as its build takes it: a finite number, else a
    :class:`~orchestrator.core.errors.ConfigurationError` naming the parameter."""
    unit = next(p.unit for p in scenario.design_parameters if p.name == name)
    try:
        number = float(value)
    except (TypeError, ValueError, OverflowError):
        number = math.nan
    if isinstance(value, bool) or not math.isfinite(number):
        raise ConfigurationError(f"{_setting(name, value)}: the design parameter {name} of "
                                 f"scenario {scenario.name!r} takes a finite number"
                                 + (f" [{unit}]" if unit and unit != "1" else ""))
    return number


def check_values(system: System, values: Iterable[Tuple[str, object]]) -> None:
    """Check each ``(name, value)`` set on the resolved ``system`` against the type and
    range of every variable it sets (a system parameter: each of its targets;
    ``component.variable``: that variable), with
    :func:`~orchestrator.core.values.checked`: a
    :class:`~orchestrator.core.errors.ConfigurationError` names the parameter, the value
    (shortened) and what the variable allows."""
    for name, value in values:
        targets = system.parameters[name].targets if name in system.parameters else [name]
        for target in targets:
            component, variable = split_port(target)
            port = system.interfaces[component].ports.get(variable)
            if port is None:
                continue  # not a variable of the FMU: resolve reports it
            try:
                checked(port, value)
            except ConfigurationError as error:
                where = f" (sets {target})" if target != name else ""
                raise ConfigurationError(f"{_setting(name, value)}{where}: {error}") from None


#: The most steps a run takes: time is ``t_0 + n h`` with ``n`` exact in a float.
MAX_STEPS = 2 ** 53


def apply_run_settings(system: System, step: Optional[float] = None,
                       stop: Optional[float] = None, algorithm: Optional[str] = None) -> None:
    """Override the system's step, stop time and algorithm where given; refuse a step
    and stop of more than :data:`MAX_STEPS` steps (or a stop before the start)."""
    if step is not None:
        system.step = step
    if stop is not None:
        system.stop = stop
    if algorithm is not None:
        system.algorithm = algorithm
    if step is not None or stop is not None:
        steps = (system.stop - system.start) / system.step
        if not 0 <= steps <= MAX_STEPS:
            raise ConfigurationError(
                f"--step {system.step:g} and --stop {system.stop:g} (start {system.start:g} s) "
                f"give {steps:g} steps: the stop must be >= the start and at most "
                f"{MAX_STEPS} (2**53) steps after it")


def apply_overrides(system: System, values: Iterable[Tuple[str, object]]) -> None:
    """Set ``values`` on an imported (exported) system, whose design parameters are fixed,
    and check them (:func:`check_values`)."""
    values = list(values)
    for name, value in values:
        if name in system.design:
            raise ConfigurationError(
                f"{name} is a design parameter of scenario {system.scenario!r}: it is fixed "
                f"in an exported system; export again with --set {name}=VALUE")
        system.set(name, value)
    check_values(system, values)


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
    chosen = {n: design_value(scenario, n, v) for n, v in values.items() if n in design}
    given = " ".join(_setting(n, f"{v:g}") for n, v in chosen.items())
    try:
        system = scenario.system(**chosen)
    except ConfigurationError as error:  # the build's own check of its arguments
        raise ConfigurationError(f"{given}: {error}" if given else str(error)) from None
    except ArithmeticError as error:  # e.g. an overflow in the derived values
        raise ConfigurationError(f"{given}: scenario {scenario.name}: the build fails: "
                                 f"{type(error).__name__}: {error}") from None
    system.fmi_version = fmi_version
    if build != BUILDS[0]:
        system.resolver = fmus_of_build(build)
    if replace is not None:
        replace(system)
    system.resolve()
    if isinstance(system.resolver, NativeFmus):
        system.notes.append(system.resolver.note())
    others = [(n, v) for n, v in values.items() if n not in design]
    for name, value in others:
        system.set(name, value)
    check_values(system, others)
    return system
