"""Plan on the unicycle (eq 17), execute on the 6-DOF hexapod (issue 7).

``python -m studies.unicycle_planning`` writes ``out/unicycle_planning.{png,csv,json}``.

Frames are the model's (the hexapod report's, Fossen-style): world NED (x north, y east,
z down), body FRD,
yaw ψ positive from x towards y (clockwise seen from above). The figure is a top view: x to the
right, y downwards.

1. **Plan.** ``casadi.Opti``, direct multiple shooting, one RK4 step per interval of the
   *generated* ``generated.casadi.hexapod.unicycle`` function (never a hand-written copy).
   Decision variables: the knot states ``X_k = [x, y, ψ, u, r]`` and the piecewise-constant
   inputs ``U_k = [F_x, τ_z]``. Cost: ``Σ h (F_x²/F̄² + τ_z²/τ̄² + w_y F_y²/F̄²)``, where
   ``F_y = m u r`` is the lateral force that the unicycle's no-side-slip constraint needs (the
   generated function's second output). The 6-DOF legs cannot give it (eq 5 has F_y = 0,
   a slip of eq 17), so the default cases price it heavily (``w_y = 100``: turn where slow); the
   ``*_effort_only`` comparison cases use ``w_y = 0``, the plain minimum-effort plan.
   Constraints: start and goal poses at rest, the RK4 shooting gaps, the
   traction diamond ``|F_x|/F̄ + |τ_z|/τ̄ ≤ 1``, and in the second case two waypoints at fixed
   knots and an obstacle disc kept clear at every knot. IPOPT (``print_level 0``).
   A request that IPOPT does not solve raises :class:`PlanningError` carrying its status.

2. **Bounds** (:func:`force_bounds`). The leg model has no torque limit and no friction: a stance
   leg gives any horizontal force ``F_x,i = -τ_φi/l_i`` (eq 5 at φ = 0). What a leg can give on
   real ground is traction, ``|F_x,i| ≤ μ N_i``, with ``N_i`` its static normal load. The loads
   come from the model's parameters: a level tripod standing still carries ``m g`` with the
   middle leg at ``m g β/(β+γ)`` and the outer two at ``m g γ/(2(β+γ))`` each (eq 9,
   moment balance about x_B). Then ``F̄ = μ Σ N_i = μ m g`` and, since a leg's yaw moment is
   ``-y_i F_x,i`` exactly (the foot offset has no y component), ``τ̄ = μ Σ |y_i| N_i
   = 2 μ m g β γ/(β+γ)``. Both corners are reachable with every leg at its limit, so the
   diamond between them is inside the achievable set. ``μ = 0.5`` is this study's assumption
   (the model has no friction coefficient).

3. **Allocation** (:func:`allocate`). Gait: alternating tripod, ``stance = tripod_stance(phase)``
   (generated). Within a half cycle ``s ∈ [0, 1)`` the stance legs sweep ``φ = φ_s (1 - 2 s)``
   (front to back) and the flight legs recirculate over the top. The gait phase advances at
   ``f_min + |u_ref| / (2 · stride)``, with ``stride = 2 h tan φ_s`` the body travel of one
   stance sweep at standing height ``h``, so that the feet would not slip on real ground.
   Each stance leg gets ``F_x,i = N_i (a + b σ_i)`` with ``σ_i = -sign(y_i)``, with ``a``, ``b``
   solved so that ``Σ F_x,i = F_x`` and ``-Σ y_i F_x,i = τ_z`` (load-proportional thrust plus a
   differential for yaw; within the diamond every leg stays within ``μ N_i``). The motor torque
   that gives that body-frame horizontal force with the leg at angle φ (eq 5,
   ``F_x = -sin φ F_S - cos φ τ_φ/l``) is ``τ_φi = -(l_i/cos φ_i)(F_x,i + sin φ_i F_S,i)``, with
   the leg length from the generated ``leg_lengths`` and ``F_S`` estimated as
   ``max(k(l_0 - l) - c l̇, 0)`` (l̇ by a backward difference, 0 at touchdown), i.e. the torque
   also cancels the spring's fore-aft component.

4. **Tracking controller** (:func:`track`). The 6-DOF legs give no lateral force, so the
   world velocity changes only along the heading (eq 15 with F_y = 0): the body is steered
   like a thrust-vectored point mass. From the unicycle states ``[x, y, ψ, u, r]`` (ν_u, ν_r)
   and the side-slip ν_v of the 6-DOF state: a world acceleration demand
   ``a_d = A_ref + k_p (p_ref - p) + k_d (V_ref - V)``, thrust ``F_x = m a_d · e(ψ)``, and a
   heading PD ``τ_z = I_z(ṙ_ref + k_ψ (ψ_d - ψ) + k_r (r_ref - r))`` towards the thrust line
   of ``a_d``, blended with the planned heading by ``|a_d|²/(|a_d|² + a_0²)`` and at most
   ``MAX_DEV`` from it; clipped to the diamond. Kanayama's unicycle tracker (which ignores the
   side-slip) is kept as :func:`track_kanayama` for comparison.

5. **Execution.** Fixed-step RK4 (1 ms) of the generated C ``rhs`` (12 states, 24 inputs, inputs
   held over a step), from the standing equilibrium found by a short settle.
"""

from __future__ import annotations

import csv
import json
import math
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import casadi as ca
import numpy as np

from generated.c import hexapod as hex_c
from generated.casadi import hexapod as hex_ca
from generated.numpy import hexapod as hex_np

OUT = Path("out")
MU = 0.5  # traction coefficient of the bounds (assumed; the model has no friction)
PHI_SWEEP = 0.2  # rad, half-amplitude of the stance sweep
GAIT_F_MIN = 3.0  # Hz, gait-cycle rate at zero speed
DT = 1e-3  # s, RK4 step of the 6-DOF simulation
SETTLE_S = 0.5  # s, settle on one tripod before the plan starts
W_FY = 100.0  # weight of the lateral (no-side-slip) force F_y = m u r in the planning cost
TRIPOD_A = (0, 3, 4)  # legs 1, 4, 5 (0-based), stance on the first half cycle
TRIPOD_B = (1, 2, 5)  # legs 2, 3, 6

# thrust-vectoring tracker (used): position PD (1/s², 1/s), heading PD (1/s², 1/s), a_0 (m/s²)
KP_POS, KD_POS, K_HEAD, K_RATE, A0 = 6.25, 5.0, 25.0, 10.0, 0.2
MAX_DEV = 1.2  # rad, largest heading deviation from the plan
# Kanayama tracker (comparison only)
K_X, K_Y, K_PSI, K_U, K_R = 1.5, 8.0, 3.0, 6.0, 12.0


class PlanningError(RuntimeError):
    """IPOPT did not solve the planning problem; ``status`` is its return status."""

    def __init__(self, status: str, message: str):
        super().__init__(message)
        self.status = status


# --- parameters, bounds ---------------------------------------------------------------------
def _p(p, name: str) -> float:
    return float(p[hex_np.PARAM_NAMES.index(name)])


def hip_y(p) -> np.ndarray:
    """Lateral hip offsets y_i of legs 1-6 (eq 7)."""
    b, c = _p(p, "d_beta"), _p(p, "d_gamma")
    return np.array([b, -b, c, -c, b, -b])


def static_loads(p) -> np.ndarray:
    """Static normal load N_i of each leg in its tripod (eq 9): middle β/(β+γ), outer γ/2."""
    m, g, b, c = _p(p, "m"), _p(p, "g"), _p(p, "d_beta"), _p(p, "d_gamma")
    middle, outer = m * g * b / (b + c), m * g * c / (2 * (b + c))
    return np.array([outer, outer, middle, middle, outer, outer])


def force_bounds(p, mu: float = MU) -> tuple[float, float]:
    """(F̄, τ̄): the traction limits of a tripod, ``μ m g`` and ``2 μ m g β γ/(β+γ)``."""
    loads, y = static_loads(p), np.abs(hip_y(p))
    tripod = list(TRIPOD_A)
    return float(mu * loads[tripod].sum()), float(mu * (y[tripod] * loads[tripod]).sum())


def standing_height(p) -> float:
    """Hip height h (m) of a level tripod at rest, legs vertical: ``l_0 - N_i/k``.

    With β = γ the three loads of a level body would differ, so the real rest pose rolls a
    little; this is the mean, ``l_0 - m g/(3 k)``.
    """
    return _p(p, "l0_1") - _p(p, "m") * _p(p, "g") / (3 * _p(p, "k_1"))


# --- planning -------------------------------------------------------------------------------
@dataclass
class Case:
    name: str
    start: tuple[float, float, float]  # x, y, ψ (at rest)
    goal: tuple[float, float, float]
    duration: float
    n: int = 60
    waypoints: tuple[tuple[float, float], ...] = ()  # passed at evenly spaced knots
    obstacle: tuple[float, float, float] | None = None  # centre x, y, radius (m)
    margin: float = 0.05
    w_fy: float = W_FY  # weight of F_y² in the cost (0: effort of F_x, τ_z only)


@dataclass
class Plan:
    case: Case
    t: np.ndarray  # (n+1,)
    X: np.ndarray  # (n+1, 5)
    U: np.ndarray  # (n, 2)
    status: str
    solve_time_s: float
    model_function: ca.Function = field(repr=False)
    opti: ca.Opti = field(repr=False)


def rk4_casadi(f: ca.Function, x, u, p, h: float):
    """One RK4 step of the generated unicycle function (first output ẋ)."""
    k1 = f(x, u, p)[0]
    k2 = f(x + h / 2 * k1, u, p)[0]
    k3 = f(x + h / 2 * k2, u, p)[0]
    k4 = f(x + h * k3, u, p)[0]
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def plan(case: Case, p=None, mu: float = MU, max_iter: int = 500) -> Plan:
    """Solve the planning problem of ``case``; raise :class:`PlanningError` if IPOPT fails."""
    p = hex_np.default_params() if p is None else np.asarray(p, float)
    f = hex_ca.unicycle  # the generated casadi.Function
    fbar, tbar = force_bounds(p, mu)
    n, h = case.n, case.duration / case.n
    opti = ca.Opti()
    X = opti.variable(5, n + 1)
    U = opti.variable(2, n)
    P = ca.DM(p)
    cost = 0
    for k in range(n):
        opti.subject_to(X[:, k + 1] == rk4_casadi(f, X[:, k], U[:, k], P, h))
        fy = f(X[:, k], U[:, k], P)[1]
        cost += h * ((U[0, k] / fbar) ** 2 + (U[1, k] / tbar) ** 2 + case.w_fy * (fy / fbar) ** 2)
        # traction diamond |F_x|/F̄ + |τ_z|/τ̄ ≤ 1 as four linear inequalities
        for sx in (-1, 1):
            for st in (-1, 1):
                opti.subject_to(sx * U[0, k] / fbar + st * U[1, k] / tbar <= 1)
    opti.subject_to(X[:, 0] == ca.DM([*case.start, 0, 0]))
    opti.subject_to(X[:, n] == ca.DM([*case.goal, 0, 0]))
    # initial guess: straight lines through the waypoints, heading along them
    pts = np.array([case.start[:2], *case.waypoints, case.goal[:2]])
    seg = np.linspace(0, len(pts) - 1, n + 1)
    guess = np.zeros((5, n + 1))
    for j in range(2):
        guess[j] = np.interp(seg, np.arange(len(pts)), pts[:, j])
    d = np.diff(pts, axis=0)
    guess[2] = np.interp(seg, np.arange(len(pts) - 1) + 0.5, np.arctan2(d[:, 1], d[:, 0]))
    guess[3] = np.linalg.norm(d, axis=1).sum() / case.duration
    opti.set_initial(X, guess)
    for j, wp in enumerate(case.waypoints, start=1):
        k = round(j * n / (len(case.waypoints) + 1))
        opti.subject_to(X[:2, k] == ca.DM(wp))
    if case.obstacle is not None:
        cx, cy, rad = case.obstacle
        for k in range(n + 1):
            opti.subject_to((X[0, k] - cx) ** 2 + (X[1, k] - cy) ** 2 >= (rad + case.margin) ** 2)
    opti.minimize(cost)
    opti.solver(
        "ipopt",
        {"print_time": False},
        {"print_level": 0, "sb": "yes", "max_iter": max_iter, "tol": 1e-8},
    )
    t0 = time.perf_counter()
    try:
        sol = opti.solve()
    except RuntimeError as e:
        status = opti.stats().get("return_status", "unknown")
        raise PlanningError(
            status, f"planning case {case.name!r} failed: IPOPT returned {status!r} ({e})"
        ) from None
    status = opti.stats()["return_status"]
    return Plan(
        case,
        np.linspace(0, case.duration, n + 1),
        np.asarray(sol.value(X)).T,
        np.atleast_2d(np.asarray(sol.value(U)).T),
        status,
        time.perf_counter() - t0,
        f,
        opti,
    )


def resimulate(plan_: Plan, substeps: int, p=None) -> np.ndarray:
    """The plan's inputs (held per interval) integrated with the NumPy ``unicycle`` from each knot.

    Returns the states on the fine grid, shape ``(n, substeps + 1, 5)`` (interval, sub-step).
    All intervals are integrated at once (the generated functions take batches).
    """
    p = hex_np.default_params() if p is None else p
    h = plan_.case.duration / plan_.case.n / substeps
    x = plan_.X[:-1].copy()
    u = plan_.U
    out = [x.copy()]
    for _ in range(substeps):
        k1 = hex_np.unicycle(x, u, p)[0]
        k2 = hex_np.unicycle(x + h / 2 * k1, u, p)[0]
        k3 = hex_np.unicycle(x + h / 2 * k2, u, p)[0]
        k4 = hex_np.unicycle(x + h * k3, u, p)[0]
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(x.copy())
    return np.stack(out, axis=1)


def reference(plan_: Plan, dt: float = DT, p=None) -> dict[str, np.ndarray]:
    """The plan on the simulation grid: states, inputs and their derivatives (ZOH inputs)."""
    p = hex_np.default_params() if p is None else p
    sub = round(plan_.case.duration / plan_.case.n / dt)
    fine = resimulate(plan_, sub, p)
    X = np.concatenate([fine[:, :-1].reshape(-1, 5), plan_.X[-1:]], axis=0)
    U = np.concatenate([np.repeat(plan_.U, sub, axis=0), np.zeros((1, 2))], axis=0)
    t = np.arange(len(X)) * dt
    return {"t": t, "X": X, "U": U}


# --- allocation and control -----------------------------------------------------------------
def gait_legs(phase: float, p) -> tuple[np.ndarray, np.ndarray]:
    """Leg angles φ and stance flags at gait phase ``phase`` (cycles)."""
    stance = hex_c.tripod_stance(np.array([phase]))
    s = (2 * phase) % 1.0  # progress through the current half cycle
    in_stance = PHI_SWEEP * (1 - 2 * s)
    # flight legs recirculate: from -φ_s backwards over the top to +φ_s - 2π in one half cycle
    in_flight = -PHI_SWEEP - (2 * math.pi - 2 * PHI_SWEEP) * s
    phi = np.where(stance > 0.5, in_stance, in_flight)
    return phi, stance


def gait_rates(phase_rate: float, stance: np.ndarray) -> np.ndarray:
    """φ̇ of every leg for a gait phase rate (cycles/s)."""
    return np.where(
        stance > 0.5,
        -4 * PHI_SWEEP * phase_rate,
        -2 * (2 * math.pi - 2 * PHI_SWEEP) * phase_rate,
    )


def leg_shares(F_x: float, tau_z: float, stance: np.ndarray, p) -> np.ndarray:
    """Horizontal body-frame force of each stance leg, ``N_i (a + b σ_i)``; 0 for flight legs."""
    legs = stance > 0.5
    N, y = static_loads(p)[legs], hip_y(p)[legs]
    sig = -np.sign(y)
    A = np.array([[N.sum(), (N * sig).sum()], [-(y * N).sum(), -(y * N * sig).sum()]])
    a, b = np.linalg.solve(A, [F_x, tau_z])
    out = np.zeros(6)
    out[legs] = N * (a + b * sig)
    return out


def allocate(F_x, tau_z, eta, phi, stance, l_prev, p, dt=DT):
    """Motor torques τ_φ for the body-frame forces of :func:`leg_shares` (eq 5 inverted)."""
    fx = leg_shares(F_x, tau_z, stance, p)
    lengths = hex_c.leg_lengths(eta, phi, p)
    k = p[5:11]
    l0 = p[11:17]
    ldot = np.zeros(6) if l_prev is None else (lengths - l_prev) / dt
    ldot = np.where(np.abs(ldot) < 1.0, ldot, 0.0)  # no rate across a touchdown
    fs = np.maximum(k * (l0 - lengths) - p[20] * ldot, 0.0)
    touching = (stance > 0.5) & (np.cos(phi) > 0) & (lengths > 0) & (lengths < l0)
    fs = np.where(touching, fs, 0.0)
    tau = -(lengths / np.cos(phi)) * (fx + np.sin(phi) * fs)
    return np.where(touching, tau, 0.0), lengths


def clip_diamond(F_x: float, tau_z: float, fbar: float, tbar: float) -> tuple[float, float]:
    """Scale (F_x, τ_z) back onto |F_x|/F̄ + |τ_z|/τ̄ ≤ 1 if outside."""
    s = abs(F_x) / fbar + abs(tau_z) / tbar
    return (F_x / s, tau_z / s) if s > 1 else (F_x, tau_z)


def wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def track_kanayama(xu: np.ndarray, ref_x: np.ndarray, ref_u: np.ndarray, p) -> tuple[float, float]:
    """Kanayama tracking + dynamic extension on the unicycle state ``xu = [x, y, ψ, u, r]``.

    Kept for comparison: it assumes no side-slip and, on the 6-DOF model, loses the path.
    """
    m, Iz = _p(p, "m"), _p(p, "I_z")
    x, y, psi, u, r = xu
    xr, yr, psir, ur, rr = ref_x
    c, s = math.cos(psi), math.sin(psi)
    ex = c * (xr - x) + s * (yr - y)
    ey = -s * (xr - x) + c * (yr - y)
    epsi = float(wrap(psir - psi))
    u_c = ur * math.cos(epsi) + K_X * ex
    r_c = rr + ur * K_Y * ey + K_PSI * math.sin(epsi)
    return m * (ref_u[0] / m + K_U * (u_c - u)), Iz * (ref_u[1] / Iz + K_R * (r_c - r))


def track(xu: np.ndarray, v: float, ref_x: np.ndarray, ref_u: np.ndarray, p) -> tuple[float, float]:
    """Thrust vectoring by heading: the tracker used for execution.

    On the 6-DOF model the legs give no lateral force (F_y = 0, eq 5), so the world-frame
    velocity changes only along the heading, ``m V̇ = F_x e(ψ)`` (eq 15 with F_y = 0). The
    tracker asks for a world acceleration ``a_d = A_ref + k_p (p_ref - p) + k_d (V_ref - V)``
    (``A_ref = u̇ e(ψ_ref) + u r e⊥(ψ_ref)`` of the plan, ``V = R(ψ)[u, v]``), thrusts its
    projection on the heading, ``F_x = m a_d · e(ψ)``, and turns the heading towards the thrust
    line of ``a_d`` (the one of its two directions nearer ψ_ref), weighted by
    ``w = |a_d|²/(|a_d|² + a_0²)`` so that small demands leave the planned heading:
    ``τ_z = I_z(ṙ_ref + k_ψ (ψ_d - ψ) + k_r (r_ref - r))``. State used: x, y, ψ, u, r and the
    side-slip v.
    """
    m, Iz = _p(p, "m"), _p(p, "I_z")
    x, y, psi, u, r = xu
    xr, yr, psir, ur, rr = ref_x
    er, el = np.array([math.cos(psir), math.sin(psir)]), np.array([-math.sin(psir), math.cos(psir)])
    A_ref = ref_u[0] / m * er + ur * rr * el
    e_h = np.array([math.cos(psi), math.sin(psi)])
    V = u * e_h + v * np.array([-math.sin(psi), math.cos(psi)])
    a_d = A_ref + KP_POS * (np.array([xr - x, yr - y])) + KD_POS * (ur * er - V)
    line = math.atan2(a_d[1], a_d[0])
    # the direction of the thrust line nearer the present heading (hysteresis, no flip-flop)
    near = float(wrap(line - psi))
    near = near - math.copysign(math.pi, near) if abs(near) > math.pi / 2 else near
    dev = float(np.clip(wrap(psi + near - psir), -MAX_DEV, MAX_DEV))
    a2 = float(a_d @ a_d)
    psi_d = psir + a2 / (a2 + A0**2) * dev
    F_x = m * float(a_d @ e_h)
    tau_z = Iz * (ref_u[1] / Iz + K_HEAD * float(wrap(psi_d - psi)) + K_RATE * (rr - r))
    return F_x, tau_z


# --- execution ------------------------------------------------------------------------------
def _rk4_rhs(x, u, p, dt):
    k1 = hex_c.rhs(x, u, p)
    k2 = hex_c.rhs(x + dt / 2 * k1, u, p)
    k3 = hex_c.rhs(x + dt / 2 * k2, u, p)
    k4 = hex_c.rhs(x + dt * k3, u, p)
    return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def settle(p, start, seconds: float = SETTLE_S, dt: float = DT) -> np.ndarray:
    """Stand on tripod A (phase 0, legs at +φ_s) at rest until the bounce has died out."""
    x = np.zeros(12)
    x[:2], x[5] = start[:2], start[2]
    x[2] = -standing_height(p)
    phi, stance = gait_legs(0.0, p)
    u = np.concatenate([phi, np.zeros(6), np.zeros(6), stance])
    l_prev = None
    for _ in range(round(seconds / dt)):
        tau, l_prev = allocate(0.0, 0.0, x[:6], phi, stance, l_prev, p, dt)
        u[12:18] = tau
        x = _rk4_rhs(x, u, p, dt)
    x[:2], x[5] = start[:2], start[2]  # the settle may drift a little: start from the pose
    x[6:8] = 0.0
    x[11] = 0.0
    return x


def execute(plan_: Plan, p=None, dt: float = DT, controller: str = "vector") -> dict:
    """Run the plan on the 12-state C ``rhs`` with the tripod allocation and the tracker."""
    p = hex_np.default_params() if p is None else p
    ref = reference(plan_, dt, p)
    fbar, tbar = force_bounds(p)
    stride = 2 * standing_height(p) * math.tan(PHI_SWEEP)
    x = settle(p, plan_.case.start, dt=dt)
    steps = len(ref["t"])
    X = np.zeros((steps, 12))
    cmd = np.zeros((steps, 2))
    stance_log = np.zeros((steps, 6))
    phase, l_prev = 0.0, None
    u24 = np.zeros(24)
    for i in range(steps):
        X[i] = x
        xu = x[[0, 1, 5, 6, 11]]
        if controller == "vector":
            F_x, tau_z = track(xu, x[7], ref["X"][i], ref["U"][i], p)
        elif controller == "kanayama":
            F_x, tau_z = track_kanayama(xu, ref["X"][i], ref["U"][i], p)
        else:  # open loop: the planned inputs
            F_x, tau_z = ref["U"][i]
        F_x, tau_z = clip_diamond(F_x, tau_z, fbar, tbar)
        cmd[i] = F_x, tau_z
        rate = GAIT_F_MIN + abs(ref["X"][i, 3]) / (2 * stride)
        phi, stance = gait_legs(phase, p)
        tau, l_prev = allocate(F_x, tau_z, x[:6], phi, stance, l_prev, p, dt)
        u24[:6], u24[6:12], u24[12:18], u24[18:] = phi, gait_rates(rate, stance), tau, stance
        stance_log[i] = stance
        if i < steps - 1:
            x = _rk4_rhs(x, u24, p, dt)
            phase += rate * dt
    return {"t": ref["t"], "X": X, "cmd": cmd, "stance": stance_log, "ref": ref}


def errors(run: dict, case: Case) -> dict:
    """Errors of the executed trajectory against the plan and at the goal."""
    X, R = run["X"], run["ref"]["X"]
    dpos = np.linalg.norm(X[:, :2] - R[:, :2], axis=1)
    dpsi = np.abs(wrap(X[:, 5] - R[:, 2]))
    return {
        "goal_error_m": float(np.linalg.norm(X[-1, :2] - np.array(case.goal[:2]))),
        "max_position_error_m": float(dpos.max()),
        "rms_position_error_m": float(np.sqrt(np.mean(dpos**2))),
        "max_heading_error_rad": float(dpsi.max()),
    }


# --- the study ------------------------------------------------------------------------------
def default_cases() -> list[Case]:
    return [
        Case("start_to_goal", (0.0, 0.0, 0.0), (2.0, 1.0, 0.0), duration=8.0, n=64),
        Case(
            "waypoints_obstacle",
            (0.0, 0.0, 0.0),
            (3.0, 0.0, 0.0),
            duration=12.0,
            n=72,
            waypoints=((1.0, 0.55), (2.0, 0.55)),
            obstacle=(1.5, 0.0, 0.35),
        ),
    ]


def comparison_cases() -> list[Case]:
    """The default cases planned for effort only (``w_fy = 0``), the plain eq 17 plan."""
    return [replace(c, name=f"{c.name}_effort_only", w_fy=0.0) for c in default_cases()]


def infeasible_case() -> Case:
    """40 m in 4 s: bang-bang at F̄/m ≈ 4.9 m/s² reaches at most F̄ T²/(4 m) ≈ 19.6 m."""
    return Case("infeasible", (0.0, 0.0, 0.0), (40.0, 0.0, 0.0), duration=4.0, n=20)


def _plot(results, path: Path, extra=()) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(
        4, len(results), figsize=(6.5 * len(results), 12), squeeze=False,
        gridspec_kw={"height_ratios": [3, 1.2, 1.2, 0.8]},
    )  # fmt: skip
    for col, (pl, run) in enumerate(results):
        t, X, R = run["t"], run["X"], run["ref"]["X"]
        ax = axes[0, col]
        ax.plot(R[:, 0], R[:, 1], "C0-", label="plan (unicycle, eq 17)")
        ax.plot(X[:, 0], X[:, 1], "C3--", label="executed (6-DOF rhs, C)")
        ax.plot(pl.X[:, 0], pl.X[:, 1], "C0.", ms=3)
        for pl2, run2 in extra:
            if pl2.case.name.startswith(pl.case.name):
                ax.plot(
                    *run2["ref"]["X"][:, :2].T, "C0-", lw=0.8, alpha=0.4, label="plan, w_fy = 0"
                )
                ax.plot(*run2["X"][:, :2].T, "C3:", lw=0.8, alpha=0.6, label="executed, w_fy = 0")
        for wp in pl.case.waypoints:
            ax.plot(*wp, "kx", ms=9)
        ax.plot(*pl.case.goal[:2], "k*", ms=12)
        if pl.case.obstacle:
            cx, cy, rad = pl.case.obstacle
            ax.add_patch(plt.Circle((cx, cy), rad, color="0.7"))
        ax.set_aspect("equal")
        ax.invert_yaxis()  # NED top view: y (east) downwards when x points right
        ax.set_xlabel("x (north) [m]")
        ax.set_ylabel("y (east) [m]")
        ax.set_title(f"{pl.case.name}: {pl.status}")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.22), ncol=2, fontsize=8)
        ax = axes[1, col]
        ax.plot(t, R[:, 2], "C0-", label="ψ plan")
        ax.plot(t, X[:, 5], "C3--", label="ψ executed")
        ax.set_ylabel("heading [rad]")
        ax.legend(fontsize=8)
        ax = axes[2, col]
        ax.plot(t, R[:, 3], "C0-", label="u plan")
        ax.plot(t, X[:, 6], "C3--", label="u executed")
        ax.plot(t, X[:, 7], "C2:", label="v executed (side-slip)")
        ax.set_ylabel("speed [m/s]")
        ax.legend(fontsize=8)
        ax = axes[3, col]
        st = run["stance"]
        for leg in range(6):
            on = st[:, leg] > 0.5
            ax.fill_between(t, leg + 0.1, leg + 0.9, where=on, step="post", color="k", lw=0)
        ax.set_yticks(np.arange(6) + 0.5, [f"leg {i}" for i in range(1, 7)])
        ax.set_ylim(6, 0)
        ax.set_xlabel("t [s]")
        ax.set_xlim(t[0], t[-1])
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _write_csv(results, path: Path, every: int = 10) -> None:
    head = ["case", "t", "x_plan", "y_plan", "psi_plan", "u_plan", "r_plan", "F_x_plan"]
    head += ["tau_z_plan", "x", "y", "z", "roll", "pitch", "yaw", "u", "v", "w", "p", "q", "r"]
    head += ["F_x_cmd", "tau_z_cmd"] + [f"stance_{i}" for i in range(1, 7)]
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(head)
        for pl, run in results:
            R, U = run["ref"]["X"], run["ref"]["U"]
            for i in range(0, len(run["t"]), every):
                row = [pl.case.name, run["t"][i], *R[i], *U[i], *run["X"][i], *run["cmd"][i]]
                w.writerow([row[0], *(f"{v:.6g}" for v in row[1:]), *map(int, run["stance"][i])])


def run_case(case: Case, p, controller: str = "vector") -> tuple[Plan, dict, dict]:
    """Plan, execute and score one case."""
    pl = plan(case, p)
    run = execute(pl, p, controller=controller)
    return pl, run, errors(run, case)


def main() -> dict:
    OUT.mkdir(exist_ok=True)
    p = hex_np.default_params()
    fbar, tbar = force_bounds(p)
    print(f"bounds: |F_x|/{fbar:.3f} N + |tau_z|/{tbar:.4f} N m <= 1 (mu = {MU})")
    main_runs, extra_runs, cases = [], [], []
    for case in default_cases() + comparison_cases():
        t0 = time.perf_counter()
        pl, run, err = run_case(case, p)
        print(
            f"{case.name}: {pl.status} (IPOPT {pl.solve_time_s:.2f} s, all "
            f"{time.perf_counter() - t0:.1f} s): "
            + ", ".join(f"{k} {v:.4f}" for k, v in err.items())
        )
        (extra_runs if case.w_fy == 0 else main_runs).append((pl, run))
        cases.append(
            {"name": case.name, "solver_status": pl.status, **err, "duration_s": case.duration}
        )
    for case in default_cases():
        _, _, err = run_case(case, p, controller="kanayama")
        print(
            f"{case.name} with the Kanayama tracker (not in the JSON): "
            + ", ".join(f"{k} {v:.4f}" for k, v in err.items())
        )
    try:
        plan(infeasible_case(), p)
        print("infeasible case: unexpectedly solved")
    except PlanningError as e:
        print(f"infeasible case reports: {str(e).splitlines()[0]}")
    _plot(main_runs, OUT / "unicycle_planning.png", extra_runs)
    _write_csv(main_runs + extra_runs, OUT / "unicycle_planning.csv")
    summary = {"cases": cases}
    (OUT / "unicycle_planning.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(f"wrote {OUT / 'unicycle_planning.png'}, .csv, .json")
    return summary


if __name__ == "__main__":
    main()
