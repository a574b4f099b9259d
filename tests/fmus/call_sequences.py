"""Random sequences of legal and illegal FMI calls on one FMU, as a hypothesis state machine
(issue 16, item 3). Run as a script, in a process of its own, by test_conformance.py::

    python call_sequences.py FMU_PATH FMI_VERSION EXAMPLES

so that a host that dies shows as an exit status, not as a dead test process. Exit 0 when
every example held the properties below; hypothesis prints the shortest failing sequence
otherwise.

The machine models the FMI state machine as ``fmus/block.py`` enforces it (instantiated,
initialisation mode, step mode, terminated; the lenient calls it documents: a get in any
state, terminate in initialisation mode, no setup experiment). Each rule makes a call,
legal or not; after each:

* the host process is alive (else the script dies);
* an illegal call logs an error (status Error) naming the call, and from then on every
  step is refused: ``fmi2Discard`` / ``fmi3Error``, never a crash or Fatal;
* a legal call on an instance that has not failed logs no error and returns OK, and a
  legal step returns OK;
* a non-step call returns OK or Error, never anything else, and Error only with an error
  logged by that call;
* every real output reads as a finite number.

A refused non-step call may return OK or Error: FMI lets an FMU report the error through
the logger alone or through the status as well. pythonfmu and pythonfmu3 let a non-step
call return only OK (or Fatal, which destroys the instance), so an illegal non-step call
of a pythonfmu build returns OK with its logged error, and the next step is the refusal
a host sees; the native builds return Error (docs/fmu-design.md, "In a foreign host").
The counts say which: ``illegal calls returned Error`` of the ``illegal calls logged``.
"""
from __future__ import annotations

import math
import os
import sys
from pathlib import Path

import fmpy
from fmpy.fmi1 import FMICallException
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from hypothesis.stateful import (RuleBasedStateMachine, initialize, invariant, precondition,
                                 rule)

sys.path.insert(0, str(Path(__file__).parent))
from conftest import FMI2_ERROR, FMI2_FATAL, fmu3_instance, fmu_instance  # noqa: E402

INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED = "instantiated", "init", "step", "done"
#: The status of a refused step (the same numbers in FMI 2.0 and 3.0).
REFUSED_STEP = {2: 2, 3: 3}
#: The statuses a non-step call may return: OK and Error (FMI 2.0 and 3.0 alike).
OK, ERROR = 0, 3
UNKNOWN = 99_999
#: Accessors of each version, by value type, for the unknown value reference.
ACCESSORS = {2: ("Real", "Integer", "Boolean", "String"),
             3: ("Float64", "Int32", "Int64", "UInt64", "Boolean", "String")}
BAD_STEPS = ("zero", "negative", "nan step", "infinite step", "nan time", "behind", "ahead")
#: What the examples did, over all of them (printed at the end, checked by the test).
COUNTS = {"calls": 0, "steps taken": 0, "steps refused": 0, "illegal calls logged": 0,
          "illegal calls returned Error": 0}


def machine(path: str, version: int, directory: str):
    """The state machine class for the FMU at ``path`` (extracted in ``directory``)."""
    description = fmpy.read_model_description(path)
    variables = description.modelVariables
    reals = ("Real", "Float64")
    inputs = [v for v in variables if v.causality == "input" and v.type in reals]
    outputs = [v for v in variables if v.causality == "output" and v.type in reals]
    parameters = [v for v in variables if v.causality == "parameter" and v.type in reals]
    sample = next((float(v.start) for v in variables if v.name == "dT"), 1e-3)
    open_instance = fmu_instance if version == 2 else fmu3_instance

    class CallSequences(RuleBasedStateMachine):
        def __init__(self):
            super().__init__()
            self.context = open_instance(Path(path), unzip_directory=Path(directory))
            self.instance = self.context.__enter__()
            self.slave = getattr(self.instance.slave, "fmu3", self.instance.slave)
            self.mode = INSTANTIATED
            self.failed = False
            self.time = None  # where the next step must start, once known
            self.calls = []

        # -------------------------------------------------------------- helpers
        def _call(self, label, action, legal):
            """Make a non-step call; check its status and its log against ``legal``."""
            self.calls.append(label)
            COUNTS["calls"] += 1
            before = len(self.instance.errors())
            try:
                action()
                status = OK
            except FMICallException as error:  # fmpy raises on any status but OK
                status = error.status
            logged = self.instance.errors()[before:]
            assert status in (OK, ERROR), f"{label} returned {status} ({self.calls})"
            assert status == OK or logged, \
                f"{label} returned Error and logged none ({self.calls})"
            if not legal:
                assert logged, f"illegal {label} logged no error ({self.calls})"
                COUNTS["illegal calls logged"] += 1
                COUNTS["illegal calls returned Error"] += status == ERROR
                self.failed = True
            elif not self.failed:
                assert status == OK and not logged, \
                    f"legal {label} returned {status}, logged {logged} ({self.calls})"

        # -------------------------------------------------------------- life cycle
        @precondition(lambda self: version == 2)
        @rule()
        def setup_experiment(self):
            legal = self.mode == INSTANTIATED
            self._call("setupExperiment", lambda: self.slave.setupExperiment(startTime=0.0),
                       legal)
            if legal:
                self.time = 0.0

        @rule()
        def enter_initialization(self):
            legal = self.mode == INSTANTIATED
            call = (self.slave.enterInitializationMode if version == 2 else
                    lambda: self.slave.enterInitializationMode(startTime=0.0))
            self._call("enterInitializationMode", call, legal)
            if legal:
                self.mode = INITIALIZATION

        @rule()
        def exit_initialization(self):
            legal = self.mode == INITIALIZATION
            self._call("exitInitializationMode", self.slave.exitInitializationMode, legal)
            if legal:
                self.mode = STEPPING

        @rule()
        def terminate(self):
            legal = self.mode in (INITIALIZATION, STEPPING)
            self._call("terminate", self.slave.terminate, legal)
            if legal:
                self.mode = TERMINATED

        @initialize(start=st.sampled_from(("instantiated", "step mode", "step mode")),
                    count=st.integers(0, 10))
        def start_in(self, start, count):
            """Two examples in three begin with the legal way into step mode and ``count``
            good steps, so that sequences step before their first illegal call."""
            if start == "step mode":
                self.initialization()
                self.steps(count)

        @precondition(lambda self: self.mode == INSTANTIATED)
        @rule()
        def initialization(self):
            """The legal way in, as one rule."""
            if version == 2:
                self.setup_experiment()
            self.enter_initialization()
            self.exit_initialization()

        # -------------------------------------------------------------- steps
        @precondition(lambda self: self.mode == STEPPING)
        @rule(count=st.integers(1, 5))
        def steps(self, count):
            """``count`` good steps."""
            for _ in range(count):
                self.step(None)

        @rule(bad=st.one_of(st.none(), st.sampled_from(BAD_STEPS)))
        def step(self, bad):
            """A step, good (``None``) or one of :data:`BAD_STEPS`, in any state."""
            current = self.time if self.time is not None else 0.0
            h = sample
            if bad is not None:
                current, h = {
                    "zero": (current, 0.0), "negative": (current, -h),
                    "nan step": (current, math.nan), "infinite step": (current, math.inf),
                    "nan time": (math.nan, h), "behind": (current - h, h),
                    "ahead": (current + 5 * h, h)}[bad]
            off_time = bad in ("behind", "ahead") and self.time is None  # nothing to check
            legal = self.mode == STEPPING and (bad is None or off_time)
            self.calls.append(f"doStep({current}, {h})")
            COUNTS["calls"] += 1
            try:
                self.instance.step(current, h)
                status = 0
            except FMICallException as error:
                status = error.status
            if legal and not self.failed:
                assert status == 0, f"a legal step returned {status} ({self.calls})"
                COUNTS["steps taken"] += 1
                self.time = current + h
            else:
                assert status == REFUSED_STEP[version], \
                    f"a refused step returned {status} ({self.calls})"
                COUNTS["steps refused"] += 1
                self.failed = True

        # -------------------------------------------------------------- values
        @precondition(lambda self: inputs)
        @rule(data=st.data())
        def set_input(self, data):
            variable = data.draw(st.sampled_from(inputs))
            value = float(variable.start) + data.draw(st.floats(-1e-3, 1e-3))
            self._call(f"set {variable.name}", lambda: self.instance.set({variable.name: value}),
                       self.mode != TERMINATED)

        @precondition(lambda self: parameters)
        @rule(data=st.data())
        def set_parameter(self, data):
            variable = data.draw(st.sampled_from(parameters))
            legal = self.mode in (INSTANTIATED, INITIALIZATION)
            self._call(f"set {variable.name}",
                       lambda: self.instance.set({variable.name: float(variable.start)}), legal)

        @rule(kind=st.sampled_from(ACCESSORS[version]), setter=st.booleans())
        def unknown_value_reference(self, kind, setter):
            value = {"String": "x", "Boolean": True}.get(kind, 1.0 if kind in reals else 1)
            if setter:
                call = lambda: getattr(self.slave, f"set{kind}")([UNKNOWN], [value])  # noqa
            else:
                call = lambda: getattr(self.slave, f"get{kind}")([UNKNOWN])  # noqa
            self._call(f"{'set' if setter else 'get'}{kind}([{UNKNOWN}])", call, False)

        @invariant()
        def outputs_read_finite(self):
            if outputs:
                values = self.instance.get(*(v.name for v in outputs))
                assert all(math.isfinite(v) for v in values), (values, self.calls)
            assert all(m.status < FMI2_FATAL for m in self.instance.messages), self.calls
            assert all(m.status <= FMI2_ERROR for m in self.instance.messages)

        def teardown(self):
            if os.environ.get("CALL_SEQUENCES_TRACE"):
                print(self.calls)
            if self.mode in (INITIALIZATION, STEPPING):
                self.slave.terminate()  # legal: returns OK
            self.instance.initialized = False
            self.context.__exit__(None, None, None)  # frees the instance

    return CallSequences


def main() -> int:
    path, version, examples = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    directory = fmpy.extract(path)
    CallSequences = machine(path, version, str(directory))
    CallSequences.TestCase.settings = settings(
        max_examples=examples, stateful_step_count=25, deadline=None, derandomize=True,
        database=None, suppress_health_check=list(HealthCheck))
    from hypothesis.stateful import run_state_machine_as_test
    run_state_machine_as_test(CallSequences, settings=CallSequences.TestCase.settings)
    print(f"{examples} call sequences held: " + ", ".join(f"{v} {k}" for k, v in COUNTS.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
