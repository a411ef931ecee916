"""The quadruped's independent checks at a parameter set that changes every parameter.

At the defaults d_2 = d_3, l_12 = l_23 and d_4x = d_4z, so a mass centre or a joint placed at
the other link's offset gives the same numbers; the URDF that Pinocchio reads is written from
the same chain as the model, so it cannot see such a slip either. Here the forward kinematics
is typed from the geometry (rotation matrices, NumPy only) and compared at ``CHANGED``, in
which no two lengths are equal and every principal inertia differs:

* robot: ½ vᵀ M v = Σ ½ (m V·V + Ω·R I Rᵀ Ω) of the 17 bodies, and τᵍ·v = -dU/dt with
  U = Σ m g z_G (z up), V, Ω and dU/dt by central differences in time (step 1e-6: rel 1e-8);
* single leg (paper's leg frame, z down): ½ θ̇ᵀ I θ̇ likewise, τᵍ = -∂U/∂θ, mass centres;
* the robot's front-left leg with the platform at rest and a massless hoof is the single
  leg (round-off, 1e-13 absolute).
"""

from __future__ import annotations

import importlib

import numpy as np
import pytest
from conftest import rot_x, rot_y, rot_z

from generated.numpy import quadruped as qn

H = 1e-6
PI = {name: k for k, name in enumerate(qn.PARAM_NAMES)}
LEGS = {"lf": (1, 1), "rf": (1, -1), "lh": (-1, 1), "rh": (-1, -1)}  # hip (sign x, sign y)


def _body(tag, m, i):
    return {f"m_{tag}": m, **{f"I_{tag}{a}": v for a, v in zip("xyz", i, strict=True)}}


CHANGED = {
    **_body("1", 0.7, (0.00061, 0.00083, 0.00047)),
    **_body("2", 1.3, (0.0061, 0.0057, 0.00043)),
    **_body("3", 0.6, (0.0049, 0.0044, 0.00009)),
    **_body("4", 0.15, (0.000031, 0.000083, 0.000097)),
    **_body("p", 6.5, (0.061, 0.19, 0.23)),
    "d_2": 0.1,
    "l_12": 0.27,
    "d_3": 0.14,
    "l_23": 0.22,
    "d_4x": 0.02,
    "d_4z": -0.015,
    "a_hip": 0.28,
    "b_hip": 0.13,
    "m_s": 13.0,
    "I_sx": 0.27,
    "a_s": 0.03,
    "b_s": -0.41,
    "s_hoof": 0.53,
    "f": 0.017,
    "g": 9.80665,
}
P = qn.params(**CHANGED)


def test_every_parameter_changed():
    assert np.all(P != qn.default_params())
    lengths = [CHANGED[n] for n in ("d_2", "l_12", "d_3", "l_23", "d_4x", "a_hip", "b_hip")]
    assert len(set(lengths)) == len(lengths)


def robot_bodies(pb, Rb, joints, p=P):
    """(R, mass centre, mass, central inertia) of the platform and the 16 leg bodies.

    URDF convention: z up; each leg hangs along -z from its hip (±a_hip, ±b_hip, 0); hip_x
    about x, hip_y about y, knee about y at -l_12 e_z, hoof about y at -l_23 e_z; centres at
    -d_2 e_z, -d_3 e_z (from the knee) and (d_4x, 0, -d_4z) (from the hoof joint)."""
    v = {n: p[k] for n, k in PI.items()}

    def inertia(tag):
        return np.diag([v[f"I_{tag}{a}"] for a in "xyz"])

    out = [(Rb, pb, v["m_p"], inertia("p"))]
    for k, (sx, sy) in enumerate(LEGS.values()):
        q0, q1, q2, q3 = joints[4 * k : 4 * k + 4]
        hip = pb + Rb @ [sx * v["a_hip"], sy * v["b_hip"], 0]
        R1 = Rb @ rot_x(q0)
        R2 = R1 @ rot_y(q1)
        R3 = R2 @ rot_y(q2)
        R4 = R3 @ rot_y(q3)
        knee = hip + R2 @ [0, 0, -v["l_12"]]
        ankle = knee + R3 @ [0, 0, -v["l_23"]]
        out += [
            (R1, hip, v["m_1"], inertia("1")),
            (R2, hip + R2 @ [0, 0, -v["d_2"]], v["m_2"], inertia("2")),
            (R3, knee + R3 @ [0, 0, -v["d_3"]], v["m_3"], inertia("3")),
            (R4, ankle + R4 @ [v["d_4x"], 0, -v["d_4z"]], v["m_4"], inertia("4")),
        ]
    return out


def _vee(S):
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


def _expm_skew(w):
    a = np.linalg.norm(w)
    if a < 1e-15:
        return np.eye(3)
    k = w / a
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K


def motion(q, v, s):
    """Pose at time s for a constant platform twist (platform axes) and joint rates."""
    Rb = rot_z(q[5]) @ rot_y(q[4]) @ rot_x(q[3])
    return (
        q[:3] + Rb @ _expm_skew(v[3:6] * s / 2) @ v[:3] * s,
        Rb @ _expm_skew(v[3:6] * s),
        (q[6:] + v[6:] * s),
    )


def robot_states(n=3, seed=11):
    rng = np.random.default_rng(seed)
    return [
        (
            np.concatenate(
                [rng.uniform(-1, 1, 3), rng.uniform(-0.6, 0.6, 3), rng.uniform(-1, 1, 16)]
            ),
            rng.uniform(-1.5, 1.5, 22),
        )
        for _ in range(n)
    ]


@pytest.mark.parametrize("backend", ["numpy", "c", "casadi"])
def test_robot_kinetic_energy_body_by_body(backend):
    mod = importlib.import_module(f"generated.{backend}.quadruped")
    for q, v in robot_states():
        plus, minus, now = (robot_bodies(*motion(q, v, s)) for s in (H, -H, 0.0))
        want = 0.0
        for (Rp, Gp, m, inertia), (Rm, Gm, _, _), (R0, _, _, _) in zip(
            plus, minus, now, strict=True
        ):
            V = (Gp - Gm) / (2 * H)
            W = _vee((Rp - Rm) / (2 * H) @ R0.T)
            want += 0.5 * m * V @ V + 0.5 * W @ R0 @ inertia @ R0.T @ W
        M = np.asarray(mod.mass_matrix(q, P), float).reshape(22, 22)
        assert 0.5 * v @ M @ v == pytest.approx(want, rel=1e-8)


@pytest.mark.parametrize("backend", ["numpy", "c"])
def test_robot_gravity_is_minus_rate_of_potential(backend):
    mod = importlib.import_module(f"generated.{backend}.quadruped")
    g = P[PI["g"]]

    def potential(s, q, v):
        return g * sum(m * G[2] for _, G, m, _ in robot_bodies(*motion(q, v, s)))

    for q, v in robot_states():
        du = (potential(H, q, v) - potential(-H, q, v)) / (2 * H)
        assert mod.gravity(q, P) @ v == pytest.approx(-du, rel=1e-8, abs=1e-8)


def test_robot_weight_is_the_total_mass():
    """With every joint at zero and the platform level, the vertical generalised gravity force
    on the platform is -(m_p + 4 (m_1 + m_2 + m_3 + m_4)) g (rel 1e-13)."""
    v = {n: P[k] for n, k in PI.items()}
    total = v["m_p"] + 4 * sum(v[f"m_{t}"] for t in "1234")
    assert qn.gravity(np.zeros(22), P)[2] == pytest.approx(-total * v["g"], rel=1e-13)


def leg_bodies(theta, p=P):
    """Paper's leg frame (z down): R and mass centre of S_1, S_2, S_3 (eq 29)."""
    v = {n: p[k] for n, k in PI.items()}
    R1 = rot_x(theta[0])
    R2 = R1 @ rot_y(theta[1])
    R3 = R2 @ rot_y(theta[2])
    G = [np.zeros(3), R2 @ [0, 0, v["d_2"]], R2 @ [0, 0, v["l_12"]] + R3 @ [0, 0, v["d_3"]]]
    return (R1, R2, R3), G


def leg_states(n=3, seed=12):
    rng = np.random.default_rng(seed)
    return [(rng.uniform(-1.2, 1.2, 3), rng.uniform(-2, 2, 3)) for _ in range(n)]


def test_advance_centres_energy_and_gravity():
    """advance_centres = the typed G_1..G_3 (1e-15 m); ½ θ̇ᵀ I θ̇ = Σ body energies (1e-8);
    τᵍ = -∂U/∂θ with U = -Σ m g z_G (1e-8)."""
    v = {n: P[k] for n, k in PI.items()}
    masses = [v[f"m_{t}"] for t in "123"]
    for theta, theta_dot in leg_states():
        Rs, G = leg_bodies(theta)
        np.testing.assert_allclose(qn.advance_centres(theta, P), np.array(G), atol=1e-15)
        (Rp, Gp), (Rm, Gm) = leg_bodies(theta + H * theta_dot), leg_bodies(theta - H * theta_dot)
        want = 0.0
        for k, tag in enumerate("123"):
            V = (Gp[k] - Gm[k]) / (2 * H)
            W = _vee((Rp[k] - Rm[k]) / (2 * H) @ Rs[k].T)
            inertia = np.diag([v[f"I_{tag}{a}"] for a in "xyz"])
            want += 0.5 * masses[k] * V @ V + 0.5 * W @ Rs[k] @ inertia @ Rs[k].T @ W
        inertia = qn.advance_mass_matrix(theta, P)
        assert 0.5 * theta_dot @ inertia @ theta_dot == pytest.approx(want, rel=1e-8)

        def potential(t):
            return -v["g"] * sum(m * c[2] for m, c in zip(masses, leg_bodies(t)[1], strict=True))

        grad = [(potential(theta + H * e) - potential(theta - H * e)) / (2 * H) for e in np.eye(3)]
        np.testing.assert_allclose(qn.advance_gravity(theta, P), -np.array(grad), atol=1e-8)


def test_robot_leg_is_the_advance_leg():
    """Front-left leg, platform at rest, massless hoof: M and C blocks = the single leg's in
    the URDF leg frame (hip_x = θ₂, hip_y = -θ₃, knee = -θ₄; S = diag(1, -1, -1))."""
    p = qn.params(**{**CHANGED, "m_4": 0.0, "I_4x": 0.0, "I_4y": 0.0, "I_4z": 0.0})
    S = np.diag([1.0, -1.0, -1.0])
    for theta, theta_dot in leg_states():
        q = np.zeros(22)
        q[6:9] = S @ theta
        np.testing.assert_allclose(
            qn.mass_matrix(q, p)[6:9, 6:9], S @ qn.advance_mass_matrix(theta, p) @ S, atol=1e-13
        )
        v = np.zeros(22)
        v[6:9] = S @ theta_dot
        np.testing.assert_allclose(
            qn.coriolis(q, v, p)[6:9, 6:9],
            S @ qn.advance_coriolis(theta, theta_dot, p) @ S,
            atol=1e-13,
        )
