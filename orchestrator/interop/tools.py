"""The third-party FMI masters of the cross-check: their names, their master algorithms,
how their rows align with our communication points, and how a run of one fails.

Master algorithms (read from the tools' sources: ``fmpy/ssp/simulation.py`` of FMPy 0.3.x,
``src/ecos/simulation.cpp`` and ``algorithm/fixed_step_algorithm.cpp`` of ecos 0.7):

* fmpy's ``simulate_ssp`` is **Jacobi**: at each communication point every FMU, in SSD
  order, gets its inputs from the connector values, steps and publishes its outputs; the
  connections are applied only after all have stepped, so every FMU steps on the outputs
  of the previous communication point. It does *not* propagate initial values: every
  input connector starts at 0.0 (so the first step runs on zero inputs, not on the
  sources' initial outputs), and input connectors without a connection are set to 0.0 at
  every step. It records no row at ``t = 0``; the row it labels ``t`` holds the values at
  the end of that step, ``t + h`` (time accumulated as ``t += h``).
* ecos's ``fixed_step_algorithm`` is **Jacobi** too (FMUs stepped in parallel, each on
  the values exchanged at the previous communication point); in initialisation mode it
  propagates the initial outputs along the connections, as ours does. After each
  exchange it sets every FMU's inputs and reads its outputs again (without a step), so
  the outputs it *records* for a component with direct feedthrough are computed from the
  current inputs, whereas the next step still couples the values exchanged before that
  refresh. Its row ``iterations = n`` is ``t = n h``.

Both accumulate their time (``t += h`` from 0), so their communication points are off
``n h`` by rounding (7e-16 s at 1 s with h = 1 ms); our master uses ``n h`` exactly. Where
an output jumps at an instant (the trajectory's acceleration at the end of the motion), or
where a system amplifies rounding (the open-loop closed chain near its singularity, the
PC's ``alpha`` that divides by a squared velocity), that alone shows.

The FMU Container's default (parallel) mode is **Jacobi** as well, with initial
propagation and no refresh; its rows are ``t = n h``.

So the matching algorithm of ours is **Jacobi** for all four. The differences against our
plain Jacobi run are the tools' conventions: fmpy's zero inputs at the first step, ecos's
refreshed feedthrough outputs, and the time keeping. ecos's refresh does not change the
coupling: a get changes no state of our FMUs (``fmus/block.py``: a step advances from the
inputs set last, read or not), so the state outputs of every tool agree with our Jacobi
run of its algorithm (the cross-check's ``state_outputs`` column).
"""
from __future__ import annotations

from typing import List, Optional

from ..core.system import System

#: The tools of the cross-check, in the order of its rows.
TOOLS = ("fmpy", "ecospy", "ecos-cli", "fmucontainer")

#: The master algorithm of ours and of each tool family (the ``algorithm`` column).
ALGORITHMS = {
    "mcosim-jacobi": "Jacobi: every FMU steps on the outputs of the previous communication "
                     "point; initial outputs propagated in initialisation mode",
    "mcosim-gauss-seidel": "Gauss-Seidel: state-output FMUs step first on the values at t_n, "
                           "feedthrough FMUs then in dependency order, each stepping on its "
                           "sample at t_n and taking the next from the fresh outputs, "
                           "then a refresh pass",
    "fmpy": "Jacobi: every FMU (SSD order) steps on the outputs of the previous communication "
            "point, connections applied after all have stepped; no initial propagation: "
            "inputs are 0.0 at the first step",
    "ecos": "Jacobi: every FMU (in parallel) steps on the outputs of the previous "
            "communication point; initial outputs propagated; after the exchange inputs are "
            "set and outputs re-read, so recorded feedthrough outputs use the current inputs",
    "fmucontainer": "Jacobi (parallel mode): every embedded FMU steps on the values exchanged "
                    "at the previous communication point; initial outputs propagated",
}

#: How each tool's rows map to our communication points (the ``alignment`` column).
ALIGNMENT = {
    "fmpy": "fmpy's row labelled t = n h holds the values at (n+1) h; no row at t = 0",
    "ecospy": "row after the n-th step is t = n h (read with get_real); row 0 after init",
    "ecos-cli": "CSV row with iterations = n is t = n h; row 0 after init",
    "fmucontainer": "simulate_fmu's row n (output interval h) is t = n h; row 0 after init",
}


def family(tool: str) -> str:
    """The key of ``tool``'s master in :data:`ALGORITHMS` (``ecos`` for both ecos tools).

    Parameters
    ----------
    tool
        One of :data:`TOOLS`.

    Returns
    -------
    str
        ``fmpy``, ``ecos`` or ``fmucontainer``.
    """
    return "ecos" if tool.startswith("ecos") else tool


def recorded_outputs(system: System) -> List[str]:
    """The outputs every tool records and the cross-check compares: the Real outputs of
    every component, as ``component.variable``.

    Parameters
    ----------
    system
        The system run.

    Returns
    -------
    list of str
        In the order of the components and their ports.
    """
    return [f"{n}.{p.name}" for n, i in system.interfaces.items()
            for p in i.ports.values() if p.causality == "output" and p.type == "Real"]


class ToolUnavailable(RuntimeError):
    """A tool is not installed here, or cannot express this scenario."""


class ToolFailed(RuntimeError):
    """A tool ran but failed (its message says how).

    Parameters
    ----------
    message
        What failed.
    call, status
        The FMI call that failed and the status it returned (e.g. ``fmi2DoStep`` and
        ``discard``), where the tool says.
    """

    def __init__(self, message: str, call: Optional[str] = None,
                 status: Optional[str] = None):
        super().__init__(message)
        self.call, self.status = call, status
