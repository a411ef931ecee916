"""Every guard of every model at its exact singular input, in every backend.

Each case is a function called at the input that makes its derived expression singular
(a zero leg length, a leg parallel to the ground, a zero mass or inertia, pitch = ±π/2, a
stretched propelling leg, an unreachable foot target, ...). Every backend must raise
``ValueError`` with the guard's message; and that message must name the argument it is about
in the form the runtime's own checks use: ``name: ...`` or ``... (name[k]) ...``.
"""

from __future__ import annotations

import importlib
import re
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pytest

BACKENDS = ("numpy", "c", "casadi")
PITCH = np.pi / 2
HALF_PI = np.pi / 2


@dataclass(frozen=True)
class Case:
    """A call that must be refused, the message it must raise and the argument it names."""

    id: str
    model: str
    fn: str
    args: Callable[[object], tuple]
    message: str  # a regular expression the message must match
    arg: str


def _hx(name: str) -> Callable[[object], tuple]:
    z6 = np.zeros(6)
    tipped = np.array([0.0, 0.0, -0.15, 0.1, PITCH, 0.3])
    table = {
        "euler_pitch": lambda m: (tipped,),
        "kin_pitch": lambda m: (tipped, z6),
        "lengths_pitch": lambda m: (tipped, z6, m.default_params()),
        "rhs_pitch": lambda m: (np.concatenate([tipped, z6]), np.zeros(24), m.default_params()),
    }
    return table[name]


def _hx_length(fn: str, k: int) -> Callable[[object], tuple]:
    def args(m):
        length = np.full(6, 0.12)
        length[k] = 0.0
        if fn == "leg_forces":
            return (np.zeros(6), length, np.ones(6), m.default_params())
        return (np.zeros(6), length, np.ones(6), np.ones(6), m.default_params())

    return args


def _hx_horizontal(k: int) -> Callable[[object], tuple]:
    def args(m):
        phi = np.zeros(6)
        phi[k] = HALF_PI if k % 2 else -HALF_PI
        return (np.array([0.0, 0.0, -0.15, 0.0, 0.0, 0.3]), phi, m.default_params())

    return args


def _hx_inertia(fn: str, name: str) -> Callable[[object], tuple]:
    def args(m):
        p = m.params(**{name: 0.0})
        z6 = np.zeros(6)
        return {
            "body_dynamics": (z6, z6, z6, p),
            "rhs": (np.zeros(12), np.zeros(24), p),
            "planar_dynamics": (z6, np.zeros(2), p),
            "unicycle": (np.zeros(5), np.zeros(2), p),
        }[fn]

    return args


def _tc(fn: str, **bad: float) -> Callable[[object], tuple]:
    def args(m):
        p = m.params(**bad)
        if fn.startswith("cpg_"):
            return (np.array([0.3, -0.2]), p)
        z = np.array([0.2, 0.1, -0.2, -0.1])
        if fn == "reaction_forces_given_rates":
            return (z, np.array([0.1, -0.3, 0.2, 0.4]), np.array([-1.0, 0.5, 0.3, -0.2]), p)
        return (z, p)

    return args


def _qp_robot(fn: str, **bad: float) -> Callable[[object], tuple]:
    def args(m):
        q = np.zeros(22)
        q[4] = bad.get("pitch", 0.0)
        p = m.params(**{k: v for k, v in bad.items() if k != "pitch"})
        z = np.zeros(22)
        return {
            "forward_dynamics": (q, z, z, p),
            "kinematics": (q, z),
        }[fn]

    return args


def _qp_leg(fn: str) -> Callable[[object], tuple]:
    def args(m):
        zero = {n: 0.0 for n in m.PARAM_NAMES if n[:2] in ("m_", "I_")}
        if fn == "propelling_T":
            return (np.zeros(5), m.default_params())
        return (np.zeros(3), np.zeros(3), np.zeros(3), m.params(**zero))

    return args


_TC_POSITIVE = "masses, link lengths, g, T and h_0 must be positive"
CASES = [
    Case(
        "hx-euler-pitch", "hexapod", "euler_rate_matrix", _hx("euler_pitch"), r"\(eta\[4\]\)", "eta"
    ),
    Case("hx-kinematics-pitch", "hexapod", "kinematics", _hx("kin_pitch"), r"\(eta\[4\]\)", "eta"),
    Case(
        "hx-lengths-pitch", "hexapod", "leg_lengths", _hx("lengths_pitch"), r"\(eta\[4\]\)", "eta"
    ),
    Case("hx-rhs-pitch", "hexapod", "rhs", _hx("rhs_pitch"), r"\(x\[4\]\) is at \+-90", "x"),
    *(
        Case(
            f"hx-{fn}-l{k}",
            "hexapod",
            fn,
            _hx_length(fn, k),
            rf"^l\[{k}\]: leg {k + 1} has zero",
            "l",
        )
        for fn in ("leg_forces", "leg_wrench")
        for k in range(6)
    ),
    *(
        Case(
            f"hx-horizontal-{k}",
            "hexapod",
            "leg_lengths",
            _hx_horizontal(k),
            rf"^phi\[{k}\]: leg {k + 1} is parallel to the ground",
            "phi",
        )
        for k in range(6)
    ),
    *(
        Case(f"hx-{fn}-{n}", "hexapod", fn, _hx_inertia(fn, n), rf"^p: {n} must be positive", "p")
        for fn in ("body_dynamics", "rhs", "planar_dynamics", "unicycle")
        for n in ("m", "I_x", "I_y", "I_z")
    ),
    *(
        Case(
            f"tc-{n}",
            "tripod_contact",
            "reaction_forces",
            _tc("reaction_forces", **{n: 0.0}),
            _TC_POSITIVE,
            "p",
        )
        for n in ("M_B", "m_1", "m_2", "m_3", "l_1", "l_2", "l_3", "T", "g", "h_0")
    ),
    Case(
        "tc-cpg",
        "tripod_contact",
        "support_heights",
        _tc("support_heights", cpg=0.5),
        "cpg must be 0",
        "p",
    ),
    Case(
        "tc-reach", "tripod_contact", "leg_angles", _tc("leg_angles", D_0=0.3), "unreachable", "z"
    ),
    *(
        Case(
            f"tc-rates-{n}",
            "tripod_contact",
            "reaction_forces_given_rates",
            _tc("reaction_forces_given_rates", **{n: 0.0}),
            _TC_POSITIVE,
            "p",
        )
        for n in ("M_B", "l_2")
    ),
    Case(
        "tc-rates-reach",
        "tripod_contact",
        "reaction_forces_given_rates",
        _tc("reaction_forces_given_rates", D_0=0.3),
        "unreachable",
        "z",
    ),
    Case(
        "tc-rhs-T",
        "tripod_contact",
        "cpg_hopf_rhs",
        _tc("cpg_hopf_rhs", T=0.0),
        "period T must be positive",
        "p",
    ),
    *(
        Case(
            f"tc-ss-{n}",
            "tripod_contact",
            "cpg_stick_slip_rhs",
            _tc("cpg_stick_slip_rhs", **{n: 0.0}),
            f"{n} must be positive",
            "p",
        )
        for n in ("ss_eps", "ss_vs")
    ),
    *(
        Case(
            f"qp-fd-{n}",
            "quadruped",
            "forward_dynamics",
            _qp_robot("forward_dynamics", **{n: 0.0}),
            rf"^{n} \(p\[\d+\]\) must be > 0",
            "p",
        )
        for n in ("m_p", "I_px", "m_1", "I_2y", "m_3", "I_4z")
    ),
    Case(
        "qp-kinematics-pitch",
        "quadruped",
        "kinematics",
        _qp_robot("kinematics", pitch=PITCH),
        r"pitch \(q\[4\]\)",
        "q",
    ),
    Case(
        "qp-propelling-stretched",
        "quadruped",
        "propelling_T",
        _qp_leg("propelling_T"),
        r"J_d is singular",
        "theta",
    ),
    Case(
        "qp-advance-massless",
        "quadruped",
        "advance_forward_dynamics",
        _qp_leg("advance_forward_dynamics"),
        r"generalised inertia I is singular",
        "theta",
    ),
]
IDS = [c.id for c in CASES]


def _call(backend: str, case: Case):
    mod = importlib.import_module(f"generated.{backend}.{case.model}")
    with np.errstate(all="ignore"):
        return getattr(mod, case.fn)(*case.args(mod))


def _named(message: str, arg: str) -> bool:
    """``arg: ...`` at the start, or ``(arg[k])`` / ``arg[k]: ...`` naming an element."""
    return (
        message.startswith(f"{arg}:")
        or re.match(rf"{re.escape(arg)}\[\d+\]:", message) is not None
        or re.search(rf"\({re.escape(arg)}\[\d+\]\)", message) is not None
    )


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_guard_raises_its_message(case, backend):
    with pytest.raises(ValueError, match=case.message):
        _call(backend, case)


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_guard_message_names_the_argument(case):
    with pytest.raises(ValueError) as err:
        _call("numpy", case)
    assert _named(str(err.value), case.arg), str(err.value)


@pytest.mark.slow
def test_every_guarded_function_has_a_case():
    """Each function with a guard in the hexapod and tripod models is exercised above (the
    quadruped's list is not checked: its build costs a derivation)."""
    from derive.models import load

    covered = {(c.model, c.fn) for c in CASES}
    for model in ("hexapod", "tripod_contact"):
        for fn in load(model).functions():
            if fn.guards and fn.name not in ("support_heights", "mass_centre_kinematics"):
                assert (model, fn.name) in covered or (
                    model == "tripod_contact" and fn.name.startswith("cpg_")
                ), fn.name
