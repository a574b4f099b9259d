"""Injected faults: every one stops the run cleanly, frees every instance (no temporary
folder left behind), keeps the results up to the failure and names the component, the
call and the time. Damaged or unsafe archives are refused before anything is extracted."""
import json
import signal
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import pytest
from archive_files import make_zip

from orchestrator.build import package_fmus
from orchestrator.core.errors import ConfigurationError, SimulationError
from orchestrator.core.master import Master
from orchestrator.core.system import System
from orchestrator.runs.run import execute

HERE = Path(__file__).resolve().parent


def plain_fmu(script: str, out: Path) -> Path:
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f",
                    str(HERE / "test_fmus" / script), "-d", str(out), "--no-external-tool"],
                   check=True, capture_output=True)
    return next(out.glob("*.fmu"))


@pytest.fixture
def sigint_delivered():
    """SIGINT handled as Python does by default for the test, also where the test run
    itself was started with SIGINT ignored (a shell without job control starts background
    commands so): the Ctrl-C tests are about our handling, not the launcher's."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


@pytest.fixture
def leftovers():
    """Asserts at the end that the test left no mcosim temporary folder behind."""
    before = set(Path(tempfile.gettempdir()).glob("mcosim-*"))
    yield
    assert set(Path(tempfile.gettempdir()).glob("mcosim-*")) - before == set()


def probe_system(probe_fmu, other: str, stop=0.05) -> System:
    system = System("faulty", step=0.01, stop=stop, resolver=package_fmus)
    system.add("source", "LineTrajectory", {"length": 0.5})
    system.add("faulty", other)
    system.add("probe", str(probe_fmu))
    system.connect("source.x_d[1]", "probe.u")
    return system


def test_fmu_that_fails_to_instantiate(built_fmus, probe_fmu, tmp_path, leftovers):
    system = probe_system(probe_fmu, str(plain_fmu("instantiate_fails.py", tmp_path)))
    with pytest.raises(SimulationError) as raised:
        Master(system.resolve()).run()
    assert raised.value.component == "faulty" and raised.value.call == "fmi2Instantiate"
    assert raised.value.time == 0.0
    assert str(raised.value).startswith("component 'faulty' failed in fmi2Instantiate at t = 0 s")


def test_python_exception_inside_an_fmu_is_fatal_and_never_called_again(
        built_fmus, probe_fmu, tmp_path, leftovers):
    system = probe_system(probe_fmu, str(plain_fmu("step_raises.py", tmp_path)))
    out = tmp_path / "run"
    with pytest.raises(SimulationError) as raised:
        execute(system, out, progress=False)
    error = raised.value
    assert (error.component, error.call, error.time) == ("faulty", "fmi2DoStep", 0.02)
    assert "ZeroDivisionError" in str(error) and "status fatal" in str(error)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed" and summary["failed_at_s"] == 0.02
    assert (out / "results.csv").read_text().count("\n") == 3 + 1  # t = 0, 0.01, 0.02


def test_failure_at_initialisation(built_fmus, leftovers):
    system = System("bad", step=0.01, stop=0.1, resolver=package_fmus)
    system.add("surface", "CompliantSurface", {"k": -5.0})
    with pytest.raises(SimulationError) as raised:
        Master(system.resolve()).run()
    assert raised.value.component == "surface" and raised.value.time == 0.0
    # the FMU reports the bad parameter at the first call after initialisation that can
    # return an error status (pythonfmu's fmi2ExitInitializationMode cannot)
    assert str(raised.value).startswith("component 'surface' failed in fmi2GetReal at t = 0 s")
    assert "parameter k = -5.0 is out of range: allowed [0, inf] N/m" in str(raised.value)


def test_failure_at_step_k_keeps_the_rows_before(built_fmus, probe_fmu, leftovers):
    system = System("late", step=0.01, stop=1.0, resolver=package_fmus)
    system.add("probe", str(probe_fmu), {"fail_at": 0.5})
    with pytest.raises(SimulationError) as raised:
        Master(system.resolve()).run()
    assert raised.value.call == "fmi2DoStep" and raised.value.time == pytest.approx(0.5)
    assert raised.value.results.time[-1] == pytest.approx(0.5)


def test_ctrl_c_stops_cleanly_with_the_results_so_far(built_fmus, leftovers):
    system = System("interrupted", step=1e-3, stop=1.0, resolver=package_fmus)
    system.add("surface", "CompliantSurface")

    def interrupt(done):
        if done >= 300:
            raise KeyboardInterrupt
    with pytest.raises(SimulationError, match="interrupted by the user") as raised:
        Master(system.resolve()).run(progress=interrupt)
    assert 300 <= len(raised.value.results.time) - 1 < 1000


def lying_fmu(original: Path, target: Path) -> Path:
    """``original`` with an extra output in its model description that the FMU lacks."""
    with zipfile.ZipFile(original) as zin, zipfile.ZipFile(target, "w") as zout:
        for info in zin.infolist():
            data = zin.read(info.filename)
            if info.filename == "modelDescription.xml":
                ghost = ('<ScalarVariable name="ghost" valueReference="999" '
                         'causality="output" variability="continuous" initial="exact" '
                         'description="not in the FMU"><Real start="0" unit="m"/>'
                         '</ScalarVariable>\n</ModelVariables>')
                data = data.decode().replace("</ModelVariables>", ghost, 1).encode()
            zout.writestr(info, data)
    return target


def test_a_model_description_that_lies_about_a_variable(built_fmus, tmp_path, leftovers):
    fmu = lying_fmu(built_fmus["CompliantSurface"], tmp_path / "Lying.fmu")
    system = System("lies", step=0.01, stop=0.1, resolver=package_fmus)
    system.add("surface", str(fmu))
    with pytest.raises(SimulationError) as raised:
        Master(system.resolve()).run()
    assert raised.value.component == "surface" and raised.value.call == "fmi2GetReal"
    assert "value reference(s) [999] are not real variables of this FMU" in str(raised.value)


@pytest.mark.parametrize("entries, link, words", [
    ({"../evil.txt": "x", "modelDescription.xml": "<a/>"}, None, "'../evil.txt'"),
    ({"/abs.txt": "x", "modelDescription.xml": "<a/>"}, None, "'/abs.txt'"),
    ({"modelDescription.xml": "<a/>"}, "resources/link", "'resources/link'"),
])
def test_unsafe_fmu_archives_are_refused_before_extraction(tmp_path, entries, link, words):
    path = make_zip(tmp_path / "Evil.fmu", entries, link)
    with pytest.raises(ConfigurationError, match=f"refusing unsafe archive entry {words}"):
        System("evil", 0.1, 0.1, resolver=package_fmus).add("x", str(path)).resolve()
    assert not (tmp_path.parent / "evil.txt").exists()


def test_damaged_and_foreign_files_are_refused(built_fmus, tmp_path):
    truncated = tmp_path / "Truncated.fmu"
    truncated.write_bytes(built_fmus["CompliantSurface"].read_bytes()[:50000])
    text = tmp_path / "Text.fmu"
    text.write_text("not a zip")
    bomb = make_zip(tmp_path / "Bomb.fmu", {"modelDescription.xml": (
        '<?xml version="1.0"?><!DOCTYPE x [<!ENTITY a "aaaaaaaaaa">'
        '<!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">]><x>&b;</x>')})
    for path, words in ((truncated, "is not an FMU|damaged FMU"), (text, "not a zip file"),
                        (bomb, "declares XML entities; refused"),
                        (tmp_path / "Missing.fmu", "does not exist")):
        with pytest.raises(ConfigurationError, match=words):
            System("bad", 0.1, 0.1, resolver=package_fmus).add("x", str(path)).resolve()


def test_the_first_ctrl_c_is_deferred_to_the_next_step_boundary_the_second_is_not(
        sigint_delivered):
    import signal

    from orchestrator.core.interrupts import deferred_interrupt

    before = signal.getsignal(signal.SIGINT)
    with deferred_interrupt() as flag:
        signal.raise_signal(signal.SIGINT)  # no KeyboardInterrupt here: only the flag
        assert flag.raised
        with pytest.raises(KeyboardInterrupt):
            signal.raise_signal(signal.SIGINT)
    assert signal.getsignal(signal.SIGINT) is before


def test_an_fmu_failing_after_a_ctrl_c_is_reported_as_the_interruption(built_fmus,
                                                                       probe_fmu,
                                                                       sigint_delivered):
    """A second Ctrl-C lands wherever Python is, often inside an FMU, which then fails:
    the run is still reported as interrupted by the user, naming the component hit."""
    import signal

    system = System("interrupted", step=0.01, stop=1.0, resolver=package_fmus)
    system.add("probe", str(probe_fmu), {"fail_at": 0.5})

    def ctrl_c_before_the_failing_step(done):
        if done == 50:  # the flag goes up; the step from t = 0.5 s then fails
            signal.raise_signal(signal.SIGINT)
    with pytest.raises(SimulationError) as raised:
        Master(system.resolve()).run(progress=ctrl_c_before_the_failing_step)
    error = raised.value
    assert (error.component, error.call) == ("master", "run")
    assert "interrupted by the user (a second Ctrl-C stopped component 'probe' in " \
           "fmi2DoStep)" in str(error)
