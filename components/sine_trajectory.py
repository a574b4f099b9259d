"""Sinusoidal desired trajectory with virtual feedback (Ryu, Kwon & Hannaford, sec. 4).

    x_d(t) = offset + A sin(omega t + phase)
    v_d(t) = A omega cos(omega t + phase)
    a_d(t) = -A omega^2 sin(omega t + phase)

The paper's experiment uses ``x_d = 0.1 sin(t)`` (``A = 0.1 m``, ``omega = 1 rad/s``).
As for :mod:`components.line_trajectory`, the source is an ideal flow source in the
network view: the controller output is fed back to it as a virtual force ``f_fb`` and
:class:`components.line_trajectory.VirtualEnergyMeter` accumulates the virtual energy
``f_fb (x_d(t + h) - x_d(t))`` per step (``f_fb`` held over the step).
"""

import math

from components.checks import real_number
from components.line_trajectory import VirtualEnergyMeter


class SineTrajectory:
    """``x_d = offset + A sin(omega t + phase)`` and its derivatives, with a virtual
    energy meter.

    Parameters
    ----------
    amplitude : float
        ``A`` [m], finite (a negative value flips the sign of the motion).
    omega : float
        Angular frequency [rad/s], finite and >= 0.
    phase : float, optional
        Phase [rad], finite (default 0).
    offset : float, optional
        Offset [m], finite (default 0).

    Attributes
    ----------
    meter : VirtualEnergyMeter
        One-coordinate meter of the energy delivered against ``f_fb``.
    """

    def __init__(self, amplitude, omega, phase=0.0, offset=0.0):
        self.amplitude = real_number(amplitude, "amplitude A", "m")
        self.omega = real_number(omega, "angular frequency omega", "rad/s", minimum=0.0)
        self.phase = real_number(phase, "phase", "rad")
        self.offset = real_number(offset, "offset", "m")
        self.meter = VirtualEnergyMeter(1)

    def evaluate(self, t):
        """Desired ``(x_d, v_d, a_d)`` [m, m/s, m/s^2] at time ``t`` [s], as floats."""
        angle = self.omega * real_number(t, "time t", "s") + self.phase
        s, c = math.sin(angle), math.cos(angle)
        A, w = self.amplitude, self.omega
        return self.offset + A * s, A * w * c, -A * w * w * s

    def position(self, t):
        """``x_d(t)`` [m]."""
        return self.evaluate(t)[0]

    def virtual_power(self, f_fb, t):
        """Virtual power ``f_fb v_d(t)`` [W] delivered by the source."""
        return self.meter.power([f_fb], [self.evaluate(t)[1]])

    def advance(self, f_fb, t, h):
        """Add the energy of one step ``[t, t + h]`` with ``f_fb`` held,
        ``f_fb (x_d(t + h) - x_d(t))``; return the accumulated energy [J]."""
        h = real_number(h, "step h", "s", minimum=0.0)
        return self.meter.advance([f_fb], [self.position(t)], [self.position(t + h)])

    @property
    def virtual_energy(self):
        """Energy delivered so far against the virtual feedback [J]."""
        return self.meter.energy
