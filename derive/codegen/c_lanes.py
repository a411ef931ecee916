"""The C backend's optimised flavour: the trig table, lane programs and lane splits.

Under ``LEGDYN_OPTIMIZED`` (see ``templates/c/model.c.jinja``) the C sources compute the sines
and cosines of input angles together (:func:`trig_table`, the kernel in
``templates/c/_sincos.c.jinja``), run the ``_batch`` functions of plain arithmetic on
``LEGDYN_LANES`` states at once (:func:`lanes_spec`) and evaluate a function with a
:class:`~derive.codegen.spec.LaneSplit` as lanes of one sub-program (:func:`split_spec`).
:func:`body` prints a lowered program as C, reading the trig table's locals; the portable
flavour (``derive/codegen/c_backend.py``) prints the same code.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import sympy as sp

from derive.codegen.cse import Lowered
from derive.codegen.printers import CPrinter


@dataclass(frozen=True)
class COutput:
    """An output's entries as C: ``(flat index, code)`` pairs."""

    name: str
    shape: tuple[int, ...]
    size: int
    assigns: tuple[tuple[int, str], ...]


@dataclass(frozen=True)
class CTrig:
    """The sines and cosines of input angles, computed together by ``legdyn_sincos``.

    ``angles`` are the angle locals in table order; ``reads`` the ``(local, table, index)``
    entries the function reads, e.g. ``("sin_fl_knee", "sn_", 3)``.
    """

    angles: tuple[str, ...]
    size: int
    init: str
    reads: tuple[tuple[str, str, int], ...]


@dataclass(frozen=True)
class CGather:
    """One input's entries in the lane kernel's ``x``: ``(slot, flat index)`` pairs."""

    name: str
    entries: tuple[tuple[int, int], ...]


@dataclass(frozen=True)
class CLanes:
    """A function's program on ``LEGDYN_LANES`` states at once (the optimised ``_batch``).

    ``x`` holds the read input entries (``gather``), ``y`` every output entry in order
    (``scatter``: ``(output, offset in y, size)``); ``temps`` and ``assigns`` are the
    one-state code, with numbers broadcast to vectors.
    """

    n_x: int
    n_y: int
    gather: tuple[CGather, ...]
    unpack: tuple[tuple[str, int], ...]
    temps: tuple[tuple[str, str], ...]
    assigns: tuple[tuple[int, str], ...]
    scatter: tuple[tuple[str, int, int], ...]


@dataclass(frozen=True)
class CSplit:
    """The optimised one-state body of a function with a lane split (see ``LaneSplit``):
    ``kernel`` is the sub-program on vectors, lane ``l`` of slot ``s`` gathers the ``l``-th
    code of ``gather``; ``zeros`` are runs ``(output, start, length)`` of structural zeros
    (other legs' blocks), ``assigns`` the other output entries, from the lanes ``y_``."""

    lanes: int
    op_count: int
    trig: CTrig | None
    kernel: CLanes
    gather: tuple[tuple[int, str], ...]
    zeros: tuple[tuple[str, int, int], ...]
    assigns: tuple[tuple[str, int, str], ...]


# Larger programs keep the scalar batch loop: a lane copy of the quadruped's Coriolis matrix
# (7,637 ops) alone would add more compile time than every other function's together.
LANES_MAX_OPS = 2500
_CALL = re.compile(r"[A-Za-z_]\w*\s*\(")


def _vector(code: str) -> str:
    """Code of one value as a vector: a bare number is broadcast, anything else already is."""
    return f"LEGDYN_BROADCAST({code})" if re.fullmatch(r"[-+0-9.eE() ]+", code) else code


def lanes_spec(
    fn: Lowered, temps, outputs: tuple[COutput, ...], max_ops: int | None = LANES_MAX_OPS
) -> CLanes | None:
    """The lane program of ``fn`` if its body is plain arithmetic (after the trig table).

    Functions with guards, calls (sqrt, pow, fabs, ...), selections or more than ``max_ops``
    operations (None: any number) keep the scalar loop.
    """
    codes = [c for _, c in temps] + [c for o in outputs for _, c in o.assigns]
    if max_ops is not None and fn.op_count > max_ops:
        return None
    if fn.guards or fn.guard_temps or any(_CALL.search(c) or "?" in c for c in codes):
        return None
    gather, unpack, slot = [], [], 0
    for a in fn.inputs:
        entries = []
        for local, idx in a.unpack:
            entries.append((slot, idx))
            unpack.append((local, slot))
            slot += 1
        gather.append(CGather(a.name, tuple(entries)))
    if slot == 0:  # constant outputs: nothing to vectorise
        return None
    assigns, scatter, offset = [], [], 0
    for o in outputs:
        assigns += [(offset + k, _vector(c)) for k, c in o.assigns]
        scatter.append((o.name, offset, o.size))
        offset += o.size
    return CLanes(
        n_x=slot,
        n_y=offset,
        gather=tuple(gather),
        unpack=tuple(unpack),
        temps=tuple((n, _vector(c)) for n, c in temps),
        assigns=tuple(assigns),
        scatter=tuple(scatter),
    )


def _program(fn: Lowered) -> list[sp.Expr]:
    """Every expression of a lowered function, in program order."""
    return [
        *(e for _, e in fn.guard_temps),
        *(g.expr for g in fn.guards),
        *(e for _, e in fn.temps),
        *(sp.sympify(e) for o in fn.outputs for e in o.exprs),
    ]


def trig_table(fn: Lowered) -> tuple[CTrig | None, dict[sp.Expr, sp.Symbol]]:
    """The sin/cos of input angles that ``fn`` reads, and their replacement by table locals.

    Every ``sin(a)`` and ``cos(a)`` whose argument is an input entry ``a`` (the joint angles,
    the Euler angles) is computed once, all together, by ``legdyn_sincos`` (libm in the
    portable build, a vectorised kernel under ``LEGDYN_OPTIMIZED``; see the C template).
    Angles appear in input order, so the table is the same for any PYTHONHASHSEED.
    """
    names = [n for a in fn.inputs for n, _ in a.unpack]
    found: set[sp.Expr] = set()
    for e in _program(fn):
        found |= {
            t
            for t in e.atoms(sp.sin, sp.cos)
            if isinstance(t.args[0], sp.Symbol) and t.args[0].name in names
        }
    symbols = {t.args[0].name: t.args[0] for t in found}
    angles = tuple(n for n in names if n in symbols)
    if not angles:
        return None, {}
    taken = names + [str(s) for s, _ in fn.temps + fn.guard_temps]
    mapping: dict[sp.Expr, sp.Symbol] = {}
    reads = []
    for k, n in enumerate(angles):
        for f, table in ((sp.sin, "sn_"), (sp.cos, "cs_")):
            if f(symbols[n]) in found:
                local = f"{f.__name__}_{n}"
                if local in taken:
                    raise ValueError(f"{fn.name}: the trig local {local} is already a name")
                mapping[f(symbols[n])] = sp.Symbol(local)
                reads.append((local, table, k))
    return CTrig(angles, len(angles), ", ".join(angles), tuple(reads)), mapping


def body(fn: Lowered, pr: CPrinter):
    """``(trig, code, temps, outputs, table)`` of a lowered program: its trig table, the
    printer of its expressions (reading the table's locals), its temporaries and outputs as C
    and the replacement of ``sin``/``cos`` of input angles by the table's locals."""
    trig, table = trig_table(fn)

    def code(e) -> str:
        return pr.doprint(sp.sympify(e).xreplace(table) if table else e)

    temps = tuple((str(s), code(e)) for s, e in fn.temps)
    outputs = tuple(
        COutput(o.name, o.shape, o.size, tuple((k, code(e)) for k, e in enumerate(o.exprs)))
        for o in fn.outputs
    )
    return trig, code, temps, outputs, table


def split_spec(fn: Lowered, pr: CPrinter) -> CSplit | None:
    """The lanes body of ``fn``'s lane split, if it has one."""
    if fn.split is None:
        return None
    sub = fn.split.program
    trig, _, temps, outputs, _ = body(sub, pr)
    kernel = lanes_spec(sub, temps, outputs, max_ops=None)
    if kernel is None:
        raise ValueError(f"{fn.name}: its lane split's program is not plain arithmetic")
    offset, start = 0, {}
    for a in sub.inputs:
        start[a.name] = offset
        offset += a.size
    gather = tuple(
        (slot, ", ".join(pr.doprint(args[start[g.name] + idx]) for args in fn.split.lane_args))
        for g in kernel.gather
        for slot, idx in g.entries
    )
    ys = {
        y: sp.Symbol(f"y_[{k}][{lane}]")
        for k, row in enumerate(fn.split.lane_output)
        for lane, y in enumerate(row)
    }
    assigns, zeros, pos = [], [], 0
    for o in fn.outputs:
        codes = [pr.doprint(fn.split.assemble[pos + k].xreplace(ys)) for k in range(o.size)]
        runs = _zero_runs(codes)
        zeros += [(o.name, k, n) for k, n in runs]
        covered = {k + i for k, n in runs for i in range(n)}
        assigns += [(o.name, k, c) for k, c in enumerate(codes) if k not in covered]
        pos += o.size
    return CSplit(
        lanes=len(fn.split.lane_args),
        op_count=sub.op_count,
        trig=trig,
        kernel=kernel,
        gather=gather,
        zeros=tuple(zeros),
        assigns=tuple(assigns),
    )


ZERO_RUN = 4  # this many structural zeros in a row are written by one memset


def _zero_runs(codes: list[str]) -> list[tuple[int, int]]:
    """``(start, length)`` of the runs of at least ``ZERO_RUN`` entries whose code is 0."""
    runs, k = [], 0
    while k < len(codes):
        if codes[k] in ("0", "0.0"):
            j = k
            while j < len(codes) and codes[j] in ("0", "0.0"):
                j += 1
            if j - k >= ZERO_RUN:
                runs.append((k, j - k))
            k = j
        else:
            k += 1
    return runs
