"""The solo12 squat study (studies/solo12_squat.py): IPOPT converges on the generated CasADi
functions, SX and compiled; the C backend confirms the optimum; an infeasible request reports
its status.

Slow: it derives solo12 from the installed example-robot-data when the cache is cold (about
30 s, plus the C and CasADi compiles), then solves with 10 intervals. Tolerances: torques and
base rows 1e-6 N m (N for the force rows), feet 1 mm, as the study's check.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

KNOTS = 10
KEYS = (
    "solver_status",
    "iterations",
    "solve_time_s",
    "max_torque_residual_Nm",
    "max_foot_drift_m",
)

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    from derive.urdf.examples import SOLO12, example_robot

    try:
        example_robot(SOLO12)
    except FileNotFoundError as e:
        pytest.skip(str(e))
    from studies import solo12_squat as sq

    out = tmp_path_factory.mktemp("solo12_squat")
    report = sq.run(sq.Squat(knots=KNOTS), out, infeasible_scale=1e-4)
    return sq, out, report


def test_ipopt_converges_sx_and_compiled(study):
    _, _, rep = study
    assert rep["solver_status"] == "Solve_Succeeded"
    assert rep["compiled"]["solver_status"] == "Solve_Succeeded"
    assert rep["iterations"] > 0 and rep["compiled"]["iterations"] > 0
    # the same problem through the two paths: the same optimum to well below the check's 1e-6
    assert rep["sx_vs_compiled_max_torque_diff_Nm"] <= 1e-8


@pytest.mark.parametrize("run", ["sx", "compiled"])
def test_c_backend_confirms_the_optimum(study, run):
    _, _, rep = study
    r = rep if run == "sx" else rep["compiled"]
    assert r["max_torque_residual_Nm"] <= 1e-6
    assert r["max_base_residual"] <= 1e-6
    assert r["max_foot_drift_m"] <= 1e-3


def test_torques_within_the_urdf_limits_and_heights_reached(study):
    _, _, rep = study
    peak = np.array([rep["peak_torque_Nm"][j] for j in rep["joint_names"]])
    assert np.all(peak <= np.array(rep["effort_limit_Nm"]) * (1 + 1e-9))
    # the knees carry the body: their static torque in the crouch is 0.78 N m
    assert 0.5 < max(peak) < 5.0
    assert rep["static_knee_torque_in_crouch_Nm"] == pytest.approx(0.78, abs=0.01)
    h = rep["base_height_m"]
    assert h["start"] == pytest.approx(0.18, abs=1e-9)
    assert h["mid"] == pytest.approx(0.27, abs=1e-9)
    assert h["end"] == pytest.approx(0.18, abs=1e-9)
    assert h["max"] <= 0.27 + 1e-7
    assert rep["min_normal_force_N"] >= -1e-9
    assert rep["max_friction_ratio"] <= 0.8 + 1e-7


def test_infeasible_request_reports_its_status(study):
    _, _, rep = study
    bad = rep["infeasible"]
    assert bad["torque_limit_Nm"] == pytest.approx(0.1)
    assert not bad["success"]
    assert bad["solver_status"] not in ("Solve_Succeeded", "Solved_To_Acceptable_Level")


def test_outputs_and_cache_reuse(study):
    sq, out, rep = study
    data = json.loads((out / "solo12_squat.json").read_text())
    for key in KEYS:
        assert key in data and key in data["compiled"], key
    assert data["knots"] == KNOTS
    assert data["dt_s"] == pytest.approx(1.0 / KNOTS)
    assert (out / "solo12_squat.png").stat().st_size > 10_000
    again = sq.load_solo12()
    assert again.cached and again.folder == Path(rep["derivation_folder"])
