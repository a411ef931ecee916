"""A squat of Solo12 optimised with CasADi Opti on legdyn's generated functions (issue 15).

``python -m studies.solo12_squat`` derives Solo12 (Open Dynamic Robot Initiative) from the
installed example-robot-data through legdyn's own pipeline (parse, build the model with the
four foot frames, derive; cached under ``$LEGDYN_CACHE/urdf``, so a second run reuses it),
optimises a squat on the *generated CasADi functions* of that derivation, checks the optimum
with the *generated C backend* of the same derivation, and writes ``out/solo12_squat.json``
and ``out/solo12_squat.png``.

The problem
-----------
The base rises from a crouch (base height ``crouch`` above the plane of the foot frames) to
``stand`` at mid-time and back, in ``duration`` seconds, all four feet in contact. Direct
transcription on ``N`` intervals of ``dt = duration/N``; at every knot ``k = 0..N`` the
decision variables are ``q_k`` (19: base position, unit quaternion xyzw, 12 joints), ``v_k``
(18), ``a_k`` (18), the joint torques ``τ_k`` (12) and the four feet's contact forces
``f_k`` (4 × 3, world axes). Constraints:

1. **Dynamics** at every knot, with the generated ``inverse_dynamics`` (RNEA) and
   ``frame_jacobians`` (LOCAL_WORLD_ALIGNED, so the linear rows take world-axis forces):
   ``ID(q_k, v_k, a_k) = [0₆; τ_k] + Σᵢ J_i,lin(q_k)ᵀ f_i,k``.
2. **Contact** at every knot, at the position level: the generated ``frame_positions`` of
   the four feet equal their targets at every knot (holonomic constraints, whose multipliers
   the forces ``f`` are). The alternative, ``contact="acceleration"`` (``--contact``), imposes
   ``J_i,lin(q_k) a_k + drift_i,lin(q_k, v_k) = 0`` with the generated ``frame_drifts``
   (``J̇ v``) and fixes the positions at the first knot only; under the Euler step of item 3
   its feet drift by O(dt): 3.0 mm with N = 20 and 1.5 mm with N = 40, measured by the check
   below, over the 1 mm the study asks for (and at N = 20 IPOPT took 214 iterations to reach
   Solved_To_Acceptable_Level, against 17 to Solve_Succeeded), hence the position form by
   default.
3. **Integration**, semi-implicit Euler on the configuration manifold with the generated
   ``integrate``: ``v_{k+1} = v_k + dt a_k``, ``q_{k+1} = integrate(q_k, dt v_{k+1})``.
   **The base is held level**: its angular velocity is 0 at every knot (a constraint; the
   base rows of the dynamics are still met by the contact forces alone), and the angular
   part of the step is passed to ``integrate`` as a constant 0. A choice of the task, not a
   numerical need (``integrate``'s derivatives are finite at ω = 0: its functions of θ are
   Taylor series there): with the base free to rotate IPOPT converged too (N = 40, 113
   iterations, cost 0.785 against 1.259 N² m² s level), to a rocking squat with one foot
   nearly unloaded (least normal force 2e-6 N), where the smooth cone form admits
   |f_xy| / f_z = 49 within IPOPT's tolerance; a user's squat keeps four loaded feet.
4. **Friction cones** (μ = 0.8): ``f_z ≥ 0`` and ``f_x² + f_y² ≤ μ² f_z²``, the exact
   second-order cone written as a smooth quadratic inequality (no pyramid).
5. **Torque limits** ``|τ_j| ≤ s · effort_j``, ``effort_j`` the ``<limit effort>`` of each
   joint from the parsed tree (``s = 1`` by default; the infeasible request lowers it).
6. **Boundary**: at ``k = 0`` the base at ``(0, 0, crouch)`` level and the feet at their
   targets (below the hips, on the plane ``z = 0``); base height ``stand`` at ``k = N/2`` and
   ``crouch`` at ``k = N``; ``v_0 = v_N = 0`` and ``a_N = 0`` (at rest at the end: without it
   the last knot's acceleration and forces are free, a flat direction of the cost along which
   IPOPT wandered for hundreds of iterations); the base never above ``stand`` (minimum torque
   would otherwise lift it towards the straight, singular legs, where the knee torque
   vanishes, and IPOPT stalls there).

Cost: minimum torque ``Σ_k |τ_k|² dt``. IPOPT (A. Wächter, L. T. Biegler, "On the
implementation of an interior-point filter line-search algorithm for large-scale nonlinear
programming", 2006) with its exact Hessian (CasADi's AD through the generated functions).

Warm start: the base height follows ``crouch + (stand - crouch)(1 - cos 2πt/T)/2``, the legs'
inverse kinematics (Newton on the generated NumPy ``frame_positions`` and
``frame_jacobians``) give the joints, finite differences the rates and accelerations, and the
least-norm forces that balance the base rows give ``f`` and ``τ``.

The problem is solved twice: with the SX functions and with ``module.compiled(True)`` (the
same functions compiled by CasADi's C code generation); iterations and time per iteration of
both are recorded. Then an infeasible request (torque limits scaled by ``--infeasible-scale``,
by default 1e-4 of the URDF's 1000 N m, 0.1 N m, which cannot hold the body in the crouch: the
knees need 0.78 N m to hold it still; solved with the compiled functions, the faster path) reports
IPOPT's return status instead of raising.

The independent check
---------------------
Without any CasADi function: at every knot, the C backend's ``inverse_dynamics`` minus
``Σ J_iᵀ f_i`` with the C ``frame_jacobians`` must give the optimised torques on the joint
rows and zero on the base rows (both to 1e-6 N m), and the C ``frame_positions`` of the feet
must stay within 1 mm of their first-knot positions (``check_passed`` in the JSON; the command
exits 1 if a solve or a check fails).
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from derive.urdf.examples import (
    SOLO12,
    SOLO12_FEET,
    CachedRobot,
    compiled_isolated,
    derive_cached,
    example_robot,
)
from derive.urdf.parse import load

TORQUE_TOL = 1e-6  # N m, independent C check of the torques and the base rows
DRIFT_TOL = 1e-3  # m, feet against their first-knot positions (C frame_positions)


@dataclass(frozen=True)
class Squat:
    """Settings of the squat (SI units)."""

    knots: int = 40  # intervals N (N + 1 knots)
    duration: float = 1.0  # s
    crouch: float = 0.18  # m, base height at the start and the end
    stand: float = 0.27  # m, base height at mid-time
    mu: float = 0.8  # friction coefficient of the cones
    effort_scale: float = 1.0  # torque limit = effort_scale * URDF <limit effort>
    contact: str = "position"  # or "acceleration" (module docstring, item 2)
    max_iter: int = 500
    tol: float = 1e-8  # IPOPT's tol

    @property
    def dt(self) -> float:
        return self.duration / self.knots

    @property
    def mid(self) -> int:
        return self.knots // 2


def load_solo12() -> CachedRobot:
    """Solo12 derived by legdyn's pipeline into ``$LEGDYN_CACHE/urdf`` (once per sources)."""
    return derive_cached(example_robot(SOLO12), "solo12", SOLO12_FEET)


def joint_efforts(robot: CachedRobot, joint_names: tuple[str, ...]) -> np.ndarray:
    """The ``<limit effort>`` of each joint (N m), from the parsed tree, in ``joint_names``'
    order; raise if a joint has none."""
    by_joint = {b.joint: b.effort for b in load(robot.urdf).bodies[1:]}
    out = []
    for j in joint_names:
        if by_joint.get(j) is None:
            raise ValueError(f"{robot.urdf.name}: joint {j!r} has no <limit effort>")
        out.append(by_joint[j])
    return np.array(out, dtype=float)


def foot_targets(mod) -> np.ndarray:
    """Feet below the hips on the plane z = 0: the foot frames' xy with the legs straight and
    the base at the origin (``frame_positions`` of the given backend), shape (4, 3)."""
    q = np.zeros(19)
    q[6] = 1.0
    feet = np.array(mod.frame_positions(q), dtype=float)
    feet[:, 2] = 0.0
    return feet


def base_config(height: float, joints: np.ndarray) -> np.ndarray:
    """q with the base level at (0, 0, height) and the given 12 joints."""
    return np.concatenate([[0.0, 0.0, height, 0.0, 0.0, 0.0, 1.0], joints])


def leg_ik(mod, height: float, feet: np.ndarray, guess: np.ndarray, tol: float = 1e-12):
    """The 12 joints that put the feet at ``feet`` with the base level at ``height``.

    Newton's method on ``frame_positions(q) - feet`` with the joint columns of the linear rows
    of ``frame_jacobians`` (LOCAL_WORLD_ALIGNED: world-axis foot velocities per joint rate),
    from ``guess``. Raises if it does not converge in 50 steps.
    """
    th = np.array(guess, dtype=float)
    for _ in range(50):
        q = base_config(height, th)
        r = (np.asarray(mod.frame_positions(q)) - feet).ravel()
        if np.abs(r).max() < tol:
            return th
        J = np.asarray(mod.frame_jacobians(q)).reshape(4, 6, 18)[:, :3, 6:].reshape(12, 12)
        th = th - np.linalg.solve(J, r)
    raise RuntimeError(f"leg inverse kinematics did not converge at base height {height} m")


def warm_start(mod, sq: Squat, feet: np.ndarray) -> dict[str, np.ndarray]:
    """Initial guess (module docstring): q, v, a, f, τ at the N + 1 knots."""
    n, dt = sq.knots, sq.dt
    t = np.arange(n + 1) * dt
    h = sq.crouch + (sq.stand - sq.crouch) * (1 - np.cos(2 * np.pi * t / sq.duration)) / 2
    th = np.array([0.0, 0.8, -1.6] * 2 + [0.0, -0.8, 1.6] * 2)  # example-robot-data "standing"
    Q = np.zeros((n + 1, 19))
    for k in range(n + 1):
        th = leg_ik(mod, h[k], feet, th)
        Q[k] = base_config(h[k], th)
    V = np.zeros((n + 1, 18))
    V[1:, 2] = np.diff(Q[:, 2]) / dt  # base level: world and base axes agree
    V[1:, 6:] = np.diff(Q[:, 7:], axis=0) / dt
    V[-1] = 0.0
    A = np.zeros((n + 1, 18))
    A[:-1] = np.diff(V, axis=0) / dt
    F = np.zeros((n + 1, 4, 3))
    T = np.zeros((n + 1, 12))
    for k in range(n + 1):
        F[k], T[k] = balance(mod, Q[k], V[k], A[k])
    return {"q": Q, "v": V, "a": A, "f": F, "tau": T, "t": t}


def balance(mod, q, v, a) -> tuple[np.ndarray, np.ndarray]:
    """The least-norm foot forces (4, 3) that meet the base rows of ``inverse_dynamics(q, v,
    a) = [0; τ] + Σ J_iᵀ f_i``, and the joint torques τ (12) they leave."""
    tau = np.asarray(mod.inverse_dynamics(q, v, a, mod.default_params()))
    Jl = np.asarray(mod.frame_jacobians(q)).reshape(4, 6, 18)[:, :3, :]  # (4, 3, 18)
    B = Jl.transpose(2, 0, 1).reshape(18, 12)  # Σ J_iᵀ f_i = B f
    f = np.linalg.lstsq(B[:6], tau[:6], rcond=None)[0]
    return f.reshape(4, 3), (tau - B @ f)[6:]


@dataclass
class Result:
    """An Opti solve: status, iteration count, times and the knot values (None if failed)."""

    status: str
    success: bool
    iterations: int
    solve_time_s: float  # wall time of opti.solve()
    eval_time_s: float  # of it, in the functions and derivatives (CasADi's t_wall_nlp_*)
    q: np.ndarray | None = None
    v: np.ndarray | None = None
    a: np.ndarray | None = None
    f: np.ndarray | None = None
    tau: np.ndarray | None = None
    cost: float | None = None

    @property
    def time_per_iteration_s(self) -> float:
        return self.solve_time_s / max(self.iterations, 1)


def solve(
    fns, sq: Squat, feet: np.ndarray, effort: np.ndarray, guess: dict, ipopt: dict | None = None
) -> Result:
    """Build and solve the squat (module docstring) with ``fns``, a CasADi module of solo12
    (the SX one or its ``compiled(True)``), IPOPT options ``ipopt`` over the study's; never
    raises on a solver failure."""
    n, dt = sq.knots, sq.dt
    opti = ca.Opti()
    Q = opti.variable(19, n + 1)
    V = opti.variable(18, n + 1)
    A = opti.variable(18, n + 1)
    T = opti.variable(12, n + 1)
    F = opti.variable(12, n + 1)  # foot i: rows 3i..3i+3, world axes
    P = ca.DM(fns.default_params())
    lim = ca.DM(sq.effort_scale * effort)
    cost = 0
    for k in range(n + 1):
        q, v, a, f = Q[:, k], V[:, k], A[:, k], F[:, k]
        J = fns.frame_jacobians(q)  # (24, 18), [linear; angular] per foot
        if (sq.contact == "position" and k < n) or k == 0:  # at n: implied, as q_n = q_n-1
            opti.subject_to(fns.frame_positions(q) == ca.DM(feet))  # item 2
        if sq.contact == "acceleration":
            drift = fns.frame_drifts(q, v)  # (4, 6), J̇ v [linear, angular] per foot
        jtf = 0
        for i in range(4):
            Jl = J[6 * i : 6 * i + 3, :]
            jtf += Jl.T @ F[3 * i : 3 * i + 3, k]
            if sq.contact == "acceleration" and k < n:  # at n: a_n = 0, v_n = 0 (item 6)
                opti.subject_to(Jl @ a + drift[i, :3].T == 0)
            fx, fy, fz = f[3 * i], f[3 * i + 1], f[3 * i + 2]
            opti.subject_to(fz >= 0)  # item 4
            opti.subject_to(fx**2 + fy**2 <= sq.mu**2 * fz**2)
        tau_id = fns.inverse_dynamics(q, v, a, P)  # item 1
        opti.subject_to(tau_id - jtf == ca.vertcat(ca.DM.zeros(6), T[:, k]))
        opti.subject_to(opti.bounded(-lim, T[:, k], lim))  # item 5
        if k != sq.mid:
            opti.subject_to(Q[2, k] <= sq.stand)  # item 6
        if 0 < k < n:
            opti.subject_to(V[3:6, k] == 0)  # item 3: the base stays level
        cost += dt * ca.sumsqr(T[:, k])
        if k < n:  # item 3: semi-implicit Euler; the angular part of the step is 0
            opti.subject_to(V[:, k + 1] == v + dt * a)
            step = dt * ca.vertcat(V[:3, k + 1], ca.DM.zeros(3), V[6:, k + 1])
            opti.subject_to(Q[:, k + 1] == fns.integrate(q, step))
    opti.subject_to(Q[:7, 0] == ca.DM([0.0, 0.0, sq.crouch, 0.0, 0.0, 0.0, 1.0]))
    opti.subject_to(Q[2, sq.mid] == sq.stand)
    opti.subject_to(Q[2, n] == sq.crouch)
    opti.subject_to(V[:, 0] == 0)
    opti.subject_to(V[:, n] == 0)
    opti.subject_to(A[:, n] == 0)
    opti.minimize(cost)
    opti.set_initial(Q, guess["q"].T)
    opti.set_initial(V, guess["v"].T)
    opti.set_initial(A, guess["a"].T)
    opti.set_initial(T, guess["tau"].T)
    opti.set_initial(F, guess["f"].reshape(n + 1, 12).T)
    opti.solver(
        "ipopt",
        {"print_time": False},
        {"print_level": 0, "sb": "yes", "max_iter": sq.max_iter, "tol": sq.tol, **(ipopt or {})},
    )
    t0 = time.perf_counter()
    try:
        sol = opti.solve()
    except RuntimeError:
        sol = None
    wall = time.perf_counter() - t0
    stats = opti.stats()
    res = Result(
        status=str(stats.get("return_status", "unknown")),
        success=bool(stats.get("success", False)),
        iterations=int(stats.get("iter_count", -1)),
        solve_time_s=wall,
        eval_time_s=float(sum(v for k, v in stats.items() if k.startswith("t_wall_nlp_"))),
    )
    if sol is not None:
        res.q = np.asarray(sol.value(Q)).T
        res.v = np.asarray(sol.value(V)).T
        res.a = np.asarray(sol.value(A)).T
        res.tau = np.asarray(sol.value(T)).T
        res.f = np.asarray(sol.value(F)).T.reshape(n + 1, 4, 3)
        res.cost = float(sol.value(cost))
    return res


def check(c_mod, res: Result) -> dict[str, float]:
    """The independent check with the C backend (module docstring): the largest joint-torque
    residual, the largest base-row residual (N, N m) and the largest foot drift (m)."""
    p = c_mod.default_params()
    tau_id = np.asarray(c_mod.inverse_dynamics(res.q, res.v, res.a, p))  # batch (N + 1, 18)
    J = np.asarray(c_mod.frame_jacobians(res.q)).reshape(-1, 4, 6, 18)[:, :, :3, :]
    jtf = np.einsum("kicn,kic->kn", J, res.f)
    resid = tau_id - jtf
    feet = np.asarray(c_mod.frame_positions(res.q))  # (N + 1, 4, 3)
    return {
        "max_torque_residual_Nm": float(np.abs(resid[:, 6:] - res.tau).max()),
        "max_base_residual": float(np.abs(resid[:, :6]).max()),
        "max_foot_drift_m": float(np.linalg.norm(feet - feet[0], axis=2).max()),
    }


def summary(res: Result, chk: dict | None) -> dict:
    """The JSON entry of one solve."""
    out = {
        "solver_status": res.status,
        "iterations": res.iterations,
        "solve_time_s": res.solve_time_s,
        "function_eval_time_s": res.eval_time_s,
        "time_per_iteration_s": res.time_per_iteration_s,
    }
    if chk is not None:
        out.update(chk)
        out["cost_N2m2s"] = res.cost
        out["check_passed"] = bool(
            chk["max_torque_residual_Nm"] <= TORQUE_TOL
            and chk["max_base_residual"] <= TORQUE_TOL
            and chk["max_foot_drift_m"] <= DRIFT_TOL
        )
    return out


def plot(res: Result, sq: Squat, limits: np.ndarray, names: tuple[str, ...], path: Path) -> None:
    """Base height, joint torques (with the limits, if in view) and normal forces vs time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.arange(sq.knots + 1) * sq.dt
    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    ax = axes[0]
    ax.plot(t, res.q[:, 2], "C0.-")
    ax.axhline(sq.crouch, color="0.6", lw=0.8, ls=":")
    ax.axhline(sq.stand, color="0.6", lw=0.8, ls=":")
    ax.set_ylabel("base height [m]")
    ax.set_title(f"Solo12 squat: N = {sq.knots} intervals, μ = {sq.mu}, IPOPT {res.status}")
    ax = axes[1]
    for j, name in enumerate(names):
        ax.plot(t, res.tau[:, j], f"C{j % 10}", ls="-" if j < 10 else "--", label=name, lw=1)
    peak = np.abs(res.tau).max()
    ax.set_ylim(-1.3 * peak, 1.3 * peak)
    lo, hi = -limits.min(), limits.min()
    if hi < 1.3 * peak:
        ax.axhline(hi, color="k", lw=0.8, ls=":")
        ax.axhline(lo, color="k", lw=0.8, ls=":")
    else:
        ax.text(
            0.01, 0.03, f"torque limits ±{hi:g} N m (URDF <limit effort>), off scale",
            transform=ax.transAxes, fontsize=8,
        )  # fmt: skip
    ax.set_ylabel("joint torque [N m]")
    ax.legend(ncol=4, fontsize=7, loc="upper right")
    ax = axes[2]
    for i, foot in enumerate(SOLO12_FEET):
        ax.plot(t, res.f[:, i, 2], label=foot)
    ax.set_ylabel("normal force [N]")
    ax.set_xlabel("t [s]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run(sq: Squat, out: Path, infeasible_scale: float, infeasible_only: bool = False) -> dict:
    """Derive (or reuse), solve SX and compiled, check with C, solve the infeasible request;
    write the JSON and the figure into ``out`` and return the JSON's content."""
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    robot = load_solo12()
    derive_s = time.perf_counter() - t0
    cas, c_mod, np_mod = robot.modules["casadi"], robot.modules["c"], robot.modules["numpy"]
    joints = tuple(c_mod.Q_NAMES[7:])
    effort = joint_efforts(robot, joints)
    feet = foot_targets(np_mod)
    guess = warm_start(np_mod, sq, feet)
    static_knee = np.abs(balance(np_mod, guess["q"][0], np.zeros(18), np.zeros(18))[1][2::3])
    print(
        f"solo12: {'reused' if robot.cached else 'derived'} {robot.folder} ({derive_s:.1f} s); "
        f"N = {sq.knots}, dt = {sq.dt:.4f} s; static knee torque at the crouch "
        f"{static_knee.max():.3f} N m"
    )
    report: dict = {
        "robot": "Solo12 (Open Dynamic Robot Initiative), example-robot-data solo12.urdf",
        "derivation_folder": str(robot.folder),
        "derivation_reused": robot.cached,
        "knots": sq.knots,
        "knot_points": sq.knots + 1,
        "dt_s": sq.dt,
        "settings": asdict(sq),
        "integration": "semi-implicit Euler: v+ = v + dt a, q+ = integrate(q, dt v+)",
        "contact": sq.contact,
        "friction_cone": "f_z >= 0, f_x^2 + f_y^2 <= mu^2 f_z^2 (exact cone, smooth form)",
        "foot_targets_m": feet.tolist(),
        "joint_names": list(joints),
        "effort_limit_Nm": (sq.effort_scale * effort).tolist(),
        "static_knee_torque_in_crouch_Nm": float(static_knee.max()),
    }
    if not infeasible_only:
        res = solve(cas, sq, feet, effort, guess)
        print(
            f"SX: {res.status}, {res.iterations} iterations, {res.solve_time_s:.2f} s "
            f"({res.time_per_iteration_s * 1e3:.1f} ms/iteration)"
        )
        chk = check(c_mod, res) if res.q is not None else None
        report.update(summary(res, chk))
        t1 = time.perf_counter()
        compiled = compiled_isolated(cas)
        res_c = solve(compiled, sq, feet, effort, guess)
        first_use = time.perf_counter() - t1 - res_c.solve_time_s
        print(
            f"compiled: {res_c.status}, {res_c.iterations} iterations, "
            f"{res_c.solve_time_s:.2f} s ({res_c.time_per_iteration_s * 1e3:.1f} ms/iteration; "
            f"build or cache load and Opti set-up {first_use:.1f} s)"
        )
        chk_c = check(c_mod, res_c) if res_c.q is not None else None
        report["compiled"] = summary(res_c, chk_c)
        report["compiled"]["setup_s"] = first_use
        if res.q is not None:
            peak = np.abs(res.tau).max(axis=0)
            report["peak_torque_Nm"] = dict(zip(joints, peak.tolist(), strict=True))
            report["peak_torque_over_limit"] = float((peak / (sq.effort_scale * effort)).max())
            report["base_height_m"] = {
                "start": float(res.q[0, 2]),
                "mid": float(res.q[sq.mid, 2]),
                "end": float(res.q[-1, 2]),
                "max": float(res.q[:, 2].max()),
            }
            report["min_normal_force_N"] = float(res.f[:, :, 2].min())
            fxy = np.linalg.norm(res.f[:, :, :2], axis=2)
            report["max_friction_ratio"] = float((fxy / np.maximum(res.f[:, :, 2], 1e-12)).max())
            report["sx_vs_compiled_max_torque_diff_Nm"] = (
                float(np.abs(res.tau - res_c.tau).max()) if res_c.tau is not None else None
            )
            plot(res, sq, sq.effort_scale * effort, joints, out / "solo12_squat.png")
            print(
                f"check (C backend): torque residual {chk['max_torque_residual_Nm']:.2e} N m, "
                f"base rows {chk['max_base_residual']:.2e}, foot drift "
                f"{chk['max_foot_drift_m'] * 1e3:.4f} mm; peak |tau| {peak.max():.3f} N m "
                f"(limit {sq.effort_scale * effort.min():g})"
            )
    bad = Squat(**{**asdict(sq), "effort_scale": infeasible_scale})
    res_i = solve(compiled_isolated(cas), bad, feet, effort, guess)  # the faster path
    print(
        f"infeasible request (limits x {infeasible_scale:g} = {infeasible_scale * effort.min():g} "
        f"N m): {res_i.status} after {res_i.iterations} iterations"
    )
    report["infeasible"] = {
        "effort_scale": infeasible_scale,
        "torque_limit_Nm": float(infeasible_scale * effort.min()),
        "solver_status": res_i.status,
        "success": res_i.success,
        "iterations": res_i.iterations,
    }
    path = out / "solo12_squat.json"
    path.write_text(json.dumps(report, indent=2) + "\n")
    print(f"wrote {path}" + ("" if infeasible_only else f" and {out / 'solo12_squat.png'}"))
    return report


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--knots", type=int, default=Squat.knots, help="intervals N")
    parser.add_argument("--duration", type=float, default=Squat.duration, help="s")
    parser.add_argument("--crouch", type=float, default=Squat.crouch, help="base height, m")
    parser.add_argument("--stand", type=float, default=Squat.stand, help="base height, m")
    parser.add_argument("--mu", type=float, default=Squat.mu)
    parser.add_argument("--effort-scale", type=float, default=Squat.effort_scale)
    parser.add_argument("--contact", choices=("position", "acceleration"), default=Squat.contact)
    parser.add_argument("--infeasible-scale", type=float, default=1e-4)
    parser.add_argument("--infeasible-only", action="store_true")
    parser.add_argument("--out", type=Path, default=Path("out"))
    args = parser.parse_args(argv)
    if args.knots < 2:
        parser.error(f"--knots: expected an integer >= 2, got {args.knots}")
    sq = Squat(
        knots=args.knots,
        duration=args.duration,
        crouch=args.crouch,
        stand=args.stand,
        mu=args.mu,
        effort_scale=args.effort_scale,
        contact=args.contact,
    )
    rep = run(sq, args.out, args.infeasible_scale, args.infeasible_only)
    ok = args.infeasible_only or all(
        r.get("solver_status") == "Solve_Succeeded" and r.get("check_passed")
        for r in (rep, rep["compiled"])
    )
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
