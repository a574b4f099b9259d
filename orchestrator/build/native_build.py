"""Native C builds of our FMUs (issue 17, begun): no Python in the host.

A native FMU is built from the same model as its pythonfmu build and has the same model
description: the build takes the pythonfmu build's ``modelDescription.xml`` (variables,
value references, units, ranges, dependencies, start values, GUID), generates from it
the table of variables the C code reads (``<id>_variables.h``), and compiles

* ``fmus/native/fmi2_block.c``, the FMI 2.0 interface and state machine over
  ``fmus/native/block.h`` (the C counterpart of ``fmus/block.py`` and ``fmus/slave.py``);
* ``fmus/native/<script>.c``, the FMU's ports mapped onto its model;
* ``components/native/<component>.c``, the model in C (the twin of the Python component)

with the system C compiler and the FMI headers fmpy ships, into
``binaries/linux64/<id>.so``. The FMU carries its C sources in ``sources/`` (with the
generated header), so that it can be compiled elsewhere. The model description differs
in ``generationTool`` alone; saved FMU state (get, set, serialize) is supported.

Native models so far: :data:`NATIVE` (the others are built with pythonfmu only). Native
FMUs go to the subfolder ``native`` of the FMI 2.0 folder.
"""
from __future__ import annotations

import hashlib
import math
import re
import shutil
import subprocess
import tempfile
import zipfile
from pathlib import Path
from typing import Dict, Iterable, List, Optional, Sequence
from xml.etree import ElementTree

import fmpy

from ..core.errors import BuildError, unknown_name
from .fmu_build import (FMUS_DIR, PackageFmus, default_fmu_dir, ensure_fmus, identifiers,
                        stamp, stamped)
from .host_loader import compiler

NATIVE_DIR = FMUS_DIR / "native"
COMPONENTS_NATIVE_DIR = FMUS_DIR.parent / "components" / "native"
#: The FMUs with a native model: identifier -> (FMU file of fmus/native, model files of
#: components/native, without the extension).
NATIVE = {
    "CompliantSurface": ("compliant_surface_fmu", ["compliant_surface", "checks"]),
    "FlexibleLinkPlant": ("flexible_link_plant_fmu", [
        "flexible_link", "dense", "bracketed_root", "gauss_legendre", "null_vector",
        "jacobi_svd", "symmetric_eigen", "matrix_exponential"]),
    "SineTrajectory": ("sine_trajectory_fmu", ["sine_trajectory", "virtual_energy", "checks",
                                               "dense"]),
    "LineTrajectory": ("line_trajectory_fmu", ["line_trajectory", "virtual_energy", "checks",
                                               "dense"]),
    "TipPDController": ("tip_pd_fmu", ["tip_pd"]),
    "HubPDController": ("hub_pd_fmu", ["hub_pd"]),
    "PassivityTwoPort": ("passivity_two_port_fmu", ["passivity"]),
    "ClosedChainPlant": ("closed_chain_plant_fmu", ["closed_chain_mechanism", "constrained_dynamics",
                                                    "closed_chain_ports",
                                                    "two_rpr_generated", "five_bar_generated",
                                                    "checks", "dense"]),
    "AnthropomorphicArm": ("anthropomorphic_arm_fmu", ["arm_model", "arm_generated", "arm_payload",
                                                       "arm_inverse_kinematics", "python_hypot",
                                                       "arm_integrator", "checks",
                                                       "dense", "singular_values", "jacobi_svd"]),
    "PassivityForceController": ("passivity_force_controller_fmu", [
        "force_control", "arm_force_control", "arm_model", "arm_generated", "arm_payload",
        "arm_inverse_kinematics", "python_hypot", "checks", "dense",
        "singular_values", "jacobi_svd"]),
    "SingularityRobustID": ("singularity_robust_id_fmu", ["inverse_dynamics", "closed_chain_mechanism",
                                                          "closed_chain_ports", "singular_values",
                                                          "jacobi_svd",
                                                          "two_rpr_generated",
                                                          "five_bar_generated", "checks", "dense"]),
}
#: The runtime of fmus/native every native FMU compiles, and its FMI layer per version.
RUNTIME = ("block.h", "block.c", "instance.h", "instance.c")
FMI_LAYER = {2: "fmi2_block.c", 3: "fmi3_block.c"}
PLATFORMS = {2: "linux64", 3: "x86_64-linux"}
GENERATION_TOOL = "manipulator-cosim native (C)"
CAUSALITIES = {"parameter": "PARAMETER", "input": "INPUT", "output": "OUTPUT"}


def native_fmu_dir(fmi_version: int = 2) -> Path:
    """Where native FMUs are built by default: ``native`` under the folder of that FMI
    version's pythonfmu builds."""
    return default_fmu_dir(fmi_version) / "native"


def runtime_sources(fmi_version: int = 2) -> List[Path]:
    """The runtime every native FMU of FMI ``fmi_version`` compiles (its model aside)."""
    return [NATIVE_DIR / name for name in (*RUNTIME, FMI_LAYER[fmi_version])]


def sources(identifier: str, fmi_version: int = 2) -> List[Path]:
    """Every C source and header of the native FMU ``identifier`` as FMI ``fmi_version``."""
    if identifier not in NATIVE:
        raise unknown_name("native FMU", identifier, NATIVE)
    script, models = NATIVE[identifier]
    files = runtime_sources(fmi_version) + [NATIVE_DIR / f"{script}.c"]
    for model in models:
        files += [COMPONENTS_NATIVE_DIR / f"{model}.c", COMPONENTS_NATIVE_DIR / f"{model}.h"]
    return files


def _c_number(text: Optional[str], default: float) -> str:
    value = default if text is None else float(text)
    if math.isnan(value):
        return "NAN"
    if math.isinf(value):
        return "INFINITY" if value > 0 else "-INFINITY"
    return repr(value)


#: The FMI types the native runtime has, by the name fmpy gives them (FMI 2.0, 3.0).
KINDS = {"Real": "REAL", "Float64": "REAL", "Integer": "INTEGER", "Int32": "INTEGER",
         "String": "STRING"}
#: How fmus/block.py's choice_parameter ends a string parameter's description.
CHOICES = re.compile(r"\(one of: ([^()]*)\)$")


def _c_text(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def variables_header(model_description: Path) -> str:
    """``<id>_variables.h``: the GUID (FMI 3.0: the instantiation token), the value
    reference of FMI 3.0's independent variable ``time`` (-1 in FMI 2.0) and the table of
    variables of the pythonfmu build's model description: real and integer parameters,
    inputs and outputs, and string parameters that are choices (their allowed texts read
    from the description fmus/block.py's ``choice_parameter`` writes). Anything else is
    a :class:`BuildError`."""
    description = fmpy.read_model_description(str(model_description))
    rows, lists, time_reference = [], [], -1
    for variable in description.modelVariables:
        if variable.causality == "independent" and variable.name == "time":
            time_reference = variable.valueReference
            continue
        kind = KINDS.get(variable.type)
        choices = CHOICES.search(variable.description or "") if kind == "STRING" else None
        if kind is None or variable.causality not in CAUSALITIES or \
                (kind == "STRING" and (choices is None or variable.causality != "parameter")):
            raise BuildError(f"{description.modelName}: variable {variable.name} "
                             f"({variable.type} {variable.causality}) is not supported by the "
                             f"native runtime (real and integer parameters, inputs and "
                             f"outputs, and string parameters that are choices)")
        choice_list = "NULL"
        if choices is None:
            start = _c_number(variable.start, 0.0)
        else:
            texts = [t.strip() for t in choices.group(1).split(",")]
            if variable.start not in texts:
                raise BuildError(f"{description.modelName}: the start {variable.start!r} of "
                                 f"{variable.name} is none of its choices {texts}")
            choice_list = f"CHOICES_{len(lists)}"
            lists.append(f"static const char *const {choice_list}[] = "
                         f"{{{', '.join(_c_text(t) for t in texts)}, NULL}};")
            start = repr(float(texts.index(variable.start)))
        rows.append(f"    {{{_c_text(variable.name)}, {variable.valueReference}, "
                    f"{CAUSALITIES[variable.causality]}, {start}, "
                    f"{_c_number(variable.min, -math.inf)}, "
                    f"{_c_number(variable.max, math.inf)}, {_c_text(variable.unit or '')}, "
                    f"{kind}, {choice_list}}},")
    return "\n".join([
        "/* Generated by mcosim build --native from the model description of the pythonfmu",
        f" * build of {description.modelName}: do not edit. */",
        "#include <math.h>",
        "#include <stddef.h>",
        '#include "block.h"',
        f'const char MODEL_GUID[] = "{description.guid}";',
        f"const long MODEL_TIME_REFERENCE = {time_reference};",
        *lists,
        "const Variable MODEL_VARIABLES[] = {", *rows, "};",
        "const size_t MODEL_VARIABLE_COUNT = sizeof MODEL_VARIABLES / sizeof MODEL_VARIABLES[0];",
        ""])


def native_model_description(text: bytes) -> bytes:
    """The pythonfmu build's model description as the native build declares it (only the
    ``generationTool`` differs)."""
    root = ElementTree.fromstring(text)
    root.set("generationTool", GENERATION_TOOL)
    return ElementTree.tostring(root, encoding="UTF-8", xml_declaration=True)


def build_description(identifier: str, files: Iterable[str]) -> str:
    """FMI 3.0's ``sources/buildDescription.xml``: the C files to compile (C99, the headers
    beside them; the FMI headers come from the building tool) and the maths library."""
    root = ElementTree.Element("fmiBuildDescription", fmiVersion="3.0")
    configuration = ElementTree.SubElement(root, "BuildConfiguration",
                                           modelIdentifier=identifier)
    file_set = ElementTree.SubElement(configuration, "SourceFileSet", language="C99")
    for name in files:
        ElementTree.SubElement(file_set, "SourceFile", name=name)
    ElementTree.SubElement(file_set, "IncludeDirectory", name=".")
    ElementTree.SubElement(configuration, "Library", name="m", external="true")
    ElementTree.indent(root)
    return ElementTree.tostring(root, encoding="unicode", xml_declaration=True) + "\n"


def source_hash(identifier: str, python_build: Path, fmi_version: int = 2) -> str:
    """SHA-256 of the C sources, the pythonfmu build's model description and the compiler."""
    digest = hashlib.sha256(str(compiler()).encode() + b"\0")
    for path in sources(identifier, fmi_version):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    with zipfile.ZipFile(python_build) as archive:
        digest.update(archive.read("modelDescription.xml"))
    return digest.hexdigest()


def build_native(identifier: str, out: Optional[Path] = None,
                 python_build: Optional[Path] = None, fmi_version: int = 2,
                 files: Optional[Sequence[Path]] = None) -> Path:
    """Build the native FMU ``identifier`` as FMI ``fmi_version`` into ``out`` (default
    :func:`native_fmu_dir`) from the pythonfmu build ``python_build`` of that version
    (default: built or found current) and the C ``files`` (default :func:`sources`; a
    model of one's own: :func:`runtime_sources` and its files); returns its path. Raises
    :class:`BuildError` without a C compiler, or when it fails."""
    out = Path(out) if out is not None else native_fmu_dir(fmi_version)
    python_build = python_build or ensure_fmus([identifier], fmi_version=fmi_version)[identifier]
    files = sources(identifier, fmi_version) if files is None else files
    cc = compiler()
    if cc is None:
        raise BuildError("no C compiler found (cc, gcc or clang): native FMUs need one")
    headers = Path(fmpy.__file__).parent / "c-code"
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="mcosim-native-") as temp:
        folder = Path(temp)
        source_dir = folder / "sources"
        source_dir.mkdir()
        for path in files:
            shutil.copy2(path, source_dir / path.name)
        with zipfile.ZipFile(python_build) as archive:
            description = archive.read("modelDescription.xml")
        (folder / "modelDescription.xml").write_bytes(native_model_description(description))
        (source_dir / f"{identifier}_variables.h").write_text(
            variables_header(folder / "modelDescription.xml"))
        c_files = sorted(p.name for p in source_dir.glob("*.c"))
        if fmi_version == 3:
            (source_dir / "buildDescription.xml").write_text(
                build_description(identifier, c_files))
        library = folder / f"{identifier}.so"
        command = [str(cc), "-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Wextra",
                   "-Werror", "-D_POSIX_C_SOURCE=200809L", f"-I{headers}", f"-I{source_dir}",
                   "-o", str(library)] + [str(source_dir / n) for n in c_files] + ["-lm"]
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode != 0:
            raise BuildError(f"compiling the native {identifier} failed:\n{result.stderr}")
        target = out / f"{identifier}.fmu"
        temporary = target.with_suffix(".fmu.tmp")
        with zipfile.ZipFile(temporary, "w", zipfile.ZIP_DEFLATED) as archive:
            archive.write(folder / "modelDescription.xml", "modelDescription.xml")
            archive.write(library, f"binaries/{PLATFORMS[fmi_version]}/{identifier}.so")
            for path in sorted(source_dir.iterdir()):
                archive.write(path, f"sources/{path.name}")
        temporary.replace(target)
    if identifier in NATIVE:
        stamp(target, source_hash(identifier, python_build, fmi_version))
    return target


def ensure_native(names: Optional[Iterable[str]] = None, out: Optional[Path] = None,
                  force: bool = False, report=None, python_dir: Optional[Path] = None,
                  fmi_version: int = 2) -> Dict[str, Path]:
    """Build every native FMU of ``names`` (default: all of :data:`NATIVE`) as FMI
    ``fmi_version`` that is missing or stale, into ``out`` (default
    :func:`native_fmu_dir`), from the pythonfmu builds of that version in ``python_dir``
    (default: their default folder); ``report(identifier, built)`` per FMU. Returns the
    paths."""
    out = Path(out) if out is not None else native_fmu_dir(fmi_version)
    paths = {}
    for identifier in (list(NATIVE) if names is None else names):
        python_build = ensure_fmus([identifier], python_dir,
                                   fmi_version=fmi_version)[identifier]
        target = out / f"{identifier}.fmu"
        current = stamped(target, source_hash(identifier, python_build, fmi_version))
        paths[identifier] = target if current and not force else \
            build_native(identifier, out, python_build, fmi_version)
        if report is not None:
            report(identifier, force or not current)
    return paths


class NativeFmus(PackageFmus):
    """The resolver of the package's FMU types that takes the native build of every type
    that has one (:data:`NATIVE`, built on demand from the pythonfmu build in ``fmu_dir``
    into its subfolder ``native``) and the pythonfmu build of the others; FMU files as
    :class:`~orchestrator.build.fmu_build.PackageFmus`. :attr:`resolved` records which
    build each type resolved to."""

    def __init__(self, fmu_dir: Optional[Path] = None):
        super().__init__(fmu_dir)
        #: type name -> ``"native"`` or ``"python"`` (no native model yet), as resolved.
        self.resolved: Dict[str, str] = {}

    def __call__(self, reference: str, fmi_version: int = 2) -> Path:
        if reference not in identifiers():
            return super().__call__(reference, fmi_version)
        if reference not in NATIVE:
            self.resolved[reference] = "python"
            return super().__call__(reference, fmi_version)
        self.resolved[reference] = "native"
        python_dir = (None if self.fmu_dir is None else
                      self.fmu_dir if fmi_version == 2 else self.fmu_dir / "fmi3")
        out = python_dir / "native" if python_dir is not None else None
        return ensure_native([reference], out, python_dir=python_dir,
                             fmi_version=fmi_version)[reference]

    def note(self) -> str:
        """Which types ran as which build, for the run's notes."""
        native = sorted(n for n, b in self.resolved.items() if b == "native")
        python = sorted(n for n, b in self.resolved.items() if b == "python")
        return f"native build: {', '.join(native) or 'none'}" + (
            f"; pythonfmu build (no native model): {', '.join(python)}" if python else "")

    def __repr__(self) -> str:
        return f"NativeFmus({self.fmu_dir!r})"
