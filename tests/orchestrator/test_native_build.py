"""Native C builds (issue 17), FMI 2.0 and 3.0: the same model description as the
pythonfmu build, sources that compile elsewhere, and, with CompliantSurface, the runtime:
the same results within 1e-12, the same messages for bad parameters, the state machine,
saved state and a host with no environment at all."""
from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile

import fmpy
import numpy as np
import pytest
from fmpy.model_description import read_build_description

from orchestrator.build.host_loader import compiler
from orchestrator.build.native_build import GENERATION_TOOL, NATIVE, PLATFORMS, ensure_native
from orchestrator.core.errors import SimulationError
from orchestrator.core.master import Master
from orchestrator.scenarios import get

from native_support import (described, drive, fmi2_in_initialization, fmi2_slave,
                            instance_in_initialization, logged_errors, saved_state_runs,
                            step_errors)

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")
#: Measured agreement of the two builds (numpy's dot and the C sum of three products
#: may round differently in the last place); the issue asks 1e-9 relative.
RTOL, ATOL = 1e-12, 1e-15


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name", list(NATIVE))
def test_the_model_description_is_the_pythonfmu_builds(native_builds, native_builds3, name,
                                                       version):
    python, native = (native_builds if version == 2 else native_builds3)[name]
    assert described(native) == described(python)
    ours, theirs = (fmpy.read_model_description(str(p)) for p in (native, python))
    assert ours.guid == theirs.guid and ours.generationTool == GENERATION_TOOL
    assert ours.fmiVersion == theirs.fmiVersion == f"{version}.0"
    assert ours.coSimulation.canGetAndSetFMUstate and ours.coSimulation.canSerializeFMUstate
    assert [(u.variable.name, [d.name for d in u.dependencies or []])
            for u in ours.outputs] == [(u.variable.name, [d.name for d in u.dependencies or []])
                                       for u in theirs.outputs]
    with zipfile.ZipFile(native) as archive:
        names = archive.namelist()
    assert f"binaries/{PLATFORMS[version]}/{name}.so" in names
    assert f"sources/{name}_variables.h" in names and f"sources/fmi{version}_block.c" in names
    if version == 3:  # what fmpy needs to compile it elsewhere
        configuration, = read_build_description(str(native))
        assert configuration.modelIdentifier == name
        files = configuration.sourceFileSets[0].sourceFiles
        assert sorted(files) == sorted(n[len("sources/"):] for n in names
                                       if n.startswith("sources/") and n.endswith(".c"))


@pytest.mark.slow
def test_an_fmi3_build_compiles_from_its_sources_with_fmpy(native_builds3, tmp_path):
    """fmpy's build_platform_binary (CMake) builds the binary from sources/ and the
    buildDescription.xml alone; the result runs as the shipped one."""
    from fmpy.build import build_platform_binary

    native = native_builds3["CompliantSurface"][1]
    folder = tmp_path / "unzipped"
    with zipfile.ZipFile(native) as archive:
        archive.extractall(folder, [n for n in archive.namelist()
                                    if not n.startswith("binaries/")])
    (tmp_path / "build").mkdir()
    build_platform_binary(folder, build_dir=tmp_path / "build")
    assert (folder / "binaries" / PLATFORMS[3] / "CompliantSurface.so").is_file()
    start = {"x[1]": 1.002}
    rebuilt, shipped = (fmpy.simulate_fmu(str(p), stop_time=0.01, output_interval=0.001,
                                          start_values=start) for p in (folder, native))
    assert rebuilt["f[1]"][-1] == shipped["f[1]"][-1] == pytest.approx(200.0, rel=1e-12)


def test_compliant_surface_gives_the_pythonfmu_builds_numbers(native_builds):
    """A damped slanted plane, points in and out of it, approaching and leaving."""
    rng = np.random.default_rng(17)
    parameters = {"k": 7.5e4, "n[1]": 0.3, "n[2]": -0.4, "n[3]": 0.866, "x_o[1]": 0.1,
                  "x_o[2]": 0.2, "x_o[3]": -0.3, "damping": 250.0}
    inputs = np.hstack([np.array([0.1, 0.2, -0.3]) + rng.normal(scale=0.01, size=(400, 3)),
                        rng.normal(scale=0.5, size=(400, 3))])
    python, native = (drive(p, parameters, inputs) for p in native_builds["CompliantSurface"])
    assert np.count_nonzero(python[:, 4]) > 100  # in contact often, and out of it often
    assert np.allclose(native, python, rtol=RTOL, atol=ATOL), np.abs(native - python).max()


BAD_PARAMETERS = [{"k": -1.0}, {"x_o[2]": float("inf")}, {"damping": float("nan")},
                  {"n[1]": 0.0}, {"n[1]": 0.0, "x_o[1]": 0.5}]


@pytest.mark.parametrize("values", BAD_PARAMETERS)
def test_bad_parameters_get_the_pythonfmu_builds_message(native_builds, values):
    python, native = (logged_errors(path, values) for path in native_builds["CompliantSurface"])
    assert python and native == python


@pytest.mark.parametrize("row", [[0.1, np.nan, 0.3, 0.0, 0.0, 0.0],
                                 [0.1, 0.2, 0.3, 0.0, np.inf, -np.inf]])
def test_a_non_finite_input_gets_the_pythonfmu_builds_message(native_builds, row):
    """The input named and its vector as numpy prints it (block_finite_vector)."""
    python, native = (step_errors(path, {}, np.array([row] * 2))
                      for path in native_builds["CompliantSurface"])
    assert "is not finite" in python[0] and native == python


#: Failures in initialisation mode: a parameter out of range, found by the first get (the
#: model runs there), and a refused call, a set of a value reference of no variable.
FAILURES = {"bad parameter": lambda instance: instance.get_reals(instance.transfer(["f[1]"])),
            "unknown reference": lambda instance: getattr(
                instance._fmu, "setReal" if instance.FMI == "fmi2" else "setFloat64")(
                [99_999], [1.0])}


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("failure", list(FAILURES))
def test_after_a_failure_the_calls_are_refused_in_the_pythonfmu_builds_words(
        native_builds, native_builds3, version, failure):
    """After a failed call in initialisation mode, ExitInitializationMode and a step are
    refused "after an earlier error", naming it: the Python build's messages word for word
    (each build returning its own status: the native build Error, the Python build OK
    from the get and the set, and each a refused step)."""
    from fmpy.fmi1 import FMICallException

    def messages(path):
        with instance_in_initialization(path, {"k": -1.0} if failure == "bad parameter"
                                        else {}) as instance:
            try:
                FAILURES[failure](instance)
            except (SimulationError, FMICallException):
                pass  # the native build returns Error, the Python build's set OK
            for call in (instance.exit_initialization_mode,
                         lambda: instance.do_step(0.0, 1e-3)):
                with pytest.raises(SimulationError):
                    call()
            return [text for status, _, text in instance.messages if status >= 3]

    python, native = (messages(path) for path in
                      (native_builds if version == 2 else native_builds3)["CompliantSurface"])
    fmi = f"fmi{version}"
    first = python[0][len("instance: "):]
    assert first.startswith(f"{fmi}GetReal: parameter k = -1.0 is out of range"
                            if version == 2 else f"{fmi}GetFloat64: parameter k = -1.0")\
        if failure == "bad parameter" else first.startswith(f"{fmi}Set")
    assert python == [
        f"instance: {first}",
        f"instance: refused {fmi}ExitInitializationMode after an earlier error ({first})",
        f"instance: refused {fmi}DoStep at t = 0 s after an earlier error ({first})"]
    assert native == python


@pytest.mark.parametrize("name, kind, variable", [
    ("CompliantSurface", "Real", "k"), ("LineTrajectory", "Integer", "profile"),
    ("ClosedChainPlant", "String", "mechanism")])
def test_a_get_with_unknown_references_reads_the_rest_as_the_pythonfmu_build(
        native_builds, tmp_path, name, kind, variable):
    """A get of a variable between two value references of no variable of its type: the
    variable read, the others 0 (""), and one refusal naming both, as the Python build
    (which returns OK; the native build Error)."""
    import ctypes

    element = {"Real": ctypes.c_double, "Integer": ctypes.c_int, "String": ctypes.c_char_p}
    seen = []
    for k, path in enumerate(native_builds[name]):
        messages = []
        fmu, references = fmi2_in_initialization(path, tmp_path / str(k), messages)
        wanted = (ctypes.c_uint * 3)(99_998, references[variable], 99_999)
        values = (element[kind] * 3)()
        status = getattr(fmu.dll, f"fmi2Get{kind}")(ctypes.c_void_p(fmu.component), wanted,
                                                     ctypes.c_size_t(3), values)
        seen.append((status, list(values), messages))  # before the free: the texts
        fmu.freeInstance()
    (python_status, python, logged), (native_status, native, native_logged) = seen
    assert (python_status, native_status) == (0, 3)
    assert native == python and python[0] in (0, 0.0, b"") and python[1] not in (0, b"")
    assert native_logged == logged == [
        f"instance: fmi2Get{kind}: value reference(s) [99998, 99999] are not "
        f"{'real' if kind == 'Real' else kind} variables of this FMU"]


def test_a_host_with_no_environment_runs_it(native_builds, tmp_path):
    """fmpy in a Python started with an empty environment, in isolated mode: no
    LD_PRELOAD, no PYTHONPATH, no libpython for the FMU to find."""
    native = native_builds["CompliantSurface"][1]
    script = ("import fmpy, sys\n"
              "r = fmpy.simulate_fmu(sys.argv[1], stop_time=0.01, output_interval=0.001,\n"
              "                      start_values={'x[1]': 1.002})\n"
              "print(r['f[1]'][-1])\n")
    result = subprocess.run([sys.executable, "-I", "-c", script, str(native)], env={},
                            capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert float(result.stdout) == pytest.approx(200.0, rel=1e-12)


def test_surface_probe_with_the_native_surface_is_the_python_run(native_builds):
    runs = {}
    for label, path in zip(("python", "native"), native_builds["CompliantSurface"]):
        system = get("surface-probe").system()
        system.replace("surface", str(path))
        runs[label] = Master(system.resolve()).run()
    python, native = runs["python"], runs["native"]
    assert python.names == native.names
    assert np.allclose(native.data, python.data, rtol=RTOL, atol=ATOL)
    assert np.abs(python["surface.f[1]"]).max() == pytest.approx(1000.0, rel=1e-9)


def test_the_native_state_machine_refuses_what_the_python_build_refuses(native_builds, tmp_path):
    """A step before initialisation and a step from the wrong time are fmi2Discard (as the
    Python build's); an unknown value reference, a set after terminate and a second
    terminate are fmi2Error (C can return it from every call); a wrong GUID gives no
    instance, which pythonfmu cannot check."""
    from fmpy.fmi1 import FMICallException

    native = native_builds["CompliantSurface"][1]
    description = fmpy.read_model_description(str(native))
    references = {v.name: v.valueReference for v in description.modelVariables}
    errors = []

    def slave(guid):
        return fmi2_slave(native, tmp_path / "unzipped", errors, "native", guid)

    def status_of(call, *arguments):
        try:
            call(*arguments)
            return 0
        except FMICallException as error:
            return error.status

    fmu = slave(description.guid)
    assert status_of(fmu.doStep, 0.0, 1e-3) == 2  # discard, as the Python build
    assert status_of(fmu.getReal, [99_999]) == 3
    fmu.freeInstance()
    fmu = slave(description.guid)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.doStep(0.0, 1e-3)
    assert status_of(fmu.doStep, 0.5, 1e-3) == 2  # not where the previous step ended
    fmu.terminate()
    assert status_of(fmu.setReal, [references["x[1]"]], [1.0]) == 3
    assert status_of(fmu.terminate) == 3
    fmu.freeInstance()
    with pytest.raises(Exception, match="[Ii]nstantiat"):
        slave("{00000000-0000-0000-0000-000000000000}")
    assert [e.split(": ", 2)[1] for e in errors] == [
        "fmi2DoStep at t = 0 s", "fmi2GetReal", "fmi2DoStep at t = 0.5 s", "fmi2SetReal",
        "fmi2Terminate", "fmi2Instantiate"]  # each refusal logged, naming the call


def test_a_saved_state_restores_bit_for_bit_also_serialized_into_a_new_instance(native_builds,
                                                                                tmp_path):
    """Save, run on, restore, rerun: the same outputs bit for bit; the state serialized
    and restored in a second instance: the same again (fmus/block.py's promise). The
    surface has no state of its own: what the state carries here is the time (a step from
    t = 5 ms is accepted only once it is restored) and the life-cycle mode (the second
    instance steps without initialising)."""
    k = np.arange(25)
    runs = saved_state_runs(native_builds["CompliantSurface"][1], tmp_path / "unzipped",
                            {"x[1]": 1.0 + 0.001 * np.sin(0.3 * k), "v[1]": 0.3 * np.cos(0.3 * k)},
                            ("f[1]", "penetration", "power", "stored_energy"), 1e-3, 5)
    assert runs.restored == runs.straight and runs.other == runs.straight
    assert runs.errors == [] and runs.straight[0] != runs.straight[-1]


def test_the_tests_copy_the_current_native_builds_and_only_those(native_builds,
                                                                  native_builds3, seed_fmus,
                                                                  tmp_path):
    """What the tests' private FMU folders are seeded with (tests/conftest.py): every
    native build whose stamp is its source hash, which then counts as current there (none
    is rebuilt); one whose stamp is not (an older runtime, say) is left out."""
    seeds, target = tmp_path / "seeds", tmp_path / "fmus"
    shutil.copytree(native_builds["CompliantSurface"][0].parent, seeds)
    stale = seeds / "fmi3" / "native" / "SineTrajectory.fmu.source-hash"
    stale.write_text("0" * 64 + "\n")
    seed_fmus(target, seeds)
    for version, builds in ((2, native_builds), (3, native_builds3)):
        folder = target / ("fmi3" if version == 3 else "") / "native"
        copied = {name for name in NATIVE if (folder / f"{name}.fmu").is_file()}
        assert copied == set(NATIVE) - ({"SineTrajectory"} if version == 3 else set())
        built = []
        ensure_native(sorted(copied), out=folder, python_dir=folder.parent,
                      fmi_version=version, report=lambda name, new: built.append(new))
        assert built == [False] * len(copied)
        for name in copied:
            assert (folder / f"{name}.fmu").read_bytes() == builds[name][1].read_bytes()


@pytest.mark.slow
@pytest.mark.parametrize("version", [2, 3])
def test_validate_passes_the_native_builds_as_ours(native_builds, native_builds3, version,
                                                   tmp_path, capsys):
    """fmpy's validation, fmutool -check (where installed) and our conventions, with the
    native builds recognised as ours."""
    from orchestrator.cli import main

    folder = tmp_path / "native"
    folder.mkdir()
    for name, (_, native) in (native_builds if version == 2 else native_builds3).items():
        (folder / f"{name}.fmu").write_bytes(native.read_bytes())
    assert main(["validate", "--dir", str(folder)]) == 0
    out = capsys.readouterr().out
    assert out.count(f"FMI {version}.0, ours: {GENERATION_TOOL}") == len(NATIVE)
    assert f"{len(NATIVE)} FMUs checked" in out and "conventions" in out and "0 problems" in out
