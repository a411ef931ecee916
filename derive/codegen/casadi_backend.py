"""CasADi backend: ``generated/casadi/<model>.py`` builds SX ``casadi.Function`` objects;
``_function.py`` checks their numeric calls and compiles them (``_build.py``: CasADi's C code
generation, built and loaded as ``casadi.external``)."""

from __future__ import annotations

from dataclasses import dataclass

from derive.codegen.common import STAMP, ParamRow, functions_literal, param_rows
from derive.codegen.cse import Lowered
from derive.codegen.printers import CasadiPrinter
from derive.codegen.spec import ModelSpec

TEMPLATES = (("casadi/model.py.jinja", "casadi/{model}.py"),)
PACKAGE_TEMPLATES: tuple[tuple[str, str], ...] = ()
PACKAGE_FILES = (  # derive/codegen/runtime/<source>, copied with the stamp
    ("casadi/__init__.py", "casadi/__init__.py"),
    ("casadi/_function.py", "casadi/_function.py"),
    ("casadi/_build.py", "casadi/_build.py"),
)


@dataclass(frozen=True)
class CaInput:
    name: str
    shape: tuple[int, ...]
    sym_args: str
    unpack: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class CaOutput:
    name: str
    rows: tuple[tuple[str, ...], ...]
    matrix: bool


@dataclass(frozen=True)
class CaFunction:
    name: str
    summary: str
    equations: str
    op_count: int
    inputs: tuple[CaInput, ...]
    guard_temps: tuple[tuple[str, str], ...]
    guards: tuple[tuple[str, str, str], ...]
    temps: tuple[tuple[str, str], ...]
    outputs: tuple[CaOutput, ...]
    input_list: str
    input_names: str
    output_list: str
    output_names: str


@dataclass(frozen=True)
class CaModule:
    stamp: str
    q_names: tuple[str, ...]
    v_names: tuple[str, ...]
    frame_names: tuple[str, ...]
    model: str
    title: str
    reference: str
    frames: str
    params: tuple[ParamRow, ...]
    functions_literal: str
    functions: tuple[CaFunction, ...]
    total_ops: int


def _element(name: str, shape: tuple[int, ...], k: int) -> str:
    if len(shape) == 1:
        return f"{name}[{k}]"
    return f"{name}[{k // shape[1]}, {k % shape[1]}]"


def function_spec(fn: Lowered) -> CaFunction:
    pr = CasadiPrinter()
    inputs = tuple(
        CaInput(
            a.name,
            a.shape,
            ", ".join(str(n) for n in a.shape),
            tuple((n, _element(a.name, a.shape, k)) for n, k in a.unpack),
        )
        for a in fn.inputs
    )
    outputs = []
    for o in fn.outputs:
        codes = [pr.doprint(e) for e in o.exprs]
        cols = o.shape[1] if len(o.shape) == 2 else 1
        rows = tuple(tuple(codes[r * cols : (r + 1) * cols]) for r in range(o.size // cols))
        outputs.append(CaOutput(o.name, rows, len(o.shape) == 2))
    return CaFunction(
        name=fn.name,
        summary=fn.summary,
        equations=fn.equations,
        op_count=fn.op_count,
        inputs=inputs,
        guard_temps=tuple((str(s), pr.doprint(e)) for s, e in fn.guard_temps),
        guards=tuple((pr.doprint(g.expr), repr(g.threshold), g.message) for g in fn.guards),
        temps=tuple((str(s), pr.doprint(e)) for s, e in fn.temps),
        outputs=tuple(outputs),
        input_list=", ".join(a.name for a in fn.inputs),
        input_names=repr([a.name for a in fn.inputs]),
        output_list=", ".join(o.name for o in fn.outputs),
        output_names=repr([o.name for o in fn.outputs]),
    )


def module_spec(model: ModelSpec, lowered: tuple[Lowered, ...]) -> CaModule:
    return CaModule(
        stamp=STAMP,
        q_names=model.q_names,
        v_names=model.v_names,
        frame_names=model.frame_names,
        model=model.name,
        title=model.title,
        reference=model.reference,
        frames=model.frames,
        params=param_rows(model),
        functions_literal=functions_literal(lowered),
        functions=tuple(function_spec(fn) for fn in lowered),
        total_ops=sum(fn.op_count for fn in lowered),
    )
