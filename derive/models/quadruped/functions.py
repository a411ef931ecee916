"""The generated functions of the quadruped (the spec lists) and :func:`build`.

The whole robot's functions first (plain names), then each movement sequence's with its prefix
(``advance_``, ``hoof_``, ``balance_``, ``propelling_``).
"""

from __future__ import annotations

import importlib

import sympy as sp

from derive.codegen.spec import FunctionSpec, Guard, Input, ModelSpec, Output
from derive.mechanics import euler_rate_determinant
from derive.mechanics.complement import (
    actuation_matrix,
    coriolis,
    friction_force,
    generalised_inertia,
    gravity_force,
    kinetic_energy,
    solve_small,
    twist_rate_matrix,
)
from derive.mechanics.spatial import Locals
from derive.models.quadruped.document import FINDINGS, equations
from derive.models.quadruped.parameters import (
    CITE,
    HEXAPOD_CITE,
    NAME,
    P_SYMBOLS,
    PARAMS,
    REFERENCE,
    P,
)
from derive.models.quadruped.robot import (
    BASE_Q,
    JOINT_ACCS,
    JOINT_RATES,
    NU_DOT,
    Q_ALL,
    Q_NAMES,
    TAU_ALL,
    V_ALL,
    V_NAMES,
    robot_coriolis,
    robot_forward_dynamics,
    robot_forward_dynamics_derivatives,
    robot_gravity,
    robot_kinematics,
    robot_mass_matrix_crba,
    robot_mass_matrix_split,
    robot_rnea,
    robot_rnea_derivatives,
)
from derive.models.quadruped.sequences import (
    JD_GUARD,
    LEG_GRAVITY,
    PROP_ACCS,
    PROP_Q,
    PROP_QD,
    TH,
    THD,
    THDD,
    TORQUE,
    advance,
    advance_centres,
    advance_coriolis_matrix,
    advance_forward_dynamics_expr,
    advance_friction_force,
    advance_gravity_force,
    advance_inertia,
    advance_inverse_dynamics_expr,
    advance_rotations,
    advance_twist_rates,
    balance,
    hoof,
    propelling,
    propelling_follower_force,
)

HADAMARD_GUARD = 1e-9  # det(I) / prod(diag I) below this: the inertia matrix is singular


_R = {"real": True}


def mechanism_functions(
    prefix, mech, stems, doc, equations_t, actuated=None, guards=()
) -> tuple[FunctionSpec, ...]:
    """The per-mechanism set of the engine (T, Ṫθ̇, I, C, τᵍ, τᶠ, inverse, forward dynamics).

    ``stems`` = (acceleration, torque) symbol-name stems; gravity ``+g e_z`` (the leg frame);
    friction ``f`` on every joint with reactions; ``actuated``: indices of the motorised joints
    (default all, one per generalised velocity); ``guards`` are added to every function.
    """

    def _spec(name, summary, eqs, ins, outs, own=()):
        return FunctionSpec(name, summary, eqs, ins, outs, tuple(guards) + tuple(own))

    n = mech.dof
    angles = tuple(mech.coords)
    rates = tuple(mech.rates)
    accs = tuple(sp.Symbol(f"{stems[0]}_{k}", **_R) for k in range(n))
    torques = tuple(sp.Symbol(f"{stems[1]}_{k}", **_R) for k in range(n))
    theta = Input.vector("theta", angles, "rad", f"angles of the {doc} (θᴵ, then θᴰ if closed)")
    theta_dot = Input.vector("theta_dot", rates, "rad/s", "rates θ̇ᴵ")
    theta_ddot = Input.vector("theta_ddot", accs, "rad/s^2", "accelerations θ̈ᴵ")
    tau = Input.vector("tau", torques, "N m", "joint torques, with reactions")
    p = Input.vector("p", P_SYMBOLS, "SI", "parameter vector, order PARAM_NAMES")
    T = mech.T
    Td = twist_rate_matrix(mech)
    inertia = generalised_inertia(mech)
    C = coriolis(mech, Td)
    tau_g = gravity_force(mech, LEG_GRAVITY)
    tau_f = friction_force(mech, [P["f"]] * len(mech.joints))
    B = actuation_matrix(mech)
    if actuated is not None:
        B = B.extract(list(range(n)), list(actuated))
    qd = sp.Matrix(rates)
    residual = C * qd - tau_f - tau_g
    qdd, det = solve_small(inertia, B * sp.Matrix(torques) - residual)
    diag = sp.Mul(*(inertia[k, k] for k in range(n)))
    guard = Guard(
        det / diag if n > 1 else det,
        HADAMARD_GUARD,
        "theta",
        f"{prefix}: the generalised inertia I is singular at this theta (or these p)",
        positive=True,
    )
    rows = f"{6 * len(mech.bodies)} rows [V_G; Ω] a body, leg frame"
    functions = (
        _spec(
            f"{prefix}_T",
            f"Complement T of the {doc}: t = T θ̇.",
            equations_t,
            (theta, p),
            (Output.of("T", T, "m, 1", f"T, {rows}", T.shape),),
        ),
        _spec(
            f"{prefix}_T_dot",
            f"Ṫ θ̇ of the {doc}.",
            f"{CITE}, eq 18",
            (theta, theta_dot, p),
            (Output.of("Tdot_qd", Td * qd, "m/s^2, rad/s^2", rows),),
        ),
        _spec(
            f"{prefix}_mass_matrix",
            f"Generalised inertia I = Tᵀ M T of the {doc}.",
            f"{CITE}, eq 20",
            (theta, p),
            (Output.of("inertia", inertia, "kg m^2", "I(θ)", (n, n)),),
        ),
        _spec(
            f"{prefix}_coriolis",
            f"C = Tᵀ M Ṫ + Tᵀ R M T of the {doc} (corrected R_i).",
            f"{CITE}, eq 21",
            (theta, theta_dot, p),
            (Output.of("C", C, "kg m^2/s", "C(θ, θ̇)", (n, n)),),
        ),
        _spec(
            f"{prefix}_gravity",
            f"τᵍ = Tᵀ Tᵍ of the {doc} (+g e_z, z down).",
            f"{CITE}, eq 24, 37 (gravity as a force)",
            (theta, p),
            (Output.of("tau_g", tau_g, "N m", "τᵍ"),),
        ),
        _spec(
            f"{prefix}_friction",
            f"τᶠ = Tᵀ Tᶠ of the {doc}.",
            f"{CITE}, eq 23, 37",
            (theta, theta_dot, p),
            (Output.of("tau_f", tau_f, "N m", "τᶠ"),),
        ),
        _spec(
            f"{prefix}_inverse_dynamics",
            f"Joint torques of the {doc}: B τ = I θ̈ + C θ̇ - τᶠ - τᵍ (B = 1 here).",
            f"{CITE}, eq 19-24",
            (theta, theta_dot, theta_ddot, p),
            (Output.of("tau", inertia * sp.Matrix(accs) + residual, "N m", "τ"),),
        ),
        _spec(
            f"{prefix}_forward_dynamics",
            f"θ̈ = I⁻¹ (B τ + τᶠ + τᵍ - C θ̇) of the {doc}.",
            f"{CITE}, eq 19-24",
            (theta, theta_dot, tau, p),
            (Output.of("theta_ddot", qdd, "rad/s^2", "θ̈ᴵ"),),
            (guard,),
        ),
    )
    return functions


def propelling_functions() -> tuple[FunctionSpec, ...]:
    """The closed-chain propelling mechanism's functions and its closure f(θ), guarded where
    J_d is singular (H = -J_d⁻¹ J_i undefined); the motorised joints are leg i's three."""
    mech, det, f = propelling()
    guard = Guard(
        det / (P["l_12"] * P["l_23"]),
        JD_GUARD,
        "theta",
        "propelling: J_d is singular (passive leg j stretched, theta[4] = th_knee_j at 0 or pi)"
        ": H = -J_d^-1 J_i of eq 15 is undefined",
    )
    theta = Input.vector(
        "theta", PROP_Q, "rad", "θᴵ (leg i: hoof, knee, hip) then θᴰ (leg j: hip, knee)"
    )
    p = Input.vector("p", P_SYMBOLS, "SI", "parameter vector, order PARAM_NAMES")
    theta_dot = Input.vector("theta_dot", PROP_QD[:3], "rad/s", "rates θ̇ᴵ")
    theta_ddot = Input.vector("theta_ddot", PROP_ACCS, "rad/s^2", "accelerations θ̈ᴵ")
    follower = FunctionSpec(
        "propelling_follower_force",
        "Ground force on the following (passive) leg's hoof, λ of eq 10 for the closure: "
        "J_dᵀ λ = Q_dᵀ (M ṫ + R M t - Tᵍ) + f θ̇ᴰ; the follower carries -F_z (z down).",
        f"{CITE}, eq 10, 12-19 (the multipliers the complement eliminates)",
        (theta, theta_dot, theta_ddot, p),
        (Output.of("F", propelling_follower_force(), "N", "(F_x, F_z) on hoof j, leg frame"),),
        (guard,),
    )
    closure = FunctionSpec(
        "propelling_closure",
        "Loop closure f(θ) of the propelling chain (zero on the mechanism).",
        f"{CITE}, eq 12",
        (theta, p),
        (Output.of("f", f, "m", "hoof j minus its ground point, (x, z)"),),
    )
    return (
        *mechanism_functions(
            "propelling",
            mech,
            ("thdd_prop", "tau_prop"),
            "propelling sequence (closed chain)",
            f"{CITE}, eq 11-17, 35 (re-derived)",
            actuated=(0, 1, 2),
            guards=(guard,),
        ),
        closure,
        follower,
    )


def advance_functions() -> tuple[FunctionSpec, ...]:
    """The generated functions of the advance / preparation sequence (eq 28-31)."""
    theta = Input.vector("theta", TH, "rad", "joint angles [θ₂, θ₃, θ₄] (hip x, hip y', knee y')")
    theta_dot = Input.vector("theta_dot", THD, "rad/s", "joint rates θ̇ᴵ")
    theta_ddot = Input.vector("theta_ddot", THDD, "rad/s^2", "joint accelerations θ̈ᴵ")
    torque = Input.vector(
        "tau", TORQUE, "N m", "motor torques [C_2, C_3, C_4] (eq 37), with reactions"
    )
    p = Input.vector("p", P_SYMBOLS, "SI", "parameter vector, order PARAM_NAMES")
    T = advance().T
    qdd, hadamard = advance_forward_dynamics_expr()
    guard = Guard(
        hadamard,
        HADAMARD_GUARD,
        "theta",
        "advance: the generalised inertia I is singular at this theta (det I / prod diag I ~ 0)",
        positive=True,
    )
    rows = "rows [V_G1; Ω_1; V_G2; Ω_2; V_G3; Ω_3] in the leg frame"
    return (
        FunctionSpec(
            "advance_T",
            "Complement T of the advance sequence: t = T θ̇.",
            f"{CITE}, eq 11, 28-31 (corrected)",
            (theta, p),
            (Output.of("T", T, "m, 1", f"T (18×3), {rows}", (18, 3)),),
        ),
        FunctionSpec(
            "advance_T_dot",
            "Ṫ θ̇ of the advance sequence (velocity-product twist rates).",
            f"{CITE}, eq 18",
            (theta, theta_dot, p),
            (Output.of("Tdot_qd", advance_twist_rates() * sp.Matrix(THD), "m/s^2, rad/s^2", rows),),
        ),
        FunctionSpec(
            "advance_twists",
            "Twists t = T θ̇ of the three bodies.",
            f"{CITE}, eq 11, 28",
            (theta, theta_dot, p),
            (Output.of("t", T * sp.Matrix(THD), "m/s, rad/s", rows),),
        ),
        FunctionSpec(
            "advance_centres",
            "Mass centres G_1, G_2, G_3 in the leg frame (one row a body).",
            f"{CITE}, eq 29",
            (theta, p),
            (Output.of("G", advance_centres(), "m", "G_i, one row a body", (3, 3)),),
        ),
        FunctionSpec(
            "advance_rotations",
            "Body-to-leg-frame rotations R_1, R_2, R_3 (one row a body, row-major).",
            f"{CITE}, eq 3 (R_i of M_i), 29",
            (theta,),
            (Output.of("R", advance_rotations(), "1", "R_i row-major, one row a body", (3, 9)),),
        ),
        FunctionSpec(
            "advance_mass_matrix",
            "Generalised inertia I = Tᵀ M T of the advance sequence.",
            f"{CITE}, eq 20",
            (theta, p),
            (Output.of("inertia", advance_inertia(), "kg m^2", "I(θ), symmetric", (3, 3)),),
        ),
        FunctionSpec(
            "advance_coriolis",
            "Centrifugal and Coriolis matrix C = Tᵀ M Ṫ + Tᵀ R M T (corrected R_i).",
            f"{CITE}, eq 21 (R_i of eq 3 corrected)",
            (theta, theta_dot, p),
            (Output.of("C", advance_coriolis_matrix(), "kg m^2/s", "C(θ, θ̇)", (3, 3)),),
        ),
        FunctionSpec(
            "advance_gravity",
            "Generalised gravity action τᵍ = Tᵀ Tᵍ (gravity +g e_z, z down).",
            f"{CITE}, eq 24, 37 (gravity as a force)",
            (theta, p),
            (Output.of("tau_g", advance_gravity_force(), "N m", "τᵍ"),),
        ),
        FunctionSpec(
            "advance_friction",
            "Generalised viscous friction τᶠ = Tᵀ Tᶠ = -f θ̇.",
            f"{CITE}, eq 23, 37 (with reactions)",
            (theta, theta_dot, p),
            (Output.of("tau_f", advance_friction_force(), "N m", "τᶠ"),),
        ),
        FunctionSpec(
            "advance_inverse_dynamics",
            "Motor torques C^m = I θ̈ + C θ̇ - τᶠ - τᵍ of the advance sequence.",
            f"{CITE}, eq 19-24",
            (theta, theta_dot, theta_ddot, p),
            (Output.of("tau", advance_inverse_dynamics_expr(), "N m", "[C_2, C_3, C_4]"),),
        ),
        FunctionSpec(
            "advance_forward_dynamics",
            "Joint accelerations θ̈ = I⁻¹ (C^m + τᶠ + τᵍ - C θ̇), explicit LDLᵀ.",
            f"{CITE}, eq 19-24",
            (theta, theta_dot, torque, p),
            (Output.of("theta_ddot", qdd, "rad/s^2", "θ̈ᴵ"),),
            (guard,),
            notes="Raises where det I / (I_11 I_22 I_33) <= 1e-9 (I singular).",
        ),
        FunctionSpec(
            "advance_kinetic_energy",
            "Kinetic energy Σ ½ (m V_G·V_G + Ω·I Ω), body by body.",
            f"{CITE}, nomenclature, eq 20",
            (theta, theta_dot, p),
            (Output.of("E_k", [kinetic_energy(advance())], "J", "kinetic energy"),),
        ),
    )


def robot_functions() -> tuple[FunctionSpec, ...]:
    """The whole-robot functions (plain names): the model a user hands to an optimiser."""
    q = Input.vector(
        "q", Q_ALL, "m, rad", "q = [x, y, z, roll, pitch, yaw, 16 joint angles], Q_NAMES"
    )
    v = Input.vector(
        "v", V_ALL, "m/s, rad/s", "v = [u, v, w, p, q, r] in platform axes, joint rates"
    )
    vdot = Input.vector("vdot", NU_DOT + JOINT_ACCS, "m/s^2, rad/s^2", "v̇")
    p = Input.vector("p", P_SYMBOLS, "SI", "parameter vector, order PARAM_NAMES")
    pitch = Guard(
        euler_rate_determinant(*BASE_Q[3:]),
        1e-9,
        "q",
        "pitch (q[4]) is at +-90 deg: the Euler-rate matrix T(Theta) is singular",
    )
    n = len(V_ALL)
    m_loc, id_loc, fd_loc = Locals("w_"), Locals("w_"), Locals("w_")
    M = robot_mass_matrix_crba(m_loc)
    tau_id = robot_rnea(NU_DOT + JOINT_ACCS, id_loc)
    vdot_fd = robot_forward_dynamics(fd_loc)
    idd_loc, fdd_loc = Locals("w_"), Locals("w_")
    dtau = robot_rnea_derivatives(idd_loc)
    dvdot = robot_forward_dynamics_derivatives(fdd_loc)
    tau = Input.vector("tau", TAU_ALL, "N, N m", "generalised force: base wrench, joint torques")
    positive = tuple(
        Guard(prm.symbol, 0.0, "p", f"{prm.name} (p[{k}]) must be > 0 (M(q) is then SPD)", True)
        for k, prm in enumerate(PARAMS)
        if prm.name[:2] in ("m_", "I_") and prm.name[2] in "p1234"
    )
    return (
        FunctionSpec(
            "mass_matrix",
            "Mass matrix M(q) of the floating-base robot w.r.t. v, by the composite-rigid-body "
            "recursion (equal to eq 20's Tᵀ M T).",
            f"{CITE}, eq 20",
            (q, p),
            (Output.of("M", M, "kg, kg m, kg m^2", "M(q), symmetric", (n, n)),),
            locals=tuple(m_loc.items),
            split=robot_mass_matrix_split(),
        ),
        FunctionSpec(
            "coriolis",
            "Coriolis and centrifugal matrix C(q, v) = Tᵀ M Ṫ + Tᵀ R M T (corrected R_i).",
            f"{CITE}, eq 21",
            (q, v, p),
            (Output.of("C", robot_coriolis(), "SI", "C(q, v)", (n, n)),),
        ),
        FunctionSpec(
            "gravity",
            "Generalised gravity force τᵍ = Tᵀ Tᵍ (world z up): M v̇ + C v = τ + τᵍ.",
            f"{CITE}, eq 24",
            (q, p),
            (Output.of("tau_g", robot_gravity(), "N, N m", "τᵍ"),),
        ),
        FunctionSpec(
            "friction",
            "Viscous joint friction τᶠ = -f θ̇ (zero on the platform rows).",
            f"{CITE}, eq 23, 37",
            (v, p),
            (Output.of("tau_f", [0] * 6 + [-P["f"] * r for r in JOINT_RATES], "N m", "τᶠ"),),
        ),
        FunctionSpec(
            "inverse_dynamics",
            "Generalised force τ = M v̇ + C v - τᵍ (friction not included), by the recursive "
            "Newton–Euler algorithm (equal to eq 19-24's body-by-body form).",
            f"{CITE}, eq 19-24",
            (q, v, vdot, p),
            (Output.of("tau", tau_id, "N, N m", "τ"),),
            locals=tuple(id_loc.items),
        ),
        FunctionSpec(
            "forward_dynamics",
            "Generalised acceleration v̇ = M⁻¹ (τ + τᵍ - C v) (friction not included): M by "
            "CRBA, C v - τᵍ by RNEA at v̇ = 0, an LDLᵀ solve leaf to root.",
            f"{CITE}, eq 19-24",
            (q, v, tau, p),
            (Output.of("vdot", vdot_fd, "m/s^2, rad/s^2", "v̇"),),
            positive,
            locals=tuple(fd_loc.items),
        ),
        FunctionSpec(
            "inverse_dynamics_derivatives",
            "Derivatives of the inverse dynamics, ∂τ/∂q (plain partials: q's coordinates, ZYX "
            "angles included, are a vector space) and ∂τ/∂v, each nv × nv, by forward mode "
            "over the RNEA's named intermediates.",
            f"{CITE}, eq 19-24; Carpentier & Mansard 2018",
            (q, v, vdot, p),
            tuple(
                Output.of(name, d, "SI", doc, (n, n))
                for name, d, doc in zip(
                    ("dtau_dq", "dtau_dv"), dtau, ("∂τ/∂q", "∂τ/∂v"), strict=True
                )
            ),
            locals=tuple(idd_loc.items),
        ),
        FunctionSpec(
            "forward_dynamics_derivatives",
            "Derivatives of the forward dynamics, ∂v̇/∂q, ∂v̇/∂v and ∂v̇/∂τ = M⁻¹, each nv × nv: "
            "-M⁻¹ ∂τ/∂(q, v) at forward_dynamics' v̇, M⁻¹ applied by the sparse LᵀDL of the "
            "CRBA's M (friction not included).",
            f"{CITE}, eq 19-24; Carpentier & Mansard 2018 §IV",
            (q, v, tau, p),
            tuple(
                Output.of(name, d, "SI", doc, (n, n))
                for name, d, doc in zip(
                    ("dvdot_dq", "dvdot_dv", "dvdot_dtau"),
                    dvdot,
                    ("∂v̇/∂q", "∂v̇/∂v", "∂v̇/∂τ = M⁻¹"),
                    strict=True,
                )
            ),
            positive,
            locals=tuple(fdd_loc.items),
        ),
        FunctionSpec(
            "kinematics",
            "Configuration rate q̇ = blkdiag(R(Θ), T(Θ), 1) v.",
            f"{HEXAPOD_CITE}, eq 3-4",
            (q, v),
            (Output.of("q_dot", robot_kinematics(), "m/s, rad/s", "q̇"),),
            (pitch,),
        ),
    )


def build() -> ModelSpec:
    """The quadruped model as the codegen sees it."""
    return ModelSpec(
        name=NAME,
        title=f"Four-legged robot by the natural orthogonal complement ({CITE})",
        reference=REFERENCE,
        frames=_frames(),
        params=PARAMS,
        functions=robot_functions()
        + advance_functions()
        + mechanism_functions(
            "hoof",
            hoof(),
            ("thdd_hoof", "tau_hoof"),
            "hoof orientation sequence",
            f"{CITE}, eq 11, 32",
        )
        + mechanism_functions(
            "balance", balance(), ("thdd_s", "tau_s"), "balancing sequence", f"{CITE}, eq 11, 33-34"
        )
        + propelling_functions(),
        q_names=Q_NAMES,
        v_names=V_NAMES,
        notes=(
            "Whole robot: q order (Q_NAMES) = "
            + ", ".join(Q_NAMES)
            + "; v order (V_NAMES) = "
            + ", ".join(V_NAMES)
            + ". Joint names equal the URDF's: "
            "`python -m derive urdf quadruped [--param NAME=VALUE]` prints it.",
        ),
        equations=equations(),
        findings=FINDINGS,
    )


def _frames() -> str:
    """The frames paragraph of the package's docstring (its first lines after the summary)."""
    return importlib.import_module(__package__).__doc__.split("\n\n")[1]
