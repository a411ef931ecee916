"""``out=`` on every NumPy and C function, and ``threads=`` on C batches.

``out=`` writes the caller's arrays (checked: shape, float64, C-contiguous, writeable, no
overlap with an input) and returns them, with the numbers of the allocating call bit for bit;
a steady loop allocates no output (tracemalloc). ``threads=`` splits a C batch into
contiguous runs on pool threads, with the serial call's numbers and error, bit for bit.
"""

from __future__ import annotations

import importlib
import threading
import tracemalloc

import numpy as np
import pytest

from generated import MODELS
from generated.c import _build

BACKENDS = ("numpy", "c")
MODULES = {(b, m): importlib.import_module(f"generated.{b}.{m}") for b in BACKENDS for m in MODELS}
CASES = [(m, fn) for m in MODELS for fn in MODULES["numpy", m].FUNCTIONS]


def random_args(mod, name: str, batch: tuple[int, ...], seed: int = 0) -> list[np.ndarray]:
    """Inputs of ``name`` for ``batch`` states: uniform in [-0.5, 0.5], defaults for ``p``."""
    rng = np.random.default_rng(seed)
    args = []
    for arg, shape in mod.FUNCTIONS[name]["inputs"]:
        if arg == "p":
            args.append(np.broadcast_to(mod.default_params(), (*batch, *shape)).copy())
        else:
            args.append(rng.uniform(-0.5, 0.5, (*batch, *shape)))
    return args


def as_list(out) -> list[np.ndarray]:
    return list(out) if isinstance(out, tuple) else [out]


def outcome(f, args, **kw):
    """``("ok", outputs)`` or ``("ValueError", message)``."""
    try:
        return "ok", as_list(f(*args, **kw))
    except ValueError as e:
        return "ValueError", str(e)


def empty_outs(mod, name: str, batch: tuple[int, ...]) -> list[np.ndarray]:
    return [np.full((*batch, *s), np.nan) for _, s in mod.FUNCTIONS[name]["outputs"]]


def pack(outs: list[np.ndarray]):
    return outs[0] if len(outs) == 1 else tuple(outs)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize(("model", "name"), CASES)
@pytest.mark.parametrize("batch", [(), (5,), (2, 3)])
def test_out_is_written_returned_and_equal_bit_for_bit(backend, model, name, batch):
    mod = MODULES[backend, model]
    f = getattr(mod, name)
    args = random_args(mod, name, batch)
    kind, ref = outcome(f, args)
    outs = empty_outs(mod, name, batch)
    kind_out, got = outcome(f, args, out=pack(outs))
    assert kind_out == kind, (kind, ref, kind_out, got)
    if kind == "ValueError":
        assert got == ref
        return
    assert all(g is o for g, o in zip(got, outs, strict=True))  # the caller's arrays
    for g, r in zip(got, ref, strict=True):
        assert np.array_equal(g, r)  # bit for bit: same code, same states


def bad_outs(mod, name: str, batch: tuple[int, ...]) -> dict[str, object]:
    """One wrong ``out`` per check, applied to the first output."""
    good = empty_outs(mod, name, batch)
    shape = good[0].shape
    read_only = np.empty(shape)
    read_only.flags.writeable = False
    first = {
        "shape": np.empty((*shape[:-1], shape[-1] + 1)),
        "float32": np.empty(shape, dtype=np.float32),
        "layout": np.empty(shape[::-1]).T if len(shape) > 1 else np.empty(2 * shape[0])[::2],
        "read_only": read_only,
        "list": np.empty(shape).tolist(),
    }
    cases = {k: pack([v, *good[1:]]) for k, v in first.items()}
    if len(good) > 1:
        cases["count"] = tuple(good[:-1])  # one array short
        # the second output a view of the first's buffer
        base = np.empty(max(a.size for a in good[:2]))
        cases["alias"] = (
            base[: good[0].size].reshape(shape),
            base[: good[1].size].reshape(good[1].shape),
            *good[2:],
        )
    return cases


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize(
    ("model", "name"), [("hexapod", "rhs"), ("hexapod", "unicycle"), ("quadruped", "gravity")]
)
@pytest.mark.parametrize(
    "what", ["shape", "float32", "layout", "read_only", "list", "count", "alias"]
)
def test_a_wrong_out_raises_naming_it(backend, model, name, what):
    mod = MODULES[backend, model]
    batch = (4,)
    args = random_args(mod, name, batch)
    cases = bad_outs(mod, name, batch)
    if what not in cases:
        pytest.skip(f"{name} has one output: no {what} case")
    with pytest.raises(ValueError, match=r"^out"):
        getattr(mod, name)(*args, out=cases[what])


@pytest.mark.parametrize("backend", BACKENDS)
def test_out_sharing_memory_with_an_input_is_refused(backend):
    mod = MODULES[backend, "hexapod"]
    x, u, p = random_args(mod, "rhs", (6,))
    with pytest.raises(ValueError, match="out: shares memory with an input"):
        mod.rhs(x, u, p, out=x)  # in place would read x after writing x_dot
    flat = np.empty((6, 36))  # x and out= side by side in one contiguous buffer ...
    flat[:, :12] = x
    with pytest.raises(ValueError, match="out: shares memory with an input"):
        mod.rhs(flat[:, :12], u, p, out=flat.reshape(-1)[: 6 * 12].reshape(6, 12))
    # a disjoint slice of the same buffer is fine
    buf = np.empty((2, 6, 12))
    buf[0] = x
    second = buf[1]
    assert mod.rhs(buf[0], u, p, out=second) is second


def traced(loop) -> tuple[int, int]:
    """``(growth, peak)``: traced bytes still held after ``loop()``, and its peak above start."""
    tracemalloc.start()
    try:
        start, _ = tracemalloc.get_traced_memory()
        tracemalloc.reset_peak()
        loop()
        end, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    return end - start, peak - start


def test_a_steady_c_loop_allocates_no_output():
    """2,000 quadruped mass matrices into one ``out`` (7.7 MB), 50 times: the traced peak of
    the loop stays under 64 KiB (Python objects of the call; no array of the batch's size)
    and nothing is held after it (growth under 16 KiB)."""
    mod = MODULES["c", "quadruped"]
    q, p = random_args(mod, "mass_matrix", (2000,))
    out = np.empty((2000, 22, 22))
    for _ in range(3):  # warm-up: pools, caches, interned objects
        mod.mass_matrix(q, p, out=out, threads=1)
        mod.mass_matrix(q, p, out=out, threads=2)

    def loop():
        for k in range(50):
            mod.mass_matrix(q, p, out=out, threads=1 + k % 2)

    growth, peak = traced(loop)
    assert out.nbytes == 2000 * 484 * 8
    assert peak < 64 * 1024, peak
    assert growth < 16 * 1024, growth
    # without out= each call allocates its output: the same peak test sees it
    _, fresh = traced(lambda: mod.mass_matrix(q, p, threads=1))
    assert fresh >= out.nbytes


def test_a_steady_numpy_loop_allocates_no_output():
    """NumPy computes temporaries (bounded by the chunk budget) but, with ``out=``, no output:
    the peak of a call is lower than that of the allocating call by the output's size (within
    1 %), and 30 calls hold nothing afterwards (growth under 16 KiB)."""
    mod = MODULES["numpy", "hexapod"]
    x, u, p = random_args(mod, "rhs", (20000,))
    out = np.empty((20000, 12))
    for _ in range(2):
        mod.rhs(x, u, p, out=out)
        mod.rhs(x, u, p)
    _, peak_fresh = traced(lambda: mod.rhs(x, u, p))
    _, peak_out = traced(lambda: mod.rhs(x, u, p, out=out))
    assert abs((peak_fresh - peak_out) - out.nbytes) < 0.01 * out.nbytes, (peak_fresh, peak_out)

    def loop():
        for _ in range(30):
            mod.rhs(x, u, p, out=out)

    growth, _ = traced(loop)
    assert growth < 16 * 1024, growth


@pytest.mark.parametrize(("model", "name"), CASES)
def test_threads_give_the_serial_bits(model, name):
    """37 states (not a multiple of the run alignment) over 1, 2, 3 and 40 threads."""
    mod = MODULES["c", model]
    f = getattr(mod, name)
    args = random_args(mod, name, (37,), seed=1)
    ref = outcome(f, args, threads=1)
    for threads in (2, 3, 40):
        got = outcome(f, args, threads=threads)
        assert got[0] == ref[0]
        if ref[0] == "ok":
            for g, r in zip(got[1], ref[1], strict=True):
                assert np.array_equal(g, r)
        else:
            assert got[1] == ref[1]


def test_threads_on_a_large_batch_give_the_serial_bits():
    mod = MODULES["c", "quadruped"]
    q, p = random_args(mod, "mass_matrix", (3001,), seed=2)
    serial = mod.mass_matrix(q, p, threads=1)
    out = np.empty_like(serial)
    assert mod.mass_matrix(q, p, out=out, threads=2) is out
    assert np.array_equal(out, serial)
    assert np.array_equal(mod.mass_matrix(q, p), serial)  # the default rule's thread count


@pytest.mark.parametrize(("first", "second"), [("m", "I_x"), ("I_x", "m")])
def test_threads_report_the_first_failing_state_like_the_serial_call(first, second):
    """States 20 and 50 of 64 are singular by two different guards; over 4 threads (runs of
    16) they fail in runs 1 and 3: the error is state 20's, as in the serial call."""
    mod = MODULES["c", "hexapod"]
    x, u, p = random_args(mod, "unicycle", (64,))
    p[20, mod.PARAM_NAMES.index(first)] = -1.0
    p[50, mod.PARAM_NAMES.index(second)] = -1.0
    serial = outcome(mod.unicycle, [x, u, p], threads=1)
    assert serial == ("ValueError", f"p: {first} must be positive (M_RB of eq 11 is inverted)")
    assert outcome(mod.unicycle, [x, u, p], threads=4) == serial


def test_the_runs_are_called_from_several_threads():
    """``run_batch`` calls the C function once a run, the first run in the calling thread and
    the others in pool threads, with the run's state count and offset pointers (runs of
    8·ceil(n / (8·threads)) states, so that each starts where the serial loop's lanes do)."""
    mod = MODULES["c", "hexapod"]
    x, u, p = random_args(mod, "rhs", (100,))
    out = np.empty((100, 12))
    seen = []

    def spy(n, *args):
        seen.append((threading.get_ident(), n))
        return mod._lib.hexapod_rhs_batch(n, *args)

    ins = (_build.batched(x, (100,), (12,)), _build.batched(u, (100,), (24,)))
    ins += (_build.batched(p, (100,), (21,)),)
    assert _build.run_batch(mod._buf, spy, 100, 3, ins, ((out, 12),)) == 0
    assert sorted(n for _, n in seen) == [20, 40, 40]  # runs of 8·ceil(100 / 24) states
    assert len({t for t, _ in seen}) >= 2  # a pool thread may serve both of its runs
    assert threading.get_ident() in {t for t, _ in seen}
    assert np.array_equal(out, mod.rhs(x, u, p, threads=1))


def test_cffi_releases_the_gil_around_the_c_calls(tmp_path):
    """cffi's API mode wraps each call in Py_BEGIN_ALLOW_THREADS (what lets the pool threads
    run at once): the C that cffi writes for a model's declarations says so."""
    import cffi

    mod = MODULES["c", "hexapod"]
    ffi = cffi.FFI()
    ffi.cdef(mod._CDEF)
    ffi.set_source("_legdyn_gil_probe", '#include "hexapod.h"')
    path = tmp_path / "probe.c"
    ffi.emit_c_code(str(path))
    text = path.read_text()
    wrapper = text.index("_cffi_f_hexapod_rhs_batch(PyObject")  # what Python calls
    call = text.index("{ result = hexapod_rhs_batch(", wrapper)
    assert wrapper < text.rfind("Py_BEGIN_ALLOW_THREADS", 0, call)
    assert call < text.find("Py_END_ALLOW_THREADS", call) < text.index("return", call)


def test_the_default_thread_count_rule():
    cpus = _build._cpus()
    assert _build.threads_for(None, 999, 1000) == 1  # below one share
    assert _build.threads_for(None, 2000, 1000) == min(2, cpus)
    assert _build.threads_for(None, 10**7, 1000) == cpus  # never more than the CPUs
    assert _build.threads_for(8, 3, 1000) == 3  # at most one a state
    for bad in (0, -1, 2.0, True, "2"):
        with pytest.raises(ValueError, match="threads: expected a positive int"):
            _build.threads_for(bad, 100, 8)


def test_grain_of_the_quadruped_mass_matrix():
    """The default splits the quadruped mass matrix (2e5 operations a share) at its grain."""
    import inspect

    f = MODULES["c", "quadruped"].mass_matrix
    src = inspect.getsource(getattr(f, "__wrapped__", f))
    grain = int(src.split("_build.threads_for(threads, _build.count(batch), ")[1].split(")")[0])
    ops = int(src.split("Operations: ")[1].split(".")[0])
    assert grain % 8 == 0
    assert grain * ops >= 200_000 > (grain - 8) * ops
