"""Tip-position PD controller of the flexible link (Ryu, Kwon & Hannaford, sec. 4).

    tau = Kp (x_d - y) + Kd (v_d - v_e)

``x_d``, ``v_d``: desired tip position and velocity; ``y``, ``v_e``: measured tip
position and velocity (noncollocated feedback).  With ``tau`` a hub torque [N m] and
tip quantities in m and m/s, ``Kp`` is in N m/m and ``Kd`` in N m s/m (the paper uses
``Kp = 30``, ``Kd = 8.0``).  In the network view the PD is a virtual spring and damper
between the moving reference and the tip, so the controller two-port starts with the
energy of the stretched spring, ``E(0) = 0.5 Kp e(0)^2`` (:meth:`TipPD.initial_energy`).
"""

from components.checks import real_number


class TipPD:
    """``tau = Kp (x_d - y) + Kd (v_d - v_e)``.

    Parameters
    ----------
    Kp : float
        Proportional gain [N m/m], finite and >= 0.
    Kd : float
        Derivative gain [N m s/m], finite and >= 0.
    """

    def __init__(self, Kp, Kd):
        self.Kp = real_number(Kp, "proportional gain Kp", "N m/m", minimum=0.0)
        self.Kd = real_number(Kd, "derivative gain Kd", "N m s/m", minimum=0.0)

    def torque(self, x_d, v_d, y, v_e):
        """Control torque ``tau`` [N m]; non-finite inputs raise ValueError naming them."""
        x_d = real_number(x_d, "desired tip position x_d")
        v_d = real_number(v_d, "desired tip velocity v_d")
        y = real_number(y, "tip position y")
        v_e = real_number(v_e, "tip velocity v_e")
        return self.Kp * (x_d - y) + self.Kd * (v_d - v_e)

    def initial_energy(self, x_d0, y0):
        """``E(0) = 0.5 Kp (x_d(0) - y(0))^2``: the PO's initial energy."""
        error = real_number(x_d0, "initial desired tip position x_d0") - real_number(
            y0, "initial tip position y0")
        return 0.5 * self.Kp * error * error
