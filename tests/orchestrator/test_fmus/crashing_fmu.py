"""Test FMU ``Crashing``: a plain pythonfmu slave whose step from ``crash_at`` does what a
broken FMU does to its host process: ``fault`` 1 a segmentation fault (a read at address
0), 2 ``exit(3)``, 3 a hang (sleeps an hour); 0 nothing. Its output counts its steps."""
import ctypes
import os
import time

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real


class Crashing(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.fault, self.crash_at, self.steps = 0, 0.5, 0.0
        self.register_variable(Integer("fault", causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.fixed))
        self.register_variable(Real("crash_at", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.fixed))
        self.register_variable(Real("steps", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        if current_time >= self.crash_at - 1e-12:
            if self.fault == 1:
                ctypes.string_at(0)
            elif self.fault == 2:
                os._exit(3)
            elif self.fault == 3:
                time.sleep(3600)
        self.steps += 1
        return True
