"""What the tests of the native builds share: reading a model description, driving an
instance, the messages it logs, callbacks of a test's own, raw FMI 2.0 instances and
their saved states; for the C models themselves, compiling them for ctypes, calling them
on arrays, and Python's ``repr`` for their error messages."""
from __future__ import annotations

import contextlib
import ctypes
import subprocess
from pathlib import Path
from typing import Dict, List, NamedTuple, Optional, Sequence

import fmpy
import numpy as np
import pytest

from orchestrator.build.host_loader import compiler
from orchestrator.core.binding import open_instance
from orchestrator.core.errors import SimulationError
from orchestrator.core.fmu_interface import FmuInterface


def described(path: Path) -> list:
    """Every variable of ``path`` with what its model description says of it."""
    description = fmpy.read_model_description(str(path))
    return [(v.name, v.valueReference, v.type, v.causality, v.variability, v.initial,
             v.start, v.min, v.max, v.unit, v.description)
            for v in description.modelVariables]


def ports(path: Path, causality: str) -> List[str]:
    """The names of the variables of ``causality`` of ``path``, in the model description's
    order."""
    return [p.name for p in FmuInterface.read(path).ports.values() if p.causality == causality]


@contextlib.contextmanager
def instance_in_initialization(path: Path, parameters: dict):
    """An instance of ``path`` with the ``parameters`` set as given (no range check on
    the host's side), in initialisation mode."""
    interface = FmuInterface.read(path)
    instance = open_instance("instance", interface)
    try:
        instance.instantiate(0.0, None)
        reals = {n: v for n, v in parameters.items() if interface.ports[n].type == "Real"}
        if reals:
            p = instance.transfer(list(reals))
            p.values[:] = list(reals.values())
            instance.set_reals(p)
        for name in [n for n in parameters if n not in reals]:  # a String: a choice
            instance._set(name, interface.ports[name], parameters[name])
        instance.enter_initialization_mode()
        yield instance
    finally:
        instance.close()


def drive(path: Path, parameters: dict, inputs: np.ndarray, step: float = 1e-3) -> np.ndarray:
    """Every output after each step of ``step`` seconds, the inputs (in the order of the
    model description) set row by row before each."""
    with instance_in_initialization(path, parameters) as instance:
        instance.exit_initialization_mode()
        u, y = instance.transfer(ports(path, "input")), instance.transfer(ports(path, "output"))
        rows = []
        for k, row in enumerate(inputs):
            u.values[:] = row
            instance.set_reals(u)
            instance.do_step(k * step, step)
            rows.append(instance.get_reals(y).copy())
        return np.array(rows)


def logged_errors(path: Path, values: dict) -> list:
    """What the FMU logs with status Error when initialised with the parameter ``values``."""
    with instance_in_initialization(path, values) as instance:
        with pytest.raises(SimulationError):  # logged (Python) or also returned (native)
            instance.exit_initialization_mode()
        return [text for status, _, text in instance.messages if status >= 3]


def step_errors(path: Path, parameters: dict, inputs: np.ndarray, h: float = 1e-3) -> list:
    """What the FMU logs with status Error in a run of ``inputs`` (in the order of the
    model description's inputs, row by row) that fails."""
    with instance_in_initialization(path, parameters) as instance:
        instance.exit_initialization_mode()
        u = instance.transfer(ports(path, "input"))
        with pytest.raises(SimulationError):
            for k, row in enumerate(inputs):
                u.values[:] = row
                instance.set_reals(u)
                instance.do_step(k * h, h)
        return [text for status, _, text in instance.messages if status >= 3]


def own_callbacks(messages: list):
    """FMI 2.0 callbacks of the test's own, logging into ``messages``: fmpy's default ones
    log through its logging proxy, which an earlier ``simulate_fmu(logger=...)`` of the
    process may have left pointing at a Python function since freed."""
    from fmpy.fmi2 import (calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                           fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, free)
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(
        lambda environment, name, status, category, message: messages.append(message.decode()))
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    return callbacks


def restored_runs(path: Path, parameters: dict, inputs: np.ndarray, step: float,
                  saved_at: int) -> list:
    """The outputs of the steps from ``saved_at`` on of a run of ``inputs`` (as
    :func:`drive`): straight on, again after restoring the FMU state saved before them,
    and in a second instance from that state serialized: three arrays."""
    input_names, output_names = ports(path, "input"), ports(path, "output")

    def run_on(instance, start):
        u, y = instance.transfer(input_names), instance.transfer(output_names)
        rows = []
        for k in range(start, len(inputs)):
            u.values[:] = inputs[k]
            instance.set_reals(u)
            instance.do_step(k * step, step)
            rows.append(instance.get_reals(y).copy())
        return np.array(rows)

    with instance_in_initialization(path, parameters) as instance:
        instance.exit_initialization_mode()
        runs = []
        for k in range(saved_at):  # the steps before the save
            u = instance.transfer(input_names)
            u.values[:] = inputs[k]
            instance.set_reals(u)
            instance.do_step(k * step, step)
        state = instance._fmu.getFMUstate()
        runs.append(run_on(instance, saved_at))
        instance._fmu.setFMUstate(state)
        runs.append(run_on(instance, saved_at))
        serialized = instance._fmu.serializeFMUstate(state)
        instance._fmu.freeFMUstate(state)
    with instance_in_initialization(path, parameters) as other:
        restored = other._fmu.deSerializeFMUstate(serialized)
        other._fmu.setFMUstate(restored)
        runs.append(run_on(other, saved_at))
        other._fmu.freeFMUstate(restored)
    return runs


def fmi2_slave(path: Path, folder: Path, messages: list, name: str = "instance",
               guid: Optional[str] = None):
    """A raw fmpy ``FMU2Slave`` of the FMI 2.0 FMU ``path``, extracted into ``folder``
    (once), instantiated as ``name`` with ``guid`` (default its own) and logging into
    ``messages`` (:func:`own_callbacks`); the caller frees it."""
    from fmpy.fmi2 import FMU2Slave

    description = fmpy.read_model_description(str(path))
    if not (Path(folder) / "modelDescription.xml").is_file():
        fmpy.extract(str(path), str(folder))
    fmu = FMU2Slave(guid=guid or description.guid, unzipDirectory=str(folder),
                    instanceName=name,
                    modelIdentifier=description.coSimulation.modelIdentifier)
    fmu.callbacks = own_callbacks(messages)  # kept alive with the slave
    fmu.instantiate(callbacks=fmu.callbacks, loggingOn=True)
    return fmu


def value_references(path: Path) -> Dict[str, int]:
    """The value reference of every variable of ``path``, by name."""
    return {v.name: v.valueReference
            for v in fmpy.read_model_description(str(path)).modelVariables}


def fmi2_in_initialization(path: Path, folder: Path, messages: list, name: str = "instance"):
    """:func:`fmi2_slave`, its experiment set up at t = 0, in initialisation mode; and the
    value references of ``path`` by name."""
    fmu = fmi2_slave(path, folder, messages, name)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    return fmu, value_references(path)


def set_by_type(fmu, path: Path, values: Dict[str, object]) -> None:
    """Set the variables ``values`` of the raw FMI 2.0 slave ``fmu`` of ``path`` by name,
    each by its declared type (Real, Integer, String)."""
    variables = {v.name: v for v in fmpy.read_model_description(str(path)).modelVariables}
    for name, value in values.items():
        variable = variables[name]
        if variable.type == "String":
            fmu.setString([variable.valueReference], [str(value)])
        elif variable.type == "Integer":
            fmu.setInteger([variable.valueReference], [int(value)])
        else:
            fmu.setReal([variable.valueReference], [float(value)])


class SavedStateRuns(NamedTuple):
    """:func:`saved_state_runs`: output rows, lists of lists as fmpy reads them."""

    before: list    #: the steps before the save
    straight: list  #: the steps after it, straight on
    restored: list  #: the same steps again after restoring the state
    other: list     #: the same steps in a second instance from the state serialized
    errors: list    #: every message the two instances logged
    texts: dict     #: the String variables of the second instance after its run


def saved_state_runs(path: Path, folder: Path, inputs: Dict[str, Sequence[float]],
                     outputs: Sequence[str], step: float, saved_at: int,
                     parameters: Optional[dict] = None) -> SavedStateRuns:
    """A run of the FMI 2.0 FMU ``path`` by raw FMI calls (extracted into ``folder``),
    ``parameters`` set by their types in initialisation mode, the real ``inputs`` (name ->
    one value a step) set before each step of ``step`` seconds and the ``outputs`` read
    after it, its FMU state saved before step ``saved_at``: the rows before and after the
    save, again after restoring the state, and in a second instance that is only
    instantiated (neither initialised nor given the parameters: the state carries them,
    the time and the life-cycle mode) from the state serialized and deserialized."""
    variables = {v.name: v for v in fmpy.read_model_description(str(path)).modelVariables}
    setting = [variables[name].valueReference for name in inputs]
    columns = [np.asarray(values, dtype=float) for values in inputs.values()]
    reading = [variables[name].valueReference for name in outputs]
    steps = len(columns[0])
    errors: list = []

    def run_on(fmu, start, stop):
        rows = []
        for k in range(start, stop):
            fmu.setReal(setting, [float(column[k]) for column in columns])
            fmu.doStep(k * step, step)
            rows.append(fmu.getReal(reading))
        return rows

    fmu, _ = fmi2_in_initialization(path, folder, errors, "s")
    set_by_type(fmu, path, parameters or {})
    fmu.exitInitializationMode()
    before = run_on(fmu, 0, saved_at)
    state = fmu.getFMUstate()
    straight = run_on(fmu, saved_at, steps)
    fmu.setFMUstate(state)
    restored = run_on(fmu, saved_at, steps)
    serialized = fmu.serializeFMUstate(state)
    fmu.freeFMUstate(state)
    fmu.terminate()
    fmu.freeInstance()
    other = fmi2_slave(path, folder, errors, "s")
    state = other.deSerializeFMUstate(serialized)
    other.setFMUstate(state)
    again = run_on(other, saved_at, steps)
    texts = {name: other.getString([v.valueReference])[0].decode()
             for name, v in variables.items() if v.type == "String"}
    other.freeFMUstate(state)
    other.terminate()
    other.freeInstance()
    return SavedStateRuns(before, straight, restored, again, errors, texts)


#: The C models' callback for Python's ``repr`` of a float (block_repr's, for messages).
REPR = ctypes.CFUNCTYPE(None, ctypes.c_double, ctypes.c_void_p, ctypes.c_size_t)


@REPR
def python_repr(value, out, size):
    """Python's repr, as the FMU's block_repr writes it."""
    text = repr(value).encode()[:size - 1] + b"\0"
    ctypes.memmove(out, text, len(text))


def c_library(path: Path, sources: Sequence[Path]) -> ctypes.CDLL:
    """The C ``sources`` compiled as the native build compiles them (C99, every warning an
    error) into the shared library ``path``, loaded for ctypes."""
    subprocess.run([str(compiler()), "-shared", "-fPIC", "-O2", "-std=c99", "-Wall",
                    "-Wextra", "-Werror", "-D_POSIX_C_SOURCE=200809L", "-o", str(path),
                    *map(str, sources), "-lm"], check=True)
    return ctypes.CDLL(str(path))


def call(library, name: str, arrays, size: int) -> np.ndarray:
    """C function ``name`` of ``library`` on the ``arrays`` (as doubles); its ``size``
    outputs."""
    out = np.zeros(size)
    keep = [np.ascontiguousarray(a, dtype=float) for a in arrays]
    getattr(library, name)(*[a.ctypes.data_as(ctypes.c_void_p) for a in keep],
                           out.ctypes.data_as(ctypes.c_void_p))
    return out
