"""FMUs in worker processes of their own: a crash, ``exit`` or hang of an FMU becomes a
named failure of that component, and the master keeps every row.

:class:`IsolatedInstance` stands in for an :class:`~orchestrator.core.binding.FmuInstance`
in the master: each call goes through a pipe to a worker process (``spawn``ed, so it shares
nothing with the master) that holds the real instance (:func:`serve`), and comes back with
the result, or the error the real instance raised, and the messages the FMU logged. When
the worker dies (a segmentation fault, an ``exit`` in the FMU) or does not answer within
``timeout`` seconds, the call raises a :class:`~orchestrator.core.errors.SimulationError`
naming the component, the call, the time and how the process ended; the master then stops
as on any failure, keeping the rows recorded so far. This is what libcosim's and ecos's
proxy FMUs do.

Every call costs a round trip between processes (tens of microseconds:
``tests/benchmarks/isolation.py``), so isolate the FMUs you do not trust, not all.
"""
from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
from collections import deque
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from .binding import (LOG_MESSAGES_KEPT, Fmi2Instance, Fmi3Instance, Transfer,
                      TypedTransfer, open_instance)
from .errors import SimulationError, Terminated
from .fmu_interface import FmuInterface

#: Seconds an isolated FMU may take to answer one call before it is deemed hung.
DEFAULT_TIMEOUT_S = 60.0


def serve(connection) -> None:
    """The worker: take ``(name, interface)``, open the instance, then answer calls
    ``(method, args)`` until ``close``. Each answer is ``(kind, value, messages)``:
    ``kind`` is ``"ok"`` (``value`` the result), ``"error"`` (the SimulationError's
    fields), ``"terminated"``, or ``"skipped"`` for a call after a failure (nothing more
    is done but ``close``); ``messages`` are those the FMU logged since the last answer."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the master's to take
    name, interface = connection.recv()
    instance, transfers, sent, failed = None, [], 0, False

    def answer(kind, value):
        nonlocal sent
        logged = len(instance.messages) + instance.messages_dropped if instance else 0
        new = min(logged - sent, len(instance.messages)) if instance else 0
        fresh = list(instance.messages)[len(instance.messages) - new:] if new else []
        sent = logged
        connection.send((kind, value, fresh))

    while True:
        method, args = connection.recv()
        if failed and method != "close":  # a posted call failed: nothing more is done
            answer("skipped", None)
            continue
        try:
            if method == "open":  # returns the folder it extracted the FMU into
                instance = open_instance(name, interface)
                result = instance._unzip
            elif method == "transfer":  # names: register a real transfer, return its id
                transfers.append(instance.transfer(args[0]))
                result = len(transfers) - 1
            elif method == "set_reals":
                transfer = transfers[args[0]]
                transfer.values[:] = np.frombuffer(args[1])
                instance.set_reals(transfer)
                result = None
            elif method == "get_reals":
                result = instance.get_reals(transfers[args[0]]).tobytes()
            elif method == "typed_spec":  # (FMI type, names, setting): the call to make
                typed = instance.typed_transfer(args[0], args[1], None, [], args[2])
                result = (typed.call, typed.function.__name__, typed.vr)
            elif method == "typed_call":  # (call, fmpy method name, arguments...)
                result = instance._checked_call(args[0], getattr(instance._fmu, args[1]),
                                                *args[2:])
            elif method == "close":
                if instance is not None:
                    instance.close()
                answer("ok", None)
                return
            else:
                result = getattr(instance, method)(*args)
            answer("ok", result)
        except Terminated as request:
            failed = True
            answer("terminated", (request.component, request.time))
        except SimulationError as error:
            failed = True
            answer("error", (error.component, error.call, error.time, error.messages,
                             error.detail))
        except Exception as error:  # a bad request: said as the failure of that call
            failed = True
            answer("error", (name, method, getattr(instance, "time", None), [],
                             f"the worker process could not do it: {error!r}"))


class IsolatedInstance:
    """An FMU instance in a worker process (see the module docstring); the interface the
    master uses of :class:`~orchestrator.core.binding.FmuInstance`."""

    def __init__(self, name: str, interface: FmuInterface,
                 timeout: float = DEFAULT_TIMEOUT_S):
        self.name, self.interface, self.timeout = name, interface, timeout
        self.FMI = "fmi3" if interface.fmi_version == "3.0" else "fmi2"
        self.time: Optional[float] = None
        self.messages = deque(maxlen=LOG_MESSAGES_KEPT)
        self.messages_dropped = 0
        self._transfers = {}  # id(local Transfer) -> the worker's transfer id
        self._pending = []  # the calls posted whose answers are not read yet
        ours, theirs = socket.socketpair()
        root = str(Path(__file__).resolve().parents[2])  # where `orchestrator` is
        path = os.pathsep.join([root, *filter(None, [os.environ.get("PYTHONPATH")])])
        self._process = subprocess.Popen(
            [sys.executable, "-m", "orchestrator.core.isolation", str(theirs.fileno())],
            pass_fds=[theirs.fileno()], env={**os.environ, "PYTHONPATH": path},
            stdin=subprocess.DEVNULL)
        theirs.close()
        self._connection = Connection(ours.detach())
        self._connection.send((name, interface))
        self._closed = False
        self._unzip = None
        self._unzip = self._call("loading the FMU", "open")

    # ------------------------------------------------------------------ the pipe
    def _post(self, call: str, method: str, *args) -> None:
        """Send ``method(*args)`` without waiting: its answer is read, and its error
        raised, by the next :meth:`_call` (a set is always followed by a call of the same
        instance in the same step; the worker skips what follows a failure)."""
        self._send(call, method, args)
        self._pending.append(call)

    def _call(self, call: str, method: str, *args):
        """Send ``method(*args)`` to the worker and return its result, after the answers
        to the calls posted before; ``call`` names the FMI call in errors."""
        self._send(call, method, args)
        calls, self._pending = [*self._pending, call], []
        answers = [self._answer(c) for c in calls]
        for kind, value in answers:
            if kind == "terminated":
                raise Terminated(*value)
            if kind == "error":
                component, failed_call, time, logged, detail = value
                raise SimulationError(component, failed_call, time, logged, detail=detail)
        return answers[-1][1]

    def _send(self, call: str, method: str, args: tuple) -> None:
        if self._closed:
            raise SimulationError(self.name, call, self.time,
                                  detail="its process has ended before")
        try:
            self._connection.send((method, args))
        except OSError:
            raise SimulationError(self.name, call, self.time,
                                  detail=self._how_it_ended()) from None

    def _answer(self, call: str) -> tuple:
        """The next answer ``(kind, value)``, its messages kept."""
        try:
            if not self._connection.poll(self.timeout):
                self._end_process()
                raise SimulationError(self.name, call, self.time, detail=(
                    f"its process did not answer within {self.timeout:g} s and was killed "
                    f"(--isolate: the FMU hangs)"))
            kind, value, messages = self._connection.recv()
        except (EOFError, OSError):
            raise SimulationError(self.name, call, self.time,
                                  detail=self._how_it_ended()) from None
        for message in messages:
            if len(self.messages) == LOG_MESSAGES_KEPT:
                self.messages_dropped += 1
            self.messages.append(message)
        return kind, value

    def _how_it_ended(self) -> str:
        self._closed = True
        try:
            code = self._process.wait(5.0)
        except subprocess.TimeoutExpired:
            code = None
        if code is None:
            self._end_process()
            return "its process stopped answering (--isolate)"
        if code < 0:
            try:
                name = signal.Signals(-code).name
            except ValueError:
                name = f"signal {-code}"
            return f"its process was killed by {name} (--isolate: the FMU crashed)"
        return f"its process exited with status {code} (--isolate: the FMU exited)"

    def _end_process(self) -> None:
        self._closed = True
        self._process.kill()
        self._process.wait()

    # ------------------------------------------------------------------ the FMI calls
    def instantiate(self, start_time: float, stop_time: Optional[float]) -> None:
        self.time = start_time
        self._call(f"{self.FMI}Instantiate", "instantiate", start_time, stop_time)

    def set_parameters(self, values: dict) -> None:
        self._call("setting parameters", "set_parameters", values)

    def value(self, name: str):
        return self._call(f"reading {name}", "value", name)

    def enter_initialization_mode(self) -> None:
        self._call(f"{self.FMI}EnterInitializationMode", "enter_initialization_mode")

    def exit_initialization_mode(self) -> None:
        self._call(f"{self.FMI}ExitInitializationMode", "exit_initialization_mode")

    def transfer(self, names: Sequence[str], into=None) -> Transfer:
        """A local Transfer (its values where the master wants them) and its twin in the
        worker."""
        local = Transfer(list(range(len(names))), into, len(names))
        self._transfers[id(local)] = self._call("preparing transfers", "transfer", list(names))
        return local

    def typed_transfer(self, fmi_type: str, names: Sequence[str], store, positions,
                       setting: bool, transform=None) -> TypedTransfer:
        """A TypedTransfer whose FMI call the worker makes (:meth:`_checked_call`)."""
        call, function, references = self._call("preparing transfers", "typed_spec",
                                                 fmi_type, list(names), setting)
        kind = Fmi3Instance if self.FMI == "fmi3" else Fmi2Instance
        return TypedTransfer(call, function, references, store, positions, self,
                             None if setting else kind.DECODE.get(fmi_type), transform)

    def _checked_call(self, call: str, function: str, *args):
        """The worker's instance makes the fmpy call ``function`` (a name) and checks it."""
        return self._call(call, "typed_call", call, function, *args)

    def set_reals(self, transfer: Transfer) -> None:
        for extra in transfer.extra:
            extra.write()
        if transfer.size:
            self._post(f"{self.FMI}SetReal" if self.FMI == "fmi2" else "fmi3SetFloat64",
                       "set_reals", self._transfers[id(transfer)], transfer.values.tobytes())

    def get_reals(self, transfer: Transfer) -> np.ndarray:
        if transfer.size:
            data = self._call(f"{self.FMI}GetReal" if self.FMI == "fmi2" else "fmi3GetFloat64",
                              "get_reals", self._transfers[id(transfer)])
            transfer.values[:] = np.frombuffer(data)
        for extra in transfer.extra:
            extra.read()
        return transfer.values

    def do_step(self, time: float, step: float) -> None:
        self.time = time
        self._call(f"{self.FMI}DoStep", "do_step", time, step)

    def close(self) -> None:
        """Terminate and free the instance in its worker, and end the worker; never
        raises."""
        if not self._closed:
            try:
                self._call("closing", "close")
            except (SimulationError, Terminated):
                pass
        self._closed = True
        try:
            self._process.wait(5.0)
        except subprocess.TimeoutExpired:
            self._end_process()
        self._connection.close()
        if self._unzip is not None:  # left behind by a worker that died
            shutil.rmtree(self._unzip, ignore_errors=True)


if __name__ == "__main__":  # the worker process: python -m orchestrator.core.isolation FD
    serve(Connection(int(sys.argv[1])))
