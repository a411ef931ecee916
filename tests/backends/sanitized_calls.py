"""Every C function of every model over edge-case inputs; run under ASan/UBSan or valgrind.

Used by tests/backends/test_sanitizers.py (``LEGDYN_CFLAGS=-fsanitize=address,undefined``
and the ASan runtime preloaded) and, once, by hand under valgrind memcheck
(docs/reliability.md).
Every function is called single, through the AoS batch (``_batch``, via the module) and
through the SoA batch (``_batch_soa``, straight from the cffi library). Exits non-zero if any
C result differs from NumPy's by more than :data:`RTOL` relative (and as much absolute). The
optimised flavour's sines and cosines are within 1 ulp of libm's, and the quadruped's
``propelling_forward_dynamics`` (a closed chain's solve) amplifies that to 1.1e-12 relative
at one of the drawn states (an entry of 181 off by 2.1e-10, under the sanitizers): 1e-11
bounds round-off of that kind; a wrong value or a read out of bounds is far larger.
"""

from __future__ import annotations

import importlib
import pkgutil
import sys

import numpy as np

import generated.numpy

RTOL = 1e-11


def inputs(ref, fn, rng, batch):
    out = []
    for name, shape in ref.FUNCTIONS[fn]["inputs"]:
        if name == "p":
            out.append(np.broadcast_to(ref.default_params(), (*batch, *shape)).copy())
        else:
            out.append(rng.uniform(-0.5, 0.5, (*batch, *shape)))
    return out


def soa(c, model: str, fn: str, args: list[np.ndarray]) -> list[np.ndarray] | None:
    """``<model>_<fn>_batch_soa`` on a batch of states (inputs transposed, leading dimension
    n; the parameters shared, ld = 0); outputs as (n, *shape), or None if it refused."""
    info = c.FUNCTIONS[fn]
    n = args[0].shape[0]
    ffi, lib = c._ffi, c._lib
    keep, cargs = [], []
    for (name, _), a in zip(info["inputs"], args, strict=True):
        flat = np.ascontiguousarray(a.reshape(n, -1))
        t = np.ascontiguousarray(flat[0] if name == "p" else flat.T)
        keep.append(t)
        cargs += [ffi.from_buffer("double[]", t), 0 if name == "p" else n]
    res = [np.full((int(np.prod(shape)), n), np.nan) for _, shape in info["outputs"]]
    st = getattr(lib, f"{model}_{fn}_batch_soa")(
        n, *cargs, *[ffi.from_buffer("double[]", r) for r in res]
    )
    if st != 0:
        return None
    return [r.T.reshape(n, *shape) for r, (_, shape) in zip(res, info["outputs"], strict=True)]


def main() -> int:
    rng = np.random.default_rng(3)
    calls = 0
    models = sorted(
        m.name for m in pkgutil.iter_modules(generated.numpy.__path__) if not m.name.startswith("_")
    )
    for model in models:
        ref = importlib.import_module(f"generated.numpy.{model}")
        c = importlib.import_module(f"generated.c.{model}")
        for fn in ref.FUNCTIONS:
            for batch in ((), (1,), (0,), (257,), (3, 5)):
                args = inputs(ref, fn, rng, batch)
                try:
                    want = getattr(ref, fn)(*args)
                except ValueError:
                    want = None
                try:
                    got = getattr(c, fn)(*args)
                except ValueError:
                    got = None
                calls += 1
                if (want is None) != (got is None):
                    print(f"{model}.{fn} {batch}: numpy and C disagree on refusing")
                    return 1
                if want is not None:
                    for g, w in zip(
                        np.atleast_1d(got) if not isinstance(got, tuple) else got,
                        np.atleast_1d(want) if not isinstance(want, tuple) else want,
                        strict=True,
                    ):
                        if not np.allclose(g, w, rtol=RTOL, atol=RTOL):
                            print(f"{model}.{fn} {batch}: C differs from NumPy")
                            return 1
            # the SoA entry point over 257 states, parameters shared
            args = inputs(ref, fn, rng, (257,))
            try:
                want = getattr(ref, fn)(*args)
                want = list(want) if isinstance(want, tuple) else [want]
            except ValueError:
                want = None
            got = soa(c, model, fn, args)
            calls += 1
            if (want is None) != (got is None):
                print(f"{model}.{fn} soa: numpy and C disagree on refusing")
                return 1
            if want is not None and not all(
                np.allclose(g, np.reshape(w, g.shape), rtol=RTOL, atol=RTOL)
                for g, w in zip(got, want, strict=True)
            ):
                print(f"{model}.{fn} soa: C differs from NumPy")
                return 1
            bad = inputs(ref, fn, rng, (4,))
            bad[0][2].flat[0] = np.nan
            try:
                getattr(c, fn)(*bad)
                print(f"{model}.{fn}: NaN accepted")
                return 1
            except ValueError:
                calls += 1
    print(f"sanitized_calls: {calls} calls, all agree with NumPy")
    return 0


if __name__ == "__main__":
    sys.exit(main())
