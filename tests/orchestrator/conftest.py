"""Fixtures of the orchestrator tests."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

from orchestrator.build.native_build import NATIVE, ensure_native


@pytest.fixture(scope="session")
def native_builds(built_fmus, tmp_path_factory):
    """name -> (pythonfmu build, native build) of every FMU with a native model."""
    folder = Path(os.environ["MCOSIM_FMU_DIR"])
    native = ensure_native(out=tmp_path_factory.mktemp("native"), python_dir=folder)
    return {name: (built_fmus[name], native[name]) for name in NATIVE}
