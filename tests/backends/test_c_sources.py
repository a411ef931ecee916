"""The generated C sources on their own: strict compilation and a C test program."""

from __future__ import annotations

import importlib
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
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
    the model's real default parameters (HEXAPOD_DEFAULT_PARAMS of the header, whose values
    test_header_params_are_the_numpy_defaults checks bit for bit)."""
    exe = tmp_path / "test_hexapod"
    res = subprocess.run(
        [
            CC,
            *STRICT,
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


MODELS = sorted(p.stem for p in GEN.glob("*.h"))


@pytest.mark.parametrize("model", MODELS)
def test_header_params_are_the_numpy_defaults(model, tmp_path):
    """<MODEL>_DEFAULT_PARAMS, read by the C compiler, is default_params() bit for bit, and
    <MODEL>_P_<NAME> is the index of <name> in PARAM_NAMES (printed as C99 hex floats)."""
    mod = importlib.import_module(f"generated.numpy.{model}")
    up = model.upper()
    lines = [
        f'#include "{model}.h"',
        "#include <stdio.h>",
        "int main(void) {",
        f"  const double p[{up}_NP] = {up}_DEFAULT_PARAMS;",
        f'  printf("%d\\n", {up}_NP);',
        f'  for (int i = 0; i < {up}_NP; ++i) printf("%a\\n", p[i]);',
        *(f'  printf("%d\\n", {up}_P_{n.upper()});' for n in mod.PARAM_NAMES),
        "  return 0;",
        "}",
    ]
    src = tmp_path / "params.c"
    src.write_text("\n".join(lines) + "\n")
    exe = tmp_path / "params"
    res = subprocess.run(
        [CC, *STRICT, f"-I{GEN}", str(src), "-o", str(exe)], capture_output=True, text=True
    )
    assert res.returncode == 0, res.stderr
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()
    n = len(mod.PARAM_NAMES)
    assert int(out[0]) == n
    got = np.array([float.fromhex(x) for x in out[1 : 1 + n]])
    np.testing.assert_array_equal(got, mod.default_params())  # exact: tolerance 0
    assert [int(x) for x in out[1 + n :]] == list(range(n))


@pytest.mark.parametrize("model", MODELS)
def test_header_op_counts_by_kind_add_up(model):
    """Each function's header comment gives its operations by kind; they sum to its count."""
    mod = importlib.import_module(f"generated.numpy.{model}")
    blocks = re.findall(r"/\*(.*?)\*/", (GEN / f"{model}.h").read_text(), re.S)
    found = []
    for block in blocks:
        text = re.sub(r"\s*\n\s*\*\s*", " ", block)
        kinds = re.search(r"Operations by kind: ([^.]*)\.", text)
        if kinds:
            found.append((re.search(r"Operations: (\d+)\.", text).group(1), kinds.group(1)))
    assert len(found) == len(mod.FUNCTIONS)
    for total, kinds in found:
        counts = {k: int(n) for n, k in (item.split() for item in kinds.split(", "))}
        assert list(counts) == ["add", "mul", "div", "neg", "pow", "call", "branch"]
        assert sum(counts.values()) == int(total)
