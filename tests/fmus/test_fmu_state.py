"""Saved FMU state (issue 16, item 4): every FMU, FMI 2.0 and 3.0, through fmpy.

For each FMU: run N steps with time-varying inputs, get the state, run M more steps
recording every real variable, set the state, rerun the same M steps: bit-identical (and
again, so a restore leaves the saved state intact); serialize the state, deserialize it
into a new instance (after instantiate and initialisation), set it, run the M steps:
bit-identical. States are freed. The capability flags are declared in the model
description, and a state that is not this FMU's is refused with a logged error, not a
crash (see ``fmus/block.py``).
"""
from __future__ import annotations

import math
import zipfile
from xml.etree import ElementTree

import numpy as np
import pytest

from orchestrator.build.fmu_build import identifiers



def open_instance(version, name, open_fmu, open_fmu3, fmu_paths, fmu3_paths):
    return open_fmu(fmu_paths[name]) if version == 2 else open_fmu3(fmu3_paths[name])


def fmpy_slave(instance):
    """The fmpy FMU2Slave or FMU3Slave behind an instance of ``conftest``."""
    return getattr(instance.slave, "fmu3", instance.slave)


def deserialize(fmu, version, data):
    if version == 2:
        return fmu.deSerializeFMUstate(data)
    return fmu.deserializeFMUState(data)

N, M = 4, 6
NAMES = identifiers()
FLAGS = {2: ("canGetAndSetFMUstate", "canSerializeFMUstate"),
         3: ("canGetAndSetFMUState", "canSerializeFMUState")}


#: The FMUs the fast subset checks (the others are marked slow).
FAST = ("CompliantSurface", "PassivityTwoPort")


def cases():
    """Every FMU in both versions."""
    for version in (2, 3):
        for name in NAMES:
            yield pytest.param(version, name, id=f"fmi{version}-{name}",
                               marks=() if name in FAST else pytest.mark.slow)


def real_inputs(instance):
    return [v for v in instance.model_description.modelVariables
            if v.causality == "input" and v.type in ("Real", "Float64")]


def reals(instance):
    return [v for v in instance.model_description.modelVariables
            if v.type in ("Real", "Float64") and v.causality != "independent"]


def run(instance, inputs, first_step, steps, h):
    """Steps ``first_step .. first_step + steps - 1`` with inputs that depend on the step
    number only (small, so every FMU accepts them); every real value after each step, as
    bytes (a bit-for-bit record)."""
    references = [v.valueReference for v in reals(instance)]
    record = []
    for k in range(first_step, first_step + steps):
        values = {v.name: 1e-3 * math.sin(0.7 * k + i) for i, v in enumerate(inputs)}
        instance.set(values)
        instance.step(k * h, h)
        record.append(np.array(instance.slave.getReal(references), dtype=float).tobytes())
    return record


@pytest.mark.parametrize("version, name", list(cases()))
def test_restore_and_deserialize_rerun_bit_identical(version, name, open_fmu, open_fmu3,
                                                     fmu_paths, fmu3_paths):
    with open_instance(version, name, open_fmu, open_fmu3, fmu_paths, fmu3_paths) as first:
        first.initialize()
        inputs, h = real_inputs(first), first.step_size()
        fmu = fmpy_slave(first)
        run(first, inputs, 0, N, h)
        state = fmu.getFMUState()
        reference = run(first, inputs, N, M, h)
        for _ in range(2):  # a state can be restored more than once
            fmu.setFMUState(state)
            assert run(first, inputs, N, M, h) == reference
        serialized = fmu.serializeFMUState(state)
        assert serialized == fmu.serializeFMUState(state)
        fmu.freeFMUState(state)
        assert first.errors() == []

    with open_instance(version, name, open_fmu, open_fmu3, fmu_paths, fmu3_paths) as second:
        second.initialize()
        fmu = fmpy_slave(second)
        restored = deserialize(fmu, version, serialized)
        fmu.setFMUState(restored)
        assert run(second, inputs, N, M, h) == reference
        fmu.freeFMUState(restored)
        assert second.errors() == []


@pytest.mark.parametrize("version", [2, 3])
def test_capabilities_declared(version, fmu_paths, fmu3_paths):
    paths = fmu_paths if version == 2 else fmu3_paths
    for name in NAMES:
        with zipfile.ZipFile(paths[name]) as archive:
            root = ElementTree.fromstring(archive.read("modelDescription.xml"))
        cs = root.find("CoSimulation")
        for flag in FLAGS[version]:
            assert cs.get(flag) == "true", (name, flag, cs.attrib)


@pytest.mark.parametrize("version", [2, 3])
def test_foreign_state_refused(version, open_fmu, open_fmu3, fmu_paths, fmu3_paths):
    """A state of another FMU, and bytes that are no state: refused with a logged error
    (the next step refused), no crash; the instance terminates and frees."""
    with open_instance(version, "SineTrajectory", open_fmu, open_fmu3, fmu_paths,
                       fmu3_paths) as sine:
        sine.initialize()
        sine_state = fmpy_slave(sine).serializeFMUState(fmpy_slave(sine).getFMUState())
    with open_instance(version, "HubPDController", open_fmu, open_fmu3, fmu_paths,
                       fmu3_paths) as hub:
        hub.initialize()
        fmu = fmpy_slave(hub)
        for data in (sine_state, b"no state at all"):
            state = deserialize(fmu, version, data)
            fmu.setFMUState(state)
            fmu.freeFMUState(state)
        logged = " ".join(hub.errors())
        assert "SetFMUstate: refused" in logged and "another FMU" in logged, logged
        assert "no serialized manipulator-cosim FMU state" in logged, logged
