"""What the tests of the native builds share: reading a model description, driving an
instance, the messages it logs, callbacks of a test's own."""
from __future__ import annotations

import contextlib
from pathlib import Path

import fmpy
import numpy as np
import pytest

from orchestrator.core.binding import open_instance
from orchestrator.core.errors import SimulationError
from orchestrator.core.fmu_interface import FmuInterface


def described(path: Path) -> list:
    """Every variable of ``path`` with what its model description says of it."""
    description = fmpy.read_model_description(str(path))
    return [(v.name, v.valueReference, v.type, v.causality, v.variability, v.initial,
             v.start, v.min, v.max, v.unit, v.description)
            for v in description.modelVariables]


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
    ports = FmuInterface.read(path).ports.values()
    input_names = [p.name for p in ports if p.causality == "input"]
    output_names = [p.name for p in ports if p.causality == "output"]
    with instance_in_initialization(path, parameters) as instance:
        instance.exit_initialization_mode()
        u, y = instance.transfer(input_names), instance.transfer(output_names)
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
    names = [p.name for p in FmuInterface.read(path).ports.values() if p.causality == "input"]
    with instance_in_initialization(path, parameters) as instance:
        instance.exit_initialization_mode()
        u = instance.transfer(names)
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
    ports = FmuInterface.read(path).ports.values()
    input_names = [p.name for p in ports if p.causality == "input"]
    output_names = [p.name for p in ports if p.causality == "output"]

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
