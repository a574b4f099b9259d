"""AnthropomorphicArm and PassivityForceController through fmpy: physics and errors."""
import numpy as np
import pytest

from components.arm import AnthropomorphicArm, Payload


@pytest.fixture(scope="module")
def paths(fmu_paths):
    return fmu_paths


def test_arm_held_by_gravity_compensation_stays_at_rest(open_fmu, paths):
    arm = AnthropomorphicArm(payload=Payload())
    q0 = arm.inverse_kinematics([1.0, 0.0, 0.0])
    with open_fmu(paths["AnthropomorphicArm"]) as plant:
        plant.initialize()
        assert list(plant.vector("q")) == pytest.approx(list(q0), abs=1e-12)
        assert list(plant.vector("x")) == pytest.approx([1.0, 0.0, 0.0], abs=1e-12)
        plant.set_vector("tau", arm.gravity(q0))
        for n in range(100):
            plant.step(n * 1e-3, 1e-3)
        assert np.max(np.abs(plant.vector("q") - q0)) < 1e-9


def test_arm_matches_its_component_under_contact_force(open_fmu, paths):
    arm = AnthropomorphicArm(payload=Payload())
    q = arm.inverse_kinematics([1.0, 0.0, 0.0])
    q_dot = np.zeros(3)
    tau, f = arm.gravity(q) + np.array([5.0, -20.0, 10.0]), np.array([50.0, 0.0, 0.0])
    with open_fmu(paths["AnthropomorphicArm"]) as plant:
        plant.initialize()
        plant.set_vector("tau", tau)
        plant.set_vector("f_ext", f)
        for n in range(50):
            plant.step(n * 1e-3, 1e-3)
            q, q_dot = arm.step(q, q_dot, tau, f, 1e-3, 4)
        assert list(plant.vector("q")) == pytest.approx(list(q), abs=1e-13)
        assert list(plant.vector("v")) == pytest.approx(list(arm.jacobian(q) @ q_dot), abs=1e-12)


@pytest.mark.parametrize("values, words", [
    ({"payload_mass": -1.0}, ["payload_mass = -1", "[0, inf]"]),
    ({"x0[1]": 5.0}, ["parameter x0", "out of reach", "[0.01, 1.35] m"]),
    ({"Dv[2]": float("nan")}, ["Dv[2] = nan"]),
])
def test_arm_refuses_bad_parameters(refused, paths, values, words):
    refused(paths["AnthropomorphicArm"], values, words)


def test_controller_refuses_bad_inputs_and_gains(refused, open_fmu, paths):
    refused(paths["PassivityForceController"], {"kD": 0.0}, ["kD = 0", "[1e-12, inf]"])
    refused(paths["PassivityForceController"], {"n[1]": 0.0}, ["normal", "norm"])
    refused(paths["PassivityForceController"], {"payload_mode": "guess"},
            ["payload_mode", "'guess'"])
    with open_fmu(paths["PassivityForceController"]) as controller:
        controller.initialize()
        controller.set_vector("q", [0.0, 0.0, 0.0])  # arm stretched: J singular
        controller.expect_discarded_step(0.0, 2e-3)
        assert any("condition number" in m for m in controller.errors())
    with open_fmu(paths["PassivityForceController"]) as controller:
        controller.initialize()
        controller.set_vector("x_d", [3.0, 0.0, 0.0])  # beyond the arm's reach
        controller.expect_discarded_step(0.0, 2e-3)  # the sample at t = 0 has that x_d
        assert any("input x_d at t = 0 s" in m and "out of reach" in m
                   for m in controller.errors())
    with open_fmu(paths["PassivityForceController"]) as controller:
        controller.initialize()
        controller.set({"f[2]": float("nan")})
        controller.expect_discarded_step(0.0, 2e-3)
        assert any("f" in m and "finite" in m for m in controller.errors())


def test_controller_step_must_match_its_sample_time(open_fmu, paths):
    with open_fmu(paths["PassivityForceController"]) as controller:
        controller.initialize()
        controller.expect_discarded_step(0.0, 1e-3)
        assert any("differs from the controller sample time dT = 0.002 s" in m
                   for m in controller.errors())
