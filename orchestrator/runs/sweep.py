"""Parameter sweeps on Dask: one scenario run over the Cartesian product of value grids.

``mcosim sweep SCENARIO --grid NAME=v1,v2,... [--grid ...] --out DIR`` runs every
combination of the grid values, the last ``--grid`` varying fastest. A grid ``NAME`` is
anything ``mcosim run --set NAME=VALUE`` takes: a design parameter of the scenario (an
argument of its build function), a system parameter, or ``COMPONENT.PARAMETER``.

The runs are tasks on a Dask cluster: by default a ``LocalCluster`` of worker processes
with one thread each (``--workers N``, default 2); with ``--scheduler ADDRESS`` an
existing cluster, whose workers need this package installed and ``DIR`` on a file system
they share with the client. Each task builds its own system and instantiates its own FMU
instances in its worker; the FMUs are built (or found current) once in the client first,
so workers never build concurrently.

The grid is checked before any run starts: an unknown name (the error lists the valid
ones), an empty value list, or a non-numeric value for a numeric parameter is a
:class:`~orchestrator.core.errors.ConfigurationError` naming the parameter. A run that fails
(a :class:`~orchestrator.core.errors.SimulationError`, e.g. a value outside an FMU
parameter's range, a divergent loop, or any other exception) is recorded with its error
message; the sweep goes on.

Output: ``DIR/runs/<index>/`` holds what ``mcosim run`` writes except the plots
(``results.csv`` and ``summary.json``; plots are skipped to save time), and
``DIR/sweep.csv`` one row per run in grid order: ``index``, the grid values, ``status``
(``ok``, ``terminated`` or ``failed``), ``error``, ``wall_time_s``, ``realtime_factor`` and every scalar
figure of the run's summary (nested figures as dotted names, lists left out). Numbers
are written with ``repr``, so they read back bit for bit.
"""
from __future__ import annotations

import itertools
import json
import logging
import numbers
import shutil
import sys
from contextlib import contextmanager
from pathlib import Path
from typing import Callable, Dict, Iterator, List, Optional, Sequence

from ..core.errors import ConfigurationError, SimulationError, unknown_name
from ..io.tables import write_csv
from ..scenarios.parameters import (
    BUILDS,
    check_values,
    design_value,
    parse_value,
    scenario_system,
)

COLUMNS = ("status", "error", "wall_time_s", "realtime_factor")
NUMERIC_TYPES = ("Real", "Integer")


# ---------------------------------------------------------------------- the grid
def parse_grid(texts: Sequence[str]) -> Dict[str, list]:
    """``["NAME=v1,v2", ...]`` as ``{NAME: [v1, v2], ...}`` (values read as ``--set`` reads
    them, :func:`orchestrator.scenarios.parameters.parse_value`).

    Raises
    ------
    ConfigurationError
        For a text without ``NAME=`` or a name given twice.
    """
    grid = {}
    for text in texts:
        name, eq, values = text.partition("=")
        name = name.strip()
        if not eq or not name:
            raise ConfigurationError(f"--grid expects NAME=v1,v2,..., got {text!r}")
        if name in grid:
            raise ConfigurationError(f"--grid {name} is given twice; list all its values "
                                     f"in one --grid {name}=v1,v2,...")
        grid[name] = [parse_value(v) for v in values.split(",")] if values.strip() else []
    return grid


def grid_runs(grid: Dict[str, list]) -> List[Dict[str, object]]:
    """Every combination of the grid values, as one ``{name: value}`` per run, in grid
    order (the last parameter varies fastest)."""
    return [dict(zip(grid, values)) for values in itertools.product(*grid.values())]


def build_system(scenario, values: Dict[str, object], stop: Optional[float] = None,
                 build: str = BUILDS[0]):
    """The resolved system of ``scenario`` with ``values`` set as ``mcosim run --set``
    sets them: design parameters into the build, the others by ``System.set`` after
    :meth:`~orchestrator.core.system.System.resolve` (:func:`orchestrator.cli.scenario_system`);
    ``stop`` [s] overrides the stop time; ``build`` is the build of our FMU types."""
    system = scenario_system(scenario, values, build=build)
    if stop is not None:
        system.stop = float(stop)
    return system


def check_grid(scenario, grid: Dict[str, list], stop: Optional[float] = None,
               build: str = BUILDS[0]) -> None:
    """Check every grid name and value against ``scenario`` before any run starts.

    Building and resolving the default system here also builds the FMUs the scenario
    uses (or finds them current), once, in this process.

    Raises
    ------
    ConfigurationError
        Naming the parameter: an unknown name (with the valid names), an empty value
        list, a non-numeric value of a numeric parameter; or an invalid ``stop``.
    """
    from ..core.master import step_count

    if not grid:
        raise ConfigurationError("a sweep needs at least one --grid NAME=v1,v2,...")
    base = build_system(scenario, {}, stop, build)
    step_count(base.stop, base.step)
    design = {p.name for p in scenario.design_parameters}
    for name, values in grid.items():
        if not values:
            raise ConfigurationError(f"grid parameter {name!r} has no values")
        if name in design:
            types = ["Real"]
        elif name in base.parameters:
            types = [_port(base, target).type for target in base.parameters[name].targets]
        elif "." in name:
            try:
                base.set(name, values[0])
            except ConfigurationError as error:
                raise ConfigurationError(f"grid parameter {name!r}: {error}") from None
            types = [_port(base, name).type]
        else:
            error = unknown_name("grid parameter", name, design | set(base.parameters))
            raise ConfigurationError(f"{error}; or COMPONENT.PARAMETER (see 'mcosim show "
                                     f"{scenario.name}')")
        if any(t in NUMERIC_TYPES for t in types):
            for value in values:
                if not isinstance(value, numbers.Real):
                    raise ConfigurationError(f"grid parameter {name!r} is numeric; "
                                             f"{value!r} is not a number")
        for value in values:  # as mcosim run --set checks it: type, range, finite
            try:
                if name in design:
                    design_value(scenario, name, value)
                else:
                    check_values(base, [(name, value)])
            except ConfigurationError as error:
                raise ConfigurationError(f"grid parameter {name!r}: {error}") from None


def _port(system, reference: str):
    component, _, variable = reference.partition(".")
    return system.interfaces[component].ports[variable]


# ---------------------------------------------------------------------- one run
def flatten(figures: dict, prefix: str = "") -> Dict[str, object]:
    """The scalar entries of ``figures``, nested dicts as dotted names, lists left out."""
    flat = {}
    for key, value in figures.items():
        if isinstance(value, dict):
            flat.update(flatten(value, f"{prefix}{key}."))
        elif isinstance(value, (numbers.Number, str)) or value is None:
            flat[f"{prefix}{key}"] = value
    return flat


def _no_plots(system, results, out) -> list:
    return []


def run_one(scenario_name: str, values: Dict[str, object], stop: Optional[float],
            out: str, build: str = BUILDS[0]) -> dict:
    """Run one point of a sweep into ``out`` (in a Dask worker); never raises.

    Returns
    -------
    dict
        ``status`` (``ok``, ``terminated`` when a component ended the simulation, or
        ``failed``), ``error`` (the message, or None),
        ``wall_time_s``, ``realtime_factor`` and the flattened figures (those computed up
        to the failure for a failed run).
    """
    from ..scenarios import get
    from .run import execute

    scenario = get(scenario_name)
    shutil.rmtree(out, ignore_errors=True)  # nothing of an earlier sweep stays mixed in
    try:
        summary = execute(build_system(scenario, values, stop, build), out, scenario.summarize,
                          _no_plots, progress=False)
    except Exception as error:
        known = isinstance(error, (SimulationError, ConfigurationError))
        path = Path(out) / "summary.json"
        summary = json.loads(path.read_text()) if path.is_file() else {}
        summary.update(status="failed",
                       error=str(error) if known else f"{type(error).__name__}: {error}")
    row = {"status": {"completed": "ok", "terminated": "terminated"}.get(summary["status"],
                                                                         "failed"),
           "error": summary.get("error"), "wall_time_s": summary.get("wall_time_s"),
           "realtime_factor": summary.get("realtime_factor")}
    row.update(flatten(summary.get("figures", {})))
    return row


# ---------------------------------------------------------------------- the sweep
@contextmanager
def _without_fmu_resources() -> Iterator[None]:
    """``sys.path`` without the resource folders that pythonfmu put in front of it when
    this process instantiated FMUs (a folder holding ``slavemodule.txt``). Worker
    processes start with their parent's ``sys.path``; with such a folder first they would
    import the copy of ``pythonfmu`` every pythonfmu FMU bundles (without its build
    resources) instead of the installed one."""
    saved = list(sys.path)
    sys.path[:] = [p for p in saved if not (Path(p or ".") / "slavemodule.txt").is_file()]
    try:
        yield
    finally:
        sys.path[:] = saved


#: The loggers that report the normal teardown of a Dask cluster as errors (a comm closed
#: under a worker, a task of the event loop cancelled), tracebacks and all.
SHUTDOWN_LOGGERS = ("distributed", "tornado", "asyncio")


@contextmanager
def _quiet_shutdown() -> Iterator[Callable[[], None]]:
    """Yields ``quiet()``, which silences :data:`SHUTDOWN_LOGGERS` until the block ends:
    called once every result is in, so that closing the client and the cluster prints
    no traceback text."""
    loggers = [logging.getLogger(name) for name in SHUTDOWN_LOGGERS]
    levels = [logger.level for logger in loggers]

    def quiet() -> None:
        for logger in loggers:
            logger.setLevel(logging.CRITICAL + 1)
    try:
        yield quiet
    finally:
        for logger, level in zip(loggers, levels):
            logger.setLevel(level)


@contextmanager
def _client(workers: int, scheduler: Optional[str]) -> Iterator:
    from dask.distributed import Client

    with _quiet_shutdown() as quiet:
        if scheduler is not None:
            with Client(scheduler) as client:
                try:
                    yield client
                finally:
                    quiet()
            return
        with local_cluster(workers) as cluster, Client(cluster) as client:
            try:
                yield client
            finally:
                quiet()


def local_cluster(workers: int):
    """A Dask ``LocalCluster`` of ``workers`` single-threaded worker processes, started
    without FMU resource folders on their path (see :func:`_without_fmu_resources`)."""
    from dask.distributed import LocalCluster

    with _without_fmu_resources():
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                            dashboard_address=None, silence_logs=logging.ERROR)


def sweep(scenario_name: str, grid: Dict[str, list], out, workers: int = 2,
          scheduler: Optional[str] = None, progress: bool = True,
          stop: Optional[float] = None, build: str = BUILDS[0]) -> List[dict]:
    """Run ``scenario_name`` over the Cartesian product of ``grid`` on a Dask cluster.

    Parameters
    ----------
    scenario_name
        A registered scenario (``mcosim list``).
    grid
        ``{name: [values]}``; a name as ``mcosim run --set`` takes it (design parameter,
        system parameter or ``COMPONENT.PARAMETER``).
    out
        Output folder: ``runs/<index>/`` per run (results.csv and summary.json; the plots
        are skipped to save time) and ``sweep.csv``.
    workers
        Worker processes of the local cluster (one thread each); unused with
        ``scheduler``.
    scheduler
        Address of an existing Dask scheduler (e.g. ``tcp://host:8786``) to run on
        instead of a local cluster.
    progress
        Show a progress bar of the completed runs.
    stop
        Stop time [s] of every run (default: the scenario's).
    build
        The build of our FMU types (:data:`~orchestrator.build.BUILDS`).

    Returns
    -------
    list of dict
        One row per run, in grid order: ``index``, the grid values, ``status``,
        ``error``, ``wall_time_s``, ``realtime_factor`` and the run's scalar figures;
        the same rows as ``sweep.csv``.

    Raises
    ------
    ConfigurationError
        For an invalid grid, ``stop`` or ``workers``, before any run starts. A failed
        run raises nothing: its row says ``failed`` and holds the error message.
    """
    from dask.distributed import as_completed
    from tqdm import tqdm

    from ..scenarios import get

    scenario = get(scenario_name)
    if scheduler is None and (int(workers) != workers or workers < 1):
        raise ConfigurationError(f"workers = {workers} must be an integer >= 1")
    check_grid(scenario, grid, stop, build)
    points = grid_runs(grid)
    out = Path(out).resolve()
    out.mkdir(parents=True, exist_ok=True)  # even if every run fails before writing
    rows: List[Optional[dict]] = [None] * len(points)
    with _client(int(workers), scheduler) as client:
        futures = {client.submit(run_one, scenario_name, values, stop,
                                 str(out / "runs" / str(index)), build, pure=False): index
                   for index, values in enumerate(points)}
        with tqdm(total=len(points), unit="run", desc=scenario_name,
                  disable=not progress) as bar:
            for future in as_completed(futures):
                index = futures[future]
                try:
                    result = future.result()
                except Exception as error:  # the worker itself was lost
                    result = {"status": "failed", "error": f"{type(error).__name__}: {error}"}
                rows[index] = {"index": index, **points[index],
                               **{c: None for c in COLUMNS}, **result}
                bar.update(1)
    write_csv(rows, out / "sweep.csv")
    return rows
