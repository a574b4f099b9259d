"""Each FMU build imports only its own bundled code (issue 16, item 1).

Formerly every pythonfmu FMU bundled ``components/`` and ``fmus/`` as top-level packages,
so in one process the first import won: a ``CompliantSurface`` built from model code whose
contact force is doubled reported the single force when the installed package (or another
build) had been imported first. Now each build bundles its sources as the package
``mcosim_<tag>`` of its content hash (orchestrator/build/fmu_staging.py).

Here two builds of ``CompliantSurface`` (today's code, and a copy whose contact law gives
twice the force) and the installed package run in one process, in both orders,
each giving its own numbers; and the master runs the doubled build swapped into
``surface-probe``.
"""
from __future__ import annotations

import shutil
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import components
from orchestrator.build import fmu_staging
from orchestrator.build.fmu_build import FMUS_DIR, build_script, content_hash
from orchestrator.core.errors import BuildError

#: A point 2 mm inside the default surface (``x_o = (1, 0, 0)``, ``n = (1, 0, 0)``).
X = (1.002, 0.0, 0.0)
DOUBLING = textwrap.dedent("""

    _single_force = CompliantSurface._force


    def _doubled_force(self, delta, delta_dot):
        return 2.0 * _single_force(self, delta, delta_dot)


    CompliantSurface._force = _doubled_force
""")


@pytest.fixture(scope="module")
def builds(tmp_path_factory, fmu_paths):
    """Today's build and one from a copy of the sources whose contact force is doubled."""
    sources = tmp_path_factory.mktemp("doubled-sources")
    for package in ("components", "fmus"):
        shutil.copytree(FMUS_DIR.parent / package, sources / package,
                        ignore=shutil.ignore_patterns("__pycache__"))
    with open(sources / "components" / "compliant_surface.py", "a") as handle:
        handle.write(DOUBLING)
    doubled = build_script(sources / "fmus" / "compliant_surface_fmu.py",
                           tmp_path_factory.mktemp("doubled"), sources=sources)
    return {"today": fmu_paths["CompliantSurface"], "doubled": doubled}


def installed_force() -> float:
    from components.compliant_surface import CompliantSurface
    return float(CompliantSurface(1e5, (1.0, 0.0, 0.0), (1.0, 0.0, 0.0)).contact_force(
        np.array(X))[0])


#: Runs in a fresh process: the installed package, then the builds in the order given,
#: one instance each stepped once, alive together; prints the contact forces.
PROCESS = textwrap.dedent("""
    import sys
    import fmpy
    from fmpy.fmi2 import FMU2Slave

    forces = {}
    if sys.argv[1] == "installed-first":
        from components.compliant_surface import CompliantSurface
        forces["installed"] = CompliantSurface(1e5, (1.0, 0.0, 0.0), (1.0, 0.0, 0.0)
                                               ).contact_force([1.002, 0.0, 0.0])[0]
    slaves = []
    for label, path in zip(sys.argv[2::2], sys.argv[3::2]):
        md = fmpy.read_model_description(path)
        refs = {v.name: v.valueReference for v in md.modelVariables}
        slave = FMU2Slave(guid=md.guid, unzipDirectory=fmpy.extract(path),
                          modelIdentifier=md.coSimulation.modelIdentifier,
                          instanceName=label)
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        slave.setReal([refs["x[1]"]], [1.002])
        slave.doStep(0.0, 1e-3)
        slaves.append((label, slave, refs))
    for label, slave, refs in slaves:
        forces[label] = slave.getReal([refs["f[1]"]])[0]
    if sys.argv[1] == "installed-last":
        from components.compliant_surface import CompliantSurface
        forces["installed"] = CompliantSurface(1e5, (1.0, 0.0, 0.0), (1.0, 0.0, 0.0)
                                               ).contact_force([1.002, 0.0, 0.0])[0]
    for label, slave, refs in slaves:
        slave.terminate()
        slave.freeInstance()
    print(forces)
""")


def forces_in_one_process(order: str, *builds) -> dict:
    arguments = [str(a) for label, path in builds for a in (label, path)]
    result = subprocess.run([sys.executable, "-c", PROCESS, order, *arguments],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return eval(result.stdout.strip().splitlines()[-1])  # a dict of floats we printed


@pytest.mark.slow
@pytest.mark.parametrize("order", ["installed-first", "installed-last"])
@pytest.mark.parametrize("first", ["today", "doubled"])
def test_two_builds_and_the_installed_package_in_one_process(builds, order, first):
    second = "doubled" if first == "today" else "today"
    forces = forces_in_one_process(order, (first, builds[first]), (second, builds[second]))
    single = installed_force()
    assert single == pytest.approx(200.0)  # k * depth = 1e5 N/m * 2 mm
    assert forces == {"installed": single, "today": single, "doubled": 2.0 * single}


@pytest.mark.slow
def test_the_master_runs_the_build_it_is_given(builds, tmp_path):
    """The issue's case: the doubled build swapped into surface-probe in this process,
    which has imported the installed package (and runs today's builds beside)."""
    from orchestrator.io.swap import apply_replacements
    from orchestrator.core.master import Master
    from orchestrator.scenarios import get

    assert components.__file__.startswith(str(FMUS_DIR.parent))
    runs = {}
    for label in ("today", "doubled"):
        system = get("surface-probe").system()
        system.stop = 0.5
        if label == "doubled":
            apply_replacements(system, [f"surface={builds['doubled']}"])
        results = Master(system).run()
        runs[label] = np.abs(results["surface.f[1]"]).max()
    assert runs["today"] > 10.0
    assert runs["doubled"] == pytest.approx(2.0 * runs["today"], rel=1e-12)


def test_the_build_package_is_named_by_the_content_hash(tmp_path):
    script = FMUS_DIR / "compliant_surface_fmu.py"
    tag = content_hash(script)[:fmu_staging.TAG_LENGTH]
    slave = fmu_staging.stage(script, FMUS_DIR.parent / "components",
                              [FMUS_DIR / "block.py", FMUS_DIR / "slave.py"], tmp_path, tag, 2)
    package = tmp_path / f"mcosim_{tag}"
    assert slave.name == f"compliant_surface_fmu_{tag}.py"
    assert f"from mcosim_{tag}.fmus.compliant_surface_fmu import CompliantSurface" in \
        slave.read_text()
    staged = (package / "fmus" / "compliant_surface_fmu.py").read_text()
    assert f"from mcosim_{tag}.components.compliant_surface import" in staged
    assert f"from mcosim_{tag}.fmus.slave import CosimSlave" in staged
    for path in package.rglob("*.py"):  # no import of the top-level packages is left
        text = path.read_text()
        assert fmu_staging.BUNDLED_IMPORT.search(text) is None, path
    assert content_hash(script, 3)[:12] != tag  # FMI 3.0 builds are other builds


def test_a_bare_import_of_a_bundled_package_is_refused():
    assert fmu_staging.rewrite_imports("from components.units import X\n    import fmus.block "
                                       "as b\n", "mcosim_x") == \
        "from mcosim_x.components.units import X\n    import mcosim_x.fmus.block as b\n"
    with pytest.raises(BuildError, match="'import components.units' cannot be bundled"):
        fmu_staging.rewrite_imports("import components.units\n", "mcosim_x", "a.py")


#: Instantiates and frees the FMU argv[2] (FMI version argv[1]) argv[3] times in one
#: process, then checks its slave module is intact; exit 0 and "intact" if so.
MANY_INSTANCES = textwrap.dedent("""
    import sys
    import fmpy
    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi3 import FMU3Slave

    version, path, count = int(sys.argv[1]), sys.argv[2], int(sys.argv[3])
    md = fmpy.read_model_description(path)
    for i in range(count):
        directory = fmpy.extract(path)
        slave = (FMU2Slave if version == 2 else FMU3Slave)(
            guid=md.guid, unzipDirectory=directory,
            modelIdentifier=md.coSimulation.modelIdentifier, instanceName=f"i{i}")
        slave.instantiate()
        slave.freeInstance()
    name = open(f"{directory}/resources/slavemodule.txt").read().strip()
    module = sys.modules[name]
    assert module.__name__ == name and hasattr(module, md.coSimulation.modelIdentifier)
    print("intact")
""")


@pytest.mark.parametrize("version", [2, 3])
def test_many_instances_in_one_process_keep_the_slave_module(version, fmu_paths, fmu3_paths):
    """pythonfmu 0.7.0 drops a reference to the slave module's globals at every
    instantiation that it does not own; the slave module compensates (fmu_staging). Without
    it the module's globals were freed at the first instantiation (``<module '?'>``) and
    the process crashed later."""
    path = (fmu_paths if version == 2 else fmu3_paths)["SineTrajectory"]
    result = subprocess.run([sys.executable, "-c", MANY_INSTANCES, str(version), str(path),
                             "30"], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0 and result.stdout.strip() == "intact", result.stderr
