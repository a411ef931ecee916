"""Expression printers, one per backend, built on sympy's code printers.

Each prints a lowered expression (inputs and temporaries are plain symbols) as one line of its
language. Small integer powers become products, piecewise expressions become the language's
select (``np.where``, ``ca.if_else``, ``?:``), so that every backend evaluates the same
arithmetic.
"""

from __future__ import annotations

import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.numpy import NumPyPrinter
from sympy.printing.precedence import PRECEDENCE
from sympy.printing.pycode import PythonCodePrinter

_SMALL_POWERS = range(2, 5)


def _power_parts(expr: sp.Pow) -> tuple[str, int] | None:
    """``(kind, n)`` for x**n, x**-n (n in 2..4), x**-1, x**(±1/2); else None."""
    e = expr.exp
    if e == sp.Rational(1, 2):
        return ("sqrt", 1)
    if e == -sp.Rational(1, 2):
        return ("rsqrt", 1)
    if e.is_Integer:
        n = int(e)
        if n == -1:
            return ("inv", 1)
        if n in _SMALL_POWERS:
            return ("mul", n)
        if -n in _SMALL_POWERS:
            return ("invmul", -n)
    return None


def _fold(printer: object, fn: str, args: tuple) -> str:
    out = printer._print(args[0])
    for a in args[1:]:
        out = f"{fn}({out}, {printer._print(a)})"
    return out


class _SharedForms:
    """The forms every backend prints alike: small powers as products, Piecewise as nested
    selects. A backend names its square root and its select and says how to print any other
    power."""

    _sqrt = "sqrt"

    def _select(self, cond: str, a: str, b: str) -> str:
        raise NotImplementedError

    def _other_power(self, expr: sp.Pow, rational: bool) -> str:
        raise NotImplementedError

    def _print_Pow(self, expr: sp.Pow, rational: bool = False) -> str:
        parts = _power_parts(expr)
        if parts is None:
            return self._other_power(expr, rational)
        kind, n = parts
        base = self.parenthesize(expr.base, PRECEDENCE["Pow"])
        if kind == "sqrt":
            return f"{self._sqrt}({self._print(expr.base)})"
        if kind == "rsqrt":
            return f"(1.0/{self._sqrt}({self._print(expr.base)}))"
        if kind == "inv":
            return f"(1.0/{base})"
        prod = "*".join([base] * n)
        return f"({prod})" if kind == "mul" else f"(1.0/({prod}))"

    def _print_Piecewise(self, expr: sp.Piecewise) -> str:
        *pairs, (last, cond) = expr.args
        if cond != sp.true:
            raise ValueError("Piecewise needs a final (value, True) branch")
        out = self._print(last)
        for value, c in reversed(pairs):
            out = self._select(self._print(c), self._print(value), out)
        return out


class CPrinter(_SharedForms, C99CodePrinter):
    """C99 printer: doubles, ``x*x`` for small powers, ternary for Piecewise."""

    def __init__(self) -> None:
        super().__init__({"strict": True, "order": "none"})

    def _select(self, cond: str, a: str, b: str) -> str:
        return f"(({cond}) ? ({a}) : ({b}))"

    def _other_power(self, expr: sp.Pow, rational: bool) -> str:
        return f"pow({self._print(expr.base)}, {self._print(expr.exp)})"

    def _print_Pi(self, expr: sp.Expr) -> str:
        return "3.14159265358979323846"

    def _print_Max(self, expr: sp.Max) -> str:
        return _fold(self, "fmax", expr.args)

    def _print_Min(self, expr: sp.Min) -> str:
        return _fold(self, "fmin", expr.args)


class NumpyPrinter(_SharedForms, NumPyPrinter):
    """NumPy printer writing ``np.`` and ``x*x`` for small powers."""

    def __init__(self) -> None:
        super().__init__({"fully_qualified_modules": True, "strict": True, "order": "none"})

    def _module_format(self, fqn: str, register: bool = True) -> str:
        if fqn.startswith("numpy."):
            fqn = "np." + fqn[len("numpy.") :]
        return super()._module_format(fqn, register=False)

    _sqrt = "np.sqrt"

    def _select(self, cond: str, a: str, b: str) -> str:
        return f"np.where({cond}, {a}, {b})"

    def _other_power(self, expr: sp.Pow, rational: bool) -> str:
        return NumPyPrinter._print_Pow(self, expr, rational=rational)

    def _print_And(self, expr: sp.And) -> str:
        # sympy's logical_and.reduce((...)) cannot broadcast operands of different shapes
        return _fold(self, "np.logical_and", expr.args)

    def _print_Or(self, expr: sp.Or) -> str:
        return _fold(self, "np.logical_or", expr.args)

    def _print_Max(self, expr: sp.Max) -> str:
        return _fold(self, "np.maximum", expr.args)

    def _print_Min(self, expr: sp.Min) -> str:
        return _fold(self, "np.minimum", expr.args)


class CasadiPrinter(_SharedForms, PythonCodePrinter):
    """Printer for CasADi SX expressions: ``ca.`` functions, ``ca.if_else`` for Piecewise."""

    def __init__(self) -> None:
        super().__init__({"fully_qualified_modules": True, "strict": True, "order": "none"})

    def _module_format(self, fqn: str, register: bool = True) -> str:
        if fqn.startswith("math."):
            fqn = "ca." + fqn[len("math.") :]
        return super()._module_format(fqn, register=False)

    _sqrt = "ca.sqrt"

    def _select(self, cond: str, a: str, b: str) -> str:
        return f"ca.if_else({cond}, {a}, {b})"

    def _other_power(self, expr: sp.Pow, rational: bool) -> str:
        base = self.parenthesize(expr.base, PRECEDENCE["Pow"])
        return f"{base}**{self.parenthesize(expr.exp, 100)}"

    def _print_sign(self, expr: sp.Expr) -> str:
        return f"ca.sign({self._print(expr.args[0])})"

    def _print_And(self, expr: sp.And) -> str:
        return _fold(self, "ca.logic_and", expr.args)

    def _print_Or(self, expr: sp.Or) -> str:
        return _fold(self, "ca.logic_or", expr.args)

    def _print_Not(self, expr: sp.Not) -> str:
        return f"ca.logic_not({self._print(expr.args[0])})"

    def _print_Max(self, expr: sp.Max) -> str:
        return _fold(self, "ca.fmax", expr.args)

    def _print_Min(self, expr: sp.Min) -> str:
        return _fold(self, "ca.fmin", expr.args)

    def _print_Relational(self, expr: sp.core.relational.Relational) -> str:
        return f"({self._print(expr.lhs)} {expr.rel_op} {self._print(expr.rhs)})"
