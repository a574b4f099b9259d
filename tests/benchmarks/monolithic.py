"""The monolithic reference of the benchmarks: our FMU classes as plain Python objects.

:class:`MonolithicMaster` runs a system with the same master loop as
:class:`~orchestrator.core.master.Master`, but each component is the FMU's Python slave object
(the component of ``components/`` behind its port map) called directly: no FMI library, no
ctypes, no pythonfmu C wrapper. The results are the same as the co-simulation's (checked
by the benchmark), so the wall-time ratio is the cost of going through FMI.
"""
from __future__ import annotations

import importlib

from fmus import FMU_SCRIPTS
from orchestrator.core.binding import Transfer
from orchestrator.core.errors import SimulationError
from orchestrator.core.master import Master


class PythonInstance:
    """A slave object with the interface of :class:`orchestrator.core.binding.FmuInstance`
    (its log is not captured: ``messages`` stays empty)."""

    messages, messages_dropped = (), 0

    def __init__(self, name, interface):
        self.name, self.interface = name, interface
        script = FMU_SCRIPTS[interface.model_identifier]
        module = importlib.import_module(f"fmus.{script[:-3]}")
        self.slave = getattr(module, interface.model_identifier)(instance_name=name)
        self.variables = {var.name: var for var in self.slave.vars.values()}

    def instantiate(self, start_time, stop_time):
        self.slave.setup_experiment(start_time, stop_time)

    def set_parameters(self, values):
        for name, value in values.items():
            self.variables[name].setter(value)

    def enter_initialization_mode(self):
        self.slave.enter_initialization_mode()

    def exit_initialization_mode(self):
        self.slave.exit_initialization_mode()
        self._check("exit_initialization_mode")

    def transfer(self, names, into=None):
        return Transfer([self.interface.ports[n].value_reference for n in names], into)

    def set_reals(self, transfer):
        self.slave._set_reals(transfer.vr, transfer.values)

    def get_reals(self, transfer):
        transfer.values[:] = self.slave._get_reals(transfer.vr)
        return transfer.values

    def do_step(self, time, step):
        if not self.slave.do_step(time, step):
            self._check("do_step")

    def _check(self, call):
        if self.slave.failure is not None:
            raise SimulationError(self.name, call, None, detail=self.slave.failure)

    def close(self):
        pass


class MonolithicMaster(Master):
    """:class:`~orchestrator.core.master.Master` over :class:`PythonInstance` objects."""

    def open_instance(self, name):
        return PythonInstance(name, self.system.interfaces[name])
