"""The whole floating-base quadruped (URDF convention: world z up) and its lane split.

The platform and the four legs of §4.1 as one tree: the complement form (T, I = Tᵀ M T, C, τᵍ of
eq 18-24) and the spatial recursions (CRBA, RNEA, an LDLᵀ solve) of the same links; the mass
matrix also as four copies of one leg's program (the legs as SIMD lanes of the optimised C).
"""

from __future__ import annotations

from functools import cache

import sympy as sp

from derive.codegen.spec import FunctionSpec, Input, LaneSplit, Output
from derive.mechanics import euler_rate_matrix, rotation_zyx
from derive.mechanics.complement import (
    Mechanism,
    Tree,
    coriolis,
    generalised_inertia,
    gravity_force,
    twist_rate_matrix,
)
from derive.mechanics.derivatives import coordinate_seeds, forward_mode, jacobians, minv_products
from derive.mechanics.spatial import BodyInertia, Link, Locals, crba, ldl_solve, rnea
from derive.models.quadruped.parameters import CITE, P_SYMBOLS, P, inertia_of

_R = {"real": True}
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
            "platform", P["m_p"], inertia_of("p"), (0, 0, 0), sp.eye(3), (0, 0, 0), NU[:3], NU[3:]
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
            inertia_of(tag),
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
        inertia_of(tag),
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
    return BodyInertia.of(P["m_p"], (0, 0, 0), inertia_of("p"))


def robot_gravity_in_base() -> sp.Matrix:
    """``R_Bᵀ (-g e_z)``: the world's gravity in platform axes (ZYX angles)."""
    return rotation_zyx(*BASE_Q[3:]).T * sp.Matrix(WORLD_GRAVITY)


def robot_mass_matrix_crba(loc: Locals) -> sp.Matrix:
    """M(q) by the composite-rigid-body recursion, its intermediates named in ``loc``.

    The same matrix as Tᵀ M T (eq 20; ``tests/derivation/test_quadruped.py`` proves it), in about a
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
        f"{CITE}, eq 20",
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


def robot_rnea_derivatives(loc: Locals) -> tuple[sp.Matrix, sp.Matrix]:
    """``(∂τ/∂q, ∂τ/∂v)`` of :func:`robot_rnea` at ``v̇`` (the ``vdot`` symbols), by forward mode
    over its named intermediates (:mod:`derive.mechanics.derivatives`); q's coordinates (ZYX
    angles included) are a vector space, so ``∂/∂q`` is the plain partial derivative."""
    tau = robot_rnea(NU_DOT + JOINT_ACCS, loc)
    tangents = forward_mode(loc, coordinate_seeds(Q_ALL, V_ALL), {}, list(tau), len(V_ALL))
    return jacobians(tangents, len(V_ALL))


def robot_forward_dynamics_derivatives(loc: Locals) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
    """``(∂v̇/∂q, ∂v̇/∂v, ∂v̇/∂τ = M⁻¹)``: v̇ by :func:`robot_forward_dynamics`, the RNEA's
    derivatives at that v̇ (held fixed), ``∂v̇/∂x = -M⁻¹ ∂τ/∂x`` with the CRBA's M factorised
    leaves first (Carpentier & Mansard 2018, §IV; no inverse is formed)."""
    lf, lr, lm = Locals(f"{loc.prefix}a_"), Locals(f"{loc.prefix}r_"), Locals(f"{loc.prefix}m_")
    vdot = lf.vector(robot_forward_dynamics(lf), "vdot")
    dq, dv = robot_rnea_derivatives(lr)
    at = dict(zip(NU_DOT + JOINT_ACCS, vdot, strict=True))
    lr.items[:] = [(s, e.xreplace(at)) for s, e in lr.items]
    M = robot_mass_matrix_crba(lm)
    parents = [lk.parent for lk in robot_links()]
    (dadq, dadv), Minv = minv_products(M, parents, True, (dq.xreplace(at), dv.xreplace(at)), lm)
    loc.items.extend(lf.items + lr.items + lm.items)
    return dadq, dadv, Minv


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
    """q̇ = blkdiag(R(Θ), T(Θ), 1) v (eq 3-4 of the hexapod report, ZYX)."""
    roll, pitch, yaw = BASE_Q[3:]
    nu = sp.Matrix(NU)
    return sp.Matrix.vstack(
        rotation_zyx(roll, pitch, yaw) * nu[:3, :],
        euler_rate_matrix(roll, pitch, yaw) * nu[3:, :],
        sp.Matrix(JOINT_RATES),
    )
