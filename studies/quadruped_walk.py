"""Walking gait of the Bennani & Giri quadruped (seed 002 §4.2-4.4): joint torques over one cycle.

``python -m studies.quadruped_walk`` plans one cycle of the walking gait (four steps, each a
sequence of movements), turns the hoof paths into joint trajectories by closed-form inverse
kinematics and evaluates the generated inverse dynamics (eq 19; stacked per step, eq 26) of each
movement sequence: advance/preparation (open chain, eq 28-31), hoof orientation (eq 32),
balancing (eq 33-34) and propelling (closed chain, eq 35-36 as re-derived in the model). Writes
``out/quadruped_walk_torques.csv`` and ``out/quadruped_walk_torques.png`` and prints the peak
|torque| per joint and sequence.

Reading of the paper
--------------------
§4.2 is qualitative and Figs 2 and 5 are not available, so the gait below is this study's
reading; every number is assumed (the paper gives none; :class:`Gait`).

1. **Order of the steps.** §4.2: in steps 1 and 3 the two support legs are diagonal, in steps 2
   and 4 lateral; in every step one leg advances and orients its hoof, a second lifts to prepare
   its advance, and of the two support legs one propels while the other follows. That is the
   lateral-sequence walk of the horse (Muybridge [5]), each leg's swing split into a lifting
   (preparing) quarter and an advancing quarter; its advancing legs in steps 1-4 are
   **fr, hl, fl, hr** (right fore, left hind, left fore, right hind).
2. **Order of the movements.** Eq 26 stacks the sequences of a step block-diagonally, i.e. treats
   them as dynamically decoupled. We run them one after another, in §4.4's order: step j =
   **advance/preparation** of leg L_j (it is lifted off at the rear of its stroke, swung forward
   and placed at the front: one lift-and-place movement of the open chain of eq 28-31 on the
   resting platform), **hoof orientation** of L_j (eq 32), **balancing** of the system S
   (eq 33-34), **propelling** of the body by the support pair (closed chain). Each movement is
   rest to rest with a quintic (minimum-jerk) time scaling, so angles, rates and accelerations
   are continuous (C²) across the boundaries, and only the movement's own mechanism moves: its
   torques are eq 26's block of that sequence while the other blocks rest. The result is a slow,
   quasi-static crawl (``stride`` per cycle).
3. **Propelling pair.** The generated propelling chain uses one length, ``s_prop``, for the
   hip-to-hip and for the hoof-to-hoof distance (the passive leg hangs at ``-s_prop e_x`` from the
   front hip and its hoof is pinned at ``-s_prop e_x`` from the front hoof; ``s_prop = 2 a_hip``).
   With the platform level at constant height the two support legs therefore move as a
   parallelogram: same hoof position relative to their hips. No such gait has that for the
   paper's pairing in all four steps (the touchdown offsets of consecutive legs would have to sum
   to minus the stride), so we take lateral pairs, parallel in every step with stroke centres at
   ``-stride/8`` (fore) and ``+stride/8`` (hind) from the hips: (fl, hl), (fr, hr), (fr, hr),
   (fl, hl) in steps 1-4, the lateral pair without the leg just placed. That is the paper's
   lateral support in steps 2 and 4, and a lateral pair instead of a diagonal one in steps 1 and
   3. The front leg of the pair is the propelling leg i (hoof, knee and hip_y motorised: θᴵ),
   the hind leg the passive leg j (θᴰ, from the closure eq 12). The other two legs stand with
   their hoofs fixed and unloaded (left out of the model, as in §4.4.4); the hip_x joints are at
   rest (the chain is sagittal).
4. **Balancing.** §4.2: in steps 2 and 4 the propelling leg brings the projection of the mass
   centre over the (lateral) support. Balancing rolls the lumped S of the model (m_s, I_sx;
   G_s 0.45 m above the pivot at θ = 0, the defaults) about the x axis through the hoof of the
   propelling leg, rest to rest, to θ = +``sway`` when the support is on the right and -``sway``
   on the left. It moves in steps 2 and 4 (the side changes) and holds still in steps 1 and 3
   (same side as before; its torque is then the holding torque). θ is not fed back into the leg
   kinematics (the platform stays level in the other sequences): eq 26's decoupling.
5. **Hoof.** Flat on the ground in stance (θ_hoof = -(θ₃ + θ₄)); carried at its lift-off angle
   during the advance (the advance chain of eq 28 has no hoof body, so neither the hoof's weight
   nor its motor is in the advance torques); turned back parallel to the ground by the hoof
   orientation before it takes load. The lower link rests then, so eq 32's mechanism (written
   with the lower link vertical) is evaluated at the hoof's absolute angle θ₃ + θ₄ + θ_hoof,
   which is exact: a body turning about a resting axis only sees its absolute angle.

Conventions
-----------
The model's leg frame (x forward, y right, z down, origin at the hip; the same axes for all four
legs; gravity ``+g e_z``). Joints of a leg as eq 29: ``hip_x`` θ₂ about x, ``hip_y`` θ₃ about
y' = R_x(θ₂) e_y, ``knee`` θ₄ about y', ``hoof`` θ_hoof (hoof relative to the lower link, about
y'); ``sway`` is θ of eq 33. Torques are motor torques on the child body with the reaction on the
parent (eq 37 corrected; B = 1), τ = I θ̈ + C θ̇ - τᶠ - τᵍ (eq 19). The propelling chain counts
its joints from the hoof up: θ_hoof_i = θ₃ + θ₄ = -θ_hoof, θ_knee_i = -θ₄, θ_hip_i = -θ₃ of leg
i (and θ_hip_j = θ₃, θ_knee_j = θ₄ of leg j), so its torques are reported negated (same power).
"""

from __future__ import annotations

import argparse
import csv
import importlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from generated.numpy import quadruped as qn

LEGS = ("fl", "fr", "hl", "hr")  # as the model: front/hind, left/right
JOINTS = ("hip_x", "hip_y", "knee", "hoof")
SEQUENCES = ("advance", "hoof", "balancing", "propelling")
MECHANISM = {
    "advance": "advance",
    "hoof": "hoof",
    "balancing": "balance",
    "propelling": "propelling",
}
ORDER = ("fr", "hl", "fl", "hr")  # the advancing leg of steps 1-4 (lateral-sequence walk)
PAIRS = (("fl", "hl"), ("fr", "hr"), ("fr", "hr"), ("fl", "hl"))  # (propelling i, passive j)
SIDE = {"fl": -1, "fr": 1, "hl": -1, "hr": 1}  # sign of the leg's side along y (right)
FRONT = {"fl": True, "fr": True, "hl": False, "hr": False}
IK_MARGIN = 1e-9  # |cos θ₄| must stay below 1 - this: the leg is neither stretched nor folded


@dataclass(frozen=True)
class Gait:
    """Walking-gait settings (SI units; assumed, seed 002 gives no numbers)."""

    stride: float = 0.20  # m, body advance per cycle = hoof advance per swing
    height: float = 0.45  # m, hip height above the hoof points (ground at z = height)
    lift: float = 0.08  # m, hoof lift at mid-swing
    splay: float = 0.03  # m, outward (lateral) hoof excursion at mid-swing
    sway: float = 0.10  # rad, roll θ of S towards the support side (eq 33)
    t_advance: float = 0.6  # s, advance/preparation of one leg
    t_hoof: float = 0.2  # s, hoof orientation
    t_balance: float = 0.6  # s, balancing
    t_propel: float = 0.6  # s, propelling (body advance stride/4)
    knee: int = 1  # +1: θ₄ > 0, knee behind the hip-hoof line; -1: in front
    samples: int = 201  # per sequence, both ends included

    @property
    def durations(self) -> dict[str, float]:
        return {
            "advance": self.t_advance,
            "hoof": self.t_hoof,
            "balancing": self.t_balance,
            "propelling": self.t_propel,
        }

    @property
    def step_time(self) -> float:
        return self.t_advance + self.t_hoof + self.t_balance + self.t_propel


def stroke_centre(leg: str, gait: Gait) -> float:
    """x of the middle of the leg's stance stroke relative to its hip: -stride/8 fore, +stride/8
    hind, which makes the lateral propelling pairs parallel (module docstring, item 3)."""
    return (-1.0 if FRONT[leg] else 1.0) * gait.stride / 8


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


def swing_path(
    s: np.ndarray, start: np.ndarray, end: np.ndarray, lift: float, lateral: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lift-and-place hoof curve at path parameter s ∈ [0, 1] and its s-derivatives.

    ``x = start + (end - start) σ(s) + [0, lateral, -lift] β(s)`` with the smoothstep
    σ = 3s² - 2s³ and the bump β = 16 s² (1 - s)² (β(½) = 1, β = β' = 0 at the ends): the hoof
    leaves and reaches the ground along (end - start)·6 + [0, 0, -32 lift], i.e. upwards.
    """
    s = np.asarray(s, dtype=float)[:, None]
    sig, sig1, sig2 = 3 * s**2 - 2 * s**3, 6 * s * (1 - s), 6 - 12 * s
    bump = 16 * s**2 * (1 - s) ** 2
    bump1 = 32 * s * (1 - s) * (1 - 2 * s)
    bump2 = 32 * (1 - 6 * s + 6 * s**2)
    d, h = end - start, np.array([0.0, lateral, -lift])
    return start + d * sig + h * bump, d * sig1 + h * bump1, d * sig2 + h * bump2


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
    """One movement sequence of one step, sampled.

    ``q, qd, qdd`` (n, 4, 4): every leg's [hip_x, hip_y, knee, hoof] (LEGS order, paper
    convention); ``sway*`` (n,): θ of S; ``rel`` (n, 4, 3): hoof points relative to the hips;
    ``body_x`` (n,): platform advance. The generated mechanism ``mechanism`` is called with
    ``theta, theta_dot, theta_ddot`` (its own coordinates) and gives ``tau_native``;
    ``tau = sign * tau_native`` are the motor torques of ``joints`` ((leg, joint) pairs, paper
    convention) and ``tau_static`` the gravity-holding part -τᵍ, converted likewise.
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
    """One gait cycle: 16 segments (4 steps x 4 sequences) and what was used to make it."""

    gait: Gait
    p: np.ndarray
    backend: str
    segments: list[Segment]

    @property
    def period(self) -> float:
        return 4 * self.gait.step_time


def _hoof_flat(th: np.ndarray, thd: np.ndarray, thdd: np.ndarray):
    """θ_hoof keeping the hoof parallel to the ground (absolute angle 0 about y' = y, θ₂ = 0)."""
    return -(th[..., 1] + th[..., 2]), -(thd[..., 1] + thd[..., 2]), -(thdd[..., 1] + thdd[..., 2])


class _Planner:
    """Bookkeeping of the body, the hoofs on the ground and the carried hoof angles."""

    def __init__(self, gait: Gait, p: np.ndarray, module):
        self.gait, self.p, self.mod = gait, p, module
        names = qn.PARAM_NAMES
        a_hip = float(p[names.index("a_hip")])
        s_prop = float(p[names.index("s_prop")])
        if abs(s_prop - 2 * a_hip) > 1e-12:
            raise ValueError(
                f"the propelling chain needs s_prop = 2 a_hip (hips and hoofs of the pair "
                f"equally far apart); got s_prop = {s_prop}, a_hip = {a_hip}"
            )
        self.hip_x = {leg: (a_hip if FRONT[leg] else -a_hip) for leg in LEGS}
        self.body_x = 0.0
        self.sway = gait.sway * SIDE[PAIRS[-1][0]]  # the support side of step 4 (periodic)
        self.t = 0.0
        # at the start of step 1 the leg placed in step s has been propelled (1 - s) mod 4 times
        # (the leg advancing in step 1: 4 times, it is at the rear end of its stroke)
        self.foot_x = {}
        for leg in LEGS:
            n = (1 - (ORDER.index(leg) + 1)) % 4 or 4
            rel = stroke_centre(leg, gait) + gait.stride / 2 - n * gait.stride / 4
            self.foot_x[leg] = self.hip_x[leg] + rel
        self.carried: dict[str, float] = {}  # legs whose hoof is carried: its θ_hoof

    def _rel(self, leg: str, body_x: np.ndarray) -> np.ndarray:
        x = self.foot_x[leg] - (body_x + self.hip_x[leg])
        return np.stack([x, np.zeros_like(x), np.full_like(x, self.gait.height)], axis=-1)

    def _still(self, n: int):
        """Every leg at rest where it is: (rel, rel_d, rel_dd), (n, 4, 3) each."""
        rel = np.stack([self._rel(leg, np.full(n, self.body_x)) for leg in LEGS], axis=1)
        return rel, np.zeros_like(rel), np.zeros_like(rel)

    def _legs(self, rel, rel_d, rel_dd):
        g = self.gait
        q = np.empty((*rel.shape[:2], 4))
        qd, qdd = np.empty_like(q), np.empty_like(q)
        for k, leg in enumerate(LEGS):
            th, thd, thdd = leg_motion(rel[:, k], rel_d[:, k], rel_dd[:, k], self.p, g.knee)
            q[:, k, :3], qd[:, k, :3], qdd[:, k, :3] = th, thd, thdd
            if leg in self.carried:
                q[:, k, 3], qd[:, k, 3], qdd[:, k, 3] = self.carried[leg], 0.0, 0.0
            else:
                q[:, k, 3], qd[:, k, 3], qdd[:, k, 3] = _hoof_flat(th, thd, thdd)
        return q, qd, qdd

    def _segment(self, step, sequence, legs, tau_in, joints, sign, cart, sway, body_x):
        """Evaluate the sequence's generated inverse dynamics and gravity, build the Segment."""
        g, mod, p = self.gait, self.mod, self.p
        t = self.t + np.linspace(0.0, g.durations[sequence], g.samples)
        q, qd, qdd = self._legs(*cart)
        theta, theta_dot, theta_ddot = tau_in(q, qd, qdd, sway)
        prefix = MECHANISM[sequence]
        native = getattr(mod, f"{prefix}_inverse_dynamics")(theta, theta_dot, theta_ddot, p)
        static = -getattr(mod, f"{prefix}_gravity")(theta, p)
        sign = np.asarray(sign, dtype=float)
        self.t = float(t[-1])
        return Segment(
            step,
            sequence,
            prefix,
            legs,
            t,
            q,
            qd,
            qdd,
            *sway,
            cart[0],
            body_x,
            theta,
            theta_dot,
            theta_ddot,
            joints,
            sign,
            native,
            sign * native,
            sign * static,
        )

    def step(self, j: int) -> list[Segment]:
        g, n = self.gait, self.gait.samples
        step, leg = j + 1, ORDER[j]
        k = LEGS.index(leg)
        zeros = np.zeros(n)
        still_sway = (np.full(n, self.sway), zeros, zeros)
        body = np.full(n, self.body_x)
        out = []

        # advance / preparation: lift-and-place of leg L_j, platform at rest (eq 28-31)
        start = self._rel(leg, np.array([self.body_x]))[0]
        lift_off = stroke_centre(leg, g) - g.stride / 2
        if abs(start[0] - lift_off) > 1e-12:
            raise AssertionError(f"step {step}: {leg} at {start[0]} m, not at its lift-off")
        end = np.array([stroke_centre(leg, g) + g.stride / 2, 0.0, g.height])
        s_t = min_jerk(np.linspace(0.0, g.t_advance, n), g.t_advance)
        swing = scaled(swing_path(s_t[0], start, end, g.lift, SIDE[leg] * g.splay), s_t)
        cart = [a.copy() for a in self._still(n)]
        for c, a in zip(cart, swing, strict=True):
            c[:, k] = a
        th_lo = leg_ik(start, self.p, g.knee)
        self.carried[leg] = float(-(th_lo[1] + th_lo[2]))  # hoof flat at lift-off, then held
        out.append(
            self._segment(
                step,
                "advance",
                (leg,),
                lambda q, qd, qdd, sw: (q[:, k, :3], qd[:, k, :3], qdd[:, k, :3]),
                tuple((leg, jn) for jn in JOINTS[:3]),
                (1.0, 1.0, 1.0),
                cart,
                still_sway,
                body,
            )
        )
        self.foot_x[leg] = self.body_x + self.hip_x[leg] + end[0]

        # hoof orientation: the hoof turns about the resting ankle until parallel (eq 32)
        th_td = leg_ik(end, self.p, g.knee)
        lower = float(th_td[1] + th_td[2])  # absolute angle of the resting lower link
        h0, h1 = self.carried[leg], -lower
        s, sd, sdd = min_jerk(np.linspace(0.0, g.t_hoof, n), g.t_hoof)
        hoof = (h0 + (h1 - h0) * s, (h1 - h0) * sd, (h1 - h0) * sdd)

        def hoof_in(q, qd, qdd, sw):  # the carried hoof angle replaced by the moving one
            q[:, k, 3], qd[:, k, 3], qdd[:, k, 3] = hoof
            return (lower + q[:, k, 3])[:, None], qd[:, k, 3:4], qdd[:, k, 3:4]

        out.append(
            self._segment(
                step,
                "hoof",
                (leg,),
                hoof_in,
                ((leg, "hoof"),),
                (1.0,),
                self._still(n),
                still_sway,
                body,
            )
        )
        del self.carried[leg]  # flat on the ground from now on

        # balancing: S rolls about x through the propelling leg's hoof (eq 33-34)
        leg_i, leg_j = PAIRS[j]
        target = g.sway * SIDE[leg_i]
        s, sd, sdd = min_jerk(np.linspace(0.0, g.t_balance, n), g.t_balance)
        d = target - self.sway
        sway = (self.sway + d * s, d * sd, d * sdd)
        out.append(
            self._segment(
                step,
                "balancing",
                (leg_i,),
                lambda q, qd, qdd, sw: (sw[0][:, None], sw[1][:, None], sw[2][:, None]),
                ((leg_i, "sway"),),
                (1.0,),
                self._still(n),
                sway,
                body,
            )
        )
        self.sway = target

        # propelling: the body advances stride/4, the pair (i, j) a closed chain (eq 35-36)
        s, sd, sdd = min_jerk(np.linspace(0.0, g.t_propel, n), g.t_propel)
        dx = g.stride / 4
        body = self.body_x + dx * s
        rel = np.stack([self._rel(lg, body) for lg in LEGS], axis=1)
        rel_d = np.zeros_like(rel)
        rel_dd = np.zeros_like(rel)
        rel_d[..., 0], rel_dd[..., 0] = -dx * sd[:, None], -dx * sdd[:, None]
        ki, kj = LEGS.index(leg_i), LEGS.index(leg_j)
        gap = np.abs(rel[:, ki] - rel[:, kj]).max()
        if gap > 1e-12:
            raise AssertionError(f"step {step}: the pair {leg_i}, {leg_j} is not parallel ({gap})")

        def prop_in(q, qd, qdd, sw):
            def reverse(a):  # leg i's joints counted from the hoof up (module docstring)
                return np.stack([a[:, ki, 1] + a[:, ki, 2], -a[:, ki, 2], -a[:, ki, 1]], -1)

            theta = np.concatenate([reverse(q), q[:, kj, 1:3]], axis=-1)
            return theta, reverse(qd), reverse(qdd)

        out.append(
            self._segment(
                step,
                "propelling",
                (leg_i, leg_j),
                prop_in,
                ((leg_i, "hoof"), (leg_i, "knee"), (leg_i, "hip_y")),
                (-1.0, -1.0, -1.0),
                (rel, rel_d, rel_dd),
                (np.full(n, self.sway), zeros, zeros),
                body,
            )
        )
        self.body_x += dx
        return out


def run(gait: Gait = Gait(), p: np.ndarray | None = None, backend: str = "numpy") -> Walk:
    """Plan one gait cycle and evaluate the torques of every movement sequence (eq 19, 26).

    Parameters
    ----------
    gait : Gait
        Geometry, timing and sampling of the walk.
    p : array (35,), optional
        Model parameters in ``PARAM_NAMES`` order (default ``qn.default_params()``); the
        propelling chain needs ``s_prop = 2 a_hip``.
    backend : {"numpy", "c"}
        Generated backend whose ``*_inverse_dynamics`` and ``*_gravity`` are evaluated.

    Returns
    -------
    Walk
        Its ``segments`` are the 16 sequences in time order (steps 1-4, each advance, hoof,
        balancing, propelling).
    """
    p = qn.default_params() if p is None else np.asarray(p, dtype=float)
    module = importlib.import_module(f"generated.{backend}.quadruped")
    planner = _Planner(gait, p, module)
    segments = [seg for j in range(4) for seg in planner.step(j)]
    return Walk(gait, p, backend, segments)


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


SEQ_COLOUR = {"advance": "tab:blue", "hoof": "tab:orange", "balancing": "tab:green"}
SEQ_COLOUR["propelling"] = "tab:red"
LEG_COLOUR = {"fl": "C0", "fr": "C1", "hl": "C2", "hr": "C3"}


def plot(walk: Walk, path: Path) -> None:
    """Torque of each joint along the cycle, one panel a joint, sequences shaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    fig, axes = plt.subplots(len(OUTPUT_JOINTS), 1, figsize=(12, 13), sharex=True)
    row = {j: i for i, j in enumerate(OUTPUT_JOINTS)}
    for seg in walk.segments:
        for ax in axes:
            ax.axvspan(seg.t[0], seg.t[-1], color=SEQ_COLOUR[seg.sequence], alpha=0.12, lw=0)
        for col, (leg, joint) in enumerate(seg.joints):
            ax = axes[row[joint]]
            ax.plot(seg.t, seg.tau[:, col], color=LEG_COLOUR[leg], lw=1.4, label=leg)
            ax.plot(seg.t, seg.tau_static[:, col], color=LEG_COLOUR[leg], lw=0.8, ls=":")
    step_t = walk.gait.step_time
    for j in range(4):
        for ax in axes:
            ax.axvline(j * step_t, color="k", lw=0.6)
        axes[0].text(
            (j + 0.5) * step_t,
            1.02,
            f"step {j + 1}: {ORDER[j]} advances; {PAIRS[j][0]} propels, {PAIRS[j][1]} follows",
            transform=axes[0].get_xaxis_transform(),
            ha="center",
            fontsize=8,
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
            ax.legend(unique.values(), unique.keys(), fontsize=7, loc="upper right", ncol=4)
    patches = [Patch(color=c, alpha=0.3, label=s) for s, c in SEQ_COLOUR.items()]
    fig.legend(handles=patches, loc="lower center", ncol=4, fontsize=9, title="sequence")
    axes[-1].set_xlabel("t [s]  (dotted: gravity-holding part -τᵍ)")
    fig.suptitle("Quadruped walking gait (seed 002 §4.2-4.4): motor torques per sequence (eq 26)")
    fig.tight_layout(rect=(0, 0.04, 1, 0.98))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=Path("out"))
    parser.add_argument("--samples", type=int, default=Gait.samples, help="per sequence")
    parser.add_argument("--backend", choices=("numpy", "c"), default="numpy")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    walk = run(Gait(samples=args.samples), backend=args.backend)
    csv_path = args.out / "quadruped_walk_torques.csv"
    png_path = args.out / "quadruped_walk_torques.png"
    rows = write_csv(walk, csv_path)
    plot(walk, png_path)
    g = walk.gait
    print(
        f"one cycle: {walk.period:.2f} s, stride {g.stride} m ({g.stride / walk.period:.4f} m/s), "
        f"{len(walk.segments)} sequences, backend {walk.backend}"
    )
    print(summary_table(walk))
    print(f"wrote {csv_path} ({rows} rows) and {png_path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
