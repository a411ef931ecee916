"""Backends agree, finite differences, bad input: the generated hexapod functions."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from conftest import BACKENDS, backend, call

MODEL = "hexapod"


def random_inputs(module, fn, rng, batch=()):
    """Valid random inputs of a function: p = defaults, pose angles well away from |pitch| = 90°."""
    args = []
    for name, shape in module.FUNCTIONS[fn]["inputs"]:
        if name == "p":
            args.append(np.broadcast_to(module.default_params(), batch + shape).copy())
        elif name == "stance":
            args.append(rng.integers(0, 2, batch + shape).astype(float))
        else:
            args.append(rng.uniform(-0.6, 0.6, batch + shape))
    return args


def walking_state(module, rng):
    """A state with every stance leg touching the ground (the contact branch of ``rhs``)."""
    eta = np.array([0.1, -0.2, -0.14, 0.03, -0.02, 0.4]) + rng.uniform(-0.01, 0.01, 6)
    nu = rng.uniform(-0.2, 0.2, 6)
    u = np.concatenate(
        [rng.uniform(-0.3, 0.3, 6), rng.uniform(-1, 1, 6), rng.uniform(-0.5, 0.5, 6), np.ones(6)]
    )
    return np.concatenate([eta, nu]), u


def outputs(module, fn, *args) -> list[np.ndarray]:
    out = call(module, fn, *args)
    return out if isinstance(out, list) else [out]


@pytest.mark.parametrize("fn", list(backend("numpy").FUNCTIONS))
def test_backends_agree_single_and_batched(fn, rng):
    """NumPy, C and CasADi give the same numbers (rel 1e-12) on random inputs, one state and a
    batch of 7 (NumPy vs C; CasADi is called state by state)."""
    mods = {b: backend(b, MODEL) for b in BACKENDS}
    args = random_inputs(mods["numpy"], fn, rng)
    want = outputs(mods["numpy"], fn, *args)
    for b in ("c", "casadi"):
        for g, w in zip(outputs(mods[b], fn, *args), want, strict=True):
            np.testing.assert_allclose(g, w, rtol=1e-12, atol=1e-12, err_msg=f"{b}.{fn}")
    bargs = random_inputs(mods["numpy"], fn, rng, batch=(7,))
    want_b = outputs(mods["numpy"], fn, *bargs)
    for g, w in zip(outputs(mods["c"], fn, *bargs), want_b, strict=True):
        assert g.shape[0] == 7
        np.testing.assert_allclose(g, w, rtol=1e-12, atol=1e-12, err_msg=f"c.{fn} batch")
    for s, w in zip(outputs(mods["numpy"], fn, *[a[3] for a in bargs]), want_b, strict=True):
        np.testing.assert_allclose(s, w[3], rtol=1e-13, atol=1e-13, err_msg="state 3 of batch")


def test_rhs_backends_agree_in_contact(hx_np, hx_c, hx_ca, rng):
    """The contact branch of rhs (legs touching and compressed) agrees across backends."""
    p = hx_np.default_params()
    for _ in range(5):
        x, u = walking_state(hx_np, rng)
        want = hx_np.rhs(x, u, p)
        assert np.abs(want[6:]).max() > 1.0  # the legs do push
        np.testing.assert_allclose(hx_c.rhs(x, u, p), want, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(call(hx_ca, "rhs", x, u, p), want, rtol=1e-12, atol=1e-12)


def test_euler_rate_matrix_against_finite_differences(hx_np, rng):
    """T(Θ) inverts ω = vee(Rᵀ Ṙ) with Ṙ by central differences (h = 1e-6, tol 1e-8)."""
    h = 1e-6
    for _ in range(10):
        eta = rng.uniform(-1.2, 1.2, 6)
        theta_dot = rng.uniform(-1, 1, 3)
        step = np.concatenate([np.zeros(3), theta_dot])
        R = hx_np.rotation_matrix(eta)
        R_dot = (hx_np.rotation_matrix(eta + h * step) - hx_np.rotation_matrix(eta - h * step)) / (
            2 * h
        )
        S = R.T @ R_dot
        np.testing.assert_allclose(S, -S.T, atol=1e-8)
        omega = np.array([S[2, 1], S[0, 2], S[1, 0]])
        np.testing.assert_allclose(hx_np.euler_rate_matrix(eta) @ omega, theta_dot, atol=1e-8)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-14)


def test_kinematics_position_rate_is_R_times_velocity(hx_np, rng):
    """The first rows of J(Θ) ν are R v₁; the last are T ω (eq 3-4)."""
    eta, nu = rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6)
    eta_dot = hx_np.kinematics(eta, nu)
    np.testing.assert_allclose(eta_dot[:3], hx_np.rotation_matrix(eta) @ nu[:3], rtol=1e-14)
    np.testing.assert_allclose(eta_dot[3:], hx_np.euler_rate_matrix(eta) @ nu[3:], rtol=1e-14)


def test_casadi_jacobian_of_rhs_against_central_differences(hx_np, hx_ca, rng):
    """∂f/∂x and ∂f/∂u of the CasADi rhs against central differences of the NumPy rhs
    (h = 1e-6; tolerance 1e-6 relative to the largest entry) at states in contact."""
    jac = hx_ca.rhs.jacobian()  # inputs: x, u, p, out_x_dot; outputs: d x_dot/d (x, u, p)
    p = hx_np.default_params()
    h = 1e-6
    for _ in range(3):
        x, u = walking_state(hx_np, rng)
        res = jac(x=x, u=u, p=p, out_x_dot=np.zeros(12))
        J_x, J_u = res["jac_x_dot_x"].full(), res["jac_x_dot_u"].full()
        for J, z, which in ((J_x, x, 0), (J_u, u, 1)):
            fd = np.empty_like(J)
            for k in range(z.size):
                dz = np.zeros_like(z)
                dz[k] = h
                args_p = [x, u, p]
                args_m = [x, u, p]
                args_p[which] = z + dz
                args_m[which] = z - dz
                fd[:, k] = (hx_np.rhs(*args_p) - hx_np.rhs(*args_m)) / (2 * h)
            scale = max(1.0, np.abs(J).max())
            np.testing.assert_allclose(J, fd, atol=1e-6 * scale)


def test_casadi_functions_are_named_sx_functions(hx_ca):
    """Each CasADi function is a casadi.Function with the documented named inputs/outputs."""
    for fn, sig in hx_ca.FUNCTIONS.items():
        f = getattr(hx_ca, fn)
        assert isinstance(f, ca.Function)
        assert f.name_in() == [n for n, _ in sig["inputs"]]
        assert f.name_out() == [n for n, _ in sig["outputs"]]
        assert f.is_a("SXFunction")


def test_casadi_function_works_in_opti(hx_ca):
    """The generated unicycle can be called on Opti variables (symbolic calls pass through)."""
    opti = ca.Opti()
    x, u = opti.variable(5), opti.variable(2)
    x_dot, _ = hx_ca.unicycle(x, u, hx_ca.default_params())
    assert isinstance(x_dot, ca.MX) and x_dot.shape == (5, 1)


# --- bad input --------------------------------------------------------------------------------
@pytest.mark.parametrize("b", ["numpy", "c"])
def test_wrong_shape_names_the_argument(b):
    m = backend(b)
    with pytest.raises(ValueError, match="nu: expected shape"):
        m.body_dynamics(np.zeros(6), np.zeros(5), np.zeros(6), m.default_params())
    with pytest.raises(ValueError, match="p: expected shape"):
        m.body_dynamics(np.zeros(6), np.zeros(6), np.zeros(6), m.default_params()[:-1])
    with pytest.raises(ValueError, match="batch shapes do not broadcast"):
        m.body_dynamics(np.zeros((2, 6)), np.zeros((3, 6)), np.zeros(6), m.default_params())


@pytest.mark.parametrize("b", BACKENDS)
def test_nan_names_the_argument(b):
    m = backend(b)
    tau = np.zeros(6)
    tau[2] = np.nan
    with pytest.raises(ValueError, match="tau_A: contains NaN or inf"):
        m.body_dynamics(np.zeros(6), np.zeros(6), tau, m.default_params())
    with pytest.raises(ValueError, match="eta: contains NaN or inf"):
        m.kinematics(np.array([0, 0, 0, 0, np.inf, 0.0]), np.zeros(6))


@pytest.mark.parametrize("b", BACKENDS)
@pytest.mark.parametrize("pitch", [np.pi / 2, -np.pi / 2])
def test_gimbal_lock_raises(b, pitch):
    """|pitch| = 90°: T(Θ) is singular; every backend raises ValueError naming the argument."""
    m = backend(b)
    eta = np.array([0, 0, -0.15, 0.1, pitch, 0.3])
    with pytest.raises(ValueError, match=r"pitch \(eta\[4\]\).*singular"):
        m.kinematics(eta, np.ones(6))
    with pytest.raises(ValueError, match=r"pitch \(eta\[4\]\).*singular"):
        m.euler_rate_matrix(eta)
    x = np.concatenate([eta, np.zeros(6)])
    with pytest.raises(ValueError, match=r"pitch \(x\[4\]\).*singular"):
        m.rhs(x, np.zeros(24), m.default_params())


def test_gimbal_lock_in_a_batch_raises(hx_np, hx_c):
    eta = np.zeros((4, 6))
    eta[2, 4] = np.pi / 2
    for m in (hx_np, hx_c):
        with pytest.raises(ValueError, match="singular"):
            m.kinematics(eta, np.ones((4, 6)))


@pytest.mark.parametrize("b", ["numpy", "c"])
def test_non_numeric_input_is_a_type_error(b):
    m = backend(b)
    with pytest.raises(TypeError, match="eta: expected real numbers"):
        m.kinematics(np.zeros(6, dtype=complex), np.zeros(6))
    with pytest.raises(TypeError, match="nu: expected real numbers"):
        m.kinematics(np.zeros(6), ["a"] * 6)


def test_params_overrides(hx_np):
    p = hx_np.params(m=7.5, c_leg=0.0)
    assert p[hx_np.PARAM_NAMES.index("m")] == 7.5
    assert p[hx_np.PARAM_NAMES.index("c_leg")] == 0.0
    with pytest.raises(KeyError, match="unknown parameter 'mass'"):
        hx_np.params(mass=7.5)


def test_functions_table_identical_across_backends():
    tables = [backend(b).FUNCTIONS for b in BACKENDS]
    assert tables[0] == tables[1] == tables[2]
    assert backend("numpy").PARAM_NAMES == backend("c").PARAM_NAMES == backend("casadi").PARAM_NAMES
