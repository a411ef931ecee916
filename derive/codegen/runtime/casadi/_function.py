"""``casadi.Function`` objects that check numeric calls, and their compiled (C) counterparts.

Symbolic calls (SX/MX, e.g. inside ``casadi.Opti``) pass straight through; a call with numbers
(NumPy arrays, lists, floats, DM) raises ``TypeError`` for non-real data and ``ValueError``
naming the argument where the NumPy and C backends would (a non-finite entry, a guard of a
singular configuration), then returns the function's outputs as ``DM``.

A numeric call converts its arguments once: they are stacked into one vector and evaluated by
one function (``<name>_checked``) that returns the outputs and a guard status together (0, or
1 + the index of the first guard that fails). CasADi converts each NumPy argument element by
element at a fixed cost per argument, so one stacked argument is cheaper than several.

``Function.compiled()`` gives the same function compiled from CasADi's C code generation and
loaded with ``casadi.external`` (see ``generated.casadi._build``): same name, input and output
names and numbers. Its library also holds the forward (``fwd1_<name>``) and reverse
(``adj1_<name>``) derivatives and the forward-over-reverse second derivatives
(``fwd1_adj1_<name>``), which ``casadi.external`` finds by name: what Opti's constraint Jacobian
and IPOPT's exact Hessian evaluate, so derivatives stay exact, never finite differences
(CasADi evaluates several directions as calls of these one after the other). The full
Jacobian (``jac_<name>``), which Opti does not use and which takes the longest to compile, is
compiled into a library of its own on the first ``jacobian()`` call of the compiled function.
"""

from __future__ import annotations

import types
from collections.abc import Sequence
from pathlib import Path

import casadi as ca
import numpy as np

from generated.casadi import _build

_F64 = np.dtype(np.float64)
STATUS = "guard_status"
_VIEWS: dict[str, CompiledModule] = {}


class _Checks:
    """What a numeric call of one function checks, and the SX functions that check it."""

    def __init__(self, fn: ca.Function, inputs: Sequence[ca.SX], guards: Sequence[tuple]):
        self.plain = ca.Function(fn)  # the same SX function, without this module's checks
        self.names = tuple(fn.name_in())
        self.out_names = tuple(fn.name_out())
        self.shapes = tuple(fn.size_in(i) for i in range(fn.n_in()))
        self.sizes = tuple(r * c for r, c in self.shapes)
        self.accepted = tuple(_accepted_shapes(r, c) for r, c in self.shapes)
        self.messages = tuple(message for _, _, message in guards)
        self._thresholds = tuple(float(t) for _, t, _ in guards)
        self._guards = (
            ca.Function(
                f"{fn.name()}_guards", list(inputs), [ca.vertcat(*(e for e, _, _ in guards))]
            )
            if guards
            else None
        )
        self._numeric: ca.Function | None = None
        self._status: ca.Function | None = None

    def status(self, args: Sequence[ca.SX]) -> ca.SX:
        """0 where every guard holds at ``args``, else 1 + the index of the first that fails."""
        if self._guards is None:
            return ca.SX.zeros(1, 1)
        values = self._guards.call(list(args))[0]
        s = ca.SX.zeros(1, 1)
        for j in reversed(range(len(self._thresholds))):
            s = ca.if_else(values[j] > self._thresholds[j], s, j + 1)
        return s

    def numeric_function(self) -> ca.Function:
        """``<name>_checked``: the stacked inputs ``z`` to the outputs and the guard status."""
        if self._numeric is None:
            z = ca.SX.sym("z", sum(self.sizes))
            cuts = np.cumsum((0, *self.sizes)).tolist()
            parts = [
                ca.reshape(z[cuts[k] : cuts[k + 1]], r, c) for k, (r, c) in enumerate(self.shapes)
            ]
            self._numeric = ca.Function(
                f"{self.plain.name()}_checked",
                [z],
                [*self.plain.call(parts), self.status(parts)],
                ["z"],
                [*self.out_names, STATUS],
            )
        return self._numeric

    def status_function(self) -> ca.Function:
        """The guard status on the function's own inputs (for calls of unusual shapes)."""
        if self._status is None:
            args = self.plain.sx_in()
            self._status = ca.Function(
                f"{self.plain.name()}_status", args, [self.status(args)], list(self.names), [STATUS]
            )
        return self._status

    def fits(self, arrays: Sequence[np.ndarray]) -> bool:
        """Whether every argument has one of its input's shapes (then it can be stacked)."""
        return all(a.shape in ok for a, ok in zip(arrays, self.accepted, strict=True))

    def check_finite(self, arrays: Sequence[np.ndarray], z: np.ndarray | None = None) -> None:
        """``ValueError`` naming the first argument with a NaN or inf."""
        if z is not None and np.isfinite(z).all():
            return
        for a, name in zip(arrays, self.names, strict=True):
            if not np.isfinite(a).all():
                raise ValueError(f"{name}: contains NaN or inf")

    def raise_for(self, status: float) -> None:
        """``ValueError`` with the message of guard ``status - 1`` (nothing for status 0)."""
        if status:
            raise ValueError(self.messages[int(status) - 1])

    def call_stacked(self, numeric: ca.Function, arrays: Sequence[np.ndarray]):
        """Evaluate ``numeric`` (``<name>_checked``) once on the stacked arguments."""
        z = np.concatenate([a.ravel(order="F") for a in arrays]) if arrays else np.zeros(0)
        self.check_finite(arrays, z)
        res = numeric.call({"z": z})
        self.raise_for(float(res[STATUS]))
        if len(self.out_names) == 1:
            return res[self.out_names[0]]
        return tuple(res[n] for n in self.out_names)

    def call_general(self, fn: ca.Function, arrays: Sequence[np.ndarray]):
        """Evaluate ``fn`` with CasADi's own rules for unusual shapes (scalars, repeats)."""
        self.check_finite(arrays)
        if self._guards is not None:
            for s in self.status_function().call(list(arrays))[0].nonzeros():
                self.raise_for(s)
        return ca.Function.__call__(fn, *arrays)


class _CheckedCall:
    """``__call__`` with the checks of :class:`_Checks` on numeric calls."""

    _checks: _Checks

    def __call__(self, *args, **kwargs):
        checks = self._checks
        if kwargs or len(args) != len(checks.names) or not all(map(_numeric, args)):
            return ca.Function.__call__(self, *args, **kwargs)
        arrays = [_as_array(a, n) for a, n in zip(args, checks.names, strict=True)]
        if checks.fits(arrays):
            return checks.call_stacked(self._numeric_function(), arrays)
        return checks.call_general(self, arrays)

    def _numeric_function(self) -> ca.Function:
        raise NotImplementedError


class Function(_CheckedCall, ca.Function):
    """SX ``casadi.Function`` with the input checks of the other backends on numeric calls.

    Parameters
    ----------
    name : str
        The function's name (also of its compiled library's entry point).
    inputs, outputs : sequence of casadi.SX
        Symbolic inputs (pure symbols) and the output expressions.
    input_names, output_names : sequence of str
        Their names.
    guards : sequence of (casadi.SX, float, str)
        ``(expression, threshold, message)``: a numeric call raises ``ValueError(message)``
        unless the expression exceeds the threshold.
    model : str
        The generated model the function belongs to (names its compiled library).
    """

    def __init__(
        self,
        name: str,
        inputs: Sequence[ca.SX],
        outputs: Sequence[ca.SX],
        input_names: Sequence[str],
        output_names: Sequence[str],
        guards: Sequence[tuple] = (),
        model: str = "",
    ):
        super().__init__(name, list(inputs), list(outputs), list(input_names), list(output_names))
        self._checks = _Checks(self, inputs, guards)
        self._model = model
        self._compiled: dict[tuple[str, ...], CompiledFunction] = {}

    def _numeric_function(self) -> ca.Function:
        return self._checks.numeric_function()

    def compiled(
        self, flags: Sequence[str] | None = None, *, build: bool = True
    ) -> CompiledFunction:
        """This function compiled from CasADi's C code generation, as ``casadi.external``.

        Built on first use (about a second for a small function, minutes for the
        largest, see the README) into the cache of ``generated.casadi._build``, loaded from it
        afterwards; one object per process and flags.

        Parameters
        ----------
        flags : sequence of str, optional
            Compiler flags; default ``_build.CFLAGS`` (``-O3 -fPIC -shared
            -fno-semantic-interposition``).
        build : bool
            Compile when the library is not in the cache (default); when false, raise
            ``FileNotFoundError`` instead.

        Returns
        -------
        CompiledFunction
            A ``casadi.Function`` with the same name, inputs, outputs and checks.
        """
        key = tuple(_build.CFLAGS if flags is None else flags)
        if key not in self._compiled:
            self._compiled[key] = _compile(self, key, build)
        return self._compiled[key]


class CompiledFunction(_CheckedCall, ca.Function):
    """A :class:`Function` compiled to C and loaded with ``casadi.external``.

    Symbolic calls (``casadi.Opti``) call the compiled code and its compiled derivatives;
    numeric calls check their input as the SX function does, then run the compiled
    ``<name>_checked``. ``library`` is the shared library it was loaded from.
    """

    def __init__(
        self,
        external: ca.Function,
        checked: ca.Function,
        source: Function,
        library: Path,
        flags: tuple[str, ...],
    ):
        super().__init__(external)
        self._checks = source._checks
        self._checked = checked
        self._source = source
        self._flags = flags
        self._jacobian: ca.Function | None = None
        self.library = library

    def _numeric_function(self) -> ca.Function:
        return self._checked

    def jacobian(self) -> ca.Function:
        """``jac_<name>``, CasADi's Jacobian function of this one, compiled with the same flags
        into a library of its own on the first call (a bare ``casadi.external``)."""
        if self._jacobian is None:
            jac = self._checks.plain.jacobian()
            stem = f"{_stem(self._source)}_jac"
            library = _build.build(stem, [[jac]], self._flags)
            self._jacobian = ca.external(jac.name(), _build.load(library))
        return self._jacobian

    def compiled(
        self, flags: Sequence[str] | None = None, *, build: bool = True
    ) -> CompiledFunction:
        """Itself (it is compiled already; the arguments are ignored)."""
        return self


def derivative_units(fn: Function) -> list[list[ca.Function]]:
    """The functions a compiled library holds, grouped into C files compiled in parallel:
    ``fn`` and its checked form, its forward and reverse derivatives, and forward-over-reverse
    second derivatives (the names ``casadi.external`` looks up for exact derivatives)."""
    plain = fn._checks.plain
    adj = plain.reverse(1)
    return [[plain, fn._checks.numeric_function()], [plain.forward(1), adj], [adj.forward(1)]]


def _stem(fn: Function) -> str:
    """``<model>_<name>``: names a function's library."""
    return f"{fn._model}_{fn.name()}" if fn._model else fn.name()


def _compile(fn: Function, flags: tuple[str, ...], build: bool) -> CompiledFunction:
    library = _build.build(_stem(fn), derivative_units(fn), flags, compile_missing=build)
    importer = _build.load(library)
    name = fn.name()
    return CompiledFunction(
        ca.external(name, importer), ca.external(f"{name}_checked", importer), fn, library, flags
    )


def compiled_module(module: types.ModuleType) -> CompiledModule:
    """``module``'s API with each :class:`Function` replaced by its compiled form (compiled
    on first access of the name); one object per module."""
    view = _VIEWS.get(module.__name__)
    if view is None:
        view = _VIEWS[module.__name__] = CompiledModule(module)
    return view


class CompiledModule:
    """A generated module's API with compiled functions, each built on first access."""

    def __init__(self, module: types.ModuleType):
        self._module = module

    def __getattr__(self, name: str):
        value = getattr(self._module, name)
        if isinstance(value, Function):
            value = value.compiled()
            setattr(self, name, value)
        return value

    def __dir__(self) -> list[str]:
        return dir(self._module)

    def __repr__(self) -> str:
        return f"<compiled {self._module.__name__}>"


def _numeric(a) -> bool:
    return not isinstance(a, (ca.SX, ca.MX))


def _as_array(a, name: str) -> np.ndarray:
    """``a`` as a float64 array; ``TypeError`` naming the argument for non-real data."""
    if type(a) is np.ndarray and a.dtype == _F64:
        return a
    try:
        arr = np.asarray(a.full() if isinstance(a, ca.DM) else a)
    except Exception as e:
        raise TypeError(f"{name}: expected real numbers, got {type(a).__name__}") from e
    if arr.dtype.kind not in "iuf":
        raise TypeError(f"{name}: expected real numbers (float or int), got dtype {arr.dtype}")
    return arr.astype(np.float64, copy=False)


def _accepted_shapes(rows: int, cols: int) -> frozenset[tuple[int, ...]]:
    """The array shapes a numeric call stacks for a ``rows`` x ``cols`` input (column-major)."""
    if cols != 1:
        return frozenset({(rows, cols)})
    shapes = {(rows,), (rows, 1), (1, rows)}
    return frozenset(shapes | {()}) if rows == 1 else frozenset(shapes)
