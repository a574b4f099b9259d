"""The native twin of the closed-chain models (issue 17): the C the derive scripts emit
(components/native/two_rpr_generated.c, five_bar_generated.c) against the numpy code
they emit from the same sympy expressions."""
from __future__ import annotations

import ctypes
import inspect
import subprocess
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from components.closed_chain import five_bar_generated, two_rpr_generated
from components.closed_chain.five_bar import FiveBarParameters
from components.closed_chain.two_rpr import TwoRPRParameters
from orchestrator.build.host_loader import compiler

NATIVE = Path(__file__).resolve().parents[2] / "components" / "native"
#: The C files of the closed-chain models, compiled together for ctypes.
SOURCES = ("two_rpr_generated", "five_bar_generated")
FUNCTIONS = ("task", "closure", "jacobian", "jacobian_rate", "jacobian_second_rate",
             "mass_matrix", "mass_matrix_rate", "bias", "bias_rate")
pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    path = tmp_path_factory.mktemp("closed_chain") / "closed_chain.so"
    subprocess.run([compiler(), "-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Wextra",
                    "-Werror", "-o", str(path)] + [str(NATIVE / f"{s}.c") for s in SOURCES]
                   + ["-lm"], check=True)
    return ctypes.CDLL(str(path))


def pointer(array: np.ndarray):
    return np.ascontiguousarray(array, dtype=float).ctypes.data_as(ctypes.c_void_p)


def call(library, name: str, arrays, size: int) -> np.ndarray:
    """C function ``name`` on the arrays; its ``size`` outputs."""
    out = np.zeros(size)
    keep = [np.ascontiguousarray(a, dtype=float) for a in arrays]
    getattr(library, name)(*[a.ctypes.data_as(ctypes.c_void_p) for a in keep],
                           out.ctypes.data_as(ctypes.c_void_p))
    return out


MODELS = {  # prefix: (generated module, parameters in the generated order, joints)
    "two_rpr": (two_rpr_generated,
                lambda p: [getattr(p, n) for n in two_rpr_generated.PARAMETERS],
                TwoRPRParameters(), 5),
    "five_bar": (five_bar_generated, lambda p: list(p.as_tuple()), FiveBarParameters(), 4),
}


@pytest.mark.parametrize("prefix", MODELS)
def test_generated_c_is_the_generated_python_on_random_points(library, prefix):
    """Every generated function at 200 random states (angles over several turns, lengths
    and rates of either sign, parameters perturbed by up to 50 %): the C and the numpy code
    agree within 1e-12 of the entry's magnitude (at least 1); measured: bit for bit, as
    the printers write the same operations in the same order."""
    module, values, defaults, joints = MODELS[prefix]
    rng = np.random.default_rng(17)
    worst = 0.0
    for _ in range(200):
        p = np.array(values(defaults)) * rng.uniform(0.5, 1.5, len(values(defaults)))
        python_p = (SimpleNamespace(**dict(zip(module.PARAMETERS, p)))
                    if prefix == "two_rpr" else tuple(p))
        states = [rng.uniform(-4.0, 4.0, joints) for _ in range(3)]
        for name in FUNCTIONS:
            function = getattr(module, name)
            count = len(inspect.signature(function).parameters) - 1
            expected = np.asarray(function(*states[:count], python_p), dtype=float).ravel()
            got = call(library, f"{prefix}_{name}", states[:count] + [p], expected.size)
            scale = np.maximum(1.0, np.abs(expected))
            worst = max(worst, float(np.max(np.abs(got - expected) / scale)))
    assert worst <= 1e-12, worst
