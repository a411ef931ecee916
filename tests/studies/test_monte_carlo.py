"""The Monte Carlo study: one process, a local Dask cluster and a worker that dies give the
same outcome to the last bit, and each draw is the one-state gait study's walk."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest

from studies import hexapod_gait as hg
from studies import monte_carlo as mc

GAIT = hg.Gait(duration=0.1)  # 200 RK4 steps: cheap, and the legs have switched tripods


def test_each_draw_walks_as_the_one_state_gait_study():
    """Row k of the batch walk is ``hexapod_gait.simulate`` with draw k's parameters, bit for
    bit (its state after the same number of steps: the last recorded row of a walk one step
    longer)."""
    p = mc.draw_params(3, seed=4)
    got = mc.walk(p, GAIT)
    for k in range(3):
        res = hg.simulate(hg.Gait(duration=GAIT.duration + GAIT.dt), p[k])
        x = res["x6"][-1]
        assert got[k, 0] == np.hypot(x[0], x[1])
        assert got[k, 2] == x[5]
        assert got[k, 3] == np.abs(res["x6"][:, 3]).max()


def test_the_draws_vary_what_they_say_and_nothing_else():
    p = mc.draw_params(500, seed=1)
    d = mc.hx.default_params()
    varied = [mc.I_M, *mc.INERTIA, *mc.STIFFNESS]
    fixed = [k for k in range(len(d)) if k not in varied]
    assert np.array_equal(p[:, fixed], np.broadcast_to(d[fixed], (500, len(fixed))))
    mass = p[:, mc.I_M] / d[mc.I_M]
    assert 0.8 <= mass.min() and mass.max() <= 1.2 and mass.std() > 0.1  # U(0.8, 1.2): 0.115
    k = p[:, mc.STIFFNESS] / d[mc.STIFFNESS]
    assert 0.75 <= k.min() and k.max() <= 1.25
    assert abs(np.corrcoef(k[:, 0], k[:, 1])[0, 1]) < 0.15  # legs drawn independently


def test_chunks_do_not_change_a_bit():
    p = mc.draw_params(20, seed=2)
    whole = mc.walk(p, GAIT, threads=None)
    pieces = np.concatenate([mc.walk(c, GAIT, threads=1) for c in mc.chunks(p, 7)])
    assert np.array_equal(whole, pieces)
    assert mc.digest(whole) == mc.digest(pieces)


def test_statistics_are_those_of_the_outcomes():
    rng = np.random.default_rng(0)
    out = rng.normal(size=(1000, len(mc.OUTCOMES)))
    stats = mc.statistics(out)
    assert set(stats) == set(mc.OUTCOMES)
    s = stats["distance_m"]
    assert s["mean"] == pytest.approx(out[:, 0].mean(), abs=1e-15)
    assert s["min"] <= s["p05"] <= s["p50"] <= s["p95"] <= s["max"]
    assert s["std"] == pytest.approx(out[:, 0].std(ddof=1), rel=1e-12)


@pytest.fixture(scope="module")
def client():
    """A LocalCluster of two worker processes with one thread each."""
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    )
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


@pytest.mark.slow
def test_a_local_cluster_gives_the_one_process_bits(client):
    p = mc.draw_params(24, seed=3)
    local = mc.sweep(p, GAIT)
    assert len(client.scheduler_info()["workers"]) == 2
    on_dask = mc.sweep(p, GAIT, client, chunk=5)  # 5 tasks over 2 workers, one short chunk
    assert np.array_equal(on_dask, local)
    pids = set(client.run(os.getpid).values())
    assert len(pids) == 2 and os.getpid() not in pids  # two processes, not this one


def walk_or_die(p, gait, marker: str):
    """``monte_carlo.walk``, but the first task to run kills its worker process (it creates
    ``marker`` with its pid, then exits hard, as a crash or an OOM kill would)."""
    try:
        fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return mc.walk(p, gait)
    os.write(fd, str(os.getpid()).encode())
    os.close(fd)
    os._exit(1)


@pytest.mark.slow
def test_a_worker_killed_mid_sweep_changes_nothing(client, tmp_path):
    import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # ship walk_or_die by value
    p = mc.draw_params(24, seed=3)
    local = mc.sweep(p, GAIT)
    marker = tmp_path / "killed"
    before = set(client.run(os.getpid).values())

    def task(chunk, gait):
        return walk_or_die(chunk, gait, str(marker))

    on_dask = mc.sweep(p, GAIT, client, chunk=5, task=task)
    assert marker.exists()
    killed = int(marker.read_text())
    assert killed in before  # one of the workers ran the task and died
    client.wait_for_workers(2, timeout=60)
    assert killed not in set(client.run(os.getpid).values())  # the nanny started a new one
    assert np.array_equal(on_dask, local)


def test_the_command_writes_its_figure_and_json(tmp_path, capsys):
    assert (
        mc.main(["--draws", "12", "--workers", "0", "--duration", "0.05", "--out", str(tmp_path)])
        == 0
    )
    report = json.loads((tmp_path / "monte_carlo.json").read_text())
    assert report["draws"] == 12 and report["workers"] == 0 and report["wall_s"] > 0
    assert set(report["stats"]) == set(mc.OUTCOMES)
    outcomes = mc.walk(mc.draw_params(12, 0), hg.Gait(duration=0.05), threads=None)
    assert report["outcome_sha256"] == mc.digest(outcomes)
    assert report["stats"]["distance_m"]["mean"] == float(outcomes[:, 0].mean())
    assert Path(tmp_path / "monte_carlo.png").stat().st_size > 10_000
    assert "12 draws on no Dask workers" in capsys.readouterr().out


@pytest.mark.slow
def test_the_command_on_two_workers_gives_the_one_process_digest(tmp_path):
    args = ["--draws", "12", "--duration", "0.05", "--chunk", "4"]
    assert mc.main([*args, "--workers", "0", "--out", str(tmp_path / "one")]) == 0
    assert mc.main([*args, "--workers", "2", "--out", str(tmp_path / "two")]) == 0
    one = json.loads((tmp_path / "one" / "monte_carlo.json").read_text())
    two = json.loads((tmp_path / "two" / "monte_carlo.json").read_text())
    assert two["workers"] == 2 and two["scheduler"] == "local"
    assert two["outcome_sha256"] == one["outcome_sha256"]
    assert two["stats"] == one["stats"]
