"""Tests of the sinusoidal trajectory source and its virtual-energy bookkeeping."""

import math

import numpy as np
import pytest

from components import line_trajectory, sine_trajectory
from components.sine_trajectory import SineTrajectory


def test_paper_trajectory_values():
    """x_d = 0.1 sin(t) (Ryu, Kwon & Hannaford, sec. 4)."""
    trajectory = SineTrajectory(0.1, 1.0)
    assert trajectory.evaluate(0.0) == (0.0, 0.1, -0.0)
    x, v, a = trajectory.evaluate(math.pi / 2)
    assert x == pytest.approx(0.1) and v == pytest.approx(0.0, abs=1e-16)
    assert a == pytest.approx(-0.1)
    assert all(type(value) is float for value in trajectory.evaluate(1))


def test_general_values():
    A, w, phase, offset = 0.3, 2.5, 0.4, -0.2
    trajectory = SineTrajectory(A, w, phase=phase, offset=offset)
    for t in (0.0, 0.7, 3.1, 12.0):
        x, v, a = trajectory.evaluate(t)
        angle = w * t + phase
        assert x == pytest.approx(offset + A * math.sin(angle), rel=1e-15, abs=1e-16)
        assert v == pytest.approx(A * w * math.cos(angle), rel=1e-15, abs=1e-16)
        assert a == pytest.approx(-A * w * w * math.sin(angle), rel=1e-15, abs=1e-16)
        assert trajectory.position(t) == x


@pytest.mark.parametrize("t", np.linspace(0.0, 7.0, 11))
def test_derivatives_match_finite_differences(t):
    trajectory = SineTrajectory(0.1, 1.7, phase=-0.3, offset=0.05)
    h = 1e-5
    x_plus, v_plus, _ = trajectory.evaluate(t + h)
    x_minus, v_minus, _ = trajectory.evaluate(t - h)
    _, v, a = trajectory.evaluate(t)
    assert v == pytest.approx((x_plus - x_minus) / (2 * h), abs=1e-10)
    assert a == pytest.approx((v_plus - v_minus) / (2 * h), abs=1e-9)


def test_zero_frequency_is_a_constant():
    trajectory = SineTrajectory(0.2, 0.0, phase=math.pi / 6, offset=1.0)
    for t in (0.0, 5.0):
        x, v, a = trajectory.evaluate(t)
        assert x == pytest.approx(1.1) and v == 0.0 and a == 0.0


def test_reuses_the_line_trajectory_energy_meter():
    assert sine_trajectory.VirtualEnergyMeter is line_trajectory.VirtualEnergyMeter
    assert isinstance(SineTrajectory(0.1, 1.0).meter, line_trajectory.VirtualEnergyMeter)


def test_virtual_power_and_energy():
    trajectory = SineTrajectory(0.1, 1.0)
    assert trajectory.virtual_energy == 0.0
    assert trajectory.virtual_power(2.0, 0.0) == pytest.approx(2.0 * 0.1)
    h, total = 1e-3, 0.0
    for n in range(2000):
        t = n * h
        f_fb = 3.0 * math.cos(2.0 * t)
        energy = trajectory.advance(f_fb, t, h)
        total += f_fb * (0.1 * math.sin(t + h) - 0.1 * math.sin(t))
        assert energy == pytest.approx(total, rel=1e-12, abs=1e-15)
    # converges to the integral of f_fb v_d: int_0^2 3 cos(2t) 0.1 cos(t) dt
    exact = 0.3 * (math.sin(2.0) / 2 + math.sin(6.0) / 6)   # cos 2t cos t = (cos t + cos 3t) / 2
    assert trajectory.virtual_energy == pytest.approx(exact, abs=1e-3)


@pytest.mark.parametrize("kwargs, name", [
    ({"amplitude": math.nan}, "amplitude"),
    ({"amplitude": math.inf}, "amplitude"),
    ({"amplitude": "big"}, "amplitude"),
    ({"omega": -1.0}, "omega"),
    ({"omega": math.nan}, "omega"),
    ({"phase": math.inf}, "phase"),
    ({"offset": math.nan}, "offset"),
])
def test_bad_parameters_are_refused_by_name(kwargs, name):
    arguments = {"amplitude": 0.1, "omega": 1.0, **kwargs}
    with pytest.raises(ValueError, match=name):
        SineTrajectory(**arguments)


def test_bad_time_and_feedback_are_refused():
    trajectory = SineTrajectory(0.1, 1.0)
    with pytest.raises(ValueError, match="time t"):
        trajectory.evaluate(math.nan)
    with pytest.raises(ValueError, match="step h"):
        trajectory.advance(1.0, 0.0, -1e-3)
    with pytest.raises(ValueError, match="f_fb"):
        trajectory.advance(math.nan, 0.0, 1e-3)
    with pytest.raises(ValueError, match="f_fb"):
        trajectory.virtual_power(math.inf, 0.0)
