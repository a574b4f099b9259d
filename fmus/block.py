"""The FMI-independent part of every manipulator-cosim FMU: ports, ranges, values, errors.

An FMU script in ``fmus/`` subclasses :class:`fmus.slave.CosimSlave` (FMI 2.0); the same
class is also built as FMI 3.0 (:mod:`fmus.slave3`). The script declares its ports in
``declare_ports()`` with :meth:`CosimBlock.parameter`, :meth:`CosimBlock.input` and
:meth:`CosimBlock.output` (or their ``vector_`` forms), and implements three hooks that
delegate to a component of ``components/``:

``build_component()``
    create the model from the parameter values (called whenever a parameter changed);
``compute_outputs()``
    write the outputs for the current time, state and inputs;
``advance(t, h)``
    advance the internal state from ``t`` to ``t + h`` with the inputs held (zero-order
    hold over the communication step): the inputs set last before the step call. A block
    whose ``advance`` commits the sample ``compute_outputs`` evaluated (a sampled
    controller, the PO/PC) sets :attr:`CosimBlock.commits_sample`, and the step
    evaluates that sample from the inputs set last if no get did since; a block whose
    outputs depend on its inputs and parameters alone sets :attr:`CosimBlock.memoryless`,
    and a step after a get evaluates nothing;
``stepped()``
    optional: called at the end of a step (after the outputs were evaluated for the new
    time, where they are), to keep what the last evaluation found (a Newton guess);
    ``compute_outputs`` itself changes no state.

What this class guarantees, whatever the FMI version:

* a unit (with its SI base-unit exponents), ``min`` and ``max`` on every real variable;
* truthful output ``dependencies`` (the FMI libraries write none, which FMI reads as
  "depends on every input": a master would then see direct feedthrough, and algebraic
  loops, everywhere);
* outputs that always reflect the current inputs and parameters (they are recomputed
  lazily on the next get after any set), so that a master can propagate values in
  initialisation mode, and output start values that are the true initial outputs for the
  default parameters (``initial="exact"``);
* FMI call semantics: a step advances from the state and the inputs set last, and a get
  changes no state (``compute_outputs`` is a function of the time, the state and the
  inputs; a hook keeps what it evaluates for ``advance`` only as a pending sample).
  Calling a get any number of times, or never, between a set and the step gives the
  same results, bit for bit (tests/fmus/test_call_semantics.py).
* error handling that never lets a Python exception reach the FMI library. pythonfmu
  0.7.0 and pythonfmu3 0.3.4 turn any exception into status Fatal *and destroy the Python
  instance*, so a host that then calls terminate crashes. Instead, a bad parameter or
  input is logged with status Error (category ``logStatusError``) with a message naming
  the variable and its allowed range, and the next step call reports the failure (FMI
  2.0: ``fmi2Discard``, the only failure pythonfmu lets Python return; FMI 3.0:
  ``fmi3Error``); the instance stays valid and can be terminated and freed. A failure is
  permanent for the instance (every later step is refused; outputs keep their last valid
  values, also when the failure is an output that came out NaN or infinite); instantiate
  a new one. Parameters are ``fixed``: setting one after initialisation is such a
  failure. An error the model raises in its own terms is logged with the parameters and
  inputs behind it (those of extreme magnitude, else the inputs and the parameters set).

* calls a foreign host may make in any order, with any value reference, never crash it:
  every get and set of every type the FMI library passes to Python (FMI 2.0: Real,
  Integer, Boolean, String; FMI 3.0: Float64, Int32, Int64, UInt64, Boolean, String)
  refuses a value reference that is no variable of that type, and the FMI state machine
  is enforced: setup experiment and enter initialisation only once, before
  initialisation; exit initialisation only in initialisation mode; a step only after
  it and before terminate, with a finite current time equal to the end of the previous
  step (FMI 3.0: from the second step on; the start time does not reach Python) and a
  finite step size > 0; no set after terminate; terminate only once, after entering
  initialisation. A refused call is logged with status Error naming the call and the
  reason, and it is a failure of the instance like any other (see above: the next step
  is refused, ``fmi2Discard`` / ``fmi3Error``). pythonfmu and pythonfmu3 return OK for
  any call but the step whose Python code does not raise: the log line and the refused
  step are how the host learns of it (see docs/fmu-design.md, "In a foreign host").

* saved FMU state (FMI 2.0 ``fmi2GetFMUstate`` / ``SetFMUstate`` / ``FreeFMUstate`` /
  ``SerializedFMUstateSize`` / ``SerializeFMUstate`` / ``DeSerializeFMUstate``, FMI 3.0
  the ``fmi3...FMUState`` equivalents; ``canGetAndSetFMUstate`` and
  ``canSerializeFMUstate`` are declared true). A state is everything that defines the
  future of the instance (see :meth:`CosimBlock._state_names`): the values of every
  parameter, input and output (``v``), the base's bookkeeping (the time, whether it is
  known, the FMI life-cycle mode, the failure, whether parameters or outputs are stale)
  and every attribute the FMU script adds (its component, the component's state, held
  samples, guesses), pickled together at the get (so objects shared between attributes
  stay shared, and later steps cannot alter a saved state) and unpickled afresh at each
  set (a state can be restored any number of times). Restoring a state restores the
  failure with it: rolling back to a state saved before a failed step is the one way to
  undo a failure. The serialized form is a one-line JSON header (format, FMI version,
  model identifier and a digest of the variables) and the pickle; a state from another
  FMU, another build, or bytes that are no state are refused at
  the set with a logged error (a failure of the instance, like any refused call). Only
  deserialize states you serialized: the payload is a pickle.

The FMI adapters (:class:`fmus.slave.CosimSlave`, :class:`fmus.slave3.CosimSlave3`)
supply the variable objects (:meth:`CosimBlock.declare_variable`), the FMI callbacks and
the model-description details of their version.
"""
from __future__ import annotations

import hashlib
import json
import math
import pickle
from functools import lru_cache
from itertools import chain
from operator import itemgetter
from typing import Callable, Dict, Iterable, List, Optional, Sequence

import numpy as np


def write_range(node, minimum, maximum) -> None:
    """Set the ``min`` and ``max`` attributes of a model-description element (finite
    bounds only; reals with 16 significant digits)."""
    for key, bound in (("min", minimum), ("max", maximum)):
        if bound is not None and math.isfinite(bound):
            node.set(key, str(bound) if isinstance(bound, int) else f"{bound:.16g}")


class SavedState:
    """An FMU state as the FMI library holds it between get, set, serialize and free: the
    identity of the FMU it belongs to and the pickled state (see the module docstring)."""

    __slots__ = ("identity", "payload", "error")

    def __init__(self, identity: Optional[dict], payload: bytes, error: Optional[str] = None):
        self.identity, self.payload, self.error = identity, payload, error


#: The build this module belongs to: the package an FMU build bundles its sources in
#: (``mcosim_<tag>``, see orchestrator/build/fmu_staging.py), ``source`` when imported
#: from the source tree. A saved state names its classes by this package.
BUILD = __name__.split(".")[0] if __name__.startswith("mcosim_") else "source"

#: The first bytes of a serialized state, and its format version.
STATE_MAGIC = b"manipulator-cosim FMU state\n"
STATE_FORMAT = 1
#: The attributes of :class:`CosimBlock` that a state holds (the script's own attributes
#: are added, see :meth:`CosimBlock._state_names`).
BOOKKEEPING = ("v", "time", "_time_known", "_mode", "failure", "_initialized",
               "_parameters_changed", "_outputs_stale")
#: The attributes of :class:`CosimBlock` fixed at instantiation (declarations), which a
#: state does not hold.
DECLARATIONS = ("_ranges", "_choices", "_units", "_inputs", "_outputs", "_dependencies",
                "_starts", "_getters", "_setters", "_real_getters", "_real_setters",
                "_real_names", "_input_names", "_readers", "_writers", "_last_get",
                "_last_set", "_output_values",
                "_fixed_attributes", "_state_identity")


class InvalidValue(ValueError):
    """A parameter or input value outside its allowed range."""


#: The life-cycle states of an instance, as the FMI state machine names them.
INSTANTIATED = "instantiated"
INITIALIZATION = "initialization mode"
STEPPING = "step mode"
TERMINATED = "terminated"

#: How a value of each variable kind is converted for the FMI library, and its value
#: for a refused value reference.
CONVERT = {"real": float, "integer": int, "boolean": bool, "string": str, "int64": int,
           "uint64": int}
DEFAULT = {"real": 0.0, "integer": 0, "boolean": False, "string": "", "int64": 0, "uint64": 0}


@lru_cache(maxsize=None)
def vector_names(name: str, size: int) -> tuple:
    """FMI structured names of a vector: ``x[1] .. x[size]``."""
    return tuple(f"{name}[{i}]" for i in range(1, size + 1))


def reader(names: Sequence[str]) -> Callable[[dict], tuple]:
    """The function that returns the values of ``names`` in a dict, as a tuple (in one C
    call, :func:`operator.itemgetter`, for two names or more)."""
    if len(names) == 0:
        return lambda values: ()
    if len(names) == 1:
        name = names[0]
        return lambda values: (values[name],)
    return itemgetter(*names)


def writer(names: Sequence[str]) -> Callable[[dict, Sequence], None]:
    """The function ``write(values, elements)`` that stores the ``len(names)`` items of
    ``elements`` under ``names`` in the dict ``values``, the counterpart of :func:`reader`:
    one generated assignment ``values[name_1], ..., values[name_n], = elements`` (less
    than half the time of ``values.update(zip(names, elements))``: 0.2 against 0.5 us
    for six; a later name wins, as there). ``elements`` of another length raise
    ValueError."""
    if len(names) == 0:
        return lambda values, elements: None
    targets = ", ".join(f"values[{name!r}]" for name in names)
    namespace: dict = {}
    exec(f"def write(values, elements):\n    {targets}, = elements\n", namespace)
    return namespace["write"]


@lru_cache(maxsize=None)
def vector_reader(name: str, size: int) -> Callable[[dict], tuple]:
    """:func:`reader` of the elements ``name[1..size]``."""
    return reader(vector_names(name, size))


@lru_cache(maxsize=None)
def vectors_reader(names: tuple, size: int) -> Callable[[dict], tuple]:
    """:func:`reader` of the elements of every vector ``names``, one after the other."""
    return reader(sum((vector_names(name, size) for name in names), ()))


@lru_cache(maxsize=None)
def names_reader(names: tuple) -> Callable[[dict], tuple]:
    """:func:`reader` of ``names``, kept."""
    return reader(names)


@lru_cache(maxsize=None)
def vector_writer(name: str, size: int) -> Callable[[dict, Sequence], None]:
    """:func:`writer` of the elements ``name[1..size]``."""
    return writer(vector_names(name, size))


def floats(values) -> list:
    """``values`` (an array or a sequence of numbers) as a list of floats, the same
    numbers (an array of doubles in one call)."""
    if type(values) is np.ndarray and values.dtype.char == "d":
        return values.tolist()
    return list(map(float, values))


def all_finite(values: np.ndarray) -> bool:
    """True if every element of the array ``values`` is finite (their sum is, unless one
    is not or the sum overflows: only then is each looked at; a vector's elements read
    without the view ``ravel`` makes)."""
    flat = values if values.ndim == 1 else values.ravel()
    return math.isfinite(sum(flat.tolist())) or bool(np.isfinite(values).all())


def max_abs(values: np.ndarray) -> float:
    """``float(np.max(np.abs(values)))`` of a non-empty array (NaN if an element is), with
    less work for a small one (as :func:`all_finite` reads the elements)."""
    elements = (values if values.ndim == 1 else values.ravel()).tolist()
    if math.isfinite(sum(elements)):
        return max(map(abs, elements))
    return float(np.max(np.abs(values)))


def beyond(limit: float, bounded: list, *others: list) -> bool:
    """True if an element of the lists ``bounded`` and ``others`` is not finite, or an
    element of ``bounded`` exceeds ``limit`` in magnitude (the divergence guards of the
    plants and the inverse dynamics; by the sum of the elements first, as
    :func:`all_finite` does: only if it is not finite is each looked at)."""
    if math.isfinite(sum(bounded) + sum(map(sum, others))):
        return max(map(abs, bounded)) > limit
    return not all(map(math.isfinite, chain(bounded, *others))) or \
        max(map(abs, bounded)) > limit


#: The most value-reference lists whose names a block keeps for the batched get and set
#: (a host uses a few; one that never repeats a list takes the general path).
BATCHES_KEPT = 64
#: A value-reference list that is not of one kind of variable (kept as such).
MIXED = object()


class CosimBlock:
    """FMI-independent base of the manipulator-cosim FMUs (see the module docstring)."""

    author = "manipulator-cosim"
    license = "MIT"
    description = ""
    #: True for a block whose ``advance`` commits the sample ``compute_outputs``
    #: evaluated: the step evaluates it first if an input changed since the last get.
    commits_sample = False
    #: True for a block whose outputs are a function of its inputs and parameters alone
    #: (no state, no time): a step after a get changes none of them and evaluates nothing.
    memoryless = False
    #: FMI call names used in messages; the adapters set their version's.
    FMI = "fmi"
    GET_REAL, SET_REAL = "GetReal", "SetReal"

    #: Whether the class overrides :meth:`advance` and :meth:`stepped` (set for each
    #: subclass): the step calls neither where it is the base's, which does nothing.
    _advances = _keeps = False

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        cls._advances = cls.advance is not CosimBlock.advance
        cls._keeps = cls.stepped is not CosimBlock.stepped

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        library = set(vars(self))  # the FMI library's attributes: not part of a state
        self.v: Dict[str, object] = {}
        self.time = 0.0
        self._ranges: Dict[str, tuple] = {}
        self._choices: Dict[str, tuple] = {}
        self._units: Dict[str, str] = {}
        self._inputs: List[str] = []
        self._outputs: List[str] = []
        self._dependencies: Dict[str, tuple] = {}
        self._starts: Dict[str, object] = {}
        # Variables by kind and value reference, for the batched get and set of the
        # adapters ("real", "integer", "string"; the other kinds of CONVERT have none).
        self._getters: Dict[str, Dict[int, Callable]] = {kind: {} for kind in CONVERT}
        self._setters: Dict[str, Dict[int, Callable]] = {kind: {} for kind in CONVERT}
        self._real_getters = self._getters["real"]
        self._real_setters = self._setters["real"]
        # The batched get and set of reals: the name in ``v`` of each real variable's (and
        # input's) value reference, and the readers and names of the lists seen so far.
        self._real_names: Dict[int, str] = {}
        self._input_names: Dict[int, str] = {}
        self._readers: Dict[tuple, object] = {}
        self._writers: Dict[tuple, object] = {}
        # The list of the last batched get and set with its reader and writer: a host
        # repeats its lists, and comparing two short lists is cheaper than a tuple's hash.
        self._last_get: tuple = (None, None)
        self._last_set: tuple = (None, None)
        self._mode = INSTANTIATED
        self._time_known = False  # the time of the next step's start is self.time
        self._parameters_changed = True
        self._outputs_stale = True
        self.failure: Optional[str] = None
        self._initialized = False
        self._state_identity: Optional[dict] = None
        self._fixed_attributes = frozenset((library | set(DECLARATIONS)) - set(BOOKKEEPING))
        self.declare_fmi_variables()
        self.declare_ports()
        self._output_values = reader(self._outputs)

    # ------------------------------------------------------------------ declaration
    def declare_fmi_variables(self) -> None:
        """Declare the variables an FMI version requires of every FMU (adapter)."""

    def declare_ports(self) -> None:
        """Declare every parameter, input and output (override)."""

    def declare_variable(self, name: str, kind: str, causality: str, variability: str,
                         description: str, unit: Optional[str], minimum, maximum,
                         getter: Callable, setter: Optional[Callable]) -> int:
        """Register one variable with the FMI library and return its value reference
        (implemented by the adapter).

        ``kind`` is ``"real"``, ``"integer"`` or ``"string"``; ``causality`` and
        ``variability`` are FMI names (``"parameter"``, ``"fixed"``, ...).
        """
        raise NotImplementedError

    def _register(self, name, start, causality, variability, description, unit,
                  minimum=None, maximum=None, kind="real", choices=None):
        self.v[name] = start
        self._starts[name] = start

        def getter(key=name):
            return self.v[key]

        setter = None
        if causality == "parameter":
            def setter(value, key=name):
                if self._initialized:
                    self._fail(f"{self.FMI}Set({key})", InvalidValue(
                        f"parameter {key} is fixed: it cannot change after initialisation"))
                    return
                self.v[key] = value
                self._parameters_changed = True
                self._outputs_stale = True
        elif causality == "input":
            def setter(value, key=name):
                self.v[key] = value
                self._outputs_stale = True
        if choices is not None:
            self._choices[name] = tuple(choices)
        if kind == "real":
            self._units[name] = unit
        reference = self.declare_variable(name, kind, causality, variability, description,
                                          unit, minimum, maximum, getter, setter)
        self._getters[kind][reference] = getter
        if setter is not None:
            self._setters[kind][reference] = setter
        if kind == "real":
            self._real_names[reference] = name
            if causality == "input":
                self._input_names[reference] = name
        self._ranges[name] = (minimum, maximum)

    def parameter(self, name: str, start: float, unit: str, description: str,
                  minimum: float = -math.inf, maximum: float = math.inf):
        """Declare a fixed real parameter with its allowed closed range."""
        self._register(name, float(start), "parameter", "fixed", description, unit,
                       minimum, maximum)

    def integer_parameter(self, name: str, start: int, description: str,
                          minimum: int, maximum: int):
        """Declare a fixed integer parameter (e.g. a choice) with its range."""
        self._register(name, int(start), "parameter", "fixed", description, None,
                       minimum, maximum, kind="integer")

    def choice_parameter(self, name: str, start: str, description: str,
                         choices: Sequence[str]):
        """Declare a fixed string parameter that must be one of ``choices``."""
        self._register(name, str(start), "parameter", "fixed",
                       f"{description} (one of: {', '.join(choices)})", None,
                       kind="string", choices=choices)

    def vector_parameter(self, name: str, start: Sequence[float], unit: str,
                         description: str, minimum=-math.inf, maximum=math.inf):
        for i, (element, value) in enumerate(zip(vector_names(name, len(start)), start)):
            self.parameter(element, value, unit, f"{description} (component {i + 1})",
                           minimum, maximum)

    def input(self, name: str, start: float, unit: str, description: str):
        self._register(name, float(start), "input", "continuous", description, unit)
        self._inputs.append(name)

    def vector_input(self, name: str, start: Sequence[float], unit: str, description: str):
        for i, (element, value) in enumerate(zip(vector_names(name, len(start)), start)):
            self.input(element, value, unit, f"{description} (component {i + 1})")

    def output(self, name: str, unit: str, description: str, depends_on: Iterable[str] = ()):
        """Declare an output and the inputs it depends on directly (feedthrough).

        ``depends_on`` names inputs or input vectors (``"x"`` stands for ``x[1..n]``).
        """
        self._register(name, 0.0, "output", "continuous", description, unit)
        self._outputs.append(name)
        self._dependencies[name] = tuple(depends_on)

    def vector_output(self, name: str, size: int, unit: str, description: str,
                      depends_on: Iterable[str] = ()):
        for i, element in enumerate(vector_names(name, size)):
            self.output(element, unit, f"{description} (component {i + 1})", depends_on)

    def output_dependencies(self) -> Dict[str, List[str]]:
        """For every output, the names of the inputs it depends on directly."""
        result = {}
        for name in self._outputs:
            inputs = []
            for dependency in self._dependencies[name]:
                if dependency in self._inputs:
                    inputs.append(dependency)
                else:
                    elements = [n for n in self._inputs if n.startswith(dependency + "[")]
                    if not elements:
                        raise ValueError(f"output {name} depends on unknown input {dependency}")
                    inputs.extend(elements)
            result[name] = inputs
        return result

    def units_used(self) -> List[str]:
        """Every unit a real variable declares, sorted."""
        return sorted(set(self._units.values()))

    # ------------------------------------------------------------------ value access
    def vector(self, name: str, size: int) -> np.ndarray:
        """The current values of ``name[1..size]`` as an array."""
        return np.array(vector_reader(name, size)(self.v))

    def set_vector(self, name: str, values) -> None:
        """Write ``values`` (floats, or an array) to ``name[1..len(values)]`` as floats."""
        values = floats(values)
        vector_writer(name, len(values))(self.v, values)

    def check_sample_time(self, h: float, name: str = "dT", what: str = "sample time"):
        """Refuse a communication step ``h`` that differs from the parameter ``name``."""
        dT = self.v[name]
        if abs(h - dT) > 1e-9 * dT:
            raise InvalidValue(f"communication step h = {h:g} s differs from the {what} "
                               f"{name} = {dT:g} s; set {name} to the communication step")

    def finite_input(self, name: str, size: Optional[int] = None):
        """An input (or input vector) value, refusing NaN and Inf with a named error."""
        if size is None:
            value = self.v[name]
            if math.isfinite(value):
                return value
            raise InvalidValue(f"input {name} = {value} is not finite")
        return np.array(self.finite_elements(name, size))

    def finite_vectors(self, names: tuple, size: int) -> list:
        """:meth:`finite_input` of each input vector of ``names`` (of ``size`` elements
        each), the elements read and checked at once."""
        elements = self.finite_vector_elements(names, size)
        return [np.array(elements[i:i + size]) for i in range(0, len(elements), size)]

    def finite_vector_elements(self, names: tuple, size: int) -> tuple:
        """The elements of the input vectors ``names`` (of ``size`` elements each), one
        vector after the other, as floats: :meth:`finite_elements` of each, read and
        checked at once."""
        elements = vectors_reader(names, size)(self.v)
        if not math.isfinite(sum(elements)):  # one is not (or the sum overflows)
            for name in names:
                self.finite_elements(name, size)  # refuses the first that is not finite
        return elements

    def finite_elements(self, name: str, size: int) -> tuple:
        """The elements of the input vector ``name[1..size]`` as floats, refusing NaN and
        Inf as :meth:`finite_input` does."""
        elements = vector_reader(name, size)(self.v)
        # A sum of finite values is finite unless it overflows: then each is looked at.
        if not math.isfinite(sum(elements)):
            value = np.array(elements)
            if not np.isfinite(value).all():
                raise InvalidValue(f"input {name} = {value} is not finite")
        return elements

    def finite_inputs(self, names: tuple) -> tuple:
        """The values of the scalar inputs ``names``, refusing NaN and Inf as
        :meth:`finite_input` does (the first in ``names`` that is not finite)."""
        values = names_reader(names)(self.v)
        if not math.isfinite(sum(values)):
            for name, value in zip(names, values):
                if not math.isfinite(value):
                    raise InvalidValue(f"input {name} = {value} is not finite")
        return values

    # ------------------------------------------------------------------ hooks
    def build_component(self) -> None:
        """Create the component from the parameters (override)."""

    def compute_outputs(self) -> None:
        """Write every output for the current time, state and inputs (override)."""
        raise NotImplementedError

    def advance(self, t: float, h: float) -> None:
        """Advance the state from ``t`` to ``t + h``; stateless blocks keep the default."""

    def stepped(self) -> None:
        """Keep what the evaluation at the end of a step found (see the module docstring)."""

    # ------------------------------------------------------------------ error handling
    def _check_parameter_ranges(self) -> None:
        for name, choices in self._choices.items():
            if self.v[name] not in choices:
                raise InvalidValue(f"parameter {name} = {self.v[name]!r} is not one of: "
                                   f"{', '.join(choices)}")
        for name, (low, high) in self._ranges.items():
            if name in self._inputs or name in self._outputs or name in self._choices:
                continue
            value = self.v[name]
            low = -math.inf if low is None else low
            high = math.inf if high is None else high
            if not (isinstance(value, int) or math.isfinite(value)) or not (low <= value <= high):
                unit = self._units.get(name) or ""
                raise InvalidValue(f"parameter {name} = {value} is out of range: allowed "
                                   f"[{low:g}, {high:g}] {unit}".rstrip())

    def log_error(self, message: str) -> None:
        """Log ``message`` with status Error (implemented by the adapter)."""
        raise NotImplementedError

    def _fail(self, call: str, error: Exception) -> None:
        text = str(error) if isinstance(error, InvalidValue) else \
            f"{type(error).__name__}: {error} ({self._context()})"
        self.failure = f"{call}: {text}"
        self.log_error(f"{self.instance_name}: {self.failure}")

    def _refuse(self, call: str, reason: str) -> None:
        """Log a call the FMU refuses (a value reference or a call in the wrong state) with
        status Error; it is a failure of the instance, unless one came before."""
        message = f"{call}: {reason}"
        if self.failure is None:
            self.failure = message
        self.log_error(f"{self.instance_name}: {message}")

    def _context(self) -> str:
        """The parameters and inputs behind an error the model raised in its own terms:
        those far outside any usual magnitude if there are, else the inputs and the
        parameters set away from their defaults (at most eight)."""
        names = [n for n in self._ranges if n not in self._outputs]
        unusual = [n for n in names if isinstance(self.v[n], float) and (
            not math.isfinite(self.v[n]) or not 1e-100 <= abs(self.v[n]) <= 1e100)
            and self.v[n] != 0.0]
        if unusual:
            label, shown = "values far outside the usual range", unusual
        else:
            changed = [n for n in names if n not in self._inputs and self.v[n] != self._starts[n]]
            label, shown = "inputs and parameters set", self._inputs + changed
        listed = ", ".join(f"{n} = {self.v[n]:.6g}" if isinstance(self.v[n], float)
                           else f"{n} = {self.v[n]!r}" for n in shown[:8])
        return f"{label}: {listed}{', ...' if len(shown) > 8 else ''}" if shown else \
            "with the default parameters"

    def _evaluate_outputs(self) -> None:
        """:meth:`compute_outputs`, all or nothing: if it raises, or an output comes out
        NaN or infinite (finite but huge inputs or parameters overflow), the outputs keep
        their last values and the error names the outputs and their causes."""
        values, outputs, output_values = self.v, self._outputs, self._output_values
        saved = output_values(values)
        try:
            self.compute_outputs()
            if not math.isfinite(sum(output_values(values))):
                bad = [n for n in outputs if not math.isfinite(values[n])]
                if bad:
                    raise InvalidValue(
                        f"output {bad[0]} = {values[bad[0]]} is not finite"
                        + (f" (and {len(bad) - 1} more)" if len(bad) > 1 else "")
                        + f" ({self._context()})")
        except Exception:
            for name, value in zip(outputs, saved):
                values[name] = value
            raise

    def _guarded(self, call: str, action: Callable[[], None]) -> bool:
        if self.failure is not None:
            self._refused_after_failure(call)
            return False
        try:
            action()
        except Exception as error:  # any failure must stay inside the FMU (see module doc)
            self._fail(call, error)
            return False
        return True

    def _refused_after_failure(self, call: str) -> None:
        self.log_error(f"{self.instance_name}: refused {call} after an earlier error "
                       f"({self.failure})")

    def _refresh(self) -> None:
        if self._parameters_changed:
            self._check_parameter_ranges()
            self.build_component()
            self._parameters_changed = False
        self._evaluate_outputs()
        self._outputs_stale = False

    # ------------------------------------------------------------------ life cycle
    def _refuse_in_state(self, call: str, allowed: str) -> None:
        self._refuse(call, f"not allowed {self._state_text()}; {allowed}")

    def _state_text(self) -> str:
        return {INSTANTIATED: "before initialisation (the instance is instantiated)",
                INITIALIZATION: "in initialization mode",
                STEPPING: "after initialisation (the instance is in step mode)",
                TERMINATED: "after terminate"}[self._mode]

    def _start_at(self, start_time: float) -> None:
        """Set the start time (FMI 2.0 setup experiment)."""
        call = f"{self.FMI}SetupExperiment"
        if self._mode != INSTANTIATED:
            self._refuse_in_state(call, f"it is allowed once, before "
                                        f"{self.FMI}EnterInitializationMode")
            return
        if not math.isfinite(start_time):
            self._refuse(call, f"start time {start_time} is not finite")
            return
        self.time = float(start_time)
        self._time_known = True
        self._outputs_stale = True

    def _enter_initialization(self) -> None:
        """Enter initialisation mode (allowed once, right after instantiation)."""
        if self._mode != INSTANTIATED:
            self._refuse_in_state(f"{self.FMI}EnterInitializationMode",
                                  "it is allowed once, after instantiation")
            return
        self._mode = INITIALIZATION

    def _finish_initialization(self) -> None:
        """Leave initialisation mode: build the component and evaluate the outputs."""
        call = f"{self.FMI}ExitInitializationMode"
        if self._mode != INITIALIZATION:
            self._refuse_in_state(call, f"it is allowed once, after "
                                        f"{self.FMI}EnterInitializationMode")
            return
        self._guarded(call, self._refresh)
        self._initialized = True
        self._mode = STEPPING

    def _terminate(self) -> None:
        """Terminate (allowed once, after entering initialisation)."""
        if self._mode in (INSTANTIATED, TERMINATED):
            self._refuse_in_state(f"{self.FMI}Terminate", f"it is allowed once, after "
                                                          f"{self.FMI}EnterInitializationMode")
            return
        self._mode = TERMINATED

    def _refresh_outputs_if_stale(self) -> None:
        """Recompute the outputs before a get if a set made them stale."""
        if self._outputs_stale and self.failure is None:
            self._guarded(f"{self.FMI}{self.GET_REAL}", self._refresh)

    # ------------------------------------------------------------------ get and set
    # The accessors named alike in pythonfmu and pythonfmu3 (the numeric ones are the
    # adapters'), every one guarded by _get_values / _set_values.
    def get_boolean(self, vrs):
        return self._get_values("boolean", "GetBoolean", vrs, "Boolean")

    def set_boolean(self, vrs, values):
        self._set_values("boolean", "SetBoolean", vrs, values, "Boolean")

    def get_string(self, vrs):
        return self._get_values("string", "GetString", vrs, "String")

    def set_string(self, vrs, values):
        self._set_values("string", "SetString", vrs, values, "String")

    def _get_values(self, kind: str, call: str, references, noun: str) -> list:
        """The values of the variables ``references`` of ``kind`` (``"real"``, ...; real
        outputs brought up to date first).

        A reference that is no variable of that kind is refused with a logged error (a
        Python exception would make the FMI library destroy the instance, and the host
        crash on its next call); its value reads 0 (``False``, ``""``).
        """
        if kind == "real":
            self._refresh_outputs_if_stale()
        getters = self._getters.get(kind, {})
        convert = CONVERT.get(kind, float)
        try:
            return [convert(getters[reference]()) for reference in references]
        except Exception:  # a reference of no variable of this kind: the slow path
            pass
        values, bad = [], []
        for reference in references:
            try:
                values.append(convert(getters[reference]()))
            except Exception:
                bad.append(reference)
                values.append(DEFAULT.get(kind, 0))
        if bad:
            self._refuse(f"{self.FMI}{call}",
                         f"value reference(s) {bad} are not {noun} variables of this FMU")
        return values

    def _set_values(self, kind: str, call: str, references, values, noun: str) -> None:
        """Set the parameters or inputs ``references`` of ``kind``; anything else (a
        reference of no such variable, a set after terminate) is refused with a logged
        error naming the value reference."""
        call = f"{self.FMI}{call}"
        if self._mode == TERMINATED:
            self._refuse_in_state(call, "a value can be set only before terminate")
            return
        setters = self._setters.get(kind, {})
        for reference, value in zip(references, values):
            setter = setters.get(reference)
            if setter is None:
                self._refuse(call, f"value reference {reference} is no {noun} parameter "
                                   f"or input of this FMU")
                return
            try:
                setter(value)
            except Exception as error:  # nothing may reach the FMI library
                self._fail(call, error)
                return

    @staticmethod
    def _batch(references, batches: dict, names_of: Dict[int, str], make: Callable) -> tuple:
        """A host's list of value references (a copy, to compare the next call's with) and
        its reader or writer (``make`` of the names ``names_of`` gives them), kept in
        ``batches``; :data:`MIXED` for an empty list, one with a reference ``names_of``
        does not name, or one beyond the :data:`BATCHES_KEPT` (the general path)."""
        key = tuple(references)
        made = batches.get(key)
        if made is None:
            names = [names_of.get(reference) for reference in key]
            kept = len(batches) < BATCHES_KEPT
            made = MIXED if None in names or not names or not kept else make(names)
            if kept:
                batches[key] = made
        return list(references), made

    def _get_reals(self, references) -> List[float]:
        """The values of the real variables ``references`` (see :meth:`_get_values`).

        The batched path of the host's every-step get: the names of a list of value
        references are looked up once, and its values read in one call, as they are in
        :attr:`v` (numbers: the floats the library set, the outputs that passed the
        finiteness check of :meth:`_evaluate_outputs`; the FMI library reads each with
        ``PyFloat_AsDouble``, which is ``float()``); a list with a reference of no real
        variable in :attr:`v` (FMI 3.0's ``time``, a wrong reference), an empty list or
        one beyond the :data:`BATCHES_KEPT` takes the general path.
        """
        if self._outputs_stale and self.failure is None:
            self._guarded(f"{self.FMI}{self.GET_REAL}", self._refresh)
        last, read = self._last_get
        if type(references) is not list or references != last:
            self._last_get = last, read = self._batch(references, self._readers,
                                                      self._real_names, reader)
        if read is MIXED:
            return self._get_values("real", self.GET_REAL, references, "real")
        return list(read(self.v))

    def _set_reals(self, references, values) -> None:
        """Set the real parameters or inputs ``references`` (see :meth:`_set_values`).

        The batched path of the host's every-step set: a list of value references of
        inputs only (the names looked up once, kept with their :func:`writer`) is written
        in one call, as its setters would; anything else (a parameter, a wrong reference,
        a set after terminate, another number of values, a list beyond the
        :data:`BATCHES_KEPT`) takes the general path with its checks.
        """
        last, write = self._last_set
        if type(references) is not list or references != last:
            self._last_set = last, write = self._batch(references, self._writers,
                                                       self._input_names, writer)
        if write is MIXED or self._mode == TERMINATED or len(values) != len(references):
            self._set_values("real", self.SET_REAL, references, values, "real")
            return
        write(self.v, values)
        self._outputs_stale = True  # as the setters do

    # ------------------------------------------------------------------ step
    def _step_refusal(self, current_time: float, step_size: float) -> Optional[str]:
        """Why a step from ``current_time`` by ``step_size`` is not allowed now, or None."""
        if self._mode != STEPPING:
            return (f"not allowed {self._state_text()}; a step is allowed after "
                    f"{self.FMI}ExitInitializationMode and before {self.FMI}Terminate")
        if not (math.isfinite(step_size) and step_size > 0.0):
            return f"the communication step size {step_size!r} s is not finite and > 0"
        if not math.isfinite(current_time):
            return f"the current communication point {current_time!r} s is not finite"
        if self._time_known and abs(current_time - self.time) > \
                1e-9 * max(abs(current_time), abs(self.time), step_size):
            return (f"the current communication point t = {current_time!r} s is not where "
                    f"the previous step ended ({self.time!r} s): FMI requires the previous "
                    f"point plus the step size, and this FMU cannot go back or skip ahead")
        return None

    def _step_call(self, current_time: float) -> str:
        return f"{self.FMI}DoStep at t = {current_time:.9g} s"

    def _step(self, current_time: float, step_size: float) -> bool:
        """Advance one communication step; False (error logged) if it failed or was
        refused (see :meth:`_step_refusal`)."""
        if self.failure is None:
            # The usual step (in step mode, a finite step size > 0, from where the last
            # one ended) passes :meth:`_step_refusal`; only another one is looked at.
            if not (self._mode == STEPPING and 0.0 < step_size < math.inf
                    and abs(current_time - self.time) <= 1e-9 * step_size):
                refusal = self._step_refusal(current_time, step_size)
                if refusal is not None:
                    self._refuse(self._step_call(current_time), refusal)
                    return False
        else:
            self._refused_after_failure(self._step_call(current_time))
            return False
        try:  # as _guarded does
            if self._parameters_changed or (self.commits_sample and self._outputs_stale):
                self._refresh()  # the sample advance commits, from the inputs set last
            if self._advances:
                self.advance(current_time, step_size)
            self.time = current_time + step_size
            self._time_known = True
            if not (self.memoryless and not self._outputs_stale):
                self._evaluate_outputs()  # else still those of the inputs set last
                self._outputs_stale = False
            if self._keeps:
                self.stepped()
        except Exception as error:  # any failure must stay inside the FMU (see module doc)
            self._fail(self._step_call(current_time), error)
            return False
        return True

    # ------------------------------------------------------------------ FMU state
    # The FMI library's C code calls these (pythonfmu 0.7.0 and pythonfmu3 0.3.4 alike):
    # ``_get_fmu_state`` on the instance, keeping the object it returns as the FMU state
    # (a new reference; free drops it); ``_set_fmu_state(state)`` on the instance with that
    # same object; ``_fmu_state_to_bytes(state)`` and ``_fmu_state_from_bytes(data)`` on
    # the class (serialize calls the former twice: for the size, then for the bytes). An
    # exception in any of them is fmi2Fatal / fmi3Fatal and destroys the instance (from
    # bytes, the instance that deserializes), so none raises.
    def _state_names(self) -> List[str]:
        """The attributes a state holds: :data:`BOOKKEEPING` and every attribute the FMU
        script set (declared as ``None`` in ``declare_ports``, set by its hooks), sorted;
        not the FMI library's objects nor the declarations (:data:`DECLARATIONS`)."""
        return sorted(name for name in vars(self) if name not in self._fixed_attributes)

    def _identity(self) -> dict:
        """What a state must match to be set on this instance: the format, the FMI
        version, the model identifier, the build (:data:`BUILD`: a state holds objects of
        the build's own classes) and a digest of every variable (value reference, name,
        type, causality)."""
        if self._state_identity is None:
            variables = [(reference, var.name, type(var).__name__, str(var.causality))
                         for reference, var in self.vars.items()]
            digest = hashlib.sha256(repr(variables).encode()).hexdigest()
            self._state_identity = {"format": STATE_FORMAT, "fmi": self.FMI,
                                    "model": type(self).__name__, "build": BUILD,
                                    "variables": digest}
        return self._state_identity

    def _get_fmu_state(self) -> SavedState:
        call = f"{self.FMI}GetFMUstate"
        try:
            payload = pickle.dumps({name: getattr(self, name) for name in self._state_names()},
                                   protocol=pickle.HIGHEST_PROTOCOL)
            return SavedState(self._identity(), payload)
        except Exception as error:  # nothing may reach the FMI library
            reason = f"the state cannot be saved: {type(error).__name__}: {error}"
            self._refuse(call, reason)
            return SavedState(None, b"", reason)

    def _set_fmu_state(self, state) -> None:
        call = f"{self.FMI}SetFMUstate"
        try:
            if not isinstance(state, SavedState):
                raise InvalidValue(f"{type(state).__name__} object is no FMU state")
            if state.error is not None:
                raise InvalidValue(state.error)
            if state.identity != self._identity():
                raise InvalidValue(f"the state is of another FMU or build ({state.identity}; "
                                   f"this FMU: {self._identity()})")
            values = pickle.loads(state.payload)
            if set(values) != set(self._state_names()):
                raise InvalidValue("the state holds other attributes than this FMU's")
        except Exception as error:  # nothing may reach the FMI library
            self._refuse(call, f"refused: {error}")
            return
        for name, value in values.items():
            setattr(self, name, value)

    @staticmethod
    def _fmu_state_to_bytes(state) -> bytes:
        if not isinstance(state, SavedState) or state.identity is None:
            return STATE_MAGIC + b"{}\n"  # deserializes to a state refused at the set
        header = json.dumps(state.identity, sort_keys=True).encode()
        return STATE_MAGIC + header + b"\n" + state.payload

    @staticmethod
    def _fmu_state_from_bytes(data) -> SavedState:
        try:
            data = bytes(data)
            if not data.startswith(STATE_MAGIC):
                raise InvalidValue("the bytes are no serialized manipulator-cosim FMU state")
            header, _, payload = data[len(STATE_MAGIC):].partition(b"\n")
            identity = json.loads(header.decode())
            if not identity:
                raise InvalidValue("the serialized state is of a state that could not be saved")
            return SavedState(identity, payload)
        except Exception as error:  # nothing may reach the FMI library
            return SavedState(None, b"", f"cannot deserialize the state: {error}")
