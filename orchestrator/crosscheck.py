"""Cross-check our master against third-party FMI masters on the exported SSP.

For a scenario the system is built (optionally shortened), exported with
:func:`orchestrator.ssp.write_ssp` into a temporary folder, and run by

* **mcosim**: our :class:`~orchestrator.master.Master`, with the Jacobi and with the
  Gauss-Seidel algorithm;
* **fmpy**: ``fmpy.ssp.simulation.simulate_ssp`` on the exported ``.ssp`` (it ignores the
  SSD's ``ParameterBindings``: :func:`fmpy_parameter_set` flattens them into its
  ``parameter_set`` argument);
* **ecospy**: ecos through its Python API, ``EcosSimulation(ssp_path=..., step_size=h)``
  and ``init(parameter_set=...)``, every output read with ``get_real`` after each step;
* **ecos-cli**: the ``ecos simulate`` command line (a non-Python host: it runs with
  :func:`~orchestrator.external_env.merged_environment`), its CSV output parsed; a log
  that reports an error (e.g. an FMU that failed to instantiate) or a CSV with missing
  rows is a failure even when ``ecos`` exits 0;
* **fmucontainer**: the scenario's FMUs packed into one FMU Container by
  fmu-manipulation-toolbox (:mod:`orchestrator.container`, from its CSV description, not
  the SSP) and run by fmpy's ``simulate_fmu``.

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

The container's default (parallel) mode is **Jacobi** as well, with initial propagation
and no refresh; its rows are ``t = n h``.

So the matching algorithm of ours is **Jacobi** for all four. The differences against our
plain Jacobi run are the tools' conventions: fmpy's zero inputs at the first step, ecos's
refreshed feedthrough outputs, and the time keeping. (ecos's refresh also changes the
coupling of an FMU whose step depends on whether its outputs were read between
``fmi2SetReal`` and ``fmi2DoStep``: our ``PassivityTwoPort`` commits at ``fmi2DoStep`` the
PO/PC sample it evaluated last, which after ecos's refresh is the one for the inputs just
exchanged, in a plain Jacobi run the one evaluated at the end of its previous step.) To
show that nothing else differs, each tool is also compared with our Jacobi master run under
the tool's conventions, time keeping included (:class:`FmpyConventionsMaster`,
:class:`EcosConventionsMaster`): these agree bit for bit in every scenario the tools can
run. The ecos command line prints values with ``std::to_string`` (6 decimals), so its
agreement is limited to 5e-7 absolute; it writes no row for a last step that rounding
takes past ``--stopTime`` (it is given ``stop + h/2``), and it can crash at exit after
writing complete results (see :func:`run_ecos_cli`).

Relative difference of one variable: ``max |ours - tool| / max |ours|`` over the common
time grid (the common communication points), and the table gives the maximum over every
output both record, with the variable where it occurs.

Not expressible in plain SSP 1.0: per-component step multiples (multi-rate; ecos's SSP
loader gives no step-size hint and fmpy has none), so a multi-rate scenario is
cross-checked as its single-rate variant (:func:`single_rate`, said in the row's notes and
marked in the table); and for fmpy String parameters other than the FMU's start value (its
``set_value`` raises ``Unsupported type: String``) and unconnected inputs with a non-zero
value (it overwrites them with 0.0 every step), hence not run and said so in the row.
Parameters that follow the step are fine: the SSD binding holds the value for our step,
and every tool runs at that step.

ecos groups SSD parameter bindings by the *name* of their ``ssv:ParameterSet`` and applies
one named set at initialisation: our SSD gives every component's set the one name
:data:`~orchestrator.ssp.PARAMETER_SET`, which the ecos runs select.
"""
from __future__ import annotations

import contextlib
import csv
import ctypes
import importlib.util
import math
import os
import re
import shutil
import stat
import subprocess
import sys
import sysconfig
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from .errors import ConfigurationError, SimulationError
from .master import Master, step_count
from .recorder import Results
from .ssp import PARAMETER_SET
from .system import System, split_port

TOOLS = ("fmpy", "ecospy", "ecos-cli", "fmucontainer")
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
COLUMNS = ("scenario", "tool", "algorithm", "status", "compared_with", "max_relative_difference",
           "worst_variable", "with_tool_conventions", "vs_gauss_seidel", "rows", "alignment",
           "notes")
#: Absolute resolution of the values ``ecos`` prints (``std::to_string``: 6 decimals).
ECOS_CSV_RESOLUTION = 5e-7

ALGORITHMS = {
    "mcosim-jacobi": "Jacobi: every FMU steps on the outputs of the previous communication "
                     "point; initial outputs propagated in initialisation mode",
    "mcosim-gauss-seidel": "Gauss-Seidel: state-output FMUs step first on the values at t_n, "
                           "feedthrough FMUs then in dependency order on the fresh outputs, "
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
ALIGNMENT = {
    "fmpy": "fmpy's row labelled t = n h holds the values at (n+1) h; no row at t = 0",
    "ecospy": "row after the n-th step is t = n h (read with get_real); row 0 after init",
    "ecos-cli": "CSV row with iterations = n is t = n h; row 0 after init",
    "fmucontainer": "simulate_fmu's row n (output interval h) is t = n h; row 0 after init",
}


class ToolUnavailable(RuntimeError):
    """A tool is not installed here, or cannot express this scenario."""


class ToolFailed(RuntimeError):
    """A tool ran but failed (its message says how)."""


@dataclass
class Series:
    """Recorded values by communication-point index: ``data[i, j]`` of ``names[j]`` at
    ``t = steps[i] h``."""

    steps: np.ndarray
    names: List[str]
    data: np.ndarray
    info: Dict[str, object] = field(default_factory=dict)

    @classmethod
    def from_results(cls, results: Results) -> "Series":
        return cls(np.arange(len(results.time)), list(results.names), results.data,
                   dict(results.info))

    def shifted(self, shift: int) -> "Series":
        return Series(self.steps + shift, self.names, self.data, self.info)


# ---------------------------------------------------------------- comparison
def _aligned(reference: Series, other: Series, names=None):
    """Common variables and the two (rows x variables) arrays on the common grid."""
    ref_pos = {n: j for j, n in enumerate(reference.names)}
    oth_pos = {n: j for j, n in enumerate(other.names)}
    common = [n for n in (names if names is not None else reference.names)
              if n in ref_pos and n in oth_pos]
    ref_row = {int(s): i for i, s in enumerate(reference.steps)}
    pairs = [(ref_row[int(s)], i) for i, s in enumerate(other.steps) if int(s) in ref_row]
    ri = np.array([p[0] for p in pairs], dtype=int)
    oi = np.array([p[1] for p in pairs], dtype=int)
    a = reference.data[np.ix_(ri, [ref_pos[n] for n in common])]
    b = other.data[np.ix_(oi, [oth_pos[n] for n in common])].astype(float)
    return common, ri, reference.steps[ri], a, b


def _differences(a, b):
    with np.errstate(invalid="ignore"):
        d = np.abs(a - b)
    d[np.isnan(a) & np.isnan(b)] = 0.0
    d[np.isnan(d)] = np.inf
    finite_a = np.where(np.isfinite(a), np.abs(a), 0.0)
    finite_b = np.where(np.isfinite(b), np.abs(b), 0.0)
    scale = finite_a.max(axis=0) if len(a) else np.zeros(a.shape[1])
    if len(a):
        scale = np.where(scale > 0, scale, finite_b.max(axis=0))
    return d, np.where(scale > 0, scale, 1.0)


@dataclass
class Difference:
    """The result of :func:`compare`."""

    relative: float  # max over variables of max |ref - other| / max |ref|
    variable: str  # where it occurs
    rows: int  # communication points compared
    absolute: float  # max |ref - other| over everything compared
    excluded: int = 0  # samples left out (see compare)
    excluded_variables: Tuple[str, ...] = ()
    relative_all: float = math.nan  # the maximum with nothing left out


def compare(reference: Series, other: Series, names: Optional[Iterable[str]] = None,
            exclude: Iterable[Tuple[int, str]] = (), atol: float = 0.0) -> Difference:
    """Max relative difference of every common variable over the common grid.

    Per variable: ``max |ref - other| / max |ref|`` over the communication points both
    hold (``max |other|`` if the reference is zero throughout). NaN in one and not the
    other counts as an infinite difference. ``exclude`` lists ``(step, variable)``
    samples to leave out (:func:`time_rounding_samples`). ``atol`` is subtracted from
    every absolute difference first (the print resolution of a tool that writes rounded
    values: only what exceeds it counts); ``absolute`` is reported before that.
    """
    common, _, steps, a, b = _aligned(reference, other, names)
    if not common or not len(steps):
        return Difference(math.nan, "", len(steps), math.nan)
    d, scale = _differences(a, b)
    if atol:
        rel_all = np.maximum(d - atol, 0.0).max(axis=0) / scale
    else:
        rel_all = d.max(axis=0) / scale
    excluded = set(exclude)
    hits = []
    if excluded:
        position = {n: j for j, n in enumerate(common)}
        row = {int(s): i for i, s in enumerate(steps)}
        for step, name in excluded:
            if name in position and step in row:
                d[row[step], position[name]] = 0.0
                hits.append(name)
    raw_max = float(d.max())
    if atol:
        d = np.maximum(d - atol, 0.0)
    rel = d.max(axis=0) / scale
    j = int(np.argmax(rel))
    return Difference(float(rel[j]), common[j], len(steps), raw_max, len(hits),
                      tuple(sorted(set(hits))), float(rel_all.max()))


def time_rounding_samples(reference: Series, other: Series, rtol: float = 1e-9,
                          atol: float = 0.0) -> List[Tuple[int, str]]:
    """Samples where ``other`` differs from ``reference`` but equals the reference one step
    earlier or later: the tool's accumulated time ``t_n`` (``t += h``, off ``n h`` by
    rounding) fell on the other side of a jump of that output in time (e.g. a trajectory's
    acceleration at the end of the motion, which our exact ``n h`` reaches and the tool's
    ``t += h`` passes). Meaningful where the runs otherwise coincide (e.g. fmpy's run and
    our plain Jacobi run after fmpy's first step)."""
    common, ri, steps, a, b = _aligned(reference, other)
    if not common or not len(steps):
        return []
    d, scale = _differences(a, b)
    tol = rtol * scale + atol
    full = reference.data[:, [reference.names.index(n) for n in common]]
    found = []
    for i, j in zip(*np.nonzero(d > tol)):
        k = ri[i]
        for neighbour in (k - 1, k + 1):
            if 0 <= neighbour < len(full) and abs(b[i, j] - full[neighbour, j]) <= tol[j]:
                found.append((int(steps[i]), common[j]))
                break
    return found


def best_shift(reference: Series, other: Series, shifts=(-1, 0, 1)) -> int:
    """The shift (in steps) of ``other``'s rows that matches ``reference`` best (the
    maximum relative difference, ignoring the worst 1 % of samples per variable so that
    a few isolated samples do not decide)."""
    scores = []
    for s in shifts:
        common, _, steps, a, b = _aligned(reference, other.shifted(s))
        if not common or not len(steps):
            scores.append(math.inf)
            continue
        d, scale = _differences(a, b)
        scores.append(float((np.quantile(d, 0.99, axis=0) / scale).max()))
    return shifts[int(np.argmin(scores))]


def max_relative_difference(reference: Series, other: Series,
                            names: Optional[Iterable[str]] = None) -> Tuple[float, str, int, float]:
    """``(max relative difference, worst variable, rows compared, max absolute difference)``
    of :func:`compare` with nothing left out."""
    r = compare(reference, other, names)
    return r.relative, r.variable, r.rows, r.absolute


# ---------------------------------------------------------------- our master
class _AccumulatedTime:
    """An FMU instance whose ``do_step`` gets the communication point as a tool that
    accumulates its time (``t += h`` from 0, as fmpy and ecos do) passes it, instead of
    our exact ``n h``; everything else is the instance's own."""

    def __init__(self, instance, times):
        self._instance, self._times = instance, times

    def do_step(self, time, step):
        n = int(round(time / step)) if step > 0 else 0
        self._instance.do_step(self._times[n] if n < len(self._times) else time, step)

    def __getattr__(self, name):
        return getattr(self._instance, name)


def accumulated_times(step: float, count: int) -> List[float]:
    """``t_0 .. t_count`` as ``t += step`` from 0.0 computes them."""
    times, t = [], 0.0
    for _ in range(count + 1):
        times.append(t)
        t += step
    return times


class AccumulatedTimeMaster(Master):
    """Our master with a tool's time keeping: FMUs step from ``t += h`` (accumulated from
    0) instead of the exact ``n h``."""

    def _loop(self, instances, ins, outs, y, recorder, progress, interrupt) -> None:
        times = accumulated_times(self.system.step, self.n_steps)
        wrapped = {n: _AccumulatedTime(i, times) for n, i in instances.items()}
        super()._loop(wrapped, ins, outs, y, self._recorder(recorder, wrapped, ins, outs),
                      progress, interrupt)

    def _recorder(self, recorder, instances, ins, outs):
        return recorder


class FmpyConventionsMaster(AccumulatedTimeMaster):
    """Our Jacobi master with fmpy's conventions: no propagation in initialisation mode,
    every connected input 0.0 at the first step (fmpy's connector values start at 0.0),
    and the time accumulated as ``t += h``."""

    def _initialize(self, instances, ins, outs, y) -> None:
        for n in self.order:
            y[self._slices[n]] = instances[n].get_reals(outs[n])

    def _loop(self, instances, ins, outs, y, recorder, progress, interrupt) -> None:
        y[:] = 0.0
        super()._loop(instances, ins, outs, y, recorder, progress, interrupt)


class _RefreshingRecorder:
    """Records what ecos records: after the exchange, every FMU's inputs are set from the
    exchanged values and its outputs read again (no step); the coupling keeps ``y``."""

    def __init__(self, recorder, master: Master, instances, ins, outs):
        self._recorder = recorder
        self._entries = [(instances[n], ins[n], outs[n], master._sources[n], master._slices[n])
                         for n in master.names]

    def record(self, y) -> None:
        refreshed = y.copy()
        for instance, inp, out, src, where in self._entries:
            np.take(y, src, out=inp.values)
            instance.set_reals(inp)
            refreshed[where] = instance.get_reals(out)
        self._recorder.record(refreshed)

    def __getattr__(self, name):
        return getattr(self._recorder, name)


class EcosConventionsMaster(AccumulatedTimeMaster):
    """Our Jacobi master with ecos's conventions: outputs recorded after the refresh (see
    :class:`_RefreshingRecorder`), and the time accumulated as ``t += h``."""

    def _recorder(self, recorder, instances, ins, outs):
        return _RefreshingRecorder(recorder, self, instances, ins, outs)


def run_ours(system: System, algorithm: str, master_class=Master) -> Series:
    """Run ``system`` with ``algorithm`` (the system's own setting is restored)."""
    saved = system.algorithm
    system.algorithm = algorithm
    try:
        return Series.from_results(master_class(system).run())
    finally:
        system.algorithm = saved


# ---------------------------------------------------------------- limitations
def single_rate(system: System) -> str:
    """Put every component of ``system`` at the base step; the note saying what changed
    ('' for a single-rate system).

    SSP 1.0 has no element for a component's step multiple (it is only in our
    annotation) and the other tools step every FMU at the base step, so a multi-rate
    scenario is cross-checked as its single-rate variant (run the same way by every tool
    and by us); parameters bound to a component's step follow it.
    """
    multi = {n: c.step_multiple for n, c in system.components.items() if c.step_multiple != 1}
    for name in multi:
        system.components[name].step_multiple = 1
    if not multi:
        return ""
    listing = ", ".join(f"{n} (every {m} steps in the scenario)" for n, m in multi.items())
    return (f"single-rate variant: {listing} stepped at the base step {system.step:g} s, "
            f"as SSP 1.0 can express")


def limitations(system: System, tool: str) -> List[str]:
    """Why ``tool`` cannot run ``system`` from the SSP as we do (empty: it can).

    A multi-rate system is one reason for every tool: cross-check its
    :func:`single_rate` variant (as :func:`crosscheck_scenario` does)."""
    reasons = []
    multi = [n for n, c in system.components.items() if c.step_multiple != 1]
    if multi:
        reasons.append(f"multi-rate ({', '.join(multi)} at a multiple of the base step): "
                       f"SSP 1.0 cannot express it and {tool} steps every FMU at the base "
                       f"step; cross-check the single-rate variant")
    if tool == "fmpy":
        values = system.component_parameters()
        connected = {c.destination for c in system.connections}
        for name, interface in system.interfaces.items():
            for pname, value in values[name].items():
                port = interface.ports[pname]
                if port.type == "String" and str(value) != str(port.start):
                    reasons.append(
                        f"String parameter {name}.{pname} = {value!r} (start {port.start!r}): "
                        f"fmpy's simulate_ssp cannot set String variables (set_value raises "
                        f"'Unsupported type: String')")
            for port in interface.ports.values():
                if port.causality != "input" or f"{name}.{port.name}" in connected:
                    continue
                value = values[name].get(port.name, port.start)
                try:
                    nonzero = float(value) != 0.0
                except (TypeError, ValueError):
                    nonzero = True
                if nonzero:
                    reasons.append(
                        f"unconnected input {name}.{port.name} = {value}: fmpy's simulate_ssp "
                        f"sets every input connector without a connection to 0.0 at every step")
        names = sorted(system.components)
        for a in names:
            for b in names:
                if a != b and b.startswith(a):
                    reasons.append(
                        f"component names {a!r} and {b!r}: fmpy's set_parameters matches "
                        f"parameters by the prefix {a!r} without the dot")
    return reasons


# ---------------------------------------------------------------- SSP helpers
def _read_ssd_bytes(ssp_path) -> bytes:
    with zipfile.ZipFile(ssp_path) as archive:
        return archive.read("SystemStructure.ssd")


def fmpy_parameter_set(ssp_path, starts: Optional[Mapping[str, object]] = None):
    """The SSD's inline ``ParameterBindings`` of every component as one fmpy
    ``ParameterSet`` (names ``component.variable``) for ``simulate_ssp(parameter_set=...)``.

    Values are converted to what fmpy's ``set_value`` expects (it would turn the string
    ``"false"`` into True). String parameters are left out when ``starts`` (``"comp.var"``
    -> start value) says they equal the FMU's start value; otherwise they raise
    :class:`ToolUnavailable` (fmpy cannot set String variables).
    """
    from fmpy.ssp.ssd import Parameter, ParameterSet, find_components, read_ssd

    ssd = read_ssd(str(ssp_path))
    if starts is None:
        starts = start_values(ssp_path)
    parameters = []
    for component in find_components(ssd.system):
        for binding in component.parameterBindings:
            if binding.source is not None or binding.parameterMapping:
                raise ToolUnavailable(
                    f"component {component.name!r}: bindings from external files or with "
                    f"parameter mappings are not flattened")
            for pset in binding.parameterValues:
                for p in pset.parameters:
                    full = f"{component.name}.{p.name}"
                    if p.type == "Real":
                        value = float(p.value)
                    elif p.type in ("Integer", "Enumeration"):
                        value = int(p.value)
                    elif p.type == "Boolean":
                        value = 1.0 if str(p.value).lower() in ("true", "1") else 0.0
                    elif starts is not None and full in starts and str(starts[full]) == p.value:
                        continue
                    else:
                        raise ToolUnavailable(
                            f"String parameter {full} = {p.value!r}: fmpy's simulate_ssp "
                            f"cannot set String variables")
                    parameters.append(Parameter(name=full, type=p.type, value=value))
    return ParameterSet(name="parameters", parameters=parameters)


def start_values(ssp_path) -> Dict[str, object]:
    """``component.variable`` -> start value, from the model descriptions of the FMUs in
    the archive."""
    from fmpy import read_model_description

    from .archives import parse_xml
    from .ssp import NS

    root = parse_xml(_read_ssd_bytes(ssp_path), f"{ssp_path}: SystemStructure.ssd")
    starts: Dict[str, object] = {}
    with zipfile.ZipFile(ssp_path) as archive, tempfile.TemporaryDirectory() as folder:
        for comp in root.findall("ssd:System/ssd:Elements/ssd:Component", NS):
            target = Path(folder) / f"{comp.get('name')}.fmu"
            target.write_bytes(archive.read(comp.get("source")))
            for variable in read_model_description(str(target), validate=False).modelVariables:
                starts[f"{comp.get('name')}.{variable.name}"] = variable.start
    return starts


# ---------------------------------------------------------------- fmpy
def run_fmpy(ssp_path, system: System) -> Series:
    """``simulate_ssp`` on the archive, rows aligned to our communication points."""
    from fmpy.ssp.simulation import simulate_ssp

    h = system.step
    starts = {f"{n}.{p.name}": p.start for n, i in system.interfaces.items()
              for p in i.ports.values()}
    parameter_set = fmpy_parameter_set(ssp_path, starts)
    try:
        table = simulate_ssp(str(ssp_path), start_time=0.0, stop_time=system.stop,
                             step_size=h, parameter_set=parameter_set)
    except Exception as error:
        raise ToolFailed(f"fmpy's simulate_ssp failed: {type(error).__name__}: {error}") from None
    labels = np.asarray(table["time"], dtype=float)
    steps = np.rint(labels / h).astype(int) + 1  # the row labelled t holds t + h
    outputs = [f"{n}.{p.name}" for n, i in system.interfaces.items()
               for p in i.ports.values() if p.causality == "output" and p.type == "Real"]
    names = [n for n in outputs if n in table.dtype.names]
    data = np.column_stack([np.asarray(table[n], dtype=float) for n in names]) \
        if names else np.zeros((len(labels), 0))
    return Series(steps, names, data, {"labels": labels})


# ---------------------------------------------------------------- ecos
def _preload_tbb() -> None:
    """Load ``libtbb.so.12`` (``pip install tbb``) globally so that ecospy's library finds
    it without ``LD_LIBRARY_PATH``."""
    folders = [Path(sys.prefix) / "lib"] + [Path(p) for p in
                                             os.environ.get("LD_LIBRARY_PATH", "").split(os.pathsep) if p]
    for folder in folders:
        candidate = folder / "libtbb.so.12"
        if candidate.exists():
            ctypes.CDLL(str(candidate), mode=ctypes.RTLD_GLOBAL)
            return


def import_ecospy():
    """The ``ecospy`` module, or :class:`ToolUnavailable` saying why not."""
    if importlib.util.find_spec("ecospy") is None:
        raise ToolUnavailable("ecospy is not installed (pip install ecospy tbb)")
    _preload_tbb()
    try:
        import ecospy
    except OSError as error:
        raise ToolUnavailable(
            f"ecospy cannot load its library ({error}); it needs libtbb.so.12: pip install "
            f"tbb, and LD_LIBRARY_PATH=<venv>/lib") from None
    return ecospy


def ecospy_version() -> str:
    ecospy = import_ecospy()
    return str(ecospy.EcosLib.version())


def _outputs(system: System) -> List[str]:
    return [f"{n}.{p.name}" for n, i in system.interfaces.items()
            for p in i.ports.values() if p.causality == "output" and p.type == "Real"]


def run_ecospy(ssp_path, system: System, parameter_set: str = PARAMETER_SET) -> Series:
    """ecos through its Python API on ``ssp_path`` (an archive from our SSP export)."""
    ecospy = import_ecospy()
    ecospy.EcosLib.set_log_level("warn")
    h, n_steps = system.step, step_count(system.stop, system.step)
    names = _outputs(system)
    identifiers = [f"{split_port(n)[0]}::{split_port(n)[1]}" for n in names]
    data = np.empty((n_steps + 1, len(names)))
    try:
        sim = ecospy.EcosSimulation(ssp_path=str(ssp_path), step_size=h)
    except Exception as error:
        raise ToolFailed(f"ecospy could not load the SSP: {error}") from None
    times = np.empty(n_steps + 1)
    try:
        if not sim.init(parameter_set=parameter_set):
            raise ToolFailed(f"ecospy init failed: {ecospy.EcosLib.get_last_error()}")
        _check_ecos_parameters(sim, system)
        get = sim.get_real
        data[0] = [get(i) for i in identifiers]
        times[0] = sim.get_time()
        for k in range(1, n_steps + 1):
            t = sim.step(1)
            if not abs(t - k * h) <= 1e-6 * h + 1e-12 * k * h:
                raise ToolFailed(f"ecospy step {k} ended at t = {t!r}, expected {k * h!r}: "
                                 f"{ecospy.EcosLib.get_last_error()}")
            data[k] = [get(i) for i in identifiers]
            times[k] = t
        sim.terminate()
    except ToolFailed:
        raise
    except Exception as error:
        raise ToolFailed(f"ecospy failed: {error}") from None
    finally:
        sim.free()
    return Series(np.arange(n_steps + 1), names, data, {"time": times})


def _check_ecos_parameters(sim, system: System) -> None:
    """Every bound parameter reads back with its value (ecos applied the parameter set)."""
    wrong = []
    for name, values in system.component_parameters().items():
        ports = system.interfaces[name].ports
        for pname, value in values.items():
            identifier = f"{name}::{pname}"
            kind = ports[pname].type
            if kind == "Real":
                ok = sim.get_real(identifier) == float(value)
            elif kind in ("Integer", "Enumeration"):
                ok = sim.get_integer(identifier) == int(float(value))
            elif kind == "Boolean":
                ok = bool(sim.get_bool(identifier)) == bool(value)
            else:
                ok = sim.get_string(identifier) == str(value)
            if not ok:
                wrong.append(f"{name}.{pname}")
    if wrong:
        raise ToolFailed(f"ecos did not apply the parameter set: {', '.join(wrong[:5])} "
                         f"{'and more ' if len(wrong) > 5 else ''}differ from the SSD bindings")


def ecos_executable() -> Path:
    """The ``ecos`` command line of the installed ecospy, made executable if needed.

    ecospy 0.7.2's Linux wheel installs it as ``<venv>/Scripts/ecos`` (and
    ``ecospy/binaries/ecos``) without the executable bit, not on ``PATH``; a non-executable
    one is copied to ``~/.cache/manipulator-cosim/bin/ecos`` with mode 755.
    """
    candidates = []
    which = shutil.which("ecos")
    if which:
        candidates.append(Path(which))
    candidates += [Path(sysconfig.get_path("scripts")) / "ecos", Path(sys.prefix) / "Scripts" / "ecos"]
    spec = importlib.util.find_spec("ecospy")
    if spec is not None and spec.origin:
        candidates.append(Path(spec.origin).parent / "binaries" / "ecos")
    for candidate in candidates:
        if not candidate.is_file():
            continue
        if os.access(candidate, os.X_OK):
            return candidate
        cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
        target = cache / "manipulator-cosim" / "bin" / "ecos"
        if (not target.is_file() or target.stat().st_size != candidate.stat().st_size
                or target.stat().st_mtime < candidate.stat().st_mtime):
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(candidate, target)
        target.chmod(target.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH
                     | stat.S_IRUSR)
        return target
    raise ToolUnavailable("the ecos command line was not found (pip install ecospy tbb)")


#: ecos log lines that mean a failure even when ecos exits 0.
ECOS_FAILURE = re.compile(
    r"\[(error|err|critical)\]|unhandled exception|fail(ed|ure)? to instantiate|"
    r"unable to instantiate|instantiat\w* fail|fmi2Instantiate|could not|no such",
    re.IGNORECASE)


#: Signals with which ecos can die in its teardown, after complete results (run_ecos_cli).
TEARDOWN_SIGNALS = {6: "SIGABRT", 11: "SIGSEGV"}


def run_ecos_cli(ssp_path, system: System, folder, parameter_set: str = PARAMETER_SET,
                 timeout: float = 1800.0) -> Series:
    """``ecos simulate`` on ``ssp_path`` in ``folder``; parses the ``<stem>.csv`` it writes.

    ``--stopTime`` is given as ``stop + h/2``: ecos 0.7.2 writes no row for a step whose
    accumulated time (``t += h``) ends beyond the stop time, which rounding makes the usual
    case for the last step (0.05 s at 0.1 ms: 499 steps). The log (level debug) must say
    that the parameter set was applied to every component with bindings and must report no
    error. A segmentation fault or an abort *after* the simulation terminated and the CSV
    was written (pythonfmu finalizes the Python interpreter it started when the FMU
    libraries are unloaded; with some FMU sets that crashes, as SIGSEGV or as glibc's
    "corrupted double-linked list" SIGABRT) is accepted with a note; any other non-zero
    exit is a failure. ecos 0.7.2 does not stop, nor say anything, when an FMU's
    ``fmi2DoStep`` returns ``fmi2Discard`` (neither does its Python API): the cross-check
    runs every tool only up to where our run succeeds, so that a failing FMU shows as a
    difference, not as a silently continued run.
    """
    from .external_env import merged_environment

    executable = ecos_executable()
    h, n_steps = system.step, step_count(system.stop, system.step)
    folder = Path(folder)
    csv_path = folder / f"{Path(ssp_path).stem}.csv"
    if csv_path.exists():
        csv_path.unlink()
    command = [str(executable), "simulate", "--path", str(Path(ssp_path).resolve()),
               "--stepSize", repr(h), "--stopTime", repr(system.stop + 0.5 * h),
               "--parameterSet", parameter_set, "--logLevel", "debug"]
    try:
        proc = subprocess.run(command, cwd=folder, env=merged_environment(),
                              capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise ToolFailed(f"ecos did not finish within {timeout} s") from None
    log = (proc.stdout or "") + (proc.stderr or "")
    lines = log.splitlines()
    bad = [line.strip() for line in lines if ECOS_FAILURE.search(line)]
    notes = []
    finished = any("Terminated." in line for line in lines) and csv_path.is_file()
    if proc.returncode != 0:
        signal = -proc.returncode if proc.returncode < 0 else proc.returncode - 128
        if signal in TEARDOWN_SIGNALS and finished and not bad:
            notes.append(f"ecos crashed with {TEARDOWN_SIGNALS[signal]} after the simulation "
                         "had terminated and written its CSV (in Py_FinalizeEx, called by "
                         "pythonfmu when the FMU libraries are unloaded); the results are "
                         "complete")
        else:
            hint = (" (a segmentation fault: the FMUs need LD_PRELOAD=<libpython> and a "
                    "PYTHONPATH reaching numpy; see mcosim external-env)" if signal == 11 else "")
            raise ToolFailed(f"ecos exited with {proc.returncode}{hint}: "
                             + "; ".join((bad or [l.strip() for l in lines[-3:]])[:3]))
    if bad:
        raise ToolFailed(f"ecos exited {proc.returncode} but its log reports a failure: "
                         + "; ".join(bad[:3]))
    if not csv_path.is_file():
        raise ToolFailed(f"ecos exited {proc.returncode} but wrote no {csv_path.name}")
    bound = sum(1 for values in system.component_parameters().values() if values)
    applied = [int(m.group(1)) for m in (re.search(r"Parameterset '.*?' applied to (\d+) instance",
                                                  line) for line in lines) if m]
    if bound and applied != [bound]:
        raise ToolFailed(f"ecos applied the parameter set {parameter_set!r} to "
                         f"{applied[0] if applied else 0} of the {bound} components with bindings")
    series = read_ecos_csv(csv_path)
    if not len(series.steps) or series.steps.max() < n_steps:
        raise ToolFailed(f"ecos exited {proc.returncode} but its CSV ends at iteration "
                         f"{series.steps.max() if len(series.steps) else None} (expected "
                         f"{n_steps})")
    keep = series.steps <= n_steps
    series = Series(series.steps[keep], series.names, series.data[keep],
                    {"time": series.info["time"][keep], "notes": notes})
    return series


def read_ecos_csv(path) -> Series:
    """An ecos CSV (``iterations, time, inst::var[REAL], ...``) as a :class:`Series` of its
    numeric columns, named ``inst.var``, by its ``iterations`` column."""
    with open(path, newline="") as handle:
        reader = csv.reader(handle, skipinitialspace=True)
        header = next(reader)
        rows = [r for r in reader if r]
    columns, names = [], []
    for j, title in enumerate(header[2:], start=2):
        match = re.fullmatch(r"(.+?)::(.+)\[(REAL|INT|BOOL|STR)\]", title.strip())
        if match is None or match.group(3) == "STR":
            continue
        columns.append(j)
        names.append(f"{match.group(1)}.{match.group(2)}")
    data = np.array([[float(r[j]) for j in columns] for r in rows]) if rows else \
        np.zeros((0, len(columns)))
    steps = np.array([int(r[0]) for r in rows], dtype=int)
    times = np.array([float(r[1]) for r in rows])
    return Series(steps, names, data, {"time": times})


# ---------------------------------------------------------------- the cross-check
def shorten(system: System, stop: float) -> None:
    """Set ``system.stop`` to ``stop`` (a multiple of the step; rounded down to a multiple
    of the slowest component's step)."""
    multiple = max(c.step_multiple for c in system.components.values()) if system.components else 1
    n = round(stop / system.step)
    if abs(n * system.step - stop) > 1e-9 * max(abs(stop), system.step):
        raise ConfigurationError(f"stop time {stop} s is not a multiple of the step "
                                 f"{system.step} s of {system.name}")
    n -= n % multiple
    if n <= 0:
        raise ConfigurationError(f"stop time {stop} s leaves no step of {system.name} "
                                 f"(step {system.step} s x {multiple})")
    system.stop = n * system.step


def _row(scenario, tool, algorithm, compared_with="", notes="", **values) -> dict:
    row = {c: "" for c in COLUMNS}
    row.update(scenario=scenario, tool=tool, algorithm=algorithm, compared_with=compared_with,
               notes=notes, status="ok")
    row.update(values)
    return row



def _fmt(value) -> str:
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:.3g}"
    return str(value)


def _our_runs(system: System) -> Tuple[Series, Series, str]:
    """Jacobi and Gauss-Seidel runs; a run that fails (as some scenarios do by design)
    shortens the system to the last communication point before the failure."""
    note = ""
    for _ in range(2):
        try:
            jacobi = run_ours(system, "jacobi")
            seidel = run_ours(system, "gauss-seidel")
            return jacobi, seidel, note
        except SimulationError as error:
            rows = len(error.results.time) if getattr(error, "results", None) is not None else 0
            multiple = max(c.step_multiple for c in system.components.values())
            n = max(rows - 2, 0)
            n -= n % multiple
            if n <= 0:
                raise
            first = str(error).splitlines()[0]
            note = (f"ours fails at t = {error.time:.6g} s ({first}); every tool compared up "
                    f"to t = {n * system.step:.6g} s")
            system.stop = n * system.step
    raise RuntimeError("unreachable")


def _drift(tool: str, series: Series, h: float) -> float:
    """Max |t_tool - n h| of the tool's own time column (nan if it has none we trust)."""
    if tool == "fmpy":
        return float(np.abs(series.info["labels"] - (series.steps - 1) * h).max())
    if tool == "ecospy":
        return float(np.abs(series.info["time"] - series.steps * h).max())
    return math.nan  # the CLI prints time with 6 significant digits


def _state_outputs(system: System) -> List[str]:
    """Real outputs that depend on no input directly."""
    return [f"{n}.{p.name}" for n, i in system.interfaces.items() for p in i.ports.values()
            if p.causality == "output" and p.type == "Real" and not i.feedthrough.get(p.name)]


def _tool_row(name, tool, family, series, jacobi, seidel, emulated, notes, system,
              accumulated) -> dict:
    cli = tool == "ecos-cli"
    atol = ECOS_CSV_RESOLUTION * (1 + 1e-6) if cli else 0.0
    plain = compare(jacobi, series, atol=atol)
    same = compare(emulated, series, atol=atol)
    gs = compare(seidel, series, atol=atol)
    shift = best_shift(emulated, series)
    alignment = ALIGNMENT[tool]
    alignment += ("; checked: of the row shifts -1/0/+1 step, 0 fits best" if shift == 0
                  else f"; WARNING: a shift of {shift:+d} step fits better")
    drift = _drift(tool, series, system.step)
    if not math.isnan(drift):
        alignment += f"; its time is accumulated (t += h): max |t - n h| = {drift:.2g} s"
    if family == "fmpy":
        notes.append("difference to our Jacobi: fmpy's first step runs on zero inputs "
                     "(no initial propagation)")
    else:
        notes.append("difference to our Jacobi: ecos records feedthrough outputs refreshed "
                     "from the current inputs")
        # Against our Jacobi with the same time keeping, so that only the refresh shows.
        states = None if isinstance(accumulated, SimulationError) else \
            compare(accumulated, series, names=_state_outputs(system), atol=atol)
        if states is not None and states.relative > 1e-9:
            culprits = [n for n, i in system.interfaces.items()
                        if i.model_identifier == "PassivityTwoPort"]
            notes.append(
                f"outputs without direct feedthrough differ too (worst {states.variable}: "
                f"{states.relative:.3g}): an FMU steps differently when its outputs are read "
                f"between fmi2SetReal and fmi2DoStep, as ecos's refresh does"
                + (f" ({', '.join(culprits)}: PassivityTwoPort commits at fmi2DoStep the PO/PC "
                   f"sample it evaluated last)" if culprits else ""))
    flips = [k for k, v in time_rounding_samples(jacobi, series, atol=atol)
             if v == plain.variable]
    if 0 < len(flips) <= 3:
        rest = compare(jacobi, series, names=[plain.variable], atol=atol,
                       exclude=[(k, plain.variable) for k in flips])
        notes.append(
            f"the worst, {plain.variable}, is {len(flips)} sample(s) at t = "
            f"{', '.join(f'{k * system.step:g}' for k in flips)} s where that output jumps in "
            f"time: our n h and the tool's t += h fall on either side (without them "
            f"{plain.variable} differs by {rest.relative:.3g})")
    if not isinstance(accumulated, SimulationError):
        clock = compare(jacobi, accumulated, atol=atol)
        notes.append(f"the time keeping alone (our Jacobi with t += h against ours with n h) "
                     f"accounts for {clock.relative:.3g}"
                     + (f" (worst {clock.variable})" if clock.relative > 0 else ""))
    notes.append("with the tool's conventions (ours: "
                 + ("inputs 0.0 at the first step, " if family == "fmpy" else
                    "outputs refreshed after the exchange, ")
                 + f"t += h) the worst is {same.variable} (max |difference| {same.absolute:.2g}"
                 + (f"; values printed with 6 decimals: only differences beyond "
                    f"{ECOS_CSV_RESOLUTION:g} count)" if cli else ")"))
    notes.append(f"vs our Gauss-Seidel the worst is {gs.variable}")
    return _row(name, tool, ALGORITHMS[family], "mcosim jacobi", "; ".join(notes),
                max_relative_difference=plain.relative, worst_variable=plain.variable,
                with_tool_conventions=same.relative, vs_gauss_seidel=gs.relative,
                rows=plain.rows, alignment=alignment)


def crosscheck_scenario(name: str, stop: Optional[float] = None,
                        tools: Sequence[str] = TOOLS, folder=None) -> List[dict]:
    """The rows of :func:`crosscheck` for one scenario."""
    from .scenarios import get
    from .ssp import write_ssp

    system = get(name).system()
    variant = single_rate(system)
    if stop is not None:
        shorten(system, float(stop))
    system.resolve()
    jacobi, seidel, shortened = _our_runs(system)
    rows = []
    base_note = f"step {system.step:g} s, stop {system.stop:g} s"
    if variant:
        base_note += "; " + variant
    if shortened:
        base_note += "; " + shortened
    gs_rel, gs_var, gs_rows, _ = max_relative_difference(jacobi, seidel)
    rows.append(_row(name, "mcosim", ALGORITHMS["mcosim-gauss-seidel"], "mcosim jacobi",
                     base_note + "; how far the two algorithms of ours differ",
                     max_relative_difference=gs_rel, worst_variable=gs_var, rows=gs_rows,
                     alignment="same grid"))
    with contextlib.ExitStack() as stack:
        if folder is None:
            folder = Path(stack.enter_context(tempfile.TemporaryDirectory(prefix="mcosim-xc-")))
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        ssp_path = write_ssp(system, folder / f"{name}.ssp")
        conventions: Dict[str, object] = {}

        def with_conventions(family):
            """Our Jacobi run with the tool family's conventions (or its SimulationError)."""
            if family not in conventions:
                master_class = {"fmpy": FmpyConventionsMaster, "ecos": EcosConventionsMaster,
                                "time": AccumulatedTimeMaster}[family]
                try:
                    conventions[family] = run_ours(system, "jacobi", master_class)
                except SimulationError as error:
                    conventions[family] = error
            return conventions[family]

        for tool in tools:
            if tool == "fmucontainer":
                rows.append(_container_row(name, system, jacobi, seidel, folder, base_note))
                continue
            family = "ecos" if tool.startswith("ecos") else tool
            reasons = limitations(system, "fmpy" if tool == "fmpy" else "ecos")
            if reasons:
                rows.append(_row(name, tool, ALGORITHMS[family], "", "not run: " + "; ".join(reasons),
                                 status="not run"))
                continue
            notes = [base_note]
            try:
                if tool == "fmpy":
                    series = run_fmpy(ssp_path, system)
                    skipped = [f"{n}.{p.name}" for n, i in system.interfaces.items()
                               for p in i.ports.values() if p.type == "String"
                               and p.name in system.component_parameters()[n]]
                    if skipped:
                        notes.append("String parameters equal to the FMU's start value left "
                                     "out of fmpy's parameter set: " + ", ".join(skipped))
                else:
                    if tool == "ecospy":
                        series = run_ecospy(ssp_path, system)
                    else:
                        series = run_ecos_cli(ssp_path, system, folder)
            except ToolUnavailable as error:
                rows.append(_row(name, tool, ALGORITHMS[family], "", f"not run: {error}",
                                 status="not run"))
                continue
            except ToolFailed as error:
                emulated = with_conventions(family)
                status, text = "failed", f"{error}"
                if isinstance(emulated, SimulationError):
                    status = "failed, explained"
                    lines = str(emulated).splitlines()
                    text += ("; explained: our Jacobi master with the tool's conventions fails "
                             "the same way: " + " ".join(l.strip() for l in lines[:2]))
                rows.append(_row(name, tool, ALGORITHMS[family], "", text, status=status))
                continue
            notes += series.info.get("notes", [])
            emulated = with_conventions(family)
            if isinstance(emulated, SimulationError):
                rows.append(_row(name, tool, ALGORITHMS[family], "",
                                 f"the tool ran, but our Jacobi master with its conventions "
                                 f"failed: {str(emulated).splitlines()[0]}", status="failed"))
                continue
            rows.append(_tool_row(name, tool, family, series, jacobi, seidel, emulated, notes,
                                  system, with_conventions("time")))
    return rows


def _container_row(name: str, system: System, jacobi: Series, seidel: Series, folder,
                   note: str) -> dict:
    """The fmucontainer row: the container run by fmpy against our Jacobi run."""
    from .container import build_container, run_container

    algorithm = ALGORITHMS["fmucontainer"]
    reasons = limitations(system, "fmucontainer")
    if reasons:
        return _row(name, "fmucontainer", algorithm, "", "not run: " + "; ".join(reasons),
                    status="not run")
    try:
        path = build_container(system, Path(folder) / "container")
        series = Series.from_results(run_container(path, system))
    except (ConfigurationError, SimulationError) as error:
        return _row(name, "fmucontainer", algorithm, "", str(error), status="failed")
    plain, gs = compare(jacobi, series), compare(seidel, series)
    return _row(name, "fmucontainer", algorithm, "mcosim jacobi",
                note + f"; vs our Gauss-Seidel the worst is {gs.variable}",
                max_relative_difference=plain.relative, worst_variable=plain.variable,
                with_tool_conventions=plain.relative, vs_gauss_seidel=gs.relative,
                rows=plain.rows, alignment=ALIGNMENT["fmucontainer"])


def crosscheck(names: Optional[Sequence[str]] = None, out=None,
               stop: Union[None, float, Mapping[str, float]] = None,
               tools: Sequence[str] = TOOLS, progress=None) -> List[dict]:
    """Cross-check every scenario of ``names`` (default: all registered) with ``tools``.

    ``stop`` shortens the runs: one stop time for all, or a mapping scenario -> stop time.
    Writes ``out/crosscheck.csv`` (columns :data:`COLUMNS`) if ``out`` is given and returns
    the rows (dicts keyed by :data:`COLUMNS`; differences as floats, '' where not run).
    ``progress(name)`` is called before each scenario.
    """
    from .scenarios import SCENARIOS, get

    names = list(SCENARIOS) if not names else list(names)
    for name in names:
        get(name)  # unknown names fail before anything runs
    for tool in tools:
        if tool not in TOOLS:
            from .errors import unknown_name
            raise unknown_name("tool", tool, TOOLS)
    rows: List[dict] = []
    for name in names:
        if progress is not None:
            progress(name)
        this_stop = stop.get(name) if isinstance(stop, Mapping) else stop
        rows += crosscheck_scenario(name, this_stop, tools)
    if out is not None:
        write_table(rows, Path(out) / "crosscheck.csv")
    return rows


def write_table(rows: Sequence[dict], path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _fmt(row.get(k, "")) for k in COLUMNS})
    return path


SHORT_ALGORITHMS = {
    "mcosim": "Gauss-Seidel (ours)",
    "fmpy": "Jacobi, inputs 0.0 at the first step",
    "ecospy": "Jacobi, recorded outputs refreshed",
    "ecos-cli": "Jacobi, recorded outputs refreshed",
    "fmucontainer": "Jacobi (container's parallel mode)",
}


def _short_reason(row: dict) -> str:
    """The first reason of a row that was not run or failed, shortened for a table."""
    text = row["notes"]
    if row["status"] == "not run":
        reasons = text[len("not run: "):].split("; ")
        short = []
        for reason in reasons:
            head = reason.split(": ")[0]
            if head.startswith("String parameter"):
                short.append(head + " (fmpy cannot set strings)")
            elif head.startswith("unconnected input"):
                short.append(head + " (fmpy zeroes it)")
            else:
                short.append(reason)
        return "not run: " + "; ".join(short)
    if row["status"] == "failed, explained":
        logged = re.search(r"FMU log: \[\w+\] [^:]+: fmi\d\w+ at t = [^:]+: (.*)$", text)
        reason = logged.group(1) if logged else text.split("FMU log: ")[-1]
        return ("fails (fmi2DoStep discard); so does our Jacobi with its conventions: "
                + reason.split(" (inputs and parameters set")[0])  # the FMU's context: in the CSV
    return text


def markdown_table(rows: Sequence[dict]) -> str:
    """The README table: scenario | tool | algorithm | max rel. difference vs our Jacobi
    (worst variable) | with the tool's conventions | vs our Gauss-Seidel; a scenario
    cross-checked as its single-rate variant is marked so."""
    lines = ["| scenario | tool | algorithm | max rel. difference vs our Jacobi (worst) | "
             "with the tool's conventions | vs our Gauss-Seidel |",
             "|---|---|---|---|---|---|"]
    variants = {r["scenario"] for r in rows if "single-rate variant" in r["notes"]}
    for r in rows:
        tool = "mcosim" if r["tool"] == "mcosim" else r["tool"]
        variant = " (single-rate)" if r["scenario"] in variants else ""
        head = (f"| `{r['scenario']}`{variant} | {tool} | "
                f"{SHORT_ALGORITHMS.get(r['tool'], '')} |")
        if r["max_relative_difference"] == "":
            lines.append(f"{head} {_short_reason(r)} | | |")
        elif r["tool"] == "mcosim":
            lines.append(f"{head} {_fmt(r['max_relative_difference'])} "
                         f"({r['worst_variable']}) | | |")
        else:
            lines.append(f"{head} {_fmt(r['max_relative_difference'])} "
                         f"({r['worst_variable']}) | {_fmt(r['with_tool_conventions'])} | "
                         f"{_fmt(r['vs_gauss_seidel'])} |")
    return "\n".join(lines) + "\n"
