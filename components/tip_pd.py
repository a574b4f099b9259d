"""Tip-position PD controller of the flexible link (Ryu, Kwon & Hannaford, sec. 4).

    tau = Kp (x_d - y) + Kd (v_d - v_e)

``x_d``, ``v_d``: desired tip position and velocity; ``y``, ``v_e``: measured tip
position and velocity (noncollocated feedback).  With ``tau`` a hub torque [N m] and
tip quantities in m and m/s, ``Kp`` is in N m/m and ``Kd`` in N m s/m (the paper uses
``Kp = 30``, ``Kd = 8.0``).  In the network view the PD is a virtual spring and damper
between the moving reference and the tip, so the controller two-port starts with the
energy of the stretched spring, ``E(0) = 0.5 Kp e(0)^2`` (:meth:`TipPD.initial_energy`).
"""

import math


def _finite(value, label, minimum=None, unit=""):
    """Return ``value`` as a finite float (>= ``minimum`` if given), or raise ValueError."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{label} = {value!r} is not a real number") from None
    valid = math.isfinite(number) and (minimum is None or number >= minimum)
    if not valid:
        requirement = "finite" if minimum is None else f"finite and >= {minimum:g}"
        unit = f" {unit}" if unit else ""
        raise ValueError(f"{label} = {number:g}{unit} is out of range: must be {requirement}")
    return number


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
        self.Kp = _finite(Kp, "proportional gain Kp", 0.0, "N m/m")
        self.Kd = _finite(Kd, "derivative gain Kd", 0.0, "N m s/m")

    def torque(self, x_d, v_d, y, v_e):
        """Control torque ``tau`` [N m]; non-finite inputs raise ValueError naming them."""
        x_d = _finite(x_d, "desired tip position x_d")
        v_d = _finite(v_d, "desired tip velocity v_d")
        y = _finite(y, "tip position y")
        v_e = _finite(v_e, "tip velocity v_e")
        return self.Kp * (x_d - y) + self.Kd * (v_d - v_e)

    def initial_energy(self, x_d0, y0):
        """``E(0) = 0.5 Kp (x_d(0) - y(0))^2``: the PO's initial energy."""
        error = _finite(x_d0, "initial desired tip position x_d0") - _finite(
            y0, "initial tip position y0")
        return 0.5 * self.Kp * error * error
