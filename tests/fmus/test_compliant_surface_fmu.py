"""The CompliantSurface FMU driven through fmpy: contact law, lazy outputs, errors."""
from __future__ import annotations

import math

import numpy as np
import pytest

FMI2_ERROR = 3
H = 0.01

NORMALS = {"axis, unnormalised": [2.0, 0.0, 0.0], "oblique, unnormalised": [1.0, -2.0, 2.0]}


def unit(n):
    n = np.asarray(n, dtype=float)
    return n / np.linalg.norm(n)


def configure(fmu, k=2.5e4, n=(2.0, 0.0, 0.0), x_o=(0.3, -0.1, 0.2), damping=0.0):
    fmu.set({"k": k, "damping": damping})
    fmu.set_vector("n", n)
    fmu.set_vector("x_o", x_o)


def set_motion(fmu, x, v=(0.0, 0.0, 0.0)):
    fmu.set_vector("x", x)
    fmu.set_vector("v", v)


def outputs(fmu):
    return (fmu.vector("f"), fmu.value("penetration"), fmu.value("in_contact"),
            fmu.value("power"), fmu.value("stored_energy"))


@pytest.mark.parametrize("normal", NORMALS.values(), ids=NORMALS.keys())
def test_spring_force_while_penetrating_and_zero_outside(surface_fmu, open_fmu, normal):
    k, x_o = 2.5e4, np.array([0.3, -0.1, 0.2])
    n = unit(normal)
    tangent = np.cross(n, [0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.cross(n, [1.0, 0, 0])
    with open_fmu(surface_fmu, "spring") as fmu:
        configure(fmu, k=k, n=normal, x_o=x_o)
        fmu.initialize()
        cases = [(0.004, 0.0), (0.0125, 0.03), (1e-6, -0.2), (-0.004, 0.0), (-0.5, 0.1),
                 (0.0, 0.0)]
        for i, (depth, slide) in enumerate(cases):
            x = x_o + depth * n + slide * tangent
            set_motion(fmu, x)
            fmu.step(i * H, H)
            f, penetration, in_contact, power, energy = outputs(fmu)
            expected_depth = float(n @ (x - x_o))
            assert penetration == pytest.approx(expected_depth, rel=1e-12, abs=1e-15)
            if depth > 0.0:
                # f = k n n^T (x - x_o): along the normal, tangential offset ignored.
                assert f == pytest.approx(k * expected_depth * n, rel=1e-12, abs=0.0)
                assert np.linalg.norm(f) == pytest.approx(k * depth, rel=1e-9)
                assert in_contact == 1.0
                assert energy == pytest.approx(0.5 * k * expected_depth**2, rel=1e-12, abs=0.0)
            else:
                # Outside (or exactly on) the surface: exactly no force, no energy.
                assert f.tolist() == [0.0, 0.0, 0.0]
                assert in_contact == 0.0
                assert energy == 0.0
                assert power == 0.0
        assert fmu.errors() == []


def test_outputs_follow_inputs_without_a_step(surface_fmu, open_fmu):
    """Outputs are recomputed on fmi2GetReal after fmi2SetReal, also in initialisation
    mode, so that a master can propagate values before the first step."""
    k, x_o, normal = 1.0e4, np.array([1.0, 0.0, 0.0]), [2.0, 0.0, 0.0]
    with open_fmu(surface_fmu, "lazy") as fmu:
        configure(fmu, k=k, n=normal, x_o=x_o)
        fmu.enter_initialization()
        assert fmu.vector("f").tolist() == [0.0, 0.0, 0.0]
        set_motion(fmu, [1.002, 0.5, 0.0])
        assert fmu.vector("f") == pytest.approx([k * 0.002, 0.0, 0.0], rel=1e-12)
        # A parameter changed in initialisation mode is taken into account as well.
        fmu.set({"k": 2 * k})
        assert fmu.vector("f") == pytest.approx([2 * k * 0.002, 0.0, 0.0], rel=1e-12)
        fmu.exit_initialization()
        set_motion(fmu, [1.003, 0.0, 0.0])
        assert fmu.vector("f") == pytest.approx([2 * k * 0.003, 0.0, 0.0], rel=1e-12)
        fmu.step(0.0, H)
        set_motion(fmu, [0.9, 0.0, 0.0])
        assert fmu.vector("f").tolist() == [0.0, 0.0, 0.0]
        assert fmu.value("penetration") == pytest.approx(-0.1, rel=1e-12)
        set_motion(fmu, [1.001, 0.0, 0.0], [0.25, 0.0, 0.0])
        assert fmu.value("power") == pytest.approx(2 * k * 0.001 * 0.25, rel=1e-12)
        fmu.step(H, H)
        assert fmu.vector("f") == pytest.approx([2 * k * 0.001, 0.0, 0.0], rel=1e-12)
        assert fmu.errors() == []


@pytest.mark.parametrize("normal", NORMALS.values(), ids=NORMALS.keys())
def test_damping_power_and_clipping(surface_fmu, open_fmu, normal):
    k, c, x_o = 2.0e4, 150.0, np.array([0.0, 0.0, 0.0])
    n = unit(normal)
    depth = 0.002
    x = x_o + depth * n
    with open_fmu(surface_fmu, "damped") as fmu:
        configure(fmu, k=k, n=normal, x_o=x_o, damping=c)
        fmu.initialize()
        # Velocities: into the surface, tangential, out slowly, out fast (clipped).
        clip_speed = k * depth / c  # n.v below -clip_speed pulls: force clipped to 0
        tangent = np.cross(n, [0.0, 1.0, 0.0])
        velocities = [0.3 * n + 0.2 * tangent, 0.5 * tangent, -0.5 * clip_speed * n,
                      -2.0 * clip_speed * n + tangent]
        for i, v in enumerate(velocities):
            set_motion(fmu, x, v)
            fmu.step(i * H, H)
            f, penetration, in_contact, power, energy = outputs(fmu)
            magnitude = k * float(n @ (x - x_o)) + c * float(n @ v)
            assert in_contact == 1.0
            # The elastic energy ignores damping, also while the force is clipped.
            assert energy == pytest.approx(0.5 * k * penetration**2, rel=1e-12, abs=0.0)
            assert penetration == pytest.approx(depth, rel=1e-12)
            if magnitude > 0.0:
                assert f == pytest.approx(magnitude * n, rel=1e-12, abs=0.0)
                assert power == pytest.approx(float(f @ v), rel=1e-12, abs=1e-12)
                assert power == pytest.approx(magnitude * float(n @ v), rel=1e-9, abs=1e-12)
            else:
                assert f.tolist() == [0.0, 0.0, 0.0]
                assert power == 0.0
        assert fmu.errors() == []


def test_power_is_force_dot_velocity(surface_fmu, open_fmu):
    k = 3.0e4
    normal = [0.0, 3.0, 4.0]
    n = unit(normal)
    rng = np.random.default_rng(7)
    with open_fmu(surface_fmu, "power") as fmu:
        configure(fmu, k=k, n=normal, x_o=[0.0, 0.0, 0.0], damping=20.0)
        fmu.initialize()
        for i in range(20):
            x = rng.uniform(-0.01, 0.01, 3)
            v = rng.uniform(-1.0, 1.0, 3)
            set_motion(fmu, x, v)
            fmu.step(i * H, H)
            f = fmu.vector("f")
            assert fmu.value("power") == pytest.approx(float(f @ v), rel=1e-12, abs=1e-12)
            # The force is always along +n (the surface only pushes) or zero.
            assert float(f @ n) >= 0.0
            assert np.linalg.norm(f - (f @ n) * n) <= 1e-12 * max(1.0, np.linalg.norm(f))
        assert fmu.errors() == []


def test_observed_feedthrough_matches_declared_dependencies(surface_fmu, open_fmu):
    """Perturb each input without stepping: exactly the declared dependencies react."""
    import fmpy

    md = fmpy.read_model_description(str(surface_fmu))
    declared = {u.variable.name: {v.name for v in u.dependencies} for u in md.outputs}
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    base = {"x[1]": 0.01, "x[2]": 0.02, "x[3]": -0.01, "v[1]": 0.2, "v[2]": 0.1, "v[3]": 0.3}
    with open_fmu(surface_fmu, "probe") as fmu:
        configure(fmu, k=1e4, n=[1.0, 2.0, 2.0], x_o=[0.0, 0.0, 0.0], damping=10.0)
        fmu.initialize()
        fmu.set(base)
        reference = dict(zip(declared, fmu.get(*declared)))
        observed = {name: set() for name in declared}
        for name in inputs:
            fmu.set({name: base[name] + 1e-3})
            for output, value in zip(declared, fmu.get(*declared)):
                if value != reference[output]:
                    observed[output].add(name)
            fmu.set({name: base[name]})
        for output in declared:
            assert observed[output] <= declared[output], output
            if output != "in_contact":  # a step function of x: locally constant
                assert observed[output] == declared[output], output
        assert fmu.errors() == []


# ---------------------------------------------------------------------------- errors

def test_negative_stiffness_is_logged_and_step_discarded(surface_fmu, open_fmu):
    with open_fmu(surface_fmu, "bad_k") as fmu:
        configure(fmu, k=-1.0)
        fmu.initialize()  # the error is logged, the call itself does not fail fatally
        errors = fmu.errors()
        assert len(errors) == 1
        assert "bad_k" in errors[0]
        assert "k = -1" in errors[0]
        assert "[0, inf]" in errors[0] and "N/m" in errors[0]
        assert [m.category for m in fmu.messages if m.status == FMI2_ERROR] == \
            ["logStatusError"]
        fmu.expect_discarded_step(0.0, H)
        # Every later step is refused as well (the instance stays failed, but valid).
        fmu.expect_discarded_step(0.0, H)
        assert all("k = -1" in message for message in fmu.errors())
    # The failed instance was terminated and freed: a new one works normally.
    with open_fmu(surface_fmu, "good_k") as fmu:
        configure(fmu, k=1.0e4, n=[1.0, 0.0, 0.0], x_o=[0.0, 0.0, 0.0])
        fmu.initialize()
        set_motion(fmu, [0.001, 0.0, 0.0])
        fmu.step(0.0, H)
        assert fmu.vector("f") == pytest.approx([10.0, 0.0, 0.0], rel=1e-12)
        assert fmu.errors() == []


def test_zero_normal_is_logged_and_step_discarded(surface_fmu, open_fmu):
    with open_fmu(surface_fmu, "zero_normal") as fmu:
        configure(fmu, n=[0.0, 0.0, 0.0])
        fmu.initialize()
        errors = fmu.errors()
        assert len(errors) == 1 and "normal" in errors[0]
        fmu.expect_discarded_step(0.0, H)


@pytest.mark.parametrize("name", ["k", "damping", "n[2]", "x_o[3]"])
@pytest.mark.parametrize("value", [math.nan, math.inf])
def test_non_finite_parameter_is_logged_and_step_discarded(surface_fmu, open_fmu, name,
                                                           value):
    with open_fmu(surface_fmu, "bad_parameter") as fmu:
        configure(fmu)
        fmu.set({name: value})
        fmu.initialize()
        errors = fmu.errors()
        assert len(errors) == 1
        assert f"parameter {name} = {value}" in errors[0]
        assert "out of range" in errors[0]
        fmu.expect_discarded_step(0.0, H)


def test_negative_damping_names_damping(surface_fmu, open_fmu):
    with open_fmu(surface_fmu, "bad_damping") as fmu:
        configure(fmu, damping=-0.5)
        fmu.initialize()
        errors = fmu.errors()
        assert len(errors) == 1 and "damping = -0.5" in errors[0] and "[0, inf]" in errors[0]
        fmu.expect_discarded_step(0.0, H)


@pytest.mark.parametrize("name", ["x[1]", "v[3]"])
def test_nan_input_is_logged_and_step_discarded(surface_fmu, open_fmu, name):
    with open_fmu(surface_fmu, "nan_input") as fmu:
        configure(fmu, k=1e4, n=[1.0, 0.0, 0.0], x_o=[0.0, 0.0, 0.0])
        fmu.initialize()
        set_motion(fmu, [0.001, 0.0, 0.0])
        fmu.step(0.0, H)
        assert fmu.errors() == []
        fmu.set({name: math.nan})
        fmu.expect_discarded_step(H, H)
        errors = fmu.errors()
        assert errors and f"input {name[0]} " in errors[0] and "not finite" in errors[0]
        fmu.set({name: 0.0})  # restoring the input does not revive the instance
        fmu.expect_discarded_step(H, H)
