"""components/native/arm_generated.c, the C the arm's derive script emits, against the
numpy code it emits from the same lumped sympy expressions (issue 17, item 2)."""
from __future__ import annotations

import ctypes
import inspect
import subprocess
from pathlib import Path

import numpy as np
import pytest

from components.arm import arm_generated
from orchestrator.build.host_loader import compiler

SOURCE = Path(__file__).resolve().parents[2] / "components" / "native" / "arm_generated.c"
pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    path = tmp_path_factory.mktemp("arm") / "arm.so"
    subprocess.run([compiler(), "-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Wextra",
                    "-Werror", "-o", str(path), str(SOURCE), "-lm"], check=True)
    return ctypes.CDLL(str(path))


def call(library, name: str, arrays, size: int) -> np.ndarray:
    out = np.zeros(size)
    keep = [np.ascontiguousarray(a, dtype=float) for a in arrays]
    getattr(library, name)(*[a.ctypes.data_as(ctypes.c_void_p) for a in keep],
                           out.ctypes.data_as(ctypes.c_void_p))
    return out


def test_generated_c_is_the_generated_python_on_random_points(library):
    """The lumped constants of every function from random parameters, and every function
    at 200 random states: the C and the numpy code agree within 1e-12 of the entry's
    magnitude (at least 1). Measured: 5e-16, in the payload's Coriolis matrix and
    regressor (``2 k3 qd2 c23^2 - k3 qd2`` cancels): the compiler evaluates ``pow(c23, 2)``
    as ``c23*c23`` (correctly rounded), where Python's ``c23**2`` calls libm's pow, which
    can be an ulp off; every other entry bit for bit."""
    rng = np.random.default_rng(17)
    functions = [name for name in arm_generated.constants(
        tuple(np.ones(len(arm_generated.PARAMETERS))))]
    worst, checked = 0.0, 0
    for _ in range(200):
        p = rng.uniform(-2.0, 2.0, len(arm_generated.PARAMETERS))
        constants = arm_generated.constants(tuple(p))
        states = [rng.uniform(-4.0, 4.0, 3) for _ in range(4)]
        for name in functions:
            k = np.array(constants[name], dtype=float)
            if k.size:
                got_k = call(library, f"arm_k_{name}", [p], k.size)
                worst = max(worst, float(np.max(np.abs(got_k - k) / np.maximum(1.0, np.abs(k)))))
            function = getattr(arm_generated, name)
            count = len(inspect.signature(function).parameters) - 1
            expected = np.asarray(function(*states[:count], tuple(k)), dtype=float).ravel()
            got = call(library, f"arm_{name}", states[:count] + [k], expected.size)
            worst = max(worst, float(np.max(np.abs(got - expected)
                                            / np.maximum(1.0, np.abs(expected)))))
            checked += 1
    assert checked == 200 * len(functions) and len(functions) == 11
    assert worst <= 1e-12, worst
