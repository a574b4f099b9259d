"""The reasons of a cross-check row as data: a code and the values it concerns.

Every row of :func:`orchestrator.interop.crosscheck.crosscheck` carries a list of
:class:`Reason`: why a tool was not run, why a run failed, what a comparison found. The
prose of the ``notes`` column and of the Markdown table is written from them, last, by
:mod:`orchestrator.interop.report`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

#: Every code, with what it means and the keys of its detail.
CODES = {
    # of every row of a scenario
    "multi-rate": "a multi-rate scenario, cross-checked as its single-rate variant "
                  "(multiples: component -> step multiple in the scenario; step)",
    "ours-failed": "our runs fail; every tool is compared up to the communication point "
                   "before the failure (time, failure, compared_until)",
    # why a tool was not run
    "fmpy-string-parameter": "fmpy cannot set a String parameter other than the FMU's "
                             "start value (parameter, value, start)",
    "fmpy-unconnected-input": "fmpy sets an unconnected input with a non-zero value to 0.0 "
                              "(input, value)",
    "fmpy-prefix-names": "fmpy matches parameters by the prefix of a component name that "
                         "begins another (prefix, name)",
    "tool-unavailable": "the tool is not installed here or cannot run the SSP (message)",
    # why a run failed
    "tool-failed": "the tool ran but failed (message; call, status: the FMI call that "
                   "failed and its status, where the tool says)",
    "explained-failure": "our Jacobi master with the tool's conventions fails too (failure: "
                         "its error; log: the FMU's message; cause: what the FMU says)",
    "ours-with-conventions-failed": "the tool ran, but our Jacobi master with its "
                                    "conventions failed (failure)",
    # what a run or a comparison found
    "fmpy-string-defaults-left-out": "String parameters equal to the FMU's start value, "
                                     "left out of fmpy's parameter set (parameters)",
    "ecos-teardown-crash": "ecos crashed after complete results (signal)",
    "fmpy-zero-first-inputs": "the difference to our Jacobi: fmpy's first step runs on "
                              "zero inputs",
    "ecos-refreshed-outputs": "the difference to our Jacobi: ecos records feedthrough "
                              "outputs refreshed from the current inputs",
    "state-outputs-differ": "the state outputs differ from our master's run of the tool's "
                            "algorithm beyond the tolerance (variable, relative; None if "
                            "ours failed)",
    "time-rounding-samples": "the worst variable differs in a few samples where it jumps "
                             "in time and the two time keepings fall on either side "
                             "(variable, times, without: its difference without them)",
    "time-keeping": "what the time keeping alone accounts for (relative, variable)",
    "tool-conventions": "the worst difference to our Jacobi with the tool's conventions "
                        "(family, variable, absolute; resolution: of values the tool "
                        "prints rounded, else None)",
    "vs-gauss-seidel": "the worst variable against our Gauss-Seidel (variable)",
}

#: The codes that concern every row of a scenario, not only the row's tool.
SCENARIO_CODES = ("multi-rate", "ours-failed")


@dataclass(frozen=True)
class Reason:
    """One reason of a cross-check row.

    Attributes
    ----------
    code
        One of :data:`CODES`.
    detail
        The values it concerns (the keys :data:`CODES` lists for the code), as data:
        names as ``component.variable``, times in s, numbers as numbers.
    """

    code: str
    detail: Mapping[str, object] = field(default_factory=dict)

    def __post_init__(self):
        if self.code not in CODES:
            raise ValueError(f"unknown reason code {self.code!r}; valid: "
                             f"{', '.join(CODES)}")
