"""Linear analysis of the flexible link with python-control (``mcosim analyze flexlink``).

From :class:`components.flexible_link.FlexibleLink` (the same model the FMU steps):

* the natural frequencies with the hub free (the open-loop poles) and the clamped-mode
  frequencies of the assumed modes;
* poles and zeros of ``tau -> y_tip``, with the right-half-plane zeros (the
  non-minimum-phase tip of Ryu, Kwon & Hannaford's noncollocated problem);
* passivity of ``tau -> hub arc velocity v_a`` (collocated: passive) and of
  ``tau -> tip velocity v_e`` (noncollocated: not passive), by ``control.ispassive``
  (an LMI, cvxopt) and by the frequency-domain test ``Re G(j w) >= 0``;
* the closed-loop poles of the tip PD ``tau = -Kp y - Kd v_e`` (regulation), the
  stability verdict and the stable ``Kd`` range at the given ``Kp``;
* a cross-check of the FMU against the linear model: the FMU, driven through the
  orchestrator by torque steps and sines (``SineTrajectory`` through a ``TipPDController``
  with ``Kd = 0`` and unconnected measurements, i.e. ``tau = Kp x_d``), must give the tip
  position of the continuous model under the same held torques, integrated independently
  of the FMU's matrix exponential (fine-step RK4).

The rigid hub angle is unobservable from the velocity outputs; those transfer functions
are taken on the 7 remaining states (python-control's ``minreal`` needs slycot).
"""
from __future__ import annotations

from pathlib import Path
from typing import Dict, List

import control
import numpy as np

from components.flexible_link import FlexibleLink, FlexibleLinkParameters
from components.flexible_link.model import OUTPUT_NAMES

from ..build import package_fmus
from ..core.master import Master
from ..core.strict_json import strict_dumps
from ..core.system import System

PARAMETER_NAMES = ("EI", "rhoA", "L", "Me", "Je", "Ih", "zeta")
FREQUENCIES = np.logspace(-2, 4, 4000)  # rad/s, for the real-part test
CROSS_CHECK_TOLERANCE = 1e-10  # relative to the largest |y_tip| (RK4 reference: ~1e-12)


def link_of(values: Dict[str, float]) -> FlexibleLink:
    return FlexibleLink(FlexibleLinkParameters(**{n: float(values[n]) for n in PARAMETER_NAMES
                                                  if n in values}))


def transfer(link: FlexibleLink, output: str) -> control.StateSpace:
    """``tau -> output`` as a SISO state-space system (velocity outputs without theta)."""
    A, B, C, _ = link.state_space()
    row = OUTPUT_NAMES.index(output)
    keep = list(range(A.shape[0])) if output in ("theta", "y_tip") else list(range(1, A.shape[0]))
    return control.ss(A[np.ix_(keep, keep)], B.reshape(-1, 1)[keep], C[row:row + 1, keep], 0.0)


def _complex(values) -> List[List[float]]:
    return [[float(np.real(v)), float(np.imag(v))] for v in sorted(values, key=np.imag)]


def passivity(system: control.StateSpace) -> dict:
    response = control.frequency_response(system, FREQUENCIES).complex.ravel()
    worst = int(np.argmin(response.real))
    return {"ispassive": bool(control.ispassive(system)),
            "min_real_part": float(response.real[worst]),
            "at_rad_per_s": float(FREQUENCIES[worst])}


def closed_loop_poles(link: FlexibleLink, Kp: float, Kd: float) -> np.ndarray:
    """Poles of ``x_dot = (A - B (Kp C_y + Kd C_ve)) x`` (tip PD regulating to zero)."""
    A, B, C, _ = link.state_space()
    gain = Kp * C[OUTPUT_NAMES.index("y_tip")] + Kd * C[OUTPUT_NAMES.index("v_e")]
    return np.linalg.eigvals(A - np.outer(np.ravel(B), gain))


def stable_kd_ranges(link: FlexibleLink, Kp: float, kd_max: float = 20.0,
                     samples: int = 801) -> List[List[float]]:
    """Intervals of ``Kd`` in ``[0, kd_max]`` with every closed-loop pole in Re < 0
    (boundaries refined by bisection to 1e-6)."""
    def stable(kd):
        return np.max(closed_loop_poles(link, Kp, kd).real) < 0.0

    grid = np.linspace(0.0, kd_max, samples)
    flags = [stable(k) for k in grid]
    ranges, start = [], None

    def edge(a, b):
        fa = stable(a)
        for _ in range(60):
            mid = 0.5 * (a + b)
            if stable(mid) == fa:
                a = mid
            else:
                b = mid
        return 0.5 * (a + b)
    for i, flag in enumerate(flags):
        if flag and start is None:
            start = grid[0] if i == 0 else edge(grid[i - 1], grid[i])
        if not flag and start is not None:
            ranges.append([float(start), float(edge(grid[i - 1], grid[i]))])
            start = None
    if start is not None:
        ranges.append([float(start), float(kd_max)])
    return ranges


def zoh_reference(A, B, c, tau, step, substeps=20) -> np.ndarray:
    """``c x`` at every step of ``x_dot = A x + B tau_k`` (``tau_k`` held over step ``k``),
    by classical RK4 with ``substeps`` sub-steps: independent of the FMU's matrix
    exponential."""
    dt = step / substeps
    b = np.ravel(B)
    state, out = np.zeros(A.shape[0]), np.empty(len(tau))
    for k, torque in enumerate(tau):
        out[k] = c @ state
        u = b * torque
        for _ in range(substeps):
            k1 = A @ state + u
            k2 = A @ (state + 0.5 * dt * k1) + u
            k3 = A @ (state + 0.5 * dt * k2) + u
            k4 = A @ (state + dt * k3) + u
            state = state + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return out


def cross_check(values: Dict[str, float], step: float = 1e-3, stop: float = 2.0) -> List[dict]:
    """Drive the FlexibleLinkPlant FMU by torque steps and sines through the orchestrator
    and compare its tip position with the linear model's response to the same held
    torques, integrated independently (:func:`zoh_reference`)."""
    A, B, C, _ = link_of(values).state_space()
    c_tip = C[OUTPUT_NAMES.index("y_tip")]
    cases = [("step 0.05 N m", 0.0, 0.05), ("sine 0.02 N m, 1 Hz", 2 * np.pi, 0.0),
             ("sine 0.02 N m, 5 Hz", 10 * np.pi, 0.0)]
    report = []
    for label, omega, offset in cases:
        system = System("flexlink-cross-check", step=step, stop=stop, resolver=package_fmus)
        system.add("plant", "FlexibleLinkPlant", {k: values[k] for k in PARAMETER_NAMES
                                                  if k in values})
        system.add("source", "SineTrajectory", {"amplitude": 0.0 if omega == 0 else 0.02,
                                                "omega": omega, "offset": offset})
        system.add("torque", "TipPDController", {"Kp": 1.0, "Kd": 0.0})
        system.connect("source.x_d", "torque.x_d")
        system.connect("torque.tau", "plant.tau")
        results = Master(system.resolve(), record=["torque.tau", "plant.y"]).run()
        y = results["plant.y"]
        model = zoh_reference(A, B, c_tip, results["torque.tau"], step)
        difference = float(np.max(np.abs(model - y)) / max(np.max(np.abs(y)), 1e-300))
        report.append({"case": label, "max_relative_difference": difference,
                       "tolerance": CROSS_CHECK_TOLERANCE,
                       "agrees": difference <= CROSS_CHECK_TOLERANCE})
    return report


def analyze_flexlink(values: Dict[str, float], out, plots: bool = True) -> dict:
    """Write ``analysis.json`` (strict JSON: a non-finite number is ``null``, its reason in
    ``null_reasons``; and PNGs) for the flexible link with ``values`` (the ``flexlink``
    design parameters); returns the analysis."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    link = link_of(values)
    Kp, Kd = float(values.get("Kp", 30.0)), float(values.get("Kd", 8.0))
    tip = transfer(link, "y_tip")
    zeros = control.zeros(tip)
    closed = closed_loop_poles(link, Kp, Kd)
    analysis = {
        "parameters": {n: float(getattr(link.parameters, n)) for n in PARAMETER_NAMES},
        "natural_frequencies_hz": [float(f) for f in link.natural_frequencies_hz],
        "clamped_frequencies_hz": [float(f) for f in link.clamped_frequencies_hz],
        "open_loop_poles": _complex(control.poles(tip)),
        "tip_zeros": _complex(zeros),
        "rhp_zeros": _complex([z for z in zeros if np.real(z) > 1e-9]),
        "passivity": {"tau_to_hub_velocity": passivity(transfer(link, "v_a")),
                      "tau_to_tip_velocity": passivity(transfer(link, "v_e"))},
        "closed_loop": {"Kp": Kp, "Kd": Kd, "poles": _complex(closed),
                        "max_real_part": float(np.max(closed.real)),
                        "stable": bool(np.max(closed.real) < 0.0)},
        "stable_Kd_ranges": stable_kd_ranges(link, Kp),
        "fmu_cross_check": cross_check(values),
    }
    (out / "analysis.json").write_text(strict_dumps(analysis))
    if plots:
        analysis["plots"] = _plot(link, out)
    return analysis


def _plot(link: FlexibleLink, out: Path) -> List[str]:
    from matplotlib.figure import Figure

    systems = {"tau -> y_tip": transfer(link, "y_tip"), "tau -> v_a (hub)": transfer(link, "v_a"),
               "tau -> v_e (tip)": transfer(link, "v_e")}
    fig = Figure(figsize=(7, 6))
    (magnitude, phase) = fig.subplots(2, 1, sharex=True)
    w = np.logspace(-1, 3.5, 2000)
    for label, system in systems.items():
        response = control.frequency_response(system, w).complex.ravel()
        magnitude.loglog(w, np.abs(response), label=label)
        phase.semilogx(w, np.degrees(np.unwrap(np.angle(response))), label=label)
    magnitude.set_ylabel("|G|")
    phase.set_ylabel("phase [deg]")
    phase.set_xlabel("frequency [rad/s]")
    magnitude.legend(fontsize=8)
    fig.suptitle("Flexible link: collocated (hub) and noncollocated (tip) responses")
    fig.tight_layout()
    fig.savefig(out / "bode.png", dpi=110)

    fig = Figure(figsize=(6, 5))
    ax = fig.subplots()
    tip = systems["tau -> y_tip"]
    poles, zeros = control.poles(tip), control.zeros(tip)
    ax.plot(poles.real, poles.imag, "x", label="poles")
    ax.plot(np.real(zeros), np.imag(zeros), "o", mfc="none", label="zeros (tau -> y_tip)")
    ax.axvline(0.0, color="k", lw=0.6)
    ax.set_xlabel("Re [1/s]")
    ax.set_ylabel("Im [rad/s]")
    ax.legend()
    ax.set_title("Pole-zero map: the right-half-plane zeros make the tip non-minimum phase")
    fig.tight_layout()
    fig.savefig(out / "pole_zero.png", dpi=110)
    return ["bode.png", "pole_zero.png"]
