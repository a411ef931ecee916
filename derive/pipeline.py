"""The pipeline as a library: derive a model, lower it (CSE), render every backend, format.

The CLI (``derive/__main__.py``), the tests, the benchmark and ``derive diff`` all call this
module; it never parses arguments and never prints anything but one progress line per model
and step (model, step, time, op counts), so that a user waiting on a long derivation sees
where it is.

:func:`generate` is the whole job: every requested model is derived into a temporary folder
beside ``out`` and only when every model has derived, rendered and been formatted are the
files moved into ``out`` (or, with ``check=True``, compared with it). A failure anywhere
raises :class:`StepError` naming the model and the step, and leaves ``out`` untouched.
"""

from __future__ import annotations

import concurrent.futures
import difflib
import hashlib
import os
import shutil
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from derive.codegen.backend import BACKENDS
from derive.codegen.common import STAMP
from derive.codegen.cse import lower
from derive.codegen.render import ROOT, format_c, format_python, render, stamped
from derive.models import MODELS, load

CACHE = ROOT / ".cache" / "derive"
"""Per-model cache of rendered files, keyed by :func:`cache_key`."""

_TOOLCHAIN = (
    "derive/codegen",
    "derive/mechanics",
    "derive/urdf",
    "derive/pipeline.py",
    "templates",
    "pyproject.toml",
    ".clang-format",
)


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


def render_model(name: str, model, lowered, out: Path) -> list[Path]:
    """Render every backend's files of one derived and lowered model into ``out``."""
    written = []
    for backend in BACKENDS:
        spec = backend.module_spec(model, lowered)
        for template, pattern in backend.TEMPLATES:
            path = out / pattern.format(model=name)
            _write(path, render(template, spec))
            written.append(path)
    return written


def write_package_files(out: Path) -> list[Path]:
    """Write every backend's package-level files into ``out`` (rendered ``PACKAGE_TEMPLATES``
    and stamped copies of the run-time sources, ``PACKAGE_FILES``); return their paths."""
    written = []
    for backend in BACKENDS:
        for template, rel in backend.PACKAGE_TEMPLATES:
            _write(out / rel, render(template, PackageSpec()))
            written.append(out / rel)
        for source, rel in backend.PACKAGE_FILES:
            _write(out / rel, stamped(source, STAMP))
            written.append(out / rel)
    return written


def derive_model(name: str, out: Path) -> list[Path]:
    """Derive one model and render every backend's files into ``out``; return the paths."""
    with _Step(name, "derive") as step:
        model = load(name).build()
    step.done(f"{len(model.functions)} functions")
    return lower_and_render(name, model, out)


def lower_and_render(name: str, model, out: Path) -> list[Path]:
    """The CSE and render steps of one model (timed, reported); the rendered paths."""
    with _Step(name, "cse") as step:
        lowered = tuple(lower(fn) for fn in model.functions)
    ops = ", ".join(f"{fn.name} {fn.op_count}" for fn in lowered)
    step.done(f"{sum(f.op_count for f in lowered)} ops ({ops})")
    with _Step(name, "render") as step:
        written = render_model(name, model, lowered, out)
    step.done(f"{len(written)} files")
    return written


def derive_spec(model, out: Path, package: bool = True) -> list[Path]:
    """Lower and render a :class:`~derive.codegen.spec.ModelSpec` built by the caller (a URDF
    robot, say) into ``out``, laid out like ``generated/``, formatted; with ``package``, the
    package files too (so ``out`` is a complete generated-like folder). Returns the paths."""
    name = model.name
    written = lower_and_render(name, model, Path(out))
    if package:
        written += write_package_files(Path(out))
    with _Step(name, "format") as step:
        format_python([f for f in written if f.suffix == ".py"])
        format_c([f for f in written if f.suffix in (".c", ".h")])
    step.done(f"{len(written)} files")
    return written


def cache_key(name: str) -> str:
    """Hash of everything a model's files depend on: its module, the shared derivation and
    code-generation sources, the templates and the pinned tool configuration."""
    h = hashlib.sha256(name.encode())
    module = ROOT / "derive" / "models" / name
    paths = sorted(q for q in module.rglob("*") if q.is_file()) if module.is_dir() else []
    paths += [p for p in module.parent.glob(f"{name}.*") if p.is_file()]
    for rel in _TOOLCHAIN:
        p = ROOT / rel
        paths += sorted(q for q in p.rglob("*") if q.is_file()) if p.is_dir() else [p]
    for p in paths:
        if not p.exists():
            continue
        if "__pycache__" not in p.parts:
            h.update(str(p.relative_to(ROOT)).encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()[:24]


def is_cached(name: str) -> bool:
    """Whether ``name``'s files for its current sources are in :data:`CACHE`."""
    return (CACHE / name / cache_key(name) / ".complete").exists()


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


def derive_all(models: Sequence[str], out: Path, use_cache: bool = False) -> list[Path]:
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
    new = [f for written in fresh.values() for f in written]
    new += write_package_files(out)
    with _Step("all", "format") as step:
        format_python([f for f in new if f.suffix == ".py"])
        format_c([f for f in new if f.suffix in (".c", ".h")])
    step.done(f"{len(new)} files")
    if use_cache:
        CACHE.mkdir(parents=True, exist_ok=True)
        for name, written in fresh.items():
            _to_cache(name, out, written)
    return cached + new


def unified_diff(fresh: Path, committed: Path, rels: Sequence[Path]) -> list[str]:
    """Unified diff lines of ``rels`` between a committed folder and a fresh one."""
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


@dataclass(frozen=True)
class Generated:
    """What :func:`generate` did: the files (relative to ``out``) and, with ``check``, the
    unified diff of the committed files against the fresh ones (empty when identical)."""

    files: tuple[Path, ...]
    diff: tuple[str, ...]
    seconds: float


def check_models(models: Sequence[str]) -> list[str]:
    """``models`` or, if empty, every model; raises ``KeyError`` naming unknown ones."""
    names = list(models) or list(MODELS)
    unknown = [m for m in names if m not in MODELS]
    if unknown:
        raise KeyError(f"unknown model(s) {unknown}; known: {list(MODELS)}")
    return names


def generate(
    models: Sequence[str], out: Path, *, check: bool = False, use_cache: bool = True
) -> Generated:
    """Derive ``models`` (all if empty) and write them into ``out`` atomically.

    Everything is rendered into a temporary folder beside ``out`` first; the files are moved
    only when every model succeeded. With ``check`` nothing is written: the result carries the
    diff against ``out``. Raises :class:`StepError` (``out`` untouched) or ``KeyError`` for an
    unknown model.
    """
    names = check_models(models)
    out = Path(out).resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    tmp = Path(tempfile.mkdtemp(prefix=".derive-", dir=out.parent))
    try:
        try:
            files = derive_all(names, tmp, use_cache=use_cache)
        except KeyboardInterrupt as e:
            raise StepError("interrupted") from e
        rels = tuple(sorted(f.relative_to(tmp) for f in files))
        if check:
            diff = tuple(unified_diff(tmp, out, rels))
            return Generated(rels, diff, time.perf_counter() - start)
        _move_all(tmp, out, rels)
        return Generated(rels, (), time.perf_counter() - start)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _move_all(src: Path, out: Path, rels: Sequence[Path]) -> None:
    """Move ``src/rel`` onto ``out/rel`` for every rel, all or nothing.

    Each file it replaces is first moved aside into a folder beside ``out``; if any move
    fails (a full disk, Ctrl-C), the new files are removed and the old ones put back, so
    ``out`` is as it was, and the error is raised.
    """
    aside = Path(tempfile.mkdtemp(prefix=".derive-old-", dir=out.parent))
    done: list[tuple[str, Path]] = []  # ("aside" | "placed", rel), in order
    try:
        for rel in rels:
            target = out / rel
            target.parent.mkdir(parents=True, exist_ok=True)
            if target.exists():
                (aside / rel).parent.mkdir(parents=True, exist_ok=True)
                os.replace(target, aside / rel)
                done.append(("aside", rel))
            os.replace(src / rel, target)
            done.append(("placed", rel))
    except BaseException:
        for step, rel in reversed(done):
            if step == "placed":
                (out / rel).unlink(missing_ok=True)
            else:
                os.replace(aside / rel, out / rel)
        raise
    finally:
        shutil.rmtree(aside, ignore_errors=True)


def export_urdf(model: str, overrides: dict[str, float]) -> str:
    """The URDF of a model that has an export (a module-level ``urdf(**overrides)``).

    Raises ``KeyError`` for an unknown model or parameter, ``ValueError`` for a model without
    an export or a bad value.
    """
    name = check_models([model])[0]
    export = getattr(load(name), "urdf", None)
    if export is None:
        raise ValueError(f"model {name!r} has no URDF export")
    return export(**overrides)
