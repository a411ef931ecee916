"""The symbolic side: mechanics helpers and what the derivation finds in the hexapod report."""

from __future__ import annotations

import pytest
import sympy as sp

from derive.codegen.spec import FunctionSpec, Input, LaneSplit, Output
from derive.mechanics import (
    coriolis_matrix,
    momentum_rate_terms,
    rigid_body_mass_matrix,
    rotation_zyx,
    skew,
    vee,
)
from derive.models import hexapod as hx


def test_skew_is_the_cross_product():
    a, b = sp.Matrix(sp.symbols("a0:3")), sp.Matrix(sp.symbols("b0:3"))
    assert sp.expand(skew(a) * b - a.cross(b)) == sp.zeros(3, 1)
    assert vee(skew(a)) == a


def test_rotation_is_orthonormal():
    R = rotation_zyx(*sp.symbols("r p y", real=True))
    assert sp.simplify(R.T * R) == sp.eye(3)
    assert sp.simplify(R.det()) == 1


def test_coriolis_factorisation_with_offset_centre_of_mass():
    """For a general body (CG off the origin, full inertia) the skew-symmetric C(ν) reproduces
    Kirchhoff's momentum-rate terms, so the hexapod's eq 12 is its special case."""
    nu = sp.symbols("u v w p q r", real=True)
    m = sp.Symbol("m", positive=True)
    r_cg = sp.symbols("xg yg zg", real=True)
    J = sp.Matrix(3, 3, lambda i, j: sp.Symbol(f"J{min(i, j)}{max(i, j)}", real=True))
    M = rigid_body_mass_matrix(m, J, r_cg, nu)
    assert M == M.T
    C = coriolis_matrix(M, nu)
    assert sp.expand(C + C.T) == sp.zeros(6, 6)
    assert sp.expand(C * sp.Matrix(nu) - momentum_rate_terms(M, nu)) == sp.zeros(6, 1)


def test_T_is_derived_and_equals_the_printed_form():
    printed = hx.printed_forms()["T"]
    assert sp.simplify(hx.euler_rates() - printed) == sp.zeros(3, 3)


def _entry(number):
    return next(e for e in hx.equations() if e.number == number)


def test_equations_document_names_each_known_slip():
    """The computed differences reach the known slips' verdicts on their own."""
    assert _entry("4 (R)").verdict == "agrees"
    assert _entry("4 (T)").verdict == "agrees"
    assert _entry("14").verdict == "typo" and "I_{I}" in _entry("14").difference
    assert _entry("7 (physics)").verdict == "gap"
    assert _entry("13").verdict == "convention"
    assert _entry("15").verdict == "gap"
    assert _entry("17").verdict == "inconsistent"
    notation = _entry("1-3, 13, 16 (notation)")  # one pose vector, two names (n and η)
    assert notation.verdict == "notation"
    assert "\\boldsymbol{n}" in notation.printed and "\\boldsymbol{\\eta}" in notation.printed
    assert "\\eta = [x, y, z" in notation.derived and "ψ" in notation.difference


def test_eq14_residual_is_exactly_the_typo():
    diff = sp.expand(hx.equations_of_motion() - hx.printed_forms()["14"])
    q, r = hx.NU[4], hx.NU[5]
    I_I, I_z = sp.Symbol("I_I", real=True), hx.P["I_z"]
    assert diff == sp.Matrix([0, 0, 0, (I_z - I_I) * q * r, 0, 0]).expand()


def test_eq7_differs_by_the_hip_motor_reaction():
    F_S, tau = sp.symbols("F_S tau", real=True)
    phi, length = hx.PHI[0], hx.LEN[0]
    F = hx.leg_force_body(phi, length, F_S, tau)
    full = hx.leg_moment(1, phi, length, F)
    printed = hx.printed_forms()["7"][1] * sp.Matrix([F[0], 0, F[2]])
    assert sp.simplify(full - printed) == sp.Matrix([0, -tau, 0])


def test_printed_eq7_matrices_are_skew_of_the_attachment_points():
    pts = hx.attachment_points()
    for i, S in hx.printed_forms()["7"].items():
        assert S == skew(pts[i]), i


def test_planar_reduction_leaves_the_unstated_conditions():
    rows = hx.reduced_rows()
    Fz, tx, ty = hx.TAU_A[2], hx.TAU_A[3], hx.TAU_A[4]
    m, g = hx.P["m"], hx.P["g"]
    assert sp.expand(rows[2] + Fz + m * g) == 0
    assert rows[3] == -tx and rows[4] == -ty
    printed = hx.printed_forms()["15"]
    assert sp.expand(sp.Matrix([rows[0], rows[1], rows[5]]) - printed) == sp.zeros(3, 1)


def test_unicycle_needs_the_lateral_force():
    xdot, lateral = hx.unicycle_expr()
    assert sp.expand(xdot - hx.printed_forms()["17"]) == sp.zeros(5, 1)
    assert sp.expand(lateral - hx.P["m"] * hx.NU[0] * hx.NU[5]) == 0


def test_lane_split_is_checked():
    """A LaneSplit must feed every program input in every lane and fill every output entry
    from the inputs and the lanes' outputs only (derive/codegen/spec.py)."""
    a, b, c = sp.symbols("a b c", real=True)
    prog = FunctionSpec(
        "prog",
        "p",
        "-",
        (Input.vector("x", (c,), "1", "x"),),
        (Output.of("y", sp.Matrix([2 * c]), "1", "y", (1,)),),
    )
    y = ((sp.Symbol("y_0_0"), sp.Symbol("y_0_1")),)
    x_in = Input.vector("x", (a, b), "1", "x")

    def parent(split):
        return FunctionSpec(
            "f",
            "f",
            "-",
            (x_in,),
            (Output.of("total", sp.Matrix([2 * a + 2 * b]), "1", "sum", (1,)),),
            split=split,
        )

    parent(LaneSplit(prog, ((a,), (b,)), y, (y[0][0] + y[0][1],)))  # well formed
    with pytest.raises(ValueError, match="lane args"):
        parent(LaneSplit(prog, ((a, b), (b,)), y, (y[0][0] + y[0][1],)))
    with pytest.raises(ValueError, match="assemble uses"):
        parent(LaneSplit(prog, ((a,), (b,)), y, (y[0][0] + sp.Symbol("z"),)))
    with pytest.raises(ValueError, match="every output entry"):
        parent(LaneSplit(prog, ((a,), (b,)), y, (y[0][0], y[0][1])))
