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
from fmus.block import InvalidValue, all_finite, vector_names
from fmus.slave import CosimSlave

DESIRED = (("x_d", "m"), ("v_d", "m/s"), ("a_d", "m/s2"), ("j_d", "m/s3"))
#: Every actuator output and its rate at zero (a mechanism sets the ones it has).
ACTUATORS_AT_ZERO = dict.fromkeys(tuple(ACTUATOR_UNITS) + rate_names(tuple(ACTUATOR_UNITS)), 0.0)
SINGULAR = vector_names("singular", SINGULARITY_COUNT)
MEASURES = vector_names("singularity_measure", SINGULARITY_COUNT)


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

    def build_component(self):
        self.mechanism = build_mechanism(self)
        self.guess = self.solution = None

    def _task(self, name):
        value = self.finite_elements(name, 2)
        if len(self.mechanism.task_names) == 3:
            return np.array(value + (self.v["phi"] if name == "x_d" else 0.0,))
        return np.array(value)

    def compute_outputs(self):
        mech = self.mechanism
        motion = mech.inverse_kinematics(*(self._task(n) for n, _ in DESIRED), guess=self.guess)
        result = inverse_dynamics(mech, *motion, eps=self.v["eps"], mode=self.v["mode"])
        limit = self.v["force_limit"]
        if not (all_finite(result.T) and all_finite(result.lambda_)) or \
                max(map(abs, result.T.tolist())) > limit:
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
        values = self.v
        values.update(ACTUATORS_AT_ZERO)
        values.update(zip(mech.actuator_names, result.T.tolist()))
        values.update(zip(rate_names(mech.actuator_names), result.T_dot.tolist()))
        values.update(zip(vector_names("lambda", 2), result.lambda_[:2].tolist()))
        values["singularity_angle"] = result.singularity_angle
        values["in_band"] = 1.0 if result.in_band else 0.0
        values["consistency_residual"] = result.consistency_residual
        values["condition_number"] = min(result.condition_number, 1e300)
        for i in range(SINGULARITY_COUNT):
            measured = i < len(result.singular)
            values[SINGULAR[i]] = 1.0 if measured and result.singular[i] else 0.0
            values[MEASURES[i]] = result.singularity_measures[i] if measured else 0.0

    def stepped(self):
        self.guess = self.solution  # follow the branch of the motion, not of start values
