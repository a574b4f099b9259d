"""Common base of every manipulator-cosim FMU: ports, units, ranges, errors, dependencies.

An FMU script in ``fmus/`` subclasses :class:`CosimSlave`, declares its ports in
``__init__`` with :meth:`CosimSlave.parameter`, :meth:`CosimSlave.input` and
:meth:`CosimSlave.output` (or their ``vector_`` forms), and implements three hooks that
delegate to a component of ``components/``:

``build_component()``
    create the model from the parameter values (called whenever a parameter changed);
``compute_outputs()``
    write the outputs for the current time, state and inputs;
``advance(t, h)``
    advance the internal state from ``t`` to ``t + h`` with the inputs held (zero-order
    hold over the communication step). The inputs are those the master set before
    ``fmi2DoStep``; outputs are not re-evaluated with them before ``advance``.

What this class adds to pythonfmu 0.7.0:

* ``unit``, ``min``, ``max`` on every real variable and a ``UnitDefinitions`` element with
  the SI base-unit exponents of every unit used;
* truthful ``ModelStructure/Outputs`` ``dependencies`` (pythonfmu writes none, which FMI
  2.0 reads as "depends on every input": a master would then see direct feedthrough, and
  algebraic loops, everywhere);
* outputs that always reflect the current inputs and parameters (they are recomputed
  lazily on ``fmi2GetReal`` after any ``fmi2SetReal``), so that a master can propagate
  values in initialisation mode, and output start values that are the true initial
  outputs for the default parameters (``initial="exact"``);
* error handling that never lets a Python exception reach pythonfmu. pythonfmu 0.7.0
  turns any exception into ``fmi2Fatal`` *and destroys the Python instance*, so a host
  that then calls ``fmi2Terminate`` crashes. Instead, a bad parameter or input is logged
  with status ``fmi2Error`` (category ``logStatusError``) with a message naming the
  variable and its allowed range, and the next ``fmi2DoStep`` (the only call through
  which pythonfmu lets Python report failure) returns ``fmi2Discard``; the instance stays
  valid and can be terminated and freed. A failure is permanent for the instance (every
  later step is refused; outputs keep their last valid values); instantiate a new one.
  Parameters are ``fixed``: setting one after initialisation is such a failure.
"""
from __future__ import annotations

import math
from typing import Callable, Dict, Iterable, List, Optional, Sequence

import numpy as np
from pythonfmu import (Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer, Real,
                       String)
from pythonfmu.enums import Fmi2Status
from xml.etree.ElementTree import Element, SubElement

# SI base-unit exponents (kg, m, s, rad) of the units our FMUs use.
UNIT_EXPONENTS: Dict[str, Dict[str, int]] = {
    "1": {},
    "s": {"s": 1},
    "m": {"m": 1},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "m/s3": {"m": 1, "s": -3},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2},
    "rad/s3": {"rad": 1, "s": -3},
    "kg": {"kg": 1},
    "kg.m2": {"kg": 1, "m": 2},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N.m/s": {"kg": 1, "m": 2, "s": -3},
    "N/s": {"kg": 1, "m": 1, "s": -3},
    "N/m": {"kg": 1, "s": -2},
    "N.s/m": {"kg": 1, "s": -1},
    "N.m2": {"kg": 1, "m": 3, "s": -2},
    "N.m2/s": {"kg": 1, "m": 3, "s": -3},
    "N.s": {"kg": 1, "m": 1, "s": -1},
    "N.m.s": {"kg": 1, "m": 2, "s": -1},
    "kg/m": {"kg": 1, "m": -1},
    "kg.m": {"kg": 1, "m": 1},
    "kg/s": {"kg": 1, "s": -1},
    "1/kg": {"kg": -1},
    "m2": {"m": 2},
    "J": {"kg": 1, "m": 2, "s": -2},
    "W": {"kg": 1, "m": 2, "s": -3},
    "1/s": {"s": -1},
    "m/s4": {"m": 1, "s": -4},
    "m/s5": {"m": 1, "s": -5},
    "m/s6": {"m": 1, "s": -6},
}


class InvalidValue(ValueError):
    """A parameter or input value outside its allowed range."""


class UnitReal(Real):
    """A pythonfmu ``Real`` that also writes ``unit``, ``min`` and ``max``."""

    def __init__(self, name, unit, minimum=None, maximum=None, **kwargs):
        super().__init__(name, **kwargs)
        self.unit = unit
        self.minimum = minimum
        self.maximum = maximum

    def to_xml(self) -> Element:
        node = super().to_xml()
        real = node.find("Real")
        real.set("unit", self.unit)
        if self.minimum is not None and math.isfinite(self.minimum):
            real.set("min", f"{self.minimum:.16g}")
        if self.maximum is not None and math.isfinite(self.maximum):
            real.set("max", f"{self.maximum:.16g}")
        return node


class RangedInteger(Integer):
    """A pythonfmu ``Integer`` that also writes ``min`` and ``max``."""

    def __init__(self, name, minimum, maximum, **kwargs):
        super().__init__(name, **kwargs)
        self.minimum, self.maximum = minimum, maximum

    def to_xml(self) -> Element:
        node = super().to_xml()
        node.find("Integer").set("min", str(self.minimum))
        node.find("Integer").set("max", str(self.maximum))
        return node


def vector_names(name: str, size: int) -> List[str]:
    """FMI structured names of a vector: ``x[1] .. x[size]``."""
    return [f"{name}[{i}]" for i in range(1, size + 1)]


class CosimSlave(Fmi2Slave):
    """Base class of the manipulator-cosim FMUs (see the module docstring)."""

    author = "manipulator-cosim"
    license = "MIT"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.v: Dict[str, float] = {}
        self.time = 0.0
        self._ranges: Dict[str, tuple] = {}
        self._choices: Dict[str, tuple] = {}
        self._units: Dict[str, str] = {}
        self._inputs: List[str] = []
        self._outputs: List[str] = []
        self._dependencies: Dict[str, tuple] = {}
        self._parameters_changed = True
        self._outputs_stale = True
        self.failure: Optional[str] = None
        self._initialized = False

    # ------------------------------------------------------------------ declaration
    def _register(self, name, start, causality, variability, description, unit,
                  minimum=None, maximum=None, integer=False, choices=None):
        self.v[name] = start

        def getter(key=name):
            return self.v[key]

        setter = None
        if causality == Fmi2Causality.parameter:
            def setter(value, key=name):
                if self._initialized:
                    self._fail(f"fmi2Set({key})", InvalidValue(
                        f"parameter {key} is fixed: it cannot change after initialisation"))
                    return
                self.v[key] = value
                self._parameters_changed = True
                self._outputs_stale = True
        elif causality == Fmi2Causality.input:
            def setter(value, key=name):
                self.v[key] = value
                self._outputs_stale = True
        initial = Fmi2Initial.exact if causality == Fmi2Causality.output else None
        common = dict(causality=causality, variability=variability, description=description,
                      initial=initial, getter=getter, setter=setter)
        if choices is not None:
            var = String(name, **common)
            self._choices[name] = tuple(choices)
        elif integer:
            var = RangedInteger(name, minimum, maximum, **common)
        else:
            var = UnitReal(name, unit, minimum, maximum, **common)
            self._units[name] = unit
        self.register_variable(var, nested=False)
        self._ranges[name] = (minimum, maximum)

    def parameter(self, name: str, start: float, unit: str, description: str,
                  minimum: float = -math.inf, maximum: float = math.inf):
        """Declare a fixed real parameter with its allowed closed range."""
        self._register(name, float(start), Fmi2Causality.parameter, Fmi2Variability.fixed,
                       description, unit, minimum, maximum)

    def integer_parameter(self, name: str, start: int, description: str,
                          minimum: int, maximum: int):
        """Declare a fixed integer parameter (e.g. a choice) with its range."""
        self._register(name, int(start), Fmi2Causality.parameter, Fmi2Variability.fixed,
                       description, None, minimum, maximum, integer=True)

    def choice_parameter(self, name: str, start: str, description: str,
                         choices: Sequence[str]):
        """Declare a fixed string parameter that must be one of ``choices``."""
        self._register(name, str(start), Fmi2Causality.parameter, Fmi2Variability.fixed,
                       f"{description} (one of: {', '.join(choices)})", None, choices=choices)

    def vector_parameter(self, name: str, start: Sequence[float], unit: str,
                         description: str, minimum=-math.inf, maximum=math.inf):
        for i, (element, value) in enumerate(zip(vector_names(name, len(start)), start)):
            self.parameter(element, value, unit, f"{description} (component {i + 1})",
                           minimum, maximum)

    def input(self, name: str, start: float, unit: str, description: str):
        self._register(name, float(start), Fmi2Causality.input, Fmi2Variability.continuous,
                       description, unit)
        self._inputs.append(name)

    def vector_input(self, name: str, start: Sequence[float], unit: str, description: str):
        for i, (element, value) in enumerate(zip(vector_names(name, len(start)), start)):
            self.input(element, value, unit, f"{description} (component {i + 1})")

    def output(self, name: str, unit: str, description: str, depends_on: Iterable[str] = ()):
        """Declare an output and the inputs it depends on directly (feedthrough).

        ``depends_on`` names inputs or input vectors (``"x"`` stands for ``x[1..n]``).
        """
        self._register(name, 0.0, Fmi2Causality.output, Fmi2Variability.continuous,
                       description, unit)
        self._outputs.append(name)
        self._dependencies[name] = tuple(depends_on)

    def vector_output(self, name: str, size: int, unit: str, description: str,
                      depends_on: Iterable[str] = ()):
        for i, element in enumerate(vector_names(name, size)):
            self.output(element, unit, f"{description} (component {i + 1})", depends_on)

    # ------------------------------------------------------------------ value access
    def vector(self, name: str, size: int) -> np.ndarray:
        """The current values of ``name[1..size]`` as an array."""
        return np.array([self.v[element] for element in vector_names(name, size)])

    def set_vector(self, name: str, values) -> None:
        for element, value in zip(vector_names(name, len(values)), values):
            self.v[element] = float(value)

    def check_sample_time(self, h: float, name: str = "dT", what: str = "sample time"):
        """Refuse a communication step ``h`` that differs from the parameter ``name``."""
        dT = self.v[name]
        if abs(h - dT) > 1e-9 * dT:
            raise InvalidValue(f"communication step h = {h:g} s differs from the {what} "
                               f"{name} = {dT:g} s; set {name} to the communication step")

    def finite_input(self, name: str, size: Optional[int] = None):
        """An input (or input vector) value, refusing NaN and Inf with a named error."""
        value = self.v[name] if size is None else self.vector(name, size)
        if not np.all(np.isfinite(value)):
            raise InvalidValue(f"input {name} = {value} is not finite")
        return value

    # ------------------------------------------------------------------ hooks
    def build_component(self) -> None:
        """Create the component from the parameters (override)."""

    def compute_outputs(self) -> None:
        """Write every output for the current time, state and inputs (override)."""
        raise NotImplementedError

    def advance(self, t: float, h: float) -> None:
        """Advance the state from ``t`` to ``t + h``; stateless blocks keep the default."""

    # ------------------------------------------------------------------ error handling
    def _check_parameter_ranges(self) -> None:
        for name, choices in self._choices.items():
            if self.v[name] not in choices:
                raise InvalidValue(f"parameter {name} = {self.v[name]!r} is not one of: "
                                   f"{', '.join(choices)}")
        for name, (low, high) in self._ranges.items():
            if name in self._inputs or name in self._outputs or name in self._choices:
                continue
            value = self.v[name]
            low = -math.inf if low is None else low
            high = math.inf if high is None else high
            if not (isinstance(value, int) or math.isfinite(value)) or not (low <= value <= high):
                unit = self._units.get(name) or ""
                raise InvalidValue(f"parameter {name} = {value} is out of range: allowed "
                                   f"[{low:g}, {high:g}] {unit}".rstrip())

    def _fail(self, call: str, error: Exception) -> None:
        self.failure = f"{call}: {error}"
        self.log(f"{self.instance_name}: {self.failure}", Fmi2Status.error)

    def _guarded(self, call: str, action: Callable[[], None]) -> bool:
        if self.failure is not None:
            self.log(f"{self.instance_name}: refused {call} after an earlier error "
                     f"({self.failure})", Fmi2Status.error)
            return False
        try:
            action()
        except Exception as error:  # any failure must stay inside the FMU (see module doc)
            self._fail(call, error)
            return False
        return True

    def _refresh(self) -> None:
        if self._parameters_changed:
            self._check_parameter_ranges()
            self.build_component()
            self._parameters_changed = False
        self.compute_outputs()
        self._outputs_stale = False

    # ------------------------------------------------------------------ FMI callbacks
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self.time = float(start_time)
        self._outputs_stale = True

    def exit_initialization_mode(self):
        self._guarded("fmi2ExitInitializationMode", self._refresh)
        self._initialized = True

    def get_real(self, vrs):
        if self._outputs_stale and self.failure is None:
            self._guarded("fmi2GetReal", self._refresh)
        return super().get_real(vrs)

    def do_step(self, current_time: float, step_size: float) -> bool:
        def step():
            if self._parameters_changed:
                self._refresh()
            # No re-evaluation with the inputs just set: a block that evaluates one sample
            # per step (e.g. a passivity observer) commits the sample last evaluated.
            self.advance(current_time, step_size)
            self.time = current_time + step_size
            self.compute_outputs()
            self._outputs_stale = False
        return self._guarded(f"fmi2DoStep at t = {current_time:.9g} s", step)

    # ------------------------------------------------------------------ model description
    def to_xml(self, model_options: Dict[str, str] = dict()) -> Element:
        root = super().to_xml(model_options)
        self._write_unit_definitions(root)
        self._write_dependencies(root)
        return root

    def _write_unit_definitions(self, root: Element) -> None:
        units = sorted(set(self._units.values()))
        node = Element("UnitDefinitions")
        for unit in units:
            unit_node = SubElement(node, "Unit", name=unit)
            SubElement(unit_node, "BaseUnit",
                       {key: str(value) for key, value in UNIT_EXPONENTS[unit].items()})
        position = list(root).index(root.find("CoSimulation")) + 1
        root.insert(position, node)

    def _write_dependencies(self, root: Element) -> None:
        index = {var.name: i + 1 for i, var in enumerate(self.vars.values())}
        structure = root.find("ModelStructure")
        outputs = structure.find("Outputs")
        if outputs is None:
            return
        for unknown in list(outputs):
            outputs.remove(unknown)
        for name in self._outputs:
            inputs = []
            for dependency in self._dependencies[name]:
                if dependency in index:
                    inputs.append(index[dependency])
                else:
                    elements = [index[n] for n in self._inputs if n.startswith(dependency + "[")]
                    if not elements:
                        raise ValueError(f"output {name} depends on unknown input {dependency}")
                    inputs.extend(elements)
            attrib = {"index": str(index[name]),
                      "dependencies": " ".join(str(i) for i in sorted(inputs))}
            if inputs:
                attrib["dependenciesKind"] = " ".join("dependent" for _ in inputs)
            SubElement(outputs, "Unknown", attrib)
