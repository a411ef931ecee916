"""Accuracy against 50-digit mpmath evaluations of the same sympy expressions (derive.accuracy)."""

from __future__ import annotations

import pytest

from derive.accuracy import measure
from derive.models import MODELS

BOUND_EPS = 256.0  # normwise relative error bound, in units of the double epsilon
# 50-digit evaluation of the quadruped's largest expressions (thousands of operations) takes
# tens of seconds each to prepare: the test covers its smaller functions at 3 points, with the
# whole-robot CRBA mass matrix and RNEA inverse dynamics (0.06 and 0.2 eps at 3 points, about
# 20 s together); `make accuracy` measures them all.
POINTS = {"quadruped": 3}
SKIP = {
    "quadruped": frozenset(
        {
            "coriolis",
            "propelling_T_dot",
            "propelling_mass_matrix",
            "propelling_coriolis",
            "propelling_inverse_dynamics",
            "propelling_forward_dynamics",
            "advance_forward_dynamics",
        }
    )
}


@pytest.mark.parametrize("model", list(MODELS))
def test_every_function_is_accurate_to_a_few_ulp(model):
    """Every generated function stays within 256 ε (normwise) of the 50-digit value at 25
    random points (3 for the quadruped, whose largest functions are left to `make accuracy`).
    Hexapod: the worst is rhs, ~23 ε, from the cancellation of leg forces against gravity
    near a standing equilibrium."""
    rows = measure(model, points=POINTS.get(model, 25), seed=1, skip=SKIP.get(model, frozenset()))
    assert all(r.points > 0 for r in rows), "a function was singular at every point"
    bad = [(r.function, r.max_eps) for r in rows if r.max_eps > BOUND_EPS]
    assert not bad, bad
