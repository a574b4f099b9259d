"""Test FMU ``StepRaises``: a plain pythonfmu slave that raises a Python exception in its
third ``doStep``; pythonfmu turns it into ``fmi2Fatal`` and deletes the instance (an
injected fault a master must survive without calling the FMU again)."""
from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class StepRaises(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.steps = 0.0
        self.register_variable(Real("steps", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        if self.steps >= 2:
            raise ZeroDivisionError("injected Python exception in doStep")
        self.steps += 1
        return True
