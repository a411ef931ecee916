"""Robots of the installed example-robot-data, derived by legdyn's pipeline into a cache.

Three pieces the tests and the studies share:

- :func:`example_robot` finds a URDF of the installed ``example-robot-data`` package (never
  copied into the repository);
- :func:`import_isolated` imports the generated modules of a second generated-like folder;
- :func:`derive_cached` derives a URDF robot once into ``$LEGDYN_CACHE/urdf`` (a folder keyed
  by a hash of the URDF's bytes, the derivation settings and every source under ``derive/`` and
  ``templates/``) and imports its backends; a second call with nothing changed reuses it.

The generated modules import their package as ``generated`` (``from generated import
_runtime``, ``from generated.c import _build``, which finds the C source beside itself), so a
second generated-like folder cannot sit beside the repository's under another name. Its
modules are imported with ``sys.modules``' ``generated*`` entries set aside and the folder
first on ``sys.path``; afterwards the repository's entries are put back. The imported modules
keep references to their own ``_runtime`` and ``_build``, so they keep working, side by side
with ``generated.*`` of the repository.
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib
import importlib.metadata
import os
import shutil
import sys
import tempfile
from pathlib import Path
from types import ModuleType

BACKENDS = ("numpy", "casadi", "c")
SOLO12 = "solo_description/robots/solo12.urdf"
SOLO12_FEET = ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")


def example_robot(rel: str) -> Path:
    """A URDF of the installed example-robot-data.

    Parameters
    ----------
    rel : the file below the package's ``robots`` folder, e.g.
        ``"solo_description/robots/solo12.urdf"``.

    Returns
    -------
    Path
        The installed file, found through the package's installed file list (it installs
        under ``cmeel.prefix``).

    Raises
    ------
    FileNotFoundError
        If the package is not installed (it is a dev extra) or has no such file.
    """
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError as e:
        raise FileNotFoundError("example-robot-data is not installed (dev extras)") from e
    suffix = f"example-robot-data/robots/{rel}"
    for f in dist.files or ():
        if str(f).replace("\\", "/").endswith(suffix):
            return Path(dist.locate_file(f))
    raise FileNotFoundError(f"example-robot-data has no robots/{rel}")


def import_isolated(
    folder: Path, name: str, backends: tuple[str, ...] = BACKENDS
) -> dict[str, ModuleType]:
    """Import ``generated.<backend>.<name>`` from ``folder`` without disturbing ``generated``.

    Parameters
    ----------
    folder : the folder that holds the ``generated`` package (its parent, not the package).
    name : the model name.
    backends : which of ``numpy``, ``casadi``, ``c`` to import (the C one compiles on first
        import, cached under ``$LEGDYN_CACHE``).

    Returns
    -------
    dict
        Backend name to module.
    """
    saved = {k: v for k, v in sys.modules.items() if k == "generated" or k.startswith("generated.")}
    for k in saved:
        del sys.modules[k]
    sys.path.insert(0, str(folder))
    try:
        return {b: importlib.import_module(f"generated.{b}.{name}") for b in backends}
    finally:
        sys.path.remove(str(folder))
        for k in [k for k in sys.modules if k == "generated" or k.startswith("generated.")]:
            del sys.modules[k]
        sys.modules.update(saved)


def cache_root() -> Path:
    """The generated modules' cache folder (``_runtime.cache_dir``: ``$LEGDYN_CACHE``, else
    ``$XDG_CACHE_HOME/legdyn``, else ``~/.cache/legdyn``)."""
    from derive.codegen.runtime._runtime import cache_dir

    return cache_dir()


def derive_key(urdf: Path, name: str, frames: tuple[str, ...], base: str, derivatives: bool) -> str:
    """Hash of the URDF's bytes, the settings and every file under ``derive/`` and
    ``templates/`` (what a derivation depends on), 24 hex digits."""
    from derive.codegen.render import ROOT

    h = hashlib.sha256()
    for part in (name, ",".join(frames), base, str(derivatives)):
        h.update(part.encode() + b"\0")
    h.update(Path(urdf).read_bytes() + b"\0")
    for top in ("derive", "templates"):
        for f in sorted((ROOT / top).rglob("*")):
            if f.is_file() and "__pycache__" not in f.parts:
                h.update(str(f.relative_to(ROOT)).encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()[:24]


@dataclasses.dataclass(frozen=True)
class CachedRobot:
    """A derived URDF robot: the folder holding its ``generated`` package, whether it came
    from the cache, and its imported backend modules."""

    name: str
    urdf: Path
    folder: Path
    cached: bool
    modules: dict[str, ModuleType]


def derive_cached(
    urdf: Path,
    name: str,
    frames: tuple[str, ...] = (),
    base: str = "floating",
    derivatives: bool = False,
    backends: tuple[str, ...] = BACKENDS,
    cache: Path | None = None,
) -> CachedRobot:
    """Derive ``urdf`` as ``name`` into the cache (once per :func:`derive_key`) and import it.

    Parameters
    ----------
    urdf : the URDF file.
    name : the model name (an identifier).
    frames, base, derivatives : as :func:`derive.urdf.model.build_model` and
        :func:`derive.urdf.parse.load`.
    backends : the backends to import.
    cache : the cache folder; default ``cache_root() / "urdf"``.

    Returns
    -------
    CachedRobot
        ``folder`` is ``<cache>/<name>-<key>``; its ``generated`` package holds the files.
    """
    from derive.pipeline import derive_spec
    from derive.urdf.model import build_model
    from derive.urdf.parse import load

    root = Path(cache) if cache is not None else cache_root() / "urdf"
    key = derive_key(Path(urdf), name, tuple(frames), base, derivatives)
    final = root / f"{name}-{key}"
    cached = (final / ".complete").exists()
    if not cached:
        root.mkdir(parents=True, exist_ok=True)
        work = Path(tempfile.mkdtemp(prefix=f".{name}-", dir=root))
        try:
            tree = dataclasses.replace(load(Path(urdf), base=base), name=name)
            derive_spec(build_model(tree, tuple(frames), derivatives), work / "generated")
            (work / ".complete").write_text("")
        except BaseException:
            shutil.rmtree(work, ignore_errors=True)
            raise
        if final.exists():  # an incomplete folder left by an interrupted run
            shutil.rmtree(final, ignore_errors=True)
        try:
            os.replace(work, final)
        except OSError:  # another process finished first: keep its folder
            shutil.rmtree(work, ignore_errors=True)
    modules = import_isolated(final, name, backends)
    return CachedRobot(name, Path(urdf), final, cached, modules)


def compiled_isolated(module: ModuleType) -> object:
    """``module.compiled(True)`` of a generated CasADi module imported by
    :func:`import_isolated`.

    The generated ``compiled`` finds its module as ``sys.modules[__name__]``, which the
    isolated import has put back to the repository's entries; it is entered there for the
    call (the compiled module keeps its own references afterwards) and the previous entry,
    if any, restored.
    """
    name = module.__name__
    missing = object()
    saved = sys.modules.get(name, missing)
    sys.modules[name] = module
    try:
        return module.compiled(True)
    finally:
        if saved is missing:
            del sys.modules[name]
        else:
            sys.modules[name] = saved
