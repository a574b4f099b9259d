"""``--build native|python``: which build of our FMU types a run, a swap, a sweep, an SSP
export and the FMU container use, and the note that says so."""
from __future__ import annotations

import json
import zipfile

import fmpy
import numpy as np
import pytest

from orchestrator.build import BUILDS, NativeFmus
from orchestrator.build.host_loader import compiler
from orchestrator.build.native_build import GENERATION_TOOL
from orchestrator.cli import main
from orchestrator.core.master import Master
from orchestrator.core.recorder import read_csv
from orchestrator.io.container import build_container, run_container
from orchestrator.scenarios import get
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
    assert notes == ["native build: CompliantSurface; pythonfmu build (no native model "
                     "yet): LineTrajectory"]
    assert "notes" not in json.loads((tmp_path / "python" / "summary.json").read_text())


def test_the_native_build_resolves_native_files_and_a_swap_by_type_name_too(built_fmus):
    system = scenario_system(get("surface-probe"), {}, build="native")
    assert generation_tool(system.interfaces["surface"].path) == GENERATION_TOOL
    assert generation_tool(system.interfaces["trajectory"].path) != GENERATION_TOOL
    swapped = scenario_system(get("surface-probe"), {}, build="native",
                              replace=lambda s: s.replace("surface", "CompliantSurface"))
    assert generation_tool(swapped.interfaces["surface"].path) == GENERATION_TOOL


def test_native_as_fmi3_gives_the_pythonfmu3_runs_numbers(built_fmus, tmp_path):
    for build in BUILDS:
        assert main(["run", "surface-probe", "--build", build, "--fmi-version", "3", "--stop",
                     "0.5", "--quiet", "--out", str(tmp_path / build)]) == 0
    python, native = (read_csv(tmp_path / b / "results.csv") for b in BUILDS)
    assert np.allclose(native.data, python.data, rtol=RTOL, atol=1e-15)
    summary = json.loads((tmp_path / "native" / "summary.json").read_text())
    assert summary["fmi_versions"] == {"trajectory": "3.0", "surface": "3.0"}
    assert summary["notes"][0].startswith("native build: CompliantSurface;")


def test_an_ssp_export_carries_the_native_fmus(built_fmus, tmp_path):
    target = tmp_path / "probe.ssp"
    assert main(["export-ssp", "surface-probe", str(target), "--build", "native"]) == 0
    with zipfile.ZipFile(target) as archive:
        fmus = [n for n in archive.namelist() if n.endswith(".fmu")]
        tools = {}
        for name in fmus:
            archive.extract(name, tmp_path)
            tools[name] = generation_tool(tmp_path / name)
    assert list(tools.values()).count(GENERATION_TOOL) == 1, tools  # the surface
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
        assert summary["notes"][0].startswith("native build: CompliantSurface;")


@pytest.mark.slow
def test_the_fmu_container_of_native_fmus_runs_as_our_jacobi_master(built_fmus, tmp_path):
    system = scenario_system(get("surface-probe"), {}, build="native")
    system.stop, system.algorithm = 0.5, "jacobi"
    ours = Master(system).run()
    container = run_container(build_container(system, tmp_path), system)
    assert np.array_equal(container.time, ours.time)
    for variable in container.names:
        assert np.array_equal(container[variable], ours[variable]), variable
