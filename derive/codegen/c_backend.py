"""C99 backend: ``generated/c/<model>.{c,h}`` and the cffi wrapper ``generated/c/<model>.py``.

This module is the backend's entry (``TEMPLATES``, ``module_spec``) and the portable C of a
function (prototypes, input checks, guards, the straight-line body); the optimised flavour's
trig table, lanes and splits are in ``c_lanes.py``, the cffi wrapper's strings in
``c_wrapper.py``.

Status codes of every C function: 0 success; ``k`` (1-based) input ``k`` holds NaN or inf;
``GUARD_BASE + j`` the configuration is singular by guard ``j`` (see the header comments).
"""

from __future__ import annotations

from dataclasses import dataclass

from derive.codegen.c_lanes import CLanes, COutput, CSplit, CTrig, body, lanes_spec, split_spec
from derive.codegen.c_parts import CParts, parts_spec
from derive.codegen.c_wrapper import CWrapper, grain, wrapper_spec
from derive.codegen.common import (
    STAMP,
    ParamRow,
    docstring,
    functions_literal,
    out_doc,
    param_rows,
    threads_doc,
)
from derive.codegen.cse import Lowered
from derive.codegen.printers import CPrinter
from derive.codegen.spec import ModelSpec

GUARD_BASE = 100
TEMPLATES = (
    ("c/model.h.jinja", "c/{model}.h"),
    ("c/model.c.jinja", "c/{model}.c"),
    ("c/wrapper.py.jinja", "c/{model}.py"),
)
PACKAGE_TEMPLATES = (
    ("c/fastcall.c.jinja", "c/_fastcall/fastcall.c"),  # the fast lane (see runtime/c/_build.py)
)
PACKAGE_FILES = (  # derive/codegen/runtime/<source>, copied with the stamp
    ("c/__init__.py", "c/__init__.py"),
    ("c/_build.py", "c/_build.py"),
    ("c/__main__.py", "c/__main__.py"),
)
C_FILES = ("c/{model}.h", "c/{model}.c")


@dataclass(frozen=True)
class CInput:
    name: str
    shape: tuple[int, ...]
    ndim: int
    size: int
    unit: str
    doc: str
    status: int
    unpack: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class CParam:
    """A parameter as the header names it: ``#define <macro> <index>``."""

    macro: str
    index: int
    name: str
    unit: str
    doc: str


@dataclass(frozen=True)
class CGuard:
    code: str
    threshold: str
    status: int
    message: str


@dataclass(frozen=True)
class CFunction:
    name: str
    symbol: str
    prototype: str
    batch_prototype: str
    soa_prototype: str
    soa_call: str
    summary: str
    equations: str
    doc: str
    op_count: int
    op_kinds: str
    inputs: tuple[CInput, ...]
    outputs: tuple[COutput, ...]
    output_docs: tuple[tuple[str, int, str, str], ...]
    guard_temps: tuple[tuple[str, str], ...]
    guards: tuple[CGuard, ...]
    trig: CTrig | None
    temps: tuple[tuple[str, str], ...]
    lanes: CLanes | None
    split: CSplit | None
    parts: CParts | None
    wrapper: CWrapper


@dataclass(frozen=True)
class CModule:
    stamp: str
    q_names: tuple[str, ...]
    v_names: tuple[str, ...]
    frame_names: tuple[str, ...]
    model: str
    guard: str
    title: str
    frames: str
    params: tuple[ParamRow, ...]
    n_params: int
    prefix: str
    param_macros: tuple[CParam, ...]
    default_params: tuple[str, ...]
    functions_literal: str
    functions: tuple[CFunction, ...]
    uses_sincos: bool
    uses_simd: bool
    uses_lanes: bool
    uses_parts: bool
    total_ops: int
    guard_base: int
    cdef: str


def prototype(symbol: str, fn: Lowered, batch: str, restrict: bool) -> str:
    """``int <symbol>(...)``; ``batch`` "" (one state), "_batch" (AoS) or "_batch_soa"."""
    q = " *restrict " if restrict else " *"
    args = ["size_t n"] if batch else []
    for a in fn.inputs:
        args.append(f"const double{q}{a.name}")
        if batch:
            args.append(f"size_t {a.name}_{'ld' if batch == '_batch_soa' else 'stride'}")
    args += [f"double{q}{o.name}" for o in fn.outputs]
    return f"int {symbol}{batch}({', '.join(args)})"


def function_spec(model: str, fn: Lowered) -> CFunction:
    """The C of one lowered function: prototypes, checks, body, and its lane forms."""
    pr = CPrinter()
    symbol = f"{model}_{fn.name}"
    trig, code, temps, outputs, table = body(fn, pr)
    inputs = tuple(
        CInput(
            a.name,
            a.shape,
            len(a.shape),
            a.size,
            a.unit,
            a.doc,
            k + 1,
            tuple((n, f"{a.name}[{i}]") for n, i in a.unpack),
        )
        for k, a in enumerate(fn.inputs)
    )
    guards = tuple(
        CGuard(code(g.expr), repr(g.threshold), GUARD_BASE + j, g.message)
        for j, g in enumerate(fn.guards)
    )
    messages = {a.status: f"{a.name}: contains NaN or inf" for a in inputs}
    messages.update({g.status: g.message for g in guards})
    batches = ("", "_batch", "_batch_soa")
    return CFunction(
        name=fn.name,
        symbol=symbol,
        prototype=prototype(symbol, fn, "", restrict=True),
        batch_prototype=prototype(symbol, fn, "_batch", restrict=True),
        soa_prototype=prototype(symbol, fn, "_batch_soa", restrict=True),
        soa_call=", ".join([*(f"{a.name}_s" for a in inputs), *(f"{o.name}_s" for o in outputs)]),
        summary=fn.summary,
        equations=fn.equations,
        doc=docstring(fn, (out_doc(fn), threads_doc(grain(fn)))),
        op_count=fn.op_count,
        op_kinds=", ".join(f"{n} {kind}" for kind, n in fn.op_kinds),
        inputs=inputs,
        outputs=outputs,
        output_docs=tuple((o.name, o.size, o.unit, o.doc) for o in fn.outputs),
        guard_temps=tuple((str(s), code(e)) for s, e in fn.guard_temps),
        guards=guards,
        trig=trig,
        temps=temps,
        lanes=lanes_spec(fn, temps, outputs),
        split=split_spec(fn, pr),
        parts=parts_spec(fn, symbol, trig, table, temps, outputs),
        wrapper=wrapper_spec(
            fn, tuple(prototype(symbol, fn, b, restrict=False) for b in batches), messages
        ),
    )


def param_macros(model: ModelSpec) -> tuple[CParam, ...]:
    """``<MODEL>_P_<NAME>`` (upper case) for each parameter, its index in ``p``.

    Raises ``ValueError`` when two names differ only in case (their macros would collide).
    """
    prefix = model.name.upper()
    macros = tuple(
        CParam(f"{prefix}_P_{p.name.upper()}", k, p.name, p.unit, p.doc)
        for k, p in enumerate(model.params)
    )
    seen: dict[str, str] = {}
    for m in macros:
        if m.macro in seen:
            raise ValueError(
                f"model {model.name}: parameters {seen[m.macro]} and {m.name} both give {m.macro}"
            )
        seen[m.macro] = m.name
    return macros


def default_initialiser(model: ModelSpec, width: int = 92) -> tuple[str, ...]:
    """The lines of ``{d0, d1, ...}``, the defaults as C doubles, each line at most ``width``
    characters (the header adds the macro's line continuations).

    ``repr`` gives the shortest decimal that reads back as the same double, so C's
    conversion gives the very values of ``default_params()``.
    """
    values = [repr(float(p.default)) for p in model.params]
    lines, line = [], "{"
    for k, v in enumerate(values):
        item = v + ("," if k < len(values) - 1 else "}")
        if len(line) + 1 + len(item) > width and line != "{":
            lines.append(line)
            line = " " + item
        else:
            line = line + ("" if line == "{" else " ") + item
    return (*lines, line) if values else ("{0}",)


def module_spec(model: ModelSpec, lowered: tuple[Lowered, ...]) -> CModule:
    """The one spec of ``model.h``, ``model.c`` and ``wrapper.py``."""
    fns = tuple(function_spec(model.name, fn) for fn in lowered)
    return CModule(
        stamp=STAMP,
        q_names=model.q_names,
        v_names=model.v_names,
        frame_names=model.frame_names,
        model=model.name,
        guard=f"LEGDYN_{model.name.upper()}_H",
        title=model.title,
        frames=model.frames,
        params=param_rows(model),
        n_params=len(model.params),
        prefix=model.name.upper(),
        param_macros=param_macros(model),
        default_params=default_initialiser(model),
        functions_literal=functions_literal(lowered),
        functions=fns,
        uses_sincos=any(f.trig is not None for f in fns),
        uses_simd=any(
            f.trig is not None or f.lanes is not None or f.split is not None for f in fns
        ),
        uses_lanes=any(f.lanes is not None for f in fns),
        uses_parts=any(f.parts is not None for f in fns),
        total_ops=sum(fn.op_count for fn in lowered),
        guard_base=GUARD_BASE,
        cdef="\n".join(f.wrapper.cdef for f in fns),
    )
