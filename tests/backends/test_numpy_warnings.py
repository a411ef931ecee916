"""The NumPy backend warns of nothing: a call returns finite outputs or raises ValueError.

Every function of every model is called with NumPy's warnings turned into errors at random
states, at the states a guard refuses (zeros, integers, multiples of pi/2: leg lengths of 0,
gimbal lock, stretched legs) and in batches that mix both; a RuntimeWarning (e.g. "invalid
value encountered in divide" from a guard computed at its singularity) fails the test.
"""

from __future__ import annotations

import importlib
import warnings

import numpy as np
import pytest

from generated import MODELS

CASES = [
    (model, fn)
    for model in MODELS
    for fn in importlib.import_module(f"generated.numpy.{model}").FUNCTIONS
]


def _states(mod, fn: str) -> list[list[np.ndarray]]:
    """Argument lists: random in [-0.5, 0.5] and [-3, 3], zeros, integers, k pi/2 entries,
    and a batch of all of those (p is always the defaults)."""
    rng = np.random.default_rng(12)
    inputs = mod.FUNCTIONS[fn]["inputs"]

    def make(draw):
        return [mod.default_params() if n == "p" else draw(tuple(s)) for n, s in inputs]

    cases = [
        *(make(lambda s: rng.uniform(-0.5, 0.5, s)) for _ in range(4)),
        *(make(lambda s: rng.uniform(-3.0, 3.0, s)) for _ in range(4)),
        make(np.zeros),
        make(np.ones),
        *(make(lambda s: rng.integers(-2, 3, s).astype(float)) for _ in range(4)),
        *(make(lambda s: rng.integers(-2, 3, s) * (np.pi / 2)) for _ in range(4)),
    ]
    batch = [
        np.stack([c[k] for c in cases]) if n != "p" else mod.default_params()
        for k, (n, _) in enumerate(inputs)
    ]
    return [*cases, batch]


@pytest.mark.parametrize(("model", "fn"), CASES, ids=[f"{m}.{f}" for m, f in CASES])
def test_no_floating_point_warning_with_a_result_or_an_error(model, fn):
    mod = importlib.import_module(f"generated.numpy.{model}")
    results = {"ok": 0, "refused": 0}
    for args in _states(mod, fn):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            try:
                out = getattr(mod, fn)(*args)
            except ValueError:
                results["refused"] += 1
                continue
        for o in out if isinstance(out, tuple) else (out,):
            assert np.isfinite(o).all(), f"{fn}: non-finite output without an error"
        results["ok"] += 1
    assert results["ok"] + results["refused"] == 19
