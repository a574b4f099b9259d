"""Build the package's FMUs as FMI 2.0 or 3.0, skipping those whose sources did not change.

Each FMU in :data:`fmus.FMU_SCRIPTS` is built from its script with ``components/`` and the
shared FMU modules (every module of ``fmus/`` that is not an FMU script: the slave bases
and the port declarations shared by several FMUs) bundled into the FMU's resources as a
package unique to the build (:mod:`orchestrator.build.fmu_staging`: ``mcosim_<tag>``, so
that an FMU imports only its own code, whatever else the process has loaded):

* FMI 2.0: ``pythonfmu build -f <slave module> <package> --no-external-tool
  --handle-state --serialize-state``;
* FMI 3.0: the same with ``pythonfmu3``, the slave module defining the FMI 3.0 class of
  the script's FMU (:func:`fmus.slave3.fmi3_variant`).

The FMUs get the loader of :mod:`orchestrator.build.host_loader` (where a C compiler is at
hand), so that non-Python hosts can load them without a special environment.

A content hash of everything that goes into an FMU (the script, the shared modules, every
file of ``components/``, the FMI version, the version of the library that builds it, the
staging and the loader with the libpython it names) is stored next to it; an FMU whose
hash matches is not rebuilt. FMI 3.0 FMUs go to the subfolder ``fmi3`` of the FMI 2.0
folder. Building needs no network.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Dict, Iterable, Optional

import pythonfmu
import pythonfmu3

import components
import fmus

from ..core.errors import BuildError, unknown_name
from ..core.system import fmu_file
from . import fmu_staging, host_loader

FMUS_DIR = Path(fmus.__file__).resolve().parent
COMPONENTS_DIR = Path(components.__file__).resolve().parent
HASH_SUFFIX = ".source-hash"
FMI_VERSIONS = (2, 3)
BUILDERS = {2: ("pythonfmu", pythonfmu.__version__), 3: ("pythonfmu3", pythonfmu3.__version__)}
#: The options of every build: no external tool, and the FMU state can be saved, restored
#: and serialized (implemented in fmus/block.py).
BUILD_OPTIONS = ("--no-external-tool", "--handle-state", "--serialize-state")


def shared_modules(fmus_dir: Path = FMUS_DIR) -> list:
    """The modules of ``fmus_dir`` bundled into every FMU (all but the FMU scripts)."""
    scripts = set(fmus.FMU_SCRIPTS.values()) | {"__init__.py"}
    return sorted(p for p in Path(fmus_dir).glob("*.py") if p.name not in scripts)


def check_fmi_version(fmi_version) -> int:
    """``fmi_version`` as 2 or 3, or a :class:`BuildError` naming the allowed values."""
    if str(fmi_version) not in ("2", "3"):
        raise BuildError(f"FMI version {fmi_version!r} is not one of: 2, 3")
    return int(fmi_version)


def default_fmu_dir(fmi_version: int = 2) -> Path:
    """Where FMUs are built when no folder is given.

    For FMI 2.0: ``$MCOSIM_FMU_DIR`` if set; else ``build/fmus`` of the source checkout
    for an editable install (the folder holding ``pyproject.toml`` above the package);
    else a per-user cache folder (``$XDG_CACHE_HOME/manipulator-cosim/fmus``). FMI 3.0
    FMUs go to the subfolder ``fmi3`` of that folder.
    """
    if os.environ.get("MCOSIM_FMU_DIR"):
        base = Path(os.environ["MCOSIM_FMU_DIR"]).expanduser().resolve()
    elif (FMUS_DIR.parent / "pyproject.toml").is_file():
        base = FMUS_DIR.parent / "build" / "fmus"
    else:
        cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
        base = cache / "manipulator-cosim" / "fmus"
    return base / "fmi3" if check_fmi_version(fmi_version) == 3 else base


def identifiers() -> list:
    """Model identifiers of every FMU the package defines."""
    return list(fmus.FMU_SCRIPTS)


def _script(identifier: str) -> Path:
    try:
        return FMUS_DIR / fmus.FMU_SCRIPTS[identifier]
    except KeyError:
        raise BuildError(f"unknown FMU {identifier!r}; the package defines: "
                         f"{', '.join(identifiers())}") from None


def content_hash(script: Path, fmi_version: int = 2, sources: Optional[Path] = None) -> str:
    """SHA-256 of everything staged into the FMU of ``script`` (see the module docstring):
    the script, the shared modules and ``components/`` of ``sources`` (default: the
    package's), the FMI version, the building library and its options, the staging."""
    library, version = BUILDERS[check_fmi_version(fmi_version)]
    root = Path(sources) if sources is not None else FMUS_DIR.parent
    digest = hashlib.sha256(f"FMI {fmi_version}, {library} {version}, "
                            f"{' '.join(BUILD_OPTIONS)}\n".encode())
    digest.update(Path(fmu_staging.__file__).read_bytes() + b"\0")
    files = [Path(script)] + shared_modules(root / "fmus")
    files += sorted(p for p in (root / "components").rglob("*.py")
                    if "__pycache__" not in p.parts)
    for path in files:
        name = path.relative_to(root) if path.is_relative_to(root) else path.name
        digest.update(str(name).encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()


def source_hash(identifier: str, fmi_version: int = 2) -> str:
    """SHA-256 of every source that goes into the FMU ``identifier`` of ``fmi_version``:
    :func:`content_hash` and the host loader."""
    digest = hashlib.sha256(content_hash(_script(identifier), fmi_version).encode())
    if host_loader.loader_available():
        digest.update(host_loader.source_text(fmi_version) + host_loader.host_file_text().encode())
    return digest.hexdigest()


def fmu_path(identifier: str, out: Optional[Path] = None, fmi_version: int = 2) -> Path:
    return Path(out or default_fmu_dir(fmi_version)) / f"{identifier}.fmu"


def stamped(path: Path, digest: str) -> bool:
    """True when the FMU ``path`` exists and its stamp (``<path>.source-hash``) is
    ``digest``."""
    stamp = path.with_name(path.name + HASH_SUFFIX)
    return path.is_file() and stamp.is_file() and stamp.read_text().strip() == digest


def stamp(path: Path, digest: str) -> None:
    """Record that the FMU ``path`` was built from the sources of ``digest``."""
    path.with_name(path.name + HASH_SUFFIX).write_text(digest + "\n")


def is_current(identifier: str, out: Optional[Path] = None, fmi_version: int = 2) -> bool:
    """True when the built FMU exists and was built from the current sources."""
    return stamped(fmu_path(identifier, out, fmi_version), source_hash(identifier, fmi_version))


def build_script(script: Path, out: Path, fmi_version: int = 2,
                 sources: Optional[Path] = None) -> Path:
    """Build the FMU defined by the slave ``script`` into ``out``; returns its path.

    The script may subclass :class:`fmus.slave.CosimSlave`: ``components/`` and the shared
    FMU modules of ``sources`` (a folder holding both packages; default: the package's)
    are bundled with it under the build's own package name
    (:mod:`orchestrator.build.fmu_staging`). The FMU is named after the slave class (the
    model identifier) and replaces an older file atomically.
    """
    out, script = Path(out), Path(script)
    fmi_version = check_fmi_version(fmi_version)
    root = Path(sources) if sources is not None else FMUS_DIR.parent
    tag = content_hash(script, fmi_version, sources)[:fmu_staging.TAG_LENGTH]
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="mcosim-build-") as temp:
        staging = Path(temp) / "stage"
        slave = fmu_staging.stage(script, root / "components", shared_modules(root / "fmus"),
                                  staging, tag, fmi_version)
        dest = Path(temp) / "out"
        command = [sys.executable, "-m", BUILDERS[fmi_version][0], "build", "-f", str(slave),
                   "-d", str(dest), *BUILD_OPTIONS, str(staging / fmu_staging.package_name(tag))]
        result = subprocess.run(command, capture_output=True, text=True, cwd=temp)
        built = sorted(dest.glob("*.fmu")) if dest.is_dir() else []
        if result.returncode != 0 or len(built) != 1:
            raise BuildError(f"building an FMU from {script} failed:\n"
                             f"{result.stdout}{result.stderr}")
        if host_loader.loader_available():
            host_loader.install(built[0], built[0].stem, fmi_version)
        target = out / built[0].name
        temporary = target.with_suffix(".fmu.tmp")
        shutil.move(str(built[0]), str(temporary))
        os.replace(temporary, target)
    return target


def build_fmu(identifier: str, out: Optional[Path] = None, fmi_version: int = 2) -> Path:
    """Build one of the package's FMUs into ``out`` and stamp its source hash."""
    target = build_script(_script(identifier), Path(out or default_fmu_dir(fmi_version)),
                          fmi_version)
    if target.name != f"{identifier}.fmu":
        raise BuildError(f"{_script(identifier).name} built {target.name}, "
                         f"expected {identifier}.fmu")
    stamp(target, source_hash(identifier, fmi_version))
    return target


def ensure_fmus(names: Optional[Iterable[str]] = None, out: Optional[Path] = None,
                force: bool = False, report=None, fmi_version: int = 2) -> Dict[str, Path]:
    """Build every FMU in ``names`` (default: all) of ``fmi_version`` that is missing or stale.

    ``report(identifier, built)`` is called for each FMU if given. Returns the paths.
    """
    paths = {}
    for identifier in (identifiers() if names is None else names):
        built = force or not is_current(identifier, out, fmi_version)
        paths[identifier] = (build_fmu(identifier, out, fmi_version) if built
                             else fmu_path(identifier, out, fmi_version))
        if report is not None:
            report(identifier, built)
    return paths


class PackageFmus:
    """The resolver of the package's FMU types (see
    :data:`orchestrator.core.system.FmuResolver`): a type name is built on demand (or found
    current) in ``fmu_dir`` (default :func:`default_fmu_dir`), any other reference must be
    an FMU file."""

    def __init__(self, fmu_dir: Optional[Path] = None):
        self.fmu_dir = fmu_dir

    def __call__(self, reference: str, fmi_version: int = 2) -> Path:
        if reference in fmus.FMU_SCRIPTS:
            return ensure_fmus([reference], self.fmu_dir, fmi_version=fmi_version)[reference]
        if reference.endswith(".fmu") or Path(reference).is_file():
            return fmu_file(reference, fmi_version, identifiers())
        raise unknown_name("FMU type", reference, identifiers())

    def __repr__(self) -> str:
        return f"PackageFmus({self.fmu_dir!r})"
