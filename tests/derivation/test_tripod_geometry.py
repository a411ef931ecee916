"""The tripod-contact model's leg geometry and reactions against plain trigonometry and a
finite-difference momentum balance, at Table 1's parameters and at a set changing every one.

Written out here, from the leg of the paper (coxa yaw φ1, femur elevation φ2, knee angle φ3,
tibia depression φ3 - φ2; heights above the femur joint):

* foot target ``X = -(stride/4) q``, ``h = h_0 - H (1 - w)/2``, and the IK angles put the foot
  there: ``tan φ1 = X / D_0``, ``l_1 + l_2 cos φ2 + l_3 cos(φ3 - φ2) = √(X² + D_0²)``,
  ``l_2 sin φ2 - l_3 sin(φ3 - φ2) = -h``;
* body ``y_C = max(h_A, h_B)``; coxa centre at ``y_C``, femur centre at ``y_C + a_2 sin φ2``,
  tibia centre at ``y_C + l_2 sin φ2 - a_3 sin(φ3 - φ2)``;
* vertical momentum ``P = M_B ẏ_C + 3 Σ_groups (m_1 ẏ_1 + m_2 ẏ_2 + m_3 ẏ_3)`` and
  ``R_total = (M_B + 6 (m_1 + m_2 + m_3)) g + dP/dt``, both rates by central differences along
  the CPG's flow ż = f(z) (nested: P(z) itself by differences along f(z)).
"""

from __future__ import annotations

import importlib

import numpy as np
import pytest

from generated.numpy import tripod_contact as tc

CHANGED = {
    "M_B": 2.3,
    "m_1": 0.11,
    "m_2": 0.062,
    "m_3": 0.17,
    "l_1": 0.031,
    "l_2": 0.075,
    "l_3": 0.125,
    "a_1": 0.016,
    "a_2": 0.033,
    "a_3": 0.052,
    "g": 9.79,
    "T": 1.7,
    "stride": 0.054,
    "H": 0.027,
    "D_0": 0.101,
    "h_0": 0.107,
}
OSC = ("hopf", "van_der_pol", "rayleigh")
H1, H2 = 1e-5, 2e-5  # inner and outer steps, s (T = 0.4-2 s)


def params(which: str, osc: str = "hopf", **extra: float):
    chosen = {**(CHANGED if which == "changed" else {}), **extra}
    return tc.params(cpg=("hopf", "van_der_pol", "rayleigh", "stick_slip").index(osc), **chosen)


def d(p):
    return dict(zip(tc.PARAM_NAMES, p, strict=True))


def plain_heights(z, p):
    """[y_C, y_1A, y_2A, y_3A, y_1B, y_2B, y_3B] from the IK angles by plain trigonometry."""
    q = d(p)
    phi, _ = tc.leg_angles(z, p)
    phi2, phi3 = phi[..., 1], phi[..., 2]
    depth = q["l_3"] * np.sin(phi3 - phi2) - q["l_2"] * np.sin(phi2)  # h of each group
    y_c = np.max(depth, axis=-1)
    femur = q["a_2"] * np.sin(phi2)
    tibia = q["l_2"] * np.sin(phi2) - q["a_3"] * np.sin(phi3 - phi2)
    cols = [y_c]
    for g in range(2):
        cols += [y_c, y_c + femur[..., g], y_c + tibia[..., g]]
    return np.stack(cols, axis=-1)


def flow(z, p, osc):
    rhs = getattr(tc, f"cpg_{osc}_rhs")
    return np.concatenate([rhs(z[:2], p), rhs(z[2:], p)])


def plain_momentum(z, p, osc):
    q = d(p)
    f = flow(z, p, osc)
    rate = (plain_heights(z + H1 * f, p) - plain_heights(z - H1 * f, p)) / (2 * H1)
    links = np.array([q["m_1"], q["m_2"], q["m_3"]])
    return (
        q["M_B"] * rate[0]
        + 3 * links @ (rate[1:4] - rate[0] + rate[4:7] - rate[0])
        + 6 * (links.sum() * rate[0])
    )


def states(p, n=6, seed=4, margin=2e-3):
    """CPG states with the two groups' heights at least ``margin`` m apart (no transfer)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        z = rng.uniform(-0.95, 0.95, 4)
        h, _, _ = tc.support_heights(z, p)
        if abs(h[0] - h[1]) > margin:
            out.append(z)
    return out


@pytest.mark.parametrize("which", ["default", "changed"])
def test_ik_places_the_foot_at_the_target(which):
    """The mapping's (X, h) and the IK angles' forward kinematics agree (1e-14 m, 1e-14 rad)."""
    p = params(which)
    q = d(p)
    for z in states(p, n=4):
        phi, foot = tc.leg_angles(z, p)
        X = -q["stride"] / 4 * z[[0, 2]]
        h = q["h_0"] - q["H"] * (1 - z[[1, 3]]) / 2
        np.testing.assert_allclose(foot, np.stack([X, h], axis=-1), rtol=0, atol=1e-14)
        np.testing.assert_allclose(phi[:, 0], np.arctan2(X, q["D_0"]), atol=1e-14)
        reach = q["l_1"] + q["l_2"] * np.cos(phi[:, 1]) + q["l_3"] * np.cos(phi[:, 2] - phi[:, 1])
        np.testing.assert_allclose(reach, np.hypot(X, q["D_0"]), rtol=0, atol=1e-14)
        height = q["l_2"] * np.sin(phi[:, 1]) - q["l_3"] * np.sin(phi[:, 2] - phi[:, 1])
        np.testing.assert_allclose(height, -h, rtol=0, atol=1e-14)


@pytest.mark.parametrize("name", ["numpy", "c", "casadi"])
@pytest.mark.parametrize("which", ["default", "changed"])
def test_mass_centre_heights_are_plain_trigonometry(which, name):
    mod = importlib.import_module(f"generated.{name}.tripod_contact")
    p = params(which)
    for z in states(p, n=4):
        y = np.asarray(mod.mass_centre_kinematics(z, p)[0], float).reshape(7)
        np.testing.assert_allclose(y, plain_heights(z, p), rtol=0, atol=1e-14)
        h = np.asarray(mod.support_heights(z, p)[0], float).reshape(2)
        assert y[0] == h.max()


@pytest.mark.parametrize("osc", OSC)
@pytest.mark.parametrize("which", ["default", "changed"])
def test_mass_centre_rates_along_the_flow(which, osc):
    """ẏ = central difference of y along ż = f(z) (1e-9 m/s; the step's error ≈ 1e-11)."""
    p = params(which, osc)
    for z in states(p, n=3):
        f = flow(z, p, osc)
        fd = (plain_heights(z + H1 * f, p) - plain_heights(z - H1 * f, p)) / (2 * H1)
        np.testing.assert_allclose(tc.mass_centre_kinematics(z, p)[1], fd, rtol=0, atol=1e-9)


@pytest.mark.parametrize("osc", OSC)
@pytest.mark.parametrize("which", ["default", "changed"])
def test_reactions_are_the_momentum_balance_at_a_moving_state(which, osc):
    """R_total = M_tot g + dP/dt, dP/dt by nested central differences along the flow
    (rel 1e-6 of M_tot g: the nested differences' round-off ≈ 1e-16 / (H1 H2) · 0.1 m);
    the standing group's central leg carries half, each lateral leg a quarter. T = 0.4 s, so
    that the dynamic part is large."""
    p = params(which, osc, T=0.4)
    q = d(p)
    m_tot = q["M_B"] + 6 * (q["m_1"] + q["m_2"] + q["m_3"])
    for z in states(p, n=3):
        f = flow(z, p, osc)
        dP = (plain_momentum(z + H2 * f, p, osc) - plain_momentum(z - H2 * f, p, osc)) / (2 * H2)
        R, R_total, _ = tc.reaction_forces(z, p)
        assert R_total[0] == pytest.approx(m_tot * q["g"] + dP, abs=1e-6 * m_tot * q["g"])
        assert abs(dP) > 1e-3 * m_tot * q["g"]  # the state really moves
        a = tc.support_heights(z, p)[2][0] == 1
        share = np.array([0.5, 0.25, 0, 0]) if a else np.array([0, 0, 0.5, 0.25])
        np.testing.assert_allclose(R, share * R_total[0], rtol=1e-14, atol=0)
