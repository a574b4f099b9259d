"""Errors of the orchestrator: bad configuration, an FMU that could not be built, and a
failed co-simulation run."""
from __future__ import annotations

from typing import Iterable, Optional, Sequence


class ConfigurationError(ValueError):
    """A system description, parameter or command-line value that cannot be used."""


def unknown_name(kind: str, name: str, valid: Iterable[str],
                 owner: str = "") -> ConfigurationError:
    """The error for a name that is not one of ``valid``; the message lists them.

    ``owner`` says whose ``kind`` it is (e.g. ``"of component 'surface'"``)."""
    names = sorted(valid)
    listing = ", ".join(names) if names else "(none)"
    whose = f" {owner}" if owner else ""
    return ConfigurationError(f"unknown {kind} {name!r}{whose}; valid {kind}s{whose}: "
                              f"{listing}")


class BuildError(RuntimeError):
    """One of the package's FMUs could not be built (compiler, pythonfmu or script error)."""


class Terminated(Exception):
    """A component asked to end the simulation (FMI 2.0: ``fmi2DoStep`` returns
    ``fmi2Discard`` and ``fmi2GetBooleanStatus(fmi2Terminated)`` is true; FMI 3.0:
    ``fmi3DoStep`` sets ``terminateSimulation``). Not a failure: the run ends there, with
    every row so far. ``time`` is the time the component reached (its last successful
    time, where it says)."""

    def __init__(self, component: str, time: Optional[float]):
        self.component, self.time = component, time
        when = "" if time is None else f" at t = {time:.9g} s"
        super().__init__(f"component {component!r} asked to end the simulation{when}")


class SimulationError(RuntimeError):
    """A component failed during a run.

    Attributes name the ``component``, the FMI ``call``, the simulation ``time`` and the
    FMU's log ``messages`` (the text of every message it logged with status error or
    worse during that call).
    """

    def __init__(self, component: str, call: str, time: Optional[float],
                 messages: Sequence[str] = (), detail: str = ""):
        self.component, self.call, self.time = component, call, time
        self.messages = list(messages)
        self.detail = detail
        when = "" if time is None else f" at t = {time:.9g} s"
        text = f"component {component!r} failed in {call}{when}"
        if detail:
            text += f": {detail}"
        if self.messages:
            text += "\n  FMU log: " + "\n  FMU log: ".join(self.messages)
        super().__init__(text)


class Interrupted(SimulationError):
    """A run stopped by a signal (``signal_name``: ``SIGINT`` for Ctrl-C, ``SIGTERM``),
    cleanly, between steps: the rows up to there are kept (``results``). The exit status
    of the command line is 128 + ``signum`` (130, 143), as a shell reports such a stop."""

    def __init__(self, signum: int, signal_name: str, time: Optional[float]):
        self.signum, self.signal_name = signum, signal_name
        super().__init__("master", "run", time, detail=f"interrupted by {signal_name}")
