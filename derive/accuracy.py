"""``python -m derive.accuracy [MODEL ...]``: accuracy of the generated code, in units of ε.

For every function, the generated NumPy code (the same CSE'd sequence as C and CasADi, which
agree with it to 1e-12 in the tests) is compared with an mpmath evaluation at 50 significant
digits of the model's own sympy expressions, at random valid points. The error of an output at
a point is ``max_k |got_k - exact_k| / max_k |exact_k|`` (normwise relative, so that entries
that are exactly or nearly zero do not divide by zero), reported in units of the double epsilon
2.2e-16; the table gives the maximum over the points.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from dataclasses import dataclass

import mpmath
import numpy as np
import sympy as sp

from derive.codegen.spec import FunctionSpec
from derive.models import MODELS, load

EPS = float(np.finfo(float).eps)
DIGITS = 50


@dataclass(frozen=True)
class Accuracy:
    """Worst normwise relative error of one function over the points, in units of ε."""

    model: str
    function: str
    points: int
    max_eps: float
    worst_output: str


def random_point(fn: FunctionSpec, ref, rng: np.random.Generator) -> list[np.ndarray]:
    """Inputs as the tests draw them: p = defaults, everything else uniform in ±0.5."""
    return [
        np.asarray(ref.default_params()) if a.name == "p" else rng.uniform(-0.5, 0.5, a.shape)
        for a in fn.inputs
    ]


def _locals_first(fn: FunctionSpec):
    """lambdify's ``cse`` hook: the spec's named intermediates first, evaluated in order."""

    def cse(exprs):
        return list(fn.locals), exprs

    return cse


def measure(
    model: str, points: int = 100, seed: int = 0, skip: frozenset[str] = frozenset()
) -> list[Accuracy]:
    """Accuracy of every function of ``model`` but those named in ``skip``."""
    spec = load(model).build()
    ref = importlib.import_module(f"generated.numpy.{model}")
    rng = np.random.default_rng(seed)
    rows = []
    for fn in spec.functions:
        if fn.name in skip:
            continue
        symbols = [s for a in fn.inputs for s in a.symbols]
        exact_fn = sp.lambdify(
            symbols,
            [list(o.exprs) for o in fn.outputs],
            modules="mpmath",
            cse=_locals_first(fn) if fn.locals else True,
        )
        worst, worst_out, used = 0.0, "", 0
        for _ in range(points):
            args = random_point(fn, ref, rng)
            try:
                got = getattr(ref, fn.name)(*args)
            except ValueError:  # a singular configuration: no value to compare
                continue
            got = got if isinstance(got, tuple) else (got,)
            flat = [mpmath.mpf(float(v)) for a in args for v in np.ravel(a)]
            with mpmath.workdps(DIGITS):
                exact = exact_fn(*flat)
            used += 1
            for o, g, e in zip(fn.outputs, got, exact, strict=True):
                e = np.array([float(v) for v in e])  # rounded once to double, error ≤ ε/2
                scale = np.abs(e).max()
                if scale == 0.0:
                    err = np.abs(np.ravel(g)).max()
                else:
                    err = np.abs(np.ravel(g) - e).max() / scale / EPS
                if err > worst:
                    worst, worst_out = float(err), o.name
        rows.append(Accuracy(model, fn.name, used, worst, worst_out))
    return rows


def table(rows: list[Accuracy]) -> str:
    """A Markdown table of the results."""
    lines = [
        "| model | function | points | max error [ε] | worst output |",
        "|---|---|---|---|---|",
    ]
    lines += [
        f"| {r.model} | `{r.function}` | {r.points} | {r.max_eps:.2f} | `{r.worst_output}` |"
        for r in rows
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m derive.accuracy", description=__doc__)
    parser.add_argument("models", nargs="*", help="models (default: all)")
    parser.add_argument("--points", type=int, default=100)
    args = parser.parse_args(argv)
    rows = [r for m in (args.models or list(MODELS)) for r in measure(m, args.points)]
    print(table(rows))
    worst = max(rows, key=lambda r: r.max_eps)
    print(f"\nworst: {worst.model}.{worst.function} ({worst.worst_output}), {worst.max_eps:.1f} ε")
    return 0


if __name__ == "__main__":
    sys.exit(main())
