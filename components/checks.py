"""Argument checks shared by the components: a bad value raises ``ValueError`` naming it.

Every model in :mod:`components` validates its parameters when it is built and its
inputs when it is called, so that a NaN, an infinity or a value outside the model's range
never reaches the numerics (and, through the FMUs, never becomes silent garbage in a
co-simulation). The messages follow one pattern, ``<label> = <value> <unit> is out of
range: must be <requirement>``, which the FMUs pass on to the FMI log.
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np


def real_number(value, label: str, unit: str = "", minimum: Optional[float] = None,
                strict: bool = False, bound: Optional[str] = None) -> float:
    """``value`` as a finite float, ``>= minimum`` (``> minimum`` if ``strict``).

    Parameters
    ----------
    value : float-like
        The value to check.
    label : str
        Its name in the papers' terms (e.g. ``"stiffness k"``), used in the message.
    unit : str, optional
        Its SI unit, shown after the value.
    minimum : float, optional
        Lower bound; none by default.
    strict : bool, optional
        True for an open bound (``> minimum``).
    bound : str, optional
        How the message shows the bound (e.g. ``"L/T = 0.15 m/s"``); ``minimum`` by default.

    Raises
    ------
    ValueError
        If ``value`` is no real number, not finite or below the bound.
    """
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{label} = {value!r} is not a real number") from None
    valid = math.isfinite(number)
    if minimum is not None:
        valid = valid and (number > minimum if strict else number >= minimum)
    if not valid:
        requirement = "finite"
        if minimum is not None:
            requirement += f" and {'>' if strict else '>='} {bound or f'{minimum:g}'}"
        shown = f" {unit}" if unit else ""
        raise ValueError(f"{label} = {number:g}{shown} is out of range: must be {requirement}")
    return number


def finite_vector(value, label: str, size: Optional[int] = None, unit: str = "") -> np.ndarray:
    """``value`` as a finite 1-D float array (of ``size`` components if given).

    Raises
    ------
    ValueError
        If ``value`` is no sequence of numbers, has another shape, or a component is NaN
        or infinite.
    """
    try:
        vector = np.array(value, dtype=float)
    except (TypeError, ValueError):
        what = "numbers" if size is None else f"{size} numbers"
        raise ValueError(f"{label} = {value!r} is not a sequence of {what}") from None
    if vector.ndim != 1 or (size is not None and vector.size != size):
        expected = "a 1-D sequence" if size is None else f"{size} components"
        raise ValueError(f"{label} has shape {vector.shape}: expected {expected}")
    if not np.isfinite(vector).all():
        shown = f" {unit}" if unit else ""
        raise ValueError(f"{label} = {vector.tolist()}{shown} is out of range: all "
                         f"components must be finite")
    return vector
