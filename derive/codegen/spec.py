"""The frozen specs that a model hands to code generation (STYLE.md §1).

A model module builds a :class:`ModelSpec`: its parameters (:class:`Param`, with units and a
source), its functions (:class:`FunctionSpec`: ordered inputs and outputs with shapes, units,
the sympy expressions and the equations they come from) and the entries of its equations
document (:class:`Equation`). Nothing downstream looks at the model module itself.
"""

from __future__ import annotations

import keyword
import math
import re
from dataclasses import dataclass, field

import sympy as sp

_IDENT = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
# Names a generated file uses for itself; inputs and symbols must not take them.
RESERVED = frozenset(
    {"np", "ca", "ffi", "lib", "out", "status", "n", "s", "i", "k", "batch", "restrict"}
    | set(keyword.kwlist)
    | {"double", "int", "const", "void", "return", "if", "else", "for", "size_t", "float"}
)
_TEMP = re.compile(r"^t[0-9]+$")


def check_name(name: str, what: str) -> None:
    """Raise ``ValueError`` unless ``name`` can be a Python and C identifier of a spec."""
    if not _IDENT.match(name) or name in RESERVED or _TEMP.match(name):
        raise ValueError(f"{what} {name!r} is not a usable identifier (or is reserved)")


def _size(shape: tuple[int, ...]) -> int:
    return math.prod(shape)


def dag_free_symbols(exprs) -> set[sp.Symbol]:
    """The free symbols of ``exprs``, visiting each distinct sub-expression once.

    ``Basic.free_symbols`` walks the expression *tree*: for the deeply shared expressions of a
    symbolic solve that is exponential in the depth, where this walk is linear in the DAG.
    (No bound variables occur in generated expressions: ``Derivative``/``Integral``/``Lambda``
    are rejected.)
    """
    seen: set[sp.Basic] = set()
    found: set[sp.Symbol] = set()
    stack = [sp.sympify(e) for e in exprs]
    while stack:
        e = stack.pop()
        if e in seen:
            continue
        seen.add(e)
        if isinstance(e, sp.Symbol):
            found.add(e)
        elif isinstance(e, (sp.Derivative, sp.Integral, sp.Lambda, sp.Subs)):
            raise ValueError(f"unevaluated {type(e).__name__} in a generated expression")
        else:
            stack.extend(e.args)
    return found


@dataclass(frozen=True)
class Param:
    """One model parameter: an entry of the parameter vector ``p``.

    Attributes
    ----------
    name : identifier; also the sympy symbol's name.
    default : default value in SI units.
    unit : SI unit, e.g. ``"kg m^2"``.
    doc : what the parameter is (with the paper's symbol).
    source : where the default comes from.
    latex : LaTeX form for the equations document.
    """

    name: str
    default: float
    unit: str
    doc: str
    source: str
    latex: str = ""

    def __post_init__(self) -> None:
        check_name(self.name, "parameter")
        if not math.isfinite(self.default):
            raise ValueError(f"parameter {self.name}: default must be finite")

    @property
    def symbol(self) -> sp.Symbol:
        return sp.Symbol(self.name, real=True)


@dataclass(frozen=True)
class Input:
    """An ordered function input: a named array of symbols, row-major."""

    name: str
    shape: tuple[int, ...]
    unit: str
    doc: str
    symbols: tuple[sp.Symbol, ...]

    def __post_init__(self) -> None:
        check_name(self.name, "input")
        if len(self.shape) not in (1, 2) or _size(self.shape) != len(self.symbols):
            raise ValueError(
                f"input {self.name}: shape {self.shape} does not hold {len(self.symbols)} symbols"
            )

    @property
    def size(self) -> int:
        return _size(self.shape)

    @classmethod
    def vector(cls, name: str, symbols, unit: str, doc: str) -> Input:
        """A vector input holding ``symbols`` in order."""
        return cls(name, (len(symbols),), unit, doc, tuple(symbols))


@dataclass(frozen=True)
class Output:
    """An ordered function output: a named array of sympy expressions, row-major."""

    name: str
    shape: tuple[int, ...]
    unit: str
    doc: str
    exprs: tuple[sp.Expr, ...]

    def __post_init__(self) -> None:
        check_name(self.name, "output")
        if len(self.shape) not in (1, 2) or _size(self.shape) != len(self.exprs):
            raise ValueError(
                f"output {self.name}: shape {self.shape} does not hold {len(self.exprs)} entries"
            )

    @property
    def size(self) -> int:
        return _size(self.shape)

    @classmethod
    def of(cls, name: str, exprs, unit: str, doc: str, shape=None) -> Output:
        """An output from a sympy matrix or sequence (row-major); a vector unless ``shape``."""
        m = sp.Matrix(exprs)
        return cls(name, tuple(shape) if shape else (len(m),), unit, doc, tuple(m))


@dataclass(frozen=True)
class Guard:
    """A configuration where the function is undefined (a singularity).

    The function raises ``ValueError`` (C: returns a non-zero status) unless
    ``|expr| > threshold`` (or ``expr > threshold`` when ``positive``). ``arg`` is the input
    the message names.
    """

    expr: sp.Expr
    threshold: float
    arg: str
    message: str
    positive: bool = False

    @property
    def checked(self) -> sp.Expr:
        """The expression that must exceed ``threshold``."""
        return self.expr if self.positive else sp.Abs(self.expr)

    @property
    def text(self) -> str:
        """The error message as every backend raises it: it starts with ``arg:`` (or names an
        element ``(arg[k])``), so that a caller always learns which argument is at fault."""
        named = (
            self.message.startswith((f"{self.arg}:", f"{self.arg}["))
            or f"({self.arg}[" in self.message
        )
        return self.message if named else f"{self.arg}: {self.message}"


@dataclass(frozen=True)
class LaneSplit:
    """A function as ``lanes`` copies of one sub-program plus an assembly (optimised C only).

    The whole robot's mass matrix is four legs that differ only in their joint angles and
    hip offsets: ``program`` computes one leg's part, lane ``l`` feeds it ``lane_args[l]``
    (one expression of the parent's inputs per entry of ``program``'s inputs, in order), and
    ``assemble`` gives each parent output entry from the parent's inputs and the symbols
    ``lane_output[k][l]`` (entry k of ``program``'s flattened outputs in lane l).
    """

    program: FunctionSpec
    lane_args: tuple[tuple[sp.Expr, ...], ...]
    lane_output: tuple[tuple[sp.Symbol, ...], ...]
    assemble: tuple[sp.Expr, ...]


@dataclass(frozen=True)
class FunctionSpec:
    """One generated function: what every backend's template receives, after lowering."""

    name: str
    summary: str
    equations: str
    inputs: tuple[Input, ...]
    outputs: tuple[Output, ...]
    guards: tuple[Guard, ...] = ()
    notes: str = ""
    locals: tuple[tuple[sp.Symbol, sp.Expr], ...] = ()
    split: LaneSplit | None = None

    def __post_init__(self) -> None:
        """Check names, guards, and that every expression reads only inputs and locals.

        ``locals`` are named intermediates ``(symbol, expression)``, in order: each may read
        the inputs and the locals before it, outputs may read all of them. They keep
        algorithms whose closed form would be exponential (a symbolic factorisation, a
        recursion over a tree) as straight-line code of their natural size.
        """
        check_name(self.name, "function")
        names = [a.name for a in self.inputs] + [o.name for o in self.outputs]
        if len(set(names)) != len(names):
            raise ValueError(f"function {self.name}: duplicate argument names {names}")
        inputs = {a.name for a in self.inputs}
        for g in self.guards:
            if g.arg not in inputs:
                raise ValueError(f"function {self.name}: guard names unknown input {g.arg}")
        given = {s for a in self.inputs for s in a.symbols}
        for g in self.guards:
            free = dag_free_symbols([g.expr]) - given
            if free:
                raise ValueError(f"function {self.name}: a guard may read inputs only: {free}")
        known = set(given)
        for sym, e in self.locals:
            check_name(sym.name, f"{self.name}: local")
            if sym in known:
                raise ValueError(f"function {self.name}: local {sym.name} is defined twice")
            free = dag_free_symbols([e]) - known
            if free:
                names = sorted(str(s) for s in free)
                raise ValueError(f"function {self.name}: local {sym.name} uses {names}")
            known.add(sym)
        for o in self.outputs:
            free = dag_free_symbols(o.exprs) - known
            if free:
                names = sorted(str(s) for s in free)
                raise ValueError(f"function {self.name}: output {o.name} uses {names}")
        if self.split is not None:
            self._check_split(given)

    def _check_split(self, given: set[sp.Symbol]) -> None:
        """The lane split reads the inputs only and fills every output entry once."""
        sp_ = self.split
        n_in = sum(a.size for a in sp_.program.inputs)
        n_out = sum(o.size for o in sp_.program.outputs)
        if sp_.program.guards or self.guards:
            raise ValueError(f"function {self.name}: a lane split cannot have guards")
        for args in sp_.lane_args:
            if len(args) != n_in or dag_free_symbols(args) - given:
                raise ValueError(f"function {self.name}: lane args must be {n_in} input exprs")
        if len(sp_.lane_output) != n_out or any(
            len(row) != len(sp_.lane_args) for row in sp_.lane_output
        ):
            raise ValueError(f"function {self.name}: lane_output must be {n_out} x lanes")
        ys = {y for row in sp_.lane_output for y in row}
        if len(sp_.assemble) != sum(o.size for o in self.outputs):
            raise ValueError(f"function {self.name}: assemble must fill every output entry")
        free = dag_free_symbols(sp_.assemble) - given - ys
        if free:
            raise ValueError(f"function {self.name}: assemble uses {sorted(map(str, free))}")


@dataclass(frozen=True)
class Equation:
    """One entry of the equations document: derived beside printed, difference named.

    Attributes
    ----------
    number : the paper's equation number, e.g. ``"14d"``.
    title : what the equation is.
    derived : LaTeX of the derived form.
    printed : LaTeX of the paper's printed form (typed from the paper, for comparison only).
    verdict : ``"agrees"``, ``"typo"``, ``"convention"``, ``"gap"``, ``"inconsistent"``, ...
    difference : what differs, in words and LaTeX; empty when they agree.
    """

    number: str
    title: str
    derived: str
    printed: str
    verdict: str
    difference: str = ""

    @classmethod
    def compare(cls, number, title, derived, printed, verdict, note, latex=None) -> Equation:
        """An entry whose difference is computed: :func:`difference` of derived and printed.

        The verdict is ``"agrees"`` when the difference is zero and no ``verdict`` is given
        (a convention note may still pass one), else ``verdict`` (or ``"differs"``); the
        computed difference is appended to ``note`` whenever it is not zero. ``latex`` maps
        symbols to their LaTeX names (:func:`tex`).
        """
        diff = difference(derived, printed)
        same = diff == sp.zeros(*diff.shape)
        text = note if same else f"{note} Derived minus printed: $${tex(diff, latex)}$$"
        outcome = "agrees" if same and not verdict else (verdict or "differs")
        return cls(number, title, tex(derived, latex), tex(printed, latex), outcome, text)


def tex(expr, names: dict | None = None) -> str:
    """LaTeX of ``expr`` for an equations document, symbols named by ``names`` (symbol to
    LaTeX; a model's ``LATEX_NAMES``)."""
    return sp.latex(expr, symbol_names=names or {})


def difference(derived, printed) -> sp.Matrix:
    """``derived - printed`` entry by entry, each simplified by :func:`_difference`."""
    return (sp.Matrix(derived) - sp.Matrix(printed)).applyfunc(_difference)


def _difference(e: sp.Expr) -> sp.Expr:
    """Cheap zero tests first, then simplification only for what survives them.

    1. expansion (polynomials in the symbols and in sin/cos of them);
    2. expansion with the trigonometric functions of sums and multiples expanded
       (``cos(θ₃ + θ₄)``, as the quadruped's T holds it);
    3. what survives both is ``trigsimp``-ed and factored (a real difference, shown).
    """
    e = sp.expand(e)
    if e == 0:
        return e
    e = sp.expand(sp.expand_trig(e))
    return e if e == 0 else sp.factor(sp.trigsimp(e))


@dataclass(frozen=True)
class ModelSpec:
    """A whole model: parameters, functions, equations document.

    Attributes
    ----------
    name : identifier of the model (file names, C prefix).
    title : what the model is, ending with the short citation of its paper, e.g.
        ``"... (Bennani & Giri 1996)"``; the first line of every generated file.
    reference : the full citation of the paper (authors, title, year), printed once at the
        top of every generated file that has a docstring and of the equations document.
    frames : the frames and conventions, a paragraph.
    params, functions : the parameter vector and the generated functions. Each function's
        ``equations`` names its source, e.g. ``"Bennani & Giri 1996, eq 20"``.
    equations : the entries of the equations document (derived beside printed).
    notes : paragraphs after the parameter table of the equations document.
    findings : paragraphs under "Findings" at the end of the equations document: what the
        derivation found against the paper, and what the studies show.
    q_names, v_names : names of the generalised coordinates and velocities, if any.
    """

    name: str
    title: str
    reference: str
    frames: str
    params: tuple[Param, ...]
    functions: tuple[FunctionSpec, ...]
    equations: tuple[Equation, ...] = ()
    notes: tuple[str, ...] = ()
    findings: tuple[str, ...] = ()
    q_names: tuple[str, ...] = field(default=())
    v_names: tuple[str, ...] = field(default=())
    frame_names: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        check_name(self.name, "model")
        names = [p.name for p in self.params]
        if len(set(names)) != len(names):
            raise ValueError(f"model {self.name}: duplicate parameter names")
        fnames = [f.name for f in self.functions]
        if len(set(fnames)) != len(fnames):
            raise ValueError(f"model {self.name}: duplicate function names")

    @property
    def param_symbols(self) -> tuple[sp.Symbol, ...]:
        return tuple(p.symbol for p in self.params)
