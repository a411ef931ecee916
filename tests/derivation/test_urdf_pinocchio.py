"""URDF robots derived by legdyn against Pinocchio loaded from the same file.

solo12 and a1 of example-robot-data (real URDFs nobody here wrote: a1 has rotated origins,
omitted ``<origin>`` elements and many fixed joints) are parsed (yourdfpy), derived
symbolically and generated in NumPy, CasADi and C; every generated function is compared with
Pinocchio 4.1 (``pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())``) at 20 random
states (random unit quaternions, joint angles and rates), norm-wise relative error ≤ 1e-10,
with the URDF's parameters and with a heavier base. Physics checks: M symmetric positive
definite, forward dynamics the inverse of inverse dynamics, the frame Jacobians equal to
central differences of ``frame_positions`` / ``frame_rotations`` through ``integrate``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import call
from urdf_robots import (
    BACKENDS,
    ROBOTS,
    SYNTHETIC,
    derive_robot,
    derived_robot,
    derived_synthetic,
)

STATES = 20
RTOL = 1e-10
FUNCTIONS = (
    "mass_matrix",
    "nonlinear_effects",
    "generalized_gravity",
    "inverse_dynamics",
    "forward_dynamics",
    "frame_positions",
    "frame_rotations",
    "frame_jacobians",
    "frame_drifts",
    "center_of_mass",
    "centroidal_momentum_matrix",
    "kinetic_energy",
    "potential_energy",
    "integrate",
)


@pytest.fixture(scope="session")
def derived(tmp_path_factory):
    """Each robot derived once a session (``derived(name)``; the cache is shared with the
    other URDF test modules)."""
    return lambda name: derived_robot(name, tmp_path_factory)


def pin_model(robot) -> pin.Model:
    model = pin.buildModelFromUrdf(str(robot.path), pin.JointModelFreeFlyer())
    assert all(j.nq == j.nv for j in model.joints[2:]), "continuous joints need a q map"
    return model


def frame_ids(model: pin.Model, names) -> list[int]:
    return [model.getFrameId(n, pin.BODY) for n in names]


def frame_names(robot) -> tuple[str, ...]:
    return robot.spec.frame_names


def oracle(model: pin.Model, ids, q, v, a, tau) -> dict[str, np.ndarray]:
    """Pinocchio's value of every generated function, in the generated shapes."""
    d = model.createData()
    M = pin.crba(model, d, q).copy()
    out = {"mass_matrix": np.triu(M) + np.triu(M, 1).T}
    out["nonlinear_effects"] = pin.nonLinearEffects(model, d, q, v).copy()
    out["generalized_gravity"] = pin.computeGeneralizedGravity(model, d, q).copy()
    out["inverse_dynamics"] = pin.rnea(model, d, q, v, a).copy()
    out["forward_dynamics"] = pin.aba(model, d, q, v, tau).copy()
    pin.framesForwardKinematics(model, d, q)
    out["frame_positions"] = np.array([d.oMf[i].translation for i in ids])
    out["frame_rotations"] = np.vstack([d.oMf[i].rotation for i in ids])
    pin.computeJointJacobians(model, d, q)
    out["frame_jacobians"] = np.vstack(
        [pin.getFrameJacobian(model, d, i, pin.LOCAL_WORLD_ALIGNED) for i in ids]
    )
    pin.forwardKinematics(model, d, q, v, np.zeros(model.nv))
    pin.updateFramePlacements(model, d)
    drifts = []
    for i in ids:
        acc = pin.getFrameClassicalAcceleration(model, d, i, pin.LOCAL_WORLD_ALIGNED)
        drifts.append(np.concatenate([acc.linear, acc.angular]))
    out["frame_drifts"] = np.array(drifts)
    out["center_of_mass"] = pin.centerOfMass(model, d, q).copy()
    out["centroidal_momentum_matrix"] = pin.computeCentroidalMap(model, d, q).copy()
    out["kinetic_energy"] = np.array([pin.computeKineticEnergy(model, d, q, v)])
    out["potential_energy"] = np.array([pin.computePotentialEnergy(model, d, q)])
    out["integrate"] = pin.integrate(model, q, v).copy()
    return out


def random_state(model: pin.Model, rng) -> dict[str, np.ndarray]:
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    q = np.concatenate([rng.normal(size=3), quat, rng.uniform(-np.pi, np.pi, model.nq - 7)])
    return {
        "q": q,
        "v": rng.normal(size=model.nv),
        "a": rng.normal(size=model.nv),
        "tau": rng.normal(size=model.nv),
    }


def generated(module, name: str, args: dict[str, np.ndarray]) -> np.ndarray:
    """One call of a generated function, its inputs picked by name from ``args``."""
    ins = [n for n, _ in module.FUNCTIONS[name]["inputs"]]
    return np.asarray(call(module, name, *(args[n] for n in ins)), dtype=float)


def relative_errors(module, model, ids, params, rng, names=FUNCTIONS) -> dict[str, float]:
    """The worst norm-wise relative error of each function over STATES random states."""
    worst = dict.fromkeys(names, 0.0)
    for _ in range(STATES):
        args = {**random_state(model, rng), "p": params}
        ref = oracle(model, ids, args["q"], args["v"], args["a"], args["tau"])
        for name in names:
            got = generated(module, name, args).reshape(ref[name].shape)
            scale = max(np.max(np.abs(ref[name])), np.finfo(float).tiny)
            worst[name] = max(worst[name], float(np.max(np.abs(got - ref[name])) / scale))
    return worst


@pytest.mark.slow
@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", list(ROBOTS))
def test_every_function_matches_pinocchio(derived, name, backend, rng):
    """Every function, every backend, 20 random states: relative error ≤ 1e-10."""
    robot = derived(name)
    module = robot.modules[backend]
    model = pin_model(robot)
    ids = frame_ids(model, frame_names(robot))
    worst = relative_errors(module, model, ids, module.default_params(), rng)
    bad = {k: e for k, e in worst.items() if not e <= RTOL}
    assert not bad, f"{name}/{backend}: relative errors above {RTOL}: {bad}"


@pytest.mark.slow
@pytest.mark.parametrize("name", list(ROBOTS))
def test_names_and_order_are_pinocchios(derived, name):
    """Q_NAMES / V_NAMES carry the URDF joint names in Pinocchio's order; FRAME_NAMES are
    the leaf links (the four feet among them), each a body frame of Pinocchio's model."""
    robot = derived(name)
    model = pin_model(robot)
    joints = tuple(model.names[2:])
    for module in robot.modules.values():
        assert module.Q_NAMES == ("x", "y", "z", "qx", "qy", "qz", "qw", *joints)
        assert module.V_NAMES == ("vx", "vy", "vz", "wx", "wy", "wz", *joints)
        assert module.FRAME_NAMES == frame_names(robot)
    for frame in frame_names(robot):
        assert model.existFrame(frame, pin.BODY), frame
        assert model.frames[model.getFrameId(frame, pin.BODY)].name == frame
    assert len([f for f in frame_names(robot) if f.lower().endswith("foot")]) == 4


def heavier_base(robot, model: pin.Model, factor: float = 3.0):
    """``p`` and Pinocchio's model with the base's mass and inertia times ``factor`` and its
    mass centre moved by 2 cm in x."""
    module = robot.modules["numpy"]
    base = robot.spec.params[0].name.removeprefix("m_")
    p = module.default_params()
    names = list(module.PARAM_NAMES)
    p[names.index(f"m_{base}")] *= factor
    p[names.index(f"cx_{base}")] += 0.02
    for ij in ("xx", "xy", "xz", "yy", "yz", "zz"):
        p[names.index(f"I{ij}_{base}")] *= factor
    heavy = model.copy()
    old = heavy.inertias[1]
    heavy.inertias[1] = pin.Inertia(
        old.mass * factor, old.lever + np.array([0.02, 0, 0]), old.inertia * factor
    )
    return p, heavy


@pytest.mark.slow
@pytest.mark.parametrize("backend", ("numpy", "c"))
@pytest.mark.parametrize("name", list(ROBOTS))
def test_heavier_base_matches_pinocchio(derived, name, backend, rng):
    """Changed parameters (a heavier base, its mass centre moved) against Pinocchio with the
    same change: the parameters reach every function without re-deriving."""
    robot = derived(name)
    model = pin_model(robot)
    p, heavy = heavier_base(robot, model)
    ids = frame_ids(heavy, frame_names(robot))
    dynamic = tuple(
        f for f in FUNCTIONS if "p" in dict(robot.modules[backend].FUNCTIONS[f]["inputs"])
    )
    worst = relative_errors(robot.modules[backend], heavy, ids, p, rng, dynamic)
    bad = {k: e for k, e in worst.items() if not e <= RTOL}
    assert not bad, f"{name}/{backend} heavier base: relative errors above {RTOL}: {bad}"
    default = robot.modules["numpy"].default_params()
    args = {**random_state(model, rng), "p": default}
    m0 = generated(robot.modules["numpy"], "mass_matrix", args)
    args["p"] = p
    assert not np.allclose(m0, generated(robot.modules["numpy"], "mass_matrix", args))


@pytest.mark.slow
@pytest.mark.parametrize("name", list(ROBOTS))
def test_physics(derived, name, rng):
    """M symmetric positive definite; forward dynamics inverts inverse dynamics; Jacobians
    equal central differences of the frame positions and rotations through integrate."""
    robot = derived(name)
    m = robot.modules["c"]
    model = pin_model(robot)
    p = m.default_params()
    h = 1e-6
    for _ in range(STATES):
        s = random_state(model, rng)
        q, v, tau = s["q"], s["v"], s["tau"]
        M = generated(m, "mass_matrix", {"q": q, "p": p})
        np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-14 * np.abs(M).max())
        assert np.linalg.eigvalsh(M).min() > 0
        a = generated(m, "forward_dynamics", {"q": q, "v": v, "tau": tau, "p": p})
        back = generated(m, "inverse_dynamics", {"q": q, "v": v, "a": a, "p": p})
        np.testing.assert_allclose(back, tau, rtol=0, atol=1e-10 * max(1.0, np.abs(tau).max()))
        nv = model.nv
        J = generated(m, "frame_jacobians", {"q": q}).reshape(-1, 6, nv)
        for k in range(nv):
            e = np.zeros(nv)
            e[k] = h
            qp = generated(m, "integrate", {"q": q, "v": e})
            qm = generated(m, "integrate", {"q": q, "v": -e})
            dp = (
                generated(m, "frame_positions", {"q": qp})
                - generated(m, "frame_positions", {"q": qm})
            ) / (2 * h)
            np.testing.assert_allclose(dp, J[:, :3, k], rtol=0, atol=1e-7)
            Rp = generated(m, "frame_rotations", {"q": qp}).reshape(-1, 3, 3)
            Rm = generated(m, "frame_rotations", {"q": qm}).reshape(-1, 3, 3)
            S = (Rp - Rm) @ np.swapaxes((Rp + Rm) / 2, 1, 2) / (2 * h)  # S(ω_world) + O(h²)
            w = np.stack([S[:, 2, 1], S[:, 0, 2], S[:, 1, 0]], axis=1)
            np.testing.assert_allclose(w, J[:, 3:, k], rtol=0, atol=1e-7)


@pytest.mark.slow
@pytest.mark.parametrize("backend", BACKENDS)
def test_quaternion_is_normalised_and_zero_is_refused(derived, backend, rng):
    """A scaled quaternion gives the unit one's results; a zero one is a ValueError naming q."""
    robot = derived("solo12")
    m = robot.modules[backend]
    model = pin_model(robot)
    s = random_state(model, rng)
    p = m.default_params()
    scaled = s["q"].copy()
    scaled[3:7] *= 2.5
    for fn in ("nonlinear_effects", "frame_positions", "integrate"):
        one = generated(m, fn, {**s, "p": p})
        two = generated(m, fn, {**s, "q": scaled, "p": p})
        np.testing.assert_allclose(two, one, rtol=1e-13, atol=1e-13)
    zero = s["q"].copy()
    zero[3:7] = 0.0
    with pytest.raises(ValueError, match=r"\bq\b"):
        generated(m, "frame_positions", {"q": zero})


@pytest.fixture(scope="session")
def quadruped_urdf(tmp_path_factory):
    """The seed quadruped exported to URDF, imported back through the URDF path."""
    from derive.pipeline import export_urdf

    folder = tmp_path_factory.mktemp("urdf_quadruped")
    path = folder / "quadruped.urdf"
    path.write_text(export_urdf("quadruped", {}), encoding="utf-8")
    return derive_robot(path, "quadruped_urdf", folder)


@pytest.mark.slow
def test_quadruped_round_trip(quadruped_urdf, rng):
    """The seed quadruped's whole-robot functions and its URDF export, imported back, give
    the same M, inverse and forward dynamics and gravity to round-off (the same engine:
    ZYX Euler angles there, a quaternion here, the same base twist)."""
    from scipy.spatial.transform import Rotation

    from generated.numpy import quadruped as seed

    ours = quadruped_urdf.modules["numpy"]
    perm = [list(seed.Q_NAMES).index(n) for n in ours.Q_NAMES[7:]]
    iv = [*range(6), *perm]  # the seed's v index of each URDF v entry
    p_seed, p_urdf = seed.default_params(), ours.default_params()
    for _ in range(STATES):
        qs = np.concatenate(
            [rng.normal(size=3), rng.uniform(-1.2, 1.2, 3), rng.uniform(-np.pi, np.pi, 16)]
        )
        quat = Rotation.from_euler("ZYX", [qs[5], qs[4], qs[3]]).as_quat()  # x, y, z, w
        qu = np.concatenate([qs[:3], quat, qs[perm]])
        v, a, tau = (rng.normal(size=22) for _ in range(3))
        M_seed = seed.mass_matrix(qs, p_seed)[np.ix_(iv, iv)]
        np.testing.assert_allclose(ours.mass_matrix(qu, p_urdf), M_seed, rtol=0, atol=1e-13)
        tau_seed = seed.inverse_dynamics(qs, v, a, p_seed)[iv]
        tau_urdf = ours.inverse_dynamics(qu, v[iv], a[iv], p_urdf)
        np.testing.assert_allclose(tau_urdf, tau_seed, rtol=0, atol=1e-12 * np.abs(tau_seed).max())
        a_seed = seed.forward_dynamics(qs, v, tau, p_seed)[iv]
        a_urdf = ours.forward_dynamics(qu, v[iv], tau[iv], p_urdf)
        np.testing.assert_allclose(a_urdf, a_seed, rtol=0, atol=1e-10 * np.abs(a_seed).max())
        g_seed = -seed.gravity(qs, p_seed)[iv]
        g_urdf = ours.generalized_gravity(qu, p_urdf)
        np.testing.assert_allclose(g_urdf, g_seed, rtol=0, atol=1e-12 * np.abs(g_seed).max())


# --- synthetic robots: prismatic joints, skew axes, inertial rpy, massless links, fixed base --


def to_pin_q(model: pin.Model, q: np.ndarray, floating: bool) -> np.ndarray:
    """Our q (one angle a joint) as Pinocchio's: a continuous joint is ``(cos θ, sin θ)``."""
    out = np.empty(model.nq)
    k = 7 if floating else 0
    if floating:
        out[:7] = q[:7]
    for j in range(2 if floating else 1, model.njoints):
        i, n = model.joints[j].idx_q, model.joints[j].nq
        out[i : i + n] = (np.cos(q[k]), np.sin(q[k])) if n == 2 else q[k]
        k += 1
    return out


@pytest.fixture(scope="session")
def synthetic(tmp_path_factory):
    """Each synthetic preset written to a URDF and derived once a session (the cache is
    shared with the other URDF test modules)."""
    return lambda name: derived_synthetic(name, tmp_path_factory)


@pytest.mark.slow
@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", list(SYNTHETIC))
def test_synthetic_matches_pinocchio(synthetic, name, backend, rng):
    """Prismatic joints, skew axes, inertial rpy, massless links, fixed chains, omitted
    origins, continuous joints (Pinocchio's (cos, sin)), a fixed base: every function at 20
    random states, relative error ≤ 1e-10."""
    robot = synthetic(name)
    floating = SYNTHETIC[name] == "floating"
    model = (
        pin.buildModelFromUrdf(str(robot.path), pin.JointModelFreeFlyer())
        if floating
        else pin.buildModelFromUrdf(str(robot.path))
    )
    module = robot.modules[backend]
    ids = frame_ids(model, frame_names(robot))
    nq = len(module.Q_NAMES)
    p = module.default_params()
    worst = dict.fromkeys(FUNCTIONS, 0.0)
    for _ in range(STATES):
        q = rng.uniform(-np.pi, np.pi, nq)
        if floating:
            q[:3] = rng.normal(size=3)
            q[3:7] = rng.normal(size=4)
            q[3:7] /= np.linalg.norm(q[3:7])
        v, a, tau = (rng.normal(size=model.nv) for _ in range(3))
        ref = oracle(model, ids, to_pin_q(model, q, floating), v, a, tau)
        ref["integrate"] = pin.integrate(model, to_pin_q(model, q, floating), v)
        args = {"q": q, "v": v, "a": a, "tau": tau, "p": p}
        for fn in FUNCTIONS:
            got = generated(module, fn, args)
            if fn == "integrate":
                got = to_pin_q(model, got, floating)
            got = got.reshape(ref[fn].shape)
            scale = max(np.max(np.abs(ref[fn])), np.finfo(float).tiny)
            worst[fn] = max(worst[fn], float(np.max(np.abs(got - ref[fn])) / scale))
    bad = {k: e for k, e in worst.items() if not e <= RTOL}
    assert not bad, f"{name}/{backend}: relative errors above {RTOL}: {bad}"


def test_mimic_joint_is_refused_by_name(tmp_path):
    """A <mimic> joint (not built) is a ValueError naming the joint."""
    from derive.urdf.model import build_model
    from derive.urdf.parse import load
    from derive.urdf.synthetic import preset

    path = tmp_path / "mimic.urdf"
    path.write_text(preset("mimic"), encoding="utf-8")
    tree = load(path)
    joint = next(b.joint for b in tree.bodies if b.mimic is not None)
    with pytest.raises(ValueError, match=f"{joint}.*mimic"):
        build_model(tree)


def test_unknown_frame_is_refused_by_name(tmp_path):
    """An extra frame that is not a link is a ValueError naming it and the file."""
    from derive.urdf.model import build_model
    from derive.urdf.parse import load
    from derive.urdf.synthetic import preset

    path = tmp_path / "arm.urdf"
    path.write_text(preset("fixed_base"), encoding="utf-8")
    with pytest.raises(ValueError, match=r"arm\.urdf.*'no_such_link'"):
        build_model(load(path, base="fixed"), ("no_such_link",))


@pytest.mark.slow
@pytest.mark.parametrize("backend", BACKENDS)
def test_integrate_at_small_rotations(derived, backend, rng):
    """``integrate`` at base rotations |ω| = 0, 1e-9, 1e-5, 1e-3, 0.00999, 0.01001, 0.1 (the
    series branch below |ω| = 0.01, the closed form above) equals Pinocchio's to 1e-14 (norm
    of the difference over that of q); and its Jacobian in v, by CasADi's AD of the generated
    function, is finite at ω = 0 and equals central differences of the NumPy backend (step
    1e-6, error ≤ 1e-8): a solver's q ⊕ v Δt sits at ω = 0."""
    import casadi as ca

    robot = derived("solo12")
    module = robot.modules[backend]
    model = pin_model(robot)
    for norm in (0.0, 1e-9, 1e-5, 1e-3, 0.00999, 0.01001, 0.1):
        state = random_state(model, rng)
        q, v = state["q"], state["v"]
        w = rng.normal(size=3)
        v[3:6] = norm * w / np.linalg.norm(w)
        ref = pin.integrate(model, q, v)
        got = generated(module, "integrate", {"q": q, "v": v})
        assert np.linalg.norm(got - ref) <= 1e-14 * np.linalg.norm(ref), (norm, got - ref)
    if backend != "casadi":
        return
    q = random_state(model, rng)["q"]
    v = np.zeros(model.nv)
    v[:3] = (0.1, -0.2, 0.05)
    vs = ca.SX.sym("v", model.nv)
    jac = ca.Function("J", [vs], [ca.jacobian(module.integrate(q, vs), vs)])
    J = np.array(jac(v))
    assert np.all(np.isfinite(J))
    numpy = robot.modules["numpy"]
    fd = np.empty_like(J)
    for k in range(model.nv):
        e = np.zeros(model.nv)
        e[k] = 1e-6
        fd[:, k] = (numpy.integrate(q, v + e) - numpy.integrate(q, v - e)) / 2e-6
    assert np.max(np.abs(J - fd)) <= 1e-8, np.max(np.abs(J - fd))
