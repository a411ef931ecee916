"""Hexapod in the tripod gait, CPG-driven legs: vertical ground reactions (Grzelczyk et al.).

Frames (the paper's own): world y is vertical, **up**; gravity is ``-g e_y``; x points forward.
Each leg's coxa (yaw) joint and femur joint sit at body height ``y_C`` (the body's mass centre is
at femur-joint height, eq 6); the body does not rotate. A leg's foot target is given in its coxa
frame: forward ``X``, lateral (outward) ``D_0``, vertical ``-h`` (``h`` > 0: foot below the
femur joint). Group A = {L1, L3, R2}, group B = {R1, R3, L2}.

Chain of the model (every link derived, none typed from the paper):
CPG state ``z`` = the phase-plane point (position, velocity), normalised so that the limit cycle
spans [-1, 1]² → foot path (an assumed mapping, :func:`foot_target`) → closed-form leg inverse
kinematics (φ1, φ2, φ3) →
forward kinematics of the three link mass centres (eq 3-10) → vertical momentum of body and 18
links → reactions (eq 1-2) with every acceleration exact by the chain rule through the
oscillator's own ODE (no numerical differentiation), and the impulse of the support transfer.

Oscillators are written in dimensionless time ``s`` with unit natural frequency; the physical
rhs is ``dz/dt = (P_0 / T) f(z)``, where ``P_0`` is the dimensionless limit-cycle period, so the
stride period is ``T`` by construction. The state is normalised with the limit cycle's extremes
(``x_lo, x_hi, w_lo, w_hi``): closed form for Hopf, measured once (and re-checked by the tests)
for the others. The stick-slip friction law is **smoothly regularised**: ``sgn v_r`` becomes
``tanh(v_r / ss_eps)`` (ss_eps = 0.01 belt speeds), so ``cpg_stick_slip_rhs`` is smooth and stiff;
its stick phase is a creep ``|v_r| = O(ss_eps)`` instead of exact sticking.

The oscillator used by ``leg_angles``, ``support_heights``, ``mass_centre_kinematics`` and
``reaction_forces`` is chosen at run time by the parameter ``cpg`` (0 Hopf, 1 van der Pol,
2 Rayleigh, 3 stick-slip). Their input ``z = [q_A, w_A, q_B, w_B]`` holds the oscillator states of
groups A and B (B is A half a period later; for the three odd-symmetric oscillators that is
``z_B = -z_A``).
"""

from __future__ import annotations

from functools import cache, partial

import sympy as sp

from derive.codegen.spec import (
    Equation,
    FunctionSpec,
    Guard,
    Input,
    ModelSpec,
    Output,
    Param,
    tex,
)

NAME = "tripod_contact"
CITE = "Grzelczyk et al. c. 2016"
REFERENCE = (
    'D. Grzelczyk, B. Stańczyk, J. Awrejcewicz, "Estimation of the Contact Forces Between the '
    'Hexapod Legs and the Ground During Walking in the Tripod Gait", Lodz University of '
    "Technology, c. 2016"
)
_T1 = f"{CITE}, Table 1"
_MAP = "assumed mapping (the paper's ref. [10], which defines it, is not available)"
_LC = "measured: limit cycle of the dimensionless oscillator (scipy DOP853/Radau, rtol 1e-11)"
_OSC = "documented choice (ref. [10] not available)"

PARAMS = (
    Param("M_B", 2.00, "kg", "body mass M_B (eq 1)", _T1, "M_B"),
    Param("m_1", 0.12, "kg", "coxa mass m_1 (eq 1)", _T1, "m_1"),
    Param("m_2", 0.05, "kg", "femur mass m_2 (eq 1)", _T1, "m_2"),
    Param("m_3", 0.15, "kg", "tibia mass m_3 (eq 1)", _T1, "m_3"),
    Param("l_1", 0.027, "m", "coxa length l_1", _T1, "l_1"),
    Param("l_2", 0.07, "m", "femur length l_2 (eq 3)", _T1, "l_2"),
    Param("l_3", 0.12, "m", "tibia length l_3 (eq 3)", _T1, "l_3"),
    Param("a_1", 0.0135, "m", "coxa mass-centre offset a_1 (horizontal; unused, eq 6)", _T1, "a_1"),
    Param(
        "a_2", 0.035, "m", "femur mass-centre offset a_2 from the femur joint (eq 7)", _T1, "a_2"
    ),
    Param("a_3", 0.04, "m", "tibia mass-centre offset a_3 from the knee (eq 9)", _T1, "a_3"),
    Param("g", 9.81, "m/s^2", "gravity coefficient g", _T1, "g"),
    Param("T", 2.0, "s", "stride period T (one full gait cycle)", f"{CITE}, §3 (2 s and 1 s)", "T"),
    Param(
        "stride",
        0.06,
        "m",
        "stride length: body advance per period (speed = stride/T); foot stroke = stride/2",
        f"{CITE}, §3: 60 mm with 30 mm/s at T = 2 s (the speeds fix this reading)",
        "L_s",
    ),
    Param("H", 0.03, "m", "stride height: foot lift at mid-swing", f"{CITE}, §3 (30 mm)", "H"),
    Param("D_0", 0.097, "m", "nominal lateral reach of the foot from the coxa joint", _MAP, "D_0"),
    Param(
        "h_0", 0.100, "m", "nominal body height: femur joint above a foot in stance", _MAP, "h_0"
    ),
    Param(
        "cpg",
        0.0,
        "1",
        "oscillator: 0 Hopf, 1 van der Pol, 2 Rayleigh, 3 stick-slip (nearest integer)",
        "selector",
        r"\mathrm{cpg}",
    ),
    Param("hopf_alpha", 1.0, "1", "Hopf radial convergence rate α (μ = ω = 1)", _OSC, r"\alpha"),
    Param("vdp_eps", 1.0, "1", "van der Pol nonlinearity ε (p = ω = 1)", _OSC, r"\varepsilon_v"),
    Param("ray_eps", 1.0, "1", "Rayleigh nonlinearity ε (c = ω = 1)", _OSC, r"\varepsilon_r"),
    Param("ss_fs", 3.03, "1", "stick-slip static friction / (k · unit length)", _OSC, "f_s"),
    Param("ss_fk", 1.0, "1", "stick-slip kinetic friction / (k · unit length)", _OSC, "f_k"),
    Param("ss_vs", 0.5, "1", "stick-slip Stribeck velocity / belt speed", _OSC, "v_s"),
    Param(
        "ss_eps",
        0.01,
        "1",
        "stick-slip regularisation velocity / belt speed: sgn(v_r) -> tanh(v_r/ss_eps)",
        _OSC,
        r"\epsilon",
    ),
    # limit-cycle extremes and period of each dimensionless oscillator (the mapping's scale)
    Param("hopf_x_lo", -1.0, "1", "Hopf: min of q on the limit cycle", "closed form (r = 1)"),
    Param("hopf_x_hi", 1.0, "1", "Hopf: max of q", "closed form"),
    Param("hopf_w_lo", -1.0, "1", "Hopf: min of w = dq/ds", "closed form"),
    Param("hopf_w_hi", 1.0, "1", "Hopf: max of w", "closed form"),
    Param("hopf_P0", 6.283185307179586, "1", "Hopf: period 2π/ω", "closed form"),
    Param("vdp_x_lo", -2.0086198608, "1", "van der Pol: min of q", _LC),
    Param("vdp_x_hi", 2.0086198608, "1", "van der Pol: max of q", _LC),
    Param("vdp_w_lo", -2.6784414796, "1", "van der Pol: min of w", _LC),
    Param("vdp_w_hi", 2.6784414796, "1", "van der Pol: max of w", _LC),
    Param("vdp_P0", 6.6632868593, "1", "van der Pol: period", _LC),
    Param("ray_x_lo", -1.2544168353, "1", "Rayleigh: min of q", _LC),
    Param("ray_x_hi", 1.2544168353, "1", "Rayleigh: max of q", _LC),
    Param("ray_w_lo", -1.1596772174, "1", "Rayleigh: min of w", _LC),
    Param("ray_w_hi", 1.1596772174, "1", "Rayleigh: max of w", _LC),
    Param("ray_P0", 6.6632868593, "1", "Rayleigh: period", _LC),
    Param("ss_x_lo", -1.7329633775, "1", "stick-slip: min of q", _LC),
    Param("ss_x_hi", 3.7330815955, "1", "stick-slip: max of q", _LC),
    Param("ss_w_lo", -2.7330222612, "1", "stick-slip: min of w", _LC),
    Param("ss_w_hi", 1.0057698973, "1", "stick-slip: max of w (creep overshoot above 1)", _LC),
    Param("ss_P0", 9.0543909592, "1", "stick-slip: period", _LC),
)
P = {prm.name: prm.symbol for prm in PARAMS}
P_SYMBOLS = tuple(prm.symbol for prm in PARAMS)
OSCILLATORS = ("hopf", "van_der_pol", "rayleigh", "stick_slip")
_PREFIX = {"hopf": "hopf", "van_der_pol": "vdp", "rayleigh": "ray", "stick_slip": "ss"}
GROUPS = ("A", "B")

# --- symbols --------------------------------------------------------------------------------
_R = {"real": True}
Z = sp.symbols("xa va xb vb", **_R)  # oscillator states of groups A and B
Z_GROUP = {"A": Z[:2], "B": Z[2:]}
# placeholders of the generic leg: foot target (forward X, depth below femur joint h) and rates
_X, _H, _XD, _HD, _XDD, _HDD = sp.symbols("_X _h _Xd _hd _Xdd _hdd", **_R)
LATEX_NAMES = {
    Z[0]: "q_A",
    Z[1]: "w_A",
    Z[2]: "q_B",
    Z[3]: "w_B",
    **{prm.symbol: prm.latex for prm in PARAMS if prm.latex},
}


def total_mass() -> sp.Expr:
    """M_tot = M_B + 6 (m_1 + m_2 + m_3): the mass multiplying g in eq 1-2."""
    return P["M_B"] + 6 * (P["m_1"] + P["m_2"] + P["m_3"])


# --- the CPGs (dimensionless time s; raw state u = (position, velocity coordinate)) --------
def hopf_field(u) -> sp.Matrix:
    """Hopf, ω = μ = 1, written in (x, v) with v = -y: v = dx/ds on the limit cycle r = 1.

    ``x' = α(1 - r²) x + v``, ``v' = α(1 - r²) v - x`` (the standard form with ``y = -v``).
    """
    x, v = u
    r2 = x**2 + v**2
    a = P["hopf_alpha"]
    return sp.Matrix([a * (1 - r2) * x + v, a * (1 - r2) * v - x])


def van_der_pol_field(u) -> sp.Matrix:
    """Van der Pol: q'' - ε (1 - q²) q' + q = 0 as a first-order system (q, v = q')."""
    q, v = u
    return sp.Matrix([v, P["vdp_eps"] * (1 - q**2) * v - q])


def rayleigh_field(u) -> sp.Matrix:
    """Rayleigh: q'' - ε (1 - q'²) q' + q = 0 (its velocity obeys van der Pol)."""
    q, v = u
    return sp.Matrix([v, P["ray_eps"] * (1 - v**2) * v - q])


def stick_slip_friction(v_r: sp.Expr) -> sp.Expr:
    """Stribeck friction, sgn regularised: tanh(v_r/ε)·(f_k + (f_s - f_k) e^{-(v_r/v_s)²}).

    Relative velocity ``v_r = v_belt - q'`` with unit belt speed; the force is in units of
    spring stiffness times unit length. As ``ss_eps → 0`` it tends to a Stribeck law with
    static level ``f_s`` and kinetic level ``f_k`` (Coulomb for ``v_s → 0``).
    """
    fs, fk, vs, eps = P["ss_fs"], P["ss_fk"], P["ss_vs"], P["ss_eps"]
    return sp.tanh(v_r / eps) * (fk + (fs - fk) * sp.exp(-((v_r / vs) ** 2)))


def stick_slip_field(u) -> sp.Matrix:
    """Mass-spring on a moving belt: q'' = -q + F(1 - q') (m = k = v_belt = 1)."""
    q, v = u
    return sp.Matrix([v, -q + stick_slip_friction(1 - v)])


FIELDS = {
    "hopf": hopf_field,
    "van_der_pol": van_der_pol_field,
    "rayleigh": rayleigh_field,
    "stick_slip": stick_slip_field,
}


def normalisation(osc: str) -> tuple[tuple[sp.Expr, sp.Expr], tuple[sp.Expr, sp.Expr]]:
    """((mid, half) of the position, (mid, half) of the velocity) on the limit cycle."""
    pre = _PREFIX[osc]
    out = []
    for c in ("x", "w"):
        lo, hi = P[f"{pre}_{c}_lo"], P[f"{pre}_{c}_hi"]
        out.append(((lo + hi) / 2, (hi - lo) / 2))
    return tuple(out)


def physical_rhs(osc: str, z) -> sp.Matrix:
    """dz/dt of the normalised CPG state, generated as ``cpg_<osc>_rhs``.

    ``z = ((x - x_mid)/x_half, (v - v_mid)/v_half)`` so that the limit cycle spans [-1, 1] in
    both coordinates; time runs at ``ds/dt = P_0/T`` so that its period is the stride period T.
    """
    (xm, xh), (vm, vh) = normalisation(osc)
    raw = FIELDS[osc]((xm + xh * z[0], vm + vh * z[1]))
    rate = P[f"{_PREFIX[osc]}_P0"] / P["T"]
    return sp.Matrix([rate * raw[0] / xh, rate * raw[1] / vh])


def phase_jet(osc: str, z) -> tuple[sp.Expr, ...]:
    """(ż_1, z̈_1, ż_2, z̈_2): exact rates of the normalised phase point, by the chain rule.

    The physical time derivative of any ``u(z)`` is ``u̇ = ∇u · ż`` with ``ż`` from
    :func:`physical_rhs`; no numerical differentiation.
    """
    zdot = physical_rhs(osc, z)

    def ddt(u):
        return sum(sp.diff(u, zi) * zdi for zi, zdi in zip(z, zdot, strict=True))

    return zdot[0], ddt(zdot[0]), zdot[1], ddt(zdot[1])


def selector_weights() -> dict[str, sp.Expr]:
    """One-hot weights of the oscillators, Lagrange polynomials in ``cpg`` on the nodes 0..3.

    Exactly 1 for the chosen oscillator and exactly 0 for the others (in floating point too)
    when ``cpg`` is one of 0, 1, 2, 3; a guard rejects other values. Arithmetic instead of a
    Piecewise keeps the derived expressions free of nested selects.
    """
    c = P["cpg"]
    out = {}
    for k, o in enumerate(OSCILLATORS):
        w = sp.Integer(1)
        for j in range(len(OSCILLATORS)):
            if j != k:
                w *= sp.Rational(1, k - j) * (c - j)
        out[o] = w
    return out


def select(values: dict[str, sp.Expr]) -> sp.Expr:
    """The value of the oscillator chosen by the parameter ``cpg`` (0, 1, 2 or 3)."""
    w = selector_weights()
    return sum(w[o] * values[o] for o in OSCILLATORS)


# --- from oscillator to foot (an assumed mapping) ------------------------------------------
def foot_target(q: sp.Expr, w: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """Foot (X, h) in the coxa frame from the normalised phase point (q̂, ŵ). An assumption.

    A normalised phase-plane map, normalised by the CPG state itself: ``X = -(S/2) q̂`` with
    foot stroke ``S = stride/2`` (tripod, duty 1/2), lift ``Hζ`` with ``ζ = (1 - ŵ)/2``, so the
    depth of the foot below the femur joint is ``h = h_0 - Hζ``. The foot is down (ζ = 0) where
    the position rises fastest, and moves backward there (stance push).
    """
    stroke = P["stride"] / 2
    return -stroke / 2 * q, P["h_0"] - P["H"] * (1 - w) / 2


# --- the 3-link leg -------------------------------------------------------------------------
def inverse_kinematics(X: sp.Expr, h: sp.Expr) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """(φ1, φ2, φ3) placing the foot at (X, D_0, -h) from the coxa joint; knee up.

    φ1 = atan2(X, D_0) (coxa yaw); the femur joint is l_1 out along the yawed radial line, the
    foot at horizontal distance ρ = √(X² + D_0²) - l_1 and depth h from it, d² = ρ² + h².
    φ2 = femur elevation = -atan2(h, ρ) + ∠(femur, target) (law of cosines), φ3 = knee angle
    measured from the femur direction downwards = π - interior knee angle (eq 3).
    """
    l1, l2, l3 = P["l_1"], P["l_2"], P["l_3"]
    phi1 = sp.atan2(X, P["D_0"])
    rho = sp.sqrt(X**2 + P["D_0"] ** 2) - l1
    d2 = rho**2 + h**2
    phi2 = -sp.atan2(h, rho) + sp.acos((l2**2 + d2 - l3**2) / (2 * l2 * sp.sqrt(d2)))
    phi3 = sp.pi - sp.acos((l2**2 + l3**2 - d2) / (2 * l2 * l3))
    return phi1, phi2, phi3


def reach_margin(X: sp.Expr, h: sp.Expr) -> sp.Expr:
    """> 0 iff the target is reachable: (l_3 - l_2)² < d² < (l_2 + l_3)², ρ > 0."""
    l1, l2, l3 = P["l_1"], P["l_2"], P["l_3"]
    rho = sp.sqrt(X**2 + P["D_0"] ** 2) - l1
    d2 = rho**2 + h**2
    return sp.Min((l2 + l3) ** 2 - d2, d2 - (l3 - l2) ** 2, rho, evaluate=False)


def link_heights(phi2: sp.Expr, phi3: sp.Expr) -> tuple[sp.Expr, ...]:
    """Forward kinematics, heights above the femur joint: (foot, coxa, femur, tibia centres).

    Femur along (cos φ2, sin φ2) in the leg's vertical plane, tibia along (cos β, -sin β) with
    depression β = φ3 - φ2. The coxa is horizontal (its centre at joint height, eq 6).
    """
    beta = phi3 - phi2
    foot = P["l_2"] * sp.sin(phi2) - P["l_3"] * sp.sin(beta)
    return (
        foot,
        sp.Integer(0),
        P["a_2"] * sp.sin(phi2),
        P["l_2"] * sp.sin(phi2) - P["a_3"] * sp.sin(beta),
    )


def support_height(phi2: sp.Expr, phi3: sp.Expr) -> sp.Expr:
    """h of eq 3-4: the femur joint's height above the foot, -(foot height)."""
    return -link_heights(phi2, phi3)[0]


def knee_height(X: sp.Expr, h: sp.Expr) -> sp.Expr:
    """Height of the knee above the femur joint, from the two-circle intersection (knee up).

    The knee is at distance l_2 from the femur joint and l_3 from the foot F = (ρ, -h), with
    d = |F|: along F it sits at ``a = (l_2² - l_3² + d²) / (2d)``, across it at
    ``b = √(l_2² - a²)`` on the upper side, so ``K_y = (-a h + b ρ) / d``. Algebraic in (X, h):
    the same point as the IK angles give (``K_y = l_2 sin φ2``), with far smaller derivatives.
    """
    l1, l2, l3 = P["l_1"], P["l_2"], P["l_3"]
    rho = sp.sqrt(X**2 + P["D_0"] ** 2) - l1
    d = sp.sqrt(rho**2 + h**2)
    a = (l2**2 - l3**2 + d**2) / (2 * d)
    b = sp.sqrt(l2**2 - a**2)
    return (-a * h + b * rho) / d


def link_heights_from_knee(X: sp.Expr, h: sp.Expr) -> tuple[sp.Expr, ...]:
    """(h, coxa, femur, tibia centre heights above the femur joint) from the knee height.

    ``sin φ2 = K_y / l_2`` and ``sin(φ3 - φ2) = (K_y + h) / l_3`` (the tibia runs from the knee
    down to the foot at depth h), put into :func:`link_heights`; the foot's height
    ``l_2 sin φ2 - l_3 sin(φ3 - φ2)`` reduces to ``-h`` identically.
    """
    ky = knee_height(X, h)
    s2, sb = ky / P["l_2"], (ky + h) / P["l_3"]
    foot = P["l_2"] * s2 - P["l_3"] * sb
    return -foot, sp.Integer(0), P["a_2"] * s2, P["l_2"] * s2 - P["a_3"] * sb


@cache
def _generic_leg() -> dict[str, tuple[sp.Expr, ...]]:
    """One leg as a function of the foot target: h and the link heights, with exact rates.

    ``u(X, h)`` → ``u̇ = u_X Ẋ + u_h ḣ``, ``ü = u_XX Ẋ² + 2 u_Xh Ẋ ḣ + u_hh ḣ² + u_X Ẍ + u_h ḧ``.
    Returned in the placeholders ``_X, _h, _Xd, _hd, _Xdd, _hdd``.
    """
    values = link_heights_from_knee(_X, _H)
    rates, accels = [], []
    for u in values:
        ux, uh = sp.diff(u, _X), sp.diff(u, _H)
        rates.append(ux * _XD + uh * _HD)
        accels.append(
            sp.diff(ux, _X) * _XD**2
            + 2 * sp.diff(ux, _H) * _XD * _HD
            + sp.diff(uh, _H) * _HD**2
            + ux * _XDD
            + uh * _HDD
        )
    return {"y": values, "yd": tuple(rates), "ydd": tuple(accels)}


def _target_jet(group: str) -> dict[sp.Symbol, sp.Expr]:
    """Placeholders → (X, h, Ẋ, ḣ, Ẍ, ḧ) of a group's foot, through the selected CPG."""
    z = Z_GROUP[group]
    jets = {o: phase_jet(o, z) for o in OSCILLATORS}
    qd, qdd, wd, wdd = (select({o: jets[o][k] for o in OSCILLATORS}) for k in range(4))
    q, w = z
    X, h = foot_target(q, w)
    # the mapping is affine in (q, w): its rates are its slopes times the CPG's rates
    qs, ws = sp.symbols("_q _w", **_R)
    Xs, hs = foot_target(qs, ws)
    dX, dh = sp.diff(Xs, qs), sp.diff(hs, ws)
    return {_X: X, _H: h, _XD: dX * qd, _HD: dh * wd, _XDD: dX * qdd, _HDD: dh * wdd}


@cache
def group_kinematics(group: str) -> dict[str, tuple[sp.Expr, ...]]:
    """Heights (h, y_1, y_2, y_3 relative to y_C) and their exact rates for one group."""
    rep = _target_jet(group)
    gen = _generic_leg()
    return {k: tuple(e.xreplace(rep) for e in v) for k, v in gen.items()}


@cache
def group_targets(group: str) -> tuple[sp.Expr, sp.Expr]:
    """Foot target (X, h) of a group through the selected CPG."""
    rep = _target_jet(group)
    return rep[_X], rep[_H]


def a_supports() -> sp.Relational:
    """Support rule of eq 1-2, 5: group A stands iff h_A ≥ h_B (its feet are the lower)."""
    return sp.Ge(group_kinematics("A")["y"][0], group_kinematics("B")["y"][0])


def support_indicator() -> sp.Expr:
    """s_A = 1 while group A supports (eq 1-2 conditions), else 0."""
    return sp.Piecewise((1, a_supports()), (0, True))


def body_height(kind: str = "y") -> sp.Expr:
    """y_C of eq 5 (kind "y"), or its regular rate / acceleration ("yd", "ydd") between switches.

    Written ``s_A h_A + (1 - s_A) h_B`` with the 0/1 indicator ``s_A``: the same select, exact
    in floating point, without nesting Piecewise inside the derived expressions.
    """
    s = support_indicator()
    return s * group_kinematics("A")[kind][0] + (1 - s) * group_kinematics("B")[kind][0]


def mass_centre_heights(kind: str = "y") -> list[sp.Expr]:
    """[y_C, y_1A, y_2A, y_3A, y_1B, y_2B, y_3B] (eq 5-10), or their rates/accelerations."""
    yc = body_height(kind)
    out = [yc]
    for g in GROUPS:
        out += [yc + rel for rel in group_kinematics(g)[kind][1:]]
    return out


def vertical_momentum(kind: str = "yd") -> sp.Expr:
    """Σ m_k ẏ_k over body and 18 links (kind "yd"), or its regular rate (kind "ydd").

    Group A holds three legs (L1, L3, R2), as does group B; links of one group move alike.
    Every link moves with the body plus its own relative motion, so
    ``Σ m_k ẏ_k = M_tot ẏ_C + 3 Σ_i m_i (ẏ_iA,rel + ẏ_iB,rel)``.
    """
    m = (P["m_1"], P["m_2"], P["m_3"])
    rel = sum(
        3 * m[i] * (group_kinematics("A")[kind][1 + i] + group_kinematics("B")[kind][1 + i])
        for i in range(3)
    )
    return total_mass() * body_height(kind) + rel


def total_reaction() -> sp.Expr:
    """Newton in y for the whole robot: Σ R = M_tot g + dP_y/dt (eq 1-2, regular part)."""
    return total_mass() * P["g"] + vertical_momentum("ydd")


def reactions() -> list[sp.Expr]:
    """[R_RA, R_LA, R_LB, R_RB]: the standing tripod's total, split central 1/2, lateral 1/4.

    The split is the paper's R_RA ≈ 2 R_LA (R_LB ≈ 2 R_RB): exact in statics when the middle
    foot has the same lateral offset as the outer feet (solved symbolically); the legs of the
    group in swing carry nothing.
    """
    total = total_reaction()
    s = support_indicator()
    on_a, on_b = s * total, (1 - s) * total
    return [on_a / 2, on_a / 4, on_b / 2, on_b / 4]


def transfer_impulse() -> sp.Expr:
    """Ground impulse of a support transfer: J = ΔP_y = M_tot |ḣ_A - ḣ_B| at h_A = h_B.

    y_C = max(h_A, h_B) has a slope kink where the supporting group changes; the links'
    relative velocities are continuous, so the robot's vertical momentum jumps by M_tot Δẏ_C.
    The incoming group's h grows faster at the crossing, so the impulse is upward (J ≥ 0).
    Evaluated at any state it is the impulse a transfer there would imply.
    """
    ha = group_kinematics("A")["yd"][0]
    hb = group_kinematics("B")["yd"][0]
    return total_mass() * sp.Abs(ha - hb, evaluate=False)


# --- the stick-slip CPG without regularisation (the limit ss_eps -> 0) ------------------------
def stribeck_level(v_r: sp.Expr) -> sp.Expr:
    """|F| of the Stribeck law: f_k + (f_s - f_k) e^{-(v_r/v_s)²}, the limit of the tanh form.

    For ``v_r ≠ 0``, ``tanh(v_r/ε) → sgn v_r`` as ``ε → 0``, so the regularised friction of
    :func:`stick_slip_friction` tends to ``sgn(v_r)`` times this level; at ``v_r = 0`` (stick)
    the friction is whatever holds the mass on the belt, up to the static level ``f_s``.
    """
    fs, fk, vs = P["ss_fs"], P["ss_fk"], P["ss_vs"]
    return fk + (fs - fk) * sp.exp(-((v_r / vs) ** 2))


def stick_slip_slip_field(u) -> sp.Matrix:
    """The slip phase of the exact stick-slip CPG: q'' = -q + F_s(1 - q'), v_r = 1 - q' > 0.

    The mass lags the belt (``v_r > 0``) throughout the slip that starts when the spring force
    reaches static friction (``q = f_s`` at ``q' = 1``), so ``sgn v_r = 1`` on the whole arc.
    The stick phase is ``q' = 1, q'' = 0`` (the mass rides the belt) while ``|q| ≤ f_s``.
    """
    q, v = u
    return sp.Matrix([v, -q + stribeck_level(1 - v)])


def stick_slip_slip_jet(u) -> tuple[sp.Matrix, sp.Matrix]:
    """(u', u'') on the slip arc: the field and its derivative along the flow, (∂f/∂u) f."""
    f = stick_slip_slip_field(u)
    return f, f.jacobian(sp.Matrix(u)) * f


# --- reactions for prescribed CPG rates (any oscillator, also non-smooth) ----------------------
Z_DOT = sp.symbols("xa_t va_t xb_t vb_t", **_R)  # dz/dt of groups A and B
Z_DDOT = sp.symbols("xa_tt va_tt xb_tt vb_tt", **_R)  # d²z/dt²


@cache
def group_kinematics_given_rates(group: str) -> dict[str, tuple[sp.Expr, ...]]:
    """As :func:`group_kinematics`, with the phase point's rates as free symbols (ż, z̈).

    The foot target is affine in ``(q, w)``, so its rates are the mapping's slopes times the
    given ``(q̇, ẇ, q̈, ẅ)``; no oscillator enters. A non-smooth CPG (the exact stick-slip)
    supplies its rates phase by phase, and the one-sided rates at a switch give the
    momentum on either side of it.
    """
    k = GROUPS.index(group)
    q, w = Z_GROUP[group]
    qd, wd = Z_DOT[2 * k : 2 * k + 2]
    qdd, wdd = Z_DDOT[2 * k : 2 * k + 2]
    X, h = foot_target(q, w)
    qs, ws = sp.symbols("_q _w", **_R)
    Xs, hs = foot_target(qs, ws)
    dX, dh = sp.diff(Xs, qs), sp.diff(hs, ws)
    rep = {_X: X, _H: h, _XD: dX * qd, _HD: dh * wd, _XDD: dX * qdd, _HDD: dh * wdd}
    return {kk: tuple(e.xreplace(rep) for e in v) for kk, v in _generic_leg().items()}


def momentum_and_reaction_given_support(support: str) -> tuple[sp.Expr, sp.Expr]:
    """(P_y, Σ R) with ``support`` ("A" or "B") standing, for prescribed rates (eq 1-2).

    ``P_y = M_tot ḣ_s + 3 Σ_i m_i (ẏ_iA,rel + ẏ_iB,rel)`` (y_C = h_s of the standing group,
    eq 5) and ``Σ R = M_tot g + Ṗ_y`` (regular part). The ground impulse of any switch (a
    support transfer, a stick-slip capture) is the jump of ``P_y`` across it.
    """
    m = (P["m_1"], P["m_2"], P["m_3"])
    ka, kb = group_kinematics_given_rates("A"), group_kinematics_given_rates("B")
    ks = ka if support == "A" else kb
    out = []
    for kind in ("yd", "ydd"):
        rel = sum(3 * m[i] * (ka[kind][1 + i] + kb[kind][1 + i]) for i in range(3))
        out.append(total_mass() * ks[kind][0] + rel)
    return out[0], total_mass() * P["g"] + out[1]


def tripod_static_split() -> dict[str, sp.Expr]:
    """Static vertical reactions of one tripod, solved from force, roll and pitch balance.

    Feet of the group's two outer legs (L1, L3 for group A) at lateral distance ``w`` from the
    body's midline and fore-aft positions ``x_f, x_r``; the middle foot (R2) at ``w_2`` on the
    other side and ``x_m``; the weight ``W`` on the midline at ``x = 0`` (body not rotating,
    legs mirror-symmetric). Three equations, three reactions: statically determinate.
    """
    W, w, w2, xf, xr, xm = sp.symbols("W w w_2 x_f x_r x_m", real=True)
    r1, r3, r2 = sp.symbols("R_1 R_3 R_2", real=True)
    sol = sp.solve(
        [r1 + r3 + r2 - W, w2 * r2 - w * (r1 + r3), xf * r1 + xr * r3 + xm * r2],
        [r1, r3, r2],
        dict=True,
    )[0]
    return {
        "R_outer_front": sp.factor(sol[r1]),
        "R_outer_rear": sp.factor(sol[r3]),
        "R_middle": sp.factor(sol[r2]),
        "symbols": (W, w, w2, xf, xr, xm),
    }


def support_height_3d(phi1: sp.Expr, phi2: sp.Expr, phi3: sp.Expr) -> sp.Expr:
    """h from the full 3-D chain: coxa yaw φ1 about the vertical, then femur and tibia pitch.

    The coxa (length l_1) turns about world y by φ1; the femur rises by φ2 and the tibia is
    depressed by φ3 - φ2 in the leg's vertical plane, which the yaw turns as a whole. The
    foot's position is the product of the joint transforms; h is minus its height.
    """
    c1, s1 = sp.cos(phi1), sp.sin(phi1)
    yaw = sp.Matrix([[c1, 0, s1], [0, 1, 0], [-s1, 0, c1]])  # rotation about +y (vertical)
    radial = sp.Matrix([0, 0, 1])  # outward, in the leg's unyawed frame
    up = sp.Matrix([0, 1, 0])
    femur = P["l_2"] * (sp.cos(phi2) * radial + sp.sin(phi2) * up)
    beta = phi3 - phi2
    tibia = P["l_3"] * (sp.cos(beta) * radial - sp.sin(beta) * up)
    foot = yaw * (P["l_1"] * radial + femur + tibia)
    return -foot[1]


# --- the paper's printed forms, for comparison only ------------------------------------------
def printed_forms() -> dict[str, sp.Expr]:
    """The paper's eq 3, 7, 9 and eq 1 as printed, never used in a generated function."""
    f2, f3 = sp.symbols("varphi_2 varphi_3", **_R)
    l2, l3, a2, a3 = P["l_2"], P["l_3"], P["a_2"], P["a_3"]
    return {
        "3": sp.Abs(l2 * sp.sin(f2) - l3 * sp.sin(f3 - f2)),
        "7": a2 * sp.sin(f2),
        "9": l2 * sp.sin(f2) - a3 * sp.sin(f3 - f2),
        "phis": (f2, f3),
    }


_tex = partial(tex, names=LATEX_NAMES)


def equations() -> tuple[Equation, ...]:
    """Derived beside printed, eq by eq."""
    pf = printed_forms()
    f2, f3 = pf["phis"]
    h_der = support_height(f2, f3)
    _, _, y2, y3 = link_heights(f2, f3)
    same7 = sp.simplify(y2 - pf["7"]) == 0
    same9 = sp.simplify(y3 - pf["9"]) == 0
    same3 = sp.simplify(h_der - pf["3"].args[0] * -1) == 0
    return (
        Equation(
            "3-4",
            "support height h: femur joint above the foot, from the leg's forward kinematics",
            _tex(h_der),
            _tex(pf["3"]),
            "convention",
            ("Equal to minus the printed argument " if same3 else "DIFFERENT: ")
            + "of $|\\cdot|$. The paper's $\\varphi_3$ is the knee angle measured from the femur "
            "downwards (tibia depression $\\varphi_3-\\varphi_2$). The absolute value hides the "
            "sign and is right only while the foot is below the femur joint; legdyn keeps the "
            "signed form (the guard rejects unreachable targets)." + phi1_note(),
        ),
        Equation(
            "5",
            "body height $y_C$ and the support rule",
            r"y_C = \begin{cases} h_A & h_A \ge h_B \\ h_B & \text{else}\end{cases}"
            r" = \max(h_A, h_B)",
            r"y_C = h_A \text{ if } h_A \ge h_B,\ h_B \text{ otherwise}",
            "gap",
            "Equal. $y_C$ is continuous with a slope kink at each transfer, so $\\ddot y_C$ "
            "holds a Dirac impulse $J\\,\\delta(t-t_s)/M_{tot}$ there: `reaction_forces` returns "
            "the regular part and the impulse $J = M_{tot}|\\dot h_A - \\dot h_B|$ separately.",
        ),
        Equation(
            "6-8",
            "coxa and femur mass centres above the femur joint",
            _tex(y2),
            _tex(pf["7"]),
            "agrees" if same7 else "differs",
            "Coxa centre at $y_C$ (horizontal coxa, eq 6); $a_1$ is a horizontal offset and "
            "does not enter.",
        ),
        Equation(
            "9-10",
            "tibia mass centre above the femur joint",
            _tex(y3),
            _tex(pf["9"]),
            "agrees" if same9 else "differs",
            "$a_3$ is measured from the knee; note $a_3 = 0.04 \\ne l_3/2$.",
        ),
        Equation(
            "1-2",
            "vertical reactions of the standing tripod",
            r"2R_L + R_R = M_{tot} g + \frac{d}{dt}\sum_k m_k \dot y_k"
            r",\quad \ddot y_k = \ddot y_C + \ddot y_{k,rel}",
            r"2R_{LA} + R_{RA} = (6\sum m_i + M_B) g + M_B\ddot y_C + 2\sum m_i \ddot y_{iLA}"
            r" + \sum m_i\ddot y_{iRA} + 2\sum m_i\ddot y_{iRB} + \sum m_i \ddot y_{iLB}",
            "agrees",
            "Same sum (3 legs a group). Every $\\ddot y$ is exact: with $u(X,h)$ a height and "
            "$(X,h)$ affine in $(q,w)$, $\\ddot u = u_{XX}\\dot X^2 + 2u_{Xh}\\dot X\\dot h + "
            "u_{hh}\\dot h^2 + u_X\\ddot X + u_h\\ddot h$, and "
            "$\\dot q, \\ddot q, \\dot w, \\ddot w$ "
            "come from $\\dot z = (P_0/T) f(z)$ ($\\dot u = \\nabla u\\cdot\\dot z$). The split "
            "$R_{RA} = 2R_{LA}$ is the paper's assumption; unilateral contact ($R\\ge0$) is not "
            "enforced (the study reports the minimum).",
        ),
        table_1_entry(),
        split_entry(),
    )


def _default(name: str) -> float:
    return next(prm.default for prm in PARAMS if prm.name == name)


def phi1_note() -> str:
    """Eq 3-4 and the coxa angle: h from the 3-D chain minus eq 3's, computed (zero)."""
    f1, f2, f3 = sp.symbols("varphi_1 varphi_2 varphi_3", real=True)
    diff = sp.simplify(support_height_3d(f1, f2, f3) - support_height(f2, f3))
    if diff == 0:
        return (
            " $\\varphi_1$ does not enter: h from the full 3-D chain (coxa yaw $\\varphi_1$ "
            "about the vertical, then femur and tibia) equals this form identically, since a "
            "rotation about the vertical leaves every height unchanged; $\\varphi_1$ and $l_1$ "
            "only move the foot horizontally."
        )
    return f" DIFFERENT with the coxa yaw: ${_tex(diff)}$."


def table_1_entry() -> Equation:
    """Table 1's numbers and what the model gives for them (mass, weight, static reactions)."""
    m_tot = sp.N(total_mass().subs({prm.symbol: prm.default for prm in PARAMS}), 15)
    weight = sp.N(m_tot * _default("g"), 15)
    vals = [float(v) for v in (m_tot, weight, weight / 2, weight / 4)]
    return Equation(
        "1-2 (Table 1)",
        "the robot's parameters, and the totals the model derives from them",
        f"M_{{tot}} = M_B + 6(m_1+m_2+m_3) = {vals[0]:.6g}\\,\\mathrm{{kg}},\\ "
        f"W = M_{{tot}} g = {vals[1]:.6g}\\,\\mathrm{{N}},\\ "
        f"R_{{RA}} = R_{{LB}} = W/2 = {vals[2]:.6g}\\,\\mathrm{{N}},\\ "
        f"R_{{LA}} = R_{{RB}} = W/4 = {vals[3]:.6g}\\,\\mathrm{{N}}",
        r"M_B = 2.00\,\mathrm{kg};\ m_{1,2,3} = 0.12, 0.05, 0.15\,\mathrm{kg};\ "
        r"l_{1,2,3} = 0.027, 0.07, 0.12\,\mathrm{m};\ a_{1,2,3} = 0.0135, 0.035, 0.04\,"
        r"\mathrm{m};\ g = 9.81\,\mathrm{m/s^2}",
        "agrees",
        "The parameters are Table 1's, unchanged. The generated `reaction_forces` at rest "
        "(T = 10^12 s, every CPG rate ~1/T) give exactly the static values above on the "
        "standing tripod (tested to 1e-12 N). $a_1$ is a horizontal offset and does not enter "
        "eq 1-10; $l_1$ enters only through the foot's horizontal reach; $a_3 = 0.04 \\ne "
        "l_3/2$. Table 1 gives no stride period, posture or CPG constants: those are the "
        "documented choices of the parameter table.",
    )


def split_entry() -> Equation:
    """R_RA ≈ 2 R_LA: the static tripod solved from force, roll and pitch balance."""
    s = tripod_static_split()
    W, _, w2, *_ = s["symbols"]
    mid_half = sp.solve(sp.Eq(s["R_middle"], W / 2), w2)
    equal_outer = sp.factor(sp.numer(sp.together(s["R_outer_front"] - s["R_outer_rear"])) / -W)
    return Equation(
        "1-2 (split)",
        "the split of the standing tripod's load (the paper's assumption after eq 10)",
        f"R_{{R2}} = {_tex(s['R_middle'])},\\quad R_{{L1}} = {_tex(s['R_outer_front'])},"
        f"\\quad R_{{L3}} = {_tex(s['R_outer_rear'])}",
        r"R_{RA}(t) \approx 2R_{LA}(t),\quad R_{LB}(t) \approx 2R_{RB}(t)",
        "approximation",
        "Solved from vertical force, roll and pitch balance of a static tripod (statically "
        "determinate): outer feet at lateral distance $w$ from the body's midline and "
        "fore-aft $x_f, x_r$, middle foot at $w_2$ on the other side and $x_m$, weight $W$ "
        "on the midline at $x = 0$. The 2:1 split is exact iff "
        f"$w_2 = {_tex(mid_half[0])}$ (then $R_{{R2}} = W/2$ whatever the fore-aft "
        f"positions) and ${_tex(equal_outer)} = 0$ (then $R_{{L1}} = R_{{L3}} = W/4$); with "
        "$w_2 = w$ the second reads $x_m = -(x_f + x_r)/2$. With the coxae evenly spaced "
        "fore-aft and all three feet of a group at the same stroke offset $X$, that holds only "
        "at mid-stroke ($X = 0$). In motion the legs' vertical inertial forces add a roll "
        "moment (each group has two legs on one side and one on the other), which a single "
        "vertical force equation cannot see; the model keeps the paper's split.",
    )


# --- the generated functions ----------------------------------------------------------------
def _param_guard() -> Guard:
    pos = sp.Min(
        *(P[n] for n in ("M_B", "m_1", "m_2", "m_3", "l_1", "l_2", "l_3", "T", "g", "h_0"))
    )
    return Guard(pos, 0.0, "p", "masses, link lengths, g, T and h_0 must be positive", True)


def _cpg_guard() -> Guard:
    c = P["cpg"]
    node = c * (c - 1) * (c - 2) * (c - 3)
    return Guard(
        1 - 1e12 * node**2,
        0.0,
        "p",
        "cpg must be 0 (Hopf), 1 (van der Pol), 2 (Rayleigh) or 3 (stick-slip)",
        True,
    )


def _rate_guard() -> Guard:
    return Guard(P["T"], 0.0, "p", "the stride period T must be positive", True)


def _friction_guards() -> tuple[Guard, ...]:
    """The regularised Stribeck law divides by ss_eps and ss_vs."""
    return tuple(
        Guard(P[n], 0.0, "p", f"{n} must be positive (stick-slip friction law)", True)
        for n in ("ss_eps", "ss_vs")
    )


def _reach_guard() -> Guard:
    margins = [reach_margin(*group_targets(g)) for g in GROUPS]
    return Guard(
        sp.Min(*margins, evaluate=False),
        0.0,
        "z",
        "foot target unreachable for the leg lengths (d outside (l_3-l_2, l_2+l_3))",
        True,
    )


def functions() -> tuple[FunctionSpec, ...]:
    """Every generated function of the tripod-contact model."""
    p = Input.vector("p", P_SYMBOLS, "SI", "parameter vector, order PARAM_NAMES")
    x = Input.vector(
        "x", Z[:2], "1", "normalised CPG state (position, velocity); cycle spans [-1, 1]^2"
    )
    z = Input.vector("z", Z, "1", "CPG states [q_A, w_A, q_B, w_B] of groups A and B")
    guards = (_param_guard(), _cpg_guard(), _reach_guard())
    fns = []
    docs = {
        "hopf": "Hopf CPG, α(1-r²)z + Jz, limit cycle r = 1.",
        "van_der_pol": "Van der Pol CPG, q'' - ε(1-q²)q' + q = 0.",
        "rayleigh": "Rayleigh CPG, q'' - ε(1-q'²)q' + q = 0.",
        "stick_slip": "Stick-slip CPG (mass-spring on a belt, Stribeck friction, tanh-smoothed).",
    }
    for o in OSCILLATORS:
        fns.append(
            FunctionSpec(
                f"cpg_{o}_rhs",
                docs[o] + " Physical-time rhs dz/dt = (P_0/T) f(z).",
                f"{CITE}, §3 (its CPGs, from its ref. [10]); standard form",
                (x, p),
                (Output.of("x_dot", physical_rhs(o, Z[:2]), "1/s", "dz/dt"),),
                (_rate_guard(), *(_friction_guards() if o == "stick_slip" else ())),
                notes=(
                    "Smooth regularisation: sgn(v_r) -> tanh(v_r/ss_eps); stiff for small ss_eps."
                    if o == "stick_slip"
                    else ""
                ),
            )
        )
    phis = []
    targets = []
    for g in GROUPS:
        X, h = group_targets(g)
        phis.append(inverse_kinematics(X, h))
        targets.append((X, h))
    fns.append(
        FunctionSpec(
            "leg_angles",
            "Joint angles (φ1, φ2, φ3) of groups A and B from the CPG states (rows A, B).",
            f"{CITE}, eq 3-4 (angles); assumed mapping + closed-form IK",
            (z, p),
            (
                Output.of(
                    "phi", sp.Matrix(phis), "rad", "[[φ1A, φ2A, φ3A], [φ1B, φ2B, φ3B]]", (2, 3)
                ),
                Output.of(
                    "foot", sp.Matrix(targets), "m", "foot targets [[X_A, h_A], [X_B, h_B]]", (2, 2)
                ),
            ),
            guards,
        )
    )
    ka, kb = group_kinematics("A"), group_kinematics("B")
    fns.append(
        FunctionSpec(
            "support_heights",
            "Support heights h_A, h_B (leg forward kinematics at the IK knee), y_C and the rule.",
            f"{CITE}, eq 3-5",
            (z, p),
            (
                Output.of("h", [ka["y"][0], kb["y"][0]], "m", "[h_A, h_B]"),
                Output.of("y_C", [body_height("y")], "m", "body height y_C (eq 5)"),
                Output.of(
                    "support_A",
                    [support_indicator()],
                    "1",
                    "1 while group A supports (h_A >= h_B), else 0",
                ),
            ),
            guards,
        )
    )
    fns.append(
        FunctionSpec(
            "mass_centre_kinematics",
            "Heights of body and link mass centres with exact rates and accelerations.",
            f"{CITE}, eq 5-10, chain rule through the CPG ODE",
            (z, p),
            (
                Output.of(
                    "y", mass_centre_heights("y"), "m", "[y_C, y_1A, y_2A, y_3A, y_1B, y_2B, y_3B]"
                ),
                Output.of("y_dot", mass_centre_heights("yd"), "m/s", "their rates (regular part)"),
                Output.of(
                    "y_ddot", mass_centre_heights("ydd"), "m/s^2", "accelerations (regular part)"
                ),
            ),
            guards,
            notes="Between support transfers; y_C's rate jumps at a transfer (see J).",
        )
    )
    fns.append(
        FunctionSpec(
            "reaction_forces",
            "Vertical ground reactions (regular part) and the support-transfer impulse.",
            f"{CITE}, eq 1-2 with R_RA = 2 R_LA, R_LB = 2 R_RB; impulse from eq 5's kink",
            (z, p),
            (
                Output.of("R", reactions(), "N", "[R_RA, R_LA, R_LB, R_RB] (swing group: 0)"),
                Output.of(
                    "R_total", [total_reaction()], "N", "sum of the standing tripod's reactions"
                ),
                Output.of(
                    "J", [transfer_impulse()], "N s", "impulse of a support transfer at this state"
                ),
            ),
            guards,
            notes="Unilateral contact (R >= 0) is not enforced.",
        )
    )
    u = Input.vector(
        "u", Z[:2], "1", "raw dimensionless stick-slip state (q, v = dq/ds), unit belt speed"
    )
    fns.append(
        FunctionSpec(
            "cpg_stick_slip_exact_slip",
            "Exact stick-slip CPG, slip arc (v_r = 1 - v > 0): u' and u'' in dimensionless time.",
            f"{CITE}, §3 (CPG): the limit ss_eps -> 0 of cpg_stick_slip_rhs; stick: u' = (1, 0)",
            (u, p),
            (
                Output.of("u_dot", stick_slip_slip_jet(Z[:2])[0], "1", "du/ds on the slip arc"),
                Output.of("u_ddot", stick_slip_slip_jet(Z[:2])[1], "1", "d²u/ds² on the arc"),
            ),
            (_friction_guards()[1],),
            notes=(
                "Non-smooth CPG: stick (v = 1) until q = f_s, then slip on this arc until "
                "v = 1 again, where the mass sticks if |q| < f_s; the switches are events."
            ),
        )
    )
    zd = Input.vector("z_dot", Z_DOT, "1/s", "dz/dt of groups A and B")
    zdd = Input.vector("z_ddot", Z_DDOT, "1/s^2", "d²z/dt² of groups A and B")
    moms, totals, rows = [], [], []
    for k, g in enumerate(GROUPS):
        mom, tot = momentum_and_reaction_given_support(g)
        moms.append(mom)
        totals.append(tot)
        rows.append([tot / 2, tot / 4, 0, 0] if k == 0 else [0, 0, tot / 2, tot / 4])
    fns.append(
        FunctionSpec(
            "reaction_forces_given_rates",
            "Vertical momentum and reactions (regular part) for given CPG rates, either group "
            "standing.",
            f"{CITE}, eq 1-2, 5-10 with R_RA = 2 R_LA, R_LB = 2 R_RB; rates given",
            (z, zd, zdd, p),
            (
                Output.of("P_y", moms, "N s", "vertical momentum [A standing, B standing]"),
                Output.of("R_total", totals, "N", "Σ R = M_tot g + dP_y/dt [A, B standing]"),
                Output.of(
                    "R",
                    sp.Matrix(rows),
                    "N",
                    "[R_RA, R_LA, R_LB, R_RB] with A standing (row 0), B standing (row 1)",
                    (2, 4),
                ),
            ),
            (_param_guard(), _reach_guard()),
            notes=(
                "For a CPG without a smooth rhs (the exact stick-slip): the impulse of a "
                "switch is the jump of P_y between the one-sided rates."
            ),
        )
    )
    return tuple(fns)


# --- findings: what the derivation and the study found (the equations document's end) -------
NOTES = (
    "**What is derived.** The four CPGs as first-order ODEs (`cpg_*_rhs`; there the stick-slip "
    "friction is regularised, sgn(v_r) → tanh(v_r/`ss_eps`), kept only as a check), the exact "
    "stick-slip CPG's slip arc (`cpg_stick_slip_exact_slip`: the limit ε → 0, Stribeck "
    "friction with v_r > 0), "
    "`leg_angles` (the mapping and closed-form inverse kinematics of the 3-link leg), "
    "`support_heights` (eq 3-5), `mass_centre_kinematics` and `reaction_forces` (eq 1-2, "
    "6-10), and `reaction_forces_given_rates` (the vertical momentum and the regular reaction "
    "for CPG rates the caller supplies, with either group standing: what a non-smooth CPG "
    "needs, and the jump of the momentum across any switch is its ground impulse). Every ÿ is "
    "exact, by the chain rule through the oscillator's own equations (no numerical "
    "differentiation), and the support transfer's impulse J = M_tot |ḣ_A − ḣ_B| is its own "
    "output. The parameter `cpg` (0 Hopf, 1 van der Pol, 2 Rayleigh, 3 stick-slip) selects the "
    "oscillator; the defaults are Table 1 plus the documented choices above.",
    "**Assumptions.** The paper's reference [10], which defines the CPGs and their mapping to "
    "the feet, is not available, so three things are documented assumptions: the CPG-to-foot "
    "mapping (the limit cycle normalised to [-1, 1]², the foot's stroke from the position and "
    "its lift from the velocity, group B half a period behind A; `foot_target`), the posture "
    "(D_0 = l_1 + l_2 = 97 mm, h_0 = 100 mm) and the oscillator constants. The stride is read "
    "as the body advance per period (`stride` = 60 mm; the foot stroke relative to the body "
    "is stride/2 = 30 mm at duty 1/2), so the paper's stated speeds, 30 and 60 mm/s at T = 2 s "
    "and 1 s, hold.",
    "**The stick-slip CPG, exact.** The study integrates it as the non-smooth system it is: "
    "stick (the mass rides the belt, v = 1, closed form) until the spring force reaches static "
    "friction (q = f_s), then slip (`cpg_stick_slip_exact_slip`) until v = 1 again, where the "
    "mass sticks (|q| < f_s); the switches are `solve_ivp` events and the cycle is exact after "
    "one slip (every slip starts at (f_s, 1)). With the default friction the stick lasts "
    "0.5136 of the period, longer than half: one group is always in stick, so y_C = h_0 "
    "throughout (the stance is exactly flat) and both tripods touch for 1.36 % of the period "
    "after each landing. Eq 5's rule h_A ≥ h_B ties there; the study gives the tie to the "
    "group that landed last, so the groups are treated alike and each transfer is a landing. "
    "The lift follows the CPG velocity, whose slope jumps where the belt catches the mass: "
    "the landing foot stops, an impulse (the jump of the vertical momentum), counted as the "
    "transfer's impulse; at the release the velocity is smooth (v' = 0 on both sides), so "
    "there is no impulse there, only a jump of the regular reaction. The regularised CPG "
    "tends to this one as ε → 0 (tested; ε = 0.02, 0.01, 0.005): its period, amplitude and "
    "regular reaction away from the switches at first order (errors about 7ε, 10ε, 10ε N), the "
    "momentum change across ±0.01 T around a transfer like ε^0.7 (1.1e-3 of 0.0716 N s at "
    "ε = 0.005). Its capture spike (−76, −181, −252 N) does not converge: with the creep, the "
    "landing group takes over a little above the standing one and is then stopped, a smoothed "
    "negative impulse that cancels most of the crossing's impulse (0.64 N s at ε = 0.01, "
    "against the exact net 0.088 N s); the exact system has neither.",
    "**Study** (`python -m studies.tripod_contact`, writes "
    "`out/tripod_contact_fig{2,3,4}.png`, `out/tripod_contact_summary.{csv,md}` and "
    "`out/tripod_contact_stick_slip_eps.md`; figures below). R_RA while group A stands: the "
    "regular part (impulses excluded; extremes over 4000 samples a stride and the one-sided "
    "limits at every switch), its overload (regular max / static), the net ground impulse at "
    "each transfer (A→B and B→A equal), lift-off if a regular reaction or an impulse is "
    "negative; the same numbers to the digits shown at event tolerances 1e-12 and 1e-10 "
    "(tested):\n\n"
    "| oscillator | T [s] | static [N] | mean [N] | regular min [N] | regular max [N] "
    "| overload | transfer impulse [N s] | lift-off |\n"
    "|---|---|---|---|---|---|---|---|---|\n"
    "| hopf | 2 | 19.2276 | 19.0429 | 18.9403 | 19.225 | 0.999864 | 0.369451 | no |\n"
    "| van_der_pol | 2 | 19.2276 | 19.0808 | 17.1671 | 20.226 | 1.05193 | 0.29382 | no |\n"
    "| rayleigh | 2 | 19.2276 | 19.0158 | 18.4599 | 19.577 | 1.01817 | 0.423809 | no |\n"
    "| stick_slip | 2 | 19.2276 | 19.1834 | 18.6485 | 19.5034 | 1.01434 | 0.0883675 | no |\n"
    "| hopf | 1 | 19.2276 | 18.4887 | 18.0784 | 19.2171 | 0.999456 | 0.738903 | no |\n"
    "| van_der_pol | 1 | 19.2276 | 18.6404 | 10.9857 | 23.2212 | 1.2077 | 0.58764 | no |\n"
    "| rayleigh | 1 | 19.2276 | 18.3803 | 16.1567 | 20.6253 | 1.07269 | 0.847619 | no |\n"
    "| stick_slip | 1 | 19.2276 | 19.0508 | 16.9111 | 20.3309 | 1.05738 | 0.176735 | no |",
    "Counting the impulses, the stride mean of the total reaction equals the weight "
    "(38.4552 N) to 1e-10 relative in every case (tested). No regular reaction and no impulse "
    "is negative: no lift-off. Halving the period doubles every impulse and quadruples every "
    "departure of the regular part from the static value (tested to 1e-6): the CPG rates "
    "scale as 1/T, the regular accelerations as 1/T². So Hopf's overload, below 1, falls "
    "(0.99986 to 0.99946) while every other one rises.",
    "**The ranking the numbers give.** By the transfer impulse, where most of the dynamic "
    "load is: stick-slip (0.088 / 0.177 N s at T = 2 / 1 s) far below van der Pol (0.29 / "
    "0.59), Hopf (0.37 / 0.74) and Rayleigh (0.42 / 0.85). By the regular part: Hopf flattest "
    "(its y_C is a concave cap between transfers, so its regular reaction never exceeds the "
    "static value: overload 0.9999 / 0.9995, swing 0.28 / 1.14 N), then stick-slip (1.014 / "
    "1.057, swing 0.86 / 3.42 N), Rayleigh (1.018 / 1.073) and van der Pol (1.052 / 1.208, "
    "swing 3.1 / 12.2 N). The body moves by 15 mm with Hopf, van der Pol and Rayleigh, and not "
    "at all with stick-slip.",
    "**Against the paper's words.** The paper finds the largest overloads with van der Pol and "
    "Rayleigh, the lowest fluctuations with stick-slip, larger overloads at the shorter period "
    "and only a slight overload for stick-slip there. The first and the third agree as they "
    "stand (at the shorter period every impulse doubles and every regular swing "
    "quadruples); the second and the fourth once the transfers are counted: stick-slip's body is "
    "flat (the paper's Fig. 2d) and its transfer impulse is a fifth to a third of the others', "
    "an impulse that a numerical double differentiation, as the paper's, turns into a spike "
    "of height about J/Δt (88 N for stick-slip against 294-424 N for the others at T = 2 s "
    "and Δt = 1 ms). By the regular part alone Hopf, not stick-slip, is the "
    "gentlest at both periods. These rankings rest on the assumed mapping and CPG "
    "constants, the part that cannot be checked without reference [10]. Stick-slip's place "
    "rests on its stick lasting more than half the period: with f_s = 2.5 instead of 3.03 "
    "(stick 0.44 of the period) the slips overlap, the transfer is a crossing (0.60 N s) and "
    "the landing group's capture falls inside its stance, a negative impulse (−0.46 N s at "
    "T = 2 s): lift-off, flagged (tested).",
    "![tripod contact, Fig. 2](../../docs/tripod_contact_fig2.png)\n"
    "![tripod contact, Fig. 3](../../docs/tripod_contact_fig3.png)\n"
    "![tripod contact, Fig. 4](../../docs/tripod_contact_fig4.png)",
)


def build() -> ModelSpec:
    """The tripod-contact model as the codegen sees it."""
    return ModelSpec(
        name=NAME,
        title=f"Hexapod tripod gait with CPG-driven legs: vertical ground reactions ({CITE})",
        reference=REFERENCE,
        frames=__doc__.split("\n\n")[1],
        params=PARAMS,
        functions=functions(),
        equations=equations(),
        notes=NOTES,
    )
