"""``--build native|python``: which build of our FMU types a run, a swap, a sweep, an SSP
export and the FMU container use, and the note that says so."""
from __future__ import annotations

import json
import zipfile

import fmpy
import numpy as np
import pytest

from orchestrator.build import BUILDS, NativeFmus, native_build
from orchestrator.build.host_loader import compiler
from orchestrator.build.native_build import GENERATION_TOOL
from orchestrator.cli import main
from orchestrator.core.errors import SimulationError
from orchestrator.core.master import Master
from orchestrator.core.recorder import read_csv
from orchestrator.interop.limitations import shorten
from orchestrator.io.container import build_container, run_container
from orchestrator.scenarios import SCENARIOS, get
from orchestrator.scenarios.parameters import scenario_system

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")
#: What the native and pythonfmu builds of the surface agree to (test_native_build.py).
RTOL = 1e-12


def generation_tool(path) -> str:
    return fmpy.read_model_description(str(path)).generationTool


def test_the_default_is_the_pythonfmu_build():
    assert BUILDS[0] == "python"
    system = scenario_system(get("surface-probe"), {})
    assert not isinstance(system.resolver, NativeFmus) and system.notes == []


def test_run_with_the_native_build_gives_the_python_runs_numbers(built_fmus, tmp_path):
    for build in BUILDS:
        assert main(["run", "surface-probe", "--build", build, "--stop", "0.5", "--quiet",
                     "--out", str(tmp_path / build)]) == 0
    python, native = (read_csv(tmp_path / b / "results.csv") for b in BUILDS)
    assert python.names == native.names
    assert np.allclose(native.data, python.data, rtol=RTOL, atol=1e-15)
    assert np.abs(native["surface.f[1]"]).max() > 100.0  # the probe does touch the surface
    notes = json.loads((tmp_path / "native" / "summary.json").read_text())["notes"]
    assert notes == ["native build: CompliantSurface, LineTrajectory"]
    assert "notes" not in json.loads((tmp_path / "python" / "summary.json").read_text())


def test_the_native_build_resolves_native_files_and_a_swap_by_type_name_too(built_fmus):
    system = scenario_system(get("surface-probe"), {}, build="native")
    assert {generation_tool(i.path) for i in system.interfaces.values()} == {GENERATION_TOOL}
    swapped = scenario_system(get("surface-probe"), {}, build="native",
                              replace=lambda s: s.replace("surface", "CompliantSurface"))
    assert generation_tool(swapped.interfaces["surface"].path) == GENERATION_TOOL


def test_a_type_without_a_native_model_runs_its_pythonfmu_build_and_the_note_says_so(
        built_fmus, monkeypatch):
    monkeypatch.delitem(native_build.NATIVE, "LineTrajectory")
    system = scenario_system(get("surface-probe"), {}, build="native")
    assert generation_tool(system.interfaces["surface"].path) == GENERATION_TOOL
    assert generation_tool(system.interfaces["trajectory"].path) != GENERATION_TOOL
    assert system.notes == ["native build: CompliantSurface; pythonfmu build (no native "
                            "model): LineTrajectory"]


def test_native_as_fmi3_gives_the_pythonfmu3_runs_numbers(built_fmus, tmp_path):
    for build in BUILDS:
        assert main(["run", "surface-probe", "--build", build, "--fmi-version", "3", "--stop",
                     "0.5", "--quiet", "--out", str(tmp_path / build)]) == 0
    python, native = (read_csv(tmp_path / b / "results.csv") for b in BUILDS)
    assert np.allclose(native.data, python.data, rtol=RTOL, atol=1e-15)
    summary = json.loads((tmp_path / "native" / "summary.json").read_text())
    assert summary["fmi_versions"] == {"trajectory": "3.0", "surface": "3.0"}
    assert summary["notes"] == ["native build: CompliantSurface, LineTrajectory"]


def test_an_ssp_export_carries_the_native_fmus(built_fmus, tmp_path):
    target = tmp_path / "probe.ssp"
    assert main(["export-ssp", "surface-probe", str(target), "--build", "native"]) == 0
    with zipfile.ZipFile(target) as archive:
        fmus = [n for n in archive.namelist() if n.endswith(".fmu")]
        tools = {}
        for name in fmus:
            archive.extract(name, tmp_path)
            tools[name] = generation_tool(tmp_path / name)
    assert set(tools.values()) == {GENERATION_TOOL} and len(tools) == 2, tools
    assert main(["run-ssp", str(target), "--stop", "0.2", "--quiet",
                 "--out", str(tmp_path / "run")]) == 0


@pytest.mark.slow
def test_a_sweep_with_the_native_build_gives_the_python_sweeps_rows(built_fmus, tmp_path):
    for build in BUILDS:
        assert main(["sweep", "surface-probe", "--grid", "stiffness=5e4,1e5", "--stop",
                     "0.5", "--workers", "2", "--build", build, "--quiet",
                     "--out", str(tmp_path / build)]) == 0
    for index in ("0", "1"):
        python, native = (read_csv(tmp_path / b / "runs" / index / "results.csv")
                          for b in BUILDS)
        assert np.allclose(native.data, python.data, rtol=RTOL, atol=1e-15)
        summary = json.loads((tmp_path / "native" / "runs" / index / "summary.json")
                             .read_text())
        assert summary["notes"] == ["native build: CompliantSurface, LineTrajectory"]


@pytest.mark.slow
def test_the_fmu_container_of_native_fmus_runs_as_our_jacobi_master(built_fmus, tmp_path):
    system = scenario_system(get("surface-probe"), {}, build="native")
    system.stop, system.algorithm = 0.5, "jacobi"
    ours = Master(system).run()
    container = run_container(build_container(system, tmp_path), system)
    assert np.array_equal(container.time, ours.time)
    for variable in container.names:
        assert np.array_equal(container[variable], ours[variable]), variable


#: Base steps of each scenario compared (the open-loop ider plants and the PC-held flexible
#: link amplify last-bit differences over a whole run: docs/fmu-design.md, "Native builds").
EQUAL_STEPS = 200
FAST_SCENARIOS = ("surface-probe", "flexlink-pc")


def agree(python, native) -> list:
    """The columns where the runs differ by more than the issue's bound at some row:
    1e-9 relative, or 1e-12 absolute near zero; with the first such row."""
    bad = []
    assert python.names == native.names and np.array_equal(python.time, native.time)
    for column in python.names:
        x, y = np.asarray(python[column], float), np.asarray(native[column], float)
        within = (np.abs(x - y) <= 1e-9 * np.abs(x)) | (np.abs(x - y) <= 1e-12) | \
            (np.isnan(x) & np.isnan(y))
        if not within.all():
            bad.append((column, int(np.argmin(within))))
    return bad


#: The scenarios also compared as FMI 3.0 (the same C but for the FMI layer): one a family.
FMI3_SCENARIOS = ("surface-probe", "flexlink-pc", "force-case1a", "ider-2rpr")


@pytest.mark.parametrize("name, version", [
    (n, v) if n in FAST_SCENARIOS and v == 2 else pytest.param(n, v, marks=pytest.mark.slow)
    for n in sorted(SCENARIOS) for v in (2, 3) if v == 2 or n in FMI3_SCENARIOS])
def test_every_scenario_gives_the_same_numbers_with_either_build(built_fmus, name, version):
    runs = {}
    for build in BUILDS:
        system = scenario_system(get(name), {}, build=build, fmi_version=version)
        shorten(system, min(system.stop, EQUAL_STEPS * system.step))
        try:
            runs[build] = Master(system).run()
        except SimulationError as error:  # flexlink-nopc and the cubic ider fail by design
            runs[build] = error.results
    assert agree(runs["python"], runs["native"]) == []
