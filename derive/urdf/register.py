"""Register a URDF robot as a model of the repository, and package a model for another project.

The library side of ``python -m derive add-urdf`` and ``python -m derive package`` (the CLI only
parses arguments).

:func:`add_urdf` checks everything first (the URDF parses and is a valid tree, the name is a
free Python identifier, the extra frames are links), then writes ``<models>/<name>.py`` (a short
model module naming its URDF) and ``<models>/<name>.urdf`` (a copy; meshes are neither needed
nor copied), each atomically, and derives the model into ``generated/`` with
:func:`derive.pipeline.generate`. If the derivation fails, both files are removed again: a bad
robot leaves nothing behind.

:func:`package` copies a derived model's files out of ``generated/`` into a standalone package
``<out>/<name>/`` (the NumPy, CasADi and C modules, the two C files, the runtime helpers they
import), rewriting each ``generated`` import to the package's name, so that it runs with only
numpy, cffi and casadi installed.
"""

from __future__ import annotations

import importlib
import json
import keyword
import os
import re
import shutil
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import derive.models
from derive import pipeline
from derive.codegen.backend import BACKENDS
from derive.codegen.render import ROOT, format_python
from derive.urdf.parse import check_frames, load

MODELS_DIR = Path(derive.models.__file__).resolve().parent
"""Where model modules live (``derive/models``)."""

GENERATED_DIR = ROOT / "generated"
"""Where models are derived to."""

RESERVED = frozenset({"numpy", "casadi", "cffi", "setuptools", "generated", "derive", "legdyn"})
"""Names a model may not take: a package of that name would shadow the module."""

MODEL_TEMPLATE = '''"""{title}

Registered by ``python -m derive add-urdf``; the URDF is read by :mod:`derive.urdf.parse`, the
functions are built by :mod:`derive.urdf.model` (conventions: Pinocchio's). Base: BASE; frames:
the leaf links, and FRAMES.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from derive.codegen.spec import ModelSpec
from derive.urdf.model import build_model
from derive.urdf.parse import load

NAME = "{name}"
URDF = Path(__file__).with_name("{urdf}")
BASE = "{base}"
FRAMES: tuple[str, ...] = {frames}
DERIVATIVES = False  # True: also inverse/forward_dynamics_derivatives (C compiles ~14x longer)


def build() -> ModelSpec:
    """The model's functions, derived from the URDF (named NAME)."""
    tree = dataclasses.replace(load(URDF, BASE), name=NAME)
    return build_model(tree, FRAMES, derivatives=DERIVATIVES)
'''
"""The model module ``add-urdf`` writes (then formatted with ruff)."""


def model_text(name: str, robot: str, urdf: str, base: str, frames: tuple[str, ...]) -> str:
    """The source of the model module of ``name`` (before formatting)."""
    plain = re.fullmatch(r"[\w .+-]{1,40}", robot) is not None and robot != name
    title = f"The robot {robot!r} as the model {name}, from {urdf} beside this file."
    if not plain:
        title = f"The model {name}, from the URDF {urdf} beside this file."
    listed = "(" + "".join(f"{json.dumps(f)}, " for f in frames).rstrip(" ") + ")"
    return MODEL_TEMPLATE.format(title=title, name=name, urdf=urdf, base=base, frames=listed)


class RegisterError(ValueError):
    """Bad input to ``add-urdf`` or ``package``; the message names the argument or file."""


@dataclass(frozen=True)
class Registered:
    """What :func:`add_urdf` wrote: the model module, the URDF copy, the generated files."""

    model: Path
    urdf: Path
    generated: tuple[Path, ...]
    seconds: float


def check_name(name: str, models_dir: Path = MODELS_DIR) -> str:
    """Check that ``name`` can be a new model: an identifier, no keyword, not taken.

    Raises :class:`RegisterError` naming ``--name`` and what was expected.
    """
    if not name.isidentifier() or not name.isascii():
        raise RegisterError(f"--name {name!r}: must be a Python identifier (letters, digits, _)")
    if keyword.iskeyword(name) or keyword.issoftkeyword(name):
        raise RegisterError(f"--name {name!r}: is a Python keyword")
    if name.startswith("_"):
        raise RegisterError(f"--name {name!r}: must not start with '_' (private modules)")
    if name in RESERVED or name in sys.stdlib_module_names:
        raise RegisterError(f"--name {name!r}: would shadow the Python module {name!r}")
    taken = [p.name for p in models_dir.glob(f"{name}*") if p.stem == name or p.name == name]
    if name in derive.models.MODELS or taken:
        raise RegisterError(
            f"--name {name!r}: a model of that name exists ({', '.join(taken) or name}); "
            "choose another name"
        )
    return name


def add_urdf(
    path: str | Path,
    name: str,
    base: str = "floating",
    frames: tuple[str, ...] = (),
    *,
    models_dir: Path = MODELS_DIR,
    generated_dir: Path = GENERATED_DIR,
) -> Registered:
    """Register the URDF ``path`` as the model ``name`` and derive it.

    Parameters
    ----------
    path
        The URDF file (its meshes are not needed).
    name
        The model's name: a Python identifier not used by another model.
    base
        ``"floating"`` (default) or ``"fixed"``.
    frames
        Links to add to the frame functions beyond the leaf links.
    models_dir, generated_dir
        Where the model module and URDF go (``derive/models``) and where it is derived to
        (``generated``); the tests point them at a temporary folder.

    Raises
    ------
    derive.urdf.tree.UrdfError
        For a bad URDF or an unknown frame (nothing written).
    RegisterError
        For a bad name (nothing written).
    pipeline.StepError
        If the derivation fails (the two files written are removed again).
    """
    models_dir, generated_dir = Path(models_dir).resolve(), Path(generated_dir).resolve()
    name = check_name(name, models_dir)
    path = Path(path)
    tree = load(path, base)
    frames = check_frames(tree, tuple(dict.fromkeys(frames)))
    model_file, urdf_file = models_dir / f"{name}.py", models_dir / f"{name}.urdf"
    text = model_text(name, tree.name, urdf_file.name, base, frames)
    written: list[Path] = []
    try:
        _write_atomic(urdf_file, path.read_bytes())
        written.append(urdf_file)
        _write_atomic(model_file, text.encode(), format_python)
        written.append(model_file)
        _register_module(name, models_dir)
        result = pipeline.generate([name], generated_dir, use_cache=models_dir == MODELS_DIR)
    except BaseException:
        for f in written:
            f.unlink(missing_ok=True)
        _unregister_module(name, models_dir)
        raise
    if models_dir != MODELS_DIR:  # a folder outside the repository: leave this process as it was
        _unregister_module(name, models_dir)
    files = tuple(generated_dir / rel for rel in result.files)
    return Registered(model_file, urdf_file, files, result.seconds)


def _write_atomic(target: Path, data: bytes, format_file=None) -> None:
    """Write ``data`` to ``target`` through a temporary file (formatted) and a rename."""
    suffix = target.suffix
    fd, tmp = tempfile.mkstemp(prefix=f".{target.stem}-", suffix=suffix, dir=target.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        if format_file is not None:
            format_file([Path(tmp)])
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _unregister_module(name: str, models_dir: Path) -> None:
    """Undo :func:`_register_module` (the model, its module and a folder outside the repo)."""
    derive.models.MODELS.pop(name, None)
    sys.modules.pop(f"derive.models.{name}", None)
    if models_dir != MODELS_DIR:
        derive.models.__path__[:] = [
            p for p in derive.models.__path__ if Path(p).resolve() != models_dir
        ]


def _register_module(name: str, models_dir: Path) -> None:
    """Make the new module ``derive.models.<name>`` known to this process's pipeline.

    ``derive.models.MODELS`` is listed once at import; a model written afterwards (or in a
    folder other than ``derive/models``) is added to it and to the package's search path.
    """
    if str(models_dir) not in [str(Path(p).resolve()) for p in derive.models.__path__]:
        derive.models.__path__.append(str(models_dir))
    importlib.invalidate_caches()
    derive.models.MODELS[name] = f"derive.models.{name}"


def package_files(name: str) -> list[tuple[str, str]]:
    """``(path in generated/, path in the package)`` of what a standalone package holds.

    The model's NumPy, CasADi and C modules, its two C files and its equations document, and
    the backends' shared files (runtime helpers, C and CasADi build helpers, the fast lane).
    """
    pairs = []
    for backend in BACKENDS:
        for _template, pattern in backend.TEMPLATES:
            rel = pattern.format(model=name)
            if rel.startswith("equations/") and not rel.endswith(".md"):
                continue
            pairs.append((rel, rel))
        shared = [rel for _t, rel in backend.PACKAGE_TEMPLATES]
        shared += [rel for _source, rel in getattr(backend, "PACKAGE_FILES", ())]
        pairs += [(rel, rel) for rel in shared if rel != "__init__.py"]  # the package has its own
    return pairs


_IMPORT = re.compile(r"^(\s*)(from|import)\s+generated(?=[.\s])", re.MULTILINE)
_MODULE = re.compile(r"\bgenerated\.(c|numpy|casadi|_runtime)\b")


def rewrite_imports(text: str, package: str) -> str:
    """Point a generated module at ``package``: its ``from generated...`` statements and every
    dotted module name (``importlib.import_module(f"generated.c.{name}")``, messages)."""
    text = _IMPORT.sub(lambda m: f"{m.group(1)}{m.group(2)} {package}", text)
    return _MODULE.sub(lambda m: f"{package}.{m.group(1)}", text)


PACKAGE_INIT = '''"""{name}: rigid-body dynamics from a URDF, derived by legdyn: NumPy, CasADi, C.

A standalone copy of legdyn's generated modules for this one robot; it needs numpy, and cffi
with a C compiler for the C backend (compiled on first import, cached in ~/.cache/legdyn or
$LEGDYN_CACHE), or casadi for the CasADi backend; neither sympy nor legdyn. With the folder
holding this package on ``sys.path``::

    from {name}.numpy import {name} as dyn      # or {name}.c, {name}.casadi
    M = dyn.mass_matrix(q, dyn.params())

``{name}/equations/{name}.md`` documents the tree, the parameters and every function.
"""

MODELS = ("{name}",)
'''


def package(name: str, out: str | Path, *, generated_dir: Path = GENERATED_DIR) -> Path:
    """Write the standalone package ``<out>/<name>/`` of a derived model; return its folder.

    Raises :class:`RegisterError` for a model that is not derived in ``generated_dir`` or a
    package folder that exists already. The package is assembled in a temporary folder and
    moved into place, so a failure leaves nothing behind.
    """
    generated_dir = Path(generated_dir).resolve()
    if not name.isidentifier():
        raise RegisterError(f"NAME {name!r}: must be a Python identifier")
    if name in RESERVED or name in sys.stdlib_module_names:
        raise RegisterError(f"NAME {name!r}: a package of that name would shadow the module")
    pairs = package_files(name)
    missing = [src for src, _ in pairs if not (generated_dir / src).is_file()]
    if missing:
        raise RegisterError(
            f"NAME {name!r}: not derived in {generated_dir} (missing {', '.join(missing[:3])}); "
            f"derive it first: python -m derive {name}"
        )
    out = Path(out).resolve()
    target = out / name
    if target.exists():
        raise RegisterError(f"--out {out}: {target} exists; remove it or choose another --out")
    out.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{name}-", dir=out))
    try:
        (tmp / "__init__.py").write_text(PACKAGE_INIT.format(name=name), encoding="utf-8")
        for src, dst in pairs:
            data = (generated_dir / src).read_text(encoding="utf-8")
            if dst.endswith(".py"):
                data = rewrite_imports(data, name)
                if _IMPORT.search(data) or _MODULE.search(data):
                    raise RegisterError(f"{src}: an import of 'generated' was not rewritten")
            (tmp / dst).parent.mkdir(parents=True, exist_ok=True)
            (tmp / dst).write_text(data, encoding="utf-8", newline="\n")
        os.replace(tmp, target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return target
