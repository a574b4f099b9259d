"""Native C twins of the flexible link's PD controllers, TipPDController and
HubPDController (issue 17): the pythonfmu builds' numbers, logged messages and scenario
runs."""
from __future__ import annotations

import numpy as np
import pytest

from orchestrator.build.host_loader import compiler
from orchestrator.core.errors import SimulationError
from orchestrator.core.master import Master
from orchestrator.scenarios import get

from native_support import drive, instance_in_initialization, logged_errors, ports

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")
#: The issue's bound, aimed at. Measured: 0 (bit for bit) everywhere below: the C
#: evaluates the same products and sums in the same order as the Python components.
RTOL, ATOL = 1e-12, 1e-15
NAN, INF = float("nan"), float("inf")


def outputs_by_name(path, rows: np.ndarray) -> dict:
    """The columns of :func:`drive`'s result by output name."""
    return dict(zip(ports(path, "output"), rows.T))


def rich_inputs(seed: int) -> np.ndarray:
    """400 rows of four inputs of either sign, each row scaled by 1e-6 .. 1e6."""
    rng = np.random.default_rng(seed)
    return rng.normal(size=(400, 4)) * 10.0 ** rng.uniform(-6.0, 6.0, size=(400, 1))


def test_tip_pd_gives_the_pythonfmu_builds_numbers(native_builds):
    Kp, Kd = 42.5, 3.25
    inputs = rich_inputs(17)
    runs = [drive(p, {"Kp": Kp, "Kd": Kd}, inputs) for p in native_builds["TipPDController"]]
    python, native = (outputs_by_name(native_builds["TipPDController"][0], r) for r in runs)
    x_d, v_d, y, v_e = inputs.T
    proportional, derivative = Kp * (x_d - y), Kd * (v_d - v_e)
    # both terms matter, and often cancel in part (the sum rounds the most there)
    assert np.count_nonzero(proportional * derivative < 0) > 100
    assert np.count_nonzero(python["tau"] > 0) > 100 and np.count_nonzero(python["tau"] < 0) > 100
    assert np.array_equal(python["error"], x_d - y)
    for name in ("tau", "error"):
        assert np.allclose(native[name], python[name], rtol=RTOL, atol=ATOL), \
            (name, np.abs(native[name] - python[name]).max())


def test_hub_pd_gives_the_pythonfmu_builds_numbers(native_builds):
    Kp, Kd, L = 20.0, 4.5, 0.75
    inputs = rich_inputs(18)
    runs = [drive(p, {"Kp": Kp, "Kd": Kd, "L": L}, inputs)
            for p in native_builds["HubPDController"]]
    python, native = (outputs_by_name(native_builds["HubPDController"][0], r) for r in runs)
    x_d, v_d, theta, theta_dot = inputs.T
    proportional, derivative = Kp * (x_d / L - theta), Kd * (v_d / L - theta_dot)
    assert np.count_nonzero(proportional * derivative < 0) > 100
    assert np.count_nonzero(python["tau"] > 0) > 100 and np.count_nonzero(python["tau"] < 0) > 100
    assert np.array_equal(python["error"], x_d / L - theta)  # the L of the parameters
    for name in ("tau", "error"):
        assert np.allclose(native[name], python[name], rtol=RTOL, atol=ATOL), \
            (name, np.abs(native[name] - python[name]).max())


#: Out of range, NaN, infinite, two at once (the first is reported). The components' own
#: checks (Kp, Kd finite and >= 0; L finite and > 0) are the declared ranges or weaker
#: (L >= 1e-6), so the ranges are what refuses a parameter, before the build.
BAD_PARAMETERS = [
    ("TipPDController", {"Kp": -1.0}), ("TipPDController", {"Kd": NAN}),
    ("TipPDController", {"Kp": INF}), ("TipPDController", {"Kd": -INF}),
    ("TipPDController", {"Kd": -0.5, "Kp": -2.0}),
    ("HubPDController", {"L": 0.0}), ("HubPDController", {"L": 1e-7}),
    ("HubPDController", {"L": NAN}), ("HubPDController", {"Kd": -1e-300}),
    ("HubPDController", {"Kp": INF}), ("HubPDController", {"L": -1.0, "Kp": -1.0})]


@pytest.mark.parametrize("name, values", BAD_PARAMETERS)
def test_bad_parameters_get_the_pythonfmu_builds_message(native_builds, name, values):
    python, native = (logged_errors(path, values) for path in native_builds[name])
    assert len(python) == 1 and "is out of range" in python[0] and native == python


def step_errors(path, parameters: dict, inputs: dict) -> list:
    """What the FMU logs with status Error in a first step from the ``inputs`` (the step
    must fail)."""
    with instance_in_initialization(path, parameters) as instance:
        instance.exit_initialization_mode()
        u = instance.transfer(list(inputs))
        u.values[:] = list(inputs.values())
        instance.set_reals(u)
        with pytest.raises(SimulationError):
            instance.do_step(0.0, 1e-3)
        return [text for status, _, text in instance.messages if status >= 3]


#: Non-finite inputs (the first in the order of the ports is named), and finite ones
#: whose outputs overflow: one output, both (", and 1 more"), a NaN (inf - inf).
BAD_INPUTS = [
    ("TipPDController", {}, {"x_d": NAN}), ("TipPDController", {}, {"v_e": -INF}),
    ("TipPDController", {}, {"y": NAN, "v_d": INF}),
    ("TipPDController", {"Kp": 1e308}, {"x_d": 10.0}),
    ("TipPDController", {}, {"x_d": 1e308, "y": -1e308}),
    ("TipPDController", {}, {"x_d": 1e308, "y": -1e308, "v_d": -1e308, "v_e": 1e308}),
    ("HubPDController", {}, {"theta": NAN}), ("HubPDController", {}, {"theta_dot": -INF}),
    ("HubPDController", {"Kd": 1e300}, {"v_d": 1e10}),
    ("HubPDController", {"L": 1e-6}, {"x_d": 1e303})]


@pytest.mark.parametrize("name, parameters, inputs", BAD_INPUTS)
def test_bad_inputs_get_the_pythonfmu_builds_message(native_builds, name, parameters, inputs):
    python, native = (step_errors(path, parameters, inputs) for path in native_builds[name])
    assert len(python) == 1 and "is not finite" in python[0] and native == python


def scenario_runs(scenario: str, component: str, fmu: str, builds: dict,
                  stop: float = None) -> dict:
    """``label -> (results, error or None)`` of ``scenario`` with its ``component`` the
    pythonfmu or the native build of ``fmu`` (a run the FMUs stop keeps its results)."""
    runs = {}
    for label, path in zip(("python", "native"), builds[fmu]):
        system = get(scenario).system()
        if stop is not None:
            system.stop = stop
        system.replace(component, str(path))
        try:
            runs[label] = Master(system.resolve()).run(), None
        except SimulationError as failure:
            runs[label] = failure.results, failure
    return runs


def assert_the_same_run(runs: dict) -> None:
    (python, _), (native, _) = runs["python"], runs["native"]
    assert python.names == native.names and np.array_equal(python.time, native.time)
    for column, name in enumerate(python.names):
        assert np.allclose(native.data[:, column], python.data[:, column], rtol=RTOL,
                           atol=ATOL), (name, np.abs(native.data[:, column]
                                                     - python.data[:, column]).max())


def test_flexlink_nopc_with_the_native_tip_pd_is_the_python_run(native_builds):
    """The unstable loop: the plant stops both runs at the same step, with the same
    message, and everything until then agrees."""
    runs = scenario_runs("flexlink-nopc", "pd", "TipPDController", native_builds)
    assert_the_same_run(runs)
    (python, python_error), (_, native_error) = runs["python"], runs["native"]
    assert python_error is not None and python_error.component == "plant"
    assert str(native_error) == str(python_error) and len(python.time) > 1000
    assert np.abs(python["pd.tau"]).max() > 100.0  # the PD drove the divergence


def test_flexlink_hubpd_with_the_native_hub_pd_is_the_python_run(native_builds):
    """The first 2 s of the collocated loop (the full 20 s: ~30 s for the two runs)."""
    runs = scenario_runs("flexlink-hubpd", "pd", "HubPDController", native_builds, stop=2.0)
    assert runs["python"][1] is None and runs["native"][1] is None
    assert_the_same_run(runs)
    python = runs["python"][0]
    assert python.time[-1] == pytest.approx(2.0) and np.abs(python["pd.tau"]).max() > 0.1
