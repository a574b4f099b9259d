"""Property-based fuzzing of every FMU of the package (FMI 2.0 and 3.0 builds) through fmpy.

For each FMU, hypothesis draws runs from the model description alone
(:mod:`fuzz_strategies`): parameters (in range, range edges, just outside, NaN, +-Inf,
1e300; String choices and junk strings), a start time, a communication step (the
sample time ``dT`` when the FMU has one) and 3-10 steps of inputs (finite, huge, NaN,
Inf). Each run instantiates the FMU, sets the parameters, initialises, and steps while
setting the inputs and reading every output.

The property (what ``fmus/block.py`` promises):

* no crash, no hang (a watchdog aborts the process with a traceback), no ``fmi2Fatal``;
* every call returns OK or Warning, except ``fmi2DoStep`` returning ``fmi2Discard``
  (``fmi3DoStep``: ``fmi3Error``) after the FMU logged a message with status Error
  (category ``logStatusError``) that names one of its parameters or inputs; from the
  first such message on, every step is refused so;
* while every call returned OK/Warning and nothing was logged with status >= Error,
  every real output is finite;
* after an error the instance terminates and frees cleanly, and a fresh instance of the
  same FMU in the same process runs one step with its default parameters.

The first fuzzing found 12 violations (errors naming no variable, non-finite outputs
with status OK, unbounded sub-stepping, outputs left half-written after a failure); they
are fixed, and :data:`FORMER_FINDINGS` replays each reproduction strictly.

pytest's terminal summary gets a section "FMU fuzzing" (tests/conftest.py, from the
reports' ``fmu_fuzz`` properties, so also from xdist workers): examples (inputs tried)
per FMU and in total, how many were refused with an error.
``FUZZ_EXAMPLES=<n>`` changes the examples per FMU and FMI version (default 30);
``FUZZ_SEED=<n>`` draws other examples than the default (derandomised, reproducible) ones.
"""
from __future__ import annotations

import faulthandler
import math
import os
import re
import shutil
from collections import defaultdict
from typing import Dict, List

import fmpy
import pytest
from fmpy.fmi1 import FMICallException
from fuzz_strategies import FuzzSpec, Scenario, scenarios
from hypothesis import HealthCheck, given, seed, settings

from components.arm import ArmParameters, Payload
from components.arm.model import MAX_SUBSTEPS, AnthropomorphicArm
from orchestrator.build.fmu_build import identifiers

FMI2_DISCARD, FMI2_ERROR, FMI2_FATAL = 2, 3, 4  # the same numbers in FMI 3.0
#: The status of a refused step: fmi2DoStep discards, fmi3DoStep returns fmi3Error.
REFUSED_STEP = {2: FMI2_DISCARD, 3: FMI2_ERROR}
EXAMPLES = int(os.environ.get("FUZZ_EXAMPLES", "30"))
SEED = os.environ.get("FUZZ_SEED")
#: An example longer than this is a hang: the watchdog dumps every thread and exits (a
#: guard against hangs, not a timing assertion: timings belong in tests/benchmarks).
WATCHDOG_S = 120.0
INSTANCE_NAME = "fuzzed"  # names no variable of any FMU
_COUNTS: Dict[str, Dict[str, int]] = defaultdict(lambda: defaultdict(int))
# The fuzzed FMUs overflow on purpose (numpy RuntimeWarnings in the FMU code).
pytestmark = [pytest.mark.slow, pytest.mark.fuzz, pytest.mark.filterwarnings("ignore::RuntimeWarning")]


class Fatal(AssertionError):
    """A call returned fmi2Fatal: a Python exception reached pythonfmu."""


@pytest.fixture(scope="module")
def extracted(fmu_paths, fmu3_paths, tmp_path_factory):
    """Each FMU extracted once (instantiating from an extracted folder costs ~5-20 ms)."""
    root = tmp_path_factory.mktemp("fuzz")
    directories = {}

    def directory(identifier, version=2):
        # once only: re-extracting would overwrite a shared library still mapped (the
        # pythonfmu library stays loaded after fmi2FreeInstance), a segmentation fault
        if (identifier, version) not in directories:
            paths = fmu_paths if version == 2 else fmu3_paths
            directories[identifier, version] = fmpy.extract(
                str(paths[identifier]), unzipdir=str(root / f"{identifier}-fmi{version}"))
        return directories[identifier, version]

    yield directory
    shutil.rmtree(root, ignore_errors=True)


# ---------------------------------------------------------------------- property
def names_a_variable(message: str, names: List[str]) -> bool:
    """Does ``message`` name one of ``names`` (a parameter or input, a vector, a group)?

    A name must stand alone (``x_d`` does not count for ``x``); one- and two-letter names
    must also read as a variable: followed by ``=``/``[``/``:`` or after the word
    ``input``/``parameter``.
    """
    for name in names:
        token = re.escape(name)
        if len(name) > 2:
            pattern = rf"(?<![\w.\[]){token}(?![\w])"
        else:
            pattern = (rf"(?:\b(?:input|inputs|parameter|parameters)\s+{token}(?![\w.])|"
                       rf"(?<![\w.\[]){token}(?:\[\d+\])?\s*(?:=|:|\[))")
        if re.search(pattern, message):
            return True
    return False


# ---------------------------------------------------------------------- one run
class Run:
    """Drives one instance through a scenario and checks the property at every call.

    """

    def __init__(self, spec: FuzzSpec, instance, scenario: Scenario, fmi_version: int = 2):
        self.spec, self.instance, self.scenario = spec, instance, scenario
        self.refused_step = REFUSED_STEP[fmi_version]
        self.names = spec.variable_names()
        self.outputs = [p.name for p in spec.outputs if p.type == "Real"]
        self.discards = self.calls = self.steps = 0
        self.trace: List[str] = []

    # what was logged
    def errors(self) -> list:
        return [m for m in self.instance.messages if m.status >= FMI2_ERROR]

    def failed(self) -> bool:
        return bool(self.errors())

    def context(self) -> str:
        log = "\n".join(f"  [{m.status}/{m.category}] {m.message}"
                        for m in self.instance.messages)
        return f"calls: {' '.join(self.trace[-12:])}\nlog:\n{log or '  (nothing)'}"

    def check_errors(self) -> None:
        for m in self.errors():
            assert m.status == FMI2_ERROR and m.category == "logStatusError", \
                f"error logged with status {m.status} / category {m.category!r}\n" + \
                self.context()
            assert names_a_variable(m.message, self.names), \
                f"error message names no parameter or input of the FMU: " \
                f"{m.message!r}\n" + self.context()

    def call(self, label: str, action, *args, step=False):
        """One FMI call: OK/Warning, or for a step Discard after a named error."""
        self.calls += 1
        self.trace.append(label)
        try:
            result = action(*args)
        except FMICallException as error:
            if error.status >= FMI2_FATAL:
                # pythonfmu destroyed the Python instance: skip fmi2Terminate (it may
                # crash the process), free only
                self.instance.initialized = False
                raise Fatal(f"{label} returned status {error.status} (fmi2Fatal): a Python "
                            f"exception reached pythonfmu\n{self.context()}") from None
            assert step and error.status == self.refused_step, \
                f"{label} returned status {error.status}\n{self.context()}"
            assert self.failed(), f"{label} refused the step without logging an " \
                f"error\n{self.context()}"
            self.check_errors()
            self.discards += 1
            return None
        if step:
            assert not self.failed(), f"{label} returned OK/Warning after an error was " \
                f"logged (every later step must be discarded)\n{self.context()}"
        return result

    def set_values(self, values: Dict[str, object], when: str) -> None:
        for name, value in values.items():
            self.call(f"set({name}={value!r}) {when}", self.instance.set, {name: value})

    def read_outputs(self, when: str) -> None:
        values = self.call(f"getReal(outputs) {when}", self.instance.get, *self.outputs)
        self.check_errors()
        if self.failed():
            return
        bad = {n: v for n, v in zip(self.outputs, values) if not math.isfinite(v)}
        assert not bad, f"non-finite outputs with status OK {when}: {bad}\n" + self.context()

    def run(self) -> None:
        s, fmu = self.scenario, self.instance
        self.set_values(s.parameters, "before initialisation")
        self.call("setupExperiment", fmu.slave.setupExperiment, None, s.start_time)
        self.call("enterInitializationMode", fmu.slave.enterInitializationMode)
        fmu.initialized = True
        self.set_values(s.inputs[0], "in initialisation")
        self.call("exitInitializationMode", fmu.slave.exitInitializationMode)
        self.read_outputs("after initialisation")
        for n, inputs in enumerate(s.inputs[1:]):
            t = s.start_time + n * s.step_size
            self.set_values(inputs, f"before step {n}")
            if s.late_parameter is not None and s.late_parameter[0] == n:
                _, name, value = s.late_parameter
                self.set_values({name: value}, f"before step {n} (after initialisation)")
                assert self.failed(), f"setting parameter {name} after initialisation " \
                    f"logged no error\n{self.context()}"
            self.steps += 1
            self.call(f"doStep(t={t!r}, h={s.step_size!r})", fmu.slave.doStep, t,
                      s.step_size, True, step=True)
            self.read_outputs(f"after step {n}")
        self.check_errors()


def check_fresh_instance(open_fmu, spec: FuzzSpec, directory, fmi_version: int) -> None:
    """A new instance with default parameters runs one step without error."""
    with open_fmu(spec.path, INSTANCE_NAME, directory) as fmu:
        fresh = Run(spec, fmu, Scenario(True, {}, 0.0, spec.default_step(), [{}, {}]),
                    fmi_version)
        fresh.run()
        assert not fresh.failed(), "a fresh instance with default parameters failed " \
            f"after an earlier instance's error\n{fresh.context()}"


def fuzz_one(open_fmu, spec: FuzzSpec, directory, scenario: Scenario,
             fmi_version: int = 2) -> Run:
    """Run ``scenario`` on a new instance (``conftest.fmu_instance``: terminated and freed
    at the end, which must succeed) and check the property; after an error, check that a
    fresh instance works."""
    counts = _COUNTS[_label(spec.identifier, fmi_version)]
    faulthandler.dump_traceback_later(WATCHDOG_S, exit=True)
    try:
        with open_fmu(spec.path, INSTANCE_NAME, directory) as fmu:
            run = Run(spec, fmu, scenario, fmi_version)
            try:
                run.run()
            finally:
                counts["examples"] += 1
                counts["steps"] += run.steps
                counts["calls"] += run.calls
        if run.failed():
            counts["refused"] += 1
            check_fresh_instance(open_fmu, spec, directory, fmi_version)
        else:
            counts["clean"] += 1
    finally:
        faulthandler.cancel_dump_traceback_later()
    return run


def _label(identifier: str, fmi_version: int) -> str:
    return identifier if fmi_version == 2 else f"{identifier} (FMI 3.0)"


def fuzz_fmu(identifier, path, directory, open_fmu, examples, fmi_version,
             record_property) -> None:
    """Hypothesis over :func:`scenarios` of one FMU, counted in the summary (the counts go
    to the test report's ``fmu_fuzz`` property: tests/conftest.py writes the section)."""
    spec = FuzzSpec.read(identifier, path)

    @settings(max_examples=examples, deadline=None, database=None,
              derandomize=SEED is None, print_blob=False,
              suppress_health_check=[HealthCheck.function_scoped_fixture,
                                     HealthCheck.too_slow, HealthCheck.data_too_large])
    @given(scenario=scenarios(spec))
    def fuzz(scenario):
        fuzz_one(open_fmu, spec, directory, scenario, fmi_version)

    if SEED is not None:
        fuzz = seed(int(SEED))(fuzz)
    label = _label(identifier, fmi_version)
    _COUNTS[label]["passed"] = 0
    try:
        fuzz()
        _COUNTS[label]["passed"] = 1
    finally:
        record_property("fmu_fuzz", {"label": label, **_COUNTS[label]})


@pytest.mark.parametrize("identifier", identifiers())
def test_fuzz_fmu(identifier, fmu_paths, extracted, open_fmu, record_property):
    """The property on the FMI 2.0 build."""
    fuzz_fmu(identifier, fmu_paths[identifier], extracted(identifier), open_fmu, EXAMPLES, 2,
             record_property)


@pytest.mark.parametrize("identifier", identifiers())
def test_fuzz_fmi3_build(identifier, fmu3_paths, extracted, open_fmu3, record_property):
    """The same property on the FMI 3.0 build."""
    fuzz_fmu(identifier, fmu3_paths[identifier], extracted(identifier, 3), open_fmu3,
             EXAMPLES, 3, record_property)


# ---------------------------------------------------------------------- findings, pinned
def _scenario(parameters=None, inputs=(), step_size=1e-2, steps=2) -> Scenario:
    """A fixed run: ``inputs[0]`` is set in initialisation, ``inputs[n]`` before step n-1."""
    inputs = list(inputs) + [{}] * (steps + 1 - len(inputs))
    return Scenario(False, dict(parameters or {}), 0.0, step_size, inputs)


#: The reproductions of the fixed findings: name -> (FMU, what it was, run).
FORMER_FINDINGS = {
    "CompliantSurface x_o[1]=-1e300 (OverflowError)": (
        "CompliantSurface", "overflow-error-unnamed", _scenario({"x_o[1]": -1e300})),
    "CompliantSurface input x[1]=1e300 (OverflowError)": (
        "CompliantSurface", "overflow-error-unnamed", _scenario(inputs=[{}, {"x[1]": 1e300}])),
    "AnthropomorphicArm x0[2]=-1e300 (OverflowError)": (
        "AnthropomorphicArm", "overflow-error-unnamed", _scenario({"x0[2]": -1e300})),
    "PassivityForceController input x_d[2]=-1e300 (OverflowError)": (
        "PassivityForceController", "overflow-error-unnamed",
        _scenario(inputs=[{}, {"x_d[2]": -1e300}], step_size=2e-3)),
    "FlexibleLinkPlant L=5e-324 (ZeroDivisionError)": (
        "FlexibleLinkPlant", "flexlink-degenerate-unnamed", _scenario({"L": 5e-324})),
    "FlexibleLinkPlant rhoA=5e-324 modes=1 (eigenvalues)": (
        "FlexibleLinkPlant", "flexlink-degenerate-unnamed",
        _scenario({"rhoA": 5e-324, "modes": 1})),
    "FlexibleLinkPlant rhoA=1e-300 (not positive definite)": (
        "FlexibleLinkPlant", "flexlink-degenerate-unnamed", _scenario({"rhoA": 1e-300})),
    "ClosedChainPlant T1=2**53 (math domain error)": (
        "ClosedChainPlant", "closed-chain-domain-unnamed", _scenario(
            {"x0[2]": 1.0178668711100627},
            [{"T1": 9007199254740992.0, "T1_dot": 0.4, "F1": -1.1, "F1_dot": -5.960464477539063e-08,
              "F2": 0.80018, "F2_dot": 4.240734384102121e-149}], step_size=1e-4)),
    "AnthropomorphicArm Dv[3]=Ds[3]=0 (frictionless joint)": (
        "AnthropomorphicArm", "arm-frictionless-unnamed", _scenario({"Dv[3]": 0.0, "Ds[3]": 0.0})),
    "FlexibleLinkPlant L=1e300 (OverflowError)": (
        "FlexibleLinkPlant", "overflow-error-unnamed", _scenario({"L": 1e300})),
    "SingularityRobustID input x_d[1]=3 (unreachable)": (
        "SingularityRobustID", "workspace-unnamed", _scenario(inputs=[{"x_d[1]": 3.0}])),
    "ClosedChainPlant x0[1]=3 (unreachable)": (
        "ClosedChainPlant", "workspace-unnamed", _scenario({"x0[1]": 3.0})),
    "AnthropomorphicArm payload_inertia[1]=5e-324": (
        "AnthropomorphicArm", "payload-unnamed", _scenario({"payload_inertia[1]": 5e-324})),
    "PassivityForceController payload_inertia[2]=5e-324": (
        "PassivityForceController", "payload-unnamed",
        _scenario({"payload_inertia[2]": 5e-324}, step_size=2e-3)),
    "SingularityRobustID input v_d[1]=1e300 (eta_dd)": (
        "SingularityRobustID", "joint-motion-unnamed", _scenario(inputs=[{"v_d[1]": 1e300}])),
    "LineTrajectory length=1e300 duration=1e-9": (
        "LineTrajectory", "output-named", _scenario({"length": 1e300, "duration": 1e-9})),
    "SineTrajectory amplitude=1e300 omega=1e10": (
        "SineTrajectory", "output-named", _scenario({"amplitude": 1e300, "omega": 1e10})),
    "TipPDController Kp=1e300 x_d=1e10 (tau=inf)": (
        "TipPDController", "overflow-ok", _scenario({"Kp": 1e300}, [{}, {"x_d": 1e10}])),
    "HubPDController Kd=1e300 v_d=1e300 (tau=inf)": (
        "HubPDController", "overflow-ok", _scenario({"Kd": 1e300}, [{}, {"v_d": 1e300}])),
    "CompliantSurface k=1e300 x[1]=1e10 (f=inf/nan)": (
        "CompliantSurface", "overflow-ok", _scenario({"k": 1e300}, [{}, {"x[1]": 1e10}])),
    "PassivityTwoPort v_left=f_left_in=1e300 (E=inf)": (
        "PassivityTwoPort", "overflow-ok",
        _scenario(inputs=[{}, {"v_left": 1e300, "f_left_in": 1e300}], step_size=1e-3)),
    "SineTrajectory amplitude=1e10 f_fb=1e300 (power=inf)": (
        "SineTrajectory", "overflow-ok", _scenario({"amplitude": 1e10}, [{}, {"f_fb": 1e300}])),
    "LineTrajectory length=1e10 f_fb[1]=1e300 (power=inf)": (
        "LineTrajectory", "overflow-ok", _scenario({"length": 1e10}, [{}, {"f_fb[1]": 1e300}])),
    "FlexibleLinkPlant max_tip=1e300 tau=1e300 (energy=inf)": (
        "FlexibleLinkPlant", "overflow-ok", _scenario({"max_tip": 1e300}, [{}, {"tau": 1e300}])),
    "PassivityForceController lambda1=1e300 q_dot[1]=1e300 (tau=nan)": (
        "PassivityForceController", "overflow-ok",
        _scenario({"lambda1": 1e300}, [{}, {"q_dot[1]": 1e300}], step_size=2e-3)),
}


@pytest.mark.parametrize("name", list(FORMER_FINDINGS))
def test_former_finding_is_fixed(name, fmu_paths, extracted, open_fmu):
    """Each violation the first fuzzing found, replayed: the property now holds."""
    identifier, _, scenario = FORMER_FINDINGS[name]
    assert name.split()[0] == identifier, f"{name!r} is replayed on {identifier}"
    spec = FuzzSpec.read(identifier, fmu_paths[identifier])
    with open_fmu(spec.path, INSTANCE_NAME, extracted(identifier)) as fmu:
        Run(spec, fmu, scenario).run()


def test_arm_large_static_friction_is_refused_not_hung(fmu_paths, extracted, open_fmu):
    """Static friction Ds[1] = 1e5 (in range) needs more RK4 sub-steps than a 10 ms step may
    take: the step is refused with an error naming Ds, never a hang (before the sub-steps
    were bounded it took 50000 of them; Ds[1] = 1e300 never returned)."""
    with open_fmu(fmu_paths["AnthropomorphicArm"], INSTANCE_NAME,
                  extracted("AnthropomorphicArm")) as fmu:
        fmu.set({"Ds[1]": 1e5})
        fmu.initialize()
        try:
            fmu.step(0.0, 1e-2)
        except FMICallException:
            pass
        refused = any("Ds" in message for message in fmu.errors())
    arm = AnthropomorphicArm(ArmParameters(Ds=(1e5, 15.0, 8.0)),
                             Payload(12.0, (0.0, 0.0, 0.0), (0.0475, 0.0475, 0.015)))
    needed = math.ceil(1e-2 / arm.substep_limit)  # the FMU's defaults but Ds[1]
    assert needed > MAX_SUBSTEPS and refused


def test_outputs_after_a_failure_stay_valid(fmu_paths, extracted, open_fmu):
    """CompliantSurface x_o[1] = -1.797e308, damping = 1.797e308: the initialisation fails
    (an error is logged), and the outputs must still read finite (valid) values."""
    with open_fmu(fmu_paths["CompliantSurface"], INSTANCE_NAME,
                  extracted("CompliantSurface")) as fmu:
        fmu.set({"x_o[1]": -1.7976931348623157e308, "damping": 1.7976931348623157e308})
        fmu.initialize()
        assert fmu.errors()
        outputs = [v.name for v in fmu.model_description.modelVariables
                   if v.causality == "output"]
        values = dict(zip(outputs, fmu.get(*outputs)))
        assert all(math.isfinite(v) for v in values.values()), values
