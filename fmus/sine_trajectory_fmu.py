"""FMU ``SineTrajectory``: ``x_d = offset + A sin(omega t + phase)`` with virtual feedback.

Ports map onto :class:`components.sine_trajectory.SineTrajectory`. As the line trajectory
source, it takes the controller's output back as a virtual force ``f_fb`` (here the tip
PD's torque, network view of Ryu, Kwon & Hannaford) and reports the virtual power
``f_fb v_d`` and the energy it delivered (in the paper's units: torque times tip
velocity, N m^2/s, and N m^2 = L times joules).
"""
from components.sine_trajectory import SineTrajectory as SineModel
from fmus.slave import CosimSlave


class SineTrajectory(CosimSlave):
    """Sinusoidal desired tip motion with virtual feedback input."""

    description = ("Sine trajectory source x_d = offset + A sin(omega t + phase) with virtual "
                   "feedback input and delivered virtual energy")

    def declare_ports(self):
        self.parameter("amplitude", 0.1, "m", "Amplitude A")
        self.parameter("omega", 1.0, "rad/s", "Angular frequency omega", minimum=0.0)
        self.parameter("phase", 0.0, "rad", "Phase")
        self.parameter("offset", 0.0, "m", "Offset")
        self.input("f_fb", 0.0, "N.m", "Virtual feedback effort (the controller's torque)")
        self.output("x_d", "m", "Desired position x_d")
        self.output("v_d", "m/s", "Desired velocity v_d")
        self.output("a_d", "m/s2", "Desired acceleration a_d")
        self.output("virtual_power", "N.m2/s", "Virtual power f_fb v_d", depends_on=("f_fb",))
        self.output("virtual_energy", "N.m2", "Energy delivered against f_fb (f_fb held)")
        self.model = None

    def build_component(self):
        self.model = SineModel(self.v["amplitude"], self.v["omega"], self.v["phase"],
                               self.v["offset"])

    def compute_outputs(self):
        self.v["x_d"], self.v["v_d"], self.v["a_d"] = self.model.evaluate(self.time)
        self.v["virtual_power"] = self.model.virtual_power(self.finite_input("f_fb"), self.time)
        self.v["virtual_energy"] = self.model.virtual_energy

    def advance(self, t, h):
        self.model.advance(self.finite_input("f_fb"), t, h)
