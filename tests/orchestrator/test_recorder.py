"""Recording in memory and streamed to CSV in chunks: the same rows, the same file."""
import numpy as np
import pytest

from orchestrator.cli import main
from orchestrator.core import recorder as rec
from orchestrator.core.errors import ConfigurationError
from orchestrator.core.master import Master
from orchestrator.core.recorder import Recorder, read_csv, write_csv
from orchestrator.scenarios import get


def test_streaming_writes_the_file_the_in_memory_run_writes(built_fmus, tmp_path,
                                                            monkeypatch):
    monkeypatch.setattr(rec, "CHUNK_ROWS", 64)  # many chunks in a short run
    system = get("surface-probe").system().resolve()
    in_memory = Master(system).run()
    write_csv(in_memory, tmp_path / "memory.csv")
    streamed = Master(system, stream_to=tmp_path / "stream.csv").run()
    assert (tmp_path / "stream.csv").read_bytes() == (tmp_path / "memory.csv").read_bytes()
    assert np.array_equal(streamed.data, in_memory.data)


def test_every_nth_step_is_recorded_at_n_h(built_fmus, tmp_path, monkeypatch):
    monkeypatch.setattr(rec, "CHUNK_ROWS", 7)
    system = get("surface-probe").system().resolve()
    full = Master(system).run()
    for stream_to in (None, tmp_path / "every.csv"):
        thinned = Master(system, every=10, stream_to=stream_to).run()
        assert np.array_equal(thinned.time, full.time[::10])
        assert np.array_equal(thinned.data, full.data[::10])


def test_record_every_must_be_a_positive_integer():
    with pytest.raises(ConfigurationError, match="record every = 0 must be an integer >= 1"):
        Recorder(["a"], 10, 0.1, every=0)


def test_run_with_record_every_streams_and_summarizes(built_fmus, tmp_path):
    out = tmp_path / "run"
    assert main(["run", "surface-probe", "--record-every", "5", "--quiet",
                 "--out", str(out)]) == 0
    results = read_csv(out / "results.csv")
    assert len(results.time) == 1200 // 5 + 1
    import json
    summary = json.loads((out / "summary.json").read_text())
    assert summary["record_every"] == 5 and summary["stepping"] == "compiled"
    assert summary["figures"]["max_force_N"] == pytest.approx(1000.0, rel=1e-12)


def test_an_in_memory_record_too_large_for_memory_is_refused_before_the_run():
    with pytest.raises(ConfigurationError, match=r"recording 1000000001 rows of 20 outputs in "
                                                 r"memory would take 156\.5 GiB"):
        Recorder([f"c.y{i}" for i in range(20)], 10 ** 9, 1e-3)
    Recorder([f"c.y{i}" for i in range(20)], 10 ** 9, 1e-3, every=10 ** 4)  # 100 001 rows


def test_times_are_the_shortest_text_that_reads_back_values_17_digits(tmp_path):
    results = rec.Results(np.array([0.0, 0.001, 0.003, 1e-5, 100.1]), ["a.y"],
                          np.array([[1 / 3], [0.1], [2.0], [-1e300], [np.pi]]))
    lines = write_csv(results, tmp_path / "results.csv").read_text().splitlines()
    assert [line.split(",")[0] for line in lines] == ["time", "0.0", "0.001", "0.003",
                                                      "1e-05", "100.1"]
    assert lines[1] == "0.0,0.33333333333333331"
    back = read_csv(tmp_path / "results.csv")
    assert np.array_equal(back.time, results.time) and np.array_equal(back.data, results.data)
