"""Newton–Euler for one rigid body in a rotating body frame (Fossen form, hexapod report eq 10-13).

Everything is obtained from the kinetic energy of the body and from Kirchhoff's equations, the
rate of change of linear and angular momentum written in the rotating body frame:

    d/dt(∂T/∂v₁) + ω × ∂T/∂v₁            = F
    d/dt(∂T/∂ω)  + ω × ∂T/∂ω + v₁ × ∂T/∂v₁ = τ

with ν = [v₁; ω] the body-frame twist of the frame origin. Writing the momenta
[p; h] = ∂T/∂ν = M ν gives M_RB as the Hessian of T, and the velocity terms as C_RB(ν) ν with
the skew-symmetric factorisation C_RB = [[0, -S(p)], [-S(p), -S(h)]] (eq 12 for the CG origin).
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

from derive.mechanics.rotations import skew


def kinetic_energy(
    m: sp.Expr, inertia_cg: sp.Matrix, r_cg: Sequence[sp.Expr], nu: Sequence[sp.Expr]
) -> sp.Expr:
    """Kinetic energy of a rigid body from its body-frame twist.

    Parameters
    ----------
    m : mass (kg).
    inertia_cg : 3×3 inertia tensor about the centre of mass, body axes (kg m²).
    r_cg : centre of mass in the body frame (m).
    nu : [u, v, w, p, q, r], velocity of the frame origin and angular velocity, body axes.
    """
    nu = sp.Matrix(nu)
    v1, w = nu[:3, :], nu[3:, :]
    v_cg = v1 + w.cross(sp.Matrix(r_cg))
    return sp.expand((m * v_cg.dot(v_cg) + (w.T * inertia_cg * w)[0, 0]) / 2)


def rigid_body_mass_matrix(
    m: sp.Expr, inertia_cg: sp.Matrix, r_cg: Sequence[sp.Expr], nu: Sequence[sp.Expr]
) -> sp.Matrix:
    """M_RB = ∂²T/∂ν² (eq 11 when ``r_cg = 0``; ``inertia_cg`` is then I₀)."""
    nu = sp.Matrix(nu)
    return sp.hessian(kinetic_energy(m, inertia_cg, r_cg, nu), nu)


def momentum_rate_terms(M: sp.Matrix, nu: Sequence[sp.Expr]) -> sp.Matrix:
    """Velocity terms of Kirchhoff's equations: ``[ω × p; ω × h + v₁ × p]``, ``[p; h] = M ν``.

    These are the parts of the momentum rate that come from the rotation of the body frame
    (what ``C_RB(ν) ν`` of eq 10 must equal).
    """
    nu = sp.Matrix(nu)
    mom = M * nu
    p, h = mom[:3, :], mom[3:, :]
    v1, w = nu[:3, :], nu[3:, :]
    return sp.Matrix.vstack(w.cross(p), w.cross(h) + v1.cross(p))


def coriolis_matrix(M: sp.Matrix, nu: Sequence[sp.Expr]) -> sp.Matrix:
    """Skew-symmetric C_RB(ν) of eq 12 with ``C_RB(ν) ν = momentum_rate_terms(M, ν)``.

    The factorisation is ``[[0, -S(p)], [-S(p), -S(h)]]`` with ``[p; h] = M ν``. Since
    ``-S(p) ω = ω × p`` and ``-S(p) v₁ - S(h) ω = v₁ × p + ω × h`` it reproduces Kirchhoff's
    terms (checked in the tests), and it is skew-symmetric by construction.
    """
    nu = sp.Matrix(nu)
    mom = M * nu
    Sp, Sh = skew(mom[:3, :]), skew(mom[3:, :])
    return sp.Matrix.vstack(sp.Matrix.hstack(sp.zeros(3, 3), -Sp), sp.Matrix.hstack(-Sp, -Sh))


def rigid_body_wrench(M: sp.Matrix, nu: Sequence[sp.Expr], nu_dot: Sequence[sp.Expr]) -> sp.Matrix:
    """The wrench that accelerates the body: ``M ν̇ + C(ν) ν`` (left side of eq 10).

    It equals the sum of the applied wrenches (actuation, gravity) on every motion.
    """
    return M * sp.Matrix(nu_dot) + coriolis_matrix(M, nu) * sp.Matrix(nu)


def force_wrench(point: Sequence[sp.Expr], force: Sequence[sp.Expr]) -> sp.Matrix:
    """Wrench ``[F; r × F]`` about the frame origin of a force ``F`` applied at ``r``."""
    f = sp.Matrix(force)
    return sp.Matrix.vstack(f, sp.Matrix(point).cross(f))


def gravity_wrench(
    R: sp.Matrix, m: sp.Expr, gravity_world: Sequence[sp.Expr], r_cg: Sequence[sp.Expr]
) -> sp.Matrix:
    """Wrench of gravity on the body, in body axes, about the frame origin.

    Parameters
    ----------
    R : body-to-world rotation.
    m : mass (kg).
    gravity_world : gravitational acceleration in world axes (m/s²), e.g. ``[0, 0, g]`` for the
        hexapod paper's NED world (z down) or ``[0, 0, -g]`` in a z-up world.
    r_cg : centre of mass in the body frame (m).

    Notes
    -----
    The hexapod paper's ``g(η)`` (eq 13) is the *restoring* vector, the negative of this wrench:
    ``τ_RB = τ_A - g(η)``.
    """
    f_body = R.T * (m * sp.Matrix(gravity_world))
    return force_wrench(r_cg, f_body)
