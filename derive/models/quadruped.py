"""Four-legged robot of Bennani & Giri (seed 002) by the natural orthogonal complement.

Frames. The single-leg mechanisms (``advance_*``) use the paper's leg frame: origin at the hip
O₁, fixed to the platform, x forward, z from the hip towards the hoof (down), y = z × x (right),
so gravity is ``+g e_z``; all twists are in these (inertial) axes. The angles follow from eq 29:
θ₂ about x (hip abduction), θ₃ about y' = R_x(θ₂) e_y (hip flexion), θ₄ about y' (knee); at
θ = 0 the leg hangs straight along +z. The whole floating-base robot (``mass_matrix`` ...) uses
the URDF convention: world z up, gravity ``-g e_z``, platform frame x forward, y left, z up, ZYX
Euler angles; its generalised velocities are the platform twist in platform axes
``ν = [u, v, w, p, q, r]`` (as in the hexapod paper) and then the 16 joint rates.

Everything is derived by :mod:`derive.mechanics.complement` from the bodies and joints; the
paper's printed T (eq 30-31), R_i (eq 3) and wrenches (eq 37) are typed into
:func:`printed_forms` only to be compared in the equations document and the tests.

Symbols in generated code (the paper's in brackets): ``th_2, th_3, th_4`` [θ₂, θ₃, θ₄],
``thd_*`` [θ̇], ``thdd_*`` [θ̈], ``C_2, C_3, C_4`` [C_i^m, the joint motor torques].
"""

from __future__ import annotations

from functools import cache

import sympy as sp

from derive.codegen.spec import (
    Equation,
    FunctionSpec,
    Guard,
    Input,
    LaneSplit,
    ModelSpec,
    Output,
    Param,
)
from derive.mechanics import (
    euler_rate_determinant,
    euler_rate_matrix,
    rotation_x,
    rotation_y,
    rotation_zyx,
    skew,
)
from derive.mechanics.complement import (
    Mechanism,
    Tree,
    actuation_matrix,
    close_chain,
    coriolis,
    friction_force,
    generalised_inertia,
    gravity_force,
    kinetic_energy,
    solve_small,
    twist_rate_matrix,
)
from derive.mechanics.spatial import BodyInertia, Link, Locals, crba, ldl_solve, rnea

NAME = "quadruped"
HADAMARD_GUARD = 1e-9  # det(I) / prod(diag I) below this: the inertia matrix is singular


# --- parameters -----------------------------------------------------------------------------
def _box(m: float, a: float, b: float, c: float) -> tuple[float, float, float]:
    """Principal inertias of a uniform a × b × c (x, y, z) box of mass m."""
    return (m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12)


def _cylinder_x(m: float, r: float, length: float) -> tuple[float, float, float]:
    """Principal inertias of a uniform solid cylinder of radius r along x."""
    side = m * (3 * r * r + length * length) / 12
    return (m * r * r / 2, side, side)


# No numbers are given in seed 002; these describe a small (≈13 kg) quadruped of uniform solids.
_ASSUMED = "assumed (seed 002 gives no numbers): small quadruped of uniform solids"
_HIP = (0.5, _cylinder_x(0.5, 0.04, 0.08), "uniform cylinder r 0.04 m, 0.08 m along x, 0.5 kg")
_UPPER = (1.0, _box(1.0, 0.04, 0.04, 0.25), "uniform 0.04 x 0.04 x 0.25 m bar, 1.0 kg")
_LOWER = (0.5, _box(0.5, 0.03, 0.03, 0.25), "uniform 0.03 x 0.03 x 0.25 m bar, 0.5 kg")
_HOOF = (0.1, _box(0.1, 0.08, 0.05, 0.02), "uniform 0.08 x 0.05 x 0.02 m block, 0.1 kg")
_S_SOURCE = "assumed: the robot less two support legs, G_s 0.45 m above the support hoof"
_PLATFORM = (8.0, _box(8.0, 0.60, 0.30, 0.10), "uniform 0.60 x 0.30 x 0.10 m box, 8.0 kg")


def _body_params(tag: str, label: str, solid) -> tuple[Param, ...]:
    m, inertia, what = solid
    out = [Param(f"m_{tag}", m, "kg", f"mass m_{tag} of {label}", f"{_ASSUMED}; {what}", "")]
    for axis, value in zip("xyz", inertia, strict=True):
        out.append(
            Param(
                f"I_{tag}{axis}",
                value,
                "kg m^2",
                f"principal inertia of {label} about its {axis} axis at G_{tag}",
                what,
                f"I_{{{tag}{axis}}}",
            )
        )
    return tuple(out)


PARAMS = (
    *_body_params("1", "the hip piece S_1 (G_1 on the hip axes)", _HIP),
    *_body_params("2", "the upper link S_2", _UPPER),
    Param("d_2", 0.125, "m", "d_2 = |O_1 G_2| (eq 29)", "mid-length of the 0.25 m bar", "d_2"),
    Param("l_12", 0.25, "m", "l_12 = |O_1 O_2|, hip to knee (eq 29)", _ASSUMED, "l_{12}"),
    *_body_params("3", "the lower link S_3", _LOWER),
    Param("d_3", 0.125, "m", "d_3 = |O_2 G_3| (eq 29)", "mid-length of the 0.25 m bar", "d_3"),
    Param("l_23", 0.25, "m", "l_23 = |O_2 O_3|, knee to hoof joint", _ASSUMED, "l_{23}"),
    *_body_params("4", "the hoof S_4", _HOOF),
    Param("d_4x", 0.01, "m", "x of G_4 - O_3 in hoof axes (eq 32)", _ASSUMED, "d_{4x}"),
    Param("d_4z", 0.01, "m", "z of G_4 - O_3 in hoof axes (eq 32)", _ASSUMED, "d_{4z}"),
    *_body_params("p", "the platform", _PLATFORM),
    Param("a_hip", 0.25, "m", "x of the hips from the platform origin", _ASSUMED, "a"),
    Param("b_hip", 0.15, "m", "|y| of the hips from the platform origin", _ASSUMED, "b"),
    Param("m_s", 15.0, "kg", "mass of the balanced system S (eq 33)", _S_SOURCE, "m_s"),
    Param(
        "I_sx",
        0.3,
        "kg m^2",
        "inertia of S about the x axis through G_s (eq 33)",
        _S_SOURCE,
        "I_{sx}",
    ),
    Param("a_s", 0.0, "m", "a of eq 34: y of G_s - O_{i+2} at θ = 0", _S_SOURCE, "a"),
    Param("b_s", -0.45, "m", "b of eq 34: z of G_s - O_{i+2} at θ = 0 (z down)", _S_SOURCE, "b"),
    Param(
        "s_prop",
        0.5,
        "m",
        "hoof-to-hoof distance of the two support legs in propelling (§4.4.4)",
        "assumed: 2 a_hip, the legs vertical at θ = 0",
        "s",
    ),
    Param(
        "f",
        0.01,
        "N m s/rad",
        "viscous friction coefficient f of every joint (eq 23, 37)",
        "assumed; 0 switches friction off",
        "f",
    ),
    Param("g", 9.81, "m/s^2", "gravitational acceleration", "standard value", "g"),
)
P = {prm.name: prm.symbol for prm in PARAMS}
P_SYMBOLS = tuple(prm.symbol for prm in PARAMS)


def _inertia(tag: str) -> sp.Matrix:
    return sp.diag(P[f"I_{tag}x"], P[f"I_{tag}y"], P[f"I_{tag}z"])


# --- the advance / preparation sequence (eq 28-31) ------------------------------------------
_R = {"real": True}
TH = sp.symbols("th_2:5", **_R)
THD = sp.symbols("thd_2:5", **_R)
THDD = sp.symbols("thdd_2:5", **_R)
TORQUE = sp.symbols("C_2:5", **_R)
LEG_GRAVITY = (0, 0, P["g"])  # leg frame: z from the hip to the hoof, down

LATEX_NAMES = {
    **{s: rf"\theta_{k}" for k, s in zip((2, 3, 4), TH, strict=True)},
    **{s: rf"\dot\theta_{k}" for k, s in zip((2, 3, 4), THD, strict=True)},
    **{s: rf"\ddot\theta_{k}" for k, s in zip((2, 3, 4), THDD, strict=True)},
    **{s: rf"C^m_{k}" for k, s in zip((2, 3, 4), TORQUE, strict=True)},
    sp.Symbol("th_hoof", **_R): r"\theta_{hoof}",
    sp.Symbol("th_s", **_R): r"\theta",
    **{prm.symbol: prm.latex for prm in PARAMS if prm.latex},
}


@cache
def advance() -> Mechanism:
    """The leg of Fig 3 as an open chain S_1, S_2, S_3 on the fixed platform (eq 28-29).

    S_1 (hip piece) turns by θ₂ about x with G_1 on the axis (t_1 = [0; Ω_1], eq 28); S_2 (upper
    link) by θ₃ about S_1's y axis at O_1, G_2 at d_2 along its z; S_3 (lower link) by θ₄ about
    S_2's y axis at the knee O_2 = l_12 e_z, G_3 at d_3 along its z. This reproduces eq 29.
    """
    tree = Tree(THD)
    hip = tree.add("hip", None, "x", TH[0], THD[0], (0, 0, 0), P["m_1"], _inertia("1"), (0, 0, 0))
    upper = tree.add(
        "upper", hip, "y", TH[1], THD[1], (0, 0, 0), P["m_2"], _inertia("2"), (0, 0, P["d_2"])
    )
    tree.add(
        "lower",
        upper,
        "y",
        TH[2],
        THD[2],
        (0, 0, P["l_12"]),
        P["m_3"],
        _inertia("3"),
        (0, 0, P["d_3"]),
        joint="knee",
    )
    return tree.mechanism()


@cache
def advance_twist_rates() -> sp.Matrix:
    """Ṫ by differentiation of T along θ̇ (eq 18)."""
    return twist_rate_matrix(advance())


@cache
def advance_inertia() -> sp.Matrix:
    """I = Tᵀ M T (eq 20)."""
    return generalised_inertia(advance())


@cache
def advance_coriolis_matrix() -> sp.Matrix:
    """C = Tᵀ M Ṫ + Tᵀ R M T with the corrected R_i (eq 21)."""
    return coriolis(advance(), advance_twist_rates())


def advance_gravity_force() -> sp.Matrix:
    """τᵍ = Tᵀ Tᵍ, Tᵢᵍ = [m_i g e_z; 0] (eq 24, 37 corrected: a force, z down)."""
    return gravity_force(advance(), LEG_GRAVITY)


def advance_friction_force() -> sp.Matrix:
    """τᶠ = Tᵀ Tᶠ for -f θ̇_j on every joint with its reaction (eq 23, 37)."""
    return friction_force(advance(), [P["f"]] * 3)


@cache
def advance_actuation() -> sp.Matrix:
    """B of τᵐ = Tᵀ Tᵐ = B C^m (eq 22); with the reactions on the parents it is the identity."""
    B = actuation_matrix(advance()).applyfunc(sp.trigsimp)
    if B != sp.eye(3):
        raise AssertionError(f"advance: B should be the identity, got {B}")
    return B


def advance_residual(theta_ddot, torque) -> sp.Matrix:
    """Eq 19 as ``I θ̈ + C θ̇ - τᶠ - τᵍ - B C^m`` (zero on solutions)."""
    return (
        advance_inertia() * sp.Matrix(theta_ddot)
        + advance_coriolis_matrix() * sp.Matrix(THD)
        - advance_friction_force()
        - advance_gravity_force()
        - advance_actuation() * sp.Matrix(torque)
    )


def advance_inverse_dynamics_expr() -> sp.Matrix:
    """C^m = I θ̈ + C θ̇ - τᶠ - τᵍ (eq 19, B = 1)."""
    return advance_residual(THDD, (0, 0, 0))


@cache
def advance_forward_dynamics_expr() -> tuple[sp.Matrix, sp.Expr]:
    """θ̈ = I⁻¹ (C^m + τᶠ + τᵍ - C θ̇) by an explicit LDLᵀ, and det I / Π I_kk for the guard."""
    rhs = -advance_residual((0, 0, 0), TORQUE)
    inertia = advance_inertia()
    qdd, det = solve_small(inertia, rhs)
    return qdd, det / (inertia[0, 0] * inertia[1, 1] * inertia[2, 2])


def advance_centres() -> sp.Matrix:
    """G_1, G_2, G_3 in the leg frame, one row a body (eq 29 for G_2, G_3)."""
    return sp.Matrix.hstack(*(b.centre for b in advance().bodies)).T


def advance_rotations() -> sp.Matrix:
    """R_1, R_2, R_3 (body to leg frame), one row a body, each row-major."""
    return sp.Matrix([list(b.rotation) for b in advance().bodies])


# --- hoof orientation (eq 32) and balancing (eq 33-34) ---------------------------------------
TH_HOOF = sp.Symbol("th_hoof", **_R)
THD_HOOF = sp.Symbol("thd_hoof", **_R)
TH_BAL = sp.Symbol("th_s", **_R)
THD_BAL = sp.Symbol("thd_s", **_R)


@cache
def hoof() -> Mechanism:
    """The hoof S_4 alone on its motorised y axis at the ankle O_3, the leg at rest (eq 32).

    The leg frame's axes are kept (the lower link vertical); ``G_4 - O_3 = R_y(θ)[d_4x, 0, d_4z]``
    with the offsets body-fixed, so at θ = 0 the twist is ``θ̇ [d_4z, 0, -d_4x, 0, 1, 0]``.
    """
    tree = Tree((THD_HOOF,))
    com = (P["d_4x"], 0, P["d_4z"])
    tree.add("hoof", None, "y", TH_HOOF, THD_HOOF, (0, 0, 0), P["m_4"], _inertia("4"), com)
    return tree.mechanism()


@cache
def balance() -> Mechanism:
    """The system S of Fig 4 as one rigid body turning by θ about x through O_{i+2} (eq 33-34).

    ``G_s - O_{i+2} = R_x(θ)[0, a, b]`` with a, b the θ = 0 (body-fixed) offsets; the other
    bodies of the two support legs are at rest. S's inertia is lumped (``m_s``, ``I_sx``; only
    the x axis matters for a rotation about x).
    """
    tree = Tree((THD_BAL,))
    inertia = sp.diag(P["I_sx"], 0, 0)
    com = (0, P["a_s"], P["b_s"])
    tree.add("system_s", None, "x", TH_BAL, THD_BAL, (0, 0, 0), P["m_s"], inertia, com)
    return tree.mechanism()


PROP_Q = sp.symbols("th_hoof_i th_knee_i th_hip_i th_hip_j th_knee_j", **_R)
PROP_QD = sp.symbols("thd_hoof_i thd_knee_i thd_hip_i thd_hip_j thd_knee_j", **_R)
JD_GUARD = 1e-6  # |det J_d| / (l_12 l_23) below this: the passive leg is stretched


@cache
def propelling() -> tuple[Mechanism, sp.Expr, sp.Matrix]:
    """Propelling (§4.4.4) as a planar closed chain: two support legs pinned at their hoofs.

    Fig 5 is not available, so the mechanism is re-derived from the text (AUDIT.md, eq 35):
    in the sagittal x-z plane of the leg frame (z down), the propelling leg i stands on its
    hoof at O: lower link (hoof joint θ_hoof_i about y), upper link (knee θ_knee_i), platform
    (hip θ_hip_i); the passive leg j hangs from the platform's other hip at ``-s_prop e_x``:
    upper link (θ_hip_j), lower link (θ_knee_j), its hoof pinned at ``(-s_prop, 0, 0)``. That
    closure is ``f(θ) = 0`` (eq 12, two rows), θᴵ = leg i's three motorised joints and
    θᴰ = (θ_hip_j, θ_knee_j). Hip pieces and the other two legs are left out (massless); at
    θ = 0 every link is vertical and the platform level.

    Returns the reduced mechanism, ``det J_d`` and f(θ).
    """
    a_h, h_k, k_h, p_ = PROP_Q[0], PROP_Q[1], PROP_Q[2], PROP_QD
    l12, l23, d2, d3 = P["l_12"], P["l_23"], P["d_2"], P["d_3"]
    s = P["s_prop"]
    tree = Tree(PROP_QD)
    low_i = tree.add(
        "lower_i", None, "y", a_h, p_[0], (0, 0, 0), P["m_3"], _inertia("3"), (0, 0, d3 - l23)
    )
    up_i = tree.add(
        "upper_i",
        low_i,
        "y",
        h_k,
        p_[1],
        (0, 0, -l23),
        P["m_2"],
        _inertia("2"),
        (0, 0, d2 - l12),
    )
    platform = tree.add(
        "platform", up_i, "y", k_h, p_[2], (0, 0, -l12), P["m_p"], _inertia("p"), (-s / 2, 0, 0)
    )
    up_j = tree.add(
        "upper_j", platform, "y", PROP_Q[3], p_[3], (-s, 0, 0), P["m_2"], _inertia("2"), (0, 0, d2)
    )
    low_j = tree.add(
        "lower_j", up_j, "y", PROP_Q[4], p_[4], (0, 0, l12), P["m_3"], _inertia("3"), (0, 0, d3)
    )
    b = tree.bodies[low_j]
    hoof_j = b.origin + b.rotation * sp.Matrix([0, 0, l23])
    f = sp.Matrix([hoof_j[0] + s, hoof_j[2]])
    mech, det = close_chain(tree.mechanism(), f, PROP_Q[3:], PROP_QD[3:])
    return mech, det, f


def mechanism_functions(
    prefix, mech, stems, doc, equations_t, actuated=None, guards=()
) -> tuple[FunctionSpec, ...]:
    """The per-mechanism set of the engine (T, Ṫθ̇, I, C, τᵍ, τᶠ, inverse, forward dynamics).

    ``stems`` = (acceleration, torque) symbol-name stems; gravity ``+g e_z`` (the leg frame);
    friction ``f`` on every joint with reactions; ``actuated``: indices of the motorised joints
    (default all, one per generalised velocity); ``guards`` are added to every function.
    """

    def _spec(name, summary, eqs, ins, outs, own=()):
        return FunctionSpec(name, summary, eqs, ins, outs, tuple(guards) + tuple(own))

    n = mech.dof
    angles = tuple(mech.coords)
    rates = tuple(mech.rates)
    accs = tuple(sp.Symbol(f"{stems[0]}_{k}", **_R) for k in range(n))
    torques = tuple(sp.Symbol(f"{stems[1]}_{k}", **_R) for k in range(n))
    theta = Input.vector("theta", angles, "rad", f"angles of the {doc} (θᴵ, then θᴰ if closed)")
    theta_dot = Input.vector("theta_dot", rates, "rad/s", "rates θ̇ᴵ")
    theta_ddot = Input.vector("theta_ddot", accs, "rad/s^2", "accelerations θ̈ᴵ")
    tau = Input.vector("tau", torques, "N m", "joint torques, with reactions")
    p = Input.vector("p", P_SYMBOLS, "SI", "parameter vector, order PARAM_NAMES")
    T = mech.T
    Td = twist_rate_matrix(mech)
    inertia = generalised_inertia(mech)
    C = coriolis(mech, Td)
    tau_g = gravity_force(mech, LEG_GRAVITY)
    tau_f = friction_force(mech, [P["f"]] * len(mech.joints))
    B = actuation_matrix(mech)
    if actuated is not None:
        B = B.extract(list(range(n)), list(actuated))
    qd = sp.Matrix(rates)
    residual = C * qd - tau_f - tau_g
    qdd, det = solve_small(inertia, B * sp.Matrix(torques) - residual)
    diag = sp.Mul(*(inertia[k, k] for k in range(n)))
    guard = Guard(
        det / diag if n > 1 else det,
        HADAMARD_GUARD,
        "theta",
        f"{prefix}: the generalised inertia I is singular at this theta (or these p)",
        positive=True,
    )
    rows = f"{6 * len(mech.bodies)} rows [V_G; Ω] a body, leg frame"
    functions = (
        _spec(
            f"{prefix}_T",
            f"Complement T of the {doc}: t = T θ̇.",
            equations_t,
            (theta, p),
            (Output.of("T", T, "m, 1", f"T, {rows}", T.shape),),
        ),
        _spec(
            f"{prefix}_T_dot",
            f"Ṫ θ̇ of the {doc}.",
            "eq 18",
            (theta, theta_dot, p),
            (Output.of("Tdot_qd", Td * qd, "m/s^2, rad/s^2", rows),),
        ),
        _spec(
            f"{prefix}_mass_matrix",
            f"Generalised inertia I = Tᵀ M T of the {doc}.",
            "eq 20",
            (theta, p),
            (Output.of("inertia", inertia, "kg m^2", "I(θ)", (n, n)),),
        ),
        _spec(
            f"{prefix}_coriolis",
            f"C = Tᵀ M Ṫ + Tᵀ R M T of the {doc} (corrected R_i).",
            "eq 21",
            (theta, theta_dot, p),
            (Output.of("C", C, "kg m^2/s", "C(θ, θ̇)", (n, n)),),
        ),
        _spec(
            f"{prefix}_gravity",
            f"τᵍ = Tᵀ Tᵍ of the {doc} (+g e_z, z down).",
            "eq 24, 37 (gravity as a force)",
            (theta, p),
            (Output.of("tau_g", tau_g, "N m", "τᵍ"),),
        ),
        _spec(
            f"{prefix}_friction",
            f"τᶠ = Tᵀ Tᶠ of the {doc}.",
            "eq 23, 37",
            (theta, theta_dot, p),
            (Output.of("tau_f", tau_f, "N m", "τᶠ"),),
        ),
        _spec(
            f"{prefix}_inverse_dynamics",
            f"Joint torques of the {doc}: B τ = I θ̈ + C θ̇ - τᶠ - τᵍ (B = 1 here).",
            "eq 19-24",
            (theta, theta_dot, theta_ddot, p),
            (Output.of("tau", inertia * sp.Matrix(accs) + residual, "N m", "τ"),),
        ),
        _spec(
            f"{prefix}_forward_dynamics",
            f"θ̈ = I⁻¹ (B τ + τᶠ + τᵍ - C θ̇) of the {doc}.",
            "eq 19-24",
            (theta, theta_dot, tau, p),
            (Output.of("theta_ddot", qdd, "rad/s^2", "θ̈ᴵ"),),
            (guard,),
        ),
    )
    return functions


def propelling_functions() -> tuple[FunctionSpec, ...]:
    """The closed-chain propelling mechanism's functions and its closure f(θ), guarded where
    J_d is singular (H = -J_d⁻¹ J_i undefined); the motorised joints are leg i's three."""
    mech, det, f = propelling()
    guard = Guard(
        det / (P["l_12"] * P["l_23"]),
        JD_GUARD,
        "theta",
        "propelling: J_d is singular (passive leg j stretched, theta[4] = th_knee_j at 0 or pi)"
        ": H = -J_d^-1 J_i of eq 15 is undefined",
    )
    theta = Input.vector(
        "theta", PROP_Q, "rad", "θᴵ (leg i: hoof, knee, hip) then θᴰ (leg j: hip, knee)"
    )
    p = Input.vector("p", P_SYMBOLS, "SI", "parameter vector, order PARAM_NAMES")
    closure = FunctionSpec(
        "propelling_closure",
        "Loop closure f(θ) of the propelling chain (zero on the mechanism).",
        "eq 12",
        (theta, p),
        (Output.of("f", f, "m", "hoof j minus its ground point, (x, z)"),),
    )
    return (
        *mechanism_functions(
            "propelling",
            mech,
            ("thdd_prop", "tau_prop"),
            "propelling sequence (closed chain)",
            "eq 11-17, 35 (re-derived)",
            actuated=(0, 1, 2),
            guards=(guard,),
        ),
        closure,
    )


# --- the whole floating-base robot (URDF convention: world z up) ----------------------------
LEGS = ("fl", "fr", "hl", "hr")  # front-left, front-right, hind-left, hind-right
HIP_SIGNS = {"fl": (1, 1), "fr": (1, -1), "hl": (-1, 1), "hr": (-1, -1)}
LEG_JOINTS = ("hip_x", "hip_y", "knee", "hoof")
JOINT_NAMES = tuple(f"{leg}_{j}" for leg in LEGS for j in LEG_JOINTS)
BASE_Q = sp.symbols("base_x base_y base_z roll pitch yaw", **_R)
Q_NAMES = ("x", "y", "z", "roll", "pitch", "yaw", *JOINT_NAMES)
V_NAMES = ("u", "v", "w", "p", "q", "r", *(f"{j}_dot" for j in JOINT_NAMES))
JOINTS = sp.symbols(JOINT_NAMES, **_R)
NU = sp.symbols("nu_u nu_v nu_w nu_p nu_q nu_r", **_R)
JOINT_RATES = tuple(sp.symbols([f"{j}_dot" for j in JOINT_NAMES], **_R))
NU_DOT = sp.symbols("nu_u_dot nu_v_dot nu_w_dot nu_p_dot nu_q_dot nu_r_dot", **_R)
JOINT_ACCS = tuple(sp.symbols([f"{j}_ddot" for j in JOINT_NAMES], **_R))
TAU_ALL = sp.symbols("tau_u tau_v tau_w tau_p tau_q tau_r", **_R) + tuple(
    sp.symbols([f"tau_{j}" for j in JOINT_NAMES], **_R)
)
Q_ALL = BASE_Q + JOINTS
V_ALL = NU + JOINT_RATES
WORLD_GRAVITY = (0, 0, -P["g"])


def robot_chain() -> tuple[tuple, ...]:
    """The tree of §4.1 in the URDF convention, one row a link, parents first.

    Rows are ``(link, parent link, axis, joint index, offset, body tag, mass centre)``: the
    joint ``JOINT_NAMES[index]`` at ``offset`` (parent axes) turns the link about ``axis``; the
    link carries the mass ``m_<tag>``, inertia ``I_<tag>`` about its centre, in link axes.
    Each leg hangs along -z of the platform from its hip at ``(±a_hip, ±b_hip, 0)``: hip_x
    about x, hip_y about y, knee about y at ``-l_12 e_z``, hoof about y at ``-l_23 e_z`` (the
    motorised axis of the spherical hoof joint; its two passive axes are locked).
    """
    rows = []
    for n, leg in enumerate(LEGS):
        sx, sy = HIP_SIGNS[leg]
        k = 4 * n
        rows += [
            (
                f"{leg}_hip",
                "platform",
                "x",
                k,
                (sx * P["a_hip"], sy * P["b_hip"], 0),
                "1",
                (0, 0, 0),
            ),
            (f"{leg}_upper", f"{leg}_hip", "y", k + 1, (0, 0, 0), "2", (0, 0, -P["d_2"])),
            (
                f"{leg}_lower",
                f"{leg}_upper",
                "y",
                k + 2,
                (0, 0, -P["l_12"]),
                "3",
                (0, 0, -P["d_3"]),
            ),
            (
                f"{leg}_hoof",
                f"{leg}_lower",
                "y",
                k + 3,
                (0, 0, -P["l_23"]),
                "4",
                (P["d_4x"], 0, -P["d_4z"]),
            ),
        ]
    return tuple(rows)


@cache
def robot() -> Mechanism:
    """The platform and four legs of §4.1 as one tree on a floating base (URDF convention).

    Components are taken in the platform frame F at the instant (so ``R_F = 1`` in the tree and
    ``frame_omega = [p, q, r]``): T, I and C then depend on the joint angles only, and the base
    pose enters through gravity alone. The links are :func:`robot_chain`'s. Relative to the
    paper's leg frame (y right, z down) the URDF leg frame is turned by π about x, so
    hip_x = θ₂, hip_y = -θ₃, knee = -θ₄.
    """
    tree = Tree(V_ALL)
    index = {
        "platform": tree.add_base(
            "platform", P["m_p"], _inertia("p"), (0, 0, 0), sp.eye(3), (0, 0, 0), NU[:3], NU[3:]
        )
    }
    for name, parent, axis, k, offset, tag, com in robot_chain():
        index[name] = tree.add(
            name,
            index[parent],
            axis,
            JOINTS[k],
            JOINT_RATES[k],
            offset,
            P[f"m_{tag}"],
            _inertia(tag),
            com,
            JOINT_NAMES[k],
        )
    return tree.mechanism(frame_omega=NU[3:])


def _link(row: tuple, parent: int | None, angle, rate, name=None, offset=None) -> Link:
    """A :func:`robot_chain` row as a :class:`Link` turning by ``angle``; ``name`` and
    ``offset`` replace the row's link name and joint offset when given."""
    row_name, _, axis, _, row_offset, tag, com = row
    return Link(
        row_name if name is None else name,
        parent,
        axis,
        angle,
        rate,
        tuple(row_offset if offset is None else offset),
        P[f"m_{tag}"],
        tuple(com),
        _inertia(tag),
    )


def robot_links() -> tuple[Link, ...]:
    """:func:`robot_chain` as the links of the spatial recursions (CRBA, RNEA)."""
    rows = robot_chain()
    order = [row[0] for row in rows]
    links = []
    for row in rows:
        parent = None if row[1] == "platform" else order.index(row[1])
        links.append(_link(row, parent, JOINTS[row[3]], JOINT_RATES[row[3]]))
    return tuple(links)


def robot_base() -> BodyInertia:
    """The platform's own inertia in its frame (its mass centre at the link origin)."""
    return BodyInertia.of(P["m_p"], (0, 0, 0), _inertia("p"))


def robot_gravity_in_base() -> sp.Matrix:
    """``R_Bᵀ (-g e_z)``: the world's gravity in platform axes (ZYX angles)."""
    return rotation_zyx(*BASE_Q[3:]).T * sp.Matrix(WORLD_GRAVITY)


def robot_mass_matrix_crba(loc: Locals) -> sp.Matrix:
    """M(q) by the composite-rigid-body recursion, its intermediates named in ``loc``.

    The same matrix as Tᵀ M T (eq 20; ``tests/test_quadruped.py`` proves it), in about a
    third of the operations: leg blocks of different legs are structurally zero and each
    composite inertia is formed once.
    """
    return crba(robot_base(), robot_links(), loc)


def robot_rnea(accelerations, loc: Locals) -> sp.Matrix:
    """τ = M v̇ + C v - τᵍ by the recursive Newton–Euler algorithm, intermediates in ``loc``."""
    return rnea(robot_base(), robot_links(), NU, accelerations, robot_gravity_in_base(), loc)


LEG_ANGLES = sp.symbols("th_1:5", **_R)  # one leg's hip_x, hip_y, knee, hoof
HIP_OFFSET = sp.symbols("h_x h_y", **_R)  # its hip on the platform, (h_x, h_y, 0)


def leg_mass_matrix_program() -> FunctionSpec:
    """One leg's part of M(q): the CRBA of a massless platform carrying one leg at ``h``.

    Its 10 × 10 matrix holds the leg's composite inertia seen by the base (block 0:6,0:6),
    the base-joint coupling (0:6, 6:10) and the leg's own block (6:10, 6:10). The legs differ
    only in their angles and hip offsets, so the whole robot's M is four copies of this
    program (SIMD lanes in the optimised C) plus the platform's own inertia.
    """
    leg = robot_chain()[:4]  # the front-left leg's rows: hip, upper, lower, hoof
    hip = (HIP_OFFSET[0], HIP_OFFSET[1], 0)
    links = [
        _link(
            row,
            None if j == 0 else j - 1,
            LEG_ANGLES[j],
            JOINT_RATES[j],
            name="leg_" + row[0].split("_", 1)[1],
            offset=hip if j == 0 else None,
        )
        for j, row in enumerate(leg)
    ]
    loc = Locals("w_")
    massless = BodyInertia.of(0, (0, 0, 0), sp.zeros(3, 3))
    M1 = crba(massless, links, loc)
    return FunctionSpec(
        "mass_matrix_leg",
        "One leg's part of the mass matrix (CRBA on a massless platform).",
        "eq 20",
        (
            Input.vector("theta", LEG_ANGLES, "rad", "the leg's joint angles"),
            Input.vector("hip", HIP_OFFSET, "m", "the hip's position on the platform"),
            Input.vector("p", P_SYMBOLS, "SI", "parameter vector, order PARAM_NAMES"),
        ),
        (Output.of("M1", M1, "SI", "the leg's part of M", (10, 10)),),
        locals=tuple(loc.items),
    )


def robot_mass_matrix_split() -> LaneSplit:
    """M(q) as :func:`leg_mass_matrix_program` in four lanes (the legs) plus the platform.

    M's base block is the platform's inertia plus the four legs' base blocks; leg ``i``'s
    coupling and joint blocks are its lane's; blocks of two different legs are zero.
    """
    prog = leg_mass_matrix_program()
    lanes = len(LEGS)
    n_out = prog.outputs[0].size  # the 10 x 10 of one leg on the platform, row-major
    y = tuple(tuple(sp.Symbol(f"y_{k}_{leg_i}") for leg_i in range(lanes)) for k in range(n_out))
    lane_args = []
    for n, leg in enumerate(LEGS):
        sx, sy = HIP_SIGNS[leg]
        lane_args.append((*JOINTS[4 * n : 4 * n + 4], sx * P["a_hip"], sy * P["b_hip"], *P_SYMBOLS))
    Mp = robot_base().matrix()
    n_v = len(V_ALL)
    M = sp.zeros(n_v, n_v)
    for i in range(6):
        for j in range(6):
            M[i, j] = Mp[i, j] + sum(y[10 * i + j][leg_i] for leg_i in range(lanes))
    for leg_i in range(lanes):
        for a in range(4):
            for i in range(6):
                M[i, 6 + 4 * leg_i + a] = y[10 * i + 6 + a][leg_i]
                M[6 + 4 * leg_i + a, i] = y[10 * (6 + a) + i][leg_i]
            for b in range(4):
                M[6 + 4 * leg_i + a, 6 + 4 * leg_i + b] = y[10 * (6 + a) + 6 + b][leg_i]
    return LaneSplit(prog, tuple(lane_args), y, tuple(M))


def robot_forward_dynamics(loc: Locals) -> sp.Matrix:
    """v̇ = M⁻¹ (τ - b(q, v)), ``b`` = RNEA at v̇ = 0 (= C v - τᵍ), M by CRBA, LDLᵀ solved.

    The elimination takes the joints leaf to root, then the base: branch-induced sparsity
    (Featherstone's LTL), so each leg's block is factored on its own.
    """
    bias = robot_rnea([0] * len(V_ALL), loc)
    M = robot_mass_matrix_crba(loc)
    n = len(V_ALL)
    order = [6 + j for j in reversed(range(n - 6))] + list(range(6))
    return ldl_solve(M, sp.Matrix(TAU_ALL) - bias, order, loc)


@cache
def robot_inertia() -> sp.Matrix:
    """M(q) = Tᵀ M T (eq 20) w.r.t. v = [ν; θ̇], 22 × 22."""
    return generalised_inertia(robot())


@cache
def robot_twist_rates() -> sp.Matrix:
    """Ṫ = Σ ∂T/∂θ_k θ̇_k + blkdiag(S(ω)) T, ω = [p, q, r] the platform's (eq 18)."""
    return twist_rate_matrix(robot())


@cache
def robot_coriolis() -> sp.Matrix:
    """C(q, v) = Tᵀ M Ṫ + Tᵀ R M T (eq 21), Ṫ with the platform frame's rotation."""
    return coriolis(robot(), robot_twist_rates())


@cache
def robot_gravity() -> sp.Matrix:
    """τᵍ = Tᵀ Tᵍ (eq 24): weights ``m_i R_Bᵀ (-g e_z)`` in platform axes."""
    return gravity_force(robot(), robot_gravity_in_base())


def robot_kinematics() -> sp.Matrix:
    """q̇ = blkdiag(R(Θ), T(Θ), 1) v (seed 000 eq 3-4, ZYX)."""
    roll, pitch, yaw = BASE_Q[3:]
    nu = sp.Matrix(NU)
    return sp.Matrix.vstack(
        rotation_zyx(roll, pitch, yaw) * nu[:3, :],
        euler_rate_matrix(roll, pitch, yaw) * nu[3:, :],
        sp.Matrix(JOINT_RATES),
    )


# --- the paper's printed forms, typed in for comparison only ---------------------------------
def printed_forms() -> dict[str, object]:
    """Seed 002's printed T (eq 30-31), R_i (eq 3) and wrenches (eq 37), as printed.

    ``A`` is eq 31's letter as printed; ``"31"`` reads it as the digit 4 (C3A = cos(θ₃+θ₄)).
    """
    t2, t3, t4 = TH
    d2, d3, l12 = P["d_2"], P["d_3"], P["l_12"]
    C2, S2, C3, S3 = sp.cos(t2), sp.sin(t2), sp.cos(t3), sp.sin(t3)
    A = sp.Symbol("A", real=True)

    def eq31(C3A, S3A):
        return {
            "b12": d2 * C3,
            "a22": -d2 * C3 * C2,
            "b22": d2 * S3 * S2,
            "b13": l12 * C3 + d3 * C3A,
            "c13": d3 * C3A,
            "a23": -l12 * C3 * C2 - d3 * C3A * C2,
            "b23": l12 * S3 * S2 + d3 * S3A * S2,
            "c23": d3 * S3A * S2,
            "a33": -l12 * C3 * S2 - d3 * C3A * S2,
            "b33": -l12 * S3 * C2 - d3 * S3A * C2,
            "c33": -d3 * S3A * C2,
        }

    as4 = eq31(sp.cos(t3 + t4), sp.sin(t3 + t4))
    literal = eq31(C3 * A, S3 * A)

    def eq30(e):
        return sp.Matrix(
            [
                [0, 0, 0],
                [0, 0, 0],
                [0, 0, 0],
                [0, 0, 0],
                [1, 0, 0],
                [0, 0, 0],
                [0, 0, 0],
                [0, e["b12"], 0],
                [e["a22"], e["b22"], 0],
                [1, 0, 0],
                [0, 1, 0],
                [0, e["b13"], e["c13"]],
                [e["a23"], e["b23"], e["c23"]],
                [e["a33"], e["b33"], e["c33"]],
                [1, 0, 0],
                [1, 1, 1],
                [0, 1, 1],
                [0, 0, 0],
            ]
        )

    return {"31": as4, "31 literal": literal, "30": eq30(as4), "A": A}


# Printed row k of eq 30 (0-based) -> (body, "V" or "W'", component); W' is Ω in the θ₂-rotated
# frame R_x(θ₂)ᵀ Ω. Rows 0 and 15 match nothing (AUDIT.md, eq 30).
EQ30_ROWS = {
    1: (0, "V", 0),
    2: (0, "V", 1),
    3: (0, "V", 2),
    4: (0, "W'", 0),
    5: (0, "W'", 1),
    6: (0, "W'", 2),
    7: (1, "V", 0),
    8: (1, "V", 1),
    9: (1, "W'", 0),
    10: (1, "W'", 1),
    11: (2, "V", 0),
    12: (2, "V", 1),
    13: (2, "V", 2),
    14: (2, "W'", 0),
    16: (2, "W'", 1),
    17: (2, "W'", 2),
}


def derived_eq30_rows() -> sp.Matrix:
    """The rows of the derived T that eq 30's printed rows hold, in the printed order."""
    T = advance().T
    back = rotation_x(TH[0]).T  # leg-frame components -> θ₂-rotated frame
    rows = []
    for k in sorted(EQ30_ROWS):
        body, kind, comp = EQ30_ROWS[k]
        block = (
            T[6 * body : 6 * body + 3, :]
            if kind == "V"
            else back * T[6 * body + 3 : 6 * body + 6, :]
        )
        rows.append(block[comp, :])
    return sp.Matrix.vstack(*rows)


def _tex(expr) -> str:
    return sp.latex(expr, symbol_names=LATEX_NAMES)


def _difference(e: sp.Expr) -> sp.Expr:
    """Cheap zero test first (trig expansion); what survives is trigsimp-ed and factored."""
    e = sp.expand(sp.expand_trig(e))
    return e if e == 0 else sp.factor(sp.trigsimp(e))


def _diff_matrix(a, b) -> sp.Matrix:
    return (sp.Matrix(a) - sp.Matrix(b)).applyfunc(_difference)


def _zero_or_tex(diff: sp.Matrix) -> str:
    if diff == sp.zeros(*diff.shape):
        return f"zero in all {diff.rows} × {diff.cols} entries (computed)"
    return f"$${_tex(diff)}$$"


def _compare(number, title, derived, printed, verdict, note) -> Equation:
    """An equations-document entry whose difference is computed, not asserted."""
    diff = _diff_matrix(derived, printed)
    same = diff == sp.zeros(*diff.shape)
    text = note if same else f"{note} Derived minus printed: $${_tex(diff)}$$"
    return Equation(
        number,
        title,
        _tex(derived),
        _tex(printed),
        "agrees" if same and not verdict else (verdict or "differs"),
        text,
    )


def _printed_R_coriolis() -> sp.Matrix:
    """C of eq 21 for the leg with the printed R_i = [[S(Ω_i), 0], [0, 0]] (eq 3 as printed)."""
    mech, Td = advance(), advance_twist_rates()
    out = sp.zeros(3, 3)
    for i, b in enumerate(mech.bodies):
        Ti, Mi = mech.body_T(i), b.mass_block()
        R_printed = sp.diag(skew(b.omega), sp.zeros(3, 3))
        out += Ti.T * Mi * Td[6 * i : 6 * i + 6, :] + Ti.T * R_printed * Mi * Ti
    return out


def equations() -> tuple[Equation, ...]:
    """The equations document of seed 002: each derived form beside the printed one."""
    pf = printed_forms()
    mech = advance()
    T = mech.T
    w = sp.Matrix(sp.symbols("omega_x omega_y omega_z", real=True))
    V = sp.Matrix(sp.symbols("V_x V_y V_z", real=True))
    m = sp.Symbol("m", positive=True)
    Ib = sp.diag(*sp.symbols("I_x I_y I_z", positive=True))
    Mi = sp.diag(m * sp.eye(3), Ib)
    R_fixed = sp.diag(sp.zeros(3, 3), skew(w))
    R_printed = sp.diag(skew(w), sp.zeros(3, 3))
    t_i = sp.Matrix.vstack(V, w)
    centres = advance_centres()
    eq29_printed = sp.Matrix(
        [
            [0, 0, 0],
            [
                P["d_2"] * sp.sin(TH[1]),
                -P["d_2"] * sp.sin(TH[0]) * sp.cos(TH[1]),
                P["d_2"] * sp.cos(TH[0]) * sp.cos(TH[1]),
            ],
            [
                P["l_12"] * sp.sin(TH[1]) + sp.sin(TH[1] + TH[2]) * P["d_3"],
                -P["l_12"] * sp.sin(TH[0]) * sp.cos(TH[1])
                - sp.sin(TH[0]) * sp.cos(TH[1] + TH[2]) * P["d_3"],
                P["l_12"] * sp.cos(TH[0]) * sp.cos(TH[1])
                + sp.cos(TH[0]) * sp.cos(TH[1] + TH[2]) * P["d_3"],
            ],
        ]
    )
    e31 = pf["31"]
    derived31 = {
        "b12": T[6, 1],
        "a22": T[7, 0],
        "b22": T[7, 1],
        "b13": T[12, 1],
        "c13": T[12, 2],
        "a23": T[13, 0],
        "b23": T[13, 1],
        "c23": T[13, 2],
        "a33": T[14, 0],
        "b33": T[14, 1],
        "c33": T[14, 2],
    }
    keys = list(derived31)
    d31 = sp.Matrix([derived31[k] for k in keys])
    printed30_matched = pf["30"].extract(sorted(EQ30_ROWS), [0, 1, 2])
    B = actuation_matrix(mech)
    B_no_reaction = sp.Matrix.hstack(
        *(mech.body_T(j.child).T * sp.Matrix.vstack(sp.zeros(3, 1), j.axis) for j in mech.joints)
    )
    tau_g_printed = sp.zeros(3, 1)
    for i, b in enumerate(mech.bodies):
        wrench = sp.Matrix.vstack(sp.zeros(3, 1), -b.mass * sp.Matrix(LEG_GRAVITY))
        tau_g_printed += mech.body_T(i).T * wrench
    C_diff = _diff_matrix(advance_coriolis_matrix(), _printed_R_coriolis())
    hoof_offset = rotation_y(TH_HOOF) * sp.Matrix([P["d_4x"], 0, P["d_4z"]])
    a, b, s, c = P["a_s"], P["b_s"], sp.sin(TH_BAL), sp.cos(TH_BAL)
    eq34 = [0, -a * s, -b * c, a * c, -b * s, 1, 0, 0]  # as printed
    return (
        _compare(
            "3 (R_i)",
            "velocity terms $R_i M_i t_i$ of one body, $t_i = [V_G; \\Omega]$",
            R_fixed * Mi * t_i,
            R_printed * Mi * t_i,
            "wrong",
            "Derived with $R_i = [[0, 0], [0, \\tilde w_i]]$, which gives Euler's gyroscopic "
            "moment $\\Omega \\times I_i \\Omega$ and no term in Newton's equation (the "
            "mass-centre momentum $m V_G$ changes only by the applied forces). The printed "
            "$[[\\tilde w_i, 0], [0, 0]]$ adds $m\\,\\Omega\\times V_G$ to the force rows "
            "and drops the gyroscopic moment (it is Angeles-Lee's $W$ for the ordering "
            "$[\\omega; \\dot c]$).",
        ),
        _compare(
            "29",
            "mass centres $G_1, G_2, G_3$ in the leg frame (rows), from the joint chain",
            centres,
            eq29_printed,
            "",
            "Equal: the chain hip (θ₂ about x), hip flexion (θ₃ about $y'$), knee (θ₄ about "
            "$y'$) reproduces eq 29, so z points from the hip to the hoof (down) and gravity "
            "is $+g e_z$ in the leg frame. ($i_{ij}$ of the text is $l_{ij}$.)",
        ),
        Equation(
            "28",
            "twists $t_i = [V_{G_i}; \\Omega_i]$ of the advance sequence",
            _tex(sp.Matrix.hstack(*(b.omega for b in mech.bodies))),
            r"\Omega_1 = \dot\theta_2,\ \Omega_2 = \dot\theta_2 + \dot\theta_3,\ "
            r"\Omega_3 = \dot\theta_3 + \theta_4 + \dot\theta_2",
            "typo",
            "Derived: the columns are $\\Omega_1, \\Omega_2, \\Omega_3$ in the leg frame. The "
            "printed scalar sums add rates about different axes ($e_x$ and "
            "$e_{y'} = R_x(\\theta_2) e_y$) and $t_3$ has $\\theta_4$ for $\\dot\\theta_4$.",
        ),
        _compare(
            "31",
            "entries of T (eq 31) with the printed letter A read as the digit 4",
            d31,
            sp.Matrix([e31[k] for k in keys]),
            "garbled",
            "Rows: " + ", ".join(keys) + ". With $C3A = \\cos(\\theta_3+\\theta_4)$, "
            "$S3A = \\sin(\\theta_3+\\theta_4)$ every printed entry equals the derivative "
            "of eq 29; the literal product $C_3 A$ is impossible (it differs by "
            f"$${_tex(_diff_matrix(d31, sp.Matrix([pf['31 literal'][k] for k in keys]))[4])}$$ "
            "in $c_{13}$ alone for any constant $A$). Eq 31 omits the z row of $V_{G_2}$: "
            f"$a_{{32}} = {_tex(T[8, 0])}$, $b_{{32}} = {_tex(T[8, 1])}$.",
        ),
        Equation(
            "30",
            "the complement T (18 × 3) of the advance sequence, rows $[V_{G_i}; \\Omega_i]$",
            _tex(T),
            _tex(pf["30"]),
            "garbled",
            "Derived in the leg frame (inertial). The printed 18 rows hold an extra leading "
            "zero row and a spurious row $[1\\ 1\\ 1]$ (row 16, the scalar sum of eq 28), lack "
            "the rows $V_{G_2,z}$ and $\\Omega_{2,z}$, and give $\\Omega_i$ in the θ₂-rotated "
            "frame $R_x(\\theta_2)^T\\Omega_i$. The 16 other printed rows (31 read with A = 4) "
            "matched to the derived rows (`EQ30_ROWS`), derived minus printed: "
            f"{_zero_or_tex(_diff_matrix(derived_eq30_rows(), printed30_matched))}. "
            "If $\\Omega$ is taken in that rotating frame, $M_i$ and $R_i$ must change too; "
            "legdyn keeps inertial components throughout.",
        ),
        Equation(
            "21",
            "C of the leg with the corrected R_i minus C with the printed R_i",
            _tex(C_diff),
            "C = T^T M \\dot T + T^T R M T",
            "wrong",
            "The printed $R_i$ changes C by the matrix shown ($C_{derived} - C_{printed}$); only "
            "the corrected $R_i$ gives $\\dot I - 2C$ skew-symmetric (tests/test_quadruped.py).",
        ),
        _compare(
            "22, 37 (τᵐ)",
            "generalised motor action $\\tau^m = T^T T^m$, torques with their reactions",
            B * sp.Matrix(TORQUE),
            B_no_reaction * sp.Matrix(TORQUE),
            "gap",
            "Derived with $+C_j e_j$ on the child and $-C_j e_j$ on the parent; the printed "
            "wrench $[0; C_i^m]$ on each link without the reaction (shown) lets the knee "
            "torque leak into the hip-flexion row.",
        ),
        _compare(
            "24, 37 (τᵍ)",
            "generalised gravity $\\tau^g = T^T T^g$",
            advance_gravity_force(),
            tau_g_printed,
            "wrong",
            "Derived with the force wrench $T_i^g = [m_i g e_z; 0]$ (z down in the leg "
            "frame). The printed $[0; -m_i g]$ puts the weight in the moment slot (shown: "
            "$T^T [0; -m_i g e_z]$).",
        ),
        _compare(
            "32",
            "hoof orientation: T of the hoof on its y axis, in the current offset "
            "$d_4 = G_4 - O_4 = R_y(\\theta)[d_{4x}, 0, d_{4z}]$",
            hoof().T,
            sp.Matrix([-hoof_offset[2], 0, hoof_offset[0], 0, 1, 0]),
            "convention",
            "For a right-handed rotation about +y, $V = \\dot\\theta\\, e_y \\times d_4 = "
            "\\dot\\theta [d_{4z}, 0, -d_{4x}]$. The printed $[-d_{4z}, 0, d_{4x}]$ holds iff "
            "$d_4 := O_4 - G_4$ or the hoof angle is taken about $-y$.",
        ),
        _compare(
            "33, 34",
            "balancing: T of the system S turning about x through $O_{i+2}$",
            balance().T,
            sp.Matrix([eq34[0], eq34[1] + eq34[2], eq34[3] + eq34[4], eq34[5], eq34[6], eq34[7]]),
            "garbled",
            "The printed 8 entries are the 6 of T with the binomials split: printed minus "
            "derived is computed after joining entries 2+3 and 4+5. Exact only if $a, b$ are "
            "the θ = 0 (body-fixed) offsets; with the current offsets defined after eq 34 the "
            "twist is $\\dot\\theta [0, -b, a, 1, 0, 0]$. Eq 33 lacks the dots on "
            "$y_{G_s}, z_{G_s}$.",
        ),
        Equation(
            "35, 36",
            "propelling: a closed chain, re-derived (Fig 5 not available)",
            _tex(propelling()[2]),
            "T = (d_{i+1}C(\\theta_{i+1}+\\theta_s)\\ \\ldots\\ ll\\,S\\theta_s\\ \\ldots)^T,"
            "\\quad ll = \\sqrt{(x_{i+2}-x_i)^2 + (z_{i+2}-z_i)^2}",
            "inconsistent",
            "Derived: the loop closure $f(\\theta) = 0$ shown (hoof of the passive leg j on its "
            "ground point) with θᴵ = the propelling leg's hoof, knee and hip angles and θᴰ = leg "
            "j's hip and knee; `propelling_T` is $Q_i + Q_d H$, $H = -J_d^{-1} J_i$ (guarded "
            "where $\\det J_d = 0$, leg j stretched). The printed T is not comparable term by "
            "term: its V rows describe a link of absolute angle $\\theta_{i+1}+\\theta_s$ about "
            "a fixed pivot, which implies $\\Omega = -(\\dot\\theta_{i+1}+\\dot\\theta_s) e_y$, "
            "but its Ω row is (1, 0); $ll$ is a lever arm only for a point at the hip.",
        ),
        Equation(
            "17",
            "closed chains: $T = Q_i + Q_d H$, $H = -J_d^{-1} J_i$",
            "T = Q_i + Q_d H,\\quad Q = (Q_i\\ Q_d)",
            "T = (Q_i + Q_d H)\\dot\\theta^I,\\quad Q = (Q_i\\ Q_d)^T",
            "typo",
            "Implemented in `derive.mechanics.complement.close_chain`: the printed trailing "
            "$\\dot\\theta^I$ and the transpose of Q are slips (T is a matrix, Q a block row).",
        ),
    )


# --- the generated functions ----------------------------------------------------------------
def advance_functions() -> tuple[FunctionSpec, ...]:
    """The generated functions of the advance / preparation sequence (eq 28-31)."""
    theta = Input.vector("theta", TH, "rad", "joint angles [θ₂, θ₃, θ₄] (hip x, hip y', knee y')")
    theta_dot = Input.vector("theta_dot", THD, "rad/s", "joint rates θ̇ᴵ")
    theta_ddot = Input.vector("theta_ddot", THDD, "rad/s^2", "joint accelerations θ̈ᴵ")
    torque = Input.vector(
        "tau", TORQUE, "N m", "motor torques [C_2, C_3, C_4] (eq 37), with reactions"
    )
    p = Input.vector("p", P_SYMBOLS, "SI", "parameter vector, order PARAM_NAMES")
    T = advance().T
    qdd, hadamard = advance_forward_dynamics_expr()
    guard = Guard(
        hadamard,
        HADAMARD_GUARD,
        "theta",
        "advance: the generalised inertia I is singular at this theta (det I / prod diag I ~ 0)",
        positive=True,
    )
    rows = "rows [V_G1; Ω_1; V_G2; Ω_2; V_G3; Ω_3] in the leg frame"
    return (
        FunctionSpec(
            "advance_T",
            "Complement T of the advance sequence: t = T θ̇.",
            "eq 11, 28-31 (corrected)",
            (theta, p),
            (Output.of("T", T, "m, 1", f"T (18×3), {rows}", (18, 3)),),
        ),
        FunctionSpec(
            "advance_T_dot",
            "Ṫ θ̇ of the advance sequence (velocity-product twist rates).",
            "eq 18",
            (theta, theta_dot, p),
            (Output.of("Tdot_qd", advance_twist_rates() * sp.Matrix(THD), "m/s^2, rad/s^2", rows),),
        ),
        FunctionSpec(
            "advance_twists",
            "Twists t = T θ̇ of the three bodies.",
            "eq 11, 28",
            (theta, theta_dot, p),
            (Output.of("t", T * sp.Matrix(THD), "m/s, rad/s", rows),),
        ),
        FunctionSpec(
            "advance_centres",
            "Mass centres G_1, G_2, G_3 in the leg frame (one row a body).",
            "eq 29",
            (theta, p),
            (Output.of("G", advance_centres(), "m", "G_i, one row a body", (3, 3)),),
        ),
        FunctionSpec(
            "advance_rotations",
            "Body-to-leg-frame rotations R_1, R_2, R_3 (one row a body, row-major).",
            "eq 3 (R_i of M_i), 29",
            (theta,),
            (Output.of("R", advance_rotations(), "1", "R_i row-major, one row a body", (3, 9)),),
        ),
        FunctionSpec(
            "advance_mass_matrix",
            "Generalised inertia I = Tᵀ M T of the advance sequence.",
            "eq 20",
            (theta, p),
            (Output.of("inertia", advance_inertia(), "kg m^2", "I(θ), symmetric", (3, 3)),),
        ),
        FunctionSpec(
            "advance_coriolis",
            "Centrifugal and Coriolis matrix C = Tᵀ M Ṫ + Tᵀ R M T (corrected R_i).",
            "eq 21 (R_i of eq 3 corrected)",
            (theta, theta_dot, p),
            (Output.of("C", advance_coriolis_matrix(), "kg m^2/s", "C(θ, θ̇)", (3, 3)),),
        ),
        FunctionSpec(
            "advance_gravity",
            "Generalised gravity action τᵍ = Tᵀ Tᵍ (gravity +g e_z, z down).",
            "eq 24, 37 (gravity as a force)",
            (theta, p),
            (Output.of("tau_g", advance_gravity_force(), "N m", "τᵍ"),),
        ),
        FunctionSpec(
            "advance_friction",
            "Generalised viscous friction τᶠ = Tᵀ Tᶠ = -f θ̇.",
            "eq 23, 37 (with reactions)",
            (theta, theta_dot, p),
            (Output.of("tau_f", advance_friction_force(), "N m", "τᶠ"),),
        ),
        FunctionSpec(
            "advance_inverse_dynamics",
            "Motor torques C^m = I θ̈ + C θ̇ - τᶠ - τᵍ of the advance sequence.",
            "eq 19-24",
            (theta, theta_dot, theta_ddot, p),
            (Output.of("tau", advance_inverse_dynamics_expr(), "N m", "[C_2, C_3, C_4]"),),
        ),
        FunctionSpec(
            "advance_forward_dynamics",
            "Joint accelerations θ̈ = I⁻¹ (C^m + τᶠ + τᵍ - C θ̇), explicit LDLᵀ.",
            "eq 19-24",
            (theta, theta_dot, torque, p),
            (Output.of("theta_ddot", qdd, "rad/s^2", "θ̈ᴵ"),),
            (guard,),
            notes="Raises where det I / (I_11 I_22 I_33) <= 1e-9 (I singular).",
        ),
        FunctionSpec(
            "advance_kinetic_energy",
            "Kinetic energy Σ ½ (m V_G·V_G + Ω·I Ω), body by body.",
            "nomenclature, eq 20",
            (theta, theta_dot, p),
            (Output.of("E_k", [kinetic_energy(advance())], "J", "kinetic energy"),),
        ),
    )


def robot_functions() -> tuple[FunctionSpec, ...]:
    """The whole-robot functions (plain names): the model a user hands to an optimiser."""
    q = Input.vector(
        "q", Q_ALL, "m, rad", "q = [x, y, z, roll, pitch, yaw, 16 joint angles], Q_NAMES"
    )
    v = Input.vector(
        "v", V_ALL, "m/s, rad/s", "v = [u, v, w, p, q, r] in platform axes, joint rates"
    )
    vdot = Input.vector("vdot", NU_DOT + JOINT_ACCS, "m/s^2, rad/s^2", "v̇")
    p = Input.vector("p", P_SYMBOLS, "SI", "parameter vector, order PARAM_NAMES")
    pitch = Guard(
        euler_rate_determinant(*BASE_Q[3:]),
        1e-9,
        "q",
        "pitch (q[4]) is at +-90 deg: the Euler-rate matrix T(Theta) is singular",
    )
    n = len(V_ALL)
    m_loc, id_loc, fd_loc = Locals("w_"), Locals("w_"), Locals("w_")
    M = robot_mass_matrix_crba(m_loc)
    tau_id = robot_rnea(NU_DOT + JOINT_ACCS, id_loc)
    vdot_fd = robot_forward_dynamics(fd_loc)
    tau = Input.vector("tau", TAU_ALL, "N, N m", "generalised force: base wrench, joint torques")
    positive = tuple(
        Guard(prm.symbol, 0.0, "p", f"{prm.name} (p[{k}]) must be > 0 (M(q) is then SPD)", True)
        for k, prm in enumerate(PARAMS)
        if prm.name[:2] in ("m_", "I_") and prm.name[2] in "p1234"
    )
    return (
        FunctionSpec(
            "mass_matrix",
            "Mass matrix M(q) of the floating-base robot w.r.t. v, by the composite-rigid-body "
            "recursion (equal to eq 20's Tᵀ M T).",
            "eq 20",
            (q, p),
            (Output.of("M", M, "kg, kg m, kg m^2", "M(q), symmetric", (n, n)),),
            locals=tuple(m_loc.items),
            split=robot_mass_matrix_split(),
        ),
        FunctionSpec(
            "coriolis",
            "Coriolis and centrifugal matrix C(q, v) = Tᵀ M Ṫ + Tᵀ R M T (corrected R_i).",
            "eq 21",
            (q, v, p),
            (Output.of("C", robot_coriolis(), "SI", "C(q, v)", (n, n)),),
        ),
        FunctionSpec(
            "gravity",
            "Generalised gravity force τᵍ = Tᵀ Tᵍ (world z up): M v̇ + C v = τ + τᵍ.",
            "eq 24",
            (q, p),
            (Output.of("tau_g", robot_gravity(), "N, N m", "τᵍ"),),
        ),
        FunctionSpec(
            "friction",
            "Viscous joint friction τᶠ = -f θ̇ (zero on the platform rows).",
            "eq 23, 37",
            (v, p),
            (Output.of("tau_f", [0] * 6 + [-P["f"] * r for r in JOINT_RATES], "N m", "τᶠ"),),
        ),
        FunctionSpec(
            "inverse_dynamics",
            "Generalised force τ = M v̇ + C v - τᵍ (friction not included), by the recursive "
            "Newton–Euler algorithm (equal to eq 19-24's body-by-body form).",
            "eq 19-24",
            (q, v, vdot, p),
            (Output.of("tau", tau_id, "N, N m", "τ"),),
            locals=tuple(id_loc.items),
        ),
        FunctionSpec(
            "forward_dynamics",
            "Generalised acceleration v̇ = M⁻¹ (τ + τᵍ - C v) (friction not included): M by "
            "CRBA, C v - τᵍ by RNEA at v̇ = 0, an LDLᵀ solve leaf to root.",
            "eq 19-24",
            (q, v, tau, p),
            (Output.of("vdot", vdot_fd, "m/s^2, rad/s^2", "v̇"),),
            positive,
            locals=tuple(fd_loc.items),
        ),
        FunctionSpec(
            "kinematics",
            "Configuration rate q̇ = blkdiag(R(Θ), T(Θ), 1) v.",
            "seed 000 eq 3-4",
            (q, v),
            (Output.of("q_dot", robot_kinematics(), "m/s, rad/s", "q̇"),),
            (pitch,),
        ),
    )


# --- URDF export (the same robot for Pinocchio, MuJoCo, Drake) ------------------------------
URDF_AXES = {"x": "1 0 0", "y": "0 1 0", "z": "0 0 1"}
URDF_LIMIT = '<limit lower="-3.14159" upper="3.14159" effort="100" velocity="30"/>'


def urdf(**overrides: float) -> str:
    """The floating-base robot as URDF text: the platform is the root link, then the links of
    :func:`robot_chain` (the tree the generated functions are derived from), joints as Q_NAMES.

    Parameters are the defaults with ``overrides`` by name (unknown names raise ``KeyError``).
    Joint limits are not part of the model (±π, 100 N m, 30 rad/s are placeholders).
    """
    values = {prm.name: float(prm.default) for prm in PARAMS}
    for key, value in overrides.items():
        if key not in values:
            raise KeyError(f"unknown parameter {key!r}")
        values[key] = float(value)
    v = values
    subs = {P[name]: value for name, value in v.items()}

    def at(xyz) -> tuple[float, ...]:
        return tuple(float(sp.sympify(c).xreplace(subs)) for c in xyz)

    def num(x: float) -> str:
        return repr(float(x))

    def link(name: str, tag: str, com: tuple[float, float, float]) -> str:
        ixx, iyy, izz = (num(v[f"I_{tag}{a}"]) for a in "xyz")
        xyz = " ".join(num(c) for c in com)
        return (
            f'  <link name="{name}">\n    <inertial>\n      <origin xyz="{xyz}" rpy="0 0 0"/>\n'
            f'      <mass value="{num(v[f"m_{tag}"])}"/>\n'
            f'      <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/>\n'
            "    </inertial>\n  </link>\n"
        )

    def joint(name: str, parent: str, child: str, xyz, axis: str) -> str:
        origin = " ".join(num(c) for c in xyz)
        return (
            f'  <joint name="{name}" type="revolute">\n    <parent link="{parent}"/>\n'
            f'    <child link="{child}"/>\n    <origin xyz="{origin}" rpy="0 0 0"/>\n'
            f'    <axis xyz="{axis}"/>\n    {URDF_LIMIT}\n  </joint>\n'
        )

    out = ['<?xml version="1.0"?>\n', f'<robot name="{NAME}">\n']
    out.append(link("platform", "p", (0.0, 0.0, 0.0)))
    for name, parent, axis, k, offset, tag, com in robot_chain():
        out.append(link(name, tag, at(com)))
        out.append(joint(JOINT_NAMES[k], parent, name, at(offset), URDF_AXES[axis]))
    out.append("</robot>\n")
    return "".join(out)


def build() -> ModelSpec:
    """The quadruped model as the codegen sees it."""
    return ModelSpec(
        name=NAME,
        title="Four-legged robot by the natural orthogonal complement (Bennani & Giri)",
        source="seeds/002_1018192ad3812ec2.txt",
        frames=__doc__.split("\n\n")[1],
        params=PARAMS,
        functions=robot_functions()
        + advance_functions()
        + mechanism_functions(
            "hoof", hoof(), ("thdd_hoof", "tau_hoof"), "hoof orientation sequence", "eq 11, 32"
        )
        + mechanism_functions(
            "balance", balance(), ("thdd_s", "tau_s"), "balancing sequence", "eq 11, 33-34"
        )
        + propelling_functions(),
        q_names=Q_NAMES,
        v_names=V_NAMES,
        notes=(
            "Whole robot: q order (Q_NAMES) = "
            + ", ".join(Q_NAMES)
            + "; v order (V_NAMES) = "
            + ", ".join(V_NAMES)
            + ". Joint names equal the URDF's: "
            "`python -m derive urdf quadruped [--param NAME=VALUE]` prints it.",
            "Whole robot: `mass_matrix`, `inverse_dynamics` and `forward_dynamics` come from "
            "the spatial recursions of `derive/mechanics/spatial.py` (CRBA, RNEA, an LDLᵀ solve "
            "leaf to root) as named intermediates; `coriolis` and `gravity` from the NOC engine "
            "(eq 21, 24). The tests prove CRBA = Tᵀ M T and RNEA = M v̇ + C v - τᵍ, and compare "
            "all with Pinocchio through the URDF.",
        ),
        equations=equations(),
    )
