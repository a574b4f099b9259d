"""FMU ``AnthropomorphicArm``: 3-DOF anthropomorphic arm with friction and a payload.

Ports map onto :class:`components.arm.AnthropomorphicArm` (the data set is documented in
:mod:`components.arm.parameters`): joint torques and the contact force the end effector
exerts on the environment in (``B q_dd + C q_d + d + g = tau - J^T f_ext``), joints, end-
effector position and velocity out. Viscous and static friction and the payload are
parameters; the arm starts at rest with the end effector at ``x0`` (elbow up). Each
communication step is integrated with ``substeps`` RK4 sub-steps (more when the
regularised static friction needs them).
"""
from components.arm import AnthropomorphicArm as ArmModel
from components.arm import ArmParameters, Payload
from fmus.block import vector_names, writer
from fmus.slave import CosimSlave

#: The outputs, in the order compute_outputs writes them.
OUTPUTS = sum((vector_names(name, 3) for name in ("q", "q_dot", "x", "v")),
              ()) + ("condition_number",)
WRITE_OUTPUTS = writer(OUTPUTS)


class AnthropomorphicArm(CosimSlave):
    """The first three joints of an anthropomorphic arm, in contact through f_ext."""

    description = ("3-DOF anthropomorphic arm (zero shoulder offsets) with viscous and static "
                   "joint friction and a payload: torques and contact force in, motion out")

    def declare_ports(self):
        defaults = ArmParameters()
        self.vector_parameter("Dv", defaults.Dv, "N.m.s", "Viscous joint friction", minimum=0.0)
        self.vector_parameter("Ds", defaults.Ds, "N.m", "Static (Coulomb) joint friction",
                              minimum=0.0)
        self.parameter("payload_mass", 12.0, "kg", "Payload mass (0: no payload)", minimum=0.0)
        self.vector_parameter("payload_com", (0.0, 0.0, 0.0), "m",
                              "Payload centre of mass in the end-effector frame")
        self.vector_parameter("payload_inertia", (0.0475, 0.0475, 0.015), "kg.m2",
                              "Payload central principal moments (z along the forearm)",
                              minimum=0.0)
        self.vector_parameter("x0", (1.0, 0.0, 0.0), "m", "Initial end-effector position "
                              "(at rest, elbow up)")
        self.integer_parameter("substeps", 4, "RK4 sub-steps per communication step", 1, 100000)
        self.vector_input("tau", (0.0, 0.0, 0.0), "N.m", "Joint torques")
        self.vector_input("f_ext", (0.0, 0.0, 0.0), "N",
                          "Force the end effector exerts on the environment")
        self.vector_output("q", 3, "rad", "Joint positions")
        self.vector_output("q_dot", 3, "rad/s", "Joint velocities")
        self.vector_output("x", 3, "m", "End-effector position")
        self.vector_output("v", 3, "m/s", "End-effector velocity")
        self.output("condition_number", "1", "Condition number of the Jacobian")
        self.arm = None
        self.q = self.q_dot = None

    def build_component(self):
        parameters = ArmParameters(Dv=tuple(self.vector("Dv", 3)), Ds=tuple(self.vector("Ds", 3)))
        payload = Payload(self.v["payload_mass"], tuple(self.vector("payload_com", 3)),
                          tuple(self.vector("payload_inertia", 3)))
        self.arm = ArmModel(parameters, payload)
        try:
            self.q = tuple(self.arm.inverse_kinematics(self.vector("x0", 3)).tolist())
        except ValueError as error:
            raise ValueError(f"parameter x0: {error}") from None
        self.q_dot = (0.0, 0.0, 0.0)

    def advance(self, t, h):
        state = self.arm.advance(self.q, self.q_dot, self.finite_elements("tau", 3),
                                 self.finite_elements("f_ext", 3), h, self.v["substeps"])
        self.q, self.q_dot = state[:3], state[3:]

    def compute_outputs(self):
        self.finite_elements("tau", 3), self.finite_elements("f_ext", 3)
        x, v, condition = self.arm.task_motion(self.q, self.q_dot)
        WRITE_OUTPUTS(self.v, (*self.q, *self.q_dot, *x.tolist(), *v.tolist(), condition))
