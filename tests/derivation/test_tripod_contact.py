"""Tripod contact (Grzelczyk et al.): statics, exact accelerations, momenta, CPGs, backends.

Tolerances are stated at each assertion. "At rest" means T = 1e12 s: every CPG rate scales as
1/T, so joint velocities ~1e-12 and accelerations ~1e-24 of their T = 1 s values.
"""

from __future__ import annotations

import importlib
import itertools

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from generated.numpy import tripod_contact as tc

OSC = ("hopf", "van_der_pol", "rayleigh", "stick_slip")
W = 3.92 * 9.81  # M_tot g of Table 1: 38.4552 N
R_CENTRAL, R_LATERAL = 19.2276, 9.6138  # Table 1


def backend(name):
    return importlib.import_module(f"generated.{name}.tripod_contact")


def p_for(osc, period=1.0, **kw):
    return tc.params(cpg=OSC.index(osc), T=period, **kw)


def integrate(osc, period, t_end, z0=(0.0, 1.0), rtol=1e-12, stiff_rtol=1e-10):
    """The CPG in physical time (generated rhs), dense output."""
    p = p_for(osc, period)
    rhs = getattr(tc, f"cpg_{osc}_rhs")
    jac = getattr(backend("casadi"), f"cpg_{osc}_rhs").jacobian()  # exact, for Radau
    stiff = osc == "stick_slip"
    extra = {"jac": lambda t, z: np.array(jac(z, p, 0)[0])} if stiff else {}
    return solve_ivp(
        lambda t, z: rhs(z, p),
        (0.0, t_end),
        np.asarray(z0, float),
        method="Radau" if stiff else "DOP853",
        **extra,
        rtol=stiff_rtol if stiff else rtol,
        atol=stiff_rtol * 1e-2 if stiff else 1e-13,
        dense_output=True,
    )


@pytest.fixture(scope="module")
def orbits():
    """Each CPG at T = 1 s, 8 periods from (0, 1): the last periods are on the limit cycle."""
    return {o: integrate(o, 1.0, 10.0) for o in OSC}


def states(sol, t, period=1.0):
    t = np.atleast_1d(t)
    return np.concatenate([sol.sol(t).T, sol.sol(t + period / 2).T], axis=-1)


# --- statics -----------------------------------------------------------------------------------
@pytest.mark.parametrize("osc", OSC)
def test_static_reaction_is_weight_share(osc):
    """At rest R_RA = 19.2276 N, R_LA = 9.6138 N on the standing tripod (1e-12 N)."""
    rng = np.random.default_rng(1)
    z = rng.uniform(-1, 1, (50, 4))
    R, R_total, _ = tc.reaction_forces(z, p_for(osc, 1e12))
    _, _, sA = tc.support_heights(z, p_for(osc, 1e12))
    a = sA[:, 0] == 1
    assert a.any() and (~a).any()
    np.testing.assert_allclose(R_total[:, 0], W, rtol=0, atol=1e-12)
    want_a = np.array([R_CENTRAL, R_LATERAL, 0, 0])
    want_b = np.array([0, 0, R_CENTRAL, R_LATERAL])
    np.testing.assert_allclose(R[a], np.broadcast_to(want_a, R[a].shape), rtol=0, atol=1e-12)
    np.testing.assert_allclose(R[~a], np.broadcast_to(want_b, R[~a].shape), rtol=0, atol=1e-12)


def test_heights_match_eq3_and_the_mapping():
    """h from the IK angles equals eq 3 (|.| of the printed argument) and h_0 - lift (1e-14 m)."""
    rng = np.random.default_rng(2)
    z = rng.uniform(-1, 1, (20, 4))
    p = tc.default_params()
    d = dict(zip(tc.PARAM_NAMES, p, strict=True))
    phi, _ = tc.leg_angles(z, p)
    h, y_C, _ = tc.support_heights(z, p)
    eq3 = np.abs(d["l_2"] * np.sin(phi[..., 1]) - d["l_3"] * np.sin(phi[..., 2] - phi[..., 1]))
    np.testing.assert_allclose(h, eq3, rtol=0, atol=1e-14)
    lift = d["H"] * (1 - z[:, [1, 3]]) / 2
    np.testing.assert_allclose(h, d["h_0"] - lift, rtol=0, atol=1e-14)
    np.testing.assert_allclose(y_C[:, 0], h.max(axis=1), rtol=0, atol=0)
    # the posture check: φ2 ∈ 17-44°, φ3 ∈ 103-124° for the nominal reach and height
    assert 15 < np.degrees(phi[..., 1]).min() and np.degrees(phi[..., 1]).max() < 46
    assert 100 < np.degrees(phi[..., 2]).min() and np.degrees(phi[..., 2]).max() < 126


# --- exact accelerations against finite differences --------------------------------------------
@pytest.mark.parametrize("osc", OSC)
def test_accelerations_against_central_differences(osc, orbits):
    """ẏ and ÿ of the 7 mass centres vs central differences of y(t) along the limit cycle.

    Central differences with steps δ = 3e-5 s and δ/2 (T = 1 s), Richardson-extrapolated
    (error O(δ⁴)). Tolerance: 1e-6 of max|ẏ| for ẏ and 1e-4 of max|ÿ| for ÿ (the stick-slip
    CPG's regularised capture makes ÿ spike over ~1 ms, which sets the step). Samples whose
    stencil does not share one support group are skipped (y_C has a kink there).
    """
    sol = orbits[osc]
    p = p_for(osc)
    t = np.linspace(8.0, 9.0, 401)
    y0, yd, ydd = tc.mass_centre_kinematics(states(sol, t), p)
    keep = np.ones(t.shape, bool)
    fd1, fd2 = [], []
    for d in (3e-5, 1.5e-5):
        ym = tc.mass_centre_kinematics(states(sol, t - d), p)[0]
        yp = tc.mass_centre_kinematics(states(sol, t + d), p)[0]
        flags = [tc.support_heights(states(sol, s), p)[2][:, 0] for s in (t - d, t, t + d)]
        keep &= (flags[0] == flags[1]) & (flags[1] == flags[2])
        fd1.append((yp - ym) / (2 * d))
        fd2.append((yp - 2 * y0 + ym) / d**2)
    rich1 = (4 * fd1[1] - fd1[0]) / 3
    rich2 = (4 * fd2[1] - fd2[0]) / 3
    assert keep.mean() > 0.9
    err1 = np.abs(rich1 - yd)[keep].max()
    err2 = np.abs(rich2 - ydd)[keep].max()
    assert err1 < 1e-6 * np.abs(yd).max()
    assert err2 < 1e-4 * np.abs(ydd[keep]).max()


# --- momentum balance over a stride --------------------------------------------------------------
def _transfers(sol, p, a, b, period):
    t = np.linspace(a, b, 2001)
    flags = tc.support_heights(states(sol, t, period), p)[2][:, 0]

    def dh(s):
        hh = tc.support_heights(states(sol, s, period), p)[0][0]
        return hh[0] - hh[1]

    return [brentq(dh, t[k], t[k + 1], xtol=1e-15) for k in np.nonzero(np.diff(flags))[0]]


@pytest.mark.parametrize("period", [2.0, 1.0])
@pytest.mark.parametrize("osc", OSC)
def test_mean_reaction_with_impulses_is_weight(osc, period):
    """(∫_stride R_total dt + Σ J) / T = W to 1e-8 relative.

    ∫ by composite 8-point Gauss-Legendre (2000 panels) on each interval between transfers
    (smooth there, with ~1 ms spikes at the stick-slip CPG's capture; no endpoint, where the
    support rule is a tie); the impulses J from
    `reaction_forces` at the transfer instants (found by brentq on h_A - h_B).
    """
    sol = integrate(osc, period, 8 * period)
    p = p_for(osc, period)
    a, b = 6 * period, 7 * period
    ts = _transfers(sol, p, a, b, period)
    assert len(ts) >= 2
    edges = [a, *ts, b]
    x, w = np.polynomial.legendre.leggauss(8)
    integral = 0.0
    for lo, hi in itertools.pairwise(edges):
        cuts = np.linspace(lo, hi, 2001)  # composite 8-point Gauss on 2000 panels
        half, mid = np.diff(cuts)[:, None] / 2, (cuts[1:] + cuts[:-1])[:, None] / 2
        s = (mid + half * x).ravel()
        r = tc.reaction_forces(states(sol, s, period), p)[1][:, 0].reshape(-1, len(x))
        integral += float(np.sum(half[:, 0] * (r @ w)))
    impulses = sum(tc.reaction_forces(states(sol, s, period), p)[2][0, 0] for s in ts)
    assert impulses > 0
    mean = (integral + impulses) / period
    assert abs(mean - W) < 1e-8 * W
    # without the impulses the regular part alone falls short of the weight
    assert integral / period < W - 1e-3


# --- the CPGs ------------------------------------------------------------------------------------
def _cycle_stats(sol, a, b):
    t = np.linspace(a, b, 20001)
    z = sol.sol(t)
    q = z[0]
    up = np.nonzero((q[:-1] < 0) & (q[1:] >= 0))[0]
    tc_ = t[up] - q[up] * (t[up + 1] - t[up]) / (q[up + 1] - q[up])
    return np.diff(tc_), z.min(axis=1), z.max(axis=1)


@pytest.mark.parametrize("osc", OSC)
def test_cpg_reaches_requested_limit_cycle(osc):
    """From inside and outside, each CPG settles on a cycle of period T = 1.5 s spanning [-1, 1]².

    Period to 1e-6 T, extremes to 1e-4 (the stored normalisation has 10 digits; the extremes
    are read off 20001 samples a window, an O(1e-7) error).
    """
    period = 1.5
    for z0 in ((0.05, 0.0), (1.6, -1.4)):
        sol = integrate(osc, period, 10 * period, z0, rtol=1e-10, stiff_rtol=1e-9)
        periods, lo, hi = _cycle_stats(sol, 7 * period, 10 * period)
        np.testing.assert_allclose(periods, period, rtol=1e-6)
        np.testing.assert_allclose(lo, -1.0, atol=1e-4)
        np.testing.assert_allclose(hi, 1.0, atol=1e-4)


# --- backends and errors -------------------------------------------------------------------------
@pytest.mark.parametrize("osc", OSC)
def test_backends_agree(osc):
    """numpy, C and CasADi agree on every function (rel 1e-12, abs 1e-12)."""
    rng = np.random.default_rng(3)
    z = rng.uniform(-1, 1, (4,))
    p = p_for(osc, 1.3)
    given = {
        "x": z[:2],
        "u": np.array([2.0, 0.4]),  # a point of the stick-slip slip arc (v < 1)
        "z": z,
        "z_dot": rng.uniform(-3, 3, (4,)),
        "z_ddot": rng.uniform(-30, 30, (4,)),
        "p": p,
    }
    mods = {b: backend(b) for b in ("numpy", "c", "casadi")}
    for fn, sig in tc.FUNCTIONS.items():
        args = [given[name] for name, _ in sig["inputs"]]
        want = getattr(mods["numpy"], fn)(*args)
        want = want if isinstance(want, tuple) else (want,)
        for b in ("c", "casadi"):
            got = getattr(mods[b], fn)(*args)
            got = got if isinstance(got, (tuple, list)) else (got,)
            for g, w_ in zip(got, want, strict=True):
                g = np.asarray(g, float).reshape(np.shape(w_))
                np.testing.assert_allclose(g, w_, rtol=1e-12, atol=1e-12, err_msg=f"{b}.{fn}")


@pytest.mark.parametrize("name", ["numpy", "c"])
@pytest.mark.parametrize(
    "bad",
    [{"M_B": -2.0}, {"m_3": -0.1}, {"h_0": 0.25}, {"D_0": 0.3}, {"cpg": 1.5}, {"T": -1.0}],
)
def test_bad_parameters_raise(name, bad):
    """Negative masses, unreachable foot targets, a non-integer selector: ValueError."""
    mod = backend(name)
    p = mod.params(**bad)
    z = np.array([0.2, 0.1, -0.2, -0.1])
    with pytest.raises(ValueError):
        mod.reaction_forces(z, p)


# --- the exact stick-slip CPG and reactions for given rates ---------------------------------------
def _smooth_rates(osc, z, p):
    """(ż, z̈) of both groups from the generated rhs and its CasADi Jacobian, z̈ = (∂f/∂z) ż."""
    rhs = getattr(tc, f"cpg_{osc}_rhs")
    jac = getattr(backend("casadi"), f"cpg_{osc}_rhs").jacobian()
    zd = np.concatenate([rhs(z[:2], p), rhs(z[2:], p)])
    zdd = np.concatenate(
        [np.array(jac(z[2 * k : 2 * k + 2], p, 0)[0]) @ zd[2 * k : 2 * k + 2] for k in (0, 1)]
    )
    return zd, zdd


@pytest.mark.parametrize("osc", OSC)
def test_reactions_given_rates_equal_reaction_forces(osc):
    """With the CPG's own rates, reaction_forces_given_rates is reaction_forces (1e-12 N).

    Its row for the group the support rule picks equals R and R_total; the difference of its
    two momenta (A standing minus B standing) at a state is M_tot (ḣ_A - ḣ_B), J's argument.
    """
    rng = np.random.default_rng(4)
    p = p_for(osc, 1.3)
    for z in rng.uniform(-1, 1, (20, 4)):
        zd, zdd = _smooth_rates(osc, z, p)
        P, Rt, R = tc.reaction_forces_given_rates(z, zd, zdd, p)
        R0, Rt0, J0 = tc.reaction_forces(z, p)
        row = 0 if tc.support_heights(z, p)[2][0] == 1 else 1
        np.testing.assert_allclose(R[row], R0, rtol=0, atol=1e-12)
        np.testing.assert_allclose(Rt[row], Rt0[0], rtol=0, atol=1e-12)
        assert abs(abs(P[0] - P[1]) - J0[0]) < 1e-13


def test_exact_slip_arc_is_the_limit_of_the_regularised_friction():
    """On the slip arc (v_r >= 0.01) the regularised rhs at ss_eps = 1e-6 is the exact one.

    tanh(v_r/ε) = 1 in floating point for v_r/ε >= 1e4, so the two agree to rounding (1e-12
    relative) after the normalisation's affine map; u'' equals the central difference of u'
    along the flow, (u'(u + δu') - u'(u - δu'))/(2δ), δ = 1e-6, to 1e-8.
    """
    p = tc.params(cpg=3, T=2.0, ss_eps=1e-6)
    d = dict(zip(tc.PARAM_NAMES, p, strict=True))
    rng = np.random.default_rng(5)
    u = np.stack([rng.uniform(-2, 4, 50), rng.uniform(-2.5, 0.99, 50)], axis=-1)
    mid = np.array([(d["ss_x_lo"] + d["ss_x_hi"]) / 2, (d["ss_w_lo"] + d["ss_w_hi"]) / 2])
    half = np.array([(d["ss_x_hi"] - d["ss_x_lo"]) / 2, (d["ss_w_hi"] - d["ss_w_lo"]) / 2])
    rate = d["ss_P0"] / d["T"]
    ud, udd = tc.cpg_stick_slip_exact_slip(u, p)
    reg = tc.cpg_stick_slip_rhs((u - mid) / half, p)
    np.testing.assert_allclose(reg, rate * ud / half, rtol=1e-12, atol=1e-12)
    step = 1e-6
    fd = (
        tc.cpg_stick_slip_exact_slip(u + step * ud, p)[0]
        - tc.cpg_stick_slip_exact_slip(u - step * ud, p)[0]
    ) / (2 * step)
    np.testing.assert_allclose(fd, udd, rtol=0, atol=1e-8 * np.abs(udd).max())


def test_exact_slip_starts_flat_at_static_friction():
    """At the release (q = f_s, v = 1) the slip arc has v' = 0 and v'' = -1 (1e-14).

    So the CPG's velocity, and with it the foot lift, leaves the stick phase without a kink:
    the release is not an impulse (only the capture, where v' jumps, is).
    """
    p = tc.default_params()
    fs = p[tc.PARAM_NAMES.index("ss_fs")]
    ud, udd = tc.cpg_stick_slip_exact_slip(np.array([fs, 1.0]), p)
    np.testing.assert_allclose(ud, [1.0, 0.0], rtol=0, atol=1e-14)
    np.testing.assert_allclose(udd, [0.0, -1.0], rtol=0, atol=1e-14)


# --- the equations document's slips: Table 1, φ1, the 2:1 split ---------------------------------
def test_phi1_does_not_enter_eq3():
    """h from the 3-D chain with the coxa yaw φ1 equals eq 3's form; ∂h/∂φ1 = 0 (exactly)."""
    from derive.models import tripod_contact as model

    f1, f2, f3 = sp.symbols("varphi_1 varphi_2 varphi_3", real=True)
    h3 = model.support_height_3d(f1, f2, f3)
    assert sp.simplify(sp.diff(h3, f1)) == 0
    assert sp.simplify(h3 - model.support_height(f2, f3)) == 0


def test_static_split_is_two_to_one_only_under_its_condition():
    """Static tripod: R_R2 = W w/(w + w_2); 2:1:1 exactly iff w_2 = w and x_m = -(x_f+x_r)/2."""
    from derive.models import tripod_contact as model

    s = model.tripod_static_split()
    W, w, w2, xf, xr, xm = s["symbols"]
    total = s["R_outer_front"] + s["R_outer_rear"] + s["R_middle"]
    assert sp.simplify(total - W) == 0
    sym = {w2: w, xm: -(xf + xr) / 2}
    assert sp.simplify(s["R_middle"].subs(sym) - W / 2) == 0
    assert sp.simplify(s["R_outer_front"].subs(sym) - W / 4) == 0
    assert sp.simplify(s["R_outer_rear"].subs(sym) - W / 4) == 0
    # a middle foot 10 % further out, or the feet off mid-stroke: the split is not 2:1:1
    num = {W: 38.4552, w: 0.1, xf: 0.12, xr: -0.12, xm: 0.0}
    assert abs(float(s["R_middle"].subs({**num, w2: 0.11})) - 38.4552 / 2) > 0.5
    off = {**num, w2: 0.1, xf: 0.135, xr: -0.105, xm: 0.015}
    assert abs(float(s["R_outer_front"].subs(off)) - float(s["R_outer_rear"].subs(off))) > 1.0


def test_equations_document_names_the_tripod_slips():
    """The generated document states Table 1's totals, that φ1 does not enter, the split."""
    from pathlib import Path

    text = (Path(__file__).parents[2] / "generated/equations/tripod_contact.md").read_text()
    for fact in ("3.92", "38.4552", "19.2276", "9.6138", "$\\varphi_1$ does not enter"):
        assert fact in text, fact
    assert "### Eq 1-2 (Table 1)" in text and "### Eq 1-2 (split)" in text
    assert "The 2:1 split is exact iff" in text


@pytest.mark.parametrize("name", ["numpy", "c"])
def test_new_functions_reject_bad_input(name):
    """The exact slip arc needs ss_vs > 0; the given-rates reactions a reachable foot, m > 0."""
    mod = backend(name)
    with pytest.raises(ValueError, match="ss_vs"):
        mod.cpg_stick_slip_exact_slip(np.array([1.0, 0.5]), mod.params(ss_vs=-0.5))
    z, zd = np.array([0.2, 0.1, -0.2, -0.1]), np.zeros(4)
    with pytest.raises(ValueError, match="unreachable"):
        mod.reaction_forces_given_rates(z, zd, zd, mod.params(h_0=0.25))
    with pytest.raises(ValueError, match="positive"):
        mod.reaction_forces_given_rates(z, zd, zd, mod.params(m_2=-0.05))
    with pytest.raises(ValueError, match="z_dot"):
        mod.reaction_forces_given_rates(z, np.array([0.0, np.nan, 0.0, 0.0]), zd, mod.params())
