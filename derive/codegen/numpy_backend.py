"""NumPy backend: one vectorised module per model (``generated/numpy/<model>.py``)."""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from derive.codegen.common import (
    STAMP,
    ParamRow,
    docstring,
    flat_indices,
    functions_literal,
    out_doc,
    param_rows,
    tuple_expr,
)
from derive.codegen.cse import Lowered
from derive.codegen.printers import NumpyPrinter
from derive.codegen.spec import ModelSpec

TEMPLATES = (("numpy/model.py.jinja", "numpy/{model}.py"),)
PACKAGE_TEMPLATES: tuple[tuple[str, str], ...] = ()
PACKAGE_FILES = (  # derive/codegen/runtime/<source>, copied with the stamp (shared runtime)
    ("numpy/__init__.py", "numpy/__init__.py"),
    ("_runtime.py", "_runtime.py"),
    ("__init__.py", "__init__.py"),
)


@dataclass(frozen=True)
class PyInput:
    name: str
    shape: tuple[int, ...]
    ndim: int
    unpack: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class PyOutput:
    name: str
    shape: tuple[int, ...]
    assigns: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class PyGuard:
    code: str
    threshold: str
    message: str


@dataclass(frozen=True)
class PyFunction:
    name: str
    signature: str
    kernel_signature: str
    chunk: int
    returns: str
    out_names: str
    input_tuple: str
    unpack: str
    quiet_fp: bool
    doc: str
    op_count: int
    inputs: tuple[PyInput, ...]
    guard_temps: tuple[tuple[str, str], ...]
    guards: tuple[PyGuard, ...]
    temps: tuple[tuple[str, str], ...]
    outputs: tuple[PyOutput, ...]


@dataclass(frozen=True)
class PyModule:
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
    functions: tuple[PyFunction, ...]
    total_ops: int


def _index(shape: tuple[int, ...], k: int) -> str:
    idx = flat_indices(shape)[k]
    return ", ".join(str(i) for i in idx)


def has_piecewise(fn: Lowered) -> bool:
    """Whether a select evaluates both branches (NumPy then may divide by zero in one)."""
    exprs = [e for _, e in fn.temps] + [e for o in fn.outputs for e in o.exprs]
    return any(sp.sympify(e).has(sp.Piecewise) for e in exprs)


TEMPS_BUDGET = 32 * 2**20  # bytes of float64 temporaries alive at once, per call


def chunk_states(fn: Lowered) -> int:
    """States per chunk of a batch: every temporary of one chunk fits in TEMPS_BUDGET.

    A CSE'd function keeps all its temporaries alive until it returns: computed over a whole
    batch, 3,000 temporaries × 10⁵ states would be 2.4 GB. Chunks of a power of two between
    256 and 65,536 states bound that to 32 MB (the outputs are written in place).
    """
    states = TEMPS_BUDGET // (8 * max(1, len(fn.temps) + len(fn.guard_temps)))
    return max(256, min(65536, 1 << (states.bit_length() - 1)))


def out_names(fn: Lowered) -> str:
    """The literal ``((name, shape), ...)`` of the outputs, as ``_runtime.outputs`` takes it."""
    return repr(tuple((o.name, o.shape) for o in fn.outputs))


def function_spec(fn: Lowered) -> PyFunction:
    pr = NumpyPrinter()
    inputs = tuple(
        PyInput(
            a.name,
            a.shape,
            len(a.shape),
            tuple((n, f"{a.name}[..., {_index(a.shape, k)}]") for n, k in a.unpack),
        )
        for a in fn.inputs
    )
    outputs = tuple(
        PyOutput(
            o.name,
            o.shape,
            tuple((_index(o.shape, k), pr.doprint(e)) for k, e in enumerate(o.exprs)),
        )
        for o in fn.outputs
    )
    return PyFunction(
        name=fn.name,
        signature=", ".join(a.name for a in fn.inputs) + ", *, out=None",
        kernel_signature=", ".join([a.name for a in fn.inputs] + [o.name for o in fn.outputs]),
        chunk=chunk_states(fn),
        returns=", ".join(o.name for o in fn.outputs),
        out_names=out_names(fn),
        input_tuple=tuple_expr([a.name for a in fn.inputs]),
        unpack=tuple_expr([o.name for o in fn.outputs]),
        quiet_fp=has_piecewise(fn),
        doc=docstring(fn, (out_doc(fn),)),
        op_count=fn.op_count,
        inputs=inputs,
        guard_temps=tuple((str(s), pr.doprint(e)) for s, e in fn.guard_temps),
        guards=tuple(PyGuard(pr.doprint(g.expr), repr(g.threshold), g.message) for g in fn.guards),
        temps=tuple((str(s), pr.doprint(e)) for s, e in fn.temps),
        outputs=outputs,
    )


def module_spec(model: ModelSpec, lowered: tuple[Lowered, ...]) -> PyModule:
    return PyModule(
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
