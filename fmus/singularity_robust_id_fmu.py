"""FMU ``SingularityRobustID``: Ider's singularity-robust inverse dynamics along a task motion.

From the desired motion of the operational point (position, velocity, acceleration and
jerk of ``x_P, y_P``, e.g. from ``LineTrajectory``; the 2-RPR platform keeps the constant
orientation ``phi``) the FMU solves the inverse kinematics to jerk level
(:meth:`~components.closed_chain.mechanism.ClosedChainMechanism.inverse_kinematics`,
following the assembly branch from the previous solution) and the inverse dynamics
(:func:`components.closed_chain.inverse_dynamics.inverse_dynamics`): eq. (8), or inside
``|singularity angle| <= eps`` the full-rank system (22) with the jerk-level modified
equation. It outputs the actuator forces and their rates (for a first-order hold in the
plant), the constraint forces, the singularity angle, an in-band flag and the
consistency residual. Forces beyond ``force_limit`` (the trajectory violates the
consistency condition) are an error, reported instead of passing on unbounded values.

Every drive singularity of the mechanism is flagged, not only the one the band handles:
``det A = det_a_scale * prod mu_i`` (see
:meth:`~components.closed_chain.mechanism.ClosedChainMechanism.drive_singularity_measures`),
``singularity_measure[i] = mu_i`` and ``singular[i] = 1`` while ``|mu_i| <= sin(eps)``.
2-RPR: ``[1]`` is ``sin(theta2 - theta3) = 0`` (B, D, C collinear, both cases; the band
handles ``theta2 = theta3 + pi``), ``[2]`` is ``zeta2 = 0`` (measure ``zeta2 / b``);
five-bar: ``[1]`` is ``sin(theta1 + theta3 - theta2 - theta4) = 0`` (the band handles the
stretched alignment), ``[2]`` stays 0. A flag with ``in_band = 0`` is a singularity the
modified equation does not cover.
"""

import numpy as np

from components.closed_chain.inverse_dynamics import inverse_dynamics
from fmus.closed_chain_ports import (ACTUATOR_UNITS, SINGULARITY_COUNT, build_mechanism,
                                     declare_actuator_ports, declare_mechanism_parameters,
                                     declare_singularity_ports, rate_names)
from fmus.block import InvalidValue, beyond, vector_names
from fmus.slave import CosimSlave

DESIRED = (("x_d", "m"), ("v_d", "m/s"), ("a_d", "m/s2"), ("j_d", "m/s3"))
DESIRED_NAMES = tuple(name for name, _ in DESIRED)
ACTUATORS = tuple(ACTUATOR_UNITS)
SOLVED = ("lambda[1]", "lambda[2]", "singularity_angle", "in_band", "consistency_residual",
          "condition_number")
SINGULAR = vector_names("singular", SINGULARITY_COUNT)
MEASURES = vector_names("singularity_measure", SINGULARITY_COUNT)


def output_names(mech) -> tuple:
    """Every output, in the order of :meth:`SingularityRobustID.compute_outputs`' values:
    the mechanism's actuator forces and rates, the other actuators' (zero), :data:`SOLVED`,
    :data:`SINGULAR` and :data:`MEASURES`."""
    unused = tuple(name for name in ACTUATORS if name not in mech.actuator_names)
    return (mech.actuator_names + rate_names(mech.actuator_names) + unused + rate_names(unused)
            + SOLVED + SINGULAR + MEASURES)


class SingularityRobustID(CosimSlave):
    """Actuator forces of a closed-chain mechanism along a desired task motion."""

    description = ("Singularity-robust inverse dynamics (Ider): actuator forces along a task "
                   "motion through a drive singularity, jerk-level modified equation in a band")
    memoryless = True  # outputs from the inputs and parameters alone

    def declare_ports(self):
        declare_mechanism_parameters(self)
        self.parameter("phi", 320 * np.pi / 180, "rad",
                       "Constant platform orientation of the task (2-RPR)", -2 * np.pi, 2 * np.pi)
        self.parameter("eps", 0.5 * np.pi / 180, "rad",
                       "Half-width of the band |singularity angle| <= eps of the modified "
                       "equation", minimum=1e-9, maximum=np.pi)
        self.choice_parameter("mode", "robust", "robust: modified equation in the band; "
                              "plain: eq. (8) everywhere", ("robust", "plain"))
        self.parameter("force_limit", 1e4, "N", "Largest admissible |actuator force| "
                       "(torques in N.m against the same number)", minimum=0.0)
        for name, unit in DESIRED:
            start = [0.8, 0.916] if name == "x_d" else [0.0, 0.0]  # the paper's P0
            self.vector_input(name, start, unit, f"Desired {name[0]}-level motion of P")
        every = tuple(name for name, _ in DESIRED)
        declare_actuator_ports(self, "output", depends_on=every)
        for i in (1, 2):
            self.output(f"lambda[{i}]", "N", f"Cut-joint constraint force lambda_{i}",
                        depends_on=every)
        self.output("singularity_angle", "rad", "Signed angle, zero at the drive singularity",
                    depends_on=("x_d",))
        self.output("in_band", "1", "1 while the modified equation is used", depends_on=("x_d",))
        self.output("consistency_residual", "N.m", "c^T (M eta_dd + R) (eq. 46)",
                    depends_on=every)
        self.output("condition_number", "1", "Condition number of the solved system",
                    depends_on=("x_d",))
        declare_singularity_ports(self, depends_on=("x_d",))
        self.mechanism = None
        self.guess = self.solution = None
        self.output_order = None  # per mechanism: the output names (output_names)

    def build_component(self):
        self.mechanism = build_mechanism(self)
        self.guess = self.solution = None
        self.output_order = output_names(self.mechanism)

    def _desired_motion(self) -> np.ndarray:
        """The inputs x_d, v_d, a_d, j_d as the rows of the task motion (the 2-RPR's with
        the platform orientation phi, its rates zero), refusing NaN and Inf."""
        x = self.finite_vector_elements(DESIRED_NAMES, 2)
        if len(self.mechanism.task_names) == 3:
            x = (x[0], x[1], self.v["phi"], x[2], x[3], 0.0, x[4], x[5], 0.0, x[6], x[7], 0.0)
        return np.array(x).reshape(len(DESIRED), -1)

    def compute_outputs(self):
        mech = self.mechanism
        motion = mech.inverse_kinematics(*self._desired_motion(), guess=self.guess)
        result = inverse_dynamics(mech, *motion, eps=self.v["eps"], mode=self.v["mode"])
        limit = self.v["force_limit"]
        T, lambda_ = result.T.tolist(), result.lambda_.tolist()
        if beyond(limit, T, lambda_):
            forces = dict(zip(mech.actuator_names, result.T))
            worst = max(forces, key=lambda n: abs(forces[n]))
            detected = [s.condition for s, flag in zip(mech.drive_singularities, result.singular)
                        if flag]
            where = (f"at the drive singularity {' and '.join(detected)}"
                     + ("" if result.in_band else " (outside the band of the modified equation)")
                     if detected else "at the drive singularity")
            raise InvalidValue(
                f"actuator force {worst} = {forces[worst]:.6g} {ACTUATOR_UNITS[worst]} at "
                f"t = {self.time:.6g} s exceeds force_limit = {limit:g} (singularity angle "
                f"{np.degrees(result.singularity_angle):.4g} deg, consistency residual "
                f"{result.consistency_residual:.4g}): the trajectory violates the "
                f"consistency condition {where}")
        self.solution = motion[0]  # pending: a get changes no state
        unused = [0.0] * (len(ACTUATORS) - len(T))
        unmeasured = [0.0] * (SINGULARITY_COUNT - len(result.singular))
        self.v.update(zip(self.output_order, T + result.T_dot.tolist() + unused + unused
                          + lambda_[:2]
                          + [result.singularity_angle, 1.0 if result.in_band else 0.0,
                             result.consistency_residual, min(result.condition_number, 1e300)]
                          + [1.0 if flag else 0.0 for flag in result.singular] + unmeasured
                          + list(result.singularity_measures) + unmeasured))

    def stepped(self):
        self.guess = self.solution  # follow the branch of the motion, not of start values
