"""FMU ``LineTrajectory``: straight-line task-space trajectory source with virtual feedback.

Ports map onto :mod:`components.line_trajectory`: the desired motion
``x_d = x_start + s(t) u`` with a cubic, trapezoidal-velocity or polynomial path profile,
and the virtual feedback force ``f_fb`` (the controller's output fed back to the source,
network view of Ryu, Kwon & Hannaford) with the virtual power ``f_fb . v_d`` and the
energy the source delivers.
"""
from components.line_trajectory import (CubicProfile, LineTrajectory as LineModel,
                                        PolynomialProfile, TrapezoidalProfile,
                                        VirtualEnergyMeter)
from fmus.block import vector_names, writer
from fmus.slave import CosimSlave

CUBIC, TRAPEZOIDAL, POLYNOMIAL = 1, 2, 3
COEFFICIENT_UNITS = ["m", "m/s", "m/s2", "m/s3", "m/s4", "m/s5", "m/s6"]
COORDINATES = 3
#: The outputs, in the order of :meth:`LineTrajectory.compute_outputs`' values.
OUTPUTS = sum((vector_names(name, COORDINATES) for name in ("x_d", "v_d", "a_d", "j_d")),
              ()) + ("s", "s_dot", "virtual_power", "virtual_energy")
WRITE_OUTPUTS = writer(OUTPUTS)


class LineTrajectory(CosimSlave):
    """Straight line in task space, path profile s(t), virtual power bookkeeping."""

    description = ("Straight-line trajectory x_d = x_start + s(t) u (cubic, trapezoidal or "
                   "polynomial s(t)) with virtual feedback force input and delivered energy")

    def declare_ports(self):
        self.vector_parameter("x_start", [0.0] * COORDINATES, "m", "Start point x_start")
        self.vector_parameter("direction", [1.0, 0.0, 0.0], "1",
                              "Line direction u (normalised; must not be zero)")
        self.integer_parameter("profile", CUBIC, "Path profile s(t): 1 = cubic rest-to-rest, "
                               "2 = trapezoidal velocity, 3 = polynomial", CUBIC, POLYNOMIAL)
        self.parameter("length", 0.1, "m", "Path length L (cubic, trapezoidal)", minimum=0.0)
        self.parameter("duration", 1.0, "s", "Motion time T", minimum=1e-9)
        self.parameter("start_time", 0.0, "s", "Time t0 at which the motion starts", minimum=0.0)
        self.parameter("max_velocity", 1.0, "m/s",
                       "Velocity limit v_max of the trapezoidal profile (>= L/T)", minimum=0.0)
        for i, unit in enumerate(COEFFICIENT_UNITS):
            self.parameter(f"coefficient[{i + 1}]", 0.0, unit,
                           f"Polynomial profile: coefficient of (t - t0)^{i} in s(t)")
        self.vector_input("f_fb", [0.0] * COORDINATES, "N",
                          "Virtual feedback force f_fb (controller output fed back)")
        self.vector_output("x_d", COORDINATES, "m", "Desired position x_d")
        self.vector_output("v_d", COORDINATES, "m/s", "Desired velocity v_d")
        self.vector_output("a_d", COORDINATES, "m/s2", "Desired acceleration a_d")
        self.vector_output("j_d", COORDINATES, "m/s3", "Desired jerk j_d")
        self.output("s", "m", "Path coordinate s(t)")
        self.output("s_dot", "m/s", "Path velocity ds/dt")
        self.output("virtual_power", "W", "Virtual power f_fb . v_d", depends_on=("f_fb",))
        self.output("virtual_energy", "J",
                    "Energy delivered by the source: integral of f_fb . v_d (f_fb held)")
        self.trajectory = None
        self.meter = None
        # The motion at the time evaluated_at (x_d, v_d, a_d, j_d and the path values),
        # evaluated once per instant.
        self.evaluated_at = self.motion = None

    def build_component(self):
        kind = self.v["profile"]
        timing = dict(duration=self.v["duration"], start_time=self.v["start_time"])
        if kind == CUBIC:
            profile = CubicProfile(self.v["length"], **timing)
        elif kind == TRAPEZOIDAL:
            profile = TrapezoidalProfile(self.v["length"], max_velocity=self.v["max_velocity"],
                                         **timing)
        else:
            coefficients = [self.v[f"coefficient[{i + 1}]"] for i in range(len(COEFFICIENT_UNITS))]
            profile = PolynomialProfile(coefficients, **timing)
        self.trajectory = LineModel(self.vector("x_start", COORDINATES),
                                    self.vector("direction", COORDINATES), profile)
        self.meter = VirtualEnergyMeter(COORDINATES)
        self.evaluated_at = self.motion = None

    def _motion_at(self, t):
        """:attr:`motion` at ``t``; the trajectory depends on time alone, so it is
        evaluated once per instant, however often a new f_fb asks for the virtual power
        (and the step's end, where the step needs ``x_d``, is where the outputs are)."""
        if self.evaluated_at != t:
            path = self.trajectory.profile.evaluate(t)
            self.motion = (*self.trajectory.along(path), path)
            self.evaluated_at = t
        return self.motion

    def compute_outputs(self):
        x_d, v_d, a_d, j_d, path = self._motion_at(self.time)
        power = self.meter.power(self.finite_elements("f_fb", COORDINATES), v_d)
        WRITE_OUTPUTS(self.v, (*x_d.tolist(), *v_d.tolist(), *a_d.tolist(), *j_d.tolist(),
                               float(path[0]), float(path[1]), power,
                               self.meter.energy))  # float arrays

    def advance(self, t, h):
        # x_d at t: the one evaluated at the end of the last step if t is that time (not
        # at t = 0, where the host's 0.0 or -0.0 may not be the zero evaluated)
        x_before = (self.motion[0] if self.evaluated_at == t != 0.0
                    else self.trajectory.position(t))
        x_after = self._motion_at(t + h)[0]
        self.meter.advance(self.finite_elements("f_fb", COORDINATES), x_before, x_after)
