"""Validation of FMUs, ours and anyone's: what would stop an FMU running in our master,
fmpy's checks, ``fmutool -check`` when installed, and, on the FMUs this package built,
our own conventions.

:func:`check` reports on one FMU (:class:`FmuReport`):

* ``cannot_run``: what would stop it running in our master (an unreadable archive or
  model description, an FMI version other than 2.0 or 3.0, no co-simulation interface,
  ``needsExecutionTool``, FMI 3.0 Clocks, no binary for this platform, or
  whatever else our master refuses when it reads the FMU's interface);
* ``notes``: worth knowing, not stopping it (``canBeInstantiatedOnlyOncePerProcess``);
* ``fmpy`` and ``fmutool``: the findings of fmpy's ``validate_fmu`` and of
  ``fmutool -check``;
* ``conventions`` (only on FMUs of ours, see :func:`is_ours`): the conventions every
  manipulator-cosim FMU promises: a unit on every real variable, a description on every
  variable, and ``initial="exact"`` with a start value on every output. A third-party FMU is not held
  to them.
"""
from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import List, Optional

import fmpy
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from ..core.archives import check_model_description
from ..core.fmu_interface import FmuInterface
from .fmu_build import identifiers
from .native_build import GENERATION_TOOL

#: How the ``generationTool`` of our builds begins: pythonfmu's (``PythonFMU <version>``),
#: pythonfmu3's (``PythonFMU3 <version>``) and our native builds'.
OUR_GENERATION_TOOLS = ("PythonFMU", GENERATION_TOOL)
#: The FMI versions our master runs.
SUPPORTED_FMI_VERSIONS = ("2.0", "3.0")
#: The binaries folder fmpy loads an FMU's shared library from, by FMI version.
PLATFORMS = {"2.0": fmpy.platform, "3.0": fmpy.platform_tuple}
REAL_TYPES = ("Real", "Float32", "Float64")


@dataclass
class FmuReport:
    """What :func:`check` found in one FMU file."""

    path: Path
    model_identifier: str = ""
    fmi_version: str = ""
    generation_tool: str = ""
    ours: bool = False
    cannot_run: List[str] = field(default_factory=list)
    notes: List[str] = field(default_factory=list)
    fmpy: List[str] = field(default_factory=list)
    conventions: List[str] = field(default_factory=list)
    fmutool: List[str] = field(default_factory=list)

    @property
    def runnable(self) -> bool:
        """True when nothing found would stop the FMU running in our master."""
        return not self.cannot_run

    def lines(self) -> List[str]:
        """What ``mcosim validate`` prints under the FMU: the findings with the notes
        (``note:``) after what stops it running."""
        findings = self.findings()
        cut = len(self.cannot_run)
        return findings[:cut] + [f"note: {n}" for n in self.notes] + findings[cut:]

    def findings(self) -> List[str]:
        """Every finding, each with its source: ``cannot run:``, ``fmpy:``,
        ``convention:``, ``fmutool:`` (the notes are no findings)."""
        return ([f"cannot run: {p}" for p in self.cannot_run] + self.fmpy
                + [f"convention: {p}" for p in self.conventions] + self.fmutool)

    def problems(self) -> List[str]:
        """The findings that fail the validation: all of them on an FMU of ours, only
        what stops it running on anyone else's."""
        return self.findings() if self.ours else [f"cannot run: {p}" for p in self.cannot_run]

    def status(self) -> str:
        """``CANNOT RUN``, ``PROBLEM`` (an FMU of ours with findings), ``WARNING`` (a
        third-party FMU with findings that do not stop it running) or ``OK``."""
        if self.cannot_run:
            return "CANNOT RUN"
        if self.findings():
            return "PROBLEM" if self.ours else "WARNING"
        return "OK"

    def about(self) -> str:
        """``Gain2, FMI 2.0, third-party: hand-written test FMU`` (the model identifier,
        the FMI version, whose and the ``generationTool``), empty if unreadable."""
        if not self.model_identifier:
            return ""
        tool = f": {self.generation_tool}" if self.generation_tool else ""
        fmi = f", FMI {self.fmi_version}" if self.fmi_version else ""
        return f"{self.model_identifier}{fmi}, {'ours' if self.ours else 'third-party'}{tool}"


def installed_command(name: str) -> Optional[str]:
    """The command ``name`` next to this Python (a virtual environment's bin/, where pip
    puts a package's commands) or on the PATH; None if neither has it."""
    beside = Path(sys.executable).parent / name
    return str(beside) if beside.is_file() else shutil.which(name)


def _fmutool():
    return installed_command("fmutool")


def fmutool_problems(path: Path) -> List[str]:
    """Findings of ``fmutool -input FMU -check`` (empty when fmutool is not installed)."""
    tool = _fmutool()
    if tool is None:
        return []
    result = subprocess.run([tool, "-input", str(path), "-check"], capture_output=True,
                            text=True)
    lines = (result.stdout + result.stderr).splitlines()
    problems = [f"fmutool: {line.strip()}" for line in lines
                if line.lstrip().startswith(("WARNING", "ERROR", "CRITICAL"))]
    if result.returncode != 0 and not problems:
        problems.append(f"fmutool exited with status {result.returncode}")
    return problems


def fmutool_available() -> bool:
    return _fmutool() is not None


def _model_identifier(md) -> str:
    for interface in (md.coSimulation, md.modelExchange,
                      getattr(md, "scheduledExecution", None)):
        if interface is not None:
            return interface.modelIdentifier
    return ""


def is_ours(md) -> bool:
    """Did this package build the FMU of model description ``md``? Its ``generationTool``
    is pythonfmu's, pythonfmu3's or our native build's and its model identifier is one of
    our FMU types (an FMU someone else built with pythonfmu is not ours, nor is a C FMU
    named like ours)."""
    return ((md.generationTool or "").startswith(OUR_GENERATION_TOOLS)
            and _model_identifier(md) in identifiers())


def convention_problems(path: Path) -> List[str]:
    """Where the FMU ``path`` breaks our conventions (meant for FMUs of ours)."""
    md = read_model_description(str(path), validate=False)
    problems = []
    for v in md.modelVariables:
        if v.type in REAL_TYPES and not (v.unit or (v.declaredType and v.declaredType.unit)):
            problems.append(f"variable {v.name} declares no unit")
        if not v.description:
            problems.append(f"variable {v.name} has no description")
        if v.causality == "output" and (v.initial != "exact" or v.start is None):
            problems.append(f"output {v.name} is not initial=\"exact\" with a start value")
    return problems


def _names(variables) -> str:
    names = [v.name for v in variables]
    return ", ".join(names[:8]) + (f" and {len(names) - 8} more" if len(names) > 8 else "")


def running_problems(path: Path, md) -> List[str]:
    """What in the FMU ``path`` (model description ``md``) would stop it running in our
    master; empty when nothing would."""
    problems = []
    if md.fmiVersion not in SUPPORTED_FMI_VERSIONS:
        return [f"FMI {md.fmiVersion}: our master runs FMI 2.0 and 3.0 FMUs only"]
    cs = md.coSimulation
    if cs is None:
        if md.modelExchange is not None:
            problems.append("model exchange only: our master runs co-simulation FMUs (it "
                            "integrates no model-exchange FMU)")
        elif getattr(md, "scheduledExecution", None) is not None:
            problems.append("scheduled execution only: our master runs co-simulation FMUs")
        else:
            problems.append("not a co-simulation FMU (no CoSimulation element)")
        return problems
    if cs.needsExecutionTool:
        problems.append('needsExecutionTool="true": it needs the tool that exported it '
                        'to run; our master runs self-contained FMUs only')
    clocks = [v for v in md.modelVariables if v.type == "Clock"]
    if clocks:
        problems.append(f"FMI 3.0 Clock variable(s) {_names(clocks)}: our master runs "
                        f"co-simulation without event mode and drives no clocks")
    platform = PLATFORMS[md.fmiVersion]
    binary = f"binaries/{platform}/{cs.modelIdentifier}{fmpy.sharedLibraryExtension}"
    with zipfile.ZipFile(path) as archive:
        names = archive.namelist()
    if binary not in names:
        sources = any(n.startswith("sources/") and not n.endswith("/") for n in names)
        problems.append(f"no binary for this platform ({binary} is missing"
                        + ("; it ships sources, which our master does not compile)"
                           if sources else ")"))
    if not problems:  # anything else the master refuses when it reads the interface
        try:
            FmuInterface.read(path)
        except Exception as error:  # a ConfigurationError, or anything the master trips on
            problems.append(f"our master refuses it: {error}")
    return problems


def _notes(md) -> List[str]:
    cs = md.coSimulation
    if cs is not None and cs.canBeInstantiatedOnlyOncePerProcess:
        return ['canBeInstantiatedOnlyOncePerProcess="true": one instance per process, so '
                'at most one component of a system can use it']
    return []


def fmi_version_of(path) -> str:
    """The ``fmiVersion`` of the FMU file ``path`` ("" if it cannot be read)."""
    try:
        return read_model_description(str(path), validate=False).fmiVersion or ""
    except Exception:
        return ""


def check(path) -> FmuReport:
    """Everything :mod:`this module <orchestrator.build.validation>` finds in the FMU
    file ``path``."""
    path = Path(path)
    report = FmuReport(path)
    try:
        check_model_description(path)
        md = read_model_description(str(path), validate=False)
    except Exception as error:  # whatever makes it unreadable
        report.cannot_run.append(f"its model description cannot be read: {error}")
        return report
    report.model_identifier = _model_identifier(md)
    report.fmi_version = md.fmiVersion or ""
    report.generation_tool = md.generationTool or ""
    report.ours = is_ours(md)
    report.cannot_run = running_problems(path, md)
    report.notes = _notes(md)
    try:
        report.fmpy = [f"fmpy: {p}" for p in validate_fmu(str(path))]
    except Exception as error:
        report.fmpy = [f"fmpy: validation failed: {error}"]
    if report.ours:
        report.conventions = convention_problems(path)
    report.fmutool = fmutool_problems(path)
    return report


def validate(path) -> List[str]:
    """Every finding in the FMU file ``path`` (empty when it is clean): see
    :meth:`FmuReport.findings`."""
    return check(path).findings()
