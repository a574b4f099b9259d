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
from fmus.block import InvalidValue, all_finite, max_abs
from fmus.slave import CosimSlave


ACTUATORS = tuple(ACTUATOR_UNITS)
#: Every joint output and its rate at zero (a mechanism sets the ones it has).
JOINTS_AT_ZERO = dict.fromkeys(tuple(JOINT_UNITS) + rate_names(tuple(JOINT_UNITS)), 0.0)
TASK, TASK_RATES = ("x_P", "y_P", "phi_P"), ("v_xP", "v_yP", "omega_P")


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

    def build_component(self):
        self.mechanism = build_mechanism(self)
        self.dynamics = ConstrainedDynamics(self.mechanism)
        n_task = len(self.mechanism.task_names)
        x0 = np.array([self.v[f"x0[{i + 1}]"] for i in range(n_task)])
        self.eta = self.mechanism.inverse_kinematics(x0)[0]
        self.eta_d = np.zeros_like(self.eta)

    def _actuator_inputs(self):
        names = self.mechanism.actuator_names
        return np.array(self.finite_inputs(names)), np.array(self.finite_inputs(rate_names(names)))

    def advance(self, t, h):
        force, rate = self._actuator_inputs()
        eta, eta_d = self.dynamics.step(self.eta, self.eta_d, t, h, force, rate,
                                        substeps=self.v["substeps"])
        if not (all_finite(eta) and all_finite(eta_d)) or \
                max_abs(eta_d) > self.v["max_speed"]:
            raise InvalidValue(
                f"the motion diverged in the step from t = {t:.6g} s (joint rates "
                f"{np.round(eta_d, 3).tolist()} exceed max_speed = {self.v['max_speed']:g}); "
                f"actuator forces {dict(zip(self.mechanism.actuator_names, force.tolist()))}")
        outside = self.mechanism.stroke_violations(eta)
        if outside and self.v["stroke_error"] == "on":
            raise InvalidValue(
                f"leg {', '.join(f'{name} = {value:.6g} m' for name, value, _, _ in outside)} "
                f"left its stroke {outside[0][2]:g} < zeta <= {outside[0][3]:g} m in the step "
                f"from t = {t:.6g} s (stroke_error = on); actuator forces "
                f"{dict(zip(self.mechanism.actuator_names, force.tolist()))}")
        self.eta, self.eta_d = eta, eta_d

    def compute_outputs(self):
        mech, eta, eta_d, values = self.mechanism, self.eta, self.eta_d, self.v
        self.finite_inputs(ACTUATORS)
        values.update(JOINTS_AT_ZERO)
        values.update(zip(mech.joint_names, eta.tolist()))
        values.update(zip(rate_names(mech.joint_names), eta_d.tolist()))
        x, v = mech.task(eta).tolist(), (mech.gamma_p(eta) @ eta_d).tolist()
        values.update(zip(TASK, x + [0.0] * (3 - len(x))))
        values.update(zip(TASK_RATES, v + [0.0] * (3 - len(v))))
        self.v["closure_residual"] = max_abs(mech.closure(eta))
        self.v["det_A"] = mech.det_a(eta)
        self.v["singularity_angle"] = float(mech.singularity_angle(eta))
        self.v["out_of_stroke"] = 1.0 if mech.stroke_violations(eta) else 0.0
