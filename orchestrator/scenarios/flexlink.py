"""Flexible-link scenarios: tip or hub PD, with or without the PO/PC two-port (Ryu, Kwon &
Hannaford, fig. 9).

``flexlink-nopc`` and ``flexlink-pc``: noncollocated tip PD through the two-port, without
and with the time-domain passivity controllers. Two swaps of one component show what the
two-port does: ``flexlink-direct`` removes it (the tip PD drives the plant and the
source's virtual feedback directly; with the PCs off the two-port is transparent, so
this runs exactly as ``flexlink-nopc``), and ``flexlink-hubpd`` replaces the tip PD by
the collocated ``HubPDController`` on the hub angle (passive: its observer stays
non-negative and the PCs have nothing to dissipate; wired here by hand, it is what a
user's :meth:`~orchestrator.core.system.System.replace` of ``flexlink-pc``'s PD with the hub
feedback must give, which the tests check).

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

from functools import partial
from pathlib import Path
from typing import List

import numpy as np

from components.hub_pd import HubPD
from components.sine_trajectory import SineTrajectory
from components.tip_pd import TipPD

from ..core.recorder import Results
from ..core.system import System
from .registry import DesignParameter, Scenario, register

LINK = (("EI", 11.85, "N.m2", "flexural rigidity"), ("rhoA", 0.2457, "kg/m", "mass per length"),
        ("L", 1.1938, "m", "link length"), ("Me", 0.5867, "kg", "tip mass"),
        ("Je", 0.2787, "kg.m2", "tip inertia as printed (0.0027 plausible)"),
        ("Ih", 0.016, "kg.m2", "hub inertia"), ("zeta", 0.01, "1", "modal damping ratio"))
COMMON = tuple(DesignParameter(n, v, u, d) for n, v, u, d in LINK) + (
    DesignParameter("amplitude", 0.1, "m", "desired tip motion x_d = A sin(omega t)"),
    DesignParameter("omega", 1.0, "rad/s", "angular frequency of x_d"),
    DesignParameter("max_tip", 10.0, "m", "the run stops when the tip leaves this range"))
TIP_GAINS = (DesignParameter("Kp", 30.0, "N", "tip PD proportional gain (N m per m)"),
             DesignParameter("Kd", 8.0, "N.s", "tip PD derivative gain (N m per m/s)"))
# The hub gains default to the tip gains times L: the same stiffness for a rigid link.
HUB_GAINS = (DesignParameter("Kp_hub", 30.0 * 1.1938, "N.m/rad", "hub PD proportional gain"),
             DesignParameter("Kd_hub", 8.0 * 1.1938, "N.m.s/rad", "hub PD derivative gain"))
# The PD's inputs and their sources: the reference, and the tip (noncollocated) or the
# hub (collocated) feedback from the plant.
REFERENCE = {"x_d": "source.x_d", "v_d": "source.v_d"}
FEEDBACK = {"tip": {"y": "plant.y", "v_e": "plant.v_e"},
            "hub": {"theta": "plant.theta", "theta_dot": "plant.theta_dot"}}


def build(name: str, pc: str, controller: str, **values) -> System:
    """The loop source -> PD -> [two-port] -> plant; ``pc`` is ``on``, ``off`` or ``none``
    (no two-port); ``controller`` is ``tip`` or ``hub``."""
    text = {"tip": "noncollocated tip PD", "hub": "collocated hub PD"}[controller]
    system = System(name, step=1e-3, stop=20.0, scenario=name, description=(
        f"Flexible link under {text}, " + ("no two-port" if pc == "none" else f"PO/PC {pc}")))
    x_d0 = SineTrajectory(values["amplitude"], values["omega"]).position(0.0)
    system.add("plant", "FlexibleLinkPlant",
               {**{n: values[n] for n, *_ in LINK}, "max_tip": values["max_tip"]})
    system.add("source", "SineTrajectory", {"amplitude": values["amplitude"],
                                            "omega": values["omega"]})
    if controller == "tip":
        pd = TipPD(values["Kp"], values["Kd"])
        system.add("pd", "TipPDController", {"Kp": pd.Kp, "Kd": pd.Kd})
    else:
        pd = HubPD(values["Kp_hub"], values["Kd_hub"], values["L"])
        system.add("pd", "HubPDController", {"Kp": pd.Kp, "Kd": pd.Kd, "L": pd.L})
    for port, source in {**REFERENCE, **FEEDBACK[controller]}.items():
        system.connect(source, f"pd.{port}")
    E0 = pd.initial_energy(x_d0, 0.0)  # the link starts at rest at 0
    if pc == "none":
        system.connect("pd.tau", "plant.tau")
        system.connect("pd.tau", "source.f_fb")
        return system
    system.add("twoport", "PassivityTwoPort", {"E0": E0, "pc": pc})
    system.bind_step("twoport.dT")
    for a, b in (("pd.tau", "twoport.f_left_in"), ("pd.tau", "twoport.f_right_in"),
                 ("source.v_d", "twoport.v_left"), ("plant.v_a", "twoport.v_right"),
                 ("twoport.f_right", "plant.tau"), ("twoport.f_left", "source.f_fb")):
        system.connect(a, b)
    system.bond("hub", effort=("twoport.f_right", "plant.tau"),
                flow=("plant.v_a", "twoport.v_right"), into="flow",
                description="hub torque into the link (energy in N m^2: L times joules)")
    return system


def summarize(system: System, results: Results) -> dict:
    t_end = float(results.time[-1])
    samples = max(len(results.time) - 1, 1)
    tip_error = np.abs(results["source.x_d"] - results["plant.y"])
    t = results.time
    figures = {
        "max_err_first_5s": float(tip_error[t <= 5.0 + 1e-12].max()),
        "max_err_last_5s": float(tip_error[t >= t_end - 5.0 - 1e-12].max()),
        "recorded_until_s": t_end,
    }
    if t_end < 5.0 - 1e-12:  # a run cut short: neither 5 s window was reached
        reason = f"the run ended at t = {t_end:g} s, before the 5 s window"
        figures.update(max_err_first_5s=None, max_err_last_5s=None, null_reasons={
            "max_err_first_5s": reason, "max_err_last_5s": reason})
    if "twoport" not in system.components:
        return {**figures, "max_abs_torque": float(np.abs(results["pd.tau"]).max())}
    return {
        **figures,
        "min_po": float(results["twoport.E_observed"].min()),
        "min_po_after_pc": float(results["twoport.E_after_pc"].min()),
        "final_po": float(results["twoport.E_observed"][-1]),
        "pc_left_energy": float(results["twoport.dissipated_left"][-1]),
        "pc_right_energy": float(results["twoport.dissipated_right"][-1]),
        "pc_active_fraction": {
            "left": float(np.count_nonzero(results["twoport.alpha_left"][1:] > 0) / samples),
            "right": float(np.count_nonzero(results["twoport.alpha_right"][1:] > 0) / samples)},
        "max_abs_torque": float(np.abs(results["twoport.f_right"]).max()),
    }


def plot(system: System, results: Results, out: Path) -> List[Path]:
    from matplotlib.figure import Figure

    t = results.time
    twoport = "twoport" in system.components
    fig = Figure(figsize=(7, 10 if twoport else 5))
    axes = fig.subplots(4 if twoport else 2, 1, sharex=True)
    axes[0].plot(t, results["source.x_d"], "--", label="desired x_d")
    axes[0].plot(t, results["plant.y"], label="tip y")
    axes[0].set_ylabel("tip [m]")
    axes[1].plot(t, results["pd.tau"], label="PD tau")
    axes[-1].set_xlabel("time [s]")
    if twoport:
        axes[1].plot(t, results["twoport.f_right"], label="applied (after right PC)")
        plot_two_port(axes[2:], t, results)
    axes[1].set_ylabel("torque [N m]")
    for ax in axes:
        ax.legend(loc="best", fontsize=8)
    fig.suptitle(f"{system.name}: tip, torque" + (", passivity observer, PCs (cf. figs. "
                                                   "10-11)" if twoport else ""))
    fig.tight_layout()
    path = Path(out) / "flexlink.png"
    fig.savefig(path, dpi=110)
    return [path]


def plot_two_port(axes, t, results: Results) -> None:
    """The observer and the PCs' dampings on two axes."""
    axes[0].plot(t, results["twoport.E_observed"], label="PO (network)")
    axes[0].plot(t, results["twoport.E_after_pc"], label="PO after PC")
    axes[0].set_ylabel("energy [N m^2]")
    axes[1].plot(t, results["twoport.alpha_left"], label="alpha1 (left)")
    axes[1].plot(t, results["twoport.alpha_right"], label="alpha2 (right)")
    axes[1].set_ylabel("PC [N s]")


VARIANTS = (
    ("flexlink-nopc", "off", "tip", "Flexible link, noncollocated tip PD (Kp 30, Kd 8) without "
     "PC: unstable, the PO drifts negative; the run stops when the tip diverges"),
    ("flexlink-pc", "on", "tip", "Flexible link, noncollocated tip PD with the PO/PC two-port "
     "(fig. 9): stable tracking, the PCs dissipate just the generated energy"),
    ("flexlink-direct", "none", "tip", "Flexible link, tip PD driving the plant directly (the "
     "two-port removed): runs exactly as flexlink-nopc"),
    ("flexlink-hubpd", "on", "hub", "Flexible link, the tip PD replaced by the collocated hub "
     "PD, PO/PC two-port kept: passive, the PO stays >= 0 and the PCs stay idle"),
)
for _name, _pc, _controller, _text in VARIANTS:
    register(Scenario(_name, _text, partial(build, _name, _pc, _controller), summarize, plot,
                      COMMON + (HUB_GAINS if _controller == "hub" else TIP_GAINS)))
