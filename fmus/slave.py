"""FMI 2.0 adapter of :class:`fmus.block.CosimBlock` over pythonfmu 0.7.0.

Every FMU script subclasses :class:`CosimSlave` (see :mod:`fmus.block` for how a script
declares its ports and hooks). This module adds what is specific to FMI 2.0 and
pythonfmu: the variable classes with ``unit``, ``min`` and ``max``, a ``UnitDefinitions``
element, ``ModelStructure/Outputs`` with truthful ``dependencies`` (by variable index),
``canGetAndSetFMUstate`` and ``canSerializeFMUstate`` (the build passes pythonfmu's
``--handle-state --serialize-state``), and the FMI
callbacks, every one guarded (see :mod:`fmus.block`). A failure, or a call
refused (an unknown value reference, a call in the wrong state, a bad step), is logged
with status Error and reported by the next ``fmi2DoStep`` as ``fmi2Discard``: pythonfmu
lets Python return no worse status than that from a step and none but OK (or Fatal, which
destroys the instance) from any other call.
"""
from __future__ import annotations

from typing import Dict
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Status

from components.units import UNIT_EXPONENTS
from fmus.block import CosimBlock, write_range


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
        write_range(real, self.minimum, self.maximum)
        return node


class RangedInteger(Integer):
    """A pythonfmu ``Integer`` that also writes ``min`` and ``max``."""

    def __init__(self, name, minimum, maximum, **kwargs):
        super().__init__(name, **kwargs)
        self.minimum, self.maximum = minimum, maximum

    def to_xml(self) -> Element:
        node = super().to_xml()
        write_range(node.find("Integer"), self.minimum, self.maximum)
        return node


class CosimSlave(CosimBlock, Fmi2Slave):
    """An FMI 2.0 manipulator-cosim FMU (see :mod:`fmus.block`)."""

    FMI = "fmi2"

    def declare_variable(self, name, kind, causality, variability, description, unit,
                         minimum, maximum, getter, setter):
        common = dict(causality=Fmi2Causality[causality],
                      variability=Fmi2Variability[variability], description=description,
                      initial=Fmi2Initial.exact if causality == "output" else None,
                      getter=getter, setter=setter)
        if kind == "string":
            var = String(name, **common)
        elif kind == "integer":
            var = RangedInteger(name, minimum, maximum, **common)
        else:
            var = UnitReal(name, unit, minimum, maximum, **common)
        self.register_variable(var, nested=False)
        return var.value_reference

    def log_error(self, message: str) -> None:
        self.log(message, Fmi2Status.error)

    # ------------------------------------------------------------------ FMI callbacks
    # Every callback pythonfmu 0.7.0's C wrapper makes into Python for an FMI call (the
    # FMU-state ones are CosimBlock's). None may raise: pythonfmu would return fmi2Fatal
    # and destroy the Python instance, and the host's next call crash.
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._start_at(start_time)

    def enter_initialization_mode(self):
        self._enter_initialization()

    def exit_initialization_mode(self):
        self._finish_initialization()

    def terminate(self):
        self._terminate()

    # The calls of every step are the base's methods themselves (one Python call less).
    get_real = CosimBlock._get_reals
    set_real = CosimBlock._set_reals
    do_step = CosimBlock._step

    def get_integer(self, vrs):
        return self._get_values("integer", "GetInteger", vrs, "Integer")

    def set_integer(self, vrs, values):
        self._set_values("integer", "SetInteger", vrs, values, "Integer")

    # ------------------------------------------------------------------ model description
    def to_xml(self, model_options: Dict[str, str] = dict()) -> Element:
        root = super().to_xml(model_options)
        self._write_unit_definitions(root)
        self._write_dependencies(root)
        return root

    def _write_unit_definitions(self, root: Element) -> None:
        node = Element("UnitDefinitions")
        for unit in self.units_used():
            unit_node = SubElement(node, "Unit", name=unit)
            SubElement(unit_node, "BaseUnit",
                       {key: str(value) for key, value in UNIT_EXPONENTS[unit].items()})
        position = list(root).index(root.find("CoSimulation")) + 1
        root.insert(position, node)

    def _write_dependencies(self, root: Element) -> None:
        index = {var.name: i + 1 for i, var in enumerate(self.vars.values())}
        outputs = root.find("ModelStructure").find("Outputs")
        if outputs is None:
            return
        for unknown in list(outputs):
            outputs.remove(unknown)
        for name, inputs in self.output_dependencies().items():
            indices = sorted(index[n] for n in inputs)
            attrib = {"index": str(index[name]),
                      "dependencies": " ".join(str(i) for i in indices)}
            if indices:
                attrib["dependenciesKind"] = " ".join("dependent" for _ in indices)
            SubElement(outputs, "Unknown", attrib)
