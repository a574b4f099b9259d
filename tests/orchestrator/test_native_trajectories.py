"""Native C builds of the trajectory sources (issue 17): SineTrajectory and LineTrajectory
(its three path profiles) give the pythonfmu build's outputs (the motion, the virtual
power and the energy the meter accumulates over the steps), log its messages for bad
parameters and a non-finite virtual feedback, and run the scenarios that use them
(flexlink-pc; surface-probe, force-case2, ider-2rpr) as the Python build does."""
from __future__ import annotations

import contextlib
import ctypes
import zipfile
from typing import Optional

import numpy as np
import pytest

from orchestrator.build.host_loader import compiler
from orchestrator.core.errors import SimulationError
from orchestrator.core.fmu_interface import FmuInterface
from orchestrator.core.master import Master
from orchestrator.scenarios import get

from native_support import (drive, fmi2_in_initialization, instance_in_initialization,
                            logged_errors, saved_state_runs)

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")
#: The tolerance the tests hold the builds to; measured: equal bit for bit (the same
#: libm sin and cos, the same products and sums in the same order).
RTOL, ATOL = 1e-12, 1e-15
NAN, INF = float("nan"), float("inf")


def assert_same(native: np.ndarray, python: np.ndarray) -> None:
    assert native.shape == python.shape
    assert np.allclose(native, python, rtol=RTOL, atol=ATOL), np.abs(native - python).max()


def logged_run_errors(path, inputs: dict, steps: int, parameters: Optional[dict] = None,
                      step: float = 1e-3) -> list:
    """What the FMU logs with status Error when, initialised with ``parameters``, the
    ``inputs`` are set and then the outputs read (``steps`` 0) or up to ``steps`` steps of
    ``step`` made: to the first failure, in initialisation too."""
    with instance_in_initialization(path, parameters or {}) as instance:
        with contextlib.suppress(SimulationError):  # logged (Python), also returned (native)
            instance.exit_initialization_mode()
            u = instance.transfer(list(inputs))
            u.values[:] = list(inputs.values())
            instance.set_reals(u)
            if steps == 0:
                instance.get_reals(instance.transfer(["virtual_power"]))
            for k in range(steps):
                instance.do_step(k * step, step)
        return [text for status, _, text in instance.messages if status >= 3]


def columns(path, rows: np.ndarray) -> dict:
    """The outputs of ``drive`` by name."""
    ports = FmuInterface.read(path).ports.values()
    return dict(zip([p.name for p in ports if p.causality == "output"], rows.T))


# ---------------------------------------------------------------------- SineTrajectory

@pytest.mark.parametrize("parameters", [
    {"amplitude": -0.35, "omega": 2.7, "phase": 0.4, "offset": 0.05},
    {"amplitude": 0.1, "omega": 1.0},  # the paper's x_d = 0.1 sin(t)
    {"amplitude": 0.2, "omega": 0.0, "phase": 1.1, "offset": -0.3}])  # at rest: no energy
def test_sine_trajectory_gives_the_pythonfmu_builds_numbers(native_builds, parameters):
    """Several periods at 5 ms with a virtual feedback of either sign: every output after
    every step."""
    rng = np.random.default_rng(17)
    f_fb = (3.0 * np.sin(np.arange(2000) * 0.013) + rng.normal(scale=1.0, size=2000))[:, None]
    paths = native_builds["SineTrajectory"]
    python, native = (drive(p, parameters, f_fb, step=5e-3) for p in paths)
    assert_same(native, python)
    out = columns(paths[0], python)
    v_d, power, energy = out["v_d"], out["virtual_power"], out["virtual_energy"]
    if parameters["omega"] > 0.0:  # moving both ways, energy delivered and taken back
        assert v_d.min() < 0.0 < v_d.max() and power.min() < 0.0 < power.max()
        assert np.ptp(energy) > 0.05 and np.any(np.diff(energy) < 0.0)
    else:
        assert not v_d.any() and not power.any() and not energy.any()


BAD_SINE_PARAMETERS = [{"omega": -1.0}, {"omega": NAN}, {"amplitude": INF},
                       {"phase": NAN}, {"offset": -INF}]


@pytest.mark.parametrize("values", BAD_SINE_PARAMETERS)
def test_bad_sine_parameters_get_the_pythonfmu_builds_message(native_builds, values):
    python, native = (logged_errors(path, values) for path in native_builds["SineTrajectory"])
    assert python and native == python


@pytest.mark.parametrize("step", [False, True], ids=["get", "step"])
@pytest.mark.parametrize("value", [NAN, INF, -INF])
def test_a_non_finite_sine_feedback_gets_the_pythonfmu_builds_message(native_builds, value,
                                                                      step):
    python, native = (logged_run_errors(path, {"f_fb": value}, int(step))
                      for path in native_builds["SineTrajectory"])
    assert python and native == python


@pytest.mark.parametrize("parameters, steps", [
    ({"amplitude": 1e300, "omega": 1e10}, 0),  # v_d overflows: the meter refuses it
    # x_d and a_d overflow, v_d does not: the outputs are refused, the first named
    ({"amplitude": 1e308, "omega": 1.5, "phase": 1.5, "offset": 1e308}, 0),
    # x_d(t + h) overflows at t = 0.92 s: the meter's advance refuses it
    ({"amplitude": 1e308, "omega": 1.0, "offset": 1e308}, 200)])
def test_an_overflowing_sine_gets_the_pythonfmu_builds_message(native_builds, parameters,
                                                               steps):
    python, native = (logged_run_errors(path, {}, steps, parameters, step=1e-2)
                      for path in native_builds["SineTrajectory"])
    assert python and native == python


def scenario_runs(scenario: str, builds: dict, stop: Optional[float] = None):
    """``scenario`` (until ``stop``, default its own) with its components ``builds`` (name
    -> (pythonfmu build, native build)) from the one build, then the other: every recorded
    column the same; the pythonfmu run."""
    runs = []
    for build in (0, 1):
        system = get(scenario).system()
        system.stop = system.stop if stop is None else stop
        for component, paths in builds.items():
            system.replace(component, str(paths[build]))
        runs.append(Master(system.resolve()).run())
    python, native = runs
    assert python.names == native.names
    assert_same(native.data, python.data)
    return python


def test_flexlink_pc_with_the_native_source_is_the_python_run(native_builds):
    """The first second of flexlink-pc (the whole run, with the native two-port and PD
    too, is test_native_two_port.py's): the source's virtual feedback is the two-port's
    left force, and its energy moves."""
    python = scenario_runs("flexlink-pc", {"source": native_builds["SineTrajectory"]}, 1.0)
    assert np.ptp(python["source.virtual_energy"]) > 0.0


# ---------------------------------------------------------------------- LineTrajectory
CUBIC, TRAPEZOIDAL, POLYNOMIAL = 1, 2, 3
LINE = {"x_start[1]": 0.1, "x_start[2]": -0.2, "x_start[3]": 0.3, "direction[1]": 1.0,
        "direction[2]": 2.0, "direction[3]": -2.0, "duration": 0.8, "start_time": 0.25}
IDER_37 = [0.0, 0.0, 30.496, -154.909, 311.148, -265.753, 81.318]  # Ider, eq. 37 (T = 1 s)
LINE_PROFILES = {
    "cubic": {"profile": CUBIC, "length": 0.4},
    "trapezoidal": {"profile": TRAPEZOIDAL, "length": 0.5, "max_velocity": 0.8},
    "triangular": {"profile": TRAPEZOIDAL, "length": 0.5, "max_velocity": 2.0},
    # v_max = L/T: no acceleration phase (t_a = 0, a = inf), cruising all along
    "no-ramp": {"profile": TRAPEZOIDAL, "length": 0.4, "max_velocity": 0.5},
    "polynomial": {"profile": POLYNOMIAL, "duration": 1.0,
                   **{f"coefficient[{i + 1}]": c for i, c in enumerate(IDER_37)}},
}


@pytest.mark.parametrize("profile", list(LINE_PROFILES))
def test_line_trajectory_gives_the_pythonfmu_builds_numbers(native_builds, profile):
    """Before the start (s held), along the line, after the end (held again), with a
    virtual feedback of either sign in every coordinate: every output after every step."""
    parameters = {**LINE, **LINE_PROFILES[profile]}
    rng = np.random.default_rng(17)
    f_fb = rng.normal(scale=2.0, size=(1400, 3))
    paths = native_builds["LineTrajectory"]
    python, native = (drive(p, parameters, f_fb) for p in paths)
    assert_same(native, python)
    out = columns(paths[0], python)
    t = 1e-3 * np.arange(1, len(f_fb) + 1)
    t0, T = parameters["start_time"], parameters["duration"]
    before, after = t < t0, t > t0 + T
    assert before.any() and after.any()
    assert np.ptp(out["s"][before]) == 0.0 and np.ptp(out["s"][after]) == 0.0
    assert not out["s_dot"][before | after].any() and out["s_dot"][~(before | after)].any()
    assert np.ptp(out["s"]) > 0.1 and np.any(np.diff(out["virtual_energy"]) < 0.0)
    moving = out["a_d[1]"][~(before | after)]  # u[1] = 1/3 > 0: the sign of s_ddot
    phases = {"accelerating": np.sum(moving > 0) > 10, "cruising": np.sum(moving == 0) > 10,
              "braking": np.sum(moving < 0) > 10}
    expected = {"trapezoidal": (True, True, True), "triangular": (True, False, True),
                "no-ramp": (False, True, False)}.get(profile, (True, False, True))
    assert tuple(phases.values()) == expected, phases


BAD_LINE_PARAMETERS = [
    {"profile": 4}, {"profile": 0}, {"duration": 0.0}, {"length": -0.1},
    {"start_time": -1.0}, {"max_velocity": NAN}, {"coefficient[3]": INF},
    {"x_start[2]": -INF}, {"direction[1]": NAN},
    {"direction[1]": 0.0},  # the norm of u: the component's own check
    {"direction[1]": 1e-13, "direction[3]": -0.0},
    {"direction[1]": 1e-120},  # the context: values far outside the usual range
    # v_max < L/T: the trapezoidal profile's own check, shown exactly where %g is not
    {"profile": TRAPEZOIDAL, "length": 0.3, "duration": 0.2, "max_velocity": 1.0},
    {"profile": TRAPEZOIDAL, "length": 0.15, "duration": 1.0, "max_velocity": 0.1499999},
    {"profile": TRAPEZOIDAL, "length": 1e300, "duration": 1e-9, "max_velocity": 1e300},
    # the profile before the direction; more than eight parameters set
    {"profile": TRAPEZOIDAL, "max_velocity": 0.01, "direction[1]": 0.0},
    {"profile": TRAPEZOIDAL, "max_velocity": 0.01, "x_start[1]": 1.0, "x_start[2]": 2.0,
     "start_time": 0.5, "duration": 2.0}]


@pytest.mark.parametrize("values", BAD_LINE_PARAMETERS)
def test_bad_line_parameters_get_the_pythonfmu_builds_message(native_builds, values):
    python, native = (logged_errors(path, values) for path in native_builds["LineTrajectory"])
    assert python and native == python


@pytest.mark.parametrize("step", [False, True], ids=["get", "step"])
@pytest.mark.parametrize("f_fb", [[NAN, 0.0, 0.0], [0.0, INF, -1.5], [1e-5, -INF, 3.0]])
def test_a_non_finite_line_feedback_gets_the_pythonfmu_builds_message(native_builds, f_fb,
                                                                      step):
    """The message shows the vector as numpy prints it (block_array_str)."""
    inputs = {f"f_fb[{i + 1}]": value for i, value in enumerate(f_fb)}
    python, native = (logged_run_errors(path, inputs, int(step))
                      for path in native_builds["LineTrajectory"])
    assert python and native == python


@pytest.mark.filterwarnings("ignore:invalid value:RuntimeWarning")  # the Python build's inf * 0
@pytest.mark.parametrize("parameters, steps", [
    ({"profile": CUBIC, "length": 1e300, "duration": 1e-9}, 0),  # v_d = [nan, nan, nan]
    # s(t + h) overflows at t = 23.8 s (u has every sign): the meter's advance refuses it
    ({**LINE, "profile": POLYNOMIAL, "start_time": 0.0, "duration": 30.0,
      "coefficient[7]": 1e300}, 40)])
def test_an_overflowing_line_gets_the_pythonfmu_builds_message(native_builds, parameters,
                                                               steps):
    python, native = (logged_run_errors(path, {}, steps, parameters, step=1.0)
                      for path in native_builds["LineTrajectory"])
    assert python and native == python


def test_block_array_str_is_numpys_str(native_builds, tmp_path):
    """The native runtime's numpy str() of a float vector, called in the built library,
    over vectors of one to three entries of every magnitude, signed zeros, subnormals and
    non-finite values."""
    native = native_builds["LineTrajectory"][1]
    with zipfile.ZipFile(native) as archive:
        library = archive.extract("binaries/linux64/LineTrajectory.so", tmp_path)
    function = ctypes.CDLL(library).block_array_str
    function.argtypes = [ctypes.c_int, ctypes.POINTER(ctypes.c_double), ctypes.c_char_p,
                         ctypes.c_size_t]
    special = [0.0, -0.0, NAN, INF, -INF, 1.0, -1.0, 0.1, 1 / 3, 1e-5, 1e8, 123456.789,
               1e100, 1e-300, 5e-324, 0.12345678, 0.123456785, 2.5, 1e7, 99999999.5, 1e-4,
               1000.0, 1001.0, 9.999999999]
    rng = np.random.default_rng(5)
    for trial in range(1500):
        n = int(rng.integers(1, 4))
        kind = trial % 3
        if kind == 0:
            values = rng.choice(special, size=n)
        elif kind == 1:
            values = rng.normal(size=n) * 10.0 ** rng.integers(-8, 12, size=n)
        else:
            values = np.round(rng.normal(size=n) * 10.0 ** rng.integers(-3, 5),
                              rng.integers(0, 10))
        if rng.random() < 0.5:
            values[rng.integers(0, n)] = rng.choice([NAN, INF, -INF])
        buffer = ctypes.create_string_buffer(256)
        function(n, values.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), buffer, 256)
        assert buffer.value.decode() == str(values), values.tolist()


def test_the_profile_integer_reads_and_refuses_as_in_the_pythonfmu_build(native_builds,
                                                                        tmp_path):
    """The Integer parameter: set and read back in initialisation; refused when fixed, and
    the value references of Reals refused (an output read, a parameter set), with the
    Python build's messages."""
    seen = []
    for k, path in enumerate(native_builds["LineTrajectory"]):
        messages = []
        fmu, references = fmi2_in_initialization(path, tmp_path / str(k), messages, "line")
        fmu.setInteger([references["profile"]], [POLYNOMIAL])
        read = fmu.getInteger([references["profile"]])
        fmu.exitInitializationMode()
        for call, arguments in ((fmu.setInteger, ([references["profile"]], [CUBIC])),
                                (fmu.getInteger, ([references["x_d[1]"]],)),
                                (fmu.setInteger, ([references["length"]], [1]))):
            with contextlib.suppress(Exception):  # OK (Python) or fmi2Error (native)
                call(*arguments)
        fmu.terminate()
        fmu.freeInstance()
        seen.append((read, messages))
    assert seen[0][0] == [POLYNOMIAL] and len(seen[0][1]) == 3
    assert seen[1] == seen[0]


def test_surface_probe_with_the_native_trajectory_is_the_python_run(native_builds):
    """The polynomial profile, and the same with the native surface too: no Python FMU."""
    python = scenario_runs("surface-probe", {"trajectory": native_builds["LineTrajectory"]})
    assert np.ptp(python["trajectory.s"]) > 0.0
    scenario_runs("surface-probe", {"trajectory": native_builds["LineTrajectory"],
                                    "surface": native_builds["CompliantSurface"]})


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["force-case2", "ider-2rpr"])
def test_whole_line_scenarios_with_the_native_trajectory_are_the_python_runs(native_builds,
                                                                            scenario):
    """The trapezoidal profile with its cruise (force control, 5 kHz, the whole run) and
    Ider's polynomial through the singularity at 0.55 s (10 kHz, to 0.7 s). No scenario
    uses the cubic profile."""
    python = scenario_runs(scenario, {"trajectory": native_builds["LineTrajectory"]},
                           0.7 if scenario == "ider-2rpr" else None)
    assert np.ptp(python["trajectory.s"]) > 0.0


# ---------------------------------------------------------------------- both
def energies_around_a_saved_state(path, parameters: dict, feedback: list, folder) -> list:
    """The energy over 60 steps of 10 ms after a state saved at 0.3 s: run on, restored and
    run again, serialized into a new instance and run again (each the same, bit for bit,
    with nothing logged)."""
    n = np.arange(90)
    runs = saved_state_runs(path, folder, {f: np.sin(0.1 * n + j) for j, f in enumerate(feedback)},
                            ["virtual_energy"], 1e-2, 30, parameters)
    assert runs.restored == runs.straight and runs.other == runs.straight
    assert runs.errors == []
    return [row[0] for row in runs.straight]


@pytest.mark.parametrize("name, parameters, feedback", [
    ("SineTrajectory", {"amplitude": 0.3, "omega": 4.0}, ["f_fb"]),
    ("LineTrajectory", {**LINE, **LINE_PROFILES["trapezoidal"]}, ["f_fb[1]", "f_fb[3]"])])
def test_a_saved_state_restores_the_energy_as_in_the_pythonfmu_build(native_builds, tmp_path,
                                                                      name, parameters,
                                                                      feedback):
    """The meter is the sources' state: restored as the Python build restores it."""
    python, native = (energies_around_a_saved_state(path, parameters, feedback, tmp_path / k)
                      for k, path in zip(("python", "native"), native_builds[name]))
    assert np.ptp(python) > 0.0
    assert_same(np.array(native), np.array(python))
