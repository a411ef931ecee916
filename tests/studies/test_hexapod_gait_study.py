"""The hexapod gait study (studies/hexapod_gait.py) on a short run: what it must show."""

from __future__ import annotations

import numpy as np

from studies import hexapod_gait as hg


def test_gait_study_heading_matches_and_side_slip_is_the_eq17_gap():
    """2 s of tripod walking: the unicycle fed with the 6-DOF robot's own F_x, τ_z has the same
    heading (I_z ṙ = τ_z in both while p, q ≈ 0; tol 1e-3 rad), while the 6-DOF body slips
    sideways as v̇ = -u r with no lateral leg force (eq 15b): v(T) = -∫ u r dt within 5 %."""
    res = hg.simulate(hg.Gait(duration=2.0))
    x6, uni, t = res["x6"], res["uni"], res["t"]
    assert np.abs(x6[:, 5] - uni[:, 2]).max() < 1e-3
    assert np.abs(x6[:, 3:5]).max() < 0.02  # roll and pitch stay small, as §2.3 assumes
    assert x6[-1, 0] > 0.2  # it walks forward
    slip = -np.trapezoid(x6[:, 6] * x6[:, 11], t)
    assert abs(slip) > 1e-3
    assert abs(x6[-1, 7] - slip) < 0.05 * abs(slip)
    # every stance phase has exactly one tripod down
    assert set(map(tuple, res["stance"].astype(int))) == {(1, 0, 0, 1, 1, 0), (0, 1, 1, 0, 0, 1)}
