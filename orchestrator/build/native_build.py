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
import shutil
import subprocess
import tempfile
import zipfile
from pathlib import Path
from typing import Dict, Iterable, List, Optional
from xml.etree import ElementTree

import fmpy

from ..core.errors import BuildError, unknown_name
from .fmu_build import FMUS_DIR, default_fmu_dir, ensure_fmus, stamp, stamped
from .host_loader import compiler

NATIVE_DIR = FMUS_DIR / "native"
COMPONENTS_NATIVE_DIR = FMUS_DIR.parent / "components" / "native"
#: The FMUs with a native model: identifier -> (FMU file of fmus/native, model files of
#: components/native, without the extension).
NATIVE = {
    "CompliantSurface": ("compliant_surface_fmu", ["compliant_surface"]),
    "ClosedChainPlant": ("closed_chain_plant_fmu", ["closed_chain_mechanism", "constrained_dynamics",
                                                    "closed_chain_ports",
                                                    "two_rpr_generated", "five_bar_generated",
                                                    "checks", "dense"]),
    "SingularityRobustID": ("singularity_robust_id_fmu", ["inverse_dynamics", "closed_chain_mechanism",
                                                          "closed_chain_ports", "condition_number",
                                                          "numpy_text", "two_rpr_generated",
                                                          "five_bar_generated", "checks", "dense"]),
}
RUNTIME = ("fmi2_block.c", "block.h")
PLATFORM = "linux64"
GENERATION_TOOL = "manipulator-cosim native (C)"
CAUSALITIES = {"parameter": "PARAMETER", "input": "INPUT", "output": "OUTPUT"}


def native_fmu_dir() -> Path:
    """Where native FMUs are built by default: ``native`` under the FMI 2.0 folder."""
    return default_fmu_dir(2) / "native"


def sources(identifier: str) -> List[Path]:
    """Every C source and header of the native FMU ``identifier``."""
    if identifier not in NATIVE:
        raise unknown_name("native FMU", identifier, NATIVE)
    script, models = NATIVE[identifier]
    files = [NATIVE_DIR / name for name in RUNTIME] + [NATIVE_DIR / f"{script}.c"]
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


def _c_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


#: How fmus/block.py's choice_parameter ends the description of a String parameter.
CHOICES = " (one of: "


def _variable_row(model: str, variable) -> str:
    """One row of the table of variables: a Real parameter, input or output, or a String
    parameter with its start value and its choices (from its description)."""
    text = variable.type == "String" and variable.causality == "parameter" and \
        CHOICES in (variable.description or "") and variable.description.endswith(")")
    integer = variable.type == "Integer" and variable.causality == "parameter"
    if not (variable.type == "Real" or text or integer) or variable.causality not in CAUSALITIES:
        raise BuildError(f"{model}: variable {variable.name} ({variable.type} "
                         f"{variable.causality}) is not supported by the native runtime (Real "
                         f"parameters, inputs and outputs, String choice parameters and "
                         f"Integer parameters only)")
    if text:
        choices = variable.description.rsplit(CHOICES, 1)[1][:-1]
        return (f'    {{"{variable.name}", {variable.valueReference}, PARAMETER, 0.0, '
                f'-INFINITY, INFINITY, "", {_c_string(variable.start)}, '
                f'{_c_string(choices)}, 0}},')
    return (f'    {{"{variable.name}", {variable.valueReference}, '
            f'{CAUSALITIES[variable.causality]}, {_c_number(variable.start, 0.0)}, '
            f'{_c_number(variable.min, -math.inf)}, {_c_number(variable.max, math.inf)}, '
            f'{_c_string(variable.unit or "")}, NULL, NULL, {int(integer)}}},')


def variables_header(model_description: Path) -> str:
    """``<id>_variables.h``: the GUID and the table of variables of the pythonfmu build's
    model description (only what the native runtime supports: Real parameters, inputs and
    outputs, String parameters that are choices, Integer parameters; anything else is a
    :class:`BuildError`)."""
    description = fmpy.read_model_description(str(model_description))
    rows = [_variable_row(description.modelName, variable)
            for variable in description.modelVariables]
    return "\n".join([
        "/* Generated by mcosim build --native from the model description of the pythonfmu",
        f" * build of {description.modelName}: do not edit. */",
        "#include <math.h>",
        "#include <stddef.h>",
        '#include "block.h"',
        f'const char MODEL_GUID[] = "{description.guid}";',
        "const Variable MODEL_VARIABLES[] = {", *rows, "};",
        "const size_t MODEL_VARIABLE_COUNT = sizeof MODEL_VARIABLES / sizeof MODEL_VARIABLES[0];",
        ""])


def native_model_description(text: bytes) -> bytes:
    """The pythonfmu build's model description as the native build declares it (only the
    ``generationTool`` differs)."""
    root = ElementTree.fromstring(text)
    root.set("generationTool", GENERATION_TOOL)
    return ElementTree.tostring(root, encoding="UTF-8", xml_declaration=True)


def source_hash(identifier: str, python_build: Path) -> str:
    """SHA-256 of the C sources, the pythonfmu build's model description and the compiler."""
    digest = hashlib.sha256(str(compiler()).encode() + b"\0")
    for path in sources(identifier):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    with zipfile.ZipFile(python_build) as archive:
        digest.update(archive.read("modelDescription.xml"))
    return digest.hexdigest()


def build_native(identifier: str, out: Optional[Path] = None,
                 python_build: Optional[Path] = None) -> Path:
    """Build the native FMU ``identifier`` into ``out`` (default :func:`native_fmu_dir`)
    from the pythonfmu build ``python_build`` (default: built or found current); returns
    its path. Raises :class:`BuildError` without a C compiler, or when it fails."""
    out = Path(out) if out is not None else native_fmu_dir()
    python_build = python_build or ensure_fmus([identifier])[identifier]
    cc = compiler()
    if cc is None:
        raise BuildError("no C compiler found (cc, gcc or clang): native FMUs need one")
    headers = Path(fmpy.__file__).parent / "c-code"
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="mcosim-native-") as temp:
        folder = Path(temp)
        source_dir = folder / "sources"
        source_dir.mkdir()
        for path in sources(identifier):
            shutil.copy2(path, source_dir / path.name)
        with zipfile.ZipFile(python_build) as archive:
            description = archive.read("modelDescription.xml")
        (folder / "modelDescription.xml").write_bytes(native_model_description(description))
        (source_dir / f"{identifier}_variables.h").write_text(
            variables_header(folder / "modelDescription.xml"))
        library = folder / f"{identifier}.so"
        command = [str(cc), "-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Wextra",
                   "-Werror", "-D_POSIX_C_SOURCE=200809L", f"-I{headers}", f"-I{source_dir}",
                   "-o", str(library)] + [str(p) for p in sorted(source_dir.glob("*.c"))] + ["-lm"]
        result = subprocess.run(command, capture_output=True, text=True)
        if result.returncode != 0:
            raise BuildError(f"compiling the native {identifier} failed:\n{result.stderr}")
        target = out / f"{identifier}.fmu"
        temporary = target.with_suffix(".fmu.tmp")
        with zipfile.ZipFile(temporary, "w", zipfile.ZIP_DEFLATED) as archive:
            archive.write(folder / "modelDescription.xml", "modelDescription.xml")
            archive.write(library, f"binaries/{PLATFORM}/{identifier}.so")
            for path in sorted(source_dir.iterdir()):
                archive.write(path, f"sources/{path.name}")
        temporary.replace(target)
    stamp(target, source_hash(identifier, python_build))
    return target


def ensure_native(names: Optional[Iterable[str]] = None, out: Optional[Path] = None,
                  force: bool = False, report=None,
                  python_dir: Optional[Path] = None) -> Dict[str, Path]:
    """Build every native FMU of ``names`` (default: all of :data:`NATIVE`) that is missing
    or stale, from the pythonfmu builds in ``python_dir`` (default: the default folder);
    ``report(identifier, built)`` per FMU. Returns the paths."""
    out = Path(out) if out is not None else native_fmu_dir()
    paths = {}
    for identifier in (list(NATIVE) if names is None else names):
        python_build = ensure_fmus([identifier], python_dir)[identifier]
        target = out / f"{identifier}.fmu"
        current = stamped(target, source_hash(identifier, python_build))
        paths[identifier] = target if current and not force else \
            build_native(identifier, out, python_build)
        if report is not None:
            report(identifier, force or not current)
    return paths
