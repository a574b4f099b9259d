"""``Master(isolate=...)``: FMUs in worker processes of their own. The results are those
of the same run in one process; a segmentation fault, an ``exit`` or a hang of an FMU
becomes its named failure (component, call, time, how its process ended) with every row
before it kept, and no process or temporary folder is left behind."""
import glob
import os
import tempfile

import numpy as np
import pytest
from test_faults import plain_fmu

from orchestrator.build import package_fmus
from orchestrator.core.errors import ConfigurationError, SimulationError
from orchestrator.core.master import Master
from orchestrator.core.system import System
from orchestrator.scenarios import get


def children() -> set:
    """The process ids of this process's children (Linux)."""
    return {pid for path in glob.glob(f"/proc/{os.getpid()}/task/*/children")
            for pid in open(path).read().split()}


def mcosim_folders() -> set:
    return set(glob.glob(os.path.join(tempfile.gettempdir(), "mcosim-*")))


@pytest.fixture
def leftovers():
    before = children(), mcosim_folders()
    yield
    assert (children(), mcosim_folders()) == before


@pytest.fixture(scope="module")
def crashing_fmu(tmp_path_factory):
    return plain_fmu("crashing_fmu.py", tmp_path_factory.mktemp("crashing"))


def with_crashing(crashing_fmu, fault, crash_at=0.05):
    system = System("crashes", step=0.01, stop=0.1, resolver=package_fmus)
    system.add("source", "LineTrajectory", {"length": 0.5})
    system.add("crashing", str(crashing_fmu), {"fault": fault, "crash_at": crash_at})
    return system.resolve()


def test_isolated_fmus_give_the_same_results(built_fmus):
    def make():
        system = get("surface-probe").system()
        system.stop = 0.1
        return system.resolve()
    alone = Master(make()).run()
    isolated = Master(make(), isolate=True).run()
    assert isolated.names == alone.names
    assert np.array_equal(isolated.data, alone.data)
    assert isolated.info["stepping"] == "python"


@pytest.mark.parametrize("fault, ending", [
    (1, "its process was killed by SIGSEGV (--isolate: the FMU crashed)"),
    (2, "its process exited with status 3 (--isolate: the FMU exited)"),
    (3, "its process did not answer within 2 s and was killed (--isolate: the FMU hangs)")],
    ids=["segmentation fault", "exit", "hang"])
def test_a_crash_exit_or_hang_is_a_named_failure_with_the_rows_kept(
        built_fmus, crashing_fmu, fault, ending, leftovers):
    master = Master(with_crashing(crashing_fmu, fault), isolate=["crashing"],
                    isolate_timeout=2.0)
    with pytest.raises(SimulationError) as caught:
        master.run()
    error = caught.value
    assert (error.component, error.call) == ("crashing", "fmi2DoStep")
    assert error.time == pytest.approx(0.05)
    assert ending in str(error)
    results = error.results
    assert np.allclose(results.time, 0.01 * np.arange(6))  # t = 0 .. 0.05 s
    assert np.array_equal(results["crashing.steps"], np.arange(6))


def test_a_healthy_isolated_fmu_leaves_no_process(built_fmus, crashing_fmu, leftovers):
    master = Master(with_crashing(crashing_fmu, 0), isolate=["crashing"])
    results = master.run()
    assert len(results.time) == 11 and results["crashing.steps"][-1] == 10


def test_unknown_isolated_components_and_bad_timeouts_are_refused(built_fmus, crashing_fmu):
    system = with_crashing(crashing_fmu, 0)
    with pytest.raises(ConfigurationError, match="unknown component 'nope'"):
        Master(system, isolate=["nope"])
    with pytest.raises(ConfigurationError, match="isolate timeout = 0: must be > 0 s"):
        Master(system, isolate=True, isolate_timeout=0)


def test_a_run_into_a_folder_with_an_isolated_fmu_that_crashes(built_fmus, crashing_fmu,
                                                               tmp_path, leftovers):
    """``mcosim run --isolate crashing``'s path: the summary names the failure, the rows
    are in results.csv, the plots are drawn on them."""
    import json

    from orchestrator.core.recorder import read_csv
    from orchestrator.runs.run import execute

    out = tmp_path / "run"
    with pytest.raises(SimulationError):
        execute(with_crashing(crashing_fmu, 1), out, progress=False, isolate=["crashing"])
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed" and summary["failed_component"] == "crashing"
    assert "SIGSEGV" in summary["error"] and summary["steps_completed"] == 5
    assert len(read_csv(out / "results.csv").time) == 6


def test_the_command_line_isolates_the_named_components(built_fmus, tmp_path, leftovers):
    import json

    from orchestrator.cli import main

    out = tmp_path / "run"
    assert main(["run", "surface-probe", "--stop", "0.05", "--isolate", "surface",
                 "--quiet", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "completed" and summary["stepping"] == "python"
    assert "'surface' is not a plain FMI instance" in summary["stepping_reason"]
    assert main(["run", "surface-probe", "--isolate", "nope", "--quiet",
                 "--out", str(tmp_path / "other")]) == 2
