"""Common interface of the closed-chain mechanisms (Ider, eqs. 1-8 of the source chapter).

The passive joints are cut so that the mechanism becomes an open tree with joint vector
``eta`` of ``N = n + m`` coordinates (``n`` actuated, ``m`` passive). With the task
``x = f(eta)`` (``n`` coordinates) and the loop closure ``Phi(eta) = 0`` (``m``
equations) the *kinematic Jacobian* is the square matrix

    J(eta) = [Gamma_P; G],   Gamma_P = df/deta,   G = dPhi/deta,

so that ``J eta_d = [x_d; 0]``, ``J eta_dd = [x_dd; 0] - J_dot eta_d`` and
``J eta_ddd = [x_ddd; 0] - 2 J_dot eta_dd - J_ddot eta_d`` give the inverse kinematics at
velocity, acceleration and jerk level. The dynamics of the tree with the cut-joint
forces ``lambda`` and the actuator forces ``T`` are

    M(eta) eta_dd + R(eta, eta_d) = Z^T T + G^T lambda,   i.e.   A^T tau = M eta_dd + R  (8)

with ``tau = [T; lambda]`` and ``A^T = [Z^T  G^T]`` (``N x N``), ``Z`` selecting the
actuated joints. ``R`` holds the velocity terms and gravity (``g`` along ``-y``).

A drive singularity is ``det A = 0``; there a combination ``c(eta)^T A^T = 0`` of the rows
vanishes and (8) is solvable only if ``c^T (M eta_dd + R) = 0`` (the consistency
condition). Each mechanism states its combination ``c`` analytically (normalised so that
the coefficient of the dependent row is 1) and the signed *singularity angle*, which is
zero at the singularity the robust inverse dynamics handles (the one on the task path).

Every drive singularity: each mechanism factors ``det A`` as

    det A = det_a_scale * prod_i mu_i(eta)

into dimensionless *singularity measures* ``mu_i`` (:meth:`drive_singularity_measures`),
one per condition of :attr:`drive_singularities` (``mu_i = 0`` is that drive
singularity), so that none is missed: ``det A = 0`` iff some ``mu_i = 0``. A measure is
either the sine of an angle (then ``|mu_i| <= sin(tol)`` means the angle is within
``tol`` of a multiple of pi, both alignments of the links) or a length over a link length
of the mechanism (then ``|mu_i| <= sin(tol)`` is that length within ``sin(tol)`` times
the link length of zero); :meth:`singular_conditions` applies this test with one
tolerance ``tol`` [rad].

Physical limits: :meth:`stroke_limits` gives the stroke ``lo < q <= hi`` of the
prismatic joints (none for a mechanism of revolutes only); :meth:`stroke_violations`
lists the joints outside it.

Concrete mechanisms implement the abstract methods (plain numpy, generated from a sympy
derivation where it helps); the inverse kinematics and the force matrix are common.
"""
from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from functools import cached_property
from typing import Dict, List, Tuple

import numpy as np


class WorkspaceError(ValueError):
    """A task pose the mechanism cannot reach (or reaches only through a singularity of J)."""


@dataclass(frozen=True)
class DriveSingularity:
    """One drive singularity of a mechanism: the vanishing of one factor of ``det A``.

    Attributes
    ----------
    condition : the equation, e.g. ``"sin(theta2 - theta3) = 0"``.
    measure : the dimensionless measure ``mu`` reported for it, e.g. ``"sin(theta2 - theta3)"``.
    meaning : the configuration, in words.
    robust : which part of it the robust inverse dynamics' band (``|singularity angle|
        <= eps``, modified equation) handles; ``""`` if none (there the forces are
        unbounded unless the motion satisfies that singularity's own consistency condition).
    """

    condition: str
    measure: str
    meaning: str
    robust: str = ""


class ClosedChainMechanism(ABC):
    """Abstract closed-chain mechanism; see the module docstring for the equations.

    Class attributes to define: ``name``, ``joint_names`` (``eta``, length ``N``),
    ``joint_units``, ``actuated`` (indices into ``eta`` of the actuated joints, in actuator
    order), ``actuator_names``, ``actuator_units``, ``task_names``, ``task_units``,
    ``dependent_row`` (index of the row of ``A^T`` that the consistency combination
    expresses through the others; the robust inverse dynamics replaces it),
    ``drive_singularities`` (a :class:`DriveSingularity` per factor of ``det A``) and
    ``det_a_scale`` (see the module docstring).
    """

    name: str
    joint_names: Tuple[str, ...]
    joint_units: Tuple[str, ...]
    actuated: Tuple[int, ...]
    actuator_names: Tuple[str, ...]
    actuator_units: Tuple[str, ...]
    task_names: Tuple[str, ...]
    task_units: Tuple[str, ...]
    dependent_row: int
    drive_singularities: Tuple[DriveSingularity, ...]

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    @property
    def n_actuators(self) -> int:
        return len(self.actuated)

    # ------------------------------------------------------------------ kinematics
    @abstractmethod
    def task(self, eta: np.ndarray) -> np.ndarray:
        """Task coordinates ``x = f(eta)``."""

    @abstractmethod
    def closure(self, eta: np.ndarray) -> np.ndarray:
        """Loop-closure residual ``Phi(eta)`` [m] (zero on the closed mechanism)."""

    @abstractmethod
    def jacobian(self, eta: np.ndarray) -> np.ndarray:
        """``J = [Gamma_P; G]`` (``N x N``)."""

    @abstractmethod
    def jacobian_rate(self, eta: np.ndarray, eta_d: np.ndarray) -> np.ndarray:
        """``dJ/dt``."""

    @abstractmethod
    def jacobian_second_rate(self, eta, eta_d, eta_dd) -> np.ndarray:
        """``d^2 J / dt^2``."""

    @abstractmethod
    def initial_guess(self, x: np.ndarray) -> np.ndarray:
        """A starting point for Newton's method on the chosen assembly branch."""

    # ------------------------------------------------------------------ dynamics
    @abstractmethod
    def mass_matrix(self, eta: np.ndarray) -> np.ndarray:
        """``M(eta)`` of the open tree."""

    @abstractmethod
    def mass_matrix_rate(self, eta: np.ndarray, eta_d: np.ndarray) -> np.ndarray:
        """``dM/dt``."""

    @abstractmethod
    def bias(self, eta: np.ndarray, eta_d: np.ndarray) -> np.ndarray:
        """``R(eta, eta_d)``: velocity terms and gravity, ``M eta_dd + R = Q``."""

    @abstractmethod
    def bias_rate(self, eta, eta_d, eta_dd) -> np.ndarray:
        """``dR/dt``."""

    @abstractmethod
    def singularity_angle(self, eta: np.ndarray) -> float:
        """Signed angle [rad] that is zero at the drive singularity."""

    @abstractmethod
    def drive_singularity_measures(self, eta: np.ndarray) -> np.ndarray:
        """Dimensionless ``mu_i(eta)``, one per :attr:`drive_singularities`, with
        ``det A = det_a_scale * prod(mu)``."""

    @property
    @abstractmethod
    def det_a_scale(self) -> float:
        """The constant of ``det A = det_a_scale * prod(mu)`` (units of ``det A``)."""

    @abstractmethod
    def consistency_coefficients(self, eta: np.ndarray) -> np.ndarray:
        """``c(eta)`` with ``c^T A^T = 0`` at the singularity, ``c[dependent_row] = 1``."""

    @abstractmethod
    def consistency_coefficients_rate(self, eta, eta_d) -> np.ndarray:
        """``dc/dt``."""

    @abstractmethod
    def kinetic_energy(self, eta, eta_d) -> float:
        """``0.5 eta_d^T M eta_d`` computed independently (from the body velocities)."""

    @abstractmethod
    def potential_energy(self, eta) -> float:
        """Gravitational potential energy [J]."""

    # ------------------------------------------------------------------ common
    # The methods below that take ``jacobian`` use it as ``J(eta)`` when given (a caller
    # that evaluated ``J`` at ``eta`` already), instead of evaluating it again.
    def gamma_p(self, eta, jacobian=None) -> np.ndarray:
        """``Gamma_P``: the first ``n`` rows of ``J``."""
        return (self.jacobian(eta) if jacobian is None else jacobian)[: self.n_actuators]

    def closure_jacobian(self, eta, jacobian=None) -> np.ndarray:
        """``G``: the last ``m`` rows of ``J``."""
        return (self.jacobian(eta) if jacobian is None else jacobian)[self.n_actuators:]

    def selection(self) -> np.ndarray:
        """``Z`` (``n x N``)."""
        z = np.zeros((self.n_actuators, self.n_joints))
        z[np.arange(self.n_actuators), list(self.actuated)] = 1.0
        return z

    @cached_property
    def _selection_transposed(self) -> np.ndarray:
        """``Z^T``, a constant of the mechanism (made once)."""
        return self.selection().T

    def force_matrix(self, eta, jacobian=None) -> np.ndarray:
        """``A^T = [Z^T  G^T]`` (eq. 8)."""
        return np.hstack([self._selection_transposed, self.closure_jacobian(eta, jacobian).T])

    def det_a(self, eta, jacobian=None) -> float:
        """``det A`` (of :meth:`force_matrix`)."""
        return float(np.linalg.det(self.force_matrix(eta, jacobian)))

    def singular_conditions(self, eta, tolerance: float) -> np.ndarray:
        """Which drive singularities are detected at ``eta``: ``|mu_i| <= sin(tolerance)``
        (``tolerance`` [rad], taken as at most pi/2; module docstring), a bool per
        :attr:`drive_singularities`."""
        bound = math.sin(min(float(tolerance), math.pi / 2))
        return np.abs(np.asarray(self.drive_singularity_measures(eta), dtype=float)) <= bound

    def stroke_limits(self) -> Dict[int, Tuple[float, float]]:
        """``{joint index: (lo, hi)}``: the stroke ``lo < eta[i] <= hi`` of each prismatic
        joint [m]; none by default."""
        return {}

    def stroke_violations(self, eta) -> List[Tuple[str, float, float, float]]:
        """``(joint name, value, lo, hi)`` of every joint outside its stroke ``lo < q <= hi``
        (a NaN value is outside)."""
        return [(self.joint_names[i], float(eta[i]), lo, hi)
                for i, (lo, hi) in self.stroke_limits().items()
                if not lo < float(eta[i]) <= hi]

    def inverse_kinematics(self, x, x_d=None, x_dd=None, x_ddd=None, guess=None,
                           tolerance: float = 1e-13, max_iterations: int = 50):
        """``(eta, eta_d, eta_dd, eta_ddd)`` for the task and its derivatives.

        Position by Newton's method on ``[f(eta) - x; Phi(eta)] = 0`` from ``guess`` (the
        assembly branch: default :meth:`initial_guess`), then the linear velocity,
        acceleration and jerk levels of the module docstring. Missing derivatives are
        taken as zero. Raises :class:`WorkspaceError` when Newton's method fails.
        """
        x = np.asarray(x, dtype=float)
        n = self.n_actuators
        eta = np.array(self.initial_guess(x) if guess is None else guess, dtype=float)
        for _ in range(max_iterations):
            residual = np.concatenate([self.task(eta) - x, self.closure(eta)])
            if np.max(np.abs(residual)) < tolerance:
                break
            try:
                eta = eta - np.linalg.solve(self.jacobian(eta), residual)
            except np.linalg.LinAlgError:
                raise WorkspaceError(f"task pose x = {x.tolist()} is at a singularity of the "
                                     f"kinematic Jacobian") from None
            if not np.all(np.isfinite(eta)):
                break
        else:
            residual = np.concatenate([self.task(eta) - x, self.closure(eta)])
        if not np.all(np.isfinite(eta)) or np.max(np.abs(residual)) > 1e3 * tolerance + 1e-10:
            raise WorkspaceError(f"task pose x = {x.tolist()} is outside the workspace of the "
                                 f"{self.name} (inverse kinematics did not converge)")
        zeros = np.zeros(self.n_joints - n)

        def rhs(task_term):
            return np.concatenate([np.zeros(n) if task_term is None else task_term, zeros])
        J = self.jacobian(eta)
        eta_d = np.linalg.solve(J, rhs(x_d))
        J_dot = self.jacobian_rate(eta, eta_d)
        eta_dd = np.linalg.solve(J, rhs(x_dd) - J_dot @ eta_d)
        J_ddot = self.jacobian_second_rate(eta, eta_d, eta_dd)
        eta_ddd = np.linalg.solve(J, rhs(x_ddd) - 2.0 * J_dot @ eta_dd - J_ddot @ eta_d)
        return eta, eta_d, eta_dd, eta_ddd
