"""FMU ``TipPDController``: noncollocated tip PD ``tau = Kp (x_d - y) + Kd (v_d - v_e)``.

Ports map onto :class:`components.tip_pd.TipPD` (Ryu, Kwon & Hannaford). ``Kp`` is in
N m per m of tip error (declared ``N``), ``Kd`` in N m per m/s (declared ``N.s``).
"""
from components.tip_pd import TipPD
from fmus.slave import CosimSlave

INPUTS = ("x_d", "v_d", "y", "v_e")


class TipPDController(CosimSlave):
    """PD on the tip position error, torque at the hub."""

    description = "Tip PD controller tau = Kp (x_d - y) + Kd (v_d - v_e)"
    memoryless = True  # outputs from the inputs and parameters alone

    def declare_ports(self):
        self.parameter("Kp", 30.0, "N", "Proportional gain (N m per m of tip error)",
                       minimum=0.0)
        self.parameter("Kd", 8.0, "N.s", "Derivative gain (N m per m/s)", minimum=0.0)
        self.input("x_d", 0.0, "m", "Desired tip position")
        self.input("v_d", 0.0, "m/s", "Desired tip velocity")
        self.input("y", 0.0, "m", "Measured tip position")
        self.input("v_e", 0.0, "m/s", "Measured tip velocity")
        self.output("tau", "N.m", "Hub torque", depends_on=INPUTS)
        self.output("error", "m", "Tip position error x_d - y", depends_on=("x_d", "y"))
        self.controller = None

    def build_component(self):
        self.controller = TipPD(self.v["Kp"], self.v["Kd"])

    def compute_outputs(self):
        x_d, v_d, y, v_e = self.finite_inputs(INPUTS)
        self.v["tau"] = self.controller.torque(x_d, v_d, y, v_e)
        self.v["error"] = x_d - y
