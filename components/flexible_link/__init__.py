"""Single flexible link: hub, Euler-Bernoulli beam and tip payload (Ryu, Kwon & Hannaford).

The plant of the seed's simulations (Kwon & Book 1994): a hub of inertia ``Ih`` driven by
the torque ``tau``, a uniform beam clamped to it and a tip payload (mass ``Me``,
rotational inertia ``Je``), in a horizontal plane.  Modules:

* :mod:`.parameters` -- :class:`FlexibleLinkParameters` (Table 1 defaults, validation);
* :mod:`.modes` -- the boundary-value problems and the assumed clamped-free modes with the
  payload (:class:`CantileverModes`), eqs. (1)-(6);
* :mod:`.model` -- :class:`FlexibleLink`, the assumed-modes model (7)-(12): ``M``, ``C``,
  ``K``, the state space and its exact zero-order-hold discretisation;
* :mod:`.exact` -- :func:`exact_natural_frequencies_hz`, the exact hub-free frequencies
  from the transcendental equation (independent of the assumed modes), and
  :func:`exact_tip_zeros`, the exact real and imaginary zeros of ``tau -> y_tip``.

``python -m components.flexible_link`` prints the frequencies and zeros for both readings
of ``Je``.
"""
from .exact import exact_eigenvalues, exact_natural_frequencies_hz, exact_tip_zeros
from .model import OUTPUT_NAMES, OUTPUT_UNITS, FlexibleLink
from .modes import CantileverModes
from .parameters import (
    JE_AS_PRINTED,
    JE_PLAUSIBLE,
    MAX_MODES,
    TABLE_1_THICKNESS,
    FlexibleLinkParameters,
)

__all__ = [
    "CantileverModes",
    "FlexibleLink",
    "FlexibleLinkParameters",
    "JE_AS_PRINTED",
    "JE_PLAUSIBLE",
    "MAX_MODES",
    "OUTPUT_NAMES",
    "OUTPUT_UNITS",
    "TABLE_1_THICKNESS",
    "exact_eigenvalues",
    "exact_natural_frequencies_hz",
    "exact_tip_zeros",
]
