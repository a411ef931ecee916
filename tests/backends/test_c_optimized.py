"""The optimised C flavour (``-DLEGDYN_OPTIMIZED``) against libm and against the portable build.

- its vectorised sin/cos stays within 2 ulp of libm over the documented range (and is libm's
  own result beyond it), for several compilers' flag sets;
- every generated source compiles warning-free in that flavour;
- every function of every model, one state, AoS ``_batch`` and SoA ``_batch_soa``, gives the
  portable build's numbers to 1e-13 relative (of the output's largest entry), and the same
  status at the same state when a batch holds a non-finite state.

The optimised build is loaded in a child process (``LEGDYN_CFLAGS`` is read at import), which
writes its results to an ``.npz`` that this process compares with its own portable build.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import STRICT_CFLAGS

ROOT = Path(__file__).resolve().parents[2]
GEN = ROOT / "generated" / "c"
CC = shutil.which("gcc") or shutil.which("cc")
MODELS = ("hexapod", "quadruped", "tripod_contact")
N_STATES = 13  # not a multiple of 4 or 8: lanes and the scalar remainder both run
ULP_BOUND = 2.0
REL = 1e-13

pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")

FLAG_SETS = {
    "c99-O2": ["-std=c99", "-O2"],
    "c99-O3-native": ["-std=c99", "-O3", "-march=native"],
    "gnu99-O3-native-fma": ["-std=gnu99", "-O3", "-march=native"],  # contracts to FMA
    "c99-O0": ["-std=c99", "-O0"],
}


@pytest.mark.parametrize("flags", list(FLAG_SETS.values()), ids=list(FLAG_SETS))
def test_sincos_within_two_ulp_of_libm(flags, tmp_path):
    """tests/backends/c/sincos_ulp.c: 1.3e6 angles (uniform up to the range, next to k pi/4, tiny,
    signed zero) within 2 ulp; beyond the range the results are libm's, bit for bit."""
    exe = tmp_path / "ulp"
    build = subprocess.run(
        [
            CC,
            *flags,
            "-DLEGDYN_OPTIMIZED",
            f"-I{GEN}",
            str(ROOT / "tests/backends/c/sincos_ulp.c"),
            "-lm",
            "-o",
            str(exe),
        ],
        capture_output=True,
        text=True,
    )
    assert build.returncode == 0, build.stderr
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout
    m = re.fullmatch(
        r"samples (\d+) sin_max_ulp ([\d.]+) cos_max_ulp ([\d.]+) beyond_equal (\d)\n", out
    )
    assert m, out
    assert int(m.group(1)) > 1_000_000
    assert float(m.group(2)) <= ULP_BOUND, out
    assert float(m.group(3)) <= ULP_BOUND, out
    assert m.group(4) == "1", out


@pytest.mark.parametrize(
    ("model", "arch"),
    [(m, []) for m in MODELS] + [("hexapod", ["-march=native"])],
    ids=[*MODELS, "hexapod-native"],
)
def test_optimized_flavour_compiles_warning_free(model, arch, tmp_path):
    """-std=c99 -Wall -Wextra -Wpedantic -Werror holds in the optimised flavour too (with
    vectors of the machine's width under -march=native; the quadruped's 20 s compile is
    done once, generic)."""
    res = subprocess.run(
        [
            CC,
            *STRICT_CFLAGS,
            *arch,
            "-DLEGDYN_OPTIMIZED",
            "-c",
            str(GEN / f"{model}.c"),
            "-o",
            str(tmp_path / "x.o"),
        ],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr


def test_portable_source_has_no_vector_code_outside_the_macro():
    """The default build is portable C99: vector types appear only in blocks that need
    LEGDYN_SIMD (``#ifdef LEGDYN_SIMD`` or ``#if defined(LEGDYN_SIMD) && ...``)."""
    for model in MODELS:
        text = (GEN / f"{model}.c").read_text(encoding="utf-8")
        depth, inside = 0, False
        for line in text.splitlines():
            if not inside and line.startswith(("#ifdef", "#if ")) and "LEGDYN_SIMD" in line:
                depth, inside = 1, True
            elif inside and line.startswith("#if"):
                depth += 1
            elif inside and line.startswith("#endif"):
                depth -= 1
                inside = depth > 0
            elif not inside:
                assert "legdyn_vd" not in line, f"{model}.c: {line}"


# The child: evaluate every function in the flavour it was built with (LEGDYN_CFLAGS).
CHILD = r"""
import sys, importlib
import numpy as np
sys.path.insert(0, sys.argv[1])
inputs = dict(np.load(sys.argv[2]))
out = {}
for model in sys.argv[4].split(","):
    mod = importlib.import_module(f"generated.c.{model}")
    ffi, lib = mod._ffi, mod._lib
    for name, info in mod.FUNCTIONS.items():
        key = f"{model}.{name}"
        args = [inputs[f"{key}.{a}"] for a, _ in info["inputs"]]
        sym = f"{model}_{name}"
        n = args[0].shape[0]
        # one state per call
        for s in range(n):
            res = [np.full(shape, np.nan) for _, shape in info["outputs"]]
            st = getattr(lib, sym)(*[ffi.from_buffer("double[]", np.ascontiguousarray(a[s]))
                                     for a in args],
                                   *[ffi.from_buffer("double[]", r) for r in res])
            out[f"{key}.one.{s}.status"] = np.array(st)
            for (o, _), r in zip(info["outputs"], res):
                out[f"{key}.one.{s}.{o}"] = r
        # AoS batch, every input per state
        res = [np.full((n, *shape), np.nan) for _, shape in info["outputs"]]
        flat = [np.ascontiguousarray(a.reshape(n, -1)) for a in args]
        cargs = []
        for a in flat:
            cargs += [ffi.from_buffer("double[]", a), a.shape[1]]
        st = getattr(lib, sym + "_batch")(n, *cargs, *[ffi.from_buffer("double[]", r) for r in res])
        out[f"{key}.aos.status"] = np.array(st)
        for (o, _), r in zip(info["outputs"], res):
            out[f"{key}.aos.{o}"] = r
        # SoA batch: the last input (the parameters) shared, ld = 0
        res = [np.full((int(np.prod(shape)), n), np.nan) for _, shape in info["outputs"]]
        cargs = []
        for (a_name, _), a in zip(info["inputs"], flat):
            if a_name == "p":
                cargs += [ffi.from_buffer("double[]", np.ascontiguousarray(a[0])), 0]
            else:
                t = np.ascontiguousarray(a.T)
                cargs += [ffi.from_buffer("double[]", t), n]
        st = getattr(lib, sym + "_batch_soa")(n, *cargs,
                                             *[ffi.from_buffer("double[]", r) for r in res])
        out[f"{key}.soa.status"] = np.array(st)
        for (o, _), r in zip(info["outputs"], res):
            out[f"{key}.soa.{o}"] = r
np.savez(sys.argv[3], **out)
"""


def _inputs(bad_state: int | None) -> dict[str, np.ndarray]:
    """Random states for every function; the parameters near their defaults, shared by all
    states (so the SoA call may share them); optionally one state with a NaN."""
    rng = np.random.default_rng(20261213)
    data = {}
    for model in MODELS:
        mod = __import__(f"generated.c.{model}", fromlist=["FUNCTIONS"])
        p = mod.default_params() * (1 + 0.05 * rng.uniform(-1, 1, len(mod.PARAM_NAMES)))
        for name, info in mod.FUNCTIONS.items():
            for j, (a, shape) in enumerate(info["inputs"]):
                if a == "p":
                    x = np.broadcast_to(p, (N_STATES, *shape)).copy()
                else:
                    x = rng.uniform(-1.2, 1.2, (N_STATES, *shape))
                    if bad_state is not None and j == 0:  # (functions of p alone: none)
                        x[bad_state].flat[0] = np.nan
                data[f"{model}.{name}.{a}"] = x
    return data


def _run_child(tmp_path: Path, inputs: dict, flags: str, tag: str) -> dict:
    src = tmp_path / f"in_{tag}.npz"
    dst = tmp_path / f"out_{tag}.npz"
    np.savez(src, **inputs)
    env = dict(os.environ, LEGDYN_CFLAGS=flags)
    res = subprocess.run(
        [sys.executable, "-c", CHILD, str(ROOT), str(src), str(dst), ",".join(MODELS)],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
    )
    assert res.returncode == 0, res.stderr[-3000:]
    return dict(np.load(dst))


@pytest.fixture(scope="module")
def flavours(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("flavours")
    base = os.environ.get("LEGDYN_CFLAGS", "")
    good, bad = _inputs(None), _inputs(5)
    return {
        "portable": (_run_child(tmp, good, base, "pg"), _run_child(tmp, bad, base, "pb")),
        "optimized": (
            _run_child(tmp, good, f"{base} -DLEGDYN_OPTIMIZED -O3 -march=native", "og"),
            _run_child(tmp, bad, f"{base} -DLEGDYN_OPTIMIZED -O3 -march=native", "ob"),
        ),
    }


def _close(a: np.ndarray, b: np.ndarray) -> bool:
    fa, fb = np.isfinite(a), np.isfinite(b)
    if not np.array_equal(fa, fb):
        return False
    scale = max(float(np.max(np.abs(b[fb]), initial=0.0)), 1e-300)
    return bool(np.all(np.abs(a[fa] - b[fb]) <= REL * scale))


@pytest.mark.parametrize("model", MODELS)
def test_flavours_agree_on_every_function(flavours, model):
    """One state, AoS and SoA batches: optimised = portable to 1e-13 relative, same status."""
    port, opt = flavours["portable"][0], flavours["optimized"][0]
    keys = [k for k in port if k.startswith(f"{model}.")]
    assert keys and set(keys) == {k for k in opt if k.startswith(f"{model}.")}
    bad = [k for k in keys if not _close(opt[k], port[k])]
    assert not bad, bad[:10]


def test_optimized_flavour_is_really_built(flavours):
    """The optimised child did build the other flavour: its vectorised sin/cos is not libm
    bit for bit, so some trigonometric outputs differ in the last bits (within REL above)."""
    port, opt = flavours["portable"][0], flavours["optimized"][0]
    assert any(not np.array_equal(port[k], opt[k]) for k in port)


@pytest.mark.parametrize("model", MODELS)
def test_batches_equal_one_state_calls(flavours, model):
    """In each flavour, the AoS and SoA batches reproduce the one-state calls state by state
    (the lanes are the same program as the scalar function)."""
    for res, _ in flavours.values():
        mod = __import__(f"generated.c.{model}", fromlist=["FUNCTIONS"])
        for name, info in mod.FUNCTIONS.items():
            key = f"{model}.{name}"
            for o, shape in info["outputs"]:
                one = np.stack([res[f"{key}.one.{s}.{o}"] for s in range(N_STATES)])
                aos = res[f"{key}.aos.{o}"]
                soa = res[f"{key}.soa.{o}"].T.reshape(N_STATES, *shape)
                if int(res[f"{key}.aos.status"]) == 0:
                    assert _close(aos, one), (key, o)
                if int(res[f"{key}.soa.status"]) == 0:
                    assert _close(soa, one), (key, o)


@pytest.mark.parametrize("model", MODELS)
def test_non_finite_state_stops_both_batches_alike(flavours, model):
    """A NaN in state 5 of the first input: every batch returns status 1, and the five
    states before it are written, in both flavours and both layouts."""
    mod = __import__(f"generated.c.{model}", fromlist=["FUNCTIONS"])
    for res in (flavours["portable"][1], flavours["optimized"][1]):
        for name, info in mod.FUNCTIONS.items():
            if len(info["inputs"]) < 2:  # only the (shared, finite) parameters
                continue
            key = f"{model}.{name}"
            assert int(res[f"{key}.one.5.status"]) == 1, key
            for layout in ("aos", "soa"):
                assert int(res[f"{key}.{layout}.status"]) == 1, (key, layout)
            for o, _ in info["outputs"]:
                one = np.stack([res[f"{key}.one.{s}.{o}"] for s in range(5)])
                assert _close(res[f"{key}.aos.{o}"][:5], one), (key, o)
                soa = res[f"{key}.soa.{o}"].T[:5].reshape(one.shape)
                assert _close(soa, one), (key, o)
