"""FMU ``PassivityForceController``: Siciliano & Villani's passivity-based parallel
force/position controller, with integral force action and an optional adaptive law.

Ports map onto :class:`components.force_control.PassivityForceController` (eqs. 5, 9, 10,
23, 24, adaptive law 22 in joint space), on the nominal arm of :mod:`components.arm`.
One sample per communication step (the paper's 2 ms when the controller runs at a step
multiple of a finer base step): the sample at ``t_n`` is evaluated from the controller
state after sample ``n-1`` and the inputs set last, and committed by the step from
``t_n``; ``dT`` must equal the controller's step. The payload model is ``payload_mode``: compensated (the payload below
is known), uncompensated (ignored) or adaptive (estimated from zero with gain ``Gamma``).
"""
from components.arm import AnthropomorphicArm as ArmModel
from components.arm import PAYLOAD_PARAMETER_NAMES, Payload
from components.force_control import PassivityForceController as Controller
from fmus.block import InvalidValue, vector_names, writer
from fmus.slave import CosimSlave

THETA_UNITS = ("kg", "kg.m", "kg.m", "kg.m", "kg.m2", "kg.m2", "kg.m2", "kg.m2", "kg.m2",
               "kg.m2")
MOTION = (("x_d", "m"), ("v_d", "m/s"), ("a_d", "m/s2"))
INPUTS = ("q", "q_dot", "f") + tuple(name for name, _ in MOTION) + ("f_d",)
#: The outputs of a sample, in the order compute_outputs writes them.
SAMPLE_OUTPUTS = sum((vector_names(name, 3) for name in ("tau", "e", "Dx", "Df")),
                     vector_names("theta_hat", len(PAYLOAD_PARAMETER_NAMES)))
WRITE_SAMPLE_OUTPUTS = writer(SAMPLE_OUTPUTS)


class PassivityForceController(CosimSlave):
    """Joint torques from the measured motion and contact force (parallel control)."""

    description = ("Passivity-based force regulation and motion control (Siciliano & Villani "
                   "1996): integral force action along the plane normal, adaptive payload")
    commits_sample = True  # advance commits the sample evaluated at t

    def declare_ports(self):
        self.parameter("lambda1", 200.0, "1/s", "Position gain lambda1", minimum=1e-12)
        self.parameter("lambda2", 0.2, "1/kg", "Integral force gain lambda2", minimum=0.0)
        self.parameter("kD", 400.0, "kg/s", "Damping gain k_D (K_D = k_D I)", minimum=1e-12)
        self.vector_parameter("n", (1.0, 0.0, 0.0), "1", "Plane normal n (f_d along n)")
        self.parameter("dT", 2e-3, "s", "Sample time (must equal the controller's step)",
                       minimum=1e-9)
        self.choice_parameter("payload_mode", "compensated", "Payload model",
                              ("compensated", "uncompensated", "adaptive"))
        self.parameter("Gamma", 0.02, "1", "Adaptation gain matrix Gamma = Gamma I (adaptive)",
                       minimum=1e-12)
        self.parameter("payload_mass", 12.0, "kg", "Known payload mass (compensated)",
                       minimum=0.0)
        self.vector_parameter("payload_inertia", (0.0475, 0.0475, 0.015), "kg.m2",
                              "Known payload central moments (compensated)", minimum=0.0)
        self.parameter("max_condition_number", 1e6, "1", "Refuse poses with cond(J) above "
                       "this", minimum=1.0)
        # start values: the arm with its wrist at (1, 0, 0) m, elbow up (a regular pose)
        self.vector_input("q", (0.0, 0.5107190074142862, -1.4290801259655663), "rad",
                          "Joint positions")
        self.vector_input("q_dot", (0.0, 0.0, 0.0), "rad/s", "Joint velocities")
        self.vector_input("f", (0.0, 0.0, 0.0), "N", "Measured contact force")
        for name, unit in MOTION:
            start = (1.0, 0.0, 0.0) if name == "x_d" else (0.0, 0.0, 0.0)
            self.vector_input(name, start, unit, f"Desired end-effector {name}")
        self.input("f_d", 0.0, "N", "Desired contact force along n")
        self.vector_output("tau", 3, "N.m", "Joint torques", depends_on=INPUTS)
        self.vector_output("e", 3, "m/s", "Error vector e = x_dot - r", depends_on=INPUTS)
        self.vector_output("Dx", 3, "m", "Position error x - x_d", depends_on=("q", "x_d"))
        self.vector_output("Df", 3, "N", "Force error f - f_d n", depends_on=("f", "f_d"))
        for i, (name, unit) in enumerate(zip(PAYLOAD_PARAMETER_NAMES, THETA_UNITS)):
            self.output(f"theta_hat[{i + 1}]", unit, f"Payload estimate: {name}")
        self.controller = None
        self.measurement = self.pending = None

    def build_component(self):
        payload = Payload(self.v["payload_mass"], (0.0, 0.0, 0.0),
                          tuple(self.vector("payload_inertia", 3)))
        mode = self.v["payload_mode"]
        self.controller = Controller(
            ArmModel(payload=payload if mode == "compensated" else None),
            self.v["lambda1"], self.v["lambda2"], self.v["kD"], 0.0, self.vector("n", 3),
            self.v["dT"], mode, Gamma=self.v["Gamma"] if mode == "adaptive" else None,
            max_condition_number=self.v["max_condition_number"])
        self.measurement = self.pending = None

    def compute_outputs(self):
        # No pending sample: advance committed the last one, and these are the outputs at
        # t + h of its inputs, held (measured then); else the inputs set last are measured.
        if self.pending is None and self.measurement is not None:
            measurement = self.measurement
        else:
            measurement = self.measurement = self.measure()
        output, self.pending = self.controller.sample(measurement)
        WRITE_SAMPLE_OUTPUTS(self.v, (*output.theta_hat.tolist(), *output.tau.tolist(),
                                      *output.e.tolist(), *output.Dx.tolist(),
                                      *output.Df.tolist()))

    def measure(self):
        """The controller's measurement of the inputs (checked: finite, and a desired pose
        that is reachable and not at a kinematic singularity)."""
        values = self.finite_vectors(INPUTS[:-1], 3)
        try:
            self.controller.arm.inverse_kinematics(values[3], max_condition=self.v[
                "max_condition_number"])
        except ValueError as error:
            raise InvalidValue(f"input x_d at t = {self.time:.6g} s: {error}") from None
        return self.controller.measure(*values, fd=self.finite_input("f_d"), checked=True)

    def advance(self, t, h):
        self.check_sample_time(h, what="controller sample time")
        self.controller.commit(self.pending)  # the sample at t is final
        self.pending = None
