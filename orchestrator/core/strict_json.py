"""Strict JSON for what a run writes: no NaN or Infinity, which strict readers reject.

:func:`strict` replaces every non-finite number by ``null`` and notes why;
:func:`strict_dumps` writes the result with those reasons under ``null_reasons`` (keyed by
the path of each value, e.g. ``figures.estimate_error``).
"""
from __future__ import annotations

import json
import math
from typing import Dict


def strict(value, path: str = "", reasons: Dict[str, str] = None):
    """``value`` with every NaN and infinity (in nested dicts and lists) replaced by
    ``None``; ``reasons[path]`` says what was there."""
    if isinstance(value, float) and not math.isfinite(value):
        if reasons is not None:
            reasons[path] = f"{value!r} is not a number JSON can hold"
        return None
    if isinstance(value, dict):
        return {k: strict(v, f"{path}.{k}" if path else str(k), reasons)
                for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [strict(v, f"{path}[{i}]", reasons) for i, v in enumerate(value)]
    return value


def strict_dumps(record: dict) -> str:
    """``record`` as strict JSON text (indented, a final newline): :func:`strict`, the
    reasons joined to ``record["null_reasons"]``."""
    reasons: Dict[str, str] = {}
    clean = strict(record, "", reasons)
    if reasons:
        clean["null_reasons"] = {**clean.get("null_reasons", {}), **reasons}
    return json.dumps(clean, indent=2, allow_nan=False) + "\n"
