"""``python -m derive diff [REV] [--allow NAME ...]``: which physics changed since a revision.

Compares the derived equations of the working tree (a fresh derivation, or with
``--no-derive`` the working tree's ``generated/equations/*.json``) with those committed at
``REV`` (default: the merge base of HEAD with main). Per model, function and output it prints
whether the expressions are unchanged, changed only textually (same mathematics in a new form:
equal at random points to 1e-9 relative), or changed mathematically (the old and the new forms
are shown). Exit status 1 on a mathematical change, unless ``--allow`` names it
(``model``, ``model.function`` or ``model.function.output``); ``--report-only`` always exits 0.
"""

from __future__ import annotations

import argparse
import functools
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import sympy as sp
from sympy.printing.numpy import NumPyPrinter

from derive.codegen.render import ROOT

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_CALL = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)\(")
RTOL = 1e-9
POINTS = 8


def _git(*args: str) -> str:
    return subprocess.run(
        ["git", *args], cwd=ROOT, check=True, capture_output=True, text=True
    ).stdout


def default_revision() -> str:
    """The merge base of HEAD with main (HEAD itself on main)."""
    try:
        return _git("merge-base", "HEAD", "main").strip()
    except subprocess.CalledProcessError:
        return "HEAD"


def records_at(rev: str) -> dict[str, dict]:
    """The committed ``generated/equations/*.json`` at ``rev``."""
    names = _git("ls-tree", "--name-only", f"{rev}:generated/equations/").split()
    out = {}
    for n in names:
        if n.endswith(".json"):
            out[n[: -len(".json")]] = json.loads(_git("show", f"{rev}:generated/equations/{n}"))
    return out


def records_in(folder: Path) -> dict[str, dict]:
    return {p.stem: json.loads(p.read_text()) for p in sorted(folder.glob("*.json"))}


def parse(text: str) -> sp.Expr:
    """Sympy text back to an expression; every name not called is a real symbol."""
    called = set(_CALL.findall(text))
    local = {n: sp.Symbol(n, real=True) for n in set(_NAME.findall(text)) - called}
    return sp.parse_expr(text, local_dict=local, evaluate=False)


def program(fn: dict):
    """A NumPy function evaluating a recorded CSE'd program: ``f(*inputs) -> {output: list}``."""
    printer = NumPyPrinter({"fully_qualified_modules": True, "strict": False})
    inputs = [n for names in fn["inputs"].values() for n in names]
    lines = [f"def f({', '.join(inputs)}):"]
    lines += [f"    {t} = {printer.doprint(parse(e))}" for t, e in fn.get("temps", [])]
    outs = ", ".join(
        f"{name!r}: [{', '.join(printer.doprint(parse(e)) for e in exprs)}]"
        for name, exprs in fn["outputs"].items()
    )
    lines.append(f"    return {{{outs}}}")
    scope: dict = {"numpy": np, "functools": functools}
    exec("\n".join(lines), scope)  # our own recorded expressions, nothing from outside
    return scope["f"], len(inputs)


def agreeing_outputs(old: dict, new: dict, rng: np.random.Generator) -> set[str]:
    """Outputs of two recorded programs that agree at random points (rel 1e-9)."""
    if old["inputs"] != new["inputs"]:
        return set()
    f_old, n = program(old)
    f_new, _ = program(new)
    same = set(old["outputs"]) & set(new["outputs"])
    with np.errstate(all="ignore"):
        for _ in range(POINTS):
            x = rng.uniform(-1, 1, n)
            a, b = f_old(*x), f_new(*x)
            for name in list(same):
                va = np.array(a[name], dtype=float)
                vb = np.array(b[name], dtype=float)
                scale = max(1.0, float(np.nanmax(np.abs(va), initial=0.0)))
                if va.shape != vb.shape or not np.allclose(
                    va, vb, rtol=RTOL, atol=RTOL * scale, equal_nan=True
                ):
                    same.discard(name)
    return same


def _short(text: str, n: int = 240) -> str:
    return text if len(text) <= n else text[:n] + f" ... ({len(text)} chars)"


def compare(old: dict[str, dict], new: dict[str, dict], allow: set[str]) -> tuple[list[str], int]:
    """Report lines and the number of mathematical changes not allowed."""
    rng = np.random.default_rng(0)
    lines, blocking = [], 0
    for model in sorted(set(old) | set(new)):
        if model not in old or model not in new:
            lines.append(f"{model}: {'added' if model in new else 'removed'}")
            continue
        fo, fn = old[model]["functions"], new[model]["functions"]
        for func in sorted(set(fo) | set(fn)):
            if func not in fo or func not in fn:
                lines.append(f"{model}.{func}: {'added' if func in fn else 'removed'}")
                continue
            a, b = fo[func], fn[func]
            if a["inputs"] != b["inputs"]:
                lines.append(f"{model}.{func}: inputs changed {a['inputs']} -> {b['inputs']}")
            same_temps = a.get("temps", []) == b.get("temps", [])
            agree = None
            for out in sorted(set(a["outputs"]) | set(b["outputs"])):
                name = f"{model}.{func}.{out}"
                if out not in a["outputs"] or out not in b["outputs"]:
                    lines.append(f"{name}: {'added' if out in b['outputs'] else 'removed'}")
                    continue
                if same_temps and a["outputs"][out] == b["outputs"][out]:
                    lines.append(f"{name}: unchanged")
                    continue
                agree = agreeing_outputs(a, b, rng) if agree is None else agree
                if out in agree:
                    lines.append(f"{name}: textual change only (same mathematics)")
                    continue
                allowed = bool({model, f"{model}.{func}", name} & allow)
                lines.append(f"{name}: MATHEMATICAL CHANGE{' (allowed)' if allowed else ''}")
                for k, (x, y) in enumerate(zip(a["outputs"][out], b["outputs"][out], strict=False)):
                    if x != y or not same_temps:
                        lines.append(f"    [{k}] old: {_short(x)}")
                        lines.append(f"    [{k}] new: {_short(y)}")
                if not same_temps:
                    lines.append(
                        "    (forms in terms of each revision's CSE temporaries t0, t1, ...)"
                    )
                blocking += 0 if allowed else 1
    return lines, blocking


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The arguments of ``python -m derive diff``."""
    parser.add_argument("rev", nargs="?", help="git revision (default: merge base with main)")
    parser.add_argument("--allow", action="append", default=[], help="allowed change")
    parser.add_argument(
        "--no-derive",
        action="store_true",
        help="use the working tree's generated/equations instead of deriving",
    )
    parser.add_argument("--report-only", action="store_true", help="always exit 0")


def run(args: argparse.Namespace) -> int:
    """Compare, print the report, return the exit status."""
    rev = args.rev or default_revision()
    old = records_at(rev)
    if args.no_derive:
        new = records_in(ROOT / "generated" / "equations")
    else:
        from derive.models import MODELS
        from derive.pipeline import derive_all

        with tempfile.TemporaryDirectory() as tmp:
            derive_all(list(MODELS), Path(tmp))
            new = records_in(Path(tmp) / "equations")
    print(f"derive diff: working tree against {rev}")
    lines, blocking = compare(old, new, set(args.allow))
    print("\n".join(lines))
    changed = sum("MATHEMATICAL" in line for line in lines)
    print(f"{changed} mathematical change(s), {blocking} not allowed")
    return 0 if args.report_only or blocking == 0 else 1


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m derive diff", description=__doc__)
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
