"""Frictionless, elastically compliant plane (Siciliano & Villani 1996).

The environment is modelled as a plane through the rest point ``x_o`` with unit
normal ``n``, which resists penetration with the stiffness matrix

    K = k n n^T,        f = K (x - x_o),

so only the normal component of the deformation is opposed (no friction) and the
surface is compliant along ``n`` alone.  The contact is unilateral: the plane
pushes, it never pulls, so ``f = 0`` while the point is outside.  An optional
normal damping ``c`` adds ``c n n^T v`` while in contact.

Sign convention
---------------
``f`` is the force the contact point exerts *on the environment*; the environment
pushes back on the manipulator with ``-f``, as in the paper's task-space model
``B(x) x_ddot + n(x, x_dot) = u - f``.  Hence ``f . v`` is the power delivered
into the surface.
"""

from typing import NamedTuple

import numpy as np

from components.checks import finite_vector, real_number, unit_vector


class Contact(NamedTuple):
    """Everything the surface gives at one instant (see :meth:`CompliantSurface.contact`)."""

    force: np.ndarray     #: f [N] on the surface, shape (3,)
    penetration: float    #: delta = n . (x - x_o) [m], positive in contact
    power: float          #: f . v [W] into the surface
    stored_energy: float  #: k delta^2 / 2 [J] in contact, else 0


class CompliantSurface:
    """Unilateral, frictionless compliant plane ``f = k n n^T (x - x_o)``.

    Parameters
    ----------
    stiffness : float
        Normal stiffness ``k`` [N/m], finite and >= 0.
    normal : sequence of 3 floats
        Normal ``n`` of the undeformed plane, pointing from free space into the
        environment (penetration is motion along ``+n``).  Finite, with norm
        > 1e-12; stored normalised as :attr:`normal`.
    rest_point : sequence of 3 floats
        Any point ``x_o`` [m] of the undeformed plane.
    damping : float, optional
        Normal damping ``c`` [N s/m], finite and >= 0 (default 0).
    """

    def __init__(self, stiffness, normal, rest_point, damping=0.0):
        self.stiffness = real_number(stiffness, "stiffness k", "N/m", minimum=0.0)
        self.damping = real_number(damping, "damping c", "N s/m", minimum=0.0)
        self.normal = unit_vector(normal, "normal n", 3)
        self.rest_point = finite_vector(rest_point, "rest_point x_o", 3)

    def penetration(self, x):
        """Normal deformation ``delta = n . (x - x_o)`` [m]; positive when penetrating.

        Parameters
        ----------
        x : sequence of 3 floats
            Position of the contact point [m].
        """
        return float(self.normal @ (finite_vector(x, "position x", 3) - self.rest_point))

    def contact_force(self, x, v=None):
        """Force ``f`` [N] the contact point exerts on the surface.

        Implements ``f = n max(0, k delta + c delta_dot)`` for ``delta > 0`` and
        ``f = 0`` otherwise, with ``delta = n . (x - x_o)`` and
        ``delta_dot = n . v``.  For ``c = 0`` this is the paper's
        ``f = k n n^T (x - x_o)`` inside the surface.  The clipping at zero keeps
        the contact unilateral: when the point leaves faster than the surface
        relaxes, the damper would otherwise pull it back into the surface.

        Parameters
        ----------
        x : sequence of 3 floats
            Position of the contact point [m].
        v : sequence of 3 floats, optional
            Velocity of the contact point [m/s]; ``None`` means at rest.

        Returns
        -------
        numpy.ndarray, shape (3,)
            The force; all zeros when not in contact.
        """
        delta = self.penetration(x)
        delta_dot = 0.0 if v is None else float(self.normal @ finite_vector(v, "velocity v", 3))
        return self._force(delta, delta_dot)

    def _force(self, delta, delta_dot):
        """``n max(0, k delta + c delta_dot)`` for ``delta > 0``, else zero (see
        :meth:`contact_force`)."""
        if delta <= 0.0:
            return np.zeros(3)
        magnitude = self.stiffness * delta + self.damping * delta_dot
        if magnitude <= 0.0:
            return np.zeros(3)
        return magnitude * self.normal

    def _energy(self, delta):
        """``k delta^2 / 2`` for ``delta > 0``, else 0 (see :meth:`stored_energy`)."""
        return 0.5 * self.stiffness * delta**2 if delta > 0.0 else 0.0

    def contact_power(self, x, v):
        """Power ``P = f . v`` [W] delivered into the surface.

        Parameters
        ----------
        x : sequence of 3 floats
            Position of the contact point [m].
        v : sequence of 3 floats
            Velocity of the contact point [m/s].
        """
        return float(self.contact_force(x, v) @ finite_vector(v, "velocity v", 3))

    def stored_energy(self, x):
        """Elastic energy ``E = k delta^2 / 2`` [J] for ``delta > 0``, else 0.

        ``contact_force(x)`` (without damping) is the gradient of this energy.

        Parameters
        ----------
        x : sequence of 3 floats
            Position of the contact point [m].
        """
        return self._energy(self.penetration(x))

    def contact(self, x, v):
        """Force, penetration, power and stored energy at one instant, the inputs checked
        and the deformation computed once (what :meth:`contact_force`,
        :meth:`penetration`, :meth:`contact_power` and :meth:`stored_energy` give, alike
        to the last bit).

        Parameters
        ----------
        x, v : sequences of 3 floats
            Position [m] and velocity [m/s] of the contact point.

        Returns
        -------
        Contact
        """
        x = finite_vector(x, "position x", 3)
        v = finite_vector(v, "velocity v", 3)
        delta = float(self.normal @ (x - self.rest_point))
        force = self._force(delta, float(self.normal @ v))
        return Contact(force, delta, float(force @ v), self._energy(delta))
