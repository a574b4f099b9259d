"""Euler-Bernoulli boundary-value problems of the link, and the assumed (cantilever) modes.

Free vibration ``w(x, t) = phi(x) cos(omega t)`` of the uniform beam obeys
``EI phi'''' = rhoA omega^2 phi``.  In the dimensionless coordinate ``xi = x / L`` with
the eigenvalue ``lambda = beta L``,

    Phi''''(xi) = lambda^4 Phi(xi),   omega = lambda^2 sqrt(EI / (rhoA L^4)),       (1)

and ``phi^(k)(x) = L^-k Phi^(k)(x / L)``.  The general solution is written in the basis

    Phi(xi) = a1 cos(lambda xi) + a2 sin(lambda xi) + a3 exp(-lambda xi)
              + a4 exp(-lambda (1 - xi)),                                           (2)

which is bounded by 1 on ``[0, 1]`` (unlike ``cosh``/``sinh``), so the boundary matrices
below stay well conditioned for every mode the model uses.  Four boundary conditions
``B(lambda) a = 0`` give the frequency equation ``det B(lambda) = 0``.

Boundary conditions (from the variational form of the energies, see ``model.py``), with
``mu = Me / (rhoA L)``, ``j_e = Je / (rhoA L^3)``, ``j_h = Ih / (rhoA L^3)``:

* tip payload at ``xi = 1`` -- moment ``EI phi''(L) = omega^2 Je phi'(L)`` and shear
  ``EI phi'''(L) = -omega^2 Me phi(L)``:

      Phi''(1) - lambda^4 j_e Phi'(1) = 0,    Phi'''(1) + lambda^4 mu Phi(1) = 0;     (3)

* clamped root (the assumed modes, hub locked): ``Phi(0) = 0``, ``Phi'(0) = 0``;     (4)
* pinned root with the hub inertia (hub free, exact problem): the root does not move,
  its slope is the hub angle and the root bending moment drives the hub,
  ``Ih theta_ddot = EI y''(0, t)``:

      Phi(0) = 0,    Phi''(0) + lambda^4 j_h Phi'(0) = 0.                            (5)

Each row of ``B`` is divided by its largest magnitude (a positive, continuous factor),
so the roots of ``det B`` are its sign changes; they are bracketed on a grid of step
0.01 in ``lambda`` (consecutive eigenvalues are about ``pi`` apart) and refined with
Brent's method.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from .parameters import FlexibleLinkParameters

LAMBDA_START = 1e-2
"""Smallest eigenvalue ``lambda = beta L`` searched for (a root below it would need a
payload about 1e8 times the beam's mass)."""

LAMBDA_STEP = 1e-2
"""Grid step of the root bracketing in ``lambda``."""

QUADRATURE_NODES = 96
"""Gauss-Legendre nodes on ``[0, 1]``: exact to round-off for ``lambda`` up to ~60."""

_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(QUADRATURE_NODES)
XI = 0.5 * (_NODES + 1.0)
"""Quadrature nodes on ``[0, 1]``."""
WEIGHTS = 0.5 * _WEIGHTS
"""Quadrature weights on ``[0, 1]``."""


def basis(lam, xi, derivative=0):
    """The basis functions (2) or their ``derivative``-th derivative in ``xi``.

    Parameters
    ----------
    lam : float or array
        Eigenvalue(s) ``lambda``; broadcast against ``xi``.
    xi : float or array
        Dimensionless position(s) ``x / L``.
    derivative : int
        Order ``k >= 0`` of the derivative with respect to ``xi``.

    Returns
    -------
    numpy.ndarray
        Shape ``broadcast(lam, xi).shape + (4,)``.
    """
    lam = np.asarray(lam, dtype=float)
    xi = np.asarray(xi, dtype=float)
    k = int(derivative)
    arg = lam * xi
    power = lam ** k
    return np.stack([
        power * np.cos(arg + k * math.pi / 2),
        power * np.sin(arg + k * math.pi / 2),
        (-lam) ** k * np.exp(-arg),
        power * np.exp(-lam * (1.0 - xi)),
    ], axis=-1)


def tip_rows(lam, mu, j_e):
    """The two rows (3) of the tip payload, shape ``lam.shape + (2, 4)``."""
    lam = np.asarray(lam, dtype=float)
    l4 = (lam ** 4)[..., None]
    moment = basis(lam, 1.0, 2) - l4 * j_e * basis(lam, 1.0, 1)
    shear = basis(lam, 1.0, 3) + l4 * mu * basis(lam, 1.0, 0)
    return np.stack([moment, shear], axis=-2)


def clamped_rows(lam):
    """The two rows (4) of the clamped root, shape ``lam.shape + (2, 4)``."""
    return np.stack([basis(lam, 0.0, 0), basis(lam, 0.0, 1)], axis=-2)


def pinned_hub_rows(lam, j_h):
    """The two rows (5) of the pinned root with hub inertia, shape ``lam.shape + (2, 4)``."""
    lam = np.asarray(lam, dtype=float)
    l4 = (lam ** 4)[..., None]
    moment = basis(lam, 0.0, 2) + l4 * j_h * basis(lam, 0.0, 1)
    return np.stack([basis(lam, 0.0, 0), moment], axis=-2)


def _normalised_determinant(matrix):
    """``det`` of ``matrix`` (``... x 4 x 4``) after scaling each row to unit max-norm."""
    scale = np.max(np.abs(matrix), axis=-1, keepdims=True)
    return np.linalg.det(matrix / scale)


def find_eigenvalues(boundary_matrix, count, upper=None):
    """The ``count`` smallest positive roots ``lambda`` of ``det boundary_matrix(lambda)``.

    Parameters
    ----------
    boundary_matrix : callable
        ``lam -> B(lam)`` for an array ``lam`` of shape ``(N,)``, returning ``(N, 4, 4)``.
    count : int
        Number of eigenvalues wanted.
    upper : float, optional
        Search only below ``upper`` and return the (possibly fewer) roots found there.

    Returns
    -------
    numpy.ndarray
        Shape ``(count,)`` (at most), ascending, each converged to about 1e-15 relative.
    """
    def characteristic(lam):
        return float(_normalised_determinant(boundary_matrix(np.array([lam])))[0])

    roots = []
    low = LAMBDA_START
    chunk = 400
    while len(roots) < count:
        grid = low + LAMBDA_STEP * np.arange(chunk + 1)
        values = _normalised_determinant(boundary_matrix(grid))
        for i in np.flatnonzero(np.sign(values[:-1]) * np.sign(values[1:]) <= 0):
            if values[i] == 0.0:
                roots.append(float(grid[i]))
            elif values[i + 1] != 0.0:
                roots.append(brentq(characteristic, grid[i], grid[i + 1],
                                    xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200))
        low = float(grid[-1])
        if upper is not None and low >= upper:
            roots = [root for root in roots if root < upper]
            break
        if low > 1e4:  # pragma: no cover - cannot happen for the modes allowed
            raise RuntimeError(f"found only {len(roots)} of {count} eigenvalues")
    return np.array(sorted(roots)[:count])


def null_vector(matrix):
    """Unit vector spanning the (numerical) null space of a singular 4x4 matrix."""
    scale = np.max(np.abs(matrix), axis=-1, keepdims=True)
    _, _, vt = np.linalg.svd(matrix / scale)
    return vt[-1]


class CantileverModes:
    """Clamped-free modes of the beam with the tip mass and tip inertia (the assumed modes).

    The eigenvalues ``lambda_i`` are the roots of the frequency equation of (1) with the
    clamped root (4) and the tip payload (3); ``phi_i(x) = Phi_i(x / L)`` with the
    coefficients of (2) from the null space of the boundary matrix.

    Normalisation: each shape is dimensionless, with ``phi_i(L) > 0`` and unit mass with
    respect to the mass operator that includes the payload, in units of the beam mass:

        int_0^L rhoA phi_i phi_j dx + Me phi_i(L) phi_j(L) + Je phi_i'(L) phi_j'(L)
            = rhoA L delta_ij,                                                       (6)

    which reduces to the textbook ``int_0^L phi^2 dx = L`` (``phi(L) = 2``) without a
    payload.  Then ``q_i`` is in metres, the modal masses are ``rhoA L`` and the modal
    stiffnesses ``int EI phi_i''^2 dx = rhoA L omega_i^2 = lambda_i^4 EI / L^3``.

    Parameters
    ----------
    parameters : FlexibleLinkParameters
        Beam and payload data (``Ih``, ``zeta``, ``hub_damping`` are not used).
    count : int, optional
        Number of modes; default ``parameters.modes``.
    """

    def __init__(self, parameters: FlexibleLinkParameters, count=None):
        p = parameters
        self.parameters = p
        self.count = p.modes if count is None else int(count)
        mu, j_e = p.tip_mass_ratio, p.tip_inertia_ratio

        def boundary(lam):
            return np.concatenate([clamped_rows(lam), tip_rows(lam, mu, j_e)], axis=-2)

        self.eigenvalues = find_eigenvalues(boundary, self.count)
        """``lambda_i = beta_i L``, shape ``(count,)``."""

        coefficients = np.array([null_vector(boundary(np.array([lam]))[0])
                                 for lam in self.eigenvalues])
        for i, lam in enumerate(self.eigenvalues):
            tip = basis(lam, 1.0, 0) @ coefficients[i]
            slope = basis(lam, 1.0, 1) @ coefficients[i]
            values = basis(lam, XI, 0) @ coefficients[i]
            norm = WEIGHTS @ values ** 2 + mu * tip ** 2 + j_e * slope ** 2   # (6) / (rhoA L)
            sign = math.copysign(1.0, tip if abs(tip) > 1e-9 else slope)
            coefficients[i] *= sign / math.sqrt(norm)
        self.coefficients = coefficients
        """Coefficients ``a_i`` of (2), shape ``(count, 4)``."""

    @property
    def frequencies(self) -> np.ndarray:
        """Clamped-free natural frequencies ``omega_i`` [rad/s], by (1)."""
        return self.eigenvalues ** 2 * self.parameters.frequency_scale

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Clamped-free natural frequencies [Hz]."""
        return self.frequencies / (2.0 * math.pi)

    def dimensionless(self, xi, derivative=0) -> np.ndarray:
        """``Phi_i^(k)(xi)``, shape ``(count,) + np.shape(xi)``."""
        xi = np.asarray(xi, dtype=float)
        values = [basis(lam, xi, derivative) @ a
                  for lam, a in zip(self.eigenvalues, self.coefficients)]
        return np.array(values)

    def __call__(self, x, derivative=0) -> np.ndarray:
        """``phi_i^(k)(x) = L^-k Phi_i^(k)(x / L)`` [m^-k], shape ``(count,) + np.shape(x)``.

        Parameters
        ----------
        x : float or array
            Position(s) along the beam [m], ``0 <= x <= L``.
        derivative : int
            Order of the derivative in ``x`` (0 .. 4).
        """
        L = self.parameters.L
        return self.dimensionless(np.asarray(x, dtype=float) / L, derivative) / L ** derivative
