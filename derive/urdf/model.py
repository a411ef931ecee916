"""A URDF robot's whole-body dynamics as a :class:`~derive.codegen.spec.ModelSpec`.

:func:`build_model` turns the :class:`~derive.urdf.tree.RobotTree` the parser hands over into
the functions every URDF model has, in Pinocchio's conventions (Carpentier et al., "The
Pinocchio C++ library", 2019), so that a user can swap one for the other:

- floating base: ``q = [x, y, z, qx, qy, qz, qw, joints]`` (the base position in the world,
  the quaternion x y z w, normalised inside), ``v = [linear, angular velocity of the base in
  base axes, joint rates]`` (``JointModelFreeFlyer``); fixed base: ``q = joints``;
- joints in the tree's order (depth first, children in URDF order);
- the world's z axis up, gravity ``-g e_z``;
- frame Jacobians and drifts ``LOCAL_WORLD_ALIGNED``: ``[linear; angular]`` at the frame's
  origin in world axes.

The mechanics is :mod:`derive.mechanics.spatial`'s: CRBA for M, RNEA for the generalised
forces, the articulated-body algorithm for the accelerations, all as named intermediates
body by body, so that each function's straight-line code has the size of its algorithm.
Kinematic constants (joint placements and axes) are numbers folded into the code; every
body's mass, mass centre and inertia and ``g`` are parameters, the URDF's values their
defaults.
"""

from __future__ import annotations

import dataclasses
import re

import sympy as sp

from derive.codegen.spec import FunctionSpec, Guard, Input, ModelSpec, Output, Param
from derive.mechanics.derivatives import (
    base_seeds,
    forward_mode,
    jacobians,
    minv_products,
    rotation_tangents,
)
from derive.mechanics.rotations import skew
from derive.mechanics.spatial import (
    BodyInertia,
    Link,
    Locals,
    aba,
    composite_inertias,
    crba,
    forward_pass,
    joint_transform,
    motion_subspace,
    rnea,
    world_poses,
)
from derive.urdf.tree import Body, RobotTree

_R = {"real": True}
G_DEFAULT = 9.81  # m/s^2, Pinocchio's default model.gravity
QUAT_GUARD = 1e-12  # |quaternion|^2 must exceed this
THETA2_FLOOR = 1e-200  # |omega|^2 floor in integrate: sqrt, its cube stay normal doubles
SMALL_THETA2 = 1e-4  # below this |omega|^2, integrate uses the Taylor series of its functions
_SNAP = 1e-14


def _num(x: float) -> sp.Expr:
    """A kinematic constant as a sympy number: exact 0, ±1 and integers snapped (round-off of
    the URDF's rpy, below 1e-14, would otherwise leave dense rotation matrices)."""
    x = float(x)
    r = round(x)
    if abs(x - r) < _SNAP:
        return sp.Integer(r)
    return sp.Float(x)


def _ident(name: str) -> str:
    """A link or joint name as an identifier fragment (non-word characters to ``_``)."""
    return re.sub(r"\W", "_", name)


def _is_identity(rotation) -> bool:
    return all(_num(rotation[i][j]) == (1 if i == j else 0) for i in range(3) for j in range(3))


@dataclasses.dataclass(frozen=True)
class _Robot:
    """The tree in symbols: links of the spatial recursions, the base, inputs, parameters."""

    tree: RobotTree
    floating: bool
    links: tuple[Link, ...]
    base: BodyInertia
    q: tuple[sp.Symbol, ...]
    v: tuple[sp.Symbol, ...]
    a: tuple[sp.Symbol, ...]
    tau: tuple[sp.Symbol, ...]
    g: sp.Symbol
    params: tuple[Param, ...]
    masses: tuple[sp.Symbol, ...]  # of the bodies that move (the root's when floating)

    @property
    def nj(self) -> int:
        return len(self.links)

    @property
    def nv(self) -> int:
        return len(self.v)


def _body_params(body: Body, tag: str, source: str) -> tuple[Param, ...]:
    """The ten inertial parameters of one body: m, mass centre, inertia about it (6)."""
    ine = body.inertial
    out = [Param(f"m_{tag}", float(ine.mass), "kg", f"mass of body {body.name}", source)]
    for k, axis in enumerate("xyz"):
        out.append(
            Param(
                f"c{axis}_{tag}",
                float(ine.com[k]),
                "m",
                f"{axis} of the mass centre of {body.name} in its axes",
                source,
            )
        )
    for i, j in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)):
        ij = "xyz"[i] + "xyz"[j]
        out.append(
            Param(
                f"I{ij}_{tag}",
                float(ine.inertia[i][j]),
                "kg m^2",
                f"inertia I_{ij} of {body.name} about its mass centre, body axes",
                source,
            )
        )
    return tuple(out)


def _inertia_symbols(tag: str) -> tuple[sp.Symbol, tuple[sp.Symbol, ...], sp.Matrix]:
    m = sp.Symbol(f"m_{tag}", **_R)
    c = tuple(sp.Symbol(f"c{a}_{tag}", **_R) for a in "xyz")
    s = {ij: sp.Symbol(f"I{ij}_{tag}", **_R) for ij in ("xx", "xy", "xz", "yy", "yz", "zz")}
    inertia = sp.Matrix(
        [
            [s["xx"], s["xy"], s["xz"]],
            [s["xy"], s["yy"], s["yz"]],
            [s["xz"], s["yz"], s["zz"]],
        ]
    )
    return m, c, inertia


def _symbols(tree: RobotTree) -> _Robot:
    """Check the tree and give it symbols: the links, the base, the inputs, the parameters."""
    if tree.base not in ("floating", "fixed"):
        raise ValueError(f"{tree.source}: base must be 'floating' or 'fixed', not {tree.base!r}")
    if not tree.bodies or tree.bodies[0].parent is not None:
        raise ValueError(f"{tree.source}: bodies[0] must be the root")
    floating = tree.base == "floating"
    tags = [_ident(b.name) for b in tree.bodies]
    if len(set(tags)) != len(tags):
        raise ValueError(f"{tree.source}: body names {tags} clash once made identifiers")
    joints = [_ident(b.joint) for b in tree.bodies[1:]]
    if len(set(joints)) != len(joints):
        raise ValueError(f"{tree.source}: joint names {joints} clash once made identifiers")
    source = f"{tree.source} (URDF)"
    params: list[Param] = []
    masses: list[sp.Symbol] = []
    if floating:
        params += _body_params(tree.bodies[0], tags[0], source)
        m0, c0, i0 = _inertia_symbols(tags[0])
        base = BodyInertia.of(m0, c0, i0)
        masses.append(m0)
    else:
        base = BodyInertia.of(sp.S.Zero, (0, 0, 0), sp.zeros(3, 3))
    qj = tuple(sp.Symbol(f"q_{j}", **_R) for j in joints)
    vj = tuple(sp.Symbol(f"v_{j}", **_R) for j in joints)
    links = []
    for k, body in enumerate(tree.bodies[1:], start=1):
        if body.mimic is not None:
            raise ValueError(
                f"{tree.source}: joint {body.joint!r} is a <mimic> joint, which is not supported"
            )
        if body.kind not in ("revolute", "prismatic"):
            raise ValueError(f"{tree.source}: joint {body.joint!r} has kind {body.kind!r}")
        if body.parent is None or not 0 <= body.parent < k:
            raise ValueError(f"{tree.source}: body {body.name!r}: parent must come before it")
        params += _body_params(body, tags[k], source)
        m, c, inertia = _inertia_symbols(tags[k])
        masses.append(m)
        rot = body.placement.rotation
        links.append(
            Link(
                name=tags[k],
                parent=None if body.parent == 0 else body.parent - 1,
                axis=tuple(_num(a) for a in body.axis),
                angle=qj[k - 1],
                rate=vj[k - 1],
                offset=tuple(_num(t) for t in body.placement.translation),
                mass=m,
                com=c,
                inertia=inertia,
                kind=body.kind,
                rotation=None
                if _is_identity(rot)
                else tuple(tuple(_num(x) for x in row) for row in rot),
            )
        )
    params.append(Param("g", G_DEFAULT, "m/s^2", "gravitational acceleration", "Pinocchio"))
    if floating:
        q = sp.symbols("base_x base_y base_z base_qx base_qy base_qz base_qw", **_R) + qj
        v = sp.symbols("base_vx base_vy base_vz base_wx base_wy base_wz", **_R) + vj
        a = sp.symbols("base_ax base_ay base_az base_alx base_aly base_alz", **_R)
        tau = sp.symbols("base_fx base_fy base_fz base_nx base_ny base_nz", **_R)
    else:
        q, v, a, tau = qj, vj, (), ()
    a = tuple(a) + tuple(sp.Symbol(f"a_{j}", **_R) for j in joints)
    tau = tuple(tau) + tuple(sp.Symbol(f"tau_{j}", **_R) for j in joints)
    return _Robot(
        tree,
        floating,
        tuple(links),
        base,
        tuple(q),
        tuple(v),
        a,
        tau,
        sp.Symbol("g", **_R),
        tuple(params),
        tuple(masses),
    )


def quaternion_rotation(x, y, z, w) -> sp.Matrix:
    """The rotation of the unit quaternion ``(x, y, z, w) / |·|`` (Hamilton, w the scalar):
    ``R = 1 + s [w S(u) + S(u)²]``, ``u = (x, y, z)``, ``s = 2 / |q|²`` (exact for any
    non-zero q: the rotation of the normalised quaternion)."""
    u = sp.Matrix([x, y, z])
    s = 2 / (x * x + y * y + z * z + w * w)
    K = skew(u)
    return sp.eye(3) + s * (w * K + K * K)


def _base_pose(rb: _Robot, loc: Locals) -> tuple[sp.Matrix, sp.Matrix]:
    """The base's rotation (normalised quaternion) and position in the world, named."""
    if not rb.floating:
        return sp.eye(3), sp.zeros(3, 1)
    x, y, z, qx, qy, qz, qw = rb.q[:7]
    R0 = sp.Matrix(3, 3, list(loc.vector(quaternion_rotation(qx, qy, qz, qw), "R_base")))
    return R0, sp.Matrix([x, y, z])


def _quaternion_guard(rb: _Robot) -> tuple[Guard, ...]:
    if not rb.floating:
        return ()
    qx, qy, qz, qw = rb.q[3:7]
    return (
        Guard(
            qx * qx + qy * qy + qz * qz + qw * qw,
            QUAT_GUARD,
            "q",
            "the base quaternion q[3:7] = (qx, qy, qz, qw) is zero: it cannot be normalised",
            True,
        ),
    )


def _gravity_in_base(rb: _Robot, R0: sp.Matrix) -> sp.Matrix:
    return R0.T * sp.Matrix([0, 0, -rb.g])


def _base_twist(rb: _Robot, rates: bool = True) -> sp.Matrix:
    return sp.Matrix(rb.v[:6]) if rb.floating and rates else sp.zeros(6, 1)


def _general_forces(rb: _Robot, loc: Locals, rates: bool, accels: bool, gravity: bool):
    """RNEA ``M a + C v - τᵍ`` with the velocities, accelerations and gravity switched on or
    off (off: zero), in the model's v order."""
    R0, _ = _base_pose(rb, loc) if gravity else (sp.eye(3), None)
    links = rb.links if rates else tuple(dataclasses.replace(lk, rate=0) for lk in rb.links)
    g = _gravity_in_base(rb, R0) if gravity else sp.zeros(3, 1)
    if accels:
        acc = list(rb.a) if rb.floating else [0] * 6 + list(rb.a)
    else:
        acc = [0] * (6 + rb.nj)
    tau = rnea(rb.base, links, _base_twist(rb, rates), acc, g, loc)
    return tau if rb.floating else tau[6:, :]


def _mass_matrix(rb: _Robot, loc: Locals) -> sp.Matrix:
    M = crba(rb.base, rb.links, loc)
    return M if rb.floating else M[6:, 6:]


def _forward_dynamics(rb: _Robot, loc: Locals) -> sp.Matrix:
    """The articulated-body algorithm (:func:`derive.mechanics.spatial.aba`)."""
    R0, _ = _base_pose(rb, loc)
    return aba(
        rb.base, rb.links, _base_twist(rb), rb.tau, _gravity_in_base(rb, R0), loc, rb.floating
    )


def _named_base_rotation(rb: _Robot, loc: Locals) -> sp.Matrix:
    """The base rotation as ``loc`` named it (``R_base_k``; the identity for a fixed base)."""
    if not rb.floating:
        return sp.eye(3)
    named = {s.name: s for s, _ in loc.items}
    return sp.Matrix(3, 3, [named[f"{loc.prefix}R_base_{k}"] for k in range(9)])


def _rnea_derivatives(rb: _Robot, loc: Locals) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
    """``τ = RNEA(q, v, a)`` and its forward-mode derivatives ``(∂τ/∂q, ∂τ/∂v)`` (tangent
    space; :mod:`derive.mechanics.derivatives`), each derivative a named intermediate."""
    tau = _general_forces(rb, loc, True, True, True)
    R0 = _named_base_rotation(rb, loc)
    seeds = base_seeds(rb.q, rb.v, R0, rb.floating)
    tangents = forward_mode(loc, seeds, rotation_tangents(R0), list(tau), rb.nv)
    dq, dv = jacobians(tangents, rb.nv)
    return tau, dq, dv


def _inverse_dynamics_derivatives(rb: _Robot, loc: Locals) -> tuple[sp.Matrix, sp.Matrix]:
    """``(∂τ/∂q, ∂τ/∂v)`` of the RNEA (Carpentier & Mansard 2018's quantities)."""
    _, dq, dv = _rnea_derivatives(rb, loc)
    return dq, dv


def _forward_dynamics_derivatives(
    rb: _Robot, loc: Locals
) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
    """``(∂a/∂q, ∂a/∂v, M⁻¹)``: ``a`` by the ABA, ``∂τ/∂(q, v)`` of the RNEA at that ``a``
    (held fixed), then ``∂a/∂x = -M⁻¹ ∂τ/∂x`` and ``M⁻¹`` by the sparse ``Lᵀ D L`` of the
    CRBA's M, leaves first (Carpentier & Mansard 2018, §IV)."""
    la, lm, lr = Locals(f"{loc.prefix}a_"), Locals(f"{loc.prefix}m_"), Locals(f"{loc.prefix}r_")
    acc = la.vector(_forward_dynamics(rb, la), "acc")
    _, dq, dv = _rnea_derivatives(rb, lr)
    at = dict(zip(rb.a, acc, strict=True))
    lr.items[:] = [(s, e.xreplace(at)) for s, e in lr.items]
    dq, dv = dq.xreplace(at), dv.xreplace(at)
    M = _mass_matrix(rb, lm)
    parents = [lk.parent for lk in rb.links]
    (dadq, dadv), Minv = minv_products(M, parents, rb.floating, (dq, dv), lm)
    loc.items.extend(la.items + lr.items + lm.items)
    return dadq, dadv, Minv


def _first_moments(rb: _Robot, loc: Locals) -> tuple[sp.Expr, sp.Matrix]:
    """Total mass and first moment ``Σ m_i c_i`` in root axes at the root's origin, leaf to
    root: ``h_λ += m_i r_i + R_i h_i``."""
    n = rb.nj
    m = [lk.mass for lk in rb.links]
    h = [lk.mass * sp.Matrix(lk.com) for lk in rb.links]
    m0, h0 = rb.base.m, rb.base.h
    for k in reversed(range(n)):
        lk = rb.links[k]
        R, r = joint_transform(lk)
        hk = loc.vector(h[k], f"h_{lk.name}")
        moved = m[k] * r + R * hk
        if lk.parent is None:
            m0, h0 = m0 + m[k], h0 + moved
        else:
            m[lk.parent] += m[k]
            h[lk.parent] = h[lk.parent] + moved
    return loc.bind(m0, "mass"), loc.vector(h0, "h_root")


def _frame_poses(rb: _Robot, frames, loc: Locals):
    """World ``(R, p)`` of each frame and of each body, named."""
    R0, p0 = _base_pose(rb, loc)
    poses = [(R0, p0), *world_poses(rb.links, R0, p0, loc)]
    out = []
    for fr in frames:
        Rb, pb = poses[fr.body]
        Rf = sp.Matrix([[_num(x) for x in row] for row in fr.placement.rotation])
        pf = sp.Matrix([_num(x) for x in fr.placement.translation])
        tag = _ident(fr.name)
        p = loc.vector(pb + Rb * pf, f"pf_{tag}")
        out.append((Rb * Rf, p, Rb, pb))
    return out, poses


def _ancestors(rb: _Robot, body: int) -> list[int]:
    """Link indices (body - 1) from ``body`` to the root."""
    chain = []
    k = body - 1
    while k is not None and k >= 0:
        chain.append(k)
        k = rb.links[k].parent
    return chain


def _frame_jacobians(rb: _Robot, frames, loc: Locals) -> sp.Matrix:
    """``J`` of each frame, ``LOCAL_WORLD_ALIGNED`` ``[linear; angular]``, stacked 6 nf × nv.

    Column of joint j (axis ``a_j = R_j u_j`` at ``o_j``): revolute ``[a_j × (p - o_j); a_j]``,
    prismatic ``[a_j; 0]``; base (floating): linear ``R₀``, angular ``[R₀ e_k × (p - p₀); R₀ e_k]``.
    """
    fposes, poses = _frame_poses(rb, frames, loc)
    off = 6 if rb.floating else 0
    J = sp.zeros(6 * len(frames), rb.nv)
    axes = {}
    for f, fr in enumerate(frames):
        _, p, _, _ = fposes[f]
        rows = slice(6 * f, 6 * f + 6)
        if rb.floating:
            R0, p0 = poses[0]
            d = p - p0
            for k in range(3):
                e = R0[:, k]
                J[rows, k] = sp.Matrix.vstack(e, sp.zeros(3, 1))
                J[rows, 3 + k] = sp.Matrix.vstack(e.cross(d), e)
        for j in _ancestors(rb, fr.body):
            lk = rb.links[j]
            Rj, oj = poses[j + 1]
            if j not in axes:
                axes[j] = loc.vector(
                    Rj * motion_subspace(lk)[:3, :]
                    if lk.kind == "prismatic"
                    else Rj * motion_subspace(lk)[3:, :],
                    f"ax_{lk.name}",
                )
            a = axes[j]
            if lk.kind == "prismatic":
                J[rows, off + j] = sp.Matrix.vstack(a, sp.zeros(3, 1))
            else:
                J[rows, off + j] = sp.Matrix.vstack(a.cross(p - oj), a)
    return J


def _frame_drifts(rb: _Robot, frames, loc: Locals) -> sp.Matrix:
    """The classical acceleration of each frame's origin at a = 0, ``[linear; angular]`` in
    world axes: with body twist ``[v; ω]``, acceleration ``[a; α]`` and the frame at ``r``,
    ``R_b (a + α × r + ω × (v + ω × r))`` and ``R_b α`` (Featherstone 2008, eq 2.37)."""
    R0, p0 = _base_pose(rb, loc)
    poses = [(R0, p0), *world_poses(rb.links, R0, p0, loc)]
    v0 = _base_twist(rb)
    vel, acc, _ = forward_pass(rb.links, v0, sp.zeros(6, 1), [0] * rb.nj, loc, momenta=False)
    vel, acc = [v0, *vel], [sp.zeros(6, 1), *acc]
    out = []
    for fr in frames:
        Rb = poses[fr.body][0]
        r = sp.Matrix([_num(x) for x in fr.placement.translation])
        v, w = vel[fr.body][:3, :], vel[fr.body][3:, :]
        a, al = acc[fr.body][:3, :], acc[fr.body][3:, :]
        lin = a + al.cross(r) + w.cross(v + w.cross(r))
        out += [*(Rb * lin), *(Rb * al)]
    return sp.Matrix(out)


def _centroidal(rb: _Robot, loc: Locals) -> sp.Matrix:
    """Pinocchio's ``Ag`` (6 × nv): ``h_G = Ag v``, linear and angular momentum about the mass
    centre in world axes (Orin, Goswami & Lee 2013, eq 20).

    Column of joint j: the momentum ``F_j = I^c_j S_j`` of its subtree's composite inertia
    moving with the joint. On a shallow tree (mean depth ≤ 2, the quadrupeds) the CRBA's base
    rows carry every ``F_j`` to the base, ``[l; k]`` in base axes at its origin, and then
    ``Ag = [R₀ l; R₀ (k - c × l)]`` (``c`` the mass centre in base axes). On a deeper tree
    each ``F_j`` goes to the world in one step, ``[R_j f; R_j n + (p_j - G) × R_j f]``,
    instead of joint by joint (n transforms, not Σ depth).
    """
    depth = [len(_ancestors(rb, k + 1)) for k in range(rb.nj)]
    if sum(depth) <= 2 * rb.nj:
        M = crba(rb.base, rb.links, loc)
        R0, _ = _base_pose(rb, loc)
        m, h = M[0, 0], sp.Matrix([M[5, 1], M[3, 2], M[4, 0]])
        c = loc.vector(h / m, "c_root")
        cols = range(0 if rb.floating else 6, 6 + rb.nj)
        Ag = sp.zeros(6, len(cols))
        for n, col in enumerate(cols):
            lin, ang = M[:3, col], M[3:6, col]
            Ag[:3, n] = R0 * lin
            Ag[3:, n] = R0 * (ang - c.cross(lin))
        return Ag
    base_c, comp = composite_inertias(rb.base, rb.links, loc)
    R0, p0 = _base_pose(rb, loc)
    poses = world_poses(rb.links, R0, p0, loc)
    G = loc.vector(p0 + R0 * base_c.h / base_c.m, "com")
    cols = []
    if rb.floating:
        d0 = p0 - G
        for k in range(6):
            f = base_c.times(sp.Matrix([1 if i == k else 0 for i in range(6)]))
            fw = R0 * f[:3, :]
            cols.append(sp.Matrix.vstack(fw, R0 * f[3:, :] + d0.cross(fw)))
    for j, lk in enumerate(rb.links):
        Rj, pj = poses[j]
        F = loc.vector(comp[j].times(motion_subspace(lk)), f"F_{lk.name}")
        fw = loc.vector(Rj * F[:3, :], f"Fw_{lk.name}")
        cols.append(sp.Matrix.vstack(fw, Rj * F[3:, :] + (pj - G).cross(fw)))
    return sp.Matrix.hstack(*cols)


def _kinetic_energy(rb: _Robot, loc: Locals) -> sp.Expr:
    """``½ Σ v_iᵀ I_i v_i`` over the bodies (equal to ½ vᵀ M v)."""
    v0 = _base_twist(rb)
    vel, _, mom = forward_pass(rb.links, v0, sp.zeros(6, 1), [0] * rb.nj, loc)
    total = v0.dot(rb.base.times(v0)) + sum(
        (v.dot(h) for v, h in zip(vel, mom, strict=True)), sp.S.Zero
    )
    return total / 2


def _integrate(rb: _Robot) -> sp.Matrix:
    """Pinocchio's ``integrate(q, v)``: joints ``q + v``; the free flyer ``M₀ exp6(v)``.

    ``exp6``: ``R = exp(S(ω))``, ``p = V(ω) v``, ``V = 1 + (1 - cos θ)/θ² S(ω) + (θ - sin θ)/θ³
    S(ω)²`` (Murray, Li & Sastry 1994, eq 2.36), θ = |ω|; the quaternion ``q̂ ⊗ (sin(θ/2) ω/θ,
    cos(θ/2))`` with q̂ = q / |q|, sign-flipped as Pinocchio does so that it stays in q's
    hemisphere. Below θ² = 1e-4 (:data:`SMALL_THETA2`) the four functions of θ are their Taylor
    series in θ² to θ⁶ (truncation below 1e-18 relative there), so that the value and every
    derivative stay finite at and near ω = 0, where a solver's q ⊕ v Δt sits (the closed forms'
    derivatives divide by θ⁴ and overflow); above it the closed forms, θ² floored at 1e-200 so
    that a backend evaluating both branches (NumPy) computes no 0/0.
    """
    off = 7 if rb.floating else 0
    joints = [rb.q[off + j] + rb.v[(6 if rb.floating else 0) + j] for j in range(rb.nj)]
    if not rb.floating:
        return sp.Matrix(joints)
    x, y, z, qx, qy, qz, qw = rb.q[:7]
    vl, w = sp.Matrix(rb.v[:3]), sp.Matrix(rb.v[3:6])
    t2 = w.dot(w)
    t2s = sp.Max(t2, THETA2_FLOOR)  # keeps θ, θ² and θ³ normal numbers at ω = 0
    th = sp.sqrt(t2s)
    # (1 - cos θ)/θ² = 2 sin²(θ/2)/θ² and sin(θ/2)/θ carry no cancellation; the error of
    # (θ - sin θ)/θ³ at small θ (~ε/θ²) is multiplied by S(ω)² (~θ²): ~ε |v| in p.
    small = t2 < SMALL_THETA2
    series = (  # (1 - cos θ)/θ², (θ - sin θ)/θ³, sin(θ/2)/θ, cos(θ/2) in t = θ²
        (sp.Rational(1, 2), sp.Rational(-1, 24), sp.Rational(1, 720), sp.Rational(-1, 40320)),
        (sp.Rational(1, 6), sp.Rational(-1, 120), sp.Rational(1, 5040), sp.Rational(-1, 362880)),
        (sp.Rational(1, 2), sp.Rational(-1, 48), sp.Rational(1, 3840), sp.Rational(-1, 645120)),
        (sp.S.One, sp.Rational(-1, 8), sp.Rational(1, 384), sp.Rational(-1, 46080)),
    )
    closed = (
        2 * sp.sin(th / 2) ** 2 / t2s,
        (th - sp.sin(th)) / (t2s * th),
        sp.sin(th / 2) / th,
        sp.cos(th / 2),
    )
    a, b, s, c = (
        sp.Piecewise((k0 + t2 * (k1 + t2 * (k2 + t2 * k3)), small), (f, True))
        for (k0, k1, k2, k3), f in zip(series, closed, strict=True)
    )
    K = skew(w)
    V = sp.eye(3) + a * K + b * K * K
    R0 = quaternion_rotation(qx, qy, qz, qw)
    p = sp.Matrix([x, y, z]) + R0 * (V * vl)
    n = sp.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    # the hemisphere's sign from the closed form of cos(θ/2) (near 1 in the series' range)
    sign = sp.Piecewise((-1, closed[3] < 0), (1, True))
    u1, w1 = sp.Matrix([qx, qy, qz]) / n, qw / n
    u2, w2 = s * w * sign, c * sign
    u = w1 * u2 + w2 * u1 + u1.cross(u2)  # Hamilton product q̂ ⊗ dq
    return sp.Matrix([*p, *u, w1 * w2 - u1.dot(u2), *joints])


def _m_sparsity(M: sp.Matrix, names: tuple[str, ...]) -> str:
    """M's structural zeros as a text grid (``x`` non-zero, ``.`` zero)."""
    rows = [
        "".join("x" if M[i, j] != 0 else "." for j in range(M.shape[1])) for i in range(M.shape[0])
    ]
    nz = sum(r.count("x") for r in rows)
    grid = "\n".join(f"    {r}  {names[i]}" for i, r in enumerate(rows))
    return (
        f"Sparsity of M ({nz} of {M.shape[0] * M.shape[1]} entries structurally non-zero; rows "
        f"and columns in V_NAMES order):\n\n{grid}"
    )


def _tree_text(rb: _Robot) -> str:
    """The tree after merging fixed joints, as a Markdown table."""
    t = rb.tree
    lines = [
        f"Robot `{t.name}` from `{t.source}`, {t.base} base, {len(t.bodies)} bodies after "
        "merging fixed joints (their links stay named frames). Conventions are Pinocchio's: "
        "floating base q = [x, y, z, qx, qy, qz, qw, joints], v = [linear, angular velocity of "
        "the base in base axes, joint rates]; world z up, gravity -g e_z; frame Jacobians "
        "LOCAL_WORLD_ALIGNED [linear; angular].",
        "",
        "| body | parent | joint | kind | axis | placement xyz |",
        "|---|---|---|---|---|---|",
    ]
    for b in t.bodies:
        parent = "world" if b.parent is None else t.bodies[b.parent].name
        joint = b.joint or ("free flyer" if rb.floating else "fixed")
        axis = " ".join(f"{a:g}" for a in b.axis) if b.kind != "root" else ""
        xyz = " ".join(f"{c:g}" for c in b.placement.translation)
        lines.append(f"| {b.name} | {parent} | {joint} | {b.kind} | {axis} | {xyz} |")
    return "\n".join(lines)


_DERIVATIVES_NOTE = (
    "Derivatives: `inverse_dynamics_derivatives` and `forward_dynamics_derivatives` sit in the "
    "table right after `inverse_dynamics` and `forward_dynamics`, whose op counts they compare "
    "with. They are forward mode over the RNEA's named intermediates (Carpentier & Mansard, "
    "Analytical Derivatives of Rigid Body Dynamics Algorithms, 2018, give the same quantities "
    "by analytical recursions): each body's quantities are carried along every direction that "
    "moves them (the base's six velocities and three rotations, its ancestors' angles and "
    "rates), so ∂τ/∂(q, v) costs several RNEAs; `forward_dynamics_derivatives` holds an ABA for"
    " a, those RNEA derivatives at that a, the CRBA's M and 3 nv sparse triangular solve pairs "
    "with its leaves-first LᵀDL (∂a/∂x = -M⁻¹ ∂τ/∂x, ∂a/∂τ = M⁻¹; no inverse is formed)."
)
"""The equations document's note on the two derivative functions."""


def build_model(
    tree: RobotTree, frames: tuple[str, ...] = (), derivatives: bool = False
) -> ModelSpec:
    """The generated functions of a URDF robot (module docstring: conventions).

    Parameters
    ----------
    tree : the parsed robot.
    frames : extra frame (link) names beyond the leaf links.
    derivatives : also ``inverse_dynamics_derivatives`` and ``forward_dynamics_derivatives``
        (off by default: they multiply the C compile time by about 14 on solo12, 5 s to 71 s).

    Returns
    -------
    ModelSpec
        ``mass_matrix``, ``nonlinear_effects``, ``generalized_gravity``, ``inverse_dynamics``,
        ``forward_dynamics``, ``inverse_dynamics_derivatives``,
        ``forward_dynamics_derivatives``, ``frame_positions``, ``frame_rotations``,
        ``frame_jacobians``, ``frame_drifts``, ``center_of_mass``, ``centroidal_momentum_matrix``,
        ``kinetic_energy``, ``potential_energy``, ``integrate``.

    Raises
    ------
    ValueError
        For an unknown frame, a mimic joint or a tree that is not one.
    """
    rb = _symbols(tree)
    by_name = {f.name: f for f in tree.frames}
    names = list(tree.leaves)
    for fr in frames:
        if fr not in by_name:
            raise ValueError(
                f"{tree.source}: frames: unknown link {fr!r}; links: {sorted(by_name)}"
            )
        if fr not in names:
            names.append(fr)
    fsel = tuple(by_name[n] for n in names)
    nf, nv, nq = len(fsel), rb.nv, len(rb.q)
    joint_names = tuple(b.joint for b in tree.bodies[1:])
    if rb.floating:
        q_names = ("x", "y", "z", "qx", "qy", "qz", "qw", *joint_names)
        v_names = ("vx", "vy", "vz", "wx", "wy", "wz", *joint_names)
        qdoc = "q = [x, y, z, qx, qy, qz, qw, joint positions], order Q_NAMES"
        vdoc = "v = [base linear, angular velocity in base axes, joint rates], order V_NAMES"
    else:
        q_names = v_names = joint_names
        qdoc, vdoc = "joint positions, order Q_NAMES", "joint rates, order V_NAMES"
    q = Input.vector("q", rb.q, "m, rad", qdoc)
    v = Input.vector("v", rb.v, "m/s, rad/s", vdoc)
    a = Input.vector("a", rb.a, "m/s^2, rad/s^2", "generalised acceleration (v order)")
    tau = Input.vector("tau", rb.tau, "N, N m", "generalised force (v order)")
    p = Input.vector("p", tuple(prm.symbol for prm in rb.params), "SI", "parameters, PARAM_NAMES")
    guard = _quaternion_guard(rb)
    mass = Guard(
        sum(rb.masses, sp.S.Zero), 0.0, "p", "the total mass (sum of m_* in p) must be > 0", True
    )
    src = "Featherstone 2008"

    def fn(name, summary, eqs, ins, outs_of, guards=()):
        loc = Locals("w_")
        outs = outs_of(loc)
        return FunctionSpec(name, summary, eqs, ins, outs, tuple(guards), locals=tuple(loc.items))

    fs = [
        fn(
            "mass_matrix",
            "Joint-space inertia M(q) (nv × nv, full), by the composite-rigid-body algorithm.",
            f"{src} §6.2 (CRBA)",
            (q, p),
            lambda loc: (Output.of("M", _mass_matrix(rb, loc), "SI", "M(q)", (nv, nv)),),
        ),
        fn(
            "nonlinear_effects",
            "Bias forces C(q, v) v + g(q) (Pinocchio's nle), by RNEA at a = 0.",
            f"{src} §5.3 (RNEA)",
            (q, v, p),
            lambda loc: (
                Output.of("nle", _general_forces(rb, loc, True, False, True), "N, N m", "C v + g"),
            ),
            guard,
        ),
        fn(
            "generalized_gravity",
            "Generalised gravity g(q) (the force that holds the robot still), by RNEA.",
            f"{src} §5.3 (RNEA)",
            (q, p),
            lambda loc: (
                Output.of("g_q", _general_forces(rb, loc, False, False, True), "N, N m", "g(q)"),
            ),
            guard,
        ),
        fn(
            "inverse_dynamics",
            "Inverse dynamics τ = M(q) a + C(q, v) v + g(q), by RNEA.",
            f"{src} §5.3 (RNEA)",
            (q, v, a, p),
            lambda loc: (
                Output.of("tau", _general_forces(rb, loc, True, True, True), "N, N m", "τ"),
            ),
            guard,
        ),
        fn(
            "forward_dynamics",
            "Forward dynamics a = M⁻¹ (τ - C v - g) by the articulated-body algorithm (no "
            "mass matrix, no inverse).",
            f"{src} §7.3, §9.3 (ABA)",
            (q, v, tau, p),
            lambda loc: (Output.of("a", _forward_dynamics(rb, loc), "m/s^2, rad/s^2", "a"),),
            guard,
        ),
        *(
            (
                fn(
                    "inverse_dynamics_derivatives",
                    "Derivatives of the inverse dynamics (Pinocchio's "
                    "computeRNEADerivatives): ∂τ/∂q (tangent space: along δ of τ(q ⊕ δ)) and "
                    "∂τ/∂v, each nv × nv, by forward mode over the RNEA's named intermediates.",
                    f"Carpentier & Mansard 2018; {src} §5.3 (RNEA)",
                    (q, v, a, p),
                    lambda loc: tuple(
                        Output.of(n, d, "N, N m per unit", doc, (nv, nv))
                        for n, d, doc in zip(
                            ("dtau_dq", "dtau_dv"),
                            _inverse_dynamics_derivatives(rb, loc),
                            ("∂τ/∂q (tangent space)", "∂τ/∂v"),
                            strict=True,
                        )
                    ),
                    guard,
                ),
                fn(
                    "forward_dynamics_derivatives",
                    "Derivatives of the forward dynamics (Pinocchio's "
                    "computeABADerivatives): ∂a/∂q (tangent space), ∂a/∂v and ∂a/∂τ = M⁻¹, "
                    "each nv × nv: -M⁻¹ ∂τ/∂(q, v) at the ABA's a, M⁻¹ applied by the sparse "
                    "LᵀDL factor of the CRBA's M.",
                    f"Carpentier & Mansard 2018 §IV; {src} §6.5, §7.3",
                    (q, v, tau, p),
                    lambda loc: tuple(
                        Output.of(n, d, "SI", doc, (nv, nv))
                        for n, d, doc in zip(
                            ("da_dq", "da_dv", "da_dtau"),
                            _forward_dynamics_derivatives(rb, loc),
                            ("∂a/∂q (tangent space)", "∂a/∂v", "∂a/∂τ = M⁻¹"),
                            strict=True,
                        )
                    ),
                    guard,
                ),
            )
            if derivatives
            else ()
        ),
        fn(
            "frame_positions",
            "World positions of the frames FRAME_NAMES (nf × 3).",
            "forward kinematics",
            (q,),
            lambda loc: (
                Output.of(
                    "pos",
                    [x for f in _frame_poses(rb, fsel, loc)[0] for x in f[1]],
                    "m",
                    "frame origins",
                    (nf, 3),
                ),
            ),
            guard,
        ),
        fn(
            "frame_rotations",
            "World rotations of the frames FRAME_NAMES, stacked (3 nf × 3; reshape to "
            "(nf, 3, 3)): frame axes in world axes.",
            "forward kinematics",
            (q,),
            lambda loc: (
                Output.of(
                    "rot",
                    sp.Matrix.vstack(*[f[0] for f in _frame_poses(rb, fsel, loc)[0]]),
                    "1",
                    "frame rotations",
                    (3 * nf, 3),
                ),
            ),
            guard,
        ),
        fn(
            "frame_jacobians",
            "Frame Jacobians LOCAL_WORLD_ALIGNED [linear; angular] of FRAME_NAMES, stacked "
            "(6 nf × nv; reshape to (nf, 6, nv)): the contact Jacobians.",
            "forward kinematics",
            (q,),
            lambda loc: (
                Output.of("J", _frame_jacobians(rb, fsel, loc), "1, m", "J", (6 * nf, nv)),
            ),
            guard,
        ),
        fn(
            "frame_drifts",
            "Frame drifts J̇ v: the classical acceleration of each frame at a = 0, "
            "LOCAL_WORLD_ALIGNED [linear; angular] (nf × 6).",
            f"{src} eq 2.37",
            (q, v),
            lambda loc: (
                Output.of("drift", _frame_drifts(rb, fsel, loc), "m/s^2, rad/s^2", "J̇ v", (nf, 6)),
            ),
            guard,
        ),
        fn(
            "center_of_mass",
            "The whole robot's mass centre in the world.",
            "Σ m_i c_i / Σ m_i",
            (q, p),
            lambda loc: (Output.of("com", _com(rb, loc), "m", "mass centre"),),
            (*guard, mass),
        ),
        fn(
            "centroidal_momentum_matrix",
            "Centroidal momentum matrix Ag (6 × nv, Pinocchio's): h_G = Ag v, linear and "
            "angular momentum about the mass centre in world axes.",
            "Orin, Goswami & Lee 2013",
            (q, p),
            lambda loc: (Output.of("Ag", _centroidal(rb, loc), "SI", "Ag", (6, nv)),),
            (*guard, mass),
        ),
        fn(
            "kinetic_energy",
            "Kinetic energy ½ vᵀ M v, body by body.",
            f"{src} eq 2.73",
            (q, v, p),
            lambda loc: (Output.of("T", [_kinetic_energy(rb, loc)], "J", "kinetic energy"),),
        ),
        fn(
            "potential_energy",
            "Gravitational potential energy g Σ m_i z_i (zero at z = 0), Pinocchio's.",
            "-Σ m_i gᵀ c_i",
            (q, p),
            lambda loc: (Output.of("V", [_potential(rb, loc)], "J", "potential energy"),),
            guard,
        ),
        fn(
            "integrate",
            "q ⊕ v on the configuration manifold (Pinocchio's integrate): the configuration "
            "reached from q after moving with the constant velocity v for unit time.",
            "Murray, Li & Sastry 1994 eq 2.36",
            (q, v),
            lambda loc: (Output.of("q_next", _integrate(rb), "m, rad", "q ⊕ v", (nq,)),),
            guard,
        ),
    ]
    M_struct = _mass_matrix(rb, Locals("s_"))
    notes = (
        "FRAME_NAMES (rows of the frame functions): " + ", ".join(names) + ".",
        _m_sparsity(M_struct, v_names),
        *((_DERIVATIVES_NOTE,) if derivatives else ()),
        "Parameters: every body's mass m_<body>, mass centre c<x|y|z>_<body> (body axes) and "
        "inertia I<ij>_<body> about the mass centre (body axes; merged fixed links included "
        "exactly), and g; defaults from the URDF. Joint placements and axes are numbers in "
        "the code: change the URDF and derive again to change them.",
    )
    return ModelSpec(
        name=_ident(tree.name),
        title=f"{tree.name} (URDF): whole-body dynamics in Pinocchio's conventions",
        reference=(
            f"the URDF file {tree.source}; recursions after R. Featherstone, Rigid Body Dynamics "
            "Algorithms, Springer, 2008"
        ),
        frames=_tree_text(rb),
        params=rb.params,
        functions=tuple(fs),
        notes=notes,
        q_names=q_names,
        v_names=v_names,
        frame_names=tuple(names),
    )


def _com(rb: _Robot, loc: Locals) -> sp.Matrix:
    """``p₀ + R₀ h / m`` (fixed base: ``h / m``)."""
    m, h = _first_moments(rb, loc)
    R0, p0 = _base_pose(rb, loc)
    return p0 + R0 * h / m


def _potential(rb: _Robot, loc: Locals) -> sp.Expr:
    """``-Σ m_i gᵀ c_i = g (m z₀ + (R₀ h)_z)``."""
    m, h = _first_moments(rb, loc)
    R0, p0 = _base_pose(rb, loc)
    return rb.g * (m * p0[2] + (R0 * h)[2])
