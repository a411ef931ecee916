"""Derivatives of the seed quadruped's whole-robot dynamics against central differences.

``inverse_dynamics_derivatives`` (∂τ/∂q, ∂τ/∂v) and ``forward_dynamics_derivatives`` (∂v̇/∂q,
∂v̇/∂v, ∂v̇/∂τ = M⁻¹), every backend, against central differences (step 1e-5) of the NumPy
``inverse_dynamics`` and ``forward_dynamics`` at random states, at the default parameters and
at changed ones: error ≤ 1e-6 of the matrix's largest entry. The step is 1e-5, not 1e-6: the
light hoof joints reach |v̇| ~ 4e4, so the round-off ε |v̇| / h of a 1e-6 step is ~1e-6 of
∂v̇/∂v's largest entry; at 1e-5 the worst seen is ~1e-7 (truncation O(h²) below that).
q's coordinates (ZYX angles) are a vector space: plain partials.
Also ``∂v̇/∂τ · M = 1`` and the backends agree to 1e-12.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import BACKENDS, backend, call

STATES = 5
STEP = 1e-5
RTOL = 1e-6


@pytest.fixture(scope="module")
def quad():
    return {b: backend(b, "quadruped") for b in BACKENDS}


def random_state(rng, n: int):
    q = np.concatenate(
        [rng.normal(size=3), rng.uniform(-1.2, 1.2, 3), rng.uniform(-np.pi, np.pi, n - 6)]
    )
    return q, rng.normal(size=n), rng.normal(size=n), rng.normal(size=n)


def columns(fn, x: np.ndarray) -> np.ndarray:
    """Central differences of ``fn`` at ``x``, one column an entry of x."""
    cols = []
    for k in range(len(x)):
        e = np.zeros(len(x))
        e[k] = STEP
        cols.append((fn(x + e) - fn(x - e)) / (2 * STEP))
    return np.array(cols).T


def central_differences(m, q, v, vdot, tau, p) -> dict[str, np.ndarray]:
    return {
        "dtau_dq": columns(lambda x: m.inverse_dynamics(x, v, vdot, p), q),
        "dtau_dv": columns(lambda x: m.inverse_dynamics(q, x, vdot, p), v),
        "dvdot_dq": columns(lambda x: m.forward_dynamics(x, v, tau, p), q),
        "dvdot_dv": columns(lambda x: m.forward_dynamics(q, x, tau, p), v),
        "dvdot_dtau": columns(lambda x: m.forward_dynamics(q, v, x, p), tau),
    }


def derivatives(m, q, v, vdot, tau, p) -> dict[str, np.ndarray]:
    dq, dv = call(m, "inverse_dynamics_derivatives", q, v, vdot, p)
    fq, fv, fi = call(m, "forward_dynamics_derivatives", q, v, tau, p)
    return {"dtau_dq": dq, "dtau_dv": dv, "dvdot_dq": fq, "dvdot_dv": fv, "dvdot_dtau": fi}


def changed_params(m) -> np.ndarray:
    """The platform three times heavier, the gravity of the Moon."""
    p = m.default_params()
    names = list(m.PARAM_NAMES)
    p[names.index("m_p")] *= 3.0
    p[names.index("g")] = 1.62
    return p


@pytest.mark.slow
@pytest.mark.parametrize("changed", (False, True), ids=("default", "changed"))
def test_derivatives_equal_central_differences(quad, changed, rng):
    """Every derivative against central differences of the NumPy dynamics; the other
    backends equal NumPy's to 1e-12; ∂v̇/∂τ · M = 1 to 1e-10."""
    m = quad["numpy"]
    p = changed_params(m) if changed else m.default_params()
    n = len(m.V_NAMES)
    for _ in range(STATES):
        q, v, vdot, tau = random_state(rng, n)
        got = derivatives(m, q, v, vdot, tau, p)
        for k, ref in central_differences(m, q, v, vdot, tau, p).items():
            scale = np.max(np.abs(got[k]))
            np.testing.assert_allclose(got[k], ref, rtol=0, atol=RTOL * scale, err_msg=k)
        M = m.mass_matrix(q, p)
        np.testing.assert_allclose(got["dvdot_dtau"] @ M, np.eye(n), rtol=0, atol=1e-10)
        for b in ("c", "casadi"):
            other = derivatives(quad[b], q, v, vdot, tau, p)
            for k, x in got.items():
                scale = np.max(np.abs(x))
                np.testing.assert_allclose(other[k], x, rtol=0, atol=1e-12 * scale, err_msg=k)
