"""Build and load the C sources of generated/c through cffi (API mode), cached by hash.

The cache lives in ``$LEGDYN_CACHE`` or ``$XDG_CACHE_HOME/legdyn`` (default ``~/.cache/legdyn``),
one extension module per source hash. The code is built for the machine it runs on
(``-O3 -march=native``, the cache keyed by the CPU too); ``LEGDYN_PORTABLE=1`` builds the
portable ``-std=c99 -O2`` code instead. A build happens in a private temporary folder and the
result is moved into place with an atomic rename, so concurrent first imports all succeed and
a changed source (a new hash) is rebuilt.

The fast lane (``_fastcall/fastcall.c``, a small CPython extension using NumPy's C API, one for
all models, cached the same way) calls a generated C function on one state straight from
Python; everything else goes through cffi. If it cannot be built (no NumPy headers, no
compiler) or ``LEGDYN_FASTCALL=0``, every call goes through cffi: ``fastcall_status()`` says
which, and why.

A batch call may be split over threads (``run_batch``, ``threads_for``): contiguous runs of
states, each run a call of the same ``_batch`` C function from a pool thread (cffi releases
the GIL around every C call in API mode), so each state's numbers are those of the serial call.
"""

from __future__ import annotations

import hashlib
import importlib.machinery
import importlib.util
import math
import os
import sys
import sysconfig
import tempfile
import threading
from pathlib import Path

import numpy as np

from generated._runtime import cache_dir

HERE = Path(__file__).resolve().parent
PORTABLE = os.environ.get("LEGDYN_PORTABLE", "") not in ("", "0")
# The machine's own instruction set by default (the cache is keyed by the CPU, see _cpu());
# LEGDYN_PORTABLE=1 builds the portable -O2 code that any machine of the platform runs.
CFLAGS = ("-std=c99", "-O2") if PORTABLE else ("-std=c99", "-O3", "-march=native")
# Extra compile and link flags, e.g. "-fsanitize=address,undefined" (part of the cache key).
EXTRA_FLAGS = tuple(os.environ.get("LEGDYN_CFLAGS", "").split())
_EXT = importlib.machinery.EXTENSION_SUFFIXES[0]


def _cpu() -> str:
    """What ``-march=native`` depends on: the CPU's model and feature flags (Linux), else the
    processor name; empty for a portable build, which any machine of the platform runs."""
    if PORTABLE:
        return ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            keep = [ln for ln in f if ln.startswith(("model name", "flags", "Features"))]
        return "".join(dict.fromkeys(keep))  # the first CPU's lines, in order
    except OSError:
        import platform

        return platform.processor() or platform.machine()


def _hash(*parts: bytes) -> str:
    """16 hex digits of ``parts`` with the build flags, the CPU (for a native build), the
    platform and the Python tag."""
    h = hashlib.sha256()
    for part in (
        *parts,
        " ".join(CFLAGS + EXTRA_FLAGS).encode(),
        _cpu().encode(),
        sysconfig.get_platform().encode(),
        sys.implementation.cache_tag.encode(),
    ):
        h.update(part)
        h.update(b"\0")
    return h.hexdigest()[:16]


def _digest(model: str, cdef: str, here: Path) -> str:
    return _hash(
        (here / f"{model}.c").read_bytes(), (here / f"{model}.h").read_bytes(), cdef.encode()
    )


def _import(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _compile(model: str, cdef: str, name: str, target: Path, here: Path) -> None:
    try:
        import cffi
    except ImportError as e:  # pragma: no cover - cffi is a dependency
        raise RuntimeError("generated.c needs cffi: pip install cffi") from e
    target.parent.mkdir(parents=True, exist_ok=True)
    ffi = cffi.FFI()
    ffi.cdef(cdef)
    ffi.set_source(
        name,
        f'#include "{model}.h"',
        sources=[str(here / f"{model}.c")],
        include_dirs=[str(here)],
        extra_compile_args=[*CFLAGS, *EXTRA_FLAGS],
        extra_link_args=list(EXTRA_FLAGS),
    )
    with tempfile.TemporaryDirectory(dir=target.parent, prefix=f".build-{model}-") as tmp:
        try:
            built = Path(ffi.compile(tmpdir=tmp, verbose=False))
        except Exception as e:
            raise RuntimeError(
                f"generated.c: could not compile {model}.c ({type(e).__name__}: {e}). "
                "Install a C compiler and the Python headers (e.g. 'apt-get install gcc "
                "python3-dev'), or use generated.numpy."
            ) from e
        os.replace(built, target)


def load(model: str, cdef: str, here: Path = HERE):
    """``(ffi, lib)`` of a model's C source: imported from the cache, compiled on a miss."""
    name = f"_legdyn_{model}_{_digest(model, cdef, here)}"
    target = cache_dir() / f"{name}{_EXT}"
    if not target.exists():
        _compile(model, cdef, name, target, here)
    module = _import(name, target)
    return module.ffi, module.lib


def buffer(ffi):
    """``ffi.from_buffer("double[]", a)``: the cheapest view of a float64 array as C doubles."""
    from_buffer = ffi.from_buffer

    def buf(a: np.ndarray):
        return from_buffer("double[]", a)

    return buf


_F64 = np.dtype(np.float64)


def is_single(a, shape: tuple[int, ...]) -> bool:
    """Whether ``a`` is one state already in the layout C needs (the fast path's test)."""
    return type(a) is np.ndarray and a.shape == shape and a.dtype == _F64 and a.flags.c_contiguous


def batched(a: np.ndarray, batch: tuple[int, ...], shape: tuple[int, ...]):
    """``(array, stride)``: one shared array with stride 0, or one per state, contiguous."""
    size = math.prod(shape)
    lead = a.shape[: a.ndim - len(shape)]
    if math.prod(lead) == 1:
        return np.ascontiguousarray(a.reshape(shape)), 0
    if lead != batch:
        a = np.broadcast_to(a, batch + shape)
    return np.ascontiguousarray(a), size


def count(batch: tuple[int, ...]) -> int:
    """Number of states of a batch shape."""
    return math.prod(batch)


def threads_for(threads, n: int, grain: int) -> int:
    """Threads for a batch of ``n`` states: ``threads`` when given (a positive int, at most one
    a state), else one per ``grain`` states, at least 1 and at most the CPUs this process may
    use (``os.sched_getaffinity`` where there is one, else ``os.cpu_count()``)."""
    if threads is None:
        return max(1, min(_cpus(), n // grain))
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ValueError(f"threads: expected a positive int or None, got {threads!r}")
    return max(1, min(threads, n))


def _cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - macOS, Windows
        return os.cpu_count() or 1


_LANE_ALIGN = 8  # a share starts at a multiple of the widest lane count (as the serial loop)
_pool_lock = threading.Lock()
_pool: dict[str, object] = {}


def _executor(workers: int):
    """The process's thread pool, with at least ``workers`` threads (a new one after a fork).

    A pool too small for a request is replaced, not shut down: a call that holds it may still
    submit to it (its idle threads end when it is garbage-collected).
    """
    from concurrent.futures import ThreadPoolExecutor

    with _pool_lock:
        pool = _pool.get("pool")
        if pool is None or _pool["pid"] != os.getpid() or _pool["size"] < workers:
            size = max(workers, _cpus())
            pool = ThreadPoolExecutor(max_workers=size, thread_name_prefix="legdyn-batch")
            _pool.update(pool=pool, pid=os.getpid(), size=size)
        return pool


def run_batch(buf, fn, n: int, threads: int, inputs, outputs) -> int:
    """Call a ``_batch`` C function on ``n`` states, over ``threads`` threads; its status.

    ``buf`` is the model's ``buffer(ffi)``; ``inputs`` are ``(array, stride)`` pairs (see
    ``batched``), ``outputs`` ``(array, size)`` pairs (``size`` doubles a state). With one
    thread this is one call. Else the states are cut into at most ``threads`` contiguous runs
    (each a multiple of 8 states but the last), the first computed by the calling thread and
    the others by pool threads at the same time; it returns when all are done. The status is
    that of the first run that failed, which is the serial call's (the first failing state's).
    """
    ptrs = [buf(a) for a, _ in inputs]
    outs = [buf(o) for o, _ in outputs]
    strides = [s for _, s in inputs]
    if threads <= 1:
        args = [n]
        for ptr, stride in zip(ptrs, strides, strict=True):
            args += (ptr, stride)
        return fn(*args, *outs)
    step = _LANE_ALIGN * math.ceil(n / (threads * _LANE_ALIGN))
    runs = [(start, min(n, start + step)) for start in range(0, n, step)]

    def call(run: tuple[int, int]) -> int:
        start, stop = run
        args = [stop - start]
        for ptr, stride in zip(ptrs, strides, strict=True):
            args += (ptr + start * stride, stride)
        return fn(*args, *(o + start * size for o, (_, size) in zip(outs, outputs, strict=True)))

    pool = _executor(len(runs) - 1)
    futures = [pool.submit(call, run) for run in runs[1:]]
    statuses = [call(runs[0])] + [f.result() for f in futures]
    return next((s for s in statuses if s != 0), 0)


def check(status: int, messages: dict[int, str]) -> None:
    """Raise ``ValueError`` for a non-zero status of a generated C function."""
    if status != 0:
        raise ValueError(messages.get(status, f"C function returned status {status}"))


FASTCALL_SOURCE = HERE / "_fastcall" / "fastcall.c"
_fast_lock = threading.Lock()
_fast_state: dict[str, object] = {}


def _fastcall_build(name: str, target: Path, source: Path) -> None:
    from setuptools import Distribution, Extension

    ext = Extension(
        name,
        sources=[str(source)],
        include_dirs=[np.get_include()],
        define_macros=[("LEGDYN_FASTCALL_NAME", name)],
        extra_compile_args=[*CFLAGS, *EXTRA_FLAGS],
        extra_link_args=list(EXTRA_FLAGS),
    )
    target.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=target.parent, prefix=".build-fastcall-") as tmp:
        dist = Distribution({"name": name, "ext_modules": [ext]})
        cmd = dist.get_command_obj("build_ext")
        cmd.build_lib = cmd.build_temp = tmp
        cmd.force = True
        cmd.ensure_finalized()
        cmd.run()
        os.replace(cmd.get_ext_fullpath(name), target)


def _fastcall_load(source: Path):
    """``(module, "")`` of the compiled fast lane, or ``(None, reason)``."""
    if os.environ.get("LEGDYN_FASTCALL", "1") == "0":
        return None, "disabled by LEGDYN_FASTCALL=0"
    headers = (
        Path(sysconfig.get_paths()["include"]) / "Python.h",
        Path(np.get_include()) / "numpy" / "arrayobject.h",
    )
    missing = [str(h) for h in headers if not h.exists()]
    if missing:
        return None, f"headers not found: {', '.join(missing)}"
    name = f"_legdyn_fastcall_{_hash(source.read_bytes(), np.__version__.encode())}"
    target = cache_dir() / f"{name}{_EXT}"
    try:
        if not target.exists():
            _fastcall_build(name, target, source)
        return _import(name, target), ""
    except Exception as e:  # the fast lane is optional: cffi serves every call
        return None, f"could not build or load {source.name} ({type(e).__name__}: {e})"


def fastcall_status() -> tuple[bool, str]:
    """``(active, reason)``: whether single-state calls take the fast lane, and if not, why.

    Built (or loaded from the cache) once a process, at the first call.
    """
    with _fast_lock:
        if not _fast_state:
            module, reason = _fastcall_load(FASTCALL_SOURCE)
            _fast_state.update(module=module, reason=reason)
        return _fast_state["module"] is not None, str(_fast_state["reason"])


def fast(ffi, lib, symbol: str, fallback, function: dict):
    """``fallback`` (the wrapper's Python function of C function ``symbol``) behind the fast lane.

    ``function`` is its ``FUNCTIONS`` entry (the exact input and output shapes of one state).
    The result is a callable that runs ``symbol`` directly on exact single-state float64
    arrays and calls ``fallback`` for anything else; it keeps ``fallback``'s ``__name__``,
    ``__doc__``, ``__module__`` and ``__qualname__``, and ``__wrapped__`` is ``fallback`` (so
    ``inspect.signature`` works). Without the fast lane (see ``fastcall_status``), or for more
    inputs or outputs than it supports, ``fallback`` itself is returned.
    """
    import functools

    if not fastcall_status()[0]:
        return fallback
    module = _fast_state["module"]
    inputs = tuple(tuple(shape) for _, shape in function["inputs"])
    outputs = tuple(tuple(shape) for _, shape in function["outputs"])
    if (
        len(inputs) > module.MAX_INPUTS
        or len(outputs) > module.MAX_OUTPUTS
        or any(len(s) > module.MAX_NDIM for s in inputs + outputs)
    ):
        return fallback
    address = int(ffi.cast("uintptr_t", ffi.addressof(lib, symbol)))
    call = module.FastCall(address, inputs, outputs, fallback, lib)
    return functools.update_wrapper(call, fallback)
