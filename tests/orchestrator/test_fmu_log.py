"""An FMU's log takes bounded memory (the latest messages kept, each cut, the others
counted), the run's results carry what was kept, and the log file says it all."""
import pytest

from orchestrator.build import package_fmus
from orchestrator.core.binding import (LOG_MESSAGE_CHARACTERS, LOG_MESSAGES_KEPT,
                                       open_instance)
from orchestrator.core.errors import SimulationError
from orchestrator.core.fmu_log import write_fmu_log
from orchestrator.core.master import Master
from orchestrator.core.system import System


@pytest.fixture
def surface(built_fmus):
    system = System("one", step=0.01, stop=0.1, resolver=package_fmus)
    system.add("surface", "CompliantSurface")
    instance = open_instance("surface", system.resolve().interfaces["surface"])
    yield instance
    instance.close()


def test_a_chatty_fmu_keeps_the_latest_messages_each_cut(surface):
    """5000 messages of 10 kB (what a chatty FMU logs in 5 s at 1 kHz): the latest
    LOG_MESSAGES_KEPT are kept, each cut to LOG_MESSAGE_CHARACTERS characters."""
    for i in range(5000):
        surface._log_message(0, b"logAll", f"{i:05d}".encode() + b"x" * 10_000)
    assert len(surface.messages) == LOG_MESSAGES_KEPT
    assert surface.messages_dropped == 5000 - LOG_MESSAGES_KEPT
    status, category, text = surface.messages[-1]
    assert (status, category) == (0, "logAll") and text.startswith("04999xxx")
    assert text.endswith("... (10005 characters)")
    assert len(text) == LOG_MESSAGE_CHARACTERS + len("... (10005 characters)")
    assert surface.messages[0][2].startswith(f"{5000 - LOG_MESSAGES_KEPT:05d}")
    kept = sum(len(text) for _, _, text in surface.messages)
    assert kept < 5e6  # against 50 MB logged


def test_an_error_after_the_limit_is_still_reported(surface):
    for _ in range(LOG_MESSAGES_KEPT + 10):
        surface._log_message(3, b"logStatusError", b"refused")
    assert surface._recent_messages(0) == ["[error] refused"] * LOG_MESSAGES_KEPT
    assert surface._recent_messages(surface.errors_logged - 1) == ["[error] refused"]


def test_the_results_carry_the_log_and_the_log_file_says_it(built_fmus, probe_fmu, tmp_path):
    system = System("failing", step=0.01, stop=1.0, resolver=package_fmus)
    system.add("probe", str(probe_fmu), {"fail_at": 0.5})
    with pytest.raises(SimulationError) as caught:
        Master(system.resolve()).run()
    log = caught.value.results.info["fmu_log"]
    assert log["probe"]["dropped"] == 0
    assert any(status == "error" and "injected failure in the step from t = 0.5 s" in text
               for status, _, text in log["probe"]["messages"])
    text = write_fmu_log({**log, "other": {"dropped": 7, "messages": [("ok", "c", "hi")]}},
                         tmp_path / "fmu.log").read_text()
    assert "probe [error]" in text and "injected failure" in text
    assert "other: 7 earlier messages not kept\nother [ok] c: hi\n" in text


def test_a_run_writes_the_fmu_log_and_the_summary_counts_it(built_fmus, probe_fmu, tmp_path):
    import json

    from orchestrator.runs.run import execute

    system = System("failing", step=0.01, stop=1.0, resolver=package_fmus)
    system.add("probe", str(probe_fmu), {"fail_at": 0.5})
    with pytest.raises(SimulationError):
        execute(system, tmp_path / "run", progress=False)
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["fmu_log"]["file"] == "fmu.log"
    assert summary["fmu_log"]["probe"]["dropped"] == 0
    assert summary["fmu_log"]["probe"]["kept"] >= 1
    assert "injected failure" in (tmp_path / "run" / "fmu.log").read_text()
