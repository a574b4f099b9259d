"""Test FMU ``Spring``: an ideal spring driven by a velocity, ``f = k x``, ``x' = v``
(``x`` advanced exactly with ``v`` held over the step; ``f`` has no direct feedthrough)."""
from fmus.slave import CosimSlave


class Spring(CosimSlave):
    description = "Ideal spring f = k x driven by the velocity v (x advanced exactly)"

    def declare_ports(self):
        self.parameter("k", 100.0, "N/m", "Stiffness", minimum=0.0)
        self.parameter("x0", 0.0, "m", "Initial elongation")
        self.input("v", 0.0, "m/s", "Velocity of the driven end")
        self.output("f", "N", "Spring force (on the spring, positive in extension)")
        self.output("x", "m", "Elongation")
        self.output("energy", "J", "Stored energy 0.5 k x^2")
        self.x = None

    def build_component(self):
        self.x = self.v["x0"]

    def compute_outputs(self):
        self.v["f"] = self.v["k"] * self.x
        self.v["x"] = self.x
        self.v["energy"] = 0.5 * self.v["k"] * self.x * self.x

    def advance(self, t, h):
        self.x += self.finite_input("v") * h
