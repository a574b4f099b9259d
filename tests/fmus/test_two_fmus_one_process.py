"""Several FMU instances in one process keep their own parameters, inputs, state and log."""
from __future__ import annotations

import contextlib
import shutil

import fmpy
import numpy as np
import pytest

from components.compliant_surface import CompliantSurface
from components.line_trajectory import CubicProfile, LineTrajectory, TrapezoidalProfile

H = 0.01

SURFACES = {
    "A": dict(k=1.0e4, n=[2.0, 0.0, 0.0], x_o=[0.5, 0.0, 0.0], damping=0.0),
    "B": dict(k=7.5e4, n=[0.0, 0.0, -3.0], x_o=[0.0, 0.0, 0.2], damping=40.0),
}
TRAJECTORIES = {
    "C": ({"profile": 1, "length": 0.2, "duration": 0.5},
          [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], CubicProfile(0.2, 0.5), [2.0, 0.0, 0.0]),
    "D": ({"profile": 2, "length": 0.3, "duration": 0.8, "max_velocity": 0.5,
           "start_time": 0.1},
          [0.5, 0.5, -0.5], [0.0, 1.0, 1.0],
          TrapezoidalProfile(0.3, 0.8, max_velocity=0.5, start_time=0.1), [0.0, -1.0, 3.0]),
}


def configure_surface(fmu, k, n, x_o, damping):
    fmu.set({"k": k, "damping": damping})
    fmu.set_vector("n", n)
    fmu.set_vector("x_o", x_o)


def configure_trajectory(fmu, parameters, x_start, direction, _profile, f_fb):
    fmu.set_vector("x_start", x_start)
    fmu.set_vector("direction", direction)
    fmu.set(parameters)
    fmu.set_vector("f_fb", f_fb)


def surface_motion(label, n):
    """A different contact trajectory for each surface instance, at step n."""
    p = SURFACES[label]
    normal = np.array(p["n"]) / np.linalg.norm(p["n"])
    depth = 0.004 * np.sin(0.3 * n + (0.0 if label == "A" else 1.0))  # in and out
    offset = np.array([0.01 * n, -0.02, 0.03])
    tangential = offset - (offset @ normal) * normal  # slides along the plane
    x = np.array(p["x_o"]) + depth * normal + tangential
    v = 0.4 * np.cos(0.3 * n) * normal
    return x, v


def check_surface(fmu, label, x, v):
    p = SURFACES[label]
    model = CompliantSurface(p["k"], p["n"], p["x_o"], p["damping"])
    assert fmu.vector("f") == pytest.approx(model.contact_force(x, v), rel=1e-12, abs=0.0)
    assert fmu.value("penetration") == pytest.approx(model.penetration(x), rel=1e-12,
                                                     abs=1e-15)
    assert fmu.value("stored_energy") == pytest.approx(model.stored_energy(x), rel=1e-12,
                                                       abs=0.0)


def check_trajectory(fmu, label, t):
    parameters, x_start, direction, profile, f_fb = TRAJECTORIES[label]
    reference = LineTrajectory(x_start, direction, profile)
    for actual, expected in zip((fmu.vector(b) for b in ("x_d", "v_d", "a_d", "j_d")),
                                reference.evaluate(t)):
        assert actual == pytest.approx(expected, rel=0.0, abs=1e-12)
    energy = float(np.dot(f_fb, reference.evaluate(t)[0] - reference.evaluate(0.0)[0]))
    assert fmu.value("virtual_energy") == pytest.approx(energy, rel=1e-12, abs=0.0)


def test_both_fmus_and_two_instances_of_each(surface_fmu, trajectory_fmu, open_fmu):
    with contextlib.ExitStack() as stack:
        surfaces = {label: stack.enter_context(open_fmu(surface_fmu, f"surface_{label}"))
                    for label in SURFACES}
        trajectories = {label: stack.enter_context(open_fmu(trajectory_fmu, f"line_{label}"))
                        for label in TRAJECTORIES}
        for label, fmu in surfaces.items():
            configure_surface(fmu, **SURFACES[label])
        for label, fmu in trajectories.items():
            configure_trajectory(fmu, *TRAJECTORIES[label])
        for fmu in (*surfaces.values(), *trajectories.values()):
            fmu.initialize()
        for label, fmu in trajectories.items():
            check_trajectory(fmu, label, 0.0)

        contacts = {label: 0 for label in SURFACES}
        for n in range(110):
            # Set every input first, then step and read: a shared state would show here.
            motions = {label: surface_motion(label, n) for label in SURFACES}
            for label, fmu in surfaces.items():
                fmu.set_vector("x", motions[label][0])
                fmu.set_vector("v", motions[label][1])
            for label, fmu in surfaces.items():
                fmu.step(n * H, H)
            for fmu in trajectories.values():
                fmu.step(n * H, H)
            for label, fmu in surfaces.items():
                check_surface(fmu, label, *motions[label])
                contacts[label] += fmu.value("in_contact") == 1.0
            for label, fmu in trajectories.items():
                check_trajectory(fmu, label, n * H + H)
        assert all(0 < count < 110 for count in contacts.values())  # in and out of contact
        for fmu in (*surfaces.values(), *trajectories.values()):
            assert fmu.messages == []


def test_lazy_outputs_do_not_leak_between_instances(surface_fmu, open_fmu):
    with open_fmu(surface_fmu, "first") as first, open_fmu(surface_fmu, "second") as second:
        configure_surface(first, k=1.0e3, n=[1.0, 0.0, 0.0], x_o=[0.0, 0.0, 0.0], damping=0.0)
        configure_surface(second, k=2.0e3, n=[1.0, 0.0, 0.0], x_o=[0.0, 0.0, 0.0],
                          damping=0.0)
        first.initialize()
        second.initialize()
        first.set_vector("x", [0.01, 0.0, 0.0])
        second.set_vector("x", [0.02, 0.0, 0.0])
        assert first.vector("f") == pytest.approx([10.0, 0.0, 0.0], rel=1e-12)
        assert second.vector("f") == pytest.approx([40.0, 0.0, 0.0], rel=1e-12)
        second.set_vector("x", [-0.02, 0.0, 0.0])
        assert second.vector("f").tolist() == [0.0, 0.0, 0.0]
        assert first.vector("f") == pytest.approx([10.0, 0.0, 0.0], rel=1e-12)


def test_failed_instance_does_not_affect_its_neighbours(surface_fmu, trajectory_fmu,
                                                        open_fmu):
    with open_fmu(surface_fmu, "healthy") as healthy, \
            open_fmu(surface_fmu, "broken") as broken, \
            open_fmu(trajectory_fmu, "line") as line:
        configure_surface(healthy, **SURFACES["A"])
        configure_surface(broken, **{**SURFACES["A"], "k": -1.0})
        configure_trajectory(line, *TRAJECTORIES["C"])
        for fmu in (healthy, broken, line):
            fmu.initialize()
        assert len(broken.errors()) == 1 and broken.errors()[0].startswith("broken: ")
        for n in range(5):
            x, v = surface_motion("A", n)
            for fmu in (healthy, broken):
                fmu.set_vector("x", x)
                fmu.set_vector("v", v)
            healthy.step(n * H, H)
            broken.expect_discarded_step(n * H, H)
            line.step(n * H, H)
            check_surface(healthy, "A", x, v)
            check_trajectory(line, "C", n * H + H)
        # Each instance logs to its own callbacks only.
        assert healthy.messages == [] and line.messages == []
        assert all(m.message.startswith("broken: ") for m in broken.messages)


def test_instances_sharing_one_extracted_fmu(surface_fmu, open_fmu):
    """Two instances loaded from the same folder (one shared library); freeing the first
    leaves the second working."""
    directory = fmpy.extract(str(surface_fmu))
    try:
        with open_fmu(surface_fmu, "shared_B", unzip_directory=directory) as second:
            configure_surface(second, **SURFACES["B"])
            second.initialize()
            with open_fmu(surface_fmu, "shared_A", unzip_directory=directory) as first:
                configure_surface(first, **SURFACES["A"])
                first.initialize()
                for n in range(20):
                    for label, fmu in (("A", first), ("B", second)):
                        x, v = surface_motion(label, n)
                        fmu.set_vector("x", x)
                        fmu.set_vector("v", v)
                        fmu.step(n * H, H)
                        check_surface(fmu, label, x, v)
            for n in range(20, 40):
                x, v = surface_motion("B", n)
                second.set_vector("x", x)
                second.set_vector("v", v)
                second.step(n * H, H)
                check_surface(second, "B", x, v)
            assert second.messages == []
    finally:
        shutil.rmtree(directory, ignore_errors=True)
