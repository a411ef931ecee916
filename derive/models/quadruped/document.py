"""The equations document of the quadruped: each derived form beside the printed one.

Every entry's difference is computed (:meth:`derive.codegen.spec.Equation.compare`), never
asserted; ``FINDINGS`` close the document with what the derivation and the studies found.
"""

from __future__ import annotations

from functools import partial

import sympy as sp

from derive.codegen.spec import Equation, difference, tex
from derive.mechanics import rotation_y, skew
from derive.mechanics.complement import actuation_matrix
from derive.models.quadruped.parameters import PARAMS, P
from derive.models.quadruped.printed import (
    EQ30_ROWS,
    derived_eq30_rows,
    printed_forms,
    printed_R_coriolis,
)
from derive.models.quadruped.sequences import (
    LEG_GRAVITY,
    TH,
    TH_BAL,
    TH_HOOF,
    THD,
    THDD,
    TORQUE,
    advance,
    advance_centres,
    advance_coriolis_matrix,
    advance_friction_force,
    advance_gravity_force,
    balance,
    hoof,
    propelling,
)

_R = {"real": True}
LATEX_NAMES = {
    **{s: rf"\theta_{k}" for k, s in zip((2, 3, 4), TH, strict=True)},
    **{s: rf"\dot\theta_{k}" for k, s in zip((2, 3, 4), THD, strict=True)},
    **{s: rf"\ddot\theta_{k}" for k, s in zip((2, 3, 4), THDD, strict=True)},
    **{s: rf"C^m_{k}" for k, s in zip((2, 3, 4), TORQUE, strict=True)},
    sp.Symbol("th_hoof", **_R): r"\theta_{hoof}",
    sp.Symbol("th_s", **_R): r"\theta",
    **{prm.symbol: prm.latex for prm in PARAMS if prm.latex},
}


_tex = partial(tex, names=LATEX_NAMES)
_compare = partial(Equation.compare, latex=LATEX_NAMES)


def _zero_or_tex(diff: sp.Matrix) -> str:
    if diff == sp.zeros(*diff.shape):
        return f"zero in all {diff.rows} × {diff.cols} entries (computed)"
    return f"$${_tex(diff)}$$"


def constraint_matrix(mech) -> sp.Matrix:
    """A of eq 8 for a tree of revolute joints: At = 0 row by row, five rows a joint.

    For joint k between parent p (or the ground) and child c at the point O: three rows
    ``V_Gc + Ω_c × (O - G_c) - V_Gp - Ω_p × (O - G_p) = 0`` (O is one point of both bodies) and
    two rows ``n · (Ω_c - Ω_p) = 0`` for the two axes n of the parent perpendicular to the
    joint axis. A is r × 6n with r = 6l - Σ d_i (eq 9).
    """
    n = len(mech.bodies)
    rows = []
    for j in mech.joints:
        child = mech.bodies[j.child]
        frame = sp.eye(3) if j.parent is None else mech.bodies[j.parent].rotation
        normals = [
            frame[:, k] for k in range(3) if sp.simplify(frame[:, k] - j.axis) != sp.zeros(3, 1)
        ]
        block = [sp.zeros(5, 6) for _ in range(n)]
        sides = [(j.child, 1)] + ([] if j.parent is None else [(j.parent, -1)])
        for body, sign in sides:
            r = child.origin - mech.bodies[body].centre
            block[body][:3, :3] = sign * sp.eye(3)
            block[body][:3, 3:] = -sign * skew(r)
            for row, nvec in enumerate(normals):
                block[body][3 + row, 3:] = sign * nvec.T
        rows.append(sp.Matrix.hstack(*block))
    return sp.Matrix.vstack(*rows)


def equations() -> tuple[Equation, ...]:
    """The entries of the equations document: each derived form beside the printed one."""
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
    C_diff = difference(advance_coriolis_matrix(), printed_R_coriolis())
    hoof_offset = rotation_y(TH_HOOF) * sp.Matrix([P["d_4x"], 0, P["d_4z"]])
    a, b, s, c = P["a_s"], P["b_s"], sp.sin(TH_BAL), sp.cos(TH_BAL)
    eq34 = [0, -a * s, -b * c, a * c, -b * s, 1, 0, 0]  # as printed
    A = constraint_matrix(mech)
    at_point = {x: sp.Rational(1, k + 3) for k, x in enumerate(sorted(A.free_symbols, key=str))}
    rank = A.xreplace(at_point).rank()
    AT = difference(A * T, sp.zeros(A.rows, T.cols))
    n_b, n_j, d = len(mech.bodies), len(mech.joints), T.cols
    dims = (
        f"n = {n_b} bodies, l = {n_j} revolute joints (d_i = 1), d = {d}: "
        f"$T^l = A^T\\lambda$ has 6n = {6 * n_b} entries (one wrench a body), A is "
        f"r × 6n = {A.rows} × {A.cols} (r = 6l - Σ d_i = {6 * n_j - n_j}), λ has r = {A.rows}"
    )
    thd_all = sp.Matrix(THD)
    friction_printed = B_no_reaction * (-P["f"] * thd_all)
    entries = (
        Equation(
            "6, 8, 10",
            "dimensions of $T^l$, A and λ, counted on the advance leg",
            f"T^l = A^T\\lambda \\in \\mathbb{{R}}^{{{6 * n_b}}},\\ "
            f"A \\in \\mathbb{{R}}^{{{A.rows} \\times {A.cols}}},\\ "
            f"\\lambda \\in \\mathbb{{R}}^{{{A.rows}}}",
            "T^l = (T_1^{lT} \\dots T_l^{lT})^T\\ (6l),\\ A: 6n \\times 6n,\\ "
            "T^1 = A^t \\lambda,\\ \\lambda: d",
            "typo",
            f"Counted, not assumed: {dims}. A is built joint by joint "
            "(`constraint_matrix`: three rows for the common point of parent and child, two "
            "for the angular rates about the axes perpendicular to the joint axis); its rank "
            f"is {rank} (at a rational test point) and A T is {_zero_or_tex(AT)}. "
            "So $T^l$ is 6n-dimensional (eq 6 prints 6l "
            "and lists $T_1^l \\dots T_l^l$, joints for bodies; the two agree only when l = n, "
            "as on this open leg, not on the closed propelling chain, n = 5, l = 6); A is "
            "r × 6n, not 6n × 6n (eq 8); eq 10's $T^1$ is $T^l$ and λ has one multiplier a "
            "constraint row, r-dimensional, not d (the motorised joints). For the propelling "
            "closure legdyn returns its two multipliers, the ground force on the following "
            "leg's hoof (`propelling_follower_force`).",
        ),
        Equation(
            "19 (constraints, external wrench)",
            "elimination of the constraint wrench by $T^T$",
            "T^T T^l = T^T A^T \\lambda = (A T)^T \\lambda = 0,\\quad "
            "\\tau^m + T^T T^e = I\\ddot\\theta^I + C\\dot\\theta^I - \\tau^f - \\tau^g",
            "(TA)^T\\lambda = 0,\\quad \\tau^m = I\\ddot\\theta^I + C\\dot\\theta^I "
            "- \\tau^f - \\tau^g",
            "typo",
            f"TA is not defined (T is 6n × d = {T.rows} × {T.cols}, A is r × 6n = "
            f"{A.rows} × {A.cols}); the product that vanishes is AT ({A.rows} × {T.cols}, "
            "zero as computed under eq 6, 8, 10, because At = 0 for every θ̇), so "
            "$T^T T^l = (AT)^T\\lambda = 0$. Eq 19 also drops the external wrench $T^e$ of "
            "eq 1 without a word: with it the left side is $\\tau^m + T^T T^e$. The sequence "
            "functions have $T^e = 0$ (ground contact enters as a closure, f(θ) = 0); the "
            "whole robot's `inverse_dynamics` returns the generalised force that the motors "
            "and any contact wrench together must supply.",
        ),
        Equation(
            "25-27",
            "the stacked model of a step j (notation, and why it is not generated)",
            "\\tau^j = h^j\\ddot\\theta^j + H^j,\\ h^j = \\mathrm{blkdiag}(h^j_s),\\ "
            "h^j_s \\in \\mathbb{R}^{q_{j,s} \\times q_{j,s}}\\ (s = 1 \\dots S_j)",
            "\\tau_i^j = h_i^j\\ddot\\theta_i^j + H_i^j\\ (i = 1 \\dots q_j),\\ "
            "h_i^j: q_j \\times q_j,\\ h^j = \\mathrm{diag}(h_1^j \\dots h_{q_j}^j)",
            "notation",
            "$q_j$ is used both for the number of sequences of step j (i = 1 … $q_j$) and "
            "for the size of each block ($h_i^j$ is $q_j \\times q_j$), and 'q_j number of "
            "generalised variables in the sequence j' uses j, the step, for the sequence. "
            "Read: step j has sequences s = 1 … $S_j$, sequence s has $q_{j,s}$ variables, "
            "$h^j$ is square of size $\\sum_s q_{j,s}$. The block-diagonal $h^j$ treats the "
            "sequences as dynamically decoupled; the platform's motion in propelling couples "
            "them (the swinging legs hang from it). Not generated, because eq 26 holds no "
            "expression of its own: its blocks are the generated `<sequence>_mass_matrix` "
            "and `<sequence>_inverse_dynamics` at θ̈ = 0 ($H = C\\dot\\theta - \\tau^f - "
            "\\tau^g$), and which blocks a step stacks, with which leg in which role, is the "
            "gait's run-time choice. `studies/quadruped_walk.py` stacks them per step and "
            "measures the coupling that the block form neglects (Findings).",
        ),
        _compare(
            "23, 37 (τᶠ)",
            "generalised friction $\\tau^f = T^T T^f$, viscous joint torques with reactions",
            advance_friction_force(),
            friction_printed,
            "gap",
            "Derived with $-f\\dot\\theta_j e_j$ on the child of joint j and "
            "$+f\\dot\\theta_j e_j$ on its parent. Printed: $[0^{(3)}; -f\\dot\\theta_i]$ "
            "on each link i alone (shown: $T^T$ of those wrenches, about the joint axes): "
            "without the reaction the knee's friction leaks into the hip-flexion row, as for "
            "the motor torques. Eq 37 also names the body wrenches $\\tau_i^f, \\tau_i^m, "
            "\\tau_i^g$, the symbol eq 22-24 give the generalised actions "
            "$\\tau = T^T T$; the wrenches are $T_i^f, T_i^m, T_i^g$ of eq 1, and the "
            "moment slot holds a scalar where a 3-vector belongs.",
        ),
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
            f"$${_tex(difference(d31, sp.Matrix([pf['31 literal'][k] for k in keys]))[4])}$$ "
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
            f"{_zero_or_tex(difference(derived_eq30_rows(), printed30_matched))}. "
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
            "the corrected $R_i$ gives $\\dot I - 2C$ skew-symmetric "
            "(tests/derivation/test_quadruped.py).",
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
    return tuple(sorted(entries, key=lambda e: PAPER_ORDER.index(e.number)))


PAPER_ORDER = (  # the entries in the paper's order
    "3 (R_i)",
    "6, 8, 10",
    "17",
    "19 (constraints, external wrench)",
    "21",
    "22, 37 (τᵐ)",
    "23, 37 (τᶠ)",
    "24, 37 (τᵍ)",
    "25-27",
    "28",
    "29",
    "30",
    "31",
    "32",
    "33, 34",
    "35, 36",
)


# What the derivation found against the paper and what the studies show (was the README's).
FINDINGS = (
    "**The method as an engine.** `derive/mechanics/complement.py` is the paper's method "
    "made general: bodies with $M_i = \\mathrm{diag}(m I_3, R I R^T)$ and the corrected "
    "$R_i = [[0, 0], [0, S(\\Omega)]]$ (the printed $R_i$ of eq 3 adds $m\\,\\Omega \\times "
    "V_G$ to Newton's equation and drops $\\Omega \\times I \\Omega$: with it "
    "$\\dot I - 2C$ is not skew-symmetric, tested); trees with an optional floating base; "
    "$T = \\partial t / \\partial \\dot\\theta$ (eq 11); closed chains by $f(\\theta) = 0$, "
    "$H = -J_d^{-1} J_i$, $T = Q_i + Q_d H$ (eq 12-17); $\\dot T$ by differentiation; "
    "$I = T^T M T$, $C = T^T M \\dot T + T^T R M T$; gravity as a force wrench, joint torques "
    "with their reaction on the parent, viscous friction (eq 19-24, 37). The movement "
    "sequences are mechanisms of it (`advance_`, `hoof_`, `balance_`, `propelling_` "
    "functions); their forward dynamics use an explicit LDLᵀ and raise where the inertia "
    "matrix, or $J_d$ of the closed chain, is singular.",
    "**Differences from the printed equations** (each computed above): eq 3's $R_i$ is wrong; "
    "eq 6, 8 and 10 miscount (Tˡ is 6n-dimensional, A is r × 6n, λ is r-dimensional: 18, "
    "15 × 18 and 15 on the advance leg, counted from the built A with AT = 0); eq 17 has a "
    "trailing θ̇ᴵ and a transpose too many; eq 19's (TA)ᵀλ is (AT)ᵀλ, and eq 19 drops the "
    "external wrench Tᵉ of eq 1; eq 25-27 use $q_j$ for both the number of sequences and "
    "the size of a block, and their block-diagonal $h^j$ assumes decoupled sequences (not "
    "generated: its blocks are the sequences' functions, the stacking the gait's choice); "
    "eq 31 agrees once the printed letter A is read as the digit 4, and misses the z row of "
    "$V_{G_2}$; eq 30's rows agree where they match ($\\Omega$ in the θ₂-rotated frame), but "
    "two printed rows match nothing and two are missing; eq 32 is a sign convention; eq 37 "
    "loses the reactions of the knee's motor torque and friction on the parent, puts the "
    "weight in the moment slot and names the body wrenches τ, the symbol of the generalised "
    "actions; eq 35-36 (propelling, Fig 5 not available) are inconsistent and re-derived as "
    "a closed chain with the robot's two spacings (hips 2 a_hip apart, hoofs `s_hoof`). "
    "The paper gives no numbers: every default parameter is an assumption, documented in "
    "the parameter table.",
    "**The whole robot by the spatial recursions.** `mass_matrix`, `inverse_dynamics` and "
    "`forward_dynamics` come from `derive/mechanics/spatial.py`, generated as named "
    "intermediates: the composite-rigid-body algorithm (918 operations after CSE, against "
    "2,622 for the symbolic $T^T M T$), the recursive Newton–Euler algorithm (2,147, "
    "against 6,095 for $M \\dot v + C v - \\tau^g$ expanded), and "
    "$\\dot v = M^{-1}(\\tau - b)$ with $b$ from RNEA at $\\dot v = 0$ and an LDLᵀ solve that "
    "eliminates the joints leaf to root, then the base (4,682). `coriolis` and `gravity` are "
    "the paper's $C = T^T M \\dot T + T^T R M T$ and $\\tau^g = T^T T^g$. The tests prove "
    "CRBA = $T^T M T$ (the symbolic form evaluated at random states and parameters, 1e-12) "
    "and RNEA = $M \\dot v + C v - \\tau^g$; `tests/derivation/test_pinocchio.py` loads the "
    "exported URDF into Pinocchio and compares M with `crba`, $\\tau^g$ with "
    "`-computeGeneralizedGravity`, `inverse_dynamics` with `rnea`, $C v$ and the kinetic "
    "energy, for every backend and three parameter sets (worst 1.8e-15 relative). "
    "`forward_dynamics` raises (`p`) unless every mass and principal inertia is positive, "
    "which makes M(q) positive definite for every q.",
    "**Study: one cycle of the walking gait** (`python -m studies.quadruped_walk`, writes "
    "`out/quadruped_walk_torques.{csv,png}` and `out/quadruped_walk.json`). The four steps of "
    "§4.2: fr, hl, fl, hr advance in steps 1-4, the next leg to advance prepares, and the two "
    "others support: (fl, hr) and (fr, hl) diagonal in steps 1 and 3, (fr, hr) and (fl, hl) "
    "lateral in steps 2 and 4, the front one propelling, the hind one following. The "
    "propelling chain stands on either pair because its hips and hoofs have their own "
    "spacings (`s_hoof` 0.45 m diagonal, 0.55 m lateral; with one length for both, as "
    "before, no step closes). A step's sequences run together, stacked as eq 26 stacks them "
    "(11 × 11 block-diagonal $h^j$, equal to the blocks' torques to rounding, below "
    "1e-14 N m); the coupling "
    "the blocks neglect, measured with the whole robot's `inverse_dynamics` for the swinging "
    "legs with the platform accelerating as in propelling, is at most 0.067 N m (hip_y, 5 % "
    "of its 1.23 N m peak). Not in any block: the two swinging legs' weight, 2 × 2.1 kg, "
    "hangs on the platform outside the propelling chain (massless there, as in §4.4.4). The "
    "follower is passive, and a bent unactuated leg takes no load from the platform: the "
    "ground's force on its hoof (λ of eq 10, `propelling_follower_force`) is 5.0-6.2 N "
    "(diagonal) and 6.1-7.2 N (lateral), part of its own links' 14.7 N, of a chain weight of "
    "107.9 N; the propelling leg carries the rest. Peak torques: propelling hoof 31.0 N m, "
    "hip_y 24.5 N m, knee 17.3 N m (mostly holding the platform's weight), balancing 7.7 N m, "
    "advance and preparing hip_y 1.23 N m.",
)
