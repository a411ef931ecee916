"""The C backend's Python side: what ``templates/c/wrapper.py.jinja`` prints for a function.

``generated/c/<model>.py`` calls the C functions through cffi (``_CDEF`` holds their
prototypes without ``restrict``) and, for one state, through the fast lane; it turns a non-zero
status into ``ValueError`` with the message of :attr:`CWrapper.status_messages`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from derive.codegen.common import tuple_expr
from derive.codegen.cse import Lowered

THREAD_WORK = 200_000  # operations a thread's share of a batch is worth at least (see grain)


@dataclass(frozen=True)
class CWrapper:
    """One function's cffi wrapper: Python signature, buffer arguments, status messages.

    ``single_args`` are the cffi call's arguments for one state (a batch goes through
    ``_build.run_batch``); ``fast_check`` is the test for one state of float64, C-contiguous
    arrays; ``status_messages`` the literal dict from status to message; ``out_names`` the
    outputs' ``((name, shape), ...)`` and ``input_tuple`` the inputs, for ``_runtime.outputs``
    (the ``out=`` checks); ``grain`` the states of a thread's share (see :func:`grain`).
    """

    cdef: str
    signature: str
    returns: str
    single_args: str
    fast_check: str
    status_messages: str
    out_names: str
    input_tuple: str
    unpack: str
    grain: int


def grain(fn: Lowered) -> int:
    """States a thread's share of a batch holds at least: ``THREAD_WORK`` operations, a multiple
    of 8 (the widest lane count, so that a share starts where the serial loop's lanes do).

    Handing a share to a pool thread and joining it costs some 10-50 µs; 2e5 operations take
    some 100 µs or more, so a share never costs more to start than a fraction of its work.
    """
    states = math.ceil(THREAD_WORK / max(1, fn.op_count))
    return 8 * math.ceil(states / 8)


def wrapper_spec(fn: Lowered, prototypes: tuple[str, ...], messages: dict[int, str]) -> CWrapper:
    """The wrapper of ``fn``; ``prototypes`` are its C prototypes without ``restrict`` (one
    state, ``_batch``, ``_batch_soa``), ``messages`` its non-zero statuses' messages."""
    inputs = [a.name for a in fn.inputs]
    outputs = [o.name for o in fn.outputs]
    return CWrapper(
        cdef="\n".join(p + ";" for p in prototypes),
        signature=", ".join(inputs) + ", *, out=None, threads=None",
        returns=", ".join(outputs),
        single_args=", ".join([*(f"_buf({a})" for a in inputs), *(f"_buf({o})" for o in outputs)]),
        fast_check=" and ".join(f"_one({a.name}, {a.shape})" for a in fn.inputs),
        status_messages=repr(dict(sorted(messages.items()))),
        out_names=repr(tuple((o.name, o.shape) for o in fn.outputs)),
        input_tuple=tuple_expr(inputs),
        unpack=tuple_expr(outputs),
        grain=grain(fn),
    )
