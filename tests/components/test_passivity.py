"""Tests of the passivity observer and the passivity controllers (Ryu, Kwon & Hannaford).

Tolerance of the energy identities: ``TOL * scale`` with ``TOL = 1e-12`` and ``scale``
the initial energy plus ``dT sum |port power|`` of the sequence (floating-point rounding
of running sums).  The energy after the PC is checked against 0 exactly: after a sample
on which a PC acts it is exactly 0.0, otherwise it passed the case-1 test ``E >= 0``.
"""

import math

import numpy as np
import pytest

from components.passivity import (
    CASE_NUMBERS,
    ParallelPassivityController,
    PassivityObserver,
    SeriesPassivityController,
    TwoPortPassivity,
    pc_gain,
)

TOL = 1e-12
SEEDS = range(40)


# --------------------------------------------------------------------------------------
# (a) the plain passivity observer on known signals

def test_observer_sums_port_powers_with_initial_energy():
    po = PassivityObserver(0.5, E0=2.0)
    assert po.energy == 2.0 and po.samples == 0
    assert po.update(1.0, -3.0) == pytest.approx(2.0 + 0.5 * (1.0 - 3.0))
    assert po.update_ports([2.0, 1.0], [1.5, -4.0]) == pytest.approx(1.0 + 0.5 * (3.0 - 4.0))
    assert po.samples == 2 and po.minimum == pytest.approx(0.5)
    assert po.generated == 0.0


def test_pure_damper_two_port_is_passive():
    """f1 = b1 v1, f2 = b2 v2 with b >= 0: E_obsv never drops below E0 and grows by
    exactly dT sum b v^2."""
    rng = np.random.default_rng(1)
    dT, E0, b1, b2 = 1e-3, 0.3, 2.0, 0.5
    po = PassivityObserver(dT, E0)
    expected = E0
    for v1, v2 in rng.normal(size=(2000, 2)):
        energy = po.update(b1 * v1 * v1, b2 * v2 * v2)
        expected += dT * (b1 * v1**2 + b2 * v2**2)
        assert energy >= E0
    assert po.energy == pytest.approx(expected, rel=1e-12)
    assert po.minimum == E0


def test_negative_resistor_generates_energy_at_known_rate():
    """f = -R v with v = V0 constant: E_obsv(n) = E0 - (n + 1) dT R V0^2."""
    dT, E0, R, V0 = 0.01, 0.2, 3.0, 0.5
    po = PassivityObserver(dT, E0)
    for n in range(100):
        energy = po.update_ports([-R * V0], [V0])
        assert energy == pytest.approx(E0 - (n + 1) * dT * R * V0**2, rel=1e-12)
    assert po.energy < 0.0 and po.generated == pytest.approx(-po.energy)


def test_lossless_connector_is_passive_with_zero_energy():
    """An ideal transmission (power in at the left = power out at the right)."""
    po = PassivityObserver(0.1)
    for f, v in [(1.0, 2.0), (-3.0, 0.5), (0.7, -1.1)]:
        assert po.update(f * v, -f * v) == 0.0


# --------------------------------------------------------------------------------------
# (b) the cases of the series PC, by hand (dT = 0.5 keeps all numbers exact)

DT = 0.5


def test_case_1_no_action():
    pc = SeriesPassivityController(DT, E0=1.0)
    r = pc.step(v2=1.0, v3=2.0, f2=1.0, f3=-0.5)     # E = 1 + 0.5 (1 - 1) = 1 >= 0
    assert r.case == "1" and r.alpha1 == 0.0 and r.alpha2 == 0.0
    assert (r.f1, r.f4) == (1.0, -0.5)
    assert r.energy_observed == r.energy_before_pc == r.energy_after_pc == 1.0
    assert r.dissipated_left == r.dissipated_right == 0.0
    assert not r.active_left and not r.active_right and r.case_number == 1.0


def test_case_2_left_port_generates():
    pc = SeriesPassivityController(DT)
    r = pc.step(v2=2.0, v3=1.0, f2=-3.0, f3=1.0)     # p2 = -3, p3 = 0.5: E = -2.5
    # paper units: W = f2 v2 + f3 v3 = -5, alpha1 = -W / v2^2 = 5/4
    assert r.case == "2" and r.alpha1 == 1.25 and r.alpha2 == 0.0
    assert r.f1 == -3.0 + 1.25 * 2.0 and r.f4 == 1.0
    assert r.energy_observed == r.energy_before_pc == -2.5
    assert r.energy_after_pc == 0.0
    assert (r.dissipated_left, r.dissipated_right) == (2.5, 0.0)
    # the compound two-port, seen at the outer ports, is lossless in this sample
    assert r.f1 * 2.0 + r.f4 * 1.0 == 0.0


def test_case_3_right_port_generates():
    pc = SeriesPassivityController(DT, E0=0.25)
    r = pc.step(v2=1.0, v3=-2.0, f2=0.5, f3=1.5)     # p2 = 0.25, p3 = -1.5: E = -1
    # alpha2 = -E / (dT v3^2) = 1 / 2
    assert r.case == "3" and r.alpha1 == 0.0 and r.alpha2 == 0.5
    assert r.f1 == 0.5 and r.f4 == 1.5 + 0.5 * -2.0
    assert r.energy_after_pc == 0.0 and (r.dissipated_left, r.dissipated_right) == (0.0, 1.0)


def test_case_4_1_right_generation_exceeds_stored_energy():
    pc = SeriesPassivityController(DT, E0=1.0)
    r = pc.step(v2=1.0, v3=2.0, f2=-1.0, f3=-2.0)    # p2 = -0.5, p3 = -2: E = -1.5
    # E_prev + p3 = -1 < 0: right PC takes 1 (alpha2 = 1 / (0.5 * 4)), left the rest 0.5
    # paper units: alpha2 = -(W(n-1) + f3 v3) / v3^2 = -(2 - 4) / 4, alpha1 = -f2 / v2
    assert r.case == "4.1" and r.alpha2 == 0.5 and r.alpha1 == 1.0
    assert r.f1 == 0.0 and r.f4 == -1.0
    assert (r.step_dissipated_left, r.step_dissipated_right) == (0.5, 1.0)
    assert r.energy_after_pc == 0.0 and r.case_number == 4.1


def test_case_4_2_reduced_conservatism_on_the_left():
    pc = SeriesPassivityController(DT, E0=1.5)
    r = pc.step(v2=1.0, v3=2.0, f2=-4.0, f3=-1.0)    # p2 = -2, p3 = -1: E = -1.5
    # E_prev + p3 = 0.5 >= 0: right PC idle, left dissipates E only: alpha1 = 1.5 / 0.5
    assert r.case == "4.2" and r.alpha1 == 3.0 and r.alpha2 == 0.0
    assert r.alpha1 < -(-4.0) / 1.0          # less than the 4.1 left formula -f2/v2 = 4
    assert r.f1 == -1.0 and r.f4 == -1.0
    assert r.energy_after_pc == 0.0 and r.dissipated_left == 1.5


def test_state_properties_and_reset():
    pc = SeriesPassivityController(DT, E0=1.0)
    pc.step(1.0, 2.0, -1.0, -2.0)
    assert (pc.energy_observed, pc.energy_after_pc) == (-1.5, 0.0)
    assert (pc.dissipated_left, pc.dissipated_right) == (0.5, 1.0)
    pc.reset()
    assert (pc.energy_observed, pc.energy_after_pc, pc.dissipated_left) == (1.0, 1.0, 0.0)


# --------------------------------------------------------------------------------------
# reference: the paper's recursion, literally, in its own units (W without dT)

def paper_reference(dT, E0, samples, after_dissipation=True):
    """alpha1, alpha2 per sample from eqs. (3)-(4) with
    W(n) = W(n-1) + f2 v2 + f3 v3 + alpha1(n-1) v2(n-1)^2 + alpha2(n-1) v3(n-1)^2.

    ``after_dissipation`` selects the W(n-1) used in case 4.1: the energy after the
    previous PC dissipation (correct) or the raw W(n-1) (double counting)."""
    W_prev, a1_prev, a2_prev, v2_prev, v3_prev = E0 / dT, 0.0, 0.0, 0.0, 0.0
    alphas = []
    for v2, v3, f2, f3 in samples:
        previous_dissipation = a1_prev * v2_prev**2 + a2_prev * v3_prev**2
        W = W_prev + f2 * v2 + f3 * v3 + previous_dissipation
        W_used = W_prev + previous_dissipation if after_dissipation else W_prev
        a1 = a2 = 0.0
        if W < 0.0:
            if f2 * v2 < 0.0 <= f3 * v3:
                a1 = -W / v2**2
            elif f3 * v3 < 0.0 <= f2 * v2:
                a2 = -W / v3**2
            elif f2 * v2 < 0.0 and f3 * v3 < 0.0:
                if W_used + f3 * v3 < 0.0:
                    a1, a2 = -f2 * v2 / v2**2, -(W_used + f3 * v3) / v3**2
                else:
                    a1 = -W / v2**2
        alphas.append((a1, a2))
        W_prev, a1_prev, a2_prev, v2_prev, v3_prev = W, a1, a2, v2, v3
    return np.array(alphas)


def random_samples(seed, n=1500, left=True, right=True, zero_fraction=0.0):
    """(v2, v3, f2, f3) of a two-port that is active on average: f = k v + noise with
    negative k.  ``left``/``right`` False makes that port strictly passive
    (a weak damper); ``zero_fraction`` of the flows are exactly zero."""
    rng = np.random.default_rng(seed)
    v = rng.normal(size=(n, 2))
    v[rng.random(size=(n, 2)) < zero_fraction] = 0.0
    k = rng.uniform(-1.0, -0.2, size=2)
    f = k * v + 0.5 * rng.normal(size=(n, 2))
    for column, active in enumerate((left, right)):
        if not active:                           # a weak damper: f v = c v^2 >= 0
            f[:, column] = rng.uniform(0.0, 0.1) * v[:, column]
    return np.column_stack([v, f]), float(rng.uniform(0.0, 0.2))


def run_series(dT, E0, samples):
    pc = SeriesPassivityController(dT, E0)
    return [pc.step(*row) for row in samples]


# --------------------------------------------------------------------------------------
# (c) key property on random sequences

@pytest.mark.parametrize("seed", SEEDS)
def test_random_sequences_energy_after_pc_nonnegative_and_no_over_dissipation(seed):
    dT = 1e-2
    samples, E0 = random_samples(seed, zero_fraction=0.05)
    results = run_series(dT, E0, samples)
    observed = np.array([r.energy_observed for r in results])
    after = np.array([r.energy_after_pc for r in results])
    dissipated = np.array([r.dissipated_left + r.dissipated_right for r in results])
    v2, v3, f2, f3 = samples.T
    scale = E0 + dT * np.sum(np.abs(f2 * v2) + np.abs(f3 * v3))

    assert observed.min() < -0.1 * scale                     # the plain PO goes negative
    assert np.all(after >= 0.0)                              # the PC keeps it >= 0
    assert np.allclose(observed, E0 + dT * np.cumsum(f2 * v2 + f3 * v3), rtol=0, atol=TOL * scale)
    # dissipation = the deficit the plain PO has accumulated so far (running minimum)
    deficit = np.maximum(0.0, -np.minimum.accumulate(observed))
    assert np.allclose(dissipated, deficit, rtol=0, atol=TOL * scale)
    assert np.allclose(after, observed + dissipated, rtol=0, atol=TOL * scale)
    # a PC that acts dissipates just the excess: nothing is left over
    assert all(r.energy_after_pc == 0.0 for r in results if r.active_left or r.active_right)
    # alphas >= 0; outputs f1 = f2 + alpha1 v2, f4 = f3 + alpha2 v3; outer-port energy
    alpha = np.array([(r.alpha1, r.alpha2) for r in results])
    assert np.all(alpha >= 0.0)
    f1 = np.array([r.f1 for r in results])
    f4 = np.array([r.f4 for r in results])
    assert np.allclose(f1, f2 + alpha[:, 0] * v2, rtol=1e-14, atol=0)
    assert np.allclose(f4, f3 + alpha[:, 1] * v3, rtol=1e-14, atol=0)
    outer = E0 + dT * np.cumsum(f1 * v2 + f4 * v3)
    assert np.allclose(outer, after, rtol=0, atol=1e-10 * scale)
    # the same alphas as the paper's recursion (W(n-1) after dissipation in case 4.1)
    reference = paper_reference(dT, E0, samples)
    assert np.allclose(alpha, reference, rtol=1e-9, atol=1e-12)
    # all the cases occur
    assert {"1", "2", "3", "4.1", "4.2"} <= {r.case for r in results}


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("port", ["left", "right"])
def test_single_port_generation_is_dissipated_by_that_port_exactly(seed, port):
    dT = 1e-2
    samples, E0 = random_samples(seed, left=port == "left", right=port == "right")
    results = run_series(dT, E0, samples)
    observed = np.array([r.energy_observed for r in results])
    deficit = np.maximum(0.0, -np.minimum.accumulate(observed))
    own = np.array([getattr(r, f"dissipated_{port}") for r in results])
    other = np.array([getattr(r, f"dissipated_{'right' if port == 'left' else 'left'}")
                      for r in results])
    scale = E0 + dT * np.sum(np.abs(samples[:, 0] * samples[:, 2]) +
                             np.abs(samples[:, 1] * samples[:, 3]))
    assert observed.min() < 0.0
    assert np.all(other == 0.0)
    assert np.allclose(own, deficit, rtol=0, atol=TOL * scale)
    assert {r.case for r in results} <= {"1", "2" if port == "left" else "3"}


# --------------------------------------------------------------------------------------
# (d) the double-counting pitfall of case 4.1

def test_case_4_1_uses_energy_after_previous_dissipation_by_hand():
    """Sample 0: left port generates 1 (case 2, alpha1 = 2, E after = 0).
    Sample 1: both ports generate 0.5.  With W(n-1) after dissipation (0):
    alpha2 = -(0 - 1)/1 = 1, total dissipation 2 = the plain PO's deficit.  With the raw
    W(n-1) = -2 (paper units) the right PC would take alpha2 = 3 and dissipate 1.5:
    the earlier dissipation counted twice (3 in all for a deficit of 2)."""
    pc = SeriesPassivityController(DT)
    r0 = pc.step(v2=1.0, v3=1.0, f2=-2.0, f3=0.0)
    assert (r0.case, r0.alpha1, r0.energy_after_pc) == ("2", 2.0, 0.0)
    r1 = pc.step(v2=1.0, v3=1.0, f2=-1.0, f3=-1.0)
    assert r1.case == "4.1"
    assert (r1.alpha1, r1.alpha2) == (1.0, 1.0)
    assert r1.energy_before_pc == -1.0 and r1.energy_after_pc == 0.0
    assert r1.energy_observed == -2.0
    assert r1.dissipated_left + r1.dissipated_right == 2.0 == -r1.energy_observed
    wrong = paper_reference(DT, 0.0, [(1.0, 1.0, -2.0, 0.0), (1.0, 1.0, -1.0, -1.0)],
                            after_dissipation=False)
    assert wrong[1, 1] == 3.0 != r1.alpha2


@pytest.mark.parametrize("seed", range(10))
def test_raw_previous_energy_would_over_dissipate(seed):
    """On random sequences the component agrees with the after-dissipation reading at
    every sample (cumulative dissipation = running deficit of the plain PO).  The raw
    reading dissipates more than the deficit at the time (the excess is banked as
    positive energy and spent later)."""
    dT = 1e-2
    samples, E0 = random_samples(seed)
    results = run_series(dT, E0, samples)
    ours = np.array([(r.alpha1, r.alpha2) for r in results])
    wrong = paper_reference(dT, E0, samples, after_dissipation=False)
    v2, v3 = samples[:, 0], samples[:, 1]
    observed = np.array([r.energy_observed for r in results])
    deficit = np.maximum(0.0, -np.minimum.accumulate(observed))
    ours_total = np.array([r.dissipated_left + r.dissipated_right for r in results])
    wrong_total = dT * np.cumsum(wrong[:, 0] * v2**2 + wrong[:, 1] * v3**2)
    assert not np.allclose(ours, wrong)
    assert np.max(np.abs(ours_total - deficit)) < 1e-10
    assert np.max(wrong_total - deficit) > 1e-3 * deficit[-1]   # many samples' worth


# --------------------------------------------------------------------------------------
# (e) zero flows

def test_zero_flows_give_no_nan():
    pc = SeriesPassivityController(DT, E0=0.0)
    for row in [(0.0, 0.0, 5.0, -3.0), (0.0, 0.0, 0.0, 0.0)]:
        r = pc.step(*row)
        assert r.case == "1" and (r.alpha1, r.alpha2) == (0.0, 0.0)
        assert (r.f1, r.f4) == (row[2], row[3])
        assert r.energy_after_pc == 0.0
    # zero flow on the left, generation on the right: only the right PC acts
    r = pc.step(0.0, 1.0, 7.0, -2.0)
    assert r.case == "3" and r.alpha1 == 0.0 and r.alpha2 == 2.0 and r.f1 == 7.0
    # generation on the left, zero flow on the right
    r = pc.step(2.0, 0.0, -1.0, 9.0)
    assert r.case == "2" and r.alpha2 == 0.0 and r.f4 == 9.0 and r.alpha1 == 0.5


def test_deficit_carried_over_when_no_pc_can_act():
    """v2^2 underflows (v2 = 1e-170) while f2 v2 = -1e130: the left PC cannot act and the
    right flow is zero, so the deficit is carried over and dissipated at the next sample
    with a usable flow (case "carry")."""
    pc = SeriesPassivityController(DT)
    r = pc.step(1e-170, 0.0, -1e300, 0.0)
    assert r.case == "2" and (r.alpha1, r.alpha2) == (0.0, 0.0)
    assert all(math.isfinite(x) for x in (r.f1, r.f4, r.energy_after_pc))
    assert r.energy_after_pc == pytest.approx(-0.5e130) and r.carried == -r.energy_after_pc
    assert not r.active_left and not r.active_right
    r = pc.step(0.0, 0.0, 1.0, 1.0)                  # still no flow: carried again
    assert r.case == "carry" and r.energy_after_pc == pytest.approx(-0.5e130)
    r = pc.step(1e60, 0.0, 0.0, 0.0)                 # a flow appears: the left PC acts
    assert r.case == "carry" and r.energy_after_pc == 0.0
    assert r.alpha1 == pytest.approx(0.5e130 / (DT * 1e120))
    assert r.dissipated_left == pytest.approx(0.5e130) and CASE_NUMBERS[r.case] == 0.0


def test_share_of_a_pc_that_cannot_act_moves_to_the_other_port():
    pc = SeriesPassivityController(DT)
    r = pc.step(1e-170, 1.0, -1e300, 0.0)            # left cannot act, right flow usable
    assert r.case == "2" and r.alpha1 == 0.0
    assert r.alpha2 == pytest.approx(0.5e130 / DT)
    assert r.energy_after_pc == pytest.approx(0.0, abs=1e115)


# --------------------------------------------------------------------------------------
# the facade: conventions, causalities, noncollocated use

def test_noncollocated_observer_is_tau_vd_minus_tau_va():
    rng = np.random.default_rng(7)
    dT, Kp, e0 = 1e-2, 30.0, 0.01
    E0 = 0.5 * Kp * e0**2
    two_port = TwoPortPassivity(dT, E0)              # impedance/impedance, "load"
    expected = E0
    for tau, v_d, v_a in rng.normal(size=(500, 3)):
        r = two_port.step(v_left=v_d, v_right=v_a, f_left_in=tau, f_right_in=tau)
        expected += dT * (tau * v_d - tau * v_a)
        assert r.energy_observed == pytest.approx(expected, rel=1e-12, abs=1e-14)
        assert r.power_left == tau * v_d and r.power_right == -tau * v_a
        # virtual force fed back and torque applied: f_left = tau + a1 v_d, f_right = tau - a2 v_a
        assert r.f_left == tau + r.alpha_left * v_d
        assert r.f_right == tau - r.alpha_right * v_a
        assert r.v_left == v_d and r.v_right == v_a
        assert r.energy_after_pc >= 0.0
    assert two_port.samples == 500
    assert two_port.active_samples_right > 0
    assert two_port.energy_after_pc == pytest.approx(
        two_port.energy_observed + two_port.dissipated_left + two_port.dissipated_right)


def test_right_pc_damps_the_plant_under_load_convention():
    """The controller pushes along the plant's motion (tau v_a > 0 is power out of the
    two-port).  With no stored energy the right PC removes exactly that power:
    alpha2 = tau / v_a and the applied torque is 0."""
    two_port = TwoPortPassivity(0.01)
    r = two_port.step(v_left=0.0, v_right=2.0, f_left_in=3.0, f_right_in=3.0)
    assert r.case == "3" and r.alpha_right == 1.5 and r.f_right == 0.0
    assert r.f_left == 3.0 and r.energy_after_pc == 0.0
    assert r.step_dissipated_right == pytest.approx(0.01 * 1.5 * 2.0**2)


def test_port_convention_equals_series_controller():
    samples, E0 = random_samples(3, n=300)
    series = SeriesPassivityController(0.01, E0)
    facade = TwoPortPassivity(0.01, E0, right_convention="port")
    for row in samples:
        a, b = series.step(*row), facade.step(*row)
        assert (a.f1, a.f4, a.alpha1, a.alpha2, a.case) == (
            b.f_left, b.f_right, b.alpha_left, b.alpha_right, b.case)


def test_admittance_port_uses_parallel_pc_by_hand():
    """Left impedance, right admittance ("port" convention): the right port takes the
    effort f3 = 2 and returns the flow v3 = -1.5 (p3 = 0.5 * -3 = -1.5, E0 = 0.5):
    case 3, beta = 1 / (0.5 * 4) = 0.5, flow out v3 + beta f3 = -0.5."""
    two_port = TwoPortPassivity(DT, 0.5, "impedance", "admittance", right_convention="port")
    r = two_port.step(v_left=1.0, v_right=-1.5, f_left_in=0.0, f_right_in=2.0)
    assert r.case == "3" and r.beta_right == 0.5 and r.alpha_right == 0.0
    assert r.v_right == -0.5 and r.f_right == 2.0
    assert r.f_left == 0.0 and r.v_left == 1.0 and r.energy_after_pc == 0.0


def test_admittance_port_under_load_convention_by_hand():
    """Power into the two-port = -f v: f = 2, v = 1 is 2 W out; beta = 2 / (... f^2):
    flow out = v - beta f = 0."""
    two_port = TwoPortPassivity(DT, 0.0, "admittance", "admittance")
    r = two_port.step(v_left=0.0, v_right=1.0, f_left_in=0.0, f_right_in=2.0)
    assert r.case == "3" and r.beta_right == 0.5 and r.v_right == 0.0
    assert r.beta_left == 0.0 and r.alpha_left == r.alpha_right == 0.0


@pytest.mark.parametrize("seed", range(10))
@pytest.mark.parametrize("causalities", [("admittance", "impedance"),
                                         ("impedance", "admittance"),
                                         ("admittance", "admittance")])
def test_mixed_causality_keeps_energy_after_pc_nonnegative(seed, causalities):
    dT = 1e-2
    samples, E0 = random_samples(seed, zero_fraction=0.05)
    two_port = TwoPortPassivity(dT, E0, *causalities, right_convention="port")
    observed, after, dissipated = [], [], []
    outer = E0
    for v2, v3, f2, f3 in samples:
        r = two_port.step(v2, v3, f2, f3)
        observed.append(r.energy_observed)
        after.append(r.energy_after_pc)
        dissipated.append(r.dissipated_left + r.dissipated_right)
        outer += dT * (r.f_left * r.v_left + r.f_right * r.v_right)
        for side, causality in zip(("left", "right"), causalities):
            kept = "f" if causality == "admittance" else "v"
            assert getattr(r, f"{kept}_{side}") == {"v": {"left": v2, "right": v3},
                                                    "f": {"left": f2, "right": f3}}[kept][side]
    scale = E0 + dT * np.sum(np.abs(samples[:, 0] * samples[:, 2]) +
                             np.abs(samples[:, 1] * samples[:, 3]))
    assert min(observed) < 0.0 and min(after) >= 0.0
    deficit = np.maximum(0.0, -np.minimum.accumulate(observed))
    assert np.allclose(dissipated, deficit, rtol=0, atol=TOL * scale)
    assert outer == pytest.approx(after[-1], abs=1e-10 * scale)


# --------------------------------------------------------------------------------------
# one-port parallel PC

def test_parallel_pc_cancels_a_negative_conductance():
    """v_model = -g f generates g f^2; with E0 = 0 the PC sets beta = g, flow out 0."""
    pc = ParallelPassivityController(0.01)
    for f in (1.0, -2.0, 0.5):
        r = pc.step(f, -0.8 * f)
        assert r.beta == pytest.approx(0.8) and r.v == pytest.approx(0.0, abs=1e-15)
        assert r.energy_after_pc == 0.0 and r.active
    assert pc.dissipated == pytest.approx(-pc.energy_observed)


def test_parallel_pc_uses_stored_energy_first_and_handles_zero_effort():
    pc = ParallelPassivityController(DT, E0=1.0)
    r = pc.step(2.0, -0.5)                            # E = 1 - 0.5 = 0.5: no action
    assert r.beta == 0.0 and r.v == -0.5 and r.energy_after_pc == 0.5
    r = pc.step(1.0, -3.0)                            # E = 0.5 - 1.5 = -1: beta = 2
    assert r.beta == 2.0 and r.v == -1.0 and r.energy_after_pc == 0.0
    r = pc.step(0.0, 5.0)                             # zero effort: no power, no NaN
    assert r.beta == 0.0 and r.v == 5.0 and r.energy_after_pc == 0.0 and not r.active
    assert r.carried == 0.0


@pytest.mark.parametrize("seed", range(10))
def test_parallel_pc_random(seed):
    rng = np.random.default_rng(seed)
    dT = 1e-2
    pc = ParallelPassivityController(dT, 0.1)
    f = rng.normal(size=1000)
    v = rng.uniform(-1.0, -0.2) * f + 0.3 * rng.normal(size=1000)
    results = [pc.step(*row) for row in zip(f, v)]
    observed = np.array([r.energy_observed for r in results])
    assert observed.min() < 0.0
    assert all(r.energy_after_pc >= 0.0 for r in results)
    deficit = np.maximum(0.0, -np.minimum.accumulate(observed))
    assert np.allclose([r.dissipated for r in results], deficit, rtol=0, atol=1e-12 * 100)


# --------------------------------------------------------------------------------------
# (f) closed loop: an active controller (negative damper) drives a mass through the
# two-port

def simulate_mass(with_pc, Kp=10.0, Kd=-0.5, m=1.0, x0=0.1, dT=1e-3, T=20.0, A=0.0):
    """Mass m under tau = Kp (x_d - x) + Kd (v_d - v), Kd < 0 (active), x_d = A sin t.

    The two-port's left port is the reference (flow v_d), its right port the mass
    (flow v); the applied force is tau, or the PC's f_right with the PC.  Exact
    integration of the mass with the force held over the step."""
    two_port = TwoPortPassivity(dT, E0=0.5 * Kp * x0**2)
    x, v = x0, 0.0
    energy, bound, hold_gap, lowest_after = [], [], 0.0, np.inf
    for n in range(int(round(T / dT))):
        t = n * dT
        x_d, v_d = A * math.sin(t), A * math.cos(t)
        tau = Kp * (x_d - x) + Kd * (v_d - v)
        r = two_port.step(v_d, v, tau, tau)
        force = r.f_right if with_pc else tau
        hold_gap += 0.5 * dT**2 * force**2 / m    # exact work minus the sampled f v dT
        x, v = x + dT * v + 0.5 * dT**2 * force / m, v + dT * force / m
        lowest_after = min(lowest_after, r.energy_after_pc)
        energy.append(0.5 * m * v**2 + 0.5 * Kp * (x_d - x)**2)
        bound.append(two_port.E0 + hold_gap - 0.5 * m * v**2)
    return np.array(energy), np.array(bound), two_port, lowest_after


def test_active_loop_diverges_without_pc_and_is_bounded_with_pc():
    E0 = 0.5 * 10.0 * 0.1**2
    energy, _, two_port, _ = simulate_mass(with_pc=False)
    assert energy[-1] > 1e4 * E0                      # negative damping: unstable
    assert two_port.energy_observed < -100 * E0       # the plain PO drifts negative
    energy, bound, two_port, lowest_after = simulate_mass(with_pc=True)
    assert energy.max() < 2.0 * E0
    assert lowest_after >= 0.0
    # E_after >= 0 means the kinetic energy never exceeds E0 plus the sampling gap of
    # the PO (tau(n) v(n) dT instead of the exact work over the hold interval)
    assert bound.min() >= -1e-12
    assert 0.0 < two_port.active_samples_right < two_port.samples
    assert two_port.active_samples_left == 0          # v_d = 0: no power at the left


def test_active_loop_tracking_sine_is_bounded_with_pc():
    energy_nopc, _, _, _ = simulate_mass(with_pc=False, A=0.1)
    energy_pc, _, two_port, lowest_after = simulate_mass(with_pc=True, A=0.1)
    assert energy_nopc[-1] > 1e3 * energy_pc.max()
    assert energy_pc.max() < 0.5 and lowest_after >= 0.0


# --------------------------------------------------------------------------------------
# validation

@pytest.mark.parametrize("cls", [PassivityObserver, SeriesPassivityController,
                                 ParallelPassivityController, TwoPortPassivity])
@pytest.mark.parametrize("dT", [0.0, -1e-3, math.nan, math.inf, "x"])
def test_bad_period_is_refused(cls, dT):
    with pytest.raises(ValueError, match="dT"):
        cls(dT)


@pytest.mark.parametrize("cls", [PassivityObserver, SeriesPassivityController,
                                 ParallelPassivityController, TwoPortPassivity])
@pytest.mark.parametrize("E0", [-1e-9, math.nan, math.inf, None])
def test_bad_initial_energy_is_refused(cls, E0):
    with pytest.raises(ValueError, match="E0"):
        cls(1e-3, E0)


@pytest.mark.parametrize("position, name", [(0, "v_left"), (1, "v_right"),
                                            (2, "f_left_in"), (3, "f_right_in")])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_facade_inputs_are_named(position, name, bad):
    two_port = TwoPortPassivity(1e-3)
    values = [1.0, 1.0, 1.0, 1.0]
    values[position] = bad
    with pytest.raises(ValueError, match=name):
        two_port.step(*values)
    assert two_port.samples == 0                      # a refused sample changes nothing


@pytest.mark.parametrize("position, name", [(0, "v2"), (1, "v3"), (2, "f2"), (3, "f3")])
def test_non_finite_series_inputs_are_named(position, name):
    values = [1.0, 1.0, 1.0, 1.0]
    values[position] = math.nan
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        SeriesPassivityController(1e-3).step(*values)


def test_non_finite_parallel_and_observer_inputs_are_named():
    with pytest.raises(ValueError, match=r"\bf\b"):
        ParallelPassivityController(1e-3).step(math.nan, 1.0)
    with pytest.raises(ValueError, match="v_model"):
        ParallelPassivityController(1e-3).step(1.0, math.inf)
    with pytest.raises(ValueError, match=r"power\[1\]"):
        PassivityObserver(1e-3).update(1.0, math.nan)
    with pytest.raises(ValueError, match=r"flow\[0\]"):
        PassivityObserver(1e-3).update_ports([1.0], [math.nan])
    with pytest.raises(ValueError, match="2 efforts but 1 flows"):
        PassivityObserver(1e-3).update_ports([1.0, 2.0], [1.0])


@pytest.mark.parametrize("kwargs, name", [({"left_causality": "series"}, "left_causality"),
                                          ({"right_causality": None}, "right_causality"),
                                          ({"right_convention": "out"}, "right_convention")])
def test_bad_choices_are_refused(kwargs, name):
    with pytest.raises(ValueError, match=name):
        TwoPortPassivity(1e-3, **kwargs)


def test_pc_gain_dissipates_the_deficit_in_one_sample_or_carries_it():
    """The PC law shared by the two-port's PCs and the coupling PC of the energy audit:
    ``alpha dT v^2`` is the deficit; no deficit, zero flow or an overflowing gain: 0."""
    dT, v = 1e-3, 0.2
    alpha = pc_gain(0.05, dT, v * v)
    assert alpha == pytest.approx(0.05 / (dT * v * v), rel=1e-15)
    assert alpha * dT * v * v == pytest.approx(0.05, rel=1e-15)
    assert pc_gain(0.0, dT, v * v) == 0.0 and pc_gain(-1.0, dT, v * v) == 0.0
    assert pc_gain(0.05, dT, 0.0) == 0.0 and pc_gain(1e300, dT, 1e-300) == 0.0
