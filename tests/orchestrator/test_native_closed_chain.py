"""The native twin of the closed-chain models (issue 17): the C the derive scripts emit
(components/native/two_rpr_generated.c, five_bar_generated.c) against the numpy code
they emit from the same sympy expressions; the mechanisms (closed_chain_mechanism.c:
parameters, inverse kinematics, det A, stroke) and the constrained forward dynamics
(constrained_dynamics.c) against components/closed_chain; the native ClosedChainPlant
FMU against its pythonfmu build (a run, the messages, the ider scenarios)."""
from __future__ import annotations

import ctypes
import inspect
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from components.closed_chain import five_bar_generated, two_rpr_generated
from components.closed_chain.five_bar import FiveBarParameters
from components.closed_chain.forward_dynamics import ConstrainedDynamics
from components.closed_chain.mechanism import WorkspaceError
from components.closed_chain.mechanisms import make_mechanism, parameter_defaults
from components.closed_chain.two_rpr import TwoRPRParameters
from native_support import (c_library, call, drive, logged_errors, python_repr,
                            saved_state_runs, step_errors)
from orchestrator.build.host_loader import compiler
from orchestrator.core.fmu_interface import FmuInterface
from orchestrator.core.master import Master
from orchestrator.scenarios import get

NATIVE = Path(__file__).resolve().parents[2] / "components" / "native"
#: The C files of the closed-chain models, compiled together for ctypes.
SOURCES = ("two_rpr_generated", "five_bar_generated", "closed_chain_mechanism",
           "constrained_dynamics", "checks", "dense")
FUNCTIONS = ("task", "closure", "jacobian", "jacobian_rate", "jacobian_second_rate",
             "mass_matrix", "mass_matrix_rate", "bias", "bias_rate")
pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    return c_library(tmp_path_factory.mktemp("closed_chain") / "closed_chain.so",
                     [NATIVE / f"{s}.c" for s in SOURCES])


def pointer(array: np.ndarray):
    return np.ascontiguousarray(array, dtype=float).ctypes.data_as(ctypes.c_void_p)


MODELS = {  # prefix: (generated module, parameters in the generated order, joints)
    "two_rpr": (two_rpr_generated,
                lambda p: [getattr(p, n) for n in two_rpr_generated.PARAMETERS],
                TwoRPRParameters(), 5),
    "five_bar": (five_bar_generated, lambda p: list(p.as_tuple()), FiveBarParameters(), 4),
}


@pytest.mark.parametrize("prefix", MODELS)
def test_generated_c_is_the_generated_python_on_random_points(library, prefix):
    """Every generated function at 200 random states (angles over several turns, lengths
    and rates of either sign, parameters perturbed by up to 50 %): the C and the numpy code
    agree within 1e-12 of the entry's magnitude (at least 1); measured: bit for bit, as
    the printers write the same operations in the same order."""
    module, values, defaults, joints = MODELS[prefix]
    rng = np.random.default_rng(17)
    worst = 0.0
    for _ in range(200):
        p = np.array(values(defaults)) * rng.uniform(0.5, 1.5, len(values(defaults)))
        python_p = (SimpleNamespace(**dict(zip(module.PARAMETERS, p)))
                    if prefix == "two_rpr" else tuple(p))
        states = [rng.uniform(-4.0, 4.0, joints) for _ in range(3)]
        for name in FUNCTIONS:
            function = getattr(module, name)
            count = len(inspect.signature(function).parameters) - 1
            expected = np.asarray(function(*states[:count], python_p), dtype=float).ravel()
            got = call(library, f"{prefix}_{name}", states[:count] + [p], expected.size)
            scale = np.maximum(1.0, np.abs(expected))
            worst = max(worst, float(np.max(np.abs(got - expected) / scale)))
    assert worst <= 1e-12, worst


class Native:
    """A mechanism of closed_chain_mechanism.c, made from the values of its dataclass."""

    def __init__(self, library, name: str, values: dict):
        self.library = library
        library.mechanism_kind.restype = ctypes.c_void_p
        for function in ("mechanism_det_a", "mechanism_singularity_angle"):
            getattr(library, function).restype = ctypes.c_double
        self.kind = library.mechanism_kind(name.encode())
        self.handle = ctypes.create_string_buffer(4096)
        self.error = ctypes.create_string_buffer(2048)
        fields = {**parameter_defaults(name), **values}
        self.status = library.mechanism_make(self.handle, ctypes.c_void_p(self.kind),
                                             pointer(np.array(list(fields.values()))),
                                             python_repr, self.error, len(self.error))
        self.joints = 5 if name == "2rpr" else 4

    def message(self) -> str:
        return self.error.value.decode()

    def inverse_kinematics(self, x):
        eta = np.zeros(self.joints)
        status = self.library.mechanism_inverse_kinematics(
            self.handle, pointer(np.asarray(x, dtype=float)), eta.ctypes.data_as(ctypes.c_void_p),
            python_repr, self.error, len(self.error))
        return eta if status == 0 else None

    def step(self, eta, eta_d, h, force, rate, substeps):
        eta, eta_d = np.array(eta, dtype=float), np.array(eta_d, dtype=float)
        status = self.library.constrained_step(
            self.handle, eta.ctypes.data_as(ctypes.c_void_p), eta_d.ctypes.data_as(ctypes.c_void_p),
            ctypes.c_double(h), pointer(np.asarray(force, dtype=float)),
            pointer(np.asarray(rate, dtype=float)), substeps)
        assert status == 0
        return eta, eta_d

    def det_a(self, eta):
        return self.library.mechanism_det_a(self.handle, pointer(eta))

    def singularity_angle(self, eta):
        return self.library.mechanism_singularity_angle(self.handle, pointer(eta))


def python_message(build) -> str:
    with pytest.raises(ValueError) as raised:
        build()
    return str(raised.value)


@pytest.mark.parametrize("name, values", [
    ("2rpr", {"a": 0.0}), ("2rpr", {"alpha": float("nan")}), ("2rpr", {"I3": 0.0}),
    ("2rpr", {"g5": -1e-3}), ("2rpr", {"gravity": float("inf")}), ("2rpr", {"zeta_min": -1.0}),
    ("2rpr", {"zeta_min": 0.5, "zeta_max": 0.5}), ("2rpr", {"zeta_max": float("nan")}),
    ("2rpr", {"m2": 0.1 + 0.2 - 0.3 - 1.0}),
    ("fivebar", {"r2": 0.0}), ("fivebar", {"g3": 0.9}), ("fivebar", {"g1": -0.25}),
    ("fivebar", {"mP": -1.0}), ("fivebar", {"I4": float("inf")}), ("fivebar", {"d": -0.1}),
])
def test_bad_parameters_give_the_python_message(library, name, values):
    native = Native(library, name, values)
    assert native.status == -1
    assert native.message() == python_message(lambda: make_mechanism(name, values))


@pytest.mark.parametrize("name", ["2rpr", "fivebar"])
def test_inverse_kinematics_is_pythons(library, name):
    """Random poses, in and out of the workspace: the same joints within 1e-12, or the
    same WorkspaceError."""
    mechanism, native = make_mechanism(name), Native(library, name, {})
    assert native.status == 0
    rng = np.random.default_rng(3)
    solved = refused = 0
    worst = 0.0
    for _ in range(300):
        x = (rng.uniform([-3.0, -3.0, -7.0], [4.0, 3.0, 7.0]) if name == "2rpr"
             else rng.uniform([-2.6, -2.6], [2.8, 2.6]))
        eta = native.inverse_kinematics(x)
        try:
            expected = mechanism.inverse_kinematics(x)[0]
        except WorkspaceError as error:
            assert eta is None and native.message() == f"WorkspaceError: {error}"
            refused += 1
            continue
        assert eta is not None, native.message()
        worst = max(worst, float(np.max(np.abs(eta - expected))))
        assert native.det_a(eta) == pytest.approx(mechanism.det_a(expected), rel=1e-12,
                                                   abs=1e-12)
        assert native.singularity_angle(eta) == pytest.approx(
            mechanism.singularity_angle(expected), rel=1e-12, abs=1e-12)
        solved += 1
    assert solved > 50 and refused > 50
    assert worst <= 1e-12, worst


@pytest.mark.parametrize("name, x0, force, rate", [
    ("2rpr", [0.8, 0.916, 320 * np.pi / 180], [5.0, 30.0, 20.0], [-20.0, 50.0, -40.0]),
    ("fivebar", [0.8, 0.916], [-150.0, -40.0], [300.0, 100.0]),
])
def test_constrained_dynamics_is_pythons_over_a_run(library, name, x0, force, rate):
    """400 steps of 1 ms, 2 RK4 substeps each, under a first-order hold: eta and eta_d of
    the C and of ConstrainedDynamics within 1e-12 (relative, absolute below 1) all along
    (measured: 9e-15, 5e-15; numpy's BLAS products sum in another order than the C); the
    motion is not trivial (the joints move by more than 0.05 rad or m)."""
    mechanism, native = make_mechanism(name), Native(library, name, {})
    dynamics = ConstrainedDynamics(mechanism)
    eta = mechanism.inverse_kinematics(x0)[0]
    eta_d = np.zeros_like(eta)
    c_eta, c_eta_d = eta.copy(), eta_d.copy()
    h, worst, start = 1e-3, 0.0, eta.copy()
    for k in range(400):
        f = np.array(force) * np.cos(7.0 * k * h)
        eta, eta_d = dynamics.step(eta, eta_d, k * h, h, f, np.array(rate), substeps=2)
        c_eta, c_eta_d = native.step(c_eta, c_eta_d, h, f, rate, 2)
        for got, expected in ((c_eta, eta), (c_eta_d, eta_d)):
            worst = max(worst, float(np.max(np.abs(got - expected)
                                            / np.maximum(1.0, np.abs(expected)))))
    assert np.max(np.abs(eta - start)) > 0.05
    assert worst <= 1e-12, worst


# ---------------------------------------------------------------- the FMU
RTOL = 1e-12  # relative, of max(1, |value|): the outputs' scale is 1 m, 1 rad


def inputs_of(path) -> list:
    return [p.name for p in FmuInterface.read(path).ports.values() if p.causality == "input"]


def forcing(names, actuators, steps=400, h=1e-3, scale=1.0) -> np.ndarray:
    """Actuator forces and their rates (first-order hold), a cosine each, row by row."""
    u = np.zeros((steps, len(names)))
    t = np.arange(steps) * h
    for k, (name, amplitude) in enumerate(actuators.items()):
        w = 5.0 + 2.0 * k
        u[:, names.index(name)] = scale * amplitude * np.cos(w * t)
        u[:, names.index(f"{name}_dot")] = -scale * amplitude * w * np.sin(w * t)
    return u


CASES = {  # parameters, actuator amplitudes
    "2rpr": ({"twoRPR.zeta_max": 1.3, "substeps": 3},
             {"T1": 5.0, "F1": 60.0, "F2": 20.0}),
    "fivebar": ({"mechanism": "fivebar", "x0[1]": 1.409, "x0[2]": 0.522},
                {"T1": -150.0, "T2": -40.0}),
}


@pytest.mark.parametrize("case", CASES)
def test_native_plant_is_the_python_build_over_a_run(native_builds, case):
    """Every output after each of 400 steps of 1 ms under forces with a first-order hold:
    within 1e-12 of max(1, |value|) (measured: 3e-15). The run exercises the model: the
    joints move, the 2-RPR's leg 1 leaves its shortened stroke (out_of_stroke 0, then 1)
    and the five-bar starts at its drive singularity's side and crosses its angle zero."""
    python, native = native_builds["ClosedChainPlant"]
    parameters, actuators = CASES[case]
    names = inputs_of(python)
    u = forcing(names, actuators)
    expected, got = drive(python, parameters, u), drive(native, parameters, u)
    assert expected.shape == got.shape
    assert np.max(np.abs(got - expected) / np.maximum(1.0, np.abs(expected))) <= RTOL
    outputs = [p.name for p in FmuInterface.read(python).ports.values()
               if p.causality == "output"]
    column = {name: expected[:, i] for i, name in enumerate(outputs)}
    assert np.ptp(column["theta1"]) > 0.01
    if case == "2rpr":
        assert column["out_of_stroke"][0] == 0.0 and column["out_of_stroke"].max() == 1.0
    else:
        angle = column["singularity_angle"]
        assert angle.min() < 0.0 < angle.max()


@pytest.mark.parametrize("values", [
    {"twoRPR.a": 0.0}, {"twoRPR.I2": 0.0}, {"twoRPR.zeta_max": 0.0},
    {"twoRPR.zeta_min": 0.5, "twoRPR.zeta_max": 0.2}, {"twoRPR.m1": float("nan")},
    {"twoRPR.b": float("inf")}, {"twoRPR.g1": -1.0}, {"substeps": 0}, {"max_speed": -1.0},
    {"mechanism": "3rpr"}, {"stroke_error": "yes"}, {"x0[1]": 5.0}, {"x0[3]": 7.0},
    {"twoRPR.zeta_min": 1.0},
    {"mechanism": "fivebar", "fiveBar.g3": 0.9}, {"mechanism": "fivebar", "fiveBar.r1": 0.0},
    {"mechanism": "fivebar", "x0[1]": 2.4, "x0[2]": 0.0},
    {"mechanism": "fivebar", "x0[1]": 0.1, "x0[2]": 0.0},
])
def test_bad_parameters_log_the_python_builds_messages(native_builds, values):
    """Ranges, choices and integers (the runtime), each dataclass check of the mechanisms
    (prefixed parameters twoRPR.* / fiveBar.*) and the inverse kinematics of x0 (outside
    the stroke, out of reach, at the boundary) with the context the Python build adds."""
    python, native = native_builds["ClosedChainPlant"]
    expected = logged_errors(python, values)
    assert expected and logged_errors(native, values) == expected


@pytest.mark.parametrize("parameters, scale, nan", [
    ({"max_speed": 0.05}, 1.0, None),
    ({"twoRPR.zeta_max": 1.3, "stroke_error": "on"}, 1.0, None),
    ({"mechanism": "fivebar", "max_speed": 0.5}, 1.0, None),
    ({}, 1.0, "F2"), ({}, 1.0, "T2"), ({}, 1.0, "F1_dot"),
])
def test_failed_steps_log_the_python_builds_messages(native_builds, parameters, scale, nan):
    """The divergence guard (max_speed), the stroke error and a non-finite input (one the
    step reads, a rate, and the 2-RPR's unused T2, which the outputs check) fail the step
    with the Python build's words."""
    python, native = native_builds["ClosedChainPlant"]
    case = "fivebar" if parameters.get("mechanism") == "fivebar" else "2rpr"
    names = inputs_of(python)
    u = forcing(names, CASES[case][1], scale=scale)
    if nan is not None:
        u[5:, names.index(nan)] = np.nan
    expected = step_errors(python, parameters, u)
    assert expected and step_errors(native, parameters, u) == expected


def scenario_run(scenario: str, plant, **changed):
    system = get(scenario).system()
    system.replace("plant", str(plant))
    system.components["plant"].parameters.update(changed)
    return Master(system.resolve()).run()


def difference(run, reference) -> float:
    """max |run - reference| / max(1, |reference|) over every recorded column and step."""
    assert run.names == reference.names and run.time[-1] == pytest.approx(1.0)
    return float(np.max(np.abs(run.data - reference.data) / np.maximum(1.0, np.abs(reference.data))))


@pytest.mark.slow
def test_ider_fivebar_with_the_native_plant_is_the_python_run(native_builds):
    """The whole scenario (10^4 steps of 0.1 ms, robust inverse dynamics, first-order
    hold) with only the plant swapped: every recorded column within 1e-12 of max(1, |x|)
    (measured: below 1e-12)."""
    python, native = native_builds["ClosedChainPlant"]
    assert difference(scenario_run("ider-fivebar", native),
                      scenario_run("ider-fivebar", python)) <= RTOL


@pytest.mark.slow
def test_ider_2rpr_with_the_native_plant_is_the_python_run(native_builds):
    """ider-2rpr with only the plant swapped, every recorded column: the open-loop 2-RPR
    under gravity amplifies rounding along the run (about 1000 times from 0.1 s to 1 s,
    most through the drive singularity at 0.55 s), so that the Python build differs from
    itself by 4.3e-12 (in theta3_dot, at most 3.4e-4 rad/s) when one parameter changes by
    one ulp (m5 = nextafter(1, 2)). The C, whose products and solves round differently
    from numpy's BLAS and LAPACK by an ulp, stays within that (measured: 2.4e-12, in
    theta3_dot; below 1e-12 in every other column, and everywhere up to 0.5 s), and
    within the issue's hard limit 1e-9."""
    python, native = native_builds["ClosedChainPlant"]
    reference = scenario_run("ider-2rpr", python)
    sensitivity = difference(scenario_run("ider-2rpr", python,
                                          **{"twoRPR.m5": math.nextafter(1.0, 2.0)}), reference)
    assert 1e-12 < sensitivity < 1e-10
    assert difference(scenario_run("ider-2rpr", native), reference) <= min(sensitivity, 1e-9)


def test_a_saved_state_restores_the_plant_also_serialized_into_a_new_instance(native_builds,
                                                                             tmp_path):
    """A five-bar plant: save, run on, restore, rerun gives the same outputs bit for bit,
    and so does the state serialized into a second instance left at the default 2-RPR
    (the state carries the mechanism, the joints and their rates)."""
    k = np.arange(25)
    runs = saved_state_runs(native_builds["ClosedChainPlant"][1], tmp_path / "unzipped",
                            {"T1": -150.0 * np.cos(0.01 * k), "T2": np.full(25, -40.0)},
                            ("theta1", "theta4_dot", "x_P", "det_A"), 1e-3, 5,
                            {"mechanism": "fivebar"})
    assert runs.restored == runs.straight and runs.other == runs.straight
    assert runs.texts["mechanism"] == "fivebar"
    assert runs.errors == [] and runs.straight[-1] != runs.straight[0]
