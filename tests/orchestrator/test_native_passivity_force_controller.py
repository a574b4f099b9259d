"""The native PassivityForceController FMU (fmus/native/passivity_force_controller_fmu.c:
components/native/force_control.c on the arm's C twin) against the pythonfmu build: the
outputs of every sample in the three payload modes, the messages for bad parameters and
failed samples, and the force scenario with the native arm and controller."""
from __future__ import annotations

import numpy as np
import pytest

from native_support import drive, logged_errors, ports, restored_runs, step_errors
from orchestrator.build.host_loader import compiler
from orchestrator.core.master import Master
from orchestrator.scenarios import get
from test_native_force_controller import inputs

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")
NAME = "PassivityForceController"
DT = 2e-3


def rows(samples=400) -> np.ndarray:
    """The inputs q, q_dot, f, x_d, v_d, a_d, f_d per sample (test_native_force_controller's
    sequence: the arm swinging about the start pose, a contact force on and off, a desired
    line)."""
    q, q_dot, f, x_d, x_d_dot, x_d_ddot, fd = inputs(samples)
    return np.hstack([q, q_dot, f, x_d, x_d_dot, x_d_ddot, fd[:, None]])


@pytest.mark.parametrize("mode", ["compensated", "uncompensated", "adaptive"])
def test_native_controller_is_the_python_build_over_a_run(native_builds, mode):
    """Every output after each of 400 samples: within 1e-12 of max(1, |value|)."""
    python, native = native_builds[NAME]
    assert ports(python, "input") == [f"{name}[{i}]" for name in ("q", "q_dot", "f", "x_d",
                                                                  "v_d", "a_d")
                                      for i in (1, 2, 3)] + ["f_d"]
    parameters = {"payload_mode": mode, "n[1]": 2.0, "n[2]": 0.1}
    u = rows()
    expected, got = drive(python, parameters, u, DT), drive(native, parameters, u, DT)
    assert expected.shape == got.shape == (400, len(ports(python, "output")))
    difference = np.abs(got - expected) / np.maximum(1.0, np.abs(expected))
    assert np.max(difference) <= 1e-12
    column = dict(zip(ports(python, "output"), expected.T))
    estimate = np.array([column[f"theta_hat[{i}]"] for i in range(1, 11)])
    assert np.ptp(estimate, axis=1).max() > 0.0 if mode == "adaptive" else \
        np.ptp(estimate, axis=1).max() == 0.0
    assert np.ptp(column["tau[2]"]) > 10.0 and np.ptp(column["Df[1]"]) > 10.0


@pytest.mark.parametrize("values", [
    {"lambda1": 0.0}, {"n[2]": float("nan")}, {"dT": 0.0}, {"payload_mode": "known"},
    {"Gamma": float("inf")}, {"max_condition_number": 0.5},
    {"payload_inertia[3]": 0.1}, {"payload_inertia[1]": 0.5, "payload_mode": "adaptive"},
    {"n[1]": 0.0}, {"n[1]": 1e-13, "payload_mode": "uncompensated"},
])
def test_bad_parameters_log_the_python_builds_messages(native_builds, values):
    """Ranges and choices (the runtime), the known payload's principal moments (checked in
    every mode) and the plane normal's norm, with the context the Python build adds."""
    python, native = native_builds[NAME]
    expected = logged_errors(python, values)
    assert expected and logged_errors(native, values) == expected


def failing(column: str, value: float) -> np.ndarray:
    u = rows(20)
    u[5:, column] = value
    return u


@pytest.mark.parametrize("parameters, u, h", [
    ({}, failing(9, 2.0), DT),                      # x_d out of reach
    ({}, failing(9, 0.0), DT),                      # x_d on the joint-1 axis
    ({"max_condition_number": 6.0}, failing(9, 1.3), DT),  # x_d too close to a singularity
    ({}, failing(2, 1e-7), DT),                     # q nearly stretched out: cond(J) 5e7
    ({}, failing(18, np.nan), DT),                  # f_d not finite
    ({}, rows(20), 1e-3),                           # h differs from dT
])
def test_failed_samples_log_the_python_builds_messages(native_builds, parameters, u, h):
    """The desired pose's checks (at the time of the sample), the condition number at
    the measured q, a non-finite f_d and a step other than dT fail with the Python build's
    words. (At an exactly singular q, q3 = 0, both refuse the sample but the condition
    number they print differs, 3.2e16 against 4.9e16: sigma_min is rounding there, and
    the two SVD algorithms round differently.)"""
    python, native = native_builds[NAME]
    expected = step_errors(python, parameters, u, h)
    assert expected and step_errors(native, parameters, u, h) == expected


def test_force_case1a_with_the_native_arm_and_controller_is_the_python_run(native_builds):
    """force-case1a over its first 0.5 s (the approach, the contact and the start of the
    motion along the plane; 2500 steps of 0.2 ms, the controller at 2 ms) with the arm
    and the controller swapped for their native builds: every recorded column within
    1e-12 of max(1, |value|)."""
    runs = {}
    for index, label in enumerate(("python", "native")):
        system = get("force-case1a").system()
        system.stop = 0.5
        system.replace("arm", str(native_builds["AnthropomorphicArm"][index]))
        system.replace("controller", str(native_builds[NAME][index]))
        runs[label] = Master(system.resolve()).run()
    python, native = runs["python"], runs["native"]
    assert python.names == native.names
    assert python.time[-1] == pytest.approx(0.5)
    scale = np.maximum(1.0, np.abs(python.data))
    assert np.max(np.abs(native.data - python.data) / scale) <= 1e-12
    assert python["surface.f[1]"].max() > 40.0


def test_a_saved_state_restores_the_run_bit_for_bit(native_builds):
    """The adaptive controller's state (the committed and the pending sample) saved after
    10 samples: the 30 samples after it the same, bit for bit, straight on, restored, and
    serialized into a second instance."""
    native = native_builds[NAME][1]
    straight, restored, other = restored_runs(native, {"payload_mode": "adaptive"}, rows(40),
                                              DT, 10)
    assert np.ptp(straight[:, -10:], axis=0).max() > 0.0  # the estimate moves
    assert np.array_equal(restored, straight) and np.array_equal(other, straight)
