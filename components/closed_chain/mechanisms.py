"""The closed-chain mechanisms by name, built from a flat parameter dictionary."""
from __future__ import annotations

import dataclasses
from typing import Dict, Mapping

from .five_bar import FiveBar, FiveBarParameters
from .mechanism import ClosedChainMechanism
from .two_rpr import TwoRPR, TwoRPRParameters

MECHANISMS = {
    "2rpr": (TwoRPR, TwoRPRParameters),
    "fivebar": (FiveBar, FiveBarParameters),
}


def parameter_defaults(name: str) -> Dict[str, float]:
    """The data of mechanism ``name`` with their default values."""
    _, parameters = _entry(name)
    return {f.name: f.default for f in dataclasses.fields(parameters)}


def make_mechanism(name: str, values: Mapping[str, float] = {}) -> ClosedChainMechanism:
    """Mechanism ``name`` (``"2rpr"`` or ``"fivebar"``) with the given data."""
    model, parameters = _entry(name)
    return model(parameters(**dict(values)))


def _entry(name):
    try:
        return MECHANISMS[name]
    except KeyError:
        raise ValueError(f"mechanism {name!r} is not one of: {', '.join(MECHANISMS)}") from None
