"""Ctrl-C and SIGTERM during a run, taken between steps rather than wherever Python
happens to be.

The FMUs are Python slaves running in this interpreter: a ``KeyboardInterrupt`` raised
while one of them is executing escapes into pythonfmu, which turns it into ``fmi2Fatal``,
and the run would stop blaming that FMU ("component 'trajectory' failed in fmi2GetReal:
status fatal ... unknown error"); SIGTERM (what ``timeout``, batch schedulers and
``docker stop`` send) would kill the process with nothing written.
:func:`deferred_interrupt` replaces the handlers of :data:`SIGNALS` for the duration of a
run by one that only raises a flag (and notes which signal); the master checks it after
every step and stops cleanly, naming itself. A second signal raises
``KeyboardInterrupt`` at once, so that a hung FMU call can still be interrupted; the
master then still reports the run as interrupted (with the component the interrupt
hit). A block inside another (the master's inside a run's) shares the outer block's
flag, so the run sees what stopped its master.
"""
from __future__ import annotations

import signal
import threading
from contextlib import contextmanager
from typing import Iterator, Optional

#: The signals deferred: Ctrl-C and the polite request to end.
SIGNALS = (signal.SIGINT, signal.SIGTERM)


class InterruptFlag:
    """Set by the first of :data:`SIGNALS` during a run (:attr:`raised`; :attr:`signum`
    is that signal)."""

    def __init__(self) -> None:
        self.raised = False
        self.signum: Optional[int] = None

    def handle(self, signum, frame) -> None:
        if self.raised:
            raise KeyboardInterrupt
        self.raised, self.signum = True, signum

    @property
    def name(self) -> Optional[str]:
        """``"SIGINT"`` or ``"SIGTERM"`` once raised."""
        return None if self.signum is None else signal.Signals(self.signum).name


_active: Optional[InterruptFlag] = None  # the flag of the outermost block running


@contextmanager
def deferred_interrupt() -> Iterator[InterruptFlag]:
    """The flag of SIGINT and SIGTERM while the block runs. A flag that stays down outside
    the main thread (a sweep worker, where Python delivers no signal); a signal that is
    ignored (SIGINT of a background job, ``nohup``) or whose handler Python does not own
    stays as it is."""
    global _active
    if threading.current_thread() is not threading.main_thread():
        yield InterruptFlag()
        return
    if _active is not None:
        yield _active
        return
    flag = InterruptFlag()
    previous = {s: signal.getsignal(s) for s in SIGNALS}
    handled = [s for s, handler in previous.items() if handler not in (signal.SIG_IGN, None)]
    for s in handled:
        signal.signal(s, flag.handle)
    _active = flag
    try:
        yield flag
    finally:
        _active = None
        for s in handled:
            signal.signal(s, previous[s])
