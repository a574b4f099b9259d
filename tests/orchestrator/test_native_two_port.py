"""The native PassivityTwoPort (components/native/passivity.c, the PO and the two series
or parallel PCs of Ryu, Kwon & Hannaford) against its pythonfmu build: the same outputs
on every step, the same messages for bad parameters, inputs and steps, its String
(choice) parameters through the FMI accessors and a saved state, and a whole
``flexlink-pc`` run."""
from __future__ import annotations

import fmpy
import numpy as np
import pytest

from orchestrator.build.host_loader import compiler
from orchestrator.core.errors import SimulationError
from orchestrator.core.master import Master
from orchestrator.scenarios import get

from native_support import drive, logged_errors, own_callbacks, step_errors

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")
#: The two builds evaluate the same operations in the same order: measured bit for bit
#: (max difference 0) on every output below; the bound is the issue's aim.
RTOL, ATOL = 1e-12, 1e-15
NAME = "PassivityTwoPort"
#: Column of each output in what drive() returns (the model description's order).
F_LEFT, F_RIGHT, E_OBSERVED, E_AFTER, ALPHA_LEFT, ALPHA_RIGHT, D_LEFT, D_RIGHT, CASE = range(9)


def inputs() -> np.ndarray:
    """v_left, v_right, f_left_in, f_right_in: random powers of both signs at both ports
    (cases 1 to 4.2) and zero flows (a PC that cannot act hands its share to the other);
    a left port generating through a variable so small that its square underflows
    (the flow for a series PC, rows 200 and 300; the effort for a parallel PC, row 250)
    with nothing at the right port: the deficit is carried over, kept through a sample
    of zeros (case "carry", no PC can act) and dissipated by the next sample on which a
    PC can act."""
    rng = np.random.default_rng(17)
    u = rng.normal(size=(600, 4))
    u[rng.random(600) < 0.1, 0] = 0.0
    u[rng.random(600) < 0.1, 1] = 0.0
    u[200:202] = [[-1e-170, 0.0, 1e173, 0.0], [0.0, 0.0, 0.0, 0.0]]
    u[250:252] = [[1e173, 0.0, -1e-170, 0.0], [0.0, 0.0, 0.0, 0.0]]
    u[300] = [-1e-170, 0.4, 1e173, -0.2]  # the left series PC cannot act: the right one does
    return u


PARAMETERS = [
    ({}, {0.0, 1.0, 2.0, 3.0, 4.1, 4.2}),
    ({"E0": 0.05, "left_causality": "admittance"}, {0.0, 1.0, 2.0, 3.0, 4.1, 4.2}),
    ({"right_causality": "admittance"}, {0.0, 1.0, 2.0, 3.0, 4.1, 4.2}),
    ({"left_causality": "admittance", "right_causality": "admittance"},
     {0.0, 1.0, 2.0, 3.0, 4.1, 4.2}),
    ({"pc": "off", "E0": 0.01}, {1.0}),
]


@pytest.mark.parametrize("parameters, cases", PARAMETERS)
def test_the_two_port_gives_the_pythonfmu_builds_numbers(native_builds, parameters, cases):
    u = inputs()
    python, native = (drive(p, parameters, u) for p in native_builds[NAME])
    assert set(python[:, CASE]) == cases
    assert np.allclose(native, python, rtol=RTOL, atol=ATOL), np.abs(native - python).max()
    if parameters.get("pc") == "off":  # the observer alone: the efforts pass unchanged
        assert np.array_equal(python[:, [F_LEFT, F_RIGHT]], u[:, 2:])
        assert np.array_equal(python[:, E_AFTER], python[:, E_OBSERVED])
        assert python[:, E_OBSERVED].min() < 0.0
        return
    assert python[-1, D_LEFT] > 0.0 and python[-1, D_RIGHT] > 0.0  # both PCs acted
    carried = 201 if parameters.get("left_causality", "impedance") == "impedance" else 251
    assert set(np.flatnonzero(python[:, E_AFTER] < 0.0)) == {carried - 1, carried}
    assert python[carried, CASE] == 0.0 and python[carried + 1, E_AFTER] >= 0.0
    for side, alpha, f in (("left", ALPHA_LEFT, F_LEFT), ("right", ALPHA_RIGHT, F_RIGHT)):
        series = parameters.get(f"{side}_causality", "impedance") == "impedance"
        # a series PC shows its resistance and changes the effort; a parallel one neither
        assert (python[:, alpha].max() > 0.0) == series
        assert (not np.array_equal(python[:, f], u[:, 2 + (f == F_RIGHT)])) == series


BAD_PARAMETERS = [{"dT": 0.0}, {"dT": float("nan")}, {"E0": -1.0}, {"E0": float("inf")},
                  {"pc": "yes"}, {"left_causality": "Impedance"},
                  {"right_causality": "admittance, impedance"}, {"pc": ""},
                  {"pc": "it's"}, {"right_causality": "x", "dT": -1.0},
                  {"pc": "off", "left_causality": "parallel"}]


@pytest.mark.parametrize("values", BAD_PARAMETERS)
def test_bad_parameters_get_the_pythonfmu_builds_message(native_builds, values):
    python, native = (logged_errors(path, values) for path in native_builds[NAME])
    assert python and native == python


BAD_RUNS = [({}, [[0.1, 0.2, 0.3, 0.4], [0.1, float("nan"), 0.3, 0.4]], 1e-3),
            ({}, [[0.1, 0.2, -float("inf"), 0.4]], 1e-3),
            ({"E0": 2.0}, [[1e200, 0.2, 1e200, 0.4]], 1e-3),  # the observer overflows
            ({"dT": 1e-3}, [[0.1, 0.2, 0.3, 0.4]], 2e-3),
            ({"dT": 5e-4, "pc": "off"}, [[0.1, 0.2, 0.3, 0.4]] * 3, 5.1e-4)]


@pytest.mark.parametrize("parameters, rows, step", BAD_RUNS)
def test_bad_inputs_and_steps_get_the_pythonfmu_builds_message(native_builds, parameters,
                                                               rows, step):
    python, native = (step_errors(path, parameters, np.array(rows), step)
                      for path in native_builds[NAME])
    assert python and native == python


class Slave:
    """Instances of one build through fmpy's FMI 2.0 calls, logging into ``errors``."""

    def __init__(self, path, folder):
        self.description = fmpy.read_model_description(str(path))
        self.directory = fmpy.extract(str(path), str(folder))
        self.vr = {v.name: v.valueReference for v in self.description.modelVariables}
        self.label = folder.name
        self.errors = []
        self.callbacks = own_callbacks(self.errors)

    def instantiated(self):
        from fmpy.fmi2 import FMU2Slave

        fmu = FMU2Slave(guid=self.description.guid, unzipDirectory=self.directory,
                        instanceName=self.label, modelIdentifier=NAME)
        fmu.instantiate(callbacks=self.callbacks, loggingOn=True)
        return fmu

    def started(self, choices: dict):
        fmu = self.instantiated()
        fmu.setupExperiment(startTime=0.0)
        fmu.setString([self.vr[n] for n in choices], list(choices.values()))
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        return fmu

    def run_on(self, fmu, start: int, steps: int) -> list:
        vr, rows = self.vr, []
        for k in range(start, start + steps):
            fmu.setReal([vr["v_left"], vr["v_right"], vr["f_left_in"], vr["f_right_in"]],
                        [np.sin(0.3 * k), np.cos(0.7 * k), 2.0, 1.5])
            fmu.doStep(k * 1e-3, 1e-3)
            rows.append(fmu.getReal([vr["f_left"], vr["E_observed"], vr["case"]]))
        return rows

    def choices(self, fmu) -> list:
        names = ["pc", "left_causality", "right_causality"]
        return [s.decode() for s in fmu.getString([self.vr[n] for n in names])]


def status_of(call, *arguments) -> int:
    from fmpy.fmi1 import FMICallException

    try:
        call(*arguments)
        return 0
    except FMICallException as error:
        return error.status


def choices_and_a_saved_state(slave: Slave) -> tuple:
    """The choices read back, 10 steps, a state saved and serialized, 10 steps on; the
    same 10 steps from that state in an instance started with the default choices, its
    choices; then two refused sets (their statuses): a String set of an output and of a
    choice after initialisation."""
    fmu = slave.started({"pc": "off", "right_causality": "admittance"})
    read = slave.choices(fmu)
    first = slave.run_on(fmu, 0, 10)
    state = fmu.getFMUstate()
    serialized = fmu.serializeFMUstate(state)
    later = slave.run_on(fmu, 10, 10)
    fmu.freeFMUstate(state)
    other = slave.started({})
    restored = other.deSerializeFMUstate(serialized)
    other.setFMUstate(restored)
    other.freeFMUstate(restored)
    again = slave.run_on(other, 10, 10)
    read_again = slave.choices(other)
    refused = [status_of(other.setString, [slave.vr["f_left"]], ["on"]),
               status_of(other.setString, [slave.vr["pc"]], ["on"])]
    for instance in (fmu, other):
        instance.terminate()
        instance.freeInstance()
    return read, first, later, again, read_again, refused


def refusals(slave: Slave) -> list:
    """The statuses of calls of an instance (not initialised) with value references of no
    variable of their type: a Real set and get of a choice, a String get of a Real, and
    a reference of no variable at all."""
    fmu, vr = slave.instantiated(), slave.vr
    statuses = [status_of(fmu.setReal, [vr["pc"]], [1.0]), status_of(fmu.getReal, [vr["pc"]]),
                status_of(fmu.getString, [vr["dT"]]), status_of(fmu.setString, [99], ["on"])]
    fmu.freeInstance()
    return statuses


def test_the_choices_through_the_fmi_accessors_and_a_saved_state(native_builds, tmp_path):
    """Both builds alike: the choices read back as set, a state saved with pc = off and
    serialized restores into an instance started with pc = on (the state holds the
    String values), a choice cannot change after initialisation, and a reference of the
    wrong type is refused with the same message. The native build also refuses a String
    longer than it holds."""
    python, native = (Slave(path, tmp_path / label) for label, path
                      in zip(("python", "native"), native_builds[NAME]))
    ours, theirs = choices_and_a_saved_state(native), choices_and_a_saved_state(python)
    read, first, later, again, read_again, refused = theirs
    assert read == read_again == ["off", "impedance", "admittance"]
    assert later == again and {row[2] for row in first + later} == {1.0}  # pc off
    assert ours[:5] == theirs[:5]
    assert refused == [0, 0] and ours[5] == [3, 3]  # pythonfmu returns OK, C can refuse
    assert refusals(python) == [0] * 4 and refusals(native) == [3] * 4
    vr = native.vr
    fresh = native.instantiated()
    assert status_of(fresh.setString, [vr["pc"]], ["o" * 256]) == 3
    fresh.freeInstance()
    expected = [
        f"fmi2SetString: value reference {vr['f_left']} is no String parameter or input of "
        f"this FMU",
        "fmi2Set(pc): parameter pc is fixed: it cannot change after initialisation",
        f"fmi2SetReal: value reference {vr['pc']} is no real parameter or input of this FMU",
        f"fmi2GetReal: value reference(s) [{vr['pc']}] are not real variables of this FMU",
        f"fmi2GetString: value reference(s) [{vr['dT']}] are not String variables of this FMU",
        "fmi2SetString: value reference 99 is no String parameter or input of this FMU"]
    assert [e.split(": ", 1)[1] for e in python.errors] == expected
    assert [e.split(": ", 1)[1] for e in native.errors] == expected + [
        "fmi2SetString: the value of pc is longer than the 255 bytes this native build holds"]


@pytest.mark.slow  # two runs of 20 s at 1 kHz: about 20 s
def test_flexlink_pc_with_the_native_two_port_source_and_pd_is_the_python_run(native_builds):
    """The whole 20 s of fig. 9's loop with the native two-port, sine source and tip PD
    (the plant stays pythonfmu: over a whole run its loop amplifies last-bit differences,
    test_native_flexible_link.py): every recorded column the Python run's; the PCs act
    on the native PD's torque as on the Python one's."""
    swaps = {"twoport": NAME, "source": "SineTrajectory", "pd": "TipPDController"}
    runs = {}
    for build, label in enumerate(("python", "native")):
        system = get("flexlink-pc").system()
        for component, identifier in swaps.items():
            system.replace(component, str(native_builds[identifier][build]))
        runs[label] = Master(system.resolve()).run()
    python, native = runs["python"], runs["native"]
    assert python.names == native.names and python.data.shape == native.data.shape
    assert python.time[-1] == pytest.approx(20.0)  # the whole run: the PCs keep it stable
    assert np.allclose(native.data, python.data, rtol=RTOL, atol=ATOL), \
        np.abs(native.data - python.data).max()
    assert set(python["twoport.case"]) == {1.0, 2.0, 3.0, 4.1, 4.2}
    assert python["twoport.dissipated_left"][-1] > 0.0
    assert python["twoport.dissipated_right"][-1] > 0.0


def test_flexlink_nopc_with_the_native_two_port_diverges_as_the_python_run(native_builds):
    """The observer alone (pc = off) in the unstable loop: both runs stop at the same step
    (the plant's tip leaves max_tip near 1.1 s) with the same records until then."""
    runs = {}
    for label, path in zip(("python", "native"), native_builds[NAME]):
        system = get("flexlink-nopc").system()
        system.replace("twoport", str(path))
        with pytest.raises(SimulationError) as failure:
            Master(system.resolve()).run()
        assert failure.value.component == "plant"
        runs[label] = failure.value.results
    python, native = runs["python"], runs["native"]
    assert python.names == native.names and len(python.time) == len(native.time) > 1000
    assert np.allclose(native.data, python.data, rtol=RTOL, atol=ATOL), \
        np.abs(native.data - python.data).max()
    assert python["twoport.E_observed"].min() < -1e3  # the PO drifts ever more negative
