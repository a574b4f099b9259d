"""Tests of the tip-position PD controller."""

import math

import pytest

from components.tip_pd import TipPD


def test_torque_is_kp_error_plus_kd_velocity_error():
    pd = TipPD(Kp=30.0, Kd=8.0)
    assert pd.torque(x_d=0.1, v_d=0.2, y=0.05, v_e=-0.1) == pytest.approx(
        30.0 * 0.05 + 8.0 * 0.3, rel=1e-15)
    assert pd.torque(0.0, 0.0, 0.0, 0.0) == 0.0
    assert pd.torque(x_d=-0.02, v_d=0.0, y=0.0, v_e=0.5) == pytest.approx(-0.6 - 4.0)
    assert type(pd.torque(1, 2, 3, 4)) is float


def test_zero_gains_are_allowed():
    assert TipPD(0.0, 0.0).torque(1.0, 2.0, -1.0, -2.0) == 0.0
    assert TipPD(0.0, 2.0).torque(5.0, 1.0, 0.0, 0.0) == 2.0
    assert TipPD(3.0, 0.0).torque(1.0, 9.0, 0.0, 0.0) == 3.0


def test_initial_energy_is_half_kp_error_squared():
    pd = TipPD(30.0, 8.0)
    assert pd.initial_energy(0.1, 0.0) == pytest.approx(0.5 * 30.0 * 0.01)
    assert pd.initial_energy(0.0, 0.1) == pd.initial_energy(0.1, 0.0)
    assert pd.initial_energy(0.0, 0.0) == 0.0


@pytest.mark.parametrize("name", ["Kp", "Kd"])
@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf, -math.inf, "fast", None])
def test_bad_gains_are_refused_by_name(name, bad):
    gains = {"Kp": 30.0, "Kd": 8.0, name: bad}
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        TipPD(**gains)


@pytest.mark.parametrize("position, name", [(0, "x_d"), (1, "v_d"), (2, "y"), (3, "v_e")])
def test_non_finite_inputs_are_refused_by_name(position, name):
    values = [0.1, 0.0, 0.0, 0.0]
    values[position] = math.nan
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        TipPD(30.0, 8.0).torque(*values)


def test_non_finite_initial_errors_are_refused_by_name():
    with pytest.raises(ValueError, match="x_d0"):
        TipPD(1.0, 1.0).initial_energy(math.inf, 0.0)
    with pytest.raises(ValueError, match="y0"):
        TipPD(1.0, 1.0).initial_energy(0.0, math.nan)
