"""Smoke test of the benchmark behind ``make bench``: ``bench/run.py --quick``.

Tiny sizes, no cold derive, no memory rows; the C harness is still compiled (or taken from its
cache) and run, and its M is checked against Pinocchio's crba (in the harness when the
Pinocchio object is cached, else from Python: see bench/run.py).
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
RUN = ROOT / "bench" / "run.py"

EXPECTED = (
    "quadruped_mass_matrix_c",
    "quadruped_mass_matrix_c_optimized",
    "quadruped_mass_matrix_c_batch",
    "hexapod_body_dynamics_python_call",
    "quadruped_mass_matrix_python_batch",
    "numpy_batch_vs_lambdify",
    "casadi_vs_sx",
    "casadi_compiled_vs_sx",
    "derive_cold",
    "derive_noop",
    "numpy_batch_peak_memory",
)
# Measured even in --quick (the timings of the generated code; anchors may be skipped).
MEASURED = (
    "quadruped_mass_matrix_c",
    "quadruped_mass_matrix_c_batch",
    "quadruped_mass_matrix_c_limit",
    "quadruped_rnea_c",
    "hexapod_body_dynamics_python_call",
    "quadruped_mass_matrix_python_batch",
    "numpy_batch_vs_lambdify",
    "casadi_vs_sx",
)
KEYS = ("case", "legdyn", "anchor", "anchor_value", "ratio", "unit", "ops", "bound")


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    for tool in ("gcc", "g++"):
        if shutil.which(tool) is None:
            pytest.skip(f"no {tool}")
    pytest.importorskip("pinocchio")
    out = tmp_path_factory.mktemp("bench")
    proc = subprocess.run(
        [sys.executable, str(RUN), "--quick", "--out", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-6000:]
    rows = json.loads((out / "bench.json").read_text())
    return out, {r["case"]: r for r in rows}, rows


def test_every_case_has_a_row(quick):
    _, by_case, rows = quick
    assert [r["case"] for r in rows[: len(EXPECTED)]] == list(EXPECTED)
    for r in rows:
        assert set(KEYS) <= set(r), r
    assert by_case["derive_cold"]["legdyn"] is None  # skipped in --quick
    assert by_case["numpy_batch_peak_memory"]["legdyn"] is None


def test_measured_timings_are_finite_and_positive(quick):
    _, by_case, _ = quick
    for case in MEASURED:
        r = by_case[case]
        assert isinstance(r["legdyn"], float) and math.isfinite(r["legdyn"]), r
        assert r["legdyn"] > 0, r
        if r["anchor_value"] is not None:
            assert math.isfinite(r["anchor_value"]) and r["anchor_value"] > 0, r
            assert math.isclose(r["ratio"], r["legdyn"] / r["anchor_value"]), r
    for r in by_case.values():  # whatever else was measured
        if r["unit"] in ("ns", "ns/state", "s") and r["legdyn"] is not None:
            assert math.isfinite(r["legdyn"]) and r["legdyn"] > 0, r
    ops = by_case["quadruped_mass_matrix_ops"]
    assert ops["legdyn"] == by_case["quadruped_mass_matrix_c"]["ops"] > 0


def test_harness_mass_matrix_agrees_with_pinocchio(quick):
    out, by_case, _ = quick
    check = by_case["quadruped_mass_matrix_check"]
    assert check["met"] is True and 0 <= check["legdyn"] <= 1e-9, check
    assert check["tau_rel"] <= 1e-9, check
    raw = json.loads((out / "bench_raw.json").read_text())
    assert raw["harness"]["check_failed"] is False
    if check["source"] == "harness":
        assert raw["harness"]["check"]["M_ours_vs_crba_local"]["max_rel"] <= 1e-9
        assert by_case["quadruped_mass_matrix_c"]["anchor_value"] > 0


def test_markdown_table(quick):
    out, by_case, _ = quick
    text = (out / "bench.md").read_text()
    assert "| case | legdyn | anchor |" in text and "| CPU |" in text
    for case in by_case:
        assert f"`{case}`" in text
