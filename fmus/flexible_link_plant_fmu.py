"""FMU ``FlexibleLinkPlant``: single flexible link, assumed modes, hub torque in.

Ports map onto :class:`components.flexible_link.FlexibleLink` (Kwon & Book model as used
by Ryu, Kwon & Hannaford; Table 1 data by default): hub angle and 3 flexible modes (8
states), modal damping ``zeta``, exact zero-order-hold discretisation over each
communication step. Outputs the hub motion (also as the arc velocity ``v_a = L
theta_dot``, in the units of the tip velocity), the tip position ``y = L theta + w(L)``
and velocity ``v_e``. A state that grows beyond ``max_tip`` (an unstable loop) stops the
run with an error instead of overflowing.
"""

from components.flexible_link import FlexibleLink, FlexibleLinkParameters
from fmus.block import InvalidValue, all_finite, writer
from fmus.slave import CosimSlave

OUTPUTS = (("theta", "rad", "Hub angle"), ("theta_dot", "rad/s", "Hub angular velocity"),
           ("v_a", "m/s", "Hub arc velocity L theta_dot"),
           ("y", "m", "Tip position L theta + w(L)"), ("v_e", "m/s", "Tip velocity"))
OUTPUT_NAMES = tuple(name for name, _, _ in OUTPUTS)
#: Stores :data:`OUTPUT_NAMES` and the energy, in that order, in one assignment.
WRITE_OUTPUTS = writer(OUTPUT_NAMES + ("energy",))


class FlexibleLinkPlant(CosimSlave):
    """Flexible link on a hub, tip payload, hub torque input."""

    description = ("Single flexible link (Euler-Bernoulli, assumed modes, hub inertia, tip "
                   "mass and inertia): hub torque in, hub and tip motion out")

    def declare_ports(self):
        self.parameter("EI", 11.85, "N.m2", "Flexural rigidity EI", minimum=0.0)
        self.parameter("rhoA", 0.2457, "kg/m", "Mass per unit length rho A", minimum=0.0)
        self.parameter("L", 1.1938, "m", "Link length L", minimum=0.0)
        self.parameter("Me", 0.5867, "kg", "Tip mass Me", minimum=0.0)
        self.parameter("Je", 0.2787, "kg.m2", "Tip rotational inertia Je (as printed; "
                       "0.0027 is the plausible reading)", minimum=0.0)
        self.parameter("Ih", 0.016, "kg.m2", "Hub inertia Ih", minimum=0.0)
        self.parameter("zeta", 0.01, "1", "Modal damping ratio of the flexible modes",
                       minimum=0.0, maximum=0.999999)
        self.parameter("hub_damping", 0.0, "N.m.s", "Viscous hub friction", minimum=0.0)
        self.integer_parameter("modes", 3, "Number of assumed modes", 1, 6)
        self.parameter("max_tip", 100.0, "m", "Refuse tip positions beyond this (the loop "
                       "diverged)", minimum=0.0)
        self.input("tau", 0.0, "N.m", "Hub torque")
        for name, unit, text in OUTPUTS:
            self.output(name, unit, text)
        self.output("energy", "J", "Kinetic plus elastic energy of the link")
        self.link = None
        self.state = None

    def build_component(self):
        names = ("EI", "rhoA", "L", "Me", "Je", "Ih", "zeta", "hub_damping", "modes")
        self.link = FlexibleLink(FlexibleLinkParameters(**{n: self.v[n] for n in names}))
        self.state = self.link.initial_state()

    def advance(self, t, h):
        state = self.link.step(self.state, self.finite_input("tau"), h)
        tip = self.link.tip_position(state)
        if not (all_finite(state) and abs(tip) <= self.v["max_tip"]):
            raise InvalidValue(f"the link state diverged in the step from t = {t:.6g} s: tip "
                               f"position {tip:.4g} m beyond max_tip = {self.v['max_tip']:g} m "
                               f"(an unstable loop)")
        self.state = state

    def compute_outputs(self):
        self.finite_input("tau")
        link, state = self.link, self.state
        WRITE_OUTPUTS(self.v, (*link.outputs(state).tolist(), link.energy(state)))
