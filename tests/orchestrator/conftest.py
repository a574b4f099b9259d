"""Fixtures of the orchestrator tests."""
from __future__ import annotations

import pytest

from orchestrator.build.fmu_build import default_fmu_dir, ensure_fmus
from orchestrator.build.native_build import NATIVE, ensure_native


@pytest.fixture(scope="session")
def native_builds(built_fmus, tmp_path_factory):
    """name -> (pythonfmu build, native build) of every FMU with a native model (FMI 2.0)."""
    native = ensure_native(out=tmp_path_factory.mktemp("native"), python_dir=default_fmu_dir(2))
    return {name: (built_fmus[name], native[name]) for name in NATIVE}


@pytest.fixture(scope="session")
def native_builds3(tmp_path_factory):
    """name -> (pythonfmu3 build, native build) of every FMU with a native model (FMI 3.0)."""
    python = ensure_fmus(list(NATIVE), fmi_version=3)
    native = ensure_native(out=tmp_path_factory.mktemp("native3"),
                           python_dir=default_fmu_dir(3), fmi_version=3)
    return {name: (python[name], native[name]) for name in NATIVE}
