"""Input and ``out=`` checks shared by the generated NumPy and C modules; the cache folder."""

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
    if not _all_finite(arr):
        raise ValueError(f"{name}: contains NaN or inf")
    return arr


_SUM_CHECK = 4096  # entries from which the finiteness check sums instead of allocating a mask


def _all_finite(arr: np.ndarray) -> bool:
    """Whether every entry of a float64 array is finite, without a temporary for big arrays.

    A NaN or an infinity makes the sum NaN or infinite, so a finite sum proves every entry
    finite; only a sum that overflows (or a real NaN) takes the exact, allocating test.
    """
    if arr.size < _SUM_CHECK:
        return bool(np.isfinite(arr).all())
    with np.errstate(over="ignore", invalid="ignore"):
        total = np.add.reduce(arr, axis=None)
    return bool(np.isfinite(total)) or bool(np.isfinite(arr).all())


_F64 = np.dtype(np.float64)


def outputs(
    out, names: tuple[tuple[str, tuple[int, ...]], ...], batch: tuple[int, ...], inputs: tuple
) -> tuple[np.ndarray, ...]:
    """The output arrays of a call: new ones when ``out`` is None, else ``out`` checked.

    ``names`` holds each output's ``(name, trailing shape)``; a function with one output takes
    ``out`` as an array, one with several as a tuple (or list) of arrays in output order. Each
    array must be a writeable, C-contiguous float64 ``numpy.ndarray`` of shape
    ``batch + shape``, sharing no memory with an input or another output; else ``ValueError``
    naming it (``out`` or ``out[k] (name)``). The arrays are returned as given: the call
    writes them and returns them.
    """
    if out is None:
        return tuple(np.empty(batch + shape) for _, shape in names)
    if len(names) == 1:
        arrays, labels = (out,), ("out",)
    else:
        if not isinstance(out, (tuple, list)) or len(out) != len(names):
            expected = ", ".join(n for n, _ in names)
            raise ValueError(f"out: expected a tuple of {len(names)} arrays ({expected})")
        arrays = tuple(out)
        labels = tuple(f"out[{k}] ({n})" for k, (n, _) in enumerate(names))
    for k, (a, label, (_, shape)) in enumerate(zip(arrays, labels, names, strict=True)):
        _check_out(a, label, batch + shape)
        for x in inputs:
            if np.may_share_memory(a, x):
                raise ValueError(f"{label}: shares memory with an input; pass a separate array")
        for b in arrays[:k]:
            if np.may_share_memory(a, b):
                raise ValueError(f"{label}: shares memory with another output")
    return arrays


def _check_out(a, label: str, shape: tuple[int, ...]) -> None:
    if not isinstance(a, np.ndarray):
        raise ValueError(f"{label}: expected a numpy.ndarray, got {type(a).__name__}")
    if a.dtype != _F64:
        raise ValueError(f"{label}: expected dtype float64, got {a.dtype}")
    if a.shape != shape:
        raise ValueError(f"{label}: expected shape {shape}, got {a.shape}")
    if not a.flags.c_contiguous:
        raise ValueError(f"{label}: expected a C-contiguous array (np.ascontiguousarray)")
    if not a.flags.writeable:
        raise ValueError(f"{label}: the array is read-only")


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
