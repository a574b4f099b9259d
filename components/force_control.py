"""Passivity-based parallel force/position controller (Siciliano & Villani 1996).

B. Siciliano and L. Villani, "A passivity-based approach to force regulation and motion
control of robot manipulators", Automatica 32(3), 443-447, 1996
(docs/references.md#siciliano1996). The task-space law (eqs. 4-5)

    u = B_x_hat r_dot + C_x_hat r + d_x_hat + g_x_hat - K_D (x_dot - r) + f

is implemented in joint space as the paper does it, ``tau = J^T u`` (eq. 9) with the
joint reference velocity ``q_r_dot = J^-1 r`` (eq. 10).

Reference vector and error vector (eqs. 14, 23, 24 with ``k_P(s) = lambda1``,
``k_F(s) = lambda2``)::

    Dx = x - x_d,        Df = f - f_d,        f_d = fd n   (constant)
    r     = x_d_dot  - lambda1 Dx     - lambda2 int(Df) dt            (23)
    r_dot = x_d_ddot - lambda1 Dx_dot - lambda2 Df                    (24)
    e     = x_dot - r = Dx_dot + lambda1 Dx + lambda2 int(Df) dt      (6)

Joint-space implementation::

    q_r_dot  = J^-1 r                                                 (10)
    q_r_ddot = J^-1 (r_dot - J_dot q_r_dot)        (time derivative of (10))
    s        = q_dot - q_r_dot = J^-1 e
    tau = B0 q_r_ddot + C0(q, q_dot) q_r_dot + d(q_r_dot) + g0
          + Y(q, q_dot, q_r_dot, q_r_ddot) theta_hat - J^T K_D e + J^T f,   K_D = kD I

``B0, C0, g0`` are the terms of the nominal arm *without* payload (the known link data)
and ``Y theta`` is the payload part of ``B q_r_ddot + C q_r_dot + g``, linear in the
payload's 10 inertial parameters ``theta`` (eq. 5).  ``C0`` is the Christoffel-symbol
matrix, so ``B_dot - 2C`` is skew-symmetric for links and payload alike.

Friction is compensated at the *reference* velocity, ``d_hat = D_v q_r_dot +
D_s sgn(q_r_dot)``: that is the ``d_x_hat(x, r)`` of eq. (4), and it is what makes
``e^T d_x_tilde = s^T D_v s + s^T D_s (sgn(q_dot) - sgn(q_r_dot)) >= 0`` (eq. 13), the
assumption of Lemma 1.  ``friction="measured"`` (``d(q_dot)``) and ``"none"`` are
available for comparison.  The inequality holds for any componentwise non-decreasing
static-friction curve, so the default (``static_friction="smooth"``) uses the arm's
regularised ``D_s tanh(v / v_s)``, the friction its integrator actually applies
(:meth:`components.arm.AnthropomorphicArm.step`).  With the exact ``sgn`` in the
controller and ``tanh`` in the plant, ``s^T d_tilde`` is no longer >= 0 near rest and the
loop settles into a friction limit cycle (case 1a: joints creeping at about 3 mrad/s,
the force wandering between 49.7 and 50.3 N instead of converging to 50 N).

Payload options (``payload_mode``):

* ``"compensated"``: ``theta_hat`` fixed at the known payload parameters (case 1a);
* ``"uncompensated"``: ``theta_hat = 0`` fixed (case 1b);
* ``"adaptive"``: ``theta_hat`` starts at ``payload_estimate`` (default 0, case 1c) and
  follows the joint-space form of eq. (22), below.

Joint-space adaptive law
------------------------
The task-space regressor is ``Y_x = J^-T Y`` (because ``u = J^-T tau``), so eq. (22),
``theta_hat_dot = -Gamma^-1 Y_x^T e``, reads in joint space

    theta_hat_dot = -Gamma^-1 Y^T J^-1 e = -Gamma^-1 Y^T s,      s = q_dot - q_r_dot

(note ``J^-1 e``, not ``J^-T e``).  Proof that the Lyapunov argument holds: with
``theta_tilde = theta_hat - theta``, the closed loop (the measured ``J^T f`` cancels the
contact torque ``-J^T f`` of the plant) is

    B s_dot + C s + d_tilde + J^T K_D J s = Y theta_tilde,   d_tilde = d(q_dot) - d(q_r_dot)

and ``V = s^T B s / 2 + theta_tilde^T Gamma theta_tilde / 2`` has, using the skew symmetry
of ``B_dot - 2C``,

    V_dot = -s^T d_tilde - e^T K_D e + theta_tilde^T (Y^T s + Gamma theta_hat_dot)
          = -s^T d_tilde - e^T K_D e <= 0.

Sampling
--------
The controller runs at the sampling time ``dT`` (2 ms in the paper).  One sample
(:meth:`PassivityForceController.evaluate`) computes the output from the measurements
and the current state ``(int Df, theta_hat)``, and returns the state of the next sample,
advanced with the rectangle (forward Euler) rule::

    I_{k+1}         = I_k + dT Df_k
    theta_hat_{k+1} = theta_hat_k - dT Gamma^-1 Y_k^T s_k

The output of sample ``k`` uses ``I_k`` and ``theta_hat_k`` (the integral of the samples
before ``k``), so an evaluation is a pure function of its inputs and the state; the state
changes only on :meth:`~PassivityForceController.commit` (``step = evaluate + commit``),
so an FMU can evaluate a sample several times before committing it.

Gains
-----
The gains printed in the seed are OCR-damaged; the defaults are the reading
``lambda1 = 200 1/s``, ``lambda2 = 0.2 1/kg``, ``kD = 400 kg/s`` (:data:`PAPER_GAINS`).
Along the normal, with ``e = 0`` and ``f = k (x_n - x_on)``, the force error obeys
``s^2 + lambda1 s + lambda2 k = 0``: with ``k = 1e5 N/m`` that is ``omega_n = 141 rad/s``
and damping ratio ``zeta = lambda1 / (2 sqrt(lambda2 k)) = 0.707``, the "well-damped
behaviour" the paper claims.  An uncompensated payload mass ``m`` leaves a steady error
``m g / (kD lambda1)`` along gravity (1.47 mm for 12 kg), the scale of the paper's fig. 2
(with the friction compensated at the reference velocity, ``d(q_r_dot)`` adds to
``K_D e`` at rest and the error of case 1b is 1.25 mm; with ``friction="measured"`` it is
the 1.47 mm).  Other readings, simulated on case 1 (arm of :mod:`components.arm`, 12 kg):
``lambda2 = 2`` (zeta 0.22) overshoots the 50 N set-point to 99 N; ``lambda2 = 0.02``
(zeta 2.2) takes 0.44 s instead of 0.05 s to settle within 1 %; ``lambda1 = 20`` with
``lambda2 = 0.2`` (zeta 0.07) does not settle within 3 s, and with ``lambda2 = 0.02``
(zeta 0.22) overshoots to 76 N and gives a 12.5 mm z error in case 1b; ``kD = 40`` gives a
10 mm error in case 1b, ``kD = 4000`` 0.13 mm, far from fig. 2's millimetre scale.

Sign conventions: ``f`` is the force the end effector exerts on the environment (as in
:mod:`components.compliant_surface` and the arm's ``f_ext``).
"""

from dataclasses import dataclass

import numpy as np

from components.checks import finite_vector, integer, real_number, real_numbers, unit_vector

PAPER_GAINS = {"lambda1": 200.0, "lambda2": 0.2, "kD": 400.0}
"""The paper's gains as read from the damaged print: ``lambda1`` [1/s], ``lambda2`` [1/kg],
``kD`` [kg/s]."""

PAPER_SAMPLING_TIME = 0.002
"""The paper's sampling time [s]."""

DEFAULT_GAMMA = 0.02
"""Default adaptation gain ``Gamma = 0.02 I`` (``Gamma^-1 = 50``) in the regressor's
units: the mass estimate then converges with a time constant of about
``kD Gamma / g^2 = 0.08 s`` when the z error is caused by an unknown load."""

MAX_CONDITION_NUMBER = 1e6
"""Default bound on the 2-norm condition number of ``J`` above which a pose is refused
as (near) singular."""

PAYLOAD_MODES = ("compensated", "uncompensated", "adaptive")
FRICTION_MODES = ("reference", "measured", "none")
STATIC_FRICTION_MODELS = ("smooth", "sign")
N_PAYLOAD_PARAMETERS = 10


def _gamma_matrix(Gamma):
    """``Gamma`` as a symmetric positive-definite (10, 10) matrix and its inverse.

    Accepts a scalar (``Gamma I``), 10 diagonal entries or a full matrix.
    """
    label = "adaptation gain Gamma"
    try:
        array = np.array(Gamma, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{label} = {Gamma!r} is not a number, a diagonal of "
                         f"{N_PAYLOAD_PARAMETERS} numbers or a matrix") from None
    p = N_PAYLOAD_PARAMETERS
    if array.ndim == 0:
        matrix = real_number(Gamma, label, minimum=0.0, strict=True) * np.eye(p)
    elif array.shape == (p,):
        matrix = np.diag(real_numbers(Gamma, label, p, minimum=0.0, strict=True))
    elif array.shape == (p, p):
        if not np.all(np.isfinite(array)):
            raise ValueError(f"{label} is out of range: all entries must be finite")
        if not np.allclose(array, array.T, rtol=1e-12, atol=0.0):
            raise ValueError(f"{label} is out of range: it must be symmetric")
        matrix = array.copy()
        if np.linalg.eigvalsh(matrix).min() <= 0.0:
            raise ValueError(f"{label} is out of range: it must be positive definite "
                             f"(smallest eigenvalue {np.linalg.eigvalsh(matrix).min():g})")
    else:
        raise ValueError(f"{label} has shape {array.shape}: expected a scalar, "
                         f"({p},) or ({p}, {p})")
    return matrix, np.linalg.inv(matrix)


def _payload_vector(value, label):
    """Payload parameters from a ``Payload``-like object or a sequence of 10 numbers."""
    if hasattr(value, "parameters"):
        value = value.parameters()
    return finite_vector(value, label, N_PAYLOAD_PARAMETERS)


@dataclass(frozen=True)
class ControllerState:
    """State of the controller between samples.

    Attributes
    ----------
    force_integral : numpy.ndarray, shape (3,)
        ``int(Df) dt`` [N s] up to (excluding) the next sample.
    theta_hat : numpy.ndarray, shape (10,)
        Payload parameter estimate used by the next sample.
    samples : int
        Number of committed samples.
    """

    force_integral: np.ndarray
    theta_hat: np.ndarray
    samples: int = 0


@dataclass(frozen=True)
class ControllerOutput:
    """Result of one controller sample (all arrays of shape (3,) unless stated).

    Attributes
    ----------
    tau : joint torques [N m] to apply over the hold interval.
    e : error vector ``x_dot - r`` [m/s].
    theta_hat : (10,) payload estimate used for ``tau`` (that of this sample).
    Dx : position error ``x - x_d`` [m].
    Df : force error ``f - f_d`` [N].
    r, r_dot : reference velocity [m/s] and acceleration [m/s^2].
    s : joint error ``q_dot - q_r_dot = J^-1 e`` [rad/s].
    q_r_dot, q_r_ddot : joint reference velocity and acceleration.
    x, x_dot : end-effector position [m] and velocity [m/s] from the kinematics.
    force_integral : ``int(Df) dt`` [N s] used for this sample.
    condition_number : 2-norm condition number of ``J(q)``.
    """

    tau: np.ndarray
    e: np.ndarray
    theta_hat: np.ndarray
    Dx: np.ndarray
    Df: np.ndarray
    r: np.ndarray
    r_dot: np.ndarray
    s: np.ndarray
    q_r_dot: np.ndarray
    q_r_ddot: np.ndarray
    x: np.ndarray
    x_dot: np.ndarray
    force_integral: np.ndarray
    condition_number: float


@dataclass(frozen=True)
class Measurement:
    """The state-independent part of a sample (:meth:`PassivityForceController.measure`):
    the checked inputs and what the kinematics and the link terms make of them. The
    outputs sampled from it share its arrays (``Dx``, ``Df``, ``r_dot``, ``x``,
    ``x_dot``).

    Attributes
    ----------
    q, q_dot, f : the joint positions, velocities and the measured force (3,).
    J, J_dot : ``J(q)`` and ``J_dot(q, q_dot)`` (3, 3).
    x, x_dot : end-effector position [m] and velocity [m/s] from the kinematics.
    Dx, Df : position error ``x - x_d`` [m] and force error ``f - f_d`` [N].
    r_motion : ``x_d_dot - lambda1 Dx``, the part of ``r`` (23) without the integral.
    r_dot : reference acceleration (24) [m/s^2].
    B, C, g : the link terms ``B0(q)``, ``C0(q, q_dot)``, ``g0(q)``.
    J_T_f : ``J^T f`` [N m].
    condition_number : 2-norm condition number of ``J(q)``.
    """

    q: np.ndarray
    q_dot: np.ndarray
    f: np.ndarray
    J: np.ndarray
    J_dot: np.ndarray
    x: np.ndarray
    x_dot: np.ndarray
    Dx: np.ndarray
    Df: np.ndarray
    r_motion: np.ndarray
    r_dot: np.ndarray
    B: np.ndarray
    C: np.ndarray
    g: np.ndarray
    J_T_f: np.ndarray
    condition_number: float


class PassivityForceController:
    """Sampled passivity-based parallel force/position controller (eqs. 5, 9, 10, 22-24).

    Parameters
    ----------
    arm_nominal : AnthropomorphicArm
        The controller's model of the arm: its link data (and friction) are taken as
        known; its payload, if any, is the default ``payload_estimate`` of the
        ``"compensated"`` mode.  The link terms come from ``arm_nominal.without_payload()``.
    lambda1 : float
        Position gain [1/s], finite and > 0.
    lambda2 : float
        Force integral gain [1/kg] (i.e. m/(N s^2)), finite and >= 0.
    kD : float
        Damping gain [kg/s] (``K_D = kD I``), finite and > 0.
    fd : float
        Desired normal force [N] (``f_d = fd n``), finite; may be changed per sample.
    normal : sequence of 3 floats
        Plane normal ``n`` (norm > 1e-12, stored normalised).
    dT : float
        Sampling time [s], finite and > 0.
    payload_mode : {"compensated", "uncompensated", "adaptive"}
    payload_estimate : Payload or sequence of 10 floats, optional
        ``"compensated"``: the fixed estimate (default: the nominal arm's payload);
        ``"adaptive"``: the initial estimate (default 0); ``"uncompensated"``: must be
        omitted (the estimate is 0).
    Gamma : float, sequence of 10 floats or (10, 10) array, optional
        Adaptation gain (``"adaptive"`` only; symmetric positive definite; a scalar means
        ``Gamma I``), default :data:`DEFAULT_GAMMA`.
    friction : {"reference", "measured", "none"}
        Friction compensation ``d(q_r_dot)`` (eq. 13, default), ``d(q_dot)`` or none.
    static_friction : {"smooth", "sign"}
        Static-friction model of the compensation: ``"smooth"`` (default) the nominal
        arm's ``smooth_friction`` (``D_s tanh(v / v_s)``, the model its integrator uses),
        ``"sign"`` its ``friction`` (exact ``D_s sgn(v)``).  See the module docstring.
    max_condition_number : float
        Poses with ``cond(J) >`` this bound (default 1e6) are refused.
    force_integral0 : sequence of 3 floats
        Initial ``int(Df) dt`` [N s] (default 0); e.g. ``-lambda1 Dx / lambda2`` starts
        the controller at its equilibrium.
    """

    def __init__(self, arm_nominal, lambda1=PAPER_GAINS["lambda1"],
                 lambda2=PAPER_GAINS["lambda2"], kD=PAPER_GAINS["kD"], fd=0.0,
                 normal=(1.0, 0.0, 0.0), dT=PAPER_SAMPLING_TIME,
                 payload_mode="compensated", payload_estimate=None, Gamma=None,
                 friction="reference", static_friction="smooth",
                 max_condition_number=MAX_CONDITION_NUMBER,
                 force_integral0=(0.0, 0.0, 0.0)):
        self.lambda1 = real_number(lambda1, "position gain lambda1", "1/s", minimum=0.0,
                                   strict=True)
        self.lambda2 = real_number(lambda2, "force gain lambda2", "1/kg", minimum=0.0)
        self.kD = real_number(kD, "damping gain kD", "kg/s", minimum=0.0, strict=True)
        self.fd = real_number(fd, "desired force fd", "N")
        self.dT = real_number(dT, "sampling time dT", "s", minimum=0.0, strict=True)
        self.max_condition_number = real_number(max_condition_number, "max_condition_number",
                                                minimum=0.0, strict=True)
        self.normal = unit_vector(normal, "plane normal n", 3)
        if payload_mode not in PAYLOAD_MODES:
            raise ValueError(f"payload_mode = {payload_mode!r} is not one of {PAYLOAD_MODES}")
        self.payload_mode = payload_mode
        if friction not in FRICTION_MODES:
            raise ValueError(f"friction = {friction!r} is not one of {FRICTION_MODES}")
        self.friction = friction
        if static_friction not in STATIC_FRICTION_MODELS:
            raise ValueError(f"static_friction = {static_friction!r} is not one of "
                             f"{STATIC_FRICTION_MODELS}")
        self.static_friction = static_friction

        self.arm = arm_nominal
        self.links = arm_nominal.without_payload()
        theta0 = np.zeros(N_PAYLOAD_PARAMETERS)
        if payload_mode == "compensated":
            if payload_estimate is None:
                payload = getattr(arm_nominal, "payload", None)
                if payload is None:
                    raise ValueError("payload_estimate is required in payload_mode "
                                     "'compensated' when arm_nominal has no payload")
                payload_estimate = payload
            theta0 = _payload_vector(payload_estimate, "payload_estimate")
        elif payload_mode == "adaptive":
            if payload_estimate is not None:
                theta0 = _payload_vector(payload_estimate, "payload_estimate")
        elif payload_estimate is not None:
            raise ValueError("payload_estimate must be omitted in payload_mode "
                             "'uncompensated' (the estimate is 0)")
        if payload_mode == "adaptive":
            self.Gamma, self.Gamma_inv = _gamma_matrix(DEFAULT_GAMMA if Gamma is None
                                                       else Gamma)
        else:
            if Gamma is not None:
                _gamma_matrix(Gamma)  # validated, unused
            self.Gamma = self.Gamma_inv = None
        self._initial = ControllerState(
            finite_vector(force_integral0, "force_integral0", 3, "N s"), theta0, 0)
        self.state = self._initial

    # -- state ---------------------------------------------------------------
    @property
    def theta_hat(self):
        """Current payload estimate (10,)."""
        return self.state.theta_hat.copy()

    @property
    def force_integral(self):
        """Current ``int(Df) dt`` [N s] (3,)."""
        return self.state.force_integral.copy()

    @property
    def desired_force(self):
        """``f_d = fd n`` [N]."""
        return self.fd * self.normal

    def reset(self):
        """Return to the initial state."""
        self.state = self._initial

    def commit(self, next_state):
        """Make ``next_state`` (from :meth:`evaluate`) the current state."""
        if not isinstance(next_state, ControllerState):
            raise ValueError(f"next_state = {next_state!r} is not a ControllerState")
        self.state = next_state

    # -- one sample ----------------------------------------------------------
    def evaluate(self, q, q_dot, f_measured, x_d, x_d_dot, x_d_ddot, fd=None, state=None):
        """Compute one sample without changing the controller.

        Parameters
        ----------
        q, q_dot : joint positions [rad] and velocities [rad/s], shape (3,).
        f_measured : measured contact force [N] (exerted on the environment), (3,).
        x_d, x_d_dot, x_d_ddot : desired end-effector position, velocity, acceleration.
        fd : float, optional
            Desired normal force [N] for this sample (default: :attr:`fd`).
        state : ControllerState, optional
            State to start from (default: the current state).

        Returns
        -------
        (ControllerOutput, ControllerState)
            The output and the state of the next sample (pass it to :meth:`commit`).

        Raises
        ------
        ValueError
            For non-finite or ill-shaped inputs (naming them), or if ``cond(J(q))``
            exceeds :attr:`max_condition_number`.
        """
        return self.sample(self.measure(q, q_dot, f_measured, x_d, x_d_dot, x_d_ddot, fd),
                           state)

    def measure(self, q, q_dot, f_measured, x_d, x_d_dot, x_d_ddot, fd=None,
                checked=False):
        """The part of a sample that does not depend on the controller state: the
        kinematics at ``q``, the errors ``Dx`` and ``Df``, ``r_dot`` (24) and the link
        terms, from the inputs of :meth:`evaluate` (checked as it does, refusing a pose
        with ``cond(J(q))`` above :attr:`max_condition_number`).

        ``checked=True`` takes inputs already checked (an FMU's checked inputs): float
        arrays of shape (3,), finite, and a finite float ``fd``; they are not checked
        again. :meth:`sample` computes a sample from the result, from any state: the two
        samples of one measurement (the FMU's sample at ``t``, then its outputs at
        ``t + h`` from the committed state, the inputs held) share this work.

        Returns
        -------
        Measurement
        """
        if not checked:
            q = finite_vector(q, "joint positions q", 3, "rad")
            q_dot = finite_vector(q_dot, "joint velocities q_dot", 3, "rad/s")
            f_measured = finite_vector(f_measured, "measured force f_measured", 3, "N")
            x_d = finite_vector(x_d, "desired position x_d", 3, "m")
            x_d_dot = finite_vector(x_d_dot, "desired velocity x_d_dot", 3, "m/s")
            x_d_ddot = finite_vector(x_d_ddot, "desired acceleration x_d_ddot", 3, "m/s^2")
            fd = self.fd if fd is None else real_number(fd, "desired force fd", "N")
        elif fd is None:
            fd = self.fd
        f = f_measured

        J = np.asarray(self.arm.jacobian(q), dtype=float)
        condition = float(np.linalg.cond(J))
        if not condition <= self.max_condition_number:  # also catches inf / nan
            raise ValueError(
                f"Jacobian condition number {condition:g} at q = {q.tolist()} rad is out "
                f"of range: the pose is (near) singular, the bound is "
                f"{self.max_condition_number:g}")
        J_dot = self._jacobian_rate(q, q_dot)
        x = np.asarray(self.arm.forward_kinematics(q), dtype=float)
        x_dot = J @ q_dot

        Dx = x - x_d
        Dx_dot = x_dot - x_d_dot
        Df = f - fd * self.normal
        links = self.links
        return Measurement(
            q=q, q_dot=q_dot, f=f, J=J, J_dot=J_dot, x=x, x_dot=x_dot, Dx=Dx, Df=Df,
            r_motion=x_d_dot - self.lambda1 * Dx,
            r_dot=x_d_ddot - self.lambda1 * Dx_dot - self.lambda2 * Df,            # (24)
            B=links.mass_matrix(q), C=links.coriolis_matrix(q, q_dot), g=links.gravity(q),
            J_T_f=J.T @ f, condition_number=condition)

    def sample(self, measurement, state=None):
        """One sample from a :meth:`measure` result and ``state`` (default: the current
        state), without changing the controller: :meth:`evaluate`'s output and next
        state (eqs. 23, 10, 5, 9, 22 and the rectangle rule of the module docstring).

        Returns
        -------
        (ControllerOutput, ControllerState)
        """
        m = measurement
        state = self.state if state is None else state
        J, q, q_dot = m.J, m.q, m.q_dot
        I = state.force_integral
        r = m.r_motion - self.lambda2 * I                                        # (23)
        e = m.x_dot - r
        q_r_dot = np.linalg.solve(J, r)                                          # (10)
        q_r_ddot = np.linalg.solve(J, m.r_dot - m.J_dot @ q_r_dot)
        s = q_dot - q_r_dot

        theta_hat = state.theta_hat
        Y = np.asarray(self.arm.payload_regressor(q, q_dot, q_r_dot, q_r_ddot), dtype=float)
        tau = (m.B @ q_r_ddot + m.C @ q_r_dot + m.g + Y @ theta_hat
               - J.T @ (self.kD * e) + m.J_T_f)
        if self.friction == "reference":
            tau = tau + self._friction_model(q_r_dot)
        elif self.friction == "measured":
            tau = tau + self._friction_model(q_dot)

        next_theta = theta_hat
        if self.payload_mode == "adaptive":
            next_theta = theta_hat - self.dT * (self.Gamma_inv @ (Y.T @ s))      # (22)
        next_state = ControllerState(I + self.dT * m.Df, next_theta, state.samples + 1)
        output = ControllerOutput(
            tau=tau, e=e, theta_hat=theta_hat.copy(), Dx=m.Dx, Df=m.Df, r=r, r_dot=m.r_dot,
            s=s, q_r_dot=q_r_dot, q_r_ddot=q_r_ddot, x=m.x, x_dot=m.x_dot,
            force_integral=I.copy(), condition_number=m.condition_number)
        return output, next_state

    def step(self, q, q_dot, f_measured, x_d, x_d_dot, x_d_ddot, fd=None):
        """Evaluate one sample and commit it; returns the :class:`ControllerOutput`."""
        output, next_state = self.evaluate(q, q_dot, f_measured, x_d, x_d_dot, x_d_ddot, fd)
        self.commit(next_state)
        return output

    def _friction_model(self, velocity):
        """The nominal friction ``D_v v + D_s sgn(v)`` (``"sign"``) or its regularised form
        ``D_v v + D_s tanh(v / v_s)`` (``"smooth"``, the arm's integrator model)."""
        if self.static_friction == "smooth":
            return np.asarray(self.links.smooth_friction(velocity), dtype=float)
        return np.asarray(self.links.friction(velocity), dtype=float)

    def _jacobian_rate(self, q, q_dot):
        """``J_dot(q, q_dot)`` as a (3, 3) matrix."""
        J_dot = np.asarray(self.arm.jacobian_rate(q, q_dot), dtype=float)
        if J_dot.shape != (3, 3):
            raise ValueError(f"arm.jacobian_rate returned shape {J_dot.shape}: "
                             f"expected (3, 3)")
        return J_dot


@dataclass(frozen=True)
class ClosedLoopResult:
    """Record of :func:`simulate_closed_loop`.

    Sample-rate arrays (one row per controller sample ``t_k = k dT``, ``k = 0..N``; the
    last row is the state at the end, with the output of one more evaluation, not
    committed): ``t``, ``q``, ``q_dot``, ``x``, ``x_dot``, ``f`` (the force the controller
    measured), ``x_d``, ``tau``, ``e``, ``theta_hat``, ``Dx``.  Fine-rate arrays (one row
    per fine step, plus the initial point): ``t_fine``, ``x_fine``, ``x_dot_fine``,
    ``f_fine``.
    """

    t: np.ndarray
    q: np.ndarray
    q_dot: np.ndarray
    x: np.ndarray
    x_dot: np.ndarray
    f: np.ndarray
    x_d: np.ndarray
    tau: np.ndarray
    e: np.ndarray
    theta_hat: np.ndarray
    Dx: np.ndarray
    t_fine: np.ndarray
    x_fine: np.ndarray
    x_dot_fine: np.ndarray
    f_fine: np.ndarray


def simulate_closed_loop(arm, surface, controller, trajectory, duration, q0, q_dot0=None,
                         substeps=1, arm_substeps=1):
    """Multi-rate closed loop: sampled controller, arm and contact at ``dT / substeps``.

    At each sample ``t_k`` the controller reads ``q, q_dot`` and the contact force
    ``f = surface.contact_force(x, x_dot)`` and evaluates ``trajectory.evaluate(t_k)``
    (``x_d, x_d_dot, x_d_ddot, ...``); its torque is held over ``[t_k, t_k + dT]``.  The
    interval is split into ``substeps`` fine steps ``h = dT / substeps``; before each, the
    contact force is recomputed from the arm's state and held over the fine step, as a
    co-simulation of the arm and the surface at the fine rate would do; the arm advances
    with ``arm.step(q, q_dot, tau, f, h, arm_substeps)``.

    Parameters
    ----------
    arm : the plant (e.g. ``AnthropomorphicArm`` with the true payload).
    surface : ``CompliantSurface`` (or anything with ``contact_force(x, v)``).
    controller : ``PassivityForceController`` (stepped from its current state).
    trajectory : ``LineTrajectory`` (or anything with ``evaluate(t)``).
    duration : float
        Simulated time [s], > 0; rounded to a whole number of samples.
    q0, q_dot0 : initial joint state (``q_dot0`` defaults to rest).
    substeps, arm_substeps : int >= 1.

    Returns
    -------
    ClosedLoopResult
    """
    duration = real_number(duration, "duration", "s", minimum=0.0, strict=True)
    substeps = integer(substeps, "substeps")
    arm_substeps = integer(arm_substeps, "arm_substeps")
    dT = controller.dT
    samples = max(1, int(round(duration / dT)))
    h = dT / substeps
    q = finite_vector(q0, "initial joint positions q0", 3, "rad")
    q_dot = (np.zeros(3) if q_dot0 is None
             else finite_vector(q_dot0, "initial joint velocities q_dot0", 3, "rad/s"))

    def contact(q, q_dot):
        x = np.asarray(arm.forward_kinematics(q), dtype=float)
        v = np.asarray(arm.jacobian(q), dtype=float) @ q_dot
        return x, v, np.asarray(surface.contact_force(x, v), dtype=float)

    rows = {name: [] for name in ("t", "q", "q_dot", "x", "x_dot", "f", "x_d", "tau", "e",
                                  "theta_hat", "Dx")}
    x, v, f = contact(q, q_dot)
    fine = {"t_fine": [0.0], "x_fine": [x], "x_dot_fine": [v], "f_fine": [f]}
    for k in range(samples + 1):
        t = k * dT
        x_d, x_d_dot, x_d_ddot = trajectory.evaluate(t)[:3]
        output, next_state = controller.evaluate(q, q_dot, f, x_d, x_d_dot, x_d_ddot)
        for name, value in (("t", t), ("q", q), ("q_dot", q_dot), ("x", x), ("x_dot", v),
                            ("f", f), ("x_d", x_d), ("tau", output.tau), ("e", output.e),
                            ("theta_hat", output.theta_hat), ("Dx", output.Dx)):
            rows[name].append(value)
        if k == samples:
            break
        controller.commit(next_state)
        for i in range(substeps):
            q, q_dot = arm.step(q, q_dot, output.tau, f, h, arm_substeps)
            q, q_dot = np.asarray(q, dtype=float), np.asarray(q_dot, dtype=float)
            x, v, f = contact(q, q_dot)
            for name, value in (("t_fine", t + (i + 1) * h), ("x_fine", x),
                                ("x_dot_fine", v), ("f_fine", f)):
                fine[name].append(value)
    return ClosedLoopResult(**{name: np.array(values) for name, values in rows.items()},
                            **{name: np.array(values) for name, values in fine.items()})
