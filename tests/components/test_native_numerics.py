"""The shared numerics of the native models against their numpy / scipy originals:
components/native/bracketed_root.c (scipy.optimize.brentq), gauss_legendre.c
(numpy's leggauss), null_vector.c (numpy's svd), symmetric_eigen.c (scipy.linalg.eigh)
and matrix_exponential.c (scipy.linalg.expm)."""
from __future__ import annotations

import ctypes
import subprocess
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
import scipy.optimize
from scipy.linalg._matfuncs_expm import pick_pade_structure

from orchestrator.build.host_loader import compiler

NATIVE = Path(__file__).resolve().parents[2] / "components" / "native"
FILES = ("bracketed_root", "gauss_legendre", "null_vector", "jacobi_svd", "symmetric_eigen",
         "matrix_exponential", "dense")
EPS = np.finfo(float).eps
pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")
ROOT_FUNCTION = ctypes.CFUNCTYPE(ctypes.c_double, ctypes.c_double, ctypes.c_void_p)


@pytest.fixture(scope="module")
def native(tmp_path_factory):
    library = tmp_path_factory.mktemp("numerics") / "numerics.so"
    subprocess.run([compiler(), "-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Wextra",
                    "-Werror", "-D_POSIX_C_SOURCE=200809L", "-o", str(library)]
                   + [str(NATIVE / f"{name}.c") for name in FILES] + ["-lm"], check=True)
    return ctypes.CDLL(str(library))


def pointer(array: np.ndarray):
    return array.ctypes.data_as(ctypes.c_void_p)


FUNCTIONS = [(lambda x: np.cos(x) - x, 0.0, 1.0), (lambda x: x ** 3 - 2.0, 0.0, 3.0),
             (lambda x: np.exp(x) - 10.0, -1.0, 5.0), (lambda x: np.tan(x - 1.0), 0.2, 1.7),
             (lambda x: (x - 0.3) ** 5, -1.0, 2.0)]


@pytest.mark.parametrize("function, a, b", FUNCTIONS)
def test_bracketed_root_takes_brentqs_steps(native, function, a, b):
    """The same iterates as scipy's brentq (every point evaluated, bit for bit)."""
    ours, theirs = [], []
    callback = ROOT_FUNCTION(lambda x, _: ours.append(x) or float(function(x)))
    root = ctypes.c_double()
    assert native.bracketed_root(callback, None, ctypes.c_double(a), ctypes.c_double(b),
                                 ctypes.c_double(1e-15), ctypes.c_double(4 * EPS), 200,
                                 ctypes.byref(root)) == 0
    expected = scipy.optimize.brentq(lambda x: theirs.append(x) or float(function(x)), a, b,
                                     xtol=1e-15, rtol=4 * EPS, maxiter=200)
    assert ours == theirs and root.value == expected


def test_bracketed_root_refuses_a_bracket_without_a_sign_change(native):
    callback = ROOT_FUNCTION(lambda x, _: x * x + 1.0)
    root = ctypes.c_double()
    assert native.bracketed_root(callback, None, ctypes.c_double(-1.0), ctypes.c_double(1.0),
                                 ctypes.c_double(1e-12), ctypes.c_double(1e-12), 50,
                                 ctypes.byref(root)) == -1


@pytest.mark.parametrize("n", [1, 2, 5, 20, 96])
def test_gauss_legendre_is_numpys_leggauss(native, n):
    """The nodes within an ulp, the weights within 16 eps of numpy's (absolute: they sum
    to 2; measured: 9 eps; numpy takes P_n' at its eigenvalue estimate of a node, before
    its Newton step, and near the ends that moves a weight by up to 1e-12 relative), and
    the rule exact for even powers up to x^20 (within 2n - 1)."""
    nodes, weights = np.zeros(n), np.zeros(n)
    native.gauss_legendre(n, pointer(nodes), pointer(weights))
    expected_nodes, expected_weights = np.polynomial.legendre.leggauss(n)
    assert np.abs(nodes - expected_nodes).max() <= 2 * EPS
    assert np.abs(weights - expected_weights).max() <= 16 * EPS
    degree = 2 * min(n - 1, 10)
    assert abs(weights @ nodes ** degree - 2.0 / (degree + 1)) <= 64 * EPS  # numpy: 26 eps


def test_null_vector_is_numpys_last_singular_vector(native):
    """Singular matrices of rank n - 1 (a random one times a projection), n = 2 .. 8: the
    direction of vt[-1] within 1e3 eps over the smallest nonzero singular value."""
    rng = np.random.default_rng(3)
    for n in range(2, 9):
        for _ in range(50):
            direction = rng.normal(size=n)
            direction /= np.linalg.norm(direction)
            a = rng.normal(size=(n, n)) @ (np.eye(n) - np.outer(direction, direction))
            v = np.zeros(n)
            assert native.null_vector(n, pointer(np.ascontiguousarray(a)), pointer(v)) == 0
            _, sigma, vt = np.linalg.svd(a)
            assert abs(np.linalg.norm(v) - 1.0) <= 16 * EPS
            assert np.linalg.norm(v * np.sign(v @ vt[-1]) - vt[-1]) <= 1e3 * EPS / sigma[-2]


def test_symmetric_eigen_is_scipys_eigh(native):
    """Random symmetric a and positive definite b, n = 1 .. 16: the eigenvalues within
    1e3 eps ||b^-1 a||, the eigenvectors b-orthonormal and the same up to sign."""
    rng = np.random.default_rng(4)
    for n in range(1, 17):
        for _ in range(20):
            a = rng.normal(size=(n, n))
            a = a + a.T
            g = rng.normal(size=(n, n))
            b = g @ g.T + n * np.eye(n)
            w, x = np.zeros(n), np.zeros((n, n))
            assert native.symmetric_eigen(n, pointer(a), pointer(b), pointer(w), pointer(x)) == 0
            expected_w, expected_x = scipy.linalg.eigh(a, b)
            scale = np.abs(expected_w).max()
            assert np.abs(w - expected_w).max() <= 1e3 * EPS * scale
            assert np.abs(x.T @ b @ x - np.eye(n)).max() <= 1e3 * EPS
            gaps = np.diff(expected_w).min() if n > 1 else scale
            signs = np.sign(np.sum(x * expected_x, axis=0))
            assert np.abs(x * signs - expected_x).max() <= 1e3 * EPS * scale / gaps


def test_symmetric_eigen_refuses_an_indefinite_b(native):
    w, x = np.zeros(2), np.zeros((2, 2))
    assert native.symmetric_eigen(2, pointer(np.eye(2)), pointer(np.diag([1.0, -1.0])),
                                  pointer(w), pointer(x)) == -1


@pytest.mark.parametrize("scale", [1e-4, 1e-2, 0.2, 1.0, 3.0, 20.0, 300.0])
def test_matrix_exponential_is_scipys_expm(native, scale):
    """Random full matrices of 1-norms from 1e-4 to 300: the same Pade degree and
    squarings as scipy's (pick_pade_structure) and the same exponential within
    1e3 eps max(1, ||A||) of its largest entry (both backward stable, rounding
    differently; the relative condition number of exp at A is at least ||A||). Measured:
    at most 440 eps ||A||."""
    rng = np.random.default_rng(int(scale * 1e4))
    for n in (2, 5, 9, 15):
        for _ in range(10):
            a = rng.normal(size=(n, n))
            a *= scale / np.abs(a).sum(axis=0).max()
            e = np.zeros((n, n))
            degree, squarings = ctypes.c_int(), ctypes.c_int()
            assert native.matrix_exponential(n, pointer(a), pointer(e), ctypes.byref(degree),
                                             ctypes.byref(squarings)) == 0
            powers = np.zeros((7, n, n))  # scipy's work space: the powers and two rows
            powers[0] = a
            assert (degree.value, squarings.value) == pick_pade_structure(powers)
            expected = scipy.linalg.expm(a)
            error = np.abs(e - expected).max() / np.abs(expected).max()
            assert error <= 1e3 * EPS * max(1.0, scale)


def test_determinant_is_numpys(native):
    """Random matrices, n = 1 .. 8: numpy's det within 64 eps cond(A) relative (the same
    sign * exp(sum log |u_ii|) of LU factors that round differently); 0 when singular."""
    native.dense_determinant.restype = ctypes.c_double
    rng = np.random.default_rng(5)
    for n in range(1, 9):
        for _ in range(50):
            a = rng.normal(size=(n, n))
            expected = np.linalg.det(a)
            ours = native.dense_determinant(n, pointer(a.copy()))
            assert abs(ours - expected) <= 64 * EPS * np.linalg.cond(a) * abs(expected)
    assert native.dense_determinant(2, pointer(np.ones((2, 2)))) == 0.0
