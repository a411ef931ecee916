"""The C backend under AddressSanitizer and UndefinedBehaviorSanitizer (gcc's runtimes)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _libasan() -> str | None:
    cc = shutil.which("gcc")
    if cc is None:
        return None
    path = subprocess.run(
        [cc, "-print-file-name=libasan.so"], capture_output=True, text=True
    ).stdout.strip()
    return path if os.path.isabs(path) and os.path.exists(path) else None


@pytest.mark.slow
@pytest.mark.skipif(_libasan() is None, reason="gcc's libasan is not installed")
@pytest.mark.parametrize("flavour", ["portable", "optimized"])
def test_c_backend_clean_under_asan_and_ubsan(tmp_path, flavour):
    """Every C function of every model, single, batched (0, 1, 257, 3×5 states), through the
    SoA entry points and with NaN, built with -fsanitize=address,undefined (any report aborts
    the run), in the portable and the optimised (-DLEGDYN_OPTIMIZED) flavour, agrees with
    NumPy; and every library the run loaded was really instrumented (it references the ASan
    and UBSan runtimes)."""
    extra = " -DLEGDYN_OPTIMIZED" if flavour == "optimized" else ""
    env = {
        **os.environ,
        "LEGDYN_CACHE": str(tmp_path / "cache"),
        # -g1 (line tables, no variable locations) after cffi's -g: with full debug information
        # the assembler took 24 GB on the quadruped's derivative functions under the
        # sanitizers (killed by the OOM killer); -g1 builds it in 446 MB, reports keep lines
        "LEGDYN_CFLAGS": "-fsanitize=address,undefined -fno-sanitize-recover=undefined "
        "-fno-omit-frame-pointer -g1" + extra,
        "LD_PRELOAD": _libasan(),
        "ASAN_OPTIONS": "detect_leaks=0:abort_on_error=1",
    }
    res = subprocess.run(
        [sys.executable, str(ROOT / "tests/backends/sanitized_calls.py")],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-4000:]
    assert "all agree with NumPy" in res.stdout
    assert "runtime error" not in res.stderr and "AddressSanitizer" not in res.stderr
    built = sorted((tmp_path / "cache").rglob("_legdyn_*.so"))
    models = {p.name.split("_")[2] for p in built}
    assert {"hexapod", "quadruped", "tripod"} <= models, [p.name for p in built]
    for lib in built:
        data = lib.read_bytes()
        assert b"__asan_report_" in data and b"__ubsan_handle_" in data, (
            f"{lib.name}: not instrumented"
        )
