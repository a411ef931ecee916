"""Vertical ground reactions of the CPG-driven tripod gait: the paper's Figs. 2-4 and a summary.

The paper: D. Grzelczyk, B. Stańczyk, J. Awrejcewicz, *Estimation of the Contact Forces Between
the Hexapod Legs and the Ground During Walking in the Tripod Gait* (c. 2016).

``python -m studies.tripod_contact`` drives groups A and B (B half a period later) with each CPG
on its limit cycle and evaluates the generated ``reaction_forces_given_rates`` (exact
accelerations, chain rule through the CPG's rates) for T = 2 s and 1 s (30 and 60 mm/s with the
stride read as the body advance per period). Hopf, van der Pol and Rayleigh are smooth ODEs
(generated ``cpg_<name>_rhs``, integrated to the limit cycle). The stick-slip CPG is the
non-smooth system the regularised ``cpg_stick_slip_rhs`` tends to as ``ss_eps -> 0``: stick
(the mass rides the belt, closed form) until the spring force reaches static friction, then slip
(generated ``cpg_stick_slip_exact_slip``) until the mass is caught by the belt again, the
switches located as ``solve_ivp`` events. Every switch (support transfer, capture, release) is
an event; its ground impulse is the jump of the robot's vertical momentum across it, from the
one-sided CPG rates. Writes under ``out/``: ``tripod_contact_fig2.png``, ``..._fig3.png``,
``..._fig4.png``, ``..._summary.csv``, ``..._summary.md`` and ``..._stick_slip_eps.md`` (the
regularised CPG against the exact one).
"""

from __future__ import annotations

import csv
import itertools
import time
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from generated.c import tripod_contact as tc_c  # one-state calls (ODE rhs): the C fast lane
from generated.casadi import tripod_contact as tc_casadi
from generated.numpy import tripod_contact as tc

OSCILLATORS = ("hopf", "van_der_pol", "rayleigh", "stick_slip")
LABELS = {
    "hopf": "Hopf",
    "van_der_pol": "van der Pol",
    "rayleigh": "Rayleigh",
    "stick_slip": "stick-slip",
}
PERIODS = (2.0, 1.0)
OUT = Path("out")
COLUMNS = (
    "oscillator",
    "period_s",
    "static_N",
    "mean_N",
    "regular_min_N",
    "regular_max_N",
    "overload",
    "net_transfer_impulse_Ns",
    "stance_impulse_Ns",
    "lift_off",
)
# transient, in periods, before the cycle is sampled (from z0 = (0, 1), near every cycle)
TRANSIENT = 8
SAMPLES = 4000  # per period
# event tolerance: rtol of the integrations that locate the switches (atol = rtol/100), and
# the root-finding tolerance of the transfers (xtol = tol * T)
TOL = 1e-12
TOL_CHECK = 1e-10  # the second tolerance: the summary must not change to the reported digits
# below this a momentum jump is rounding (~1e-19 N s at a stick-slip release, where the CPG's
# velocity is smooth), not an impulse
IMPULSE_ZERO = 1e-12
_I = {n: k for k, n in enumerate(tc.PARAM_NAMES)}


def params_for(osc: str, period: float, **overrides: float) -> np.ndarray:
    """Default parameters with the oscillator and the stride period chosen."""
    return tc.params(cpg=OSCILLATORS.index(osc), T=period, **overrides)


def integrate(osc: str, p: np.ndarray, periods: float, z0=(0.0, 1.0), rtol=1e-10):
    """Integrate ``cpg_<osc>_rhs`` in physical time from ``z0`` over ``periods`` periods.

    Returns the scipy solution (dense output). The regularised stick-slip CPG is stiff: Radau
    with the CasADi Jacobian; the others: DOP853.
    """
    period = p[_I["T"]]
    rhs = getattr(tc_c, f"cpg_{osc}_rhs")
    stiff = osc == "stick_slip"
    jac = getattr(tc_casadi, f"cpg_{osc}_rhs").jacobian()  # exact Jacobian for Radau
    extra = {"jac": lambda t, z: np.array(jac(z, p, 0)[0])} if stiff else {}
    return solve_ivp(
        lambda t, z: rhs(z, p),
        (0.0, periods * period),
        np.asarray(z0, dtype=float),
        method="Radau" if stiff else "DOP853",
        **extra,
        rtol=rtol,
        atol=rtol * 1e-2,
        dense_output=True,
    )


@cache
def _rates_fn(osc: str) -> ca.Function:
    """(ż, z̈) of the smooth CPG ``osc``: its generated rhs and the rhs' derivative along itself."""
    f = getattr(tc_casadi, f"cpg_{osc}_rhs")
    x, p = ca.SX.sym("x", 2), ca.SX.sym("p", len(tc.PARAM_NAMES))
    xd = f(x, p)
    return ca.Function(f"{osc}_rates", [x, p], [xd, ca.jtimes(xd, x, xd)])


# --- the gaits: a CPG trajectory of both groups, with its switches ------------------------------
class SmoothGait:
    """Groups A and B on the limit cycle of a smooth CPG (B = A half a period later).

    Window time ``t = 0`` is ``TRANSIENT`` periods after ``z0 = (0, 1)``.
    """

    def __init__(self, osc: str, p: np.ndarray, windows: int = 1, tol: float = TOL):
        self.osc, self.p, self.tol = osc, p, tol
        self.period = float(p[_I["T"]])
        self.sol = integrate(osc, p, TRANSIENT + windows + 1, rtol=tol)
        self.t0 = TRANSIENT * self.period

    def _z(self, t: np.ndarray) -> np.ndarray:
        za = self.sol.sol(self.t0 + t).T
        zb = self.sol.sol(self.t0 + t + self.period / 2).T
        return np.concatenate([za, zb], axis=-1)

    def jet(self, t, left: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(z, ż, z̈) of both groups at window times ``t`` (smooth: both sides agree)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        z = self._z(t)
        n = len(t)
        f = _rates_fn(self.osc).map(n)
        pp = np.tile(self.p, (n, 1)).T
        out = [f(z[:, 2 * k : 2 * k + 2].T, pp) for k in range(2)]
        zd = np.concatenate([np.array(o[0]).T for o in out], axis=-1)
        zdd = np.concatenate([np.array(o[1]).T for o in out], axis=-1)
        return z, zd, zdd

    def rule_A(self, t: float) -> bool:
        """The paper's rule (eq 1-2): A stands iff h_A >= h_B."""
        h = tc.support_heights(self._z(np.array([t])), self.p)[0][0]
        return bool(h[0] >= h[1])

    def candidate_switches(self, t_end: float, grid: np.ndarray) -> list[tuple[float, str]]:
        """Support transfers: roots of h_A - h_B between grid samples (brentq, xtol tol·T)."""
        dh = np.subtract(*tc.support_heights(self._z(grid), self.p)[0].T)
        out = []
        for k in np.nonzero(np.sign(dh[:-1]) != np.sign(dh[1:]))[0]:

            def f(s):
                h = tc.support_heights(self._z(np.array([s])), self.p)[0][0]
                return h[0] - h[1]

            ts = brentq(f, grid[k], grid[k + 1], xtol=self.tol * self.period)
            out.append((ts, "crossing"))
        return out


@dataclass(frozen=True)
class StickSlipCycle:
    """The exact stick-slip limit cycle in dimensionless time s (m = k = belt speed = 1).

    ``s = 0``: capture (the belt catches the mass at ``q_c``, ``v = 1``); stick for
    ``s_stick = f_s - q_c`` (``q = q_c + s``, ``v = 1``, closed form) until the spring force
    reaches static friction, ``q = f_s``; then the slip arc (``slip``: dense output in
    ``s - s_stick``) until ``v = 1`` again at ``s = P0``. The cycle is reached in one pass:
    every slip starts at the same point ``(f_s, 1)``.
    """

    q_c: float
    s_stick: float
    P0: float
    x_lo: float
    x_hi: float
    w_lo: float
    w_hi: float
    slip: object = field(repr=False)


def stick_slip_cycle(p: np.ndarray, tol: float = TOL) -> StickSlipCycle:
    """Integrate the slip arc from ``(f_s, 1)`` with events; assemble the exact cycle.

    Events (``solve_ivp``, rtol ``tol``): the capture ``v = 1`` (upward, terminal), the
    position extremes ``v = 0`` and the velocity minimum ``v' = 0``. The mass sticks at the
    capture iff ``|q_c| < f_s`` (the friction needed, ``q_c``, within static friction).
    """
    fs = float(p[_I["ss_fs"]])

    def rhs(s, u):
        return tc_c.cpg_stick_slip_exact_slip(u, p)[0]

    def capture(s, u):
        return u[1] - 1.0

    capture.terminal, capture.direction = True, 1.0

    def v_zero(s, u):
        return u[1]

    def v_min(s, u):
        return rhs(s, u)[1]

    v_min.direction = 1.0  # v' from - to +: a minimum of v
    sol = solve_ivp(
        rhs,
        (0.0, 100.0),
        np.array([fs, 1.0]),
        method="DOP853",
        rtol=tol,
        atol=tol * 1e-2,
        events=(capture, v_zero, v_min),
        dense_output=True,
    )
    if sol.status != 1 or not len(sol.t_events[0]):
        raise ValueError("p: the stick-slip slip arc never returns to the belt speed (v = 1)")
    s_slip = float(sol.t_events[0][0])
    q_c = float(sol.y_events[0][0][0])
    if not abs(q_c) < fs:
        raise ValueError(f"p: stick-slip capture at q = {q_c:.6g} needs |q| < ss_fs = {fs:g}")
    qs = [fs, q_c, *sol.y_events[1][:, 0]]
    return StickSlipCycle(
        q_c=q_c,
        s_stick=fs - q_c,
        P0=fs - q_c + s_slip,
        x_lo=float(min(qs)),
        x_hi=float(max(qs)),
        w_lo=float(min(1.0, *sol.y_events[2][:, 1])),
        w_hi=1.0,
        slip=sol.sol,
    )


class StickSlipGait:
    """Groups A and B driven by the exact stick-slip cycle; window time 0 at A's capture.

    The normalisation (limit cycle onto [-1, 1]², period T) is the generated model's, with the
    exact cycle's extremes and period measured here: ``z = ((q - x_mid)/x_half, (v -
    v_mid)/v_half)``, ``ż = (P0/T)(q', v')/half``, ``z̈ = (P0/T)²(q'', v'')/half``. In stick
    ``ŵ = 1`` exactly (``h = h_0``: the stance is flat).
    """

    def __init__(self, p: np.ndarray, windows: int = 1, tol: float = TOL):
        self.p, self.tol = p, tol
        self.period = float(p[_I["T"]])
        self.cycle = c = stick_slip_cycle(p, tol)
        self.rate = c.P0 / self.period
        self.mid = np.array([(c.x_lo + c.x_hi) / 2, (c.w_lo + c.w_hi) / 2])
        self.half = np.array([(c.x_hi - c.x_lo) / 2, (c.w_hi - c.w_lo) / 2])
        self.offsets = (0.0, c.P0 / 2)  # phases of groups A and B at t = 0

    def phase(self, t, group: int, left: bool = False) -> np.ndarray:
        """Cycle time s in [0, P0) (right-continuous) or (0, P0] (``left``) of a group."""
        s = np.mod(self.rate * np.atleast_1d(t).astype(float) + self.offsets[group], self.cycle.P0)
        if left:
            s = np.where(s == 0.0, self.cycle.P0, s)
        return s

    def raw_jet(self, s: np.ndarray, left: bool = False) -> tuple[np.ndarray, ...]:
        """(u, u', u'') at cycle times s; stick on [0, s_stick) (right) or (0, s_stick] (left)."""
        c = self.cycle
        s = np.atleast_1d(s)
        stick = s <= c.s_stick if left else s < c.s_stick
        u = np.empty((len(s), 2))
        ud = np.zeros((len(s), 2))
        udd = np.zeros((len(s), 2))
        u[stick] = np.stack([c.q_c + s[stick], np.ones(stick.sum())], axis=-1)
        ud[stick, 0] = 1.0
        slip = ~stick
        if slip.any():
            u[slip] = c.slip(s[slip] - c.s_stick).T
            u[slip, 1] = np.minimum(u[slip, 1], 1.0)  # the dense output's last bit at capture
            ud[slip], udd[slip] = tc.cpg_stick_slip_exact_slip(u[slip], self.p)
        return u, ud, udd, stick

    def jet(self, t, left: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(z, ż, z̈) of both groups at window times ``t``, one-sided at switches."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        parts = []
        for g in (0, 1):
            u, ud, udd, stick = self.raw_jet(self.phase(t, g, left), left)
            z = (u - self.mid) / self.half
            z[stick, 1] = 1.0  # exactly: h = h_0 in stick
            parts.append((z, self.rate * ud / self.half, self.rate**2 * udd / self.half))
        a, b = parts
        return tuple(np.concatenate([a[k], b[k]], axis=-1) for k in range(3))

    def rule_A(self, t: float) -> bool:
        """The paper's rule h_A >= h_B; a tie (both groups in stick, h = h_0) goes to the group
        that landed last, so that the two groups are treated alike."""
        s = [float(self.phase(t, g)[0]) for g in (0, 1)]
        stick = [si < self.cycle.s_stick for si in s]
        if stick[0] and stick[1]:
            return s[0] < s[1]
        if stick[0] != stick[1]:
            return stick[0]
        h = tc.support_heights(self.jet(np.array([t]))[0], self.p)[0][0]
        return bool(h[0] >= h[1])

    def candidate_switches(self, t_end: float, grid: np.ndarray) -> list[tuple[float, str]]:
        """Captures and releases of both groups (closed form in s), and h_A = h_B crossings
        while both slip (brentq on the grid's sign changes, xtol tol·T)."""
        c, out = self.cycle, []
        for g, name in ((0, "A"), (1, "B")):
            for s_evt, kind in ((0.0, "capture"), (c.s_stick, "release")):
                t = (s_evt - self.offsets[g]) / self.rate
                t = np.mod(t, self.period)
                while t < t_end - 1e-12 * self.period:
                    out.append((float(t), f"{kind} {name}"))
                    t += self.period
        both_slip = np.all([self.phase(grid, g) >= c.s_stick for g in (0, 1)], axis=0)
        z = self.jet(grid)[0]
        dh = np.subtract(*tc.support_heights(z, self.p)[0].T)
        for k in np.nonzero((np.sign(dh[:-1]) != np.sign(dh[1:])) & both_slip[:-1])[0]:

            def f(s):
                h = tc.support_heights(self.jet(np.array([s]))[0], self.p)[0][0]
                return h[0] - h[1]

            out.append((brentq(f, grid[k], grid[k + 1], xtol=self.tol * self.period), "crossing"))
        return out


def make_gait(osc: str, p: np.ndarray, windows: int = 1, tol: float = TOL, exact: bool = True):
    """The exact gait of ``osc``: smooth CPGs integrated, stick-slip non-smooth.

    ``exact=False`` gives the regularised stick-slip CPG (``cpg_stick_slip_rhs``, ``ss_eps``)
    instead, kept only as a check that tends to the exact one.
    """
    if osc == "stick_slip" and exact:
        return StickSlipGait(p, windows, tol)
    return SmoothGait(osc, p, windows, tol)


# --- one sampled stride and its switches ---------------------------------------------------------
@dataclass(frozen=True)
class Switch:
    """One event of the gait: time, what happens, the ground impulse P_y(t+) - P_y(t-)."""

    t: float
    kind: str  # "A->B" / "B->A" for a support transfer, else the CPG switch (e.g. "release A")
    impulse: float  # N s
    R_left: np.ndarray  # the regular [R_RA, R_LA, R_LB, R_RB] just before
    R_right: np.ndarray  # and just after

    @property
    def transfer(self) -> bool:
        return "->" in self.kind


@dataclass
class Cycle:
    """Strides of the gait, sampled, with every switch located."""

    osc: str
    period: float
    p: np.ndarray
    gait: object
    t: np.ndarray  # window time
    z: np.ndarray  # (n, 4) states [z_A, z_B]
    R: np.ndarray  # (n, 4) regular [R_RA, R_LA, R_LB, R_RB]
    R_total: np.ndarray
    P_y: np.ndarray  # vertical momentum
    support_A: np.ndarray
    y_C: np.ndarray
    foot: np.ndarray  # (n, 2, 2) [[X_A, h_A], [X_B, h_B]]
    switches: list[Switch]
    edges: np.ndarray  # switch times bounding the constant-support intervals
    stands_A: np.ndarray  # support on each interval

    @property
    def transfers(self) -> list[Switch]:
        return [s for s in self.switches if s.transfer]


def _support(c_edges: np.ndarray, stands: np.ndarray, t: np.ndarray, left: bool) -> np.ndarray:
    """A stands at ``t``: the interval's support, right- (or ``left``-) continuous."""
    k = np.searchsorted(c_edges, t, side="left" if left else "right") - 1
    return stands[np.clip(k, 0, len(stands) - 1)]


def evaluate(gait, p, t, support_A, left: bool = False):
    """(z, R (n, 4), R_total, P_y) at ``t`` with the given support, from the one-sided jets."""
    z, zd, zdd = gait.jet(t, left)
    P, Rt, R = tc.reaction_forces_given_rates(z, zd, zdd, p)
    row = np.where(support_A, 0, 1)
    n = np.arange(len(row))
    return z, R[n, row], Rt[n, row], P[n, row]


def cycle(
    osc: str,
    p: np.ndarray,
    samples: int = SAMPLES,
    windows: int = 1,
    tol: float = TOL,
    exact: bool = True,
) -> Cycle:
    """Sample ``windows`` strides, locate every switch, its support change and its impulse.

    Switches in [0, windows·T); the support on each interval between them by the gait's rule
    at the interval's middle. A switch where the support changes is a transfer.
    """
    gait = make_gait(osc, p, windows, tol, exact)
    period = gait.period
    t_end = windows * period
    t = np.linspace(0.0, t_end, windows * samples + 1)
    cand = sorted(gait.candidate_switches(t_end, t))
    merged: list[tuple[float, list[str]]] = []
    for ts, kind in cand:  # a capture at a transfer instant is one event
        if merged and abs(ts - merged[-1][0]) <= 1e-12 * period:
            merged[-1][1].append(kind)
        else:
            merged.append((ts, [kind]))
    times = [m[0] for m in merged]
    edges = np.array([-np.inf, *times, np.inf])
    if times:  # the support between switches; outside them by periodicity
        ext = [times[-1] - t_end, *times, times[0] + t_end]
        mids = [(lo + hi) / 2 for lo, hi in itertools.pairwise(ext)]
    else:
        mids = [0.0]
    stands = np.array([gait.rule_A(m) for m in mids])
    sA = _support(edges, stands, t, left=False)
    z, R, Rt, P = evaluate(gait, p, t, sA)
    switches = []
    for k, (ts, kinds) in enumerate(merged):
        before, after = stands[k], stands[k + 1]
        _, Rl, _, Pl = evaluate(gait, p, np.array([ts]), np.array([before]), left=True)
        _, Rr, _, Pr = evaluate(gait, p, np.array([ts]), np.array([after]), left=False)
        kind = ("A->B" if before else "B->A") if before != after else ", ".join(kinds)
        jump = float(Pr[0] - Pl[0])
        jump = 0.0 if abs(jump) < IMPULSE_ZERO else jump  # a smooth switch: rounding only
        switches.append(Switch(ts, kind, jump, Rl[0], Rr[0]))
    h, _, _ = tc.support_heights(z, p)
    y_C = np.where(sA, h[:, 0], h[:, 1])
    _, foot = tc.leg_angles(z, p)
    return Cycle(
        osc, period, p, gait, t, z, R, Rt, P, sA.astype(int), y_C, foot, switches, edges, stands
    )


def weight(p: np.ndarray) -> float:
    """W = M_tot g."""
    d = dict(zip(tc.PARAM_NAMES, p, strict=True))
    return (d["M_B"] + 6 * (d["m_1"] + d["m_2"] + d["m_3"])) * d["g"]


def time_average(c: Cycle, values: np.ndarray, mask: np.ndarray | None = None) -> float:
    """Trapezoidal time average of ``values`` over the window (or over ``mask``'s samples)."""
    if mask is None:
        return float(np.trapezoid(values, c.t) / (c.t[-1] - c.t[0]))
    w = mask.astype(float)
    return float(np.trapezoid(values * w, c.t) / np.trapezoid(w, c.t))


def stance_values(c: Cycle, column: int = 0) -> np.ndarray:
    """Regular R[:, column] while its group stands: samples and the one-sided switch limits."""
    group_a = column < 2
    on = (c.support_A == 1) == group_a
    vals = [c.R[on, column]]
    for s in c.switches:
        k = np.searchsorted(c.edges, s.t, side="left") - 1  # the interval before the switch
        if c.stands_A[k] == group_a:
            vals.append([s.R_left[column]])
        if c.stands_A[k + 1] == group_a:
            vals.append([s.R_right[column]])
    return np.concatenate(vals)


def summary_row(c: Cycle) -> dict:
    """The issue's row: R_RA while group A stands, regular part; impulses; lift-off.

    ``regular_min_N``/``regular_max_N``: extremes of the regular part (impulses excluded), at
    the samples and the one-sided limits at every switch; ``overload`` = regular max / static;
    ``net_transfer_impulse_Ns``: the ground impulse at a support transfer (mean over the
    transfers; A->B and B->A are equal by symmetry), the momentum jump across it, with any CPG
    switch at the same instant counted in; ``stance_impulse_Ns``: impulses of CPG switches
    inside a stance, per stride; ``lift_off``: a negative regular reaction or a negative
    impulse (unilateral contact would fail).
    """
    at_rest = c.p.copy()
    at_rest[_I["T"]] = 1e12  # CPG rates ~ 1/T: joints at rest
    static = float(tc.reaction_forces(c.z[0], at_rest)[1][0]) / 2  # central leg: half the tripod
    on = c.support_A == 1
    r = stance_values(c, 0)
    transfers = [s.impulse for s in c.transfers]
    others = [s.impulse for s in c.switches if not s.transfer]
    strides = (c.t[-1] - c.t[0]) / c.period
    impulses = transfers + others
    return {
        "oscillator": c.osc,
        "period_s": c.period,
        "static_N": static,
        "mean_N": time_average(c, c.R[:, 0], on),
        "regular_min_N": float(r.min()),
        "regular_max_N": float(r.max()),
        "overload": float(r.max() / static),
        "net_transfer_impulse_Ns": float(np.mean(transfers)) if transfers else 0.0,
        "stance_impulse_Ns": float(np.sum(others) / strides),
        "lift_off": bool(r.min() < 0 or (impulses and min(impulses) < 0)),
    }


def momentum_balance(c: Cycle) -> tuple[float, float]:
    """((∫ R_total dt + Σ J) / T, Σ J / T) over the first stride.

    Composite 8-point Gauss-Legendre (2000 panels) on each interval between switches, where
    the regular part is smooth; the mean must equal the weight W.
    """
    p, period = c.p, c.period
    inside = [s for s in c.switches if s.t < period]
    edges = sorted({0.0, *(s.t for s in inside), period})
    x, w = np.polynomial.legendre.leggauss(8)
    integral = 0.0
    for lo, hi in itertools.pairwise(edges):
        cuts = np.linspace(lo, hi, 2001)
        half, mid = np.diff(cuts)[:, None] / 2, (cuts[1:] + cuts[:-1])[:, None] / 2
        s = (mid + half * x).ravel()
        sA = _support(c.edges, c.stands_A, s, left=False)
        r = evaluate(c.gait, p, s, sA)[2].reshape(-1, len(x))
        integral += float(np.sum(half[:, 0] * (r @ w)))
    impulses = sum(s.impulse for s in inside)
    return (integral + impulses) / period, impulses / period


def _fmt(v) -> str:
    if isinstance(v, bool | np.bool_):
        return "yes" if v else "no"
    return f"{v:.6g}" if isinstance(v, float) else str(v)


def formatted(rows: list[dict]) -> list[list[str]]:
    """The summary as it is written: each value to its reported digits."""
    return [[_fmt(r[c]) for c in COLUMNS] for r in rows]


def write_tables(rows: list[dict], out: Path) -> None:
    with (out / "tripod_contact_summary.csv").open("w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(COLUMNS)
        w.writerows(formatted(rows))
    lines = [
        "| " + " | ".join(COLUMNS) + " |",
        "|" + "---|" * len(COLUMNS),
        *("| " + " | ".join(r) + " |" for r in formatted(rows)),
    ]
    (out / "tripod_contact_summary.md").write_text("\n".join(lines) + "\n")


def plot_fig2(cycles: dict, out: Path) -> None:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 4, figsize=(15, 6.5))
    for j, osc in enumerate(OSCILLATORS):
        c = cycles[(osc, 2.0)]
        h0 = c.p[_I["h_0"]]
        ax = axes[0, j]
        ax.plot(c.t, 1e3 * c.y_C, "k")
        ax.set_title(f"{'abcd'[j]}) {LABELS[osc]}")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("y_C [mm]")
        ax = axes[1, j]
        for g, style in ((0, "-"), (1, "--")):
            X = c.foot[:, g, 0]
            lift = h0 - c.foot[:, g, 1]
            ax.plot(1e3 * X, 1e3 * lift, "k" + style, label=f"group {'AB'[g]}")
        ax.set_xlabel("foot X rel. coxa [mm]")
        ax.set_ylabel("foot lift [mm]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(fontsize=8)
    fig.suptitle("y_C(t) and leg-tip paths, T = 2 s (cf. the paper's Fig. 2)")
    fig.tight_layout()
    fig.savefig(out / "tripod_contact_fig2.png", dpi=110)
    plt.close(fig)


def plot_reactions(cycles: dict, rows: dict, period: float, path: Path, fig_no: int) -> None:
    """Regular R_RA, R_LB; each transfer's net impulse as a stem (right axis); lift-off red."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
    top = max(abs(s.impulse) for o in OSCILLATORS for s in cycles[(o, period)].switches)
    for j, osc in enumerate(OSCILLATORS):
        c, row = cycles[(osc, period)], rows[(osc, period)]
        ax = axes.flat[j]
        a = c.support_A == 1
        ax.plot(c.t, np.where(a, c.R[:, 0], np.nan), "k-", label="R_RA (regular part)")
        ax.plot(c.t, np.where(~a, c.R[:, 2], np.nan), "k--", label="R_LB (regular part)")
        neg = np.minimum(np.where(a, c.R[:, 0], c.R[:, 2]), 0.0)
        if (neg < 0).any():
            ax.fill_between(c.t, neg, 0.0, color="r", alpha=0.4, label="lift-off (R < 0)")
        ax.axhline(weight(c.p) / 2, color="r", lw=0.6, label="static W/2")
        ax2 = ax.twinx()
        for s in c.switches:
            if s.transfer:
                ax2.vlines(s.t, 0.0, s.impulse, color="tab:blue", lw=2)
                ax2.plot([s.t], [s.impulse], "o", color="tab:blue", ms=4)
            else:
                ax.axvline(s.t, color="0.75", lw=0.8, ls=":")
        ax2.set_ylim(-0.05 * top, 1.6 * top)  # one impulse scale for the four panels
        ax2.set_ylabel("net transfer impulse [N s]", color="tab:blue", fontsize=8)
        ax.set_title(
            f"{'abcd'[j]}) {LABELS[osc]}: overload {row['overload']:.3f}, "
            f"J = {row['net_transfer_impulse_Ns']:.3g} N s"
            + (", LIFT-OFF" if row["lift_off"] else ""),
            fontsize=9,
        )
        ax.set_ylabel("R [N]")
        ax.legend(fontsize=7, loc="best")
    for ax in axes[1]:
        ax.set_xlabel("t [s]")
    fig.suptitle(
        f"Central-leg reactions, T = {period:g} s (cf. the paper's Fig. {fig_no}): regular part\n"
        "blue stems (right axis, same scale in every panel): net ground impulse at each support "
        "transfer; dotted: CPG switches without impulse"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run(tol: float = TOL, samples: int = SAMPLES, windows: int = 2):
    """Every oscillator and period: (cycles, summary rows), keyed by (oscillator, period)."""
    cycles, rows = {}, {}
    for period in PERIODS:
        for osc in OSCILLATORS:
            c = cycle(osc, params_for(osc, period), samples, windows, tol)
            cycles[(osc, period)] = c
            rows[(osc, period)] = summary_row(c)
    return cycles, rows


def main(out: Path = OUT) -> list[dict]:
    import matplotlib

    matplotlib.use("Agg")
    out.mkdir(parents=True, exist_ok=True)
    clock = {}

    def tick(name, t0=None):
        now = (time.perf_counter(), time.process_time())
        if t0 is not None:
            clock[name] = (now[0] - t0[0], now[1] - t0[1])
        return now

    t0 = tick("start")
    cycles, rows = run()
    tick("cycles", t0)
    for (osc, period), c in cycles.items():
        bal, imp = momentum_balance(c)
        print(
            f"{osc:>12} T={period:g} s: (∫R_total dt + ΣJ)/T = {bal:.10f} N, "
            f"ΣJ/T = {imp:.6f} N (W = {weight(c.p):.10f} N), "
            f"{len([s for s in c.transfers if s.t < period])} transfers a stride, "
            f"y_C range {1e3 * np.ptp(c.y_C):.4f} mm"
        )
    ordered = [rows[(o, t)] for t in PERIODS for o in OSCILLATORS]
    write_tables(ordered, out)
    plot_fig2(cycles, out)
    plot_reactions(cycles, rows, 2.0, out / "tripod_contact_fig3.png", 3)
    plot_reactions(cycles, rows, 1.0, out / "tripod_contact_fig4.png", 4)
    print((out / "tripod_contact_summary.md").read_text())
    t0 = tick("start")
    check = run(TOL_CHECK)[1]
    same = formatted(ordered) == formatted([check[(o, t)] for t in PERIODS for o in OSCILLATORS])
    print(
        f"summary at event tolerance {TOL:g} and {TOL_CHECK:g}: "
        f"{'identical' if same else 'DIFFERENT'} to the reported digits"
    )
    tick("tolerance check", t0)
    t0 = tick("start")
    regularisation_study(out)
    tick("regularised vs exact", t0)
    print(
        "timings (wall / CPU): "
        + ", ".join(f"{k} {w:.1f} s / {c:.1f} s" for k, (w, c) in clock.items())
    )
    return ordered


# --- the regularised stick-slip CPG as a check: it tends to the exact one as ss_eps -> 0 ----------
def calibrate(osc: str, p: np.ndarray) -> np.ndarray:
    """Re-measure the normalisation (extremes, P_0) of ``osc`` for the parameters ``p``.

    The generated rhs works in normalised coordinates, an affine image of the raw oscillator, so
    one pass is exact: integrate, read the extremes and the period of the normalised cycle,
    map them back to raw values.
    """
    p = p.copy()
    pre = {"hopf": "hopf", "van_der_pol": "vdp", "rayleigh": "ray", "stick_slip": "ss"}[osc]
    period = p[_I["T"]]
    sol = integrate(osc, p, TRANSIENT + 4)
    t = np.linspace(TRANSIENT * period, (TRANSIENT + 4) * period, 400001)
    z = sol.sol(t)
    q = z[0] - 0.5 * (z[0].max() + z[0].min())
    up = np.nonzero((q[:-1] < 0) & (q[1:] >= 0))[0]
    cross = t[up] - q[up] * (t[up + 1] - t[up]) / (q[up + 1] - q[up])
    for k, c in enumerate(("x", "w")):
        lo, hi = p[_I[f"{pre}_{c}_lo"]], p[_I[f"{pre}_{c}_hi"]]
        mid, half = (lo + hi) / 2, (hi - lo) / 2
        p[_I[f"{pre}_{c}_lo"]] = mid + half * z[k].min()
        p[_I[f"{pre}_{c}_hi"]] = mid + half * z[k].max()
    p[_I[f"{pre}_P0"]] *= np.mean(np.diff(cross)) / period
    return p


def regularised_against_exact(
    eps: float, period: float = 2.0, delta: float = 0.02, window: float = 0.01
) -> dict:
    """The regularised stick-slip gait (``ss_eps = eps``) against the exact one, at one period.

    Both are aligned at their B->A transfer. Compared: the dimensionless period and extremes;
    the regular total reaction outside ``±delta·T`` of every exact switch (sup norm), and its
    extremes there; the momentum change across ``±window·T`` around each transfer (both models:
    the impulse plus the regular part over the window, which is what a smoothed impulse
    becomes). Returns the regularised values, the exact ones and the differences.
    """
    p_exact = params_for("stick_slip", period)
    p_reg = calibrate("stick_slip", params_for("stick_slip", period, ss_eps=eps))
    ex = cycle("stick_slip", p_exact, SAMPLES, 1)
    rg = cycle("stick_slip", p_reg, SAMPLES, 3, exact=False)
    sc = ex.gait.cycle
    t_ba = next(s.t for s in rg.transfers if s.kind == "B->A")
    tau = np.linspace(0.0, period, SAMPLES + 1)
    switch_times = np.array(sorted({0.0, period, *(s.t for s in ex.switches)}))
    away = np.min(np.abs(tau[:, None] - switch_times[None, :]), axis=1) > delta * period

    def regular(c, t):
        sA = _support(c.edges, c.stands_A, t, left=False)
        return evaluate(c.gait, c.p, t, sA)[2], evaluate(c.gait, c.p, t, sA)[3]

    r_ex, _ = regular(ex, tau)
    r_rg, _ = regular(rg, t_ba + tau)

    def window_momentum(c, t0, ts):
        t = np.array([t0 + ts - window * period, t0 + ts + window * period])
        return float(np.diff(regular(c, t)[1])[0])

    d_mom = [
        window_momentum(rg, t_ba, ts) - window_momentum(ex, 0.0, ts) for ts in (period / 2, period)
    ]
    pi = {n: p_reg[_I[f"ss_{n}"]] for n in ("P0", "x_lo", "x_hi", "w_lo", "w_hi")}
    return {
        "eps": eps,
        "P0": pi["P0"],
        "P0_exact": sc.P0,
        "d_P0": pi["P0"] - sc.P0,
        "d_x_range": (pi["x_hi"] - pi["x_lo"]) - (sc.x_hi - sc.x_lo),
        "d_w_range": (pi["w_hi"] - pi["w_lo"]) - (sc.w_hi - sc.w_lo),
        "d_regular_sup_N": float(np.abs(r_rg - r_ex)[away].max()),
        "regular_max_N": float(r_rg[away].max() / 2),
        "regular_max_exact_N": float(r_ex[away].max() / 2),
        "window_momentum_exact_Ns": window_momentum(ex, 0.0, period / 2),
        "d_window_momentum_Ns": float(np.max(np.abs(d_mom))),
        "regular_min_N": summary_row(rg)["regular_min_N"],
    }


EPS = (0.02, 0.01, 0.005)


def regularisation_study(out: Path, eps_values=EPS, period: float = 2.0) -> list[dict]:
    """Stick-slip at T = 2 s: the regularised gait against the exact one as ss_eps shrinks."""
    keys = (
        "eps",
        "d_P0",
        "d_x_range",
        "d_w_range",
        "d_regular_sup_N",
        "d_window_momentum_Ns",
        "regular_min_N",
    )
    rows = [regularised_against_exact(e, period) for e in eps_values]
    lines = [
        "| " + " | ".join(keys) + " |",
        "|" + "---|" * len(keys),
        *("| " + " | ".join(f"{r[k]:.4g}" for k in keys) + " |" for r in rows),
    ]
    text = "\n".join(lines) + "\n"
    (out / "tripod_contact_stick_slip_eps.md").write_text(text)
    print(
        "stick-slip, T = 2 s, regularised (ss_eps) minus exact: period, ranges, regular total "
        f"reaction ±{0.02:g} T away from the switches, momentum change across the transfers; "
        "and the regularised stance minimum (its capture spike):"
    )
    print(text)
    return rows


if __name__ == "__main__":
    main()
