"""Monte Carlo of the hexapod's tripod gait under draws of mass, inertia and leg stiffness.

``python -m studies.monte_carlo [--draws N] [--workers K] [--scheduler ADDRESS]`` walks
``N`` hexapods at once for ``--duration`` seconds with the gait of ``studies.hexapod_gait``
(Buehler clock, speed and yaw-rate controllers, the 12-state ``rhs`` of the C backend with
fixed-step RK4), each with its own parameter vector, and reports the spread of the outcome
(distance walked, mean forward speed, final yaw, largest roll and pitch).

The draws are cut into chunks of ``--chunk`` states; each chunk is one batch of the C
backend's ``rhs`` (``out=`` into arrays reused over the walk, no allocation in the time loop).
``--workers 0`` runs every draw in this process as one batch (``threads=`` at its default);
``--workers K`` starts a ``dask.distributed.LocalCluster`` of K single-threaded worker
processes and maps the chunks over it (``Client.map`` with ``retries``: a chunk whose worker
dies is run again); ``--scheduler tcp://host:8786`` sends them to a running cluster instead
(docs/dask.md). Every worker imports ``generated.c.hexapod``, whose C is compiled once a
machine (cached by source hash). The states of a batch are independent and every reduction
runs along time within a state, so the outcome is the same to the last bit however the draws
are chunked or wherever they run.

Writes ``out/monte_carlo.png`` and ``out/monte_carlo.json`` (``draws``, ``workers``,
``wall_s``, the outcome's statistics under ``stats``).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from generated.c import hexapod as hx
from studies.hexapod_gait import RIGHT_SIDE, Gait, leg_clock

NAMES = hx.PARAM_NAMES
I_M, I_L0 = NAMES.index("m"), NAMES.index("l0_1")
I_G, I_K1 = NAMES.index("g"), NAMES.index("k_1")
INERTIA = [NAMES.index(n) for n in ("I_x", "I_y", "I_z")]
STIFFNESS = [NAMES.index(f"k_{k}") for k in range(1, 7)]
OUTCOMES = (
    "distance_m",
    "mean_speed_mps",
    "final_yaw_rad",
    "max_abs_roll_rad",
    "max_abs_pitch_rad",
)


@dataclass(frozen=True)
class Spread:
    """The draws' distributions (uniform, factors on the defaults of ``hexapod.PARAM_NAMES``).

    The body mass varies by ``mass`` either way (a payload, a battery); each principal inertia
    scales with the mass and varies by ``inertia`` on its own (where the payload sits); each
    leg's stiffness varies by ``stiffness`` on its own (compliant legs from one process).
    These ranges are this study's choice, not the paper's.
    """

    mass: float = 0.2
    inertia: float = 0.1
    stiffness: float = 0.25


def draw_params(draws: int, seed: int = 0, spread: Spread = Spread()) -> np.ndarray:
    """``(draws, NP)`` parameter vectors: the defaults with mass, inertia and stiffness drawn."""
    rng = np.random.default_rng(seed)
    p = np.tile(hx.default_params(), (draws, 1))
    mass = rng.uniform(1 - spread.mass, 1 + spread.mass, draws)
    p[:, I_M] *= mass
    p[:, INERTIA] *= mass[:, None] * rng.uniform(1 - spread.inertia, 1 + spread.inertia, (draws, 3))
    p[:, STIFFNESS] *= rng.uniform(1 - spread.stiffness, 1 + spread.stiffness, (draws, 6))
    return p


def standing_height(p: np.ndarray) -> np.ndarray:
    """Body height (z < 0, NED) at which a level tripod of leg 1's stiffness carries the
    weight, a state a row (``hexapod_gait.standing_height`` for a batch)."""
    return -(p[:, I_L0] - p[:, I_M] * p[:, I_G] / (3 * p[:, I_K1]))


def hip_torques(x: np.ndarray, stance: np.ndarray, p: np.ndarray, gait: Gait) -> np.ndarray:
    """``hexapod_gait.hip_torques`` for a batch of states ``x`` (n, 12) and parameters ``p``
    (n, NP), the same operations in the same order (so the same bits a state)."""
    force = p[:, I_M] * gait.speed_gain * (gait.speed - x[:, 6])
    per_leg = force / max(stance.sum(), 1.0)
    turn = np.clip(gait.yaw_gain * (gait.yaw_rate - x[:, 11]), -0.5, 0.5)[:, None]
    bias = np.where(RIGHT_SIDE == 1, 1 - turn, 1 + turn)
    return -per_leg[:, None] * p[:, I_L0, None] * bias * stance


class Walker:
    """RK4 of ``hexapod.rhs`` over a batch, into arrays allocated once (``out=``)."""

    def __init__(self, n: int, threads: int | None):
        self.threads = threads
        self.k = [np.empty((n, 12)) for _ in range(4)]
        self.tmp = np.empty((n, 12))
        self.acc = np.empty((n, 12))

    def step(self, x: np.ndarray, u: np.ndarray, p: np.ndarray, dt: float) -> None:
        """``x`` advanced by one RK4 step in place: ``x + dt/6 (k1 + 2 k2 + 2 k3 + k4)``,
        evaluated as ``hexapod_gait.rk4`` does (the same bits)."""
        k1, k2, k3, k4 = self.k
        tmp, acc, th = self.tmp, self.acc, self.threads
        hx.rhs(x, u, p, out=k1, threads=th)
        np.multiply(dt / 2, k1, out=tmp)
        np.add(x, tmp, out=tmp)
        hx.rhs(tmp, u, p, out=k2, threads=th)
        np.multiply(dt / 2, k2, out=tmp)
        np.add(x, tmp, out=tmp)
        hx.rhs(tmp, u, p, out=k3, threads=th)
        np.multiply(dt, k3, out=tmp)
        np.add(x, tmp, out=tmp)
        hx.rhs(tmp, u, p, out=k4, threads=th)
        np.multiply(2, k2, out=acc)
        np.add(k1, acc, out=acc)
        np.multiply(2, k3, out=tmp)
        np.add(acc, tmp, out=acc)
        np.add(acc, k4, out=acc)
        np.multiply(dt / 6, acc, out=acc)
        np.add(x, acc, out=x)


def walk(p: np.ndarray, gait: Gait, threads: int | None = 1) -> np.ndarray:
    """The outcomes (n, len(OUTCOMES)) of ``gait`` walked by each parameter vector of ``p``.

    Each row is what ``hexapod_gait.simulate`` gives for that row's parameters: the distance
    from the start, the mean forward speed u over the second half, the final yaw, and the
    largest |roll| and |pitch| on the way. ``threads`` goes to every ``rhs`` call.
    """
    p = np.ascontiguousarray(p, dtype=np.float64)
    n = len(p)
    steps = round(gait.duration / gait.dt)
    x = np.zeros((n, 12))
    x[:, 2] = standing_height(p)
    u = np.empty((n, 24))
    walker = Walker(n, threads)
    speed_sum = np.zeros(n)
    roll, pitch = np.zeros(n), np.zeros(n)
    for i in range(steps):
        phi, rate, stance = leg_clock(i * gait.dt, gait)
        u[:, 0:6], u[:, 6:12], u[:, 18:24] = phi, rate, stance
        u[:, 12:18] = hip_torques(x, stance, p, gait)
        np.maximum(roll, np.abs(x[:, 3]), out=roll)
        np.maximum(pitch, np.abs(x[:, 4]), out=pitch)
        if i >= steps // 2:
            speed_sum += x[:, 6]
        walker.step(x, u, p, gait.dt)
    return np.column_stack(
        [np.hypot(x[:, 0], x[:, 1]), speed_sum / (steps - steps // 2), x[:, 5], roll, pitch]
    )


def chunks(p: np.ndarray, size: int) -> list[np.ndarray]:
    """``p`` cut into consecutive pieces of ``size`` rows (the last may be shorter)."""
    if size < 1:
        raise ValueError(f"chunk: expected a positive number of draws, got {size}")
    return [p[k : k + size] for k in range(0, len(p), size)]


def sweep(p: np.ndarray, gait: Gait, client=None, chunk: int = 250, task=None, retries: int = 3):
    """The outcomes of every draw of ``p``: in this process (``client`` None, one batch), or
    chunk by chunk on a ``dask.distributed.Client`` (``task(chunk, gait)``, default ``walk``
    with one thread a worker, submitted with ``retries``), gathered in order."""
    if client is None:
        return walk(p, gait, threads=None)
    task = task or walk
    futures = client.map(task, chunks(p, chunk), gait=gait, retries=retries, pure=False)
    return np.concatenate(client.gather(futures))


def statistics(outcomes: np.ndarray) -> dict[str, dict[str, float]]:
    """Mean, standard deviation, extremes and the 5, 50 and 95 % quantiles of each outcome."""
    stats = {}
    for k, name in enumerate(OUTCOMES):
        v = outcomes[:, k]
        q05, q50, q95 = np.quantile(v, [0.05, 0.5, 0.95])
        stats[name] = {
            "mean": float(v.mean()),
            "std": float(v.std(ddof=1)) if len(v) > 1 else 0.0,
            "min": float(v.min()),
            "p05": float(q05),
            "p50": float(q50),
            "p95": float(q95),
            "max": float(v.max()),
        }
    return stats


def digest(outcomes: np.ndarray) -> str:
    """SHA-256 of the outcome array's bytes (equal digests: equal to the last bit)."""
    return hashlib.sha256(np.ascontiguousarray(outcomes).tobytes()).hexdigest()


def plot(p: np.ndarray, outcomes: np.ndarray, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    m0 = hx.default_params()[I_M]
    k0 = hx.default_params()[I_K1]
    fig, ax = plt.subplots(2, 2, figsize=(11, 8))
    ax[0, 0].hist(outcomes[:, 0], bins=40)
    ax[0, 0].set(xlabel="distance walked [m]", ylabel="draws", title="distance")
    ax[0, 1].hist(outcomes[:, 3], bins=40, alpha=0.7, label="max |roll|")
    ax[0, 1].hist(outcomes[:, 4], bins=40, alpha=0.7, label="max |pitch|")
    ax[0, 1].set(xlabel="[rad]", ylabel="draws", title="largest attitude excursion")
    ax[0, 1].legend()
    sc = ax[1, 0].scatter(
        p[:, I_M] / m0, outcomes[:, 1], c=p[:, STIFFNESS].mean(axis=1) / k0, s=6, cmap="viridis"
    )
    fig.colorbar(sc, ax=ax[1, 0], label="mean leg stiffness / default")
    ax[1, 0].set(xlabel="mass / default", ylabel="mean forward speed [m/s]")
    right = p[:, [STIFFNESS[k] for k in (0, 2, 4)]].mean(axis=1)
    left = p[:, [STIFFNESS[k] for k in (1, 3, 5)]].mean(axis=1)
    ax[1, 1].scatter((right - left) / k0, outcomes[:, 2], s=6)
    ax[1, 1].set(xlabel="(right - left) mean stiffness / default", ylabel="final yaw [rad]")
    fig.suptitle(f"hexapod tripod gait, {len(p)} draws of mass, inertia and leg stiffness")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def connect(workers: int, scheduler: str | None):
    """``(client, cluster)``: none for ``workers == 0`` without a scheduler; a client of the
    scheduler at ``scheduler``; else a LocalCluster of ``workers`` single-threaded processes
    (its HTTP server on a free port: the machine may be shared)."""
    if scheduler is None and workers == 0:
        return None, None
    from dask.distributed import Client, LocalCluster

    if scheduler is not None:
        return Client(scheduler), None
    cluster = LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0"
    )
    return Client(cluster), cluster


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--draws", type=int, default=2000)
    parser.add_argument("--workers", type=int, default=0, help="0: one process, no Dask")
    parser.add_argument("--scheduler", default=None, help="a running scheduler, tcp://host:8786")
    parser.add_argument("--chunk", type=int, default=250, help="draws a Dask task")
    parser.add_argument("--duration", type=float, default=2.0, help="walk per draw [s]")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("out"))
    args = parser.parse_args(argv)
    if args.draws < 1 or args.workers < 0:
        parser.error("--draws must be positive and --workers not negative")
    args.out.mkdir(parents=True, exist_ok=True)
    gait = Gait(duration=args.duration)
    p = draw_params(args.draws, args.seed)
    client, cluster = connect(args.workers, args.scheduler)
    try:
        workers = 0 if client is None else len(client.scheduler_info()["workers"])
        start = time.perf_counter()
        outcomes = sweep(p, gait, client, args.chunk)
        wall = time.perf_counter() - start
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    report = {
        "draws": args.draws,
        "workers": workers,
        "scheduler": args.scheduler or ("local" if workers else "none"),
        "wall_s": round(wall, 3),
        "chunk": args.chunk if workers else args.draws,
        "seed": args.seed,
        "gait": asdict(gait),
        "spread": asdict(Spread()),
        "outcome_sha256": digest(outcomes),
        "stats": statistics(outcomes),
    }
    (args.out / "monte_carlo.json").write_text(json.dumps(report, indent=2) + "\n")
    plot(p, outcomes, args.out / "monte_carlo.png")
    for name, s in report["stats"].items():
        print(
            f"{name:>18}: mean {s['mean']:.4f}  std {s['std']:.4f}  5-95 % "
            f"[{s['p05']:.4f}, {s['p95']:.4f}]"
        )
    print(f"{args.draws} draws on {workers or 'no'} Dask workers in {wall:.2f} s")
    print(f"wrote {args.out / 'monte_carlo.png'} and {args.out / 'monte_carlo.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
