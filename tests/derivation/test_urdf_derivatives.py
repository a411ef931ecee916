"""Derivatives of the dynamics of URDF robots against Pinocchio and central differences.

``inverse_dynamics_derivatives`` (∂τ/∂q, ∂τ/∂v) and ``forward_dynamics_derivatives`` (∂a/∂q,
∂a/∂v, ∂a/∂τ = M⁻¹) of solo12 and a1 (example-robot-data), every backend, 20 random states:
against Pinocchio 4.1's ``computeRNEADerivatives`` and ``computeABADerivatives`` (its
``Minv`` symmetrised: Pinocchio fills the upper triangle), relative error ≤ 1e-9 (the largest
entry's error over the largest entry of Pinocchio's matrix), with the URDF's parameters and
with a heavier base; against central differences of ``inverse_dynamics`` and
``forward_dynamics`` taken through ``integrate`` (step 1e-6, error ≤ 1e-6 of the matrix's
largest entry: the O(h²) truncation and O(ε/h) round-off are both far below); and
``∂a/∂τ · M = 1``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import call
from test_urdf_pinocchio import heavier_base, pin_model, random_state, to_pin_q
from urdf_robots import BACKENDS, ROBOTS, SYNTHETIC, derived_with_derivatives

STATES = 20
RTOL = 1e-9
FD_STATES = 5
FD_STEP = 1e-6
FD_RTOL = 1e-6


@pytest.fixture(scope="session")
def derived(tmp_path_factory):
    """Each robot derived with its derivatives once a session."""
    return lambda name: derived_with_derivatives(name, tmp_path_factory)


@pytest.fixture(scope="session")
def synthetic(tmp_path_factory):
    """Each synthetic preset derived with its derivatives once a session (every backend)."""
    return lambda name: derived_with_derivatives(name, tmp_path_factory)


def pinocchio_derivatives(model: pin.Model, q, v, a, tau) -> dict[str, np.ndarray]:
    """Pinocchio's RNEA derivatives at (q, v, a) and ABA derivatives at (q, v, tau)."""
    d = model.createData()
    dq, dv, _ = (x.copy() for x in pin.computeRNEADerivatives(model, d, q, v, a))
    d = model.createData()
    pin.computeABADerivatives(model, d, q, v, tau)
    Minv = np.triu(d.Minv) + np.triu(d.Minv, 1).T
    return {
        "dtau_dq": dq,
        "dtau_dv": dv,
        "da_dq": d.ddq_dq.copy(),
        "da_dv": d.ddq_dv.copy(),
        "da_dtau": Minv,
    }


def ours(module, q, v, a, tau, p) -> dict[str, np.ndarray]:
    """The generated derivatives, by output name."""
    dq, dv = call(module, "inverse_dynamics_derivatives", q, v, a, p)
    fq, fv, fi = call(module, "forward_dynamics_derivatives", q, v, tau, p)
    return {"dtau_dq": dq, "dtau_dv": dv, "da_dq": fq, "da_dv": fv, "da_dtau": fi}


def worst_errors(module, model: pin.Model, p, rng, states=None) -> dict[str, float]:
    """The worst relative error of each derivative over STATES random states (``states``:
    ours and Pinocchio's q of each, for robots whose q differ)."""
    worst: dict[str, float] = {}
    for k in range(STATES):
        s = random_state(model, rng) if states is None else states[k]
        qp = s.get("q_pin", s["q"])
        ref = pinocchio_derivatives(model, qp, s["v"], s["a"], s["tau"])
        got = ours(module, s["q"], s["v"], s["a"], s["tau"], p)
        for k, r in ref.items():
            err = float(np.max(np.abs(got[k] - r)) / np.max(np.abs(r)))
            worst[k] = max(worst.get(k, 0.0), err)
    return worst


@pytest.mark.slow
@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", list(ROBOTS))
def test_derivatives_match_pinocchio(derived, name, backend, rng):
    """Every derivative, every backend, 20 random states: relative error ≤ 1e-9."""
    robot = derived(name)
    module = robot.modules[backend]
    worst = worst_errors(module, pin_model(robot), module.default_params(), rng)
    assert len(worst) == 5
    bad = {k: e for k, e in worst.items() if not e <= RTOL}
    assert not bad, f"{name}/{backend}: relative errors above {RTOL}: {bad}"


@pytest.mark.slow
@pytest.mark.parametrize("backend", ("numpy", "c"))
@pytest.mark.parametrize("name", list(ROBOTS))
def test_derivatives_with_heavier_base(derived, name, backend, rng):
    """Changed parameters (base mass and inertia ×3, mass centre moved 2 cm) against
    Pinocchio with the same change, relative error ≤ 1e-9; and they do change the result."""
    robot = derived(name)
    model = pin_model(robot)
    p, heavy = heavier_base(robot, model)
    module = robot.modules[backend]
    worst = worst_errors(module, heavy, p, rng)
    bad = {k: e for k, e in worst.items() if not e <= RTOL}
    assert not bad, f"{name}/{backend} heavier base: relative errors above {RTOL}: {bad}"
    s = random_state(model, rng)
    light = ours(module, s["q"], s["v"], s["a"], s["tau"], module.default_params())
    heavier = ours(module, s["q"], s["v"], s["a"], s["tau"], p)
    assert not np.allclose(light["dtau_dq"], heavier["dtau_dq"])
    assert not np.allclose(light["da_dtau"], heavier["da_dtau"])


def synthetic_states(model: pin.Model, nq: int, floating: bool, rng) -> list[dict]:
    """Random states of a synthetic robot: our q (one angle a joint) and Pinocchio's."""
    out = []
    for _ in range(STATES):
        q = rng.uniform(-np.pi, np.pi, nq)
        if floating:
            q[:3] = rng.normal(size=3)
            q[3:7] = rng.normal(size=4)
            q[3:7] /= np.linalg.norm(q[3:7])
        v, a, tau = (rng.normal(size=model.nv) for _ in range(3))
        out.append({"q": q, "q_pin": to_pin_q(model, q, floating), "v": v, "a": a, "tau": tau})
    return out


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "backend"),
    [(n, b) for n in SYNTHETIC for b in BACKENDS],
)
def test_synthetic_derivatives_match_pinocchio(synthetic, name, backend, rng):
    """Prismatic joints, skew axes, inertial rpy, massless links, continuous joints, a fixed
    base (no tangent-space base rows): every derivative at 20 states, relative error ≤ 1e-9."""
    robot = synthetic(name)
    floating = SYNTHETIC[name] == "floating"
    model = (
        pin.buildModelFromUrdf(str(robot.path), pin.JointModelFreeFlyer())
        if floating
        else pin.buildModelFromUrdf(str(robot.path))
    )
    module = robot.modules[backend]
    states = synthetic_states(model, len(module.Q_NAMES), floating, rng)
    worst = worst_errors(module, model, module.default_params(), rng, states)
    bad = {k: e for k, e in worst.items() if not e <= RTOL}
    assert not bad, f"{name}/{backend}: relative errors above {RTOL}: {bad}"


def _columns(fn, moved, nv: int) -> np.ndarray:
    """``(fn(*moved(h e_k)) - fn(*moved(-h e_k))) / 2h`` for k < nv, as columns."""
    cols = []
    for k in range(nv):
        e = np.zeros(nv)
        e[k] = FD_STEP
        cols.append((fn(*moved(e)) - fn(*moved(-e))) / (2 * FD_STEP))
    return np.array(cols).T


def central_differences(m, q, v, a, tau, p) -> dict[str, np.ndarray]:
    """The five derivatives by central differences of ``inverse_dynamics`` and
    ``forward_dynamics``; q moved through ``integrate`` (``q ⊕ δ``)."""
    nv = len(v)

    def tau_of(qq, vv):
        return call(m, "inverse_dynamics", qq, vv, a, p)

    def acc_of(qq, vv, tt):
        return call(m, "forward_dynamics", qq, vv, tt, p)

    def along_q(e):
        return call(m, "integrate", q, e)

    return {
        "dtau_dq": _columns(tau_of, lambda e: (along_q(e), v), nv),
        "dtau_dv": _columns(tau_of, lambda e: (q, v + e), nv),
        "da_dq": _columns(acc_of, lambda e: (along_q(e), v, tau), nv),
        "da_dv": _columns(acc_of, lambda e: (q, v + e, tau), nv),
        "da_dtau": _columns(acc_of, lambda e: (q, v, tau + e), nv),
    }


@pytest.mark.slow
@pytest.mark.parametrize("name", list(ROBOTS))
def test_derivatives_equal_central_differences(derived, name, rng):
    """∂/∂q through ``integrate`` (the tangent space), ∂/∂v and ∂/∂τ directly, of the NumPy
    backend's ``inverse_dynamics`` and ``forward_dynamics``: error ≤ 1e-6 of the largest entry;
    and ``∂a/∂τ · M(q) = 1`` to 1e-10."""
    robot = derived(name)
    m = robot.modules["numpy"]
    model = pin_model(robot)
    p = m.default_params()
    for _ in range(FD_STATES):
        s = random_state(model, rng)
        q, v, a, tau = s["q"], s["v"], s["a"], s["tau"]
        got = ours(m, q, v, a, tau, p)
        for k, ref in central_differences(m, q, v, a, tau, p).items():
            scale = np.max(np.abs(got[k]))
            np.testing.assert_allclose(got[k], ref, rtol=0, atol=FD_RTOL * scale, err_msg=k)
        M = call(m, "mass_matrix", q, p)
        np.testing.assert_allclose(got["da_dtau"] @ M, np.eye(len(v)), rtol=0, atol=1e-10)
