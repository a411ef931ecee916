"""Spatial-vector recursions on a kinematic tree: CRBA (M), RNEA (τ), ABA (q̈), kinematics.

The same mechanics as the natural orthogonal complement (``complement.py``, seed 002 eq
11-24), organised as Featherstone's recursions over the tree: each link in its own frame,
composite inertias accumulated leaf to root, forces carried back joint by joint. The results
are named intermediates (``FunctionSpec.locals``), so the straight-line code has the size of
the algorithm (linear in the links for RNEA and ABA, the tree's depth times its size for CRBA)
and the symbolic work is seconds. The NOC form stays the reference: the tests prove
``crba(...) == Tᵀ M T`` and ``rnea(...) == M v̇ + C v - τᵍ``.

Conventions (those of Pinocchio's LOCAL frame and of the hexapod report's ν): a twist is ``[v; ω]``,
the velocity of the frame's origin and the angular velocity, both in the frame's axes; a
wrench is ``[f; n]``, force and moment about the frame's origin. A link's frame is its parent's
moved by ``offset`` (parent axes), turned by the fixed ``rotation`` of the joint's placement
(identity when omitted), then moved by the joint itself: turned by ``angle`` about ``axis``
(revolute) or slid by ``angle`` along it (prismatic), the axis in the joint's own axes (URDF:
origin, then the joint's motion; Pinocchio's ``jointPlacement * jointMotion``). The root is a
floating base (its twist an input) or fixed (a zero twist: the same recursions, the base rows
dropped by the caller). Inertias are carried as ``(m, h, I_O)``: mass, first moment ``h = m c``
and the rotational inertia about the frame's origin, so that adding two bodies is adding
their ten numbers.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp

from derive.mechanics.rotations import rotation_x, rotation_y, rotation_z, skew

_ROT = {"x": rotation_x, "y": rotation_y, "z": rotation_z}
_UNIT = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}
KINDS = ("revolute", "prismatic")


@dataclass(frozen=True)
class Link:
    """One link of the tree on a one-degree-of-freedom joint.

    Attributes
    ----------
    name : link (and joint) name, used to name its intermediates.
    parent : index of the parent link, ``None`` for the root (floating base or fixed).
    axis : ``"x"``, ``"y"`` or ``"z"``, or a non-zero 3-vector of numbers (normalised here):
        the joint axis in the link's (= the joint frame's) axes.
    angle, rate : the joint coordinate (θ, or the slide for a prismatic joint) and its rate.
    offset : joint position in parent axes (m).
    mass, com, inertia : m, mass centre in link axes, inertia tensor about it in link axes.
    kind : ``"revolute"`` or ``"prismatic"``.
    rotation : the joint frame's axes in the parent's at q = 0 (3 × 3, row-major); ``None``
        for the identity.
    """

    name: str
    parent: int | None
    axis: str
    angle: sp.Symbol
    rate: sp.Expr
    offset: tuple[sp.Expr, ...]
    mass: sp.Expr
    com: tuple[sp.Expr, ...]
    inertia: sp.Matrix
    kind: str = "revolute"
    rotation: tuple | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"link {self.name}: kind must be one of {KINDS}, not {self.kind!r}")
        if isinstance(self.axis, str):
            if self.axis not in _UNIT:
                raise ValueError(f"link {self.name}: axis must be 'x', 'y', 'z' or a 3-vector")
        elif len(self.axis) != 3 or not any(float(a) != 0 for a in self.axis):
            raise ValueError(f"link {self.name}: axis must be a non-zero 3-vector")
        if self.rotation is not None and sp.Matrix(self.rotation).shape != (3, 3):
            raise ValueError(f"link {self.name}: rotation must be 3 x 3")


@dataclass(frozen=True)
class BodyInertia:
    """``(m, h, I_O)`` of a body or a composite, in one frame."""

    m: sp.Expr
    h: sp.Matrix
    i_o: sp.Matrix

    @classmethod
    def of(cls, mass, com, inertia) -> BodyInertia:
        """From m, mass centre c and the inertia about c: ``I_O = I_G + m (cᵀc 1 - c cᵀ)``."""
        c = sp.Matrix(com)
        return cls(mass, mass * c, sp.Matrix(inertia) + mass * (c.dot(c) * sp.eye(3) - c * c.T))

    def __add__(self, other: BodyInertia) -> BodyInertia:
        return BodyInertia(self.m + other.m, self.h + other.h, self.i_o + other.i_o)

    def to_parent(self, R: sp.Matrix, r: sp.Matrix) -> BodyInertia:
        """The same body seen from a frame where this one is turned by R and moved by r.

        ``h' = m r + R h``; ``I' = R I Rᵀ + m (rᵀr 1 - r rᵀ) + 2 (rᵀRh) 1 - Rh rᵀ - r (Rh)ᵀ``
        (the parallel-axis theorem with the first moment).
        """
        Rh = R * self.h
        i_o = R * self.i_o * R.T
        i_o += self.m * (r.dot(r) * sp.eye(3) - r * r.T)
        i_o += 2 * r.dot(Rh) * sp.eye(3) - Rh * r.T - r * Rh.T
        return BodyInertia(self.m, self.m * r + Rh, i_o)

    def times(self, twist: sp.Matrix) -> sp.Matrix:
        """The momentum ``[m v - h × ω; h × v + I_O ω]`` of a twist ``[v; ω]``."""
        v, w = twist[:3, :], twist[3:, :]
        return sp.Matrix.vstack(self.m * v - self.h.cross(w), self.h.cross(v) + self.i_o * w)

    def matrix(self) -> sp.Matrix:
        """The 6 × 6 spatial inertia ``[[m 1, -S(h)], [S(h), I_O]]``."""
        S = skew(self.h)
        return sp.Matrix.vstack(
            sp.Matrix.hstack(self.m * sp.eye(3), -S), sp.Matrix.hstack(S, self.i_o)
        )


class Locals:
    """Named intermediates in the order they are made (for ``FunctionSpec.locals``).

    ``bind`` gives a non-trivial expression a name and returns the name; zeros, numbers and
    bare symbols pass through, so structural zeros stay zeros downstream.
    """

    def __init__(self, prefix: str) -> None:
        self.prefix = prefix
        self.items: list[tuple[sp.Symbol, sp.Expr]] = []

    def bind(self, expr: sp.Expr, name: str) -> sp.Expr:
        expr = sp.sympify(expr)
        if expr.is_Atom or (expr.is_Mul and len(expr.args) == 2 and expr.args[0] == -1):
            return expr
        sym = sp.Symbol(f"{self.prefix}{name}", real=True)
        self.items.append((sym, expr))
        return sym

    def vector(self, m: sp.Matrix, name: str) -> sp.Matrix:
        return sp.Matrix([self.bind(e, f"{name}_{k}") for k, e in enumerate(m)])

    def inertia(self, b: BodyInertia, name: str) -> BodyInertia:
        i_o = sp.zeros(3, 3)
        for i in range(3):
            for j in range(i, 3):
                i_o[i, j] = i_o[j, i] = self.bind(b.i_o[i, j], f"{name}_I{i}{j}")
        return BodyInertia(b.m, self.vector(b.h, f"{name}_h"), i_o)


def unit_axis(axis) -> sp.Matrix:
    """The joint axis as a unit column: ``"x"``/``"y"``/``"z"`` or a 3-vector, normalised."""
    if isinstance(axis, str):
        return sp.Matrix(_UNIT[axis])
    a = sp.Matrix([sp.sympify(c) for c in axis])
    norm = sp.sqrt(a.dot(a))
    return a if norm == 1 else a / norm


def axis_rotation(axis, angle: sp.Expr) -> sp.Matrix:
    """The rotation by ``angle`` about ``axis``: elementary for ±x, ±y, ±z, else Rodrigues'
    ``R = 1 + sin θ S(u) + (1 - cos θ) S(u)²`` (Murray, Li & Sastry 1994, eq 2.14)."""
    if isinstance(axis, str):
        return _ROT[axis](angle)
    u = unit_axis(axis)
    for name, e in _UNIT.items():
        for sign in (1, -1):
            if list(u) == [sign * c for c in e]:
                return _ROT[name](sign * angle)
    K = skew(u)
    return sp.eye(3) + sp.sin(angle) * K + (1 - sp.cos(angle)) * K * K


def motion_subspace(link: Link) -> sp.Matrix:
    """``S``: the joint's unit twist ``[v; ω]`` in link axes, ``[0; u]`` or ``[u; 0]``."""
    u = unit_axis(link.axis)
    if link.kind == "prismatic":
        return sp.Matrix.vstack(u, sp.zeros(3, 1))
    return sp.Matrix.vstack(sp.zeros(3, 1), u)


def joint_transform(link: Link) -> tuple[sp.Matrix, sp.Matrix]:
    """``(R, r)``: the link's axes in its parent's and its origin in parent axes.

    Revolute: ``R = R₀ R_u(θ)``, ``r = offset``; prismatic: ``R = R₀``,
    ``r = offset + R₀ u θ`` (``R₀`` the placement's rotation). Cached per joint.
    """
    axis = link.axis if isinstance(link.axis, str) else tuple(sp.sympify(a) for a in link.axis)
    rot = None if link.rotation is None else tuple(tuple(row) for row in link.rotation)
    R, r = _joint_transform(axis, rot, link.kind, link.angle, tuple(link.offset))
    return R.copy(), r.copy()


def _number(x: float) -> sp.Expr:
    r = round(x)
    return sp.Integer(r) if abs(x - r) < 1e-15 else sp.Float(x)


@functools.cache
def _joint_transform(axis, rotation, kind: str, angle, offset) -> tuple[sp.Matrix, sp.Matrix]:
    R0 = None if rotation is None else sp.Matrix(rotation)
    r = sp.Matrix(offset)
    numeric = not isinstance(axis, str) and all(
        e.is_Number for e in (*axis, *(R0 if R0 is not None else ()))
    )
    if kind == "prismatic":
        R = sp.eye(3) if R0 is None else R0
        return R, r + R * unit_axis(axis) * angle
    if not numeric:
        Rj = axis_rotation(axis, angle)
        return (Rj if R0 is None else R0 * Rj), r
    # numbers: R = R₀ (1 + K²) + sin θ R₀ K - cos θ R₀ K² (Rodrigues), three entries a term
    u = np.array([float(a) for a in axis])
    u /= np.linalg.norm(u)
    K = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    base = np.eye(3) if R0 is None else np.array(R0.tolist(), dtype=float)
    A0, A1, A2 = base @ (np.eye(3) + K @ K), base @ K, -base @ K @ K
    c, s = sp.cos(angle), sp.sin(angle)
    R = sp.Matrix(
        3,
        3,
        [
            _number(A0[i, j]) + _number(A1[i, j]) * s + _number(A2[i, j]) * c
            for i in range(3)
            for j in range(3)
        ],
    )
    return R, r


def _joint(link: Link) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
    """R (link axes in parent axes), r (origin in parent axes) and the motion subspace S."""
    R, r = joint_transform(link)
    return R, r, motion_subspace(link)


def _force_to_parent(R: sp.Matrix, r: sp.Matrix, f: sp.Matrix) -> sp.Matrix:
    """A wrench ``[f; n]`` in child axes about the child's origin, in the parent's."""
    Rf, Rn = R * f[:3, :], R * f[3:, :]
    return sp.Matrix.vstack(Rf, Rn + r.cross(Rf))


def _motion_to_child(R: sp.Matrix, r: sp.Matrix, t: sp.Matrix) -> sp.Matrix:
    """A twist ``[v; ω]`` of the parent's origin in parent axes, at the child's origin."""
    v, w = t[:3, :], t[3:, :]
    return sp.Matrix.vstack(R.T * (v + w.cross(r)), R.T * w)


def _check_tree(links: Sequence[Link]) -> None:
    for k, link in enumerate(links):
        if link.parent is not None and not 0 <= link.parent < k:
            raise ValueError(f"link {link.name}: parent must be an earlier link (topological)")


def composite_inertias(
    base: BodyInertia, links: Sequence[Link], loc: Locals
) -> tuple[BodyInertia, list[BodyInertia]]:
    """The composite inertia of the root and of every link's subtree, each in its own frame,
    accumulated leaf to root (Featherstone 2008, eq 6.17), named ``Ic_<link>``, ``Ic_base``."""
    _check_tree(links)
    n = len(links)
    comp = [BodyInertia.of(lk.mass, lk.com, lk.inertia) for lk in links]
    base_c = base
    for k in reversed(range(n)):
        comp[k] = loc.inertia(comp[k], f"Ic_{links[k].name}")
        R, r, _ = _joint(links[k])
        moved = comp[k].to_parent(R, r)
        parent = links[k].parent
        if parent is None:
            base_c = base_c + moved
        else:
            comp[parent] = comp[parent] + moved
    return loc.inertia(base_c, "Ic_base"), comp


def crba(base: BodyInertia, links: Sequence[Link], loc: Locals) -> sp.Matrix:
    """The floating-base mass matrix M(q) w.r.t. v = [base twist; joint rates] (CRBA).

    Composite inertias are accumulated leaf to root (each in its link's frame); for joint i
    the wrench ``F = I_c,i S_i`` is carried to every ancestor j (``M_ji = S_jᵀ F``) and to the
    base (``M_base,i = F``); the base block is the whole robot's composite inertia. Blocks of
    joints on different branches are structurally zero. Equal to ``Tᵀ M T`` (eq 20).

    Parameters
    ----------
    base : the floating base's own inertia in its frame.
    links : the tree in topological order (parents first).
    loc : collects the named intermediates.

    Returns
    -------
    sympy.Matrix
        ``(6 + n) × (6 + n)``, symmetric, in terms of ``loc``'s names.
    """
    n = len(links)
    base_c, comp = composite_inertias(base, links, loc)
    M = sp.zeros(6 + n, 6 + n)
    M[:6, :6] = base_c.matrix()
    for i in range(n):
        _, _, S = _joint(links[i])
        F = loc.vector(comp[i].times(S), f"F_{links[i].name}")
        M[6 + i, 6 + i] = S.dot(F)
        j = i
        while True:
            R, r, _ = _joint(links[j])
            F = _force_to_parent(R, r, F)
            j = links[j].parent
            if j is None:
                break
            F = loc.vector(F, f"F_{links[i].name}_at_{links[j].name}")
            M[6 + j, 6 + i] = M[6 + i, 6 + j] = _joint(links[j])[2].dot(F)
        for a in range(6):
            M[a, 6 + i] = M[6 + i, a] = F[a]
    return M


def rnea(
    base: BodyInertia,
    links: Sequence[Link],
    twist: Sequence[sp.Expr],
    accel: Sequence[sp.Expr],
    gravity: Sequence[sp.Expr],
    loc: Locals,
) -> sp.Matrix:
    """Inverse dynamics ``τ = M v̇ + C v - τᵍ`` of the floating-base tree (RNEA).

    Forward pass: ``v_i = X_i v_λ + S_i θ̇_i``, ``a_i = X_i a_λ + S_i θ̈_i + v_i ×ₘ S_i θ̇_i``,
    with gravity as an upward acceleration of the base; each link's wrench
    ``f_i = I_i a_i + v_i ×* I_i v_i``. Backward pass: ``τ_i = S_iᵀ f_i``, ``f_λ += X_iᵀ f_i``;
    the base's entry is its total wrench.

    Parameters
    ----------
    base, links, loc : as for :func:`crba`.
    twist : the base twist ``[v; ω]`` in base axes.
    accel : v̇: the base twist's rate (component-wise), then the joint accelerations θ̈.
    gravity : the gravitational acceleration in base axes.

    Returns
    -------
    sympy.Matrix
        ``6 + n`` generalised forces: the base wrench ``[f; n]``, then the joint torques.
    """
    _check_tree(links)
    n = len(links)
    g = sp.Matrix(gravity)
    v0 = sp.Matrix(twist)
    accel = sp.Matrix(accel)
    if accel.shape != (6 + n, 1):
        raise ValueError(f"rnea: accel must hold {6 + n} entries, not {accel.shape}")
    a0 = accel[:6, :] - sp.Matrix.vstack(g, sp.zeros(3, 1))
    vel, acc, mom = forward_pass(links, v0, a0, accel[6:, :], loc)
    force = [None] * n
    for i, lk in enumerate(links):
        inert = BodyInertia.of(lk.mass, lk.com, lk.inertia)
        force[i] = inert.times(acc[i]) + _cross_force(vel[i], mom[i])
    h0 = base.times(v0)
    f0 = base.times(a0) + _cross_force(v0, h0)
    tau = [sp.S.Zero] * n
    for i in reversed(range(n)):
        lk = links[i]
        R, r, S = _joint(lk)
        fi = loc.vector(force[i], f"f_{lk.name}")
        tau[i] = S.dot(fi)
        moved = _force_to_parent(R, r, fi)
        if lk.parent is None:
            f0 = f0 + moved
        else:
            force[lk.parent] = force[lk.parent] + moved
    return sp.Matrix([*f0, *tau])


def forward_pass(
    links: Sequence[Link],
    twist: Sequence[sp.Expr],
    accel: Sequence[sp.Expr],
    joint_accels: Sequence[sp.Expr],
    loc: Locals,
    momenta: bool = True,
) -> tuple[list, list, list]:
    """Twists, accelerations (and momenta) of every link, root to leaf, named in ``loc``.

    ``v_i = X_i v_λ + S_i θ̇_i``, ``a_i = X_i a_λ + S_i θ̈_i + v_i ×ₘ S_i θ̇_i`` (Featherstone
    2008, eq 5.7-5.8), in link axes at the link origin; ``h_i = I_i v_i`` when ``momenta``.

    Parameters
    ----------
    links : the tree in topological order.
    twist, accel : the root's twist and its (spatial) acceleration, in root axes.
    joint_accels : θ̈ of each link's joint.
    loc : collects the named intermediates.

    Returns
    -------
    tuple
        ``(twists, accelerations, momenta)``, one 6-vector a link (momenta ``None`` when not
        asked for).
    """
    _check_tree(links)
    n = len(links)
    v0, a0 = sp.Matrix(twist), sp.Matrix(accel)
    vel, acc, mom = [None] * n, [None] * n, [None] * n
    for i, lk in enumerate(links):
        R, r, S = _joint(lk)
        vp, ap = (v0, a0) if lk.parent is None else (vel[lk.parent], acc[lk.parent])
        v = loc.vector(_motion_to_child(R, r, vp) + S * lk.rate, f"v_{lk.name}")
        a = _motion_to_child(R, r, ap) + S * joint_accels[i] + _cross_motion(v, S * lk.rate)
        a = loc.vector(a, f"a_{lk.name}")
        if momenta:
            inert = BodyInertia.of(lk.mass, lk.com, lk.inertia)
            mom[i] = loc.vector(inert.times(v), f"p_{lk.name}")
        vel[i], acc[i] = v, a
    return vel, acc, mom


def world_poses(
    links: Sequence[Link], R0: sp.Matrix, p0: sp.Matrix, loc: Locals
) -> list[tuple[sp.Matrix, sp.Matrix]]:
    """Each link's axes and origin in the world, ``R_i = R_λ R_{λi}``, ``p_i = p_λ + R_λ r_{λi}``,
    from the root's ``(R0, p0)``; each entry named in ``loc`` (``R_<link>_k``, ``o_<link>_k``)."""
    _check_tree(links)
    poses: list[tuple[sp.Matrix, sp.Matrix]] = []
    for lk in links:
        R, r = joint_transform(lk)
        Rp, pp = (R0, p0) if lk.parent is None else poses[lk.parent]
        Rw = sp.Matrix(3, 3, list(loc.vector(Rp * R, f"R_{lk.name}")))
        poses.append((Rw, loc.vector(pp + Rp * r, f"o_{lk.name}")))
    return poses


def inertia_to_parent(R: sp.Matrix, r: sp.Matrix, inertia: sp.Matrix) -> sp.Matrix:
    """``Xᵀ I X``: a 6 × 6 spatial inertia (articulated or rigid) in child axes at the child's
    origin, seen in the parent's (``X`` the parent-to-child motion transform).

    With ``I = [[A, B], [Bᵀ, C]]`` turned first (``A' = R A Rᵀ`` and so on) and then moved by
    ``S = S(r)``: ``[[A', B' - A' S], [·ᵀ, C' + S B' - B'ᵀ S - S A' S]]`` (Featherstone 2008,
    eq 2.66, the blocks written out so that structural zeros stay zeros).
    """
    A, B, C = inertia[:3, :3], inertia[:3, 3:], inertia[3:, 3:]
    A1, B1, C1 = R * A * R.T, R * B * R.T, R * C * R.T
    S = skew(r)
    top = B1 - A1 * S
    bottom = C1 + S * B1 - B1.T * S - S * A1 * S
    return sp.Matrix.vstack(sp.Matrix.hstack(A1, top), sp.Matrix.hstack(top.T, bottom))


def _bind_symmetric(M: sp.Matrix, name: str, loc: Locals) -> sp.Matrix:
    """A symmetric matrix with its upper triangle named in ``loc`` (``<name>_<i><j>``)."""
    n = M.shape[0]
    out = sp.zeros(n, n)
    for i in range(n):
        for j in range(i, n):
            out[i, j] = out[j, i] = loc.bind(M[i, j], f"{name}_{i}{j}")
    return out


def aba(
    base: BodyInertia,
    links: Sequence[Link],
    twist: Sequence[sp.Expr],
    tau: Sequence[sp.Expr],
    gravity: Sequence[sp.Expr],
    loc: Locals,
    floating: bool = True,
) -> sp.Matrix:
    """Forward dynamics by the articulated-body algorithm (Featherstone 2008, Table 7.1 and
    §9.3 for the floating base), its intermediates named body by body in ``loc``.

    Accelerations are carried relative to free fall (``ā = a - a_g``, gravity ``a_g =
    [g; 0]`` in base axes), so gravity enters once, at the root. Pass 1 (root to leaf):
    ``v_i``, ``c_i = v_i ×ₘ S_i q̇_i``, ``p_i = v_i ×* I_i v_i``. Pass 2 (leaf to root):
    ``U = I^A S``, ``D = Sᵀ U``, ``u = τ - Sᵀ p^A``, ``I^a = I^A - U Uᵀ / D``,
    ``p^a = p^A + I^a c + U u / D``, added to the parent through ``Xᵀ · X``. Root: floating,
    ``I^A_0 ā_0 = τ_0 - p^A_0`` (an LDLᵀ of the 6 × 6); fixed, ``ā_0 = -a_g``. Pass 3:
    ``ā_i' = X_i ā_λ + c_i``, ``q̈_i = (u_i - Uᵀ ā_i') / D_i``, ``ā_i = ā_i' + S_i q̈_i``.

    Parameters
    ----------
    base, links, loc : as for :func:`crba`.
    twist : the base twist ``[v; ω]`` in base axes (zeros for a fixed base).
    tau : the generalised forces: the base wrench (floating only), then the joint forces.
    gravity : the gravitational acceleration in base axes.
    floating : whether the root is a free-flying base.

    Returns
    -------
    sympy.Matrix
        The accelerations: the base twist's rate (floating only), then the joints' q̈.
    """
    _check_tree(links)
    n = len(links)
    off = 6 if floating else 0
    tau = sp.Matrix(tau)
    if tau.shape != (off + n, 1):
        raise ValueError(f"aba: tau must hold {off + n} entries, not {tau.shape}")
    v0 = sp.Matrix(twist)
    a_g = sp.Matrix.vstack(sp.Matrix(gravity), sp.zeros(3, 1))
    vel, _, _ = forward_pass(links, v0, sp.zeros(6, 1), [0] * n, loc, momenta=False)
    joints = [_joint(lk) for lk in links]
    bias, IA, pA = [None] * n, [None] * n, [None] * n
    for i, lk in enumerate(links):
        S = joints[i][2]
        rigid = BodyInertia.of(lk.mass, lk.com, lk.inertia)
        bias[i] = loc.vector(_cross_motion(vel[i], S * lk.rate), f"c_{lk.name}")
        h = loc.vector(rigid.times(vel[i]), f"p_{lk.name}")
        IA[i] = rigid.matrix()
        pA[i] = _cross_force(vel[i], h)
    IA0 = base.matrix()
    pA0 = _cross_force(v0, base.times(v0))
    U, Dinv, u = [None] * n, [None] * n, [None] * n
    for i in reversed(range(n)):
        lk = links[i]
        R, r, S = joints[i]
        Ii = _bind_symmetric(IA[i], f"IA_{lk.name}", loc)
        pi = loc.vector(pA[i], f"pA_{lk.name}")
        U[i] = loc.vector(Ii * S, f"U_{lk.name}")
        D = S.dot(U[i])
        Dinv[i] = loc.bind(1 / D, f"Dinv_{lk.name}")
        u[i] = loc.bind(tau[off + i] - S.dot(pi), f"u_{lk.name}")
        # U Uᵀ / D with D itself (not its named inverse): for an axis along a coordinate axis
        # the joint's row and column of I^a cancel to structural zeros (I^a S = 0).
        Ia = _bind_symmetric(Ii - U[i] * U[i].T / D, f"Ia_{lk.name}", loc)
        pa = pi + Ia * bias[i] + U[i] * (u[i] * Dinv[i])
        I_up = inertia_to_parent(R, r, Ia)
        p_up = _force_to_parent(R, r, loc.vector(pa, f"pa_{lk.name}"))
        if lk.parent is None:
            IA0, pA0 = IA0 + I_up, pA0 + p_up
        else:
            IA[lk.parent] = IA[lk.parent] + I_up
            pA[lk.parent] = pA[lk.parent] + p_up
    if floating:
        I0 = _bind_symmetric(IA0, "IA_base", loc)
        rhs = loc.vector(tau[:6, :] - pA0, "pA_base")
        a0 = ldl_solve(I0, rhs, range(6), loc, "aba_base")
        a0 = sp.Matrix([loc.bind(e, f"abar_base_{k}") for k, e in enumerate(a0)])
    else:
        a0 = -a_g
    acc: list[sp.Matrix] = [None] * n
    qdd = [sp.S.Zero] * n
    for i, lk in enumerate(links):
        R, r, S = joints[i]
        ap = a0 if lk.parent is None else acc[lk.parent]
        a1 = loc.vector(_motion_to_child(R, r, ap) + bias[i], f"abar1_{lk.name}")
        qdd[i] = loc.bind((u[i] - U[i].dot(a1)) * Dinv[i], f"qdd_{lk.name}")
        acc[i] = a1 + S * qdd[i]
    base_acc = list(a0 + a_g) if floating else []
    return sp.Matrix([*base_acc, *qdd])


def _cross_motion(t: sp.Matrix, m: sp.Matrix) -> sp.Matrix:
    """``t ×ₘ m`` for twists ``[v; ω]``: ``[ω × v₂ + v × ω₂; ω × ω₂]``."""
    v, w, v2, w2 = t[:3, :], t[3:, :], m[:3, :], m[3:, :]
    return sp.Matrix.vstack(w.cross(v2) + v.cross(w2), w.cross(w2))


def _cross_force(t: sp.Matrix, f: sp.Matrix) -> sp.Matrix:
    """``t ×* f`` for a twist ``[v; ω]`` and a wrench ``[f; n]``: ``[ω × f; ω × n + v × f]``."""
    v, w, f1, n1 = t[:3, :], t[3:, :], f[:3, :], f[3:, :]
    return sp.Matrix.vstack(w.cross(f1), w.cross(n1) + v.cross(f1))


def ldl_solve(
    A: sp.Matrix, b: sp.Matrix, order: Sequence[int], loc: Locals, name: str = "fd"
) -> sp.Matrix:
    """Solve ``A x = b`` (A symmetric positive definite) by LDLᵀ with named pivots and factors.

    ``order`` is the elimination order: leaves of a tree first (the joints, then the base)
    leave no fill-in outside the branches, and structural zeros stay zeros. Each non-zero
    ``L_ij``, ``D_j`` and solve step is a local, so the code is O(n³) at worst, never the
    closed form.

    Returns ``x``, in the rows' original order.
    """
    n = A.shape[0]
    P = list(order)
    if sorted(P) != list(range(n)):
        raise ValueError("ldl_solve: order must be a permutation of the rows")
    Ap = A.extract(P, P)
    bp = b.extract(P, [0])
    L = sp.eye(n)
    D: list[sp.Expr] = [sp.S.Zero] * n
    for j in range(n):
        D[j] = loc.bind(
            Ap[j, j] - sum((L[j, k] ** 2 * D[k] for k in range(j)), sp.S.Zero), f"{name}_D{j}"
        )
        for i in range(j + 1, n):
            s = Ap[i, j] - sum((L[i, k] * L[j, k] * D[k] for k in range(j)), sp.S.Zero)
            L[i, j] = loc.bind(s / D[j], f"{name}_L{i}_{j}") if s != 0 else sp.S.Zero
    y = [sp.S.Zero] * n
    for i in range(n):
        y[i] = loc.bind(bp[i] - sum((L[i, k] * y[k] for k in range(i)), sp.S.Zero), f"{name}_y{i}")
    x = [sp.S.Zero] * n
    for i in reversed(range(n)):
        x[i] = loc.bind(
            y[i] / D[i] - sum((L[k, i] * x[k] for k in range(i + 1, n)), sp.S.Zero),
            f"{name}_x{i}",
        )
    out = [sp.S.Zero] * n
    for k, p in enumerate(P):
        out[p] = x[k]
    return sp.Matrix(out)


__all__ = [
    "BodyInertia",
    "Link",
    "Locals",
    "aba",
    "axis_rotation",
    "composite_inertias",
    "crba",
    "forward_pass",
    "inertia_to_parent",
    "joint_transform",
    "ldl_solve",
    "motion_subspace",
    "rnea",
    "unit_axis",
    "world_poses",
]
