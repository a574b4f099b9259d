"""FMU ``HubPDController``: collocated hub PD ``tau = Kp (x_d/L - theta) + Kd (v_d/L - theta_dot)``.

Ports map onto :class:`components.hub_pd.HubPD` (Ryu, Kwon & Hannaford): the desired tip
motion in, the hub angle and rate as feedback, the hub torque out. It replaces the
noncollocated ``TipPDController`` in the flexible-link loop (scenario ``flexlink-hubpd``).
"""
from components.hub_pd import HubPD
from fmus.slave import CosimSlave

INPUTS = ("x_d", "v_d", "theta", "theta_dot")


class HubPDController(CosimSlave):
    """PD on the hub angle error, torque at the hub (collocated)."""

    description = "Collocated hub PD controller tau = Kp (x_d/L - theta) + Kd (v_d/L - theta_dot)"
    memoryless = True  # outputs from the inputs and parameters alone

    def declare_ports(self):
        self.parameter("Kp", 35.814, "N.m/rad", "Proportional gain on the hub angle error",
                       minimum=0.0)
        self.parameter("Kd", 9.5504, "N.m.s/rad", "Derivative gain on the hub rate error",
                       minimum=0.0)
        self.parameter("L", 1.1938, "m", "Link length mapping the desired tip motion to the "
                       "hub angle x_d / L", minimum=1e-6)
        self.input("x_d", 0.0, "m", "Desired tip position")
        self.input("v_d", 0.0, "m/s", "Desired tip velocity")
        self.input("theta", 0.0, "rad", "Measured hub angle")
        self.input("theta_dot", 0.0, "rad/s", "Measured hub angular velocity")
        self.output("tau", "N.m", "Hub torque", depends_on=INPUTS)
        self.output("error", "rad", "Hub angle error x_d / L - theta",
                    depends_on=("x_d", "theta"))
        self.controller = None

    def build_component(self):
        self.controller = HubPD(self.v["Kp"], self.v["Kd"], self.v["L"])

    def compute_outputs(self):
        x_d, v_d, theta, theta_dot = self.finite_inputs(INPUTS)
        self.v["tau"] = self.controller.torque(x_d, v_d, theta, theta_dot)
        self.v["error"] = self.controller.hub_error(x_d, theta)
