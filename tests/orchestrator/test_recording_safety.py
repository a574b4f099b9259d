"""What a streamed ``results.csv`` keeps when the process is killed or the disk fills up:
whole rows only, every completed step up to the last write (at most CHUNK_ROWS rows or
FLUSH_SECONDS of wall time lost), and a clean failure naming the file. With real signals
and a real full file system (a small tmpfs mounted for the test)."""
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from orchestrator.core.errors import SimulationError
from orchestrator.core.master import Master
from orchestrator.core.recorder import read_csv
from orchestrator.scenarios import get


def assert_whole_consecutive_rows(path, step):
    text = path.read_text()
    assert text.endswith("\n")
    results = read_csv(path)
    assert len(results.time) > 0
    assert np.allclose(results.time, step * np.arange(len(results.time)), rtol=0, atol=1e-9)
    assert len(text.splitlines()) == len(results.time) + 1
    return results


@pytest.mark.slow
def test_a_killed_run_leaves_whole_rows_up_to_its_last_write(built_fmus, tmp_path):
    csv = tmp_path / "results.csv"
    script = textwrap.dedent(f"""
        from orchestrator.core.master import Master
        from orchestrator.scenarios import get
        system = get("surface-probe").system()
        system.stop = 1000.0
        Master(system.resolve(), stream_to={str(csv)!r}).run()
        """)
    process = subprocess.Popen([sys.executable, "-c", script])
    try:
        deadline = time.monotonic() + 120
        while not csv.exists() or csv.read_text().count("\n") < 3:  # rows written
            assert process.poll() is None and time.monotonic() < deadline
            time.sleep(0.2)
        time.sleep(1.5)  # at least one more timed write
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=30)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == -signal.SIGKILL
    results = assert_whole_consecutive_rows(csv, 1e-3)
    assert len(results.time) > 2


@pytest.fixture
def full_disk(tmp_path):
    """A 64 KiB tmpfs of its own (root only)."""
    if os.geteuid() != 0:
        pytest.skip("mounting a file system needs root")
    folder = tmp_path / "small"
    folder.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(folder)],
                             capture_output=True, text=True)
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {mounted.stderr.strip()}")
    yield folder
    subprocess.run(["umount", str(folder)], check=True)


def test_a_full_disk_stops_the_run_cleanly_with_the_rows_that_fitted(built_fmus, full_disk):
    csv = full_disk / "results.csv"
    system = get("surface-probe").system()
    system.stop = 10.0  # about 4 MB of rows for 64 KiB
    with pytest.raises(SimulationError) as caught:
        Master(system.resolve(), stream_to=csv).run()
    error = caught.value
    assert (error.component, error.call) == ("master", "recording")
    assert f"writing {csv} failed (No space left on device)" in str(error)
    kept = assert_whole_consecutive_rows(csv, 1e-3)
    assert f"it keeps the {len(kept.time)} rows written before" in str(error)
    assert len(error.results.time) == len(kept.time)
    assert 0 < error.time <= 10.0


def test_a_results_file_that_cannot_be_created_is_a_clean_failure(built_fmus, tmp_path):
    system = get("surface-probe").system()
    with pytest.raises(SimulationError, match="failed in recording at t = 0 s: .*No such "
                                              "file or directory"):
        Master(system.resolve(), stream_to=tmp_path / "missing" / "results.csv").run()


def test_a_run_into_a_full_disk_fails_cleanly_and_says_what_it_kept(built_fmus, full_disk,
                                                                    capsys):
    """``mcosim run`` into the 64 KiB tmpfs: exit 1, no traceback, whole rows in
    results.csv; the summary is written if there is room left, and else mcosim says it
    could not be."""
    from orchestrator.cli import main

    assert main(["run", "surface-probe", "--stop", "10", "--quiet",
                 "--out", str(full_disk)]) == 1
    err = capsys.readouterr().err
    assert "component 'master' failed in recording" in err and "Traceback" not in err
    assert "No space left on device" in err
    assert_whole_consecutive_rows(full_disk / "results.csv", 1e-3)
    assert "summary.json could not be written" in err or \
        '"status": "failed"' in (full_disk / "summary.json").read_text()
