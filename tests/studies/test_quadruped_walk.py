"""The quadruped walking-gait study (studies/quadruped_walk.py): IK, the roles of §4.2,
continuity, eq 19 and eq 26, the follower's load, outputs.

Tolerances are stated at each assertion. Angles in rad, lengths in m, torques in N m. The cycle
is sampled with the default 201 samples a step unless a test says otherwise.
"""

from __future__ import annotations

import csv
import itertools
import json

import numpy as np
import pytest

from generated.numpy import quadruped as qn
from studies import quadruped_walk as qw

P = qn.default_params()


def par(name: str) -> float:
    return float(P[qn.PARAM_NAMES.index(name)])


@pytest.fixture(scope="module")
def walk():
    return qw.run()


@pytest.fixture(scope="module")
def fine_walk():
    """2001 samples a step (dt = 0.6 ms) for the difference checks."""
    return qw.run(qw.Gait(samples=2001))


# --- leg kinematics -------------------------------------------------------------------------
def test_ik_round_trip():
    """FK(IK(x)) = x to 1e-12 m on random reachable points of both knee branches, and
    IK(FK(θ)) = θ to 1e-10 rad inside the branch θ₄ ∈ [0.2, 2.5] (knee = +1)."""
    rng = np.random.default_rng(20260521)
    th = np.column_stack(
        [rng.uniform(-0.3, 0.3, 500), rng.uniform(-1.0, 1.0, 500), rng.uniform(0.2, 2.5, 500)]
    )
    x = qw.leg_fk(th, P)
    below = x[:, 2] > 0.05  # the IK's domain: hoof below the hip
    assert below.sum() > 300
    np.testing.assert_allclose(qw.leg_ik(x[below], P, knee=1), th[below], rtol=0, atol=1e-10)
    box = np.column_stack(
        [rng.uniform(-0.2, 0.2, 500), rng.uniform(-0.1, 0.1, 500), rng.uniform(0.25, 0.42, 500)]
    )
    for knee in (1, -1):
        back = qw.leg_ik(box, P, knee=knee)
        assert np.all(knee * back[:, 2] > 0)
        np.testing.assert_allclose(qw.leg_fk(back, P), box, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="reach"):
        qw.leg_ik(np.array([0.1, 0.0, 0.5]), P)  # |x| > l_12 + l_23 = 0.5 m
    with pytest.raises(ValueError, match="below the hip"):
        qw.leg_ik(np.array([0.1, 0.0, -0.2]), P)


def test_fk_is_the_models_geometry():
    """The hoof point of leg_fk lies on the models' lines: knee O₂ = G₂ l₁₂/d₂ and
    O₃ = O₂ + (G₃ - O₂) l₂₃/d₃ with G from the generated advance_centres (eq 29), to 1e-14 m."""
    rng = np.random.default_rng(7)
    th = rng.uniform(-1.2, 1.2, (200, 3))
    G = qn.advance_centres(th, P)
    knee = G[:, 1] * par("l_12") / par("d_2")
    hoof = knee + (G[:, 2] - knee) * par("l_23") / par("d_3")
    np.testing.assert_allclose(qw.leg_fk(th, P), hoof, rtol=0, atol=1e-14)


def test_jacobian_and_rates_against_differences():
    """J against central differences of FK (step 1e-6 rad, tol 1e-8 m/rad); on the analytic
    path x(t) = c + A sin(ω t + φ), θ̇ = J⁻¹ẋ and θ̈ = J⁻¹(ẍ - J̇θ̇) against central differences
    of the closed-form IK: step 1e-4 s for θ̇ (truncation h²/6 |θ'''| < 1e-8, tol 1e-7 rad/s),
    1e-3 s for θ̈ (truncation h²/12 |θ''''| ~ 1e-6, round-off 1e-16/h² ~ 1e-10; tol 1e-4)."""
    rng = np.random.default_rng(3)
    th = np.column_stack(
        [rng.uniform(-0.3, 0.3, 50), rng.uniform(-0.8, 0.4, 50), rng.uniform(0.4, 1.8, 50)]
    )
    J = qw.leg_jacobian(th, P)
    h = 1e-6
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        fd = (qw.leg_fk(th + e, P) - qw.leg_fk(th - e, P)) / (2 * h)
        np.testing.assert_allclose(J[..., k], fd, rtol=0, atol=1e-8)

    c, A = np.array([0.0, 0.0, 0.40]), np.array([0.06, 0.03, 0.04])
    om, ph = np.array([3.0, 5.0, 4.0]), np.array([0.2, 1.0, -0.5])

    def path(t):
        t = np.asarray(t, dtype=float)[:, None]
        arg = om * t + ph
        return c + A * np.sin(arg), A * om * np.cos(arg), -A * om**2 * np.sin(arg)

    t = np.linspace(0.0, 2.0, 101)
    q, qd, qdd = qw.leg_motion(*path(t), P)
    np.testing.assert_allclose(qw.leg_fk(q, P), path(t)[0], rtol=0, atol=1e-12)

    def ik(s):
        return qw.leg_ik(path(s)[0], P)

    h1, h2 = 1e-4, 1e-3
    fd1 = (ik(t + h1) - ik(t - h1)) / (2 * h1)
    fd2 = (ik(t + h2) - 2 * ik(t) + ik(t - h2)) / h2**2
    assert np.abs(qd).max() > 0.5 and np.abs(qdd).max() > 2  # the path does move every joint
    np.testing.assert_allclose(qd, fd1, rtol=0, atol=1e-7)
    np.testing.assert_allclose(qdd, fd2, rtol=0, atol=1e-4)


# --- the planned cycle ----------------------------------------------------------------------
def test_roles_are_the_papers():
    """§4.2: steps 1 and 3 stand on a diagonal pair, 2 and 4 on a lateral pair; in each step
    one leg advances, the next one to advance prepares, the two others support (one front leg
    propelling, one hind leg following); each leg advances once and prepares once a cycle."""
    roles = qw.ROLES
    assert [r.kind for r in roles] == ["diagonal", "lateral", "diagonal", "lateral"]
    assert [r.advancing for r in roles] == ["fr", "hl", "fl", "hr"]
    assert [set(r.support) for r in roles] == [
        {"fl", "hr"},
        {"fr", "hr"},
        {"fr", "hl"},
        {"fl", "hl"},
    ]
    for j, r in enumerate(roles):
        assert r.preparing == roles[(j + 1) % 4].advancing
        assert {r.advancing, r.preparing, *r.support} == set(qw.LEGS)
        assert qw.FRONT[r.propelling] and not qw.FRONT[r.following]
    assert sorted(r.advancing for r in roles) == sorted(qw.LEGS)
    assert sorted(r.preparing for r in roles) == sorted(qw.LEGS)


def test_cycle_structure(walk):
    """20 sequences, five a step in SEQUENCES order, all of a step over the same times (eq 26:
    together); the advancing leg goes from mid-swing (lift above the ground, 1e-12 m) to its
    placing at +stride/4, the preparing leg from its lift-off at -stride/4 to mid-swing; the
    platform advances stride/4 a step and the stride in the cycle (1e-12 m)."""
    segs, g = walk.segments, walk.gait
    assert [(s.step, s.sequence) for s in segs] == [
        (j, seq) for j in range(1, 5) for seq in qw.SEQUENCES
    ]
    for role in qw.ROLES:
        step = walk.step(role.step)
        for seg in step[1:]:
            np.testing.assert_array_equal(seg.t, step[0].t)
        ka, kp = qw.LEGS.index(role.advancing), qw.LEGS.index(role.preparing)
        rel = step[0].rel
        assert g.height - rel[0, ka, 2] == pytest.approx(g.lift, abs=1e-12)
        assert rel[-1, ka] == pytest.approx([g.stride / 4, 0, g.height], abs=1e-12)
        assert rel[0, kp] == pytest.approx([-g.stride / 4, 0, g.height], abs=1e-12)
        assert g.height - rel[-1, kp, 2] == pytest.approx(g.lift, abs=1e-12)
        assert rel[:, [ka, kp], 2].max() <= g.height + 1e-12  # the swings stay off the ground
        body = step[0].body_x
        assert body[-1] - body[0] == pytest.approx(g.stride / 4, abs=1e-12)
        assert step[0].legs == (role.advancing,) and step[1].legs == (role.preparing,)
        assert step[4].legs == role.support
    assert segs[-1].body_x[-1] == pytest.approx(g.stride, abs=1e-12)


def test_fk_of_the_joint_trajectories_is_the_hoof_path(walk):
    """Every leg at every sample: FK(θ) equals the planned hoof point to 1e-12 m."""
    for seg in walk.segments:
        for k in range(4):
            np.testing.assert_allclose(qw.leg_fk(seg.q[:, k, :3], P), seg.rel[:, k], atol=1e-12)


def test_joint_trajectories_continuous(walk):
    """At every step boundary (and from the end of the cycle to its start) the angles of all 16
    leg joints and of the sway agree to 1e-12 rad, and rates and accelerations are 0 on both
    sides to 1e-12 (rest to rest, quintic scaling): the trajectories are C²."""
    firsts = [walk.step(j)[0] for j in range(1, 5)]
    for a, b in [*itertools.pairwise(firsts), (firsts[-1], firsts[0])]:
        np.testing.assert_allclose(a.q[-1], b.q[0], rtol=0, atol=1e-12)
        assert abs(a.sway[-1] - b.sway[0]) < 1e-12
        for arr in (a.qd[-1], a.qdd[-1], b.qd[0], b.qdd[0]):
            assert np.abs(arr).max() < 1e-12
        for arr in (a.sway_d[-1], a.sway_dd[-1], b.sway_d[0], b.sway_dd[0]):
            assert abs(arr) < 1e-12
        assert a.t[-1] == pytest.approx(b.t[0] if b is not firsts[0] else walk.period, abs=1e-12)


def test_rates_are_the_derivatives_of_the_angles(fine_walk):
    """Within every step (2001 samples): the trapezoid of θ̇ over each interval equals Δθ to
    1.5 dt³/12 max|θ'''| + 1e-15 rad (its error bound, θ''' from the differences of θ̈; at most
    1.3e-8 rad here), so no angle jumps; central differences of θ equal θ̇ to 1e-4 rad/s and
    second differences equal θ̈ to 2e-3 rad/s². Same for the sway θ of S, which moves in every
    step (to and from the lateral supports)."""
    moved = 0
    for j in range(1, 5):
        seg = fine_walk.step(j)[0]
        dt = seg.t[1] - seg.t[0]
        for q, qd, qdd in ((seg.q, seg.qd, seg.qdd), (seg.sway, seg.sway_d, seg.sway_dd)):
            trap = (qd[1:] + qd[:-1]) * dt / 2
            jerk = np.abs(np.diff(qdd, axis=0)).max() / dt
            bound = 1.5 * dt**3 / 12 * jerk + 1e-15
            assert bound < 1.3e-8
            np.testing.assert_allclose(np.diff(q, axis=0), trap, rtol=0, atol=bound)
            fd1 = (q[2:] - q[:-2]) / (2 * dt)
            fd2 = (q[2:] - 2 * q[1:-1] + q[:-2]) / dt**2
            np.testing.assert_allclose(fd1, qd[1:-1], rtol=0, atol=1e-4)
            np.testing.assert_allclose(fd2, qdd[1:-1], rtol=0, atol=2e-3)
            moved += np.abs(qd).max() > 0.05
    assert moved == 8


def test_stance_hoofs_do_not_slip_and_stay_flat(walk):
    """The two support legs of each step stand still on the ground: world x (body + hip +
    relative x) constant to 1e-12 m, the hoof parallel to the ground (θ₃ + θ₄ + θ_hoof = 0,
    1e-12) and hip_x at rest (the chain is sagittal)."""
    for role in qw.ROLES:
        seg = walk.step(role.step)[0]
        for leg in role.support:
            k = qw.LEGS.index(leg)
            hip = par("a_hip") * (1 if qw.FRONT[leg] else -1)
            world = seg.body_x + hip + seg.rel[:, k, 0]
            assert np.ptp(world) < 1e-12
            assert np.abs(seg.q[:, k, 1] + seg.q[:, k, 2] + seg.q[:, k, 3]).max() < 1e-12
            assert np.abs(seg.q[:, k, 0]).max() < 1e-12


def test_hoof_orientation_makes_the_hoof_parallel(walk):
    """Hoof orientation starts with the hoof tilted by the leg's swing (0.41 rad, > 0.2) and
    ends parallel to the ground (absolute angle θ₃ + θ₄ + θ_hoof = 0, 1e-12 rad); the generated
    hoof functions are called with that absolute angle (1e-15) and the hoof's own rates."""
    for seg in walk.segments:
        if seg.sequence != "hoof":
            continue
        k = qw.LEGS.index(seg.legs[0])
        absolute = seg.q[:, k, 1] + seg.q[:, k, 2] + seg.q[:, k, 3]
        assert abs(absolute[0]) > 0.2
        assert abs(absolute[-1]) < 1e-12
        np.testing.assert_allclose(seg.theta[:, 0], absolute, rtol=0, atol=1e-15)
        np.testing.assert_array_equal(seg.theta_dot[:, 0], seg.qd[:, k, 3])


# --- dynamics -------------------------------------------------------------------------------
def test_torques_are_eq19(walk):
    """τ = I θ̈ + C θ̇ - τᶠ - τᵍ recomputed from the generated mass_matrix, coriolis, friction
    and gravity of each sequence (eq 19; the documented convention of *_inverse_dynamics), to
    1e-10 N m; and the reported torques have the power of the mechanism's own: Σ τ θ̇ over the
    reported joints (paper convention) = Σ τ_native θ̇_native to 1e-12 W."""
    for seg in walk.segments:
        m, p = seg.mechanism, seg.p
        th, thd, thdd = seg.theta, seg.theta_dot, seg.theta_ddot
        inertia = getattr(qn, f"{m}_mass_matrix")(th, p)
        C = getattr(qn, f"{m}_coriolis")(th, thd, p)
        tau = (
            np.einsum("nij,nj->ni", inertia, thdd)
            + np.einsum("nij,nj->ni", C, thd)
            - getattr(qn, f"{m}_friction")(th, thd, p)
            - getattr(qn, f"{m}_gravity")(th, p)
        )
        np.testing.assert_allclose(seg.tau_native, tau, rtol=0, atol=1e-10)
        rates = np.column_stack([seg.angle(leg, j)[1] for leg, j in seg.joints])
        power = (seg.tau * rates).sum(axis=1)
        native = (seg.tau_native * thd).sum(axis=1)
        np.testing.assert_allclose(power, native, rtol=0, atol=1e-12)


def test_eq26_stacks_the_blocks(walk):
    """Eq 26 per step: τʲ = hʲ θ̈ʲ + Hʲ with hʲ = blkdiag of the five sequences' mass matrices
    (3 + 3 + 1 + 1 + 3 = 11, symmetric, positive definite) equals the stacked per-sequence
    torques to 1e-12 N m; hʲ has no entry outside its blocks."""
    for j in range(1, 5):
        h, _, _, tau = qw.stack_step(walk, j)
        assert h.shape[1:] == (11, 11)
        stacked = np.concatenate([seg.tau_native for seg in walk.step(j)], axis=1)
        np.testing.assert_allclose(tau, stacked, rtol=0, atol=1e-12)
        np.testing.assert_allclose(h, np.swapaxes(h, 1, 2), rtol=0, atol=1e-15)
        assert np.linalg.eigvalsh(h).min() > 0
        mask = np.ones((11, 11), bool)
        at = 0
        for size in (3, 3, 1, 1, 3):
            mask[at : at + size, at : at + size] = False
            at += size
        assert np.abs(h[:, mask]).max() == 0


def _weight_moments(th: np.ndarray) -> np.ndarray:
    """Motor torques holding the advance leg still, from first principles: minus the moments
    of the distal weights m_b g e_z (z down) about each joint axis, G_b from advance_centres."""
    G = qn.advance_centres(th, P)
    w = [par(f"m_{b}") * par("g") * np.array([0, 0, 1.0]) for b in (1, 2, 3)]
    s2, c2 = np.sin(th[0]), np.cos(th[0])
    y_axis = np.array([0.0, c2, s2])  # R_x(θ₂) e_y
    knee = G[1] * par("l_12") / par("d_2")
    hip_x = -sum(np.cross(G[b], w[b])[0] for b in range(3))
    hip_y = -sum(np.cross(G[b], w[b]) @ y_axis for b in (1, 2))
    knee_t = -(np.cross(G[2] - knee, w[2]) @ y_axis)
    return np.array([hip_x, hip_y, knee_t])


def test_static_torques_are_gravity(walk):
    """At rest (θ̇ = θ̈ = 0) the torques are the gravity-holding torques -τᵍ (1e-12 N m): at
    the first and last sample of every sequence of the cycle, and at random advance poses,
    where they also equal the moments of the weights from advance_centres (1e-12 N m). The
    hoof and balancing holds match m₄ g (d₄ₓ cos θ + d₄z sin θ) and -m_s g (a cos θ - b sin θ)."""
    for seg in walk.segments:
        for i in (0, -1):
            assert np.abs(seg.theta_dot[i]).max() == 0 and np.abs(seg.theta_ddot[i]).max() == 0
            grav = -getattr(qn, f"{seg.mechanism}_gravity")(seg.theta[i], P)
            np.testing.assert_allclose(seg.tau_native[i], grav, rtol=0, atol=1e-12)
            np.testing.assert_allclose(seg.tau[i], seg.tau_static[i], rtol=0, atol=1e-12)
            th = seg.theta[i]
            if seg.mechanism == "advance":
                np.testing.assert_allclose(seg.tau[i], _weight_moments(th), atol=1e-12)
            if seg.mechanism == "hoof":
                want = par("m_4") * par("g") * (par("d_4x") * np.cos(th) + par("d_4z") * np.sin(th))
                np.testing.assert_allclose(seg.tau[i], want, rtol=0, atol=1e-12)
            if seg.mechanism == "balance":
                a, b = par("a_s"), par("b_s")
                want = -par("m_s") * par("g") * (a * np.cos(th) - b * np.sin(th))
                np.testing.assert_allclose(seg.tau[i], want, rtol=0, atol=1e-12)
    rng = np.random.default_rng(11)
    for th in rng.uniform(-1.2, 1.2, (20, 3)):
        tau = qn.advance_inverse_dynamics(th, np.zeros(3), np.zeros(3), P)
        np.testing.assert_allclose(tau, _weight_moments(th), rtol=0, atol=1e-12)


def test_propelling_chain_stays_closed_on_both_pairs(walk):
    """Along every propelling sequence the closure f(θ) of the generated chain (eq 12), with
    the step's s_hoof, stays below 1e-12 m and the platform stays level (θ_hoof_i + θ_knee_i +
    θ_hip_i = 0, 1e-12 rad); s_hoof is 2 a_hip - stride/4 on the diagonal pairs and
    2 a_hip + stride/4 on the lateral ones (1e-12 m): the hips and the hoofs have their own
    spacings. With s_hoof = 2 a_hip (one length for both) no step's chain closes
    (|f| > 0.01 m)."""
    for role in qw.ROLES:
        seg = walk.step(role.step)[qw.SEQUENCES.index("propelling")]
        s_hoof = seg.p[qn.PARAM_NAMES.index("s_hoof")]
        sign = -1 if role.kind == "diagonal" else 1
        assert s_hoof == pytest.approx(2 * par("a_hip") + sign * walk.gait.stride / 4, abs=1e-12)
        assert np.abs(qn.propelling_closure(seg.theta, seg.p)).max() < 1e-12
        assert np.abs(seg.theta[:, :3].sum(axis=1)).max() < 1e-12
        assert np.ptp(seg.theta[:, 3]) > 0.05  # the follower really moves with the body
        one_length = qn.params(s_hoof=2 * par("a_hip"))
        assert np.abs(qn.propelling_closure(seg.theta, one_length)).max() > 0.01


def test_follower_carries_only_part_of_its_own_links(walk):
    """The follower is passive (no motor at its hip and knee): a bent, unactuated two-link leg
    pinned at both ends takes no load from the platform, so the ground's force on its hoof
    (propelling_follower_force, λ of eq 10) is upward and below its links' weight (m_2 + m_3) g
    = 14.7 N in every step (measured 5.0-7.2 N, of a chain weight 107.9 N)."""
    own = (par("m_2") + par("m_3")) * par("g")
    for j in range(1, 5):
        load = qw.follower_load(walk, j)
        assert 0 < load["load_min_N"] <= load["load_max_N"] < own
        assert load["chain_weight_N"] == pytest.approx(107.91, abs=1e-9)


def test_whole_robot_mapping_and_neglected_coupling(walk):
    """The whole robot's joints map to the paper's as hip_x = θ₂, hip_y = -θ₃, knee = -θ₄: with
    the hoof massless its static joint torques equal advance's (1e-12 N m) at random poses.
    The coupling that eq 26's blocks neglect for the swinging legs (platform accelerating as
    in propelling) is below 10 % of their peak advance torques (measured 0.067 N m at hip_y,
    5 % of 1.23 N m) and zero at hip_x (the platform moves along x: 1e-12 N m)."""
    p = qn.params(m_4=0.0)
    rng = np.random.default_rng(5)
    for th in rng.uniform(-0.8, 0.8, (5, 4)):
        q = np.zeros(22)
        for leg in qw.LEGS:
            c = qn.Q_NAMES.index(f"{leg}_hip_x")
            q[c : c + 4] = th * qw.URDF_SIGN
        tau = qn.inverse_dynamics(q, np.zeros(22), np.zeros(22), p)
        want = qn.advance_inverse_dynamics(th[:3], np.zeros(3), np.zeros(3), p)
        for leg in qw.LEGS:
            c = qn.Q_NAMES.index(f"{leg}_hip_x")
            np.testing.assert_allclose(tau[c : c + 3] * qw.URDF_SIGN[:3], want, atol=1e-12)
    coupling = qw.base_coupling(walk)
    pk = qw.peaks(walk)
    assert coupling["hip_x"] < 1e-12
    for joint in ("hip_y", "knee"):
        assert 0 < coupling[joint] < 0.1 * pk[("advance", joint)][0]


def test_run_rejects_a_bad_parameter_vector():
    """p of the wrong length is refused with its name and the expected shape."""
    with pytest.raises(ValueError, match=r"p: expected shape \(35,\)"):
        qw.run(qw.Gait(samples=5), np.ones(3))


@pytest.mark.slow
def test_backends_agree():
    """The C backend gives the numpy torques along the cycle to 1e-12 relative, 1e-12 N m."""
    a, b = qw.run(qw.Gait(samples=21)), qw.run(qw.Gait(samples=21), backend="c")
    for sa, sb in zip(a.segments, b.segments, strict=True):
        np.testing.assert_allclose(sb.tau, sa.tau, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(sb.tau_static, sa.tau_static, rtol=1e-12, atol=1e-12)


# --- outputs --------------------------------------------------------------------------------
def test_outputs_written(tmp_path, capsys):
    """main() writes the CSV (header COLUMNS, 44 joint-series x 21 samples, finite numbers),
    a PNG and quadruped_walk.json, and prints the steps and the peak table; the CSV's peaks
    equal peaks() to 1e-6 N m (the CSV has 9 significant digits). The JSON names the roles as
    the model names the legs, with diagonal support in steps 1 and 3 and lateral in 2 and 4,
    and the peak torque per joint (1e-6 N m)."""
    assert qw.main(["--out", str(tmp_path), "--samples", "21"]) == 0
    out = capsys.readouterr().out
    assert "peak |torque|" in out and "propelling" in out and "diagonal" in out
    with (tmp_path / "quadruped_walk_torques.csv").open() as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == qw.COLUMNS
    body = rows[1:]
    assert len(body) == 44 * 21
    values = np.array([[float(v) for v in r[5:]] for r in body])
    assert np.isfinite(values).all()
    assert {(int(r[1]), r[2]) for r in body} == {(j, s) for j in range(1, 5) for s in qw.SEQUENCES}
    walk = qw.run(qw.Gait(samples=21))
    for (seq, joint), (peak, _, _) in qw.peaks(walk).items():
        col = [abs(v[3]) for r, v in zip(body, values, strict=True) if (r[2], r[4]) == (seq, joint)]
        assert max(col) == pytest.approx(peak, abs=1e-6)
    png = (tmp_path / "quadruped_walk_torques.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000
    data = json.loads((tmp_path / "quadruped_walk.json").read_text())
    steps = data["steps"]
    assert [s["step"] for s in steps] == [1, 2, 3, 4]
    assert steps[0]["advancing"] == "fr"
    for s in steps:
        legs = {s["advancing"], s["preparing"], s["propelling"], s["following"]}
        assert legs == set(qw.LEGS) and set(s["support"]) == {s["propelling"], s["following"]}
        sides = {qw.SIDE[leg] for leg in s["support"]}
        assert (len(sides) == 2) == (s["step"] in (1, 3))  # diagonal in steps 1 and 3
    assert sorted(data["peak_torque_Nm"]) == sorted(qw.OUTPUT_JOINTS)
    for joint, entry in data["peak_torque_Nm"].items():
        best = max(v for (_, jn), (v, _, _) in qw.peaks(walk).items() if jn == joint)
        assert entry["torque_Nm"] == pytest.approx(best, abs=1e-6)
