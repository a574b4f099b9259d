"""Our master on FMUs we did not build with pythonfmu: hand-written C FMUs compiled at
test time, each run alone compared with ``fmpy.simulate_fmu`` at the same fixed step value
for value (integers exactly, reals to the ulp: fmpy steps by the difference of its
communication points, ``(n+1) h - n h``, which is ``h`` give or take an ulp), and a
multi-rate producer/consumer pair against the closed form."""
import numpy as np
import pytest
from fmpy import simulate_fmu

from orchestrator.core.errors import SimulationError
from orchestrator.core.master import Master
from orchestrator.core.system import System

H = 0.1

SINGLES = {  # FMU: (start values, outputs compared)
    "clock2": ({}, ["y", "steps", "last_h"]),
    "nodeps2": ({"x0": 0.5, "u": 1.5}, ["y"]),
    "gain2": ({"a": 3.0, "b": -1.0, "c": 2.0, "u": 2.0}, ["y", "evaluations"]),
    "hold2": ({"u": 0.7}, ["y", "integral", "sampled", "last_t"]),
}


@pytest.mark.parametrize("name", sorted(SINGLES))
def test_a_c_fmu_alone_matches_fmpy(c_fmu, name):
    start, outputs = SINGLES[name]
    system = System(name, step=H, stop=1.0)
    system.add("c", str(c_fmu(name)), start)
    ours = Master(system.resolve()).run()
    theirs = simulate_fmu(str(c_fmu(name)), fmi_type="CoSimulation", stop_time=1.0,
                          output_interval=H, start_values=start)
    assert len(ours.time) == len(theirs) == 11
    for output in outputs:
        mine, fmpys = ours[f"c.{output}"], theirs[output]
        if mine.dtype.kind == "f":  # fmpy steps by t_{n+1} - t_n (0.1 + 9e-17 at times):
            assert np.allclose(mine, fmpys, rtol=2e-15, atol=0), output  # one ulp or two
        else:
            assert list(mine) == list(fmpys), output


def test_a_step_refused_with_discard_is_a_failure_naming_the_component(c_fmu):
    system = System("discard", step=H, stop=1.0)
    system.add("d", str(c_fmu("discard2")), {"fail_at": 0.5})
    with pytest.raises(SimulationError) as error:
        Master(system.resolve()).run()
    assert error.value.component == "d" and error.value.call == "fmi2DoStep"
    assert error.value.time == pytest.approx(0.5)
    assert "status discard" in str(error.value) and "step refused at t = 0.5" in str(error.value)
    assert np.allclose(error.value.results.time, H * np.arange(6))  # rows t = 0 .. 0.5


def pair(c_fmu, clock_multiple, hold_multiple, stop=1.2):
    system = System("pair", step=H, stop=stop)
    system.add("clock", str(c_fmu("clock2")), step_multiple=clock_multiple)
    system.add("hold", str(c_fmu("hold2")), step_multiple=hold_multiple)
    system.connect("clock.y", "hold.u")
    return Master(system.resolve()).run()


def test_a_slow_producer_and_a_fast_consumer(c_fmu):
    m = 3
    results = pair(c_fmu, m, 1)
    rows = np.arange(13)
    held = H * m * (rows // m)  # the producer's time, published at t = 3 j h, held
    assert np.allclose(results["clock.y"], held, rtol=1e-15)
    assert list(results["clock.steps"]) == list(rows // m)
    assert np.array_equal(results["hold.y"], results["clock.y"])  # consistent in every row
    # the consumer steps over [t_k, t_k+1] on its sample at t_k (the inputs set last:
    # FMI's doStep), the producer's value at t_k, as its outputs show in row k
    integral = np.concatenate([[0.0], np.cumsum(H * results["clock.y"][:-1])])
    assert np.allclose(results["hold.integral"], integral, rtol=1e-14)
    assert np.allclose(results["hold.last_t"][1:], H * rows[:-1], rtol=1e-15)


def test_a_fast_producer_and_a_slow_consumer(c_fmu):
    m = 3
    results = pair(c_fmu, 1, m)
    rows = np.arange(13)
    sample = m * (rows // m)  # the consumer's last sample, in base steps
    assert np.allclose(results["clock.y"], H * rows, rtol=1e-15)
    # it samples at t = 3 j h (its first sample the initial value at t = 0) and holds
    assert np.allclose(results["hold.y"], H * sample, rtol=1e-15)
    # each step of 3 h, [3 (j - 1) h, 3 j h], integrates the sample it starts from (the
    # inputs set last: FMI's doStep), 3 h * (3 (j - 1) h)
    assert np.allclose(results["hold.sampled"][m:], H * (sample[m:] - m), rtol=1e-15)
    assert np.allclose(results["hold.last_t"][m:], H * (sample[m:] - m), rtol=1e-14)
    integral = [sum(m * H * (m * (j - 1) * H) for j in range(1, r // m + 1)) for r in rows]
    assert np.allclose(results["hold.integral"], integral, rtol=1e-14)
