"""Test FMU ``Mass``: a point mass pushed back by the force it exerts on its load,
``m v' = -f`` (explicit Euler over the step with ``f`` held; no direct feedthrough)."""
from fmus.slave import CosimSlave


class Mass(CosimSlave):
    description = "Point mass m v' = -f (f: the force it exerts on its load)"

    def declare_ports(self):
        self.parameter("m", 1.0, "kg", "Mass", minimum=1e-9)
        self.parameter("v0", 1.0, "m/s", "Initial velocity")
        self.input("f", 0.0, "N", "Force the mass exerts on its load")
        self.output("v", "m/s", "Velocity")
        self.output("energy", "J", "Kinetic energy 0.5 m v^2")
        self.velocity = None

    def build_component(self):
        self.velocity = self.v["v0"]

    def compute_outputs(self):
        self.v["v"] = self.velocity
        self.v["energy"] = 0.5 * self.v["m"] * self.velocity * self.velocity

    def advance(self, t, h):
        self.velocity -= self.finite_input("f") / self.v["m"] * h
