"""ecos on our exported SSP: through its Python API (ecospy) and its command line.

* **ecospy**: ``EcosSimulation(ssp_path=..., step_size=h)`` and
  ``init(parameter_set=...)``, every output read with ``get_real`` after each step
  (:func:`run_ecospy`);
* **ecos-cli**: the ``ecos simulate`` command line (a non-Python host: it runs with
  :func:`~orchestrator.interop.external_env.merged_environment`), its CSV output parsed; a
  log that reports an error (e.g. an FMU that failed to instantiate) or a CSV with missing
  rows is a failure even when ``ecos`` exits 0 (:func:`run_ecos_cli`).

The command line prints values with ``std::to_string`` (6 decimals), so its agreement is
limited to :data:`ECOS_CSV_RESOLUTION` absolute; it writes no row for a last step that
rounding takes past ``--stopTime`` (it is given ``stop + h/2``), and it can crash at exit
after writing complete results.

ecos groups SSD parameter bindings by the *name* of their ``ssv:ParameterSet`` and applies
one named set at initialisation: our SSD gives every component's set the one name
:data:`~orchestrator.io.ssp.PARAMETER_SET`, which these runs select.
"""
from __future__ import annotations

import csv
import ctypes
import importlib.util
import os
import re
import shutil
import stat
import subprocess
import sys
import sysconfig
from pathlib import Path

import numpy as np

from ..core.master import step_count
from ..core.system import System, split_port
from ..io.ssp import PARAMETER_SET
from .compare import Series
from .reasons import Reason
from .tools import ToolFailed, ToolUnavailable, recorded_outputs

#: Absolute resolution of the values ``ecos`` prints (``std::to_string``: 6 decimals).
ECOS_CSV_RESOLUTION = 5e-7

#: ecos log lines that mean a failure even when ecos exits 0.
ECOS_FAILURE = re.compile(
    r"\[(error|err|critical)\]|unhandled exception|fail(ed|ure)? to instantiate|"
    r"unable to instantiate|instantiat\w* fail|fmi2Instantiate|could not|no such",
    re.IGNORECASE)

#: Signals with which ecos can die in its teardown, after complete results (run_ecos_cli).
TEARDOWN_SIGNALS = {6: "SIGABRT", 11: "SIGSEGV"}


# ---------------------------------------------------------------- the Python API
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
    """The ``ecospy`` module.

    Raises
    ------
    ToolUnavailable
        Saying why not: not installed, or its library cannot load.
    """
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


def run_ecospy(ssp_path, system: System, parameter_set: str = PARAMETER_SET) -> Series:
    """ecos through its Python API.

    Parameters
    ----------
    ssp_path
        The archive of ``system`` from our SSP export.
    system
        The system (its step, stop time, outputs and parameters).
    parameter_set
        The name of the SSD parameter set ecos applies.

    Returns
    -------
    Series
        The recorded outputs after initialisation and after each step;
        ``info["time"]``: ecos's own (accumulated) time.

    Raises
    ------
    ToolUnavailable
        From :func:`import_ecospy`.
    ToolFailed
        If ecos cannot load the SSP, fails, ends a step at another time, or did not apply
        the parameter set.
    """
    ecospy = import_ecospy()
    ecospy.EcosLib.set_log_level("warn")
    h, n_steps = system.step, step_count(system.stop, system.step)
    names = recorded_outputs(system)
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


# ---------------------------------------------------------------- the command line
def ecos_executable() -> Path:
    """The ``ecos`` command line of the installed ecospy, made executable if needed.

    ecospy 0.7.2's Linux wheel installs it as ``<venv>/Scripts/ecos`` (and
    ``ecospy/binaries/ecos``) without the executable bit, not on ``PATH``; a non-executable
    one is copied to ``~/.cache/manipulator-cosim/bin/ecos`` with mode 755.

    Raises
    ------
    ToolUnavailable
        If there is none.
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


def run_ecos_cli(ssp_path, system: System, folder, parameter_set: str = PARAMETER_SET,
                 timeout: float = 1800.0, environment=None) -> Series:
    """``ecos simulate`` on ``ssp_path`` in ``folder``; parses the ``<stem>.csv`` it writes.

    ``--stopTime`` is given as ``stop + h/2``: ecos 0.7.2 writes no row for a step whose
    accumulated time (``t += h``) ends beyond the stop time, which rounding makes the usual
    case for the last step (0.05 s at 0.1 ms: 499 steps). The log (level debug) must say
    that the parameter set was applied to every component with bindings and must report no
    error. A segmentation fault or an abort *after* the simulation terminated and the CSV
    was written (pythonfmu finalizes the Python interpreter it started when the FMU
    libraries are unloaded; with some FMU sets that crashes, as SIGSEGV or as glibc's
    "corrupted double-linked list" SIGABRT) is accepted with an ``ecos-teardown-crash``
    reason; any other non-zero exit is a failure. ecos 0.7.2 does not stop, nor say
    anything, when an FMU's ``fmi2DoStep`` returns ``fmi2Discard`` (neither does its Python
    API): the cross-check runs every tool only up to where our run succeeds, so that a
    failing FMU shows as a difference, not as a silently continued run.

    Parameters
    ----------
    ssp_path
        The archive of ``system`` from our SSP export.
    system
        The system (its step, stop time and parameters).
    folder
        The working folder of ecos (it writes its CSV there).
    parameter_set
        The name of the SSD parameter set ecos applies.
    timeout
        Seconds ecos may run.
    environment
        The process environment of ecos (default: this one with
        :func:`~orchestrator.interop.external_env.external_environment` put in front,
        which the pythonfmu builds need; the native builds need none).

    Returns
    -------
    Series
        The CSV's rows up to the stop time; ``info["time"]``: ecos's time column,
        ``info["reasons"]``: the :class:`~orchestrator.interop.reasons.Reason` of an
        accepted teardown crash.

    Raises
    ------
    ToolUnavailable
        From :func:`ecos_executable`.
    ToolFailed
        For a failure, said by the exit status, the log or the CSV.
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
        proc = subprocess.run(command, cwd=folder,
                              env=merged_environment() if environment is None else environment,
                              capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise ToolFailed(f"ecos did not finish within {timeout} s") from None
    log = (proc.stdout or "") + (proc.stderr or "")
    lines = log.splitlines()
    bad = [line.strip() for line in lines if ECOS_FAILURE.search(line)]
    reasons = []
    finished = any("Terminated." in line for line in lines) and csv_path.is_file()
    if proc.returncode != 0:
        signal = -proc.returncode if proc.returncode < 0 else proc.returncode - 128
        if signal in TEARDOWN_SIGNALS and finished and not bad:
            reasons.append(Reason("ecos-teardown-crash", {"signal": TEARDOWN_SIGNALS[signal]}))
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
    return Series(series.steps[keep], series.names, series.data[keep],
                  {"time": series.info["time"][keep], "reasons": reasons})


def read_ecos_csv(path) -> Series:
    """An ecos CSV (``iterations, time, inst::var[REAL], ...``) as a :class:`Series`.

    Parameters
    ----------
    path
        The CSV ``ecos simulate`` wrote.

    Returns
    -------
    Series
        Its numeric columns, named ``inst.var``, by its ``iterations`` column;
        ``info["time"]``: its time column.
    """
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
