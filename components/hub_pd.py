"""Collocated hub PD controller of the flexible link (Ryu, Kwon & Hannaford, sec. 4).

    tau = Kp (x_d / L - theta) + Kd (v_d / L - theta_dot)

The desired tip motion ``x_d``, ``v_d`` is mapped to a desired hub angle through the
rigid-link relation ``x = L theta``; the feedback is the hub angle ``theta`` and rate
``theta_dot``, measured where the torque acts (collocated). Torque to hub velocity is
passive, and this PD is a spring and damper between the reference and the hub arc
``y_a = L theta``: in the two-port view of the paper (efforts ``tau``, flows ``v_d`` and
``v_a = L theta_dot``) its observed energy is

    int tau (v_d - v_a) dt = 0.5 L Kp e^2 |_0^t + L Kd int e_dot^2 dt,   e = x_d / L - theta,

so the passivity observer started at ``E(0) = 0.5 L Kp e(0)^2``
(:meth:`HubPD.initial_energy`) never goes negative: the passivity controllers have
nothing to do, unlike with the noncollocated tip PD (:mod:`components.tip_pd`).
"""

from components.checks import real_number


class HubPD:
    """``tau = Kp (x_d / L - theta) + Kd (v_d / L - theta_dot)``.

    Parameters
    ----------
    Kp : float
        Proportional gain [N m/rad], finite and >= 0.
    Kd : float
        Derivative gain [N m s/rad], finite and >= 0.
    L : float
        Link length [m] mapping the desired tip motion to the hub, finite and > 0.
    """

    def __init__(self, Kp, Kd, L):
        self.Kp = real_number(Kp, "gain Kp", "N m/rad", minimum=0.0)
        self.Kd = real_number(Kd, "gain Kd", "N m s/rad", minimum=0.0)
        self.L = real_number(L, "link length L", "m", minimum=0.0, strict=True)

    def hub_error(self, x_d, theta):
        """Hub angle error ``e = x_d / L - theta`` [rad]."""
        return x_d / self.L - theta

    def torque(self, x_d, v_d, theta, theta_dot):
        """Control torque ``tau`` [N m]; non-finite inputs raise ValueError naming them."""
        x_d, v_d = real_number(x_d, "input x_d", "m"), real_number(v_d, "input v_d", "m/s")
        theta = real_number(theta, "input theta", "rad")
        theta_dot = real_number(theta_dot, "input theta_dot", "rad/s")
        return self.Kp * self.hub_error(x_d, theta) + self.Kd * (v_d / self.L - theta_dot)

    def initial_energy(self, x_d0, theta0):
        """``E(0) = 0.5 L Kp e(0)^2`` [N m^2]: the passivity observer's initial energy."""
        error = self.hub_error(x_d0, theta0)
        return 0.5 * self.L * self.Kp * error * error
