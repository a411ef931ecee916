"""One small Opti problem on the hexapod's unicycle, shared by
tests/backends/test_casadi_compiled.py and the CasADi rows of bench/run.py (so both time and
check the same problem)."""

from __future__ import annotations

import casadi as ca


def unicycle_plan(m) -> tuple[ca.Opti, ca.MX, ca.MX]:
    """Minimum effort (u and the side force F_y) on the unicycle of module ``m`` (SX or
    compiled), (0, 0) to (2, 1) m in 4 s, 20 RK4 multiple-shooting intervals, IPOPT with its
    exact Hessian, tol 1e-10. ``(opti, X, U)``, not yet solved."""
    n, h, p = 20, 0.2, m.params()
    opti = ca.Opti()
    X, U = opti.variable(5, n + 1), opti.variable(2, n)
    cost = 0
    for k in range(n):
        x, u = X[:, k], U[:, k]
        k1, f_y = m.unicycle(x, u, p)
        k2 = m.unicycle(x + h / 2 * k1, u, p)[0]
        k3 = m.unicycle(x + h / 2 * k2, u, p)[0]
        k4 = m.unicycle(x + h * k3, u, p)[0]
        opti.subject_to(X[:, k + 1] == x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4))
        cost += ca.sumsqr(u) + f_y**2
    opti.subject_to(X[:, 0] == 0)
    opti.subject_to(X[:, n] == ca.DM([2, 1, 0, 0, 0]))
    opti.minimize(cost)
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes", "tol": 1e-10})
    return opti, X, U
