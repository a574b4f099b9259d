"""components/native/force_control.c against components/force_control.py: the native twin
of the PassivityForceController's algorithm, sample by sample.

The C controller is given the Python arm's functions through its ForceControlArm (ctypes
callbacks): what is compared is the controller's own algorithm, with the arm's numbers
the same on both sides. The native FMU, on the arm's C twin (arm_force_control.c), is
tested in test_native_passivity_force_controller.py.
"""
from __future__ import annotations

import ctypes
from pathlib import Path

import numpy as np
import pytest

from components.arm import AnthropomorphicArm, Payload
from components.force_control import PassivityForceController
from orchestrator.build.host_loader import compiler

from native_support import c_library

NATIVE = Path(__file__).resolve().parents[2] / "components" / "native"
SOURCES = [NATIVE / f"{name}.c" for name in ("force_control", "checks", "dense",
                                                    "singular_values", "jacobi_svd")]
pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")
#: Measured agreement (numpy's BLAS products and the C sums of three or ten products may
#: round differently in the last place); the issue asks 1e-9 relative.
RTOL, ATOL = 1e-12, 1e-12
P = 10
EPS = np.finfo(float).eps
FMU_PAYLOAD = Payload(12.0, (0.0, 0.0, 0.0), (0.0475, 0.0475, 0.015))
START = (0.0, 0.5107190074142862, -1.4290801259655663)  # the FMU's start q: wrist at [1 0 0]

Vector3 = ctypes.c_double * 3
Double = ctypes.POINTER(ctypes.c_double)


class Controller(ctypes.Structure):
    _fields_ = [("lambda1", ctypes.c_double), ("lambda2", ctypes.c_double),
                ("kD", ctypes.c_double), ("normal", Vector3), ("dT", ctypes.c_double),
                ("adaptive", ctypes.c_int), ("gamma_inverse", ctypes.c_double),
                ("max_condition_number", ctypes.c_double)]


class State(ctypes.Structure):
    _fields_ = [("force_integral", Vector3), ("theta_hat", ctypes.c_double * P),
                ("samples", ctypes.c_long)]


OUTPUT_FIELDS = ("tau", "e", "theta_hat", "Dx", "Df", "r", "r_dot", "s", "q_r_dot",
                 "q_r_ddot", "x", "x_dot", "force_integral")


class Output(ctypes.Structure):
    _fields_ = [(name, ctypes.c_double * (P if name == "theta_hat" else 3))
                for name in OUTPUT_FIELDS] + [("condition_number", ctypes.c_double)]


def _function(arguments):
    return ctypes.CFUNCTYPE(None, ctypes.c_void_p, *[Double] * arguments)


ARM_FUNCTIONS = (("forward_kinematics", 2), ("jacobian", 2), ("jacobian_rate", 3),
                 ("mass_matrix", 2), ("coriolis_matrix", 3), ("gravity", 2),
                 ("smooth_friction", 2), ("payload_regressor", 5))


class Arm(ctypes.Structure):
    _fields_ = [("model", ctypes.c_void_p)] + [(name, _function(arguments))
                                               for name, arguments in ARM_FUNCTIONS]


def python_arm(arm: AnthropomorphicArm) -> Arm:
    """The ForceControlArm of the Python ``arm``: kinematics and regressor of the arm, the
    dynamics of its links alone (as PassivityForceController uses them)."""
    links = arm.without_payload()
    owners = {"forward_kinematics": arm, "jacobian": arm, "jacobian_rate": arm,
              "payload_regressor": arm}

    def callback(name, arguments):
        method = getattr(owners.get(name, links), name)

        def call(model, *pointers):
            values = [np.ctypeslib.as_array(p, shape=(3,)).copy() for p in pointers[:-1]]
            result = np.asarray(method(*values), dtype=float).ravel()
            np.ctypeslib.as_array(pointers[-1], shape=result.shape)[:] = result
        return _function(arguments)(call)

    return Arm(None, *[callback(name, arguments) for name, arguments in ARM_FUNCTIONS])


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    return compiled(tmp_path_factory.mktemp("force_control") / "force_control.so")


def compiled(path: Path) -> ctypes.CDLL:
    """The controller's C files compiled into the library ``path``, loaded."""
    lib = c_library(path, SOURCES)
    lib.force_control_make.argtypes = [ctypes.POINTER(Controller)] + [ctypes.c_double] * 3 + [
        Double, ctypes.c_double, ctypes.c_int, ctypes.c_double, ctypes.c_double]
    lib.force_control_evaluate.argtypes = [ctypes.POINTER(Controller), ctypes.POINTER(Arm),
                                           ctypes.POINTER(State)] + [Double] * 6 + [
        ctypes.c_double, ctypes.POINTER(Output), ctypes.POINTER(State)]
    return lib


def doubles(values) -> Double:
    array = np.ascontiguousarray(values, dtype=float).ravel()
    return (ctypes.c_double * array.size)(*array)


def native_controller(library, mode, normal=(1.0, 0.0, 0.0)):
    """The C controller of the FMU's default parameters: (status, controller)."""
    controller = Controller()
    status = library.force_control_make(ctypes.byref(controller), 200.0, 0.2, 400.0,
                                        doubles(normal), 2e-3, int(mode == "adaptive"), 0.02,
                                        1e6)
    return status, controller


def fmu_controller(mode, normal=(1.0, 0.0, 0.0)):
    """The Python controller as fmus/passivity_force_controller_fmu.py builds it with its
    default parameters."""
    arm = AnthropomorphicArm(payload=FMU_PAYLOAD if mode == "compensated" else None)
    return PassivityForceController(arm, 200.0, 0.2, 400.0, 0.0, normal, 2e-3, mode,
                                    Gamma=0.02 if mode == "adaptive" else None,
                                    max_condition_number=1e6)


def inputs(samples=400, seed=17):
    """q, q_dot, f, x_d, x_d_dot, x_d_ddot, fd per sample: the arm swinging about the FMU's
    start pose (velocities through zero, so the smooth friction sees both its linear part
    |q_r_dot| < v_s and its saturation), a contact force on and off around 50 N along n,
    a desired line with its derivatives, a changing desired force."""
    rng = np.random.default_rng(seed)
    t = np.arange(samples) * 2e-3
    phase = np.array([0.0, 1.0, 2.0])
    q = np.array(START) + 0.05 * np.sin(7.0 * t[:, None] + phase)
    q_dot = 0.35 * np.cos(7.0 * t[:, None] + phase) + rng.normal(scale=1e-3, size=(samples, 3))
    f = np.zeros((samples, 3))
    f[:, 0] = np.maximum(0.0, 50.0 + 40.0 * np.sin(11.0 * t) + rng.normal(scale=5.0, size=samples))
    f[:, 1:] = rng.normal(scale=0.5, size=(samples, 2))
    x_d = np.array([1.0, 0.0, 0.0]) + np.outer(0.15 * t / t[-1], [0.0, 0.0, 1.0])
    x_d_dot = np.tile([0.0, 0.0, 0.15 / t[-1]], (samples, 1)) + rng.normal(scale=1e-3,
                                                                         size=(samples, 3))
    x_d_ddot = rng.normal(scale=0.1, size=(samples, 3))
    fd = 50.0 + 5.0 * np.sin(3.0 * t)
    return q, q_dot, f, x_d, x_d_dot, x_d_ddot, fd


def differences(native, python):
    """Every field of a native Output against a Python ControllerOutput: the largest
    excess over the tolerance (<= 0 when within it) and the largest relative difference."""
    excess, relative = -np.inf, 0.0
    for name in OUTPUT_FIELDS + ("condition_number",):
        ours = np.array(getattr(native, name), dtype=float).ravel() \
            if name != "condition_number" else np.array([native.condition_number])
        theirs = np.asarray(getattr(python, name), dtype=float).ravel()
        scale = np.abs(theirs)
        if name == "condition_number":  # an SVD of another algorithm: eps cond(J) apart
            excess = max(excess, float(np.max(np.abs(ours - theirs) - 1e-12 * scale)))
            continue
        excess = max(excess, float(np.max(np.abs(ours - theirs) - (ATOL + RTOL * scale))))
        nonzero = scale > 1e-300
        if nonzero.any():
            relative = max(relative, float(np.max(np.abs(ours - theirs)[nonzero]
                                                   / scale[nonzero])))
    return excess, relative


@pytest.mark.parametrize("mode", ["compensated", "uncompensated", "adaptive"])
def test_every_sample_is_the_python_controllers(library, mode):
    """400 samples, each side committing its own state: every output and the next state."""
    python = fmu_controller(mode)
    status, controller = native_controller(library, mode)
    assert status == 0
    arm = python_arm(python.arm)
    state = State()
    for i, value in enumerate(python.theta_hat):  # the FMU's initial estimate
        state.theta_hat[i] = value
    rows = inputs()
    worst, friction_regimes, estimates = 0.0, set(), set()
    for k in range(len(rows[0])):
        q, q_dot, f, x_d, x_d_dot, x_d_ddot, fd = (row[k] for row in rows)
        expected, next_expected = python.evaluate(q, q_dot, f, x_d, x_d_dot, x_d_ddot, fd=fd)
        output, next_state = Output(), State()
        assert library.force_control_evaluate(
            ctypes.byref(controller), ctypes.byref(arm), ctypes.byref(state), doubles(q),
            doubles(q_dot), doubles(f), doubles(x_d), doubles(x_d_dot), doubles(x_d_ddot),
            fd, ctypes.byref(output), ctypes.byref(next_state)) == 0
        excess, relative = differences(output, expected)
        assert excess <= 0.0, (k, relative)
        assert np.allclose(next_state.force_integral, next_expected.force_integral,
                           rtol=RTOL, atol=ATOL)
        assert np.allclose(next_state.theta_hat, next_expected.theta_hat, rtol=RTOL, atol=ATOL)
        assert next_state.samples == next_expected.samples
        worst = max(worst, relative)
        friction_regimes |= {bool(v) for v in np.abs(expected.q_r_dot) < 0.005}
        estimates.add(tuple(expected.theta_hat))
        python.commit(next_expected)
        state = next_state
    assert friction_regimes == {True, False}  # both parts of tanh(v / v_s)
    assert (len(estimates) == len(rows[0])) == (mode == "adaptive")  # the law acts, or not
    assert worst < RTOL


def test_a_pose_near_a_singularity_is_refused_with_pythons_condition_number(library):
    """The stretched arm (q3 -> 0): cond(J) above the bound is refused by both, with the
    condition number the Python message prints (%g); below it, both evaluate. At q3 = 0
    (J singular in exact arithmetic) both condition numbers are rounding noise, about
    1 / eps, and differ: LAPACK's SVD and the Jacobi rotations round differently (the
    relative difference grows as eps cond: at cond 5e10 the fifth printed digit)."""
    python = fmu_controller("uncompensated")
    status, controller = native_controller(library, "uncompensated")
    assert status == 0
    arm, zero = python_arm(python.arm), np.zeros(3)
    refused = 0
    for q3 in (-1e-3, -1e-5, -1e-6, -1e-7, -1e-9, -1e-10, 0.0):
        q = np.array([0.1, 0.4, q3])
        output, next_state = Output(), State()
        native = library.force_control_evaluate(
            ctypes.byref(controller), ctypes.byref(arm), ctypes.byref(State()), doubles(q),
            doubles(zero), doubles(zero), doubles(python.arm.forward_kinematics(q)),
            doubles(zero), doubles(zero), 0.0, ctypes.byref(output), ctypes.byref(next_state))
        try:
            python.evaluate(q, zero, zero, python.arm.forward_kinematics(q), zero, zero)
        except ValueError as error:
            refused += 1
            assert native == -1
            expected = np.linalg.cond(python.arm.jacobian(q))
            if q3 == 0.0:
                assert output.condition_number > 1e15 and expected > 1e15
                continue
            assert abs(output.condition_number - expected) <= 64 * EPS * expected ** 2
            if expected < 1e9:  # then the printed digits are Python's
                assert f"Jacobian condition number {output.condition_number:g} at" in str(error)
        else:
            assert native == 0
    assert refused == 5  # all but the first two


def test_a_zero_normal_is_refused_as_in_python(library):
    assert native_controller(library, "compensated", normal=(1e-13, 0.0, 0.0))[0] == -1
    with pytest.raises(ValueError, match="plane normal n"):
        fmu_controller("compensated", normal=(1e-13, 0.0, 0.0))
    status, controller = native_controller(library, "compensated", normal=(3.0, 0.0, 4.0))
    assert status == 0 and list(controller.normal) == fmu_controller(
        "compensated", normal=(3.0, 0.0, 4.0)).normal.tolist()
