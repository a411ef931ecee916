"""Speed of the generated hexapod functions (``make bench``): figures printed, never asserted."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from generated.c import hexapod as hx_c
from generated.numpy import hexapod as hx_np

ROOT = Path(__file__).resolve().parents[1]
P = hx_np.default_params()
ETA = np.array([0.1, 0.2, -0.15, 0.05, -0.03, 0.4])
NU = np.array([0.3, 0.01, 0.0, 0.02, -0.01, 0.1])
TAU = np.array([1.0, 0.0, -60.0, 0.1, 0.2, 0.3])


@pytest.mark.parametrize("module", [hx_c, hx_np], ids=["c", "numpy"])
def test_body_dynamics_single_call(benchmark, module):
    benchmark(module.body_dynamics, ETA, NU, TAU, P)


@pytest.mark.parametrize("module", [hx_c, hx_np], ids=["c", "numpy"])
def test_rhs_batch_10k(benchmark, module):
    rng = np.random.default_rng(0)
    x = np.concatenate([np.tile(ETA, (10_000, 1)), rng.uniform(-0.1, 0.1, (10_000, 6))], axis=1)
    u = np.zeros((10_000, 24))
    benchmark(module.rhs, x, u, P)


def test_body_dynamics_in_c_alone(tmp_path):
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        pytest.skip("no C compiler")
    exe = tmp_path / "bench"
    gen = ROOT / "generated" / "c"
    subprocess.run(
        [
            cc,
            "-std=c99",
            "-O2",
            f"-I{gen}",
            str(ROOT / "bench/bench_body_dynamics.c"),
            str(gen / "hexapod.c"),
            "-lm",
            "-o",
            str(exe),
        ],
        check=True,
    )
    print("\n" + subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout)
