"""Every default parameter against the source it documents, recomputed here, not copied.

A default can be wrong while every other test passes (they run at whatever the defaults are):
these tests read the generated modules' ``default_params()`` and compare each value with its
documented origin: the papers' tables (values typed here from the papers), the standard
gravity, and the inertias of the uniform solids that the parameter's ``source`` names,
recomputed from the mass and the dimensions parsed out of that text. Tolerance: 1e-12
relative (the defaults are decimal literals or products of them).
"""

from __future__ import annotations

import importlib
import re

import numpy as np
import pytest

from derive.models import load

MODELS = ("hexapod", "tripod_contact", "quadruped")
BACKENDS = ("numpy", "c", "casadi")
STANDARD_G = 9.81  # m/s^2, the value each model documents as "standard value" or Table 1's


def defaults(model: str, backend: str = "numpy") -> dict[str, float]:
    mod = importlib.import_module(f"generated.{backend}.{model}")
    return dict(zip(mod.PARAM_NAMES, np.asarray(mod.default_params(), float), strict=True))


def sources(model: str) -> dict[str, str]:
    return {prm.name: prm.source for prm in load(model).PARAMS}


def box(m: float, a: float, b: float, c: float) -> tuple[float, float, float]:
    """Principal central inertias of a uniform a × b × c box (edges along x, y, z)."""
    return m * (b**2 + c**2) / 12, m * (a**2 + c**2) / 12, m * (a**2 + b**2) / 12


def cylinder_x(m: float, r: float, length: float) -> tuple[float, float, float]:
    """Principal central inertias of a uniform solid cylinder, axis along x."""
    return m * r**2 / 2, m * (3 * r**2 + length**2) / 12, m * (3 * r**2 + length**2) / 12


_NUM = r"(\d+(?:\.\d+)?)"
_BOX_TEXT = re.compile(rf"uniform {_NUM} x {_NUM} x {_NUM} m \w+(?: of|,) {_NUM} kg")
_CYL_TEXT = re.compile(rf"uniform cylinder r {_NUM} m, {_NUM} m along x, {_NUM} kg")


def solid_inertia(text: str) -> tuple[float, tuple[float, float, float]]:
    """(mass, principal inertias) of the uniform solid that ``text`` describes."""
    if found := _BOX_TEXT.search(text):
        a, b, c, m = map(float, found.groups())
        return m, box(m, a, b, c)
    if found := _CYL_TEXT.search(text):
        r, length, m = map(float, found.groups())
        return m, cylinder_x(m, r, length)
    raise AssertionError(f"no uniform solid described in {text!r}")


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("model", MODELS)
def test_g_is_the_documented_value(model, backend):
    assert defaults(model, backend)["g"] == pytest.approx(STANDARD_G, rel=1e-12)


@pytest.mark.parametrize("model", MODELS)
def test_backends_share_the_defaults(model):
    """The C and CasADi modules carry the same default vector as the NumPy one (exact)."""
    ref = defaults(model)
    for backend in ("c", "casadi"):
        assert defaults(model, backend) == ref


@pytest.mark.parametrize(
    ("model", "tag_of"),
    [
        ("hexapod", {"": ("I_x", "I_y", "I_z")}),
        (
            "quadruped",
            {t: (f"I_{t}x", f"I_{t}y", f"I_{t}z") for t in ("1", "2", "3", "4", "p")},
        ),
    ],
)
def test_inertias_are_those_of_the_stated_solids(model, tag_of):
    """Each principal inertia equals that of the uniform solid its source describes, recomputed
    from the mass and the dimensions in that text (and the mass parameter is that mass)."""
    p, src = defaults(model), sources(model)
    for tag, names in tag_of.items():
        mass, inertia = solid_inertia(src[names[0]])
        assert p[f"m_{tag}" if tag else "m"] == pytest.approx(mass, rel=1e-12)
        for name, expected in zip(names, inertia, strict=True):
            assert src[name] == src[names[0]]
            assert p[name] == pytest.approx(expected, rel=1e-12), name


def test_hexapod_documented_values():
    """RHex (Saranli, Buehler, Koditschek 2001, Table I): 7 kg; the lateral offsets γ = 2β
    (the balance the source states); the rest lengths and stiffnesses equal on all legs."""
    p = defaults("hexapod")
    assert p["m"] == 7.0
    assert p["d_gamma"] == pytest.approx(2 * p["d_beta"], rel=1e-12)
    assert p["d_alpha"] < 0.53 / 2  # the hips lie within the 0.53 m body
    assert len({p[f"l0_{i}"] for i in range(1, 7)}) == 1
    assert len({p[f"k_{i}"] for i in range(1, 7)}) == 1


# Grzelczyk, Stańczyk, Awrejcewicz, "Estimation of the Contact Forces Between the Hexapod Legs
# and the Ground During Walking in the Tripod Gait": Table 1, and the gait of its section 3.
TABLE_1 = {
    "M_B": 2.00,
    "m_1": 0.12,
    "m_2": 0.05,
    "m_3": 0.15,
    "l_1": 0.027,
    "l_2": 0.07,
    "l_3": 0.12,
    "a_1": 0.0135,
    "a_2": 0.035,
    "a_3": 0.04,
    "g": 9.81,
}
GAIT = {"stride": 0.060, "H": 0.030, "T": 2.0}  # 60 mm stride, 30 mm height, 2 s period


@pytest.mark.parametrize("backend", BACKENDS)
def test_tripod_defaults_are_table_1(backend):
    p = defaults("tripod_contact", backend)
    for name, value in {**TABLE_1, **GAIT}.items():
        assert p[name] == pytest.approx(value, rel=1e-12), name
    # the section's speed: 30 mm/s at T = 2 s
    assert p["stride"] / p["T"] == pytest.approx(0.030, rel=1e-12)


def test_tripod_hopf_normalisation_is_the_unit_circle():
    """The Hopf limit cycle is r = 1 with ω = 1 (closed form): extremes ±1, period 2π."""
    p = defaults("tripod_contact")
    for k in ("x", "w"):
        assert (p[f"hopf_{k}_lo"], p[f"hopf_{k}_hi"]) == (-1.0, 1.0)
    assert p["hopf_P0"] == pytest.approx(2 * np.pi, rel=1e-15)


def test_quadruped_documented_relations():
    """d_2, d_3 at mid-length of the 0.25 m bars whose length l_12, l_23 is; s_hoof = 2 a_hip;
    G_s 0.45 m above the support hoof (b_s = -0.45 in the z-down leg frame)."""
    p, src = defaults("quadruped"), sources("quadruped")
    for d, length, tag in (("d_2", "l_12", "2"), ("d_3", "l_23", "3")):
        bar = float(re.search(r"(\d+(?:\.\d+)?) m bar", src[f"I_{tag}x"]).group(1))
        assert p[length] == pytest.approx(bar, rel=1e-12)
        assert p[d] == pytest.approx(bar / 2, rel=1e-12)
    assert p["s_hoof"] == pytest.approx(2 * p["a_hip"], rel=1e-12)
    assert p["b_s"] == pytest.approx(-0.45, rel=1e-12)
