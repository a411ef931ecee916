"""The movement sequences of the walking gait as mechanisms of the complement engine.

Advance / preparation (eq 28-31): the leg S_1, S_2, S_3 on the fixed platform; hoof orientation
(eq 32): the hoof alone on its motorised axis; balancing (eq 33-34): the system S turning about
x through a support hoof; propelling (§4.4.4, eq 35-36 re-derived): two support legs and the
platform as a closed planar chain. All in the paper's leg frame (z from the hip to the hoof,
down; gravity ``+g e_z``).
"""

from __future__ import annotations

from functools import cache

import sympy as sp

from derive.mechanics.complement import (
    Mechanism,
    Tree,
    actuation_matrix,
    close_chain,
    coriolis,
    friction_force,
    generalised_inertia,
    gravity_force,
    solve_small,
    twist_rate_matrix,
)
from derive.models.quadruped.parameters import P, inertia_of

_R = {"real": True}
TH = sp.symbols("th_2:5", **_R)
THD = sp.symbols("thd_2:5", **_R)
THDD = sp.symbols("thdd_2:5", **_R)
TORQUE = sp.symbols("C_2:5", **_R)
LEG_GRAVITY = (0, 0, P["g"])  # leg frame: z from the hip to the hoof, down


@cache
def advance() -> Mechanism:
    """The leg of Fig 3 as an open chain S_1, S_2, S_3 on the fixed platform (eq 28-29).

    S_1 (hip piece) turns by θ₂ about x with G_1 on the axis (t_1 = [0; Ω_1], eq 28); S_2 (upper
    link) by θ₃ about S_1's y axis at O_1, G_2 at d_2 along its z; S_3 (lower link) by θ₄ about
    S_2's y axis at the knee O_2 = l_12 e_z, G_3 at d_3 along its z. This reproduces eq 29.
    """
    tree = Tree(THD)
    hip = tree.add("hip", None, "x", TH[0], THD[0], (0, 0, 0), P["m_1"], inertia_of("1"), (0, 0, 0))
    upper = tree.add(
        "upper", hip, "y", TH[1], THD[1], (0, 0, 0), P["m_2"], inertia_of("2"), (0, 0, P["d_2"])
    )
    tree.add(
        "lower",
        upper,
        "y",
        TH[2],
        THD[2],
        (0, 0, P["l_12"]),
        P["m_3"],
        inertia_of("3"),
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
    tree.add("hoof", None, "y", TH_HOOF, THD_HOOF, (0, 0, 0), P["m_4"], inertia_of("4"), com)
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
def propelling_tree() -> tuple[Mechanism, sp.Matrix]:
    """Propelling (§4.4.4) as a planar chain: two support legs, the hoof of leg j still free.

    Fig 5 is not available, so the mechanism is re-derived from the text (eq 35-36 as printed
    are inconsistent, see the equations document): in the sagittal x-z plane of the leg frame
    (z down), the propelling leg i (the front support leg) stands on its hoof at O: lower link
    (hoof joint θ_hoof_i about y), upper link (knee θ_knee_i), platform (hip θ_hip_i); the
    following leg j (the hind support leg) hangs from the platform's hind hip at
    ``-2 a_hip e_x``: upper link (θ_hip_j), lower link (θ_knee_j). Its hoof belongs on the
    ground at ``(-s_hoof, 0, 0)``: the closure ``f(θ) = 0`` (eq 12, two rows). Two spacings, as
    the robot has them: the hips are ``2 a_hip`` apart on the platform (any front-hind pair,
    lateral or diagonal: the chain is sagittal, its lateral offsets do not enter), the hoofs
    ``s_hoof`` apart on the ground (the pair's stroke positions; a diagonal pair's differ).
    Hip pieces and the other two legs are left out (massless); with ``s_hoof = 2 a_hip`` the
    closure holds at θ = 0, every link vertical and the platform level.

    Returns the open tree (every joint rate a generalised velocity) and f(θ).
    """
    a_h, h_k, k_h, p_ = PROP_Q[0], PROP_Q[1], PROP_Q[2], PROP_QD
    l12, l23, d2, d3 = P["l_12"], P["l_23"], P["d_2"], P["d_3"]
    hips = 2 * P["a_hip"]
    tree = Tree(PROP_QD)
    low_i = tree.add(
        "lower_i", None, "y", a_h, p_[0], (0, 0, 0), P["m_3"], inertia_of("3"), (0, 0, d3 - l23)
    )
    up_i = tree.add(
        "upper_i",
        low_i,
        "y",
        h_k,
        p_[1],
        (0, 0, -l23),
        P["m_2"],
        inertia_of("2"),
        (0, 0, d2 - l12),
    )
    platform = tree.add(
        "platform",
        up_i,
        "y",
        k_h,
        p_[2],
        (0, 0, -l12),
        P["m_p"],
        inertia_of("p"),
        (-hips / 2, 0, 0),
    )
    up_j = tree.add(
        "upper_j",
        platform,
        "y",
        PROP_Q[3],
        p_[3],
        (-hips, 0, 0),
        P["m_2"],
        inertia_of("2"),
        (0, 0, d2),
    )
    low_j = tree.add(
        "lower_j", up_j, "y", PROP_Q[4], p_[4], (0, 0, l12), P["m_3"], inertia_of("3"), (0, 0, d3)
    )
    b = tree.bodies[low_j]
    hoof_j = b.origin + b.rotation * sp.Matrix([0, 0, l23])
    f = sp.Matrix([hoof_j[0] + P["s_hoof"], hoof_j[2]])
    return tree.mechanism(), f


@cache
def propelling() -> tuple[Mechanism, sp.Expr, sp.Matrix]:
    """The propelling chain closed by f(θ) = 0 (eq 12-17): θᴵ = leg i's three motorised
    joints, θᴰ = (θ_hip_j, θ_knee_j), T = Q_i + Q_d H (:func:`propelling_tree`).

    Returns the reduced mechanism, ``det J_d`` and f(θ).
    """
    tree, f = propelling_tree()
    mech, det = close_chain(tree, f, PROP_Q[3:], PROP_QD[3:])
    return mech, det, f


PROP_ACCS = sp.symbols("thdd_prop_0:3", **_R)


@cache
def propelling_follower_force() -> sp.Matrix:
    """The ground's force on the following leg's hoof, ``λ`` of eq 10 for the closure.

    The complement eliminates the constraint wrench ``Aᵀλ`` (eq 19); its two multipliers come
    back from the rows of the open tree that belong to the passive joints θᴰ (no motor, viscous
    friction ``-f θ̇``): ``Q_dᵀ (M ṫ + R M t - Tᵍ) + f θ̇ᴰ = J_dᵀ λ`` with ``ṫ = T θ̈ᴵ + Ṫ θ̇ᴵ``
    of the closed chain, ``θ̇ᴰ = H θ̇ᴵ`` and ``J_d = ∂f/∂θᴰ``. λ = (F_x, F_z) in the leg frame
    (z down): the follower carries ``-F_z``.
    """
    tree, f = propelling_tree()
    mech, _, _ = propelling()
    rates = mech.rates
    T, Td = mech.T, twist_rate_matrix(mech)
    t = T * sp.Matrix(rates)
    a = T * sp.Matrix(PROP_ACCS) + Td * sp.Matrix(rates)
    grav = sp.Matrix(LEG_GRAVITY)
    W = sp.zeros(T.rows, 1)
    for k, body in enumerate(mech.bodies):
        Mk = body.mass_block()
        rows = slice(6 * k, 6 * k + 6)
        W[rows, 0] = (
            Mk * a[rows, 0]
            + body.angular_velocity_block() * (Mk * t[rows, 0])
            - sp.Matrix.vstack(body.mass * grav, sp.zeros(3, 1))
        )
    dep = [tree.rates.index(r) for r in PROP_QD[3:]]
    Q_d = tree.T.extract(list(range(tree.T.rows)), dep)
    thd_dep = sp.Matrix(mech.coord_rates[3:])
    rhs = Q_d.T * W + P["f"] * thd_dep
    J_d = f.jacobian(sp.Matrix(PROP_Q[3:]))
    return J_d.T.adjugate() * rhs / J_d.det(method="berkowitz")
