"""Large C functions as a chain of parts, so that the compiler's time stays linear.

A straight-line program of tens of thousands of operations (the dynamics derivatives) is one
basic block. GCC's register allocation over one block grows faster than linearly with its
length: the seed quadruped's ``inverse_dynamics_derivatives`` (5,055 temporaries, 23,181
operations) took 31 s at -O1 and 41 s at -O3, 98 % of it in register allocation
(``-ftime-report``; gcc 12, on the shared 2-core machine, loaded). Cut into parts of
:data:`PART_TEMPS` temporaries, each a function of its own, the work per part is bounded and
the total grows with the length: the seed quadruped's whole ``quadruped.c`` compiles at -O3
-march=native in 32.6 s of CPU with its two derivative functions parted (13.0 s without them;
the two alone took 31.7 s in parts of 1,000 temporaries, 21.3 s in parts of 400, 18.7 s in
parts of 250), where unparted the derivatives took minutes.

A function with more than :data:`PARTS_FROM` temporaries becomes, in the portable C:

- the parent: input checks, the sine/cosine table, the guard temporaries and guards (as
  before; the body never reads the guards' temporaries), then ``double w_[n]`` and one call
  per part;
- part ``k``: ``static LEGDYN_NOINLINE void <symbol>_part<k>(...)`` taking only the input
  arrays, trig tables and outputs it reads or writes, and ``w_``; it unpacks the input entries
  it uses, reads the values of earlier parts it uses from ``w_`` (``imports``), computes its
  temporaries, writes those used later to ``w_`` (``exports``, right after each is computed),
  stores each output entry that is exactly one of its temporaries, and at its end the output
  entries whose last-computed operand is one of its temporaries;
- the parent's tail: the output entries that read no temporary (numbers, inputs).

A slot of ``w_`` is reused once its value's last reader has run (values are read at the top
of a part, written after), so ``w_`` holds at most the values live between two parts. The
arithmetic is the same code, statement for statement; only where values live changes. The
optimised flavour's lane kernels are not parted (no function large enough to part has lanes).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from derive.codegen.c_lanes import COutput, CTrig
from derive.codegen.cse import Lowered

PARTS_FROM = 4000
"""A function with more temporaries than this is cut into parts."""
PART_TEMPS = 250
"""Temporaries per part (the last part takes the remainder)."""


@dataclass(frozen=True)
class CPart:
    """One part: its C parameters, what it reads, computes and writes.

    ``temps`` are ``(name, code, slot, stores)``: ``slot`` of ``w_`` the value is exported to
    (``-1``: none), ``stores`` the ``(output, flat index)`` entries equal to it; ``late`` the
    ``(output, flat index, code)`` entries written after the temporaries.
    """

    symbol: str
    params: str
    args: str
    unpack: tuple[tuple[str, str], ...]
    reads: tuple[tuple[str, str, int], ...]
    imports: tuple[tuple[str, int], ...]
    temps: tuple[tuple[str, str, int, tuple[tuple[str, int], ...]], ...]
    late: tuple[tuple[str, int, str], ...]


@dataclass(frozen=True)
class CParts:
    """The parted body of a function (see the module docstring)."""

    n_slots: int
    parent_unpack: tuple[tuple[str, str], ...]
    parent_reads: tuple[tuple[str, str, int], ...]
    parts: tuple[CPart, ...]
    tail_imports: tuple[tuple[str, int], ...]
    tail: tuple[tuple[str, int, str], ...]


def _names(e, table: dict) -> set[str]:
    """The C locals an expression reads (after the trig table's replacement)."""
    e = sp.sympify(e)
    if table:
        e = e.xreplace(table)
    return {s.name for s in e.free_symbols}


def parts_spec(
    fn: Lowered,
    symbol: str,
    trig: CTrig | None,
    table: dict,
    temps: tuple[tuple[str, str], ...],
    outputs: tuple[COutput, ...],
) -> CParts | None:
    """The parts of ``fn`` (``None`` when it has at most :data:`PARTS_FROM` temporaries).

    ``temps`` and ``outputs`` are the C codes of ``fn.temps`` and ``fn.outputs`` (the same
    order), ``trig`` and ``table`` its sine/cosine table (:func:`c_lanes.trig_table`).
    """
    if len(fn.temps) <= PARTS_FROM:
        return None
    unpack = {n: (a.name, f"{a.name}[{i}]") for a in fn.inputs for n, i in a.unpack}
    reads = {local: (table_name, k) for local, table_name, k in (trig.reads if trig else ())}
    temp_names = [str(s) for s, _ in fn.temps]
    chunks = [range(k, min(k + PART_TEMPS, len(temps))) for k in range(0, len(temps), PART_TEMPS)]
    if len(chunks) > 1 and len(chunks[-1]) < PART_TEMPS // 2:  # no tiny last part
        last = chunks.pop()
        chunks[-1] = range(chunks[-1].start, last.stop)
    tail_part = len(chunks)
    part_of: dict[str, int] = {}  # the body never reads the guards' temporaries (cse.lower)
    for j, ch in enumerate(chunks):
        for i in ch:
            part_of[temp_names[i]] = j
    known = set(unpack) | set(reads) | set(part_of)

    def needs(e) -> set[str]:
        found = _names(e, table)
        unknown = found - known
        if unknown:
            raise ValueError(f"{fn.name}: the C of its parts reads unknown names {sorted(unknown)}")
        return found

    # an output entry that is one temporary is stored where it is computed; one that reads
    # temporaries, at the end of the last part it reads from; one that reads none (numbers,
    # inputs, guard temporaries), by the parent
    inline: dict[str, list[tuple[str, int]]] = {}
    late: dict[int, list[tuple[str, int, str]]] = {}
    late_read: dict[int, set[str]] = {}
    tail_entries: list[tuple[str, int, str, set[str]]] = []
    for o, co in zip(fn.outputs, outputs, strict=True):
        for (k, code), e in zip(co.assigns, o.exprs, strict=True):
            if isinstance(e, sp.Symbol) and e.name in part_of:
                inline.setdefault(e.name, []).append((o.name, k))
                continue
            names = needs(e)
            j = max((part_of[n] for n in names if n in part_of), default=-1)
            if j < 0:
                tail_entries.append((o.name, k, code, names))
            else:
                late.setdefault(j, []).append((o.name, k, code))
                late_read.setdefault(j, set()).update(names)
    used = [needs(e) for _, e in fn.temps]
    last_use: dict[str, int] = {}
    for j, ch in enumerate(chunks):
        for i in ch:
            for n in used[i]:
                if part_of.get(n, j) != j:
                    last_use[n] = max(last_use.get(n, -1), j)
    for j, names in late_read.items():
        for n in names:
            if part_of.get(n, j) != j:
                last_use[n] = max(last_use.get(n, -1), j)
    for *_, names in tail_entries:
        for n in names:
            if n in part_of:
                last_use[n] = tail_part

    # slots: a value's slot is free for values defined after its last reader (strictly)
    slot: dict[str, int] = {}
    free: list[int] = []
    n_slots = 0
    releases: dict[int, list[str]] = {}
    for n in temp_names:
        if n not in last_use:
            continue
        j = part_of[n]
        for done in sorted(p for p in releases if p < j):
            free += [slot[m] for m in releases.pop(done)]
            free.sort()
        if free:
            slot[n] = free.pop(0)
        else:
            slot[n], n_slots = n_slots, n_slots + 1
        releases.setdefault(last_use[n], []).append(n)

    parts = []
    for j, ch in enumerate(chunks):
        mine = {temp_names[i] for i in ch}
        read = set().union(late_read.get(j, set()), *(used[i] for i in ch))
        imports = tuple((n, slot[n]) for n in temp_names if n in read and n not in mine)
        p_unpack = tuple((n, unpack[n][1]) for n in unpack if n in read)
        p_reads = tuple((n, *reads[n]) for n in reads if n in read)
        stores = {n: tuple(inline.get(n, ())) for n in mine}
        written = {o for n in mine for o, _ in stores[n]} | {o for o, _, _ in late.get(j, ())}
        arrays = [a.name for a in fn.inputs if any(unpack[n][0] == a.name for n, _ in p_unpack)]
        tables = [t for t in ("sn_", "cs_") if any(r[1] == t for r in p_reads)]
        exports = any(n in slot for n in mine)
        params = [f"const double* restrict {a}" for a in arrays + tables]
        args = arrays + tables
        if imports or exports:
            params.append("double* restrict w_" if exports else "const double* restrict w_")
            args.append("w_")
        outs = [o.name for o in fn.outputs if o.name in written]
        params += [f"double* restrict {o}" for o in outs]
        args += outs
        parts.append(
            CPart(
                symbol=f"{symbol}_part{j}",
                params=", ".join(params) if params else "void",
                args=", ".join(args),
                unpack=p_unpack,
                reads=p_reads,
                imports=imports,
                temps=tuple(
                    (temp_names[i], temps[i][1], slot.get(temp_names[i], -1), stores[temp_names[i]])
                    for i in ch
                ),
                late=tuple(late.get(j, ())),
            )
        )
    tail_read = set().union(*(names for *_, names in tail_entries))
    parent_read = set().union(set(), *(_names(e, table) for _, e in fn.guard_temps))
    parent_read |= set().union(set(), *(_names(g.expr, table) for g in fn.guards))
    parent_read |= tail_read - set(part_of)
    return CParts(
        n_slots=n_slots,
        parent_unpack=tuple(
            (n, unpack[n][1])
            for n in unpack
            if n in parent_read or (trig is not None and n in trig.angles)
        ),
        parent_reads=tuple((n, *reads[n]) for n in reads if n in parent_read),
        parts=tuple(parts),
        tail_imports=tuple((n, slot[n]) for n in temp_names if n in tail_read and n in part_of),
        tail=tuple((o, k, code) for o, k, code, _ in tail_entries),
    )
