"""Newton–Euler in joint space by the natural orthogonal complement.

M. Bennani, F. Giri, "Dynamic Modelling of a Four-legged Robot" (1996), §3.

Bennani & Giri (1996) write the Newton–Euler equations of every body S_i of a mechanism with
the twist ``t_i = [V_Gi; Ω_i]`` (mass-centre velocity, absolute angular velocity) and eliminate
the constraint wrenches with the complement ``T`` of the constraints, ``t = T θ̇ᴵ`` (eq 11):

    Tᵀ (M ṫ + R M t) = Tᵀ Tʳ   ⇒   I θ̈ᴵ + C θ̇ᴵ = τᵐ + τᶠ + τᵍ        (eq 19)
    I = Tᵀ M T  (eq 20),   C = Tᵀ M Ṫ + Tᵀ R M T  (eq 21),   τʳ = Tᵀ Tʳ  (eq 22-24).

Frames: every vector is in the components of one frame F, inertial or (for a floating base) the
instantaneous copy of a moving frame whose angular velocity is ``frame_omega`` (then ṫ means the
inertial derivative in F components, and ``Ṫ`` gets the term ``blkdiag(S(ω_F)) T``). ``M_i`` is
``diag(m_i I₃, R_i I_i R_iᵀ)`` (eq 3) and the matrix ``R_i`` of eq 3 is used in its corrected
form ``[[0, 0], [0, S(Ω_i)]]`` (the printed eq 3 has a slip):
``R_i M_i t_i = [0; Ω_i × I_i Ω_i]``.
The printed ``[[S(Ω_i), 0], [0, 0]]`` adds ``m Ω × V_G`` to Newton's equation and drops the
gyroscopic moment.

Closed chains (eq 12-17): :func:`close_chain` takes the constraints ``f(θ) = 0`` and the passive
coordinates θᴰ, forms ``H = -J_d⁻¹ J_i`` (eq 15) and ``T = Q_i + Q_d H`` (eq 17, without the
printed trailing θ̇ᴵ). The constraint wrenches ``Aᵀλ`` (eq 8-10) never need forming: ``A T = 0``
for every θ̇ᴵ, so ``Tᵀ Aᵀ λ = 0`` (eq 19); :func:`constraint_residual` exposes ``J T`` to check.

Loads (eq 37, corrected): gravity is a force ``[m_i g; 0]``; a joint torque ``τ_j`` about the
unit axis ``e_j`` acts as ``+τ_j e_j`` on the child and ``-τ_j e_j`` on the parent (the reaction);
viscous friction is the torque ``-f_j ω_rel e_j`` with the same pair.

Nothing here simplifies: every function builds sums and products only, so that it stays fast on
a 22-DOF floating base; CSE at code generation removes the repetition.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp

from derive.mechanics.rotations import rotation_x, rotation_y, rotation_z, skew

_AXES = {
    "x": (sp.Matrix([1, 0, 0]), rotation_x),
    "y": (sp.Matrix([0, 1, 0]), rotation_y),
    "z": (sp.Matrix([0, 0, 1]), rotation_z),
}


@dataclass(frozen=True)
class Body:
    """A rigid body S_i with its kinematics in frame F.

    Attributes
    ----------
    name : identifier of the body.
    mass : m_i (kg).
    inertia : 3×3 inertia tensor I_i about G_i in body axes (kg m²).
    rotation : R_i, body axes to F, a function of the coordinates.
    origin : position of the body-frame origin in F (the joint that carries the body) (m).
    centre : position of the mass centre G_i in F (m).
    velocity : V_Gi in F, linear in the generalised velocities (m/s).
    omega : Ω_i in F, linear in the generalised velocities (rad/s).
    origin_velocity : velocity of the body-frame origin in F (m/s).
    """

    name: str
    mass: sp.Expr
    inertia: sp.Matrix
    rotation: sp.Matrix
    origin: sp.Matrix
    centre: sp.Matrix
    velocity: sp.Matrix
    omega: sp.Matrix
    origin_velocity: sp.Matrix

    @property
    def twist(self) -> sp.Matrix:
        """t_i = [V_Gi; Ω_i] (nomenclature of Bennani & Giri 1996)."""
        return sp.Matrix.vstack(self.velocity, self.omega)

    @property
    def inertia_in_frame(self) -> sp.Matrix:
        """R_i I_i R_iᵀ: the inertia tensor about G_i in F components (eq 3)."""
        return self.rotation * self.inertia * self.rotation.T

    def mass_block(self) -> sp.Matrix:
        """M_i = diag(m_i I₃, R_i I_i R_iᵀ) (eq 3)."""
        return sp.diag(self.mass * sp.eye(3), self.inertia_in_frame)

    def angular_velocity_block(self) -> sp.Matrix:
        """R_i of eq 3 in its corrected form ``[[0, 0], [0, S(Ω_i)]]`` (the print has a slip)."""
        return sp.diag(sp.zeros(3, 3), skew(self.omega))


@dataclass(frozen=True)
class Joint:
    """A one-axis revolute joint between ``parent`` and ``child`` (body indices).

    ``parent`` is ``None`` for the ground (or for a base that is not a body of the mechanism).
    ``axis`` is the unit axis in F; ``rate`` the relative angular rate about it, so that
    ``Ω_child = Ω_parent + rate · axis``.
    """

    name: str
    parent: int | None
    child: int
    axis: sp.Matrix
    rate: sp.Expr


@dataclass(frozen=True)
class Mechanism:
    """Bodies, joints and the complement T of a mechanism (eq 11, 16).

    Attributes
    ----------
    bodies, joints : as built by :class:`Tree` (and reduced by :func:`close_chain`).
    coords : the coordinates q that T depends on (joint angles θ; for a closed chain θᴵ and θᴰ).
    rates : the generalised velocities v with ``t = T v`` (θ̇ᴵ for a closed chain).
    coord_rates : q̇ as functions of (q, v), one per coordinate (for Ṫ).
    T : the 6n × d complement, rows ``[V_G1; Ω_1; V_G2; ...]``.
    frame_omega : angular velocity of F in F components, ``None`` when F is inertial.
    """

    bodies: tuple[Body, ...]
    joints: tuple[Joint, ...]
    coords: tuple[sp.Symbol, ...]
    rates: tuple[sp.Symbol, ...]
    coord_rates: tuple[sp.Expr, ...]
    T: sp.Matrix
    frame_omega: sp.Matrix | None = None

    @property
    def dof(self) -> int:
        return len(self.rates)

    def body_T(self, i: int) -> sp.Matrix:
        """The six rows T_i of T for body i: ``t_i = T_i v``."""
        return self.T[6 * i : 6 * i + 6, :]

    def body_index(self, name: str) -> int:
        return [b.name for b in self.bodies].index(name)


class Tree:
    """Builder of an open kinematic tree of revolute joints (the kinematic model behind eq 28-29).

    Poses and velocities are composed from parent to child: a child on a joint at ``offset``
    (parent axes) rotating by ``angle`` about the parent's ``axis`` has
    ``R = R_p Rot(angle)``, ``o = o_p + R_p offset``, ``Ω = Ω_p + R_p e θ̇``,
    ``v_o = v_op + Ω_p × (R_p offset)`` and ``V_G = v_o + Ω × (R c)``. Only sums and products:
    no simplification and no Euler-rate matrix.

    Parameters
    ----------
    rates : the generalised velocities v of the mechanism, in order.
    """

    def __init__(self, rates: Sequence[sp.Symbol]) -> None:
        self.rates = tuple(rates)
        self.bodies: list[Body] = []
        self.joints: list[Joint] = []
        self.coords: list[sp.Symbol] = []
        self.coord_rates: list[sp.Expr] = []

    def add_base(
        self,
        name: str,
        mass: sp.Expr,
        inertia: sp.Matrix,
        com: Sequence[sp.Expr],
        rotation: sp.Matrix,
        origin: Sequence[sp.Expr],
        origin_velocity: Sequence[sp.Expr],
        omega: Sequence[sp.Expr],
    ) -> int:
        """Add a body whose pose and velocity are given (a floating base); return its index."""
        R, o, w = sp.Matrix(rotation), sp.Matrix(origin), sp.Matrix(omega)
        v_o = sp.Matrix(origin_velocity)
        c = R * sp.Matrix(com)
        self.bodies.append(Body(name, mass, inertia, R, o, o + c, v_o + w.cross(c), w, v_o))
        return len(self.bodies) - 1

    def add(
        self,
        name: str,
        parent: int | None,
        axis: str,
        angle: sp.Symbol,
        rate: sp.Expr,
        offset: Sequence[sp.Expr],
        mass: sp.Expr,
        inertia: sp.Matrix,
        com: Sequence[sp.Expr],
        joint: str | None = None,
    ) -> int:
        """Add a body on a revolute joint about the parent's ``axis`` ("x", "y" or "z").

        Parameters
        ----------
        name : body name.
        parent : index of the parent body, ``None`` for the ground (F's origin, at rest).
        axis : joint axis in parent axes; the child's axes coincide with the parent's at 0.
        angle, rate : the joint coordinate θ_j and its rate θ̇_j (a generalised velocity or
            an expression in them).
        offset : joint position in parent axes, from the parent's origin (m).
        mass, inertia, com : m, I about G in body axes, G in body axes.
        joint : joint name (defaults to ``name``).

        Returns
        -------
        int
            The new body's index.
        """
        unit, rot = _AXES[axis]
        if parent is None:
            R_p, o_p, w_p, v_p = sp.eye(3), sp.zeros(3, 1), sp.zeros(3, 1), sp.zeros(3, 1)
        else:
            b = self.bodies[parent]
            R_p, o_p, w_p, v_p = b.rotation, b.origin, b.omega, b.origin_velocity
        arm = R_p * sp.Matrix(offset)
        e = R_p * unit
        R = R_p * rot(angle)
        o = o_p + arm
        w = w_p + e * rate
        v_o = v_p + w_p.cross(arm)
        c = R * sp.Matrix(com)
        self.bodies.append(Body(name, mass, inertia, R, o, o + c, v_o + w.cross(c), w, v_o))
        self.joints.append(Joint(joint or name, parent, len(self.bodies) - 1, e, rate))
        self.coords.append(angle)
        self.coord_rates.append(rate)
        return len(self.bodies) - 1

    def mechanism(
        self,
        extra_coords: Sequence[sp.Symbol] = (),
        extra_coord_rates: Sequence[sp.Expr] = (),
        frame_omega: Sequence[sp.Expr] | None = None,
    ) -> Mechanism:
        """The open-chain mechanism: ``T = ∂t/∂v`` (eq 11; the twists are linear in v)."""
        twists = sp.Matrix.vstack(*(b.twist for b in self.bodies))
        T = twists.jacobian(sp.Matrix(self.rates))
        return Mechanism(
            tuple(self.bodies),
            tuple(self.joints),
            tuple(self.coords) + tuple(extra_coords),
            self.rates,
            tuple(self.coord_rates) + tuple(extra_coord_rates),
            T,
            None if frame_omega is None else sp.Matrix(frame_omega),
        )


def solve_small(A: sp.Matrix, b: sp.Matrix) -> tuple[sp.Matrix, sp.Expr]:
    """Solve ``A x = b`` by an explicit LDLᵀ factorisation (A symmetric), no simplification.

    Returns ``x`` and ``det A`` (the product of the pivots), for a :class:`Guard`. Meant for
    small ``A`` (a few rows): the expression DAG grows as n³.
    """
    n = A.shape[0]
    L = sp.eye(n)
    D = [sp.S.Zero] * n
    for j in range(n):
        D[j] = A[j, j] - sum((L[j, k] ** 2 * D[k] for k in range(j)), sp.S.Zero)
        for i in range(j + 1, n):
            s = A[i, j] - sum((L[i, k] * L[j, k] * D[k] for k in range(j)), sp.S.Zero)
            L[i, j] = s / D[j]
    y = sp.zeros(n, b.shape[1])
    for c in range(b.shape[1]):
        for i in range(n):
            y[i, c] = b[i, c] - sum((L[i, k] * y[k, c] for k in range(i)), sp.S.Zero)
        for i in reversed(range(n)):
            y[i, c] = y[i, c] / D[i] - sum((L[k, i] * y[k, c] for k in range(i + 1, n)), sp.S.Zero)
    return y, sp.Mul(*D)


def close_chain(
    mech: Mechanism,
    constraints: Sequence[sp.Expr],
    dependent: Sequence[sp.Symbol],
    dependent_rates: Sequence[sp.Symbol],
) -> tuple[Mechanism, sp.Expr]:
    """Reduce an open tree to a closed chain by ``f(θ) = 0`` (eq 12-17).

    Parameters
    ----------
    mech : the tree with every joint rate a generalised velocity (θ̇ᴵ and θ̇ᴰ).
    constraints : f(θ), as many as ``dependent``.
    dependent : θᴰ, the passive coordinates (a subset of ``mech.coords``).
    dependent_rates : θ̇ᴰ, their rates (a subset of ``mech.rates``).

    Returns
    -------
    Mechanism
        With ``rates`` = θ̇ᴵ and ``T = Q_i + Q_d H`` (eq 17), ``H = -J_d⁻¹ J_i`` (eq 15).
    sympy.Expr
        ``det J_d``: the chain is singular (H undefined) where it vanishes.
    """
    f = sp.Matrix(constraints)
    dep_r = list(dependent_rates)
    ind_r = [r for r in mech.rates if r not in dep_r]
    rate_of = dict(zip(mech.coords, mech.coord_rates, strict=True))
    ind_q = [q for q in mech.coords if q not in dependent]
    if [rate_of[q] for q in dependent] != dep_r:
        raise ValueError("close_chain: dependent_rates must be the rates of dependent")
    J_i = f.jacobian(sp.Matrix(ind_q))
    J_d = f.jacobian(sp.Matrix(list(dependent)))
    # rates of the independent coordinates in terms of θ̇ᴵ (identity for a tree)
    Ji_rates = J_i * sp.Matrix([rate_of[q] for q in ind_q]).jacobian(sp.Matrix(ind_r))
    H, det = _solve_general(J_d, -Ji_rates)
    Q = mech.T
    Q_i = Q.extract(list(range(Q.rows)), [mech.rates.index(r) for r in ind_r])
    Q_d = Q.extract(list(range(Q.rows)), [mech.rates.index(r) for r in dep_r])
    T = Q_i + Q_d * H
    sub = dict(zip(dep_r, H * sp.Matrix(ind_r), strict=True))
    bodies = tuple(
        Body(
            b.name,
            b.mass,
            b.inertia,
            b.rotation,
            b.origin,
            b.centre,
            b.velocity.xreplace(sub),
            b.omega.xreplace(sub),
            b.origin_velocity.xreplace(sub),
        )
        for b in mech.bodies
    )
    joints = tuple(
        Joint(j.name, j.parent, j.child, j.axis, sp.sympify(j.rate).xreplace(sub))
        for j in mech.joints
    )
    coord_rates = tuple(sp.sympify(r).xreplace(sub) for r in mech.coord_rates)
    reduced = Mechanism(bodies, joints, mech.coords, tuple(ind_r), coord_rates, T, mech.frame_omega)
    return reduced, det


def _solve_general(A: sp.Matrix, B: sp.Matrix) -> tuple[sp.Matrix, sp.Expr]:
    """``A⁻¹ B`` by the adjugate (A small and not symmetric, e.g. J_d), and ``det A``."""
    det = A.det(method="berkowitz")
    return A.adjugate() * B / det, det


def constraint_residual(mech: Mechanism, constraints: Sequence[sp.Expr]) -> sp.Matrix:
    """``J(θ) q̇(θ, θ̇ᴵ)``: zero for every θ̇ᴵ when T respects f(θ) = 0 (eq 14)."""
    f = sp.Matrix(constraints)
    return f.jacobian(sp.Matrix(mech.coords)) * sp.Matrix(mech.coord_rates)


# --- dynamics (eq 18-24) --------------------------------------------------------------------
def twist_rate_matrix(mech: Mechanism) -> sp.Matrix:
    """Ṫ = Σ_k ∂T/∂q_k q̇_k (+ blkdiag(S(ω_F)) T for a moving frame F), for eq 18 and 21."""
    T = mech.T
    Td = sp.zeros(*T.shape)
    for q, qd in zip(mech.coords, mech.coord_rates, strict=True):
        if sp.sympify(qd) != 0:
            Td += T.diff(q) * qd
    if mech.frame_omega is not None:
        S = skew(mech.frame_omega)
        for i in range(0, T.rows, 3):
            Td[i : i + 3, :] = Td[i : i + 3, :] + S * T[i : i + 3, :]
    return Td


def generalised_inertia(mech: Mechanism) -> sp.Matrix:
    """I = Tᵀ M T = Σ_i T_iᵀ M_i T_i (eq 20), d × d, symmetric by construction."""
    d = mech.dof
    out = sp.zeros(d, d)
    for i, b in enumerate(mech.bodies):
        Ti = mech.body_T(i)
        out += Ti.T * b.mass_block() * Ti
    return out


def coriolis(mech: Mechanism, T_dot: sp.Matrix | None = None) -> sp.Matrix:
    """C = Tᵀ M Ṫ + Tᵀ R M T (eq 21) with the corrected R_i = [[0, 0], [0, S(Ω_i)]]."""
    T_dot = twist_rate_matrix(mech) if T_dot is None else T_dot
    d = mech.dof
    out = sp.zeros(d, d)
    for i, b in enumerate(mech.bodies):
        Ti, Tdi = mech.body_T(i), T_dot[6 * i : 6 * i + 6, :]
        Mi = b.mass_block()
        out += Ti.T * Mi * Tdi + Ti.T * b.angular_velocity_block() * Mi * Ti
    return out


def inertia_force(mech: Mechanism, accelerations: Sequence[sp.Expr]) -> sp.Matrix:
    """I v̇ = Σ_i T_iᵀ M_i (T_i v̇), body by body, without forming I (for inverse dynamics)."""
    a = sp.Matrix(accelerations)
    out = sp.zeros(mech.dof, 1)
    for i, b in enumerate(mech.bodies):
        Ti = mech.body_T(i)
        out += Ti.T * (b.mass_block() * (Ti * a))
    return out


def velocity_force(mech: Mechanism, T_dot: sp.Matrix | None = None) -> sp.Matrix:
    """C v = Σ_i T_iᵀ (M_i Ṫ_i v + R_i M_i t_i) (eq 21 times v), without forming C.

    The vector form of eq 21 (the Newton–Euler velocity terms of every body projected by T):
    much cheaper than ``coriolis(mech) * v`` for many degrees of freedom.
    """
    T_dot = twist_rate_matrix(mech) if T_dot is None else T_dot
    v = sp.Matrix(mech.rates)
    out = sp.zeros(mech.dof, 1)
    for i, b in enumerate(mech.bodies):
        Ti, Mi = mech.body_T(i), b.mass_block()
        t_i, a_i = Ti * v, T_dot[6 * i : 6 * i + 6, :] * v
        out += Ti.T * (Mi * a_i + b.angular_velocity_block() * (Mi * t_i))
    return out


def gravity_force(mech: Mechanism, g: Sequence[sp.Expr]) -> sp.Matrix:
    """τᵍ = Tᵀ Tᵍ with the force wrenches ``T_iᵍ = [m_i g; 0]`` (eq 24, 37 corrected)."""
    g = sp.Matrix(g)
    out = sp.zeros(mech.dof, 1)
    for i, b in enumerate(mech.bodies):
        out += mech.body_T(i).T * sp.Matrix.vstack(b.mass * g, sp.zeros(3, 1))
    return out


def actuation_matrix(mech: Mechanism) -> sp.Matrix:
    """B with ``τᵐ = Tᵀ Tᵐ = B τ`` for joint torques τ (eq 22, 37 with reactions).

    Column j is ``T_childᵀ [0; e_j] - T_parentᵀ [0; e_j]``: the torque acts on the child and its
    reaction on the parent. For an open tree whose coordinates are its joint angles, B = 1.
    """
    cols = []
    for j in mech.joints:
        wrench = sp.Matrix.vstack(sp.zeros(3, 1), j.axis)
        col = mech.body_T(j.child).T * wrench
        if j.parent is not None:
            col -= mech.body_T(j.parent).T * wrench
        cols.append(col)
    return sp.Matrix.hstack(*cols)


def friction_force(mech: Mechanism, coefficients: Sequence[sp.Expr]) -> sp.Matrix:
    """τᶠ = Tᵀ Tᶠ for viscous joint torques ``-f_j θ̇_j e_j`` (eq 23, 37 with reactions)."""
    B = actuation_matrix(mech)
    torques = sp.Matrix([-f * j.rate for f, j in zip(coefficients, mech.joints, strict=True)])
    return B * torques


def kinetic_energy(mech: Mechanism) -> sp.Expr:
    """Σ_i ½ (m_i V_Gi·V_Gi + Ω_i·I_i Ω_i), body by body (for checking ½ vᵀ I v)."""
    total = sp.S.Zero
    for b in mech.bodies:
        total += (b.mass * b.velocity.dot(b.velocity)) / 2
        total += (b.omega.T * b.inertia_in_frame * b.omega)[0, 0] / 2
    return total


def potential_energy(mech: Mechanism, g: Sequence[sp.Expr]) -> sp.Expr:
    """U = -Σ_i m_i g·G_i, so that τᵍ = -∂U/∂θ for a tree (F inertial)."""
    g = sp.Matrix(g)
    return -sum((b.mass * g.dot(b.centre) for b in mech.bodies), sp.S.Zero)


__all__ = [
    "Body",
    "Joint",
    "Mechanism",
    "Tree",
    "actuation_matrix",
    "close_chain",
    "constraint_residual",
    "coriolis",
    "friction_force",
    "generalised_inertia",
    "gravity_force",
    "inertia_force",
    "kinetic_energy",
    "potential_energy",
    "solve_small",
    "twist_rate_matrix",
    "velocity_force",
]
