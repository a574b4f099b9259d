"""Test FMU ``Sampler``: holds the input it was stepped with (no direct feedthrough)."""
from fmus.slave import CosimSlave


class Sampler(CosimSlave):
    description = "Test sampler: output = the input held over the last step"

    def declare_ports(self):
        self.input("u", 0.0, "m", "Sampled input")
        self.output("sampled", "m", "Input held over the last step")
        self.held = 0.0

    def compute_outputs(self):
        self.v["sampled"] = self.held

    def advance(self, t, h):
        self.held = self.v["u"]
