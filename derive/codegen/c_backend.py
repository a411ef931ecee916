"""C99 backend: ``generated/c/<model>.{c,h}`` and the cffi wrapper ``generated/c/<model>.py``.

Status codes of every C function: 0 success; ``k`` (1-based) input ``k`` holds NaN or inf;
``GUARD_BASE + j`` the configuration is singular by guard ``j`` (see the header comments).
"""

from __future__ import annotations

from dataclasses import dataclass

from derive.codegen.common import STAMP, ParamRow, docstring, functions_literal, param_rows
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
    ("c/__init__.py.jinja", "c/__init__.py"),
    ("c/_build.py.jinja", "c/_build.py"),
    ("c/__main__.py.jinja", "c/__main__.py"),
)
C_FILES = ("c/{model}.h", "c/{model}.c")


@dataclass(frozen=True)
class CInput:
    name: str
    shape: tuple[int, ...]
    ndim: int
    size: int
    status: int
    unpack: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class COutput:
    name: str
    shape: tuple[int, ...]
    size: int
    assigns: tuple[tuple[int, str], ...]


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
    cdef: str
    summary: str
    equations: str
    doc: str
    op_count: int
    inputs: tuple[CInput, ...]
    outputs: tuple[COutput, ...]
    guard_temps: tuple[tuple[str, str], ...]
    guards: tuple[CGuard, ...]
    temps: tuple[tuple[str, str], ...]
    signature: str
    returns: str
    batch_args: str
    single_args: str
    fast_check: str
    status_messages: str


@dataclass(frozen=True)
class CModule:
    stamp: str
    q_names: tuple[str, ...]
    v_names: tuple[str, ...]
    model: str
    guard: str
    title: str
    frames: str
    params: tuple[ParamRow, ...]
    n_params: int
    functions_literal: str
    functions: tuple[CFunction, ...]
    total_ops: int
    guard_base: int
    cdef: str


def _prototype(symbol: str, fn: Lowered, batch: bool, restrict: bool) -> str:
    q = " *restrict " if restrict else " *"
    args = ["size_t n"] if batch else []
    for a in fn.inputs:
        args.append(f"const double{q}{a.name}")
        if batch:
            args.append(f"size_t {a.name}_stride")
    args += [f"double{q}{o.name}" for o in fn.outputs]
    return f"int {symbol}{'_batch' if batch else ''}({', '.join(args)})"


def function_spec(model: str, fn: Lowered) -> CFunction:
    pr = CPrinter()
    symbol = f"{model}_{fn.name}"
    inputs = tuple(
        CInput(
            a.name,
            a.shape,
            len(a.shape),
            a.size,
            k + 1,
            tuple((n, f"{a.name}[{i}]") for n, i in a.unpack),
        )
        for k, a in enumerate(fn.inputs)
    )
    outputs = tuple(
        COutput(o.name, o.shape, o.size, tuple((k, pr.doprint(e)) for k, e in enumerate(o.exprs)))
        for o in fn.outputs
    )
    guards = tuple(
        CGuard(pr.doprint(g.expr), repr(g.threshold), GUARD_BASE + j, g.message)
        for j, g in enumerate(fn.guards)
    )
    messages = {a.status: f"{a.name}: contains NaN or inf" for a in inputs}
    messages.update({g.status: g.message for g in guards})
    batch_args = ", ".join(
        [
            *(f"_buf({a.name}), {a.name}_stride" for a in inputs),
            *(f"_buf({o.name})" for o in outputs),
        ]
    )
    single_args = ", ".join(
        [*(f"_buf({a.name})" for a in inputs), *(f"_buf({o.name})" for o in outputs)]
    )
    return CFunction(
        name=fn.name,
        symbol=symbol,
        prototype=_prototype(symbol, fn, batch=False, restrict=True),
        batch_prototype=_prototype(symbol, fn, batch=True, restrict=True),
        cdef=_prototype(symbol, fn, False, False)
        + ";\n"
        + _prototype(symbol, fn, True, False)
        + ";",
        summary=fn.summary,
        equations=fn.equations,
        doc=docstring(fn),
        op_count=fn.op_count,
        inputs=inputs,
        outputs=outputs,
        guard_temps=tuple((str(s), pr.doprint(e)) for s, e in fn.guard_temps),
        guards=guards,
        temps=tuple((str(s), pr.doprint(e)) for s, e in fn.temps),
        signature=", ".join(a.name for a in fn.inputs),
        returns=", ".join(o.name for o in fn.outputs),
        batch_args=batch_args,
        single_args=single_args,
        fast_check=" and ".join(f"_one({a.name}, {a.shape})" for a in inputs),
        status_messages=repr(dict(sorted(messages.items()))),
    )


def module_spec(model: ModelSpec, lowered: tuple[Lowered, ...]) -> CModule:
    fns = tuple(function_spec(model.name, fn) for fn in lowered)
    return CModule(
        stamp=STAMP,
        q_names=model.q_names,
        v_names=model.v_names,
        model=model.name,
        guard=f"LEGDYN_{model.name.upper()}_H",
        title=model.title,
        frames=model.frames,
        params=param_rows(model),
        n_params=len(model.params),
        functions_literal=functions_literal(lowered),
        functions=fns,
        total_ops=sum(fn.op_count for fn in lowered),
        guard_base=GUARD_BASE,
        cdef="\n".join(f.cdef for f in fns),
    )
