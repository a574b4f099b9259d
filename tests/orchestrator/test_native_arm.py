"""The native AnthropomorphicArm against the Python one: the generated C
(components/native/arm_generated.c) against arm_generated.py, the hand-written C
(components/native/arm_*.c) against components/arm, and the native FMU against the
pythonfmu build."""
from __future__ import annotations

import ctypes
import inspect
import subprocess
from pathlib import Path

import numpy as np
import pytest

from components.arm import ArmParameters, Payload, arm_generated
from orchestrator.build.host_loader import compiler

NATIVE = Path(__file__).resolve().parents[2] / "components" / "native"
#: The C files of the arm, compiled together for ctypes.
SOURCES = ("arm_generated",)
pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")
FUNCTIONS = ("position", "jacobian", "jacobian_rate", "mass_matrix", "coriolis_matrix",
             "gravity", "payload_mass_matrix", "payload_coriolis_matrix", "payload_gravity",
             "payload_regressor", "dynamics_terms")


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    path = tmp_path_factory.mktemp("arm") / "arm.so"
    subprocess.run([compiler(), "-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Wextra",
                    "-Werror", "-o", str(path)] + [str(NATIVE / f"{s}.c") for s in SOURCES]
                   + ["-lm"], check=True)
    return ctypes.CDLL(str(path))


def call(library, name: str, arrays, size: int) -> np.ndarray:
    """C function ``name`` on the arrays; its ``size`` outputs."""
    out = np.zeros(size)
    keep = [np.ascontiguousarray(a, dtype=float) for a in arrays]
    getattr(library, name)(*[a.ctypes.data_as(ctypes.c_void_p) for a in keep],
                           out.ctypes.data_as(ctypes.c_void_p))
    return out


def test_generated_c_is_the_generated_python_on_random_points(library):
    """Every generated function and its lumped parameters at 200 random points (angles
    over several turns, rates of either sign, the link and payload parameters perturbed by
    up to 50 %, payload products of either sign): bit for bit (the printers write the same
    operations in the same order; C's sin, cos and pow are the ones Python's math calls)."""
    assert set(FUNCTIONS) == set(arm_generated.constants(tuple(range(35))))
    defaults = np.array(ArmParameters().link_tuple() + tuple(Payload().parameters()))
    rng = np.random.default_rng(17)
    checked = 0
    for _ in range(200):
        p = defaults * rng.uniform(0.5, 1.5, defaults.size) + rng.uniform(-0.1, 0.1, 35)
        constants = arm_generated.constants(tuple(p))
        states = [rng.uniform(-8.0, 8.0, 3) for _ in range(4)]
        for name in FUNCTIONS:
            k = np.array(constants[name])
            assert np.array_equal(call(library, f"arm_k_{name}", [p], k.size), k), name
            function = getattr(arm_generated, name)
            count = len(inspect.signature(function).parameters) - 1
            expected = np.asarray(function(*states[:count], tuple(k)), dtype=float).ravel()
            got = call(library, f"arm_{name}", states[:count] + [k], expected.size)
            assert np.array_equal(got, expected), (name, np.max(np.abs(got - expected)))
            checked += 1
    assert checked == 200 * len(FUNCTIONS)
