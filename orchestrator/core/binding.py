"""One FMI 2.0 or 3.0 co-simulation instance through fmpy, with batched value transfers.

:func:`open_instance` wraps fmpy's ``FMU2Slave`` or ``FMU3Slave`` (chosen by the FMU's
``fmiVersion``) in an :class:`FmuInstance`: it extracts the FMU into its own temporary
folder, captures the FMU's log per instance, resolves value references once and moves
all the inputs (and all the outputs) of one FMU in one set (one get) call per step
through preallocated ctypes arrays that numpy views. Every call is checked: a status
worse than Warning, or a message the FMU logged with status Error or worse, raises
:class:`~orchestrator.core.errors.SimulationError` naming the component, the call and the time,
with the FMU's messages.
"""
from __future__ import annotations

import atexit
import ctypes
import os
import shutil
import tempfile
from ctypes import byref, c_bool, c_double, c_int, c_uint
from collections import deque
from typing import Deque, Dict, List, Optional, Sequence

import numpy as np
from fmpy.fmi2 import (
    FMU2Slave,
    calloc,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    free,
)
from fmpy.fmi3 import FMU3Slave

from .archives import safe_extract
from .errors import SimulationError, Terminated
from .fmu_interface import FmuInterface
from .values import convert

STATUS = ["ok", "warning", "discard", "error", "fatal", "pending"]
#: The log messages an instance keeps (the latest; the count of the others is kept), and
#: the characters kept of each: a chatty FMU's log takes bounded memory.
LOG_MESSAGES_KEPT = 1000
LOG_MESSAGE_CHARACTERS = 4000
DISCARD = 2
ERROR = 3
FATAL = 4
FMI2_LAST_SUCCESSFUL_TIME, FMI2_TERMINATED = 2, 3  # fmi2StatusKind values


class Transfer:
    """Preallocated value references and values for one batched get or set of reals.

    An FMI 3.0 array has one value reference and ``n_values`` counts its elements.
    ``arguments`` are the ready-made arguments of the FMI get/set call (the instance,
    the references, their number, the values[, their number]), filled in by
    :meth:`FmuInstance.transfer`. With ``into=(array, offset)`` the values are the
    array's elements from ``offset`` on (a get then writes straight into the master's
    output vector), else a buffer of their own.
    """

    def __init__(self, value_references: Sequence[int], into=None,
                 n_values: Optional[int] = None):
        n = len(value_references) if n_values is None else n_values
        self.size = n  # values (an FMI 3.0 array's elements each count)
        self.n_vr = len(value_references)
        self.vr = (c_uint * self.n_vr)(*value_references)
        if into is not None and n:
            array, offset = into
            self.buffer = (c_double * n).from_buffer(array, offset * array.itemsize)
        else:
            self.buffer = (c_double * n)()
        self.values = np.ctypeslib.as_array(self.buffer) if n else np.zeros(0)
        self.arguments = ()
        #: What goes with the same set or get: a set's transformation of its reals (before
        #: the set), the TypedTransfers of its other types.
        self.extra: tuple = ()


class LinearStep:
    """``values[i] = factor_i values[i] + offset_i`` at the positions ``i`` of a set's
    real buffer whose connections transform (run before the set; the buffer holds the
    values just gathered)."""

    def __init__(self, values: np.ndarray, positions, factors, offsets):
        self.values = values
        self.positions = np.asarray(positions, dtype=np.intp)
        self.factors, self.offsets = np.asarray(factors), np.asarray(offsets)

    def write(self) -> None:
        self.values[self.positions] = self.values[self.positions] * self.factors + self.offsets


class TypedTransfer:
    """One batched get or set of the variables of one other type (FMI 2.0 Integer,
    Boolean, String, Enumeration; FMI 3.0 Float32, the integer types, Boolean, String,
    Binary, Enumeration): one FMI call per type and step.

    A get writes the values into ``store[positions]`` (the master's typed value store, or
    its real output vector for Float32), a set takes them from there. Made by
    :meth:`FmuInstance.typed_transfer`.
    """

    def __init__(self, call: str, function, value_references: Sequence[int], store,
                 positions: Sequence[int], instance: "FmuInstance", decode=None,
                 transform=None):
        self.call, self.function = call, function
        self.vr = list(value_references)
        self.store, self.positions = store, np.asarray(positions, dtype=np.intp)
        self.instance, self.decode = instance, decode
        self.transform = transform  # a set's values -> what the connections deliver
        # an FMI 3.0 array's elements each count (fmpy's getters take the number)
        self.extra = () if len(self.vr) == len(self.positions) else (len(self.positions),)

    def read(self) -> None:
        values = self.instance._checked_call(self.call, self.function, self.vr, *self.extra)
        self.store[self.positions] = values if self.decode is None else \
            [self.decode(v) for v in values]

    def write(self) -> None:
        values = self.store[self.positions].tolist()
        if self.transform is not None:
            values = self.transform(values)
        self.instance._checked_call(self.call, self.function, self.vr, values)


#: The pythonfmu libraries whose interpreter state is reset at exit (by file).
_FINALIZED_AT_EXIT: set = set()


def finalize_pythonfmu_first(library) -> None:
    """If ``library`` (a ctypes library) is pythonfmu's (0.7.0, or pythonfmu3 0.3.4), reset
    its interpreter state when this process exits, before the library's static destructor
    frees it: unreset, that destructor frees the state and the library's own reset then
    releases the freed block again, and glibc aborts now and then ("corrupted
    double-linked list"; see orchestrator/build/native/loader_common.h, which does the
    same for our FMUs in any host). Python's exit handlers run before the C library's."""
    finalize = getattr(library, "finalizePythonInterpreter", None)
    if finalize is None or library._name in _FINALIZED_AT_EXIT or \
            not hasattr(os, "RTLD_NODELETE"):
        return
    try:  # kept loaded until exit, so that the handler's function is still there
        ctypes.CDLL(library._name, mode=os.RTLD_NOW | os.RTLD_NOLOAD | os.RTLD_NODELETE)
    except OSError:
        return
    _FINALIZED_AT_EXIT.add(library._name)
    finalize.restype = None
    atexit.register(finalize)


class FmuInstance:
    """A live FMU instance named ``name`` (see the module docstring).

    The subclasses :class:`Fmi2Instance` and :class:`Fmi3Instance` make the calls of
    their FMI version; this class holds the logging, status checks and life cycle.
    """

    FMI = "fmi"
    SLAVE = None
    DECODE: dict = {}  # FMI type -> how a got value becomes a Python value

    def __init__(self, name: str, interface: FmuInterface):
        self.name = name
        self.interface = interface
        #: (status, category, text) of the latest messages the FMU logged
        self.messages: Deque[tuple] = deque(maxlen=LOG_MESSAGES_KEPT)
        self.messages_dropped = 0  # older messages not kept
        self.errors_logged = 0
        #: errors_logged where C code reads it (the compiled stepping loop)
        self.error_count = c_int(0)
        self.time: Optional[float] = None
        self._unzip = tempfile.mkdtemp(prefix=f"mcosim-{name}-")
        self._fmu = None
        self._instantiated = False
        self._fatal = False
        try:
            safe_extract(interface.path, self._unzip, "FMU")
            self._fmu = self.SLAVE(guid=interface.guid, unzipDirectory=self._unzip,
                                   modelIdentifier=interface.model_identifier,
                                   instanceName=name)
        except Exception as error:
            self._remove_unzip()
            raise SimulationError(name, "loading the FMU", None, detail=str(error)) from None
        finalize_pythonfmu_first(self._fmu.dll)
        functions = self._fmu._functions
        self._set_real = functions[self.SET_REAL]
        self._get_real = functions[self.GET_REAL]
        self._do_step = functions[f"{self.FMI}DoStep"]

    # ------------------------------------------------------------------ logging
    def _log_message(self, status, category, message):
        text = message.decode("utf-8", "replace") if message else ""
        if len(text) > LOG_MESSAGE_CHARACTERS:
            text = f"{text[:LOG_MESSAGE_CHARACTERS]}... ({len(text)} characters)"
        if len(self.messages) == LOG_MESSAGES_KEPT:
            self.messages_dropped += 1
        self.messages.append((status, (category or b"").decode("utf-8", "replace"), text))
        if status >= ERROR:
            self.errors_logged += 1
            self.error_count.value = self.errors_logged

    def _recent_messages(self, errors_before: int) -> List[str]:
        """The error messages logged since ``errors_before`` errors had been (else the
        last three messages)."""
        new = self.errors_logged - errors_before
        errors = [(s, text) for s, _, text in self.messages if s >= ERROR]
        recent = errors[max(0, len(errors) - new):] if new > 0 else \
            [(s, text) for s, _, text in list(self.messages)[-3:]]
        return [f"[{STATUS[s] if 0 <= s < len(STATUS) else s}] {text}" for s, text in recent]

    def _check(self, call: str, status: int, errors_before: int) -> None:
        if status > 1 or self.errors_logged > errors_before:
            if status == FATAL:
                self._fatal = True
            label = STATUS[status] if 0 <= status < len(STATUS) else str(status)
            detail = f"status {label}" if status > 1 else "the FMU logged an error"
            raise SimulationError(self.name, call, self.time,
                                  self._recent_messages(errors_before), detail=detail)

    def _call(self, call: str, function, *args) -> None:
        errors = self.errors_logged
        try:
            status = function(*args)
        except Exception as error:  # fmpy raises FMICallException on bad status
            status = getattr(error, "status", ERROR)
        self._check(call, status if isinstance(status, int) else 0, errors)

    # ------------------------------------------------------------------ life cycle
    def instantiate(self, start_time: float, stop_time: Optional[float]) -> None:
        self.time = start_time
        self._stop_time = stop_time
        try:
            self._instantiate()
            self._component = self._fmu.component
        except Exception as error:
            raise SimulationError(self.name, f"{self.FMI}Instantiate", start_time,
                                  self._recent_messages(0), detail=str(error)) from None
        self._instantiated = True

    def exit_initialization_mode(self) -> None:
        self._call(f"{self.FMI}ExitInitializationMode", self._fmu.exitInitializationMode)

    def set_parameters(self, values: dict) -> None:
        """Set parameters (and start values of inputs) by name, each converted to its
        variable's type with range checks (:func:`~orchestrator.core.values.convert`).

        Structural parameters first, in configuration mode (FMI 3.0); an array element
        by setting its whole array (the others as the FMU has them)."""
        ports = self.interface.ports
        structural = {n: v for n, v in values.items()
                      if ports[n].causality == "structuralParameter"}
        if structural:
            self._configure(structural)
        arrays: Dict[str, dict] = {}
        for name, value in values.items():
            port = ports[name]
            if name in structural:
                continue
            if port.element_of is not None:
                arrays.setdefault(port.element_of, {})[port.index] = convert(port, value)
                continue
            self._set(name, port, convert(port, value))
        for array, elements in arrays.items():
            port = ports[array]
            getter, call = self._getter(port)
            current = self._checked_call(f"{call}({array})", getter, [port.value_reference],
                                         port.size)
            for index, value in elements.items():
                current[index] = value
            setter, call = self._setter(port)
            self._call(f"{call}({array})", setter, [port.value_reference], current)

    def value(self, name: str):
        """The current value of the variable ``name`` (an array element too)."""
        port = self.interface.ports[name]
        whole = self.interface.ports[port.element_of] if port.element_of else port
        getter, call = self._getter(whole)
        values = self._checked_call(f"{call}({whole.name})", getter, [whole.value_reference],
                                    *((whole.size,) if whole.shape else ()))
        return values[port.index if port.element_of else 0]

    def _set(self, name: str, port, value) -> None:
        setter, call = self._setter(port)
        self._call(f"{call}({name})", setter, [port.value_reference], [value])

    def _configure(self, structural: dict) -> None:
        raise SimulationError(self.name, "setting structural parameters", self.time,
                              detail=f"{', '.join(structural)}: structural parameters are "
                                     f"FMI 3.0")

    def _checked_call(self, call: str, function, *args):
        """``function(*args)`` (an fmpy method), its status checked as :meth:`_check` does;
        returns what it returns."""
        errors = self.errors_logged
        try:
            result, status = function(*args), 0
        except Exception as error:  # fmpy raises FMICallException on bad status
            result, status = None, getattr(error, "status", ERROR)
        self._check(call, status if isinstance(status, int) else 0, errors)
        return result

    def typed_transfer(self, fmi_type: str, names: Sequence[str], store, positions,
                       setting: bool, transform=None) -> TypedTransfer:
        """The batched set (``setting``) or get of the variables ``names`` of the FMI type
        ``fmi_type``, from or into ``store[positions]``; a set's values pass through
        ``transform`` (a list -> a list) if given."""
        port = self.interface.ports[names[0]]
        function, call = self._setter(port) if setting else self._getter(port)
        return TypedTransfer(call, function, self._value_references(names), store,
                             positions, self, None if setting else self.DECODE.get(fmi_type),
                             transform)

    def transfer(self, names: Sequence[str], into=None) -> Transfer:
        """The batched transfer of the reals ``names`` (after :meth:`instantiate`; an
        array's elements all of them, in order); see :class:`Transfer` for ``into``."""
        transfer = Transfer(self._value_references(names), into, len(names))
        transfer.arguments = self._transfer_arguments(transfer)
        return transfer

    def _value_references(self, names: Sequence[str]) -> List[int]:
        """The value references of ``names``, an array's once for all its elements (which
        must be consecutive and complete)."""
        ports = self.interface.ports
        references, k = [], 0
        while k < len(names):
            port = ports[names[k]]
            references.append(port.value_reference)
            if port.element_of is None:
                k += 1
                continue
            elements = self.interface.elements(port.element_of)
            if list(names[k:k + len(elements)]) != elements:
                raise SimulationError(self.name, "preparing transfers", self.time, detail=(
                    f"the elements of array {port.element_of} must all move together, "
                    f"in order"))
            k += len(elements)
        return references

    # The three calls of every step: the status check is inlined (one Python call less
    # each); the checks themselves are those of _check.
    def set_reals(self, transfer: Transfer) -> None:
        """Set the transfer's reals in one call (transformed first where a connection
        says so; and its other types, one call each)."""
        if transfer.extra:
            for extra in transfer.extra:
                extra.write()
        if transfer.size:
            errors = self.errors_logged
            status = self._set_real(*transfer.arguments)
            if status > 1 or self.errors_logged != errors:
                self._check(self.SET_REAL, status, errors)

    def get_reals(self, transfer: Transfer) -> np.ndarray:
        """Get the transfer's reals in one call (and its other types, one call each, into
        their store); returns the reals."""
        if transfer.size:
            errors = self.errors_logged
            status = self._get_real(*transfer.arguments)
            if status > 1 or self.errors_logged != errors:
                self._check(self.GET_REAL, status, errors)
        if transfer.extra:
            for extra in transfer.extra:
                extra.read()
        return transfer.values

    def do_step(self, time: float, step: float) -> None:
        """Step from ``time`` by ``step``; raises :class:`Terminated` when the FMU asks to
        end the simulation, :class:`SimulationError` when it fails."""
        self.time = time
        errors = self.errors_logged
        status = self._do_step(self._component, time, step, 1, *self._step_tail)
        if status > 1 or self.errors_logged != errors:
            self._step_refused(status, errors)

    def _step_refused(self, status: int, errors_before: int) -> None:
        self._check(f"{self.FMI}DoStep", status, errors_before)

    def close(self) -> None:
        """Terminate and free the instance and delete its folder; never raises.

        After status Fatal no FMI function may be called (FMI 2.0, 2.1.3; FMI 3.0,
        2.2.3), so the instance is then only dropped.
        """
        try:
            if self._instantiated and not self._fatal:
                try:
                    self._fmu.terminate()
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


class Fmi2Instance(FmuInstance):
    """An FMI 2.0 instance (fmpy ``FMU2Slave``)."""

    FMI = "fmi2"
    SLAVE = FMU2Slave
    SET_REAL, GET_REAL = "fmi2SetReal", "fmi2GetReal"
    SETTERS = {"Real": "setReal", "Integer": "setInteger", "Enumeration": "setInteger",
               "Boolean": "setBoolean", "String": "setString"}

    def _instantiate(self) -> None:
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(
            lambda environment, instance, status, category, message:
            self._log_message(status, category, message))
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self._fmu.instantiate(callbacks=self._callbacks, loggingOn=True)
        self._call("fmi2SetupExperiment", self._fmu.setupExperiment, None, self.time,
                   self._stop_time)

    def enter_initialization_mode(self) -> None:
        self._call("fmi2EnterInitializationMode", self._fmu.enterInitializationMode)

    DECODE = {"Boolean": bool, "String": lambda b: b.decode("utf-8", "replace")
              if isinstance(b, bytes) else (b or "")}

    def _setter(self, port):
        method = self.SETTERS[port.type]
        return getattr(self._fmu, method), f"fmi2{method[0].upper()}{method[1:]}"

    def _getter(self, port):
        method = "get" + self.SETTERS[port.type][3:]
        return getattr(self._fmu, method), f"fmi2{method[0].upper()}{method[1:]}"

    _step_tail = ()

    def _step_refused(self, status: int, errors_before: int) -> None:
        """A Discard with nothing logged may be the FMU asking to terminate (FMI 2.0,
        section 4.2.3): then ``fmi2GetBooleanStatus(fmi2Terminated)`` says so."""
        if status == DISCARD and self.errors_logged == errors_before and self._terminated():
            raise Terminated(self.name, self._last_successful_time())
        super()._step_refused(status, errors_before)

    def _terminated(self) -> bool:
        value = c_int(0)
        try:
            status = self._fmu.fmi2GetBooleanStatus(self._component, FMI2_TERMINATED,
                                                    byref(value))
        except Exception:  # fmpy raises on a status other than OK: not terminated
            return False
        return status == 0 and bool(value.value)

    def _last_successful_time(self) -> Optional[float]:
        value = c_double(0.0)
        try:
            status = self._fmu.fmi2GetRealStatus(self._component, FMI2_LAST_SUCCESSFUL_TIME,
                                                 byref(value))
        except Exception:
            return self.time
        return value.value if status == 0 else self.time

    def _transfer_arguments(self, transfer: Transfer) -> tuple:
        return self._fmu.component, transfer.vr, transfer.size, transfer.buffer


class Fmi3Instance(FmuInstance):
    """An FMI 3.0 co-simulation instance (fmpy ``FMU3Slave``)."""

    FMI = "fmi3"
    SLAVE = FMU3Slave
    SET_REAL, GET_REAL = "fmi3SetFloat64", "fmi3GetFloat64"

    def _instantiate(self) -> None:
        self._fmu.instantiate(loggingOn=True, logMessage=(
            lambda environment, status, category, message:
            self._log_message(status, category, message)))
        self._flags = (c_bool(), c_bool(), c_bool(), c_double())  # event, terminate, early, t
        self._step_tail = tuple(byref(flag) for flag in self._flags)

    def enter_initialization_mode(self) -> None:
        self._call("fmi3EnterInitializationMode", self._fmu.enterInitializationMode, None,
                   self.time, self._stop_time)

    def do_step(self, time: float, step: float) -> None:
        """Step as the base class does, then read the step's flags: ``terminateSimulation``
        ends the run (:class:`Terminated`); ``earlyReturn`` and ``eventHandlingNeeded``
        are refused (this master uses no event mode and never asks for early return)."""
        super().do_step(time, step)
        self.step_flags(time)

    def step_flags(self, time: float) -> None:
        """Act on the flags of a step from ``time`` that returned fmi3OK (see
        :meth:`do_step`)."""
        event, terminate, early, last = self._flags
        if terminate.value:  # with fmi3OK; with a refused step see _step_refused
            raise Terminated(self.name, last.value)
        if early.value or event.value:
            asked = "returned early" if early.value else "asked for event handling"
            raise SimulationError(self.name, "fmi3DoStep", time, detail=(
                f"the FMU {asked} at t = {last.value:.9g} s, which this master does not "
                f"support (co-simulation without event mode or early return)"))

    def _step_refused(self, status: int, errors_before: int) -> None:
        """A Discard with ``terminateSimulation`` and nothing logged ends the run too."""
        if status == DISCARD and self.errors_logged == errors_before and self._flags[1].value:
            raise Terminated(self.name, self._flags[3].value)
        super()._step_refused(status, errors_before)

    DECODE = {"Boolean": bool}

    def _setter(self, port):
        kind = "Int64" if port.fmi_type == "Enumeration" else port.fmi_type
        return getattr(self._fmu, f"set{kind}"), f"fmi3Set{kind}"

    def _getter(self, port):
        kind = "Int64" if port.fmi_type == "Enumeration" else port.fmi_type
        return getattr(self._fmu, f"get{kind}"), f"fmi3Get{kind}"

    def _transfer_arguments(self, transfer: Transfer) -> tuple:
        return (self._fmu.component, transfer.vr, transfer.n_vr, transfer.buffer,
                transfer.size)

    def _configure(self, structural: dict) -> None:
        """Set the structural parameters in configuration mode (FMI 3.0, section 3.2)."""
        self._call("fmi3EnterConfigurationMode", self._fmu.enterConfigurationMode)
        for name, value in structural.items():
            port = self.interface.ports[name]
            self._set(name, port, convert(port, value))
        self._call("fmi3ExitConfigurationMode", self._fmu.exitConfigurationMode)


def open_instance(name: str, interface: FmuInterface) -> FmuInstance:
    """An instance of the FMU ``interface`` for its FMI version (2.0 or 3.0)."""
    versions = {"2.0": Fmi2Instance, "3.0": Fmi3Instance}
    kind = versions.get(interface.fmi_version)
    if kind is None:
        raise SimulationError(name, "loading the FMU", None,
                              detail=f"FMI version {interface.fmi_version} is not supported "
                                     f"(supported: {', '.join(versions)})")
    return kind(name, interface)
