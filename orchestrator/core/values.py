"""Values of FMI variables: conversion of a configured value to a variable's type, checked.

:func:`convert` turns a parameter or start value (from Python, the command line or an SSP)
into the value an FMU's setter takes, or raises a
:class:`~orchestrator.core.errors.ConfigurationError` naming the variable and what it
allows: integers within their type's range (FMI 2.0 ``Integer`` is 32-bit; FMI 3.0
``Int8`` ... ``UInt64`` their own widths) and the declared ``min``/``max``, booleans from
``true``/``false``/``1``/``0`` (never ``bool("false")``), enumerations by item name or
value among the declared items, strings as given, binaries from bytes or hexadecimal
text. Nothing wraps, nothing is truncated.
"""
from __future__ import annotations

import math
import re
from typing import Tuple

from .errors import ConfigurationError

#: The range of every integer type (FMI 2.0 ``Integer`` and ``Enumeration`` are int32).
INTEGER_RANGES = {
    "Integer": (-2 ** 31, 2 ** 31 - 1), "Enumeration": (-2 ** 31, 2 ** 31 - 1),
    "Int8": (-2 ** 7, 2 ** 7 - 1), "UInt8": (0, 2 ** 8 - 1),
    "Int16": (-2 ** 15, 2 ** 15 - 1), "UInt16": (0, 2 ** 16 - 1),
    "Int32": (-2 ** 31, 2 ** 31 - 1), "UInt32": (0, 2 ** 32 - 1),
    "Int64": (-2 ** 63, 2 ** 63 - 1), "UInt64": (0, 2 ** 64 - 1),
}
FLOAT32_MAX = 3.4028234663852886e38
BOOLEAN_TEXT = {"true": True, "false": False, "1": True, "0": False}


def _integer(port, value) -> int:
    if isinstance(value, bool):
        raise ConfigurationError(f"{port.name} = {value!r} is a boolean; {port.fmi_type} "
                                 f"{port.name} takes an integer")
    if isinstance(value, int):
        integer = value
    elif isinstance(value, str) and re.fullmatch(r"\s*[+-]?\d+\s*", value):
        integer = int(value)  # exact, also beyond 2**53
    else:
        try:
            number = float(value)
        except (TypeError, ValueError, OverflowError):
            number = math.nan
        if not math.isfinite(number) or not number.is_integer():
            raise ConfigurationError(f"{port.name} = {_shown(value)} is not an integer "
                                     f"({port.fmi_type})")
        integer = int(number)
    low, high = integer_range(port)
    if not low <= integer <= high:
        raise ConfigurationError(f"{port.name} = {integer} is out of range: {port.fmi_type} "
                                 f"{port.name} takes integers in [{low}, {high}]")
    return integer


def integer_range(port) -> Tuple[int, int]:
    """The allowed integers of ``port``: its type's range narrowed by ``min``/``max``."""
    low, high = INTEGER_RANGES.get(port.fmi_type, INTEGER_RANGES["Integer"])
    if port.minimum is not None:
        low = max(low, math.ceil(port.minimum))
    if port.maximum is not None:
        high = min(high, math.floor(port.maximum))
    return low, high


def _enumeration(port, value) -> int:
    items = port.items or {}
    if isinstance(value, str) and value in items:
        return items[value]
    try:
        integer = _integer(port, value)
    except ConfigurationError:
        integer = None
    if integer is not None and (not items or integer in items.values()):
        return integer
    listing = ", ".join(f"{name} ({number})" for name, number in items.items())
    raise ConfigurationError(f"{port.name} = {_shown(value)} is not an item of the "
                             f"enumeration {port.name}: {listing}")


def _boolean(port, value) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, (int, float)) and value in (0, 1):
        return bool(value)
    if isinstance(value, str) and value.strip().lower() in BOOLEAN_TEXT:
        return BOOLEAN_TEXT[value.strip().lower()]
    raise ConfigurationError(f"{port.name} = {_shown(value)} is not a boolean: Boolean "
                             f"{port.name} takes true or false (1 or 0)")


def _real(port, value) -> float:
    if isinstance(value, bool):
        raise ConfigurationError(f"{port.name} = {value!r} is a boolean; {port.fmi_type} "
                                 f"{port.name} takes a number")
    try:
        number = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ConfigurationError(f"{port.name} = {_shown(value)} is not a number "
                                 f"({port.fmi_type})") from None
    if port.fmi_type == "Float32" and math.isfinite(number) and abs(number) > FLOAT32_MAX:
        raise ConfigurationError(f"{port.name} = {number:g} is out of range: Float32 "
                                 f"{port.name} takes magnitudes up to {FLOAT32_MAX:g}")
    return number


def _binary(port, value) -> bytes:
    if isinstance(value, (bytes, bytearray)):
        return bytes(value)
    try:
        return bytes.fromhex(str(value))
    except ValueError:
        raise ConfigurationError(f"{port.name} = {_shown(value)} is not hexadecimal text "
                                 f"(Binary {port.name} takes bytes, e.g. 0102ff)") from None


def _string(port, value) -> str:
    if not isinstance(value, str):
        raise ConfigurationError(f"{port.name} = {_shown(value)} is not a string "
                                 f"(String {port.name})")
    return value


CONVERTERS = {"Real": _real, "Integer": _integer, "Enumeration": _enumeration,
              "Boolean": _boolean, "String": _string, "Binary": _binary}


def convert(port, value):
    """``value`` as the Python value ``port``'s setter takes (see the module docstring)."""
    converter = CONVERTERS.get(port.type)
    if converter is None:
        raise ConfigurationError(f"{port.name}: variables of type {port.fmi_type} cannot be "
                                 f"set here")
    return converter(port, value)


def checked(port, value):
    """``value`` converted for ``port`` (:func:`convert`) and, for a real, checked to be
    finite and within the declared ``[min, max]``: the check of a value given by name
    (``--set``, ``--grid``) before anything runs, where :func:`convert` leaves a real's
    range to the FMU. Raises :class:`~orchestrator.core.errors.ConfigurationError`."""
    converted = convert(port, value)
    if port.type != "Real" or port.shape is not None:
        return converted
    low = -math.inf if port.minimum is None else port.minimum
    high = math.inf if port.maximum is None else port.maximum
    unit = f" {port.unit}" if port.unit and port.unit != "1" else ""
    if not math.isfinite(converted) or not low <= converted <= high:
        raise ConfigurationError(f"{port.name} = {_shown(value)} is out of range: "
                                 f"{port.fmi_type} {port.name} takes finite numbers in "
                                 f"[{low:g}, {high:g}]{unit}")
    return converted


def shortened(text: str, limit: int = 60) -> str:
    """``text`` cut to at most ``limit`` characters (``...`` and the length said), for
    messages that quote what they were given."""
    if len(text) <= limit:
        return text
    return f"{text[:limit - 25]}... ({len(text)} characters)"


def _shown(value, limit: int = 60) -> str:
    return shortened(repr(value), limit)
