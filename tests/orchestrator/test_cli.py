"""The mcosim command line end to end (in-process: ``orchestrator.cli.main``)."""
import json

import numpy as np
import pytest

from orchestrator.build import package_fmus
from orchestrator.cli import main
from orchestrator.core.recorder import read_csv
from orchestrator.core.system import System
from orchestrator.io.ssp import write_ssp


@pytest.mark.slow
def test_validate_reports_no_problem_on_any_fmu(built_fmus, capsys):
    assert main(["validate"]) == 0
    out = capsys.readouterr().out
    assert "0 problems" in out and "PROBLEM" not in out


def test_build_skips_current_fmus(built_fmus, capsys):
    assert main(["build"]) == 0
    assert capsys.readouterr().out.count("current") == len(built_fmus)


def test_list_and_show_document_the_scenario(built_fmus, capsys):
    assert main(["list"]) == 0
    assert "surface-probe" in capsys.readouterr().out
    assert main(["show", "surface-probe"]) == 0
    out = capsys.readouterr().out
    assert "k = 100000.0 N/m" in out
    assert "stiffness = 100000.0 N/m  -> surface.k" in out
    assert "trajectory.x_d[1] -> surface.x[1]" in out


def test_run_writes_results_summary_and_plot(built_fmus, tmp_path):
    out = tmp_path / "run"
    assert main(["run", "surface-probe", "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    results = read_csv(out / "results.csv")
    assert (out / "surface_probe.png").stat().st_size > 10_000
    assert summary["status"] == "completed" and summary["steps"] == 1200
    assert summary["wall_time_s"] > 0 and summary["realtime_factor"] > 0
    figures = summary["figures"]
    assert figures["max_force_law_error_N"] == 0.0
    assert figures["max_abs_force_outside_contact_N"] == 0.0
    assert figures["max_penetration_m"] == pytest.approx(0.01, rel=1e-12)
    assert results.names[0] == "trajectory.x_d[1]" and len(results.time) == 1201
    # the elastic surface gives back what it took, up to the sampling of the force
    assert abs(figures["final_virtual_energy_J"]) < 0.01 * figures["peak_stored_energy_J"]


def test_version(capsys):
    from importlib import metadata

    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out == f"mcosim {metadata.version('manipulator-cosim')}\n"


def test_the_wrote_line_gives_full_paths(built_fmus, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["run", "surface-probe", "--stop", "0.01", "--out", "here"]) == 0
    wrote = next(line for line in capsys.readouterr().out.splitlines()
                 if line.startswith("wrote "))
    assert wrote == (f"wrote {tmp_path / 'here' / 'results.csv'}, "
                     f"{tmp_path / 'here' / 'summary.json'}, "
                     f"{tmp_path / 'here' / 'surface_probe.png'}")


def test_set_step_stop_and_algorithm(built_fmus, tmp_path):
    out = tmp_path / "run"
    assert main(["run", "surface-probe", "--out", str(out), "--quiet", "--set",
                 "stiffness=2e5", "--set", "damping=10", "--step", "0.002",
                 "--stop", "1.0", "--algorithm", "jacobi"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steps"] == 500 and summary["algorithm"] == "jacobi"
    assert summary["figures"]["stiffness_N_per_m"] == 2e5
    assert summary["figures"]["damping_N_s_per_m"] == 10.0


def test_bad_set_and_bad_stop_exit_2_with_the_valid_names(built_fmus, capsys):
    assert main(["run", "surface-probe", "--set", "stiff=1", "--quiet"]) == 2
    assert "valid system parameters: damping, stiffness, surface_x" in capsys.readouterr().err
    assert main(["run", "surface-probe", "--set", "surface.k=1", "--quiet"]) == 2
    assert "surface.k is set by the system parameter 'stiffness'" in capsys.readouterr().err
    assert main(["run", "surface-probe", "--stop", "1.0005", "--quiet"]) == 2
    assert "not a multiple of the step" in capsys.readouterr().err
    assert main(["run", "no-such-scenario"]) == 2
    assert "valid scenarios: flexlink-direct, flexlink-hubpd, flexlink-nopc" in capsys.readouterr().err


@pytest.mark.slow
def test_export_then_run_ssp_gives_the_same_results(built_fmus, tmp_path):
    direct, from_ssp = tmp_path / "direct", tmp_path / "ssp"
    assert main(["run", "surface-probe", "--out", str(direct), "--quiet"]) == 0
    assert main(["export-ssp", "surface-probe", str(tmp_path / "s.ssp")]) == 0
    assert main(["run-ssp", str(tmp_path / "s.ssp"), "--out", str(from_ssp), "--quiet"]) == 0
    assert (direct / "results.csv").read_bytes() == (from_ssp / "results.csv").read_bytes()
    assert json.loads((from_ssp / "summary.json").read_text())["figures"]["max_force_N"] == \
        pytest.approx(1000.0, rel=1e-12)


def test_failing_component_gives_partial_results_and_nonzero_exit(built_fmus, probe_fmu,
                                                                  tmp_path, capsys):
    system = System("failing", step=0.01, stop=1.0, resolver=package_fmus)
    system.add("source", "LineTrajectory", {"length": 0.5})
    system.add("probe", str(probe_fmu), {"fail_at": 0.3})
    system.connect("source.x_d[1]", "probe.u")
    path = write_ssp(system, tmp_path / "failing.ssp")
    out = tmp_path / "out"
    assert main(["run-ssp", str(path), "--out", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "component 'probe' failed in fmi2DoStep at t = 0.3 s" in err
    assert "injected failure" in err
    results = read_csv(out / "results.csv")
    assert len(results.time) == 31 and results.time[-1] == pytest.approx(0.3)
    assert np.all(np.diff(results["probe.steps"]) == 1)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed" and summary["failed_component"] == "probe"


def test_a_build_failure_is_reported_without_a_traceback(monkeypatch, tmp_path, capsys):
    from orchestrator.build import fmu_build
    from orchestrator.core.errors import BuildError

    def broken(script, out, fmi_version=2):
        raise BuildError(f"building an FMU from {script.name} failed: (injected)")

    monkeypatch.setattr(fmu_build, "build_script", broken)
    assert main(["build", "--force", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("mcosim: build failed: building an FMU from ")
    assert "Traceback" not in err
