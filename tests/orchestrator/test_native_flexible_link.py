"""The native FlexibleLinkPlant (issue 17): components/native/flexible_link.c, the C twin
of components/flexible_link, against the Python model (the modes, the matrices, the
exact discretisation)."""
from __future__ import annotations

import ctypes
import dataclasses
import subprocess
from pathlib import Path

import numpy as np
import pytest

from components.flexible_link import FlexibleLink, FlexibleLinkParameters
from orchestrator.build.host_loader import compiler

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")
NATIVE_DIR = Path(__file__).resolve().parents[2] / "components" / "native"
MAX_MODES, MAX_STATES, OUTPUTS = 6, 14, 5
FIELDS = ("EI", "rhoA", "L", "Me", "Je", "Ih", "zeta", "hub_damping")
D = ctypes.c_double


class Parameters(ctypes.Structure):
    """FlexibleLinkParameters of flexible_link.h."""
    _fields_ = [(name, D) for name in FIELDS] + [("modes", ctypes.c_int)]


class Link(ctypes.Structure):
    """FlexibleLink of flexible_link.h (the layout of the C struct)."""
    _fields_ = [("parameters", Parameters), ("coordinates", ctypes.c_int),
                ("states", ctypes.c_int), ("eigenvalues", D * MAX_MODES),
                ("coefficients", D * (MAX_MODES * 4)), ("mass", D * (MAX_MODES + 1) ** 2),
                ("stiffness", D * (MAX_MODES + 1) ** 2), ("damping", D * (MAX_MODES + 1) ** 2),
                ("a", D * MAX_STATES ** 2), ("b", D * MAX_STATES),
                ("c", D * (OUTPUTS * MAX_STATES)), ("step", D), ("ad", D * MAX_STATES ** 2),
                ("bd", D * MAX_STATES)]

    def matrix(self, name, rows, columns=None):
        return np.array(getattr(self, name)[:rows * (columns or 1)]).reshape(
            (rows, columns) if columns else (rows,))


@pytest.fixture(scope="module")
def native_link(tmp_path_factory):
    """The model files of the FMU as one library (ctypes)."""
    library = tmp_path_factory.mktemp("flexible_link") / "flexible_link.so"
    models = ["flexible_link", "dense", "bracketed_root", "gauss_legendre", "null_vector",
              "symmetric_eigen", "matrix_exponential"]
    subprocess.run([compiler(), "-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Wextra",
                    "-Werror", "-D_POSIX_C_SOURCE=200809L", "-o", str(library)]
                   + [str(NATIVE_DIR / f"{name}.c") for name in models] + ["-lm"], check=True)
    return ctypes.CDLL(str(library))


def both(native_link, **changes):
    """The Python FlexibleLink and the C one of the same parameters."""
    p = dataclasses.replace(FlexibleLinkParameters(), **changes)
    link = Link()
    parameters = Parameters(*[getattr(p, name) for name in FIELDS], p.modes)
    assert native_link.flexible_link_make(ctypes.byref(link), ctypes.byref(parameters)) == 0
    return FlexibleLink(p), link


def relative(ours, theirs):
    """The largest difference relative to the largest entry."""
    return np.abs(np.asarray(ours) - theirs).max() / np.abs(theirs).max()


#: Table 1 (Je as printed), the plausible Je, the most modes with damping and hub
#: friction, and a bare beam with one mode.
CASES = [{}, {"Je": 0.0027}, {"modes": 6, "zeta": 0.05, "hub_damping": 0.1},
         {"modes": 1, "Me": 0.0, "Je": 0.0}, {"modes": 4, "EI": 3.0, "L": 0.6, "Ih": 0.2}]


@pytest.mark.parametrize("changes", CASES)
def test_the_modes_are_the_pythons(native_link, changes):
    """The eigenvalues of the frequency equation within 2 ulps (Brent's method on the
    same grid bracket, with determinants that differ in the last bits), the normalised
    mode-shape coefficients within 1e-14 of each mode's largest."""
    python, link = both(native_link, **changes)
    n = python.parameters.modes
    assert np.abs(link.matrix("eigenvalues", n) / python.modes.eigenvalues - 1).max() <= 4.5e-16
    coefficients, expected = link.matrix("coefficients", n, 4), python.modes.coefficients
    scale = np.abs(expected).max(axis=1, keepdims=True)
    assert np.abs((coefficients - expected) / scale).max() <= 1e-14


@pytest.mark.parametrize("changes", CASES)
def test_the_matrices_are_the_pythons(native_link, changes):
    """M, K, C of (9), (11) and the state space (12), each within 1e-13 of its largest
    entry (measured: at most 4e-14, in A where M^-1 K amplifies the quadrature's
    rounding)."""
    python, link = both(native_link, **changes)
    N, S = python.n_coordinates, python.n_states
    A, B, C, _ = python.state_space()
    for ours, theirs in [(link.matrix("mass", N, N), python.mass_matrix),
                         (link.matrix("stiffness", N, N), python.stiffness_matrix),
                         (link.matrix("a", S, S), A), (link.matrix("b", S), B[:, 0]),
                         (link.matrix("c", OUTPUTS, S), C)]:
        assert relative(ours, theirs) <= 1e-13
    damping = link.matrix("damping", N, N)
    assert relative(damping, python.damping_matrix) <= 1e-13
    assert damping[0, 0] == python.parameters.hub_damping and not damping[0, 1:].any()


@pytest.mark.parametrize("changes", CASES)
@pytest.mark.parametrize("h", [1e-4, 1e-3, 2e-2])
def test_the_exact_discretisation_is_the_pythons(native_link, changes, h):
    """matrix_exponential.c on the Python's own [[A, B], [0, 0]] h: scipy.linalg.expm's
    result within 2e-14 of its largest entry (measured: at most 9e-15, with the same Pade
    degree and squarings). The C model's A_d, B_d within 1e-12 (measured: at most
    2.6e-13): the differences of A (4e-14, the quadrature and the mode shapes rounded
    differently, amplified by M^-1 K) carried through the exponential, whose condition
    grows with ||A h|| (up to 3.5e4 here, the 6th mode at h = 20 ms)."""
    python, link = both(native_link, **changes)
    S = python.n_states
    A, B, _, _ = python.state_space()
    augmented = np.zeros((S + 1, S + 1))
    augmented[:S, :S], augmented[:S, S] = A * h, B[:, 0] * h
    exponential = np.zeros_like(augmented)
    assert native_link.matrix_exponential(S + 1, augmented.ctypes.data_as(ctypes.c_void_p),
                                          exponential.ctypes.data_as(ctypes.c_void_p),
                                          None, None) == 0
    Ad, Bd = python.discretize(h)
    assert relative(exponential[:S, :S], Ad) <= 2e-14
    assert relative(exponential[:S, S], Bd) <= 2e-14
    assert native_link.flexible_link_discretize(ctypes.byref(link), D(h)) == 0
    assert relative(link.matrix("ad", S, S), Ad) <= 1e-12
    assert relative(link.matrix("bd", S), Bd) <= 1e-12
