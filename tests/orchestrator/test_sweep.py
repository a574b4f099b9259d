"""Parameter sweeps on Dask (orchestrator.runs.sweep): rows, determinism, failures, validation."""
import csv

import numpy as np
import pytest

from orchestrator.cli.parser import parser
from orchestrator.core.errors import ConfigurationError
from orchestrator.core.master import Master
from orchestrator.core.recorder import read_csv
from orchestrator.runs.sweep import (
    build_system,
    flatten,
    parse_grid,
    sweep,
)
from orchestrator.scenarios import get

pytestmark = pytest.mark.slow

STOP = 1.0


def _command(argv):
    args = parser().parse_args(["sweep", *argv])
    return args.func(args)


def _table(out):
    with (out / "sweep.csv").open(newline="") as handle:
        return list(csv.DictReader(handle))


def test_sweep_rows_match_direct_runs_bit_for_bit(built_fmus, tmp_path, capsys):
    out = tmp_path / "sweep"
    assert _command(["surface-probe", "--grid", "stiffness=5e4,1e5", "--grid",
                     "surface_x=1.0,1.005", "--stop", str(STOP), "--workers", "2",
                     "--out", str(out), "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "4 runs, 0 failed" in printed and str(out / "sweep.csv") in printed
    rows = _table(out)
    assert list(rows[0])[:7] == ["index", "stiffness", "surface_x", "status", "error",
                                 "wall_time_s", "realtime_factor"]
    assert [(r["index"], float(r["stiffness"]), float(r["surface_x"])) for r in rows] == [
        ("0", 5e4, 1.0), ("1", 5e4, 1.005), ("2", 1e5, 1.0), ("3", 1e5, 1.005)]
    scenario = get("surface-probe")
    for row in rows:
        assert row["status"] == "ok" and row["error"] == ""
        assert float(row["wall_time_s"]) > 0 and float(row["realtime_factor"]) > 0
        folder = out / "runs" / row["index"]
        assert sorted(p.name for p in folder.iterdir()) == ["results.csv", "summary.json"]
        system = scenario.system()
        system.stop = STOP
        system.resolve()
        system.set("stiffness", float(row["stiffness"]))
        system.set("surface_x", float(row["surface_x"]))
        direct = Master(system).run()
        assert float(row["max_force_N"]) == scenario.summarize(system, direct)["max_force_N"]
        np.testing.assert_array_equal(read_csv(folder / "results.csv").data, direct.data)
    # the force follows k * penetration: 5e4 N/m * 5 mm
    assert float(rows[1]["max_force_N"]) == pytest.approx(250.0, rel=1e-9)


@pytest.fixture
def scheduler():
    from orchestrator.runs.sweep import local_cluster
    with local_cluster(2) as cluster:
        yield cluster.scheduler_address


def test_failed_run_is_recorded_and_the_sweep_goes_on(built_fmus, tmp_path, scheduler,
                                                      capsys):
    out = tmp_path / "sweep"
    assert _command(["flexlink-nopc", "--grid", "Kd=8,0.8", "--stop", "1.5", "--scheduler",
                     scheduler, "--out", str(out), "--quiet"]) == 1
    printed = capsys.readouterr().out
    assert "2 runs, 1 failed" in printed and "the link state diverged" in printed
    failed, ok = _table(out)
    assert failed["status"] == "failed" and failed["Kd"] == "8"
    assert "component 'plant' failed in fmi2DoStep at t = 1.099 s" in failed["error"]
    assert failed["realtime_factor"] == ""
    assert float(failed["recorded_until_s"]) == pytest.approx(1.099)  # figures until then
    assert ok["status"] == "ok" and ok["error"] == "" and ok["Kd"] == "0.8"
    assert float(ok["recorded_until_s"]) == pytest.approx(1.5)
    assert (out / "runs" / "0" / "summary.json").is_file()


@pytest.mark.parametrize("scenario, grid, message", [
    ("surface-probe", {"stifness": [1.0]},
     "unknown grid parameter 'stifness'; valid grid parameters: damping, stiffness, "
     "surface_x; or COMPONENT.PARAMETER (see 'mcosim show surface-probe')"),
    ("surface-probe", {"stiffness": []}, "grid parameter 'stiffness' has no values"),
    ("surface-probe", {"stiffness": [1e5, "stiff"]},
     "grid parameter 'stiffness' is numeric; 'stiff' is not a number"),
    ("surface-probe", {"surface.kk": [1.0]}, "grid parameter 'surface.kk': unknown parameter"),
    ("surface-probe", {"surface.k": [1.0]},
     "grid parameter 'surface.k': surface.k is set by the system parameter 'stiffness'"),
    ("surface-probe", {"trajectory.duration": ["long"]},
     "grid parameter 'trajectory.duration' is numeric; 'long' is not a number"),
    ("flexlink-pc", {"Kd": ["high"]}, "grid parameter 'Kd' is numeric; 'high'"),
    ("flexlink-pc", {"Kd": [1.0, float("nan")]}, "grid parameter 'Kd': --set Kd=nan: the "
     "design parameter Kd of scenario 'flexlink-pc' takes a finite number"),
    ("surface-probe", {"stiffness": [1e5, -1]}, "grid parameter 'stiffness': --set "
     "stiffness=-1 (sets surface.k): k = -1 is out of range: Real k takes finite numbers "
     "in [0, inf] N/m"),
    ("surface-probe", {}, "a sweep needs at least one --grid"),
    ("no-such-scenario", {"stiffness": [1.0]}, "unknown scenario 'no-such-scenario'"),
])
def test_grid_errors_name_the_parameter_before_any_run(built_fmus, tmp_path, scenario,
                                                       grid, message):
    with pytest.raises(ConfigurationError) as error:
        sweep(scenario, grid, tmp_path / "sweep", progress=False)
    assert message in str(error.value)
    assert not (tmp_path / "sweep").exists()


def test_stop_and_workers_are_checked_before_any_run(built_fmus, tmp_path):
    with pytest.raises(ConfigurationError, match="not a multiple of the step"):
        sweep("surface-probe", {"stiffness": [1e5]}, tmp_path, stop=0.0005, progress=False)
    with pytest.raises(ConfigurationError, match="workers = 0 must be an integer >= 1"):
        sweep("surface-probe", {"stiffness": [1e5]}, tmp_path, workers=0, progress=False)
    assert list(tmp_path.iterdir()) == []


def test_grid_text_parses_like_set_values():
    assert parse_grid(["stiffness=5e4,100000", "surface.n[1]=1", "mode=on,off", "x="]) == {
        "stiffness": [5e4, 100000], "surface.n[1]": [1], "mode": ["on", "off"], "x": []}
    assert isinstance(parse_grid(["n=3"])["n"][0], int)
    with pytest.raises(ConfigurationError, match="expects NAME=v1,v2"):
        parse_grid(["stiffness"])
    with pytest.raises(ConfigurationError, match="--grid stiffness is given twice"):
        parse_grid(["stiffness=1", "stiffness=2"])


def test_figures_flatten_to_dotted_scalars():
    figures = {"min_po": -1.5, "pc_active_fraction": {"left": 0.25, "right": {"x": 1}},
               "frequencies_hz": [1.0, 2.0], "name": "a", "missing": None}
    assert flatten(figures) == {"min_po": -1.5, "pc_active_fraction.left": 0.25,
                                "pc_active_fraction.right.x": 1, "name": "a",
                                "missing": None}


def test_design_parameters_go_to_the_build_the_others_to_the_resolved_system(built_fmus):
    system = build_system(get("flexlink-pc"), {"Kd": 6.0, "plant.zeta": 0.02}, stop=0.5)
    assert system.design["Kd"] == 6.0 and system.design["Kp"] == 30.0
    assert system.component_parameters()["pd"]["Kd"] == 6.0
    assert system.component_parameters()["plant"]["zeta"] == 0.02
    assert system.stop == 0.5 and system.interfaces


def test_workers_ignore_fmu_resource_folders_on_the_parents_path(built_fmus, tmp_path):
    """pythonfmu puts each instantiated FMU's resources folder first on sys.path; worker
    processes inherit sys.path, and would then import an FMU's bundled ``fmus`` package
    (without FMU_SCRIPTS) instead of the package's (regression: every run failed)."""
    import sys

    from orchestrator.runs.sweep import sweep
    resources = tmp_path / "resources"
    (resources / "fmus").mkdir(parents=True)
    (resources / "fmus" / "__init__.py").write_text('"""A bundled copy."""\n')
    (resources / "slavemodule.txt").write_text("x")
    sys.path.insert(0, str(resources))
    try:
        rows = sweep("surface-probe", {"stiffness": [1e5]}, tmp_path / "out", workers=1,
                     progress=False, stop=0.1)
    finally:
        sys.path.remove(str(resources))
    assert rows[0]["status"] == "ok", rows[0]["error"]


def test_a_sweep_process_prints_no_traceback_text(built_fmus, tmp_path):
    """The whole command in a process of its own, to its exit (where Dask's teardown
    logged closed comms and cancelled tasks with their tracebacks)."""
    import subprocess
    import sys
    from pathlib import Path

    done = subprocess.run([sys.executable, "-m", "orchestrator", "sweep", "surface-probe",
                           "--grid", "stiffness=5e4,1e5", "--stop", "0.1", "--workers", "2",
                           "--out", str(tmp_path / "sweep"), "--quiet"],
                          capture_output=True, text=True, timeout=300,
                          cwd=Path(__file__).resolve().parents[2])
    assert done.returncode == 0, done.stderr[-2000:]
    assert "2 runs, 0 failed" in done.stdout
    assert "Traceback" not in done.stderr and "Error" not in done.stderr, done.stderr[-2000:]
