"""Rotations and angular-velocity maps, built from elementary rotations.

Conventions (DESIGN.md): Euler angles ZYX, ``R = Rz(yaw) Ry(pitch) Rx(roll)``, and ``R`` maps
body components to world components (``x_G = R x_B``), as eq 3-4 of the hexapod paper
("Kinematic and Dynamic Modelling of a Hexapod Robot", the RespondBot RDK report) use it.
Nothing here is typed in from a paper: the rotation matrix is a product of
elementary rotations, and the Euler-rate matrix ``T`` is the inverse of the map ``Θ̇ -> ω``
read off ``S(ω) = Rᵀ Ṙ``.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache

import sympy as sp


def skew(v: Sequence[sp.Expr] | sp.Matrix) -> sp.Matrix:
    """Return the cross-product matrix ``S(v)`` with ``S(v) w = v × w``.

    Parameters
    ----------
    v : sequence of 3 sympy expressions
        The vector λ of the hexapod paper's S(λ) (below eq 8).

    Returns
    -------
    sympy.Matrix
        The 3×3 skew-symmetric matrix.
    """
    v = sp.Matrix(v)
    if v.shape != (3, 1):
        raise ValueError(f"skew: v must have 3 components, got shape {v.shape}")
    return sp.Matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def vee(S: sp.Matrix) -> sp.Matrix:
    """Inverse of :func:`skew`: the vector ``v`` of a skew-symmetric matrix ``S = S(v)``."""
    return sp.Matrix([S[2, 1], S[0, 2], S[1, 0]])


def rotation_x(angle: sp.Expr) -> sp.Matrix:
    """Elementary rotation about x by ``angle`` (right-handed)."""
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def rotation_y(angle: sp.Expr) -> sp.Matrix:
    """Elementary rotation about y by ``angle`` (right-handed)."""
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rotation_z(angle: sp.Expr) -> sp.Matrix:
    """Elementary rotation about z by ``angle`` (right-handed)."""
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def rotation_zyx(roll: sp.Expr, pitch: sp.Expr, yaw: sp.Expr) -> sp.Matrix:
    """Body-to-world rotation ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (hexapod report, eq 4, R_B^G).

    Parameters
    ----------
    roll, pitch, yaw : sympy expressions
        ρ, π, γ of the hexapod paper (rad).
    """
    return rotation_z(yaw) * rotation_y(pitch) * rotation_x(roll)


_VEE_ENTRIES = ((2, 1), (0, 2), (1, 0))  # S(w)[2,1] = w_x, S(w)[0,2] = w_y, S(w)[1,0] = w_z


def body_rate_matrix(angles: Sequence[sp.Symbol], R: sp.Matrix) -> sp.Matrix:
    """The matrix ``E(Θ)`` with body angular velocity ``ω = E(Θ) Θ̇``, from ``S(ω) = Rᵀ Ṙ``.

    Parameters
    ----------
    angles : the symbols Θ that ``R`` depends on.
    R : rotation matrix, body to world, as a function of ``angles``.

    Returns
    -------
    sympy.Matrix
        E(Θ), 3 × len(angles), simplified.
    """
    # Ṙ = Σ_a ∂R/∂a ȧ, so column a of E is vee(Rᵀ ∂R/∂a); only the three entries vee reads
    # are simplified (expand, then trigsimp: seconds faster than simplifying RᵀṘ whole).
    cols = []
    for a in angles:
        W = R.T * R.diff(a)
        cols.append(sp.Matrix([sp.trigsimp(sp.expand(W[i, j])) for i, j in _VEE_ENTRIES]))
    return sp.Matrix.hstack(*cols)


def euler_rate_matrix(roll: sp.Symbol, pitch: sp.Symbol, yaw: sp.Symbol) -> sp.Matrix:
    """``T(Θ)`` of eq 4: ``Θ̇ = T(Θ) [p q r]ᵀ`` for ZYX Euler angles, derived, not typed in.

    T is the inverse of :func:`body_rate_matrix` for :func:`rotation_zyx`; it is singular where
    ``det E = cos(pitch) = 0`` (gimbal lock at pitch = ±90°).
    """
    return sp.simplify(_zyx_body_rate_matrix(roll, pitch, yaw).inv())


def euler_rate_determinant(roll: sp.Symbol, pitch: sp.Symbol, yaw: sp.Symbol) -> sp.Expr:
    """``det E(Θ)``: T(Θ) exists where this is non-zero (it is ``cos(pitch)`` for ZYX)."""
    return sp.simplify(_zyx_body_rate_matrix(roll, pitch, yaw).det())


@cache
def _zyx_body_rate_matrix(roll: sp.Symbol, pitch: sp.Symbol, yaw: sp.Symbol) -> sp.Matrix:
    return body_rate_matrix((roll, pitch, yaw), rotation_zyx(roll, pitch, yaw))
