"""Build the package's FMUs with pythonfmu, skipping those whose sources did not change.

Each FMU in :data:`fmus.FMU_SCRIPTS` is built from its script with ``components/`` and the
shared FMU modules (every module of ``fmus/`` that is not an FMU script: the slave base
``slave.py`` and the port declarations shared by several FMUs) bundled into the FMU's
resources, as ``pythonfmu build -f fmus/<script> components <staged fmus package>
--no-external-tool``. A content hash of everything that goes into an FMU (the script, the
shared modules, every file of ``components/`` and the pythonfmu version) is stored next
to it; an FMU whose hash matches is not rebuilt. Building needs no network.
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

import components
import fmus

FMUS_DIR = Path(fmus.__file__).resolve().parent
COMPONENTS_DIR = Path(components.__file__).resolve().parent
HASH_SUFFIX = ".source-hash"


def shared_modules() -> list:
    """The modules of ``fmus/`` bundled into every FMU (all but the FMU scripts)."""
    scripts = set(fmus.FMU_SCRIPTS.values()) | {"__init__.py"}
    return sorted(p for p in FMUS_DIR.glob("*.py") if p.name not in scripts)


class BuildError(RuntimeError):
    """An FMU could not be built."""


def default_fmu_dir() -> Path:
    """Where FMUs are built when no folder is given.

    ``$MCOSIM_FMU_DIR`` if set; else ``build/fmus`` of the source checkout for an
    editable install (the folder holding ``pyproject.toml`` above the package); else a
    per-user cache folder (``$XDG_CACHE_HOME/manipulator-cosim/fmus``).
    """
    if os.environ.get("MCOSIM_FMU_DIR"):
        return Path(os.environ["MCOSIM_FMU_DIR"]).expanduser().resolve()
    checkout = FMUS_DIR.parent
    if (checkout / "pyproject.toml").is_file():
        return checkout / "build" / "fmus"
    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    return cache / "manipulator-cosim" / "fmus"


def identifiers() -> list:
    """Model identifiers of every FMU the package defines."""
    return list(fmus.FMU_SCRIPTS)


def _script(identifier: str) -> Path:
    try:
        return FMUS_DIR / fmus.FMU_SCRIPTS[identifier]
    except KeyError:
        raise BuildError(f"unknown FMU {identifier!r}; the package defines: "
                         f"{', '.join(identifiers())}") from None


def source_hash(identifier: str) -> str:
    """SHA-256 of every source that goes into the FMU ``identifier``."""
    digest = hashlib.sha256(f"pythonfmu {pythonfmu.__version__}\n".encode())
    files = [_script(identifier)] + shared_modules()
    files += sorted(p for p in COMPONENTS_DIR.rglob("*.py") if "__pycache__" not in p.parts)
    for path in files:
        digest.update(str(path.relative_to(FMUS_DIR.parent)).encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()


def fmu_path(identifier: str, out: Optional[Path] = None) -> Path:
    return Path(out or default_fmu_dir()) / f"{identifier}.fmu"


def is_current(identifier: str, out: Optional[Path] = None) -> bool:
    """True when the built FMU exists and was built from the current sources."""
    path = fmu_path(identifier, out)
    stamp = path.with_name(path.name + HASH_SUFFIX)
    return path.is_file() and stamp.is_file() and stamp.read_text().strip() == source_hash(identifier)


def build_script(script: Path, out: Path) -> Path:
    """Build the FMU defined by the slave ``script`` into ``out``; returns its path.

    The script may subclass :class:`fmus.slave.CosimSlave`: ``components/`` and the shared
    FMU modules are bundled with it. The FMU is named after the slave class (pythonfmu's model
    identifier) and replaces an older file atomically.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="mcosim-build-") as temp:
        staging = Path(temp) / "fmus"
        staging.mkdir()
        # The FMU gets the shared modules as package ``fmus`` but none of the other scripts.
        (staging / "__init__.py").write_text('"""Shared FMU modules bundled into an FMU."""\n')
        for module in shared_modules():
            shutil.copy2(module, staging / module.name)
        dest = Path(temp) / "out"
        command = [sys.executable, "-m", "pythonfmu", "build", "-f", str(script),
                   "-d", str(dest), "--no-external-tool", str(COMPONENTS_DIR), str(staging)]
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            [str(FMUS_DIR.parent)] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
        result = subprocess.run(command, capture_output=True, text=True, env=env)
        built = sorted(dest.glob("*.fmu")) if dest.is_dir() else []
        if result.returncode != 0 or len(built) != 1:
            raise BuildError(f"building an FMU from {script} failed:\n"
                             f"{result.stdout}{result.stderr}")
        target = out / built[0].name
        temporary = target.with_suffix(".fmu.tmp")
        shutil.move(str(built[0]), str(temporary))
        os.replace(temporary, target)
    return target


def build_fmu(identifier: str, out: Optional[Path] = None) -> Path:
    """Build one of the package's FMUs into ``out`` and stamp its source hash."""
    target = build_script(_script(identifier), Path(out or default_fmu_dir()))
    if target.name != f"{identifier}.fmu":
        raise BuildError(f"{_script(identifier).name} built {target.name}, "
                         f"expected {identifier}.fmu")
    target.with_name(target.name + HASH_SUFFIX).write_text(source_hash(identifier) + "\n")
    return target


def ensure_fmus(names: Optional[Iterable[str]] = None, out: Optional[Path] = None,
                force: bool = False, report=None) -> Dict[str, Path]:
    """Build every FMU in ``names`` (default: all) that is missing or stale.

    ``report(identifier, built)`` is called for each FMU if given. Returns the paths.
    """
    paths = {}
    for identifier in (identifiers() if names is None else names):
        built = force or not is_current(identifier, out)
        paths[identifier] = build_fmu(identifier, out) if built else fmu_path(identifier, out)
        if report is not None:
            report(identifier, built)
    return paths
