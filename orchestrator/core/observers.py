"""The master's extension points: observers see each step's values, manipulators may change
the inputs passed on, a time rule says which communication point each step starts from.

The split follows libcosim's execution, observers and manipulators: the master's loop
knows none of the extensions. The recorder is an observer like any other; the energy
audit observes the power bonds and its coupling passivity controller is a manipulator; a
third-party tool's conventions are a time rule, a manipulator and an observer.

Every hook is optional: the base classes do nothing, and the master calls on each step
only the hooks a class overrides, so a run without extensions pays nothing for them.
"""
from __future__ import annotations

from typing import Callable, Dict, List

import numpy as np

#: ``time_rule(k)``: the communication point base step ``k`` starts from (default ``k h``).
TimeRule = Callable[[int], float]


class Observer:
    """Sees a run's values. Subclass and override the hooks you need.

    The arrays handed to the hooks are the master's own buffers: read them (copy what you
    keep), never write them (that is what a :class:`Manipulator` is for).
    """

    def start(self, execution, y: np.ndarray) -> None:
        """After initialisation, before the first step: ``execution`` is the run's
        :class:`~orchestrator.core.master.Execution`, ``y`` holds every output at ``t = 0``
        (in the order of ``execution.output_names``)."""

    def before_step(self, component: str, k: int, inputs: np.ndarray,
                    outputs: np.ndarray) -> None:
        """Component ``component`` is given its inputs at base step ``k``: its ``inputs``
        (after the manipulators) and the ``outputs`` it published last. A state-output
        component is about to step on them; a feedthrough component (Gauss-Seidel) has
        stepped and takes its sample at ``t_{k+1}`` with them (its next step uses them)."""

    def end_step(self, k: int, y: np.ndarray) -> None:
        """Base step ``k`` is done: ``y`` holds every output at ``t_{k+1}``."""

    def finish(self, steps_done: int, info: Dict[str, object]) -> None:
        """The run ended (completed or not) after ``steps_done`` base steps; add figures to
        the results' ``info``."""


class Manipulator:
    """May change the inputs the master passes on (e.g. a passivity controller at a
    coupling, a tool's convention for the first step). Subclass and override."""

    def start(self, execution) -> None:
        """Before the first step (``execution``: the run's
        :class:`~orchestrator.core.master.Execution`)."""

    def manipulate_inputs(self, component: str, k: int, inputs: np.ndarray,
                          outputs: np.ndarray) -> None:
        """Change ``inputs`` (in place) before ``component`` sets them at base step ``k``;
        ``outputs`` are what it published last (read only). Called at every delivery of
        inputs, the Gauss-Seidel refresh pass included."""


def overrides(extension, base: type, hook: str) -> bool:
    """True when ``extension``'s class overrides ``base.hook``."""
    return getattr(type(extension), hook) is not getattr(base, hook)


def hooks(extensions, base: type, hook: str) -> List[Callable]:
    """The bound ``hook`` methods of the ``extensions`` that override it."""
    return [getattr(e, hook) for e in extensions if overrides(e, base, hook)]
