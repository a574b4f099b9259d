"""The output folder of a run: checked before anything is built, locked for the run,
cleared of the previous run's files; summary.json strict JSON written atomically;
SIGTERM and Ctrl-C stop a run cleanly with every row so far (real signals to a
subprocess); failed runs get their plots, marked; --record-every keeps the last step."""
import importlib.util
import json
import os
import re
import select
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from orchestrator.build import package_fmus
from orchestrator.cli import main
from orchestrator.core.errors import ConfigurationError, SimulationError
from orchestrator.core.recorder import Recorder
from orchestrator.core.system import System
from orchestrator.runs.outputs import (
    LOCK_NAME,
    OutputLock,
    clear_previous,
    output_folder,
    write_summary,
)
from orchestrator.runs.run import execute

ROOT = Path(__file__).resolve().parents[2]


def strict_json(text: str):
    """``json.loads`` that refuses NaN and Infinity, as strict JSON readers do."""
    def refuse(constant):
        raise ValueError(f"not JSON: {constant}")
    return json.loads(text, parse_constant=refuse)


def test_record_every_keeps_the_last_step():
    recorder = Recorder(["c.y"], 10, 0.1, every=4)
    recorder.start(None, np.array([0.0]))
    for k in range(10):
        recorder.end_step(k, np.array([k + 1.0]))
    results = recorder.result()
    assert np.allclose(results.time, [0.0, 0.4, 0.8, 1.0])
    assert results.data[:, 0].tolist() == [0.0, 4.0, 8.0, 10.0]


def test_an_out_that_is_a_file_is_refused_before_the_build(tmp_path, capsys, monkeypatch):
    import orchestrator.cli.commands as commands

    monkeypatch.setattr(commands, "_scenario_system", lambda *a: pytest.fail("built"))
    target = tmp_path / "file"
    target.write_text("mine")
    assert main(["run", "surface-probe", "--out", str(target)]) == 2
    assert f"--out {target} is a file, not a folder" in capsys.readouterr().err
    assert main(["run", "surface-probe", "--out", str(target / "below")]) == 2
    assert f"--out {target / 'below'} cannot be written" in capsys.readouterr().err
    assert target.read_text() == "mine"


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder")
def test_a_read_only_out_is_refused(tmp_path):
    folder = tmp_path / "read-only"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        with pytest.raises(ConfigurationError, match="cannot be written"):
            output_folder(folder)
    finally:
        folder.chmod(0o755)


def test_the_lock_refuses_a_second_run_and_takes_over_a_stale_one(tmp_path):
    with OutputLock(tmp_path):
        holder = json.loads((tmp_path / LOCK_NAME).read_text())
        assert holder["pid"] == os.getpid()
        with pytest.raises(ConfigurationError, match=rf"in use by another run \(pid "
                                                     rf"{os.getpid()} on "):
            OutputLock(tmp_path).__enter__()
    assert not (tmp_path / LOCK_NAME).exists()
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    (tmp_path / LOCK_NAME).write_text(json.dumps({"pid": gone.pid, "host": holder["host"]}))
    with OutputLock(tmp_path):  # the process is gone: a stale lock
        assert json.loads((tmp_path / LOCK_NAME).read_text())["pid"] == os.getpid()


def test_the_previous_runs_files_are_removed_and_nothing_else(tmp_path):
    for name in ("results.csv", "flexlink.png", "mine.png", "notes.txt"):
        (tmp_path / name).write_text("old")
    (tmp_path.parent / "evil.png").write_text("not ours")
    (tmp_path / "summary.json").write_text(json.dumps(
        {"status": "completed", "plots": ["flexlink.png", "../evil.png", "/etc/passwd"]}))
    clear_previous(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine.png", "notes.txt"]
    assert (tmp_path.parent / "evil.png").exists()


def test_summary_is_strict_json_with_the_reasons_of_its_nulls(tmp_path):
    write_summary(tmp_path, {"step_s": float("inf"), "figures": {
        "estimate_error": float("inf"), "forces": [1.0, float("nan")], "ok": 2.5}})
    summary = strict_json((tmp_path / "summary.json").read_text())
    assert summary["step_s"] is None and summary["figures"]["estimate_error"] is None
    assert summary["figures"]["forces"] == [1.0, None] and summary["figures"]["ok"] == 2.5
    assert summary["null_reasons"] == {
        "step_s": "inf is not a number JSON can hold",
        "figures.estimate_error": "inf is not a number JSON can hold",
        "figures.forces[1]": "nan is not a number JSON can hold"}
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]  # no temporary left


@pytest.mark.skipif(importlib.util.find_spec("matplotlib") is None, reason="plots extra")
def test_a_failed_rerun_plots_up_to_the_failure_and_leaves_no_earlier_file(
        built_fmus, probe_fmu, tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "old.png").write_text("an earlier run's plot")
    (out / "summary.json").write_text(json.dumps({"status": "completed",
                                                  "plots": ["old.png"]}))
    system = System("late", step=0.01, stop=1.0, resolver=package_fmus)
    system.add("probe", str(probe_fmu), {"fail_at": 0.3})
    with pytest.raises(SimulationError):
        execute(system, out, progress=False)
    summary = strict_json((out / "summary.json").read_text())
    assert summary["status"] == "failed" and summary["plots"] == ["outputs.png"]
    assert sorted(p.name for p in out.iterdir()) == ["fmu.log", "outputs.png", "results.csv",
                                                    "summary.json"]  # the probe's error logged


def started_run(out: Path, *options):
    """``mcosim run surface-probe`` (a long one) in a subprocess, once it is stepping."""
    process = subprocess.Popen([sys.executable, "-m", "orchestrator", "run", "surface-probe",
                                "--stop", "1000", "--out", str(out), *options],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                               preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
                               env={**os.environ, "PYTHONPATH": str(ROOT)})
    seen, deadline = b"", time.monotonic() + 120
    while not re.search(rb"\|\s*[1-9]\d*/1000000", seen):  # the progress bar moves
        assert process.poll() is None and time.monotonic() < deadline, seen[-400:]
        if select.select([process.stderr], [], [], 1.0)[0]:
            seen += os.read(process.stderr.fileno(), 4096)
    return process, seen


@pytest.mark.slow
@pytest.mark.parametrize("signum, status", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_stops_the_run_with_every_row_and_says_interrupted(built_fmus, tmp_path,
                                                                    signum, status):
    out = tmp_path / "run"
    temporaries = set(Path(tempfile.gettempdir()).glob("mcosim-*"))
    process, seen = started_run(out)
    try:
        running = strict_json((out / "summary.json").read_text())
        assert running["status"] == "running" and running["pid"] == process.pid
        assert json.loads((out / LOCK_NAME).read_text())["pid"] == process.pid
        second = subprocess.run([sys.executable, "-m", "orchestrator", "run",
                                 "surface-probe", "--quiet", "--out", str(out)],
                                capture_output=True, text=True, timeout=120)
        assert second.returncode == 2
        assert f"is in use by another run (pid {process.pid} on " in second.stderr
        process.send_signal(signum)
        _, err = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    err = (seen + err).decode()
    name = signal.Signals(signum).name
    assert process.returncode == status, err[-2000:]
    assert f"mcosim: run interrupted by {name} at t = " in err and "Traceback" not in err
    summary = strict_json((out / "summary.json").read_text())
    assert summary["status"] == "interrupted" and summary["interrupted_by"] == name
    rows = (out / "results.csv").read_text().splitlines()
    assert len(rows) - 2 == summary["steps_completed"] > 0  # the header, t = 0, each step
    assert float(rows[-1].split(",")[0]) == pytest.approx(summary["interrupted_at_s"])
    assert not (out / LOCK_NAME).exists()
    assert sorted(p.name for p in out.iterdir()) == ["results.csv", "summary.json",
                                                    "surface_probe.png"]
    # every instance was freed: no FMU folder of the run is left behind
    assert set(Path(tempfile.gettempdir()).glob("mcosim-*")) == temporaries


@pytest.mark.skipif(importlib.util.find_spec("matplotlib") is None, reason="plots extra")
def test_a_plot_that_fails_halfway_is_reported_and_its_files_listed(built_fmus, tmp_path):
    from orchestrator.scenarios import get

    def plot(system, results, out):
        (out / "first.png").write_bytes(b"written before the failure")
        raise KeyError("a column the rows lack")
    system = get("surface-probe").system()
    system.stop = 0.01
    summary = execute(system, tmp_path, plot=plot, progress=False)
    assert summary["status"] == "completed" and summary["plots"] == ["first.png"]
    assert summary["plots_error"] == "KeyError: 'a column the rows lack'"
    clear_previous(tmp_path)  # the next run removes what this one wrote
    assert not (tmp_path / "first.png").exists()


def test_a_refused_system_leaves_the_previous_run_and_the_lock_goes(built_fmus, tmp_path):
    from orchestrator.scenarios import get

    (tmp_path / "results.csv").write_text("the previous run's rows")
    system = get("surface-probe").system()
    system.stop = 0.0105  # no multiple of the step
    with pytest.raises(ConfigurationError, match="is not a multiple of the step"):
        execute(system, tmp_path, progress=False)
    assert (tmp_path / "results.csv").read_text() == "the previous run's rows"
    assert not (tmp_path / LOCK_NAME).exists()


@pytest.mark.slow
def test_a_killed_run_leaves_a_running_summary_and_a_stale_lock_the_next_run_takes(
        built_fmus, tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "summary.json").write_text(json.dumps({"status": "completed",
                                                  "plots": ["surface_probe.png"]}))
    (out / "surface_probe.png").write_bytes(b"an earlier run's plot")
    process, _ = started_run(out)
    process.kill()  # SIGKILL: nothing of ours runs
    process.wait()
    killed = strict_json((out / "summary.json").read_text())
    assert killed["status"] == "running" and killed["pid"] == process.pid
    assert json.loads((out / LOCK_NAME).read_text())["pid"] == process.pid
    assert not (out / "surface_probe.png").exists()  # not beside the killed run's rows
    assert main(["run", "surface-probe", "--stop", "0.01", "--quiet", "--out", str(out)]) == 0
    assert strict_json((out / "summary.json").read_text())["status"] == "completed"
    assert not (out / LOCK_NAME).exists()
