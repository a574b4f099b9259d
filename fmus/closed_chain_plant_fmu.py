"""FMU ``ClosedChainPlant``: constrained forward dynamics of a closed-chain mechanism.

``M eta_dd + R = Z^T T + G^T lambda`` with the loop closure enforced
(:class:`components.closed_chain.forward_dynamics.ConstrainedDynamics`), for the mechanism
chosen by ``mechanism`` (see :mod:`fmus.closed_chain_ports` for the ports). The actuator
forces are held over a communication step, with a first-order hold when their rates are
connected (``T + T_dot (t - t_n)``); the step is integrated in ``substeps`` sub-steps.
The mechanism starts at rest in the task pose ``x0``.

Stroke: the prismatic legs (2-RPR: ``zeta1``, ``zeta2``) have the stroke
``zeta_min < zeta <= zeta_max`` (``twoRPR.zeta_min``, ``twoRPR.zeta_max``; the five-bar has
none). The dynamics do not model end stops, so a leg driven beyond them moves on (through
zero length, where ``zeta2 = 0`` is a drive singularity); ``out_of_stroke`` is 1 while a
leg is outside its stroke, and with ``stroke_error = on`` the step that takes a leg out of
it fails instead (the state of the step is not taken).
"""

import numpy as np

from components.closed_chain.forward_dynamics import ConstrainedDynamics
from fmus.closed_chain_ports import (ACTUATOR_UNITS, JOINT_UNITS, RATE_UNITS, build_mechanism,
                                     declare_actuator_ports, declare_mechanism_parameters,
                                     rate_names)
from fmus.block import InvalidValue, beyond, max_abs
from fmus.slave import CosimSlave


ACTUATORS = tuple(ACTUATOR_UNITS)
JOINTS = tuple(JOINT_UNITS)
TASK, TASK_RATES = ("x_P", "y_P", "phi_P"), ("v_xP", "v_yP", "omega_P")
MEASURED = ("closure_residual", "det_A", "singularity_angle", "out_of_stroke")


def output_names(mech) -> tuple:
    """Every output, in the order of :meth:`ClosedChainPlant.compute_outputs`' values:
    the mechanism's joints and rates, the other joints and rates (zero), the task pose
    and velocity, and :data:`MEASURED`."""
    unused = tuple(name for name in JOINTS if name not in mech.joint_names)
    return (mech.joint_names + rate_names(mech.joint_names) + unused + rate_names(unused)
            + TASK + TASK_RATES + MEASURED)


class ClosedChainPlant(CosimSlave):
    """Closed-chain mechanism (2-RPR or five-bar) driven by its actuator forces."""

    description = ("Constrained forward dynamics of a closed-chain mechanism (Ider's 2-RPR or "
                   "five-bar): actuator forces in, joints, task pose and loop closure out")

    def declare_ports(self):
        declare_mechanism_parameters(self)
        self.parameter("x0[1]", 0.8, "m", "Initial task pose: x of the operational point P")
        self.parameter("x0[2]", 0.916, "m", "Initial task pose: y of the operational point P")
        self.parameter("x0[3]", 320 * np.pi / 180, "rad",
                       "Initial task pose: platform orientation (2-RPR only)", -2 * np.pi,
                       2 * np.pi)
        self.integer_parameter("substeps", 2, "RK4 sub-steps per communication step", 1, 10000)
        self.parameter("max_speed", 1e3, "1/s", "Refuse joint rates above this (divergence "
                       "guard; rad/s or m/s)", minimum=0.0)
        self.choice_parameter("stroke_error", "off", "A leg leaving its stroke zeta_min < "
                              "zeta <= zeta_max: off = flag it (out_of_stroke), on = an error "
                              "of the step", ("off", "on"))
        declare_actuator_ports(self, "input")
        for name, unit in JOINT_UNITS.items():
            self.output(name, unit, f"Joint coordinate {name}")
        for name, unit in JOINT_UNITS.items():
            self.output(f"{name}_dot", RATE_UNITS[unit], f"Joint rate d{name}/dt")
        self.output("x_P", "m", "Task: x of the operational point P")
        self.output("y_P", "m", "Task: y of the operational point P")
        self.output("phi_P", "rad", "Task: platform orientation (2-RPR; 0 for the five-bar)")
        self.output("v_xP", "m/s", "Task velocity: dx_P/dt")
        self.output("v_yP", "m/s", "Task velocity: dy_P/dt")
        self.output("omega_P", "rad/s", "Task velocity: dphi_P/dt")
        self.output("closure_residual", "m", "Loop-closure residual max |Phi(eta)|")
        self.output("det_A", "m2", "det A of the force coefficient matrix A^T = [Z^T G^T]")
        self.output("singularity_angle", "rad", "Signed angle, zero at the drive singularity")
        self.output("out_of_stroke", "1", "1 while a prismatic leg is outside its stroke "
                    "zeta_min < zeta <= zeta_max (2-RPR: zeta1, zeta2; five-bar: always 0)")
        self.mechanism = None
        self.dynamics = None
        self.eta = self.eta_d = None
        # Of the state (eta, eta_d): the joints and rates as floats and the legs outside
        # their stroke (what the step found; compute_outputs reports them).
        self.joints = None
        # Per mechanism: the output names and the names of the force inputs and rates.
        self.output_order = self.force_inputs = None

    def build_component(self):
        self.mechanism = mech = build_mechanism(self)
        self.dynamics = ConstrainedDynamics(mech)
        n_task = len(mech.task_names)
        x0 = np.array([self.v[f"x0[{i + 1}]"] for i in range(n_task)])
        self.eta = mech.inverse_kinematics(x0)[0]
        self.eta_d = np.zeros_like(self.eta)
        self.joints = (self.eta.tolist(), self.eta_d.tolist(), mech.stroke_violations(self.eta))
        self.output_order = output_names(mech)
        self.force_inputs = mech.actuator_names + rate_names(mech.actuator_names)

    def advance(self, t, h):
        mech, n = self.mechanism, self.mechanism.n_actuators
        inputs = self.finite_inputs(self.force_inputs)  # the forces, then their rates
        force = inputs[:n]
        eta, eta_d = self.dynamics.step(self.eta, self.eta_d, t, h, force, inputs[n:],
                                        substeps=self.v["substeps"])
        positions, rates = eta.tolist(), eta_d.tolist()
        max_speed = self.v["max_speed"]
        if beyond(max_speed, rates, positions):
            raise InvalidValue(
                f"the motion diverged in the step from t = {t:.6g} s (joint rates "
                f"{np.round(eta_d, 3).tolist()} exceed max_speed = {max_speed:g}); "
                f"actuator forces {dict(zip(mech.actuator_names, force))}")
        outside = mech.stroke_violations(eta)
        if outside and self.v["stroke_error"] == "on":
            raise InvalidValue(
                f"leg {', '.join(f'{name} = {value:.6g} m' for name, value, _, _ in outside)} "
                f"left its stroke {outside[0][2]:g} < zeta <= {outside[0][3]:g} m in the step "
                f"from t = {t:.6g} s (stroke_error = on); actuator forces "
                f"{dict(zip(mech.actuator_names, force))}")
        self.eta, self.eta_d, self.joints = eta, eta_d, (positions, rates, outside)

    def compute_outputs(self):
        mech, eta = self.mechanism, self.eta
        self.finite_inputs(ACTUATORS)
        positions, rates, outside = self.joints
        jacobian = mech.jacobian(eta)
        x = mech.task(eta).tolist()
        v = (mech.gamma_p(eta, jacobian) @ self.eta_d).tolist()
        unused = [0.0] * (len(JOINTS) - len(positions))
        padding = [0.0] * (3 - len(x))
        self.v.update(zip(self.output_order, positions + rates + unused + unused + x + padding
                          + v + padding + [max_abs(mech.closure(eta)),
                                           mech.det_a(eta, jacobian),
                                           float(mech.singularity_angle(eta)),
                                           1.0 if outside else 0.0]))
