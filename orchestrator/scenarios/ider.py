"""Scenarios ``ider-*``: Ider's closed chains driven open loop through a drive singularity.

``LineTrajectory`` (the task path ``x(s) = x_start + s u`` with a profile ``s(t)``) feeds
``SingularityRobustID`` (inverse kinematics to jerk level and inverse dynamics, robust or
plain), whose actuator forces and force rates drive ``ClosedChainPlant`` (constrained
forward dynamics) with a first-order hold. The profile is either the consistent
sixth-order polynomial designed at build time from ``Td`` and ``vP``
(:func:`~components.closed_chain.trajectory_design.design_consistent_trajectory`, eq. 47)
or the naive cubic ``s = 3 L t^2/T^2 - 2 L t^3/T^3``, whose forces diverge at the
singularity: the inverse dynamics then stops the run with a clear message (forces beyond
``force_limit``) instead of passing on unbounded values.

Default step 0.1 ms: the open-loop mechanism under gravity amplifies force errors, and
with the first-order hold the task error is about 9e-6 m at 0.1 ms (3.7e-4 m at 1 ms).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Sequence

import numpy as np

from components.closed_chain.five_bar import FIVE_BAR_TASK
from components.closed_chain.mechanisms import make_mechanism, parameter_defaults
from components.closed_chain.trajectory_design import (
    cubic_crossing_time,
    design_consistent_trajectory,
    singular_path_length,
)
from fmus.closed_chain_ports import PREFIX, data_unit

from ..core.recorder import Results
from ..core.system import System
from .registry import DesignParameter, Scenario, register


@dataclass(frozen=True)
class IderCase:
    """The task of one of Ider's examples and the paper's printed results."""

    mechanism: str
    start: Sequence[float]  # task pose at s = 0 (x_P, y_P[, phi])
    angle_deg: float  # path direction to the x axis
    length: float  # L [m]
    duration: float  # T [s]
    Td: float
    vP: float
    eps_deg: float
    paper: Dict[str, object]


TWO_RPR = IderCase("2rpr", (0.800, 0.916, math.radians(320.0)), 200.0, 1.5, 1.0, 0.62, 1.7,
                   0.5, {"Ld": 0.662, "t_singular_cubic": 0.46, "aP_Td": 10.6,
                         "s_coeffs": [0, 0, 20.733, -87.818, 146.596, -103.669, 25.658],
                         "forces_at_Td": {"T1": 30.31, "F1": 26.3, "F2": 1.61}})
# The five-bar's data, start point and path are not in the seed: FIVE_BAR_TASK documents
# ours (components/closed_chain/five_bar.py); the paper's printed values are listed for
# comparison and are not reproducible without its data.
FIVE_BAR = IderCase("fivebar", tuple(FIVE_BAR_TASK.start), math.degrees(FIVE_BAR_TASK.angle),
                    FIVE_BAR_TASK.length, FIVE_BAR_TASK.duration, 0.55, 3.0, 1.0,
                    {"Ld": 0.80, "t_singular_cubic": 0.48, "aP_Td": 18.2,
                     "s_coeffs": [0, 0, 30.496, -154.909, 311.148, -265.753, 81.318],
                     "forces_at_Td": {"T1": -138.07, "T2": -30.66},
                     "note": "not reproducible: the seed lacks the five-bar's data"})
STEP = 1e-4


def direction(case: IderCase) -> np.ndarray:
    u = [math.cos(math.radians(case.angle_deg)), math.sin(math.radians(case.angle_deg))]
    return np.array(u + [0.0] * (len(case.start) - 2))


def data_names(case: IderCase) -> List[str]:
    return [n for n in parameter_defaults(case.mechanism) if n != "gravity"]


def design_parameters(case: IderCase, consistent: bool) -> tuple:
    params = []
    if consistent:
        params += [DesignParameter("Td", case.Td, "s", "time at which the singularity is "
                                   "crossed"),
                   DesignParameter("vP", case.vP, "m/s", "path speed at the singularity")]
    params.append(DesignParameter("eps", case.eps_deg, "deg", "band |singularity angle| <= eps "
                                  "of the modified equation"))
    params.append(DesignParameter("hold", 1.0, "1", "coupling of the forces to the plant: "
                                  "1 = first-order hold (force rates connected), 0 = zero-order"))
    defaults = parameter_defaults(case.mechanism)
    params += [DesignParameter(n, defaults[n], data_unit(n), f"{case.mechanism} data {n}")
               for n in data_names(case)]
    return tuple(params)


def mechanism_of(case: IderCase, values: Dict[str, float]):
    return make_mechanism(case.mechanism, {n: values[n] for n in data_names(case) if n in values})


def profile_coefficients(case: IderCase, values: Dict[str, float], consistent: bool):
    """``(coefficients c0..c6, design or None)`` of the path profile."""
    if consistent:
        design = design_consistent_trajectory(mechanism_of(case, values), case.start,
                                              direction(case), case.length, case.duration,
                                              values["Td"], values["vP"])
        return list(design.coefficients), design
    L, T = case.length, case.duration
    return [0.0, 0.0, 3 * L / T**2, -2 * L / T**3, 0.0, 0.0, 0.0], None


def build_system(case: IderCase, name: str, mode: str, consistent: bool, **values) -> System:
    coefficients, _ = profile_coefficients(case, values, consistent)
    u = direction(case)
    system = System(name, step=STEP, stop=case.duration, scenario=name,
                    description=f"Ider's {case.mechanism} through a drive singularity: "
                                f"{'consistent' if consistent else 'naive cubic'} trajectory, "
                                f"{mode} inverse dynamics, open loop")
    trajectory = {"x_start[1]": case.start[0], "x_start[2]": case.start[1], "x_start[3]": 0.0,
                  "direction[1]": u[0], "direction[2]": u[1], "direction[3]": 0.0,
                  "profile": 3, "duration": case.duration}
    trajectory.update({f"coefficient[{i + 1}]": c for i, c in enumerate(coefficients)})
    data = {f"{PREFIX[case.mechanism]}.{n}": values[n] for n in data_names(case)}
    mechanism = {"mechanism": case.mechanism, **data}
    pose = {f"x0[{i + 1}]": v for i, v in enumerate(case.start)}
    system.add("plant", "ClosedChainPlant", {**mechanism, **pose, "substeps": 1})
    system.add("trajectory", "LineTrajectory", trajectory)
    identification = {**mechanism, "eps": math.radians(values["eps"]), "mode": mode}
    if len(case.start) == 3:
        identification["phi"] = case.start[2]
    system.add("id", "SingularityRobustID", identification)
    for level in ("x_d", "v_d", "a_d", "j_d"):
        system.connect_vector(f"trajectory.{level}", f"id.{level}", 2)
    if values["hold"] not in (0.0, 1.0):
        raise ValueError(f"hold = {values['hold']:g} must be 0 (zero-order) or 1 (first-order)")
    for actuator in make_mechanism(case.mechanism).actuator_names:
        system.connect(f"id.{actuator}", f"plant.{actuator}")
        if values["hold"] == 1.0:
            system.connect(f"id.{actuator}_dot", f"plant.{actuator}_dot")
    return system


def summarize_case(case: IderCase, consistent: bool, system: System, results: Results) -> dict:
    values = system.design
    mech = mechanism_of(case, values)
    coefficients, design = profile_coefficients(case, values, consistent)
    Ld = design.Ld if design else singular_path_length(mech, case.start, direction(case),
                                                       case.length)
    t_singular = design.Td if design else cubic_crossing_time(case.length, case.duration, Ld)
    actuators = list(mech.actuator_names)
    forces = np.column_stack([results[f"id.{a}"] for a in actuators])
    error = np.hypot(results["plant.x_P"] - results["trajectory.x_d[1]"],
                     results["plant.y_P"] - results["trajectory.x_d[2]"])
    summary = {"mechanism": case.mechanism, "actuators": actuators, "Ld": Ld,
               "t_singular": t_singular, "s_coeffs": coefficients,
               "aP_Td": design.aP if design else None,
               "max_abs_force": float(np.abs(forces).max()),
               "max_task_error": float(error.max()),
               "max_closure_residual": float(results["plant.closure_residual"].max()),
               "completed_until_s": float(results.time[-1])}
    row = int(round(t_singular / system.step))
    at_singular = row < len(results.time) and abs(results.time[row] - t_singular) < 1e-12
    summary["forces_at_Td"] = forces[row].tolist() if at_singular else None
    if not at_singular:
        end = float(results.time[-1])
        summary["null_reasons"] = {"forces_at_Td": (
            f"the rows end at t = {end:g} s, before t_singular = {t_singular:g} s"
            if end < t_singular else f"t_singular = {t_singular:g} s is no recorded time")}
    summary["paper"] = case.paper
    return summary


def plot_case(case: IderCase, system: System, results: Results, out: Path) -> List[Path]:
    from matplotlib.figure import Figure

    mech = make_mechanism(case.mechanism)
    t = results.time
    band = results["id.in_band"] > 0.5
    fig = Figure(figsize=(7, 8.5))
    axes = fig.subplots(3, 1, sharex=True)
    axes[0].plot(t, results["trajectory.s"], label="s(t) [m]")
    axes[0].plot(t, results["trajectory.s_dot"], label="ds/dt [m/s]")
    axes[0].legend(loc="best")
    axes[0].set_ylabel("path")
    for a, unit in zip(mech.actuator_names, mech.actuator_units):
        axes[1].plot(t, results[f"id.{a}"], label=f"{a} [{unit}]")
    axes[1].set_ylabel("actuator forces")
    axes[1].legend(loc="best")
    axes[2].plot(t, np.degrees(results["id.singularity_angle"]), label="singularity angle [deg]")
    axes[2].set_ylabel("angle [deg]")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        if band.any():
            ax.fill_between(t, 0, 1, where=band, color="orange", alpha=0.3,
                            transform=ax.get_xaxis_transform(), label=None)
    fig.suptitle(f"{system.name}: path, actuator forces, singularity (band shaded)")
    fig.tight_layout()
    forces_png = Path(out) / "forces.png"
    fig.savefig(forces_png, dpi=110)

    fig = Figure(figsize=(7, 8.5))
    axes = fig.subplots(3, 1, sharex=True)
    for name, unit in zip(mech.joint_names, mech.joint_units):
        axes[0].plot(t, results[f"plant.{name}"], label=f"{name} [{unit}]")
    axes[0].legend(loc="best", fontsize=8)
    axes[0].set_ylabel("joints")
    error = np.hypot(results["plant.x_P"] - results["trajectory.x_d[1]"],
                     results["plant.y_P"] - results["trajectory.x_d[2]"])
    axes[1].semilogy(t[1:], np.maximum(error[1:], 1e-16), label="|P - P_d| [m]")
    axes[1].set_ylabel("task error [m]")
    axes[2].semilogy(t, np.maximum(results["plant.closure_residual"], 1e-18))
    axes[2].set_ylabel("closure residual [m]")
    axes[2].set_xlabel("time [s]")
    fig.suptitle(f"{system.name}: joints and errors of the forward simulation")
    fig.tight_layout()
    joints_png = Path(out) / "joints.png"
    fig.savefig(joints_png, dpi=110)
    return [forces_png, joints_png]


def register_case(case: IderCase, name: str, mode: str, consistent: bool, text: str) -> None:
    register(Scenario(
        name, text,
        lambda **values: build_system(case, name, mode, consistent, **values),
        lambda system, results: summarize_case(case, consistent, system, results),
        lambda system, results, out: plot_case(case, system, results, out),
        design_parameters(case, consistent)))


register_case(TWO_RPR, "ider-2rpr", "robust", True,
              "2-RPR through its drive singularity: consistent trajectory (Td, vP), robust "
              "inverse dynamics, open-loop forward simulation")
register_case(TWO_RPR, "ider-2rpr-cubic", "plain", False,
              "2-RPR on the naive cubic: forces diverge at the singularity (t = 0.46 s); the "
              "run stops there and says so")
register_case(TWO_RPR, "ider-2rpr-plain", "plain", True,
              "2-RPR, consistent trajectory, plain inverse dynamics (eq. 8 everywhere)")
register_case(FIVE_BAR, "ider-fivebar", "robust", True,
              "five-bar (documented data) through its drive singularity: consistent "
              "trajectory, robust inverse dynamics, open loop")
register_case(FIVE_BAR, "ider-fivebar-cubic", "plain", False,
              "five-bar on the naive cubic: torques diverge at the singularity; the run stops "
              "there and says so")
