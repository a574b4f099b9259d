"""Every FMU, FMI 2.0 and 3.0, in a host that makes calls our master never makes: an
unknown value reference for every accessor type, calls in the wrong state, bad steps.

What ``fmus/block.py`` promises (issue 16, item 3): no such call raises inside Python
(pythonfmu would answer ``fmi2Fatal`` and destroy the Python instance, and the host's
next call crash), each is logged with status Error naming the call and the reason, and
it is a failure of the instance: the next step is refused (``fmi2Discard`` /
``fmi3Error``) and the instance terminates and frees cleanly. pythonfmu 0.7.0 and
pythonfmu3 0.3.4 return OK from every call but the step whose Python code does not
raise, so the refused call itself returns OK (asserted here, so that a pythonfmu that
can return ``fmi2Error`` shows up).

A regression of the crash kind takes the test process down; the subprocess test at the
end shows it as a failure instead.
"""
from __future__ import annotations

import math
import subprocess
import sys
import textwrap

import pytest
from fmpy.fmi1 import FMICallException

from orchestrator.build.fmu_build import identifiers

FMI_OK, FMI_DISCARD, FMI_ERROR = 0, 2, 3  # the same numbers in FMI 2.0 and 3.0
#: The status of a refused step.
REFUSED_STEP = {2: FMI_DISCARD, 3: FMI_ERROR}
UNKNOWN = 99_999  # no value reference of any FMU
NAMES = identifiers()
#: The FMUs the fast subset checks (the others are marked slow): a stateless one and the
#: arm, whose old build crashed its host.
FAST = ("CompliantSurface", "AnthropomorphicArm")
EVERY_FMU = [name if name in FAST else pytest.param(name, marks=pytest.mark.slow)
             for name in NAMES]


def open_instance(version, name, open_fmu, open_fmu3, fmu_paths, fmu3_paths):
    return open_fmu(fmu_paths[name]) if version == 2 else open_fmu3(fmu3_paths[name])


def expect_refused_step(instance, version, current_time, size, *words):
    """The step is refused with the version's status, after a logged error with ``words``."""
    before = len(instance.errors())
    with pytest.raises(FMICallException) as caught:
        instance.step(current_time, size)
    assert caught.value.status == REFUSED_STEP[version]
    logged = " ".join(instance.errors()[before:])
    assert all(word in logged for word in words), logged


def fmpy_slave(instance):
    """The fmpy FMU2Slave or FMU3Slave behind an instance of ``conftest``."""
    return getattr(instance.slave, "fmu3", instance.slave)


def strings(values):
    """fmpy's FMI 2.0 getString returns bytes, its FMI 3.0 one str."""
    return [v.decode() if isinstance(v, bytes) else v for v in values]


def terminate_and_free_cleanly(instance) -> None:
    """Terminate returns OK (the context manager then frees)."""
    fmpy_slave(instance).terminate()
    instance.initialized = False


# ---------------------------------------------------------------- unknown value references
#: (call, arguments) with an unknown value reference, per FMI version (fmpy method names).
UNKNOWN_CALLS = {
    2: [("getReal", ([UNKNOWN],)), ("getInteger", ([UNKNOWN],)),
        ("getBoolean", ([UNKNOWN],)), ("getString", ([UNKNOWN],)),
        ("setReal", ([UNKNOWN], [1.0])), ("setInteger", ([UNKNOWN], [1])),
        ("setBoolean", ([UNKNOWN], [True])), ("setString", ([UNKNOWN], ["x"]))],
    3: [("getFloat64", ([UNKNOWN],)), ("getInt32", ([UNKNOWN],)),
        ("getInt64", ([UNKNOWN],)), ("getUInt64", ([UNKNOWN],)),
        ("getBoolean", ([UNKNOWN],)), ("getString", ([UNKNOWN],)),
        ("setFloat64", ([UNKNOWN], [1.0])), ("setInt32", ([UNKNOWN], [1])),
        ("setInt64", ([UNKNOWN], [1])), ("setUInt64", ([UNKNOWN], [1])),
        ("setBoolean", ([UNKNOWN], [True])), ("setString", ([UNKNOWN], ["x"]))],
}


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name", EVERY_FMU)
def test_every_accessor_refuses_an_unknown_value_reference(
        version, name, open_fmu, open_fmu3, fmu_paths, fmu3_paths):
    with open_instance(version, name, open_fmu, open_fmu3, fmu_paths, fmu3_paths) as instance:
        instance.initialize()
        slave = fmpy_slave(instance)
        for _ in range(3):  # formerly a few of these crashed the host on the next step
            for call, arguments in UNKNOWN_CALLS[version]:
                before = len(instance.errors())
                result = getattr(slave, call)(*arguments)  # returns OK: fmpy raises not
                logged = " ".join(instance.errors()[before:])
                assert str(UNKNOWN) in logged and call[3:] in logged, (call, logged)
                if call.startswith("get"):
                    assert strings(result) in ([0], [""]), (call, result)
        assert max(m.status for m in instance.messages) == FMI_ERROR  # no Fatal
        expect_refused_step(instance, version, 0.0, instance.step_size(),
                            "refused", "earlier error", str(UNKNOWN))
        # the known variables still read, the instance terminates and frees
        output = next(v for v in instance.model_description.modelVariables
                      if v.causality == "output")
        assert math.isfinite(instance.get(output.name)[0])
        terminate_and_free_cleanly(instance)


@pytest.mark.parametrize("version", [2, 3])
def test_a_value_reference_of_another_type_is_refused(version, open_fmu, open_fmu3,
                                                      fmu_paths, fmu3_paths):
    """A real's value reference through the integer and string accessors, and back."""
    with open_instance(version, "PassivityTwoPort", open_fmu, open_fmu3, fmu_paths,
                       fmu3_paths) as instance:
        slave = fmpy_slave(instance)
        real = instance.variables["dT"].valueReference
        text = next(v for v in instance.model_description.modelVariables
                    if v.type == "String")
        integer_get = "getInteger" if version == 2 else "getInt32"
        real_get = "getReal" if version == 2 else "getFloat64"
        assert getattr(slave, integer_get)([real]) == [0]
        assert strings(slave.getString([real])) == [""]
        assert getattr(slave, real_get)([text.valueReference]) == [0.0]
        assert len(instance.errors()) == 3, instance.errors()
        assert strings(slave.getString([text.valueReference])) == [text.start]  # right type
        instance.initialize()
        expect_refused_step(instance, version, 0.0, instance.step_size(), "earlier error")


@pytest.mark.parametrize("version", [2, 3])
def test_integer_and_string_accessors_still_work(version, open_fmu, open_fmu3, fmu_paths,
                                                 fmu3_paths):
    for name in NAMES:
        path = (fmu_paths if version == 2 else fmu3_paths)[name]
        with (open_fmu if version == 2 else open_fmu3)(path) as instance:
            slave = fmpy_slave(instance)
            for variable in instance.model_description.modelVariables:
                if variable.type == "String":
                    assert strings(slave.getString([variable.valueReference])) == \
                        [variable.start]
                    slave.setString([variable.valueReference], [variable.start])
                elif variable.type in ("Integer", "Int32"):
                    get = slave.getInteger if version == 2 else slave.getInt32
                    assert get([variable.valueReference]) == [int(variable.start)]
                    (slave.setInteger if version == 2 else slave.setInt32)(
                        [variable.valueReference], [int(variable.start)])
            assert instance.errors() == [], (name, instance.errors())
            instance.initialize()
            instance.step(0.0, instance.step_size())
            assert instance.errors() == [], (name, instance.errors())


# ---------------------------------------------------------------- the state machine
@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name", FAST)  # the shared base's check: two FMUs suffice
def test_a_step_before_initialisation_is_refused(version, name, open_fmu, open_fmu3,
                                                 fmu_paths, fmu3_paths):
    with open_instance(version, name, open_fmu, open_fmu3, fmu_paths, fmu3_paths) as instance:
        expect_refused_step(instance, version, 0.0, instance.step_size(),
                            "DoStep", "not allowed before initialisation")
    with open_instance(version, name, open_fmu, open_fmu3, fmu_paths, fmu3_paths) as instance:
        instance.enter_initialization()
        expect_refused_step(instance, version, 0.0, instance.step_size(),
                            "DoStep", "not allowed in initialization mode")


#: Every bad step, on the two FMUs of the fast subset (the check is the shared base's: each
#: FMU instance costs half a second here, and the unknown-reference test covers all).
BAD_STEPS = [(name, bad) for name in FAST for bad in ("zero", "negative", "nan step",
                                                      "infinite step", "nan time", "behind",
                                                      "ahead")]


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name, bad", BAD_STEPS)
def test_a_bad_step_is_refused(version, name, bad, open_fmu, open_fmu3, fmu_paths,
                               fmu3_paths):
    with open_instance(version, name, open_fmu, open_fmu3, fmu_paths, fmu3_paths) as instance:
        instance.initialize()
        h = instance.step_size()
        instance.step(0.0, h)  # fixes the time for FMI 3.0 (pythonfmu3 passes no start)
        current, size, words = {
            "zero": (h, 0.0, ("step size 0.0 s",)),
            "negative": (h, -1e-3, ("step size -0.001 s",)),
            "nan step": (h, math.nan, ("step size nan s",)),
            "infinite step": (h, math.inf, ("step size inf s",)),
            "nan time": (math.nan, h, ("communication point nan s is not finite",)),
            "behind": (0.0, h, ("is not where the previous step ended",)),
            "ahead": (5 * h, h, ("is not where the previous step ended",)),
        }[bad]
        expect_refused_step(instance, version, current, size, *words)
        expect_refused_step(instance, version, h, h, "earlier error")  # permanent
        terminate_and_free_cleanly(instance)


def test_the_first_fmi2_step_starts_at_the_start_time(open_fmu, fmu_paths):
    with open_fmu(fmu_paths["CompliantSurface"]) as instance:
        instance.initialize(start_time=2.0)
        instance.step(2.0, 1e-3)
        instance.step(2.001, 1e-3)  # within the tolerance of 1e-9 relative
        expect_refused_step(instance, 2, 0.0, 1e-3, "not where the previous step ended")
    with open_fmu(fmu_paths["CompliantSurface"]) as instance:
        instance.initialize(start_time=2.0)
        expect_refused_step(instance, 2, 0.0, 1e-3, "not where the previous step ended",
                            "2.0 s")


#: (the calls before, the call in the wrong state, words of its logged error)
WRONG_STATE = [
    ((), "exit", "ExitInitializationMode: not allowed before initialisation"),
    ((), "terminate", "Terminate: not allowed before initialisation"),
    (("enter",), "enter", "EnterInitializationMode: not allowed in initialization mode"),
    (("enter",), "setup", "SetupExperiment: not allowed in initialization mode"),
    (("enter", "exit"), "exit", "ExitInitializationMode: not allowed after initialisation"),
    (("enter", "exit"), "enter", "EnterInitializationMode: not allowed after initialisation"),
    (("enter", "exit"), "setup", "SetupExperiment: not allowed after initialisation"),
    (("enter", "exit", "terminate"), "terminate", "Terminate: not allowed after terminate"),
    (("enter", "exit", "terminate"), "set", "SetReal: not allowed after terminate"),
    (("enter", "exit", "terminate"), "step", "DoStep at t = 0 s: not allowed after terminate"),
]


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("before, call, words", WRONG_STATE)
def test_a_call_in_the_wrong_state_is_refused(version, before, call, words, open_fmu,
                                              open_fmu3, fmu_paths, fmu3_paths):
    if call == "setup" and version == 3:
        pytest.skip("pythonfmu3 calls no setup experiment (fmi3 has none)")
    if version == 3:
        words = words.replace("SetReal", "SetFloat64")
    with open_instance(version, "CompliantSurface", open_fmu, open_fmu3, fmu_paths,
                       fmu3_paths) as instance:
        slave = fmpy_slave(instance)
        calls = {
            "enter": (lambda: slave.enterInitializationMode()) if version == 2 else
                     (lambda: slave.enterInitializationMode(startTime=0.0)),
            "exit": slave.exitInitializationMode,
            "setup": lambda: slave.setupExperiment(startTime=0.0),
            "terminate": slave.terminate,
            "set": lambda: instance.set({"x[1]": 0.1}),
            "step": lambda: instance.step(0.0, 1e-3),
        }
        for done in before:
            calls[done]()
        if call == "step":
            expect_refused_step(instance, version, 0.0, 1e-3, f"fmi{version}" + words)
            return
        calls[call]()  # returns OK: pythonfmu cannot return an error from this call
        assert any(f"fmi{version}{words}" in e for e in instance.errors()), instance.errors()
        if "exit" in before and "terminate" not in before:  # a failure: no step after it
            expect_refused_step(instance, version, 0.0, 1e-3, "earlier error")
        instance.initialized = "enter" in before and "terminate" not in before


@pytest.mark.parametrize("version", [2, 3])
def test_a_legal_sequence_logs_nothing(version, open_fmu, open_fmu3, fmu_paths, fmu3_paths):
    with open_instance(version, "CompliantSurface", open_fmu, open_fmu3, fmu_paths,
                       fmu3_paths) as instance:
        instance.initialize()
        for k in range(100):  # t as k*h, as many masters compute it
            instance.step(k * 1e-3, 1e-3)
        assert instance.errors() == []
        terminate_and_free_cleanly(instance)
        assert instance.errors() == []


@pytest.mark.xfail(strict=True, reason=(
    "pythonfmu 0.7.0 / pythonfmu3 0.3.4 drop the GUID / instantiation token: "
    "CppfmuInstantiateSlave in pythonfmu-export/src/pythonfmu/PySlaveInstance.cpp "
    "ignores its second parameter and passes nothing of it to Python"))
@pytest.mark.parametrize("version", [2, 3])
def test_a_wrong_guid_is_refused(version, fmu_paths, fmu3_paths):
    import fmpy
    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi3 import FMU3Slave
    path = (fmu_paths if version == 2 else fmu3_paths)["CompliantSurface"]
    md = fmpy.read_model_description(str(path))
    folder = fmpy.extract(str(path))
    cls = FMU2Slave if version == 2 else FMU3Slave
    slave = cls(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=folder,
                modelIdentifier=md.coSimulation.modelIdentifier, instanceName="wrong")
    try:
        slave.instantiate()
    except Exception:
        return  # refused: the test passes (and the xfail turns strict-failed)
    slave.freeInstance()
    raise AssertionError("instantiated with a wrong GUID / instantiation token")


# ---------------------------------------------------------------- in a separate host
HOST = textwrap.dedent('''
    import sys, fmpy
    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi3 import FMU3Slave
    path, version = sys.argv[1], int(sys.argv[2])
    md = fmpy.read_model_description(path)
    slave = (FMU2Slave if version == 2 else FMU3Slave)(
        guid=md.guid, unzipDirectory=fmpy.extract(path),
        modelIdentifier=md.coSimulation.modelIdentifier, instanceName="host")
    slave.instantiate()
    if version == 2:
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
    else:
        slave.enterInitializationMode(startTime=0.0)
    slave.exitInitializationMode()
    integer = slave.getInteger if version == 2 else slave.getInt32
    for _ in range(5):
        integer([99999]); slave.getString([99999]); slave.setString([99999], ["x"])
        slave.getBoolean([99999])
    try:
        slave.doStep(0.0, 1e-3)
    except Exception as error:
        print("STEP", error)
    slave.terminate()
    slave.freeInstance()
    print("HOST STILL RUNNING")
''')


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name", ["CompliantSurface", "AnthropomorphicArm"])
def test_a_host_survives_unknown_value_references(name, version, fmu_paths, fmu3_paths,
                                                  tmp_path):
    """In a fresh process (before the guards: fmi2Fatal, then a crash, e.g. "corrupted
    double-linked list", exit -6)."""
    script = tmp_path / "host.py"
    script.write_text(HOST)
    path = (fmu_paths if version == 2 else fmu3_paths)[name]
    result = subprocess.run([sys.executable, str(script), str(path), str(version)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr[-2000:]
    status = {2: "status 2 (discard)", 3: "status 3 (error)"}[version]
    assert f"fmi{version}DoStep failed with {status}" in result.stdout, result.stdout
    assert "HOST STILL RUNNING" in result.stdout
