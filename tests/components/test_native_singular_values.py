"""components/native/singular_values.c against numpy.linalg.svd and numpy.linalg.cond."""
from __future__ import annotations

import ctypes
import subprocess
from pathlib import Path

import numpy as np
import pytest

from orchestrator.build.host_loader import compiler

NATIVE = Path(__file__).resolve().parents[2] / "components" / "native"
SOURCES = [NATIVE / "singular_values.c", NATIVE / "jacobi_svd.c"]
EPS = np.finfo(float).eps
pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    path = tmp_path_factory.mktemp("singular_values") / "singular_values.so"
    subprocess.run([compiler(), "-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Wextra",
                    "-Werror", "-o", str(path), *map(str, SOURCES), "-lm"], check=True)
    lib = ctypes.CDLL(str(path))
    lib.singular_values.argtypes = [ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p]
    lib.condition_number.argtypes = [ctypes.c_int, ctypes.c_void_p]
    lib.condition_number.restype = ctypes.c_double
    return lib


def pointer(array: np.ndarray):
    return array.ctypes.data_as(ctypes.c_void_p)


@pytest.mark.parametrize("n", [1, 2, 3, 5, 8])
def test_singular_values_are_numpys_within_eps_of_the_largest(library, n):
    """Both backward stable: each value within a few eps sigma_max, largest first."""
    rng = np.random.default_rng(n)
    for _ in range(100):
        a = np.ascontiguousarray(rng.normal(size=(n, n)))
        sigma = np.zeros(n)
        assert library.singular_values(n, pointer(a), pointer(sigma)) == 0
        expected = np.linalg.svd(a, compute_uv=False)
        assert np.all(np.abs(sigma - expected) <= 16 * n * EPS * expected[0])
    assert library.singular_values(9, pointer(np.eye(9)), pointer(np.zeros(9))) == -1


def test_the_condition_number_is_numpys(library):
    """numpy.linalg.cond within 64 eps cond^2 (sigma_min within eps sigma_max); a singular
    matrix inf, a NaN entry or a size out of range NaN."""
    rng = np.random.default_rng(3)
    for scale in (1.0, 1e-3, 1e-6, 1e-9):
        for _ in range(50):
            a = rng.normal(size=(3, 3))
            a[2] = a[0] + scale * rng.normal(size=3)  # cond about 1 / scale
            expected = np.linalg.cond(a)
            ours = library.condition_number(3, pointer(np.ascontiguousarray(a)))
            assert abs(ours - expected) <= 64 * EPS * expected ** 2
    for singular in (np.zeros((3, 3)), np.ones((3, 3)), np.diag([1.0, 2.0, 0.0])):
        assert library.condition_number(3, pointer(singular)) == np.inf
    assert np.isnan(library.condition_number(3, pointer(np.full((3, 3), np.nan))))
    assert np.isnan(library.condition_number(9, pointer(np.eye(9))))
