"""FMU ``PassivityTwoPort``: time-domain passivity observer and controllers of a two-port.

Ports map onto :class:`components.passivity.TwoPortPassivity` (Ryu, Kwon & Hannaford):
flows ``v_left``, ``v_right`` and the network's efforts ``f_left_in``, ``f_right_in`` in,
the efforts after the PCs out (impedance causality; with admittance causality a port's
flow is modified instead). One sample per communication step: the sample at ``t_n`` is
evaluated from the state after sample ``n-1`` and the inputs set last (at a get, or at the
step if no get came after the set) and committed by the step from ``t_n``. ``dT`` must equal the communication step (a system binds it to its
step with :meth:`orchestrator.core.system.System.bind_step`); a different step is an error at
the first ``fmi2DoStep``, the first moment an FMU learns its step. With ``pc = off`` only
the observer runs (the efforts pass unchanged).
"""

from components.passivity import CASE_NUMBERS, TwoPortPassivity
from fmus.block import writer
from fmus.slave import CosimSlave

INPUTS = ("v_left", "v_right", "f_left_in", "f_right_in")
OUTPUTS = ("f_left", "f_right", "E_observed", "E_after_pc", "alpha_left", "alpha_right",
           "dissipated_left", "dissipated_right", "case")
#: Stores the values of :data:`OUTPUTS` (in that order) in one assignment.
WRITE_OUTPUTS = writer(OUTPUTS)
CAUSALITIES = ("impedance", "admittance")


class PassivityTwoPort(CosimSlave):
    """PO/PC two-port (series PCs for impedance causality, parallel for admittance)."""

    description = ("Time-domain passivity observer and controllers of a two-port (Ryu, Kwon "
                   "& Hannaford): dissipates exactly the energy the two-port generates")
    commits_sample = True

    def declare_ports(self):
        self.parameter("dT", 1e-3, "s", "Sample time of the PO/PC (must equal the "
                       "communication step)", minimum=1e-9)
        self.parameter("E0", 0.0, "N.m2", "Initial energy E(0) of the two-port", minimum=0.0)
        self.choice_parameter("left_causality", "impedance", "Causality of the left port",
                              CAUSALITIES)
        self.choice_parameter("right_causality", "impedance", "Causality of the right port",
                              CAUSALITIES)
        self.choice_parameter("pc", "on", "Passivity controllers on, or observer only",
                              ("on", "off"))
        self.input("v_left", 0.0, "m/s", "Left port flow (e.g. the desired tip velocity v_d)")
        self.input("v_right", 0.0, "m/s", "Right port flow (e.g. the hub arc velocity v_a)")
        self.input("f_left_in", 0.0, "N.m", "Network effort at the left port (e.g. tau)")
        self.input("f_right_in", 0.0, "N.m", "Network effort at the right port (e.g. tau)")
        self.output("f_left", "N.m", "Effort to the left (virtual feedback to the source)",
                    depends_on=INPUTS)
        self.output("f_right", "N.m", "Effort to the right (applied to the plant)",
                    depends_on=INPUTS)
        self.output("E_observed", "N.m2", "Passivity observer of the network alone (no PC)",
                    depends_on=INPUTS)
        self.output("E_after_pc", "N.m2", "Passivity observer after the PCs",
                    depends_on=INPUTS)
        self.output("alpha_left", "N.s", "Left series PC resistance", depends_on=INPUTS)
        self.output("alpha_right", "N.s", "Right series PC resistance", depends_on=INPUTS)
        self.output("dissipated_left", "N.m2", "Energy dissipated by the left PC so far",
                    depends_on=INPUTS)
        self.output("dissipated_right", "N.m2", "Energy dissipated by the right PC so far",
                    depends_on=INPUTS)
        self.output("case", "1", "Case of the PC logic (1, 2, 3, 4.1, 4.2; 0 = carry)",
                    depends_on=INPUTS)
        self.before = self.after = None

    def build_component(self):
        self.before = TwoPortPassivity(self.v["dT"], self.v["E0"], self.v["left_causality"],
                                       self.v["right_causality"])
        self.after = None

    def compute_outputs(self):
        # The current sample from the state after the previous one (pure in that state).
        self.after = self.before.copy()
        inputs = self.finite_inputs(INPUTS)
        result = self.after.step(*inputs)
        if self.v["pc"] == "on":
            outputs = (result.f_left, result.f_right, result.energy_observed,
                       result.energy_after_pc, result.alpha_left, result.alpha_right,
                       result.dissipated_left, result.dissipated_right,
                       CASE_NUMBERS[result.case])
        else:  # the observer alone: the efforts pass unchanged, no PC acts
            outputs = (inputs[2], inputs[3], result.energy_observed, result.energy_observed,
                       0.0, 0.0, 0.0, 0.0, 1.0)
        WRITE_OUTPUTS(self.v, outputs)

    def advance(self, t, h):
        self.check_sample_time(h, what="PO/PC sample time")
        self.before = self.after  # the sample at t is final
