"""Scenarios ``flexlink-nopc`` and ``flexlink-pc``: noncollocated tip PD of a flexible link,
without and with the time-domain passivity controller (Ryu, Kwon & Hannaford, fig. 9).

``SineTrajectory`` (``x_d = A sin(omega t)``) and the ``FlexibleLinkPlant`` feed the
``TipPDController``; its torque enters the ``PassivityTwoPort`` at both ports: the right
port applies it (after the right PC) to the plant, whose hub arc velocity ``v_a`` is the
right flow; the left port feeds it back (after the left PC) to the source as the virtual
force, the left flow being ``v_d``. The observer is then
``E_obsv(n) = dT sum (tau v_d - tau v_a) + E(0)``, ``E(0) = 0.5 Kp e(0)^2``. The PO/PC
sample time follows the communication step.

With ``Kp = 30``, ``Kd = 8`` (as printed) the loop without PC is unstable (growth about
9 1/s): the plant stops the run when the tip leaves ``max_tip`` and everything recorded
until then is kept.
"""
from __future__ import annotations

from pathlib import Path
from typing import List

import numpy as np

from components.sine_trajectory import SineTrajectory
from components.tip_pd import TipPD

from . import DesignParameter, Scenario, register
from ..recorder import Results
from ..system import System

LINK = (("EI", 11.85, "N.m2", "flexural rigidity"), ("rhoA", 0.2457, "kg/m", "mass per length"),
        ("L", 1.1938, "m", "link length"), ("Me", 0.5867, "kg", "tip mass"),
        ("Je", 0.2787, "kg.m2", "tip inertia as printed (0.0027 plausible)"),
        ("Ih", 0.016, "kg.m2", "hub inertia"), ("zeta", 0.01, "1", "modal damping ratio"))
DESIGN = tuple(DesignParameter(n, v, u, d) for n, v, u, d in LINK) + (
    DesignParameter("Kp", 30.0, "N", "tip PD proportional gain (N m per m)"),
    DesignParameter("Kd", 8.0, "N.s", "tip PD derivative gain (N m per m/s)"),
    DesignParameter("amplitude", 0.1, "m", "desired tip motion x_d = A sin(omega t)"),
    DesignParameter("omega", 1.0, "rad/s", "angular frequency of x_d"),
    DesignParameter("max_tip", 10.0, "m", "the run stops when the tip leaves this range"))


def build(pc: str, **values) -> System:
    name = f"flexlink-{'pc' if pc == 'on' else 'nopc'}"
    system = System(name, step=1e-3, stop=20.0, scenario=name,
                    description="Flexible link under noncollocated tip PD, PO/PC " + pc)
    x_d0 = SineTrajectory(values["amplitude"], values["omega"]).position(0.0)
    E0 = TipPD(values["Kp"], values["Kd"]).initial_energy(x_d0, 0.0)  # the tip starts at 0
    system.add("plant", "FlexibleLinkPlant",
               {**{n: values[n] for n, *_ in LINK}, "max_tip": values["max_tip"]})
    system.add("source", "SineTrajectory", {"amplitude": values["amplitude"],
                                            "omega": values["omega"]})
    system.add("pd", "TipPDController", {"Kp": values["Kp"], "Kd": values["Kd"]})
    system.add("twoport", "PassivityTwoPort", {"E0": E0, "pc": pc})
    system.bind_step("twoport.dT")
    for a, b in (("source.x_d", "pd.x_d"), ("source.v_d", "pd.v_d"), ("plant.y", "pd.y"),
                 ("plant.v_e", "pd.v_e"), ("pd.tau", "twoport.f_left_in"),
                 ("pd.tau", "twoport.f_right_in"), ("source.v_d", "twoport.v_left"),
                 ("plant.v_a", "twoport.v_right"), ("twoport.f_right", "plant.tau"),
                 ("twoport.f_left", "source.f_fb")):
        system.connect(a, b)
    return system


def window(results: Results, name: str, start: float, stop: float) -> np.ndarray:
    t = results.time
    return np.abs(results[name][(t >= start - 1e-12) & (t <= stop + 1e-12)])


def summarize(system: System, results: Results) -> dict:
    t_end = float(results.time[-1])
    samples = max(len(results.time) - 1, 1)
    return {
        "min_po": float(results["twoport.E_observed"].min()),
        "min_po_after_pc": float(results["twoport.E_after_pc"].min()),
        "final_po": float(results["twoport.E_observed"][-1]),
        "max_err_first_5s": float(window(results, "pd.error", 0.0, 5.0).max()),
        "max_err_last_5s": float(window(results, "pd.error", t_end - 5.0, t_end).max()),
        "pc_left_energy": float(results["twoport.dissipated_left"][-1]),
        "pc_right_energy": float(results["twoport.dissipated_right"][-1]),
        "pc_active_fraction": {
            "left": float(np.count_nonzero(results["twoport.alpha_left"][1:] > 0) / samples),
            "right": float(np.count_nonzero(results["twoport.alpha_right"][1:] > 0) / samples)},
        "max_abs_torque": float(np.abs(results["twoport.f_right"]).max()),
        "recorded_until_s": t_end,
    }


def plot(system: System, results: Results, out: Path) -> List[Path]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = results.time
    fig, axes = plt.subplots(4, 1, figsize=(7, 10), sharex=True)
    axes[0].plot(t, results["source.x_d"], "--", label="desired x_d")
    axes[0].plot(t, results["plant.y"], label="tip y")
    axes[0].set_ylabel("tip [m]")
    axes[1].plot(t, results["pd.tau"], label="PD tau")
    axes[1].plot(t, results["twoport.f_right"], label="applied (after right PC)")
    axes[1].set_ylabel("torque [N m]")
    axes[2].plot(t, results["twoport.E_observed"], label="PO (network)")
    axes[2].plot(t, results["twoport.E_after_pc"], label="PO after PC")
    axes[2].set_ylabel("energy [N m^2]")
    axes[3].plot(t, results["twoport.alpha_left"], label="alpha1 (left)")
    axes[3].plot(t, results["twoport.alpha_right"], label="alpha2 (right)")
    axes[3].set_ylabel("PC [N s]")
    axes[3].set_xlabel("time [s]")
    for ax in axes:
        ax.legend(loc="best", fontsize=8)
    fig.suptitle(f"{system.name}: tip, torque, passivity observer, PCs (cf. figs. 10-11)")
    fig.tight_layout()
    path = Path(out) / "flexlink.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [path]


register(Scenario("flexlink-nopc", "Flexible link, noncollocated tip PD (Kp 30, Kd 8) without "
                  "PC: unstable, the PO drifts negative; the run stops when the tip diverges",
                  lambda **v: build("off", **v), summarize, plot, DESIGN))
register(Scenario("flexlink-pc", "Flexible link, noncollocated tip PD with the PO/PC two-port "
                  "(fig. 9): stable tracking, the PCs dissipate just the generated energy",
                  lambda **v: build("on", **v), summarize, plot, DESIGN))
