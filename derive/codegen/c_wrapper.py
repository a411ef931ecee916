"""The C backend's Python side: what ``templates/c/wrapper.py.jinja`` prints for a function.

``generated/c/<model>.py`` calls the C functions through cffi (``_CDEF`` holds their
prototypes without ``restrict``) and, for one state, through the fast lane; it turns a non-zero
status into ``ValueError`` with the message of :attr:`CWrapper.status_messages`.
"""

from __future__ import annotations

from dataclasses import dataclass

from derive.codegen.cse import Lowered


@dataclass(frozen=True)
class CWrapper:
    """One function's cffi wrapper: Python signature, buffer arguments, status messages.

    ``single_args`` and ``batch_args`` are the cffi call's arguments for one state and for a
    batch (each input with its stride); ``fast_check`` is the test for one state of float64,
    C-contiguous arrays; ``status_messages`` the literal dict from status to message.
    """

    cdef: str
    signature: str
    returns: str
    batch_args: str
    single_args: str
    fast_check: str
    status_messages: str


def wrapper_spec(fn: Lowered, prototypes: tuple[str, ...], messages: dict[int, str]) -> CWrapper:
    """The wrapper of ``fn``; ``prototypes`` are its C prototypes without ``restrict`` (one
    state, ``_batch``, ``_batch_soa``), ``messages`` its non-zero statuses' messages."""
    inputs = [a.name for a in fn.inputs]
    outputs = [o.name for o in fn.outputs]
    return CWrapper(
        cdef="\n".join(p + ";" for p in prototypes),
        signature=", ".join(inputs),
        returns=", ".join(outputs),
        batch_args=", ".join(
            [*(f"_buf({a}), {a}_stride" for a in inputs), *(f"_buf({o})" for o in outputs)]
        ),
        single_args=", ".join([*(f"_buf({a})" for a in inputs), *(f"_buf({o})" for o in outputs)]),
        fast_check=" and ".join(f"_one({a.name}, {a.shape})" for a in fn.inputs),
        status_messages=repr(dict(sorted(messages.items()))),
    )
