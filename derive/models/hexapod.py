"""RHex-like hexapod of the RespondBot hexapod report: 6-DOF rigid body on compliant legs.

Frames (the paper's own, Fossen-style): world G is NED, z_G points **down**, gravity is
``+g e_z``; the body frame B is FRD (x forward, y right, z down) with its origin at the centre of
gravity and its axes along the principal axes (eq 10-11 assumptions). Euler angles ZYX,
``R = Rz(γ) Ry(π) Rx(ρ)`` maps B to G. The ground is the plane ``z_G = 0``; the body is above it
(``z < 0``).

Paper: "Kinematic and Dynamic Modelling of a Hexapod Robot", a report on the RespondBot RDK
(no author or year named in it). Every equation below is derived from the mechanics in
:mod:`derive.mechanics`; the paper's printed forms live in :func:`printed_forms` only to be
compared against in the equations document and the tests.

Symbols in generated code (the paper's in brackets): ``eta_x, eta_y, eta_z`` [x, y, z],
``roll, pitch, yaw`` [ρ, π, γ], ``nu_u … nu_r`` [u, v, w, p, q, r]. The paper uses γ both for
yaw and for the lateral offset of the middle legs; the attachment lengths are renamed
``d_alpha, d_beta, d_gamma`` [α, β, γ of eq 7].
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
from derive.mechanics import (
    coriolis_matrix,
    euler_rate_determinant,
    euler_rate_matrix,
    gravity_wrench,
    rigid_body_mass_matrix,
    rigid_body_wrench,
    rotation_y,
    rotation_zyx,
    skew,
)

NAME = "hexapod"
LEGS = (1, 2, 3, 4, 5, 6)
CITE = "RespondBot hexapod report"  # short citation: the report names no author or year
REFERENCE = (
    '"Kinematic and Dynamic Modelling of a Hexapod Robot", a report on the RHex-like '
    "RespondBot RDK (no author or year named in the text)"
)
TRIPOD_A = (1, 4, 5)  # in stance during the first half of the gait cycle (eq 9)
TRIPOD_B = (2, 3, 6)
PITCH_GUARD = 1e-9  # |cos(pitch)| below this is treated as gimbal lock

# RHex (Saranli, Buehler, Koditschek, IJRR 20(7), 2001, Table I): body length 0.53 m, 7 kg.
# Width and height are assumed (0.20 m, 0.125 m box); inertias are those of that uniform box.
_M, _LX, _LY, _LZ = 7.0, 0.53, 0.20, 0.125
_RHEX = "Saranli et al. 2001 (IJRR 20(7), Table I): RHex body length 0.53 m, mass 7 kg"
_BOX = "uniform 0.53 x 0.20 x 0.125 m box of 7 kg (width and height assumed)"
_LEG = "assumed for a RHex-class leg; not given by the paper"
_BAL = (
    "assumed; γ = 2β so that a level tripod loads its three legs equally and equal leg forces "
    "give no yaw or roll moment (eq 9)"
)

PARAMS = (
    Param("m", _M, "kg", "body mass m (eq 11)", _RHEX, "m"),
    Param("I_x", _M * (_LY**2 + _LZ**2) / 12, "kg m^2", "roll inertia I_x (eq 11)", _BOX, "I_x"),
    Param("I_y", _M * (_LX**2 + _LZ**2) / 12, "kg m^2", "pitch inertia I_y (eq 11)", _BOX, "I_y"),
    Param("I_z", _M * (_LX**2 + _LY**2) / 12, "kg m^2", "yaw inertia I_z (eq 11)", _BOX, "I_z"),
    Param("g", 9.81, "m/s^2", "gravitational acceleration g (eq 13)", "standard value", "g"),
    *(
        Param(f"k_{i}", 2000.0, "N/m", f"stiffness k_{i} of leg {i} (eq 5)", _LEG, f"k_{i}")
        for i in LEGS
    ),
    *(
        Param(f"l0_{i}", 0.16, "m", f"rest length l_0{i} of leg {i} (eq 5)", _LEG, f"l_{{0{i}}}")
        for i in LEGS
    ),
    Param(
        "d_alpha", 0.22, "m", "fore-aft hip offset α (eq 7)", "assumed, within 0.53 m", r"\alpha"
    ),
    Param("d_beta", 0.08, "m", "lateral offset β of legs 1,2,5,6 (eq 7)", _BAL, r"\beta"),
    Param("d_gamma", 0.16, "m", "lateral offset γ of legs 3,4 (eq 7; renamed)", _BAL, r"\gamma_l"),
    Param(
        "c_leg",
        20.0,
        "N s/m",
        "radial damping of every leg (rhs only; not in the paper, 0 recovers it)",
        "assumed: about 0.1 of critical damping for 7 kg on a 2000 N/m tripod",
        "c",
    ),
)

# --- symbols --------------------------------------------------------------------------------
_R = {"real": True}
ETA = sp.symbols("eta_x eta_y eta_z roll pitch yaw", **_R)
NU = sp.symbols("nu_u nu_v nu_w nu_p nu_q nu_r", **_R)
NU_DOT = sp.symbols("nu_u_dot nu_v_dot nu_w_dot nu_p_dot nu_q_dot nu_r_dot", **_R)
TAU_A = sp.symbols("F_x F_y F_z tau_x tau_y tau_z", **_R)
PHI = sp.symbols("phi_1:7", **_R)
PHI_DOT = sp.symbols("phi_dot_1:7", **_R)
LEN = sp.symbols("l_1:7", **_R)
TAU_PHI = sp.symbols("tau_phi_1:7", **_R)
STANCE = sp.symbols("s_1:7", **_R)
PHASE = sp.Symbol("cycle_phase", **_R)
P = {prm.name: prm.symbol for prm in PARAMS}
P_SYMBOLS = tuple(prm.symbol for prm in PARAMS)

LATEX_NAMES = {
    **dict(zip(ETA, ("x", "y", "z", r"\rho", r"\pi", r"\gamma"), strict=True)),
    **dict(zip(NU, ("u", "v", "w", "p", "q", "r"), strict=True)),
    **dict(
        zip(NU_DOT, (r"\dot u", r"\dot v", r"\dot w", r"\dot p", r"\dot q", r"\dot r"), strict=True)
    ),
    **{s: rf"\phi_{i}" for i, s in zip(LEGS, PHI, strict=True)},
    **{s: rf"\dot\phi_{i}" for i, s in zip(LEGS, PHI_DOT, strict=True)},
    **{s: rf"\tau_{{\phi {i}}}" for i, s in zip(LEGS, TAU_PHI, strict=True)},
    **{s: rf"\mathrm{{leg}}_{i}" for i, s in zip(LEGS, STANCE, strict=True)},
    **{prm.symbol: prm.latex for prm in PARAMS if prm.latex},
}


# --- kinematics (eq 1-4) --------------------------------------------------------------------
@cache
def rotation() -> sp.Matrix:
    """R_B^G(Θ) of eq 4, from elementary rotations (ZYX)."""
    return rotation_zyx(ETA[3], ETA[4], ETA[5])


@cache
def euler_rates() -> sp.Matrix:
    """T(Θ) of eq 4, the inverse of ω = E(Θ) Θ̇ (singular at cos π = 0)."""
    return euler_rate_matrix(ETA[3], ETA[4], ETA[5])


@cache
def kinematics() -> sp.Matrix:
    """η̇ = J(Θ) ν (eq 3), J = blkdiag(R, T) (eq 4)."""
    nu = sp.Matrix(NU)
    return sp.Matrix.vstack(rotation() * nu[:3, :], euler_rates() * nu[3:, :])


def pitch_guard() -> Guard:
    """Gimbal lock: T(Θ) exists only where det E(Θ) = cos π ≠ 0."""
    return Guard(
        euler_rate_determinant(ETA[3], ETA[4], ETA[5]),
        PITCH_GUARD,
        "eta",
        "pitch (eta[4]) is at +-90 deg: T(Theta) of eq 4 is singular (gimbal lock)",
    )


# --- the compliant leg (eq 5, 7) --------------------------------------------------------------
def leg_direction(phi: sp.Expr) -> sp.Matrix:
    """Unit vector from hip to foot in B: the leg at angle φ about +y_B from straight down."""
    return rotation_y(phi) * sp.Matrix([0, 0, 1])


def leg_force_body(phi: sp.Expr, length: sp.Expr, spring: sp.Expr, tau: sp.Expr) -> sp.Matrix:
    """Force of leg i on the body in B (eq 5), from the equilibrium of a massless leg.

    The ground force ``F`` on the foot is transmitted whole to the body (the leg has no mass).
    Its component along the leg balances the spring, ``F·e_l = -F_S`` (a compressed spring,
    ``F_S > 0``, pushes the body away from the foot), and its moment about the hip balances the
    motor torque, ``τ_φ e_y + l e_l × F = 0``. ``F_y = 0`` (θ_i ≈ 0, §2.2).

    Parameters
    ----------
    phi : leg angle φ_i (rad), about +y_B, zero pointing down.
    length : spring length l_i (m).
    spring : spring force F_S = -k_i (l_i - l_0i) (N), compressive positive.
    tau : motor torque τ_φi about +y_B on the leg (N m).
    """
    generic = _leg_force_generic()
    return generic.xreplace(dict(zip(_LEG_ARGS, (phi, length, spring, tau), strict=True)))


_LEG_ARGS = sp.symbols("_phi _l _F_S _tau", real=True)


@cache
def _leg_force_generic() -> sp.Matrix:
    phi, length, spring, tau = _LEG_ARGS
    fx, fz = sp.symbols("_fx _fz", real=True)
    F = sp.Matrix([fx, 0, fz])
    e_l = leg_direction(phi)
    moment = sp.Matrix([0, tau, 0]) + (length * e_l).cross(F)
    sol = sp.solve([F.dot(e_l) + spring, moment[1]], [fx, fz], dict=True)[0]
    return sp.simplify(F.subs(sol))


def spring_force(i: int, length: sp.Expr) -> sp.Expr:
    """F_Si = -k_i (l_i - l_0i) (eq 5)."""
    return -P[f"k_{i}"] * (length - P[f"l0_{i}"])


def attachment_points() -> dict[int, sp.Matrix]:
    """Hip positions α_i in B (eq 7): legs 1, 3, 5 on +y_B, 2, 4, 6 on -y_B."""
    a, b, c = P["d_alpha"], P["d_beta"], P["d_gamma"]
    pts = {1: (a, b), 2: (a, -b), 3: (0, c), 4: (0, -c), 5: (-a, b), 6: (-a, -b)}
    return {i: sp.Matrix([x, y, 0]) for i, (x, y) in pts.items()}


def leg_moment(i: int, phi: sp.Expr, length: sp.Expr, force: sp.Matrix) -> sp.Matrix:
    """Moment of leg i about the CG: the force acts at the foot, ``(α_i + l e_l) × F``.

    Equal to eq 7's ``α_i × F`` plus the hip-motor reaction ``-τ_φi e_y`` that eq 7 omits.
    """
    return (attachment_points()[i] + length * leg_direction(phi)).cross(force)


def leg_wrench_expr(phi, length, tau, stance, spring=None) -> sp.Matrix:
    """τ_A = Σ leg_i [F_i; τ_i] (eq 6-9), in B, about the CG."""
    total = sp.zeros(6, 1)
    for k, i in enumerate(LEGS):
        fs = spring_force(i, length[k]) if spring is None else spring[k]
        F = leg_force_body(phi[k], length[k], fs, tau[k])
        M = leg_moment(i, phi[k], length[k], F)
        total += stance[k] * sp.Matrix.vstack(F, M)
    return total


# --- rigid-body dynamics (eq 10-14) ---------------------------------------------------------
@cache
def mass_matrix() -> sp.Matrix:
    """M_RB (eq 11): the Hessian of the kinetic energy, CG origin, principal axes."""
    inertia = sp.diag(P["I_x"], P["I_y"], P["I_z"])
    return rigid_body_mass_matrix(P["m"], inertia, (0, 0, 0), NU)


def coriolis() -> sp.Matrix:
    """C_RB(ν) (eq 12) from Kirchhoff's equations."""
    return coriolis_matrix(mass_matrix(), NU)


def gravity() -> sp.Matrix:
    """Gravity wrench on the body in B (NED: ``+m g e_z`` in G); eq 13's g(η) is its negative."""
    return gravity_wrench(rotation(), P["m"], (0, 0, P["g"]), (0, 0, 0))


def body_dynamics_expr(tau_a) -> sp.Matrix:
    """ν̇ = M_RB⁻¹ (τ_A + gravity - C_RB(ν) ν) (eq 10, 13), τ_A substituted last."""
    return _body_dynamics_generic().xreplace(dict(zip(TAU_A, tau_a, strict=True)))


@cache
def _body_dynamics_generic() -> sp.Matrix:
    rhs = sp.Matrix(TAU_A) + gravity() - coriolis() * sp.Matrix(NU)
    return sp.simplify(mass_matrix().inv() * rhs)


def equations_of_motion() -> sp.Matrix:
    """Rows of eq 14 as ``M ν̇ + C ν - gravity - τ_A`` (zero on solutions)."""
    return sp.expand(rigid_body_wrench(mass_matrix(), NU, NU_DOT) - gravity() - sp.Matrix(TAU_A))


# --- ground contact for the 12-state system (an addition the paper needs but does not state) -
def hip_height(i: int) -> sp.Expr:
    """z_G of hip i (the ground is z_G = 0, z points down)."""
    return ETA[2] + (rotation() * attachment_points()[i])[2]


def leg_down_component(phi: sp.Expr) -> sp.Expr:
    """z_G component of the leg direction: the leg reaches the ground only where it is > 0."""
    return (rotation() * leg_direction(phi))[2]


def contact_lengths() -> list[sp.Expr]:
    """l_i of a leg whose foot is on the ground plane: ``z_hip + l (R e_l)_z = 0``."""
    return [-hip_height(i) / leg_down_component(PHI[k]) for k, i in enumerate(LEGS)]


def length_rates(lengths: list[sp.Expr]) -> list[sp.Expr]:
    """l̇_i by the chain rule through η̇ = J(Θ) ν (eq 3) and φ̇_i."""
    eta_dot = kinematics()
    out = []
    for k, length in enumerate(lengths):
        rate = sum(length.diff(e) * ed for e, ed in zip(ETA, eta_dot, strict=True))
        out.append(rate + length.diff(PHI[k]) * PHI_DOT[k])
    return out


def rhs_expr() -> sp.Matrix:
    """ẋ = [J(Θ) ν; ν̇] for x = [η; ν] with unilateral spring-damper legs on flat ground.

    A leg acts only while in stance, pointing down, with its foot on the ground and its spring
    compressed (0 < l < l₀); it then pushes with ``max(k(l₀ - l) - c l̇, 0)`` and transmits
    its motor torque (eq 5, 7). Outside contact its whole wrench is selected away (never
    multiplied by zero, so that no 0·∞ can appear).
    """
    lengths = contact_lengths()
    rates = length_rates(lengths)
    wrench = sp.zeros(6, 1)
    for k, i in enumerate(LEGS):
        length = lengths[k]
        touching = sp.And(leg_down_component(PHI[k]) > 0, length > 0, length < P[f"l0_{i}"])
        push = sp.Max(spring_force(i, length) - P["c_leg"] * rates[k], 0)
        F = leg_force_body(PHI[k], length, push, TAU_PHI[k])
        leg = STANCE[k] * sp.Matrix.vstack(F, leg_moment(i, PHI[k], length, F))
        wrench += leg.applyfunc(lambda c, touching=touching: sp.Piecewise((c, touching), (0, True)))
    nu_dot = body_dynamics_expr(wrench)
    return sp.Matrix.vstack(kinematics(), nu_dot)


# --- reductions (eq 15-17) ------------------------------------------------------------------
def planar_assumptions() -> dict[sp.Symbol, sp.Expr]:
    """Assumptions 1-3 of §2.3: p = q = 0, ρ = π = 0, F_y = 0 (and w = 0, a planar motion)."""
    return {
        NU[3]: 0,
        NU[4]: 0,
        NU_DOT[3]: 0,
        NU_DOT[4]: 0,
        ETA[3]: 0,
        ETA[4]: 0,
        TAU_A[1]: 0,
        NU[2]: 0,
        NU_DOT[2]: 0,
    }


def reduced_rows() -> sp.Matrix:
    """Eq 14 under :func:`planar_assumptions` (rows c, d, e leave conditions, not dynamics)."""
    return sp.simplify(equations_of_motion().subs(planar_assumptions()))


def planar_expr() -> sp.Matrix:
    """ẋ of eq 15-16 for x = [x, y, ψ, u, v, r], u = [F_x, τ_z], solved from rows a, b, f."""
    rows = reduced_rows()
    dyn = [rows[0], rows[1], rows[5]]
    sol = sp.solve(dyn, [NU_DOT[0], NU_DOT[1], NU_DOT[5]], dict=True)[0]
    kin = kinematics().subs(planar_assumptions())
    return sp.Matrix([kin[0], kin[1], kin[5], sol[NU_DOT[0]], sol[NU_DOT[1]], sol[NU_DOT[5]]])


def unicycle_expr() -> tuple[sp.Matrix, sp.Expr]:
    """Eq 17 from eq 15-16 with v ≡ 0, and the lateral force F_y that v ≡ 0 requires.

    With v = v̇ = 0 row b of eq 14 reads ``m u r = F_y``: keeping v ≡ 0 while turning needs a
    no-side-slip force, which assumption 2 (F_y = 0) denies (eq 17 in the equations document).
    """
    nv = {NU[1]: 0, NU_DOT[1]: 0}
    planar = planar_expr().subs(NU[1], 0)
    xdot = sp.Matrix([planar[0], planar[1], planar[2], planar[3], planar[5]])
    row_b = equations_of_motion()[1] + TAU_A[1]  # left side of eq 14b
    lateral = sp.simplify(row_b.subs(planar_assumptions()).subs(nv))
    return xdot, lateral


def tripod_stance_expr() -> list[sp.Expr]:
    """Stance mask of the alternating tripod (eq 9): {1,4,5} on [0, ½), {2,3,6} on [½, 1)."""
    frac = PHASE - sp.floor(PHASE)
    first = sp.Piecewise((1, frac < sp.Rational(1, 2)), (0, True))
    return [first if i in TRIPOD_A else 1 - first for i in LEGS]


# --- the paper's printed forms, typed in for comparison only ---------------------------------
def printed_forms() -> dict[str, sp.Matrix]:
    """The paper's printed equations, transcribed as printed (slips included), never used to
    build a generated function: the equations document and the tests compare against them."""
    rho, pi_, gam = ETA[3], ETA[4], ETA[5]
    u, v, w, p, q, r = NU
    ud, vd, wd, pd, qd, rd = NU_DOT
    Fx, Fy, Fz, tx, ty, tz = TAU_A
    m, g, Ix, Iy, Iz = P["m"], P["g"], P["I_x"], P["I_y"], P["I_z"]
    I_I = sp.Symbol("I_I", real=True)  # eq 14d as printed
    c, s, t = sp.cos, sp.sin, sp.tan
    R = sp.Matrix(
        [
            [
                c(gam) * c(pi_),
                -s(gam) * c(rho) + c(gam) * s(pi_) * s(rho),
                s(gam) * s(rho) + c(gam) * c(rho) * s(pi_),
            ],
            [
                s(gam) * c(pi_),
                c(gam) * c(rho) + s(gam) * s(pi_) * s(rho),
                -c(gam) * s(rho) + s(gam) * c(rho) * s(pi_),
            ],
            [-s(pi_), c(pi_) * s(rho), c(pi_) * c(rho)],
        ]
    )
    T = sp.Matrix(
        [
            [1, s(rho) * t(pi_), c(rho) * t(pi_)],
            [0, c(rho), -s(rho)],
            [0, s(rho) / c(pi_), c(rho) / c(pi_)],
        ]
    )
    phi, F_S, F_G = PHI[0], sp.Symbol("F_S", real=True), sp.Symbol("F_G", real=True)
    eq5 = sp.Matrix([[-s(phi), -c(phi)], [0, 0], [-c(phi), s(phi)]]) * sp.Matrix([F_S, F_G])
    a, b, gl = P["d_alpha"], P["d_beta"], P["d_gamma"]
    S7 = {
        1: [[0, 0, b], [0, 0, -a], [-b, a, 0]],
        2: [[0, 0, -b], [0, 0, -a], [b, a, 0]],
        3: [[0, 0, gl], [0, 0, 0], [-gl, 0, 0]],
        4: [[0, 0, -gl], [0, 0, 0], [gl, 0, 0]],
        5: [[0, 0, b], [0, 0, a], [-b, -a, 0]],
        6: [[0, 0, -b], [0, 0, a], [b, -a, 0]],
    }
    C12 = sp.Matrix(
        [
            [0, 0, 0, 0, m * w, -m * v],
            [0, 0, 0, -m * w, 0, m * u],
            [0, 0, 0, m * v, -m * u, 0],
            [0, m * w, -m * v, 0, Iz * r, -Iy * q],
            [-m * w, 0, m * u, -Iz * r, 0, Ix * p],
            [m * v, -m * u, 0, Iy * q, -Ix * p, 0],
        ]
    )
    g13 = sp.Matrix.vstack(R.T * sp.Matrix([0, 0, -m * g]), sp.zeros(3, 1))
    eq14 = sp.Matrix(
        [
            m * ud + m * w * q - m * v * r + m * g * s(pi_) - Fx,
            m * vd - m * w * p + m * u * r - m * g * s(rho) * c(pi_) - Fy,
            m * wd + m * v * p - m * u * q - m * g * c(rho) * c(pi_) - Fz,
            Ix * pd + I_I * r * q - Iy * q * r - tx,
            Iy * qd - Iz * r * p + Ix * p * r - ty,
            Iz * rd + Iy * q * p - Ix * p * q - tz,
        ]
    )
    eq15 = sp.Matrix([m * ud - m * v * r - Fx, m * vd + m * u * r, Iz * rd - tz])
    eq16 = sp.Matrix([u * c(gam) - v * s(gam), u * s(gam) + v * c(gam), r])
    eq17 = sp.Matrix([u * c(gam), u * s(gam), r, Fx / m, tz / Iz])
    return {
        "R": R,
        "T": T,
        "5": eq5,
        "7": {i: sp.Matrix(S7[i]) for i in LEGS},
        "12": C12,
        "13": g13,
        "14": eq14,
        "15": eq15,
        "16": eq16,
        "17": eq17,
    }


_tex = partial(tex, names=LATEX_NAMES)

_compare = partial(Equation.compare, latex=LATEX_NAMES)


def equations() -> tuple[Equation, ...]:
    """The entries of the equations document: each derived form beside the printed one."""
    pf = printed_forms()
    F_S, F_G = sp.Symbol("F_S", real=True), sp.Symbol("F_G", real=True)
    tau_from_fg = F_G * LEN[0]
    F1 = leg_force_body(PHI[0], LEN[0], F_S, tau_from_fg)
    pts = attachment_points()
    Fgen = sp.Matrix(sp.symbols("F_x1 F_y1 F_z1", real=True))
    m7 = {i: skew(pts[i]) * sp.Matrix([Fgen[0], 0, Fgen[2]]) for i in LEGS}
    moment_1 = leg_moment(1, PHI[0], LEN[0], F1)
    hip_only_1 = pts[1].cross(F1)
    rows = reduced_rows()
    xdot_u, lateral = unicycle_expr()
    planar = planar_expr()
    eom = equations_of_motion()
    stance_sum = leg_wrench_expr(PHI, LEN, TAU_PHI, STANCE)[3:, :]
    return (
        Equation(
            "1-3, 13, 16 (notation)",
            "names of the pose, the velocities and the yaw",
            r"\eta = [x, y, z, \rho, \pi, \gamma]^T,\quad \nu = [u, v, w, p, q, r]^T,"
            r"\quad \dot\eta = J(\Theta)\,\nu",
            r"\boldsymbol{n} = [x, y, z, \rho, \pi, \gamma]^T\ (1),\ "
            r"\dot{\boldsymbol{n}} = J(\Theta)\,\boldsymbol{v}\ (3),\ "
            r"g(\boldsymbol{\eta})\ (13),\ \dot\psi = r\ (16c)",
            "notation",
            "One pose vector under two names: eq 1 and 3 call it $\\boldsymbol{n}$, eq 13 "
            "$\\boldsymbol{\\eta}$ (Fossen's name). legdyn calls it η (`eta`) throughout and "
            "the velocity vector ν (`nu`), the paper's $\\boldsymbol{v}$ of eq 2, which would "
            "clash with its own component v. The yaw is γ in eq 1-4 and ψ in eq 16-17 "
            "(`eta[5]` in both); γ is also the middle-leg offset of eq 7, here `d_gamma`.",
        ),
        _compare(
            "4 (R)",
            "body-to-world rotation $R_B^G(\\Theta)$, ZYX",
            rotation(),
            pf["R"],
            "",
            'Equal. $R$ maps B to G ($x_G = R x_B$); the text\'s "from G to B" is inverted.',
        ),
        _compare(
            "4 (T)",
            "Euler-rate matrix $T(\\Theta)$, from $S(\\omega)=R^T\\dot R$",
            euler_rates(),
            pf["T"],
            "",
            "Equal. Singular where $\\det E = \\cos\\pi = 0$ (gimbal lock): every generated "
            "function that uses $T$ raises there.",
        ),
        _compare(
            "5",
            "leg force in B from the massless-leg equilibrium",
            F1,
            pf["5"].subs(PHI[0], PHI[0]),
            "convention",
            "Equal, in the paper's FRD body axes (z down): at $\\phi=0$ a compressed spring "
            "pushes the body along $-z_B$, i.e. up. In a z-up frame the matrix changes.",
        ),
        _compare(
            "7 (matrices)",
            "printed $3\\times3$ matrices are $S(\\alpha_i)$ (leg 1 shown)",
            m7[1],
            pf["7"][1] * sp.Matrix([Fgen[0], 0, Fgen[2]]),
            "",
            "All six printed matrices equal $S(\\alpha_i)$ (checked in the tests).",
        ),
        _compare(
            "7 (physics)",
            "moment of leg 1 about the CG, force applied at the foot",
            moment_1,
            hip_only_1,
            "gap",
            "Eq 7 applies the foot force at the hip and omits the hip-motor reaction "
            "$-\\tau_{\\phi i} e_y$ on the body (here $\\tau_{\\phi 1} = F_G l_1$). legdyn "
            "keeps it: it changes $\\tau_y$ (pitch) only; the planar reduction is unaffected.",
        ),
        Equation(
            "6, 8, 9",
            "$\\tau_A = \\sum_i \\mathrm{leg}_i [F_i; \\tau_i]$, tripods {1,4,5}/{2,3,6}",
            _tex(sp.collect(sp.expand(stance_sum[2]), STANCE)),
            "per-tripod sums of eq 9",
            "agrees",
            "Eq 9 is eq 6-8 with the stance mask of the alternating tripod; legdyn keeps the "
            "general mask (`tripod_stance` gives the tripod's). Shown: $\\tau_z$.",
        ),
        _compare(
            "11",
            "$M_{RB}$ = Hessian of the kinetic energy",
            mass_matrix(),
            sp.diag(P["m"], P["m"], P["m"], P["I_x"], P["I_y"], P["I_z"]),
            "",
            "Equal.",
        ),
        _compare(
            "12",
            "$C_{RB}(\\nu)$ from Kirchhoff's equations",
            coriolis(),
            pf["12"],
            "",
            "Equal and skew-symmetric.",
        ),
        _compare(
            "13",
            "gravity: paper's restoring vector $g(\\eta)$ vs the gravity wrench",
            -gravity(),
            pf["13"],
            "convention",
            "Equal as $g(\\eta) = -(\\text{gravity wrench})$ with gravity $+mg\\,e_z$ in G, "
            "so G is NED (z down), Fossen's convention. In a z-up world every $mg$ term "
            "flips sign.",
        ),
        _compare(
            "14",
            "6-DOF equations, rows a-f (left minus right side)",
            eom,
            pf["14"],
            "typo",
            "Rows a-c, e, f are equal; row d as printed has $I_I$ where $I_z$ belongs.",
        ),
        Equation(
            "15",
            "planar dynamics under assumptions 1-3",
            _tex(sp.Matrix([rows[0], rows[1], rows[5]])),
            _tex(pf["15"]),
            "gap",
            "Rows a, b, f give eq 15 exactly. Rows c, d, e do not vanish by themselves: they "
            f"leave $${_tex(sp.Matrix([rows[2], rows[3], rows[4]]))} = 0$$, i.e. the unstated "
            "conditions $F_z = -mg$ (z down), $\\tau_x = \\tau_y = 0$, with $w = 0$.",
        ),
        _compare(
            "16",
            "planar kinematics from eq 3 with $\\rho = \\pi = 0$",
            planar[:3, :],
            pf["16"],
            "",
            "Equal ($\\psi \\equiv \\gamma$).",
        ),
        _compare(
            "17",
            "unicycle with dynamic extension: eq 15-16 with $v \\equiv 0$",
            xdot_u,
            pf["17"],
            "inconsistent",
            "The printed form follows, but row b of eq 15 with $v \\equiv 0$ reads "
            f"${_tex(lateral)} = F_y$: turning without side-slip needs a lateral force "
            "$F_y = m u r$, which assumption 2 ($F_y = 0$) denies. Eq 17 is a "
            "nonholonomic-constraint model, not a reduction of eq 15; `unicycle` returns "
            'that force as `F_y`. The text\'s "(14b) can be neglected" means (15b).',
        ),
    )


# --- the generated functions ----------------------------------------------------------------
def _length_guards() -> tuple[Guard, ...]:
    """F_G = τ_φ / l (eq 5) needs l_i ≠ 0."""
    return tuple(
        Guard(
            LEN[k],
            PITCH_GUARD,
            "l",
            f"l[{k}]: leg {i} has zero length, F_G = tau_phi/l (eq 5) is undefined",
        )
        for k, i in enumerate(LEGS)
    )


def _horizontal_leg_guards() -> tuple[Guard, ...]:
    """A leg parallel to the ground never reaches it: (R e_l)_z ≠ 0."""
    return tuple(
        Guard(
            leg_down_component(PHI[k]),
            PITCH_GUARD,
            "phi",
            f"phi[{k}]: leg {i} is parallel to the ground, (R e_l)_z = 0: no contact length",
        )
        for k, i in enumerate(LEGS)
    )


def _inertia_guards() -> tuple[Guard, ...]:
    """ν̇ = M_RB⁻¹ (...) needs m, I_x, I_y, I_z > 0."""
    return tuple(
        Guard(P[n], 0.0, "p", f"p: {n} must be positive (M_RB of eq 11 is inverted)", True)
        for n in ("m", "I_x", "I_y", "I_z")
    )


def _guard(arg: str, index: int) -> Guard:
    g = pitch_guard()
    msg = g.message.replace("eta[4]", f"{arg}[{index}]")
    return Guard(g.expr, g.threshold, arg, msg)


def functions() -> tuple[FunctionSpec, ...]:
    """Every generated function of the hexapod model."""
    eta = Input.vector("eta", ETA, "m, rad", "pose η = [x, y, z, ρ, π, γ] in G (NED)")
    nu = Input.vector("nu", NU, "m/s, rad/s", "body twist ν = [u, v, w, p, q, r] in B (FRD)")
    p = Input.vector("p", P_SYMBOLS, "SI", "parameter vector, order PARAM_NAMES")
    phi = Input.vector("phi", PHI, "rad", "leg angles φ_i about +y_B, 0 = straight down")
    length = Input.vector("l", LEN, "m", "leg (spring) lengths l_i")
    tau_phi = Input.vector("tau_phi", TAU_PHI, "N m", "hip motor torques τ_φi about +y_B")
    stance = Input.vector("stance", STANCE, "1", "stance flags leg_i (eq 8): 1 stance, 0 flight")
    tau_a = Input.vector(
        "tau_A", TAU_A, "N, N m", "actuation wrench τ_A = [F; τ] in B about the CG"
    )
    x12 = Input.vector("x", ETA + NU, "SI", "state [η; ν]")
    u24 = Input.vector("u", PHI + PHI_DOT + TAU_PHI + STANCE, "SI", "inputs [φ; φ̇; τ_φ; leg]")
    planar_syms = (ETA[0], ETA[1], ETA[5], NU[0], NU[1], NU[5])
    uni_syms = (ETA[0], ETA[1], ETA[5], NU[0], NU[5])
    fu = Input.vector("u", (TAU_A[0], TAU_A[5]), "N, N m", "inputs [F_x, τ_z] in B")
    forces = [
        leg_force_body(PHI[k], LEN[k], spring_force(i, LEN[k]), TAU_PHI[k])
        for k, i in enumerate(LEGS)
    ]
    uni, lateral = unicycle_expr()
    return (
        FunctionSpec(
            "rotation_matrix",
            "Body-to-world rotation R_B^G(Θ), ZYX.",
            f"{CITE}, eq 4",
            (eta,),
            (Output.of("R", rotation(), "1", "R, x_G = R x_B", (3, 3)),),
        ),
        FunctionSpec(
            "euler_rate_matrix",
            "Euler-rate matrix T(Θ): Θ̇ = T(Θ) [p, q, r].",
            f"{CITE}, eq 4",
            (eta,),
            (Output.of("T", euler_rates(), "1", "T(Θ)", (3, 3)),),
            (_guard("eta", 4),),
        ),
        FunctionSpec(
            "kinematics",
            "Pose rate η̇ = J(Θ) ν.",
            f"{CITE}, eq 3-4",
            (eta, nu),
            (Output.of("eta_dot", kinematics(), "m/s, rad/s", "η̇"),),
            (_guard("eta", 4),),
        ),
        FunctionSpec(
            "leg_forces",
            "Force of each leg on the body in B (rows: legs 1-6).",
            f"{CITE}, eq 5",
            (phi, length, tau_phi, p),
            (Output.of("F", sp.Matrix.hstack(*forces).T, "N", "F_i^B, one row a leg", (6, 3)),),
            _length_guards(),
        ),
        FunctionSpec(
            "leg_wrench",
            "Actuation wrench of the legs in stance, about the CG.",
            f"{CITE}, eq 5-9 (eq 7 with the hip-motor reaction)",
            (phi, length, tau_phi, stance, p),
            (
                Output.of(
                    "tau_A",
                    leg_wrench_expr(PHI, LEN, TAU_PHI, STANCE),
                    "N, N m",
                    "τ_A = [F^B; τ^B]",
                ),
            ),
            _length_guards(),
        ),
        FunctionSpec(
            "tripod_stance",
            "Stance mask of the alternating tripod at a gait phase.",
            f"{CITE}, eq 9",
            (Input("phase", (1,), "cycles", "gait phase; period 1", (PHASE,)),),
            (
                Output.of(
                    "stance",
                    tripod_stance_expr(),
                    "1",
                    "1 for legs in stance: {1,4,5} on [0,1/2), {2,3,6} on [1/2,1)",
                ),
            ),
        ),
        FunctionSpec(
            "mass_matrix",
            "Rigid-body inertia matrix M_RB.",
            f"{CITE}, eq 11",
            (p,),
            (Output.of("M", mass_matrix(), "kg, kg m^2", "M_RB", (6, 6)),),
        ),
        FunctionSpec(
            "coriolis_matrix",
            "Coriolis-centripetal matrix C_RB(ν).",
            f"{CITE}, eq 12",
            (nu, p),
            (Output.of("C", coriolis(), "kg/s, kg m^2/s", "C_RB(ν)", (6, 6)),),
        ),
        FunctionSpec(
            "gravity_wrench",
            "Gravity wrench on the body in B (= -g(η) of eq 13).",
            f"{CITE}, eq 13",
            (eta, p),
            (Output.of("w_g", gravity(), "N, N m", "gravity wrench"),),
        ),
        FunctionSpec(
            "body_dynamics",
            "Body acceleration ν̇ from the actuation wrench.",
            f"{CITE}, eq 10-14 (14d with I_z)",
            (eta, nu, tau_a, p),
            (Output.of("nu_dot", body_dynamics_expr(TAU_A), "m/s^2, rad/s^2", "ν̇"),),
            _inertia_guards(),
        ),
        FunctionSpec(
            "leg_lengths",
            "Length of each leg whose foot is on the ground z_G = 0.",
            f"{CITE}, geometry for eq 5 (the ground is not in the paper)",
            (eta, phi, p),
            (Output.of("l", contact_lengths(), "m", "l_i = -z_hip / (R e_l)_z"),),
            (_guard("eta", 4), *_horizontal_leg_guards()),
            notes="Meaningful where the leg points down, (R e_l)_z > 0.",
        ),
        FunctionSpec(
            "rhs",
            "12-state dynamics ẋ = f(x, u) of the hexapod on flat ground.",
            f"{CITE}, eq 3-14 + unilateral spring-damper contact",
            (x12, u24, p),
            (Output.of("x_dot", rhs_expr(), "SI", "[η̇; ν̇]"),),
            (_guard("x", 4), *_inertia_guards()),
            notes="A leg pushes only while in stance, pointing down, and compressed; "
            "radial damping c_leg (0 = the paper).",
        ),
        FunctionSpec(
            "planar_dynamics",
            "3-DOF planar model, x = [x, y, ψ, u, v, r].",
            f"{CITE}, eq 15-16",
            (Input.vector("x", planar_syms, "m, rad, m/s, rad/s", "planar state"), fu, p),
            (Output.of("x_dot", planar_expr(), "SI", "ẋ"),),
            _inertia_guards(),
        ),
        FunctionSpec(
            "unicycle",
            "Unicycle with dynamic extension, x = [x, y, ψ, u, r].",
            f"{CITE}, eq 17",
            (Input.vector("x", uni_syms, "m, rad, m/s, rad/s", "unicycle state"), fu, p),
            (
                Output.of("x_dot", uni, "SI", "ẋ"),
                Output.of("F_y", [lateral], "N", "lateral force that v = 0 requires (m u r)"),
            ),
            _inertia_guards(),
        ),
    )


# --- findings: what the derivation and the studies found (the equations document's end) ------
NOTES = (
    "**What is derived.** Nothing above is typed in from the paper: R and T(Θ) come from "
    "elementary rotations and S(ω) = RᵀṘ, the compliant-leg force of eq 5 from the "
    "equilibrium of a massless leg, M_RB and C_RB from the Hessian of the kinetic energy and "
    "Kirchhoff's equations, the gravity wrench from R, and the planar model (eq 15-16) and the "
    "unicycle (eq 17) by applying the paper's assumptions in sympy.",
    "**Findings against the paper** (its known slips; each is computed in the entries above): "
    "eq 14d prints I_I where I_z belongs; eq 7 omits the hip-motor reaction −τ_φ e_y on the "
    "body (legdyn keeps it); eq 13 is the NED restoring-force convention, g(η) = −(gravity "
    "wrench); eq 15 needs the unstated F_z = −mg, τ_x = τ_y = 0; and eq 17's v ≡ 0 needs a "
    "lateral force F_y = m u r that assumption 2 denies (`unicycle` returns it as `F_y`).",
    "**Parameters.** They are named by the paper's symbols, with the lengths α, β, γ of eq 7 "
    "renamed `d_alpha`, `d_beta`, `d_gamma` (γ is also the yaw). Defaults: m = 7 kg for "
    "RHex's 0.53 m body (U. Saranli, M. Buehler, D. E. Koditschek, *RHex: A Simple and Highly "
    "Mobile Hexapod Robot*, International Journal of Robotics Research 20(7), 2001, Table I); "
    "the inertias of a uniform 0.53 × 0.20 × 0.125 m box (width and height assumed); legs "
    "2000 N/m with a 0.16 m rest length (assumed); d_gamma = 2 d_beta so that a level tripod "
    "loads its legs equally. `c_leg` (radial leg damping, used by `rhs` only) is not in the "
    "paper; set it to 0 to recover the paper's undamped legs.",
    "**What `rhs` adds.** A simulation needs what the paper leaves out: flat ground at "
    "z_G = 0, each leg touching only while in stance, pointing down and compressed (a "
    "unilateral spring-damper), its length from the contact geometry.",
    "**Study: alternating-tripod walking** (`python -m studies.hexapod_gait`, 10 s, writes "
    "`out/hexapod_gait.png` and `.csv`; the figure is `docs/hexapod_gait.png`). A "
    "Buehler-clock gait at 0.8 s a leg revolution, a forward-speed controller and a yaw-rate "
    "controller act through the hip torques; the actuation wrench actually produced drives the "
    "unicycle of eq 17. As measured when the study was added (commit a03d641): the heading of "
    "the unicycle and of the 6-DOF body agree (0.991 rad after 10 s, both), roll and pitch "
    "stay below 0.006 rad, but the paths part by 0.95 m after 1.86 m travelled: with no "
    "lateral leg force the 6-DOF body slips sideways (v reaches −0.17 m/s, v̇ = −u r), exactly "
    "the F_y = m u r that the unicycle's v ≡ 0 silently assumes. Plans made on the unicycle "
    "must budget for that side-slip.",
    "![hexapod gait study](../../docs/hexapod_gait.png)",
    "**Study: plan on the unicycle, execute on the hexapod** (`python -m "
    "studies.unicycle_planning`, writes `out/unicycle_planning.{png,csv,json}`; the figure is "
    "`docs/unicycle_planning.png`). Minimum-effort trajectories are planned with `casadi.Opti` "
    "(multiple shooting, RK4, IPOPT) on the generated CasADi `unicycle` (eq 17), with "
    "|F_x|/34.3 N + |τ_z|/3.66 N·m ≤ 1: an assumed traction μ = 0.5 times the static tripod "
    "loads (the leg model itself has no torque or friction limit). They are executed on the "
    "full 12-state hexapod (generated C `rhs`, alternating tripod, RK4 at 1 ms) by an "
    "allocation that inverts eq 5 per stance leg and a tracking controller that steers the "
    "legs' thrust (the legs give no side force). As measured when the study was added (commit "
    "3391d40): start to goal, (0, 0) → (2, 1) m in 8 s, the executed body ends 6.2 mm from "
    "the goal, max/rms deviation from the plan 6.2/2.7 mm, heading within 0.11 rad; around an "
    "obstacle through two waypoints, 3 m in 12 s: 11.2 mm at the goal, max/rms 11.2/4.7 mm, "
    "heading within 0.17 rad. This holds because the plan also pays for the side force m·u·r "
    "that the unicycle's no-side-slip assumption needs and the hexapod's legs cannot give "
    "(eq 5 has F_y = 0), so the robot turns where it is slow. With plain minimum effort the "
    "same cases end 1.4 cm and 9.1 cm from the goal and stray up to 5.9 cm and 32 cm from the "
    "plan. The paper's unicycle plans are implementable on this model only if the planner "
    "respects the missing side force. An infeasible request (40 m in 4 s) raises "
    "`PlanningError` with IPOPT's status.",
    "![unicycle planning study](../../docs/unicycle_planning.png)",
)


def build() -> ModelSpec:
    """The hexapod model as the codegen sees it."""
    return ModelSpec(
        name=NAME,
        title=f"RHex-like hexapod: 6-DOF rigid body on compliant legs ({CITE})",
        reference=REFERENCE,
        frames=__doc__.split("\n\n")[1],
        params=PARAMS,
        functions=functions(),
        equations=equations(),
        notes=NOTES,
    )
