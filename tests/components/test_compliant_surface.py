"""Tests of the compliant-plane environment model f = k n n^T (x - x_o)."""

import numpy as np
import pytest

from components.compliant_surface import CompliantSurface


def random_unit_vector(rng):
    vector = rng.normal(size=3)
    return vector / np.linalg.norm(vector)


def penetrating_point(surface, delta, rng):
    """A point at penetration ``delta`` with a random offset along the plane."""
    offset = rng.normal(size=3) * 0.05
    offset -= (offset @ surface.normal) * surface.normal
    return surface.rest_point + delta * surface.normal + offset


def in_out_path(surface, depth, tangential, steps, duration=1.0):
    """Sample a path that starts outside, penetrates to ``depth`` and leaves again.

    ``x(t) = x_o + n (depth (1.5 sin(pi t / T) - 0.5)) + tangential t / T``, so the
    point is inside for the middle of the interval only; ``tangential`` is projected
    onto the plane.
    """
    tangential = tangential - (tangential @ surface.normal) * surface.normal
    t = np.linspace(0.0, duration, steps + 1)
    phase = np.pi * t / duration
    normal_position = depth * (1.5 * np.sin(phase) - 0.5)
    normal_velocity = depth * 1.5 * np.cos(phase) * np.pi / duration
    x = (surface.rest_point + np.outer(normal_position, surface.normal)
         + np.outer(t / duration, tangential))
    v = np.outer(normal_velocity, surface.normal) + tangential / duration
    return t, x, v


def test_force_is_stiffness_times_penetration_along_normal():
    rng = np.random.default_rng(1)
    for _ in range(50):
        n = random_unit_vector(rng)
        k = rng.uniform(10.0, 1e5)
        surface = CompliantSurface(k, n * rng.uniform(0.1, 10.0), rng.normal(size=3))
        delta = rng.uniform(1e-4, 0.1)
        x = penetrating_point(surface, delta, rng)
        assert surface.penetration(x) == pytest.approx(delta, rel=1e-9)
        force = surface.contact_force(x)
        np.testing.assert_allclose(force, k * surface.penetration(x) * n, rtol=1e-12,
                                   atol=1e-12 * k * delta)
        stiffness_matrix = k * np.outer(n, n)
        np.testing.assert_allclose(force, stiffness_matrix @ (x - surface.rest_point),
                                   rtol=1e-9, atol=1e-9 * k)


def test_penetration_is_normal_component_of_deformation():
    surface = CompliantSurface(100.0, [0.0, 0.0, 1.0], [1.0, 2.0, 3.0])
    assert surface.penetration([5.0, -7.0, 3.25]) == pytest.approx(0.25)
    assert surface.penetration((1.0, 2.0, 2.5)) == pytest.approx(-0.5)


def test_force_is_exactly_zero_outside_and_on_the_surface():
    rng = np.random.default_rng(2)
    n = random_unit_vector(rng)
    surface = CompliantSurface(1e4, n, [0.1, -0.2, 0.3], damping=50.0)
    outside = surface.rest_point - 0.01 * n
    for x in (outside, surface.rest_point, surface.rest_point - 1e-15 * n):
        force = surface.contact_force(x, v=5.0 * n)
        assert force.shape == (3,)
        assert np.all(force == 0.0)
        assert not np.any(np.signbit(force))
        assert surface.stored_energy(x) == 0.0


def test_normal_is_normalised():
    scaled = CompliantSurface(200.0, [2.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    unit = CompliantSurface(200.0, [1.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(scaled.normal, [1.0, 0.0, 0.0])
    x = [0.03, 0.5, -0.2]
    np.testing.assert_array_equal(scaled.contact_force(x), unit.contact_force(x))
    np.testing.assert_allclose(scaled.contact_force(x), [6.0, 0.0, 0.0])


@pytest.mark.parametrize("normal", [[0.0, 0.0, 0.0], [1e-13, 0.0, 0.0]])
def test_zero_normal_is_rejected(normal):
    with pytest.raises(ValueError, match=r"normal n .*norm must be > 1e-12"):
        CompliantSurface(1.0, normal, [0.0, 0.0, 0.0])


@pytest.mark.parametrize("normal", [[np.nan, 0.0, 1.0], [0.0, np.inf, 1.0], [1.0, 0.0]])
def test_invalid_normal_is_rejected(normal):
    with pytest.raises(ValueError, match="normal n"):
        CompliantSurface(1.0, normal, [0.0, 0.0, 0.0])


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"stiffness": -1.0}, r"stiffness k = -1 N/m is out of range: must be finite and >= 0"),
        ({"stiffness": np.nan}, r"stiffness k = nan N/m"),
        ({"stiffness": np.inf}, r"stiffness k = inf N/m"),
        ({"damping": -0.5}, r"damping c = -0.5 N s/m is out of range: must be finite and >= 0"),
        ({"damping": np.nan}, r"damping c = nan"),
        ({"rest_point": [0.0, np.nan, 0.0]}, r"rest_point x_o .*finite"),
        ({"rest_point": [0.0, 0.0]}, r"rest_point x_o .*3 components"),
    ],
)
def test_invalid_parameters_are_rejected(kwargs, message):
    parameters = {"stiffness": 1.0, "normal": [0.0, 0.0, 1.0], "rest_point": [0.0, 0.0, 0.0]}
    parameters.update(kwargs)
    with pytest.raises(ValueError, match=message):
        CompliantSurface(**parameters)


def test_invalid_inputs_are_rejected():
    surface = CompliantSurface(1.0, [0.0, 0.0, 1.0], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"position x .*3 components"):
        surface.contact_force([0.0, 0.0])
    with pytest.raises(ValueError, match=r"position x .*finite"):
        surface.stored_energy([0.0, np.nan, 0.0])
    with pytest.raises(ValueError, match=r"velocity v .*3 components"):
        surface.contact_force([0.0, 0.0, 0.1], v=[1.0, 2.0, 3.0, 4.0])
    with pytest.raises(ValueError, match=r"velocity v .*finite"):
        surface.contact_power([0.0, 0.0, -0.1], [0.0, 0.0, np.inf])


def test_damping_adds_normal_damping_force():
    n = np.array([0.0, 0.6, 0.8])
    surface = CompliantSurface(1000.0, n, [0.0, 0.0, 0.0], damping=20.0)
    x = 0.01 * n
    v = np.array([0.3, 0.1, 0.2])
    delta_dot = n @ v
    np.testing.assert_allclose(surface.contact_force(x, v), (1000.0 * 0.01 + 20.0 * delta_dot) * n)
    np.testing.assert_allclose(surface.contact_force(x), 10.0 * n)


def test_damping_force_is_clipped_when_leaving_fast():
    n = np.array([0.0, 0.0, 1.0])
    surface = CompliantSurface(1000.0, n, [0.0, 0.0, 0.0], damping=20.0)
    x = [0.0, 0.0, 0.01]
    # k delta = 10 N; leaving at 1 m/s the damper alone would give -20 N.
    force = surface.contact_force(x, [0.0, 0.0, -1.0])
    assert np.all(force == 0.0)
    assert not np.any(np.signbit(force))
    np.testing.assert_allclose(surface.contact_force(x, [0.0, 0.0, -0.25]), [0.0, 0.0, 5.0])


def test_contact_power_is_force_dot_velocity():
    surface = CompliantSurface(500.0, [1.0, 1.0, 0.0], [0.0, 0.0, 0.0], damping=3.0)
    x, v = [0.02, 0.01, 0.0], [0.1, -0.3, 0.7]
    assert surface.contact_power(x, v) == pytest.approx(surface.contact_force(x, v) @ v)


def test_work_of_contact_force_equals_stored_energy():
    """With c = 0 the surface is lossless: int_0^t f . v dt = E(x(t)) along an in-out path.

    Trapezoidal rule with 20000 steps: the error is about 1e-8 of the peak energy
    (1e-6 with 2000 steps); the test allows 1e-6.
    """
    rng = np.random.default_rng(3)
    surface = CompliantSurface(2e4, random_unit_vector(rng), rng.normal(size=3))
    t, x, v = in_out_path(surface, depth=0.01, tangential=np.array([0.05, -0.02, 0.03]),
                          steps=20000)
    power = np.array([surface.contact_power(xi, vi) for xi, vi in zip(x, v)])
    work = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(t))])
    energy = np.array([surface.stored_energy(xi) for xi in x])
    peak = energy.max()
    assert peak == pytest.approx(0.5 * 2e4 * 0.01**2, rel=1e-6)
    assert energy[0] == 0.0 and energy[-1] == 0.0
    np.testing.assert_allclose(work, energy, rtol=0.0, atol=1e-6 * peak)


def test_force_is_gradient_of_stored_energy():
    rng = np.random.default_rng(4)
    h = 1e-7
    for _ in range(20):
        surface = CompliantSurface(rng.uniform(100.0, 1e4), random_unit_vector(rng),
                                   rng.normal(size=3))
        x = penetrating_point(surface, rng.uniform(1e-3, 1e-2), rng)
        gradient = np.array([
            (surface.stored_energy(x + h * e) - surface.stored_energy(x - h * e)) / (2 * h)
            for e in np.eye(3)
        ])
        np.testing.assert_allclose(surface.contact_force(x), gradient, rtol=1e-6)


@pytest.mark.parametrize("duration", [1.0, 0.05, 0.005])
def test_damped_in_out_cycle_dissipates_energy(duration):
    """Over a cycle that starts and ends outside, the work done on the surface is >= 0.

    Near the exit the damper always dominates the spring, so every cycle exercises
    the clipping of the normal force; the faster the cycle, the longer it is clipped.
    """
    surface = CompliantSurface(1e4, [0.0, 0.0, 1.0], [0.0, 0.0, 0.0], damping=100.0)
    t, x, v = in_out_path(surface, depth=0.01, tangential=np.zeros(3), steps=20000,
                          duration=duration)
    power = np.array([surface.contact_power(xi, vi) for xi, vi in zip(x, v)])
    dissipated = np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t))
    penetrating = np.array([surface.penetration(xi) > 0.0 for xi in x])
    clipped = np.array([not surface.contact_force(xi, vi).any() for xi, vi in zip(x, v)])
    assert np.any(penetrating & clipped)
    assert surface.stored_energy(x[0]) == 0.0 and surface.stored_energy(x[-1]) == 0.0
    assert dissipated > 0.0


def test_contact_gives_what_the_four_methods_give_bit_for_bit():
    """The FMU's one-pass evaluation against the methods one by one, in and out of contact,
    approaching and leaving (the damping clipped), on a slanted plane."""
    surface = CompliantSurface(7.5e4, [0.3, -0.4, 0.866], [0.1, 0.2, -0.3], damping=250.0)
    rng = np.random.default_rng(16)
    for _ in range(500):
        x = np.array([0.1, 0.2, -0.3]) + rng.normal(scale=0.01, size=3)
        v = rng.normal(scale=0.5, size=3)
        contact = surface.contact(x, v)
        assert np.array_equal(contact.force, surface.contact_force(x, v))
        assert contact.penetration == surface.penetration(x)
        assert contact.power == surface.contact_power(x, v)
        assert contact.stored_energy == surface.stored_energy(x)
