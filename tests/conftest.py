"""Shared fixtures: private folders for everything the tests write, the package's FMUs
(built on demand) and the test FMUs."""
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from orchestrator.build.fmu_build import (FMI_VERSIONS, HASH_SUFFIX, build_script,
                                          default_fmu_dir, ensure_fmus, identifiers,
                                          is_current, stamped)
from orchestrator.build.native_build import NATIVE, ensure_native, source_hash

HERE = Path(__file__).parent / "orchestrator"


def copy_build(path: Path, folder: Path) -> None:
    """The FMU ``path`` and its source-hash stamp copied into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    for suffix in ("", HASH_SUFFIX):
        shutil.copy2(path.with_name(path.name + suffix), folder)


def seed_builds(fmus: Path, seeds: Path) -> None:
    """Copy into the FMU folder ``fmus`` the builds of the FMU folder ``seeds`` that are
    current (both laid out as ``default_fmu_dir``: the FMI 2.0 builds, ``fmi3/``, and the
    ``native/`` subfolder of each): the pythonfmu builds by their source hash, the native
    builds of those by theirs (their C sources, the pythonfmu build's model description
    and the compiler)."""
    for version in FMI_VERSIONS:
        subfolder = "fmi3" if version == 3 else ""
        seed, target = seeds / subfolder, fmus / subfolder
        target.mkdir(parents=True, exist_ok=True)
        for identifier in identifiers():
            if not is_current(identifier, seed, version):
                continue
            copy_build(seed / f"{identifier}.fmu", target)
            native = seed / "native" / f"{identifier}.fmu"
            if identifier in NATIVE and stamped(native, source_hash(
                    identifier, seed / f"{identifier}.fmu", version)):
                copy_build(native, target / "native")


@pytest.fixture(scope="session", autouse=True)
def private_folders(tmp_path_factory):
    """Every test writes under pytest's own temporary folders only, also where the machine
    is shared with other runs: temporary files (``tempfile`` and ``TMPDIR``, which
    subprocesses and Dask workers inherit) and the FMU builds (``MCOSIM_FMU_DIR``, seeded
    with the builds of the checkout that are current, pythonfmu and native, so nothing is
    rebuilt needlessly: see :func:`seed_builds`)."""
    base = tmp_path_factory.mktemp("private")
    temp, fmus = base / "tmp", base / "fmus"
    temp.mkdir()
    seed_builds(fmus, default_fmu_dir(2))
    saved = {name: os.environ.get(name) for name in ("TMPDIR", "MCOSIM_FMU_DIR")}
    saved_tempdir = tempfile.tempdir
    os.environ.update(TMPDIR=str(temp), MCOSIM_FMU_DIR=str(fmus))
    tempfile.tempdir = str(temp)
    yield base
    tempfile.tempdir = saved_tempdir
    for name, value in saved.items():
        if value is None:
            os.environ.pop(name, None)
        else:
            os.environ[name] = value


@pytest.fixture(scope="session")
def built_fmus():
    """The package's FMUs, built on demand into the default folder."""
    return ensure_fmus()


@pytest.fixture(scope="session")
def seed_fmus():
    """:func:`seed_builds`, the seeding of :func:`private_folders`."""
    return seed_builds


@pytest.fixture(scope="session")
def native_builds(built_fmus):
    """name -> (pythonfmu build, native build) of every FMU with a native model (FMI 2.0),
    in the default folders (the private ones, seeded; built there if missing or stale)."""
    native = ensure_native(python_dir=default_fmu_dir(2))
    return {name: (built_fmus[name], native[name]) for name in NATIVE}


@pytest.fixture(scope="session")
def native_builds3():
    """name -> (pythonfmu3 build, native build) of every FMU with a native model (FMI 3.0),
    as :func:`native_builds`."""
    python = ensure_fmus(list(NATIVE), fmi_version=3)
    native = ensure_native(python_dir=default_fmu_dir(3), fmi_version=3)
    return {name: (python[name], native[name]) for name in NATIVE}


@pytest.fixture(scope="session")
def probe_fmu(tmp_path_factory):
    return build_script(HERE / "test_fmus" / "probe_fmu.py", tmp_path_factory.mktemp("probe"))


@pytest.fixture(scope="session")
def sampler_fmu(tmp_path_factory):
    return build_script(HERE / "test_fmus" / "sampler_fmu.py",
                        tmp_path_factory.mktemp("sampler"))


@pytest.fixture(scope="session")
def plain_gain_fmu(tmp_path_factory):
    """Built with plain ``pythonfmu build``, as a third party would."""
    out = tmp_path_factory.mktemp("plain")
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f",
                    str(HERE / "test_fmus" / "plain_gain.py"), "-d", str(out),
                    "--no-external-tool"], check=True, capture_output=True)
    return out / "PlainGain.fmu"


C_FMUS = HERE / "c_fmus"
C_PLATFORMS = {2: "linux64", 3: "x86_64-linux"}


#: What a stub returns, by return type: an FMI 3.0 function a test FMU does not define.
STUB_RETURNS = {"fmi3Status": "return fmi3Error;", "fmi3Instance": "return NULL;"}


def fmi3_stubs(headers: Path, source: str) -> str:
    """C stubs of every FMI 3.0 function of ``fmi3FunctionTypes.h`` that ``source`` does not
    define (fmpy binds them all when it loads an FMU)."""
    types = (headers / "fmi3FunctionTypes.h").read_text()
    stubs = ['#include <stddef.h>\n#include "fmi3Functions.h"']
    for kind, name, arguments in re.findall(r"typedef (fmi3Status|fmi3Instance) (fmi3\w+)TYPE"
                                            r"\s*\(([^;]*)\);", types):
        if not re.search(rf"\b{name}\(", source):
            stubs.append(f"{kind} {name}({arguments}) {{ {STUB_RETURNS[kind]} }}")
    return "\n".join(stubs) + "\n"


@pytest.fixture(scope="session")
def c_fmu(tmp_path_factory):
    """``c_fmu(name)``: the test FMU ``tests/orchestrator/c_fmus/<name>.c`` with its
    hand-written ``<name>.xml``, compiled now with the system C compiler and the FMI headers
    fmpy ships (an FMU we did not build with pythonfmu). FMI 2.0 if ``name`` ends in 2,
    3.0 if in 3; skipped where no compiler is found."""
    import zipfile

    import fmpy
    from orchestrator.build.host_loader import compiler

    headers = Path(fmpy.__file__).parent / "c-code"
    built = {}

    def build(name: str) -> Path:
        if name in built:
            return built[name]
        cc = compiler()
        if cc is None or not sys.platform.startswith("linux"):
            pytest.skip("no C compiler (or not Linux): the C test FMUs cannot be built")
        version = int(name[-1])
        identifier = re.search(r'modelIdentifier="(\w+)"',
                               (C_FMUS / f"{name}.xml").read_text()).group(1)
        folder = tmp_path_factory.mktemp(f"c-fmu-{name}")
        library = folder / f"{identifier}.so"
        sources = [C_FMUS / f"{name}.c"]
        if version == 3:
            sources.append(folder / "stubs.c")
            sources[-1].write_text(fmi3_stubs(headers, sources[0].read_text()))
        subprocess.run([cc, "-shared", "-fPIC", "-O1", "-Wall", "-I", str(headers), "-o",
                        str(library), *map(str, sources)], check=True, capture_output=True)
        fmu = folder / f"{identifier}.fmu"
        with zipfile.ZipFile(fmu, "w") as archive:
            archive.write(C_FMUS / f"{name}.xml", "modelDescription.xml")
            archive.write(library, f"binaries/{C_PLATFORMS[version]}/{identifier}.so")
            for source in sources:
                archive.write(source, f"sources/{source.name}")
        built[name] = fmu
        return fmu

    return build


# ---------------------------------------------------------------------- fuzzing summary
def fuzz_summary_lines(counts) -> list:
    """The fuzzing summary (tests/fmus/test_fuzz.py): examples (inputs tried) per FMU build
    and in total; ``counts``: label -> the counts one test recorded."""
    if not counts:
        return []
    keys = ("examples", "refused", "clean", "steps", "calls")
    total = {key: sum(c.get(key, 0) for c in counts.values()) for key in keys}
    failed = [label for label, c in counts.items() if not c.get("passed")]
    verdict = f"FAILED on {', '.join(failed)}" if failed else \
        "all survived (no crash, no fmi2Fatal, no hang, no unnamed error, no non-finite " \
        "output with status OK)"
    lines = [f"{total['examples']} examples (inputs tried) on {len(counts)} FMU builds, "
             f"{total['calls']} FMI calls, {total['steps']} steps: {total['refused']} "
             f"refused with an error, {total['clean']} ran without error; {verdict}"]
    for label, c in counts.items():
        lines.append(f"  {label}: {c.get('examples', 0)} examples, {c.get('refused', 0)} "
                     f"refused, {c.get('clean', 0)} clean, {c.get('steps', 0)} steps"
                     + ("" if c.get("passed") else " (FAILED)"))
    return lines


def pytest_terminal_summary(terminalreporter):
    """The section "FMU fuzzing", from the ``fmu_fuzz`` property of the fuzz tests' reports
    (which xdist sends from its workers)."""
    counts = {}
    for reports in terminalreporter.stats.values():
        for report in reports:
            for name, value in getattr(report, "user_properties", ()):
                if name == "fmu_fuzz":
                    counts[value["label"]] = value
    lines = fuzz_summary_lines(counts)
    if lines:
        terminalreporter.section("FMU fuzzing", sep="-")
        for line in lines:
            terminalreporter.write_line(line)
