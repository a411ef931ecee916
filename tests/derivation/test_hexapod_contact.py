"""The hexapod's ground contact and leg wrenches against plain NumPy geometry and statics.

Every check runs at a parameter set in which every parameter differs from its default and no
two lengths (hip offsets, rest lengths) are equal, so that a swapped or mistyped symbol cannot
hide behind equal defaults. The formulas here are written out from the geometry, not taken
from the model:

* hip i at ``η_xyz + R α_i`` with ``R = Rz(γ) Ry(π) Rx(ρ)``, α_i = (±α | 0, ±β | ±γ, 0);
* leg direction ``e = (sin φ, 0, cos φ)`` in B; the foot on the ground plane z_G = 0 (z down):
  ``l = -z_hip / (R e)_z``;
* l̇ by central differences of that formula along (η̇, φ̇), η̇ = J(Θ) ν (step 1e-6: error
  ≈ 1e-12 · l''' plus round-off 1e-16/1e-6, compared at 1e-8 relative);
* a massless leg's force on the body: ``F·e = -F_S`` and ``τ + (l e × F)_y = 0`` give
  ``F = -F_S e - (τ / l) (cos φ, 0, -sin φ)``, acting at the foot ``α_i + l e``;
* the spring-damper push ``max(k (l₀ - l) - c l̇, 0)`` of a leg in stance with 0 < l < l₀.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import backend, rot_x, rot_y, rot_z

H = 1e-6
LEGS = range(6)

# every parameter changed; hip offsets and rest lengths all distinct
CHANGED = {
    "m": 6.3,
    "I_x": 0.041,
    "I_y": 0.19,
    "I_z": 0.23,
    "g": 9.7,
    **{f"k_{i}": 1730.0 + 150.0 * i for i in range(1, 7)},
    **{f"l0_{i}": 0.166 + 0.0055 * i for i in range(1, 7)},
    "d_alpha": 0.24,
    "d_beta": 0.07,
    "d_gamma": 0.125,
    "c_leg": 35.0,
}


@pytest.fixture(scope="module")
def hx():
    return backend("numpy")


def prm(hx, p, name):
    return p[hx.PARAM_NAMES.index(name)]


def hips(hx, p):
    a, b, c = (prm(hx, p, n) for n in ("d_alpha", "d_beta", "d_gamma"))
    return np.array([[a, b, 0], [a, -b, 0], [0, c, 0], [0, -c, 0], [-a, b, 0], [-a, -b, 0]])


def rotation(eta):
    return rot_z(eta[5]) @ rot_y(eta[4]) @ rot_x(eta[3])


def direction(phi):
    return np.array([np.sin(phi), 0.0, np.cos(phi)])


def plain_lengths(hx, p, eta, phi):
    """l_i = -z_hip / (R e_i)_z, every leg."""
    R = rotation(eta)
    out = []
    for i in LEGS:
        hip = eta[:3] + R @ hips(hx, p)[i]
        out.append(-hip[2] / (R @ direction(phi[i]))[2])
    return np.array(out)


def plain_rates(hx, p, eta, nu, phi, phi_dot):
    """l̇ by central differences along (η̇, φ̇)."""
    eta_dot = hx.kinematics(eta, nu)
    up = plain_lengths(hx, p, eta + H * eta_dot, phi + H * phi_dot)
    down = plain_lengths(hx, p, eta - H * eta_dot, phi - H * phi_dot)
    return (up - down) / (2 * H)


def plain_leg_wrench(hx, p, phi, length, tau, stance, spring):
    """Σ stance_i [F_i; (α_i + l_i e_i) × F_i] with the massless-leg force."""
    total = np.zeros(6)
    for i in LEGS:
        e = direction(phi[i])
        F = -spring[i] * e - tau[i] / length[i] * np.array([np.cos(phi[i]), 0, -np.sin(phi[i])])
        total += stance[i] * np.concatenate([F, np.cross(hips(hx, p)[i] + length[i] * e, F)])
    return total


def states(hx, p, n=4, seed=17):
    """Poses ~0.14 m above the ground, small roll and pitch, legs within ±0.35 rad of down,
    every leg touching and compressed (checked)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        eta = np.concatenate(
            [rng.uniform(-1, 1, 2), [-0.14], rng.uniform(-0.08, 0.08, 2), rng.uniform(-3, 3, 1)]
        )
        nu = rng.uniform(-0.3, 0.3, 6)
        phi, phi_dot = rng.uniform(-0.35, 0.35, 6), rng.uniform(-3, 3, 6)
        tau = rng.uniform(-2, 2, 6)
        length = plain_lengths(hx, p, eta, phi)
        rest = np.array([prm(hx, p, f"l0_{i + 1}") for i in LEGS])
        if np.all((length > 0.05) & (length < rest - 0.01)):
            out.append((eta, nu, phi, phi_dot, tau))
    return out


def test_changed_parameters_change_every_value(hx):
    p = hx.params(**CHANGED)
    assert np.all(p != hx.default_params())
    lengths = [v for k, v in CHANGED.items() if k.startswith(("l0_", "d_"))]
    assert len(set(lengths)) == len(lengths)


@pytest.mark.parametrize("params", ["default", "changed"])
@pytest.mark.parametrize("name", ["numpy", "c", "casadi"])
def test_leg_lengths_are_plain_geometry(hx, name, params):
    """leg_lengths = -z_hip / (R e)_z from plain rotations (rel 1e-12)."""
    mod = backend(name)
    p = hx.params(**(CHANGED if params == "changed" else {}))
    for eta, _, phi, _, _ in states(hx, p, n=3):
        got = np.asarray(mod.leg_lengths(eta, phi, p), float).reshape(6)
        np.testing.assert_allclose(got, plain_lengths(hx, p, eta, phi), rtol=1e-12)


@pytest.mark.parametrize("params", ["default", "changed"])
def test_leg_wrench_is_massless_leg_statics(hx, params):
    """leg_wrench = Σ [F; (α + l e) × F] with F from the leg's force and moment balance, and
    leg_forces its rows (rel 1e-12, abs 1e-12 N)."""
    p = hx.params(**(CHANGED if params == "changed" else {}))
    rng = np.random.default_rng(3)
    k = np.array([prm(hx, p, f"k_{i + 1}") for i in LEGS])
    rest = np.array([prm(hx, p, f"l0_{i + 1}") for i in LEGS])
    for _ in range(3):
        phi, length = rng.uniform(-1, 1, 6), rng.uniform(0.08, 0.2, 6)
        tau, stance = rng.uniform(-3, 3, 6), rng.integers(0, 2, 6).astype(float)
        spring = -k * (length - rest)
        want = plain_leg_wrench(hx, p, phi, length, tau, stance, spring)
        np.testing.assert_allclose(
            hx.leg_wrench(phi, length, tau, stance, p), want, rtol=1e-12, atol=1e-12
        )
        forces = plain_leg_wrench(hx, p, phi, length, tau, np.eye(6)[0], spring)[:3]
        np.testing.assert_allclose(hx.leg_forces(phi, length, tau, p)[0], forces, rtol=1e-12)


@pytest.mark.parametrize("name", ["numpy", "c"])
@pytest.mark.parametrize("params", ["default", "changed"])
def test_rhs_is_body_dynamics_of_the_spring_damper_legs(hx, name, params):
    """rhs(x, u) = [J(Θ)ν; body_dynamics(η, ν, τ_A)] with τ_A the legs' wrench at the plain
    contact lengths, pushing with max(k (l₀ - l) - c l̇, 0), l̇ by differences along (η̇, φ̇)
    (rel 1e-8: the differences' accuracy)."""
    mod = backend(name)
    p = hx.params(**(CHANGED if params == "changed" else {}))
    k = np.array([prm(hx, p, f"k_{i + 1}") for i in LEGS])
    rest = np.array([prm(hx, p, f"l0_{i + 1}") for i in LEGS])
    c = prm(hx, p, "c_leg")
    stance = np.array([1.0, 0, 1, 1, 0, 1])
    for eta, nu, phi, phi_dot, tau in states(hx, p):
        length = plain_lengths(hx, p, eta, phi)
        rate = plain_rates(hx, p, eta, nu, phi, phi_dot)
        push = np.maximum(k * (rest - length) - c * rate, 0.0)
        assert np.all(push[stance > 0] > 1.0)  # away from the kink of max(·, 0)
        wrench = plain_leg_wrench(hx, p, phi, length, tau, stance, push)
        want = np.concatenate([hx.kinematics(eta, nu), hx.body_dynamics(eta, nu, wrench, p)])
        u = np.concatenate([phi, phi_dot, tau, stance])
        got = np.asarray(mod.rhs(np.concatenate([eta, nu]), u, p), float)
        np.testing.assert_allclose(got, want, rtol=1e-8, atol=1e-8)


def test_rhs_leg_out_of_contact_does_nothing(hx):
    """A stance leg whose foot would be below the rest length's reach (l ≥ l₀: not touching)
    or that points up adds nothing (exact)."""
    p = hx.params(**CHANGED)
    eta = np.array([0.1, 0.2, -0.5, 0.02, -0.03, 0.4])  # 0.5 m up: no leg reaches
    nu = np.array([0.1, -0.1, 0.2, 0.3, -0.2, 0.1])
    phi = np.array([0.1, -0.2, 2.0, 0.3, -2.5, 0.0])
    u = np.concatenate([phi, np.ones(6), np.ones(6), np.ones(6)])
    want = np.concatenate([hx.kinematics(eta, nu), hx.body_dynamics(eta, nu, np.zeros(6), p)])
    np.testing.assert_array_equal(hx.rhs(np.concatenate([eta, nu]), u, p), want)


@pytest.mark.parametrize("params", ["default", "changed"])
def test_body_dynamics_is_newton_euler(hx, params):
    """m(v̇ + ω×v) = F + Rᵀ m g e_z and I₀ω̇ + ω×I₀ω = τ (NED, rel 1e-12), I₀ = diag(I)."""
    p = hx.params(**(CHANGED if params == "changed" else {}))
    m, g = prm(hx, p, "m"), prm(hx, p, "g")
    I0 = np.diag([prm(hx, p, n) for n in ("I_x", "I_y", "I_z")])
    rng = np.random.default_rng(5)
    for _ in range(3):
        eta, nu, tau = rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6), rng.uniform(-5, 5, 6)
        nd = hx.body_dynamics(eta, nu, tau, p)
        v, w = nu[:3], nu[3:]
        grav = rotation(eta).T @ np.array([0, 0, m * g])
        np.testing.assert_allclose(m * (nd[:3] + np.cross(w, v)), tau[:3] + grav, atol=1e-11)
        np.testing.assert_allclose(I0 @ nd[3:] + np.cross(w, I0 @ w), tau[3:], atol=1e-11)
    M = hx.mass_matrix(p)
    np.testing.assert_allclose(M, np.diag([m, m, m, *np.diag(I0)]), rtol=1e-15)
