"""The native twin of SingularityRobustID (issue 17): Ider's singularity-robust inverse
dynamics in C (components/native/inverse_dynamics.c, the inverse kinematics to jerk level
of closed_chain_mechanism.c, the condition number of singular_values.c) against the
pythonfmu build, over runs through the band of the modified equation, its messages, and
the ider scenarios with both native closed-chain FMUs."""
from __future__ import annotations

import ctypes
import math
from pathlib import Path

import numpy as np
import pytest

from components.closed_chain.mechanisms import make_mechanism
from components.closed_chain.trajectory_design import design_consistent_trajectory
from native_support import c_library, drive, logged_errors, step_errors
from orchestrator.build.host_loader import compiler
from orchestrator.core.errors import SimulationError
from orchestrator.core.fmu_interface import FmuInterface
from orchestrator.core.master import Master
from orchestrator.scenarios import get
from orchestrator.scenarios.ider import FIVE_BAR, TWO_RPR, direction

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")
CASES = {"2rpr": TWO_RPR, "fivebar": FIVE_BAR}
NATIVE = Path(__file__).resolve().parents[2] / "components" / "native"
RUNTIME = Path(__file__).resolve().parents[2] / "fmus" / "native"


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    """singular_values.c (the condition number) and fmus/native/block.c (block_array_str),
    for ctypes."""
    library = c_library(tmp_path_factory.mktemp("srid") / "srid.so",
                        [NATIVE / "singular_values.c", NATIVE / "jacobi_svd.c",
                         RUNTIME / "block.c"])
    library.condition_number.restype = ctypes.c_double
    return library


def test_condition_number_is_numpys(library):
    """Random 4 x 4 and 5 x 5 matrices, rows scaled by 10^(-2..2), a third of them nearly
    singular (a row a combination of the others up to 10^-(2..8) of a row: cond up to
    1e11): against a 50-digit SVD (mpmath) the C is within 8 eps * cond (measured 8.1) and
    numpy.linalg.cond (LAPACK's dgesdd) within about the same, so the two agree to
    ~10 eps * cond, the precision of the smallest singular value in double; exactly
    singular: inf, as numpy's."""
    mpmath = pytest.importorskip("mpmath")
    mpmath.mp.dps = 50
    rng = np.random.default_rng(22)
    worst = {"C": 0.0, "numpy": 0.0}
    for trial in range(300):
        n = 4 + trial % 2
        a = rng.normal(size=(n, n)) * 10.0 ** rng.uniform(-2, 2, size=(n, 1))
        if trial % 3 == 0:
            a[n - 1] = rng.normal(size=n - 1) @ a[:n - 1] + 10.0 ** -rng.uniform(2, 8) * a[0]
        singular_values = mpmath.svd_r(mpmath.matrix(a.tolist()), compute_uv=False)
        exact = float(max(singular_values) / min(singular_values))
        got = library.condition_number(n, np.ascontiguousarray(a).ctypes.data_as(ctypes.c_void_p))
        for label, value in (("C", got), ("numpy", np.linalg.cond(a))):
            error = abs(value - exact) / (np.finfo(float).eps * exact ** 2)
            worst[label] = max(worst[label], error)
    assert worst["C"] <= 10.0 and worst["numpy"] <= 10.0, worst
    singular = np.array([[1.0, 2.0], [2.0, 4.0]])
    assert library.condition_number(2, singular.ctypes.data_as(ctypes.c_void_p)) == math.inf


def test_block_array_str_is_numpys_str(library):
    """str() of 2-vectors with nan, inf, -inf, zeros, integers, long fractions, tiny and
    huge values (positional and scientific, the padding to one width): 3000 random ones."""
    rng = np.random.default_rng(23)
    pool = lambda: [rng.normal(), rng.normal() * 10.0 ** rng.integers(-12, 12), 0.0, -0.0,
                    np.nan, np.inf, -np.inf, round(rng.normal(), 3), 99999999.99, 1e-120,
                    float(rng.integers(-1000, 1000)) * 10.0 ** rng.integers(-3, 9)]
    for _ in range(3000):
        values = np.array([rng.choice(pool()), rng.choice(pool())])
        out = ctypes.create_string_buffer(256)
        library.block_array_str(2, values.ctypes.data_as(ctypes.c_void_p), out, len(out))
        assert out.value.decode() == str(values)


def outputs_of(path) -> list:
    return [p.name for p in FmuInterface.read(path).ports.values() if p.causality == "output"]


def motion_inputs(case, times) -> np.ndarray:
    """x_d, v_d, a_d, j_d of the scenario's consistent trajectory at ``times``, in the
    order of the model description's inputs (x_d[1], x_d[2], v_d[1], ...)."""
    design = design_consistent_trajectory(make_mechanism(case.mechanism), case.start,
                                          direction(case), case.length, case.duration,
                                          case.Td, case.vP)
    rows = []
    for t in times:
        levels = design.evaluate(t)[:4]
        rows.append([value for level in levels for value in level[:2]])
    return np.array(rows)


def parameters_of(case, mode="robust") -> dict:
    values = {"mechanism": case.mechanism, "eps": math.radians(case.eps_deg), "mode": mode}
    if len(case.start) == 3:
        values["phi"] = case.start[2]
    return values


def crossing(case, mode="robust", steps=1000, h=1e-4):
    """The scenario's trajectory sampled every ``h`` over ``steps`` steps centred on the
    singular instant Td."""
    return motion_inputs(case, case.Td + (np.arange(steps) - steps // 2) * h)


def column_differences(expected, got, names) -> dict:
    """name -> max |got - expected| / max(1, |expected|) over the run."""
    scale = np.maximum(1.0, np.abs(expected))
    return {name: float(np.max(np.abs(got[:, i] - expected[:, i]) / scale[:, i]))
            for i, name in enumerate(names)}


def scaled_differences(expected, got, names) -> dict:
    """name -> max |got - expected| / max(1, max |expected|) over the run: the difference
    against the column's magnitude (a rate crossing zero is known only to the precision of
    the terms it is the difference of)."""
    return {name: float(np.max(np.abs(got[:, i] - expected[:, i]))
                        / max(1.0, float(np.max(np.abs(expected[:, i])))))
            for i, name in enumerate(names)}


RATES = ("T1_dot", "T2_dot", "F1_dot", "F2_dot")


@pytest.mark.parametrize("case", CASES)
def test_native_inverse_dynamics_is_the_python_build_through_the_band(native_builds, case):
    """Every output after each of 1000 steps of 0.1 ms centred on the singular instant Td
    of the scenario's consistent trajectory, robust mode (the inverse kinematics following
    its branch by the Newton guess kept in ``stepped``): the band is entered and left, the
    singularity angle changes sign, the drive singularity is flagged.

    Measured, max |C - Python| / max(1, |Python|) over the steps (2-RPR; five-bar):
    T1 1.1e-14; 2.2e-15, F1 1.1e-14, F2 4.5e-13 (0.2 N next to the band, cond 850); T2
    1.6e-15, lambda 4.3e-14; 3.5e-14, consistency_residual 5e-15; 8.9e-15,
    condition_number 6.8e-14; 3.2e-14, angle, in_band, flags and measures 0 (bit for bit).
    The force rates: T1_dot 1.3e-12; 1.8e-11, F1_dot 1.9e-12, F2_dot 1.0e-12, T2_dot
    3.6e-13. Why the rates: outside the band the rate solves A^T tau_dot = M_dot eta_dd +
    M eta_ddd + R_dot - A_dot^T tau with cond 100-900, its terms up to 1e3 times the rate
    where the rate crosses zero (the five-bar's T1_dot at -0.95 N.m/s, 2.7 deg outside
    the band), so the last-bit differences of the products (numpy's BLAS sums in another
    order than the C loops) and of the inverse kinematics grow by cond times that; inside
    the band the rate takes central differences of M_dot, R_dot over delta ~ 1e-5 s, which
    turn a last-bit difference of the joint motion into 1e-16 / delta of the rates' terms.
    Against each column's magnitude over the run (max(1, max |Python|)) every output,
    rates included, agrees within 1.3e-12 (measured 9.4e-13; 1.3e-12). For scale: the
    Python's inverse_dynamics on the same rows with its joint motion perturbed by one
    ulp at random moves the forces by 3.1e-12; 3.0e-13 and the rates by 8.6e-12;
    2.2e-10 (same measure): the two builds agree better than the computation is
    determined by its inputs' last bits."""
    python, native = native_builds["SingularityRobustID"]
    names = outputs_of(python)
    u = crossing(CASES[case])
    parameters = parameters_of(CASES[case])
    expected = drive(python, parameters, u, step=1e-4)
    got = drive(native, parameters, u, step=1e-4)
    assert expected.shape == got.shape == (len(u), len(names))
    column = {name: expected[:, i] for i, name in enumerate(names)}
    angle, band = column["singularity_angle"], column["in_band"]
    assert angle.min() < 0.0 < angle.max() and column["singular[1]"].max() == 1.0
    assert band[0] == 0.0 and band.max() == 1.0 and band[-1] == 0.0
    pointwise = column_differences(expected, got, names)
    assert max(pointwise[n] for n in names if n not in RATES) <= 1e-12, pointwise
    assert max(pointwise[n] for n in RATES) <= 5e-11, pointwise
    scaled = scaled_differences(expected, got, names)
    assert max(scaled.values()) <= 2e-12, scaled


@pytest.mark.parametrize("case", CASES)
def test_plain_inverse_dynamics_agrees_to_the_conditioning(native_builds, case):
    """Plain mode (eq. 8 everywhere) over the same 1000 steps: A^T is ill conditioned near
    the singularity, and the two builds agree to about eps * cond(A^T) (measured: at most
    450 eps * cond). At the sample on the singular instant (angle 5e-15 rad, cond 1.3e15;
    five-bar 1.6e-13 rad, cond 5.4e13) the forces differ by 3.5e-3 (2.9e-5) relative and
    the rates by 0.39 (2.1e-4): there numpy's own result carries that error (eps * cond =
    0.28), it is not the C's to reproduce. Everywhere else (cond <= 4.6e4 next to it)
    max |C - Python| / max(1, |Python|) is (2-RPR; five-bar): T1 2.1e-13; 3e-14, F1
    2.1e-13, F2 5.5e-12 (F2 of 0.2-1 N beside the singular sample), T2 2.2e-14, lambda
    5.8e-13; 4.5e-13, the residual 5e-15; 8.9e-15, the condition number 1.1e-12; 8.9e-13
    (itself known to eps * cond), the force rates 2.9e-10; 3.6e-10 (T1_dot), the angle,
    flags and measures 0: within the 1e-9 of the issue, above its 1e-12 aim because the
    solve is, and asserted so (1e-11; rates 1e-9)."""
    python, native = native_builds["SingularityRobustID"]
    names = outputs_of(python)
    u = crossing(CASES[case])
    parameters = parameters_of(CASES[case], "plain")
    expected = drive(python, parameters, u, step=1e-4)
    got = drive(native, parameters, u, step=1e-4)
    column = {name: expected[:, i] for i, name in enumerate(names)}
    assert column["in_band"].max() == 0.0 and column["singular[1]"].max() == 1.0
    condition = column["condition_number"]
    singular = condition > 1e10
    assert singular.sum() == 1  # the sample at Td
    rates = [names.index(n) for n in RATES]
    others = [i for i, n in enumerate(names) if n not in RATES]
    difference = np.abs(got - expected) / np.maximum(1.0, np.abs(expected))
    assert np.max(difference[~singular][:, others]) <= 1e-11
    assert np.max(difference[~singular][:, rates]) <= 1e-9
    bound = 1e3 * np.finfo(float).eps * condition[:, None]
    assert np.all(difference <= np.maximum(bound, 1e-12))


@pytest.mark.parametrize("values", [
    {"eps": 0.0}, {"eps": 4.0}, {"eps": float("nan")}, {"force_limit": -1.0},
    {"phi": 7.0}, {"mode": "fast"}, {"mechanism": "3rpr"},
    {"twoRPR.a": 0.0}, {"twoRPR.m1": float("inf")},
    {"twoRPR.zeta_min": 0.5, "twoRPR.zeta_max": 0.2},
    {"twoRPR.zeta_max": 1.0}, {"x_d[1]": 5.0},
    {"mechanism": "fivebar", "fiveBar.g3": 0.9}, {"mechanism": "fivebar", "fiveBar.r1": 0.0},
    {"mechanism": "fivebar", "x_d[1]": 2.4, "x_d[2]": 0.0},
])
def test_bad_parameters_log_the_python_builds_messages(native_builds, values):
    """Ranges and choices (the runtime), each dataclass check of the mechanisms, and the
    first evaluation at initialisation: the inverse kinematics of the start input x_d
    (outside the legs' stroke, out of reach, at the boundary), with the context the Python
    build adds."""
    python, native = native_builds["SingularityRobustID"]
    expected = logged_errors(python, values)
    assert expected and logged_errors(native, values) == expected


@pytest.mark.parametrize("parameters, change", [
    ({"force_limit": 29.0}, None),
    ({"mechanism": "fivebar", "force_limit": 320.0}, None),
    ({}, ("x_d[2]", float("nan"))), ({}, ("j_d[1]", float("inf"))),
    ({}, ("a_d[1]", -float("inf"))), ({}, ("x_d[1]", 5.0)),
    ({"mechanism": "fivebar"}, ("x_d[1]", 5.0)),
])
def test_failed_steps_log_the_python_builds_messages(native_builds, parameters, change):
    """Forces beyond force_limit, a non-finite input (numpy's text of the vector) and a
    desired pose out of reach: the step fails with the Python build's words."""
    python, native = native_builds["SingularityRobustID"]
    case = parameters.get("mechanism", "2rpr")
    parameters = {**parameters_of(CASES[case], parameters.get("mode", "robust")), **parameters}
    names = [p.name for p in FmuInterface.read(python).ports.values() if p.causality == "input"]
    u = crossing(CASES[case], steps=200, h=1e-3)
    if change is not None:
        u[120:, names.index(change[0])] = change[1]
    expected = step_errors(python, parameters, u)
    assert expected and step_errors(native, parameters, u) == expected


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["ider-2rpr", "ider-fivebar"])
def test_ider_with_the_native_closed_chains_is_the_python_run(native_builds, scenario):
    """The scenario with both the inverse dynamics and the plant native, to t = 0.7 s
    (7000 steps of 0.1 ms, through the band and the singular instant: Td = 0.62 s, the
    five-bar's 0.55 s; about 30 s a scenario for both runs), against the pythonfmu run on every
    recorded column. Measured, max |native - Python| / max(1, |Python|) (2-RPR; five-bar):
    the plant's joints 3.3e-14; 3.1e-15, their rates 9.6e-13 (theta3_dot); 1.0e-14, the
    task pose and velocity 9.6e-13 (omega_P); 7.7e-15, closure 4.3e-15; 1.6e-15, det_A
    8.7e-14; 6.7e-15, its singularity angle 2.4e-13; 1.2e-14; the forces 4.2e-13 (F2);
    6.0e-14, the constraint forces 4.3e-14; 3.9e-14, the residual 5e-15; 1.9e-14, the
    condition number 6.8e-14; 2e-14, and the force rates 1.9e-12 (F1_dot); 2.9e-11 (T1_dot
    where it crosses zero: see the band test for why). The plant integrates the forces, so
    their differences (1e-13 of the rates over a step of 1e-4 s) stay at that level in the
    motion: the closed loop of guess and plant does not amplify them."""
    runs = {}
    for label, index in (("python", 0), ("native", 1)):
        system = get(scenario).system()
        system.stop = 0.7
        system.replace("id", str(native_builds["SingularityRobustID"][index]))
        system.replace("plant", str(native_builds["ClosedChainPlant"][index]))
        runs[label] = Master(system.resolve()).run()
    python, native = runs["python"], runs["native"]
    assert python.names == native.names
    assert python.time[-1] == pytest.approx(0.7)
    band = python.data[:, python.names.index("id.in_band")]
    assert band[0] == 0.0 and band.max() == 1.0 and band[-1] == 0.0
    difference = np.abs(native.data - python.data) / np.maximum(1.0, np.abs(python.data))
    worst = dict(zip(python.names, difference.max(axis=0)))
    rates = [f"id.{name}" for name in RATES]
    assert max(v for name, v in worst.items() if name not in rates) <= 1e-12, worst
    assert max(worst[name] for name in rates) <= 5e-11, worst


@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["ider-2rpr-cubic", "ider-fivebar-cubic"])
def test_ider_cubic_with_the_native_closed_chains_stops_as_the_python_run(native_builds,
                                                                          scenario):
    """The naive cubic violates the consistency condition: the forces diverge at the
    singularity and the inverse dynamics stops the run (force_limit). With both native
    closed-chain FMUs the run stops at the same step with the same logged message (the
    master's words around it differ: the native fmi2GetReal returns fmi2Error, the
    pythonfmu build's only logs it; docs/fmu-design.md, "Native builds")."""
    errors = {}
    for label, index in (("python", 0), ("native", 1)):
        system = get(scenario).system()
        system.replace("id", str(native_builds["SingularityRobustID"][index]))
        system.replace("plant", str(native_builds["ClosedChainPlant"][index]))
        with pytest.raises(SimulationError) as raised:
            Master(system.resolve()).run()
        errors[label] = (raised.value.time, str(raised.value).split("FMU log: ", 1)[1])
    assert "exceeds force_limit" in errors["python"][1]
    assert errors["native"] == errors["python"]
