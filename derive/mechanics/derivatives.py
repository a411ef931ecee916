"""Derivatives of the inverse and forward dynamics of a tree, for optimal control.

``inverse_dynamics_derivatives(q, v, a, p)`` gives ``(∂τ/∂q, ∂τ/∂v)`` and
``forward_dynamics_derivatives(q, v, tau, p)`` gives ``(∂a/∂q, ∂a/∂v, ∂a/∂τ = M⁻¹)``, each
nv × nv, as Pinocchio's ``computeRNEADerivatives`` and ``computeABADerivatives``
(Carpentier & Mansard, "Analytical Derivatives of Rigid Body Dynamics Algorithms", 2018).
For a URDF robot (:mod:`derive.urdf.model`) ``∂/∂q`` is taken in the tangent space: the
derivative along δ of ``f(q ⊕ δ)`` at δ = 0, for the free flyer δ = [linear, angular] in base
axes (Pinocchio's ``integrate``), so that the base rotation moves as ``R(q ⊕ δ) = R (1 +
S(δ_ang)) + O(δ²)`` and its position as ``p + R δ_lin`` (:func:`base_seeds`); for coordinates
that are a vector space (the seed quadruped's Euler angles) it is the plain partial
derivative (:func:`coordinate_seeds`).

How: forward mode over the straight-line program of the RNEA (the named intermediates of
:mod:`derive.mechanics.spatial`). For each binding ``t = f(x₁, …)`` in order, and each of the
2 nv directions (δq_k, δv_k) in which some ``x`` moves, ``dt = Σ ∂f/∂x · dx``; every partial
used more than once and every directional derivative is bound as its own named intermediate
(``<t>__p<i>``, ``<t>__dq<k>``, ``<t>__dv<k>``), and directions in which nothing moves stay
structural zeros (a joint's angle moves only its subtree's velocities). Nothing is ever
differentiated as an expanded tree: each ``∂f/∂x`` is of one small binding.

Forward dynamics: with ``a = ABA(q, v, τ)`` and ``τ = RNEA(q, v, a)``, ``∂a/∂x = -M⁻¹
∂τ/∂x|_(a fixed)`` and ``∂a/∂τ = M⁻¹`` (Carpentier & Mansard 2018, §IV). The RNEA derivatives
are those above evaluated at the ABA's ``a``; ``M`` is the CRBA's, factorised ``M = Lᵀ D L``
with the tree's leaves eliminated first (no fill-in outside each joint's ancestors; the same
factor as Featherstone 2008, §6.5), and ``M⁻¹`` is applied column by column by the two sparse
triangular solves: to the columns of the identity (``M⁻¹``) and to those of ``∂τ/∂q``,
``∂τ/∂v``. No symbolic inverse is formed.
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

from derive.mechanics.spatial import Locals

Tangent = dict[int, sp.Expr]  # direction -> derivative (absent: structurally zero)


def base_seeds(
    q: Sequence[sp.Symbol], v: Sequence[sp.Symbol], R0: sp.Matrix, floating: bool
) -> dict[sp.Symbol, Tangent]:
    """The tangents of the inputs: directions ``0 … nv-1`` are δq (tangent space), ``nv … 2nv-1``
    are δv.

    Joints: ``dq_j/dδq_j = 1``. Free flyer: ``d p / dδ_lin,k = R₀ e_k`` (in world axes), and the
    quaternion moves as ``½ q ⊗ (e_k, 0)`` (a direction orthogonal to q: the rotation of the
    normalised quaternion turns by ``R₀ S(e_k)``). Velocities: ``dv_k/dδv_k = 1``.
    """
    nv = len(v)
    seeds: dict[sp.Symbol, Tangent] = {}
    off_q, off_v = (7, 6) if floating else (0, 0)
    for j in range(len(q) - off_q):
        seeds[q[off_q + j]] = {off_v + j: sp.S.One}
    if floating:
        for i in range(3):
            seeds[q[i]] = {k: R0[i, k] for k in range(3) if R0[i, k] != 0}
        x, y, z, w = q[3:7]
        u = sp.Matrix([x, y, z])
        tan: dict[sp.Symbol, Tangent] = {s: {} for s in (x, y, z, w)}
        for k in range(3):
            e = sp.Matrix([1 if i == k else 0 for i in range(3)])
            du = (w * e + u.cross(e)) / 2
            for s, d in zip((x, y, z), du, strict=True):
                if d != 0:
                    tan[s][3 + k] = d
            tan[w][3 + k] = -u.dot(e) / 2
        seeds.update(tan)
    for k in range(nv):
        seeds[v[k]] = {nv + k: sp.S.One}
    return seeds


def coordinate_seeds(q: Sequence[sp.Symbol], v: Sequence[sp.Symbol]) -> dict[sp.Symbol, Tangent]:
    """Plain coordinates: ``dq_k/dδq_k = 1`` (directions ``0 … nq-1``, nq = nv), then
    ``dv_k/dδv_k = 1`` (directions ``nv …``)."""
    nv = len(v)
    if len(q) != nv:
        raise ValueError(f"coordinate_seeds: q has {len(q)} entries, v {nv}: expected equal")
    seeds: dict[sp.Symbol, Tangent] = {s: {k: sp.S.One} for k, s in enumerate(q)}
    seeds.update({s: {nv + k: sp.S.One} for k, s in enumerate(v)})
    return seeds


def rotation_tangents(R0: sp.Matrix) -> dict[sp.Symbol, Tangent]:
    """``d R₀ / dδ_ang,k = R₀ S(e_k)`` for the named entries of the base rotation: column
    ``j`` of ``R₀ S(e_k)`` is ``R₀ (e_k × e_j)`` (directions 3, 4, 5)."""
    out: dict[sp.Symbol, Tangent] = {}
    for i in range(3):
        for j in range(3):
            if not isinstance(R0[i, j], sp.Symbol):
                continue
            t: Tangent = {}
            for k in range(3):
                # (R S(e_k))[i, j] = Σ_l R[i, l] ε_{l k j}
                l1, l2 = (k + 1) % 3, (k + 2) % 3
                d = sp.S.Zero
                if j == l2:
                    d = -R0[i, l1]
                elif j == l1:
                    d = R0[i, l2]
                if d != 0:
                    t[3 + k] = d
            out[R0[i, j]] = t
    return out


def forward_mode(
    loc: Locals,
    seeds: dict[sp.Symbol, Tangent],
    overrides: dict[sp.Symbol, Tangent],
    outputs: Sequence[sp.Expr],
    nv: int,
) -> list[Tangent]:
    """Forward-mode derivatives of ``loc``'s program and of ``outputs``, bound in ``loc``.

    Parameters
    ----------
    loc : the program (its items so far are differentiated; derivatives are appended).
    seeds : tangents of the inputs (absent: constant).
    overrides : tangents given for some locals (the base rotation), not differentiated.
    outputs : expressions of the program whose tangents are returned.
    nv : the number of velocity directions (directions ``< nv`` are δq, others δv).

    Returns
    -------
    list
        One :data:`Tangent` per output (unbound sums over the bound derivatives).
    """
    tangent: dict[sp.Symbol, Tangent] = dict(seeds)
    program = list(loc.items)

    def name(d: int) -> str:
        return f"dq{d}" if d < nv else f"dv{d - nv}"

    def differentiate(expr: sp.Expr, base: str | None) -> Tangent:
        moving = sorted((s for s in expr.free_symbols if tangent.get(s)), key=lambda s: s.name)
        out: Tangent = {}
        for n, s in enumerate(moving):
            dirs = tangent[s]
            part = expr.diff(s)
            if part == 0:
                continue
            if base is not None and len(dirs) > 1:
                part = loc.bind(part, f"{base}__p{n}")
            for d, dx in dirs.items():
                out[d] = out.get(d, sp.S.Zero) + part * dx
        return {d: e for d, e in sorted(out.items()) if e != 0}

    for sym, expr in program:
        if sym in overrides:
            tangent[sym] = dict(overrides[sym])
            continue
        base = sym.name[len(loc.prefix) :]
        raw = differentiate(expr, base)
        bound: Tangent = {}
        for d, e in raw.items():
            b = loc.bind(e, f"{base}__{name(d)}")
            if b != 0:
                bound[d] = b
        tangent[sym] = bound
    return [differentiate(sp.sympify(e), None) for e in outputs]


def jacobians(tangents: Sequence[Tangent], nv: int) -> tuple[sp.Matrix, sp.Matrix]:
    """``(∂/∂q, ∂/∂v)`` as ``len(tangents) × nv`` matrices from the outputs' tangents."""
    dq, dv = sp.zeros(len(tangents), nv), sp.zeros(len(tangents), nv)
    for i, t in enumerate(tangents):
        for d, e in t.items():
            if d < nv:
                dq[i, d] = e
            else:
                dv[i, d - nv] = e
    return dq, dv


def tree_ldl(M: sp.Matrix, order: Sequence[int], loc: Locals, name: str):
    """``M = Lᵀ D L`` with the rows eliminated in ``order`` (leaves first: no fill-in on a
    tree), every non-zero factor named; returns ``solve(b)``, the solution of ``M x = b`` by
    the two sparse triangular solves (each step named)."""
    n = M.shape[0]
    P = list(order)
    Ap = M.extract(P, P)
    L = sp.eye(n)
    D: list[sp.Expr] = [sp.S.Zero] * n
    Dinv: list[sp.Expr] = [sp.S.Zero] * n
    for j in range(n):
        D[j] = loc.bind(
            Ap[j, j] - sum((L[j, k] ** 2 * D[k] for k in range(j)), sp.S.Zero), f"{name}_D{j}"
        )
        Dinv[j] = loc.bind(1 / D[j], f"{name}_Dinv{j}")
        for i in range(j + 1, n):
            s = Ap[i, j] - sum((L[i, k] * L[j, k] * D[k] for k in range(j)), sp.S.Zero)
            L[i, j] = loc.bind(s * Dinv[j], f"{name}_L{i}_{j}") if s != 0 else sp.S.Zero
    count = [0]

    def solve(b: Sequence[sp.Expr]) -> list[sp.Expr]:
        tag = f"{name}_s{count[0]}"
        count[0] += 1
        bp = [sp.sympify(b[p]) for p in P]
        y = [sp.S.Zero] * n
        for i in range(n):
            s = bp[i] - sum((L[i, k] * y[k] for k in range(i)), sp.S.Zero)
            y[i] = loc.bind(s, f"{tag}_y{i}")
        x = [sp.S.Zero] * n
        for i in reversed(range(n)):
            s = y[i] * Dinv[i] - sum((L[k, i] * x[k] for k in range(i + 1, n)), sp.S.Zero)
            x[i] = loc.bind(s, f"{tag}_x{i}")
        out = [sp.S.Zero] * n
        for k, p in enumerate(P):
            out[p] = x[k]
        return out

    return solve


def leaves_first(parents: Sequence[int | None], floating: bool) -> list[int]:
    """An elimination order of M's rows with every joint before its ancestors: the joints in
    reverse topological order, then the base's six rows (floating)."""
    off = 6 if floating else 0
    return [off + j for j in reversed(range(len(parents)))] + list(reversed(range(off)))


def minv_products(
    M: sp.Matrix,
    parents: Sequence[int | None],
    floating: bool,
    columns: Sequence[sp.Matrix],
    loc: Locals,
) -> tuple[list[sp.Matrix], sp.Matrix]:
    """``-M⁻¹ X`` for each matrix ``X`` of ``columns``, and ``M⁻¹`` itself, by the leaves-first
    ``Lᵀ D L`` of M (:func:`tree_ldl`), column by column: ``∂a/∂x = -M⁻¹ ∂τ/∂x`` and
    ``∂a/∂τ = M⁻¹`` (Carpentier & Mansard 2018, §IV)."""
    nv = M.shape[0]
    solve = tree_ldl(M, leaves_first(parents, floating), loc, "ldl")
    Minv = sp.zeros(nv, nv)
    for k in range(nv):
        Minv[:, k] = sp.Matrix(solve([1 if i == k else 0 for i in range(nv)]))
    out = []
    for X in columns:
        Y = sp.zeros(nv, X.shape[1])
        for k in range(X.shape[1]):
            Y[:, k] = -sp.Matrix(solve(list(X[:, k])))
        out.append(Y)
    return out, Minv


__all__ = [
    "base_seeds",
    "coordinate_seeds",
    "forward_mode",
    "jacobians",
    "leaves_first",
    "minv_products",
    "rotation_tangents",
    "tree_ldl",
]
