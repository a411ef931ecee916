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


@pytest.mark.skipif(_libasan() is None, reason="gcc's libasan is not installed")
def test_c_backend_clean_under_asan_and_ubsan(tmp_path):
    """Every C function of every model, single, batched (0, 1, 257, 3×5 states) and with NaN,
    built with -fsanitize=address,undefined (any report aborts the run) agrees with NumPy."""
    env = {
        **os.environ,
        "LEGDYN_CACHE": str(tmp_path / "cache"),
        "LEGDYN_CFLAGS": "-fsanitize=address,undefined -fno-sanitize-recover=undefined "
        "-fno-omit-frame-pointer",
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
