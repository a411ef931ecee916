"""Smoke test of the URDF rows of ``make bench``: ``bench/run.py --quick --only urdf``.

solo12 only, tiny repeat counts; the robot is derived into the benchmark cache if it is not
there yet (about a minute), its generated C compiled three ways (or taken from the cache), and
the harness's outputs checked against Pinocchio from Python at the timed state (and in the
harness too when its Pinocchio object is cached).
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
ALGORITHMS = ("rnea", "crba", "aba", "frame_jacobians")

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    for tool in ("gcc", "g++"):
        if shutil.which(tool) is None:
            pytest.skip(f"no {tool}")
    pytest.importorskip("pinocchio")
    from urdf_robots import example_robot

    try:
        example_robot("solo_description/robots/solo12.urdf")
    except FileNotFoundError as e:
        pytest.skip(str(e))
    out = tmp_path_factory.mktemp("bench")
    proc = subprocess.run(
        [sys.executable, str(RUN), "--quick", "--only", "urdf", "--out", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=1200,
    )
    assert proc.returncode == 0, proc.stderr[-6000:]
    rows = json.loads((out / "bench.json").read_text())
    raw = json.loads((out / "bench_raw.json").read_text())
    return out, {r["case"]: r for r in rows}, raw


def test_outputs_agree_with_pinocchio_at_the_timed_state(quick):
    _, by_case, raw = quick
    check = by_case["solo12_check"]
    assert check["met"] is True and 0 <= check["legdyn"] <= 1e-10, check
    solo = raw["urdf"]["solo12"]
    assert set(solo["python_check"]) == {"M", "tau", "ddq", "nle", "J"}
    assert all(0 <= v <= 1e-10 for v in solo["python_check"].values()), solo["python_check"]
    assert solo["harness"]["check_failed"] is False
    # the portable outputs really are solo12's: M is 18 x 18 and symmetric, J is 4 x 6 x 18
    M = solo["harness"]["outputs"]["M"]
    assert len(M) == 18 * 18 and len(solo["harness"]["outputs"]["J"]) == 4 * 6 * 18
    assert all(math.isclose(M[18 * i + j], M[18 * j + i]) for i in range(18) for j in range(18))


def test_every_algorithm_is_timed_with_its_floor(quick):
    _, by_case, raw = quick
    with_pin = raw["urdf"]["solo12"]["build"]["with_pinocchio"]
    for alg in ALGORITHMS:
        for flavour in ("c", "c_optimized"):
            r = by_case[f"solo12_{alg}_{flavour}"]
            assert isinstance(r["legdyn"], int | float) and math.isfinite(r["legdyn"]), r
            assert r["legdyn"] > 0 and r["ops"] > 0, r
            # the floor (sines and cosines + stores) is a part of the work, not more than it
            assert 0 < r["floor_ns"] and r["floor_sincos_ns"] > 0 and r["floor_store_ns"] > 0, r
            if with_pin:
                assert r["anchor_value"] > 0 and math.isclose(
                    r["ratio"], r["legdyn"] / r["anchor_value"]
                ), r
                lo, hi = r["ratio_ci95"]
                assert lo <= r["ratio_paired"] <= hi or math.isnan(lo), r
        assert by_case[f"solo12_{alg}_c"]["bound"] in (None, 0.15, 0.25, 0.18)


def test_ops_and_times_rows(quick):
    out, by_case, _ = quick
    ops = by_case["solo12_ops"]
    assert ops["legdyn"] == sum(ops["per_function"].values()) > 0
    assert ops["per_function"]["mass_matrix"] == by_case["solo12_crba_c"]["ops"]
    cold = by_case["solo12_derive_cold"]
    assert cold["legdyn"] > 0 and cold["cpu_s"] > 0, cold
    text = (out / "bench.md").read_text()
    for case in ("solo12_rnea_c", "solo12_crba_c_optimized", "solo12_check", "solo12_ops"):
        assert f"`{case}`" in text


def test_adam_rows(quick):
    _, by_case, raw = quick
    for case in ("solo12_crba_c_vs_adam", "solo12_nle_c_vs_adam"):
        r = by_case[case]
        assert r["bound"] == 0.5, r
        try:
            import adam  # noqa: F401
        except ImportError:
            assert r["legdyn"] is None and "adam" in r["note"], r
            continue
        # adam's compiled CasADi functions give the same M and bias force (1e-10) as ours
        chk = raw["urdf"]["solo12"]["harness"]["check"]["adam"]
        assert chk["status"] == 0
        assert chk["M_vs_portable"]["max_rel"] <= 1e-10
        assert chk["h_vs_portable_nle"]["max_rel"] <= 1e-10
        assert r["anchor_value"] > 0 and math.isclose(r["ratio"], r["legdyn"] / r["anchor_value"])


DERIVATIVE_BOUNDS = {"rnea_derivatives": 0.30, "aba_derivatives": 0.35}


def test_derivative_rows(quick):
    """The C rows of the derivatives: measured and checked against Pinocchio (1e-9) when the
    derivative build is in the bench cache, else (CI: a cold cache) rows that say --quick
    skipped them, their bounds kept."""
    _, by_case, raw = quick
    d = raw.get("urdf_derivatives", {}).get("solo12", {})
    for alg, bound in DERIVATIVE_BOUNDS.items():
        r, ro = by_case[f"solo12_{alg}_c"], by_case[f"solo12_{alg}_c_optimized"]
        assert r["bound"] == bound and r["bound_on"] == "ratio", r
        assert ro["bound"] is None, ro
        if "harness" not in d:
            for row in (r, ro):
                assert row["legdyn"] is None and "skipped in --quick" in row["note"], row
            continue
        check = by_case["solo12_derivatives_check"]
        assert check["met"] is True and 0 <= check["legdyn"] <= 1e-9, check
        assert d["harness"]["check_failed"] is False
        assert all(0 <= v <= 1e-9 for v in d["python_check"].values()), d["python_check"]
        # ∂a/∂τ = M⁻¹ is symmetric, 18 x 18
        Minv = d["harness"]["outputs"]["da_dtau"]
        assert len(Minv) == 18 * 18
        assert all(
            math.isclose(Minv[18 * i + j], Minv[18 * j + i], rel_tol=1e-9, abs_tol=1e-12)
            for i in range(18)
            for j in range(18)
        )
        for row in (r, ro):
            assert row["legdyn"] > 0 and row["ops"] > 0, row
            if d["build"]["with_pinocchio"]:
                assert row["anchor_value"] > 0
                assert math.isclose(row["ratio"], row["legdyn"] / row["anchor_value"]), row


def test_casadi_explicit_vs_ad_rows(quick):
    """CasADi's explicit forward_dynamics_derivatives against its AD of forward_dynamics: the
    same numbers (1e-9) and both timed, when the derivative model is in the bench cache."""
    _, by_case, raw = quick
    r = by_case["solo12_aba_derivatives_casadi_explicit_vs_ad"]
    info = raw.get("urdf_derivatives", {}).get("solo12", {}).get("casadi")
    if info is None:
        assert r["legdyn"] is None and "skipped in --quick" in r["note"], r
        return
    assert 0 <= r["agree_rel"] <= 1e-9, r
    assert r["legdyn"] > 0 and r["anchor_value"] > 0, r
    assert r["explicit_instructions"] > 0 and r["ad_instructions"] > 0, r
    assert math.isclose(r["ratio"], r["legdyn"] / r["anchor_value"]), r
