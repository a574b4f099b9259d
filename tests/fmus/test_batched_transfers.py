"""The batched get and set of reals (``fmus/block.py``: a list of value references
looked up once, its values read and written in one call) agree with the general path,
variable by variable, and leave every check to it: a parameter in the list, a set after
terminate, FMI 3.0's ``time``, more lists than a block keeps.
"""
from __future__ import annotations

import math
import random

import pytest

from fmus.block import BATCHES_KEPT

NAME = "CompliantSurface"
INPUTS = ["x[1]", "x[2]", "x[3]", "v[1]", "v[2]", "v[3]"]
OUTPUTS = ["f[1]", "f[2]", "f[3]", "penetration", "in_contact", "power", "stored_energy"]


@pytest.fixture(params=[2, 3], ids=["fmi2", "fmi3"])
def surface(request, open_fmu, open_fmu3, fmu_paths, fmu3_paths):
    opened = open_fmu(fmu_paths[NAME]) if request.param == 2 else open_fmu3(fmu3_paths[NAME])
    with opened as instance:
        yield instance


def references(instance, names):
    return [instance.variables[name].valueReference for name in names]


def test_batched_values_are_those_of_one_variable_at_a_time(surface):
    surface.initialize()
    inputs, outputs = references(surface, INPUTS), references(surface, OUTPUTS)
    shuffled = random.Random(17).sample(outputs, len(outputs)) + outputs[:2]  # a repeat too
    h = surface.step_size()
    for k in range(5):  # the same lists again and again: the kept path
        surface.slave.setReal(inputs, [1.0 + 1e-3 * k, 0.1, -0.2, -0.05 * k, 0.0, 0.3])
        surface.step(k * h, h)
        one_by_one = {name: surface.value(name) for name in OUTPUTS}
        assert one_by_one["in_contact"] == (1.0 if k else 0.0)
        assert list(surface.slave.getReal(outputs)) == [one_by_one[n] for n in OUTPUTS]
        assert list(surface.slave.getReal(shuffled)) == [
            one_by_one[n] for n in random.Random(17).sample(OUTPUTS, len(OUTPUTS)) + OUTPUTS[:2]]
        assert list(surface.slave.getReal(inputs))[0] == 1.0 + 1e-3 * k
    assert surface.errors() == []


def test_a_parameter_in_a_batched_set_is_still_fixed(surface):
    surface.initialize()
    surface.slave.setReal(references(surface, INPUTS), [0.0] * 6)  # kept as inputs only
    surface.slave.setReal(references(surface, ["x[1]", "k"]), [1.0, 2.0])
    assert any("parameter k is fixed" in message for message in surface.errors())
    with pytest.raises(Exception):
        surface.step(0.0, surface.step_size())


def test_a_kept_batched_set_after_terminate_is_refused(surface):
    surface.initialize()
    inputs = references(surface, INPUTS)
    surface.slave.setReal(inputs, [0.0] * 6)
    surface.step(0.0, surface.step_size())
    getattr(surface.slave, "fmu3", surface.slave).terminate()
    surface.initialized = False
    surface.slave.setReal(inputs, [1.0] * 6)
    assert any("SetReal" in message or "SetFloat64" in message for message in surface.errors())
    assert any("a value can be set only before terminate" in message
               for message in surface.errors())


def test_more_lists_than_a_block_keeps(surface):
    surface.initialize()
    surface.slave.setReal(references(surface, INPUTS), [1.001, 0.0, 0.0, 0.0, 0.0, 0.0])
    outputs = references(surface, OUTPUTS)
    expected = dict(zip(outputs, surface.slave.getReal(outputs)))
    chooser = random.Random(3)
    for _ in range(BATCHES_KEPT + 20):
        chosen = [chooser.choice(outputs) for _ in range(chooser.randint(1, 9))]
        assert list(surface.slave.getReal(chosen)) == [expected[r] for r in chosen]
    assert math.isclose(expected[outputs[0]], 100.0)  # k = 1e5 N/m, 1 mm deep
    assert surface.errors() == []


def test_fmi3_time_in_a_get_list(open_fmu3, fmu3_paths):
    with open_fmu3(fmu3_paths[NAME]) as surface:
        surface.initialize()
        h = surface.step_size()
        for k in range(3):
            surface.step(k * h, h)
        chosen = references(surface, ["time"] + OUTPUTS[:2])
        values = list(surface.slave.getReal(chosen))
        assert values == [surface.value("time")] + [surface.value(n) for n in OUTPUTS[:2]]
        assert math.isclose(values[0], 3 * h)
        assert surface.errors() == []
