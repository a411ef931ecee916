"""Walking gait of the Bennani & Giri quadruped (§4.2-4.4): joint torques over one cycle.

``python -m studies.quadruped_walk`` plans one cycle of the walking gait of M. Bennani,
F. Giri, "Dynamic Modelling of a Four-legged Robot" (1996): four steps, each a set of movement
sequences, the hoof paths turned into joint trajectories by closed-form inverse kinematics, and
the generated inverse dynamics (eq 19) of each sequence stacked per step as eq 26 stacks them:
advance and preparation (open chain, eq 28-31), hoof orientation (eq 32), balancing
(eq 33-34) and propelling (closed chain, eq 35-36 as re-derived in the model). Writes
``out/quadruped_walk_torques.csv``, ``out/quadruped_walk_torques.png`` and
``out/quadruped_walk.json`` (the roles of the legs in each step and the peak torques) and
prints the steps and the peak |torque| per joint and sequence.

Reading of the paper
--------------------
§4.2 is qualitative and Figs 2 and 5 are not available, so the gait below is this study's
reading; every number is assumed (the paper gives none; :class:`Gait`).

1. **Roles.** §4.2: in every step one leg advances and orients its hoof, a second lifts to
   prepare its advance, and the two others support, one propelling, the other following; the
   support is diagonal in steps 1 and 3 and lateral in steps 2 and 4. The lateral-sequence
   walk of the horse (Muybridge [5]) gives that: the advancing legs of steps 1-4 are
   **fr, hl, fl, hr**, the preparing leg of a step is the one that advances in the next, and
   the support is what is left: (fl, hr), (fr, hr), (fr, hl), (fl, hl) (:data:`ROLES`). The
   front support leg propels (the motorised leg i of the chain), the hind one follows
   (passive, leg j). Each leg's swing spans two steps: it prepares (lifts off at the rear of its
   stroke and rises to mid-swing) in one and advances (from mid-swing to its placing at the
   front of the stroke, orienting its hoof) in the next; it stands in the other two.
2. **Sequences run together, as eq 26 stacks them.** In step j every sequence moves over the
   whole step, rest to rest with one quintic (minimum-jerk) time scaling, so angles, rates and
   accelerations are continuous (C²) across steps; each is evaluated by its own generated
   mechanism, and the step's torques are eq 26's stacked ``τʲ = hʲ θ̈ʲ + Hʲ`` with
   ``hʲ = blkdiag`` of the sequences' ``*_mass_matrix`` (:func:`stack_step`). The block form
   neglects the coupling through the moving platform; :func:`base_coupling` measures it for the
   swinging legs with the whole robot's ``inverse_dynamics`` (the platform accelerating as in
   propelling minus at rest), and the output reports it.
3. **Propelling.** The generated chain has the robot's two spacings: the hips ``2 a_hip``
   apart on the platform, the hoofs ``s_hoof`` apart on the ground. The study sets ``s_hoof``
   per step to the support pair's hoof distance (0.45 m for the diagonal pairs and 0.55 m for
   the lateral ones with the defaults), so the diagonal pairs of steps 1 and 3 stand on the
   closed chain as the lateral ones do. The platform stays level at constant height and
   advances ``stride/4`` a step. The other two legs are left out of the chain (massless, as in
   §4.4.4); the hip_x joints of the support legs rest (the chain is sagittal). The follower is
   passive (no motor, §4.2 "submits the propelling action"), so it carries only what a bent,
   unactuated two-link leg can: ``propelling_follower_force`` gives the ground's force on its
   hoof, λ of eq 10.
4. **Balancing.** §4.2: in steps 2 and 4 the propelling leg brings the projection of the mass
   centre over the (lateral) support. Balancing rolls the lumped S of the model (m_s, I_sx;
   G_s 0.45 m above the pivot at θ = 0, the defaults) about the x axis through the propelling
   leg's hoof: to θ = +``sway`` when the lateral support is on the right and -``sway`` on the
   left (steps 2 and 4), back to 0 on the diagonal supports (steps 1 and 3), whose support line
   passes within 0.014 m of the platform centre with the defaults (``support_line_offset_m``
   in the JSON; 0.15 m = b_hip for the lateral ones, which the roll of S is meant to make up).
   θ is not fed back into the leg kinematics (eq 26's decoupling).
5. **Hoof.** Flat on the ground in stance (θ_hoof = -(θ₃ + θ₄)); carried at its lift-off angle
   (relative to the lower link) while the leg prepares and advances (the advance chain of eq 28
   has no hoof body, so the hoof's weight and motor are not in the advance torques); turned
   parallel to the ground during the advance by the hoof orientation. Eq 32's mechanism is
   written with the lower link at rest; as a decoupled block of eq 26 it is evaluated at the
   hoof's absolute angle θ₃ + θ₄ + θ_hoof with the hoof's own rates.

Conventions
-----------
The model's leg frame (x forward, y right, z down, origin at the hip; the same axes for all four
legs; gravity ``+g e_z``). Joints of a leg as eq 29: ``hip_x`` θ₂ about x, ``hip_y`` θ₃ about
y' = R_x(θ₂) e_y, ``knee`` θ₄ about y', ``hoof`` θ_hoof (hoof relative to the lower link, about
y'); ``sway`` is θ of eq 33. Torques are motor torques on the child body with the reaction on the
parent (eq 37 corrected; B = 1), τ = I θ̈ + C θ̇ - τᶠ - τᵍ (eq 19). The propelling chain counts
its joints from the hoof up: θ_hoof_i = θ₃ + θ₄ = -θ_hoof, θ_knee_i = -θ₄, θ_hip_i = -θ₃ of leg
i (and θ_hip_j = θ₃, θ_knee_j = θ₄ of leg j), so its torques are reported negated (same power).
The whole robot (URDF convention, z up, y left) has hip_x = θ₂, hip_y = -θ₃, knee = -θ₄,
hoof = -θ_hoof.
"""

from __future__ import annotations

import argparse
import csv
import importlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from generated.numpy import quadruped as qn

LEGS = ("fl", "fr", "hl", "hr")  # as the model: front/hind, left/right
JOINTS = ("hip_x", "hip_y", "knee", "hoof")
SEQUENCES = ("advance", "preparing", "hoof", "balancing", "propelling")
MECHANISM = {
    "advance": "advance",
    "preparing": "advance",
    "hoof": "hoof",
    "balancing": "balance",
    "propelling": "propelling",
}
ORDER = ("fr", "hl", "fl", "hr")  # the advancing leg of steps 1-4 (lateral-sequence walk)
SIDE = {"fl": -1, "fr": 1, "hl": -1, "hr": 1}  # sign of the leg's side along y (right)
FRONT = {"fl": True, "fr": True, "hl": False, "hr": False}
URDF_SIGN = np.array([1.0, -1.0, -1.0, -1.0])  # whole-robot joint = sign x paper joint
IK_MARGIN = 1e-9  # |cos θ₄| must stay below 1 - this: the leg is neither stretched nor folded


@dataclass(frozen=True)
class Role:
    """What each leg does in one step (§4.2)."""

    step: int
    advancing: str
    preparing: str
    propelling: str
    following: str

    @property
    def support(self) -> tuple[str, str]:
        return (self.propelling, self.following)

    @property
    def kind(self) -> str:
        """``"diagonal"`` if the support legs are on opposite sides, else ``"lateral"``."""
        return "diagonal" if SIDE[self.propelling] != SIDE[self.following] else "lateral"


def roles() -> tuple[Role, ...]:
    """The roles of steps 1-4: ORDER[j] advances, ORDER[j + 1] prepares, the other two
    support, the front one propelling (module docstring, item 1)."""
    out = []
    for j, leg in enumerate(ORDER):
        prep = ORDER[(j + 1) % 4]
        support = [lg for lg in LEGS if lg not in (leg, prep)]
        front = [lg for lg in support if FRONT[lg]]
        hind = [lg for lg in support if not FRONT[lg]]
        if len(front) != 1:
            raise AssertionError(f"step {j + 1}: support {support} is not a front-hind pair")
        out.append(Role(j + 1, leg, prep, front[0], hind[0]))
    return tuple(out)


ROLES = roles()


@dataclass(frozen=True)
class Gait:
    """Walking-gait settings (SI units; assumed, the paper gives no numbers)."""

    stride: float = 0.20  # m, body advance per cycle = hoof advance per swing
    height: float = 0.45  # m, hip height above the hoof points (ground at z = height)
    lift: float = 0.08  # m, hoof lift at mid-swing (end of preparing, start of advancing)
    splay: float = 0.03  # m, outward (lateral) hoof excursion at mid-swing
    sway: float = 0.10  # rad, roll θ of S towards a lateral support (eq 33)
    t_step: float = 1.2  # s, one step (every sequence of the step runs over all of it)
    knee: int = 1  # +1: θ₄ > 0, knee behind the hip-hoof line; -1: in front
    samples: int = 201  # per step, both ends included

    @property
    def step_time(self) -> float:
        return self.t_step


def phase(leg: str, j: int) -> int:
    """0: the leg advances in step j (0-based), 1 and 2: it stands, 3: it prepares."""
    return (j - ORDER.index(leg)) % 4


def stroke_ends(leg: str, j: int, gait: Gait) -> tuple[np.ndarray, np.ndarray]:
    """Hoof point relative to the hip at the start and end of step j (0-based).

    The stance stroke runs from +stride/4 (placing) to -stride/4 (lift-off) over two steps;
    mid-swing is ``(0, ±splay, height - lift)`` (outwards).
    """
    h, q = gait.height, gait.stride / 4
    front, mid = np.array([q, 0.0, h]), np.array([0.0, SIDE[leg] * gait.splay, h - gait.lift])
    centre, rear = np.array([0.0, 0.0, h]), np.array([-q, 0.0, h])
    return {0: (mid, front), 1: (front, centre), 2: (centre, rear), 3: (rear, mid)}[phase(leg, j)]


# --- time scaling and Cartesian paths -------------------------------------------------------
def min_jerk(t: np.ndarray, duration: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quintic rest-to-rest scaling s = 10τ³ - 15τ⁴ + 6τ⁵ (τ = t/T) with ṡ and s̈.

    s(0) = 0, s(T) = 1 and ṡ = s̈ = 0 at both ends: the minimum-jerk profile.
    """
    tau = np.asarray(t, dtype=float) / duration
    s = tau**3 * (10 - 15 * tau + 6 * tau**2)
    sd = 30 * tau**2 * (1 - tau) ** 2 / duration
    sdd = 60 * tau * (1 - tau) * (1 - 2 * tau) / duration**2
    return s, sd, sdd


def scaled(path, s_t):
    """Time derivatives of x(s(t)): ẋ = x' ṡ, ẍ = x'' ṡ² + x' s̈."""
    x, x1, x2 = path
    _, sd, sdd = (a[:, None] for a in s_t)
    return x, x1 * sd, x2 * sd**2 + x1 * sdd


# --- leg kinematics (eq 29) -----------------------------------------------------------------
def _lengths(p: np.ndarray) -> tuple[float, float]:
    names = qn.PARAM_NAMES
    return float(p[names.index("l_12")]), float(p[names.index("l_23")])


def leg_fk(theta: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Hoof point O₃ (ankle) in the leg frame: ``R_x(θ₂) (R_y(θ₃) l₁₂ e_z + R_y(θ₃+θ₄) l₂₃ e_z)``
    (eq 29 with d → l)."""
    l12, l23 = _lengths(p)
    th = np.asarray(theta, dtype=float)
    t2, t3, t34 = th[..., 0], th[..., 1], th[..., 1] + th[..., 2]
    vx = l12 * np.sin(t3) + l23 * np.sin(t34)
    vz = l12 * np.cos(t3) + l23 * np.cos(t34)
    return np.stack([vx, -np.sin(t2) * vz, np.cos(t2) * vz], axis=-1)


def leg_jacobian(theta: np.ndarray, p: np.ndarray) -> np.ndarray:
    """J = ∂O₃/∂θ, shape (..., 3, 3), analytic."""
    l12, l23 = _lengths(p)
    th = np.asarray(theta, dtype=float)
    t2, t3, t34 = th[..., 0], th[..., 1], th[..., 1] + th[..., 2]
    s2, c2 = np.sin(t2), np.cos(t2)
    vx = l12 * np.sin(t3) + l23 * np.sin(t34)
    vz = l12 * np.cos(t3) + l23 * np.cos(t34)
    c34, s34 = l23 * np.cos(t34), l23 * np.sin(t34)
    zero = np.zeros_like(t2)
    cols = (
        np.stack([zero, -c2 * vz, -s2 * vz], axis=-1),
        np.stack([vz, s2 * vx, -c2 * vx], axis=-1),
        np.stack([c34, s2 * s34, -c2 * s34], axis=-1),
    )
    return np.stack(cols, axis=-1)


def leg_jdot_qd(theta: np.ndarray, theta_dot: np.ndarray, p: np.ndarray) -> np.ndarray:
    """J̇ θ̇, the velocity-product part of Ö₃ = J θ̈ + J̇ θ̇, analytic.

    With O₃ = R_x(θ₂) v(θ₃, θ₄), v = [v_x, 0, v_z]: J̇θ̇ = R_x(θ₂) [v̈ᵩ_x, -2 θ̇₂ v̇_z,
    v̈ᵩ_z - θ̇₂² v_z], where v̈ᵩ = -(l₁₂ θ̇₃² [S3, C3] + l₂₃ (θ̇₃+θ̇₄)² [S34, C34]).
    """
    l12, l23 = _lengths(p)
    th, w = np.asarray(theta, dtype=float), np.asarray(theta_dot, dtype=float)
    t2, t3, t34 = th[..., 0], th[..., 1], th[..., 1] + th[..., 2]
    w2, w3, w34 = w[..., 0], w[..., 1], w[..., 1] + w[..., 2]
    s2, c2 = np.sin(t2), np.cos(t2)
    vz = l12 * np.cos(t3) + l23 * np.cos(t34)
    vz_dot = -l12 * np.sin(t3) * w3 - l23 * np.sin(t34) * w34
    ax = -l12 * np.sin(t3) * w3**2 - l23 * np.sin(t34) * w34**2
    az = -l12 * np.cos(t3) * w3**2 - l23 * np.cos(t34) * w34**2
    b, c = -2 * w2 * vz_dot, az - w2**2 * vz
    return np.stack([ax, c2 * b - s2 * c, s2 * b + c2 * c], axis=-1)


def leg_ik(x: np.ndarray, p: np.ndarray, knee: int = 1) -> np.ndarray:
    """Closed-form inverse of :func:`leg_fk`: θ₂ = atan2(-y, z), then the planar two-link
    solution in the rotated plane, θ₄ = knee · arccos D (knee = ±1 picks the branch).

    Raises ValueError where the point is out of reach (|D| > 1 - IK_MARGIN) or not below the
    hip (z ≤ 0).
    """
    l12, l23 = _lengths(p)
    x = np.asarray(x, dtype=float)
    if np.any(x[..., 2] <= 0):
        raise ValueError("leg_ik: the hoof point must be below the hip (z > 0, z down)")
    t2 = np.arctan2(-x[..., 1], x[..., 2])
    r = np.hypot(x[..., 1], x[..., 2])
    cos4 = (x[..., 0] ** 2 + r**2 - l12**2 - l23**2) / (2 * l12 * l23)
    if np.any(np.abs(cos4) > 1 - IK_MARGIN):
        raise ValueError(f"leg_ik: hoof point out of reach (|cos θ4| up to {np.abs(cos4).max()})")
    t4 = knee * np.arccos(cos4)
    t3 = np.arctan2(x[..., 0], r) - np.arctan2(l23 * np.sin(t4), l12 + l23 * np.cos(t4))
    return np.stack([t2, t3, t4], axis=-1)


def leg_motion(x, x_dot, x_ddot, p, knee: int = 1):
    """Joint angles, rates and accelerations of a hoof path: θ = IK(x), θ̇ = J⁻¹ ẋ,
    θ̈ = J⁻¹ (ẍ - J̇ θ̇) (exact, no differencing)."""
    th = leg_ik(x, p, knee)
    J = leg_jacobian(th, p)
    th_d = np.linalg.solve(J, np.asarray(x_dot, dtype=float)[..., None])[..., 0]
    rhs = np.asarray(x_ddot, dtype=float) - leg_jdot_qd(th, th_d, p)
    th_dd = np.linalg.solve(J, rhs[..., None])[..., 0]
    return th, th_d, th_dd


# --- the cycle ------------------------------------------------------------------------------
@dataclass
class Segment:
    """One movement sequence of one step, sampled over the whole step.

    ``q, qd, qdd`` (n, 4, 4): every leg's [hip_x, hip_y, knee, hoof] (LEGS order, paper
    convention); ``sway*`` (n,): θ of S; ``rel`` (n, 4, 3): hoof points relative to the hips;
    ``body_x, body_v, body_a`` (n,): platform advance and its rates. The generated mechanism
    ``mechanism`` is called with ``theta, theta_dot, theta_ddot`` (its own coordinates) and the
    parameters ``p`` (``s_hoof`` set per step) and gives ``tau_native``; ``tau = sign *
    tau_native`` are the motor torques of ``joints`` ((leg, joint) pairs, paper convention) and
    ``tau_static`` the gravity-holding part -τᵍ, converted likewise.
    """

    step: int
    sequence: str
    mechanism: str
    legs: tuple[str, ...]
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    sway: np.ndarray
    sway_d: np.ndarray
    sway_dd: np.ndarray
    rel: np.ndarray
    body_x: np.ndarray
    body_v: np.ndarray
    body_a: np.ndarray
    p: np.ndarray
    theta: np.ndarray
    theta_dot: np.ndarray
    theta_ddot: np.ndarray
    joints: tuple[tuple[str, str], ...]
    sign: np.ndarray
    tau_native: np.ndarray
    tau: np.ndarray
    tau_static: np.ndarray

    def angle(self, leg: str, joint: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """θ, θ̇, θ̈ of one output joint (paper convention)."""
        if joint == "sway":
            return self.sway, self.sway_d, self.sway_dd
        k, m = LEGS.index(leg), JOINTS.index(joint)
        return self.q[:, k, m], self.qd[:, k, m], self.qdd[:, k, m]


@dataclass
class Walk:
    """One gait cycle: 20 segments (4 steps x 5 sequences) and what was used to make it."""

    gait: Gait
    p: np.ndarray
    backend: str
    segments: list[Segment]

    @property
    def period(self) -> float:
        return 4 * self.gait.step_time

    def step(self, step: int) -> list[Segment]:
        """The five segments of step ``step`` (1-4), in SEQUENCES order."""
        return [s for s in self.segments if s.step == step]


def _hoof_flat(th: np.ndarray, thd: np.ndarray, thdd: np.ndarray):
    """θ_hoof keeping the hoof parallel to the ground (absolute angle 0 about y' = y, θ₂ = 0)."""
    return -(th[..., 1] + th[..., 2]), -(thd[..., 1] + thd[..., 2]), -(thdd[..., 1] + thdd[..., 2])


def _param(p: np.ndarray, name: str) -> float:
    return float(p[qn.PARAM_NAMES.index(name)])


class _Planner:
    """Bookkeeping of the body, the hoofs and the carried hoof angles, step by step."""

    def __init__(self, gait: Gait, p: np.ndarray, module):
        self.gait, self.p, self.mod = gait, p, module
        a_hip = _param(p, "a_hip")
        self.hip_x = {leg: (a_hip if FRONT[leg] else -a_hip) for leg in LEGS}
        self.body_x = 0.0
        self.sway = self._sway_target(ROLES[-1])  # the end of step 4 (periodic)
        self.t = 0.0
        # hoof angles relative to the lower link carried by the legs in the air: each leg lifts
        # off with its hoof flat at the rear of the stroke
        rear = np.array([-gait.stride / 4, 0.0, gait.height])
        th_lo = leg_ik(rear, p, gait.knee)
        self.carried = float(-(th_lo[1] + th_lo[2]))

    def _sway_target(self, role: Role) -> float:
        return 0.0 if role.kind == "diagonal" else self.gait.sway * SIDE[role.propelling]

    def _evaluate(self, step, sequence, legs, p, theta, theta_dot, theta_ddot, joints, sign):
        prefix = MECHANISM[sequence]
        native = getattr(self.mod, f"{prefix}_inverse_dynamics")(theta, theta_dot, theta_ddot, p)
        static = -getattr(self.mod, f"{prefix}_gravity")(theta, p)
        sign = np.asarray(sign, dtype=float)
        return prefix, native, sign * native, sign * static

    def step(self, j: int) -> list[Segment]:
        g, n, role = self.gait, self.gait.samples, ROLES[j]
        local = np.linspace(0.0, g.t_step, n)
        t = self.t + local
        s, sd, sdd = min_jerk(local, g.t_step)
        dx = g.stride / 4
        body = (self.body_x + dx * s, dx * sd, dx * sdd)

        # every hoof's path relative to its hip over the step (module docstring, item 1)
        rel = np.empty((n, 4, 3))
        rel_d, rel_dd = np.empty_like(rel), np.empty_like(rel)
        for k, leg in enumerate(LEGS):
            start, end = stroke_ends(leg, j, g)
            rel[:, k] = start + np.outer(s, end - start)
            rel_d[:, k], rel_dd[:, k] = np.outer(sd, end - start), np.outer(sdd, end - start)
        q = np.empty((n, 4, 4))
        qd, qdd = np.empty_like(q), np.empty_like(q)
        for k, leg in enumerate(LEGS):
            th, thd, thdd = leg_motion(rel[:, k], rel_d[:, k], rel_dd[:, k], self.p, g.knee)
            q[:, k, :3], qd[:, k, :3], qdd[:, k, :3] = th, thd, thdd
            if phase(leg, j) in (1, 2):
                q[:, k, 3], qd[:, k, 3], qdd[:, k, 3] = _hoof_flat(th, thd, thdd)
            else:
                q[:, k, 3], qd[:, k, 3], qdd[:, k, 3] = self.carried, 0.0, 0.0
        # hoof orientation of the advancing leg: from the carried angle to flat at the placing
        ka = LEGS.index(role.advancing)
        h1 = float(-(q[-1, ka, 1] + q[-1, ka, 2]))
        h0 = self.carried
        q[:, ka, 3], qd[:, ka, 3], qdd[:, ka, 3] = (
            h0 + (h1 - h0) * s,
            (h1 - h0) * sd,
            (h1 - h0) * sdd,
        )
        # balancing: S rolls about x through the propelling leg's hoof (eq 33-34)
        target = self._sway_target(role)
        d = target - self.sway
        sway = (self.sway + d * s, d * sd, d * sdd)
        # propelling: the support pair as the closed chain, s_hoof = its hoof distance
        ki, kj = LEGS.index(role.propelling), LEGS.index(role.following)
        hoof_x = {k: body[0] + self.hip_x[LEGS[k]] + rel[:, k, 0] for k in (ki, kj)}
        spacing = hoof_x[ki] - hoof_x[kj]
        if np.ptp(spacing) > 1e-12:
            raise AssertionError(f"step {j + 1}: the support hoofs slip ({np.ptp(spacing)} m)")
        p_step = self.p.copy()
        p_step[qn.PARAM_NAMES.index("s_hoof")] = spacing[0]

        def reverse(a):  # leg i's joints counted from the hoof up (module docstring)
            return np.stack([a[:, ki, 1] + a[:, ki, 2], -a[:, ki, 2], -a[:, ki, 1]], -1)

        hoof_abs = (q[:, ka, 1] + q[:, ka, 2] + q[:, ka, 3])[:, None]
        kp = LEGS.index(role.preparing)
        calls = {
            "advance": (
                (role.advancing,),
                self.p,
                (q[:, ka, :3], qd[:, ka, :3], qdd[:, ka, :3]),
                tuple((role.advancing, jn) for jn in JOINTS[:3]),
                (1.0, 1.0, 1.0),
            ),
            "preparing": (
                (role.preparing,),
                self.p,
                (q[:, kp, :3], qd[:, kp, :3], qdd[:, kp, :3]),
                tuple((role.preparing, jn) for jn in JOINTS[:3]),
                (1.0, 1.0, 1.0),
            ),
            "hoof": (
                (role.advancing,),
                self.p,
                (hoof_abs, qd[:, ka, 3:4], qdd[:, ka, 3:4]),
                ((role.advancing, "hoof"),),
                (1.0,),
            ),
            "balancing": (
                (role.propelling,),
                self.p,
                (sway[0][:, None], sway[1][:, None], sway[2][:, None]),
                ((role.propelling, "sway"),),
                (1.0,),
            ),
            "propelling": (
                role.support,
                p_step,
                (np.concatenate([reverse(q), q[:, kj, 1:3]], axis=-1), reverse(qd), reverse(qdd)),
                ((role.propelling, "hoof"), (role.propelling, "knee"), (role.propelling, "hip_y")),
                (-1.0, -1.0, -1.0),
            ),
        }
        out = []
        for sequence in SEQUENCES:
            legs, p, (theta, theta_dot, theta_ddot), joints, sign = calls[sequence]
            prefix, native, tau, static = self._evaluate(
                j + 1, sequence, legs, p, theta, theta_dot, theta_ddot, joints, sign
            )
            out.append(
                Segment(
                    j + 1,
                    sequence,
                    prefix,
                    legs,
                    t,
                    q,
                    qd,
                    qdd,
                    *sway,
                    rel,
                    *body,
                    p,
                    theta,
                    theta_dot,
                    theta_ddot,
                    joints,
                    np.asarray(sign, float),
                    native,
                    tau,
                    static,
                )
            )
        self.carried = float(q[-1, kp, 3])
        self.sway, self.body_x, self.t = target, float(body[0][-1]), float(t[-1])
        return out


def run(gait: Gait = Gait(), p: np.ndarray | None = None, backend: str = "numpy") -> Walk:
    """Plan one gait cycle and evaluate the torques of every movement sequence (eq 19, 26).

    Parameters
    ----------
    gait : Gait
        Geometry, timing and sampling of the walk.
    p : array (35,), optional
        Model parameters in ``PARAM_NAMES`` order (default ``qn.default_params()``); the
        propelling chain's ``s_hoof`` is set per step from the support hoofs.
    backend : {"numpy", "c"}
        Generated backend whose ``*_inverse_dynamics`` and ``*_gravity`` are evaluated.

    Returns
    -------
    Walk
        Its ``segments`` are the 20 sequences, step by step (steps 1-4, each advance,
        preparing, hoof, balancing, propelling, running together over the step).
    """
    p = qn.default_params() if p is None else np.asarray(p, dtype=float)
    if p.shape != (len(qn.PARAM_NAMES),):
        raise ValueError(f"p: expected shape ({len(qn.PARAM_NAMES)},), got {p.shape}")
    module = importlib.import_module(f"generated.{backend}.quadruped")
    planner = _Planner(gait, p, module)
    segments = [seg for j in range(4) for seg in planner.step(j)]
    return Walk(gait, p, backend, segments)


# --- eq 26 and what it neglects -------------------------------------------------------------
def stack_step(walk: Walk, step: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Eq 26 for one step: ``hʲ = blkdiag(h_s)``, ``Hʲ``, θ̈ʲ and ``τʲ = hʲ θ̈ʲ + Hʲ``.

    The blocks are each sequence's generated ``*_mass_matrix`` and its inverse dynamics at
    θ̈ = 0 (``H_s = C θ̇ - τᶠ - τᵍ``), in SEQUENCES order; returns (h, H, θ̈, τ), native
    coordinates, shapes (n, Σq, Σq), (n, Σq) x 3.
    """
    mod = importlib.import_module(f"generated.{walk.backend}.quadruped")
    segs = walk.step(step)
    sizes = [seg.theta_dot.shape[1] for seg in segs]
    n, total = len(segs[0].t), sum(sizes)
    h = np.zeros((n, total, total))
    H, acc = np.zeros((n, total)), np.zeros((n, total))
    at = 0
    for seg, size in zip(segs, sizes, strict=True):
        m, blk = seg.mechanism, slice(at, at + size)
        h[:, blk, blk] = getattr(mod, f"{m}_mass_matrix")(seg.theta, seg.p)
        zero = np.zeros_like(seg.theta_ddot)
        H[:, blk] = getattr(mod, f"{m}_inverse_dynamics")(seg.theta, seg.theta_dot, zero, seg.p)
        acc[:, blk] = seg.theta_ddot
        at += size
    return h, H, acc, np.einsum("nij,nj->ni", h, acc) + H


def base_coupling(walk: Walk) -> dict[str, float]:
    """What eq 26's decoupling neglects for the swinging legs, per joint (paper convention).

    For the advancing and the preparing leg of every step: the whole robot's
    ``inverse_dynamics`` (RNEA, URDF convention: hip_x = θ₂, hip_y = -θ₃, knee = -θ₄,
    hoof = -θ_hoof) with the platform moving as in propelling (forward speed and acceleration
    ``body_v, body_a``, level) minus the same with the platform at rest. A leg's joint torques
    depend only on its own motion and the platform's, so the other legs do not enter. Returns
    the largest |difference| (N m) per joint over the cycle.
    """
    names = qn.Q_NAMES
    out = {j: 0.0 for j in JOINTS}
    for step in range(1, 5):
        seg = walk.step(step)[0]
        role, n = ROLES[step - 1], len(seg.t)
        q, v, vd = np.zeros((n, len(names))), np.zeros((n, len(names))), np.zeros((n, len(names)))
        q[:, 0], q[:, 2] = seg.body_x, walk.gait.height
        cols = []
        for leg in (role.advancing, role.preparing):
            k, c = LEGS.index(leg), names.index(f"{leg}_hip_x")
            q[:, c : c + 4] = seg.q[:, k] * URDF_SIGN
            v[:, c : c + 4] = seg.qd[:, k] * URDF_SIGN
            vd[:, c : c + 4] = seg.qdd[:, k] * URDF_SIGN
            cols.append(c)
        at_rest = qn.inverse_dynamics(q, v, vd, walk.p)
        v[:, 0], vd[:, 0] = seg.body_v, seg.body_a
        moving = qn.inverse_dynamics(q, v, vd, walk.p)
        for c in cols:
            diff = np.abs(moving[:, c : c + 4] - at_rest[:, c : c + 4]).max(axis=0)
            for jn, value in zip(JOINTS, diff, strict=True):
                out[jn] = max(out[jn], float(value))
    return out


def follower_load(walk: Walk, step: int) -> dict[str, float]:
    """The ground's force on the following leg's hoof in step ``step`` (λ of eq 10, from
    ``propelling_follower_force``): min and max of the load it carries, -F_z (N), and of F_x,
    and the weight of the chain's bodies (platform and the two support legs' links)."""
    mod = importlib.import_module(f"generated.{walk.backend}.quadruped")
    seg = walk.step(step)[SEQUENCES.index("propelling")]
    F = mod.propelling_follower_force(seg.theta, seg.theta_dot, seg.theta_ddot, seg.p)
    masses = sum(_param(seg.p, m) for m in ("m_p", "m_2", "m_2", "m_3", "m_3"))
    return {
        "load_min_N": float((-F[:, 1]).min()),
        "load_max_N": float((-F[:, 1]).max()),
        "Fx_min_N": float(F[:, 0].min()),
        "Fx_max_N": float(F[:, 0].max()),
        "chain_weight_N": masses * _param(seg.p, "g"),
    }


def support_offset(walk: Walk, step: int) -> float:
    """Largest distance (m) of the platform centre's ground projection from the line through
    the two support hoofs during step ``step`` (hoofs under their hips laterally, y = ±b_hip)."""
    seg, role = walk.step(step)[0], ROLES[step - 1]
    b = _param(walk.p, "b_hip")
    a_hip = _param(walk.p, "a_hip")
    pts = []
    for leg in role.support:
        k = LEGS.index(leg)
        x = seg.body_x + (a_hip if FRONT[leg] else -a_hip) + seg.rel[:, k, 0]
        pts.append(np.stack([x, np.full_like(x, SIDE[leg] * b)], axis=-1))
    d = pts[1] - pts[0]
    c = np.stack([seg.body_x, np.zeros_like(seg.body_x)], axis=-1) - pts[0]
    cross = d[:, 0] * c[:, 1] - d[:, 1] * c[:, 0]
    return float(np.abs(cross / np.hypot(d[:, 0], d[:, 1])).max())


# --- results --------------------------------------------------------------------------------
OUTPUT_JOINTS = (*JOINTS, "sway")
COLUMNS = (
    "t_s",
    "step",
    "sequence",
    "leg",
    "joint",
    "theta_rad",
    "theta_dot_rad_s",
    "theta_ddot_rad_s2",
    "torque_Nm",
    "torque_static_Nm",
)


def peaks(walk: Walk) -> dict[tuple[str, str], tuple[float, str, int]]:
    """Peak |torque| per (sequence, joint) over the cycle, with the leg and step where it is."""
    out: dict[tuple[str, str], tuple[float, str, int]] = {}
    for seg in walk.segments:
        for col, (leg, joint) in enumerate(seg.joints):
            value = float(np.abs(seg.tau[:, col]).max())
            key = (seg.sequence, joint)
            if key not in out or value > out[key][0]:
                out[key] = (value, leg, seg.step)
    return out


def joint_peaks(walk: Walk) -> dict[str, dict]:
    """Peak |torque| per joint over every sequence of the cycle, with where it is."""
    out: dict[str, dict] = {}
    for (seq, joint), (value, leg, step) in peaks(walk).items():
        if joint not in out or value > out[joint]["torque_Nm"]:
            out[joint] = {"torque_Nm": value, "leg": leg, "step": step, "sequence": seq}
    return out


def steps_table(walk: Walk) -> str:
    """The roles of the legs in each step, with the hoof spacing and the follower's load."""
    lines = [
        "step  advancing preparing propelling following support      s_hoof  follower load [N]"
    ]
    for role in ROLES:
        seg = walk.step(role.step)[SEQUENCES.index("propelling")]
        load = follower_load(walk, role.step)
        lines.append(
            f"{role.step:>4}  {role.advancing:>9} {role.preparing:>9} {role.propelling:>10} "
            f"{role.following:>9} {role.kind:<8}{','.join(role.support):>6} "
            f"{_param(seg.p, 's_hoof'):6.3f}  {load['load_min_N']:.2f} .. {load['load_max_N']:.2f}"
        )
    return "\n".join(lines)


def summary_table(walk: Walk) -> str:
    """The peaks as a text table: rows sequences, columns joints, 'N m (leg, step)'."""
    pk = peaks(walk)
    width = 20
    lines = [f"{'peak |torque| [N m]':<12}" + "".join(f"{j:>{width}}" for j in OUTPUT_JOINTS)]
    for seq in SEQUENCES:
        cells = []
        for joint in OUTPUT_JOINTS:
            if (seq, joint) in pk:
                v, leg, step = pk[(seq, joint)]
                cells.append(f"{v:8.3f} ({leg}, {step})")
            else:
                cells.append("-")
        lines.append(f"{seq:<12}" + "".join(f"{c:>{width}}" for c in cells))
    return "\n".join(lines)


def summary(walk: Walk) -> dict:
    """The content of ``quadruped_walk.json``: roles per step, peaks, eq 26 and its coupling."""
    stack_err = 0.0
    steps = []
    for role in ROLES:
        h, _, _, tau = stack_step(walk, role.step)
        stacked = np.concatenate([seg.tau_native for seg in walk.step(role.step)], axis=1)
        stack_err = max(stack_err, float(np.abs(tau - stacked).max()))
        seg = walk.step(role.step)[SEQUENCES.index("propelling")]
        steps.append(
            {
                "step": role.step,
                "advancing": role.advancing,
                "preparing": role.preparing,
                "propelling": role.propelling,
                "following": role.following,
                "support": list(role.support),
                "support_kind": role.kind,
                "s_hoof_m": round(_param(seg.p, "s_hoof"), 12),
                "support_line_offset_m": round(support_offset(walk, role.step), 9),
                "follower": {k: round(v, 6) for k, v in follower_load(walk, role.step).items()},
                "eq26_size": int(h.shape[1]),
            }
        )
    coupling = base_coupling(walk)
    return {
        "steps": steps,
        "peak_torque_Nm": {
            j: {**v, "torque_Nm": round(v["torque_Nm"], 6)} for j, v in joint_peaks(walk).items()
        },
        "peak_torque_by_sequence_Nm": {
            f"{seq}/{joint}": {"torque_Nm": round(v, 6), "leg": leg, "step": step}
            for (seq, joint), (v, leg, step) in peaks(walk).items()
        },
        "eq26": {
            "stacked_minus_blocks_max_Nm": stack_err,
            "neglected_platform_coupling_max_Nm": {k: round(v, 6) for k, v in coupling.items()},
        },
        "period_s": walk.period,
        "stride_m": walk.gait.stride,
    }


def write_json(walk: Walk, path: Path) -> dict:
    """Write :func:`summary` as sorted JSON; returns it."""
    data = summary(walk)
    path.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")
    return data


def write_csv(walk: Walk, path: Path) -> int:
    """Long format: one row per sample and active joint (paper convention); returns the rows."""
    rows = 0
    with path.open("w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(COLUMNS)
        for seg in walk.segments:
            for col, (leg, joint) in enumerate(seg.joints):
                th, thd, thdd = seg.angle(leg, joint)
                for i in range(len(seg.t)):
                    w.writerow(
                        [
                            f"{seg.t[i]:.6f}",
                            seg.step,
                            seg.sequence,
                            leg,
                            joint,
                            *(
                                f"{v + 0.0:.9g}"  # + 0.0: no "-0"
                                for v in (
                                    th[i],
                                    thd[i],
                                    thdd[i],
                                    seg.tau[i, col],
                                    seg.tau_static[i, col],
                                )
                            ),
                        ]
                    )
                    rows += 1
    return rows


SEQ_STYLE = {"advance": "-", "preparing": "--", "hoof": "-.", "balancing": "-", "propelling": "-"}
LEG_COLOUR = {"fl": "C0", "fr": "C1", "hl": "C2", "hr": "C3"}


def plot(walk: Walk, path: Path) -> None:
    """Torque of each joint along the cycle, one panel a joint, the steps marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(OUTPUT_JOINTS), 1, figsize=(12, 13), sharex=True)
    row = {j: i for i, j in enumerate(OUTPUT_JOINTS)}
    for seg in walk.segments:
        for col, (leg, joint) in enumerate(seg.joints):
            ax = axes[row[joint]]
            label = f"{leg} {seg.sequence}"
            ax.plot(
                seg.t,
                seg.tau[:, col],
                color=LEG_COLOUR[leg],
                ls=SEQ_STYLE[seg.sequence],
                lw=1.4,
                label=label,
            )
            ax.plot(seg.t, seg.tau_static[:, col], color=LEG_COLOUR[leg], lw=0.6, ls=":")
    step_t = walk.gait.step_time
    for role in ROLES:
        j = role.step - 1
        for ax in axes:
            ax.axvline(j * step_t, color="k", lw=0.6)
            if role.kind == "diagonal":
                ax.axvspan(j * step_t, (j + 1) * step_t, color="0.9", lw=0)
        axes[0].text(
            (j + 0.5) * step_t,
            1.02,
            f"step {role.step}: {role.kind} support\n{role.advancing} advances, "
            f"{role.preparing} prepares\n{role.propelling} propels, {role.following} follows",
            transform=axes[0].get_xaxis_transform(),
            ha="center",
            fontsize=7,
        )
    labels = {
        "hip_x": "hip_x θ₂",
        "hip_y": "hip_y θ₃",
        "knee": "knee θ₄",
        "hoof": "hoof θ_hoof",
        "sway": "S sway θ (eq 33)",
    }
    for joint, ax in zip(OUTPUT_JOINTS, axes, strict=True):
        ax.set_ylabel(f"{labels[joint]}\ntorque [N m]")
        ax.axhline(0.0, color="0.5", lw=0.5)
        handles, names = ax.get_legend_handles_labels()
        unique = dict(zip(names, handles, strict=True))
        if unique:
            ax.legend(unique.values(), unique.keys(), fontsize=6, loc="upper right", ncol=4)
    axes[-1].set_xlabel("t [s]  (dotted: gravity-holding part -τᵍ; grey: diagonal support)")
    fig.suptitle(
        "Quadruped walking gait (Bennani & Giri 1996, §4.2-4.4): motor torques, eq 26 per step"
    )
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=Path("out"))
    parser.add_argument("--samples", type=int, default=Gait.samples, help="per step")
    parser.add_argument("--backend", choices=("numpy", "c"), default="numpy")
    args = parser.parse_args(argv)
    if args.samples < 3:
        parser.error(f"--samples: expected at least 3, got {args.samples}")
    args.out.mkdir(parents=True, exist_ok=True)
    walk = run(Gait(samples=args.samples), backend=args.backend)
    csv_path = args.out / "quadruped_walk_torques.csv"
    png_path = args.out / "quadruped_walk_torques.png"
    json_path = args.out / "quadruped_walk.json"
    rows = write_csv(walk, csv_path)
    plot(walk, png_path)
    data = write_json(walk, json_path)
    g = walk.gait
    print(
        f"one cycle: {walk.period:.2f} s, stride {g.stride} m ({g.stride / walk.period:.4f} m/s), "
        f"{len(walk.segments)} sequences, backend {walk.backend}"
    )
    print(steps_table(walk))
    print(summary_table(walk))
    eq26 = data["eq26"]
    print(
        f"eq 26: stacked minus block torques {eq26['stacked_minus_blocks_max_Nm']:.1e} N m; "
        "platform coupling it neglects (swinging legs, max |Δτ| N m): "
        + ", ".join(f"{k} {v:.4f}" for k, v in eq26["neglected_platform_coupling_max_Nm"].items())
    )
    print(f"wrote {csv_path} ({rows} rows), {png_path} and {json_path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
