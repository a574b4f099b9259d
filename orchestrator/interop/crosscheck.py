"""Cross-check our master against third-party FMI masters on the exported SSP.

For a scenario the system is built (as its single-rate variant,
:func:`~orchestrator.interop.limitations.single_rate`, optionally shortened), exported with
:func:`orchestrator.io.ssp.write_ssp` into a temporary folder, and run by

* **mcosim**: our :class:`~orchestrator.core.master.Master`, with the Jacobi and with the
  Gauss-Seidel algorithm;
* **fmpy**: ``fmpy.ssp.simulation.simulate_ssp`` on the exported ``.ssp``
  (:mod:`orchestrator.interop.fmpy_runner`);
* **ecospy** and **ecos-cli**: ecos through its Python API and its command line
  (:mod:`orchestrator.interop.ecos_runner`);
* **fmucontainer**: the scenario's FMUs packed into one FMU Container by
  fmu-manipulation-toolbox (:mod:`orchestrator.io.container`, from its CSV description, not
  the SSP) and run by fmpy's ``simulate_fmu``.

Every tool's master is Jacobi (:mod:`orchestrator.interop.tools`), so each is compared with
our Jacobi run; the differences are the tools' conventions. The physics is checked first:
the state outputs (the outputs with no direct feedthrough, which carry the trajectories of
the plants and the committed states of the other blocks) against our master running the
tool's algorithm (fmpy: no initial propagation, inputs 0.0 at the first step; both:
``t += h``) with no emulation of the order in which the tool calls the FMUs; they must
agree within :data:`STATE_TOLERANCE` relative, else the row's status is ``differs``. The
recorded feedthrough outputs may differ by a tool's read-back convention (ecos records
them refreshed from the current inputs); to show that nothing else differs, each tool is
also compared, every output, with our Jacobi master run under the tool's conventions
(:mod:`orchestrator.interop.conventions`): these agree bit for bit in every scenario the
tools can run (the ecos command line within its print resolution). A tool that cannot run a scenario is not run
(:func:`~orchestrator.interop.limitations.limitations`); every tool runs only up to where
our runs succeed.

Relative difference of one variable: ``max |ours - tool| / max |ours|`` over the common
time grid (the common communication points), and the row gives the maximum over every
output both record, with the variable where it occurs.

Each row carries its reasons as data (:mod:`orchestrator.interop.reasons`: why a tool was
not run or failed, what the comparison found); :mod:`orchestrator.interop.report` writes
them as ``crosscheck.csv`` and as the table of the docs.
"""
from __future__ import annotations

import contextlib
import math
import tempfile
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from ..build import BUILDS, fmus_of_build
from ..core.errors import ConfigurationError, SimulationError
from ..core.system import System, split_port
from .compare import Series, best_shift, compare, time_rounding_samples
from .conventions import run_ours
from .ecos_runner import ECOS_CSV_RESOLUTION, run_ecos_cli, run_ecospy
from .fmpy_runner import run_fmpy
from .limitations import limitations, shorten, single_rate
from .reasons import Reason
from .report import COLUMNS, write_table
from .tools import (
    ALGORITHMS,
    ALIGNMENT,
    TOOLS,
    ToolFailed,
    ToolUnavailable,
    family,
    recorded_outputs,
)

#: How far a tool's state outputs (those with no direct feedthrough: the plants' motion,
#: the sources', the PO/PC's and controllers' committed states) may differ, relative,
#: from our master's run of the tool's algorithm (the ecos command line: beyond its
#: print resolution) before the row's status is ``differs``.
STATE_TOLERANCE = 1e-9

#: The labels of the context our FMUs add to an error they log (``fmus.block``).
FMU_CONTEXT_LABELS = ("inputs and parameters set", "values far outside the usual range",
                      "with the default parameters")


def _row(scenario: str, tool: str, algorithm: str, compared_with: str = "",
         reasons: Sequence[Reason] = (), status: str = "ok", **values) -> dict:
    """A row: :data:`~orchestrator.interop.report.COLUMNS` but the notes, and ``reasons``."""
    row = {c: "" for c in COLUMNS if c != "notes"}
    row.update(scenario=scenario, tool=tool, algorithm=algorithm, compared_with=compared_with,
               status=status, reasons=list(reasons))
    row.update(values)
    return row


def _our_runs(system: System) -> Tuple[Series, Series, Optional[Reason]]:
    """Jacobi and Gauss-Seidel runs; a run that fails (as some scenarios do by design)
    shortens the system to the last communication point before the failure (the
    ``ours-failed`` reason says so)."""
    reason = None
    for _ in range(2):
        try:
            jacobi = run_ours(system, "jacobi")
            seidel = run_ours(system, "gauss-seidel")
            return jacobi, seidel, reason
        except SimulationError as error:
            rows = len(error.results.time) if getattr(error, "results", None) is not None else 0
            multiple = max(c.step_multiple for c in system.components.values())
            n = max(rows - 2, 0)
            n -= n % multiple
            if n <= 0:
                raise
            reason = Reason("ours-failed", {"time": error.time,
                                            "failure": str(error).splitlines()[0],
                                            "compared_until": n * system.step})
            system.stop = n * system.step
    raise RuntimeError("unreachable")


def fmu_cause(message: str) -> str:
    """What one of our FMUs logged as the cause of its failure.

    Parameters
    ----------
    message
        An FMU log message of a :class:`~orchestrator.core.errors.SimulationError`:
        ``[status] instance: call: cause`` and, for an error the model raised, `` (context)``
        (``fmus.block``).

    Returns
    -------
    str
        The cause, without the frame and the context.
    """
    cause = message.split(": ", 2)[-1]
    for label in FMU_CONTEXT_LABELS:
        cause = cause.split(f" ({label}")[0]
    return cause


def _explained(error: SimulationError) -> Reason:
    """The ``explained-failure`` reason: our run with the tool's conventions failed too."""
    log = error.messages[0] if error.messages else ""
    return Reason("explained-failure", {"failure": str(error).splitlines()[0], "log": log,
                                        "cause": fmu_cause(log) if log else
                                        str(error).splitlines()[0]})


def _drift(tool: str, series: Series, h: float) -> float:
    """Max |t_tool - n h| of the tool's own time column (nan if it has none we trust)."""
    if tool == "fmpy":
        return float(np.abs(series.info["labels"] - (series.steps - 1) * h).max())
    if tool == "ecospy":
        return float(np.abs(series.info["time"] - series.steps * h).max())
    return math.nan  # the CLI prints time with 6 significant digits


def _state_outputs(system: System) -> List[str]:
    """The recorded outputs that depend on no input directly."""
    return [n for n in recorded_outputs(system)
            if not system.interfaces[split_port(n)[0]].feedthrough.get(split_port(n)[1])]


def _tool_row(name: str, tool: str, series: Series, jacobi: Series, seidel: Series,
              emulated: Series, reasons: List[Reason], system: System,
              accumulated: Union[Series, SimulationError]) -> dict:
    """The row of a tool that ran, compared with our runs (``emulated``: with the tool's
    conventions, ``accumulated``: with its time keeping alone)."""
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
    reasons.append(Reason("fmpy-zero-first-inputs" if family(tool) == "fmpy"
                          else "ecos-refreshed-outputs"))
    flips = [k for k, v in time_rounding_samples(jacobi, series, atol=atol)
             if v == plain.variable]
    if 0 < len(flips) <= 3:
        rest = compare(jacobi, series, names=[plain.variable], atol=atol,
                       exclude=[(k, plain.variable) for k in flips])
        reasons.append(Reason("time-rounding-samples", {
            "variable": plain.variable, "times": [k * system.step for k in flips],
            "without": rest.relative}))
    if not isinstance(accumulated, SimulationError):
        clock = compare(jacobi, accumulated, atol=atol)
        reasons.append(Reason("time-keeping", {"relative": clock.relative,
                                               "variable": clock.variable}))
    reasons.append(Reason("tool-conventions", {
        "family": family(tool), "variable": same.variable, "absolute": same.absolute,
        "resolution": ECOS_CSV_RESOLUTION if cli else None}))
    reasons.append(Reason("vs-gauss-seidel", {"variable": gs.variable}))
    # The physics: the state outputs against our master's run of the tool's algorithm
    # (fmpy: no initial propagation; ecos: its time keeping), no call order emulated.
    reference = emulated if family(tool) == "fmpy" else accumulated
    states = None if isinstance(reference, SimulationError) else \
        compare(reference, series, names=_state_outputs(system), atol=atol)
    status = "ok"
    if states is None or states.relative > STATE_TOLERANCE:
        status = "differs"
        reasons.append(Reason("state-outputs-differ", {
            "variable": None if states is None else states.variable,
            "relative": None if states is None else states.relative}))
    return _row(name, tool, ALGORITHMS[family(tool)], "mcosim jacobi", reasons, status,
                max_relative_difference=plain.relative, worst_variable=plain.variable,
                state_outputs=math.nan if states is None else states.relative,
                with_tool_conventions=same.relative, vs_gauss_seidel=gs.relative,
                rows=plain.rows, alignment=alignment)


def _container_row(name: str, system: System, jacobi: Series, seidel: Series,
                   folder) -> dict:
    """The fmucontainer row: the container run by fmpy against our Jacobi run."""
    from ..io.container import build_container, run_container

    algorithm = ALGORITHMS["fmucontainer"]
    try:
        path = build_container(system, Path(folder) / "container")
        series = Series.from_results(run_container(path, system))
    except (ConfigurationError, SimulationError) as error:
        return _row(name, "fmucontainer", algorithm, "",
                    [Reason("tool-failed", {"message": str(error)})], status="failed")
    plain, gs = compare(jacobi, series), compare(seidel, series)
    states = compare(jacobi, series, names=_state_outputs(system))
    reasons = [Reason("vs-gauss-seidel", {"variable": gs.variable})]
    status = "ok"
    if states.relative > STATE_TOLERANCE:
        status = "differs"
        reasons.append(Reason("state-outputs-differ", {"variable": states.variable,
                                                       "relative": states.relative}))
    return _row(name, "fmucontainer", algorithm, "mcosim jacobi", reasons, status,
                max_relative_difference=plain.relative, worst_variable=plain.variable,
                state_outputs=states.relative,
                with_tool_conventions=plain.relative, vs_gauss_seidel=gs.relative,
                rows=plain.rows, alignment=ALIGNMENT["fmucontainer"])


def crosscheck_scenario(name: str, stop: Optional[float] = None,
                        tools: Sequence[str] = TOOLS, folder=None,
                        build: str = BUILDS[0]) -> List[dict]:
    """The rows of :func:`crosscheck` for one scenario.

    Parameters
    ----------
    name
        A registered scenario.
    stop
        Stop time [s] (default: the scenario's).
    tools
        The tools to run, of :data:`~orchestrator.interop.tools.TOOLS`.
    folder
        Where the SSP and the tools' files go (default: a temporary folder).
    build
        The build of our FMU types (:data:`~orchestrator.build.BUILDS`): the SSP carries
        it, and every tool runs it.

    Returns
    -------
    list of dict
        Our row (Gauss-Seidel against Jacobi), then one per tool; every row carries the
        reasons of its scenario (``multi-rate``, ``ours-failed``), its ``step`` and
        ``stop``.
    """
    from ..io.ssp import write_ssp
    from ..scenarios import get

    system = get(name).system()
    if build != BUILDS[0]:
        system.resolver = fmus_of_build(build)
    variant = single_rate(system)
    if stop is not None:
        shorten(system, float(stop))
    system.resolve()
    jacobi, seidel, failed = _our_runs(system)
    gs = compare(jacobi, seidel)
    rows = [_row(name, "mcosim", ALGORITHMS["mcosim-gauss-seidel"], "mcosim jacobi",
                 max_relative_difference=gs.relative, worst_variable=gs.variable,
                 rows=gs.rows, alignment="same grid")]
    with contextlib.ExitStack() as stack:
        if folder is None:
            folder = Path(stack.enter_context(tempfile.TemporaryDirectory(prefix="mcosim-xc-")))
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        ssp_path = write_ssp(system, folder / f"{name}.ssp")
        conventions: Dict[str, object] = {}

        def with_conventions(kind):
            """Our Jacobi run with the conventions ``kind`` (a tool family's or ``time``),
            or its SimulationError."""
            if kind not in conventions:
                try:
                    conventions[kind] = run_ours(system, "jacobi", kind)
                except SimulationError as error:
                    conventions[kind] = error
            return conventions[kind]

        for tool in tools:
            algorithm = ALGORITHMS[family(tool)]
            reasons = limitations(system, tool)
            if reasons:
                rows.append(_row(name, tool, algorithm, "", reasons, status="not run"))
                continue
            if tool == "fmucontainer":
                rows.append(_container_row(name, system, jacobi, seidel, folder))
                continue
            try:
                if tool == "fmpy":
                    series = run_fmpy(ssp_path, system)
                    skipped = [f"{n}.{p.name}" for n, i in system.interfaces.items()
                               for p in i.ports.values() if p.type == "String"
                               and p.name in system.component_parameters()[n]]
                    if skipped:
                        reasons.append(Reason("fmpy-string-defaults-left-out",
                                              {"parameters": skipped}))
                elif tool == "ecospy":
                    series = run_ecospy(ssp_path, system)
                else:
                    series = run_ecos_cli(ssp_path, system, folder)
            except ToolUnavailable as error:
                rows.append(_row(name, tool, algorithm, "",
                                 [Reason("tool-unavailable", {"message": str(error)})],
                                 status="not run"))
                continue
            except ToolFailed as error:
                emulated = with_conventions(family(tool))
                reasons = [Reason("tool-failed", {"message": str(error), "call": error.call,
                                                  "status": error.status})]
                explained = isinstance(emulated, SimulationError)
                if explained:
                    reasons.append(_explained(emulated))
                rows.append(_row(name, tool, algorithm, "", reasons,
                                 status="failed, explained" if explained else "failed"))
                continue
            reasons += series.info.get("reasons", [])
            emulated = with_conventions(family(tool))
            if isinstance(emulated, SimulationError):
                rows.append(_row(name, tool, algorithm, "", [Reason(
                    "ours-with-conventions-failed",
                    {"failure": str(emulated).splitlines()[0]})], status="failed"))
                continue
            rows.append(_tool_row(name, tool, series, jacobi, seidel, emulated, reasons,
                                  system, with_conventions("time")))
    scenario = [r for r in (variant, failed) if r is not None]
    for row in rows:
        row.update(reasons=scenario + row["reasons"], step=system.step, stop=system.stop)
    return rows


def crosscheck(names: Optional[Sequence[str]] = None, out=None,
               stop: Union[None, float, Mapping[str, float]] = None,
               tools: Sequence[str] = TOOLS, progress=None,
               build: str = BUILDS[0]) -> List[dict]:
    """Cross-check every scenario of ``names`` with ``tools``.

    Parameters
    ----------
    names
        Registered scenarios (default: all).
    out
        If given, ``out/crosscheck.csv`` is written
        (:func:`~orchestrator.interop.report.write_table`).
    stop
        Shortens the runs: one stop time [s] for all, or a mapping scenario -> stop time.
    tools
        The tools to run, of :data:`~orchestrator.interop.tools.TOOLS`.
    progress
        ``progress(name)`` is called before each scenario.
    build
        The build of our FMU types the scenarios run with.

    Returns
    -------
    list of dict
        The rows: keyed by :data:`~orchestrator.interop.report.COLUMNS` but ``notes``
        (differences as floats, '' where not run), with ``reasons`` (a list of
        :class:`~orchestrator.interop.reasons.Reason`), ``step`` and ``stop``.
    """
    from ..core.errors import unknown_name
    from ..scenarios import SCENARIOS, get

    names = list(SCENARIOS) if not names else list(names)
    for name in names:
        get(name)  # unknown names fail before anything runs
    for tool in tools:
        if tool not in TOOLS:
            raise unknown_name("tool", tool, TOOLS)
    rows: List[dict] = []
    for name in names:
        if progress is not None:
            progress(name)
        this_stop = stop.get(name) if isinstance(stop, Mapping) else stop
        rows += crosscheck_scenario(name, this_stop, tools, build=build)
    if out is not None:
        write_table(rows, Path(out) / "crosscheck.csv")
    return rows
