"""Plant each edit of :mod:`tests.mutation.mutations` in a copy of the repository and see
which test catches it.

For every edit: copy the sources (never ``.venv``, ``.git`` or caches) into a temporary folder,
apply the edit (an edit whose text is not found is an error, never a silent pass), derive the
affected model there, run that model's tests there (``PYTHONPATH`` = the copy, ``LEGDYN_CACHE``
inside the temporary folder, so every C and CasADi library is rebuilt from the mutated
sources) and print one row: edit | model | caught? | by which test. The toolchain tests
(regeneration against the committed tree) are left out: they would flag every edit.

    python -m tests.mutation.run [--only NAME ...] [--model MODEL] [--exclude FILE ...] [--keep]

Exit status 1 if any edit is uncaught. Costly: a hexapod or tripod edit takes ~1 min, a
quadruped edit a few minutes (mostly its derivation).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

if __package__ in (None, ""):  # run as a script: make ``tests.mutation`` importable
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from tests.mutation.mutations import MUTATIONS, Mutation

ROOT = Path(__file__).resolve().parents[2]
COPIED = (
    "derive",
    "templates",
    "generated",
    "tests",
    "studies",
    "bench",
    "docs",
    "pyproject.toml",
    ".clang-format",
    "Makefile",
    "README.md",
)
_IGNORE = shutil.ignore_patterns("__pycache__", ".cache", ".pytest_cache", ".hypothesis", "out")

# The tests that can see a derivation bug of each model (the toolchain group cannot: it
# compares with the committed files, which every edit changes).
TESTS: dict[str, tuple[str, ...]] = {
    "hexapod": (
        "tests/derivation/test_defaults.py",
        "tests/derivation/test_hexapod_contact.py",
        "tests/derivation/test_hexapod_physics.py",
        "tests/derivation/test_derivation.py",
        "tests/backends/test_hexapod_backends.py",
        "tests/studies/test_hexapod_gait_study.py",
        "tests/studies/test_unicycle_planning.py",
    ),
    "tripod_contact": (
        "tests/derivation/test_defaults.py",
        "tests/derivation/test_tripod_geometry.py",
        "tests/derivation/test_tripod_contact.py",
    ),
    "quadruped": (
        "tests/derivation/test_defaults.py",
        "tests/derivation/test_quadruped_params.py",
        "tests/derivation/test_quadruped.py",
        "tests/derivation/test_pinocchio.py",
        "tests/studies/test_quadruped_walk.py",
    ),
}


@dataclass
class Outcome:
    """What happened to one edit."""

    mutation: Mutation
    caught: bool
    by: str
    seconds: float


def pattern(old: str) -> re.Pattern[str]:
    """``old`` as a regular expression in which any whitespace run matches any other."""
    parts = [re.escape(p) for p in old.split()]
    return re.compile(r"\s+".join(parts))


def candidates(root: Path, rel: str) -> list[Path]:
    """``rel`` itself, or, if it has become a package (``x.py`` -> ``x/``), its modules."""
    path = root / rel
    if path.is_file():
        return [path]
    package = path.with_suffix("")
    if package.is_dir():
        return sorted(package.rglob("*.py"))
    raise FileNotFoundError(f"{rel}: neither the module nor a package {package.name}/ exists")


def apply(root: Path, m: Mutation) -> Path:
    """Plant ``m`` in the copy at ``root``; returns the edited file.

    Raises ``LookupError`` unless ``m.old`` occurs exactly once in the module or package.
    """
    rx = pattern(m.old)
    hits = []
    for path in candidates(root, m.file):
        text = path.read_text(encoding="utf-8")
        hits += [(path, text, match) for match in rx.finditer(text)]
    if len(hits) != 1:
        raise LookupError(f"{m.name}: old text found {len(hits)} times in {m.file}: {m.old!r}")
    path, text, match = hits[0]
    path.write_text(text[: match.start()] + m.new + text[match.end() :], encoding="utf-8")
    return path


def copy_repo(dst: Path) -> None:
    """The sources of the repository, without .venv, .git or any cache."""
    for name in COPIED:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dst / name, ignore=_IGNORE, symlinks=True)
        elif src.is_file():
            shutil.copy2(src, dst / name)


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def _first_failure(output: str) -> str:
    for line in output.splitlines():
        if line.startswith(("FAILED ", "ERROR ")):
            return line.split(" ", 1)[1].split(" - ")[0]
    return "pytest failed (see output)"


def run_one(
    m: Mutation, keep: bool = False, verbose: bool = False, exclude: tuple[str, ...] = ()
) -> Outcome:
    """Copy, plant, derive, test: the :class:`Outcome` of one edit."""
    start = time.perf_counter()
    tmp = Path(tempfile.mkdtemp(prefix=f"legdyn-mutant-{m.name}-"))
    repo = tmp / "repo"
    try:
        repo.mkdir()
        copy_repo(repo)
        apply(repo, m)
        env = {
            **os.environ,
            "PYTHONPATH": str(repo),
            "LEGDYN_CACHE": str(tmp / "cache"),
            "PYTHONDONTWRITEBYTECODE": "1",
        }
        before = _snapshot(repo / "generated")
        derive = subprocess.run(
            [sys.executable, "-m", "derive", m.model, "--no-cache"],
            cwd=repo,
            env=env,
            capture_output=True,
            text=True,
        )
        if derive.returncode != 0:
            tail = (derive.stderr or derive.stdout).strip().splitlines()[-1:]
            return Outcome(m, True, f"derive failed: {' '.join(tail)}", time.perf_counter() - start)
        if _snapshot(repo / "generated") == before:
            seconds = time.perf_counter() - start
            return Outcome(m, False, "equivalent: generated/ unchanged", seconds)
        tests = [t for t in TESTS[m.model] if (repo / t).exists() and t not in exclude]
        cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests]
        result = subprocess.run(cmd, cwd=repo, env=env, capture_output=True, text=True)
        if verbose:
            print(result.stdout[-4000:], result.stderr[-2000:], sep="\n", flush=True)
        if result.returncode == 0:
            return Outcome(m, False, "-", time.perf_counter() - start)
        if result.returncode not in (1,):
            return Outcome(
                m, False, f"pytest error {result.returncode}", time.perf_counter() - start
            )
        return Outcome(m, True, _first_failure(result.stdout), time.perf_counter() - start)
    finally:
        if keep:
            print(f"kept {tmp}", flush=True)
        else:
            shutil.rmtree(tmp, ignore_errors=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", nargs="+", default=(), help="run only these edits (names)")
    parser.add_argument("--model", help="run only the edits of this model")
    parser.add_argument("--keep", action="store_true", help="keep the temporary copies")
    parser.add_argument(
        "--exclude",
        nargs="+",
        default=(),
        help="leave these test files out (e.g. to see what the rest of the suite catches)",
    )
    parser.add_argument("--verbose", action="store_true", help="print pytest's output")
    parser.add_argument("--list", action="store_true", help="list the edits and exit")
    args = parser.parse_args(argv)
    known = {m.name for m in MUTATIONS}
    unknown = sorted(set(args.only) - known)
    if unknown:
        parser.error(f"--only: unknown edit(s) {unknown}; known: {sorted(known)}")
    todo = [
        m
        for m in MUTATIONS
        if (not args.only or m.name in args.only) and (not args.model or m.model == args.model)
    ]
    # the quadruped's derivation is the costly one: its edits go last
    todo.sort(key=lambda m: m.model == "quadruped")
    if args.list:
        for m in todo:
            print(f"{m.name:<24} {m.model:<15} {m.bug}")
        return 0
    rows = []
    print("| edit | model | caught? | by which test | s |", flush=True)
    print("|---|---|---|---|---|", flush=True)
    for m in todo:
        o = run_one(m, keep=args.keep, verbose=args.verbose, exclude=tuple(args.exclude))
        rows.append(o)
        mark = "yes" if o.caught else "**no**"
        print(f"| {m.name} | {m.model} | {mark} | {o.by} | {o.seconds:.0f} |", flush=True)
    missed = [o.mutation.name for o in rows if not o.caught]
    tail = f"; missed: {missed}" if missed else ""
    print(f"\n{len(rows) - len(missed)}/{len(rows)} caught{tail}")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
