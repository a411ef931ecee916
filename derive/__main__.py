"""``python -m derive``: the command line of legdyn's pipeline (it parses and calls; the work
is in :mod:`derive.pipeline`, :mod:`derive.diff`).

Verbs (each has its own ``--help``):

- ``python -m derive [derive] [MODEL ...] [--out DIR] [--check] [--no-cache]``: derive, CSE,
  render and format the models (all by default) into ``generated/`` atomically; ``--check``
  writes nothing and fails (exit 1) with a unified diff if ``--out`` differs.
- ``python -m derive diff [REV]``: which derived equations changed since a revision.
- ``python -m derive urdf MODEL [--param NAME=VALUE ...]``: a model's URDF on stdout.
- ``python -m derive add-urdf PATH --name NAME [--base floating|fixed] [--frames LINK,...]``:
  register a URDF robot as a model (``derive/models/NAME.py`` and ``NAME.urdf``) and derive
  it; bad input exits 2 and writes nothing (:mod:`derive.urdf.register`).
- ``python -m derive package NAME --out DIR``: a standalone package ``DIR/NAME/`` of a derived
  model (numpy, cffi and casadi at run time; no sympy, no legdyn).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from derive import diff, pipeline
from derive.codegen.render import ROOT
from derive.models import MODELS

VERBS = ("derive", "diff", "urdf", "add-urdf", "package")


def _add_derive(sub) -> None:
    p = sub.add_parser(
        "derive",
        help="derive models into generated/ (the default verb)",
        description="Derive, CSE, render and format models; write atomically or --check.",
    )
    p.add_argument("models", nargs="*", help=f"models to derive (default: all: {list(MODELS)})")
    p.add_argument("--out", type=Path, default=ROOT / "generated", help="output folder")
    p.add_argument("--check", action="store_true", help="compare with --out, write nothing")
    p.add_argument(
        "--no-cache",
        action="store_true",
        help="derive every model again even if its sources did not change",
    )
    p.set_defaults(run=_run_derive, verb_parser=p)


def _run_derive(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    try:
        pipeline.check_models(args.models)
    except KeyError as e:
        parser.error(e.args[0])
    out = args.out.resolve()
    try:
        result = pipeline.generate(args.models, out, check=args.check, use_cache=not args.no_cache)
    except pipeline.StepError as e:
        print(f"derive: {e}; {out} left untouched", file=sys.stderr)
        return 1
    if args.check:
        if result.diff:
            sys.stdout.writelines(result.diff)
            print(f"derive --check: {out} differs from a fresh derivation", file=sys.stderr)
            return 1
        print(f"derive --check: {len(result.files)} files identical")
        return 0
    print(f"derive: wrote {len(result.files)} files in {result.seconds:.1f} s")
    return 0


def _add_urdf(sub) -> None:
    p = sub.add_parser(
        "urdf",
        help="print a model's URDF (default parameters, or --param overrides)",
        description="Print the URDF export of a model that has one (default parameters).",
    )
    p.add_argument("model", help="a model with a URDF export (a module-level urdf())")
    p.add_argument(
        "--param", action="append", default=[], metavar="NAME=VALUE", help="override a parameter"
    )
    p.set_defaults(run=_run_urdf, verb_parser=p)


def _run_urdf(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    if args.model not in MODELS:
        parser.error(f"unknown model {args.model!r}; known: {list(MODELS)}")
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
        text = pipeline.export_urdf(args.model, overrides)
    except KeyError as e:
        parser.error(f"--param: {e}")
    except ValueError as e:
        parser.error(str(e))
    sys.stdout.write(text)
    return 0


def _add_add_urdf(sub) -> None:
    p = sub.add_parser(
        "add-urdf",
        help="register a URDF robot as a model and derive it",
        description=(
            "Register the robot of a URDF file as the model NAME (derive/models/NAME.py naming "
            "the URDF, copied beside it as NAME.urdf; meshes are neither needed nor copied) "
            "and derive it into generated/. Bad input (URDF, name, frames) exits with code 2 "
            "and writes nothing."
        ),
    )
    p.add_argument("path", type=Path, help="the URDF file")
    p.add_argument("--name", required=True, help="the model's name (a new Python identifier)")
    p.add_argument(
        "--base",
        choices=("floating", "fixed"),
        default="floating",
        help="floating base (Pinocchio's free-flyer, the default) or fixed to the world",
    )
    p.add_argument(
        "--frames",
        default="",
        metavar="LINK,...",
        help="links to add to the frame functions, beyond the leaf links (comma-separated)",
    )
    # where the model and the generated files go: tests point these at a temporary folder
    p.add_argument("--models-dir", type=Path, default=None, help=argparse.SUPPRESS)
    p.add_argument("--generated", type=Path, default=None, help=argparse.SUPPRESS)
    p.set_defaults(run=_run_add_urdf, verb_parser=p)


def _run_add_urdf(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from derive.urdf import register  # the URDF path loads yourdfpy: only when asked

    frames = tuple(f.strip() for f in args.frames.split(",") if f.strip())
    dirs = {
        "models_dir": args.models_dir or register.MODELS_DIR,
        "generated_dir": args.generated or register.GENERATED_DIR,
    }
    try:
        done = register.add_urdf(args.path, args.name, args.base, frames, **dirs)
    except ValueError as e:  # UrdfError, RegisterError: bad input, nothing written
        print(f"add-urdf: {e}", file=sys.stderr)
        return 2
    except pipeline.StepError as e:
        cause = e.__cause__
        print(f"add-urdf: {e}; nothing written", file=sys.stderr)
        return 2 if isinstance(cause, ValueError) else 1
    print(
        f"add-urdf: model {args.name!r}: wrote {done.model.name}, {done.urdf.name} and "
        f"{len(done.generated)} generated files in {done.seconds:.1f} s"
    )
    return 0


def _add_package(sub) -> None:
    p = sub.add_parser(
        "package",
        help="write a derived model as a standalone Python package",
        description=(
            "Write DIR/NAME/, a standalone package of the derived model NAME: its NumPy, "
            "CasADi and C backends (the two C files, the runtime they import), needing only "
            "numpy, cffi and casadi at run time. Import it with DIR on sys.path: "
            "from NAME.c import NAME."
        ),
    )
    p.add_argument("name", metavar="NAME", help="a derived model")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="the folder to write")
    p.add_argument("--generated", type=Path, default=None, help=argparse.SUPPRESS)
    p.set_defaults(run=_run_package, verb_parser=p)


def _run_package(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from derive.urdf import register

    try:
        target = register.package(
            args.name, args.out, generated_dir=args.generated or register.GENERATED_DIR
        )
    except ValueError as e:
        print(f"package: {e}", file=sys.stderr)
        return 2
    print(f"package: wrote {target}")
    return 0


def parser() -> argparse.ArgumentParser:
    """The argument parser with every verb."""
    top = argparse.ArgumentParser(
        prog="python -m derive",
        description="legdyn: derive legged-robot dynamics and generate NumPy, CasADi and C.",
        epilog="Without a verb, 'derive' is meant: python -m derive hexapod --check",
    )
    sub = top.add_subparsers(dest="verb", metavar="{" + ",".join(VERBS) + "}")
    _add_derive(sub)
    d = sub.add_parser(
        "diff",
        help="which derived equations changed since a git revision",
        description=diff.__doc__.split("\n\n")[0],
    )
    diff.add_arguments(d)
    d.set_defaults(run=lambda args, _p: diff.run(args), verb_parser=d)
    _add_urdf(sub)
    _add_add_urdf(sub)
    _add_package(sub)
    return top


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or (argv[0] not in VERBS and argv[0] not in ("-h", "--help")):
        argv = ["derive", *argv]
    top = parser()
    args = top.parse_args(argv)
    return args.run(args, args.verb_parser)


if __name__ == "__main__":
    sys.exit(main())
