"""Test FMU ``InstantiateFails``: a plain pythonfmu slave whose constructor raises, so
``fmi2Instantiate`` returns NULL (an injected fault)."""
from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class InstantiateFails(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.y = 0.0
        self.register_variable(Real("y", causality=Fmi2Causality.output))
        if kwargs.get("instance_name") != "dummyInstance":  # the builder's own instance
            raise RuntimeError("injected failure in the constructor")

    def do_step(self, current_time, step_size):
        return True
