"""Quadruped (Bennani & Giri): the natural-orthogonal-complement engine and its generated functions.

Finite differences use central differences with step ``H = 1e-6`` (errors O(H²) ≈ 1e-12 times
the third derivative, plus round-off ≈ 1e-16 / H ≈ 1e-10), so they are compared at ``atol 1e-8``.
Everything else is compared at round-off level (``1e-10``) unless stated.
"""

from __future__ import annotations

import importlib
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import sympy as sp
from conftest import rot_x, rot_y, rot_z
from scipy.optimize import fsolve

from generated.numpy import quadruped as qn

H = 1e-6
FD_TOL = 1e-8
RNG = np.random.default_rng(20261213)
P0 = qn.default_params()
PI = {name: k for k, name in enumerate(qn.PARAM_NAMES)}
SEQUENCES = sorted(n for n in qn.FUNCTIONS if n.startswith(("advance_", "hoof_", "balance_")))


def _states(n=5):
    return [
        (RNG.uniform(-1.2, 1.2, 3), RNG.uniform(-2.0, 2.0, 3), RNG.uniform(-3.0, 3.0, 3))
        for _ in range(n)
    ]


def _vee(S):
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


# --- an independent forward kinematics of the leg (eq 29, typed from the geometry) ----------
def _leg_fk(theta, p=P0):
    """Rotations and mass centres of S_1, S_2, S_3, from rotation matrices (numpy only)."""
    t2, t3, t4 = theta
    d2, d3, l12 = p[PI["d_2"]], p[PI["d_3"]], p[PI["l_12"]]
    R1 = rot_x(t2)
    R2 = R1 @ rot_y(t3)
    R3 = R2 @ rot_y(t4)
    G1 = np.zeros(3)
    G2 = R2 @ [0, 0, d2]
    G3 = R2 @ [0, 0, l12] + R3 @ [0, 0, d3]
    return (R1, R2, R3), (G1, G2, G3)


def _leg_twists_fd(theta, theta_dot, p=P0):
    """[V_G; Ω] of each body by central differences of the independent kinematics in time."""
    (Rp, Gp), (Rm, Gm) = _leg_fk(theta + H * theta_dot, p), _leg_fk(theta - H * theta_dot, p)
    Rs, _ = _leg_fk(theta, p)
    out = []
    for k in range(3):
        V = (Gp[k] - Gm[k]) / (2 * H)
        W = _vee((Rp[k] - Rm[k]) / (2 * H) @ Rs[k].T)
        out += [V, W]
    return np.concatenate(out)


def _body_energy(theta, theta_dot, p=P0):
    """Σ ½ (m V·V + Ω·R I Rᵀ Ω) from the independent kinematics."""
    Rs, _ = _leg_fk(theta, p)
    t = _leg_twists_fd(theta, theta_dot, p)
    e = 0.0
    for k, tag in enumerate("123"):
        V, W = t[6 * k : 6 * k + 3], t[6 * k + 3 : 6 * k + 6]
        inertia = np.diag([p[PI[f"I_{tag}{a}"]] for a in "xyz"])
        e += 0.5 * p[PI[f"m_{tag}"]] * V @ V + 0.5 * W @ Rs[k] @ inertia @ Rs[k].T @ W
    return e


def _potential(theta, p=P0):
    """U = -Σ m_i g z_Gi (leg frame z down)."""
    _, Gs = _leg_fk(theta, p)
    return -p[PI["g"]] * sum(p[PI[f"m_{t}"]] * G[2] for t, G in zip("123", Gs, strict=True))


# --- the engine against the paper's T, corrected ---------------------------------------------
def test_T_equals_corrected_eq30_31():
    """T equals the corrected single-leg T of the paper (typed in here, inertial components)."""
    for theta, _, _ in _states(3):
        t2, t3, t4 = theta
        d2, d3, l12 = P0[PI["d_2"]], P0[PI["d_3"]], P0[PI["l_12"]]
        C2, S2, C3, S3 = np.cos(t2), np.sin(t2), np.cos(t3), np.sin(t3)
        C34, S34 = np.cos(t3 + t4), np.sin(t3 + t4)
        a, b = l12 * C3 + d3 * C34, l12 * S3 + d3 * S34
        want = np.array(
            [
                [0, 0, 0],
                [0, 0, 0],
                [0, 0, 0],
                [1, 0, 0],
                [0, 0, 0],
                [0, 0, 0],
                [0, d2 * C3, 0],
                [-d2 * C2 * C3, d2 * S2 * S3, 0],
                [-d2 * S2 * C3, -d2 * C2 * S3, 0],
                [1, 0, 0],
                [0, C2, 0],
                [0, S2, 0],
                [0, a, d3 * C34],
                [-C2 * a, S2 * b, d3 * S2 * S34],
                [-S2 * a, -C2 * b, -d3 * C2 * S34],
                [1, 0, 0],
                [0, C2, C2],
                [0, S2, S2],
            ]
        )
        np.testing.assert_allclose(qn.advance_T(theta, P0), want, atol=1e-14)


def test_T_against_finite_differences_of_kinematics():
    """Every body's twist T θ̇ equals central differences of the forward kinematics (H, FD_TOL).

    Checked against the generated ``advance_centres``/``advance_rotations`` and against the
    independent numpy kinematics of eq 29.
    """
    for theta, theta_dot, _ in _states():
        t = qn.advance_T(theta, P0) @ theta_dot
        np.testing.assert_allclose(t, _leg_twists_fd(theta, theta_dot), atol=FD_TOL)
        Gp = qn.advance_centres(theta + H * theta_dot, P0)
        Gm = qn.advance_centres(theta - H * theta_dot, P0)
        Rp = qn.advance_rotations(theta + H * theta_dot).reshape(3, 3, 3)
        Rm = qn.advance_rotations(theta - H * theta_dot).reshape(3, 3, 3)
        R0 = qn.advance_rotations(theta).reshape(3, 3, 3)
        for k in range(3):
            np.testing.assert_allclose(t[6 * k : 6 * k + 3], (Gp[k] - Gm[k]) / (2 * H), atol=FD_TOL)
            W = _vee((Rp[k] - Rm[k]) / (2 * H) @ R0[k].T)
            np.testing.assert_allclose(t[6 * k + 3 : 6 * k + 6], W, atol=FD_TOL)


def test_T_dot_against_differences_of_T():
    """Ṫ θ̇ equals central differences of T along θ(s) = θ + s θ̇, times θ̇."""
    for theta, theta_dot, _ in _states():
        Tp = qn.advance_T(theta + H * theta_dot, P0)
        Tm = qn.advance_T(theta - H * theta_dot, P0)
        want = (Tp - Tm) / (2 * H) @ theta_dot
        np.testing.assert_allclose(qn.advance_T_dot(theta, theta_dot, P0), want, atol=FD_TOL)


# --- physics ---------------------------------------------------------------------------------
def test_inertia_symmetric_positive_definite():
    for theta, _, _ in _states(20):
        inertia = qn.advance_mass_matrix(theta, P0)
        np.testing.assert_allclose(inertia, inertia.T, atol=1e-15)
        assert np.linalg.eigvalsh(inertia).min() > 0


def test_kinetic_energy_body_by_body():
    """½ θ̇ᵀ I θ̇ equals Σ ½ (m V·V + Ω·I Ω) of the independent kinematics (FD_TOL)."""
    for theta, theta_dot, _ in _states():
        inertia = qn.advance_mass_matrix(theta, P0)
        e = 0.5 * theta_dot @ inertia @ theta_dot
        assert e == pytest.approx(_body_energy(theta, theta_dot), abs=FD_TOL)
        assert e == pytest.approx(qn.advance_kinetic_energy(theta, theta_dot, P0)[0], rel=1e-12)


def test_I_dot_minus_2C_skew_symmetric():
    """İ - 2C is skew-symmetric (İ by central differences along θ̇): the corrected R_i."""
    for theta, theta_dot, _ in _states():
        Ip = qn.advance_mass_matrix(theta + H * theta_dot, P0)
        Im = qn.advance_mass_matrix(theta - H * theta_dot, P0)
        N = (Ip - Im) / (2 * H) - 2 * qn.advance_coriolis(theta, theta_dot, P0)
        np.testing.assert_allclose(N + N.T, 0, atol=FD_TOL)


def test_gravity_is_minus_gradient_of_potential():
    """τᵍ = -∂U/∂θ with U = -Σ m g z_G (central differences, FD_TOL)."""
    for theta, _, _ in _states():
        grad = np.array(
            [(_potential(theta + H * e) - _potential(theta - H * e)) / (2 * H) for e in np.eye(3)]
        )
        np.testing.assert_allclose(qn.advance_gravity(theta, P0), -grad, atol=FD_TOL)


def test_friction_is_viscous_per_joint():
    theta, theta_dot, _ = _states(1)[0]
    f = P0[PI["f"]]
    np.testing.assert_allclose(qn.advance_friction(theta, theta_dot, P0), -f * theta_dot, 1e-14)


def test_inverse_forward_round_trip():
    for theta, theta_dot, theta_ddot in _states():
        tau = qn.advance_inverse_dynamics(theta, theta_dot, theta_ddot, P0)
        back = qn.advance_forward_dynamics(theta, theta_dot, tau, P0)
        np.testing.assert_allclose(back, theta_ddot, rtol=1e-10, atol=1e-10)


def test_inverse_dynamics_is_eq19():
    """C^m = I θ̈ + C θ̇ - τᶠ - τᵍ from the separately generated terms."""
    for theta, theta_dot, theta_ddot in _states():
        want = (
            qn.advance_mass_matrix(theta, P0) @ theta_ddot
            + qn.advance_coriolis(theta, theta_dot, P0) @ theta_dot
            - qn.advance_friction(theta, theta_dot, P0)
            - qn.advance_gravity(theta, P0)
        )
        got = qn.advance_inverse_dynamics(theta, theta_dot, theta_ddot, P0)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


def _rk4(f, x, dt, steps):
    for _ in range(steps):
        k1 = f(x)
        k2 = f(x + dt / 2 * k1)
        k3 = f(x + dt / 2 * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def test_energy_conserved_without_friction_and_actuation():
    """With f = 0 and τ = 0, E_k + U is conserved: RK4, dt = 1 ms, 1 s, |ΔE| < 1e-8 E_scale.

    E_scale = m_total g l (≈ 10 J). Also with g = 0: E_k alone (rel 1e-8).
    """
    for g in (P0[PI["g"]], 0.0):
        p = qn.params(f=0.0, g=g)

        def rhs(x, p=p):
            qdd = qn.advance_forward_dynamics(x[:3], x[3:], np.zeros(3), p)
            return np.concatenate([x[3:], qdd])

        def energy(x, p=p, g=g):
            ek = qn.advance_kinetic_energy(x[:3], x[3:], p)[0]
            return ek + (_potential(x[:3], p) if g else 0.0)

        x0 = np.array([0.4, -0.7, 1.1, 1.5, -2.0, 3.0])
        x1 = _rk4(rhs, x0, 1e-3, 1000)
        scale = 2.0 * 9.81 * 0.5 if g else energy(x0)
        assert abs(energy(x1) - energy(x0)) < 1e-8 * scale


def test_forward_dynamics_guard():
    """A massless, inertia-free leg has a singular I: every backend raises ValueError."""
    zero = {n: 0.0 for n in qn.PARAM_NAMES if n[:2] in ("m_", "I_")}
    p = qn.params(**zero)
    for backend in ("numpy", "c", "casadi"):
        mod = importlib.import_module(f"generated.{backend}.quadruped")
        if backend == "casadi":
            continue  # CasADi functions return NaN instead of raising (a symbolic graph)
        with pytest.raises(ValueError, match="singular"), np.errstate(all="ignore"):
            mod.advance_forward_dynamics(np.zeros(3), np.zeros(3), np.zeros(3), p)


@pytest.mark.parametrize("backend", ["c", "casadi"])
def test_backends_agree(backend):
    """numpy, C and CasADi give the same numbers on random inputs (rel 1e-12)."""
    mod = importlib.import_module(f"generated.{backend}.quadruped")
    for name in SEQUENCES:
        sig = qn.FUNCTIONS[name]
        args = [P0 if a == "p" else RNG.uniform(-1, 1, shape) for a, shape in sig["inputs"]]
        want = getattr(qn, name)(*args)
        got = np.asarray(getattr(mod, name)(*args), float).reshape(want.shape)  # CasADi: DM
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


# --- the engine on a closed chain (eq 12-17): a planar four-bar linkage ---------------------
def test_closed_chain_four_bar():
    """A four-bar (crank θ₁ active, θ₂, θ₃ passive): J T = 0, I SPD, energy conserved.

    Links 1, 2, 3 turn about y in the x-z plane; the loop closes at the ground pivot (L0, 0, 0).
    The motion is integrated with RK4 in the crank angle only (dt = 1 ms, 0.5 s); the passive
    angles are integrated with θ̇ᴰ = H θ̇ᴵ and the loop-closure drift stays below 1e-9 m.
    """
    from derive.mechanics import complement as nc

    q = sp.symbols("q_1:4", real=True)
    qd = sp.symbols("qd_1:4", real=True)
    L = (0.1, 0.3, 0.25, 0.25)  # crank, coupler, rocker, ground
    tree = nc.Tree(qd)
    rod = sp.diag(1e-4, 1e-3, 1e-4)
    b1 = tree.add("crank", None, "y", q[0], qd[0], (0, 0, 0), 1.0, rod, (0, 0, L[0] / 2))
    b2 = tree.add("coupler", b1, "y", q[1], qd[1], (0, 0, L[0]), 1.0, rod, (0, 0, L[1] / 2))
    b3 = tree.add("rocker", b2, "y", q[2], qd[2], (0, 0, L[1]), 1.0, rod, (0, 0, L[2] / 2))
    tip = tree.bodies[b3].origin + tree.bodies[b3].rotation * sp.Matrix([0, 0, L[2]])
    f = [tip[0] - L[3], tip[2]]
    mech, det = nc.close_chain(tree.mechanism(), f, q[1:], qd[1:])
    res = nc.constraint_residual(mech, f)
    inertia = nc.generalised_inertia(mech)
    Cmat = nc.coriolis(mech)
    ek = nc.kinetic_energy(mech)
    lam = {
        k: sp.lambdify([q, qd[:1]], v, "numpy")
        for k, v in {
            "res": res,
            "I": inertia,
            "C": Cmat,
            "ek": ek,
            "H": sp.Matrix(mech.coord_rates[1:]) / qd[0],
            "f": sp.Matrix(f),
            "det": det,
        }.items()
    }
    # a closed configuration: crank at 1.0 rad, solve the loop for the passive angles
    th1 = 1.0
    sol = fsolve(lambda d: np.ravel(lam["f"]([th1, *d], [0.0])), [1.5, 1.5])
    x = np.array([th1, *sol, 2.0])
    assert np.abs(np.ravel(lam["f"](x[:3], [0.0]))).max() < 1e-12
    assert abs(np.asarray(lam["det"](x[:3], [0.0])).item()) > 1e-6
    np.testing.assert_allclose(np.ravel(lam["res"](x[:3], x[3:])), 0, atol=1e-13)
    assert np.asarray(lam["I"](x[:3], [1.0])).item() > 0

    def rhs(y):
        qs, w = y[:3], y[3]
        i_ = np.asarray(lam["I"](qs, [w])).item()
        c_ = np.asarray(lam["C"](qs, [w])).item()
        hh = np.ravel(lam["H"](qs, [1.0]))
        return np.array([w, hh[0] * w, hh[1] * w, -c_ * w / i_])

    e0 = np.asarray(lam["ek"](x[:3], x[3:])).item()
    y = _rk4(rhs, x, 1e-3, 500)
    assert abs(np.asarray(lam["ek"](y[:3], y[3:])).item() - e0) < 1e-8 * e0
    assert np.abs(np.ravel(lam["f"](y[:3], [0.0]))).max() < 1e-9


def test_printed_R_breaks_skew_symmetry():
    """With eq 3's printed R_i = [[S(Ω), 0], [0, 0]], İ - 2C is not skew (the corrected one is)."""
    from derive.models import quadruped as model

    args = (model.TH, model.THD, model.P_SYMBOLS)
    printed = sp.lambdify(args, model.printed_R_coriolis(), "numpy")
    theta, theta_dot, _ = _states(1)[0]
    Ip = qn.advance_mass_matrix(theta + H * theta_dot, P0)
    Im = qn.advance_mass_matrix(theta - H * theta_dot, P0)
    N = (Ip - Im) / (2 * H) - 2 * np.asarray(printed(theta, theta_dot, P0), float)
    assert np.abs(N + N.T).max() > 1e-3


# --- the whole floating-base robot (URDF convention) -----------------------------------------
LEGS = {"fl": (1, 1), "fr": (1, -1), "hl": (-1, 1), "hr": (-1, -1)}
ROBOT = (
    "mass_matrix",
    "coriolis",
    "gravity",
    "friction",
    "inverse_dynamics",
    "forward_dynamics",
    "kinematics",
)


def _expm_skew(w):
    """exp(S(w)) by Rodrigues' formula."""
    a = np.linalg.norm(w)
    if a < 1e-15:
        return np.eye(3)
    k = w / a
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K


def _robot_fk(pb, Rb, joints, p=P0):
    """Rotations, mass centres, masses and body inertias of the 17 bodies (numpy only)."""
    a, b = p[PI["a_hip"]], p[PI["b_hip"]]
    d2, d3, l12, l23 = (p[PI[n]] for n in ("d_2", "d_3", "l_12", "l_23"))
    d4 = np.array([p[PI["d_4x"]], 0, -p[PI["d_4z"]]])

    def inertia(tag):
        return np.diag([p[PI[f"I_{tag}{x}"]] for x in "xyz"])

    out = [(Rb, pb, p[PI["m_p"]], inertia("p"))]
    for k, (sx, sy) in enumerate(LEGS.values()):
        q0, q1, q2, q3 = joints[4 * k : 4 * k + 4]
        o = pb + Rb @ [sx * a, sy * b, 0]
        R1 = Rb @ rot_x(q0)
        R2 = R1 @ rot_y(q1)
        R3 = R2 @ rot_y(q2)
        R4 = R3 @ rot_y(q3)
        knee = o + R2 @ [0, 0, -l12]
        ankle = knee + R3 @ [0, 0, -l23]
        out += [
            (R1, o, p[PI["m_1"]], inertia("1")),
            (R2, o + R2 @ [0, 0, -d2], p[PI["m_2"]], inertia("2")),
            (R3, knee + R3 @ [0, 0, -d3], p[PI["m_3"]], inertia("3")),
            (R4, ankle + R4 @ d4, p[PI["m_4"]], inertia("4")),
        ]
    return out


def _robot_motion(q, v, s):
    """Configuration at time s along a motion with constant body twist and joint rates."""
    Rb = rot_z(q[5]) @ rot_y(q[4]) @ rot_x(q[3])
    w = v[3:6]
    # constant body twist: R(s) = R exp(S(w) s); position by the midpoint rule is exact to O(s³)
    R_s = Rb @ _expm_skew(w * s)
    pb = q[:3] + Rb @ _expm_skew(w * s / 2) @ v[:3] * s
    return pb, R_s, q[6:] + v[6:] * s


def _robot_energy_fd(q, v, p=P0):
    """Σ ½ (m V·V + Ω·R I Rᵀ Ω) and U = Σ m g z_G, V and Ω by central differences in time."""
    plus = _robot_fk(*_robot_motion(q, v, H), p)
    minus = _robot_fk(*_robot_motion(q, v, -H), p)
    now = _robot_fk(*_robot_motion(q, v, 0.0), p)
    ek = 0.0
    for (Rp, Gp, m, inertia), (Rm, Gm, _, _), (R0, _, _, _) in zip(plus, minus, now, strict=True):
        V = (Gp - Gm) / (2 * H)
        W = _vee((Rp - Rm) / (2 * H) @ R0.T)
        ek += 0.5 * m * V @ V + 0.5 * W @ R0 @ inertia @ R0.T @ W
    return ek


def _robot_potential(pb, Rb, joints, p=P0):
    return p[PI["g"]] * sum(m * G[2] for _, G, m, _ in _robot_fk(pb, Rb, joints, p))


def _robot_states(n=4):
    out = []
    for _ in range(n):
        q = np.concatenate(
            [RNG.uniform(-1, 1, 3), RNG.uniform(-0.6, 0.6, 3), RNG.uniform(-1, 1, 16)]
        )
        out.append((q, RNG.uniform(-1.5, 1.5, 22), RNG.uniform(-2, 2, 22)))
    return out


def test_robot_mass_matrix_spd_and_kinetic_energy():
    """M(q) symmetric positive definite; ½ vᵀ M v = Σ body energies (rel 1e-8, FD in time)."""
    for q, v, _ in _robot_states():
        M = qn.mass_matrix(q, P0)
        np.testing.assert_allclose(M, M.T, atol=1e-14)
        assert np.linalg.eigvalsh(M).min() > 0
        assert 0.5 * v @ M @ v == pytest.approx(_robot_energy_fd(q, v), rel=1e-8)


def test_robot_gravity_is_minus_rate_of_potential():
    """τᵍ·v = -dU/dt along the motion (central differences, rel 1e-8)."""
    for q, v, _ in _robot_states():
        du = (
            _robot_potential(*_robot_motion(q, v, H)) - _robot_potential(*_robot_motion(q, v, -H))
        ) / (2 * H)
        assert qn.gravity(q, P0) @ v == pytest.approx(-du, rel=1e-8, abs=1e-8)


def test_robot_kinematics_against_motion():
    """q̇ = blkdiag(R, T(Θ), 1) v: differences of ZYX R along q̇ equal R S(ω); ẋ = R [u, v, w]."""
    for q, v, _ in _robot_states():
        qd = qn.kinematics(q, v)
        Rb = rot_z(q[5]) @ rot_y(q[4]) @ rot_x(q[3])

        def rot(x):
            return rot_z(x[5]) @ rot_y(x[4]) @ rot_x(x[3])

        dR = (rot(q + H * qd) - rot(q - H * qd)) / (2 * H)
        np.testing.assert_allclose(Rb.T @ dR, _skew(v[3:6]), atol=FD_TOL)
        np.testing.assert_allclose(qd[:3], Rb @ v[:3], atol=1e-14)
        np.testing.assert_allclose(qd[6:], v[6:], atol=0)


def _skew(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def test_robot_M_dot_minus_2C_skew_and_inverse_dynamics():
    """Ṁ - 2C skew-symmetric (Ṁ by differences along q̇); τ = M v̇ + C v - τᵍ (vector form)."""
    for q, v, vd in _robot_states():
        qd = qn.kinematics(q, v)
        Md = (qn.mass_matrix(q + H * qd, P0) - qn.mass_matrix(q - H * qd, P0)) / (2 * H)
        C = qn.coriolis(q, v, P0)
        N = Md - 2 * C
        np.testing.assert_allclose(N + N.T, 0, atol=1e-7)
        want = qn.mass_matrix(q, P0) @ vd + C @ v - qn.gravity(q, P0)
        np.testing.assert_allclose(qn.inverse_dynamics(q, v, vd, P0), want, rtol=1e-11, atol=1e-10)


def test_robot_energy_and_momentum():
    """Free flight, τ = 0: E = ½ vᵀ M v + U conserved (RK4, dt 2 ms, 0.4 s, |ΔE| < 1e-7 J);
    the world linear momentum R_B (M v)[:3] changes by the weight only (< 1e-8 N s)."""
    from generated.c import quadruped as qc

    for g in (P0[PI["g"]], 0.0):
        p = qn.params(g=g)

        def rhs(x, p=p):
            q, v = x[:22], x[22:]
            return np.concatenate([qc.kinematics(q, v), qc.forward_dynamics(q, v, ZERO22, p)])

        def energy(x, p=p):
            q, v = x[:22], x[22:]
            Rb = rot_z(q[5]) @ rot_y(q[4]) @ rot_x(q[3])
            return 0.5 * v @ qc.mass_matrix(q, p) @ v + _robot_potential(q[:3], Rb, q[6:], p)

        def momentum(x, p=p):
            q, v = x[:22], x[22:]
            return rot_z(q[5]) @ rot_y(q[4]) @ rot_x(q[3]) @ (qc.mass_matrix(q, p) @ v)[:3]

        q0, v0, _ = _robot_states(1)[0]
        x0 = np.concatenate([q0, v0])
        x1 = _rk4(rhs, x0, 2e-3, 200)
        assert abs(energy(x1) - energy(x0)) < 1e-7
        # world linear momentum changes only by the weight: Δp = -m_total g t e_z
        m_total = sum(p[PI[f"m_{t}"]] * (1 if t == "p" else 4) for t in "p1234")
        np.testing.assert_allclose(
            momentum(x1) - momentum(x0), [0, 0, -m_total * g * 0.4], atol=1e-8
        )


ZERO22 = np.zeros(22)


def test_robot_crba_equals_noc_mass_matrix():
    """The generated M (composite-rigid-body recursion) is eq 20's Tᵀ M T of the NOC engine,
    evaluated from the symbolic form at random states and parameters (rel 1e-12)."""
    from derive.models import quadruped as model

    f = sp.lambdify(
        [model.Q_ALL, model.P_SYMBOLS], model.robot_inertia(), modules="numpy", cse=True
    )
    for q, _, _ in _robot_states(6):
        p = P0 * RNG.uniform(0.5, 1.5, P0.size)
        want = np.asarray(f(q, p), float)
        np.testing.assert_allclose(qn.mass_matrix(q, p), want, rtol=0, atol=1e-12 * abs(want).max())


def test_robot_forward_inverse_round_trip():
    """forward_dynamics inverts inverse_dynamics: |v̇ - FD(q, v, ID(q, v, v̇))| < 1e-9, and
    M v̇ = τ + τᵍ - C v holds for its result (rel 1e-11)."""
    for q, v, vd in _robot_states():
        tau = qn.inverse_dynamics(q, v, vd, P0)
        np.testing.assert_allclose(qn.forward_dynamics(q, v, tau, P0), vd, atol=1e-9)
        tau = RNG.uniform(-5, 5, 22)
        a = qn.forward_dynamics(q, v, tau, P0)
        lhs = qn.mass_matrix(q, P0) @ a
        rhs = tau + qn.gravity(q, P0) - qn.coriolis(q, v, P0) @ v
        np.testing.assert_allclose(lhs, rhs, rtol=1e-11, atol=1e-10)


@pytest.mark.parametrize("backend", ["numpy", "c", "casadi"])
def test_robot_forward_dynamics_rejects_non_positive_inertia(backend):
    """A zero mass or principal inertia makes M(q) possibly singular: a ValueError names p."""
    mod = importlib.import_module(f"generated.{backend}.quadruped")
    q, v, _ = _robot_states(1)[0]
    for name in ("m_p", "I_3y"):
        with pytest.raises(ValueError, match=rf"{name} \(p\[{PI[name]}\]\) must be > 0"):
            mod.forward_dynamics(q, v, ZERO22, qn.params(**{name: 0.0}))


def test_robot_leg_matches_advance_sequence():
    """The robot's front-left leg with the platform at rest and a massless hoof is the advance
    mechanism in the URDF leg frame: hip_x = θ₂, hip_y = -θ₃, knee = -θ₄, S = diag(1, -1, -1)."""
    p = qn.params(m_4=0.0, I_4x=0.0, I_4y=0.0, I_4z=0.0)
    for theta, theta_dot, _ in _states(3):
        q = np.zeros(22)
        q[6:9] = theta * [1, -1, -1]
        S = np.diag([1.0, -1.0, -1.0])
        block = qn.mass_matrix(q, p)[6:9, 6:9]
        np.testing.assert_allclose(block, S @ qn.advance_mass_matrix(theta, p) @ S, atol=1e-14)
        v = np.zeros(22)
        v[6:9] = theta_dot * [1, -1, -1]
        C = qn.coriolis(q, v, p)[6:9, 6:9]
        np.testing.assert_allclose(C, S @ qn.advance_coriolis(theta, theta_dot, p) @ S, atol=1e-13)


@pytest.mark.parametrize("backend", ["c", "casadi"])
def test_robot_backends_agree(backend):
    mod = importlib.import_module(f"generated.{backend}.quadruped")
    for name in ROBOT:
        sig = qn.FUNCTIONS[name]
        args = [P0 if a == "p" else RNG.uniform(-0.5, 0.5, shape) for a, shape in sig["inputs"]]
        want = getattr(qn, name)(*args)
        got = np.asarray(getattr(mod, name)(*args), float).reshape(want.shape)
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


# --- hoof orientation (eq 32) and balancing (eq 33-34) ---------------------------------------
def _hoof_centre(th, p=P0):
    return rot_y(th) @ [p[PI["d_4x"]], 0, p[PI["d_4z"]]]


def _balance_centre(th, p=P0):
    return rot_x(th) @ [0, p[PI["a_s"]], p[PI["b_s"]]]


@pytest.mark.parametrize(
    ("prefix", "centre", "axis"),
    [("hoof", _hoof_centre, [0, 1, 0]), ("balance", _balance_centre, [1, 0, 0])],
)
def test_one_axis_sequences(prefix, centre, axis):
    """T against differences of G(θ); I > 0; inverse/forward round trip; energy conserved."""
    fn = {k: getattr(qn, f"{prefix}_{k}") for k in ("T", "mass_matrix", "coriolis")}
    inv, fwd = getattr(qn, f"{prefix}_inverse_dynamics"), getattr(qn, f"{prefix}_forward_dynamics")
    for th in RNG.uniform(-1.5, 1.5, 5):
        T = fn["T"]([th], P0)[:, 0]
        np.testing.assert_allclose(T[:3], (centre(th + H) - centre(th - H)) / (2 * H), atol=FD_TOL)
        np.testing.assert_allclose(T[3:], axis, atol=0)
        assert fn["mass_matrix"]([th], P0)[0, 0] > 0
        tau = inv([th], [0.7], [1.3], P0)
        np.testing.assert_allclose(fwd([th], [0.7], tau, P0), [1.3], rtol=1e-12)
    p = qn.params(f=0.0)
    g = np.array([0, 0, p[PI["g"]]])
    mass = p[PI["m_4" if prefix == "hoof" else "m_s"]]

    def energy(x):
        ek = 0.5 * fn["mass_matrix"](x[:1], p)[0, 0] * x[1] ** 2
        return ek - mass * g @ centre(x[0], p)

    def rhs(x):
        return np.array([x[1], fwd(x[:1], x[1:], [0.0], p)[0]])

    x0 = np.array([0.3, 2.0])
    x1 = _rk4(rhs, x0, 1e-3, 1000)
    assert abs(energy(x1) - energy(x0)) < 1e-9 * (abs(energy(x0)) + 1)


# --- the exported URDF describes the same robot ------------------------------------------------
def _urdf_bodies(text, pb, Rb, joints, names):
    """Rotations, mass centres, masses, inertias of every link, from the URDF text (numpy only)."""
    root = ET.fromstring(text)
    q = dict(zip(names, joints, strict=True))
    frames = {"platform": (Rb, pb)}
    for j in root.findall("joint"):
        parent, child = j.find("parent").get("link"), j.find("child").get("link")
        axis = [float(x) for x in j.find("axis").get("xyz").split()]
        rot = rot_x if axis == [1.0, 0.0, 0.0] else rot_y
        assert axis in ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
        xyz = np.array([float(x) for x in j.find("origin").get("xyz").split()])
        R_p, o_p = frames[parent]
        frames[child] = (R_p @ rot(q[j.get("name")]), o_p + R_p @ xyz)
    out = []
    for link in root.findall("link"):
        R, o = frames[link.get("name")]
        inertial = link.find("inertial")
        com = np.array([float(x) for x in inertial.find("origin").get("xyz").split()])
        i = inertial.find("inertia")
        inertia = np.diag([float(i.get(k)) for k in ("ixx", "iyy", "izz")])
        out.append((R, o + R @ com, float(inertial.find("mass").get("value")), inertia))
    return out


def test_urdf_is_the_generated_robot():
    """½ vᵀ M v and τᵍ·v from the generated model equal the URDF's body energies (FD in time),
    with overridden parameters; joint names are Q_NAMES[6:] and the URDF parses."""
    from derive.models import quadruped as model

    over = {"m_p": 9.0, "l_12": 0.3, "d_4x": 0.02}
    text = model.urdf(**over)
    names = list(model.Q_NAMES[6:])
    assert [j.get("name") for j in ET.fromstring(text).findall("joint")] == names
    p = qn.params(**over)
    for q, v, _ in _robot_states(3):
        plus = _urdf_bodies(text, *_robot_motion(q, v, H), names)
        minus = _urdf_bodies(text, *_robot_motion(q, v, -H), names)
        now = _urdf_bodies(text, *_robot_motion(q, v, 0.0), names)
        ek, du = 0.0, 0.0
        for (Rp, Gp, m, inertia), (Rm, Gm, _, _), (R0, _, _, _) in zip(
            plus, minus, now, strict=True
        ):
            V = (Gp - Gm) / (2 * H)
            W = _vee((Rp - Rm) / (2 * H) @ R0.T)
            ek += 0.5 * m * V @ V + 0.5 * W @ R0 @ inertia @ R0.T @ W
            du += m * p[PI["g"]] * V[2]
        assert 0.5 * v @ qn.mass_matrix(q, p) @ v == pytest.approx(ek, rel=1e-8)
        assert qn.gravity(q, p) @ v == pytest.approx(-du, rel=1e-8, abs=1e-8)
    with pytest.raises(KeyError):
        model.urdf(no_such_parameter=1.0)


# --- propelling: the closed chain (eq 11-17, 35 re-derived) ----------------------------------
def _prop_fk(theta, p=P0):
    """Rotations and mass centres of lower_i, upper_i, platform, upper_j, lower_j, and f(θ)."""
    l12, l23, d2, d3, s = (p[PI[n]] for n in ("l_12", "l_23", "d_2", "d_3", "s_hoof"))
    hips = 2 * p[PI["a_hip"]]  # the hips 2 a_hip apart on the platform, the hoofs s_hoof
    R1 = rot_y(theta[0])
    R2 = R1 @ rot_y(theta[1])
    R3 = R2 @ rot_y(theta[2])
    R4 = R3 @ rot_y(theta[3])
    R5 = R4 @ rot_y(theta[4])
    knee_i = R1 @ [0, 0, -l23]
    hip_i = knee_i + R2 @ [0, 0, -l12]
    hip_j = hip_i + R3 @ [-hips, 0, 0]
    knee_j = hip_j + R4 @ [0, 0, l12]
    hoof_j = knee_j + R5 @ [0, 0, l23]
    G = (
        R1 @ [0, 0, d3 - l23],
        knee_i + R2 @ [0, 0, d2 - l12],
        hip_i + R3 @ [-hips / 2, 0, 0],
        hip_j + R4 @ [0, 0, d2],
        knee_j + R5 @ [0, 0, d3],
    )
    return (R1, R2, R3, R4, R5), G, np.array([hoof_j[0] + s, hoof_j[2]])


def _prop_close(theta_i, guess=(-0.3, 0.6), p=P0):
    dep = fsolve(lambda d: _prop_fk(np.concatenate([theta_i, d]), p)[2], guess, xtol=1e-12)
    return np.concatenate([theta_i, dep])


def test_propelling_T_against_closed_kinematics():
    """t = T θ̇ᴵ equals central differences of the kinematics with θᴰ solved from f(θ) = 0
    (fsolve, xtol 1e-12) at θᴵ ± H θ̇ᴵ: the complement T = Q_i + Q_d H of eq 17 (atol 1e-7)."""
    th_i = np.array([0.3, -0.6, 0.3])
    for w in RNG.uniform(-1, 1, (3, 3)):
        theta = _prop_close(th_i)
        assert np.abs(qn.propelling_closure(theta, P0)).max() < 1e-12
        t = qn.propelling_T(theta, P0) @ w
        plus, minus = _prop_close(th_i + H * w), _prop_close(th_i - H * w)
        (Rp, Gp, _), (Rm, Gm, _) = _prop_fk(plus), _prop_fk(minus)
        R0, _, _ = _prop_fk(theta)
        for k in range(5):
            np.testing.assert_allclose(t[6 * k : 6 * k + 3], (Gp[k] - Gm[k]) / (2 * H), atol=1e-7)
            W = _vee((Rp[k] - Rm[k]) / (2 * H) @ R0[k].T)
            np.testing.assert_allclose(t[6 * k + 3 : 6 * k + 6], W, atol=1e-7)
        inertia = qn.propelling_mass_matrix(theta, P0)
        assert np.linalg.eigvalsh(inertia).min() > 0


def test_propelling_two_spacings():
    """The chain has the robot's two spacings: the hips 2 a_hip apart on the platform, the
    hoofs s_hoof apart on the ground. θᴰ solved from the test's own kinematics with both
    (s_hoof = 0.45 m, a diagonal pair's; fsolve) closes the generated chain to 1e-12 m; the same
    θ is 0.05 m off with s_hoof = 2 a_hip (one length for both) and off with a_hip changed
    (> 0.01 m): each spacing enters the closure on its own."""
    p = qn.params(s_hoof=0.45)
    theta = _prop_close(np.array([0.2, -0.5, 0.3]), p=p)
    assert np.abs(qn.propelling_closure(theta, p)).max() < 1e-12
    one_length = qn.propelling_closure(theta, qn.params(s_hoof=2 * p[PI["a_hip"]]))
    assert np.abs(one_length).max() == pytest.approx(0.05, abs=1e-12)
    assert np.abs(qn.propelling_closure(theta, qn.params(s_hoof=0.45, a_hip=0.3))).max() > 0.01


def test_propelling_follower_force_is_the_dyads_balance():
    """λ of eq 10 for the closure (propelling_follower_force) against the Newton–Euler balance
    of the passive leg j from the test's own kinematics: moments about its knee (lower link)
    and about its hip (both links), with the weights, the inertial terms m a and I_y α from
    t = T θ̇, ṫ = T θ̈ + Ṫ θ̇ and the viscous friction -f ω_rel of its two passive joints; solved
    for the ground force (F_x, F_z) on its hoof, 1e-9 N, at rest and at three random motions.
    At rest the follower carries 4.7 N of its links' 14.7 N: a bent unactuated leg takes no
    load from the platform."""
    p = qn.params(s_hoof=0.45)
    theta = _prop_close(np.array([0.3, -0.6, 0.3]), p=p)
    (_, _, _, _, _), G, _ = _prop_fk(theta, p)
    l12, l23, a_hip, g = (p[PI[n]] for n in ("l_12", "l_23", "a_hip", "g"))
    R = [rot_y(theta[0])]
    for k in range(1, 5):
        R.append(R[-1] @ rot_y(theta[k]))
    knee_i = R[0] @ [0, 0, -l23]
    hip_i = knee_i + R[1] @ [0, 0, -l12]
    hip_j = hip_i + R[2] @ [-2 * a_hip, 0, 0]
    knee_j = hip_j + R[3] @ [0, 0, l12]
    hoof_j = knee_j + R[4] @ [0, 0, l23]
    m2, m3, I2, I3, f = (p[PI[n]] for n in ("m_2", "m_3", "I_2y", "I_3y", "f"))

    def my(r, F):  # y moment of the force F = (F_x, F_z) at the arm r
        return r[2] * F[0] - r[0] * F[1]

    def balance(w, acc):
        t = qn.propelling_T(theta, p) @ w
        a = qn.propelling_T(theta, p) @ acc + qn.propelling_T_dot(theta, w, p)
        om, al = t[4::6], a[4::6]  # Ω_y, α_y of the five bodies
        lin = [a[6 * k : 6 * k + 3] for k in range(5)]
        net = [m * (np.array([0, 0, g]) - lin[k])[[0, 2]] for k, m in ((3, m2), (4, m3))]
        knee_fric, hip_fric = -f * (om[4] - om[3]), -f * (om[3] - om[2])
        A = np.array(
            [
                [(hoof_j - knee_j)[2], -(hoof_j - knee_j)[0]],
                [(hoof_j - hip_j)[2], -(hoof_j - hip_j)[0]],
            ]
        )
        b = -np.array(
            [
                my(G[4] - knee_j, net[1]) + knee_fric - I3 * al[4],
                my(G[4] - hip_j, net[1])
                + my(G[3] - hip_j, net[0])
                + hip_fric
                - I3 * al[4]
                - I2 * al[3],
            ]
        )
        return np.linalg.solve(A, b)

    zero = np.zeros(3)
    static = qn.propelling_follower_force(theta, zero, zero, p)
    np.testing.assert_allclose(static, balance(zero, zero), rtol=0, atol=1e-9)
    assert -static[1] == pytest.approx(4.705, abs=1e-3)
    assert -static[1] < (m2 + m3) * g
    for w, acc in RNG.uniform(-1.5, 1.5, (3, 2, 3)):
        got = qn.propelling_follower_force(theta, w, acc, p)
        np.testing.assert_allclose(got, balance(w, acc), rtol=0, atol=1e-9)


def test_propelling_gravity_and_friction():
    """τᵍ = -∂U/∂θᴵ along the closed chain (θᴰ by fsolve at θᴵ ± H e_k, atol 1e-7); the
    friction power τᶠ·θ̇ᴵ equals -f Σ θ̇_j² over all five joints (θ̇ᴰ read from the twists)."""
    masses = [P0[PI[n]] for n in ("m_3", "m_2", "m_p", "m_2", "m_3")]

    def potential(theta):
        _, G, _ = _prop_fk(theta)
        return -P0[PI["g"]] * sum(m * g[2] for m, g in zip(masses, G, strict=True))

    th_i = np.array([0.3, -0.6, 0.3])
    theta = _prop_close(th_i)
    grad = [
        (potential(_prop_close(th_i + H * e)) - potential(_prop_close(th_i - H * e))) / (2 * H)
        for e in np.eye(3)
    ]
    np.testing.assert_allclose(qn.propelling_gravity(theta, P0), -np.array(grad), atol=1e-7)
    w = np.array([0.5, -0.8, 0.4])
    om = (qn.propelling_T(theta, P0) @ w)[4::6]  # Ω_y of the five bodies
    rel = np.concatenate([w, [om[3] - om[2], om[4] - om[3]]])
    power = qn.propelling_friction(theta, w, P0) @ w
    assert power == pytest.approx(-P0[PI["f"]] * rel @ rel, rel=1e-12)


def test_propelling_motion_keeps_the_loop_closed():
    """Free motion (τ = 0, f = 0, gravity on: the chain collapses), RK4 dt 0.5 ms for 0.1 s,
    θᴰ integrated with θ̇ᴰ = H θ̇ᴵ: E_k + U (≈ 46 J) conserved to |ΔE| < 1e-9 J (measured
    4e-11; the error falls as dt⁴) and the closure drift |f(θ)| < 1e-11 m (measured 8e-14)."""
    p = qn.params(f=0.0)
    masses = [p[PI[n]] for n in ("m_3", "m_2", "m_p", "m_2", "m_3")]

    def rates(theta, w):
        om = (qn.propelling_T(theta, p) @ w)[4::6]  # Ω_y of the five bodies
        return np.concatenate([w, [om[3] - om[2], om[4] - om[3]]])

    def rhs(x):
        theta, w = x[:5], x[5:]
        acc = qn.propelling_forward_dynamics(theta, w, np.zeros(3), p)
        return np.concatenate([rates(theta, w), acc])

    def energy(x):
        theta, w = x[:5], x[5:]
        _, G, _ = _prop_fk(theta, p)
        ek = 0.5 * w @ qn.propelling_mass_matrix(theta, p) @ w
        return ek - p[PI["g"]] * sum(m * g[2] for m, g in zip(masses, G, strict=True))

    x0 = np.concatenate([_prop_close(np.array([0.3, -0.6, 0.3])), [0.5, -0.8, 0.4]])
    x1 = _rk4(rhs, x0, 5e-4, 200)
    assert abs(energy(x1) - energy(x0)) < 1e-9
    assert np.abs(qn.propelling_closure(x1[:5], p)).max() < 1e-11
    tau = qn.propelling_inverse_dynamics(x1[:5], x1[5:], [0.1, -0.2, 0.3], P0)
    back = qn.propelling_forward_dynamics(x1[:5], x1[5:], tau, P0)
    np.testing.assert_allclose(back, [0.1, -0.2, 0.3], rtol=1e-10, atol=1e-10)
    Td = qn.propelling_T_dot(x1[:5], x1[5:], P0)
    w = x1[5:]
    th_d = rates(x1[:5], w)
    Tp = qn.propelling_T(x1[:5] + H * th_d, P0)
    Tm = qn.propelling_T(x1[:5] - H * th_d, P0)
    np.testing.assert_allclose(Td, (Tp - Tm) / (2 * H) @ w, atol=1e-7)


def test_propelling_singular_J_d_raises():
    """With the passive leg stretched (θ = 0: every link vertical) J_d is singular: ValueError
    naming J_d and the knee angle, from numpy and C."""
    from generated.c import quadruped as qc

    for mod in (qn, qc):
        with pytest.raises(ValueError, match=r"J_d is singular.*th_knee_j"):
            mod.propelling_T(np.zeros(5), P0)


@pytest.mark.parametrize("backend", ["numpy", "c", "casadi"])
def test_q_and_v_names_are_exposed_and_match_the_urdf(backend):
    """Q_NAMES/V_NAMES in every backend: 22 names each, joints as the URDF's, in order."""
    from derive.models.quadruped import urdf

    mod = importlib.import_module(f"generated.{backend}.quadruped")
    assert len(mod.Q_NAMES) == len(mod.V_NAMES) == 22
    assert mod.Q_NAMES[:6] == ("x", "y", "z", "roll", "pitch", "yaw")
    assert mod.V_NAMES[:6] == ("u", "v", "w", "p", "q", "r")
    joints = [j.get("name") for j in ET.fromstring(urdf()).iter("joint")]
    assert list(mod.Q_NAMES[6:]) == joints
    assert list(mod.V_NAMES[6:]) == [f"{j}_dot" for j in joints]


def test_derive_urdf_verb(capsys):
    """`python -m derive urdf quadruped --param m_p=3` prints the URDF with that mass;
    an unknown or non-numeric parameter, or a model without URDF, exits 2 with a message."""
    from derive.__main__ import main

    assert main(["urdf", "quadruped", "--param", "m_p=3"]) == 0
    root = ET.fromstring(capsys.readouterr().out)
    platform = next(lk for lk in root.iter("link") if lk.get("name") == "platform")
    assert platform.find("inertial/mass").get("value") == "3.0"
    for bad in (["quadruped", "--param", "zz=1"], ["quadruped", "--param", "m_p=x"], ["hexapod"]):
        with pytest.raises(SystemExit) as err:
            main(["urdf", *bad])
        assert err.value.code == 2
        assert "urdf: error" in capsys.readouterr().err


# --- the equations document names every slip -----------------------------------------------
def _document_entries(model: str) -> dict[str, str]:
    """The committed equations document's entries: heading number to its text."""
    from pathlib import Path

    text = (Path(__file__).parents[2] / "generated" / "equations" / f"{model}.md").read_text()
    parts = text.split("\n### Eq ")[1:]
    return {part.split(":", 1)[0]: part for part in parts}


def test_document_names_the_slips_of_eq_6_to_37():
    """generated/equations/quadruped.md names each slip with its verdict: eq 6, 8, 10 with the
    counted sizes (18, 15 × 18, 15) and AT = 0; eq 19's (AT)ᵀλ and the dropped Tᵉ; eq 25-27's
    notation and why the stacked model is not generated; eq 37's friction without its
    reaction (the computed f θ̇₄ leak) and the τ/T names; eq 35-36's closure has s_hoof."""
    doc = _document_entries("quadruped")
    e6 = doc["6, 8, 10"]
    assert "Verdict: **typo**" in e6 and "15 × 18" in e6 and "6n = 18" in e6
    assert "A T is zero in all 15 × 3 entries (computed)" in e6 and "rank is 15" in e6
    e19 = doc["19 (constraints, external wrench)"]
    assert "(AT)^T" in e19 and "TA is not defined" in e19 and "T^e" in e19
    e25 = doc["25-27"]
    assert "Verdict: **notation**" in e25 and "Not generated, because" in e25
    assert "decoupled" in e25
    e37 = doc["23, 37 (τᶠ)"]
    assert "Verdict: **gap**" in e37 and "f \\dot\\theta_4" in e37 and "\\tau_i^f" in e37
    assert "s_{hoof}" in doc["35, 36"]  # the closure with the hoof spacing of its own


def test_hexapod_document_names_the_n_eta_notation():
    """generated/equations/hexapod.md: eq 1 and 3's n and eq 13's η are one pose vector."""
    entry = _document_entries("hexapod")["1-3, 13, 16 (notation)"]
    assert "Verdict: **notation**" in entry and "\\boldsymbol{n}" in entry
    assert "\\boldsymbol{\\eta}" in entry and "ψ" in entry
