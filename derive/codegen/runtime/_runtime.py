"""Input checks shared by the generated NumPy and C modules; the cache folder of every backend."""

from __future__ import annotations

import contextlib
import math
import os
from pathlib import Path

import numpy as np


def cache_dir() -> Path:
    """Where compiled code is kept: ``$LEGDYN_CACHE``, else ``$XDG_CACHE_HOME/legdyn``, else
    ``~/.cache/legdyn`` (the C modules and fast lane, CasADi's libraries, the bench)."""
    env = os.environ.get("LEGDYN_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "legdyn"


def as_input(value, name: str, shape: tuple[int, ...]) -> np.ndarray:
    """``value`` as a float64 array of trailing shape ``shape``, finite; else raise.

    Raises ``TypeError`` for non-real data (complex, bool, object, strings) and ``ValueError``
    for a wrong trailing shape or a non-finite entry, naming the argument.
    """
    arr = np.asarray(value)
    if arr.dtype.kind not in "iuf":
        raise TypeError(f"{name}: expected real numbers (float or int), got dtype {arr.dtype}")
    arr = arr.astype(np.float64, copy=False)
    nd = len(shape)
    if arr.ndim < nd or arr.shape[arr.ndim - nd :] != shape:
        raise ValueError(
            f"{name}: expected shape (..., {', '.join(map(str, shape))}), got {arr.shape}"
        )
    if not np.isfinite(arr).all():
        raise ValueError(f"{name}: contains NaN or inf")
    return arr


def batch_shape(args: tuple[tuple[str, np.ndarray, int], ...]) -> tuple[int, ...]:
    """Broadcast of the leading (batch) shapes of ``(name, array, trailing ndim)`` triples."""
    try:
        return np.broadcast_shapes(*(a.shape[: a.ndim - nd] for _, a, nd in args))
    except ValueError:
        shapes = ", ".join(f"{n} {a.shape}" for n, a, _ in args)
        raise ValueError(f"batch shapes do not broadcast: {shapes}") from None


def chunks(batch: tuple[int, ...], states: int):
    """Index expressions that split a batch along its first axis into ~``states`` states."""
    if not batch:
        yield ...
        return
    inner = math.prod(batch[1:])
    step = max(1, states // max(1, inner))
    for start in range(0, batch[0], step):
        yield slice(start, start + step)


def part(arr: np.ndarray, ndim: int, batch: tuple[int, ...], index) -> np.ndarray:
    """The piece of an input for one chunk (inputs broadcast along the first axis are whole)."""
    if index is ... or arr.ndim - ndim < len(batch) or arr.shape[0] == 1:
        return arr
    return arr[index]


def check_guard(value, threshold: float, message: str) -> None:
    """Raise ``ValueError(message)`` where ``value > threshold`` fails (a singularity).

    A NaN value (a guard computed at the singularity itself, e.g. 0/0) fails too.
    """
    if not np.all(np.asarray(value) > threshold):
        raise ValueError(message)


def make_params(names: tuple[str, ...], defaults: tuple[float, ...], overrides: dict) -> np.ndarray:
    """Default parameters with overrides by name; an unknown name raises ``KeyError``."""
    p = np.array(defaults, dtype=np.float64)
    index = {n: i for i, n in enumerate(names)}
    for key, val in overrides.items():
        if key not in index:
            raise KeyError(f"unknown parameter {key!r}; known: {', '.join(names)}")
        v = float(val)
        if not np.isfinite(v):
            raise ValueError(f"parameter {key}: must be finite, got {val!r}")
        p[index[key]] = v
    return p


def float_errors(quiet: bool):
    """Silence NumPy's divide and invalid warnings (``quiet``) where they carry no news: a
    select computes its untaken branch too, and a guard computed at a singular state may be
    inf or NaN where the guard then raises ``ValueError``. Else a context that does nothing."""
    return np.errstate(divide="ignore", invalid="ignore") if quiet else contextlib.nullcontext()
