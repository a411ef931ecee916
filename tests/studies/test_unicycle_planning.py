"""Issue 7: plan on the generated CasADi unicycle, execute on the generated 6-DOF C rhs."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from generated.casadi import hexapod as hex_ca
from generated.numpy import hexapod as hex_np
from studies import unicycle_planning as up

P = hex_np.default_params()
GOAL_TOL_M = 0.05  # executed 6-DOF position at t = T against the goal
PATH_TOL_M = 0.05  # executed 6-DOF position against the plan, at every 1 ms step
OPEN_LOOP_TOL = 1e-5  # the same, integrated from the start without resetting at the knots
RESIM_TOL = 1e-6  # knot states vs the NumPy re-simulation with 16 RK4 sub-steps (SI units)


@pytest.fixture(scope="module")
def plans():
    return {c.name: up.plan(c, P) for c in up.default_cases()}


def test_bounds_come_from_the_leg_model():
    fbar, tbar = up.force_bounds(P)
    m, g = P[0], P[4]
    loads = up.static_loads(P)
    for tripod in (up.TRIPOD_A, up.TRIPOD_B):
        idx = list(tripod)
        assert loads[idx].sum() == pytest.approx(m * g)
        # a level tripod at rest: no roll moment from the static loads
        assert (up.hip_y(P)[idx] * loads[idx]).sum() == pytest.approx(0, abs=1e-12)
    assert fbar == pytest.approx(up.MU * m * g)
    b, c = P[hex_np.PARAM_NAMES.index("d_beta")], P[hex_np.PARAM_NAMES.index("d_gamma")]
    assert tbar == pytest.approx(2 * up.MU * m * g * b * c / (b + c))


@pytest.mark.parametrize("phase", [0.1, 0.3, 0.6, 0.95])
@pytest.mark.parametrize("request_", [(20.0, 0.0), (-5.0, 2.0), (8.0, -1.5)])
def test_allocation_gives_the_wrench_in_the_generated_model(phase, request_):
    """Torques from :func:`allocate` produce the requested F_x, τ_z through leg_wrench."""
    eta = np.array([0.0, 0.0, -up.standing_height(P), 0.0, 0.0, 0.3])
    phi, stance = up.gait_legs(phase, P)
    tau, lengths = up.allocate(*request_, eta, phi, stance, None, P)
    wrench = hex_np.leg_wrench(phi, lengths, tau, stance, P)
    assert wrench[0] == pytest.approx(request_[0], abs=1e-9)
    assert wrench[5] == pytest.approx(request_[1], abs=1e-9)
    assert wrench[1] == 0.0


def test_optimiser_converges_and_plan_satisfies_unicycle_dynamics(plans):
    for name, pl in plans.items():
        assert pl.status == "Solve_Succeeded", name
        fine = up.resimulate(pl, substeps=16, p=P)  # NumPy backend, from every knot
        gap = np.abs(fine[:, -1, :] - pl.X[1:]).max()
        assert gap < RESIM_TOL, (name, gap)
        case = pl.case
        np.testing.assert_allclose(pl.X[0], [*case.start, 0, 0], atol=1e-8)
        np.testing.assert_allclose(pl.X[-1], [*case.goal, 0, 0], atol=1e-8)
        fbar, tbar = up.force_bounds(P)
        assert (np.abs(pl.U[:, 0]) / fbar + np.abs(pl.U[:, 1]) / tbar).max() <= 1 + 1e-6
        for j, wp in enumerate(case.waypoints, start=1):
            k = round(j * case.n / (len(case.waypoints) + 1))
            np.testing.assert_allclose(pl.X[k, :2], wp, atol=1e-6)
        if case.obstacle:
            cx, cy, r = case.obstacle
            assert np.hypot(pl.X[:, 0] - cx, pl.X[:, 1] - cy).min() >= r + case.margin - 1e-6


def test_plan_open_loop_resimulation_stays_on_the_knots(plans):
    """One uninterrupted NumPy RK4 run (16 sub-steps an interval) from the start, no resets."""
    for name, pl in plans.items():
        h = pl.case.duration / pl.case.n / 16
        x, worst = pl.X[0].copy(), 0.0
        for k in range(pl.case.n):
            u = pl.U[k]
            for _ in range(16):
                k1 = hex_np.unicycle(x, u, P)[0]
                k2 = hex_np.unicycle(x + h / 2 * k1, u, P)[0]
                k3 = hex_np.unicycle(x + h / 2 * k2, u, P)[0]
                k4 = hex_np.unicycle(x + h * k3, u, P)[0]
                x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            worst = max(worst, float(np.abs(x - pl.X[k + 1]).max()))
        assert worst < OPEN_LOOP_TOL, (name, worst)


def test_problem_calls_the_generated_casadi_unicycle(plans):
    pl = plans["start_to_goal"]
    assert pl.model_function is hex_ca.unicycle
    # the constraint graph: every call node is the generated function, 4 per RK4 interval
    g = ca.Function("g", [pl.opti.x], [pl.opti.g])
    called = [
        g.instruction_MX(k).which_function()
        for k in range(g.n_instructions())
        if g.instruction_id(k) == ca.OP_CALL
    ]
    assert len(called) == 4 * pl.case.n
    reference = hex_ca.unicycle.serialize()
    assert all(fn.serialize() == reference for fn in called)
    # the constraint Jacobian calls the generated function and its forward derivatives only
    jac = ca.Function("jg", [pl.opti.x], [ca.jacobian(pl.opti.g, pl.opti.x)])
    in_jac = [
        jac.instruction_MX(k).which_function()
        for k in range(jac.n_instructions())
        if jac.instruction_id(k) == ca.OP_CALL
    ]
    derivatives = [fn for fn in in_jac if fn.name() != "unicycle"]
    assert derivatives
    for fn in derivatives:
        nfwd = int(fn.name().removeprefix("fwd").removesuffix("_unicycle"))
        assert fn.serialize() == hex_ca.unicycle.forward(nfwd).serialize()


def test_problem_follows_the_generated_function(monkeypatch):
    """Planning with a different function behind ``hex_ca.unicycle`` changes the plan."""
    case = up.replace(up.default_cases()[0], n=24)
    base = up.plan(case, P)
    x, u, p = ca.SX.sym("x", 5), ca.SX.sym("u", 2), ca.SX.sym("p", 21)
    xd, fy = hex_ca.unicycle(x, u, p)
    heavy = ca.Function("unicycle", [x, u, p], [ca.vertcat(xd[:3], xd[3:] / 2), fy])
    monkeypatch.setattr(hex_ca, "unicycle", heavy)
    other = up.plan(case, P)
    assert other.model_function is heavy
    assert np.abs(other.U - base.U).max() > 0.1 * np.abs(base.U).max()


@pytest.mark.parametrize("name", ["start_to_goal", "waypoints_obstacle"])
def test_executed_trajectory_reaches_goal(plans, name):
    pl = plans[name]
    run = up.execute(pl, P)
    err = up.errors(run, pl.case)
    assert err["goal_error_m"] < GOAL_TOL_M, err
    assert err["max_position_error_m"] < PATH_TOL_M, err
    X = run["X"]
    assert np.abs(X[:, 3:5]).max() < 0.1  # roll and pitch stay small
    assert (X[:, 2] < 0).all()  # the body stays above the ground (NED)
    if pl.case.obstacle:
        cx, cy, r = pl.case.obstacle
        assert np.hypot(X[:, 0] - cx, X[:, 1] - cy).min() > r


def test_infeasible_request_reports_failure():
    with pytest.raises(up.PlanningError) as info:
        up.plan(up.infeasible_case(), P)
    assert info.value.status != "Solve_Succeeded"
    assert "infeasible" in str(info.value)
    assert info.value.status in str(info.value)
