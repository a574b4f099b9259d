"""The 3-DOF anthropomorphic arm: kinematics, joint-space dynamics with friction and a
payload, the payload regressor and a fixed-step integrator.

Model (Siciliano and Villani 1996, section 2, in joint space)::

    B(q) q_dd + C(q, q_d) q_d + d(q_d) + g(q) = tau - J(q)^T f_ext,
    d(q_d) = Dv q_d + Ds sgn(q_d),

``f_ext`` being the force the end effector exerts on the environment (the paper's
``u - f``), ``J`` the Jacobian of the wrist point ``x = k(q)`` in the base frame. Joints:
``q1`` base rotation about the vertical ``z`` axis, ``q2`` shoulder (0: upper arm
horizontal, positive upwards), ``q3`` elbow relative to the upper arm; zero shoulder
offsets (Denavit-Hartenberg table and frames in :mod:`components.arm.derive_arm`).
Gravity acts along ``-z``. Data: :mod:`components.arm.parameters`; payload:
:mod:`components.arm.payload`.

``B``, ``C`` (Christoffel symbols, so ``B_dot - 2C`` is skew-symmetric), ``g``, ``J``,
``J_dot`` and the payload regressor are sympy-derived plain-``math`` functions in
:mod:`components.arm.arm_generated`. The energies :meth:`AnthropomorphicArm.kinetic_energy`
and :meth:`AnthropomorphicArm.potential_energy` are computed independently, from the
bodies' velocities and heights, as a check of the derivation.

Static friction in the integrator (:meth:`AnthropomorphicArm.step`): ``sgn`` is not
integrable by a fixed-step Runge-Kutta scheme (the torque chatters between ``+-Ds`` at rest
and the steps around a velocity reversal lose the order of the method), so ``step``
integrates the regularised friction ``Dv q_d + Ds tanh(q_d / v_s)`` with the stiction
velocity ``v_s = ArmParameters.stiction_velocity`` (default 0.005 rad/s). Consequences:
a joint at rest under a net torque ``|tau_i| < Ds_i`` does not stay exactly still but
creeps at about ``v_s atanh(|tau_i| / Ds_i)`` (a fraction of ``v_s`` unless the torque is
close to the breakaway value); above ``|q_d| >~ 3 v_s`` the two models agree to 0.5 %.
The friction is dissipative in both (``q_d^T d >= 0``). Near rest the regularised friction
is a damper of ``Ds / v_s`` (3000 N m s/rad with the defaults), so the explicit RK4 step
``h / substeps`` must stay below :meth:`AnthropomorphicArm.max_stable_substep` (about
2.8 divided by the largest eigenvalue of ``B^-1 diag(Dv + Ds / v_s)``; about 10 ms with
the default data over the paper's task, so any substep up to the paper's 2 ms sampling
time is stable; a smaller ``v_s`` lowers the limit in proportion). ``step`` enforces a
configuration-independent version of the bound (:attr:`AnthropomorphicArm.substep_limit`,
2.0 ms with the default data and payload) by taking more substeps when needed.
:meth:`AnthropomorphicArm.forward_dynamics` uses the exact ``sgn`` by default
(``smooth_friction=True`` gives the integrator's right-hand side).
"""
from __future__ import annotations

import math

import numpy as np
import scipy.linalg

from components.checks import finite_vector, integer, real_number

from . import arm_generated as gen
from .parameters import ArmParameters
from .payload import Payload

#: Stability limit of classical RK4 on the negative real axis (``|1 + z + z^2/2 + z^3/6 +
#: z^4/24| <= 1`` for ``-2.785 <= z <= 0``).
RK4_REAL_STABILITY = 2.785
MAX_SUBSTEPS = 10000  # RK4 sub-steps per step at most (beyond: refused, never a hang)

_R_3E = np.array(gen.R_3E, dtype=float)
_EMPTY_PAYLOAD = (0.0,) * 10


class WorkspaceError(ValueError):
    """A task position the arm cannot reach, or reaches only at (or too close to) a
    kinematic singularity."""


def _floats(vector, name):
    values = [float(v) for v in vector]
    if len(values) != 3:
        raise ValueError(f"{name} must have 3 entries, not {len(values)}")
    return values


def _wrap(angle):
    """Angle in ``(-pi, pi]``."""
    wrapped = math.remainder(angle, 2.0 * math.pi)
    return math.pi if wrapped == -math.pi else wrapped


def _condition_number(J):
    """2-norm condition number of the Jacobian ``J`` (``inf`` if it is singular)."""
    singular = np.linalg.svd(J, compute_uv=False)
    return float(singular[0] / singular[-1]) if singular[-1] > 0.0 else math.inf


def _rot_z(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class AnthropomorphicArm:
    """3-DOF anthropomorphic arm (see the module docstring) with an optional payload."""

    n = 3

    def __init__(self, parameters: ArmParameters | None = None,
                 payload: Payload | None = None):
        if parameters is None:
            parameters = ArmParameters()
        if not isinstance(parameters, ArmParameters):
            raise TypeError("parameters must be an ArmParameters")
        if payload is not None and not isinstance(payload, Payload):
            raise TypeError("payload must be a Payload or None")
        self.parameters = parameters
        self.payload = payload
        theta = _EMPTY_PAYLOAD if payload is None else tuple(payload.parameters().tolist())
        self._p = parameters.link_tuple() + theta
        self._k = gen.constants(self._p)          # lumped parameters per generated function
        self._k_dynamics = self._k["dynamics_terms"]
        self._dv = parameters.Dv
        self._ds = parameters.Ds
        self._vs = parameters.stiction_velocity
        self._substep_limit = None

    def __repr__(self):
        return f"AnthropomorphicArm({self.parameters!r}, payload={self.payload!r})"

    # ------------------------------------------------------------------ variants
    def with_payload(self, payload: Payload | None = None) -> "AnthropomorphicArm":
        """The same arm carrying ``payload`` (default: the paper's 12 kg cylinder)."""
        return AnthropomorphicArm(self.parameters, Payload() if payload is None else payload)

    def without_payload(self) -> "AnthropomorphicArm":
        return AnthropomorphicArm(self.parameters, None)

    @property
    def payload_parameters(self) -> np.ndarray:
        """The 10 payload parameters in the model (zeros without a payload)."""
        return np.array(self._p[-10:])

    # ------------------------------------------------------------------ kinematics
    def forward_kinematics(self, q) -> np.ndarray:
        """Wrist-point (end-effector) position in the base frame [m], (3,)."""
        return gen.position(_floats(q, "q"), self._k["position"])

    def jacobian(self, q) -> np.ndarray:
        """``J(q)`` with ``x_dot = J q_dot`` (3, 3) [m/rad]."""
        return gen.jacobian(_floats(q, "q"), self._k["jacobian"])

    def jacobian_rate(self, q, q_dot) -> np.ndarray:
        """``J_dot(q, q_dot)`` (3, 3), so ``x_dd = J q_dd + J_dot q_dot``."""
        return gen.jacobian_rate(_floats(q, "q"), _floats(q_dot, "q_dot"),
                                 self._k["jacobian_rate"])

    def end_effector_velocity(self, q, q_dot) -> np.ndarray:
        return self.jacobian(q) @ np.asarray(q_dot, dtype=float)

    def condition_number(self, q) -> float:
        """2-norm condition number of ``J(q)`` (``inf`` at a singularity)."""
        return _condition_number(self.jacobian(q))

    def task_motion(self, q, q_dot):
        """``(x, x_dot, cond(J))`` at ``(q, q_dot)``: :meth:`forward_kinematics`,
        :meth:`end_effector_velocity` and :meth:`condition_number` with ``J(q)`` evaluated
        once (the same numbers)."""
        q = _floats(q, "q")
        J = gen.jacobian(q, self._k["jacobian"])
        return (gen.position(q, self._k["position"]), J @ np.asarray(q_dot, dtype=float),
                _condition_number(J))

    def inverse_kinematics(self, x, elbow: str = "up", shoulder: str = "front",
                           max_condition: float | None = None) -> np.ndarray:
        """Joint positions (each in ``(-pi, pi]``) that put the wrist point at ``x``.

        ``elbow``: ``"up"`` (elbow above the shoulder-wrist line) or ``"down"``;
        ``shoulder``: ``"front"`` (``q1 = atan2(y, x)``) or ``"back"`` (``q1 + pi``, reaching
        over the shoulder). Raises :class:`WorkspaceError` if ``x`` is out of reach, on the
        joint-1 axis (shoulder singularity, ``q1`` undefined), or if ``max_condition`` is
        given and the Jacobian condition number at the solution exceeds it."""
        if elbow not in ("up", "down"):
            raise ValueError(f"elbow = {elbow!r}: must be 'up' or 'down'")
        if shoulder not in ("front", "back"):
            raise ValueError(f"shoulder = {shoulder!r}: must be 'front' or 'back'")
        px, py, pz = finite_vector(x, "x", 3, "m", error=WorkspaceError).tolist()
        a2, a3, d1 = self.parameters.a2, self.parameters.a3, self.parameters.d1
        rho = math.hypot(px, py)
        if rho <= 1e-9 * (a2 + a3):
            raise WorkspaceError(
                f"x = {[px, py, pz]} m is on the joint-1 axis (shoulder singularity: q1 is "
                f"undefined)")
        q1 = math.atan2(py, px)
        if shoulder == "back":
            q1, rho = q1 + math.pi, -rho
        zs = pz - d1
        distance = math.hypot(rho, zs)
        cos3 = (distance ** 2 - a2 ** 2 - a3 ** 2) / (2.0 * a2 * a3)
        if abs(cos3) > 1.0 + 1e-12:
            raise WorkspaceError(
                f"x = {[px, py, pz]} m is out of reach: its distance from the shoulder "
                f"(0, 0, {d1:g}) is {distance:.6g} m, the reachable range is "
                f"[{abs(a2 - a3):.6g}, {a2 + a3:.6g}] m")
        best = None
        for sign in (1.0, -1.0):
            q3 = sign * math.acos(max(-1.0, min(1.0, cos3)))
            q2 = math.atan2(zs, rho) - math.atan2(a3 * math.sin(q3), a2 + a3 * math.cos(q3))
            elbow_height = math.sin(q2)
            if best is None or ((elbow_height > best[0]) == (elbow == "up")):
                best = (elbow_height, q2, q3)
        q = np.array([_wrap(q1), _wrap(best[1]), _wrap(best[2])])
        if max_condition is not None:
            kappa = self.condition_number(q)
            if not kappa <= max_condition:
                raise WorkspaceError(
                    f"x = {[px, py, pz]} m is too close to a kinematic singularity: the "
                    f"Jacobian condition number there is {kappa:.4g}, the bound is "
                    f"{max_condition:g}")
        return q

    def joint_velocity(self, q, x_dot) -> np.ndarray:
        """``q_dot = J^-1 x_dot`` (eq. 10 of the paper with ``x_dot = r``)."""
        return np.linalg.solve(self.jacobian(q), np.asarray(x_dot, dtype=float))

    # ------------------------------------------------------------------ dynamics
    def mass_matrix(self, q) -> np.ndarray:
        """``B(q)`` (3, 3), symmetric positive definite, including the payload."""
        return gen.mass_matrix(_floats(q, "q"), self._k["mass_matrix"])

    def coriolis_matrix(self, q, q_dot) -> np.ndarray:
        """``C(q, q_dot)`` (Christoffel symbols of ``B``; ``B_dot - 2C`` skew-symmetric)."""
        return gen.coriolis_matrix(_floats(q, "q"), _floats(q_dot, "q_dot"),
                                   self._k["coriolis_matrix"])

    def gravity(self, q) -> np.ndarray:
        """Gravity torques ``g(q)`` [N m] (3,)."""
        return gen.gravity(_floats(q, "q"), self._k["gravity"])

    def friction(self, q_dot) -> np.ndarray:
        """``Dv q_dot + Ds sgn(q_dot)`` [N m] (exact sign; ``sgn(0) = 0``)."""
        qd = np.asarray(q_dot, dtype=float)
        return np.asarray(self._dv) * qd + np.asarray(self._ds) * np.sign(qd)

    def smooth_friction(self, q_dot) -> np.ndarray:
        """The integrator's friction ``Dv q_dot + Ds tanh(q_dot / v_s)`` [N m]."""
        qd = np.asarray(q_dot, dtype=float)
        return np.asarray(self._dv) * qd + np.asarray(self._ds) * np.tanh(qd / self._vs)

    def payload_terms(self, q, q_dot):
        """The payload's shares ``(B_p, C_p, g_p)`` of ``B``, ``C`` and ``g`` (zero without
        a payload)."""
        q, qd = _floats(q, "q"), _floats(q_dot, "q_dot")
        return (gen.payload_mass_matrix(q, self._k["payload_mass_matrix"]),
                gen.payload_coriolis_matrix(q, qd, self._k["payload_coriolis_matrix"]),
                gen.payload_gravity(q, self._k["payload_gravity"]))

    def payload_regressor(self, q, q_dot, qr_dot, qr_ddot) -> np.ndarray:
        """``Y`` (3, 10) with ``Y @ Payload.parameters() = B_p qr_ddot + C_p(q, q_dot) qr_dot
        + g_p`` (the payload's share of the Slotine-Li reference terms; exact)."""
        return gen.payload_regressor(_floats(q, "q"), _floats(q_dot, "q_dot"),
                                     _floats(qr_dot, "qr_dot"), _floats(qr_ddot, "qr_ddot"),
                                     self._k["payload_regressor"])

    def _acceleration(self, q, qd, tau, f, smooth):
        """``q_dd`` from lists of floats (the per-step fast path, no numpy)."""
        (b11, b12, b13, b22, b23, b33, h1, h2, h3,
         j11, j12, j13, j21, j22, j23, j31, j32, j33) = gen.dynamics_terms(q, qd, self._k_dynamics)
        dv, ds = self._dv, self._ds
        if smooth:
            vs = self._vs
            d1 = dv[0] * qd[0] + ds[0] * math.tanh(qd[0] / vs)
            d2 = dv[1] * qd[1] + ds[1] * math.tanh(qd[1] / vs)
            d3 = dv[2] * qd[2] + ds[2] * math.tanh(qd[2] / vs)
        else:
            d1 = dv[0] * qd[0] + (ds[0] * math.copysign(1.0, qd[0]) if qd[0] else 0.0)
            d2 = dv[1] * qd[1] + (ds[1] * math.copysign(1.0, qd[1]) if qd[1] else 0.0)
            d3 = dv[2] * qd[2] + (ds[2] * math.copysign(1.0, qd[2]) if qd[2] else 0.0)
        f1, f2, f3 = f
        r1 = tau[0] - h1 - d1 - (j11 * f1 + j21 * f2 + j31 * f3)
        r2 = tau[1] - h2 - d2 - (j12 * f1 + j22 * f2 + j32 * f3)
        r3 = tau[2] - h3 - d3 - (j13 * f1 + j23 * f2 + j33 * f3)
        # Symmetric 3 x 3 solve by the adjugate (B is SPD and well conditioned).
        A11 = b22 * b33 - b23 * b23
        A12 = b13 * b23 - b12 * b33
        A13 = b12 * b23 - b13 * b22
        A22 = b11 * b33 - b13 * b13
        A23 = b12 * b13 - b11 * b23
        A33 = b11 * b22 - b12 * b12
        inv_det = 1.0 / (b11 * A11 + b12 * A12 + b13 * A13)
        return ((A11 * r1 + A12 * r2 + A13 * r3) * inv_det,
                (A12 * r1 + A22 * r2 + A23 * r3) * inv_det,
                (A13 * r1 + A23 * r2 + A33 * r3) * inv_det)

    def forward_dynamics(self, q, q_dot, tau, f_ext=None, smooth_friction: bool = False):
        """``q_dd`` from ``B q_dd + C q_dot + d + g = tau - J^T f_ext`` (3,).

        ``f_ext``: force the end effector exerts on the environment, base frame [N]
        (default zero). ``d`` is :meth:`friction` (exact ``sgn``), or :meth:`smooth_friction`
        (the integrator's model) if ``smooth_friction``."""
        f = (0.0, 0.0, 0.0) if f_ext is None else _floats(f_ext, "f_ext")
        return np.array(self._acceleration(_floats(q, "q"), _floats(q_dot, "q_dot"),
                                           _floats(tau, "tau"), f, smooth_friction))

    def inverse_dynamics(self, q, q_dot, q_ddot, f_ext=None) -> np.ndarray:
        """``tau = B q_dd + C q_dot + d + g + J^T f_ext`` (exact ``sgn`` friction)."""
        q, qd = np.asarray(q, dtype=float), np.asarray(q_dot, dtype=float)
        tau = (self.mass_matrix(q) @ np.asarray(q_ddot, dtype=float)
               + self.coriolis_matrix(q, qd) @ qd + self.friction(qd) + self.gravity(q))
        if f_ext is not None:
            tau = tau + self.jacobian(q).T @ np.asarray(f_ext, dtype=float)
        return tau

    # ------------------------------------------------------------------ integration
    def step(self, q, q_dot, tau, f_ext, h, substeps: int = 1):
        """Advance ``(q, q_dot)`` by ``h`` seconds with ``tau`` and ``f_ext`` held constant:
        ``substeps`` classical RK4 steps of ``h / substeps`` on the regularised-friction
        model (module docstring). ``f_ext=None`` means no contact force. Returns new arrays
        ``(q, q_dot)``. Raises ``ValueError`` for non-finite inputs and
        ``FloatingPointError`` if the state stops being finite.

        If ``h / substeps`` exceeds :attr:`substep_limit` (the RK4 stability limit of the
        regularised static friction over all configurations, with a margin), more substeps
        are taken: above the limit the explicit scheme does not blow up (``tanh``
        saturates) but produces a spurious drift of many ``v_s`` near rest."""
        substeps = integer(substeps, "substeps")
        h = real_number(h, "h", "s", minimum=0.0, strict=True)
        q = finite_vector(q, "q", 3, "rad").tolist()
        q_dot = finite_vector(q_dot, "q_dot", 3, "rad/s").tolist()
        tau = finite_vector(tau, "tau", 3, "N m").tolist()
        f = ((0.0, 0.0, 0.0) if f_ext is None
             else finite_vector(f_ext, "f_ext", 3, "N").tolist())
        state = self.advance(q, q_dot, tau, f, h, substeps)
        return np.array(state[:3]), np.array(state[3:])

    def advance(self, q, q_dot, tau, f_ext, h, substeps):
        """:meth:`step` on inputs already checked (an FMU's state and its checked inputs):
        ``q``, ``q_dot``, ``tau`` and ``f_ext`` sequences of 3 finite floats, ``h`` a finite
        float > 0, ``substeps`` an int >= 1. Returns the new state as the tuple
        ``(q1, q2, q3, q_dot1, q_dot2, q_dot3)`` of floats; raises as :meth:`step` does
        for too many substeps or a state that stops being finite."""
        limit = self.substep_limit
        if h > substeps * limit:
            if h > MAX_SUBSTEPS * limit:
                raise ValueError(
                    f"the joint friction (viscous Dv = {list(self._dv)}, static Ds = "
                    f"{list(self._ds)}) needs {math.ceil(h / limit)} RK4 sub-steps for a "
                    f"step of {h:g} s (at most {MAX_SUBSTEPS}): lower Ds or Dv or the step")
            substeps = math.ceil(h / limit)
        q1, q2, q3 = q
        v1, v2, v3 = q_dot
        try:
            state = self._rk4(q1, q2, q3, v1, v2, v3, tau, f_ext, h / substeps, substeps)
        except (ValueError, OverflowError, ZeroDivisionError):
            state = (math.nan,)
        if not (math.isfinite(sum(state)) or all(map(math.isfinite, state))):  # one is not
            raise FloatingPointError(
                f"arm state is not finite after a step of {h:g} s in {substeps} substeps "
                f"from q = {list(q)}, q_dot = {list(q_dot)} with tau = {list(tau)}, "
                f"f_ext = {list(f_ext)}")
        return state

    def _rk4(self, q1, q2, q3, v1, v2, v3, tau, f, dt, substeps):
        """``substeps`` classical RK4 steps of ``dt`` on plain floats."""
        half = 0.5 * dt
        sixth = dt / 6.0
        accel = self._acceleration
        for _ in range(substeps):
            a1 = accel((q1, q2, q3), (v1, v2, v3), tau, f, True)
            qa = (q1 + half * v1, q2 + half * v2, q3 + half * v3)
            va = (v1 + half * a1[0], v2 + half * a1[1], v3 + half * a1[2])
            a2 = accel(qa, va, tau, f, True)
            qb = (q1 + half * va[0], q2 + half * va[1], q3 + half * va[2])
            vb = (v1 + half * a2[0], v2 + half * a2[1], v3 + half * a2[2])
            a3 = accel(qb, vb, tau, f, True)
            qc = (q1 + dt * vb[0], q2 + dt * vb[1], q3 + dt * vb[2])
            vc = (v1 + dt * a3[0], v2 + dt * a3[1], v3 + dt * a3[2])
            a4 = accel(qc, vc, tau, f, True)
            q1 += sixth * (v1 + 2.0 * (va[0] + vb[0]) + vc[0])
            q2 += sixth * (v2 + 2.0 * (va[1] + vb[1]) + vc[1])
            q3 += sixth * (v3 + 2.0 * (va[2] + vb[2]) + vc[2])
            v1 += sixth * (a1[0] + 2.0 * (a2[0] + a3[0]) + a4[0])
            v2 += sixth * (a1[1] + 2.0 * (a2[1] + a3[1]) + a4[1])
            v3 += sixth * (a1[2] + 2.0 * (a2[2] + a3[2]) + a4[2])
        return q1, q2, q3, v1, v2, v3

    @property
    def substep_limit(self) -> float:
        """``0.8 min_q max_stable_substep(q)`` over a 10-degree grid of ``(q2, q3)`` (``B``
        does not depend on ``q1``) [s]; computed on first use, then cached."""
        if self._substep_limit is None:
            angles = np.radians(np.arange(-180.0, 180.0, 10.0))
            k = self._k["mass_matrix"]
            stack = np.array([gen.mass_matrix((0.0, a, b), k) for a in angles for b in angles])
            damping = np.asarray(self._dv) + np.asarray(self._ds) / self._vs
            if np.all(damping > 0.0):
                # lambda_max(B^-1 D) = 1 / lambda_min(D^-1/2 B D^-1/2)
                scale = 1.0 / np.sqrt(damping)
                scaled = stack * scale[None, :, None] * scale[None, None, :]
                rate = 1.0 / float(np.min(np.linalg.eigvalsh(scaled)[:, 0]))
            else:  # a frictionless joint: lambda_max(D^1/2 B^-1 D^1/2), no division by D
                root = np.sqrt(damping)
                inverse = np.linalg.inv(stack) * root[None, :, None] * root[None, None, :]
                rate = float(np.max(np.linalg.eigvalsh(inverse)[:, -1]))
            self._substep_limit = 0.8 * RK4_REAL_STABILITY / rate if rate > 0.0 else math.inf
        return self._substep_limit

    def max_stable_substep(self, q) -> float:
        """Largest stable RK4 substep near rest at ``q`` [s]: ``2.785 / lambda_max`` with
        ``lambda_max`` the largest eigenvalue of ``B^-1 diag(Dv + Ds / v_s)`` (the
        regularised friction's steepest slope; the inertial and gravity dynamics are far
        slower)."""
        damping = np.diag(np.asarray(self._dv) + np.asarray(self._ds) / self._vs)
        rate = float(scipy.linalg.eigh(damping, self.mass_matrix(q), eigvals_only=True)[-1])
        return RK4_REAL_STABILITY / rate if rate > 0.0 else math.inf

    # ------------------------------------------------------------------ energies
    def _bodies(self, q, q_dot):
        """``[(mass, centre, velocity, R, omega, central inertia in body axes)]`` of the
        links and the payload, computed from the joint motion (independent of B)."""
        p = self.parameters
        q1, q2, q3 = _floats(q, "q")
        qd1, qd2, qd3 = _floats(q_dot, "q_dot")
        ez = np.array([0.0, 0.0, 1.0])
        u = np.array([math.sin(q1), -math.cos(q1), 0.0])        # joint-2/3 axis
        R1 = _rot_z(q1)
        x2 = np.array([math.cos(q1) * math.cos(q2), math.sin(q1) * math.cos(q2), math.sin(q2)])
        x3 = np.array([math.cos(q1) * math.cos(q2 + q3), math.sin(q1) * math.cos(q2 + q3),
                       math.sin(q2 + q3)])
        R2 = np.column_stack([x2, np.cross(u, x2), u])
        R3 = np.column_stack([x3, np.cross(u, x3), u])
        w1 = qd1 * ez
        w2 = w1 + qd2 * u
        w3 = w2 + qd3 * u
        o2 = np.array([0.0, 0.0, p.d1])
        o3 = o2 + p.a2 * x2
        oE = o3 + p.a3 * x3
        v3 = np.cross(w2, o3 - o2)                     # elbow velocity (o2 is fixed)
        vE = v3 + np.cross(w3, oE - o3)
        r1 = R1 @ np.array(p.c1)
        r2 = R2 @ np.array(p.c2)
        r3 = R3 @ np.array(p.c3)
        bodies = [
            (p.m1, r1, np.cross(w1, r1), R1, w1, np.diag(p.I1)),
            (p.m2, o2 + r2, np.cross(w2, r2), R2, w2, np.diag(p.I2)),
            (p.m3, o3 + r3, v3 + np.cross(w3, r3), R3, w3, np.diag(p.I3)),
        ]
        if self.payload is not None:
            RE = R3 @ _R_3E
            rc = RE @ np.array(self.payload.com)
            bodies.append((self.payload.mass, oE + rc, vE + np.cross(w3, rc), RE, w3,
                           np.diag(self.payload.inertia)))
        return bodies

    def kinetic_energy(self, q, q_dot) -> float:
        """``sum m v_c^2 / 2 + w^T R I_c R^T w / 2`` over the links and the payload [J],
        from the bodies' velocities (not from ``B``)."""
        total = 0.0
        for mass, _, v, R, w, inertia in self._bodies(q, q_dot):
            wb = R.T @ w
            total += 0.5 * mass * float(v @ v) + 0.5 * float(wb @ inertia @ wb)
        return total

    def potential_energy(self, q) -> float:
        """``sum m gravity z_c`` [J] (zero at ``z = 0`` of the base frame)."""
        return sum(mass * self.parameters.gravity * float(centre[2])
                   for mass, centre, *_ in self._bodies(q, (0.0, 0.0, 0.0)))
