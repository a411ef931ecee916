"""Tripod-contact model (seed 001): statics, exact accelerations, momentum balance, CPGs, backends.

Tolerances are stated at each assertion. "At rest" means T = 1e12 s: every CPG rate scales as
1/T, so joint velocities ~1e-12 and accelerations ~1e-24 of their T = 1 s values.
"""

from __future__ import annotations

import importlib
import itertools

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from generated.numpy import tripod_contact as tc

OSC = ("hopf", "van_der_pol", "rayleigh", "stick_slip")
W = 3.92 * 9.81  # M_tot g of Table 1: 38.4552 N
R_CENTRAL, R_LATERAL = 19.2276, 9.6138  # AUDIT.md, Table 1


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
    # AUDIT.md's posture check: φ2 ∈ 17-44°, φ3 ∈ 103-124° for the nominal reach and height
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
    mods = {b: backend(b) for b in ("numpy", "c", "casadi")}
    for fn, sig in tc.FUNCTIONS.items():
        args = [z[:2] if name == "x" else z if name == "z" else p for name, _ in sig["inputs"]]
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
