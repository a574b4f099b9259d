"""The master on real FMUs: ordering, Jacobi vs Gauss-Seidel, multi-rate, initialisation,
time keeping, third-party FMUs, failures and clean-up."""
import glob
import os
import tempfile

import numpy as np
import pytest

from orchestrator.build import package_fmus
from orchestrator.core.errors import ConfigurationError, SimulationError
from orchestrator.core.master import Master
from orchestrator.core.system import System
from orchestrator.scenarios import get


def surface_probe(algorithm="gauss-seidel"):
    system = get("surface-probe").system()
    system.algorithm = algorithm
    return system


def run(system):
    return Master(system.resolve()).run()


def cubic_source(system, length=0.5, duration=1.0):
    system.add("source", "LineTrajectory", {"length": length, "duration": duration})


def test_surface_probe_force_law_holds_at_every_recorded_instant(built_fmus):
    results = run(surface_probe())
    force = results.vector("surface.f", 3)
    depth = results["surface.penetration"]
    inside = depth > 0
    assert inside.sum() > 100 and (~inside).sum() > 100
    assert np.array_equal(force[inside, 0], 1e5 * depth[inside])
    assert np.all(force[inside, 1:] == 0.0)
    assert np.all(force[~inside] == 0.0)
    # the contact point follows the trajectory exactly (Gauss-Seidel, source first)
    assert np.array_equal(depth, results["trajectory.x_d[1]"] - 1.0)


def test_jacobi_equals_gauss_seidel_delayed_by_exactly_one_step(built_fmus):
    gs = run(surface_probe("gauss-seidel"))
    jacobi = run(surface_probe("jacobi"))
    assert np.array_equal(gs["trajectory.x_d[1]"], jacobi["trajectory.x_d[1]"])
    f_gs, f_j = gs["surface.f[1]"], jacobi["surface.f[1]"]
    assert np.array_equal(f_j[1:], f_gs[:-1])
    assert f_j[0] == f_gs[0]
    assert not np.array_equal(f_j, f_gs)


def test_state_output_components_step_on_the_values_at_t_n(built_fmus, sampler_fmu):
    """A plant-like component (no feedthrough) declared after its source still gets the
    source's output at the start of the step (zero-order hold), in Gauss-Seidel as in
    Jacobi."""
    system = System("hold", step=0.01, stop=0.2, resolver=package_fmus)
    cubic_source(system)
    system.add("sampler", str(sampler_fmu))
    system.connect("source.x_d[1]", "sampler.u")
    for algorithm in ("gauss-seidel", "jacobi"):
        system.algorithm = algorithm
        results = run(system)
        assert np.array_equal(results["sampler.sampled"][1:], results["source.x_d[1]"][:-1])


def test_initialisation_propagates_start_values_along_connections(built_fmus, probe_fmu):
    system = System("init", step=0.01, stop=0.1, resolver=package_fmus)
    system.add("source", "LineTrajectory", {"x_start[1]": 0.25, "length": 0.5})
    system.add("probe", str(probe_fmu))
    system.connect("source.x_d[1]", "probe.u")
    results = run(system)
    assert results["probe.echo"][0] == 0.25  # the input started from its source, not 0


def test_time_is_an_integer_step_count_times_the_step(built_fmus, probe_fmu):
    system = System("clock", step=0.1, stop=30.0, resolver=package_fmus)
    system.add("probe", str(probe_fmu))
    results = run(system)
    n = np.arange(301)
    assert np.array_equal(results.time, n * 0.1)
    passed = results["probe.step_start"][1:]  # doStep k was called at t_k
    assert np.array_equal(passed, n[:-1] * 0.1)
    accumulated = np.concatenate([[0.0], np.cumsum(np.full(299, 0.1))])
    assert not np.array_equal(accumulated, n[:-1] * 0.1)  # what accumulating h gives


def test_multi_rate_component_samples_and_holds(built_fmus, probe_fmu):
    h, m = 0.01, 4
    system = System("multirate", step=h, stop=0.4, resolver=package_fmus)
    cubic_source(system)
    system.add("probe", str(probe_fmu), step_multiple=m)
    system.connect("source.x_d[1]", "probe.u")
    results = run(system)
    steps = results["probe.steps"]
    k = np.arange(len(results.time))
    # a feedthrough component steps when its interval [j m h, (j+1) m h] ends
    assert np.array_equal(steps, k // m)
    assert np.all(results["probe.last_step"][m:] == m * h)
    x_d, sampled = results["source.x_d[1]"], results["probe.sampled"]
    start = results["probe.step_start"]
    for row in range(m, len(k)):
        sample = m * (row // m)  # the last sample time, in base steps
        # it samples its source at t = j m h, after the source has stepped there; its step
        # covers [(j - 1) m h, j m h] on the inputs of the sample it steps from, those at
        # (j - 1) m h (FMI: doStep uses the inputs set last); held until the next sample
        assert sampled[row] == x_d[sample - m]
        assert results["probe.echo"][row] == x_d[sample]  # its outputs: the fresh sample
        assert start[row] == pytest.approx((sample - m) * h, abs=1e-15)


def test_a_fast_consumer_sees_a_slow_producer_in_the_row_it_publishes(built_fmus, probe_fmu):
    h, m = 0.01, 5
    system = System("slow-source", step=h, stop=0.4, resolver=package_fmus)
    system.add("source", "LineTrajectory", {"length": 0.5, "duration": 1.0}, step_multiple=m)
    system.add("probe", str(probe_fmu))
    system.connect("source.x_d[1]", "probe.u")
    results = run(system)
    x_d, echo = results["source.x_d[1]"], results["probe.echo"]
    # the source steps over [j m h, (j+1) m h] and publishes at (j+1) m h, held between
    rows = np.arange(len(results.time))
    assert np.array_equal(x_d[m:], x_d[m * (rows[m:] // m)])
    assert np.all(np.diff(x_d[m::m]) > 0)
    # every row is consistent: the feedthrough echo is computed from the recorded input,
    # also in the rows where the slow source publishes a new value
    assert np.array_equal(echo, x_d)


def test_third_party_fmu_without_dependencies_is_treated_as_feedthrough(built_fmus,
                                                                         plain_gain_fmu):
    system = System("third-party", step=0.01, stop=0.5, resolver=package_fmus)
    cubic_source(system)
    system.add("gain", str(plain_gain_fmu), {"k": 3.0})
    system.connect("source.x_d[1]", "gain.u")
    assert system.resolve().interfaces["gain"].feedthrough == {"y": frozenset({"u"})}
    results = run(system)
    # Stepped after its source, from its sample at t_k on the inputs set last (FMI's doStep
    # uses those); it computes y only in doStep, not when an input is set as FMI asks of
    # an output with direct dependency, so y is one sample late, as under Jacobi
    # (docs/orchestrator.md)
    assert np.allclose(results["gain.y"][1:], 3.0 * results["source.x_d[1]"][:-1], rtol=1e-15)

    loop = System("loop", step=0.01, stop=0.1, resolver=package_fmus)
    loop.add("a", str(plain_gain_fmu))
    loop.add("b", str(plain_gain_fmu))
    loop.connect("a.y", "b.u")
    loop.connect("b.y", "a.u")
    # an algebraic loop, as far as the FMUs declare: solved (Gauss-Seidel), or one step
    # late (Jacobi), never refused
    for algorithm in ("gauss-seidel", "jacobi"):
        loop.algorithm = algorithm
        results = Master(loop.resolve()).run()
        assert np.all(results["a.y"] == 0.0) and len(results.time) == 11
    assert results.info["algebraic_loops"][0]["steps"] == 0  # Jacobi: at t = 0 only


def mcosim_temp_folders():
    return set(glob.glob(os.path.join(tempfile.gettempdir(), "mcosim-*")))


def test_failure_mid_run_stops_cleanly_with_partial_results(built_fmus, probe_fmu):
    before = mcosim_temp_folders()
    system = System("failing", step=0.01, stop=1.0, resolver=package_fmus)
    cubic_source(system)
    system.add("probe", str(probe_fmu), {"fail_at": 0.5})
    system.connect("source.x_d[1]", "probe.u")
    with pytest.raises(SimulationError) as caught:
        run(system)
    error = caught.value
    assert error.component == "probe" and error.call == "fmi2DoStep"
    assert error.time == pytest.approx(0.5)
    assert "injected failure in the step from t = 0.5 s" in str(error)
    assert len(error.results.time) == 51  # rows t = 0 .. 0.5 s
    assert error.results["probe.steps"][-1] == 50
    assert mcosim_temp_folders() == before  # every instance freed, folders removed


def test_bad_parameter_fails_at_initialisation_naming_it(built_fmus):
    system = surface_probe()
    system.set("stiffness", -1.0)
    with pytest.raises(SimulationError) as caught:
        run(system)
    assert caught.value.component == "surface"
    assert "parameter k = -1" in str(caught.value) and "[0, inf]" in str(caught.value)


def test_unknown_names_list_the_valid_ones(built_fmus):
    system = surface_probe()
    system.connect("trajectory.x_d[1]", "surface.position")
    with pytest.raises(ConfigurationError, match=r"unknown input 'position' of component 'surface'.*"
                                                  r"valid .*v\[3\], x\[1\]"):
        system.resolve()
    system = surface_probe()
    system.add("extra", "NoSuchFmu")
    with pytest.raises(ConfigurationError, match="valid FMU types: AnthropomorphicArm, "
                                                 "ClosedChainPlant, CompliantSurface"):
        system.resolve()
    system = surface_probe().resolve()
    with pytest.raises(ConfigurationError, match="valid components: surface, trajectory"):
        system.set("arm.k", 1.0)
    with pytest.raises(ConfigurationError, match="valid system parameters: damping, "
                                                 "stiffness, surface_x"):
        system.set("stiff", 1.0)
    with pytest.raises(ConfigurationError, match=r"unknown parameter 'q' of component 'surface'"):
        system.set("surface.q", 1.0)


def test_unit_mismatch_is_refused(built_fmus):
    system = surface_probe()
    system.connections = [c for c in system.connections if c.destination != "trajectory.f_fb[2]"]
    system.connect("surface.penetration", "trajectory.f_fb[2]")
    with pytest.raises(ConfigurationError, match=r"units differ \(m vs N\)"):
        system.resolve()


def test_system_parameter_fans_out(built_fmus):
    system = surface_probe()
    system.set("stiffness", 2e5)
    results = run(system)
    assert results["surface.f[1]"].max() == pytest.approx(2e5 * 0.01, rel=1e-12)


def test_recorder_keeps_only_a_selection_when_asked(built_fmus):
    system = surface_probe().resolve()
    selected = ["surface.f[1]", "trajectory.x_d[1]"]
    results = Master(system, record=selected).run()
    assert results.names == selected and results.data.shape == (1201, 2)
    with pytest.raises(ConfigurationError, match="unknown output 'surface.nope'"):
        Master(system, record=["surface.nope"]).run()


def test_slow_state_output_component_publishes_when_its_step_is_complete(built_fmus):
    """A source stepped every 2 base steps shows x_d(t_{2j}) on rows 2j and 2j + 1: its
    outputs for the end of a step appear when the base steps get there, never earlier."""
    from components.line_trajectory import CubicProfile, LineTrajectory
    system = System("slow-source", step=0.1, stop=1.0, resolver=package_fmus)
    system.add("source", "LineTrajectory", {"length": 0.5}, step_multiple=2)
    results = run(system)
    exact = LineTrajectory([0.0], [1.0], CubicProfile(0.5, 1.0))
    rows = np.arange(len(results.time))
    held_time = 0.1 * (2 * (rows // 2))
    expected = [exact.evaluate(t)[0][0] for t in held_time]
    assert np.allclose(results["source.x_d[1]"], expected, rtol=0, atol=1e-15)


def test_stop_time_must_be_a_multiple_of_every_component_step(built_fmus, probe_fmu):
    system = System("uneven", step=0.1, stop=0.5, resolver=package_fmus)
    system.add("probe", str(probe_fmu), step_multiple=2)
    with pytest.raises(ConfigurationError, match="not a multiple of the step of component "
                                                 "'probe' \\(2 x 0.1 s\\)"):
        Master(system.resolve())
