"""The native AnthropomorphicArm against the Python one: the generated C
(components/native/arm_generated.c) against arm_generated.py, the hand-written C
(components/native/arm_*.c) against components/arm, and the native FMU against the
pythonfmu build."""
from __future__ import annotations

import ctypes
import inspect
import math
from pathlib import Path

import numpy as np
import pytest

from components.arm import (
    AnthropomorphicArm,
    ArmParameters,
    Payload,
    WorkspaceError,
    arm_generated,
)
from native_support import (c_library, call, drive, logged_errors, ports, python_repr,
                            restored_runs, step_errors)
from orchestrator.build.host_loader import compiler

NATIVE = Path(__file__).resolve().parents[2] / "components" / "native"
#: The C files of the arm, compiled together for ctypes.
SOURCES = ("arm_generated", "arm_model", "arm_payload", "arm_inverse_kinematics",
           "python_hypot", "arm_integrator", "checks", "dense", "singular_values", "jacobi_svd")
pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")
FUNCTIONS = ("position", "jacobian", "jacobian_rate", "mass_matrix", "coriolis_matrix",
             "gravity", "payload_mass_matrix", "payload_coriolis_matrix", "payload_gravity",
             "payload_regressor", "dynamics_terms")


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    return c_library(tmp_path_factory.mktemp("arm") / "arm.so",
                     [NATIVE / f"{s}.c" for s in SOURCES])


def test_generated_c_is_the_generated_python_on_random_points(library):
    """Every generated function and its lumped parameters at 200 random points (angles
    over several turns, rates of either sign, the link and payload parameters perturbed by
    up to 50 %, payload products of either sign): bit for bit (the printers write the same
    operations in the same order; C's sin, cos and pow are the ones Python's math calls)."""
    assert set(FUNCTIONS) == set(arm_generated.constants(tuple(range(35))))
    defaults = np.array(ArmParameters().link_tuple() + tuple(Payload().parameters()))
    rng = np.random.default_rng(17)
    checked = 0
    for _ in range(200):
        p = defaults * rng.uniform(0.5, 1.5, defaults.size) + rng.uniform(-0.1, 0.1, 35)
        constants = arm_generated.constants(tuple(p))
        states = [rng.uniform(-8.0, 8.0, 3) for _ in range(4)]
        for name in FUNCTIONS:
            k = np.array(constants[name])
            assert np.array_equal(call(library, f"arm_k_{name}", [p], k.size), k), name
            function = getattr(arm_generated, name)
            count = len(inspect.signature(function).parameters) - 1
            expected = np.asarray(function(*states[:count], tuple(k)), dtype=float).ravel()
            got = call(library, f"arm_{name}", states[:count] + [k], expected.size)
            assert np.array_equal(got, expected), (name, np.max(np.abs(got - expected)))
            checked += 1
    assert checked == 200 * len(FUNCTIONS)


class NativeArm:
    """components/native/arm_model.c's ArmModel of the default ArmParameters with Dv, Ds
    and the payload (mass, com, inertia) given; ``error`` the message of a refusal."""

    def __init__(self, library, Dv=(10.0, 10.0, 5.0), Ds=(15.0, 15.0, 8.0),
                 payload=(12.0, (0.0, 0.0, 0.0), (0.0475, 0.0475, 0.015))):
        self.library = library
        self.parameters = ctypes.create_string_buffer(8 * 64)
        self.handle = ctypes.create_string_buffer(8 * 256)
        self.error = ctypes.create_string_buffer(2048)
        library.arm_model_default_parameters(self.parameters)
        values = np.frombuffer(self.parameters, dtype=float, count=32)
        values[25:28], values[28:31] = Dv, Ds
        theta = np.zeros(10)
        mass, com, inertia = payload
        self.status = library.arm_payload_parameters(
            ctypes.c_double(mass), doubles(com), doubles(inertia), theta.ctypes.data_as(
                ctypes.c_void_p), python_repr, self.error, ctypes.c_size_t(2048))
        self.theta = theta
        library.arm_model_make(self.handle, self.parameters, theta.ctypes.data_as(ctypes.c_void_p))

    def message(self) -> str:
        return self.error.value.decode()

    def inverse_kinematics(self, x, max_condition=0.0):
        q = np.zeros(3)
        status = self.library.arm_inverse_kinematics(
            self.handle, doubles(x), ctypes.c_double(max_condition),
            q.ctypes.data_as(ctypes.c_void_p), python_repr, self.error, ctypes.c_size_t(2048))
        return status, q

    def substep_limit(self) -> float:
        self.library.arm_substep_limit.restype = ctypes.c_double
        return self.library.arm_substep_limit(self.handle)


def doubles(values):
    array = np.ascontiguousarray(values, dtype=float)
    return (ctypes.c_double * array.size)(*array)


def test_default_data_and_payload_are_pythons(library):
    """ArmParameters() and Payload.parameters() (here off its centre of mass) in C: the
    parameter tuple of the Python arm, bit for bit."""
    payload = Payload(12.0, (0.03, -0.02, 0.1), (0.0475, 0.0475, 0.015))
    arm = NativeArm(library, payload=(payload.mass, payload.com, payload.inertia))
    assert arm.status == 0
    parameters = np.frombuffer(arm.handle, dtype=float, count=35)
    python = AnthropomorphicArm(payload=payload)
    assert np.array_equal(parameters, python._p)
    assert np.array_equal(arm.theta, payload.parameters())


@pytest.mark.parametrize("inertia", [(1.0, 0.1, 0.1), (0.1, 0.3, 0.1), (0.0, 0.0, 0.1)])
def test_principal_moments_refusal_is_pythons(library, inertia):
    """The triangle inequality of Payload's principal moments, with its message."""
    arm = NativeArm(library, payload=(1.0, (0.0, 0.0, 0.0), inertia))
    with pytest.raises(ValueError) as error:
        Payload(1.0, (0.0, 0.0, 0.0), inertia)
    assert arm.status == -1 and arm.message() == str(error.value)


@pytest.mark.parametrize("Dv, Ds", [((10.0, 10.0, 5.0), (15.0, 15.0, 8.0)),
                                    ((0.0, 3.0, 1.0), (0.0, 150.0, 8.0)),
                                    ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))])
def test_substep_limit_is_pythons(library, Dv, Ds):
    """substep_limit (eigenvalues over the (q2, q3) grid; a frictionless joint takes the
    other branch, a frictionless arm has none): within 1e-14 relative (the singular values
    of the symmetric matrices against LAPACK's eigvalsh)."""
    python = AnthropomorphicArm(ArmParameters(Dv=Dv, Ds=Ds), Payload()).substep_limit
    native = NativeArm(library, Dv, Ds).substep_limit()
    assert native == python if math.isinf(python) else abs(native - python) <= 1e-14 * python


def test_python_hypot_is_math_hypot(library):
    """components/native/python_hypot.c: math.hypot bit for bit, at random points over
    magnitudes from subnormal to 1e300 (the C library's hypot differs from it in the last
    bit at about 0.6 % of them), and at zeros, infinities and NaN."""
    library.python_hypot.restype = ctypes.c_double
    library.python_hypot.argtypes = [ctypes.c_double, ctypes.c_double]
    rng = np.random.default_rng(3)
    points = rng.uniform(-1.0, 1.0, (100000, 2)) * 10.0 ** rng.uniform(-310, 300, (100000, 2))
    special = [(0.0, 0.0), (-0.0, 3.0), (math.inf, math.nan), (math.nan, 1.0), (5e-324, 0.0),
               (-math.inf, 2.0), (3.0, -4.0)]
    for x, y in list(map(tuple, points)) + special:
        got, expected = library.python_hypot(x, y), math.hypot(x, y)
        assert got == expected or (math.isnan(got) and math.isnan(expected)), (x, y)


def test_inverse_kinematics_is_pythons(library):
    """Random points around the arm (inside, outside and near the joint-1 axis), with and
    without a bound on the condition number: the same joints bit for bit, the same
    WorkspaceError messages."""
    python, native = AnthropomorphicArm(payload=Payload()), NativeArm(library)
    rng = np.random.default_rng(5)
    points = np.vstack([rng.uniform(-1.6, 1.6, (300, 3)), [[0.0, 0.0, 0.5], [1e-10, 0.0, 0.3],
                                                          [0.005, 0.0, 0.2]]])
    outcomes = set()
    for x in points:
        for bound in (None, 5.0):
            status, q = native.inverse_kinematics(x, bound or 0.0)
            try:
                expected = python.inverse_kinematics(x, max_condition=bound)
            except WorkspaceError as error:
                assert status == -1 and native.message() == str(error)
                outcomes.add(str(error).split(" m is ")[1][:10])
                continue
            assert status == 0
            assert np.array_equal(q, expected)
            outcomes.add("reached")
    assert outcomes == {"reached", "on the joi", "out of rea", "too close "}


#: Measured: q, q_dot and x bit for bit; v within 2.2e-16 (numpy's BLAS product J q_dot
#: against a plain sum), the condition number within 1.2e-15 (another SVD algorithm).
RTOL = 1e-12
START = (0.0, 0.5107190074142862, -1.4290801259655663)  # x0 = (1, 0, 0), elbow up


def forcing(steps: int, h: float, payload: Payload | None = None, seed: int = 17) -> np.ndarray:
    """tau, f_ext per step: the gravity torques of the start pose (of the arm with
    ``payload``, default none) plus swings of +-60 N m
    (the joints move and reverse, so the friction passes its linear part |q_d| < v_s and
    its saturation), a contact force switched on and off along x, with noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(steps) * h
    gravity = AnthropomorphicArm(payload=payload).gravity(START)
    tau = gravity + 60.0 * np.sin(9.0 * t[:, None] + np.array([0.0, 1.0, 2.0]))
    tau += rng.normal(scale=2.0, size=tau.shape)
    f = np.zeros((steps, 3))
    f[:, 0] = np.where(np.sin(13.0 * t) > 0.0, 80.0, 0.0)
    f[:, 1:] = rng.normal(scale=3.0, size=(steps, 2))
    return np.hstack([tau, f])


CASES = {  # parameters, step, the payload of the forcing
    "defaults": ({}, 1e-3, Payload()),
    # one substep asked, three taken (h > substep_limit); a payload off its centre
    "more substeps": ({"substeps": 1, "payload_com[1]": 0.03, "payload_com[2]": -0.02,
                       "payload_com[3]": 0.1, "Dv[3]": 0.0, "Ds[2]": 20.0, "x0[2]": 0.2},
                      5e-3, Payload()),
    "no payload": ({"payload_mass": 0.0, "payload_inertia[1]": 0.0, "payload_inertia[2]": 0.0,
                    "payload_inertia[3]": 0.0}, 2e-3, None),
}


@pytest.mark.parametrize("case", CASES)
def test_native_arm_is_the_python_build_over_a_run(native_builds, case):
    """Every output after each of 400 steps under the forcing above: within 1e-12 of
    max(1, |value|), the joints and the wrist point bit for bit. The run exercises the
    model: every joint moves and reverses, the friction sees velocities below and far
    above v_s."""
    python, native = native_builds["AnthropomorphicArm"]
    assert ports(python, "input") == ["tau[1]", "tau[2]", "tau[3]", "f_ext[1]", "f_ext[2]",
                                      "f_ext[3]"]
    parameters, h, payload = CASES[case]
    u = forcing(400, h, payload)
    expected, got = drive(python, parameters, u, h), drive(native, parameters, u, h)
    assert expected.shape == got.shape == (400, len(ports(python, "output")))
    assert np.max(np.abs(got - expected) / np.maximum(1.0, np.abs(expected))) <= RTOL
    column = dict(zip(ports(python, "output"), expected.T))
    exact = [i for i, name in enumerate(column) if name[0] in "qx"]
    assert np.array_equal(got[:, exact], expected[:, exact])  # the state: bit for bit
    for i in (1, 2, 3):
        speed = column[f"q_dot[{i}]"]
        assert np.ptp(column[f"q[{i}]"]) > 1e-3 and speed.min() < 0.0 < speed.max()
        assert np.min(np.abs(speed)) < 0.005 < np.max(np.abs(speed)) / 10


@pytest.mark.parametrize("values", [
    {"Dv[1]": -1.0}, {"Ds[3]": float("inf")}, {"payload_mass": float("nan")},
    {"payload_com[2]": float("inf")}, {"payload_inertia[1]": -0.1}, {"substeps": 0},
    {"payload_inertia[1]": 1.0}, {"payload_inertia[3]": 0.1, "payload_mass": 0.0},
    {"x0[1]": 0.0}, {"x0[1]": 3.0, "x0[3]": -1.0}, {"x0[1]": 0.005, "x0[3]": 0.2},
])
def test_bad_parameters_log_the_python_builds_messages(native_builds, values):
    """Ranges (the runtime), the payload's principal-moments check and the inverse
    kinematics of x0 (on the joint-1 axis, out of reach) with the context the Python build
    adds."""
    python, native = native_builds["AnthropomorphicArm"]
    expected = logged_errors(python, values)
    assert expected and logged_errors(native, values) == expected


@pytest.mark.parametrize("parameters, scale", [({"Ds[2]": 1e6}, 1.0), ({}, 1e200)])
def test_failed_steps_log_the_python_builds_messages(native_builds, parameters, scale):
    """A step that needs more than MAX_SUBSTEPS sub-steps (a huge static friction) and a
    state that overflows (huge torques) fail with the Python build's words."""
    python, native = native_builds["AnthropomorphicArm"]
    u = forcing(20, 2e-3, Payload()) * scale
    expected = step_errors(python, parameters, u, 2e-3)
    assert expected and step_errors(native, parameters, u, 2e-3) == expected


def test_non_finite_inputs_fail_the_step(native_builds):
    """A NaN torque fails both builds' step, naming the input and printing the vector as
    numpy does (block_finite_vector)."""
    u = forcing(20, 2e-3, Payload())
    u[5:, 1] = np.nan
    python, native = native_builds["AnthropomorphicArm"]
    expected = step_errors(python, {}, u, 2e-3)
    got = step_errors(native, {}, u, 2e-3)
    assert "input tau = [" in expected[0] and expected[0].endswith("] is not finite")
    assert got == expected[:1]


def test_a_saved_state_restores_the_run_bit_for_bit(native_builds):
    """The arm's state saved after 10 steps: the 30 steps after it the same, bit for bit,
    straight on, restored, and serialized into a second instance."""
    native = native_builds["AnthropomorphicArm"][1]
    straight, restored, other = restored_runs(native, {}, forcing(40, 2e-3, Payload()), 2e-3, 10)
    assert np.ptp(straight[:, 0:3], axis=0).min() > 0.0
    assert np.array_equal(restored, straight) and np.array_equal(other, straight)
