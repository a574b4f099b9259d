"""Test FMU ``ForceDelay``: a one-step delay of a force (``y`` is ``u`` held over the last
step; no direct feedthrough)."""
from fmus.slave import CosimSlave


class ForceDelay(CosimSlave):
    description = "One-step delay of a force: y(t_k) = u(t_{k-1}), y(0) = 0"

    def declare_ports(self):
        self.input("u", 0.0, "N", "Force in")
        self.output("y", "N", "Force in, one step late")
        self.held = 0.0

    def compute_outputs(self):
        self.v["y"] = self.held

    def advance(self, t, h):
        self.held = self.finite_input("u")
