"""The tripod-contact study: the exact stick-slip CPG, impulses, the summary's convergence.

Costly (limit-cycle integrations, the whole summary twice): slow lane, as all of tests/studies.
Tolerances are stated at each assertion.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from generated.numpy import tripod_contact as tc
from studies import tripod_contact as st

W = 3.92 * 9.81  # M_tot g of Table 1: 38.4552 N


@pytest.fixture(scope="module")
def summary():
    """The study's cycles and rows at its event tolerance (2 strides, 4000 samples each)."""
    return st.run(st.TOL)


def test_exact_stick_slip_cycle():
    """Slip from (f_s, 1) until v = 1 again, where the mass sticks; one pass is the cycle.

    The capture is the event v = 1 (to 1e-12) at |q_c| < f_s; the slip arc stays below the
    belt speed (v < 1, sampled at 10^4 points); with the default friction the stick lasts
    more than half a period (0.5136: both groups stand for 1.36 % of the period after each
    landing), and P0 = s_stick + s_slip (1e-12).
    """
    p = st.params_for("stick_slip", 2.0)
    fs = p[tc.PARAM_NAMES.index("ss_fs")]
    c = st.stick_slip_cycle(p)
    s_slip = c.P0 - c.s_stick
    end = c.slip(s_slip)
    assert abs(end[1] - 1.0) < 1e-12 and abs(end[0] - c.q_c) < 1e-12
    assert abs(c.q_c) < fs and abs(c.s_stick - (fs - c.q_c)) < 1e-12
    v = c.slip(np.linspace(1e-3, s_slip - 1e-3, 10001))[1]
    assert v.max() < 1.0
    assert 0.5135 < c.s_stick / c.P0 < 0.5137
    assert c.w_hi == 1.0 and c.x_lo < c.q_c < fs < c.x_hi


@pytest.mark.parametrize("period", st.PERIODS)
def test_exact_stick_slip_stance_is_flat_and_momentum_balances(period):
    """y_C is h_0 throughout (exactly); impulses only at the landings, positive, symmetric.

    At least one group is in stick at every instant (stick duty > 1/2), so y_C = h_0 with no
    rounding at all. The releases carry no impulse (the CPG velocity is smooth there, < 1e-12
    N s); each transfer is a landing (a capture) with impulse > 0, A->B equal to B->A to
    1e-12 N s. (∫ R_total dt + Σ J)/T = W to 1e-10 relative.
    """
    c = st.cycle("stick_slip", st.params_for("stick_slip", period), windows=1)
    h0 = c.p[tc.PARAM_NAMES.index("h_0")]
    assert np.all(c.y_C == h0)
    kinds = [s.kind for s in c.switches]
    assert kinds == ["B->A", "release B", "A->B", "release A"]
    assert all(s.impulse == 0.0 for s in c.switches if not s.transfer)
    j = [s.impulse for s in c.transfers]
    assert min(j) > 0 and abs(j[0] - j[1]) < 1e-12
    bal, imp = st.momentum_balance(c)
    assert abs(bal - W) < 1e-10 * W and imp > 0


@pytest.mark.parametrize("osc", ["hopf", "van_der_pol", "rayleigh"])
def test_smooth_cpgs_impulse_is_the_y_C_kink(osc):
    """For a smooth CPG the momentum jump at a transfer is reaction_forces' J (1e-12 N s)."""
    c = st.cycle(osc, st.params_for(osc, 1.0), windows=1)
    assert len(c.transfers) == 2 and len(c.switches) == 2
    for s in c.transfers:
        J = tc.reaction_forces(c.gait.jet(np.array([s.t]))[0], c.p)[2][0, 0]
        assert abs(s.impulse - J) < 1e-12
    bal, _ = st.momentum_balance(c)
    assert abs(bal - W) < 1e-10 * W


def test_summary_has_the_columns_and_no_lift_off(summary):
    """Every row has the new columns; no regular reaction or impulse is negative (no lift-off).

    The ranking the equations document states holds: stick-slip has the smallest transfer
    impulse (below a third of every other CPG's) at both periods, Hopf the smallest overload,
    van der Pol the largest. Halving the period multiplies the regular part's departures from
    the static value by 4 and every impulse by 2 (to 1e-6: the CPG rates scale as 1/T, so the
    accelerations as 1/T², the momentum jumps as 1/T; the samples sit at the same phases).
    """
    _, rows = summary
    for r in rows.values():
        assert set(st.COLUMNS) <= set(r)
        assert r["lift_off"] is False and r["regular_min_N"] > 0
        assert r["net_transfer_impulse_Ns"] > 0 and r["stance_impulse_Ns"] == 0.0
    for period in st.PERIODS:
        j = {o: rows[(o, period)]["net_transfer_impulse_Ns"] for o in st.OSCILLATORS}
        assert all(3 * j["stick_slip"] < j[o] for o in st.OSCILLATORS if o != "stick_slip")
        over = {o: rows[(o, period)]["overload"] for o in st.OSCILLATORS}
        assert min(over, key=over.get) == "hopf" and max(over, key=over.get) == "van_der_pol"
    for o in st.OSCILLATORS:
        slow, fast = rows[(o, 2.0)], rows[(o, 1.0)]
        for k in ("regular_min_N", "regular_max_N"):
            ratio = (fast[k] - fast["static_N"]) / (slow[k] - slow["static_N"])
            assert abs(ratio - 4.0) < 1e-6, (o, k)
        ratio = fast["net_transfer_impulse_Ns"] / slow["net_transfer_impulse_Ns"]
        assert abs(ratio - 2.0) < 1e-6


def test_summary_is_the_same_at_two_event_tolerances(summary):
    """The summary, to its reported digits (6 significant), at event tolerances 1e-12 and 1e-10.

    The tolerance is the rtol of every integration that locates a switch (and the root
    finder's xtol / T for the transfers of the smooth CPGs).
    """
    _, rows = summary
    order = [(o, t) for t in st.PERIODS for o in st.OSCILLATORS]
    _, check = st.run(st.TOL_CHECK)
    assert st.formatted([rows[k] for k in order]) == st.formatted([check[k] for k in order])


def test_regularised_stick_slip_converges_to_the_exact_one():
    """As ss_eps halves (0.02, 0.01, 0.005), the regularised gait tends to the exact one.

    Observed (T = 2 s): the period, the position range and the regular total reaction away
    from the switches (outside ±0.02 T) converge at first order, errors about 7ε, 10ε and 10ε
    N (successive ratios 1.9-2.0; asserted 1.8-2.2, 1.8-2.2, > 1.8 and below 8ε, 11ε, 11ε
    N); the momentum change across ±0.01 T around a transfer (the smoothed impulse plus the
    regular part) more slowly, about ε^0.7 (2.7e-3, 1.7e-3, 1.1e-3 N s against an exact
    0.0716 N s; asserted ratios > 1.4 and < 1.5e-3 N s at ε = 0.005). The regularised stance
    minimum, the capture spike, does not converge (it falls as ε shrinks: -76, -181, -252 N),
    while the exact regular part stays above 18 N.
    """
    rows = [st.regularised_against_exact(e) for e in st.EPS]
    for a, b in itertools.pairwise(rows):
        assert 1.8 < a["d_P0"] / b["d_P0"] < 2.2
        assert 1.8 < a["d_x_range"] / b["d_x_range"] < 2.2
        assert a["d_regular_sup_N"] / b["d_regular_sup_N"] > 1.8
        assert a["d_window_momentum_Ns"] / b["d_window_momentum_Ns"] > 1.4
        assert b["regular_min_N"] < a["regular_min_N"] < 0
    for r in rows:
        e = r["eps"]
        assert abs(r["d_P0"]) < 8 * e and abs(r["d_x_range"]) < 11 * e
        assert r["d_regular_sup_N"] < 11 * e
    assert rows[-1]["d_window_momentum_Ns"] < 1.5e-3
    assert abs(rows[-1]["window_momentum_exact_Ns"] - 0.0716) < 1e-4
    assert rows[-1]["regular_max_N"] == pytest.approx(rows[-1]["regular_max_exact_N"], abs=0.01)


def test_short_stick_puts_the_capture_in_the_stance_and_flags_lift_off():
    """With ss_fs = 2.5 the stick lasts 0.44 of the period (< 1/2): the slips overlap.

    Then the transfer is a crossing h_A = h_B while both groups slip (impulse > 0), and the
    landing group's capture falls inside its stance: the body, rising with the foot, is
    stopped, a negative impulse (-0.46 N s at T = 2 s, asserted < -0.3), flagged as lift-off.
    The momentum still balances: (∫ R_total dt + Σ J)/T = W to 1e-10 relative.
    """
    p = st.params_for("stick_slip", 2.0, ss_fs=2.5)
    c = st.cycle("stick_slip", p, windows=1)
    assert 0.44 < c.gait.cycle.s_stick / c.gait.cycle.P0 < 0.45
    kinds = [s.kind for s in c.switches]
    assert kinds == ["capture A", "release A", "A->B", "capture B", "release B", "B->A"]
    captures = [s.impulse for s in c.switches if s.kind.startswith("capture")]
    assert max(captures) < -0.3 and min(s.impulse for s in c.transfers) > 0
    row = st.summary_row(c)
    assert row["lift_off"] is True and row["stance_impulse_Ns"] < -0.6
    bal, _ = st.momentum_balance(c)
    assert abs(bal - W) < 1e-10 * W
