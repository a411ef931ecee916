"""Large C functions cut into parts (derive/codegen/c_parts.py) compute exactly what the whole
function computes.

The tripod model is rendered twice: as committed (its functions are below the parting size)
and with every function of more than 30 temporaries cut into parts of 40, which exercises the
trig table, input entries and earlier parts' values read by a part, outputs stored where
their temporary is computed, at a part's end and by the parent, and the reuse of ``w_``
slots. Both compile warning-free under the strict flags and, called through ctypes at random
states, return the same status and the same bits.
"""

from __future__ import annotations

import ctypes
import shutil
import subprocess

import numpy as np
import pytest
from conftest import STRICT_CFLAGS

import derive.codegen.c_parts as c_parts
from derive.codegen import c_backend
from derive.codegen.cse import lower
from derive.codegen.render import render
from derive.models import load

CC = shutil.which("gcc") or shutil.which("cc")
MODEL = "tripod_contact"
pytestmark = [pytest.mark.slow, pytest.mark.skipif(CC is None, reason="no C compiler")]


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    model = load(MODEL).build()
    lowered = tuple(lower(fn) for fn in model.functions)
    libs, sources = {}, {}
    for label, start, size in (("whole", None, None), ("parted", 30, 40)):
        folder = tmp_path_factory.mktemp(label)
        saved = c_parts.PARTS_FROM, c_parts.PART_TEMPS
        if start is not None:
            c_parts.PARTS_FROM, c_parts.PART_TEMPS = start, size
        try:
            spec = c_backend.module_spec(model, lowered)
            sources[label] = render("c/model.c.jinja", spec)
            (folder / f"{MODEL}.h").write_text(render("c/model.h.jinja", spec))
        finally:
            c_parts.PARTS_FROM, c_parts.PART_TEMPS = saved
        src = folder / f"{MODEL}.c"
        src.write_text(sources[label])
        lib = folder / f"lib{MODEL}.so"
        res = subprocess.run(
            [CC, *STRICT_CFLAGS, "-fPIC", "-shared", str(src), "-o", str(lib), "-lm"],
            capture_output=True,
            text=True,
        )
        assert res.returncode == 0, f"{label}: {res.stderr[-3000:]}"
        libs[label] = ctypes.CDLL(str(lib))
    return model, lowered, libs, sources


def _call(lib, symbol: str, fn, args: list[np.ndarray]) -> tuple[int, list[np.ndarray]]:
    outs = [np.full(o.size, np.nan) for o in fn.outputs]
    ptr = ctypes.POINTER(ctypes.c_double)
    f = getattr(lib, symbol)
    f.restype = ctypes.c_int
    status = f(*(a.ctypes.data_as(ptr) for a in args + outs))
    return status, outs


def test_large_functions_are_parted(built):
    """The parted rendering really parts every function above 30 temporaries (and the
    committed one none of them): the test below compares two different programs."""
    _, lowered, _, sources = built
    big = [fn for fn in lowered if len(fn.temps) > 30]
    assert len(big) >= 3
    for fn in big:
        symbol = f"{MODEL}_{fn.name}"
        n_parts = -(-len(fn.temps) // 40)
        assert f"{symbol}_part1(" in sources["parted"], fn.name
        assert f"{symbol}_part0(" not in sources["whole"], fn.name
        assert sources["parted"].count(f"static LEGDYN_NOINLINE void {symbol}_part") in (
            n_parts,
            n_parts - 1,
        ), fn.name


def test_parted_functions_give_the_same_bits(built):
    """At 40 random states (default parameters, and perturbed), each function of the parted
    build returns the status and the output bits of the whole one; each parted function is
    compared at ≥ 10 regular states (status 0)."""
    model, lowered, libs, _ = built
    rng = np.random.default_rng(20261216)
    p0 = np.array([float(p.default) for p in model.params])
    for fn in lowered:
        if len(fn.temps) <= 30:
            continue
        symbol = f"{MODEL}_{fn.name}"
        regular = 0
        for k in range(40):
            args = []
            for a in fn.inputs:
                if a.name == "p":
                    args.append(p0 * (1 + 0.05 * rng.standard_normal(p0.size) * (k % 2)))
                else:
                    args.append(0.4 * rng.standard_normal(a.size))
            s_whole, o_whole = _call(libs["whole"], symbol, fn, args)
            s_parted, o_parted = _call(libs["parted"], symbol, fn, args)
            assert s_whole == s_parted, (fn.name, k)
            if s_whole == 0:
                regular += 1
                for o, x, y in zip(fn.outputs, o_whole, o_parted, strict=True):
                    assert np.array_equal(x.view(np.uint64), y.view(np.uint64)), (fn.name, o.name)
        assert regular >= 10, (fn.name, regular)


def test_a_nan_input_gives_the_same_status(built):
    """A NaN in each input: the parted build's parent checks it before any part runs."""
    model, lowered, libs, _ = built
    p0 = np.array([float(p.default) for p in model.params])
    fn = max(lowered, key=lambda f: len(f.temps))
    symbol = f"{MODEL}_{fn.name}"
    for j in range(len(fn.inputs)):
        args = [p0.copy() if a.name == "p" else np.full(a.size, 0.1) for a in fn.inputs]
        args[j][0] = np.nan
        assert _call(libs["parted"], symbol, fn, args)[0] == j + 1
        assert _call(libs["whole"], symbol, fn, args)[0] == j + 1
