"""In-memory recording of outputs: one preallocated array, one row per base step."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence

import numpy as np


class Recorder:
    """Records selected entries of the master's output vector at every base step.

    Parameters
    ----------
    names : sequence of str
        ``component.variable`` name of every entry of the output vector.
    steps : int
        Number of base steps; rows ``0 .. steps`` are allocated (``t_n = n h``).
    step : float
        Base communication step ``h`` [s].
    select : sequence of str, optional
        Names to record (default: all).
    """

    def __init__(self, names: Sequence[str], steps: int, step: float,
                 select: Optional[Sequence[str]] = None):
        position = {name: i for i, name in enumerate(names)}
        chosen = list(names) if select is None else list(select)
        missing = [n for n in chosen if n not in position]
        if missing:
            from .errors import unknown_name
            raise unknown_name("output", missing[0], names)
        self.names = chosen
        self._index = np.array([position[n] for n in chosen], dtype=np.intp)
        self.step = step
        self.data = np.empty((steps + 1, len(chosen)))
        self.rows = 0

    def record(self, y: np.ndarray) -> None:
        np.take(y, self._index, out=self.data[self.rows])
        self.rows += 1

    def result(self) -> "Results":
        rows = self.rows
        return Results(np.arange(rows) * self.step, list(self.names), self.data[:rows])


@dataclass
class Results:
    """Recorded time series: ``time[i]`` and ``data[i, j]`` for ``names[j]``."""

    time: np.ndarray
    names: List[str]
    data: np.ndarray
    info: Dict[str, object] = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.data[:, self.names.index(name)]
        except ValueError:
            from .errors import unknown_name
            raise unknown_name("recorded variable", name, self.names) from None

    def vector(self, name: str, size: int) -> np.ndarray:
        """``name[1..size]`` as an array of shape (rows, size)."""
        return np.column_stack([self[f"{name}[{i}]"] for i in range(1, size + 1)])
