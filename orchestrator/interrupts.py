"""Ctrl-C during a run, taken between steps rather than wherever Python happens to be.

The FMUs are Python slaves running in this interpreter: a ``KeyboardInterrupt`` raised
while one of them is executing escapes into pythonfmu, which turns it into ``fmi2Fatal``,
and the run would stop blaming that FMU ("component 'trajectory' failed in fmi2GetReal:
status fatal ... unknown error"). :func:`deferred_interrupt` replaces the SIGINT handler
for the duration of a run by one that only raises a flag; the master checks it between
steps and stops cleanly, naming itself. A second Ctrl-C raises at once (a hung FMU call
can still be interrupted).
"""
from __future__ import annotations

import signal
import threading
from contextlib import contextmanager
from typing import Iterator


class InterruptFlag:
    """Set by the first SIGINT of a run (:attr:`raised`)."""

    def __init__(self) -> None:
        self.raised = False

    def handle(self, signum, frame) -> None:
        if self.raised:
            raise KeyboardInterrupt
        self.raised = True


@contextmanager
def deferred_interrupt() -> Iterator[InterruptFlag]:
    """The flag of SIGINT while the block runs; outside the main thread (a sweep worker,
    where Python delivers no signal) a flag that stays down."""
    flag = InterruptFlag()
    if threading.current_thread() is not threading.main_thread():
        yield flag
        return
    previous = signal.signal(signal.SIGINT, flag.handle)
    try:
        yield flag
    finally:
        signal.signal(signal.SIGINT, previous)
