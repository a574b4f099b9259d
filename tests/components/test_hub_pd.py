"""The collocated hub PD: its law, its passivity identity, its errors."""
import math

import numpy as np
import pytest

from components.hub_pd import HubPD


def test_torque_is_pd_on_the_hub_angle_error():
    pd = HubPD(Kp=36.0, Kd=9.0, L=1.2)
    tau = pd.torque(x_d=0.12, v_d=0.3, theta=0.05, theta_dot=-0.1)
    assert tau == pytest.approx(36.0 * (0.1 - 0.05) + 9.0 * (0.25 + 0.1), rel=1e-15)
    assert pd.hub_error(0.12, 0.05) == pytest.approx(0.05, rel=1e-15)


def test_observed_energy_is_spring_energy_plus_damping_loss():
    """int tau (v_d - L theta_dot) dt = [0.5 L Kp e^2] + L Kd int e_dot^2 dt for any motion
    (checked by quadrature on arbitrary smooth x_d(t) and theta(t))."""
    pd = HubPD(Kp=35.8, Kd=9.55, L=1.1938)
    t = np.linspace(0.0, 3.0, 300001)
    x_d, v_d = 0.1 * np.sin(t) + 0.02, 0.1 * np.cos(t)
    theta, theta_dot = 0.3 * np.sin(2.3 * t) * np.exp(-t), 0.3 * np.exp(-t) * (
        2.3 * np.cos(2.3 * t) - np.sin(2.3 * t))
    tau = np.array([pd.torque(*values) for values in zip(x_d, v_d, theta, theta_dot)])
    observed = np.trapezoid(tau * (v_d - pd.L * theta_dot), t)
    e = x_d / pd.L - theta
    e_dot = v_d / pd.L - theta_dot
    expected = (0.5 * pd.L * pd.Kp * (e[-1] ** 2 - e[0] ** 2)
                + pd.L * pd.Kd * np.trapezoid(e_dot ** 2, t))
    assert observed == pytest.approx(expected, rel=1e-8)
    assert pd.initial_energy(x_d[0], theta[0]) == pytest.approx(0.5 * pd.L * pd.Kp * e[0] ** 2)


@pytest.mark.parametrize("gains, words", [((-1.0, 1.0, 1.0), "Kp = -1"),
                                          ((1.0, math.nan, 1.0), "Kd = nan"),
                                          ((1.0, 1.0, 0.0), "link length L = 0")])
def test_bad_gains_are_refused_with_their_name(gains, words):
    with pytest.raises(ValueError, match=words):
        HubPD(*gains)


def test_non_finite_inputs_are_refused_with_their_name():
    with pytest.raises(ValueError, match="theta_dot = inf"):
        HubPD(1.0, 1.0, 1.0).torque(0.0, 0.0, 0.0, math.inf)
