"""FMI call semantics of every FMU (issue 16, item 2): a step advances from the inputs set
last, and a get changes no state.

Two instances of one FMU are driven with the same inputs. The plain host sets the inputs,
steps and reads the outputs (fmpy's master, a Jacobi master). The busy host reads every
output after each set, once or twice, and before the real inputs sets others and reads
the outputs at those (ecos's refresh, a Gauss-Seidel master, a loop solver trying
values). Both must give the same outputs after every step, bit for bit: formerly the
PO/PC two-port and the force controller committed the sample of the last get (the
cross-check had to emulate each tool's call order), and the inverse dynamics took its
Newton guess from the last get.
"""
from __future__ import annotations

import math

import pytest

from orchestrator.build.fmu_build import identifiers

#: The FMUs whose step commits a sample evaluated from the inputs (fmus.block
#: ``commits_sample``) or keeps what an evaluation found (the inverse dynamics' Newton
#: guess, ``stepped``): in the fast subset, the others are slow.
COMMITTING = ("PassivityTwoPort", "PassivityForceController", "SingularityRobustID")
EVERY_FMU = [name if name in COMMITTING else pytest.param(name, marks=pytest.mark.slow)
             for name in identifiers()]
STEPS = 25


def real_variables(instance, causality: str):
    return [v for v in instance.model_description.modelVariables
            if v.causality == causality and v.type in ("Real", "Float64")]


def inputs_at(inputs, k: int, sign: float = 1.0) -> dict:
    """Inputs near their start values, varying with the step ``k`` (``sign`` -2 gives
    other values of the same size, for the busy host's decoy set)."""
    return {v.name: float(v.start) + sign * 1e-3 * max(1.0, abs(float(v.start)))
            * math.sin(0.7 * k + i) for i, v in enumerate(inputs)}


def run(instance, busy: bool) -> list:
    """The outputs after each of :data:`STEPS` steps."""
    inputs = real_variables(instance, "input")
    outputs = [v.name for v in real_variables(instance, "output")]
    instance.initialize()
    h, rows = instance.step_size(), []
    for k in range(STEPS):
        if busy:
            instance.set(inputs_at(inputs, k, sign=-2.0))  # a decoy, read and replaced
            instance.get(*outputs)
        instance.set(inputs_at(inputs, k))
        if busy:
            for _ in range(1 + k % 2):
                instance.get(*outputs)
        instance.step(k * h, h)
        rows.append(instance.get(*outputs))
    assert instance.errors() == []
    return rows


def assert_same_results(open_instance, path):
    with open_instance(path) as plain:
        expected = run(plain, busy=False)
    with open_instance(path) as busy:
        assert run(busy, busy=True) == expected  # bit for bit


@pytest.mark.parametrize("name", EVERY_FMU)
def test_gets_between_set_and_step_change_nothing(name, open_fmu, fmu_paths):
    assert_same_results(open_fmu, fmu_paths[name])


@pytest.mark.slow
@pytest.mark.parametrize("name", COMMITTING)
def test_gets_between_set_and_step_change_nothing_fmi3(name, open_fmu3, fmu3_paths):
    assert_same_results(open_fmu3, fmu3_paths[name])


def test_the_step_commits_the_sample_of_the_inputs_set_last(open_fmu, fmu_paths):
    """The two-port's sample at t_0 is that of the inputs set last, whether read or not:
    with the decoy read and the real inputs unread, the step must not commit the decoy."""
    path = fmu_paths["PassivityTwoPort"]
    decoy = {"v_left": 1.0, "v_right": -1.0, "f_left_in": 2.0, "f_right_in": 2.0}
    real = {"v_left": 0.5, "v_right": 0.5, "f_left_in": 1.0, "f_right_in": 1.0}
    results = []
    for values in ([decoy, real], [real]):
        with open_fmu(path) as instance:
            instance.initialize()
            for setting in values:
                instance.set(setting)
                if setting is decoy:
                    instance.get("E_observed")
            instance.step(0.0, 1e-3)
            results.append(instance.get("E_observed", "dissipated_left", "dissipated_right"))
    assert results[0] == results[1]
