"""The native FlexibleLinkPlant (issue 17): components/native/flexible_link.c, the C twin
of components/flexible_link, against the Python model (the modes, the matrices, the
exact discretisation), and its FMU against the pythonfmu build."""
from __future__ import annotations

import contextlib
import ctypes
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from components.flexible_link import FlexibleLink, FlexibleLinkParameters
from orchestrator.build.host_loader import compiler
from orchestrator.build.native_build import NATIVE
from orchestrator.core.binding import open_instance
from orchestrator.core.errors import SimulationError
from orchestrator.core.fmu_interface import FmuInterface
from orchestrator.core.master import Master
from orchestrator.scenarios import get

from native_support import c_library, fmi2_in_initialization, logged_errors, saved_state_runs

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")
NATIVE_DIR = Path(__file__).resolve().parents[2] / "components" / "native"
MAX_MODES, MAX_STATES, OUTPUTS = 6, 14, 5
FIELDS = ("EI", "rhoA", "L", "Me", "Je", "Ih", "zeta", "hub_damping")
D = ctypes.c_double


class Parameters(ctypes.Structure):
    """FlexibleLinkParameters of flexible_link.h."""
    _fields_ = [(name, D) for name in FIELDS] + [("modes", ctypes.c_int)]


class Link(ctypes.Structure):
    """FlexibleLink of flexible_link.h (the layout of the C struct)."""
    _fields_ = [("parameters", Parameters), ("coordinates", ctypes.c_int),
                ("states", ctypes.c_int), ("eigenvalues", D * MAX_MODES),
                ("coefficients", D * (MAX_MODES * 4)), ("mass", D * (MAX_MODES + 1) ** 2),
                ("stiffness", D * (MAX_MODES + 1) ** 2), ("damping", D * (MAX_MODES + 1) ** 2),
                ("a", D * MAX_STATES ** 2), ("b", D * MAX_STATES),
                ("c", D * (OUTPUTS * MAX_STATES)), ("step", D), ("ad", D * MAX_STATES ** 2),
                ("bd", D * MAX_STATES)]

    def matrix(self, name, rows, columns=None):
        return np.array(getattr(self, name)[:rows * (columns or 1)]).reshape(
            (rows, columns) if columns else (rows,))


@pytest.fixture(scope="module")
def native_link(tmp_path_factory):
    """The model files of the FMU as one library (ctypes)."""
    return c_library(tmp_path_factory.mktemp("flexible_link") / "flexible_link.so",
                     [NATIVE_DIR / f"{name}.c" for name in NATIVE["FlexibleLinkPlant"][1]])


def both(native_link, **changes):
    """The Python FlexibleLink and the C one of the same parameters."""
    p = dataclasses.replace(FlexibleLinkParameters(), **changes)
    link = Link()
    parameters = Parameters(*[getattr(p, name) for name in FIELDS], p.modes)
    assert native_link.flexible_link_make(ctypes.byref(link), ctypes.byref(parameters)) == 0
    return FlexibleLink(p), link


def relative(ours, theirs):
    """The largest difference relative to the largest entry."""
    return np.abs(np.asarray(ours) - theirs).max() / np.abs(theirs).max()


#: Table 1 (Je as printed), the plausible Je, the most modes with damping and hub
#: friction, and a bare beam with one mode.
CASES = [{}, {"Je": 0.0027}, {"modes": 6, "zeta": 0.05, "hub_damping": 0.1},
         {"modes": 1, "Me": 0.0, "Je": 0.0}, {"modes": 4, "EI": 3.0, "L": 0.6, "Ih": 0.2}]


@pytest.mark.parametrize("changes", CASES)
def test_the_modes_are_the_pythons(native_link, changes):
    """The eigenvalues of the frequency equation within 2 ulps (Brent's method on the
    same grid bracket, with determinants that differ in the last bits), the normalised
    mode-shape coefficients within 1e-14 of each mode's largest."""
    python, link = both(native_link, **changes)
    n = python.parameters.modes
    assert np.abs(link.matrix("eigenvalues", n) / python.modes.eigenvalues - 1).max() <= 4.5e-16
    coefficients, expected = link.matrix("coefficients", n, 4), python.modes.coefficients
    scale = np.abs(expected).max(axis=1, keepdims=True)
    assert np.abs((coefficients - expected) / scale).max() <= 1e-14


@pytest.mark.parametrize("changes", CASES)
def test_the_matrices_are_the_pythons(native_link, changes):
    """M, K, C of (9), (11) and the state space (12), each within 1e-13 of its largest
    entry (measured: at most 2e-14, in B = M^-1 e_0; the quadrature and the mode shapes
    round differently)."""
    python, link = both(native_link, **changes)
    N, S = python.n_coordinates, python.n_states
    A, B, C, _ = python.state_space()
    for ours, theirs in [(link.matrix("mass", N, N), python.mass_matrix),
                         (link.matrix("stiffness", N, N), python.stiffness_matrix),
                         (link.matrix("a", S, S), A), (link.matrix("b", S), B[:, 0]),
                         (link.matrix("c", OUTPUTS, S), C)]:
        assert relative(ours, theirs) <= 1e-13
    damping = link.matrix("damping", N, N)
    assert relative(damping, python.damping_matrix) <= 1e-13
    assert damping[0, 0] == python.parameters.hub_damping and not damping[0, 1:].any()


@pytest.mark.parametrize("changes", CASES)
@pytest.mark.parametrize("h", [1e-4, 1e-3, 2e-2])
def test_the_exact_discretisation_is_the_pythons(native_link, changes, h):
    """matrix_exponential.c on the Python's own [[A, B], [0, 0]] h: scipy.linalg.expm's
    result within 2e-14 of its largest entry (measured: at most 9e-15, with the same Pade
    degree and squarings). The C model's A_d, B_d within 3e-13 (measured: at most
    7e-14): the differences of A (up to 2e-14) carried through the exponential, whose
    condition grows with ||A h|| (up to 3.5e4 here, the 6th mode at h = 20 ms)."""
    python, link = both(native_link, **changes)
    S = python.n_states
    A, B, _, _ = python.state_space()
    augmented = np.zeros((S + 1, S + 1))
    augmented[:S, :S], augmented[:S, S] = A * h, B[:, 0] * h
    exponential = np.zeros_like(augmented)
    assert native_link.matrix_exponential(S + 1, augmented.ctypes.data_as(ctypes.c_void_p),
                                          exponential.ctypes.data_as(ctypes.c_void_p),
                                          None, None) == 0
    Ad, Bd = python.discretize(h)
    assert relative(exponential[:S, :S], Ad) <= 2e-14
    assert relative(exponential[:S, S], Bd) <= 2e-14
    assert native_link.flexible_link_discretize(ctypes.byref(link), D(h)) == 0
    assert relative(link.matrix("ad", S, S), Ad) <= 3e-13
    assert relative(link.matrix("bd", S), Bd) <= 3e-13


# ---------------------------------------------------------------------- the FMU
OUTPUT_NAMES = ["theta", "theta_dot", "v_a", "y", "v_e", "energy"]


def run_plant(path: Path, parameters: dict, torques, step: float = 1e-3):
    """Every output after each step of an instance of ``path`` (``parameters`` set by
    their types: ``modes`` is an Integer), the torque set before each; and what it logged
    with status Error. A failed step ends the run (the rows until then)."""
    instance = open_instance("plant", FmuInterface.read(path))
    rows = []
    try:
        instance.instantiate(0.0, None)
        reals = {n: v for n, v in parameters.items() if n != "modes"}
        if reals:
            transfer = instance.transfer(list(reals))
            transfer.values[:] = list(reals.values())
            instance.set_reals(transfer)
        if "modes" in parameters:  # raw, unchecked: the FMU's own check is under test
            reference = instance.interface.ports["modes"].value_reference
            instance._fmu.setInteger([reference], [parameters["modes"]])
        instance.enter_initialization_mode()
        instance.exit_initialization_mode()
        u, y = instance.transfer(["tau"]), instance.transfer(OUTPUT_NAMES)
        for k, tau in enumerate(torques):
            u.values[:] = [tau]
            instance.set_reals(u)
            instance.do_step(k * step, step)
            rows.append(instance.get_reals(y).copy())
    except SimulationError:
        pass
    finally:
        instance.close()
    return np.array(rows), [text for status, _, text in instance.messages if status >= 3]


def assert_close(native, python, tolerance=1e-12):
    """Every column within ``tolerance`` of its largest magnitude over the run."""
    scale = np.abs(python).max(axis=0)
    assert (np.abs(native - python) <= tolerance * scale).all(), \
        (np.abs(native - python) / np.where(scale > 0, scale, 1.0)).max(axis=0)


def torque_sequence(steps: int, seed: int = 17) -> np.ndarray:
    """A sine, a pulse and noise: the hub accelerates both ways, the modes ring."""
    t = np.arange(steps) * 1e-3
    noise = np.random.default_rng(seed).normal(scale=0.05, size=steps)
    return 0.3 * np.sin(7.0 * t) + np.where((t > 0.5) & (t < 1.0), 0.5, 0.0) + noise


@pytest.mark.parametrize("parameters", [
    {}, {"Je": 0.0027, "modes": 5, "zeta": 0.03, "hub_damping": 0.02}])
def test_the_fmu_gives_the_pythonfmu_builds_numbers(native_builds, parameters):
    """2000 steps of 1 ms: every output within 1e-12 of its largest magnitude over the run
    and within 1e-9 relative wherever it is above 1e-6 of that (measured: 1.3e-13, and
    4e-10 near a zero crossing, 3e-12 where above 1 % of it; the differences of A_d, a
    few 1e-15, accumulate over the steps, the rigid rotation integrating them)."""
    torques = torque_sequence(2000)
    (python, python_errors), (native, native_errors) = (
        run_plant(path, parameters, torques) for path in native_builds["FlexibleLinkPlant"])
    assert python.shape == native.shape == (2000, 6) and not python_errors + native_errors
    theta, theta_dot, y = python[:, 0], python[:, 1], python[:, 3]
    L = 1.1938
    assert theta_dot.min() < 0 < theta_dot.max() and y.min() < 0 < y.max()
    assert np.abs(y - L * theta).max() > 0.05 * np.abs(y).max()  # the modes deflect the tip
    assert_close(native, python)
    scale = np.abs(python).max(axis=0)
    large = np.abs(python) > 1e-6 * scale
    assert (np.abs(native - python)[large] <= 1e-9 * np.abs(python)[large]).all()


BAD_PARAMETERS = [
    {"EI": 0.0}, {"rhoA": 0.0}, {"L": -0.0}, {"Ih": 0.0, "Je": 0.5},  # > 0 (the model's)
    {"EI": -1.0}, {"zeta": 1.0}, {"max_tip": -2.5}, {"Me": float("inf")},  # the FMU's ranges
    {"hub_damping": float("nan")}, {"modes": 7}, {"modes": 0}, {"modes": 2, "L": 0.0}]


@pytest.mark.parametrize("values", BAD_PARAMETERS)
def test_bad_parameters_get_the_pythonfmu_builds_message(native_builds, values):
    if "modes" in values:
        python, native = (run_plant(path, values, [])[1]
                          for path in native_builds["FlexibleLinkPlant"])
    else:
        python, native = (logged_errors(path, values)
                          for path in native_builds["FlexibleLinkPlant"])
    assert python and native == python


@pytest.mark.parametrize("torques, parameters", [
    ([0.1] * 100 + [float("nan")], {}),                   # input tau not finite
    (np.full(400, 2.0), {"max_tip": 0.05}),               # the tip beyond max_tip
    (np.full(50, 1e300), {"max_tip": 1e308})])            # the energy not finite
def test_a_failed_step_is_the_pythonfmu_builds(native_builds, torques, parameters):
    """The same step fails with the same message (and the outputs before it agree)."""
    (python, python_errors), (native, native_errors) = (
        run_plant(path, parameters, torques) for path in native_builds["FlexibleLinkPlant"])
    assert len(python) == len(native) < len(torques) and python_errors
    assert native_errors == python_errors, native_errors
    assert native_errors[0].startswith(f"plant: fmi2DoStep at t = {len(python) / 1e3:.9g} s: ")
    if len(python):
        assert_close(native, python)


def flexlink_pc(plant=None, stop=None):
    """A run of flexlink-pc (the plant swapped for ``plant`` if given, stopped early at
    ``stop`` if given)."""
    system = get("flexlink-pc").system()
    if stop is not None:
        system.stop = stop
    if plant is not None:
        system.replace("plant", str(plant))
    return Master(system.resolve()).run()


def test_flexlink_pc_with_the_native_plant_is_the_python_run(native_builds):
    """The first 2 s of flexlink-pc (the PD, the two-port and the source in Python):
    every recorded column within 1e-9 of its largest magnitude (measured: 2.8e-11 in the
    applied torque f_right, 1.8e-12 in the hub rate, 2e-14 in the tip position). The
    loop amplifies a difference at about 2.5 1/s (the noncollocated PD is unstable, its
    passivity controllers switch on the observed energy): see the slow test below."""
    python, native = (flexlink_pc(path, stop=2.0) for path in native_builds["FlexibleLinkPlant"])
    assert python.names == native.names and len(python.time) == 2001
    scale = np.abs(python.data).max(axis=0)
    assert (np.abs(native.data - python.data) <= 1e-9 * scale).all()
    assert (python["twoport.alpha_right"] > 0).any()  # the PCs act within the window


@pytest.mark.slow
def test_flexlink_pc_leaves_the_python_run_as_the_python_run_leaves_itself(native_builds):
    """The whole 20 s: the Python run with EI two ulps larger (4e-16 relative) leaves the
    Python run by 1e-9 of a column's largest magnitude after 4.7 s and by more than that
    magnitude at the end (the PC's alpha); the native run leaves it no sooner than 3/4
    of that time (measured: after 4.1 s) and ends as far off. The scenario amplifies any
    rounding difference (at about 2.5 1/s: the noncollocated PD is unstable, the PCs
    switch on the observed energy): no twin that rounds differently can stay within
    1e-9 over the whole run."""
    python_build, native_build = native_builds["FlexibleLinkPlant"]
    python, native = flexlink_pc(python_build), flexlink_pc(native_build)
    system = get("flexlink-pc").system(EI=math.nextafter(math.nextafter(11.85, 20.0), 20.0))
    system.replace("plant", str(python_build))
    perturbed = Master(system.resolve()).run()
    scale = np.abs(python.data).max(axis=0)
    scale[scale == 0.0] = 1.0
    ours, itself = ((np.abs(run.data - python.data) / scale).max(axis=1)
                    for run in (native, perturbed))
    leaves_ours, leaves_itself = (np.flatnonzero(d > 1e-9)[0] for d in (ours, itself))
    assert 1000 < leaves_itself and leaves_ours >= 0.75 * leaves_itself
    assert itself.max() > 1.0 and ours.max() > 1e-3


def test_flexlink_nopc_with_the_native_plant_diverges_as_the_python_run(native_builds):
    """The unstable loop without PC: the native plant stops the run in the same step with
    the same message (the tip beyond max_tip after 1.1 s), every recorded column within
    1e-12 of its largest magnitude until then (measured: 2.1e-13; the growing mode carries
    the difference along with the signal)."""
    runs = {}
    for label, path in zip(("python", "native"), native_builds["FlexibleLinkPlant"]):
        system = get("flexlink-nopc").system()
        system.replace("plant", str(path))
        with pytest.raises(SimulationError) as failure:
            Master(system.resolve()).run()
        runs[label] = failure.value
    python, native = runs["python"], runs["native"]
    assert native.component == python.component == "plant"
    assert str(native) == str(python) and "diverged" in str(python)
    assert python.results.names == native.results.names
    assert len(python.results.time) == len(native.results.time) > 1000
    assert_close(native.results.data, python.results.data)


def test_the_integer_and_real_accessors_refuse_as_the_pythonfmu_build(native_builds, tmp_path):
    """modes is an FMI Integer: set and read back as one before initialisation, fixed
    after it; each accessor refuses the other type's references; the same log lines."""
    from fmpy.fmi1 import FMICallException

    logs = []
    for k, path in enumerate(native_builds["FlexibleLinkPlant"]):
        errors = []
        fmu, reference = fmi2_in_initialization(path, tmp_path / str(k), errors, "plant")
        fmu.setInteger([reference["modes"]], [4])
        assert fmu.getInteger([reference["modes"]]) == [4]
        for call, arguments in [(fmu.getInteger, ([reference["EI"]],)),
                                (fmu.setInteger, ([reference["tau"]], [1])),
                                (fmu.getReal, ([reference["modes"]],)),
                                (fmu.setReal, ([reference["modes"]], [2.0]))]:
            with contextlib.suppress(FMICallException):  # the native build returns Error
                call(*arguments)
        fmu.freeInstance()
        logs.append(errors)
    python, native = logs
    assert len(python) == 4 and native == python


def test_a_saved_state_restores_the_link_bit_for_bit(native_builds, tmp_path):
    """The plant's state (the link's state vector, its discretisation, modes = 2) saved
    after 300 steps: running on, restoring and rerunning gives the same outputs bit for
    bit, in a second instance from the serialized state too; and the pythonfmu build's
    outputs within 1e-12 of their largest."""
    torques = torque_sequence(600)
    runs = saved_state_runs(native_builds["FlexibleLinkPlant"][1], tmp_path / "unzipped",
                            {"tau": torques}, OUTPUT_NAMES, 1e-3, 300, {"modes": 2})
    assert runs.restored == runs.straight and runs.other == runs.straight
    assert runs.errors == []
    python, _ = run_plant(native_builds["FlexibleLinkPlant"][0], {"modes": 2}, torques)
    assert_close(np.array(runs.before + runs.straight), python)
