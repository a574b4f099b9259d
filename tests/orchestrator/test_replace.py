"""Swapping a component: accepted when every used port matches, refused with the list of
mismatches otherwise (builder and --replace)."""
import shutil

import numpy as np
import pytest

from orchestrator.cli import main
from orchestrator.errors import ConfigurationError
from orchestrator.master import Master
from orchestrator.scenarios import get


def test_replacing_by_an_equivalent_fmu_gives_the_same_results(package_fmus, tmp_path):
    copy = tmp_path / "MySurface.fmu"
    shutil.copy(package_fmus["CompliantSurface"], copy)  # e.g. a user's own build
    original = Master(get("surface-probe").system().resolve()).run()
    swapped = Master(get("surface-probe").system().replace("surface", str(copy)).resolve()).run()
    assert np.array_equal(original.data, swapped.data)


def test_a_mismatching_swap_lists_every_mismatch(package_fmus):
    system = get("flexlink-pc").system()
    with pytest.raises(ConfigurationError) as caught:
        system.replace("pd", "CompliantSurface")
    message = str(caught.value)
    assert "cannot replace component 'pd' (TipPDController) by CompliantSurface" in message
    for line in ("tau: missing (output used by the system)",
                 "x_d: missing (input used by the system)", "y: missing", "v_e: missing",
                 "Kp: missing (parameter used by the system)"):
        assert line in message
    assert system.components["pd"].fmu == "TipPDController"  # unchanged


def test_causality_and_unit_mismatches_are_refused(package_fmus, sampler_fmu, plain_gain_fmu):
    system = get("flexlink-pc").system()
    with pytest.raises(ConfigurationError, match="x_d: is input, the system uses a output"):
        system.replace("source", "TipPDController")
    from orchestrator.system import System
    system = System("units", step=0.01, stop=0.1)
    system.add("source", "LineTrajectory")
    system.add("probe", str(sampler_fmu))
    system.connect("source.x_d[1]", "probe.u")
    with pytest.raises(ConfigurationError, match=r"u: unit \(none\), was m"):
        system.replace("probe", str(plain_gain_fmu))


def test_replace_on_the_command_line(package_fmus, tmp_path, capsys):
    assert main(["run", "flexlink-pc", "--replace", "pd=FlexibleLinkPlant", "--quiet",
                 "--out", str(tmp_path)]) == 2
    assert "cannot replace component 'pd'" in capsys.readouterr().err
    copy = tmp_path / "Surface.fmu"
    shutil.copy(package_fmus["CompliantSurface"], copy)
    assert main(["run", "surface-probe", "--replace", f"surface={copy}", "--quiet",
                 "--out", str(tmp_path / "run")]) == 0
