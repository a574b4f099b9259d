"""Third-party masters on our exported SSP: fmpy's simulate_ssp and ecos (Python API and
command line), against our master with the matching algorithm (Jacobi).

Each tool's conventions are asserted where they differ from our plain Jacobi run (fmpy:
zero inputs at the first step; ecos: recorded feedthrough outputs refreshed from the
current inputs), and agreement to 1e-9 relative with our Jacobi master run under the same
conventions (the ecos command line: within its 6-decimal print resolution).
"""
import csv
import os
import shlex
import sys
import sysconfig
import zipfile
from pathlib import Path

import numpy as np
import pytest

from orchestrator import crosscheck as xc
from orchestrator.errors import ConfigurationError, SimulationError
from orchestrator.external_env import external_environment, merged_environment, shell_lines
from orchestrator.scenarios import get
from orchestrator.ssp import PARAMETER_SET, write_ssp

TOL = 1e-9
STOPS = {"surface-probe": None, "flexlink-pc": 1.0, "ider-2rpr": 0.05}
PRINT_TOL = xc.ECOS_CSV_RESOLUTION * (1 + 1e-6)


def _ecos_or_skip():
    try:
        xc.import_ecospy()
        xc.ecos_executable()
    except xc.ToolUnavailable as error:
        pytest.skip(f"ecos cannot be used here: {error}")


class Runs:
    """One scenario exported and run, each run computed once on demand."""

    def __init__(self, name, folder):
        self.name = name
        self.system = get(name).system()
        if STOPS[name] is not None:
            xc.shorten(self.system, STOPS[name])
        self.system.resolve()
        self.folder = folder
        self.ssp = write_ssp(self.system, folder / f"{name}.ssp")
        self._cache = {}

    def __getattr__(self, key):
        if key.startswith("_"):
            raise AttributeError(key)
        if key not in self._cache:
            s = self.system
            recipes = {
                "jacobi": lambda: xc.run_ours(s, "jacobi"),
                "seidel": lambda: xc.run_ours(s, "gauss-seidel"),
                "fmpy_conventions": lambda: xc.run_ours(s, "jacobi", xc.FmpyConventionsMaster),
                "ecos_conventions": lambda: xc.run_ours(s, "jacobi", xc.EcosConventionsMaster),
                "fmpy": lambda: xc.run_fmpy(self.ssp, s),
                "ecospy": lambda: xc.run_ecospy(self.ssp, s),
                "ecos_cli": lambda: xc.run_ecos_cli(self.ssp, s, self.folder),
            }
            if key not in recipes:
                raise AttributeError(key)
            self._cache[key] = recipes[key]()
        return self._cache[key]

    def state_outputs(self):
        """Outputs that depend on no input directly (not refreshed by ecos)."""
        return [f"{n}.{p.name}" for n, i in self.system.interfaces.items()
                for p in i.ports.values() if p.causality == "output" and p.type == "Real"
                and not i.feedthrough.get(p.name)]


@pytest.fixture(scope="module")
def runs(package_fmus, tmp_path_factory):
    cache = {}

    def get_runs(name):
        if name not in cache:
            cache[name] = Runs(name, tmp_path_factory.mktemp(name))
        return cache[name]
    return get_runs


# ---------------------------------------------------------------- external environment
def test_external_environment_preloads_this_pythons_libpython():
    env = external_environment()
    libpython = Path(env["LD_PRELOAD"])
    assert libpython.is_file()
    assert libpython.name == sysconfig.get_config_var("INSTSONAME")
    import numpy
    assert str(Path(numpy.__file__).parent.parent) in env["PYTHONPATH"].split(os.pathsep)
    printed = {}
    for line in shell_lines(env).splitlines():
        assert line.startswith("export ")
        name, _, value = line[len("export "):].partition("=")
        printed[name] = shlex.split(value)[0]
    assert Path(printed["LD_PRELOAD"]).is_file()
    assert printed == env
    if (Path(sys.prefix) / "lib" / "libtbb.so.12").exists():
        assert env["LD_LIBRARY_PATH"] == str(Path(sys.prefix) / "lib")
    merged = merged_environment({"PYTHONPATH": "/elsewhere", "HOME": "/h"})
    assert merged["PYTHONPATH"].endswith(os.pathsep + "/elsewhere") and merged["HOME"] == "/h"


def test_a_python_without_shared_libpython_is_refused(monkeypatch):
    from orchestrator import external_env

    real = sysconfig.get_config_var
    fake = {"Py_ENABLE_SHARED": 0, "INSTSONAME": "libpython3.11.a"}
    monkeypatch.setattr(external_env.sysconfig, "get_config_var",
                        lambda key: fake[key] if key in fake else real(key))
    with pytest.raises(ConfigurationError, match="--enable-shared"):
        external_environment()


# ---------------------------------------------------------------- fmpy
@pytest.mark.parametrize("name", ["surface-probe", "flexlink-pc"])
def test_fmpy_is_jacobi_with_zero_inputs_at_the_first_step(runs, name):
    r = runs(name)
    h = r.system.step
    fmpy = r.fmpy
    # The row fmpy labels t holds the values at t + h; it records no row at t = 0.
    assert fmpy.steps[0] == 1
    assert np.allclose(fmpy.info["labels"], (fmpy.steps - 1) * h, rtol=0, atol=1e-12)
    assert xc.best_shift(r.fmpy_conventions, fmpy) == 0
    # Our Jacobi master with fmpy's conventions (inputs 0.0 at the first step, t += h).
    same = xc.compare(r.fmpy_conventions, fmpy)
    assert same.rows == xc.step_count(r.system.stop, h)
    assert same.relative <= TOL, same
    assert xc.compare(r.seidel, fmpy).relative > 1e-3  # not Gauss-Seidel
    if name == "surface-probe":
        # Against our plain Jacobi run: the first step ran on zero inputs, so the surface
        # saw x = 0 and reported the penetration -1 m instead of -0.01 m (99 x the largest
        # |penetration| 0.01 m) ...
        plain = xc.compare(r.jacobi, fmpy)
        assert plain.variable == "surface.penetration"
        assert plain.relative == pytest.approx(99.0, rel=1e-9)
        # ... after which the runs coincide, but for the trajectory's acceleration and jerk
        # at t = T = 1 s, where they jump to zero: our t = 1000 h is inside the motion,
        # fmpy's accumulated t = 0.999 + 0.001 = 1.0000000000000007 s is past it.
        later = xc.Series(fmpy.steps[1:], fmpy.names, fmpy.data[1:])
        flips = xc.time_rounding_samples(r.jacobi, later)
        assert sorted(flips) == [(1000, "trajectory.a_d[1]"), (1000, "trajectory.j_d[1]")]
        assert xc.compare(r.jacobi, later, exclude=flips).relative <= TOL


def test_fmpy_cannot_start_ider_without_initial_propagation(runs):
    r = runs("ider-2rpr")
    with pytest.raises(xc.ToolFailed, match="discard"):
        r.fmpy
    # Explained: our Jacobi master with fmpy's zero first inputs fails the same way, the
    # inverse dynamics being handed a pose outside the workspace.
    with pytest.raises(SimulationError) as error:
        r.fmpy_conventions
    assert error.value.component == "id" and error.value.call == "fmi2DoStep"
    assert "outside the workspace" in str(error.value)
    assert len(r.jacobi.steps) == xc.step_count(r.system.stop, r.system.step) + 1  # ours runs


# ---------------------------------------------------------------- ecos
@pytest.mark.parametrize("name", list(STOPS))
def test_ecospy_is_jacobi_with_refreshed_outputs(runs, name):
    _ecos_or_skip()
    r = runs(name)
    ecos = r.ecospy
    assert list(ecos.steps) == list(range(xc.step_count(r.system.stop, r.system.step) + 1))
    assert xc.best_shift(r.ecos_conventions, ecos) == 0
    same = xc.compare(r.ecos_conventions, ecos)  # outputs refreshed after the exchange, t += h
    assert same.relative <= TOL, same
    # The coupling is our Jacobi: every output that does not feed through agrees with our
    # plain Jacobi run; only the refreshed feedthrough outputs differ. Except where an FMU
    # steps differently when its outputs are read between fmi2SetReal and fmi2DoStep:
    # PassivityTwoPort commits at fmi2DoStep the PO/PC sample it last evaluated, which
    # after ecos's refresh is the one for the inputs just exchanged and in a plain Jacobi
    # run the one evaluated at the end of its previous step (see the crosscheck notes).
    # (The trajectory's acceleration and jerk at t = T are the one-sample exception of the
    # time keeping, as for fmpy.)
    states = r.state_outputs()
    flips = [(k, v) for k, v in xc.time_rounding_samples(r.jacobi, ecos) if v in states]
    plain = xc.compare(r.jacobi, ecos, names=states, exclude=flips)
    if name == "flexlink-pc":
        assert plain.relative > 1e-3, plain
    else:
        assert plain.relative <= TOL, plain
    assert xc.compare(r.seidel, ecos, exclude=flips).relative > 1e-4  # not Gauss-Seidel
    if name == "surface-probe":
        assert sorted(flips) == [(1000, "trajectory.a_d[1]"), (1000, "trajectory.j_d[1]")]
        # The surface has no state: its refreshed outputs at t_n are those our Jacobi run
        # records one step later (computed there from the same inputs).
        surface = [n for n in ecos.names if n.startswith("surface.")]
        shifted = xc.compare(r.jacobi, ecos.shifted(1), names=surface)
        assert shifted.relative <= TOL, shifted
        assert xc.compare(r.jacobi, ecos, names=surface).relative > 0.5


@pytest.mark.parametrize("name", list(STOPS))
def test_ecos_command_line_agrees_within_its_print_resolution(runs, name):
    _ecos_or_skip()
    r = runs(name)
    cli = r.ecos_cli
    n = xc.step_count(r.system.stop, r.system.step)
    assert list(cli.steps) == list(range(n + 1))  # including the last point (see run_ecos_cli)
    same = xc.compare(r.ecos_conventions, cli, atol=PRINT_TOL)
    assert same.relative == 0.0 and same.absolute <= PRINT_TOL, same
    api = xc.compare(r.ecospy, cli, atol=PRINT_TOL)
    assert api.relative == 0.0, api


def test_ecos_applies_the_one_named_parameter_set_and_a_wrong_name_is_caught(runs):
    """ecos applies one named ParameterSet; our SSD gives every component's set that name.
    Selecting another name leaves the bindings unapplied, which the run reports."""
    _ecos_or_skip()
    r = runs("surface-probe")
    with zipfile.ZipFile(r.ssp) as archive:
        ssd = archive.read("SystemStructure.ssd").decode()
    assert ssd.count(f'name="{PARAMETER_SET}"') == len(r.system.components)
    with pytest.raises(xc.ToolFailed, match="did not apply the parameter set: trajectory"):
        xc.run_ecospy(r.ssp, r.system, parameter_set="surface")


def test_an_ecos_log_with_a_failed_instantiation_fails_despite_exit_0(runs, tmp_path,
                                                                       monkeypatch):
    r = runs("surface-probe")
    fake = tmp_path / "ecos"
    fake.write_text("#!/bin/sh\n"
                    "echo '[2026-01-01 00:00:00.000] [ecos] [error] Failed to instantiate "
                    "model surface'\n"
                    "printf 'iterations, time, surface::f[1][REAL]\\n0, 0, 0.000000\\n' "
                    "> \"$(basename \"$3\" .ssp).csv\"\n"
                    "exit 0\n")
    fake.chmod(0o755)
    monkeypatch.setattr(xc, "ecos_executable", lambda: fake)
    with pytest.raises(xc.ToolFailed, match="exited 0 but its log reports a failure"):
        xc.run_ecos_cli(r.ssp, r.system, tmp_path)


@pytest.mark.parametrize("signal, accepted", [("ABRT", True), ("SEGV", True), ("TERM", False)])
def test_ecos_dying_in_its_teardown_after_complete_results_is_accepted(
        runs, tmp_path, monkeypatch, signal, accepted):
    """ecos can crash when pythonfmu finalizes Python at unload (SIGSEGV, or glibc's
    "corrupted double-linked list" SIGABRT), after it wrote complete results: accepted with
    a note. Any other signal is a failure."""
    r = runs("surface-probe")
    n = xc.step_count(r.system.stop, r.system.step)
    rows = "".join(f"{k}, {k * r.system.step!r}, 0.000000\n" for k in range(n + 1))
    (tmp_path / "rows.csv").write_text("iterations, time, surface::f[1][REAL]\n" + rows)
    bound = sum(1 for values in r.system.component_parameters().values() if values)
    fake = tmp_path / "ecos"
    fake.write_text("#!/bin/sh\n"
                    f"echo \"[info] Parameterset 'mcosim' applied to {bound} instances\"\n"
                    f"cp {tmp_path / 'rows.csv'} \"$(basename \"$3\" .ssp).csv\"\n"
                    "echo '[ecos] [debug] Terminated.'\n"
                    f"kill -{signal} $$\n")
    fake.chmod(0o755)
    monkeypatch.setattr(xc, "ecos_executable", lambda: fake)
    folder = tmp_path / "run"
    folder.mkdir()
    if accepted:
        series = xc.run_ecos_cli(r.ssp, r.system, folder)
        assert len(series.steps) == n + 1
        assert "after the simulation had terminated" in series.info["notes"][0]
    else:
        with pytest.raises(xc.ToolFailed, match="ecos exited with -15"):
            xc.run_ecos_cli(r.ssp, r.system, folder)


# ---------------------------------------------------------------- the table
def test_crosscheck_writes_the_table(package_fmus, tmp_path):
    rows = xc.crosscheck(["surface-probe", "force-case1a"], tmp_path,
                         stop={"surface-probe": 0.3, "force-case1a": 0.01})
    with open(tmp_path / "crosscheck.csv", newline="") as handle:
        table = list(csv.DictReader(handle))
    assert tuple(table[0]) == xc.COLUMNS
    assert [(t["scenario"], t["tool"]) for t in table] == [
        (s, tool) for s in ("surface-probe", "force-case1a")
        for tool in ("mcosim",) + xc.TOOLS]
    by = {(r["scenario"], r["tool"]): r for r in rows}
    fmpy = by["surface-probe", "fmpy"]
    assert fmpy["status"] == "ok" and fmpy["with_tool_conventions"] <= TOL
    assert fmpy["algorithm"].startswith("Jacobi")
    for tool in ("ecospy", "ecos-cli"):
        row = by["surface-probe", tool]
        assert row["status"] in ("ok", "not run")
        if row["status"] == "ok":
            assert row["with_tool_conventions"] <= TOL
    container = by["surface-probe", "fmucontainer"]
    assert container["status"] == "ok" and container["max_relative_difference"] == 0.0
    # The controller steps every 10 base steps, which SSP 1.0 cannot say: the scenario is
    # cross-checked as its single-rate variant, and agrees where the tools can run it.
    assert "single-rate variant: controller" in by["force-case1a", "mcosim"]["notes"]
    for tool in ("ecospy", "ecos-cli", "fmucontainer"):
        row = by["force-case1a", tool]
        assert row["status"] in (("ok", "not run") if tool != "fmucontainer" else ("ok",))
        if row["status"] == "ok":
            assert row["with_tool_conventions"] <= TOL
    assert by["force-case1a", "fmpy"]["status"] == "not run"  # f_d = 50 N unconnected
    assert "unconnected input controller.f_d" in by["force-case1a", "fmpy"]["notes"]
    table = xc.markdown_table(rows)
    assert "`surface-probe` | mcosim" in table and "`force-case1a` (single-rate) | fmpy" in table


def test_the_time_keeping_alone_moves_one_sample_of_surface_probe(runs):
    """Our Jacobi master stepping from t += h (as fmpy and ecos do) instead of n h: the only
    difference is the trajectory's acceleration and jerk at the end of the motion."""
    r = runs("surface-probe")
    clock = xc.run_ours(r.system, "jacobi", xc.AccumulatedTimeMaster)
    flips = xc.time_rounding_samples(r.jacobi, clock)
    assert sorted(flips) == [(1000, "trajectory.a_d[1]"), (1000, "trajectory.j_d[1]")]
    assert xc.compare(r.jacobi, clock, exclude=flips).relative <= TOL
    assert xc.accumulated_times(1e-3, 1000)[1000] == 1.0000000000000007
