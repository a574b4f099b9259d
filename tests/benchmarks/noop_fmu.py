"""Benchmark FMU ``Noop``: a plain pythonfmu slave that does nothing (``y`` is a held copy
of ``u``, taken in ``doStep``). It measures the floor of one FMI call sequence."""
from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class Noop(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = 0.0
        self.y = 0.0
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        self.y = self.u
        return True
