"""The whole floating-base quadruped against Pinocchio (an independent rigid-body library).

Pinocchio loads the robot from :func:`derive.models.quadruped.urdf` with a free-flyer root
joint. Its ``v`` is ours (root twist in the root's LOCAL axes, then the joint rates); its ``q``
is ``[x, y, z, quaternion (x, y, z, w), joints]``, the quaternion that of our ZYX Euler angles
``R = Rz(yaw) Ry(pitch) Rx(roll)``. Joints are matched to ``Q_NAMES[6:]`` by name. With
``M v̇ + C v = τ + τᵍ`` and Pinocchio's ``rnea(q, v, a) = M a + C v + g``:

* ``mass_matrix`` = ``crba`` (symmetrised), ``gravity`` = ``-computeGeneralizedGravity``,
* ``inverse_dynamics(q, v, v̇)`` = ``rnea(q, v, v̇)``, ``coriolis(q, v) v`` = ``rnea(q, v, 0) - g``
  = ``computeCoriolisMatrix(q, v) v`` (the C matrices themselves differ in general),
* ``½ vᵀ M v`` = ``computeKineticEnergy``; ``kinematics`` (q̇) = the derivative of
  ``integrate(q, v t)`` at t = 0 (so the Euler-rate map and the LOCAL convention agree).

Tolerances. Both sides are exact formulas evaluated in double precision, so everything is
compared at round-off: ``max |ours - pinocchio| <= RTOL max(1, max |pinocchio|)`` with
``RTOL = 1e-10`` (the errors measured are ≈ 1e-16 to 1e-15 relative). The kinematics check uses
central differences with step ``H = 1e-6`` and is compared at ``FD_TOL = 1e-8`` absolute
(truncation O(H²) ≈ 1e-12, round-off ≈ 1e-16 / H ≈ 1e-10). The total mass is compared at
``1e-12`` relative.

States: ``N_STATES = 20`` from a seeded RNG, joint angles in ±1.2 rad, roll and pitch in
±0.8 rad, yaw in ±π, position in ±1 m, velocities and accelerations in ±2. Checked for the
numpy, C and CasADi backends, at the default parameters, at ``m_p = 3, l_12 = 0.2`` and at a set
changing every parameter the robot uses (unequal principal inertias, so an axis swap shows).
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
from conftest import backend, call, rot_x, rot_y, rot_z
from scipy.spatial.transform import Rotation

from derive.models.quadruped import LEGS, Q_NAMES, urdf

pin = pytest.importorskip("pinocchio")

RTOL = 1e-10
FD_TOL = 1e-8
H = 1e-6
N_STATES = 20
BACKENDS = ("numpy", "c", "casadi")


def _box(m, a, b, c):
    """Principal inertias of a uniform a × b × c box of mass m, as I_x, I_y, I_z."""
    return {
        "x": m * (b * b + c * c) / 12,
        "y": m * (a * a + c * c) / 12,
        "z": m * (a * a + b * b) / 12,
    }


def _body(tag, m, dims):
    return {f"m_{tag}": m, **{f"I_{tag}{k}": val for k, val in _box(m, *dims).items()}}


# Every parameter of the floating-base robot changed; all principal inertias distinct.
ALL_CHANGED = {
    **_body("1", 0.7, (0.06, 0.09, 0.05)),
    **_body("2", 1.3, (0.05, 0.03, 0.22)),
    **_body("3", 0.6, (0.035, 0.025, 0.3)),
    **_body("4", 0.15, (0.09, 0.04, 0.03)),
    **_body("p", 6.5, (0.55, 0.32, 0.12)),
    "d_2": 0.1,
    "l_12": 0.27,
    "d_3": 0.14,
    "l_23": 0.22,
    "d_4x": 0.02,
    "d_4z": -0.015,
    "a_hip": 0.28,
    "b_hip": 0.13,
    "g": 9.80665,
}
PARAM_SETS = {"default": {}, "m_p-l_12": {"m_p": 3.0, "l_12": 0.2}, "all": ALL_CHANGED}
CASES = [(b, name) for name in PARAM_SETS for b in BACKENDS]
CASE_IDS = [f"{b}-{name}" for b, name in CASES]


# --- Pinocchio side ------------------------------------------------------------------------
@cache
def _pin(param_set: str):
    """Pinocchio model and data of the URDF with the set's overrides, gravity -g e_z."""
    model = pin.buildModelFromXML(urdf(**PARAM_SETS[param_set]), pin.JointModelFreeFlyer())
    p = _params(param_set)
    model.gravity.linear = np.array([0.0, 0.0, -p[_index("g")]])
    model.gravity.angular = np.zeros(3)
    return model, model.createData()


@cache
def _order(param_set: str) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio's q and v indices of our q[6:] and v (our v[i] is Pinocchio's v[iv[i]])."""
    model, _ = _pin(param_set)
    iq, iv = [], []
    for name in Q_NAMES[6:]:
        joint = model.joints[model.getJointId(name)]
        assert (joint.nq, joint.nv) == (1, 1), name
        iq.append(joint.idx_q)
        iv.append(joint.idx_v)
    return np.array(iq), np.r_[0:6, iv]


def _rotation(q) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll) of q = [.., roll, pitch, yaw, ..] (intrinsic ZYX)."""
    return Rotation.from_euler("ZYX", [q[5], q[4], q[3]]).as_matrix()


def _pin_q(q, param_set="default") -> np.ndarray:
    iq, _ = _order(param_set)
    out = np.empty(23)
    out[:3] = q[:3]
    out[3:7] = Rotation.from_euler("ZYX", [q[5], q[4], q[3]]).as_quat()  # x, y, z, w
    out[iq] = q[6:]
    return out


def _pin_v(v, param_set="default") -> np.ndarray:
    _, iv = _order(param_set)
    out = np.empty(22)
    out[iv] = v
    return out


def _ours_v(v_pin, param_set="default") -> np.ndarray:
    """A Pinocchio v-indexed vector in our order."""
    return np.asarray(v_pin)[_order(param_set)[1]]


def _ours_m(m_pin, param_set="default") -> np.ndarray:
    iv = _order(param_set)[1]
    return np.asarray(m_pin)[np.ix_(iv, iv)]


# --- our side ------------------------------------------------------------------------------
_NP = backend("numpy", "quadruped")


def _index(name: str) -> int:
    return _NP.PARAM_NAMES.index(name)


@cache
def _params(param_set: str) -> np.ndarray:
    return _NP.params(**PARAM_SETS[param_set])


def _states(n=N_STATES, seed=20261213):
    """(q, v, v̇) with the ranges of the module docstring, the same for every test."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        q = np.concatenate(
            [
                rng.uniform(-1.0, 1.0, 3),
                rng.uniform(-0.8, 0.8, 2),
                rng.uniform(-np.pi, np.pi, 1),
                rng.uniform(-1.2, 1.2, 16),
            ]
        )
        out.append((q, rng.uniform(-2.0, 2.0, 22), rng.uniform(-2.0, 2.0, 22)))
    return out


def _assert_close(ours, ref, what, rtol=RTOL):
    ours, ref = np.asarray(ours, dtype=float), np.asarray(ref, dtype=float)
    assert ours.shape == ref.shape, what
    err = np.abs(ours - ref).max()
    scale = max(1.0, np.abs(ref).max())
    assert err <= rtol * scale, f"{what}: max |ours - pinocchio| = {err:.3e} (scale {scale:.3e})"


# --- tests ---------------------------------------------------------------------------------
@pytest.mark.parametrize("param_set", list(PARAM_SETS))
def test_urdf_model_structure(param_set):
    """nq = 23, nv = 22, the 16 revolute joints are Q_NAMES[6:], total mass as the params."""
    model, data = _pin(param_set)
    assert (model.nq, model.nv) == (23, 22)
    assert model.njoints == 18  # universe, root, 16 joints
    assert model.names[1] == "root_joint"
    assert sorted(model.names[2:]) == sorted(Q_NAMES[6:])
    iq, iv = _order(param_set)
    assert sorted(iq) == list(range(7, 23))
    assert sorted(iv[6:]) == list(range(6, 22))
    p = _params(param_set)
    legs_mass = sum(p[_index(f"m_{t}")] for t in "1234")
    want = p[_index("m_p")] + len(LEGS) * legs_mass  # m_s is the lumped S of eq 33, not a body
    assert pin.computeTotalMass(model, data) == pytest.approx(want, rel=1e-12)
    assert model.gravity.linear == pytest.approx([0.0, 0.0, -p[_index("g")]])


def test_rotation_convention():
    """Pinocchio's quaternion of our Euler angles is Rz(yaw) Ry(pitch) Rx(roll), which is also
    the R of the generated kinematics (q̇[:3] = R v[:3])."""

    for q, _, _ in _states():
        want = rot_z(q[5]) @ rot_y(q[4]) @ rot_x(q[3])
        np.testing.assert_allclose(_rotation(q), want, atol=1e-14)
        x, y, z, w = _pin_q(q)[3:7]
        np.testing.assert_allclose(pin.Quaternion(w, x, y, z).matrix(), want, atol=1e-14)
        columns = [_NP.kinematics(q, np.r_[e, np.zeros(19)])[:3] for e in np.eye(3)]
        np.testing.assert_allclose(np.column_stack(columns), want, atol=1e-14)


@pytest.mark.parametrize(("backend_name", "param_set"), CASES, ids=CASE_IDS)
def test_mass_matrix_equals_crba(backend_name, param_set):
    """mass_matrix(q) = crba(q), upper triangle symmetrised (RTOL of max |M|)."""
    module, p = backend(backend_name, "quadruped"), _params(param_set)
    model, data = _pin(param_set)
    for q, _, _ in _states():
        M = pin.crba(model, data, _pin_q(q, param_set)).copy()
        M = np.triu(M) + np.triu(M, 1).T
        _assert_close(call(module, "mass_matrix", q, p), _ours_m(M, param_set), "mass_matrix")


@pytest.mark.parametrize(("backend_name", "param_set"), CASES, ids=CASE_IDS)
def test_gravity_equals_minus_generalized_gravity(backend_name, param_set):
    """gravity(q) = τᵍ = -g(q) of Pinocchio (RTOL of max |g|)."""
    module, p = backend(backend_name, "quadruped"), _params(param_set)
    model, data = _pin(param_set)
    for q, _, _ in _states():
        g = pin.computeGeneralizedGravity(model, data, _pin_q(q, param_set)).copy()
        _assert_close(call(module, "gravity", q, p), -_ours_v(g, param_set), "gravity")


@pytest.mark.parametrize(("backend_name", "param_set"), CASES, ids=CASE_IDS)
def test_inverse_dynamics_equals_rnea(backend_name, param_set):
    """inverse_dynamics(q, v, v̇) = M v̇ + C v - τᵍ = rnea(q, v, v̇) (RTOL of max |τ|)."""
    module, p = backend(backend_name, "quadruped"), _params(param_set)
    model, data = _pin(param_set)
    for q, v, vdot in _states():
        qp, vp, ap = _pin_q(q, param_set), _pin_v(v, param_set), _pin_v(vdot, param_set)
        tau = pin.rnea(model, data, qp, vp, ap).copy()
        ours = call(module, "inverse_dynamics", q, v, vdot, p)
        _assert_close(ours, _ours_v(tau, param_set), "inverse_dynamics")


@pytest.mark.parametrize(("backend_name", "param_set"), CASES, ids=CASE_IDS)
def test_coriolis_times_v_equals_rnea_velocity_terms(backend_name, param_set):
    """coriolis(q, v) v = rnea(q, v, 0) - g(q) = computeCoriolisMatrix(q, v) v (RTOL)."""
    module, p = backend(backend_name, "quadruped"), _params(param_set)
    model, data = _pin(param_set)
    for q, v, _ in _states():
        qp, vp = _pin_q(q, param_set), _pin_v(v, param_set)
        g = pin.computeGeneralizedGravity(model, data, qp).copy()
        nle = pin.rnea(model, data, qp, vp, np.zeros(22)).copy()
        C_pin = pin.computeCoriolisMatrix(model, data, qp, vp).copy()
        ours = call(module, "coriolis", q, v, p) @ v
        _assert_close(ours, _ours_v(nle - g, param_set), "C v against rnea(q, v, 0) - g")
        _assert_close(ours, _ours_v(C_pin @ vp, param_set), "C v against computeCoriolisMatrix v")


@pytest.mark.parametrize(("backend_name", "param_set"), CASES, ids=CASE_IDS)
def test_kinetic_energy(backend_name, param_set):
    """½ vᵀ M(q) v = computeKineticEnergy(q, v) (RTOL of the energy)."""
    module, p = backend(backend_name, "quadruped"), _params(param_set)
    model, data = _pin(param_set)
    for q, v, _ in _states():
        ours = 0.5 * v @ call(module, "mass_matrix", q, p) @ v
        want = pin.computeKineticEnergy(model, data, _pin_q(q, param_set), _pin_v(v, param_set))
        _assert_close(ours, want, "kinetic energy")


def test_kinematics_equals_derivative_of_integrate():
    """kinematics(q, v) = d/dt q(integrate(q, v t)) at t = 0, central differences (FD_TOL).

    Pinocchio's free-flyer integrate moves the root by the LOCAL twist, so this checks that our
    v is Pinocchio's v and that the Euler-rate map belongs to the ZYX angles.
    """
    model, _ = _pin("default")
    iq, _ = _order("default")

    def back(qp):
        """Our q of a Pinocchio configuration (yaw unwrapped near the caller's)."""
        R = pin.Quaternion(qp[6], *qp[3:6]).matrix()
        yaw, pitch, roll = Rotation.from_matrix(R).as_euler("ZYX")
        return np.r_[qp[:3], roll, pitch, yaw, qp[iq]]

    def wrap(a):
        return (a + np.pi) % (2 * np.pi) - np.pi

    for q, v, _ in _states():
        qp, vp = _pin_q(q), _pin_v(v)
        plus = back(pin.integrate(model, qp, H * vp))
        minus = back(pin.integrate(model, qp, -H * vp))
        diff = plus - minus
        diff[3:6] = wrap(diff[3:6])
        np.testing.assert_allclose(back(qp)[3:6], q[3:6], atol=1e-12)
        np.testing.assert_allclose(_NP.kinematics(q, v), diff / (2 * H), atol=FD_TOL)
