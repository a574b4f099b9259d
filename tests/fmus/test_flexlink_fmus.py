"""FlexibleLinkPlant, TipPDController, PassivityTwoPort and SineTrajectory through fmpy."""
import math

import pytest

from components.flexible_link import FlexibleLink


@pytest.fixture(scope="module")
def paths(fmu_paths):
    return fmu_paths


def test_plant_steps_with_the_exact_zoh_model(open_fmu, paths):
    link = FlexibleLink()
    state = link.initial_state()
    with open_fmu(paths["FlexibleLinkPlant"]) as plant:
        plant.initialize()
        for n in range(200):
            tau = 0.05 * math.sin(3.0 * n * 1e-3)
            plant.set({"tau": tau})
            plant.step(n * 1e-3, 1e-3)
            state = link.step(state, tau, 1e-3)
        assert plant.get("theta", "theta_dot", "v_a", "y", "v_e") == \
            pytest.approx(list(link.outputs(state)), rel=1e-12, abs=1e-15)
        assert plant.value("energy") == pytest.approx(link.energy(state), rel=1e-12)


@pytest.mark.parametrize("values, words", [
    ({"EI": 0.0}, ["EI = 0 N m^2", "finite and > 0"]),
    ({"rhoA": -1.0}, ["rhoA = -1", "[0, inf]"]),
    ({"zeta": 1.0}, ["zeta = 1", "[0, 0.999999]"]),
    ({"Ih": float("nan")}, ["Ih = nan"]),
    ({"modes": 7}, ["modes = 7", "[1, 6]"]),
])
def test_plant_refuses_bad_parameters(refused, paths, values, words):
    refused(paths["FlexibleLinkPlant"], values, words)


def test_plant_stops_a_diverging_state_instead_of_overflowing(open_fmu, paths):
    with open_fmu(paths["FlexibleLinkPlant"]) as plant:
        plant.set({"max_tip": 0.5})
        plant.initialize()
        plant.set({"tau": 5.0})
        with pytest.raises(Exception):
            for n in range(5000):
                plant.step(n * 1e-3, 1e-3)
        assert any("diverged" in m and "max_tip = 0.5 m" in m for m in plant.errors())
        assert abs(plant.value("y")) <= 0.5  # the last valid state is kept


def test_tip_pd_and_its_errors(open_fmu, paths):
    with open_fmu(paths["TipPDController"]) as pd:
        pd.set({"Kp": 30.0, "Kd": 8.0})
        pd.initialize()
        pd.set({"x_d": 0.1, "v_d": 0.2, "y": 0.05, "v_e": -0.1})
        assert pd.value("tau") == pytest.approx(30 * 0.05 + 8 * 0.3, rel=1e-15)
    with open_fmu(paths["TipPDController"]) as pd:
        pd.set({"Kd": float("nan")})
        pd.initialize()
        assert any("Kd = nan" in m for m in pd.errors())
        pd.expect_discarded_step()


def test_hub_pd_and_its_errors(open_fmu, paths):
    with open_fmu(paths["HubPDController"]) as pd:
        pd.set({"Kp": 36.0, "Kd": 9.0, "L": 1.2})
        pd.initialize()
        pd.set({"x_d": 0.12, "v_d": 0.3, "theta": 0.05, "theta_dot": -0.1})
        assert pd.value("tau") == pytest.approx(36 * 0.05 + 9 * 0.35, rel=1e-14)
        assert pd.value("error") == pytest.approx(0.05, rel=1e-14)
    with open_fmu(paths["HubPDController"]) as pd:
        pd.set({"L": 0.0})
        pd.initialize()
        assert any("parameter L = 0.0 is out of range: allowed [1e-06, inf] m" in m for m in pd.errors())
        pd.expect_discarded_step()


def test_two_port_observer_and_controller(open_fmu, paths):
    """A two-port that generates energy at its left port (tau with v_d) is held at zero
    energy by the left PC; the observer alone goes negative."""
    with open_fmu(paths["PassivityTwoPort"]) as twoport:
        twoport.set({"dT": 0.01})
        twoport.initialize()
        for n in range(5):
            twoport.set({"v_left": 1.0, "v_right": 0.0, "f_left_in": -2.0, "f_right_in": -2.0})
            twoport.step(n * 0.01, 0.01)
        # each step committed its sample from the inputs set last (samples 0..4), and the
        # outputs at t = 0.05 are sample 5's from the inputs still set: six samples that
        # generate 0.02 each
        assert twoport.value("E_observed") == pytest.approx(-2.0 * 0.01 * 6, rel=1e-12)
        assert twoport.value("E_after_pc") == pytest.approx(0.0, abs=1e-15)
        assert twoport.value("alpha_left") == pytest.approx(2.0, rel=1e-12)
        assert twoport.value("f_left") == pytest.approx(0.0, abs=1e-12)  # -2 + alpha * 1
        assert twoport.value("dissipated_left") == pytest.approx(0.12, rel=1e-12)


def test_two_port_refuses_a_step_other_than_its_sample_time(open_fmu, paths):
    with open_fmu(paths["PassivityTwoPort"]) as twoport:
        twoport.set({"dT": 1e-3})
        twoport.initialize()
        twoport.expect_discarded_step(0.0, 2e-3)
        assert any("communication step h = 0.002 s differs from the PO/PC sample time "
                   "dT = 0.001 s" in m for m in twoport.errors())


def test_sine_source_and_virtual_energy(open_fmu, paths):
    with open_fmu(paths["SineTrajectory"]) as source:
        source.set({"amplitude": 0.1, "omega": 2.0})
        source.initialize()
        source.set({"f_fb": 3.0})
        for n in range(100):
            source.step(n * 1e-3, 1e-3)
        t = 0.1
        assert source.value("x_d") == pytest.approx(0.1 * math.sin(2 * t), rel=1e-12)
        assert source.value("virtual_energy") == pytest.approx(3.0 * 0.1 * math.sin(2 * t),
                                                               rel=1e-9)
        assert source.value("virtual_power") == pytest.approx(3.0 * 0.2 * math.cos(2 * t),
                                                              rel=1e-12)
