"""The generated C sources on their own: strict compilation and a C test program."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
from conftest import STRICT_CFLAGS

ROOT = Path(__file__).resolve().parents[2]
GEN = ROOT / "generated" / "c"
STRICT = list(STRICT_CFLAGS)
CC = shutil.which("gcc") or shutil.which("cc")

pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")


@pytest.mark.parametrize("source", sorted(GEN.glob("*.c")), ids=lambda p: p.name)
def test_compiles_warning_free(source, tmp_path):
    """Each generated .c compiles with -std=c99 -Wall -Wextra -Wpedantic -Werror (DESIGN.md)."""
    res = subprocess.run(
        [CC, *STRICT, "-c", str(source), "-o", str(tmp_path / "x.o")],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr


def test_c_program_without_python(tmp_path):
    """tests/backends/c/test_hexapod.c links the generated C alone and checks known values at
    the model's real default parameters (written for it into hexapod_defaults.h)."""
    from generated.numpy import hexapod

    values = ", ".join(repr(float(v)) for v in hexapod.default_params())
    (tmp_path / "hexapod_defaults.h").write_text(
        f"static const double HEXAPOD_DEFAULTS[] = {{{values}}};\n"
    )
    exe = tmp_path / "test_hexapod"
    res = subprocess.run(
        [
            CC,
            *STRICT,
            f"-I{tmp_path}",
            f"-I{GEN}",
            str(ROOT / "tests/backends/c/test_hexapod.c"),
            str(GEN / "hexapod.c"),
            "-lm",
            "-o",
            str(exe),
        ],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "all checks passed" in run.stdout
