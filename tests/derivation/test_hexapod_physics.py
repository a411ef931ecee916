"""Physics of the generated hexapod: invariants, free fall, standing equilibrium, reductions."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp


def _index(m, name):
    return m.PARAM_NAMES.index(name)


def test_torque_free_body_keeps_energy_and_angular_momentum(hx_c, hx_np):
    """Gravity off, no leg in stance: over 10 s (solve_ivp DOP853, rtol 1e-11) the kinetic
    energy ½νᵀMν and the world-frame angular momentum R I₀ ω stay constant to 1e-8 relative."""
    p = hx_c.params(g=0.0)
    u = np.zeros(24)
    x0 = np.concatenate([[0, 0, -1.0, 0.2, -0.3, 0.5], [0.3, -0.2, 0.1, 0.4, -0.5, 2.0]])
    sol = solve_ivp(
        lambda t, x: hx_c.rhs(x, u, p),
        (0, 10),
        x0,
        method="DOP853",
        rtol=1e-11,
        atol=1e-12,
        dense_output=False,
        t_eval=np.linspace(0, 10, 201),
    )
    assert sol.success
    M = hx_np.mass_matrix(p)
    I0 = M[3:, 3:]
    nus = sol.y[6:].T
    energy = 0.5 * np.einsum("ti,ij,tj->t", nus, M, nus)
    R = hx_np.rotation_matrix(sol.y[:6].T)
    h_world = np.einsum("tij,jk,tk->ti", R, I0, nus[:, 3:])
    assert np.abs(energy / energy[0] - 1).max() < 1e-8
    assert np.abs(h_world - h_world[0]).max() < 1e-8 * np.linalg.norm(h_world[0])
    # the linear momentum in the world frame too
    v_world = np.einsum("tij,tj->ti", R, nus[:, :3])
    assert np.abs(v_world - v_world[0]).max() < 1e-8


def test_free_fall(hx_c):
    """Gravity alone (no stance legs): z(t) = z0 + g t²/2 in the NED world, nothing else moves."""
    p = hx_c.default_params()
    g = p[_index(hx_c, "g")]
    x0 = np.concatenate([[1.0, 2.0, -5.0, 0.1, 0.2, 0.3], np.zeros(6)])
    sol = solve_ivp(
        lambda t, x: hx_c.rhs(x, np.zeros(24), p),
        (0, 1),
        x0,
        rtol=1e-12,
        atol=1e-12,
        method="DOP853",
    )
    z = sol.y[2, -1]
    assert z == pytest.approx(-5.0 + 0.5 * g, abs=1e-9)
    np.testing.assert_allclose(sol.y[[0, 1, 3, 4, 5], -1], x0[[0, 1, 3, 4, 5]], atol=1e-9)


@pytest.mark.parametrize(
    ("overrides", "shares"),
    [
        ({}, (1 / 3, 1 / 3, 1 / 3)),  # defaults: γ = 2β, equal loads
        ({"d_gamma": 0.08, "k_4": 4000.0}, (1 / 4, 1 / 2, 1 / 4)),  # γ = β: middle leg mg/2
    ],
)
def test_standing_tripod_is_an_equilibrium(hx_np, hx_c, overrides, shares):
    """Tripod {1,4,5} stands level, legs vertical, no torque, when its springs carry the weight
    in the static shares of eq 9: middle leg mgβ/(β+γ), outer legs mgγ/(2(β+γ)) each.
    With stiffnesses in proportion to the shares every leg compresses by the same δ and ẋ = 0
    at z = -(l₀ - δ) (atol 1e-12)."""
    p = hx_np.params(**overrides)
    m, g, l0 = p[_index(hx_np, "m")], p[_index(hx_np, "g")], p[_index(hx_np, "l0_1")]
    k1 = p[_index(hx_np, "k_1")]
    delta = shares[0] * m * g / k1
    x = np.concatenate([[0.3, -0.1, -(l0 - delta), 0, 0, 0.7], np.zeros(6)])
    stance = np.array([1, 0, 0, 1, 1, 0.0])
    u = np.concatenate([np.zeros(18), stance])
    for m_ in (hx_np, hx_c):
        np.testing.assert_allclose(m_.rhs(x, u, p), 0, atol=1e-12)
    # the same through leg_wrench: each leg's spring force is its static share
    lengths = np.full(6, l0)
    for leg, share in zip((0, 3, 4), shares, strict=True):
        lengths[leg] = l0 - share * m * g / p[_index(hx_np, f"k_{leg + 1}")]
    tau_a = hx_np.leg_wrench(np.zeros(6), lengths, np.zeros(6), stance, p)
    np.testing.assert_allclose(tau_a + hx_np.gravity_wrench(x[:6], p), 0, atol=1e-12)
    # and a small push away from it restores: z too low gives an upward (−z) acceleration
    x_low = x.copy()
    x_low[2] += 0.005
    assert hx_np.rhs(x_low, u, p)[8] < -1.0


def test_mass_matrix_spd_and_coriolis_skew(hx_np, rng):
    p = hx_np.default_params()
    M = hx_np.mass_matrix(p)
    np.testing.assert_allclose(M, M.T, atol=0)
    assert np.linalg.eigvalsh(M).min() > 0
    for _ in range(5):
        nu = rng.uniform(-2, 2, 6)
        C = hx_np.coriolis_matrix(nu, p)
        np.testing.assert_allclose(C, -C.T, atol=1e-15)
        assert abs(nu @ C @ nu) < 1e-12  # C does no work


def test_body_dynamics_is_newton_euler(hx_np, rng):
    """m(v̇ + ω×v) = F + gravity and I₀ω̇ + ω×I₀ω = τ, checked on the generated ν̇ (eq 14 with
    I_z in row d)."""
    p = hx_np.default_params()
    m = p[_index(hx_np, "m")]
    I0 = np.diag(p[[_index(hx_np, n) for n in ("I_x", "I_y", "I_z")]])
    for _ in range(5):
        eta, nu, tau = rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6), rng.uniform(-5, 5, 6)
        nd = hx_np.body_dynamics(eta, nu, tau, p)
        v, w = nu[:3], nu[3:]
        grav = hx_np.rotation_matrix(eta).T @ np.array([0, 0, m * p[_index(hx_np, "g")]])
        np.testing.assert_allclose(m * (nd[:3] + np.cross(w, v)), tau[:3] + grav, atol=1e-12)
        np.testing.assert_allclose(I0 @ nd[3:] + np.cross(w, I0 @ w), tau[3:], atol=1e-12)


def test_planar_reduction_is_what_the_assumptions_give(hx_np, rng):
    """Under §2.3's assumptions (ρ = π = p = q = 0, F_y = 0) plus the unstated ones (w = 0,
    F_z = -mg, τ_x = τ_y = 0), the 6-DOF model reduces to planar_dynamics (eq 15-16): the
    surviving rows agree and the others vanish."""
    p = hx_np.default_params()
    m, g = p[_index(hx_np, "m")], p[_index(hx_np, "g")]
    for _ in range(5):
        x, y, psi, u, v, r = rng.uniform(-1, 1, 6)
        F_x, tau_z = rng.uniform(-5, 5, 2)
        eta = np.array([x, y, -0.2, 0, 0, psi])
        nu = np.array([u, v, 0, 0, 0, r])
        tau_a = np.array([F_x, 0, -m * g, 0, 0, tau_z])
        nd = hx_np.body_dynamics(eta, nu, tau_a, p)
        ed = hx_np.kinematics(eta, nu)
        planar = hx_np.planar_dynamics(np.array([x, y, psi, u, v, r]), [F_x, tau_z], p)
        np.testing.assert_allclose(planar, [ed[0], ed[1], ed[5], nd[0], nd[1], nd[5]], atol=1e-13)
        np.testing.assert_allclose(nd[[2, 3, 4]], 0, atol=1e-13)
        np.testing.assert_allclose(ed[[2, 3, 4]], 0, atol=1e-13)


def test_unicycle_is_planar_with_no_side_slip(hx_np, rng):
    """Eq 17 = eq 15-16 with v ≡ 0, except that keeping v ≡ 0 takes the lateral force
    F_y = m u r that `unicycle` reports (eq 17)."""
    p = hx_np.default_params()
    m = p[_index(hx_np, "m")]
    for _ in range(5):
        x, y, psi, u, r = rng.uniform(-1, 1, 5)
        f = rng.uniform(-5, 5, 2)
        x_dot, f_y = hx_np.unicycle(np.array([x, y, psi, u, r]), f, p)
        planar = hx_np.planar_dynamics(np.array([x, y, psi, u, 0.0, r]), f, p)
        np.testing.assert_allclose(x_dot, planar[[0, 1, 2, 3, 5]], atol=1e-14)
        assert planar[4] == pytest.approx(-u * r)  # without F_y, v would not stay 0
        assert f_y[0] == pytest.approx(m * u * r)


def test_tripod_stance_alternates(hx_np, hx_c):
    phases = np.array([[0.0], [0.25], [0.49], [0.5], [0.75], [1.25], [-0.25]])
    A = [1, 0, 0, 1, 1, 0]
    B = [0, 1, 1, 0, 0, 1]
    want = np.array([A, A, A, B, B, A, B], dtype=float)
    for m in (hx_np, hx_c):
        np.testing.assert_array_equal(m.tripod_stance(phases), want)


def test_hip_reaction_only_changes_pitch_moment(hx_np, rng):
    """legdyn's eq 7 keeps the hip-motor reaction: the moment differs from α_i × F_i by exactly
    -Σ leg_i τ_φi about y_B (eq 7)."""
    p = hx_np.default_params()
    a, b, c = (p[_index(hx_np, n)] for n in ("d_alpha", "d_beta", "d_gamma"))
    alphas = np.array([[a, b, 0], [a, -b, 0], [0, c, 0], [0, -c, 0], [-a, b, 0], [-a, -b, 0]])
    phi, lengths = rng.uniform(-0.5, 0.5, 6), rng.uniform(0.1, 0.16, 6)
    tau = rng.uniform(-2, 2, 6)
    stance = np.array([1, 0, 1, 1, 0, 1.0])
    F = hx_np.leg_forces(phi, lengths, tau, p)
    hip_only = (stance[:, None] * np.cross(alphas, F)).sum(axis=0)
    tau_a = hx_np.leg_wrench(phi, lengths, tau, stance, p)
    np.testing.assert_allclose(tau_a[:3], (stance[:, None] * F).sum(axis=0), atol=1e-13)
    np.testing.assert_allclose(tau_a[3:] - hip_only, [0, -(stance * tau).sum(), 0], atol=1e-13)
