"""The co-simulation master: fixed step, Gauss-Seidel or Jacobi, multi-rate, recorded.

Semantics of one macro step from ``t_n = t_0 + n h`` to ``t_{n+1}`` (time is always
``t_0 + n h`` from an integer step count, never accumulated; ``t_0`` is the system's
start time, 0 unless set):

* **Gauss-Seidel**: in the order of :func:`~orchestrator.core.ordering.step_order`. The
  state-output components (plants, sources) first step on the values at ``t_n`` and
  publish their outputs together; then each feedthrough component steps from its sample
  at ``t_n`` (on the inputs of that sample, set in the previous macro step: FMI's doStep
  uses the inputs set last), sets its inputs from the *current* outputs (so it sees what
  its sources computed in this macro step) and publishes its outputs for ``t_{n+1}``, so
  that a sampled-data block (the PO/PC, a controller) commits at each step the sample it
  published. A *refresh pass* then sets the inputs of every component with a direct-
  feedthrough output whose input was updated after it stepped and reads its outputs again
  (no step), so that every recorded output is consistent with the recorded inputs.
* **Jacobi**: every component sets its inputs from the outputs at ``t_n``, then all step;
  compared with Gauss-Seidel every connection into a later component is one step older.
* **Multi-rate**: a component with ``step_multiple = m`` samples at ``t = k m h`` and
  steps over ``[k m h, (k+1) m h]``; its first sample is the one at ``t = 0`` (its
  initial values). A state-output component steps when its interval begins, on the values
  at ``t_{km}``, and publishes its outputs for ``t_{(k+1)m}`` when the base steps reach
  that time (held until then), together with the other state outputs, so a feedthrough
  consumer stepping in that base step sees them. A feedthrough component (Gauss-Seidel)
  steps when its interval ends, from its sample at ``t_{km}`` on that sample's inputs,
  then takes the sample at ``t_{(k+1)m}``, as it does at ``m = 1``: its output at a
  sample is computed from the inputs at that sample and held for ``m``
  base steps (a sampled-data controller; with ``m`` base steps of ``h`` it gives what a
  single-rate co-simulation at ``m h`` gives it).

Initialisation: parameters are set after instantiation, then in initialisation mode the
outputs are propagated along the connections in step order until they no longer change,
so every input starts from its source's initial value at ``t = 0``.

Extensions (:mod:`~orchestrator.core.observers`): *observers* see each step's values (the
recorder is the first; the energy audit and a tool's recording conventions are others),
*manipulators* may change the inputs passed on (the coupling passivity controller, a
tool's first-step convention), and a *time rule* gives the communication point of each
step. The loop itself knows none of them.

Termination: a component that asks to end the simulation (FMI 2.0 ``fmi2Discard`` with
``fmi2Terminated``, FMI 3.0 ``terminateSimulation``) ends the run there, cleanly: the
results hold every row up to the last completed step and ``info["terminated"]`` says
which component asked and at what time.

Failures: any error of any FMU stops the run; every instance is terminated and freed, the
rows recorded so far are kept in the :class:`~orchestrator.core.recorder.Results` attached to
the :class:`~orchestrator.core.errors.SimulationError` (``error.results``). Ctrl-C is taken
between steps (:mod:`~orchestrator.core.interrupts`) and stops the run the same way. A
NaN or infinite real output stops the run too, naming the component that produced it,
not a consumer that then fails on it, unless the system allows that output to be
non-finite (:meth:`~orchestrator.core.system.System.allow_non_finite`); its row is not
kept. A recorder that keeps every row of every checked output checks them in blocks
(:meth:`~orchestrator.core.recorder.Recorder.watch`); otherwise the loop checks each step.
"""
from __future__ import annotations

import time as wallclock
import warnings
from typing import Callable, Dict, List, NamedTuple, Optional, Sequence

import numpy as np

from .binding import FmuInstance, LinearStep, open_instance
from .compiled_loop import CompiledLoop, block_ends, unsupported
from .errors import ConfigurationError, SimulationError, Terminated, unknown_name
from .fmu_log import kept_messages
from .isolation import DEFAULT_TIMEOUT_S, IsolatedInstance
from .interrupts import deferred_interrupt
from .observers import Manipulator, Observer, TimeRule, hooks
from .loops import LoopSolver
from .ordering import algebraic_loops, state_output_components, step_order
from .recorder import NonFiniteRow, Recorder, RecordingFailed, Results
from .system import System, split_port
from .transformations import delivered


# The per-step finiteness check multiplies by zero: inf * 0 is NaN, which is the point.
warnings.filterwarnings("ignore", "invalid value encountered in dot", RuntimeWarning,
                        __name__)


#: The most base steps the compiled loop runs between two recordings (and checks for
#: Ctrl-C).
COMPILED_BLOCK_STEPS = 1024


def _hot(port) -> bool:
    """Does ``port`` move in the batched Float64 transfers (FMI 2.0 Real, FMI 3.0 Float64)?"""
    return port.type == "Real" and port.fmi_type != "Float32"


def _groups(entries, position, typed_position) -> list:
    """``(FMI type, names, in y, positions)`` per FMI type of ``entries`` (``(FMI type,
    variable, name of the value in y or z)``): Float32 values sit in y, the others in z."""
    groups: Dict[str, tuple] = {}
    for fmi_type, variable, name in entries:
        in_y = fmi_type == "Float32"
        group = groups.setdefault(fmi_type, (fmi_type, [], in_y, []))
        group[1].append(variable)
        group[3].append(position[name] if in_y else typed_position[name])
    return list(groups.values())


def _as_vector(bad: NonFiniteRow, y: np.ndarray) -> np.ndarray:
    """The output vector of a recorded row (what the recorder did not keep from ``y``)."""
    vector = y.copy()
    vector[bad.positions] = bad.values
    return vector


def step_count(stop: float, step: float) -> int:
    """The number of steps ``N`` with ``N h = stop``; refuses a stop that is no multiple."""
    n = round(stop / step)
    if abs(n * step - stop) > 1e-9 * max(abs(stop), step):
        raise ConfigurationError(f"stop time {stop} s is not a multiple of the step {step} s")
    return int(n)


class Stepping(NamedTuple):
    """How the loop steps one component (built once per run)."""

    instance: FmuInstance
    inputs: object         # the input Transfer
    outputs: object        # the output Transfer
    sources: Optional[np.ndarray]  # positions in y of its inputs; None: the set reads y
    where: slice           # its outputs in y
    multiple: int          # its step multiple m
    phase: int             # steps in base step k when (k + phase) % m == 0
    offset: int            # its step starts at base step k + offset (0, or 1 - m)
    macro_step: float      # m h
    on_old_values: bool    # steps on the values at t_n (published after all have stepped)
    deferred: bool         # slow and on old values: publishes at t_{k+m}
    refreshed: bool        # re-read after a later input update (Gauss-Seidel refresh)
    loop: Optional[LoopSolver]  # the algebraic loop solved after it steps (its last member)
    name: str


class Execution:
    """One run's live state, as extensions see it: the components' instances and their
    transfer buffers, and what the run computes where.

    Attributes
    ----------
    master : Master
    step : float
        The base step ``h`` [s].
    n_steps : int
    output_names : list of str
        ``component.variable`` of every entry of the output vector ``y``.
    inputs, outputs : dict
        Per component, the names of its connected inputs and of its real outputs, in the
        order of its transfer buffers.
    """

    def __init__(self, master: "Master", instances: Dict[str, FmuInstance], ins, outs):
        self.master = master
        self.step, self.n_steps = master.system.step, master.n_steps
        self.output_names = master.output_names
        self.inputs, self.outputs = master.inputs, master.outputs
        self._instances, self._ins, self._outs = instances, ins, outs

    def evaluate(self, component: str, y: np.ndarray) -> np.ndarray:
        """Set ``component``'s inputs from ``y`` and read its outputs again (no step): what
        a host that re-reads the outputs after the exchange records. A copy."""
        transfer = self._ins[component]
        np.take(y, self.master.input_positions(component), out=transfer.values)
        self._instances[component].set_reals(transfer)
        return self._instances[component].get_reals(self._outs[component]).copy()


class Master:
    """Runs a resolved :class:`~orchestrator.core.system.System` (see the module docstring).

    Parameters
    ----------
    system : System
    record : sequence of str, optional
        The outputs to record (default: all).
    every, stream_to :
        Recording every ``every``-th step, streamed to the CSV file ``stream_to``
        (:class:`~orchestrator.core.recorder.Recorder`).
    observers : sequence of Observer, optional
        Extensions that see each step's values, after the recorder.
    manipulators : sequence of Manipulator, optional
        Extensions that may change the inputs passed on, in this order.
    time_rule : callable, optional
        ``time_rule(k)``: the communication point base step ``k`` starts from (default
        ``k h``, exact).
    propagate_initial_values : bool, optional
        Propagate the initial outputs along the connections in initialisation mode
        (default True; False is fmpy's convention).
    stepping : {"auto", "compiled", "python"}, optional
        The loop that steps the run: ``"compiled"`` (:mod:`~orchestrator.core.compiled_loop`,
        the same calls in C, bit for bit the same results), ``"python"``, or ``"auto"``
        (default): compiled where it applies. ``results.info["stepping"]`` says which ran
        and ``info["stepping_reason"]`` why not compiled.
    isolate : True or sequence of str, optional
        Run these components' FMUs (True: all) in worker processes of their own
        (:mod:`~orchestrator.core.isolation`): a crash, ``exit`` or hang of one becomes
        its named failure, with every row kept. Each call then costs a round trip.
    isolate_timeout : float, optional
        Seconds an isolated FMU may take to answer one call (default 60).
    """

    STEPPINGS = ("auto", "compiled", "python")

    def __init__(self, system: System, record: Optional[Sequence[str]] = None,
                 every: int = 1, stream_to=None, observers: Sequence[Observer] = (),
                 manipulators: Sequence[Manipulator] = (),
                 time_rule: Optional[TimeRule] = None,
                 propagate_initial_values: bool = True, stepping: str = "auto",
                 isolate=(), isolate_timeout: float = DEFAULT_TIMEOUT_S):
        if stepping not in self.STEPPINGS:
            raise ConfigurationError(f"stepping = {stepping!r}: use one of "
                                     f"{', '.join(self.STEPPINGS)}")
        self.stepping = stepping
        if not system.interfaces:
            system.resolve()
        self.system = system
        self.record = record
        self.every, self.stream_to = every, stream_to
        self.observers, self.manipulators = list(observers), list(manipulators)
        self.time_rule = time_rule
        self.propagate_initial_values = propagate_initial_values
        interfaces = system.interfaces
        self.names = list(system.components)
        #: The components whose FMUs run in worker processes of their own.
        self.isolated = set(self.names) if isolate is True else set(isolate or ())
        unknown = sorted(self.isolated - set(self.names))
        if unknown:
            raise unknown_name("component", unknown[0], self.names)
        if not isolate_timeout > 0:
            raise ConfigurationError(f"isolate timeout = {isolate_timeout}: must be > 0 s")
        self.isolate_timeout = isolate_timeout
        #: The connections, whole-array ones expanded into their elements.
        self.connections = system.scalar_connections()
        connections = [(split_port(c.source), split_port(c.destination))
                       for c in self.connections]
        feedthrough = {n: interfaces[n].feedthrough for n in self.names}
        #: The algebraic loops (groups of components); solved at every step by
        #: Gauss-Seidel (:mod:`~orchestrator.core.loops`), one step late under Jacobi.
        self.loops = algebraic_loops(connections, feedthrough)
        self.order = step_order(self.names, connections, feedthrough, loops=self.loops)
        self.state_output = set(state_output_components(self.names, connections, feedthrough))
        #: The start time t0: the communication points are t0 + n h.
        self.t0 = system.start
        self.n_steps = step_count(system.stop - system.start, system.step)

        # The output vector y: every Float64 (FMI 2.0 Real) output of every component, in
        # order, then every Float32 output; the typed store z: every other output.
        ports = {n: [p for p in interfaces[n].ports.values() if p.shape is None]
                 for n in self.names}  # scalars and array elements
        self.outputs: Dict[str, List[str]] = {
            n: [p.name for p in ports[n] if p.causality == "output" and _hot(p)]
            for n in self.names}
        self.output_names: List[str] = []
        self._slices = {}
        for n in self.names:
            start = len(self.output_names)
            self.output_names += [f"{n}.{v}" for v in self.outputs[n]]
            self._slices[n] = slice(start, len(self.output_names))
        typed_outputs = {n: [p for p in ports[n] if p.causality == "output" and not _hot(p)]
                         for n in self.names}
        self.output_names += [f"{n}.{p.name}" for n in self.names for p in typed_outputs[n]
                              if p.fmi_type == "Float32"]
        #: ``component.variable`` of every entry of the typed store (integers, booleans,
        #: strings, enumerations, binaries).
        self.typed_names: List[str] = [f"{n}.{p.name}" for n in self.names
                                       for p in typed_outputs[n] if p.fmi_type != "Float32"]
        position = {name: i for i, name in enumerate(self.output_names)}
        self._owner = [split_port(name)[0] for name in self.output_names]
        typed_position = {name: i for i, name in enumerate(self.typed_names)}
        # per component: (FMI type, names, in y?, positions) of its typed outputs and inputs
        self._typed_outputs = {n: _groups([(p.fmi_type, p.name, f"{n}.{p.name}")
                                           for p in typed_outputs[n]], position, typed_position)
                               for n in self.names}
        typed_inputs: Dict[str, list] = {n: [] for n in self.names}
        for c in self.connections:
            component, variable = split_port(c.destination)
            port = interfaces[component].ports[variable]
            if not _hot(port):
                typed_inputs[component].append((port.fmi_type, variable, c.source))
        for n in self.names:  # an array's elements in order; a typed array moves whole
            order = {name: k for k, name in enumerate(interfaces[n].ports)}
            typed_inputs[n].sort(key=lambda entry: order[entry[1]])
            for array in {interfaces[n].ports[v].element_of for _, v, _ in typed_inputs[n]}:
                connected = [v for _, v, _ in typed_inputs[n]
                             if interfaces[n].ports[v].element_of == array]
                if array is not None and len(connected) != interfaces[n].ports[array].size:
                    raise ConfigurationError(
                        f"input array {n}.{array} ({interfaces[n].ports[array].fmi_type}) is "
                        f"connected in part ({len(connected)} of "
                        f"{interfaces[n].ports[array].size} elements): connect all its "
                        f"elements or none (only Float64 arrays may be connected in part)")
        self._typed_inputs = {n: _groups(typed_inputs[n], position, typed_position)
                              for n in self.names}
        self.inputs: Dict[str, List[str]] = {n: [] for n in self.names}
        sources: Dict[str, List[int]] = {n: [] for n in self.names}
        feeds = {c.destination: c.source for c in self.connections}
        #: Unconnected elements of partly connected Float64 array inputs: an FMI 3.0 array
        #: is set whole, so these are set from constant entries of y after the outputs,
        #: holding what the FMU had (``(component, element)`` in order).
        self.constants: List[tuple] = []
        for c in self.connections:
            component, variable = split_port(c.destination)
            port = interfaces[component].ports[variable]
            if not _hot(port):
                continue
            if port.element_of is None:
                self.inputs[component].append(variable)
                sources[component].append(position[c.source])
            elif port.element_of not in {interfaces[component].ports[v].element_of
                                         for v in self.inputs[component]}:
                for element in interfaces[component].elements(port.element_of):
                    self.inputs[component].append(element)
                    source = feeds.get(f"{component}.{element}")
                    if source is None:
                        sources[component].append(len(self.output_names)
                                                  + len(self.constants))
                        self.constants.append((component, element))
                    else:
                        sources[component].append(position[source])
        self._sources = {n: np.array(sources[n], dtype=np.intp) for n in self.names}
        # what the connections do to the values they deliver (transformations, units)
        conversions = system.conversions
        self._linear = {}  # component -> (buffer positions, factors, offsets)
        for n in self.names:
            entries = [(j, conversions[f"{n}.{v}"]) for j, v in enumerate(self.inputs[n])
                       if conversions.get(f"{n}.{v}") is not None]
            if entries:
                self._linear[n] = ([j for j, _ in entries], [t.factor for _, t in entries],
                                   [t.offset for _, t in entries])
        rank = {n: i for i, n in enumerate(self.order)}
        loop_of = {m: i for i, group in enumerate(self.loops) for m in group}
        # refreshed: an input fed from later in the order (not from its own loop, which the
        # loop solve makes consistent) reaches a feedthrough output
        self.refresh = [n for n in self.order if any(
            rank[split_port(c.source)[0]] >= rank[n] and split_port(c.destination)[1] in deps
            and (n not in loop_of or loop_of.get(split_port(c.source)[0]) != loop_of[n])
            for c in self.connections if split_port(c.destination)[0] == n
            for deps in interfaces[n].feedthrough.values())]
        self._loop_unknowns = [sorted({position[c.source] for c in self.connections
                                       if split_port(c.source)[0] in group
                                       and split_port(c.destination)[0] in group})
                               for group in self.loops]
        allowed = set(system.non_finite)
        #: The positions of y checked for finite values (None: all of them).
        self._checked = None if not allowed and not self.constants else np.array(
            [i for i, name in enumerate(self.output_names) if name not in allowed],
            dtype=np.intp)
        self.multiples = {n: system.components[n].step_multiple for n in self.names}
        if system.algorithm != "jacobi":
            for group in self.loops:
                if len({self.multiples[n] for n in group}) > 1:
                    raise ConfigurationError(
                        f"the components of the algebraic loop {', '.join(group)} have "
                        f"different step multiples; a loop is solved at common "
                        f"communication points, so give them the same")
        for n, m in self.multiples.items():
            if self.n_steps % m:
                raise ConfigurationError(
                    f"stop time {system.stop} s is not a multiple of the step of component "
                    f"{n!r} ({m} x {system.step} s)")

    def input_positions(self, component: str) -> np.ndarray:
        """The positions in the output vector of what feeds ``component``'s inputs."""
        return self._sources[component]

    def output_slice(self, component: str) -> slice:
        """Where ``component``'s outputs sit in the output vector."""
        return self._slices[component]

    # ------------------------------------------------------------------ running
    def open_instance(self, name: str) -> FmuInstance:
        """A new instance of component ``name`` (FMI 2.0 or 3.0 through fmpy; in a worker
        process of its own if it is isolated)."""
        if name in self.isolated:
            return IsolatedInstance(name, self.system.interfaces[name], self.isolate_timeout)
        return open_instance(name, self.system.interfaces[name])

    def run(self, progress: Optional[Callable[[int], None]] = None) -> Results:
        """Run to the stop time. ``progress(k)`` is called with the steps done so far."""
        system = self.system
        h = system.step
        y = np.zeros(len(self.output_names) + len(self.constants))
        z = np.empty(len(self.typed_names), dtype=object)
        try:
            recorder = Recorder(self.output_names, self.n_steps, h, self.record, self.every,
                                self.stream_to, typed=(self.typed_names, z), start=self.t0)
        except OSError as error:  # the results file cannot be created or written
            raise SimulationError("master", "recording", self.t0, detail=str(error)) from None
        observers = [recorder, *self.observers]
        # a recorder that keeps every row of every checked output checks them itself, in
        # blocks: the loop then checks nothing per step
        checked = np.arange(len(self.output_names)) if self._checked is None else self._checked
        watched = recorder.watch(checked)
        instances: Dict[str, FmuInstance] = {}
        started = interrupt = None
        self._stepping_used = None  # (loop, why not compiled), once the loop starts
        try:
            for n in self.names:
                instances[n] = self.open_instance(n)
            parameters = system.component_parameters()
            for n in self.names:
                instances[n].instantiate(self.t0, system.stop)
                instances[n].set_parameters(parameters[n])
            for k, (n, element) in enumerate(self.constants):
                y[len(self.output_names) + k] = instances[n].value(element)
            self._plan_transfers()
            ins = {n: instances[n].transfer(
                self.inputs[n], (y, int(self._sources[n][0])) if n in self._in_place
                else None) for n in self.names}
            outs = {n: instances[n].transfer(
                self.outputs[n], (y, self._slices[n].start) if n in self._at_once
                else None) for n in self.names}
            for n in self.names:
                linear = self._linear.get(n)
                ins[n].extra = ((LinearStep(ins[n].values, *linear),) if linear else ()) + \
                    tuple(instances[n].typed_transfer(
                        kind, names, y if in_y else z, where, True,
                        delivered([system.conversions.get(f"{n}.{v}") for v in names], kind))
                        for kind, names, in_y, where in self._typed_inputs[n])
                outs[n].extra = tuple(instances[n].typed_transfer(
                    kind, names, y if in_y else z, where, False)
                    for kind, names, in_y, where in self._typed_outputs[n])
            self._solvers = self._loop_solvers(instances, ins, outs, y)
            for n in self.names:
                instances[n].enter_initialization_mode()
            self._initialize(instances, ins, outs, y)
            for n in self.names:
                instances[n].exit_initialization_mode()
            for n in self.order:
                y[self._slices[n]] = instances[n].get_reals(outs[n])
            self._check_finite(y, self.t0)
            execution = Execution(self, instances, ins, outs)
            for manipulator in self.manipulators:
                manipulator.start(execution)
            for observer in observers:
                observer.start(execution, y)
            started = wallclock.perf_counter()
            with deferred_interrupt() as interrupt:
                self._loop(instances, ins, outs, y, observers, progress, interrupt,
                           check_each_step=not watched)
            recorder.scan()
        except Terminated as request:  # a component ended the simulation: not a failure
            bad = self._scanned(recorder, y)
            results = self._finish(recorder, observers, started, instances)
            if bad is not None:
                bad.results = results
                raise bad from None
            results.info["terminated"] = {"component": request.component,
                                          "time": request.time}
            return results
        except (SimulationError, KeyboardInterrupt, NonFiniteRow, RecordingFailed) as error:
            if isinstance(error, RecordingFailed):  # the rows that fitted are kept
                error = SimulationError("master", "recording", self.t0 + max(
                    recorder.rows - 1, 0) * h, detail=str(error))
            elif isinstance(error, NonFiniteRow):
                error = self._non_finite_error(_as_vector(error, y), error.time)
            elif isinstance(error, SimulationError) and error.component != "master":
                # a non-finite output of an earlier step (a watching recorder finds it), or
                # a component that failed on a non-finite input of this step: blame the
                # producer, at the end of the step it computed it in (rows t_0 .. t_k)
                t = self.t0 + (recorder.rows * h if started is not None else 0.0)
                error = self._scanned(recorder, y, error) or \
                    self._non_finite_error(y, t, error) or error
            results = self._finish(recorder, observers, started, instances)
            if isinstance(error, KeyboardInterrupt) or (interrupt and interrupt.raised):
                t = self.t0 + ((recorder.rows - 1) * h if recorder.rows else 0.0)
                hit = "" if isinstance(error, KeyboardInterrupt) else \
                    f" (a second Ctrl-C stopped component {error.component!r} in {error.call})"
                error = SimulationError("master", "run", t,
                                        detail="interrupted by the user" + hit)
            error.results = results
            raise error from None
        except BaseException:
            self._finish(recorder, observers, started, instances)
            raise
        return self._finish(recorder, observers, started, instances)

    def _plan_transfers(self) -> None:
        """Which components' transfers are views of y, for this run's algorithm.

        ``_at_once``: the components published right after their step (Gauss-Seidel,
        direct feedthrough); their gets write straight into y. The others step on old
        values and keep their outputs until they publish. ``_in_place``: the components
        whose inputs come from consecutive entries of y; their sets read y itself (no
        gather). Not with manipulators, which change the inputs they deliver.
        """
        jacobi = self.system.algorithm == "jacobi"
        self._at_once = {n for n in self.names if not jacobi and n not in self.state_output}
        self._in_place = {n for n in self.names if not self.manipulators
                          and n not in self._linear and self._sources[n].size > 0
                          and bool(np.all(np.diff(self._sources[n]) == 1))}

    def _loop_solvers(self, instances, ins, outs, y) -> Dict[str, LoopSolver]:
        """One solver per algebraic loop, keyed by the member that steps last (the loop is
        solved after it by Gauss-Seidel; Jacobi solves it in the initialisation only)."""
        solvers = {}
        for group, unknowns in zip(self.loops, self._loop_unknowns):
            members = [(instances[n], ins[n], outs[n],
                        None if n in self._in_place else self._sources[n], self._slices[n])
                       for n in group]
            solvers[group[-1]] = LoopSolver(members, unknowns, group, self.output_names,
                                            self.system.loop)
        return solvers

    def _finish(self, recorder, observers, started, instances) -> Results:
        wall = 0.0 if started is None else wallclock.perf_counter() - started
        for instance in instances.values():
            instance.close()
        results = recorder.result()
        log = kept_messages(instances)
        simulated = float(results.time[-1]) if len(results.time) else 0.0
        results.info = dict(order=list(self.order), algorithm=self.system.algorithm,
                            step=self.system.step, wall_time_s=wall,
                            realtime_factor=(simulated / wall) if wall > 0 else None)
        if log:
            results.info["fmu_log"] = log
        if self._stepping_used is not None:
            results.info["stepping"], reason = self._stepping_used
            if reason:
                results.info["stepping_reason"] = reason
        if getattr(self, "_solvers", None):
            results.info["algebraic_loops"] = [s.summary() for s in self._solvers.values()]
        if started is not None:
            steps_done = recorder.rows - 1  # the recorder is offered t = 0, then every step
            for observer in observers[1:]:
                observer.finish(steps_done, results.info)
        return results

    def _exchange(self, n, instances, ins, outs, y) -> None:
        """Set the inputs of ``n`` from ``y`` and publish its outputs into ``y``."""
        if n not in self._in_place:
            y.take(self._sources[n], out=ins[n].values, mode="clip")
        instances[n].set_reals(ins[n])
        y[self._slices[n]] = instances[n].get_reals(outs[n])

    def _initialize(self, instances, ins, outs, y) -> None:
        for n in self.order:
            y[self._slices[n]] = instances[n].get_reals(outs[n])
        if not self.propagate_initial_values:
            return
        for _ in range(len(self.names) + 1):
            before = y.copy()
            for n in self.order:
                self._exchange(n, instances, ins, outs, y)
                if n in self._solvers:
                    self._solvers[n].solve(y, self.t0, initial=True)
            if np.array_equal(before, y, equal_nan=True) or self._solvers and np.all(
                    np.abs(y - before) <= self.system.loop.tolerance * np.maximum(1, np.abs(y))):
                return  # settled (a loop's outputs: to the loop tolerance)
        changed = [self.output_names[i] for i in np.nonzero(before != y)[0][:5]]
        raise SimulationError("master", "initialisation", 0.0, detail=(
            f"the initial values did not settle after {len(self.names) + 1} propagation "
            f"passes (still changing: {', '.join(changed)})"))

    def _non_finite_error(self, y, t, consequence=None) -> Optional[SimulationError]:
        """The error for the first non-finite output in ``y`` (not allowed by the system),
        naming the component that produced it: the first in step order whose inputs are
        all finite (else the first); None if every checked output is finite."""
        checked = np.arange(len(self.output_names)) if self._checked is None else self._checked
        bad = checked[~np.isfinite(y[checked])]
        if not bad.size:
            return None
        owners = {self._owner[i] for i in bad}
        culprits = [n for n in self.order if n in owners]
        producer = next((n for n in culprits if np.all(np.isfinite(y[self._sources[n]]))),
                        culprits[0])
        names = [self.output_names[i] for i in bad if self._owner[i] == producer]
        shown = ", ".join(f"{name} = {y[self.output_names.index(name)]}" for name in names[:5])
        detail = (f"non-finite output {shown}; the run stops here (declare an output that may "
                  f"be non-finite with System.allow_non_finite)")
        if consequence is not None and consequence.component != producer:
            detail += f"; then component {consequence.component!r} failed in {consequence.call}"
        return SimulationError(producer, "its outputs", t, detail=detail)

    def _scanned(self, recorder, y, consequence=None) -> Optional[SimulationError]:
        """The error for a non-finite row the watching recorder still holds, if any."""
        try:
            recorder.scan()
        except NonFiniteRow as bad:
            return self._non_finite_error(_as_vector(bad, y), bad.time, consequence)
        return None

    def _check_finite(self, y, t) -> None:
        error = self._non_finite_error(y, t)
        if error is not None:
            raise error

    @staticmethod
    def _publish(held, y) -> None:
        for instance, out, where in held:
            y[where] = instance.get_reals(out)
        held.clear()

    def _steppings(self, instances, ins, outs) -> List[Stepping]:
        jacobi = self.system.algorithm == "jacobi"
        h = self.system.step
        steppings = []
        for n in self.order:
            m = self.multiples[n]
            on_old_values = n not in self._at_once
            # A feedthrough component steps when its interval ends, on the inputs sampled
            # then (see the module docstring); the others when it begins.
            ends = m > 1 and not on_old_values
            steppings.append(Stepping(
                instance=instances[n], inputs=ins[n], outputs=outs[n],
                sources=None if n in self._in_place else self._sources[n],
                where=self._slices[n], multiple=m, phase=1 if ends else 0,
                offset=1 - m if ends else 0, macro_step=m * h,
                on_old_values=on_old_values,
                # A slow component stepped on old values publishes its outputs for
                # t_{k+m} only when the base steps reach t_{k+m}; until then they are held.
                deferred=m > 1 and on_old_values,
                refreshed=n in self.refresh and not jacobi,
                loop=None if jacobi else self._solvers.get(n),
                name=n))
        return steppings

    def _loop(self, instances, ins, outs, y, observers, progress, interrupt,
              check_each_step: bool = True) -> None:
        h = self.system.step
        steppings = self._steppings(instances, ins, outs)
        # Selected by name, looped over as plain tuples: unpacking a tuple subclass (a
        # NamedTuple) in the loop takes the slow generic path of UNPACK_SEQUENCE.
        order = [tuple(s) for s in steppings]
        refresh = [tuple(s) for s in steppings if s.refreshed and not s.deferred]
        held = []  # stepped on the values at t_n, or deferred and due: published together
        report_every = max(1, self.n_steps // 200)
        manipulate = hooks(self.manipulators, Manipulator, "manipulate_inputs")
        before = manipulate + hooks(observers, Observer, "before_step")
        after = hooks(observers, Observer, "end_step")
        time_rule = self.time_rule
        t0 = self.t0
        reason = None if self.stepping == "python" else unsupported(
            steppings, bool(before) or len(after) > 1, time_rule)  # after[0]: the recorder
        if self.stepping == "compiled" and reason is not None:
            raise ConfigurationError(f"the compiled stepping loop cannot run this system: "
                                     f"{reason}")
        if self.stepping != "python" and reason is None:
            self._stepping_used = ("compiled", None)
            return self._compiled_steps(steppings, y, observers[0], progress, interrupt,
                                        report_every)
        self._stepping_used = ("python", reason if self.stepping == "auto" else
                               "asked for (stepping='python')")
        checked = self._checked
        # Any NaN or infinity among the checked outputs makes their dot product with
        # zeros NaN (true), finite values make it 0.0 (false): one call per step.
        zeros = np.zeros(len(y) if checked is None else len(checked)) if check_each_step \
            else None
        for k in range(self.n_steps):
            t = t0 + k * h if time_rule is None else time_rule(k)
            for (instance, inp, out, src, where, m, phase, offset, macro_step, on_old_values,
                 deferred, _, loop, n) in order:
                if (k + phase) % m:
                    if deferred and (k + 1) % m == 0:  # its outputs for t_{k+1} are due
                        held.append((instance, out, where))
                    continue
                if on_old_values:  # set the values at t_n, step
                    if src is not None:
                        y.take(src, out=inp.values, mode="clip")
                    for hook in before:
                        hook(n, k + offset, inp.values, out.values)
                    instance.set_reals(inp)
                    instance.do_step(t, macro_step)
                    if not deferred:  # deferred: read when due, at t_{k+m}
                        held.append((instance, out, where))
                    continue
                # A feedthrough component steps from its sample on the inputs of that
                # sample (set last: when it was taken, or by the refresh pass), then takes
                # the next sample: the inputs from the current outputs (the hooks see them,
                # the manipulators change them), its outputs read back.
                if held:
                    self._publish(held, y)
                instance.do_step(t0 + (k + offset) * h if time_rule is None
                                 else time_rule(k + offset), macro_step)
                if src is not None:
                    y.take(src, out=inp.values, mode="clip")
                for hook in before:
                    hook(n, k + offset, inp.values, out.values)
                instance.set_reals(inp)
                instance.get_reals(out)  # its buffer is y[where]
                if loop is not None:
                    loop.solve(y, t0 + (k + 1) * h)
            self._publish(held, y)
            for instance, inp, out, src, where, m, phase, offset, *_, n in refresh:
                if (k + phase) % m == 0:
                    if src is not None:
                        y.take(src, out=inp.values, mode="clip")
                    for hook in manipulate:  # the inputs the next step uses
                        hook(n, k + offset, inp.values, out.values)
                    instance.set_reals(inp)
                    y[where] = instance.get_reals(out)
            if zeros is not None and (y.dot(zeros) if checked is None
                                      else y.take(checked).dot(zeros)):
                self._check_finite(y, t0 + (k + 1) * h)
            for hook in after:
                hook(k, y)
            if interrupt.raised:  # Ctrl-C, taken between steps
                raise KeyboardInterrupt
            if progress is not None and (k + 1) % report_every == 0:
                progress(k + 1)

    def _compiled_steps(self, steppings, y, recorder, progress, interrupt,
                        report_every) -> None:
        """The loop of :meth:`_loop`, compiled (:mod:`~orchestrator.core.compiled_loop`):
        blocks of steps, each recorded; progress reported and Ctrl-C taken between them
        (blocks of 1024 steps, shorter only to report progress)."""
        ends = block_ends(self.n_steps, report_every if progress is not None else None,
                          COMPILED_BLOCK_STEPS)
        loop = CompiledLoop(steppings, y, self._checked, self.t0, self.system.step,
                            COMPILED_BLOCK_STEPS)
        begin = 0
        for end in ends:
            recorder.end_steps(loop.run(begin, end))
            if loop.stopped:
                loop.raise_stop(lambda t: self._check_finite(y, t))
            if interrupt.raised:
                raise KeyboardInterrupt
            if progress is not None and end % report_every == 0:
                progress(end)
            begin = end
