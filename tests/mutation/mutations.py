"""Physics-level edits planted in ``derive/`` one at a time by :mod:`tests.mutation.run`.

Each edit is a plausible derivation bug (not a printing bug): the backends still agree with
each other, so only a test with an independent formula, a documented value or a physical law
can catch it. ``old`` is matched with any run of whitespace standing for any other (so the
edits survive reformatting and a move of a model into a package); it must occur exactly once
in ``file`` or, if ``file`` names a module that became a package, in exactly one file of it.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Mutation:
    """One planted edit: where, what it replaces, and the bug it stands for."""

    name: str
    model: str
    file: str
    old: str
    new: str
    bug: str


_HX = "derive/models/hexapod.py"
_TC = "derive/models/tripod_contact.py"
_QP = "derive/models/quadruped.py"

MUTATIONS: tuple[Mutation, ...] = (
    # --- hexapod ----------------------------------------------------------------------------
    Mutation(
        "hx_rate_no_phi_dot",
        "hexapod",
        _HX,
        "out.append(rate + length.diff(PHI[k]) * PHI_DOT[k])",
        "out.append(rate)",
        "leg-length rate l̇ without its φ̇ term (chain rule through η only)",
    ),
    Mutation(
        "hx_g_default",
        "hexapod",
        _HX,
        'Param("g", 9.81, "m/s^2", "gravitational acceleration g (eq 13)"',
        'Param("g", 9.18, "m/s^2", "gravitational acceleration g (eq 13)"',
        "wrong default for g (digits swapped)",
    ),
    Mutation(
        "hx_hip_height_RT",
        "hexapod",
        _HX,
        "return ETA[2] + (rotation() * attachment_points()[i])[2]",
        "return ETA[2] + (rotation().T * attachment_points()[i])[2]",
        "hip height with Rᵀ instead of R",
    ),
    Mutation(
        "hx_Iy_box",
        "hexapod",
        _HX,
        '_M * (_LX**2 + _LZ**2) / 12, "kg m^2", "pitch inertia',
        '_M * (_LX**2 + _LY**2) / 12, "kg m^2", "pitch inertia',
        "pitch inertia of the box from the wrong pair of edges",
    ),
    Mutation(
        "hx_damper_sign",
        "hexapod",
        _HX,
        'push = sp.Max(spring_force(i, length) - P["c_leg"] * rates[k], 0)',
        'push = sp.Max(spring_force(i, length) + P["c_leg"] * rates[k], 0)',
        "leg damper with the wrong sign (pumps energy in)",
    ),
    Mutation(
        "hx_hip_6_side",
        "hexapod",
        _HX,
        "5: (-a, b), 6: (-a, -b)}",
        "5: (-a, b), 6: (-a, b)}",
        "hind-right hip placed on the left side",
    ),
    Mutation(
        "hx_contact_depth_sign",
        "hexapod",
        _HX,
        "return [-hip_height(i) / leg_down_component(PHI[k]) for k, i in enumerate(LEGS)]",
        "return [hip_height(i) / leg_down_component(PHI[k]) for k, i in enumerate(LEGS)]",
        "contact length with the hip height's sign flipped (z down)",
    ),
    # --- tripod_contact ---------------------------------------------------------------------
    Mutation(
        "tc_femur_offset",
        "tripod_contact",
        _TC,
        'return -foot, sp.Integer(0), P["a_2"] * s2, P["l_2"] * s2 - P["a_3"] * sb',
        'return -foot, sp.Integer(0), P["a_3"] * s2, P["l_2"] * s2 - P["a_3"] * sb',
        "femur mass centre at the tibia's offset a_3",
    ),
    Mutation(
        "tc_tibia_from_foot",
        "tripod_contact",
        _TC,
        'return -foot, sp.Integer(0), P["a_2"] * s2, P["l_2"] * s2 - P["a_3"] * sb',
        'return -foot, sp.Integer(0), P["a_2"] * s2, P["l_2"] * s2 - (P["l_3"] - P["a_3"]) * sb',
        "tibia mass-centre offset measured from the foot instead of the knee",
    ),
    Mutation(
        "tc_total_mass_3_legs",
        "tripod_contact",
        _TC,
        'return P["M_B"] + 6 * (P["m_1"] + P["m_2"] + P["m_3"])',
        'return P["M_B"] + 3 * (P["m_1"] + P["m_2"] + P["m_3"])',
        "total mass counting only the standing tripod's legs",
    ),
    Mutation(
        "tc_momentum_one_group",
        "tripod_contact",
        _TC,
        '3 * m[i] * (group_kinematics("A")[kind][1 + i] + group_kinematics("B")[kind][1 + i])',
        '3 * m[i] * (group_kinematics("A")[kind][1 + i] + group_kinematics("A")[kind][1 + i])',
        "vertical momentum with group A's links counted twice, group B's never",
    ),
    Mutation(
        "tc_accel_cross_term",
        "tripod_contact",
        _TC,
        "+ 2 * sp.diff(ux, _H) * _XD * _HD",
        "+ sp.diff(ux, _H) * _XD * _HD",
        "chain-rule acceleration missing half its mixed term",
    ),
    Mutation(
        "tc_a3_default",
        "tripod_contact",
        _TC,
        'Param("a_3", 0.04, "m"',
        'Param("a_3", 0.06, "m"',
        "Table 1's tibia offset a_3 mistyped",
    ),
    Mutation(
        "tc_g_default",
        "tripod_contact",
        _TC,
        'Param("g", 9.81, "m/s^2", "gravity coefficient g"',
        'Param("g", 9.18, "m/s^2", "gravity coefficient g"',
        "Table 1's g mistyped",
    ),
    # --- quadruped (slow: ~100 s a derive; run last) -----------------------------------------
    Mutation(
        "qp_lower_com_d2",
        "quadruped",
        _QP,
        '"3", (0, 0, -P["d_3"]),',
        '"3", (0, 0, -P["d_2"]),',
        "lower-link mass centre at the upper link's offset d_2",
    ),
    Mutation(
        "qp_g_default",
        "quadruped",
        _QP,
        'Param("g", 9.81, "m/s^2", "gravitational acceleration", "standard value", "g")',
        'Param("g", 9.18, "m/s^2", "gravitational acceleration", "standard value", "g")',
        "wrong default for g",
    ),
    Mutation(
        "qp_knee_l23",
        "quadruped",
        _QP,
        '"y", k + 2, (0, 0, -P["l_12"]),',
        '"y", k + 2, (0, 0, -P["l_23"]),',
        "knee joint placed at the lower link's length l_23 (equal at the defaults)",
    ),
    Mutation(
        "qp_hoof_com_sign",
        "quadruped",
        _QP,
        '(P["d_4x"], 0, -P["d_4z"]),',
        '(P["d_4x"], 0, P["d_4z"]),',
        "hoof mass centre on the wrong side of the hoof joint",
    ),
    Mutation(
        "qp_box_inertia",
        "quadruped",
        _QP,
        "m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12",
        "m * (b * b + c * c) / 12, m * (a * a + b * b) / 12, m * (a * a + b * b) / 12",
        "box inertia about y from the wrong pair of edges",
    ),
)
