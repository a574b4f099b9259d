"""components/native/dense.c against numpy.linalg: the small solves of the native models."""
from __future__ import annotations

import ctypes
import subprocess
from pathlib import Path

import numpy as np
import pytest

from orchestrator.build.host_loader import compiler

DENSE = Path(__file__).resolve().parents[2] / "components" / "native" / "dense.c"
pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")


@pytest.fixture(scope="module")
def dense(tmp_path_factory):
    library = tmp_path_factory.mktemp("dense") / "dense.so"
    subprocess.run([compiler(), "-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Wextra",
                    "-Werror", "-o", str(library), str(DENSE)], check=True)
    return ctypes.CDLL(str(library))


def pointer(array: np.ndarray):
    return array.ctypes.data_as(ctypes.c_void_p)


@pytest.mark.parametrize("n", [1, 2, 3, 6, 12, 32])
def test_solve_is_numpys_within_the_conditioning(dense, n):
    """Random systems: |x - x_numpy| / |x| <= 64 eps cond(A) (both backward stable)."""
    rng = np.random.default_rng(n)
    for _ in range(100):
        a, b = rng.normal(size=(n, n)), rng.normal(size=n)
        expected = np.linalg.solve(a, b)
        x = b.copy()
        assert dense.dense_solve(n, pointer(np.ascontiguousarray(a.copy())), pointer(x)) == 0
        bound = 64 * np.finfo(float).eps * np.linalg.cond(a)
        assert np.linalg.norm(x - expected) <= bound * np.linalg.norm(expected)


def test_pivoting_handles_a_zero_leading_entry_and_a_singular_matrix_is_refused(dense):
    a, x = np.array([[0.0, 2.0], [3.0, 1.0]]), np.array([4.0, 5.0])
    assert dense.dense_solve(2, pointer(a.copy()), pointer(x)) == 0
    assert np.allclose(x, np.linalg.solve([[0.0, 2.0], [3.0, 1.0]], [4.0, 5.0]), rtol=1e-15)
    assert dense.dense_solve(2, pointer(np.ones((2, 2))), pointer(np.ones(2))) == -1
    assert dense.dense_solve(33, pointer(np.eye(33)), pointer(np.ones(33))) == -1


def test_multiply_is_the_matrix_product(dense):
    a, x, y = np.arange(6.0).reshape(2, 3), np.array([1.0, -2.0, 0.5]), np.zeros(2)
    dense.dense_multiply(2, 3, pointer(a), pointer(x), pointer(y))
    assert y.tolist() == (a @ x).tolist()


@pytest.mark.parametrize("n", [1, 2, 5, 12])
def test_determinant_is_numpys(dense, n):
    """Random matrices: within 64 eps cond(A) of numpy.linalg.det (the same LU and the same
    sign * exp(sum log |u_ii|)); a singular matrix has det 0."""
    dense.dense_determinant.restype = ctypes.c_double
    rng = np.random.default_rng(n)
    for _ in range(100):
        a = rng.normal(size=(n, n))
        got = dense.dense_determinant(n, pointer(np.ascontiguousarray(a.copy())))
        expected = np.linalg.det(a)
        assert abs(got - expected) <= 64 * np.finfo(float).eps * np.linalg.cond(a) * abs(expected)
    assert dense.dense_determinant(2, pointer(np.ones((2, 2)))) == 0.0
    assert dense.dense_determinant(2, pointer(np.array([[0.0, 2.0], [3.0, 1.0]]))) == \
        pytest.approx(-6.0, rel=1e-15)
