"""Shared helpers of the FMU tests: building the FMUs and driving one instance through fmpy.

:func:`fmu_instance` instantiates an FMU with our own logger callback (so that the tests
can read what the FMU logs, with its status), yields an :class:`Instance`, and on exit
terminates and frees it and removes the folder it was extracted to.

pythonfmu 0.7.0 turns a Python exception inside an FMU into ``fmi2Fatal`` and destroys
the instance; a later ``fmi2Terminate`` then crashes the whole test process. The FMUs
must therefore never get there (see ``fmus/slave.py``): every test here ends with
terminate + free, so a regression of that kind shows up as a crash, not silently.
"""
from __future__ import annotations

import contextlib
import shutil
from ctypes import CDLL
from ctypes.util import find_library
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Iterator, List, Mapping, NamedTuple, Optional, Sequence

import fmpy
import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.fmi3 import FMU3Slave

from orchestrator.build.fmu_build import ensure_fmus

FMI2_OK, FMI2_WARNING, FMI2_DISCARD, FMI2_ERROR, FMI2_FATAL = range(5)

_LIBC = CDLL(find_library("c"))


class LogMessage(NamedTuple):
    status: int
    category: str
    message: str


def vector_names(name: str, size: int) -> List[str]:
    return [f"{name}[{i}]" for i in range(1, size + 1)]


@dataclass
class Instance:
    """One FMU instance with its model description, value references and log."""

    slave: FMU2Slave
    model_description: object
    messages: List[LogMessage] = field(default_factory=list)
    initialized: bool = False

    def __post_init__(self):
        self.variables = {v.name: v for v in self.model_description.modelVariables}

    # ---------------------------------------------------------------- values
    def _reference(self, name: str) -> int:
        return self.variables[name].valueReference

    def set(self, values: Mapping[str, float]) -> None:
        """Set Real, Integer or String variables by name (by their declared type)."""
        for name, value in values.items():
            variable = self.variables[name]
            if variable.type == "String":
                self.slave.setString([variable.valueReference], [str(value)])
            elif variable.type in ("Integer", "Int32"):
                self.slave.setInteger([variable.valueReference], [int(value)])
            else:
                self.slave.setReal([variable.valueReference], [float(value)])

    def set_vector(self, name: str, values: Sequence[float]) -> None:
        self.set(dict(zip(vector_names(name, len(values)), values)))

    def get(self, *names: str) -> List[float]:
        return list(self.slave.getReal([self._reference(name) for name in names]))

    def value(self, name: str) -> float:
        return self.get(name)[0]

    def vector(self, name: str, size: int = 3) -> np.ndarray:
        return np.array(self.get(*vector_names(name, size)))

    # ---------------------------------------------------------------- life cycle
    def enter_initialization(self, start_time: float = 0.0) -> None:
        self.slave.setupExperiment(startTime=start_time)
        self.slave.enterInitializationMode()
        self.initialized = True  # from here on fmi2Terminate is a legal call

    def exit_initialization(self) -> None:
        self.slave.exitInitializationMode()

    def initialize(self, start_time: float = 0.0) -> None:
        self.enter_initialization(start_time)
        self.exit_initialization()

    def step_size(self) -> float:
        """A step the FMU accepts: its sample time ``dT`` if it has one, else 1 ms."""
        variable = self.variables.get("dT")
        return float(variable.start) if variable is not None else 1e-3

    def step(self, current_time: float, step_size: float) -> None:
        self.slave.doStep(currentCommunicationPoint=current_time,
                          communicationStepSize=step_size)

    # ---------------------------------------------------------------- log
    def errors(self) -> List[str]:
        """Messages logged with status fmi2Error."""
        return [m.message for m in self.messages if m.status == FMI2_ERROR]

    def worst_status(self) -> int:
        return max((m.status for m in self.messages), default=FMI2_OK)

    def expect_discarded_step(self, current_time: float = 0.0, step_size: float = 0.01):
        """fmi2DoStep must return fmi2Discard (fmpy raises FMICallException, status 2)."""
        with pytest.raises(FMICallException) as caught:
            self.step(current_time, step_size)
        assert caught.value.status == FMI2_DISCARD


@contextlib.contextmanager
def _instance(path: Path, instance_name: str, unzip_directory: Optional[Path],
              instantiate) -> Iterator[Instance]:
    """Extract (unless ``unzip_directory``), ``instantiate(model_description, directory,
    instance_name, log)`` -> ``(slave, calls, keep)``, yield the :class:`Instance` of
    ``calls``; terminate, free and clean up on exit. ``keep``: the ctypes callbacks,
    which must outlive the instance."""
    model_description = fmpy.read_model_description(str(path))
    owns_directory = unzip_directory is None
    directory = fmpy.extract(str(path)) if owns_directory else unzip_directory
    messages: List[LogMessage] = []

    def log(status, category, message):
        messages.append(LogMessage(int(status), (category or b"").decode(),
                                   (message or b"").decode()))
    try:
        slave, calls, keep = instantiate(model_description, directory, instance_name, log)
        instance = Instance(calls, model_description, messages)
        instance.callbacks = keep
        try:
            yield instance
        finally:
            try:
                if instance.initialized:
                    slave.terminate()
            finally:
                slave.freeInstance()
    finally:
        if owns_directory:
            shutil.rmtree(directory, ignore_errors=True)


def _slave_arguments(model_description, directory, instance_name) -> dict:
    return dict(guid=model_description.guid, unzipDirectory=str(directory),
                modelIdentifier=model_description.coSimulation.modelIdentifier,
                instanceName=instance_name)


def _instantiate_fmi2(model_description, directory, instance_name, log):
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(
        lambda environment, name, status, category, message: log(status, category, message))
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(_LIBC.calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(_LIBC.free)
    slave = FMU2Slave(**_slave_arguments(model_description, directory, instance_name))
    slave.instantiate(callbacks=callbacks, loggingOn=True)
    return slave, slave, callbacks


class Fmi3Calls:
    """An fmpy ``FMU3Slave`` behind the FMI 2.0 calls :class:`Instance` and the fuzzing
    make (``setupExperiment`` keeps the start time for ``fmi3EnterInitializationMode``;
    reals are Float64, integers Int32)."""

    def __init__(self, slave: FMU3Slave):
        self.fmu3 = slave
        self._start = 0.0

    def setupExperiment(self, tolerance=None, startTime=0.0):
        self._start = startTime

    def enterInitializationMode(self):
        self.fmu3.enterInitializationMode(startTime=self._start)

    def exitInitializationMode(self):
        self.fmu3.exitInitializationMode()

    def doStep(self, currentCommunicationPoint, communicationStepSize,
               noSetFMUStatePriorToCurrentPoint=True):
        self.fmu3.doStep(currentCommunicationPoint, communicationStepSize,
                         noSetFMUStatePriorToCurrentPoint)

    def setReal(self, references, values):
        self.fmu3.setFloat64(references, values)

    def setInteger(self, references, values):
        self.fmu3.setInt32(references, values)

    def setString(self, references, values):
        self.fmu3.setString(references, values)

    def getReal(self, references):
        return self.fmu3.getFloat64(references)


def _instantiate_fmi3(model_description, directory, instance_name, log):
    slave = FMU3Slave(**_slave_arguments(model_description, directory, instance_name))
    slave.instantiate(loggingOn=True, logMessage=(
        lambda environment, status, category, message: log(status, category, message)))
    return slave, Fmi3Calls(slave), None


def fmu_instance(path: Path, instance_name: str = "instance",
                 unzip_directory: Optional[Path] = None):
    """Instantiate the FMI 2.0 FMU at ``path`` with a capturing logger; clean up on exit.

    With ``unzip_directory`` the instance uses an already extracted FMU (which the
    caller owns); otherwise the FMU is extracted to a fresh folder that is removed.
    """
    return _instance(path, instance_name, unzip_directory, _instantiate_fmi2)


def fmu3_instance(path: Path, instance_name: str = "instance",
                  unzip_directory: Optional[Path] = None):
    """:func:`fmu_instance` for an FMI 3.0 FMU (its slave is a :class:`Fmi3Calls`)."""
    return _instance(path, instance_name, unzip_directory, _instantiate_fmi3)


@pytest.fixture(scope="session")
def fmu_paths() -> Dict[str, Path]:
    """Every FMU of the package, (re)built from the current sources if needed."""
    return ensure_fmus()


@pytest.fixture(scope="session")
def fmu3_paths() -> Dict[str, Path]:
    """Every FMU of the package as FMI 3.0, (re)built from the current sources if needed."""
    return ensure_fmus(fmi_version=3)


@pytest.fixture(scope="session")
def surface_fmu(fmu_paths) -> Path:
    return fmu_paths["CompliantSurface"]


@pytest.fixture(scope="session")
def trajectory_fmu(fmu_paths) -> Path:
    return fmu_paths["LineTrajectory"]


@pytest.fixture
def open_fmu():
    """The context manager :func:`fmu_instance` (tests use it through this fixture)."""
    return fmu_instance


@pytest.fixture
def open_fmu3():
    """The context manager :func:`fmu3_instance`."""
    return fmu3_instance


@pytest.fixture
def refused():
    """``refused(path, values, words)``: initialising the FMU at ``path`` with the parameter
    ``values`` logs an error containing every one of ``words``, and the step discards."""
    def check(path, values, words):
        with fmu_instance(path) as instance:
            instance.set(values)
            instance.initialize()
            message = " ".join(instance.errors())
            assert all(word in message for word in words), message
            instance.expect_discarded_step()
    return check


@pytest.fixture(scope="module")
def plant_fmu(fmu_paths):
    """The ClosedChainPlant build (the closed-chain FMU tests)."""
    return fmu_paths["ClosedChainPlant"]


@pytest.fixture(scope="module")
def id_fmu(fmu_paths):
    """The SingularityRobustID build (the closed-chain FMU tests)."""
    return fmu_paths["SingularityRobustID"]
