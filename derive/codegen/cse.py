"""Lowering a :class:`FunctionSpec` to a straight-line program: deterministic CSE, op counts.

The result, :class:`Lowered`, is what every backend prints. Temporaries are numbered ``t0,
t1, ...`` in the order SymEngine's ``cse`` produces them, which depends only on the
expressions (not on Python's hashing), so the generated files are byte-identical on every run
(``tests/test_regeneration.py`` derives under two PYTHONHASHSEEDs).
"""

from __future__ import annotations

from dataclasses import dataclass

import symengine as se
import sympy as sp

from derive.codegen.spec import FunctionSpec, check_name, dag_free_symbols


@dataclass(frozen=True)
class LoweredInput:
    """An input with the entries the function reads: ``(local name, flat index)``."""

    name: str
    shape: tuple[int, ...]
    size: int
    unit: str
    doc: str
    unpack: tuple[tuple[str, int], ...]


@dataclass(frozen=True)
class LoweredOutput:
    """An output with its entries written in terms of inputs and temporaries."""

    name: str
    shape: tuple[int, ...]
    size: int
    unit: str
    doc: str
    exprs: tuple[sp.Expr, ...]


@dataclass(frozen=True)
class LoweredGuard:
    """A singularity check on a lowered expression, naming the input it concerns."""

    expr: sp.Expr
    threshold: float
    arg: str
    arg_index: int
    message: str


@dataclass(frozen=True)
class Lowered:
    """A function as a straight-line program (guards first, then the CSE'd body)."""

    name: str
    summary: str
    equations: str
    notes: str
    inputs: tuple[LoweredInput, ...]
    outputs: tuple[LoweredOutput, ...]
    guard_temps: tuple[tuple[sp.Symbol, sp.Expr], ...]
    guards: tuple[LoweredGuard, ...]
    temps: tuple[tuple[sp.Symbol, sp.Expr], ...]
    op_count: int
    split: LoweredSplit | None = None
    op_kinds: tuple[tuple[str, int], ...] = ()
    """``op_count`` by kind (:func:`count_ops_by_kind`): ``(("add", n), ("mul", n), ...)``."""


@dataclass(frozen=True)
class LoweredSplit:
    """A :class:`~derive.codegen.spec.LaneSplit` with its sub-program lowered; ``lane_args``
    and ``assemble`` read the parent's inputs as ``Symbol("<input>[<k>]")``."""

    program: Lowered
    lane_args: tuple[tuple[sp.Expr, ...], ...]
    lane_output: tuple[tuple[sp.Symbol, ...], ...]
    assemble: tuple[sp.Expr, ...]


def count_ops(pairs: list[tuple[sp.Symbol, sp.Expr]], exprs: list[sp.Expr]) -> int:
    """Arithmetic and function operations of a straight-line program (sympy's count_ops)."""
    return int(sum(sp.count_ops(e) for _, e in pairs) + sum(sp.count_ops(e) for e in exprs))


OP_KINDS = ("add", "mul", "div", "neg", "pow", "call", "branch")
"""The kinds of :func:`count_ops_by_kind`, in the order the generated files print them."""
_KIND = {"ADD": "add", "SUB": "add", "MUL": "mul", "DIV": "div", "NEG": "neg", "POW": "pow"}
_BRANCH = {"PIECEWISE", "ITE", "AND", "OR", "NOT", "XOR", "GT", "LT", "GE", "LE", "EQ", "NE"}


def count_ops_by_kind(
    pairs: list[tuple[sp.Symbol, sp.Expr]], exprs: list[sp.Expr]
) -> tuple[tuple[str, int], ...]:
    """:func:`count_ops` of a program by kind (wrenfold prints such counts; STYLE.md §17).

    sympy's ``count_ops(visual=True)`` names each operation (``ADD``, ``SUB``, ``MUL``,
    ``DIV``, ``NEG``, ``POW``, ``SIN``, ``PIECEWISE``, ...); they are grouped into
    :data:`OP_KINDS`: add (ADD, SUB), mul, div, neg, pow, branch (Piecewise, relations and
    logic) and call (every function: sin, cos, Abs, atan2, ...). As in sympy, ``sqrt(x)``
    counts one pow and one div. The counts add up to :func:`count_ops`; every kind is listed,
    zeros included.
    """
    counts = dict.fromkeys(OP_KINDS, 0)
    for e in [e for _, e in pairs] + list(exprs):
        for term in sp.Add.make_args(sp.count_ops(e, visual=True)):
            if term == 0:
                continue
            n, op = term.as_coeff_Mul()
            name = str(op)
            kind = _KIND.get(name) or ("branch" if name in _BRANCH else "call")
            counts[kind] += int(n)
    return tuple(counts.items())


SYMPY_CSE_TREE_LIMIT = 100_000  # tree nodes: below this sympy.cse is tried too (< ~1 s)


def _cse(exprs: list[sp.Expr], prefix: str) -> tuple[list[tuple[sp.Symbol, sp.Expr]], list]:
    """Common subexpressions of ``exprs``: the fewer operations of SymEngine's and sympy's.

    SymEngine's ``cse`` is fast on any size (the quadruped: seconds where ``sympy.cse`` takes
    minutes) and usually finds fewer operations; sympy's is better on some small programs
    with branches (the hexapod ``rhs``: 567 against 795), so it is tried too where the
    expression *tree* is small enough to be cheap. Both orders depend on the expressions
    alone (not on PYTHONHASHSEED); ties go to sympy.
    """
    if not exprs:
        return [], []
    exprs = [sp.sympify(e) for e in exprs]
    best = _inline_conditions(*_symengine_cse(exprs, prefix))
    if _tree_size(exprs) <= SYMPY_CSE_TREE_LIMIT:
        temps, reduced = sp.cse(
            exprs, symbols=sp.numbered_symbols(prefix, real=True), order="canonical"
        )
        mine = _inline_conditions(_prune(list(temps), list(reduced)), list(reduced))
        if count_ops(*mine) <= count_ops(*best):
            best = mine
    return best


def _inline_conditions(
    temps: list[tuple[sp.Symbol, sp.Expr]], reduced: list
) -> tuple[list[tuple[sp.Symbol, sp.Expr]], list]:
    """Read a condition the CSE bound as a temporary (``t = x < c``, shared by several
    ``Piecewise``) as ``Piecewise((a, t), ...)``, the form sympy's ``cse`` gives and every
    printer reads as a test of ``t``; SymEngine's ``cse`` writes ``Eq(t, True)``, which the C
    printer would print as ``t == true`` (not C99)."""
    conditions = {
        sym
        for sym, e in temps
        if isinstance(e, sp.core.relational.Relational | sp.logic.boolalg.BooleanFunction)
    }
    if not conditions:
        return temps, reduced

    def plain(e):
        e = sp.sympify(e)
        if not any(c in e.free_symbols for c in conditions):
            return e
        return e.replace(
            lambda n: isinstance(n, sp.Eq) and n.rhs == sp.true and n.lhs in conditions,
            lambda n: n.lhs,
        )

    return [(sym, plain(e)) for sym, e in temps], [plain(e) for e in reduced]


def _fold(exprs: list[sp.Expr], combine, opaque=lambda e: False) -> dict:
    """Post-order over the DAG of ``exprs``, each distinct node once (never the tree):
    ``value[e] = combine(e, [value[a] for a in e.args])``, or ``combine(e, None)`` for a node
    that is ``opaque`` (its arguments are not visited)."""
    value: dict = {}
    for root in exprs:
        stack = [root]
        while stack:
            e = stack[-1]
            if e in value:
                stack.pop()
                continue
            if opaque(e):
                value[e] = combine(e, None)
                stack.pop()
                continue
            todo = [a for a in e.args if a not in value]
            if todo:
                stack.extend(todo)
                continue
            value[e] = combine(e, [value[a] for a in e.args])
            stack.pop()
    return value


def _tree_size(exprs: list[sp.Expr]) -> int:
    """Nodes of the expression trees (shared sub-expressions counted each time they occur)."""
    size = _fold(exprs, lambda e, kids: 1 + sum(kids))
    return sum(size[e] for e in exprs)


def _symengine_cse(exprs: list[sp.Expr], prefix: str) -> tuple[list, list]:
    """SymEngine's ``cse``, back in sympy: temporaries ``x0, x1, ...`` (dependency order)
    renamed ``<prefix>0, ...``, the inputs with their sympy symbols (and assumptions) back."""
    originals = {s.name: s for s in dag_free_symbols(exprs)}
    temps_se, reduced_se = se.cse(_to_symengine(exprs))
    rename = {str(sym): sp.Symbol(f"{prefix}{k}", real=True) for k, (sym, _) in enumerate(temps_se)}
    clash = sorted(set(rename) & set(originals))
    if clash:
        raise ValueError(f"cse: input symbols {clash} clash with SymEngine's temporaries")
    table = {**originals, **rename}

    def back(e) -> sp.Expr:
        x = sp.sympify(e)
        return x.xreplace({s: table[s.name] for s in x.free_symbols})

    temps = [(rename[str(sym)], back(e)) for sym, e in temps_se]
    reduced = [back(e) for e in reduced_se]
    return _prune(temps, reduced), reduced


_SE_FUNCS = {
    sp.Add: se.Add,
    sp.Mul: se.Mul,
    sp.Pow: se.Pow,
    **{getattr(sp, n): getattr(se, n) for n in ("sin", "cos", "tan", "exp", "Abs", "tanh")},
}


def _to_symengine(exprs: list[sp.Expr]) -> list:
    """sympy → SymEngine, converting each distinct sub-expression once.

    ``symengine.sympify`` walks the expression tree, exponential in the depth for the shared
    DAG of a symbolic solve (the propelling chain's forward dynamics: minutes); this walk is
    linear in the DAG. Nodes without a direct constructor are converted by SymEngine itself.
    """

    def convert(e, kids):
        return se.sympify(e) if kids is None else _SE_FUNCS[e.func](*kids)

    done = _fold(exprs, convert, lambda e: e.func not in _SE_FUNCS or not e.args)
    return [done[e] for e in exprs]


def _prune(temps: list[tuple[sp.Symbol, sp.Expr]], reduced: list) -> list:
    """Drop temporaries nothing reads (sympy's cse can leave some behind)."""
    needed: set[sp.Symbol] = set()
    for e in reduced:
        needed |= sp.sympify(e).free_symbols
    kept = []
    for sym, e in reversed(temps):
        if sym in needed:
            kept.append((sym, e))
            needed |= e.free_symbols
    return kept[::-1]


def _with_locals(temps: list, reduced: list, named: tuple) -> tuple[list, list]:
    """Interleave the named locals with the CSE temporaries in a valid order.

    ``reduced`` starts with the locals' definitions. A temporary may read locals (CSE treats
    them as atoms), so the program is ordered depth first: each local after what it reads, in
    the locals' order, then what the outputs read. The order depends on the expressions alone.
    """
    n = len(named)
    defs = dict(temps)
    for (sym, _), e in zip(named, reduced[:n], strict=True):
        defs[sym] = sp.sympify(e)
    order: list[tuple[sp.Symbol, sp.Expr]] = []
    done: set[sp.Symbol] = set()

    def emit(sym: sp.Symbol) -> None:
        stack = [(sym, False)]
        while stack:
            s, expanded = stack.pop()
            if s in done:
                continue
            if expanded:
                done.add(s)
                order.append((s, defs[s]))
                continue
            stack.append((s, True))
            deps = sorted((d for d in defs[s].free_symbols if d in defs and d not in done), key=str)
            stack.extend((d, False) for d in reversed(deps))

    for sym, _ in named:
        emit(sym)
    outs = list(reduced[n:])
    for e in outs:
        for d in sorted(sp.sympify(e).free_symbols, key=str):
            if d in defs:
                emit(d)
    return _prune(order, outs), outs


def lower(fn: FunctionSpec) -> Lowered:
    """CSE a function's guards and outputs; record which input entries are read.

    Parameters
    ----------
    fn : the function spec.

    Returns
    -------
    Lowered
        The straight-line program with its op count (guards excluded).
    """
    flat = [e for o in fn.outputs for e in o.exprs]
    temps, reduced = _cse([e for _, e in fn.locals] + flat, "t")
    if fn.locals:
        temps, reduced = _with_locals(temps, reduced, fn.locals)
    gtemps, greduced = _cse([g.checked for g in fn.guards], "g")
    used: set[sp.Symbol] = set()
    for _, e in temps + gtemps:
        used |= e.free_symbols
    for e in reduced + greduced:
        used |= sp.sympify(e).free_symbols
    seen: dict[str, str] = {}
    inputs = []
    for arg in fn.inputs:
        unpack = []
        for k, s in enumerate(arg.symbols):
            check_name(s.name, f"{fn.name}: symbol of {arg.name}")
            if s.name in seen:
                raise ValueError(f"{fn.name}: symbol {s.name} in {arg.name} and {seen[s.name]}")
            seen[s.name] = arg.name
            if s in used:
                unpack.append((s.name, k))
        inputs.append(LoweredInput(arg.name, arg.shape, arg.size, arg.unit, arg.doc, tuple(unpack)))
    outputs, pos = [], 0
    for o in fn.outputs:
        outputs.append(
            LoweredOutput(
                o.name, o.shape, o.size, o.unit, o.doc, tuple(reduced[pos : pos + o.size])
            )
        )
        pos += o.size
    index = {a.name: i for i, a in enumerate(fn.inputs)}
    guards = tuple(
        LoweredGuard(greduced[j], g.threshold, g.arg, index[g.arg], g.text)
        for j, g in enumerate(fn.guards)
    )
    kinds = count_ops_by_kind(temps, reduced)
    return Lowered(
        name=fn.name,
        summary=fn.summary,
        equations=fn.equations,
        notes=fn.notes,
        inputs=tuple(inputs),
        outputs=tuple(outputs),
        guard_temps=tuple(gtemps),
        guards=guards,
        temps=tuple(temps),
        op_count=sum(n for _, n in kinds),  # = count_ops(temps, reduced)
        split=_lower_split(fn),
        op_kinds=kinds,
    )


def _lower_split(fn: FunctionSpec) -> LoweredSplit | None:
    """Lower a lane split: its program by :func:`lower`, its input reads as array entries."""
    if fn.split is None:
        return None
    entry = {s: sp.Symbol(f"{a.name}[{k}]") for a in fn.inputs for k, s in enumerate(a.symbols)}
    return LoweredSplit(
        program=lower(fn.split.program),
        lane_args=tuple(
            tuple(sp.sympify(e).xreplace(entry) for e in args) for args in fn.split.lane_args
        ),
        lane_output=fn.split.lane_output,
        assemble=tuple(sp.sympify(e).xreplace(entry) for e in fn.split.assemble),
    )
