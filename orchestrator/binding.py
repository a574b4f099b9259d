"""One FMI 2.0 co-simulation instance through fmpy, with batched value transfers.

:class:`FmuInstance` wraps fmpy's ``FMU2Slave``: it extracts the FMU into its own
temporary folder, captures the FMU's log per instance, resolves value references once
and moves all the inputs (and all the outputs) of one FMU in one ``fmi2SetReal`` (one
``fmi2GetReal``) call through preallocated ctypes arrays that numpy views. Every call is
checked: a status worse than ``fmi2Warning``, or a message the FMU logged with status
``fmi2Error`` or worse, raises :class:`~orchestrator.errors.SimulationError` naming the
component, the call and the time, with the FMU's messages.
"""
from __future__ import annotations

import shutil
import tempfile
from typing import List, Optional, Sequence

import numpy as np
from fmpy import extract
from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE,
                       fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE, fmi2Real, fmi2ValueReference, free)

from .errors import SimulationError
from .fmu_interface import FmuInterface

STATUS = ["ok", "warning", "discard", "error", "fatal", "pending"]
ERROR = 3
FATAL = 4


class Transfer:
    """Preallocated value references and values for one batched get or set of reals."""

    def __init__(self, value_references: Sequence[int]):
        n = len(value_references)
        self.size = n
        self.vr = (fmi2ValueReference * n)(*value_references)
        self.buffer = (fmi2Real * n)()
        self.values = np.ctypeslib.as_array(self.buffer) if n else np.zeros(0)


class FmuInstance:
    """A live FMU instance named ``name`` (see the module docstring)."""

    def __init__(self, name: str, interface: FmuInterface):
        self.name = name
        self.interface = interface
        self.messages: List[tuple] = []
        self.errors_logged = 0
        self.time: Optional[float] = None
        self._unzip = tempfile.mkdtemp(prefix=f"mcosim-{name}-")
        self._fmu = None
        self._instantiated = False
        self._fatal = False
        try:
            extract(str(interface.path), self._unzip)
            self._fmu = FMU2Slave(guid=interface.guid, unzipDirectory=self._unzip,
                                  modelIdentifier=interface.model_identifier,
                                  instanceName=name)
        except Exception as error:
            self._remove_unzip()
            raise SimulationError(name, "loading the FMU", None, detail=str(error)) from None
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        functions = self._fmu._functions
        self._set_real = functions["fmi2SetReal"]
        self._get_real = functions["fmi2GetReal"]
        self._do_step = functions["fmi2DoStep"]

    # ------------------------------------------------------------------ logging
    def _log(self, environment, instance, status, category, message):
        text = message.decode("utf-8", "replace") if message else ""
        self.messages.append((status, (category or b"").decode(), text))
        if status >= ERROR:
            self.errors_logged += 1

    def _messages_since(self, count: int) -> List[str]:
        """The error messages logged since message ``count`` (else the last three)."""
        recent = [(s, text) for s, _, text in self.messages[count:] if s >= ERROR]
        recent = recent or [(s, text) for s, _, text in self.messages[-3:]]
        return [f"[{STATUS[s] if 0 <= s < len(STATUS) else s}] {text}" for s, text in recent]

    def _check(self, call: str, status: int, mark: int, errors_before: int) -> None:
        if status > 1 or self.errors_logged > errors_before:
            if status == FATAL:
                self._fatal = True
            label = STATUS[status] if 0 <= status < len(STATUS) else str(status)
            detail = f"status {label}" if status > 1 else "the FMU logged an error"
            raise SimulationError(self.name, call, self.time, self._messages_since(mark),
                                  detail=detail)

    def _call(self, call: str, function, *args) -> None:
        mark, errors = len(self.messages), self.errors_logged
        try:
            status = function(*args)
        except Exception as error:  # fmpy raises FMICallException on bad status
            status = getattr(error, "status", ERROR)
        self._check(call, status if status is not None else 0, mark, errors)

    # ------------------------------------------------------------------ life cycle
    def instantiate(self, start_time: float, stop_time: Optional[float]) -> None:
        self.time = start_time
        try:
            self._fmu.instantiate(callbacks=self._callbacks, loggingOn=True)
        except Exception as error:
            raise SimulationError(self.name, "fmi2Instantiate", None,
                                  self._messages_since(0), detail=str(error)) from None
        self._instantiated = True
        self._call("fmi2SetupExperiment", self._fmu.setupExperiment, None, start_time, stop_time)

    def enter_initialization_mode(self) -> None:
        self._call("fmi2EnterInitializationMode", self._fmu.enterInitializationMode)

    def exit_initialization_mode(self) -> None:
        self._call("fmi2ExitInitializationMode", self._fmu.exitInitializationMode)

    def set_parameters(self, values: dict) -> None:
        """Set parameters by name (reals, integers, booleans and strings)."""
        for name, value in values.items():
            port = self.interface.ports[name]
            vr = [port.value_reference]
            if port.type == "Real":
                self._call(f"fmi2SetReal({name})", self._fmu.setReal, vr, [float(value)])
            elif port.type in ("Integer", "Enumeration"):
                if float(value) != int(float(value)):
                    raise SimulationError(self.name, f"fmi2SetInteger({name})", self.time,
                                          detail=f"{name} = {value} is not an integer")
                self._call(f"fmi2SetInteger({name})", self._fmu.setInteger, vr,
                           [int(float(value))])
            elif port.type == "Boolean":
                self._call(f"fmi2SetBoolean({name})", self._fmu.setBoolean, vr, [bool(value)])
            else:
                self._call(f"fmi2SetString({name})", self._fmu.setString, vr, [str(value)])

    def transfer(self, names: Sequence[str]) -> Transfer:
        return Transfer([self.interface.ports[n].value_reference for n in names])

    def set_reals(self, transfer: Transfer) -> None:
        if transfer.size:
            mark, errors = len(self.messages), self.errors_logged
            self._check("fmi2SetReal", self._set_real(self._fmu.component, transfer.vr,
                                                      transfer.size, transfer.buffer),
                        mark, errors)

    def get_reals(self, transfer: Transfer) -> np.ndarray:
        if transfer.size:
            mark, errors = len(self.messages), self.errors_logged
            self._check("fmi2GetReal", self._get_real(self._fmu.component, transfer.vr,
                                                      transfer.size, transfer.buffer),
                        mark, errors)
        return transfer.values

    def do_step(self, time: float, step: float) -> None:
        self.time = time
        mark, errors = len(self.messages), self.errors_logged
        self._check("fmi2DoStep", self._do_step(self._fmu.component, time, step, 1),
                    mark, errors)

    def close(self) -> None:
        """Terminate and free the instance and delete its folder; never raises.

        After ``fmi2Fatal`` no FMI function may be called (FMI 2.0, 2.1.3), so the
        instance is then only dropped.
        """
        try:
            if self._instantiated and not self._fatal:
                try:
                    self._fmu.fmi2Terminate(self._fmu.component)
                except Exception:
                    pass
                self._fmu.freeInstance()
            elif self._fmu is not None and not self._fatal:
                self._fmu.freeLibrary()
        except Exception:
            pass
        self._instantiated = False
        self._remove_unzip()

    def _remove_unzip(self) -> None:
        shutil.rmtree(self._unzip, ignore_errors=True)
