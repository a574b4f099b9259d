"""Shared fixtures: the package's FMUs (built on demand) and two test FMUs."""
import subprocess
import sys
from pathlib import Path

import pytest

from orchestrator.fmu_build import build_script, ensure_fmus

HERE = Path(__file__).parent / "orchestrator"


@pytest.fixture(scope="session")
def package_fmus():
    """The package's FMUs, built on demand into the default folder."""
    return ensure_fmus()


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
