"""The compiled stepping loop (orchestrator/core/stepping.c) gives bit for bit the Python
loop's results, also where a run fails, terminates or meets a non-finite output; and the
master says which loop ran and why not the compiled one.

Every system here runs under both loops (``Master(stepping="python")`` and
``stepping="compiled"``) and the two outcomes must be identical: the recorded times and
values (``np.array_equal``, NaN equal to NaN), the termination, and the error (its text,
component, call and time). The systems cover both algorithms, multi-rate stepping (slow
feedthrough and slow state-output components), the refresh pass, FMI 2.0 and FMI 3.0 C
FMUs we did not build with pythonfmu, pythonfmu FMUs and the native builds.
"""
from __future__ import annotations

import numpy as np
import pytest

from orchestrator.build import package_fmus
from orchestrator.core import compiled_loop
from orchestrator.core.errors import ConfigurationError, SimulationError
from orchestrator.core.master import Master
from orchestrator.core.observers import Observer
from orchestrator.core.system import System
from orchestrator.interop.limitations import shorten
from orchestrator.scenarios import SCENARIOS, get
from orchestrator.scenarios.parameters import scenario_system

#: Steps of each scenario compared (the scenarios' whole runs are compared by the tests
#: of the scenarios themselves, which run compiled by default).
SCENARIO_STEPS = 200


def test_the_compiled_loop_is_built():
    """The install builds it (pyproject.toml, an optional extension): here it must be."""
    assert compiled_loop._stepping is not None


def outcome(make, stepping: str, **options):
    """(results, error) of a fresh run of ``make()`` with ``stepping``; error is None or
    (text, component, call, time)."""
    try:
        return Master(make(), stepping=stepping, **options).run(), None
    except SimulationError as error:
        return error.results, (str(error), error.component, error.call, error.time)


def assert_same_outcome(make, **options) -> None:
    python, python_error = outcome(make, "python", **options)
    compiled, compiled_error = outcome(make, "compiled", **options)
    assert python.info["stepping"] == "python" and compiled.info["stepping"] == "compiled"
    assert compiled_error == python_error
    assert compiled.names == python.names
    assert np.array_equal(compiled.time, python.time)
    assert np.array_equal(compiled.data, python.data, equal_nan=True)
    assert compiled.info.get("terminated") == python.info.get("terminated")


def surface_probe(algorithm):
    def make():
        system = get("surface-probe").system()
        system.algorithm = algorithm
        return system.resolve()
    return make


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_both_algorithms(built_fmus, algorithm):
    assert_same_outcome(surface_probe(algorithm))


@pytest.mark.parametrize("slow", ["probe", "source"])
def test_multi_rate_slow_feedthrough_and_slow_state_output(built_fmus, probe_fmu, slow):
    def make():
        system = System("multirate", step=0.01, stop=0.4, resolver=package_fmus)
        system.add("source", "LineTrajectory", {"length": 0.5, "duration": 1.0},
                   step_multiple=5 if slow == "source" else 1)
        system.add("probe", str(probe_fmu), step_multiple=4 if slow == "probe" else 1)
        system.connect("source.x_d[1]", "probe.u")
        return system.resolve()
    assert_same_outcome(make)


@pytest.mark.parametrize("recording", [{"every": 7}, {"record": ["surface.f[1]"]},
                                       {"stream": True}],
                         ids=["every 7th step (and the last)", "one output", "streamed to CSV"])
def test_recording_options(built_fmus, tmp_path, recording):
    if recording.pop("stream", False):
        recording["stream_to"] = tmp_path / f"results-{len(list(tmp_path.iterdir()))}.csv"
    assert_same_outcome(surface_probe("gauss-seidel"), **recording)


def stopper(c_fmu, fmu, **parameters):
    def make():
        system = System("stops", step=0.05, stop=1.0)
        system.add("stopper", str(c_fmu(fmu)), parameters)
        return system.resolve()
    return make


def test_an_fmi2_fmu_that_terminates(c_fmu):
    assert_same_outcome(stopper(c_fmu, "stopper2", stop_at=0.25))


@pytest.mark.parametrize("flag", [0.0, 1.0, 2.0, 3.0],
                         ids=["terminate", "early return", "event handling",
                              "terminate with discard"])
def test_an_fmi3_fmu_whose_step_sets_a_flag(c_fmu, flag):
    assert_same_outcome(stopper(c_fmu, "stopper3", stop_at=0.3, flag=flag))


def test_a_non_finite_output(c_fmu):
    """``hold2`` integrates u = 1e308 held (1e307 a step): infinite after 18 steps."""
    def make():
        system = System("overflow", step=0.1, stop=3.0)
        system.add("hold", str(c_fmu("hold2")), {"u": 1e308})
        return system.resolve()
    assert_same_outcome(make)
    with pytest.raises(SimulationError, match="non-finite output hold.integral = inf"):
        Master(make(), stepping="compiled").run()


def test_a_step_that_fails_mid_run(built_fmus, probe_fmu):
    def make():
        system = System("late", step=0.01, stop=1.0, resolver=package_fmus)
        system.add("source", "LineTrajectory", {"length": 0.5})
        system.add("probe", str(probe_fmu), {"fail_at": 0.5})
        system.connect("source.x_d[1]", "probe.u")
        return system.resolve()
    assert_same_outcome(make)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_every_scenario(built_fmus, name):
    """The pythonfmu builds (the failing scenarios fail at the same step)."""
    def make():
        system = scenario_system(get(name), {})
        shorten(system, min(system.stop, SCENARIO_STEPS * system.step))
        return system
    assert_same_outcome(make)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["surface-probe", "ider-2rpr", "flexlink-pc",
                                  "force-case1a"])
def test_native_builds(native_builds, name):
    def make():
        system = scenario_system(get(name), {}, build="native")
        shorten(system, min(system.stop, SCENARIO_STEPS * system.step))
        return system
    assert_same_outcome(make)


class Counting(Observer):
    def end_step(self, k, y):
        pass


def test_a_run_says_which_loop_ran_and_why_not_the_compiled_one(built_fmus):
    make = surface_probe("gauss-seidel")
    assert Master(make()).run().info["stepping"] == "compiled"
    info = Master(make(), observers=[Counting()]).run().info
    assert info["stepping"] == "python"
    assert info["stepping_reason"] == "an extension hooks into every step"
    with pytest.raises(ConfigurationError, match="the compiled stepping loop cannot run "
                                                 "this system: an extension hooks"):
        Master(make(), observers=[Counting()], stepping="compiled").run()
    with pytest.raises(ConfigurationError, match="stepping = 'fast': use one of auto, "
                                                 "compiled, python"):
        Master(make(), stepping="fast")


def test_block_ends_fall_on_every_progress_report():
    assert compiled_loop.block_ends(10, 3, 1024) == [3, 6, 9, 10]
    assert compiled_loop.block_ends(5000, 2500, 1024) == [1024, 2048, 2500, 3524, 4548, 5000]
    assert compiled_loop.block_ends(0, 1, 1024) == []
    assert compiled_loop.block_ends(2500, None, 1024) == [1024, 2048, 2500]  # no progress
