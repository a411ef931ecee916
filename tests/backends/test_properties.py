"""Property-based tests (hypothesis) over every generated function of every model and backend.

Each call with mutated input either returns the NumPy backend's result (rel 1e-12) or raises
``ValueError``/``TypeError`` whose message names the argument. Never a crash, never NaN/inf out
of finite in-range input. Mutations: right input; int, float32, bool, complex and object
dtypes; Python lists and scalars; wrong trailing shape; non-contiguous, Fortran-ordered,
read-only and zero-length arrays; NaN and inf entries; broadcast batches.
"""

from __future__ import annotations

import importlib
import pkgutil
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import generated.numpy

MODELS = sorted(
    m.name for m in pkgutil.iter_modules(generated.numpy.__path__) if not m.name.startswith("_")
)
CASES = [
    (model, fn)
    for model in MODELS
    for fn in importlib.import_module(f"generated.numpy.{model}").FUNCTIONS
]
MUTATIONS = (
    "valid",
    "int",
    "float32",
    "bool",
    "complex",
    "object",
    "list",
    "scalar",
    "wrong_shape",
    "non_contiguous",
    "fortran",
    "read_only",
    "zero_length",
    "nan",
    "inf",
    "batch",
)
EXAMPLES = 60
TRIED = {"calls": 0}


def _mod(backend: str, model: str):
    return importlib.import_module(f"generated.{backend}.{model}")


def _valid(ref, fn: str, seed: int, batch=()):
    rng = np.random.default_rng(seed)
    args = []
    for name, shape in ref.FUNCTIONS[fn]["inputs"]:
        if name == "p":
            args.append(np.broadcast_to(ref.default_params(), batch + tuple(shape)).copy())
        else:
            args.append(rng.uniform(-0.5, 0.5, batch + tuple(shape)))
    return args


def _mutate(args, k: int, how: str, ref, fn):
    a = list(args)
    x = a[k]
    if how == "int":
        a[k] = np.round(x).astype(np.int64)
    elif how == "float32":
        a[k] = x.astype(np.float32)
    elif how == "bool":
        a[k] = x > 0
    elif how == "complex":
        a[k] = x.astype(complex)
    elif how == "object":
        a[k] = x.astype(object)
    elif how == "list":
        a[k] = x.tolist()
    elif how == "scalar":
        a[k] = float(x.flat[0])
    elif how == "wrong_shape":
        a[k] = np.concatenate([x.ravel(), [0.0]])
    elif how == "non_contiguous":
        big = np.zeros((*x.shape, 2))
        big[..., 0] = x
        a[k] = big[..., 0]
    elif how == "fortran":
        a = [np.asfortranarray(np.stack([v, v])) for v in a]
    elif how == "read_only":
        y = x.copy()
        y.flags.writeable = False
        a[k] = y
    elif how == "zero_length":
        a = [np.empty((0, *v.shape)) for v in a]
    elif how in ("nan", "inf"):
        y = x.astype(float).copy()
        y.flat[0] = np.nan if how == "nan" else -np.inf
        a[k] = y
    elif how == "batch":
        a[k] = np.stack([x] * 3)
    return a


def _outputs(out):
    return list(out) if isinstance(out, tuple | list) else [out]


def _arg_named(message: str, names: list[str]) -> bool:
    """The message starts with ``name:`` or ``name[k]:``, or names an element ``(name[k])``
    (the runtime's and the guards' forms); or it is the batch-broadcast error."""
    return any(
        message.startswith(f"{n}:")
        or re.match(rf"{re.escape(n)}\[\d+\]:", message)
        or re.search(rf"\({re.escape(n)}\[\d+\]\)", message)
        for n in names
    ) or message.startswith("batch shapes do not broadcast")


@pytest.mark.parametrize(("model", "fn"), CASES, ids=[f"{m}.{f}" for m, f in CASES])
@pytest.mark.parametrize("backend", ["numpy", "c"])
@settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(seed=st.integers(0, 2**32 - 1), how=st.sampled_from(MUTATIONS), which=st.integers(0, 9))
def test_any_input_gives_the_right_answer_or_a_named_error(backend, model, fn, seed, how, which):
    ref = _mod("numpy", model)
    mod = _mod(backend, model)
    names = [n for n, _ in ref.FUNCTIONS[fn]["inputs"]]
    args = _valid(ref, fn, seed)
    k = which % len(args)
    bad = _mutate(args, k, how, ref, fn)
    TRIED["calls"] += 1
    try:
        want = _outputs(
            getattr(ref, fn)(
                *[
                    np.asarray(v, dtype=float) if how not in ("complex", "object", "bool") else v
                    for v in bad
                ]
            )
        )
    except (ValueError, TypeError) as e:
        want = e
    try:
        got = _outputs(getattr(mod, fn)(*bad))
    except (ValueError, TypeError) as e:
        assert _arg_named(str(e), names), f"{type(e).__name__} names no argument: {e}"
        if how in (
            "valid",
            "int",
            "float32",
            "list",
            "non_contiguous",
            "fortran",
            "read_only",
            "zero_length",
            "batch",
        ):
            # acceptable only where the reference also refuses (a singular configuration)
            assert isinstance(want, Exception), f"{how}: valid input refused: {e}"
        return
    assert how not in ("complex", "object", "bool", "nan", "inf", "scalar", "wrong_shape"), (
        f"{how} input was accepted"
    )
    assert not isinstance(want, Exception), f"numpy refused what {backend} accepted: {want}"
    for g, w in zip(got, want, strict=True):
        g, w = np.asarray(g), np.asarray(w)
        assert g.dtype == np.float64 and g.shape == w.shape
        assert np.isfinite(g).all()
        np.testing.assert_allclose(g, w, rtol=1e-12, atol=1e-12)


def test_huge_batch_in_c_matches_numpy():
    """10⁶ states through the C batch path (shared p, stride 0) for each model's function with
    the smallest output (a big function at 10⁶ states would need tens of GB in NumPy's
    reference evaluation, one array per CSE temporary)."""
    for model in MODELS:
        ref, mod = _mod("numpy", model), _mod("c", model)
        fn = min(
            ref.FUNCTIONS,
            key=lambda f: (sum(int(np.prod(s)) for _, s in ref.FUNCTIONS[f]["outputs"]), f),
        )
        args = _valid(ref, fn, 1, batch=(1_000_000,))
        args = [
            a[0] if n == "p" else a
            for a, (n, _) in zip(args, ref.FUNCTIONS[fn]["inputs"], strict=True)
        ]
        try:
            want = _outputs(getattr(ref, fn)(*args))
        except ValueError:  # some state is singular: both refuse
            with pytest.raises(ValueError):
                getattr(mod, fn)(*args)
            continue
        for g, w in zip(_outputs(getattr(mod, fn)(*args)), want, strict=True):
            np.testing.assert_allclose(g, w, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize(("model", "fn"), CASES, ids=[f"{m}.{f}" for m, f in CASES])
def test_casadi_agrees_with_numpy(model, fn):
    """The CasADi function of every model gives the NumPy numbers (rel 1e-12) at 5 random
    points, or both refuse the point."""
    ref, mod = _mod("numpy", model), _mod("casadi", model)
    shapes = [tuple(s) for _, s in ref.FUNCTIONS[fn]["outputs"]]
    for seed in range(5):
        args = _valid(ref, fn, seed)
        try:
            want = _outputs(getattr(ref, fn)(*args))
        except ValueError:
            with pytest.raises(ValueError):
                getattr(mod, fn)(*args)
            continue
        got = _outputs(getattr(mod, fn)(*args))
        for g, w, s in zip(got, want, shapes, strict=True):
            np.testing.assert_allclose(np.asarray(g.full()).reshape(s), w, rtol=1e-12, atol=1e-12)
