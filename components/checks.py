"""Argument checks shared by the components: a bad value raises ``ValueError`` naming it.

Every model in :mod:`components` validates its parameters when it is built and its
inputs when it is called, so that a NaN, an infinity or a value outside the model's range
never reaches the numerics (and, through the FMUs, never becomes silent garbage in a
co-simulation). The messages follow one pattern, ``<label> = <value> <unit> is out of
range: must be <requirement>``, which the FMUs pass on to the FMI log. Numbers are shown
as ``%g`` where that is exact (``0``, ``-1``, ``0.15``), else in full (``0.1499999``), so a
message never shows a refused value equal to its bound.

One rule for every component: a bool (``True``, ``False``, ``numpy.bool_``) and a string
are neither a real number nor an integer, even though ``float(True)`` and
``float("1.5")`` would accept them; they are refused with the parameter's name.
"""
from __future__ import annotations

import math
import numbers
from typing import Optional, Tuple, Type

import numpy as np

NORM_TOLERANCE = 1e-12
"""Smallest norm of a direction that :func:`unit_vector` accepts."""

_NOT_NUMBERS = (bool, np.bool_, str, bytes)
"""Types that ``float()`` converts but that are not numbers here."""

_NOT_NUMBER_TYPES = frozenset({bool, np.bool_, str, bytes, np.str_, np.bytes_})
"""The same as exact types, for a quick look at the entries of a list."""


def _not_number(value) -> str:
    """Why ``value`` is refused before ``float()``: ``" (a bool)"`` or ``" (text)"`` (also
    for a 0-d array), ``""`` if it is not."""
    if isinstance(value, np.ndarray) and value.dtype.kind in "bSU":
        return " (a bool)" if value.dtype.kind == "b" else " (text)"
    if isinstance(value, _NOT_NUMBERS):
        return " (a bool)" if isinstance(value, (bool, np.bool_)) else " (text)"
    return ""


def _shown(number: float) -> str:
    """``number`` for a message: ``%g`` if that is exact, else ``repr`` (all digits)."""
    short = f"{number:g}"
    return short if float(short) == number else repr(number)


def _requirement(finite: bool, minimum, strict, minimum_text, maximum, strict_maximum,
                 maximum_text) -> str:
    """The ``must be ...`` part of an out-of-range message."""
    low = None if minimum is None else minimum_text or _shown(minimum)
    high = None if maximum is None else maximum_text or _shown(maximum)
    if low is not None and high is not None:
        bounds = f"in {'(' if strict else '['}{low}, {high}{')' if strict_maximum else ']'}"
    elif low is not None:
        bounds = f"{'>' if strict else '>='} {low}"
    elif high is not None:
        bounds = f"{'<' if strict_maximum else '<='} {high}"
    else:
        bounds = ""
    if finite:
        return f"finite and {bounds}" if bounds else "finite"
    return f"{bounds} (inf allowed)" if bounds else "a number, not NaN"


def real_number(value, label: str, unit: str = "", *, minimum: Optional[float] = None,
                maximum: Optional[float] = None, strict: bool = False,
                strict_maximum: bool = False, minimum_text: Optional[str] = None,
                maximum_text: Optional[str] = None, finite: bool = True) -> float:
    """``value`` as a float, finite and within the optional bounds.

    Parameters
    ----------
    value : float-like
        The value to check: an int, a float or a numpy scalar; not a bool, not a string.
    label : str
        Its name in the papers' terms (e.g. ``"stiffness k"``), used in the message.
    unit : str, optional
        Its SI unit, shown after the value.
    minimum, maximum : float, optional
        Lower and upper bounds; none by default.
    strict, strict_maximum : bool, optional
        True for an open (exclusive) lower or upper bound: ``> minimum``, ``< maximum``.
        By default the bounds are closed (inclusive).
    minimum_text, maximum_text : str, optional
        How the message shows the bounds (e.g. ``"L/T = 0.15 m/s"``); the bound's value
        by default.
    finite : bool, optional
        False to accept infinities that the bounds allow (NaN never is).

    Returns
    -------
    float
        ``float(value)``.

    Raises
    ------
    ValueError
        If ``value`` is no real number (a bool, a string, ``None``, ...), is NaN or
        infinite (unless ``finite`` is False), or is outside the bounds.
    """
    if type(value) is not float:                 # a float is neither a bool nor text
        refused = _not_number(value)
        if refused:
            raise ValueError(f"{label} = {value!r} is not a real number{refused}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{label} = {value!r} is not a real number") from None
    valid = math.isfinite(number) if finite else not math.isnan(number)
    if minimum is not None:
        valid = valid and (number > minimum if strict else number >= minimum)
    if maximum is not None:
        valid = valid and (number < maximum if strict_maximum else number <= maximum)
    if not valid:
        requirement = _requirement(finite, minimum, strict, minimum_text, maximum,
                                   strict_maximum, maximum_text)
        shown = f" {unit}" if unit else ""
        raise ValueError(f"{label} = {_shown(number)}{shown} is out of range: must be "
                         f"{requirement}")
    return number


def integer(value, label: str, minimum: int = 1, maximum: Optional[int] = None) -> int:
    """``value`` as an int in ``[minimum, maximum]`` (a count: of modes, of substeps, ...).

    Parameters
    ----------
    value : int-like
        An int, a numpy integer or a float with an integral value (``4.0``); not a bool.
    label : str
        Its name, used in the message.
    minimum : int, optional
        Smallest value accepted (default 1).
    maximum : int, optional
        Largest value accepted; none by default.

    Returns
    -------
    int

    Raises
    ------
    ValueError
        If ``value`` is a bool, not integral (``2.5``, NaN, a string, ...) or outside the
        range.
    """
    refused = _not_number(value)
    integral = not refused and (isinstance(value, numbers.Integral) or (
        isinstance(value, numbers.Real) and float(value).is_integer()))
    number = int(value) if integral else None
    if number is None or number < minimum or (maximum is not None and number > maximum):
        shown = value if number is None else number
        allowed = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"
        raise ValueError(f"{label} = {shown!r}{refused} is out of range: must be an integer "
                         f"{allowed}")
    return number


def _as_vector(value, label: str, size: Optional[int], error: Type[ValueError]) -> np.ndarray:
    """``value`` as a 1-D float array (of ``size`` components if given), finite or not."""
    if type(value) in (list, tuple):
        refused = not _NOT_NUMBER_TYPES.isdisjoint(map(type, value))
    else:
        refused = bool(_not_number(value))
    what = "numbers" if size is None else f"{size} numbers"
    if refused:
        raise error(f"{label} = {value!r} is not a sequence of {what} (a bool or text is "
                    f"not a number)")
    try:
        vector = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise error(f"{label} = {value!r} is not a sequence of {what}") from None
    if vector.ndim != 1 or (size is not None and vector.size != size):
        expected = "a 1-D sequence" if size is None else f"{size} components"
        raise error(f"{label} has shape {vector.shape}: expected {expected}")
    return vector


def finite_vector(value, label: str, size: Optional[int] = None, unit: str = "", *,
                  error: Type[ValueError] = ValueError) -> np.ndarray:
    """``value`` as a finite 1-D float array (of ``size`` components if given).

    Parameters
    ----------
    value : sequence of float
        The vector to check; bools and strings are refused as components.
    label : str
        Its name, used in the message.
    size : int, optional
        Number of components required; any by default.
    unit : str, optional
        Its SI unit, shown after the value.
    error : type, optional
        The exception raised, ``ValueError`` or a subclass (e.g. a mechanism's
        ``WorkspaceError`` for a task pose).

    Returns
    -------
    numpy.ndarray
        A new float array.

    Raises
    ------
    ValueError
        (or ``error``) If ``value`` is no sequence of numbers, has another shape, or a
        component is NaN or infinite.
    """
    vector = _as_vector(value, label, size, error)
    # The sum of finite components is finite unless it overflows: only then, or if one
    # is not finite, is each looked at (a fifth of the time for a small vector).
    if not math.isfinite(sum(vector.tolist())) and not np.isfinite(vector).all():
        shown = f" {unit}" if unit else ""
        raise error(f"{label} = {vector.tolist()}{shown} is out of range: all "
                    f"components must be finite")
    return vector


def real_numbers(value, label: str, size: int, unit: str = "", **bounds) -> Tuple[float, ...]:
    """``value`` as a tuple of ``size`` floats, each checked by :func:`real_number`.

    Parameters
    ----------
    value : sequence of float
        The values to check; bools and strings are refused.
    label : str
        The name of the sequence; entry ``i`` is named ``label[i]`` in the message.
    size : int
        Number of entries required.
    unit : str, optional
        Their SI unit.
    **bounds
        The keyword arguments of :func:`real_number` (``minimum``, ``strict``, ...),
        applied to every entry.

    Returns
    -------
    tuple of float

    Raises
    ------
    ValueError
        If ``value`` is no sequence of ``size`` numbers, or an entry fails
        :func:`real_number`.
    """
    vector = _as_vector(value, label, size, ValueError)
    return tuple(real_number(entry, f"{label}[{index}]", unit, **bounds)
                 for index, entry in enumerate(vector.tolist()))


def unit_vector(value, label: str, size: Optional[int] = None) -> np.ndarray:
    """``value / |value|`` for a direction (a plane normal, a line direction).

    Parameters
    ----------
    value : sequence of float
        The direction, finite (as for :func:`finite_vector`) and of norm
        > :data:`NORM_TOLERANCE`.
    label : str
        Its name, used in the message.
    size : int, optional
        Number of components required; any by default.

    Returns
    -------
    numpy.ndarray
        The direction normalised to length 1.

    Raises
    ------
    ValueError
        If ``value`` fails :func:`finite_vector` or its norm is too small to normalise.
    """
    vector = finite_vector(value, label, size)
    norm = float(np.linalg.norm(vector))
    if norm <= NORM_TOLERANCE:
        raise ValueError(f"{label} = {vector.tolist()} is out of range: its norm must be "
                         f"> {NORM_TOLERANCE:g}")
    return vector / norm
