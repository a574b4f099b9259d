"""Print the link's frequencies and tip zeros for both readings of ``Je``."""
import dataclasses

import numpy as np

from . import JE_AS_PRINTED, JE_PLAUSIBLE, FlexibleLink, FlexibleLinkParameters
from .exact import exact_natural_frequencies_hz, exact_tip_zeros


def report(parameters=None):
    """Lines of text: clamped, hub-free (assumed modes and exact) frequencies, tip zeros."""
    base = FlexibleLinkParameters() if parameters is None else parameters
    lines = []
    fmt = lambda values: ", ".join(f"{v:.4f}" for v in values)  # noqa: E731
    for je in (JE_AS_PRINTED, JE_PLAUSIBLE):
        p = dataclasses.replace(base, Je=je)
        link = FlexibleLink(p)
        assumed = link.natural_frequencies_hz
        exact = exact_natural_frequencies_hz(p, p.modes)
        undamped = FlexibleLink(dataclasses.replace(p, zeta=0.0))
        lines += [
            f"Je = {je} kg m^2, {p.modes} modes, zeta = {p.zeta}",
            f"  clamped (hub locked) modes [Hz]:      {fmt(link.clamped_frequencies_hz)}",
            f"  hub-free, assumed modes [Hz]:         {fmt(assumed)}",
            f"  hub-free, exact [Hz]:                 {fmt(exact)}",
            f"  difference [%]:                       {fmt(100 * (assumed / exact - 1))}",
        ]
        for label, model in (("", link), (" (zeta = 0)", undamped)):
            zeros = model.zeros("y_tip")
            rhp = zeros[zeros.real > 1e-9]
            lines.append(f"  zeros tau -> y_tip{label} [1/s]: "
                         + ", ".join(f"{z.real:.4f}{z.imag:+.4f}j" for z in zeros))
            lines.append(f"    right-half-plane: {np.array2string(rhp.real, precision=4)}")
        real, imaginary = exact_tip_zeros(p, 500.0)
        lines.append(f"  exact continuous tip zeros, |s| < 500: real +-{fmt(real)}, "
                     f"imaginary +-j {fmt(imaginary)}")
    return lines


if __name__ == "__main__":
    print("\n".join(report()))
