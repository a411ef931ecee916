"""The compiled CasADi path: ``Function.compiled()`` and ``<model>.compiled()``.

CasADi's C code generation of each function (with its Jacobian, forward, reverse and
forward-over-reverse derivatives) is compiled with ``-O3 -fPIC -shared
-fno-semantic-interposition`` and loaded with ``casadi.external``. Compiling costs 0.5-1 s for a
small function and up to minutes for the largest (measured on 2 cores: hexapod ``rhs`` 9 s,
quadruped ``mass_matrix`` 20-30 s, ``inverse_dynamics`` 50 s), so the numbers are compared on
a subset that covers every kind of function: matrix and several outputs, scalar inputs, guards,
functions of the same name in two models (``kinematics``: the same exported C symbols, two
libraries in one process), an LDL^T forward dynamics, and the function used by Opti.
``LEGDYN_TEST_ALL_COMPILED=1`` compares every function of every model instead. Compiled
libraries go to the user's cache (``$LEGDYN_CACHE``, default ``~/.cache/legdyn``); the cache
tests use a private one.
"""

from __future__ import annotations

import importlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from unicycle_opti import unicycle_plan

from generated.casadi import _build
from generated.casadi import _function as cfn

ROOT = Path(__file__).resolve().parents[2]
MODELS = ("hexapod", "quadruped", "tripod_contact")
SUBSET = (
    ("hexapod", "rotation_matrix"),
    ("hexapod", "kinematics"),
    ("hexapod", "leg_forces"),
    ("hexapod", "tripod_stance"),
    ("hexapod", "mass_matrix"),
    ("hexapod", "body_dynamics"),
    ("hexapod", "unicycle"),
    ("tripod_contact", "cpg_hopf_rhs"),
    ("tripod_contact", "leg_angles"),
    ("tripod_contact", "support_heights"),
    ("quadruped", "kinematics"),
    ("quadruped", "hoof_forward_dynamics"),
    ("quadruped", "propelling_closure"),
    ("quadruped", "advance_forward_dynamics"),
)
ALL = tuple(
    (m, fn) for m in MODELS for fn in importlib.import_module(f"generated.casadi.{m}").FUNCTIONS
)
CASES = ALL if os.environ.get("LEGDYN_TEST_ALL_COMPILED") == "1" else SUBSET
RTOL = 1e-12

pytestmark = pytest.mark.skipif(
    shutil.which(_build.compiler_command()) is None and shutil.which("gcc") is None,
    reason="no C compiler",
)


def _mod(model: str):
    return importlib.import_module(f"generated.casadi.{model}")


def _points(mod, fn: str, n: int, seed: int):
    """``n`` random argument lists: inputs uniform in [-0.5, 0.5], p the defaults."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield [
            mod.default_params() if name == "p" else rng.uniform(-0.5, 0.5, shape)
            for name, shape in mod.FUNCTIONS[fn]["inputs"]
        ]


def _outputs(out) -> list[np.ndarray]:
    return [np.asarray(o.full()) for o in (out if isinstance(out, tuple) else (out,))]


def _assert_same(got, want) -> None:
    for g, w in zip(_outputs(got), _outputs(want), strict=True):
        scale = max(1.0, float(np.abs(w).max(initial=0.0)))
        np.testing.assert_allclose(g, w, rtol=RTOL, atol=RTOL * scale)


def _call(f, args):
    try:
        return f(*args)
    except ValueError as e:
        return e


@pytest.mark.parametrize(("model", "fn"), CASES, ids=[f"{m}.{f}" for m, f in CASES])
def test_compiled_gives_the_sx_numbers(model, fn):
    """Same name, input and output names; at 6 random points the same outputs (rel 1e-12) or
    the same ValueError; the bare external (no checks, what Opti calls) the same outputs."""
    sx = getattr(_mod(model), fn)
    c = sx.compiled()
    bare = ca.Function(c)
    assert isinstance(c, ca.Function) and c.is_a("External") and bare.is_a("External")
    assert (c.name(), c.name_in(), c.name_out()) == (sx.name(), sx.name_in(), sx.name_out())
    for args in _points(_mod(model), fn, 6, seed=7):
        want, got = _call(sx, args), _call(c, args)
        if isinstance(want, ValueError):
            assert isinstance(got, ValueError) and str(got) == str(want)
        else:
            _assert_same(got, want)
            _assert_same(bare(*args), want)


@pytest.mark.parametrize(
    ("model", "fn"),
    [("hexapod", "unicycle"), ("hexapod", "leg_forces"), ("quadruped", "advance_forward_dynamics")],
)
def test_compiled_derivatives_are_compiled_and_match_sx(model, fn):
    """jacobian(), forward(1), reverse(1) and reverse(1).forward(1) of the compiled function are
    the library's compiled functions (not finite differences) and give the SX derivatives."""
    mod = _mod(model)
    sx, c = getattr(mod, fn), getattr(mod, fn).compiled()
    rng = np.random.default_rng(3)
    pairs = (
        (sx.jacobian(), c.jacobian()),
        (sx.forward(1), c.forward(1)),
        (sx.reverse(1), c.reverse(1)),
        (sx.reverse(1).forward(1), c.reverse(1).forward(1)),
    )
    args = next(_points(mod, fn, 1, seed=5))
    for d_sx, d_c in pairs:
        assert d_c.is_a("External") and d_c.name() == d_sx.name()
        extra = [rng.uniform(-1, 1, d_sx.size_in(i)) for i in range(len(args), d_sx.n_in())]
        _assert_same(d_c(*args, *extra), d_sx(*args, *extra))


def _plan(m) -> tuple[np.ndarray, dict]:
    """tests/unicycle_opti.py's problem on module ``m``, solved: (solution, IPOPT stats)."""
    opti, X, U = unicycle_plan(m)
    sol = opti.solve()
    return np.concatenate([sol.value(X).ravel(), sol.value(U).ravel()]), sol.stats()


def test_opti_solves_the_same_problem_with_the_flag_on_and_off():
    """hexapod.compiled(flag): the same plan (1e-8 rel) with the SX and the compiled unicycle,
    both converged; with the flag on the problem calls the external."""
    from generated.casadi import hexapod

    assert hexapod.compiled(False) is hexapod
    on = hexapod.compiled(True)
    assert on is hexapod.compiled() and on.unicycle.is_a("External")
    assert on.PARAM_NAMES == hexapod.PARAM_NAMES and on.FUNCTIONS == hexapod.FUNCTIONS
    z_sx, st_sx = _plan(hexapod.compiled(False))
    z_c, st_c = _plan(on)
    assert st_sx["return_status"] == st_c["return_status"] == "Solve_Succeeded"
    assert st_sx["iter_count"] == st_c["iter_count"]
    np.testing.assert_allclose(z_c, z_sx, rtol=1e-8, atol=1e-8 * np.abs(z_sx).max())


def test_compiled_numeric_calls_keep_the_checks():
    """NaN/inf, non-real data and singular configurations raise as in the SX function; lists,
    ints, DM, columns and rows are accepted; CasADi's own rules (a scalar for a vector) still
    apply."""
    from generated.casadi import hexapod

    c, sx = hexapod.kinematics.compiled(), hexapod.kinematics
    eta, nu = np.array([0.1, 0.2, -0.15, 0.05, -0.03, 0.4]), np.arange(6.0) / 10
    with pytest.raises(ValueError, match="nu: contains NaN or inf"):
        c(eta, np.where(nu > 0.3, np.inf, nu))
    with pytest.raises(ValueError, match="eta: contains NaN or inf"):
        c(np.full(6, np.nan), nu)
    with pytest.raises(TypeError, match="eta: expected real numbers"):
        c(eta.astype(complex), nu)
    with pytest.raises(TypeError, match="nu: expected real numbers"):
        c(eta, nu > 0.2)
    with pytest.raises(ValueError, match=r"pitch \(eta\[4\]\).*singular"):
        c(np.array([0, 0, 0, 0, np.pi / 2, 0]), nu)
    want = sx(eta, nu)
    for args in ((eta.tolist(), nu), (ca.DM(eta), nu.reshape(1, 6)), (eta.reshape(6, 1), nu)):
        _assert_same(c(*args), want)
    _assert_same(c(eta, 0.5), sx(eta, np.full(6, 0.5)))
    f = hexapod.leg_forces.compiled()
    p = hexapod.default_params()
    with pytest.raises(ValueError, match=r"l\[2\]: leg 3 has zero length"):
        f(np.zeros(6), np.array([0.1, 0.1, 0.0, 0.1, 0.0, 0.1]), np.ones(6), p)
    stance = hexapod.tripod_stance.compiled()
    _assert_same(stance(0.3), hexapod.tripod_stance(0.3))
    _assert_same(stance(np.int64(1)), hexapod.tripod_stance(1.0))


def _tiny(scale: float) -> cfn.Function:
    """A small checked Function (one guard); ``scale`` changes its source."""
    x, p = ca.SX.sym("x", 2), ca.SX.sym("p", 1)
    y = ca.vertcat(scale * x[0] * p, ca.sin(x[1]) / x[0])
    return cfn.Function("tiny", [x, p], [y], ["x", "p"], ["y"], [(ca.fabs(x[0]), 1e-9, "x[0]: 0")])


def test_cache_reuses_a_build_and_rebuilds_on_a_new_source(tmp_path, monkeypatch):
    """A second object of the same function loads the cached library (the compiler is not
    called again); another source, or other flags, is a new hash and a new library."""
    monkeypatch.setenv("LEGDYN_CACHE", str(tmp_path))
    first = _tiny(2.0).compiled()
    assert first.library.is_file() and first.library.is_relative_to(tmp_path / "casadi")
    assert sorted(p.name for p in first.library.parent.glob("*.c")) == [
        "tiny_0.c",
        "tiny_1.c",
        "tiny_2.c",
    ]

    def no_compile(*args, **kwargs):
        raise AssertionError("recompiled a cached function")

    monkeypatch.setattr(_build, "compile_library", no_compile)
    again = _tiny(2.0).compiled()
    assert again.library == first.library
    monkeypatch.undo()
    monkeypatch.setenv("LEGDYN_CACHE", str(tmp_path))
    other = _tiny(3.0).compiled()
    flags = _tiny(2.0).compiled(("-O2", "-fPIC", "-shared"))
    assert len({first.library, other.library, flags.library}) == 3
    x, p = np.array([0.5, 0.25]), np.array([2.0])
    assert float(first(x, p)[0]) == pytest.approx(2.0 * 0.5 * 2.0, rel=1e-15)
    assert float(other(x, p)[0]) == pytest.approx(3.0 * 0.5 * 2.0, rel=1e-15)
    with pytest.raises(ValueError, match=r"^x\[0\]: 0$"):
        other(np.array([0.0, 1.0]), p)
    assert not list((tmp_path / "casadi").glob(".build-*"))  # no temporary folder left


def test_concurrent_first_use_builds_once_for_all(tmp_path):
    """Three processes compiling the same function into one empty cache all succeed, with one
    library, and get the same numbers."""
    code = (
        "import numpy as np; from generated.casadi import hexapod as h; "
        "f = h.body_dynamics.compiled(); "
        "print(f.library, float(f(np.ones(6) / 4, np.ones(6) / 5, np.ones(6), h.params())[2]))"
    )
    env = {**os.environ, "LEGDYN_CACHE": str(tmp_path)}
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", code], cwd=ROOT, env=env, stdout=subprocess.PIPE, text=True
        )
        for _ in range(3)
    ]
    outs = [p.communicate(timeout=120)[0] for p in procs]
    assert [p.returncode for p in procs] == [0, 0, 0]
    assert len(set(outs)) == 1, outs
    assert len(list((tmp_path / "casadi").iterdir())) == 1


def test_a_missing_compiler_says_what_to_install(tmp_path, monkeypatch):
    monkeypatch.setenv("LEGDYN_CACHE", str(tmp_path))
    monkeypatch.setenv("CC", "legdyn-no-such-compiler")
    with pytest.raises(RuntimeError, match=r"needs a C compiler.*apt-get install gcc"):
        _tiny(5.0).compiled()


@pytest.mark.parametrize(("model", "fn"), [("quadruped", "mass_matrix"), ("hexapod", "rhs")])
def test_sx_numeric_call_is_the_plain_sx_function(model, fn):
    """The checked numeric path (stacked arguments, guards folded into the same function)
    returns exactly what a plain SX Function of the same graph returns."""
    f = getattr(_mod(model), fn)
    plain = ca.Function("plain", f.sx_in(), f.call(f.sx_in()), f.name_in(), f.name_out())
    for args in _points(_mod(model), fn, 3, seed=11):
        want = _call(plain, args)
        for g, w in zip(_outputs(f(*args)), _outputs(want), strict=True):
            np.testing.assert_array_equal(g, w)
