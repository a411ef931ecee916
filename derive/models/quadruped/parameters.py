"""The parameters of the quadruped: masses, inertias and lengths of uniform solids.

The paper (Bennani & Giri 1996) gives no numbers: every default is an assumption, documented
with the solid it describes in its ``source``.
"""

from __future__ import annotations

import sympy as sp

from derive.codegen.spec import Param

NAME = "quadruped"
CITE = "Bennani & Giri 1996"
REFERENCE = (
    'M. Bennani, F. Giri, "Dynamic Modelling of a Four-legged Robot", journal article '
    "(received 1995, final form 1996)"
)
HEXAPOD_CITE = "RespondBot hexapod report"  # "Kinematic and Dynamic Modelling of a Hexapod Robot"


def _box(m: float, a: float, b: float, c: float) -> tuple[float, float, float]:
    """Principal inertias of a uniform a × b × c (x, y, z) box of mass m."""
    return (m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12)


def _cylinder_x(m: float, r: float, length: float) -> tuple[float, float, float]:
    """Principal inertias of a uniform solid cylinder of radius r along x."""
    side = m * (3 * r * r + length * length) / 12
    return (m * r * r / 2, side, side)


# The paper gives no numbers; these describe a small (≈13 kg) quadruped of uniform solids.
_ASSUMED = f"assumed ({CITE} give no numbers): small quadruped of uniform solids"
_HIP = (0.5, _cylinder_x(0.5, 0.04, 0.08), "uniform cylinder r 0.04 m, 0.08 m along x, 0.5 kg")
_UPPER = (1.0, _box(1.0, 0.04, 0.04, 0.25), "uniform 0.04 x 0.04 x 0.25 m bar, 1.0 kg")
_LOWER = (0.5, _box(0.5, 0.03, 0.03, 0.25), "uniform 0.03 x 0.03 x 0.25 m bar, 0.5 kg")
_HOOF = (0.1, _box(0.1, 0.08, 0.05, 0.02), "uniform 0.08 x 0.05 x 0.02 m block, 0.1 kg")
_S_SOURCE = "assumed: the robot less two support legs, G_s 0.45 m above the support hoof"
_PLATFORM = (8.0, _box(8.0, 0.60, 0.30, 0.10), "uniform 0.60 x 0.30 x 0.10 m box, 8.0 kg")


def _body_params(tag: str, label: str, solid) -> tuple[Param, ...]:
    m, inertia, what = solid
    out = [Param(f"m_{tag}", m, "kg", f"mass m_{tag} of {label}", f"{_ASSUMED}; {what}", "")]
    for axis, value in zip("xyz", inertia, strict=True):
        out.append(
            Param(
                f"I_{tag}{axis}",
                value,
                "kg m^2",
                f"principal inertia of {label} about its {axis} axis at G_{tag}",
                what,
                f"I_{{{tag}{axis}}}",
            )
        )
    return tuple(out)


PARAMS = (
    *_body_params("1", "the hip piece S_1 (G_1 on the hip axes)", _HIP),
    *_body_params("2", "the upper link S_2", _UPPER),
    Param("d_2", 0.125, "m", "d_2 = |O_1 G_2| (eq 29)", "mid-length of the 0.25 m bar", "d_2"),
    Param("l_12", 0.25, "m", "l_12 = |O_1 O_2|, hip to knee (eq 29)", _ASSUMED, "l_{12}"),
    *_body_params("3", "the lower link S_3", _LOWER),
    Param("d_3", 0.125, "m", "d_3 = |O_2 G_3| (eq 29)", "mid-length of the 0.25 m bar", "d_3"),
    Param("l_23", 0.25, "m", "l_23 = |O_2 O_3|, knee to hoof joint", _ASSUMED, "l_{23}"),
    *_body_params("4", "the hoof S_4", _HOOF),
    Param("d_4x", 0.01, "m", "x of G_4 - O_3 in hoof axes (eq 32)", _ASSUMED, "d_{4x}"),
    Param("d_4z", 0.01, "m", "z of G_4 - O_3 in hoof axes (eq 32)", _ASSUMED, "d_{4z}"),
    *_body_params("p", "the platform", _PLATFORM),
    Param("a_hip", 0.25, "m", "x of the hips from the platform origin", _ASSUMED, "a"),
    Param("b_hip", 0.15, "m", "|y| of the hips from the platform origin", _ASSUMED, "b"),
    Param("m_s", 15.0, "kg", "mass of the balanced system S (eq 33)", _S_SOURCE, "m_s"),
    Param(
        "I_sx",
        0.3,
        "kg m^2",
        "inertia of S about the x axis through G_s (eq 33)",
        _S_SOURCE,
        "I_{sx}",
    ),
    Param("a_s", 0.0, "m", "a of eq 34: y of G_s - O_{i+2} at θ = 0", _S_SOURCE, "a"),
    Param("b_s", -0.45, "m", "b of eq 34: z of G_s - O_{i+2} at θ = 0 (z down)", _S_SOURCE, "b"),
    Param(
        "s_hoof",
        0.5,
        "m",
        "x of the front minus the hind support hoof in propelling (§4.4.4); the hips are "
        "2 a_hip apart",
        "assumed: 2 a_hip, both support legs vertical at θ = 0 (a lateral pair mid-stroke); "
        "a run-time input: the walk sets it per step from its hoof positions",
        "s_{hoof}",
    ),
    Param(
        "f",
        0.01,
        "N m s/rad",
        "viscous friction coefficient f of every joint (eq 23, 37)",
        "assumed; 0 switches friction off",
        "f",
    ),
    Param("g", 9.81, "m/s^2", "gravitational acceleration", "standard value", "g"),
)
P = {prm.name: prm.symbol for prm in PARAMS}
P_SYMBOLS = tuple(prm.symbol for prm in PARAMS)


def inertia_of(tag: str) -> sp.Matrix:
    """The principal inertia matrix diag(I_<tag>x, I_<tag>y, I_<tag>z) of body ``tag``."""
    return sp.diag(P[f"I_{tag}x"], P[f"I_{tag}y"], P[f"I_{tag}z"])
