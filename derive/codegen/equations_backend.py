"""Equations document: ``generated/equations/<model>.md``, derived beside printed."""

from __future__ import annotations

import importlib.util
import json
from dataclasses import dataclass

import sympy as sp

from derive.codegen.common import STAMP, ParamRow, param_rows
from derive.codegen.cse import Lowered
from derive.codegen.spec import Equation, ModelSpec

TEMPLATES = (
    ("equations/model.md.jinja", "equations/{model}.md"),
    ("equations/model.json.jinja", "equations/{model}.json"),
)
PACKAGE_TEMPLATES: tuple[tuple[str, str], ...] = ()
PACKAGE_FILES: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True)
class FunctionRow:
    name: str
    equations: str
    summary: str
    op_count: int
    inputs: str
    outputs: str


@dataclass(frozen=True)
class EquationsDoc:
    stamp: str
    model: str
    title: str
    reference: str
    module_path: str
    frames: str
    params: tuple[ParamRow, ...]
    equations: tuple[Equation, ...]
    functions: tuple[FunctionRow, ...]
    notes: tuple[str, ...]
    findings: tuple[str, ...]
    expressions_json: str


def _shape(shape: tuple[int, ...]) -> str:
    return "×".join(map(str, shape))


def _text(e) -> str:
    """sympy's text of an expression in its canonical argument order (no re-sorting)."""
    return sp.sstr(e, order="none")


def expressions_json(model: ModelSpec, lowered: tuple[Lowered, ...]) -> str:
    """Every function as its CSE'd program in sympy text (what ``derive diff`` compares):
    the input symbols, the temporaries in order, and the outputs in terms of both."""
    record = {
        "model": model.name,
        "functions": {
            fn.name: {
                "inputs": {a.name: [s.name for s in a.symbols] for a in spec.inputs},
                "temps": [[str(t), _text(e)] for t, e in fn.temps],
                "outputs": {o.name: [_text(e) for e in o.exprs] for o in fn.outputs},
            }
            for fn, spec in zip(lowered, model.functions, strict=True)
        },
    }
    return json.dumps(record, indent=0, sort_keys=True)


def module_path(name: str) -> str:
    """Where model ``name`` is defined, relative to the project: a module or a package."""
    found = importlib.util.find_spec(f"derive.models.{name}")
    package = found is not None and found.submodule_search_locations is not None
    return f"derive/models/{name}/" if package else f"derive/models/{name}.py"


def module_spec(model: ModelSpec, lowered: tuple[Lowered, ...]) -> EquationsDoc:
    rows = tuple(
        FunctionRow(
            fn.name,
            fn.equations,
            fn.summary,
            fn.op_count,
            ", ".join(f"`{a.name}` ({_shape(a.shape)})" for a in fn.inputs),
            ", ".join(f"`{o.name}` ({_shape(o.shape)})" for o in fn.outputs),
        )
        for fn in lowered
    )
    return EquationsDoc(
        STAMP,
        model.name,
        model.title,
        model.reference,
        module_path(model.name),
        model.frames,
        param_rows(model),
        model.equations,
        rows,
        model.notes,
        model.findings,
        expressions_json(model, lowered),
    )
