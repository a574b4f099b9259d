"""FMI 3.0 adapter of :class:`fmus.block.CosimBlock` over pythonfmu3 0.3.4.

The FMU scripts are written once, against :class:`fmus.slave.CosimSlave` (FMI 2.0);
:func:`fmi3_variant` makes the FMI 3.0 class of the same FMU from a script's class: the
same ``declare_ports``, hooks and documentation over :class:`CosimSlave3`. ``mcosim build
--fmi-version 3`` builds it from a generated two-line script (pythonfmu3 finds the slave
class by a ``class Name(... Fmi3Slave ...):`` line in the script text).

What is specific to FMI 3.0 here: ``Float64``/``Int32``/``String`` variables with
``unit``, ``min`` and ``max``, the independent variable ``time``, ``UnitDefinitions``,
``ModelStructure/Output`` with truthful ``dependencies`` (by value reference),
``canGetAndSetFMUState`` and ``canSerializeFMUState`` (the build passes pythonfmu3's
``--handle-state --serialize-state``), and a
failed or refused step returned as ``fmi3Error`` (pythonfmu3 reads the status of the step
result; any other call returns OK, its refusal logged with status Error: see
:mod:`fmus.block`).

pythonfmu3 0.3.4 does not pass ``fmi3EnterInitializationMode``'s ``startTime`` to Python:
these FMUs start at ``t = 0``; their first ``fmi3DoStep`` sets the time it is given (the
steps after it must each start where the previous one ended).
"""
from __future__ import annotations

import ctypes
from typing import Dict
from xml.etree.ElementTree import Element

from pythonfmu3 import (Fmi3Causality, Fmi3Initial, Fmi3Slave, Fmi3Status, Fmi3StepResult,
                        Fmi3Variability, Float64, Int32, String, Unit)

from components.units import UNIT_EXPONENTS
from fmus.block import CosimBlock, write_range


#: The results of a step (a named tuple, made once): done, or failed or refused.
STEP_OK = Fmi3StepResult(status=Fmi3Status.ok)
STEP_ERROR = Fmi3StepResult(status=Fmi3Status.error)


class RangedFloat64(Float64):
    """A pythonfmu3 ``Float64`` that also writes ``min`` and ``max``."""

    def __init__(self, name, minimum=None, maximum=None, **kwargs):
        super().__init__(name, **kwargs)
        self.minimum, self.maximum = minimum, maximum

    def to_xml(self) -> Element:
        node = super().to_xml()
        write_range(node, self.minimum, self.maximum)
        return node


class RangedInt32(Int32):
    """A pythonfmu3 ``Int32`` that also writes ``min`` and ``max``."""

    def __init__(self, name, minimum, maximum, **kwargs):
        super().__init__(name, **kwargs)
        self.minimum, self.maximum = minimum, maximum

    def to_xml(self) -> Element:
        node = super().to_xml()
        write_range(node, self.minimum, self.maximum)
        return node


class CosimSlave3(CosimBlock, Fmi3Slave):
    """An FMI 3.0 manipulator-cosim FMU (see :mod:`fmus.block`)."""

    FMI = "fmi3"
    GET_REAL, SET_REAL = "GetFloat64", "SetFloat64"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # pythonfmu3 sets these to None on the instance, hiding the class's values.
        for key in ("author", "license", "description"):
            self.__dict__.pop(key, None)
        self.register_units([Unit(unit, **UNIT_EXPONENTS[unit]) for unit in self.units_used()])

    def declare_fmi_variables(self) -> None:
        """The independent variable ``time``, which FMI 3.0 requires."""
        time = Float64("time", causality=Fmi3Causality.independent,
                       variability=Fmi3Variability.continuous, unit="s",
                       description="Simulation time", getter=lambda: self.time)
        self.register_variable(time, nested=False)
        self._real_getters[time.value_reference] = time.getter
        self._units["time"] = "s"

    def declare_variable(self, name, kind, causality, variability, description, unit,
                         minimum, maximum, getter, setter):
        common = dict(causality=Fmi3Causality[causality],
                      variability=Fmi3Variability[variability], description=description,
                      initial=Fmi3Initial.exact if causality == "output" else None,
                      getter=getter, setter=setter)
        if kind == "string":
            var = String(name, **common)
        elif kind == "integer":
            var = RangedInt32(name, minimum, maximum, **common)
        else:
            var = RangedFloat64(name, minimum, maximum, unit=unit, **common)
        self.register_variable(var, nested=False)
        return var.value_reference

    def log_error(self, message: str) -> None:
        self.log(message, Fmi3Status.error)

    # ------------------------------------------------------------------ FMI callbacks
    # Every callback pythonfmu3 0.3.4's C wrapper makes into Python for a co-simulation
    # call (the FMU-state ones are CosimBlock's). None may raise (pythonfmu3 would return fmi3Fatal
    # and destroy the Python instance). pythonfmu3 calls no setup_experiment.
    def enter_initialization_mode(self):
        self._enter_initialization()

    def exit_initialization_mode(self):
        self._finish_initialization()

    def terminate(self):
        self._terminate()

    # The get and set of every step are the base's methods themselves (one call less).
    get_float64 = CosimBlock._get_reals
    set_float64 = CosimBlock._set_reals

    def get_int32(self, vrs):
        return self._get_values("integer", "GetInt32", vrs, "Int32")

    def set_int32(self, vrs, values):
        self._set_values("integer", "SetInt32", vrs, values, "Int32")

    def get_int64(self, vrs):
        return self._get_values("int64", "GetInt64", vrs, "Int64")

    def set_int64(self, vrs, values):
        self._set_values("int64", "SetInt64", vrs, values, "Int64")

    def get_uint64(self, vrs):
        # pythonfmu3 reads the ``value`` of each item (a ctypes.c_uint64).
        return [ctypes.c_uint64(value)
                for value in self._get_values("uint64", "GetUInt64", vrs, "UInt64")]

    def set_uint64(self, vrs, values):
        self._set_values("uint64", "SetUInt64", vrs, values, "UInt64")

    def do_step(self, current_time: float, step_size: float) -> Fmi3StepResult:
        return STEP_OK if self._step(current_time, step_size) else STEP_ERROR

    # ------------------------------------------------------------------ model description
    def to_xml(self, model_options: Dict[str, str] = dict()) -> Element:
        root = super().to_xml(model_options)
        reference = {var.name: var.value_reference for var in self.vars.values()}
        structure = root.find("ModelStructure")
        for unknown in structure.findall("Output"):
            structure.remove(unknown)
        position = 0
        for name, inputs in self.output_dependencies().items():
            references = sorted(reference[n] for n in inputs)
            attrib = {"valueReference": str(reference[name]),
                      "dependencies": " ".join(str(r) for r in references)}
            if references:
                attrib["dependenciesKind"] = " ".join("dependent" for _ in references)
            structure.insert(position, Element("Output", attrib))
            position += 1
        return root


def fmi3_variant(definition: type) -> type:
    """The FMI 3.0 class of the FMU whose FMI 2.0 class (a script's) is ``definition``.

    The new class has the same name, documentation, ``declare_ports`` and hooks over
    :class:`CosimSlave3` (scripts therefore must not call ``super()`` in them).
    """
    namespace = {key: value for key, value in vars(definition).items()
                 if key not in ("__dict__", "__weakref__")}
    return type(definition.__name__, (CosimSlave3,), namespace)
