"""Native C builds of the trajectory sources (issue 17): SineTrajectory gives the pythonfmu
build's outputs (the motion, the virtual power and the energy its meter accumulates over
the steps), logs its messages for bad parameters and a non-finite virtual feedback, and
runs flexlink-pc as the Python build does."""
from __future__ import annotations

import contextlib

import numpy as np
import pytest

from orchestrator.build.host_loader import compiler
from orchestrator.core.errors import SimulationError
from orchestrator.core.master import Master
from orchestrator.scenarios import get

from native_support import drive, instance_in_initialization, logged_errors

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")
#: The tolerance the tests hold the builds to; measured: equal bit for bit (the same
#: libm sin and cos, the same products and sums in the same order).
RTOL, ATOL = 1e-12, 1e-15
NAN, INF = float("nan"), float("inf")


def assert_same(native: np.ndarray, python: np.ndarray) -> None:
    assert native.shape == python.shape
    assert np.allclose(native, python, rtol=RTOL, atol=ATOL), np.abs(native - python).max()


def logged_input_errors(path, inputs: dict, step: bool) -> list:
    """What the FMU logs with status Error when, after initialisation with the default
    parameters, the ``inputs`` are set and then the outputs read (``step`` False) or a
    step made (``step`` True)."""
    with instance_in_initialization(path, {}) as instance:
        instance.exit_initialization_mode()
        u = instance.transfer(list(inputs))
        u.values[:] = list(inputs.values())
        instance.set_reals(u)
        with contextlib.suppress(SimulationError):  # logged (Python) or also returned (native)
            if step:
                instance.do_step(0.0, 1e-3)
            else:
                instance.get_reals(instance.transfer(["virtual_power"]))
        return [text for status, _, text in instance.messages if status >= 3]


# ---------------------------------------------------------------------- SineTrajectory
SINE_OUTPUTS = ["x_d", "v_d", "a_d", "virtual_power", "virtual_energy"]  # description order


@pytest.mark.parametrize("parameters", [
    {"amplitude": -0.35, "omega": 2.7, "phase": 0.4, "offset": 0.05},
    {"amplitude": 0.1, "omega": 1.0},  # the paper's x_d = 0.1 sin(t)
    {"amplitude": 0.2, "omega": 0.0, "phase": 1.1, "offset": -0.3}])  # at rest: no energy
def test_sine_trajectory_gives_the_pythonfmu_builds_numbers(native_builds, parameters):
    """Several periods at 5 ms with a virtual feedback of either sign: every output after
    every step."""
    rng = np.random.default_rng(17)
    f_fb = (3.0 * np.sin(np.arange(2000) * 0.013) + rng.normal(scale=1.0, size=2000))[:, None]
    python, native = (drive(p, parameters, f_fb, step=5e-3)
                      for p in native_builds["SineTrajectory"])
    assert_same(native, python)
    v_d, power, energy = (python[:, SINE_OUTPUTS.index(n)] for n in
                          ("v_d", "virtual_power", "virtual_energy"))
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
    python, native = (logged_input_errors(path, {"f_fb": value}, step)
                      for path in native_builds["SineTrajectory"])
    assert python and native == python


def scenario_runs(scenario: str, component: str, builds, stop: float):
    """``scenario`` until ``stop`` with ``component`` from each of ``builds`` (pythonfmu,
    native): the two results."""
    runs = []
    for path in builds:
        system = get(scenario).system()
        system.stop = stop
        system.replace(component, str(path))
        runs.append(Master(system.resolve()).run())
    python, native = runs
    assert python.names == native.names
    assert_same(native.data, python.data)
    return python


def test_flexlink_pc_with_the_native_source_is_the_python_run(native_builds):
    """The first 2 s of flexlink-pc (the whole run is the slow test below): the source's
    virtual feedback is the two-port's left force, and its energy moves."""
    python = scenario_runs("flexlink-pc", "source", native_builds["SineTrajectory"], 2.0)
    assert np.ptp(python["source.virtual_energy"]) > 0.0


@pytest.mark.slow
def test_the_whole_flexlink_pc_run_with_the_native_source_is_the_python_run(native_builds):
    python = scenario_runs("flexlink-pc", "source", native_builds["SineTrajectory"],
                           get("flexlink-pc").system().stop)
    assert python.time[-1] == pytest.approx(20.0)
