"""The paper's printed forms, typed in only to be compared with the derived ones.

Nothing here enters a generated function: the equations document (:mod:`.document`) and the
tests set these beside the derivation and compute the difference.
"""

from __future__ import annotations

import sympy as sp

from derive.mechanics import rotation_x, skew
from derive.models.quadruped.parameters import P
from derive.models.quadruped.sequences import TH, advance, advance_twist_rates


def printed_forms() -> dict[str, object]:
    """The paper's printed T (eq 30-31), R_i (eq 3) and wrenches (eq 37), as printed.

    ``A`` is eq 31's letter as printed; ``"31"`` reads it as the digit 4 (C3A = cos(θ₃+θ₄)).
    """
    t2, t3, t4 = TH
    d2, d3, l12 = P["d_2"], P["d_3"], P["l_12"]
    C2, S2, C3, S3 = sp.cos(t2), sp.sin(t2), sp.cos(t3), sp.sin(t3)
    A = sp.Symbol("A", real=True)

    def eq31(C3A, S3A):
        return {
            "b12": d2 * C3,
            "a22": -d2 * C3 * C2,
            "b22": d2 * S3 * S2,
            "b13": l12 * C3 + d3 * C3A,
            "c13": d3 * C3A,
            "a23": -l12 * C3 * C2 - d3 * C3A * C2,
            "b23": l12 * S3 * S2 + d3 * S3A * S2,
            "c23": d3 * S3A * S2,
            "a33": -l12 * C3 * S2 - d3 * C3A * S2,
            "b33": -l12 * S3 * C2 - d3 * S3A * C2,
            "c33": -d3 * S3A * C2,
        }

    as4 = eq31(sp.cos(t3 + t4), sp.sin(t3 + t4))
    literal = eq31(C3 * A, S3 * A)

    def eq30(e):
        return sp.Matrix(
            [
                [0, 0, 0],
                [0, 0, 0],
                [0, 0, 0],
                [0, 0, 0],
                [1, 0, 0],
                [0, 0, 0],
                [0, 0, 0],
                [0, e["b12"], 0],
                [e["a22"], e["b22"], 0],
                [1, 0, 0],
                [0, 1, 0],
                [0, e["b13"], e["c13"]],
                [e["a23"], e["b23"], e["c23"]],
                [e["a33"], e["b33"], e["c33"]],
                [1, 0, 0],
                [1, 1, 1],
                [0, 1, 1],
                [0, 0, 0],
            ]
        )

    return {"31": as4, "31 literal": literal, "30": eq30(as4), "A": A}


# Printed row k of eq 30 (0-based) -> (body, "V" or "W'", component); W' is Ω in the θ₂-rotated
# frame R_x(θ₂)ᵀ Ω. Rows 0 and 15 match nothing (eq 30 in the equations document).
EQ30_ROWS = {
    1: (0, "V", 0),
    2: (0, "V", 1),
    3: (0, "V", 2),
    4: (0, "W'", 0),
    5: (0, "W'", 1),
    6: (0, "W'", 2),
    7: (1, "V", 0),
    8: (1, "V", 1),
    9: (1, "W'", 0),
    10: (1, "W'", 1),
    11: (2, "V", 0),
    12: (2, "V", 1),
    13: (2, "V", 2),
    14: (2, "W'", 0),
    16: (2, "W'", 1),
    17: (2, "W'", 2),
}


def derived_eq30_rows() -> sp.Matrix:
    """The rows of the derived T that eq 30's printed rows hold, in the printed order."""
    T = advance().T
    back = rotation_x(TH[0]).T  # leg-frame components -> θ₂-rotated frame
    rows = []
    for k in sorted(EQ30_ROWS):
        body, kind, comp = EQ30_ROWS[k]
        block = (
            T[6 * body : 6 * body + 3, :]
            if kind == "V"
            else back * T[6 * body + 3 : 6 * body + 6, :]
        )
        rows.append(block[comp, :])
    return sp.Matrix.vstack(*rows)


def printed_R_coriolis() -> sp.Matrix:
    """C of eq 21 for the leg with the printed R_i = [[S(Ω_i), 0], [0, 0]] (eq 3 as printed)."""
    mech, Td = advance(), advance_twist_rates()
    out = sp.zeros(3, 3)
    for i, b in enumerate(mech.bodies):
        Ti, Mi = mech.body_T(i), b.mass_block()
        R_printed = sp.diag(skew(b.omega), sp.zeros(3, 3))
        out += Ti.T * Mi * Td[6 * i : 6 * i + 6, :] + Ti.T * R_printed * Mi * Ti
    return out
