"""The fast lane of generated.c (generated/c/_fastcall/fastcall.c): one state straight to C.

It must give the cffi path's numbers bit for bit, hand every other call to the Python function
(which checks, batches and raises), return fresh arrays, and leak nothing.
"""

from __future__ import annotations

import gc
import importlib
import inspect
import os
import pickle
import shutil
import subprocess
import sys
import sysconfig
import tracemalloc
import zlib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from conftest import STRICT_CFLAGS

from generated import MODELS
from generated.c import _build

ROOT = Path(__file__).resolve().parents[2]
SOURCE = ROOT / "generated" / "c" / "_fastcall" / "fastcall.c"
CC = shutil.which("gcc") or shutil.which("cc")
C_MODULES = {m: importlib.import_module(f"generated.c.{m}") for m in MODELS}
CASES = [(m, fn) for m in MODELS for fn in C_MODULES[m].FUNCTIONS]


def shapes(mod, name: str, side: str) -> tuple[tuple[int, ...], ...]:
    return tuple(tuple(s) for _, s in mod.FUNCTIONS[name][side])


def spied(model: str, name: str):
    """A FastCall of ``model.name`` whose fallback counts its calls: ``(callable, calls)``."""
    mod = C_MODULES[model]
    python = getattr(mod, name).__wrapped__
    calls = []

    def spy(*args, **kwargs):
        calls.append(len(args))
        return python(*args, **kwargs)

    address = int(mod._ffi.cast("uintptr_t", mod._ffi.addressof(mod._lib, f"{model}_{name}")))
    fast = type(getattr(mod, name))(
        address, shapes(mod, name, "inputs"), shapes(mod, name, "outputs"), spy, mod._lib
    )
    return fast, calls


def random_args(mod, name: str, rng, batch=()) -> list[np.ndarray]:
    args = []
    for arg, shape in mod.FUNCTIONS[name]["inputs"]:
        if arg == "p":
            args.append(np.broadcast_to(mod.default_params(), batch + tuple(shape)).copy())
        else:
            args.append(rng.uniform(-0.5, 0.5, batch + tuple(shape)))
    return args


def as_list(out) -> list[np.ndarray]:
    return list(out) if isinstance(out, tuple) else [out]


def outcome(f, args):
    """``("ok", outputs)`` or ``("ValueError", message)``."""
    try:
        return "ok", as_list(f(*args))
    except ValueError as e:
        return "ValueError", str(e)


BODY = ("hexapod", "body_dynamics")


@pytest.fixture()
def body_args():
    rng = np.random.default_rng(5)
    return random_args(C_MODULES["hexapod"], "body_dynamics", rng)


def test_fast_lane_is_active_for_every_function():
    """In this environment (gcc, NumPy headers) the fast lane builds, and every function of
    every C model goes through it, keeping its name, doc, module and signature."""
    assert _build.fastcall_status() == (True, "")
    for model, mod in C_MODULES.items():
        assert mod.FAST_LANE is True
        for name in mod.FUNCTIONS:
            f = getattr(mod, name)
            assert type(f).__name__ == "FastCall", f"{model}.{name}"
            python = f.__wrapped__
            assert inspect.isfunction(python) and f.fallback is python
            assert (f.__name__, f.__qualname__, f.__module__) == (name, name, mod.__name__)
            assert f.__doc__ == python.__doc__ and f.__doc__
            assert inspect.signature(f) == inspect.signature(python)
            assert pickle.loads(pickle.dumps(f)) is f


@pytest.mark.parametrize(("model", "name"), CASES, ids=[f"{m}.{n}" for m, n in CASES])
def test_bit_for_bit_equal_to_the_cffi_path(model, name):
    """Random single states (10 draws): the fast lane gives the same bytes as the Python wrapper
    over cffi, or the same ValueError, and never calls its fallback on success."""
    mod = C_MODULES[model]
    rng = np.random.default_rng(zlib.crc32(f"{model}.{name}".encode()))
    fast, calls = spied(model, name)
    python = getattr(mod, name).__wrapped__
    successes = 0
    for _ in range(10):
        args = random_args(mod, name, rng)
        before = len(calls)
        got, want = outcome(fast, args), outcome(python, args)
        assert got[0] == want[0]
        if want[0] == "ValueError":
            assert got[1] == want[1]
            assert len(calls) == before + 1  # the status sent it to the fallback
            continue
        successes += 1
        assert len(calls) == before  # straight to C
        assert len(got[1]) == len(want[1]) == len(mod.FUNCTIONS[name]["outputs"])
        for g, w in zip(got[1], want[1], strict=True):
            assert type(g) is np.ndarray and g.dtype == np.float64 and g.shape == w.shape
            assert g.tobytes() == w.tobytes()
        module_level = outcome(getattr(mod, name), args)[1]  # the module's own fast lane
        assert [g.tobytes() for g in module_level] == [g.tobytes() for g in got[1]]
    assert successes > 0, "no random state was accepted: the test compared nothing"


def _swapped(a):
    return a.astype(a.dtype.newbyteorder(">" if sys.byteorder == "little" else "<"))


def _unaligned(a):
    raw = np.zeros(a.nbytes + 1, dtype=np.uint8)
    out = raw[1:].view(np.float64)
    out[:] = a
    return out


def _read_only(a):
    out = a.copy()
    out.flags.writeable = False
    return out


class _Sub(np.ndarray):
    pass


# (name, how the first argument eta is changed); each goes to the fallback and gives the same
# numbers as the contiguous float64 input (exactly: the fallback converts, then calls the same C)
CONVERTED = [
    ("list", lambda a: a.tolist()),
    ("tuple", lambda a: tuple(a)),
    ("float32", lambda a: a.astype(np.float32)),
    ("int", lambda a: np.round(10 * a).astype(np.int64)),
    ("non-contiguous", lambda a: np.repeat(a, 2)[::2]),
    ("byte-swapped", _swapped),
    ("unaligned", _unaligned),
    ("subclass", lambda a: a.view(_Sub)),
    ("read-only", _read_only),
]


@pytest.mark.parametrize(("case", "change"), CONVERTED, ids=[c for c, _ in CONVERTED])
def test_other_inputs_go_to_the_fallback(body_args, case, change):
    fast, calls = spied(*BODY)
    eta = change(body_args[0])
    ref = np.asarray(eta, dtype=np.float64)  # what the fallback computes on
    got = fast(eta, *body_args[1:])
    if case == "read-only":  # a read-only input is fine for C: it only reads it
        assert calls == []
    else:
        assert calls == [4], case
    want = fast(np.ascontiguousarray(ref), *body_args[1:])
    assert got.tobytes() == want.tobytes()


def test_batches_and_keywords_go_to_the_fallback(body_args):
    fast, calls = spied(*BODY)
    eta, nu, tau, p = body_args
    rng = np.random.default_rng(1)
    etas = rng.uniform(-0.5, 0.5, (3, 6))
    got = fast(etas, nu, tau, p)
    assert len(calls) == 1 and got.shape == (3, 6)
    for k in range(3):
        assert got[k].tobytes() == fast(etas[k].copy(), nu, tau, p).tobytes()
    assert len(calls) == 1
    one = fast(eta[None, :], nu, tau, p)  # a batch of one keeps its batch shape
    assert len(calls) == 2 and one.shape == (1, 6)
    kw = fast(eta, nu, tau_A=tau, p=p)
    assert len(calls) == 3 and kw.tobytes() == fast(eta, nu, tau, p).tobytes()
    with pytest.raises(TypeError, match="missing 1 required positional argument: 'p'"):
        fast(eta, nu, tau)
    assert len(calls) == 4


@pytest.mark.parametrize("bad", [(5,), (7,), (1, 6), (6, 1), ()])
def test_wrong_shape_raises_naming_the_argument(body_args, bad):
    fast, calls = spied(*BODY)
    nu = np.zeros(bad)
    if bad == (1, 6):  # a batch of one: valid
        assert fast(body_args[0], nu, *body_args[2:]).shape == (1, 6)
    else:
        with pytest.raises(ValueError, match=r"^nu: expected shape \(\.\.\., 6\)"):
            fast(body_args[0], nu, *body_args[2:])
    assert len(calls) == 1


@pytest.mark.parametrize(("model", "name"), CASES, ids=[f"{m}.{n}" for m, n in CASES])
def test_nan_and_inf_raise_naming_the_argument(model, name):
    """A NaN or an inf in any argument of any function: ValueError '<arg>: contains NaN or inf',
    the same as the Python wrapper's."""
    mod = C_MODULES[model]
    f = getattr(mod, name)
    rng = np.random.default_rng(11)
    for k, (arg, _) in enumerate(mod.FUNCTIONS[name]["inputs"]):
        for value in (np.nan, np.inf, -np.inf):
            args = random_args(mod, name, rng)
            args[k].flat[-1] = value
            with pytest.raises(ValueError) as fast_err:
                f(*args)
            assert str(fast_err.value) == f"{arg}: contains NaN or inf"
            with pytest.raises(ValueError) as python_err:
                f.__wrapped__(*args)
            assert str(python_err.value) == str(fast_err.value)


@pytest.mark.parametrize("param", ["m", "I_x", "I_y", "I_z"])
def test_guard_failure_raises_the_same_message(body_args, param):
    mod = C_MODULES["hexapod"]
    fast, calls = spied(*BODY)
    eta, nu, tau, _ = body_args
    p = mod.params(**{param: 0.0})
    with pytest.raises(ValueError) as fast_err:
        fast(eta, nu, tau, p)
    with pytest.raises(ValueError) as python_err:
        mod.body_dynamics.__wrapped__(eta, nu, tau, p)
    assert str(fast_err.value) == str(python_err.value)
    assert str(fast_err.value).startswith(f"p: {param} must be positive")
    assert calls == [4]


def test_several_outputs_come_as_a_tuple_like_the_wrapper():
    """unicycle (2 outputs) and support_heights (3): a tuple of fresh arrays, as in Python."""
    rng = np.random.default_rng(2)
    for model, name in (("hexapod", "unicycle"), ("tripod_contact", "support_heights")):
        mod = C_MODULES[model]
        f = getattr(mod, name)
        args = random_args(mod, name, rng)
        got, want = f(*args), f.__wrapped__(*args)
        assert type(got) is tuple and type(want) is tuple and len(got) == len(want) > 1
        for k in range(len(got)):
            assert got[k].tobytes() == want[k].tobytes() and got[k].shape == want[k].shape
            refs = sys.getrefcount(got[k])  # outside the assert (pytest keeps its operands)
            assert refs == 2  # the tuple and the argument: nothing else holds it
        assert not any(np.shares_memory(a, b) for a in got for b in got if a is not b)


def test_returned_arrays_are_fresh(body_args):
    f = C_MODULES["hexapod"].body_dynamics
    a, b = f(*body_args), f(*body_args)
    assert a is not b and not np.shares_memory(a, b)
    assert not any(np.shares_memory(a, x) for x in body_args)
    assert a.flags.owndata and a.flags.writeable and a.flags.c_contiguous
    b_before = b.copy()
    a[:] = 0.0
    assert b.tobytes() == b_before.tobytes()
    assert f(*body_args).tobytes() == b_before.tobytes()


def _growth(call, n: int) -> int:
    """Bytes still allocated (tracemalloc) after ``n`` calls of ``call``, beyond a warm-up."""
    for _ in range(100):
        call()
    gc.collect()
    tracemalloc.start()
    try:
        start = tracemalloc.get_traced_memory()[0]
        for _ in range(n):
            call()
        gc.collect()
        return tracemalloc.get_traced_memory()[0] - start
    finally:
        tracemalloc.stop()


def test_no_references_or_memory_leak(body_args):
    """10⁵ fast calls (and 10⁴ fallback calls: a list, a NaN, a guard failure) leave the
    reference counts of the arguments and the function unchanged and < 16 kB allocated;
    keeping 10⁴ results (a positive control) shows up as > 10⁴ × 48 bytes."""
    mod = C_MODULES["hexapod"]
    f = mod.body_dynamics
    eta, nu, tau, p = body_args
    nan_eta = eta.copy()
    nan_eta[0] = np.nan
    bad_p = mod.params(m=-1.0)
    eta_list = eta.tolist()
    gc.collect()  # drop what earlier tests left (e.g. their FastCall objects)
    counts = [sys.getrefcount(x) for x in (eta, nu, tau, p, f, f.__wrapped__)]

    def raises(*args):
        try:
            f(*args)
        except ValueError:
            return
        raise AssertionError("no ValueError")

    assert _growth(lambda: f(eta, nu, tau, p), 100_000) < 16_384
    assert _growth(lambda: f(eta_list, nu, tau, p), 10_000) < 16_384
    assert _growth(lambda: raises(nan_eta, nu, tau, p), 10_000) < 16_384
    assert _growth(lambda: raises(eta, nu, tau, bad_p), 10_000) < 16_384
    assert [sys.getrefcount(x) for x in (eta, nu, tau, p, f, f.__wrapped__)] == counts
    out = f(eta, nu, tau, p)
    refs = sys.getrefcount(out)
    assert refs == 2  # the name and the argument: nothing else holds it
    kept = []
    assert _growth(lambda: kept.append(f(eta, nu, tau, p)), 10_000) > 10_000 * 48


def test_threads_share_it_safely():
    """Four threads calling one function on different single states give the serial bytes."""
    mod = C_MODULES["hexapod"]
    rng = np.random.default_rng(9)
    states = [random_args(mod, "rhs", rng) for _ in range(400)]
    serial = [mod.rhs(*s).tobytes() for s in states]
    with ThreadPoolExecutor(max_workers=4) as pool:
        threaded = list(pool.map(lambda s: mod.rhs(*s).tobytes(), states))
    assert threaded == serial


def test_constructor_refuses_what_it_cannot_call():
    mod = C_MODULES["hexapod"]
    fast_type = type(mod.body_dynamics)
    python = mod.body_dynamics.__wrapped__
    address = int(mod._ffi.cast("uintptr_t", mod._ffi.addressof(mod._lib, "hexapod_rhs")))
    ok = ((12,), (24,), (21,))
    fast_type(address, ok, ((12,),), python, None)
    bad = [
        ((0, ok, ((12,),), python, None), ValueError, "address"),
        ((address, (), ((12,),), python, None), ValueError, "inputs"),
        ((address, ((1,),) * 9, ((12,),), python, None), ValueError, "inputs"),
        ((address, ok, ((1,),) * 5, python, None), ValueError, "outputs"),
        ((address, ((0,), (24,), (21,)), ((12,),), python, None), ValueError, "dimension < 1"),
        ((address, ok, ((1, 1, 1, 1, 1),), python, None), ValueError, "outputs"),
        ((address, ok, ((12,),), "not callable", None), TypeError, "fallback"),
        ((address, [(12,)], ((12,),), python, None), TypeError, "inputs"),
    ]
    for args, error, words in bad:
        with pytest.raises(error, match=words):
            fast_type(*args)


def test_without_the_fast_lane_every_call_goes_through_cffi(tmp_path):
    """LEGDYN_FASTCALL=0: FAST_LANE is False, the functions are the Python ones, same bytes."""
    code = (
        "import numpy as np, inspect\n"
        "from generated.c import hexapod as h, _build\n"
        "print(h.FAST_LANE, inspect.isfunction(h.body_dynamics), _build.fastcall_status()[1])\n"
        "a = [np.linspace(-0.3, 0.3, 6) + k for k in range(3)] + [h.default_params()]\n"
        "print(h.body_dynamics(*a).tobytes().hex())\n"
    )
    env = {**os.environ, "LEGDYN_FASTCALL": "0"}
    res = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300
    )
    assert res.returncode == 0, res.stderr
    first, digits = res.stdout.splitlines()
    assert first == "False True disabled by LEGDYN_FASTCALL=0"
    h = C_MODULES["hexapod"]
    a = [np.linspace(-0.3, 0.3, 6) + k for k in range(3)] + [h.default_params()]
    assert digits == h.body_dynamics(*a).tobytes().hex()


def test_build_failures_fall_back_without_error(tmp_path, monkeypatch):
    """No NumPy headers, or a source that does not compile: (None, the reason), nothing raised,
    and ``fast`` then returns the Python function itself."""
    monkeypatch.setenv("LEGDYN_CACHE", str(tmp_path / "cache"))
    empty = tmp_path / "no-numpy"
    empty.mkdir()
    with monkeypatch.context() as m:
        m.setattr(_build.np, "get_include", lambda: str(empty))
        module, reason = _build._fastcall_load(SOURCE)
    assert module is None and reason.startswith("headers not found:") and str(empty) in reason
    broken = tmp_path / "fastcall.c"
    broken.write_text(SOURCE.read_text() + "\nthis does not compile\n")
    module, reason = _build._fastcall_load(broken)
    assert module is None and reason.startswith("could not build or load fastcall.c")
    monkeypatch.setattr(_build, "_fast_state", {"module": None, "reason": reason})
    h = C_MODULES["hexapod"]
    python = h.body_dynamics.__wrapped__
    assert _build.fast(h._ffi, h._lib, "hexapod_body_dynamics", python, {}) is python


@pytest.mark.skipif(CC is None, reason="no C compiler")
def test_source_compiles_warning_free(tmp_path):
    """-std=c99 -Wall -Wextra -Wpedantic -Werror; the Python and NumPy headers as system headers
    (NumPy's own API macros are not -Wpedantic clean)."""
    res = subprocess.run(
        [
            CC,
            *STRICT_CFLAGS,
            "-fPIC",
            "-isystem",
            sysconfig.get_paths()["include"],
            "-isystem",
            np.get_include(),
            "-c",
            str(SOURCE),
            "-o",
            str(tmp_path / "fastcall.o"),
        ],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
