"""The master's fixed-step loop compiled (``stepping.c``): when it applies, and its plan.

The Python loop (:meth:`~orchestrator.core.master.Master._loop`) costs about 2 us of
interpreter and ctypes per FMI call, more than a native FMU's whole step. The compiled
loop makes the same calls on the same buffers in the same order with the same times
(``t_0 + k h`` from the integer step count), so its results are bit for bit those of the
Python loop; it runs blocks of steps between which the master records the rows, reports
progress and takes Ctrl-C.

It applies when the loop needs nothing but FMI calls and real transfers
(:func:`unsupported` says what stops it): no extension hooks (observers other than the
recorder, manipulators, a time rule), no algebraic loop solved at each step, no typed or
transformed transfers, and instances that are plain fmpy FMI 2.0 or 3.0 instances of
:mod:`~orchestrator.core.binding`. Unlike the Python loop it checks the outputs for
finite values after every step, even when the recorder could (it costs nothing here), so
a non-finite output stops the run at once.
"""
from __future__ import annotations

import ctypes
from ctypes import (Structure, addressof, c_double, c_int, c_long, c_size_t, c_ssize_t,
                    c_void_p)
from typing import List, Optional, Sequence

import numpy as np

from .binding import Fmi2Instance, Fmi3Instance

try:
    from . import _stepping
except ImportError:  # not built (no C compiler at install): the Python loop runs
    _stepping = None

#: What stopped a block (stepping.c): a failed set, get or step, an FMI 3.0 step's
#: flags, a non-finite output.
COMPLETED, FAILED_SET, FAILED_GET, FAILED_STEP, STEP_FLAGS, NON_FINITE = range(6)


class Entry(Structure):
    """One component's stepping (``Entry`` in stepping.c)."""

    _fields_ = [("fmi_version", c_int), ("instance", c_void_p), ("set_real", c_void_p),
                ("get_real", c_void_p), ("do_step", c_void_p),
                ("in_vr", c_void_p), ("in_nvr", c_size_t), ("in_size", c_size_t),
                ("in_values", c_void_p), ("sources", c_void_p),
                ("out_vr", c_void_p), ("out_nvr", c_size_t), ("out_size", c_size_t),
                ("out_values", c_void_p), ("where", c_ssize_t),
                ("multiple", c_long), ("phase", c_long), ("offset", c_long),
                ("macro_step", c_double),
                ("on_old_values", c_int), ("deferred", c_int), ("refreshed", c_int),
                ("errors_logged", c_void_p),
                ("event", c_void_p), ("terminate", c_void_p), ("early", c_void_p),
                ("last_time", c_void_p), ("step_time", c_double)]


class Plan(Structure):
    """A block of base steps to run (``Plan`` in stepping.c)."""

    _fields_ = [("entries", c_void_p), ("n_entries", c_long), ("y", c_void_p),
                ("n_y", c_long), ("checked", c_void_p), ("n_checked", c_long),
                ("t0", c_double), ("h", c_double), ("k_begin", c_long), ("k_end", c_long),
                ("rows", c_void_p), ("held", c_void_p),
                ("k_stopped", c_long), ("entry_stopped", c_long),
                ("status", c_int), ("errors_before", c_int)]


def unsupported(steppings: Sequence, hooked: bool, time_rule) -> Optional[str]:
    """Why the compiled loop cannot run these steppings (None: it can). ``hooked``: some
    extension has a per-step hook."""
    if _stepping is None:
        return "the compiled loop is not built (orchestrator/core/stepping.c)"
    if hooked or time_rule is not None:
        return "an extension hooks into every step"
    for s in steppings:
        if type(s.instance) not in (Fmi2Instance, Fmi3Instance):
            return f"component {s.name!r} is not a plain FMI instance (isolated or wrapped)"
        if s.loop is not None:
            return f"component {s.name!r} closes an algebraic loop"
        if s.inputs.extra or s.outputs.extra:
            return f"component {s.name!r} has typed or transformed transfers"
    return None


class CompiledLoop:
    """The plan of one run's steppings over the output vector ``y``; :meth:`run` steps a
    block. ``checked``: the positions of ``y`` checked for finite values (None: all)."""

    def __init__(self, steppings: Sequence, y: np.ndarray, checked: Optional[np.ndarray],
                 t0: float, h: float, max_block: int):
        self.steppings = list(steppings)
        self.y = y
        self._keep = []  # arrays the plan points into
        self.entries = (Entry * len(self.steppings))()
        for entry, s in zip(self.entries, self.steppings):
            self._fill(entry, s)
        self._checked = None if checked is None else np.ascontiguousarray(checked, np.intp)
        self.rows = np.empty((max_block, len(y)))
        self._held = (c_long * max(1, len(self.steppings)))()
        self.plan = Plan(entries=addressof(self.entries), n_entries=len(self.steppings),
                         y=y.ctypes.data, n_y=len(y),
                         checked=None if self._checked is None else self._checked.ctypes.data,
                         n_checked=0 if self._checked is None else len(self._checked),
                         t0=t0, h=h, rows=self.rows.ctypes.data, held=addressof(self._held))

    def _fill(self, entry: Entry, s) -> None:
        instance, inputs, outputs = s.instance, s.inputs, s.outputs
        entry.fmi_version = 3 if isinstance(instance, Fmi3Instance) else 2
        entry.instance = instance._component
        entry.set_real, entry.get_real, entry.do_step = (
            ctypes.cast(f, c_void_p).value
            for f in (instance._set_real, instance._get_real, instance._do_step))
        entry.in_vr, entry.in_nvr, entry.in_size = addressof(inputs.vr), inputs.n_vr, inputs.size
        entry.in_values = addressof(inputs.buffer)
        if s.sources is not None:
            sources = np.ascontiguousarray(s.sources, dtype=np.intp)
            self._keep.append(sources)
            entry.sources = sources.ctypes.data
        entry.out_vr, entry.out_nvr = addressof(outputs.vr), outputs.n_vr
        entry.out_size, entry.out_values = outputs.size, addressof(outputs.buffer)
        entry.where = s.where.start
        entry.multiple, entry.phase, entry.offset = s.multiple, s.phase, s.offset
        entry.macro_step = s.macro_step
        entry.on_old_values, entry.deferred = s.on_old_values, s.deferred
        entry.refreshed = s.refreshed
        entry.errors_logged = addressof(instance.error_count)
        if entry.fmi_version == 3:
            entry.event, entry.terminate, entry.early, entry.last_time = (
                addressof(flag) for flag in instance._flags)
        entry.step_time = float("nan")

    def run(self, k_begin: int, k_end: int) -> np.ndarray:
        """Run base steps ``k_begin .. k_end - 1``; returns the output vectors after the
        steps that completed (one row each). Then :meth:`raise_stop` if one did not."""
        plan = self.plan
        plan.k_begin, plan.k_end = k_begin, k_end
        self.stopped = _stepping.step_block(addressof(plan))
        for entry, s in zip(self.entries, self.steppings):
            if entry.step_time == entry.step_time:  # stepped (not NaN)
                s.instance.time = entry.step_time
        return self.rows[:plan.k_stopped - k_begin]

    def raise_stop(self, check_finite) -> None:
        """Raise what the Python loop raises where the block stopped (the failed call's
        error or the termination, through the instance's own checks); a non-finite output
        through ``check_finite(t)``, ``t`` the end of the step."""
        plan = self.plan
        if self.stopped == NON_FINITE:
            check_finite(plan.t0 + (plan.k_stopped + 1) * plan.h)
        entry = self.entries[plan.entry_stopped]
        instance = self.steppings[plan.entry_stopped].instance
        if self.stopped == FAILED_SET:
            instance._check(instance.SET_REAL, plan.status, plan.errors_before)
        elif self.stopped == FAILED_GET:
            instance._check(instance.GET_REAL, plan.status, plan.errors_before)
        elif self.stopped == FAILED_STEP:
            instance._step_refused(plan.status, plan.errors_before)
        elif self.stopped == STEP_FLAGS:
            instance.step_flags(entry.step_time)
        raise AssertionError(f"the compiled loop stopped ({self.stopped}) with no error")


def block_ends(n_steps: int, report_every: Optional[int], max_block: int) -> List[int]:
    """Where the blocks of a run end: at most ``max_block`` steps apart, and at every
    progress report (every ``report_every`` steps; None: no progress is reported)."""
    ends, k = [], 0
    while k < n_steps:
        k = min(n_steps, k + max_block) if report_every is None else \
            min(n_steps, (k // report_every + 1) * report_every, k + max_block)
        ends.append(k)
    return ends
