"""Every C function of every model over edge-case inputs; run under ASan/UBSan or valgrind.

Used by tests/backends/test_sanitizers.py (``LEGDYN_CFLAGS=-fsanitize=address,undefined``
and the ASan runtime preloaded) and, once, by hand under valgrind memcheck
(docs/reliability.md).
Exits non-zero if any C result differs from NumPy's (rel 1e-12).
"""

from __future__ import annotations

import importlib
import pkgutil
import sys

import numpy as np

import generated.numpy


def inputs(ref, fn, rng, batch):
    out = []
    for name, shape in ref.FUNCTIONS[fn]["inputs"]:
        if name == "p":
            out.append(np.broadcast_to(ref.default_params(), (*batch, *shape)).copy())
        else:
            out.append(rng.uniform(-0.5, 0.5, (*batch, *shape)))
    return out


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
                        if not np.allclose(g, w, rtol=1e-12, atol=1e-12):
                            print(f"{model}.{fn} {batch}: C differs from NumPy")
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
