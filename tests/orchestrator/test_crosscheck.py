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

from orchestrator.core.errors import ConfigurationError, SimulationError
from orchestrator.core.master import step_count
from orchestrator.interop import ecos_runner
from orchestrator.interop.compare import Series, best_shift, compare, time_rounding_samples
from orchestrator.interop.conventions import accumulated_times, run_ours
from orchestrator.interop.crosscheck import crosscheck, fmu_cause
from orchestrator.interop.ecos_runner import (
    ECOS_CSV_RESOLUTION,
    ecos_executable,
    import_ecospy,
    run_ecos_cli,
    run_ecospy,
)
from orchestrator.interop.external_env import (
    external_environment,
    merged_environment,
    shell_lines,
)
from orchestrator.interop.fmpy_runner import run_fmpy
from orchestrator.interop.limitations import limitations, shorten, single_rate
from orchestrator.interop.reasons import CODES, Reason
from orchestrator.interop.report import (
    BRIEFS,
    COLUMNS,
    DESCRIPTIONS,
    describe,
    markdown_table,
    notes,
)
from orchestrator.interop.tools import TOOLS, ToolFailed, ToolUnavailable
from orchestrator.io.ssp import PARAMETER_SET, write_ssp
from orchestrator.scenarios import get

TOL = 1e-9
STOPS = {"surface-probe": None, "flexlink-pc": 1.0, "ider-2rpr": 0.05}
PRINT_TOL = ECOS_CSV_RESOLUTION * (1 + 1e-6)


def _ecos_or_skip():
    try:
        import_ecospy()
        ecos_executable()
    except ToolUnavailable as error:
        pytest.skip(f"ecos cannot be used here: {error}")


class Runs:
    """One scenario exported and run, each run computed once on demand."""

    def __init__(self, name, folder):
        self.name = name
        self.system = get(name).system()
        if STOPS[name] is not None:
            shorten(self.system, STOPS[name])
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
                "jacobi": lambda: run_ours(s, "jacobi"),
                "seidel": lambda: run_ours(s, "gauss-seidel"),
                "fmpy_conventions": lambda: run_ours(s, "jacobi", "fmpy"),
                "ecos_conventions": lambda: run_ours(s, "jacobi", "ecos"),
                "time_conventions": lambda: run_ours(s, "jacobi", "time"),
                "fmpy": lambda: run_fmpy(self.ssp, s),
                "ecospy": lambda: run_ecospy(self.ssp, s),
                "ecos_cli": lambda: run_ecos_cli(self.ssp, s, self.folder),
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
def runs(built_fmus, tmp_path_factory):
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
    from orchestrator.interop import external_env

    real = sysconfig.get_config_var
    fake = {"Py_ENABLE_SHARED": 0, "INSTSONAME": "libpython3.11.a"}
    monkeypatch.setattr(external_env.sysconfig, "get_config_var",
                        lambda key: fake[key] if key in fake else real(key))
    with pytest.raises(ConfigurationError, match="--enable-shared"):
        external_environment()


# ---------------------------------------------------------------- fmpy
@pytest.mark.slow
@pytest.mark.interop
@pytest.mark.parametrize("name", ["surface-probe", "flexlink-pc"])
def test_fmpy_is_jacobi_with_zero_inputs_at_the_first_step(runs, name):
    r = runs(name)
    h = r.system.step
    fmpy = r.fmpy
    # The row fmpy labels t holds the values at t + h; it records no row at t = 0.
    assert fmpy.steps[0] == 1
    assert np.allclose(fmpy.info["labels"], (fmpy.steps - 1) * h, rtol=0, atol=1e-12)
    assert best_shift(r.fmpy_conventions, fmpy) == 0
    # Our Jacobi master with fmpy's conventions (inputs 0.0 at the first step, t += h).
    same = compare(r.fmpy_conventions, fmpy)
    assert same.rows == step_count(r.system.stop, h)
    assert same.relative <= TOL, same
    assert compare(r.seidel, fmpy).relative > 1e-3  # not Gauss-Seidel
    if name == "surface-probe":
        # Against our plain Jacobi run: the first step ran on zero inputs, so the surface
        # saw x = 0 and reported the penetration -1 m instead of -0.01 m (99 x the largest
        # |penetration| 0.01 m) ...
        plain = compare(r.jacobi, fmpy)
        assert plain.variable == "surface.penetration"
        assert plain.relative == pytest.approx(99.0, rel=1e-9)
        # ... after which the runs coincide, but for the trajectory's acceleration and jerk
        # at t = T = 1 s, where they jump to zero: our t = 1000 h is inside the motion,
        # fmpy's accumulated t = 0.999 + 0.001 = 1.0000000000000007 s is past it.
        later = Series(fmpy.steps[1:], fmpy.names, fmpy.data[1:])
        flips = time_rounding_samples(r.jacobi, later)
        assert sorted(flips) == [(1000, "trajectory.a_d[1]"), (1000, "trajectory.j_d[1]")]
        assert compare(r.jacobi, later, exclude=flips).relative <= TOL


@pytest.mark.slow
@pytest.mark.interop
def test_fmpy_cannot_start_ider_without_initial_propagation(runs):
    r = runs("ider-2rpr")
    with pytest.raises(ToolFailed, match="discard"):
        r.fmpy
    # Explained: our Jacobi master with fmpy's zero first inputs fails the same way, the
    # inverse dynamics being handed a pose outside the workspace.
    with pytest.raises(SimulationError) as error:
        r.fmpy_conventions
    assert error.value.component == "id" and error.value.call == "fmi2DoStep"
    assert "outside the workspace" in str(error.value)
    assert len(r.jacobi.steps) == step_count(r.system.stop, r.system.step) + 1  # ours runs


# ---------------------------------------------------------------- ecos
@pytest.mark.slow
@pytest.mark.interop
@pytest.mark.parametrize("name", list(STOPS))
def test_ecospy_is_jacobi_with_refreshed_outputs(runs, name):
    _ecos_or_skip()
    r = runs(name)
    ecos = r.ecospy
    assert list(ecos.steps) == list(range(step_count(r.system.stop, r.system.step) + 1))
    assert best_shift(r.ecos_conventions, ecos) == 0
    same = compare(r.ecos_conventions, ecos)  # outputs refreshed after the exchange, t += h
    assert same.relative <= TOL, same
    # The coupling is our Jacobi: every output that does not feed through agrees with our
    # Jacobi run with ecos's time keeping (t += h) and no emulation of its call order
    # (ecos sets the inputs and reads the outputs again before each step; since issue 16
    # a get changes no state of our FMUs, the PO/PC two-port's included). Only the
    # refreshed feedthrough outputs differ from our plain run.
    states = r.state_outputs()
    physics = compare(r.time_conventions, ecos, names=states)
    assert physics.relative <= TOL, physics
    # (The trajectory's acceleration and jerk at t = T are the one-sample exception of the
    # time keeping against our n h, as for fmpy.)
    flips = [(k, v) for k, v in time_rounding_samples(r.jacobi, ecos) if v in states]
    plain = compare(r.jacobi, ecos, names=states, exclude=flips)
    assert plain.relative <= TOL, plain
    assert compare(r.seidel, ecos, exclude=flips).relative > 1e-4  # not Gauss-Seidel
    if name == "surface-probe":
        assert sorted(flips) == [(1000, "trajectory.a_d[1]"), (1000, "trajectory.j_d[1]")]
        # The surface has no state: its refreshed outputs at t_n are those our Jacobi run
        # records one step later (computed there from the same inputs).
        surface = [n for n in ecos.names if n.startswith("surface.")]
        shifted = compare(r.jacobi, ecos.shifted(1), names=surface)
        assert shifted.relative <= TOL, shifted
        assert compare(r.jacobi, ecos, names=surface).relative > 0.5


@pytest.mark.slow
@pytest.mark.interop
@pytest.mark.parametrize("name", list(STOPS))
def test_ecos_command_line_agrees_within_its_print_resolution(runs, name):
    _ecos_or_skip()
    r = runs(name)
    cli = r.ecos_cli
    n = step_count(r.system.stop, r.system.step)
    assert list(cli.steps) == list(range(n + 1))  # including the last point (see run_ecos_cli)
    same = compare(r.ecos_conventions, cli, atol=PRINT_TOL)
    assert same.relative == 0.0 and same.absolute <= PRINT_TOL, same
    api = compare(r.ecospy, cli, atol=PRINT_TOL)
    assert api.relative == 0.0, api


@pytest.mark.interop
def test_ecos_applies_the_one_named_parameter_set_and_a_wrong_name_is_caught(runs):
    """ecos applies one named ParameterSet; our SSD gives every component's set that name.
    Selecting another name leaves the bindings unapplied, which the run reports."""
    _ecos_or_skip()
    r = runs("surface-probe")
    with zipfile.ZipFile(r.ssp) as archive:
        ssd = archive.read("SystemStructure.ssd").decode()
    assert ssd.count(f'name="{PARAMETER_SET}"') == len(r.system.components)
    with pytest.raises(ToolFailed, match="did not apply the parameter set: trajectory"):
        run_ecospy(r.ssp, r.system, parameter_set="surface")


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
    monkeypatch.setattr(ecos_runner, "ecos_executable", lambda: fake)
    with pytest.raises(ToolFailed, match="exited 0 but its log reports a failure"):
        run_ecos_cli(r.ssp, r.system, tmp_path)


@pytest.mark.parametrize("signal, accepted", [("ABRT", True), ("SEGV", True), ("TERM", False)])
def test_ecos_dying_in_its_teardown_after_complete_results_is_accepted(
        runs, tmp_path, monkeypatch, signal, accepted):
    """ecos can crash when pythonfmu finalizes Python at unload (SIGSEGV, or glibc's
    "corrupted double-linked list" SIGABRT), after it wrote complete results: accepted with
    a reason. Any other signal is a failure."""
    r = runs("surface-probe")
    n = step_count(r.system.stop, r.system.step)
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
    monkeypatch.setattr(ecos_runner, "ecos_executable", lambda: fake)
    folder = tmp_path / "run"
    folder.mkdir()
    if accepted:
        series = run_ecos_cli(r.ssp, r.system, folder)
        assert len(series.steps) == n + 1
        assert series.info["reasons"] == [Reason("ecos-teardown-crash",
                                                 {"signal": f"SIG{signal}"})]
        assert "after the simulation had terminated" in describe(series.info["reasons"][0])
    else:
        with pytest.raises(ToolFailed, match="ecos exited with -15"):
            run_ecos_cli(r.ssp, r.system, folder)


# ---------------------------------------------------------------- the table
@pytest.mark.slow
@pytest.mark.interop
def test_crosscheck_writes_the_table(built_fmus, tmp_path):
    rows = crosscheck(["surface-probe", "force-case1a"], tmp_path,
                      stop={"surface-probe": 0.3, "force-case1a": 0.01})
    with open(tmp_path / "crosscheck.csv", newline="") as handle:
        table = list(csv.DictReader(handle))
    assert tuple(table[0]) == COLUMNS
    assert [(t["scenario"], t["tool"]) for t in table] == [
        (s, tool) for s in ("surface-probe", "force-case1a")
        for tool in ("mcosim",) + TOOLS]
    by = {(r["scenario"], r["tool"]): r for r in rows}
    fmpy = by["surface-probe", "fmpy"]
    assert fmpy["status"] == "ok" and fmpy["with_tool_conventions"] <= TOL
    assert fmpy["state_outputs"] <= TOL  # the physics, against our run of fmpy's algorithm
    assert fmpy["algorithm"].startswith("Jacobi")
    for tool in ("ecospy", "ecos-cli"):
        row = by["surface-probe", tool]
        assert row["status"] in ("ok", "not run")
        if row["status"] == "ok":
            assert row["with_tool_conventions"] <= TOL and row["state_outputs"] <= TOL
    container = by["surface-probe", "fmucontainer"]
    assert container["status"] == "ok" and container["max_relative_difference"] == 0.0
    assert container["state_outputs"] == 0.0
    # The controller steps every 10 base steps, which SSP 1.0 cannot say: the scenario is
    # cross-checked as its single-rate variant (every row says so), and agrees where the
    # tools can run it.
    multi_rate = Reason("multi-rate", {"multiples": {"controller": 10}, "step": 2e-4})
    assert all(by["force-case1a", tool]["reasons"][0] == multi_rate
               for tool in ("mcosim",) + TOOLS)
    assert "single-rate variant: controller" in notes(by["force-case1a", "mcosim"])
    for tool in ("ecospy", "ecos-cli", "fmucontainer"):
        row = by["force-case1a", tool]
        assert row["status"] in (("ok", "not run") if tool != "fmucontainer" else ("ok",))
        if row["status"] == "ok":
            assert row["with_tool_conventions"] <= TOL
    fmpy = by["force-case1a", "fmpy"]
    assert fmpy["status"] == "not run"  # f_d = 50 N unconnected
    assert fmpy["reasons"] == [multi_rate, Reason("fmpy-unconnected-input",
                                                  {"input": "controller.f_d", "value": 50.0})]
    written = {(t["scenario"], t["tool"]): t for t in table}["force-case1a", "fmpy"]
    assert written["reasons"] == "multi-rate;fmpy-unconnected-input"
    assert written["notes"] == ("not run: unconnected input controller.f_d = 50.0: fmpy's "
                                "simulate_ssp sets every input connector without a connection "
                                "to 0.0 at every step")
    assert [t["reasons"].split(";")[-1] for t in table if t["tool"] == "mcosim"] == [
        "", "multi-rate"]
    text = markdown_table(rows)
    assert "`surface-probe` | mcosim" in text
    assert ("| `force-case1a` (single-rate) | fmpy | Jacobi, inputs 0.0 at the first step | "
            "not run: unconnected input controller.f_d = 50.0 (fmpy zeroes it) | | | |\n") in text


def test_the_time_keeping_alone_moves_one_sample_of_surface_probe(runs):
    """Our Jacobi master stepping from t += h (as fmpy and ecos do) instead of n h: the only
    difference is the trajectory's acceleration and jerk at the end of the motion."""
    r = runs("surface-probe")
    clock = run_ours(r.system, "jacobi", "time")
    flips = time_rounding_samples(r.jacobi, clock)
    assert sorted(flips) == [(1000, "trajectory.a_d[1]"), (1000, "trajectory.j_d[1]")]
    assert compare(r.jacobi, clock, exclude=flips).relative <= TOL
    assert accumulated_times(1e-3, 1000)[1000] == 1.0000000000000007


# ---------------------------------------------------------------- the reasons
def test_limitations_are_reasons_with_codes(built_fmus):
    system = get("flexlink-nopc").system().resolve()
    assert limitations(system, "fmpy") == [Reason(
        "fmpy-string-parameter", {"parameter": "twoport.pc", "value": "off", "start": "on"})]
    assert limitations(system, "ecospy") == limitations(system, "fmucontainer") == []
    system = get("force-case1b").system()
    assert single_rate(system) == Reason("multi-rate", {"multiples": {"controller": 10},
                                                        "step": 2e-4})
    assert single_rate(system) is None  # single-rate now
    assert [r.code for r in limitations(system.resolve(), "fmpy")] == [
        "fmpy-string-parameter", "fmpy-unconnected-input"]


def _not_compared(scenario, tool, status, *reasons):
    return {"scenario": scenario, "tool": tool, "status": status, "reasons": list(reasons)}


def test_the_table_cells_are_written_from_the_reasons():
    """The published cells of rows not run or failed (docs/interop.md), written from codes and
    details alone."""
    variant = Reason("multi-rate", {"multiples": {"controller": 10}, "step": 2e-4})
    rows = [
        _not_compared("force-case1b", "fmpy", "not run", variant,
                      Reason("fmpy-string-parameter", {"parameter": "controller.payload_mode",
                                                       "value": "uncompensated",
                                                       "start": "compensated"}),
                      Reason("fmpy-unconnected-input", {"input": "controller.f_d",
                                                        "value": 50.0})),
        _not_compared("ider-2rpr", "fmpy", "failed, explained",
                      Reason("tool-failed", {"message": "fmpy's simulate_ssp failed",
                                             "call": "fmi2DoStep", "status": "discard"}),
                      Reason("explained-failure", {
                          "failure": "component 'id' failed in fmi2DoStep at t = 0.0001 s",
                          "log": "[error] id: fmi2DoStep at t = 0.0001 s: WorkspaceError: "
                                 "pose x = [0.8] is outside (inputs and parameters set: a = 1)",
                          "cause": "WorkspaceError: pose x = [0.8] is outside"})),
        _not_compared("surface-probe", "ecospy", "not run",
                      Reason("tool-unavailable", {"message": "ecospy is not installed"})),
    ]
    assert markdown_table(rows).splitlines()[2:] == [
        "| `force-case1b` (single-rate) | fmpy | Jacobi, inputs 0.0 at the first step | not "
        "run: String parameter controller.payload_mode = 'uncompensated' (start "
        "'compensated') (fmpy cannot set strings); unconnected input controller.f_d = 50.0 "
        "(fmpy zeroes it) | | | |",
        "| `ider-2rpr` | fmpy | Jacobi, inputs 0.0 at the first step | fails (fmi2DoStep "
        "discard); so does our Jacobi with its conventions: WorkspaceError: pose x = [0.8] is "
        "outside | | | |",
        "| `surface-probe` | ecospy | Jacobi, recorded outputs refreshed | not run: ecospy is "
        "not installed | | | |"]
    # the notes say every reason in full; a row not compared leaves its scenario's out
    assert notes(rows[0]).startswith("not run: String parameter controller.payload_mode = "
                                     "'uncompensated' (start 'compensated'): fmpy's ")
    assert "single-rate" not in notes(rows[0])
    assert notes(rows[1]) == (
        "fmpy's simulate_ssp failed; explained: our Jacobi master with the tool's conventions "
        "fails the same way: component 'id' failed in fmi2DoStep at t = 0.0001 s FMU log: "
        + rows[1]["reasons"][1].detail["log"])
    # a compared row says its step and stop, its scenario's reasons, then its own
    ours = {"scenario": "force-case2", "tool": "mcosim", "status": "ok", "step": 2e-4,
            "stop": 0.4, "reasons": [variant, Reason("ours-failed", {
                "time": 0.4002, "failure": "component 'arm' failed in fmi2DoStep",
                "compared_until": 0.4})]}
    assert notes(ours) == (
        "step 0.0002 s, stop 0.4 s; single-rate variant: controller (every 10 steps in the "
        "scenario) stepped at the base step 0.0002 s, as SSP 1.0 can express; ours fails at "
        "t = 0.4002 s (component 'arm' failed in fmi2DoStep); every tool compared up to "
        "t = 0.4 s; how far the two algorithms of ours differ")
    # a row whose physics differs is compared, and says so in its cells and notes
    differs = {"scenario": "flexlink-pc", "tool": "ecospy", "status": "differs",
               "step": 1e-3, "stop": 1.0, "max_relative_difference": 1.91,
               "worst_variable": "plant.theta_dot", "state_outputs": 1.91,
               "with_tool_conventions": 0.0, "vs_gauss_seidel": 0.5, "reasons": [
                   Reason("state-outputs-differ", {"variable": "plant.theta_dot",
                                                   "relative": 1.91})]}
    assert markdown_table([differs]).splitlines()[2] == (
        "| `flexlink-pc` | ecospy | Jacobi, recorded outputs refreshed | 1.91 "
        "(plant.theta_dot) | 1.91 (DIFFERS) | 0 | 0.5 |")
    assert notes(differs) == ("step 0.001 s, stop 1 s; the physics differs: state output "
                              "plant.theta_dot differs by 1.91 relative from our master's "
                              "run of the tool's algorithm")
    # the cause is what the FMU logged, without its frame and context
    assert fmu_cause(rows[1]["reasons"][1].detail["log"]) == rows[1]["reasons"][1].detail["cause"]


def test_every_code_is_described_and_no_other():
    assert set(DESCRIPTIONS) == set(CODES) and set(BRIEFS) <= set(CODES)
    with pytest.raises(ValueError, match="unknown reason code 'multirate'"):
        Reason("multirate")


# ---------------------------------------------------------------- native builds
@pytest.mark.slow
def test_the_crosscheck_covers_the_native_builds(built_fmus, tmp_path):
    """Every tool runs the SSP of the native builds, and its state outputs are our run of
    its algorithm's (issue 17, item 4)."""
    rows = crosscheck(["surface-probe", "flexlink-pc"], tmp_path, build="native",
                      stop={"surface-probe": 0.3, "flexlink-pc": 0.5})
    for row in rows:
        assert row["status"] in ("ok", "not run"), (row["scenario"], row["tool"], row)
        if row["status"] == "ok" and row["tool"] != "mcosim":
            assert row["state_outputs"] <= TOL, (row["scenario"], row["tool"])
    ran = {(r["scenario"], r["tool"]) for r in rows if r["status"] == "ok"}
    assert {("surface-probe", "fmpy"), ("flexlink-pc", "fmpy"),
            ("flexlink-pc", "fmucontainer")} <= ran


@pytest.mark.slow
def test_the_ecos_command_line_runs_the_native_ssp_with_no_environment_for_the_fmus(
        built_fmus, tmp_path):
    """No LD_PRELOAD, no PYTHONPATH: only ecos's own library folder (its libtbb) on
    LD_LIBRARY_PATH, which ecos needs whatever FMUs it runs. The same results as with the
    environment the cross-check gives it."""
    from orchestrator.scenarios.parameters import scenario_system

    _ecos_or_skip()
    system = scenario_system(get("flexlink-pc"), {}, build="native")
    shorten(system, 0.5)
    ssp = write_ssp(system, tmp_path / "flexlink-native.ssp")
    library = external_environment().get("LD_LIBRARY_PATH")
    bare = {"LD_LIBRARY_PATH": library} if library else {}
    results = {}
    for label, env in (("bare", bare), ("merged", None)):
        folder = tmp_path / label
        folder.mkdir()
        results[label] = run_ecos_cli(ssp, system, folder, environment=env)
    assert len(results["bare"].steps) == step_count(system.stop, system.step) + 1
    assert np.array_equal(results["bare"].data, results["merged"].data)
