"""Compile CasADi functions with CasADi's own C code generation, cached by hash.

``build(stem, units)`` writes the C that ``casadi.CodeGenerator`` generates for each unit (a list
of functions), compiles the units in parallel and links them into one shared library, which
``load`` opens for ``casadi.external``. The cache lives in ``$LEGDYN_CACHE`` or
``$XDG_CACHE_HOME/legdyn`` (default ``~/.cache/legdyn``), under ``casadi/``: one folder a hash
of the generated C, the compiler flags, the compiler command, the platform and the CasADi
version, holding the C sources and the library. A build happens in a private temporary folder
that is renamed into place, so concurrent first uses all succeed and a changed source (a new
hash) is built anew.
"""

from __future__ import annotations

import hashlib
import os
import shlex
import shutil
import subprocess
import sysconfig
import tempfile
from collections.abc import Sequence
from pathlib import Path

import casadi as ca

from generated._runtime import cache_dir

# -fno-semantic-interposition: under -fPIC, gcc may not inline the (global) helpers CasADi's C
# defines, casadi_sq among them, since another library could interpose them; with it, it does.
CFLAGS = ("-O3", "-fPIC", "-shared", "-fno-semantic-interposition")
LIBRARY = "lib.so"
_CODEGEN = {"with_header": False}


def c_source(name: str, functions: Sequence[ca.Function]) -> str:
    """The C that CasADi generates for ``functions`` (internal symbols prefixed ``name``)."""
    gen = ca.CodeGenerator(name, _CODEGEN)
    for f in functions:
        gen.add(f)
    return gen.dump()


def compiler_command() -> str:
    """The compiler to call: ``$CC``, else ``cc`` (``gcc``, ``clang`` if there is no ``cc``)."""
    return os.environ.get("CC") or "cc"


def digest(sources: Sequence[str], flags: Sequence[str], cc: str) -> str:
    """16 hex digits of SHA-256 over the sources, flags, compiler, platform and CasADi."""
    h = hashlib.sha256()
    for part in (*sources, " ".join(flags), cc, sysconfig.get_platform(), ca.__version__):
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()[:16]


def build(
    stem: str,
    units: Sequence[Sequence[ca.Function]],
    flags: Sequence[str],
    *,
    compile_missing: bool = True,
) -> Path:
    """The shared library of ``units``: from the cache, or compiled into it on a miss.

    Parameters
    ----------
    stem : str
        A C identifier naming the library (``<model>_<function>``).
    units : sequence of sequences of casadi.Function
        Each unit becomes one C file (compiled in parallel with the others).
    flags : sequence of str
        Compiler flags, for compiling and for linking (``-shared`` among them).
    compile_missing : bool
        Compile on a cache miss (default); when false a miss raises ``FileNotFoundError``.

    Returns
    -------
    pathlib.Path
        The library, ready for :func:`load`.
    """
    sources = [c_source(f"legdyn_{stem}_{k}", fns) for k, fns in enumerate(units)]
    cc = compiler_command()
    folder = cache_dir() / "casadi" / f"{stem}-{digest(sources, flags, cc)}"
    library = folder / LIBRARY
    if not library.exists():
        if not compile_missing:
            raise FileNotFoundError(f"{library}: not compiled yet")
        compile_library(folder, stem, sources, tuple(flags), cc)
    return library


def load(library: Path) -> ca.Importer:
    """The library opened for ``casadi.external(name, importer)``."""
    return ca.Importer(str(library), "dll")


def find_compiler(cc: str) -> list[str]:
    """The compiler command (``$CC`` may carry arguments, e.g. ``ccache gcc``); a
    ``RuntimeError`` saying what to install when there is none."""
    words = shlex.split(cc)
    candidates = [words] if os.environ.get("CC") else [words, ["gcc"], ["clang"]]
    for first, *rest in candidates:
        found = shutil.which(first)
        if found:
            return [found, *rest]
    raise RuntimeError(
        "generated.casadi: compiling needs a C compiler and none was found ("
        + ", ".join(" ".join(c) for c in candidates)
        + " not on PATH). Install one (e.g. 'apt-get install gcc') or set CC, or use the SX "
        "functions (without .compiled())."
    )


def compile_library(
    folder: Path, stem: str, sources: Sequence[str], flags: tuple[str, ...], cc: str
) -> None:
    """Compile ``sources`` into ``folder/lib.so`` via a private folder renamed into place."""
    exe = find_compiler(cc)
    folder.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".build-{stem}-", dir=folder.parent))
    try:
        paths = []
        for k, source in enumerate(sources):
            paths.append(tmp / f"{stem}_{k}.c")
            paths[-1].write_text(source, encoding="utf-8")
        objects = _run_parallel(
            [[*exe, *flags, "-c", str(p), "-o", str(p.with_suffix(".o"))] for p in paths]
        )
        _run_parallel([[*exe, *flags, *map(str, objects), "-o", str(tmp / LIBRARY)]])
        for o in objects:
            o.unlink()
        tmp.chmod(0o755)  # mkdtemp made it private; the library folder is not
        _move_into_place(tmp, folder)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _run_parallel(commands: list[list[str]]) -> list[Path]:
    """Run compiler commands, as many at once as there are cores; their outputs (``-o``)."""
    jobs = max(1, min(len(commands), os.cpu_count() or 1))
    pending, running = list(commands), []
    try:
        while pending or running:
            while pending and len(running) < jobs:
                cmd = pending.pop(0)
                running.append((cmd, subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)))
            cmd, proc = running.pop(0)
            _, err = proc.communicate()
            if proc.returncode != 0:
                raise RuntimeError(
                    f"generated.casadi: the C compiler failed ({' '.join(cmd)}):\n{err[-4000:]}"
                )
    finally:
        for _, proc in running:  # after an error or an interrupt: stop the other compilers
            proc.kill()
            proc.wait()
    return [Path(cmd[cmd.index("-o") + 1]) for cmd in commands]


def _move_into_place(tmp: Path, folder: Path) -> None:
    """Rename the finished build to ``folder``, unless a concurrent build got there first."""
    try:
        os.replace(tmp, folder)
    except OSError:
        if (folder / LIBRARY).exists():
            return  # another process built the same hash: its library is as good as ours
        shutil.rmtree(folder, ignore_errors=True)
        os.replace(tmp, folder)
