"""Test FMU ``Probe``: records what the master did to it (steps, step sizes, inputs).

Built on the package's slave base. Outputs: ``sampled`` (the input held over the last
step; no feedthrough), ``echo`` (the input now; direct feedthrough), ``steps`` (doStep
count), ``last_step`` (size of the last step), ``step_start`` (the communication point the
master passed to the last doStep). With
``fail_at >= 0`` the step starting at or after ``fail_at`` fails (an injected error).
"""
from fmus.slave import CosimSlave


class Probe(CosimSlave):
    description = "Test probe: records steps, step sizes and inputs"

    def declare_ports(self):
        self.parameter("fail_at", -1.0, "s", "Inject a failure in the step starting at this "
                       "time (negative: never)", minimum=-1.0)
        self.input("u", 0.0, "m", "Probed input")
        self.output("sampled", "m", "Input held over the last step")
        self.output("echo", "m", "Input now (direct feedthrough)", depends_on=("u",))
        self.output("steps", "1", "Number of doStep calls")
        self.output("last_step", "s", "Size of the last step")
        self.output("step_start", "s", "Communication point passed to the last doStep")
        self.count = 0
        self.held = 0.0
        self.step = 0.0
        self.start = 0.0

    def compute_outputs(self):
        self.v["sampled"] = self.held
        self.v["echo"] = self.v["u"]
        self.v["steps"] = float(self.count)
        self.v["last_step"] = self.step
        self.v["step_start"] = self.start

    def advance(self, t, h):
        if 0.0 <= self.v["fail_at"] <= t + 1e-12:
            raise ValueError(f"injected failure in the step from t = {t:.6g} s")
        self.count += 1
        self.held = self.v["u"]
        self.step = h
        self.start = t
