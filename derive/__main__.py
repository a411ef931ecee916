"""``python -m derive [MODEL ...] [--out DIR] [--check]``: derive, CSE, render, format.

``python -m derive diff [REV]`` reports which derived equations changed (see derive/diff.py).

Everything is written into a temporary folder first; only when every requested model has
derived, rendered and been formatted are the files moved into ``--out`` (default
``generated/``). With ``--check`` nothing is written: the fresh output is compared with
``--out`` and any difference fails (exit 1) with a unified diff.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import difflib
import hashlib
import math
import os
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from derive.codegen import c_backend, casadi_backend, equations_backend, numpy_backend
from derive.codegen.common import STAMP
from derive.codegen.cse import lower
from derive.codegen.render import ROOT, format_c, format_python, render
from derive.models import MODELS, load

BACKENDS = (numpy_backend, casadi_backend, c_backend, equations_backend)


class StepError(RuntimeError):
    """A failure, with the model and the step it happened in."""


def _say(model: str, step: str, start: float, extra: str = "") -> None:
    print(
        f"{model:>16}: {step:<7} {time.perf_counter() - start:6.2f} s  {extra}".rstrip(), flush=True
    )


def _write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8", newline="\n")


@dataclass(frozen=True)
class PackageSpec:
    """What the package-level templates receive (they list no models: those are found at
    run time, so deriving one model never rewrites another's files)."""

    stamp: str = STAMP


class _Step:
    """Context for one step of one model: times it and names it in any failure."""

    def __init__(self, model: str, step: str) -> None:
        self.model, self.step = model, step

    def __enter__(self) -> _Step:
        self.t0 = time.perf_counter()
        return self

    def __exit__(self, kind, err, _tb) -> None:
        if kind is KeyboardInterrupt:
            raise StepError(f"{self.model}: {self.step} interrupted") from err
        if err is not None and isinstance(err, Exception):
            raise StepError(f"{self.model}: {self.step} failed: {kind.__name__}: {err}") from err

    def done(self, extra: str = "") -> None:
        _say(self.model, self.step, self.t0, extra)


def _render_model(name: str, model, lowered, out: Path) -> list[Path]:
    written = []
    for backend in BACKENDS:
        spec = backend.module_spec(model, lowered)
        for template, pattern in backend.TEMPLATES:
            path = out / pattern.format(model=name)
            _write(path, render(template, spec))
            written.append(path)
    return written


def derive_model(name: str, out: Path) -> list[Path]:
    """Derive one model and render every backend's files into ``out``; return the paths."""
    with _Step(name, "derive") as step:
        model = load(name).build()
    step.done(f"{len(model.functions)} functions")
    with _Step(name, "cse") as step:
        lowered = tuple(lower(fn) for fn in model.functions)
    ops = ", ".join(f"{fn.name} {fn.op_count}" for fn in lowered)
    step.done(f"{sum(f.op_count for f in lowered)} ops ({ops})")
    with _Step(name, "render") as step:
        written = _render_model(name, model, lowered, out)
    step.done(f"{len(written)} files")
    return written


CACHE = ROOT / ".cache" / "derive"
_TOOLCHAIN = (
    "derive/codegen",
    "derive/mechanics",
    "derive/__main__.py",
    "templates",
    "pyproject.toml",
    ".clang-format",
)


def cache_key(name: str) -> str:
    """Hash of everything a model's files depend on: its module, the shared derivation and
    code-generation sources, the templates and the pinned tool configuration."""
    h = hashlib.sha256(name.encode())
    paths = [ROOT / "derive" / "models" / f"{name}.py"]
    for rel in _TOOLCHAIN:
        p = ROOT / rel
        paths += sorted(q for q in p.rglob("*") if q.is_file()) if p.is_dir() else [p]
    for p in paths:
        if "__pycache__" not in p.parts:
            h.update(str(p.relative_to(ROOT)).encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()[:24]


def _from_cache(name: str, out: Path) -> list[Path] | None:
    folder = CACHE / name / cache_key(name)
    if not (folder / ".complete").exists():
        return None
    files = []
    for src in sorted(folder.rglob("*")):
        if src.is_file() and src.name != ".complete":
            dst = out / src.relative_to(folder)
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, dst)
            files.append(dst)
    print(f"{name:>16}: cached  (nothing changed; {len(files)} files)", flush=True)
    return files


def _to_cache(name: str, out: Path, files: list[Path]) -> None:
    folder = CACHE / name / cache_key(name)
    tmp = Path(tempfile.mkdtemp(prefix=f".{name}-", dir=CACHE))
    for f in files:
        dst = tmp / f.relative_to(out)
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(f, dst)
    (tmp / ".complete").write_text("")
    shutil.rmtree(folder, ignore_errors=True)
    folder.parent.mkdir(parents=True, exist_ok=True)
    os.replace(tmp, folder)


def _derive_models(names: list[str], out: Path) -> dict[str, list[Path]]:
    """Derive ``names`` into ``out``, one process a model on as many cores as there are.

    Each model writes only its own files, so the output does not depend on the schedule;
    the first failing model's :class:`StepError` is raised.
    """
    workers = min(len(names), os.cpu_count() or 1, int(os.environ.get("LEGDYN_JOBS", "64")))
    if workers <= 1:
        return {name: derive_model(name, out) for name in names}
    with concurrent.futures.ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {name: pool.submit(derive_model, name, out) for name in names}
        return {name: futures[name].result() for name in names}


def derive_all(models: list[str], out: Path, use_cache: bool = False) -> list[Path]:
    """Derive ``models`` into ``out`` (a fresh folder), with the package files, formatted.

    With ``use_cache``, a model whose sources are unchanged since its last derivation (see
    :func:`cache_key`) is copied from ``.cache/derive`` instead of derived again.
    """
    cached: list[Path] = []
    todo: list[str] = []
    for name in models:
        hit = _from_cache(name, out) if use_cache else None
        if hit is None:
            todo.append(name)
        else:
            cached += hit
    fresh = _derive_models(todo, out)
    package = PackageSpec()
    new = [f for written in fresh.values() for f in written]
    for backend in BACKENDS:
        for template, rel in backend.PACKAGE_TEMPLATES:
            _write(out / rel, render(template, package))
            new.append(out / rel)
    with _Step("all", "format") as step:
        format_python([f for f in new if f.suffix == ".py"])
        format_c([f for f in new if f.suffix in (".c", ".h")])
    step.done(f"{len(new)} files")
    if use_cache:
        CACHE.mkdir(parents=True, exist_ok=True)
        for name, written in fresh.items():
            _to_cache(name, out, written)
    return cached + new


def _diff(fresh: Path, committed: Path, rels: list[Path]) -> list[str]:
    lines: list[str] = []
    for rel in rels:
        new = (fresh / rel).read_text(encoding="utf-8").splitlines(keepends=True)
        old_path = committed / rel
        old = (
            old_path.read_text(encoding="utf-8").splitlines(keepends=True)
            if old_path.exists()
            else []
        )
        lines += difflib.unified_diff(old, new, f"a/{rel}", f"b/{rel}")
    return lines


def _urdf(argv: list[str]) -> int:
    """``python -m derive urdf MODEL [--param NAME=VALUE ...]``: the model's URDF on stdout."""
    parser = argparse.ArgumentParser(
        prog="python -m derive urdf", description="print a model's URDF (default parameters)"
    )
    parser.add_argument("model", help="a model with a URDF export (a module-level urdf())")
    parser.add_argument(
        "--param", action="append", default=[], metavar="NAME=VALUE", help="override a parameter"
    )
    args = parser.parse_args(argv)
    if args.model not in MODELS:
        parser.error(f"unknown model {args.model!r}; known: {list(MODELS)}")
    export = getattr(load(args.model), "urdf", None)
    if export is None:
        parser.error(f"model {args.model!r} has no URDF export")
    overrides: dict[str, float] = {}
    for item in args.param:
        name, sep, value = item.partition("=")
        try:
            overrides[name] = float(value) if sep else float("nan")
        except ValueError:
            parser.error(f"--param {item!r}: VALUE must be a number")
        if not sep or not math.isfinite(overrides[name]):
            parser.error(f"--param {item!r}: expected NAME=VALUE with a finite number")
    try:
        text = export(**overrides)
    except (KeyError, ValueError) as e:
        parser.error(f"--param: {e}")
    sys.stdout.write(text)
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["diff"]:
        from derive import diff

        return diff.main(argv[1:])
    if argv[:1] == ["urdf"]:
        return _urdf(argv[1:])
    parser = argparse.ArgumentParser(prog="python -m derive", description=__doc__.split("\n")[0])
    parser.add_argument(
        "models", nargs="*", help=f"models to derive (default: all: {list(MODELS)})"
    )
    parser.add_argument("--out", type=Path, default=ROOT / "generated", help="output folder")
    parser.add_argument("--check", action="store_true", help="compare, write nothing")
    parser.add_argument(
        "--no-cache",
        action="store_true",
        help="derive every model again even if its sources did not change",
    )
    args = parser.parse_args(argv)
    models = args.models or list(MODELS)
    unknown = [m for m in models if m not in MODELS]
    if unknown:
        parser.error(f"unknown model(s) {unknown}; known: {list(MODELS)}")
    out = args.out.resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    tmp = Path(tempfile.mkdtemp(prefix=".derive-", dir=out.parent))
    try:
        try:
            files = derive_all(models, tmp, use_cache=not args.no_cache)
        except (StepError, KeyboardInterrupt) as e:
            what = str(e) if isinstance(e, StepError) else "interrupted"
            print(f"derive: {what}; {out} left untouched", file=sys.stderr)
            return 1
        rels = sorted(f.relative_to(tmp) for f in files)
        if args.check:
            diff = _diff(tmp, out, rels)
            if diff:
                sys.stdout.writelines(diff)
                print(f"derive --check: {out} differs from a fresh derivation", file=sys.stderr)
                return 1
            print(f"derive --check: {len(rels)} files identical")
            return 0
        for rel in rels:
            target = out / rel
            target.parent.mkdir(parents=True, exist_ok=True)
            os.replace(tmp / rel, target)
        print(f"derive: wrote {len(rels)} files in {time.perf_counter() - start:.1f} s")
        return 0
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
