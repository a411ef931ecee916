"""The benchmark behind ``make bench``: legdyn's generated code against an anchor, in one run.

    python bench/run.py [--quick] [--out out]

writes ``<out>/bench.json`` (a list of rows ``{"case", "legdyn", "anchor", "anchor_value",
"ratio", "unit", "ops", "bound", ...}``, ratio = legdyn / anchor_value, both measured in this
run), ``<out>/bench.md`` (the same as a table, with the machine) and ``<out>/bench_raw.json``
(every repeat, the harness's own output, the build). Figures are reported, never asserted; the
exit status is 1 only when something could not be measured or the two sides of a comparison
disagreed (then the C timing is not run at all).

Cases:

- C, one binary (bench/cbuild.py): the generated portable C99 quadruped mass matrix,
  inverse dynamics and batch vs Pinocchio's crba / rnea (header-only, C++), all -O3
  -march=native, interleaved repeats, medians; first checked state by state (M and tau agree to
  1e-9 relative or nothing is timed). Beside it the "limit", an estimate: 16 sin/cos pairs
  plus 484 stores by ``memset`` (the cheapest stores), each timed apart.
- Python: one call of the C hexapod body dynamics through its wrapper vs the bare cffi call,
  with the wrapper's cffi path and the C function alone from a C loop; the quadruped mass
  matrix on 1e5 states (one batched call) vs 1e5 calls of ``pin.crba``; the same batch into a
  reused ``out=`` vs a loop of ``pin.crba`` storing each M into the same kind of array, and
  vs filling that array (the memory-write floor); two threads against one at 1e3 states.
- NumPy backend on 1e5 states vs ``sympy.lambdify(..., cse=True)`` of the same expressions
  (hexapod rhs), and vs lambdify without CSE.

Rows with paired repeats (both sides timed in the same repeat) give ``ratio_ci95``, a 95 %
confidence interval of the ratio (Student's t on the log of the per-repeat ratios).
- CasADi: the generated Function vs a plain SX Function of the same graph, and its compiled
  form (``mass_matrix.compiled()``, CasADi's C as ``casadi.external``) vs the same; the
  evaluation alone through ``casadi.FunctionBuffer``; CasADi's C in one C program built -fPIC
  with vs without -fno-semantic-interposition and without -fPIC. ``--quick`` only loads the
  compiled libraries from the cache (compiling them takes about 30 s).
- ``python -m derive`` cold (``--no-cache``) and no-op (cached), into a temporary folder.
- Peak memory of a 1e6-state mass-matrix batch (NumPy and C), in a capped subprocess.
- Operation counts, from the generated headers.
- URDF robots (bench/urdf.py): solo12 and a1 of example-robot-data, derived at bench time into
  the cache, their generated C (portable, -DLEGDYN_OPTIMIZED, -O2) against Pinocchio's rnea,
  crba, aba and frame Jacobians in one binary (bench/urdf_harness.cpp), checked to 1e-10 at
  the timed state first; their cold derive and C compile times and operation counts; and the
  same robots derived with their derivatives: the C of inverse_dynamics_derivatives and
  forward_dynamics_derivatives against computeRNEADerivatives / computeABADerivatives (checked
  to 1e-9), and CasADi's explicit forward_dynamics_derivatives against its AD of
  forward_dynamics (in ``--quick`` only from the cache).

``--quick`` (the smoke test): tiny repeat counts and sizes, no cold derive, no memory rows, and
the Pinocchio side of the C harness only if its object is already cached (it takes about 90 s
to compile, over the 60 s a quick run may spend; a full run caches it): then M is checked
against ``pin.crba`` from Python instead. The URDF rows in ``--quick``: solo12 only, its
derivation reused from the cache when there is one (else derived, about a minute), the
Pinocchio side only if cached (the outputs are checked against Pinocchio from Python in any
case). ``--reuse-derived`` reuses cached derivations in a full run too (their cold times are
then those measured when they were made, and the row says so).
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import timeit
import traceback
from pathlib import Path

BENCH = Path(__file__).resolve().parent
ROOT = BENCH.parent
for _p in (str(BENCH), str(ROOT), str(ROOT / "tests")):
    if _p not in sys.path:
        sys.path.insert(0, _p)

import cbuild  # noqa: E402
import numpy as np  # noqa: E402
import urdf as urdf_bench  # noqa: E402

PY = sys.executable
TOLERANCE = 1e-9

# The rows every run writes, in this order (more may follow).
CASES = (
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
    "quadruped_mass_matrix_python_batch_out",
    "quadruped_mass_matrix_python_batch_out_vs_write_floor",
    "quadruped_mass_matrix_c_batch_threads_speedup",
)

# Hexapod state of bench/test_bench_hexapod.py.
ETA = np.array([0.1, 0.2, -0.15, 0.05, -0.03, 0.4])
NU = np.array([0.3, 0.01, 0.0, 0.02, -0.01, 0.1])
TAU = np.array([1.0, 0.0, -60.0, 0.1, 0.2, 0.3])


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


# ---------------------------------------------------------------------------------------------
# rows


def make_row(
    case: str,
    legdyn: float | None,
    anchor: str,
    anchor_value: float | None,
    unit: str,
    *,
    ops: int | None = None,
    bound: float | None = None,
    bound_on: str | None = None,
    note: str = "",
    at_least: bool = False,
    **extra,
) -> dict:
    """One row; ratio = legdyn / anchor_value; met = (legdyn or ratio, as bound_on) <= bound
    (>= bound when ``at_least``, e.g. a speed-up)."""
    ratio = None
    if legdyn is not None and anchor_value not in (None, 0) and _finite(anchor_value):
        ratio = legdyn / anchor_value
    met = None
    if bound is not None:
        value = legdyn if bound_on == "legdyn" else ratio
        met = None if value is None else bool(value >= bound if at_least else value <= bound)
    row = {
        "case": case,
        "legdyn": legdyn,
        "anchor": anchor,
        "anchor_value": anchor_value,
        "ratio": ratio,
        "unit": unit,
        "ops": ops,
        "bound": bound,
        "bound_on": bound_on,
        "met": met,
        "at_least": at_least,
        "note": " ".join(note.split()),
    }
    row.update(extra)
    return row


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)


def missing_row(case: str, why: str, unit: str = "", **kw) -> dict:
    return make_row(
        case, None, kw.pop("anchor", ""), kw.pop("anchor_value", None), unit, note=why, **kw
    )


def parse_ops(header: Path) -> dict[str, int]:
    """``{function: operations}`` from a generated header (see cbuild.parse_ops)."""
    return cbuild.parse_ops(header.read_text(encoding="utf-8")) if header.exists() else {}


OPS = {
    **parse_ops(ROOT / "generated" / "c" / "quadruped.h"),
    **parse_ops(ROOT / "generated" / "c" / "hexapod.h"),
}


def med(xs) -> float:
    return float(statistics.median(xs))


def paired_ci(xs, ys, level: float = 0.95) -> list[float] | None:
    """Confidence interval of the ratio x / y from paired repeats (x_i, y_i measured side by
    side): Student's t on log(x_i / y_i), back-transformed (a geometric-mean ratio); None with
    fewer than 2 pairs. Pairing cancels the load that both sides of a repeat shared."""
    from scipy import stats

    r = np.log(np.asarray(xs, dtype=float) / np.asarray(ys, dtype=float))
    if len(r) < 2 or not np.isfinite(r).all():
        return None
    half = stats.t.ppf(0.5 + level / 2, len(r) - 1) * r.std(ddof=1) / math.sqrt(len(r))
    return [float(np.exp(r.mean() - half)), float(np.exp(r.mean() + half))]


def ci_note(ci: list[float] | None) -> str:
    return f"; paired ratio 95 % CI [{ci[0]:.3g}, {ci[1]:.3g}]" if ci else ""


# ---------------------------------------------------------------------------------------------
# machine


def machine_info() -> dict:
    info: dict = {"platform": platform.platform(), "python": platform.python_version()}
    try:
        cpuinfo = Path("/proc/cpuinfo").read_text()
        names = re.findall(r"^model name\s*:\s*(.+)$", cpuinfo, re.M)
        info["cpu"] = names[0].strip() if names else platform.processor()
        cores = set(
            re.findall(
                r"^physical id\s*:\s*(\d+)\s*$.*?^core id\s*:\s*(\d+)\s*$", cpuinfo, re.M | re.S
            )
        )
        info["physical_cores"] = len(cores) or None
        flags = re.search(r"^flags\s*:\s*(.+)$", cpuinfo, re.M)
        if flags:
            simd = [f for f in ("avx2", "fma", "avx512f") if f in flags.group(1).split()]
            info["simd"] = " ".join(simd)
    except OSError:
        info["cpu"] = platform.processor()
    info["logical_cpus"] = os.cpu_count()
    try:
        info["cpus_usable"] = len(os.sched_getaffinity(0))
    except AttributeError:
        pass
    try:
        mem = re.search(r"MemTotal:\s*(\d+) kB", Path("/proc/meminfo").read_text())
        info["memory_gb"] = round(int(mem.group(1)) / 1e6, 1) if mem else None
    except OSError:
        pass
    info["cc"] = cbuild.compiler_version(cbuild.CC)
    info["cxx"] = cbuild.compiler_version(cbuild.CXX)
    for mod in ("numpy", "casadi", "sympy", "pinocchio", "cffi"):
        try:
            info[mod] = __import__(mod).__version__
        except Exception:  # pragma: no cover - optional
            info[mod] = None
    try:
        info["git"] = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=ROOT,
            capture_output=True,
            text=True,
        ).stdout.strip()
        info["git_dirty"] = bool(dirty)
    except OSError:
        pass
    info["loadavg_start"] = os.getloadavg()
    info["date"] = time.strftime("%Y-%m-%d %H:%M:%S %Z")
    return info


# ---------------------------------------------------------------------------------------------
# states shared by the C harness and the Python rows


def pin_model():
    import pinocchio as pin

    from derive.models.quadruped import Q_NAMES, urdf

    model = pin.buildModelFromXML(urdf(), pin.JointModelFreeFlyer())
    names = list(model.names)[2:]
    if names != list(Q_NAMES[6:]) or model.nv != len(Q_NAMES):
        raise RuntimeError(f"Pinocchio joint order {names} is not Q_NAMES {Q_NAMES[6:]}")
    for j in range(2, model.njoints):
        if model.idx_vs[j] != j + 4 or model.idx_qs[j] != j + 5:
            raise RuntimeError("Pinocchio joint indices are not the Q_NAMES order")
    return model


def zyx_to_quat_xyzw(roll, pitch, yaw) -> np.ndarray:
    """Quaternion (x, y, z, w) of R = Rz(yaw) Ry(pitch) Rx(roll), vectorised."""
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    return np.stack(
        [
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        ],
        axis=-1,
    )


def make_states(n: int, seed: int = 20261213) -> dict[str, np.ndarray]:
    """``n`` quadruped states: q (ours), qp (Pinocchio's), v, a."""
    rng = np.random.default_rng(seed)
    q = np.empty((n, 22))
    q[:, :3] = rng.uniform(-1.0, 1.0, (n, 3))
    q[:, 3:5] = rng.uniform(-0.6, 0.6, (n, 2))  # roll, pitch away from the Euler singularity
    q[:, 5] = rng.uniform(-np.pi, np.pi, n)
    q[:, 6:] = rng.uniform(-np.pi, np.pi, (n, 16))
    qp = np.concatenate([q[:, :3], zyx_to_quat_xyzw(q[:, 3], q[:, 4], q[:, 5]), q[:, 6:]], 1)
    v = rng.uniform(-1.0, 1.0, (n, 22))
    a = rng.uniform(-1.0, 1.0, (n, 22))
    return {"q": q, "qp": np.ascontiguousarray(qp), "v": v, "a": a}


def _check_quaternions(states) -> None:
    import pinocchio as pin

    for k in range(min(5, len(states["q"]))):
        r, pch, y = states["q"][k, 3:6]
        ref = pin.Quaternion(pin.rpy.rpyToMatrix(r, pch, y)).coeffs()
        got = states["qp"][k, 3:7]
        if min(np.abs(ref - got).max(), np.abs(ref + got).max()) > 1e-12:
            raise RuntimeError(f"ZYX -> quaternion disagrees with pin.rpy: {got} vs {ref}")


def python_check(model, states, n: int = 64) -> dict:
    """Max relative difference of our C M (and tau) vs pin.crba (rnea) from Python."""
    import pinocchio as pin

    from generated.c import quadruped as qc
    from generated.numpy import quadruped as qn

    p = qn.default_params()
    data = model.createData()
    dm = dt = sm = st = 0.0
    for k in range(min(n, len(states["q"]))):
        M = np.array(pin.crba(model, data, states["qp"][k]))
        M = np.triu(M) + np.triu(M, 1).T
        mine = qc.mass_matrix(states["q"][k], p)
        dm, sm = max(dm, np.abs(mine - M).max()), max(sm, np.abs(M).max())
        tau = np.array(pin.rnea(model, data, states["qp"][k], states["v"][k], states["a"][k]))
        mine = qc.inverse_dynamics(states["q"][k], states["v"][k], states["a"][k], p)
        dt, st = max(dt, np.abs(mine - tau).max()), max(st, np.abs(tau).max())
    return {"M_max_abs": dm, "M_max_rel": dm / sm, "tau_max_abs": dt, "tau_max_rel": dt / st}


# ---------------------------------------------------------------------------------------------
# 1. C: generated C99 vs Pinocchio C++, one binary


def write_harness_input(path: Path, states, p) -> None:
    n = len(states["q"])
    lines = [f"legdyn-bench-input 1 {n} {len(p)} 22 {states['qp'].shape[1]} 22"]
    lines.append(" ".join(f"{x:.17g}" for x in p))
    for k in range(n):
        row = np.concatenate([states[key][k] for key in ("q", "qp", "v", "a")])
        lines.append(" ".join(f"{x:.17g}" for x in row))
    path.write_text("\n".join(lines) + "\n")


def write_pin_model(path: Path, model) -> None:
    """The joint tree as pinocchio_harness.cpp reads it (after the universe)."""
    lines = ["pinocchio-model 1", f"njoints {model.njoints - 1}"]
    for j in range(1, model.njoints):
        M, Y = model.jointPlacements[j], model.inertias[j]
        nums = [
            *np.asarray(M.rotation).ravel(),
            *np.asarray(M.translation),
            Y.mass,
            *np.asarray(Y.lever),
            *np.asarray(Y.inertia).ravel(),
        ]
        lines.append(
            f"joint {model.names[j]} {model.joints[j].shortname()} {model.parents[j]} "
            + " ".join(f"{float(x):.17g}" for x in nums)
        )
    path.write_text("\n".join(lines) + "\n")


def c_rows(args, tmp: Path, raw: dict) -> tuple[list[dict], bool]:
    """Rows of the C harness; second item: whether the M/tau check failed."""
    from generated.numpy import quadruped as qn

    model = pin_model()
    n_states = 1000
    states = make_states(n_states)
    _check_quaternions(states)
    p = qn.default_params()
    inp, mdl = tmp / "harness_input.txt", tmp / "pinocchio_model.txt"
    write_harness_input(inp, states, p)
    write_pin_model(mdl, model)

    mode = "if-cached" if args.quick else "always"
    if os.environ.get("LEGDYN_BENCH_PINOCCHIO") in ("always", "never", "if-cached"):
        mode = os.environ["LEGDYN_BENCH_PINOCCHIO"]
    t0 = time.perf_counter()
    h = cbuild.build(mode, log=log)
    raw["build"] = {
        "exe": str(h.exe),
        "with_pinocchio": h.with_pinocchio,
        "compile_s": h.compile_s,
        "wall_s": time.perf_counter() - t0,
        "flags": h.flags,
        "note": h.note,
        "opt_function": h.opt_function,
    }
    repeats, target = (3, 2.0) if args.quick else (args.repeats, 25.0)
    cmd = [str(h.exe), str(inp), *([str(mdl)] if h.with_pinocchio else [])]
    cmd += ["--repeats", str(repeats), "--target-ms", str(target)]
    log("c: " + " ".join(cmd))
    proc = subprocess.run(cmd, capture_output=True, text=True)
    sys.stderr.write(proc.stderr)
    if proc.returncode not in (0, 3):
        raise RuntimeError(f"harness exited {proc.returncode}: {proc.stderr[-2000:]}")
    res = json.loads(proc.stdout)
    raw["harness"] = res
    failed = bool(res["check_failed"])
    OPS.update(h.ops)  # the operation counts of the very sources compiled

    rows: list[dict] = []
    chk = res["check"]
    if h.with_pinocchio:
        m_rel, tau_rel, source = (
            max(chk["M_ours_vs_crba_local"]["max_rel"], chk["M_ours_vs_crba_world"]["max_rel"]),
            chk["tau_ours_vs_rnea"]["max_rel"],
            f"in the harness, {res['states_checked']} states, crba LOCAL and WORLD, rnea",
        )
        m_abs = max(chk["M_ours_vs_crba_local"]["max_abs"], chk["M_ours_vs_crba_world"]["max_abs"])
    else:
        pc = python_check(model, states)
        raw["python_check"] = pc
        m_rel, tau_rel, m_abs = pc["M_max_rel"], pc["tau_max_rel"], pc["M_max_abs"]
        source = "from Python (pin.crba / pin.rnea vs generated.c), 64 states: " + h.note
        failed = failed or m_rel > TOLERANCE or tau_rel > TOLERANCE
    log(f"c: M ours vs Pinocchio crba: max abs diff {m_abs:.3g}, rel {m_rel:.3g} ({source})")
    rows.append(
        make_row(
            "quadruped_mass_matrix_check",
            m_rel,
            "Pinocchio crba, same states (symmetrised)",
            None,
            "rel",
            ops=OPS.get("quadruped_mass_matrix"),
            bound=TOLERANCE,
            bound_on="legdyn",
            note=f"max |M_ours - M_crba| / max |M| = {m_rel:.2g} (abs {m_abs:.2g}); "
            f"tau vs rnea rel {tau_rel:.2g}; {source}",
            tau_rel=tau_rel,
            source="harness" if h.with_pinocchio else "python",
        )
    )
    if failed:
        why = "not timed: M or tau disagree with Pinocchio beyond 1e-9 relative (see the check row)"
        for case in (
            "quadruped_mass_matrix_c",
            "quadruped_mass_matrix_c_optimized",
            "quadruped_mass_matrix_c_batch",
            "quadruped_rnea_c",
        ):
            rows.append(missing_row(case, why, "ns"))
        return rows, True

    cases = res["cases"]

    def m(name):
        return cases[name]["median_ns"] if name in cases else None

    comp = f"{h.flags['generated C'].split('  (')[0]} | C++ -O3 -march=native, one binary"
    rep = f"{res['repeats']} interleaved repeats, medians"
    if h.with_pinocchio:
        loc, wor = m("pin_crba_local"), m("pin_crba_world")
        conv = "WORLD" if wor < loc else "LOCAL"
        crba = min(loc, wor)
        anchor = (
            f"pinocchio::crba ({conv} convention, the faster of LOCAL {loc:.0f} / "
            f"WORLD {wor:.0f} ns)"
        )
        rnea, rnea_anchor = m("pin_rnea"), "pinocchio::rnea"
    else:
        crba, anchor, rnea, rnea_anchor = (
            None,
            "pinocchio::crba (skipped: " + h.note + ")",
            None,
            "pinocchio::rnea (skipped)",
        )
    sincos, store_kernel = m("limit_sincos16"), m("limit_store484")
    store = m("limit_memset484") or store_kernel  # memset: the cheapest 484 stores
    store_how = (
        f"memset of 484 doubles {store:.0f} ns; the computed-store loop takes {store_kernel:.0f}"
        if m("limit_memset484")
        else f"484 computed stores {store:.0f} ns (no memset case in this harness)"
    )
    limit = sincos + store
    ours = m("c_mass_matrix")
    paired = ci_single = None
    if h.with_pinocchio:
        best_pin = "pin_crba_world" if conv == "WORLD" else "pin_crba_local"
        paired = med(
            a / b for a, b in zip(cases["c_mass_matrix"]["ns"], cases[best_pin]["ns"], strict=True)
        )
        ci_single = paired_ci(cases["c_mass_matrix"]["ns"], cases[best_pin]["ns"])
    ratio_bound = {"bound_on": "ratio"} if h.with_pinocchio else {}
    rows.append(
        make_row(
            "quadruped_mass_matrix_c",
            ours,
            anchor,
            crba,
            "ns",
            ops=OPS.get("quadruped_mass_matrix"),
            bound=0.25 if h.with_pinocchio else None,
            note=f"one state per call, portable C99 (libm); limit (an estimate) {limit:.0f} ns "
            f"(16 sin/cos pairs {sincos:.0f} + {store_how}): ours is {ours / limit:.1f}x the "
            f"limit; {rep}; {comp}"
            + (f"; median of per-repeat ratios {paired:.3f}" if paired else "")
            + ci_note(ci_single),
            limit_ns=limit,
            limit_sincos_ns=sincos,
            limit_store_ns=store,
            limit_store_kernel_ns=store_kernel,
            ratio_paired=paired,
            ratio_ci95=ci_single,
            **ratio_bound,
        )
    )
    rows.append(
        make_row(
            "quadruped_mass_matrix_c_limit",
            limit,
            anchor,
            crba,
            "ns",
            note=f"an estimate, not a measured bound: 16 sin/cos pairs ({sincos:.0f} ns) + "
            f"{store_how} ns, small C loops compiled like the generated C, timed apart: about "
            "what no generated M(q) can go below (in a real call the stores and the sines "
            "overlap with the arithmetic, or do not)",
            estimate=True,
        )
    )
    opt_sincos = m("limit_sincos_opt")
    if h.opt_function and "c_mass_matrix_opt" in cases:
        opt = m("c_mass_matrix_opt")
        opt_note = f"{h.opt_function}: the generated C built with -DLEGDYN_OPTIMIZED; {rep}"
        if opt_sincos:
            opt_limit = opt_sincos + store  # store: the memset estimate
            opt_note = (
                f"{h.opt_function}: the generated C built with -DLEGDYN_OPTIMIZED (vectorised "
                f"sin/cos); limit (an estimate, stores by memset) {opt_limit:.0f} ns (its 16 "
                f"sin/cos pairs {opt_sincos:.0f} + "
                f"484 stores {store:.0f}): ours is {opt / opt_limit:.1f}x the limit; the rest, "
                f"{opt - opt_limit:.0f} ns, is the arithmetic (the one-leg program in four "
                f"lanes, or the {OPS.get('quadruped_mass_matrix')}-op scalar program when the "
                f"source has no lane split) and taking the results out of the lanes; {rep}"
            )
        rows.append(
            make_row(
                "quadruped_mass_matrix_c_optimized",
                opt,
                anchor,
                crba,
                "ns",
                ops=OPS.get(h.opt_function),
                bound=0.12 if h.with_pinocchio else None,
                note=opt_note,
                limit_sincos_ns=opt_sincos,
                **ratio_bound,
            )
        )
    else:
        rows.append(
            missing_row(
                "quadruped_mass_matrix_c_optimized",
                "not implemented: generated/c has no optimised flavour "
                "(no quadruped_mass_matrix_{opt,optimized,optimised,fast}*(q, p, M))",
                "ns",
                anchor=anchor,
                anchor_value=crba,
            )
        )
    copy = m("pin_crba_batch_copy")
    variants = {
        "portable AoS": m("c_mass_matrix_batch"),
        "optimised AoS": m("c_mass_matrix_opt_batch"),
        "optimised SoA": m("c_mass_matrix_opt_batch_soa"),
    }
    measured = {k: v for k, v in variants.items() if v is not None}
    best = min(measured, key=measured.get)
    batch = measured[best]
    keys = {
        "portable AoS": "c_mass_matrix_batch",
        "optimised AoS": "c_mass_matrix_opt_batch",
        "optimised SoA": "c_mass_matrix_opt_batch_soa",
    }
    ci_batch = paired_ci(cases[keys[best]]["ns"], cases[best_pin]["ns"]) if crba else None
    rows.append(
        make_row(
            "quadruped_mass_matrix_c_batch",
            batch,
            anchor,
            crba,
            "ns/state",
            ops=OPS.get("quadruped_mass_matrix"),
            bound=0.15 if h.with_pinocchio else None,
            note=f"the best batch layout ({best}) over {res['batch_states']} states, per state; "
            + ", ".join(f"{k} {v:.0f}" for k, v in measured.items())
            + " ns/state"
            + (
                f"; vs crba + full-matrix copy over the same states ({copy:.0f} ns/state): "
                f"{batch / copy:.3f}"
                if copy
                else ""
            )
            + f"; {rep}"
            + ci_note(ci_batch),
            anchor_crba_copy=copy,
            layout=best,
            ratio_ci95=ci_batch,
            **ratio_bound,
        )
    )
    for key, case in (
        ("portable AoS", "quadruped_mass_matrix_c_batch_portable"),
        ("optimised AoS", "quadruped_mass_matrix_c_batch_aos_optimized"),
        ("optimised SoA", "quadruped_mass_matrix_c_batch_soa_optimized"),
    ):
        if key in measured:
            rows.append(
                make_row(
                    case,
                    measured[key],
                    anchor,
                    crba,
                    "ns/state",
                    ops=OPS.get("quadruped_mass_matrix"),
                    note=f"{key} batch over {res['batch_states']} states, per state; {rep}",
                )
            )
    rows.append(
        make_row(
            "quadruped_rnea_c",
            m("c_inverse_dynamics"),
            rnea_anchor,
            rnea,
            "ns",
            ops=OPS.get("quadruped_inverse_dynamics"),
            note=f"quadruped_inverse_dynamics (M vdot + C v - tau_g) vs rnea, same states; {rep}",
        )
    )
    return rows, False


# ---------------------------------------------------------------------------------------------
# 2. Python calls


def python_rows(args) -> list[dict]:
    import pinocchio as pin

    from generated.c import _build
    from generated.c import hexapod as hc
    from generated.c import quadruped as qc
    from generated.numpy import hexapod as hn
    from generated.numpy import quadruped as qn

    rows = []
    # hexapod body dynamics, one call through the wrapper vs the bare cffi call
    P = hn.default_params()
    out = np.empty(6)
    ref = hc.body_dynamics(ETA, NU, TAU, P)
    ffi, lib = hc._ffi, hc._lib
    bufs = [ffi.from_buffer("double[]", a) for a in (ETA, NU, TAU, P, out)]
    if lib.hexapod_body_dynamics(*bufs) != 0 or not np.allclose(out, ref, rtol=0, atol=0):
        raise RuntimeError("bare cffi hexapod_body_dynamics disagrees with the wrapper")
    env = {"f": hc.body_dynamics, "e": ETA, "n": NU, "t": TAU, "p": P}
    wrap = timeit.Timer("f(e, n, t, p)", globals=env)
    bare = timeit.Timer(
        "g(a, b, c, d, o)",
        globals={
            "g": lib.hexapod_body_dynamics,
            "a": bufs[0],
            "b": bufs[1],
            "c": bufs[2],
            "d": bufs[3],
            "o": bufs[4],
        },
    )
    cffi_path = timeit.Timer("f(e, n, t, p)", globals={**env, "f": hc.body_dynamics.__wrapped__})
    if not hc.FAST_LANE:
        cffi_path = wrap
    number, repeats = (2000, 3) if args.quick else (20000, 15)
    tw, tb, tc = [], [], []
    for _ in range(repeats):
        tw.append(1e9 * wrap.timeit(number) / number)
        tb.append(1e9 * bare.timeit(number) / number)
        tc.append(1e9 * cffi_path.timeit(number) / number)
    c_alone = bare_c_body_dynamics(2_000_000 if args.quick else 20_000_000)
    rows.append(
        make_row(
            "hexapod_body_dynamics_python_call",
            med(tw),
            "bare cffi call of hexapod_body_dynamics (buffers made beforehand)",
            med(tb),
            "ns",
            ops=OPS.get("hexapod_body_dynamics"),
            bound=500.0,
            bound_on="legdyn",
            note=f"generated.c.hexapod.body_dynamics(eta, nu, tau, p), timeit {number} calls x "
            f"{repeats} interleaved repeats, medians; one state goes "
            + (
                "through the fast lane (generated/c/_fastcall, a CPython extension)"
                if hc.FAST_LANE
                else "through cffi (fast lane off: " + _build.fastcall_status()[1] + ")"
            )
            + ", batches through cffi (-O2, generated/c/_build.py flags)"
            + f"; the wrapper's cffi path (what a call takes without the fast lane) "
            f"{med(tc):.0f} ns; the C function alone, from a C loop (bench_body_dynamics.c, "
            + (f"-O2) {c_alone:.1f} ns" if c_alone else "not built: no gcc)")
            + ci_note(paired_ci(tw, tb)),
            cffi_path_ns=med(tc),
            bare_c_ns=c_alone,
            ratio_ci95=paired_ci(tw, tb),
        )
    )

    # quadruped mass matrix: one batched call on n states vs n calls of pin.crba
    n = 1000 if args.quick else 100_000
    repeats = 2 if args.quick else 5
    model = pin_model()
    data = model.createData()
    st = make_states(n, seed=7)
    Q, QP = st["q"], [np.ascontiguousarray(x) for x in st["qp"]]
    p = qn.default_params()
    M = qc.mass_matrix(Q[:4], p)
    for k in range(4):
        Mp = np.array(pin.crba(model, data, QP[k]))
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        if np.abs(Mp - M[k]).max() > TOLERANCE * np.abs(Mp).max():
            raise RuntimeError("qc.mass_matrix disagrees with pin.crba")
    crba = pin.crba
    to, tp = [], []
    for _ in range(repeats):
        gc.collect()
        gc.disable()
        t0 = time.perf_counter()
        M = qc.mass_matrix(Q, p)
        to.append(1e9 * (time.perf_counter() - t0) / n)
        del M
        t0 = time.perf_counter()
        for x in QP:
            crba(model, data, x)
        tp.append(1e9 * (time.perf_counter() - t0) / n)
        gc.enable()
    rows.append(
        make_row(
            "quadruped_mass_matrix_python_batch",
            med(to),
            f"{n} calls of pin.crba from Python (pin {pin.__version__} wheel)",
            med(tp),
            "ns/state",
            ops=OPS.get("quadruped_mass_matrix"),
            bound=0.10,
            bound_on="ratio",
            note=f"generated.c.quadruped.mass_matrix on q of shape ({n}, 22) -> ({n}, 22, 22), one "
            f"call (allocating its output, default threads); {repeats} interleaved repeats, "
            "medians" + ci_note(paired_ci(to, tp)),
            ratio_ci95=paired_ci(to, tp),
        )
    )
    rows += batch_out_rows(args, qc, model, data, Q, QP, p, n, repeats)
    rows.append(threads_row(args, qc, Q, p))
    return rows


def bare_c_body_dynamics(calls: int) -> float | None:
    """ns a call of hexapod_body_dynamics from a C loop (bench/bench_body_dynamics.c, built with
    the wrapper's flags), or None without gcc."""
    from generated.c import _build

    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        return None
    with tempfile.TemporaryDirectory(prefix="legdyn-bench-bd-") as tmp:
        exe = Path(tmp) / "bd"
        src = [str(BENCH / "bench_body_dynamics.c"), str(ROOT / "generated" / "c" / "hexapod.c")]
        subprocess.run(
            [cc, *_build.CFLAGS, f"-I{ROOT / 'generated' / 'c'}", *src, "-o", str(exe), "-lm"],
            check=True,
        )
        out = subprocess.run([str(exe), str(calls)], capture_output=True, text=True, check=True)
    return float(re.search(r"([0-9.]+) ns per call", out.stdout).group(1))


def batch_out_rows(args, qc, model, data, Q, QP, p, n: int, repeats: int) -> list[dict]:
    """The mass-matrix batch into a reused ``out=`` (one thread) against a Python loop of
    ``pin.crba`` storing each M into an array of the same shape, and against filling that
    array (``ndarray.fill``, a streaming write: the memory-write floor), in the same repeats."""
    import pinocchio as pin

    out = np.empty((n, 22, 22))
    store = np.empty((n, 22, 22))
    qc.mass_matrix(Q, p, out=out, threads=1)  # first touch of out, outside the timing
    store.fill(0.0)
    crba = pin.crba
    t_out, t_crba, t_fill, t_out_default = [], [], [], []
    for _ in range(repeats):
        gc.collect()
        gc.disable()
        t0 = time.perf_counter()
        qc.mass_matrix(Q, p, out=out, threads=1)
        t_out.append(1e9 * (time.perf_counter() - t0) / n)
        t0 = time.perf_counter()
        for k, x in enumerate(QP):
            store[k] = crba(model, data, x)
        t_crba.append(1e9 * (time.perf_counter() - t0) / n)
        t0 = time.perf_counter()
        out.fill(0.0)
        t_fill.append(1e9 * (time.perf_counter() - t0) / n)
        t0 = time.perf_counter()
        qc.mass_matrix(Q, p, out=out)
        t_out_default.append(1e9 * (time.perf_counter() - t0) / n)
        gc.enable()
    mb = out.nbytes / 1e6
    rep = f"{repeats} interleaved repeats, medians"
    return [
        make_row(
            "quadruped_mass_matrix_python_batch_out",
            med(t_out),
            f"a Python loop of pin.crba over the {n} states, each M stored into a ({n}, 22, 22) "
            f"array (pin {pin.__version__} wheel)",
            med(t_crba),
            "ns/state",
            ops=OPS.get("quadruped_mass_matrix"),
            bound=0.20,
            bound_on="ratio",
            note=f"generated.c.quadruped.mass_matrix(q, p, out=M, threads=1) on {n} states into "
            f"a reused M ({mb:.0f} MB, written before the timing); with the default threads "
            f"{med(t_out_default):.0f} ns/state; {rep}" + ci_note(paired_ci(t_out, t_crba)),
            ratio_ci95=paired_ci(t_out, t_crba),
            default_threads_ns=med(t_out_default),
        ),
        make_row(
            "quadruped_mass_matrix_python_batch_out_vs_write_floor",
            med(t_out),
            f"filling the same ({n}, 22, 22) array (ndarray.fill(0.0), {mb:.0f} MB written)",
            med(t_fill),
            "ns/state",
            bound=1.3,
            bound_on="ratio",
            note=f"the out= batch of the row above against the memory-write floor, same array, "
            f"same repeats; {rep}" + ci_note(paired_ci(t_out, t_fill)),
            ratio_ci95=paired_ci(t_out, t_fill),
        ),
    ]


def threads_row(args, qc, Q, p) -> dict:
    """Two threads against one on a cache-resident batch (10³ states, 3.9 MB of M)."""
    n = 1000
    q = np.ascontiguousarray(Q[:n]) if len(Q) >= n else make_states(n, seed=11)["q"]
    out = np.empty((n, 22, 22))
    calls, repeats = (20, 3) if args.quick else (50, 15)
    for threads in (1, 2):
        qc.mass_matrix(q, p, out=out, threads=threads)
    t1, t2 = [], []
    for _ in range(repeats):
        for threads, times in ((1, t1), (2, t2)):
            t0 = time.perf_counter()
            for _ in range(calls):
                qc.mass_matrix(q, p, out=out, threads=threads)
            times.append(1e9 * (time.perf_counter() - t0) / (calls * n))
    speedups = [a / b for a, b in zip(t1, t2, strict=True)]
    ci = paired_ci(t1, t2)
    return make_row(
        "quadruped_mass_matrix_c_batch_threads_speedup",
        med(speedups),
        "threads=1, the same calls interleaved",
        None,
        "x",
        ops=OPS.get("quadruped_mass_matrix"),
        bound=1.6,
        bound_on="legdyn",
        at_least=True,
        note=f"speed-up of generated.c.quadruped.mass_matrix(q, p, out=M, threads=2) over "
        f"threads=1 on {n} states ({out.nbytes / 1e6:.1f} MB of M): {med(t1):.0f} vs "
        f"{med(t2):.0f} ns/state; median of {repeats} paired repeats of {calls} calls; "
        f"{_cpus_note()}" + (f"; speed-up 95 % CI [{ci[0]:.3g}, {ci[1]:.3g}]" if ci else ""),
        threads1_ns=med(t1),
        threads2_ns=med(t2),
        speedup_ci95=ci,
    )


def _cpus_note() -> str:
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    return f"{usable} usable CPUs, load average {load} (a loaded machine cannot show it)"


# ---------------------------------------------------------------------------------------------
# 3. NumPy backend vs sympy.lambdify


def lambdify_rows(args) -> list[dict]:
    import sympy as sp

    from derive.models import hexapod
    from generated.numpy import hexapod as hn

    t0 = time.perf_counter()
    spec = hexapod.build()
    fn = next(f for f in spec.functions if f.name == "rhs")
    derive_s = time.perf_counter() - t0
    syms = [s for inp in fn.inputs for s in inp.symbols]
    exprs = [e for o in fn.outputs for e in o.exprs]
    n = 1000 if args.quick else 100_000
    repeats = 2 if args.quick else 5
    rng = np.random.default_rng(3)
    x = np.concatenate(
        [ETA + rng.uniform(-0.1, 0.1, (n, 6)), NU + rng.uniform(-0.1, 0.1, (n, 6))], axis=1
    )
    arrays = {"x": x, "u": rng.uniform(-5.0, 5.0, (n, 24)), "p": hn.default_params()}
    inputs = [arrays[inp.name] for inp in fn.inputs]
    batch_inputs = [a for a, inp in zip(inputs, fn.inputs, strict=True) if inp.name != "p"]
    if [inp.name for inp in fn.inputs] != ["x", "u", "p"]:
        raise RuntimeError(f"hexapod rhs inputs changed: {[i.name for i in fn.inputs]}")
    del batch_inputs

    def columns():
        cols = []
        for a, inp in zip(inputs, fn.inputs, strict=True):
            cols += list(a) if a.ndim == 1 else list(a.reshape(n, -1).T)
            assert len(inp.symbols) == (a.size if a.ndim == 1 else a.shape[1])
        return cols

    cols = columns()

    def run_lambdified(f):
        out = f(*cols)
        return np.stack(np.broadcast_arrays(*[np.asarray(o, dtype=float) for o in out]), -1)

    ours = hn.rhs(*inputs)
    rows = []
    variants = [("numpy_batch_vs_lambdify", True)]  # cse=True: the baseline a user would pick
    if not args.quick:
        variants.append(("numpy_batch_vs_lambdify_nocse", False))
    for case, cse in variants:
        t0 = time.perf_counter()
        f = sp.lambdify(syms, exprs, modules="numpy", cse=cse)
        build_s = time.perf_counter() - t0
        ref = run_lambdified(f)
        scale = np.abs(ref).max()
        err = np.abs(ours - ref).max() / scale
        if not err < 1e-9:
            raise RuntimeError(f"hexapod rhs: NumPy backend vs lambdify differ by {err:.3g}")
        tl, tr = [], []
        for _ in range(repeats):
            gc.collect()
            t0 = time.perf_counter()
            hn.rhs(*inputs)
            tl.append(1e9 * (time.perf_counter() - t0) / n)
            t0 = time.perf_counter()
            run_lambdified(f)
            tr.append(1e9 * (time.perf_counter() - t0) / n)
        ops_raw = int(sum(sp.count_ops(e) for e in exprs)) if not cse else None
        rows.append(
            make_row(
                case,
                med(tl),
                f"sympy.lambdify(numpy{', cse=True' if cse else ''}) of the same expressions, "
                "outputs stacked",
                med(tr),
                "ns/state",
                ops=OPS.get("hexapod_rhs"),
                bound=0.33 if cse else None,
                bound_on="ratio" if cse else None,
                note=f"hexapod rhs on {n} states (x {n}x12, u {n}x24, shared p); {repeats} "
                f"interleaved repeats, medians; outputs agree to {err:.1g} rel; lambdify took "
                f"{build_s:.1f} s, the derivation {derive_s:.1f} s"
                + (f"; {ops_raw} ops before CSE" if ops_raw else "")
                + ci_note(paired_ci(tl, tr)),
                ratio_ci95=paired_ci(tl, tr),
            )
        )
    return rows


# ---------------------------------------------------------------------------------------------
# 4. CasADi


def find_casadi_compiled(
    f, flags=None, quick: bool = False, label: str = "generated.casadi.quadruped.mass_matrix"
):
    """``f.compiled(flags)`` and how it was obtained, or ``(None, why not)``. A --quick run only
    loads it from the cache (compiling the quadruped mass matrix takes about 20 s)."""
    if not hasattr(f, "compiled"):
        return None, "not implemented: generated.casadi Function has no compiled()"
    what = f"{label}.compiled(" + ("" if flags is None else repr(" ".join(flags)))
    try:
        c = f.compiled(flags, build=False)
        return c, f"{what}) (from the cache)"
    except FileNotFoundError:
        if quick:
            return None, f"{what}): not in the cache, not compiled in --quick (a full run does)"
    t0 = time.perf_counter()
    try:
        c = f.compiled(flags)
    except RuntimeError as e:
        return None, f"{what}) failed: {e}"
    return c, f"{what}) (compiled in {time.perf_counter() - t0:.1f} s)"


def _interleaved_ns(timers: dict, number: int, repeats: int) -> dict[str, float]:
    """Median ns per call of each ``timeit.Timer``, repeats interleaved."""
    times: dict[str, list[float]] = {k: [] for k in timers}
    for _ in range(repeats):
        for k, t in timers.items():
            times[k].append(1e9 * t.timeit(number) / number)
    return {k: med(v) for k, v in times.items()}


def _buffer_caller(fn, args, out: np.ndarray):
    """A FunctionBuffer evaluation of ``fn`` (its inputs and output bound to NumPy arrays):
    the evaluation alone, without CasADi's per-call argument conversion."""
    buf, caller = fn.buffer()
    for i, a in enumerate(args):
        buf.set_arg(i, memoryview(a))
    buf.set_res(0, memoryview(out))
    return buf, caller


CASADI_DRIVER = r"""
/* Times the CasADi-generated quadruped mass_matrix of shared libraries (dlopen) and, with
   -DLEGDYN_STATIC, of the same C linked into this executable: calls repeats lib... ; q (22)
   and p (35) on stdin; prints "k ns" per repeat and library, then "check k maxdiff". */
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
typedef long long int casadi_int;
typedef int (*eval_t)(const double **, double **, casadi_int *, double *, int);
typedef int (*work_t)(casadi_int *, casadi_int *, casadi_int *, casadi_int *);
#ifdef LEGDYN_STATIC
int mass_matrix(const double **, double **, casadi_int *, double *, int);
int mass_matrix_work(casadi_int *, casadi_int *, casadi_int *, casadi_int *);
#endif
static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return 1e9 * t.tv_sec + t.tv_nsec;
}
int main(int argc, char **argv) {
  long calls = atol(argv[1]);
  int repeats = atoi(argv[2]), n = argc - 3, k, r, i;
  double q[22], p[35], *out[8];
  eval_t ev[8];
  const double **arg[8];
  double **res[8], *w[8];
  casadi_int *iw[8];
  for (i = 0; i < 22; ++i) if (scanf("%lf", &q[i]) != 1) return 2;
  for (i = 0; i < 35; ++i) if (scanf("%lf", &p[i]) != 1) return 2;
  for (k = 0; k < n && k < 8; ++k) {
    work_t wk = 0;
    casadi_int na, nr, ni, nw;
    if (strcmp(argv[3 + k], "static") == 0) {
#ifdef LEGDYN_STATIC
      ev[k] = mass_matrix;
      wk = mass_matrix_work;
#else
      return 3;
#endif
    } else {
      void *h = dlopen(argv[3 + k], RTLD_NOW | RTLD_LOCAL);
      if (!h) { fprintf(stderr, "%s\n", dlerror()); return 4; }
      ev[k] = (eval_t)dlsym(h, "mass_matrix");
      wk = (work_t)dlsym(h, "mass_matrix_work");
      if (!ev[k] || !wk) return 5;
    }
    wk(&na, &nr, &ni, &nw);
    arg[k] = calloc(na > 2 ? na : 2, sizeof(double *));
    res[k] = calloc(nr > 1 ? nr : 1, sizeof(double *));
    iw[k] = calloc(ni > 1 ? ni : 1, sizeof(casadi_int));
    w[k] = calloc(nw > 1 ? nw : 1, sizeof(double));
    out[k] = calloc(484, sizeof(double));
    arg[k][0] = q;
    arg[k][1] = p;
    res[k][0] = out[k];
    for (i = 0; i < 1000; ++i) ev[k](arg[k], res[k], iw[k], w[k], 0);
  }
  for (r = 0; r < repeats; ++r)
    for (k = 0; k < n; ++k) {
      double t0 = now();
      for (i = 0; i < calls; ++i) ev[k](arg[k], res[k], iw[k], w[k], 0);
      printf("%d %.3f\n", k, (now() - t0) / calls);
    }
  for (k = 0; k < n; ++k) {
    double d = 0;
    for (i = 0; i < 484; ++i) d = fmax(d, fabs(out[k][i] - out[0][i]));
    printf("check %d %.3g\n", k, d);
  }
  return 0;
}
"""


def casadi_c_times(libs: dict[str, str], static_source: Path, q, p, calls: int, repeats: int):
    """Median ns per call of the CasADi-generated mass_matrix in each library of ``libs``
    (label -> path, or "static": ``static_source`` linked into the timing program, no -fPIC),
    and the largest output difference from the first, all timed in one program."""
    cc = shutil.which(os.environ.get("CC") or "cc") or shutil.which("gcc")
    if cc is None:
        raise RuntimeError("no C compiler")
    with tempfile.TemporaryDirectory(prefix="legdyn-casadi-c-") as tmp:
        driver, exe = Path(tmp) / "driver.c", Path(tmp) / "driver"
        driver.write_text(CASADI_DRIVER, encoding="utf-8")
        cmd = [cc, "-O3", "-fno-pie", "-no-pie", "-DLEGDYN_STATIC", str(driver)]
        subprocess.run(
            [*cmd, str(static_source), "-o", str(exe), "-ldl", "-lm"],
            check=True,
            capture_output=True,
        )
        stdin = " ".join(map(repr, [*map(float, q), *map(float, p)]))
        out = subprocess.run(
            [str(exe), str(calls), str(repeats), *libs.values()],
            input=stdin,
            capture_output=True,
            text=True,
            check=True,
        ).stdout
    per: dict[int, list[float]] = {}
    diff: dict[int, float] = {}
    for line in out.splitlines():
        a, b, *c = line.split()
        if a == "check":
            diff[int(b)] = float(c[0])
        else:
            per.setdefault(int(a), []).append(float(b))
    labels = list(libs)
    return {labels[k]: med(v) for k, v in per.items()}, max(diff.values())


def casadi_rows(args) -> list[dict]:
    import casadi as ca

    from generated.casadi import _build
    from generated.casadi import quadruped as qca
    from generated.numpy import quadruped as qn

    f = qca.mass_matrix
    g = ca.Function("mass_matrix_sx", f.sx_in(), f.call(f.sx_in()), f.name_in(), f.name_out())
    st = make_states(8, seed=11)
    q, p = st["q"][0].copy(), qn.default_params()
    ref = np.array(g(q, p))
    if np.abs(np.array(f(q, p)) - ref).max() > 0:
        raise RuntimeError("generated casadi mass_matrix and its SX re-creation differ")
    number, repeats = (100, 3) if args.quick else (2000, 15)
    compiled, how = find_casadi_compiled(f, quick=args.quick)
    if compiled is not None:
        got = np.array(compiled(q, p))
        if np.abs(got.reshape(ref.shape) - ref).max() > TOLERANCE * np.abs(ref).max():
            compiled, how = None, f"{how}: output differs from the SX function; not timed"
    timers = {"f": timeit.Timer("f(q, p)", globals={"f": f, "q": q, "p": p})}
    timers["g"] = timeit.Timer("g(q, p)", globals={"g": g, "q": q, "p": p})
    if compiled is not None:
        timers["c"] = timeit.Timer("c(q, p)", globals={"c": compiled, "q": q, "p": p})
    ns = _interleaved_ns(timers, number, repeats)
    anchor = "casadi.Function of the same SX graph (f.sx_in(), f.call(f.sx_in())), numeric call"
    common = (
        f"one numeric call (q, p as NumPy arrays, a DM out); timeit {number} x {repeats} "
        "interleaved, medians"
    )
    ops = OPS.get("quadruped_mass_matrix")
    rows = [
        make_row(
            "casadi_vs_sx",
            ns["f"],
            anchor,
            ns["g"],
            "ns",
            ops=ops,
            bound=1.0,
            bound_on="ratio",
            note="generated.casadi.quadruped.mass_matrix (its numeric-input checks and guards "
            f"included); {common}",
        )
    ]
    if compiled is None:
        rows.append(
            missing_row("casadi_compiled_vs_sx", how, "ns", anchor=anchor, anchor_value=ns["g"])
        )
        return rows
    rows.append(
        make_row(
            "casadi_compiled_vs_sx",
            ns["c"],
            anchor,
            ns["g"],
            "ns",
            ops=ops,
            bound=1.0,
            bound_on="ratio",
            note=f"{how}, with the same checks; {common}",
        )
    )
    rows.append(casadi_eval_row(g, compiled, q, p, number, repeats, ops))
    rows += casadi_c_rows(f, compiled, q, p, args, _build.CFLAGS, ops)
    rows += casadi_derivative_rows(args)
    rows.append(casadi_opti_row(args))
    return rows


def _unicycle_plan(m) -> tuple[float, np.ndarray, int]:
    """tests/unicycle_opti.py's problem on module ``m`` (SX or compiled), solved:
    ``(solve seconds, solution, iterations)``."""
    from unicycle_opti import unicycle_plan

    opti, X, U = unicycle_plan(m)
    t0 = time.perf_counter()
    sol = opti.solve()
    dt = time.perf_counter() - t0
    z = np.concatenate([sol.value(X).ravel(), sol.value(U).ravel()])
    return dt, z, sol.stats()["iter_count"]


def casadi_opti_row(args) -> dict:
    """One Opti solve (set-up of the derivative functions included) with the flag off and on:
    ``hexapod.compiled(False)`` vs ``hexapod.compiled(True)``, for a tiny function."""
    from generated.casadi import hexapod as hc

    case = "casadi_compiled_opti_solve_unicycle"
    compiled, how = find_casadi_compiled(
        hc.unicycle, quick=args.quick, label="generated.casadi.hexapod.unicycle"
    )
    if compiled is None:
        return missing_row(case, how, "s")
    runs: dict[bool, list] = {False: [], True: []}
    for _ in range(1 if args.quick else 7):
        for flag in (False, True):
            runs[flag].append(_unicycle_plan(hc.compiled(flag)))
    z_sx, z_c = runs[False][0][1], runs[True][0][1]
    if np.abs(z_c - z_sx).max() > 1e-8 * np.abs(z_sx).max():
        return missing_row(case, "the two solutions differ", "s")
    iters = {flag: runs[flag][0][2] for flag in runs}
    return make_row(
        case,
        med([r[0] for r in runs[True]]),
        "the same solve with hexapod.compiled(False) (SX unicycle)",
        med([r[0] for r in runs[False]]),
        "s",
        note=f"opti.solve() wall time, {len(runs[True])} interleaved solves each, medians; "
        f"{iters[False]} / {iters[True]} IPOPT iterations, the same solution (1e-8 rel); the "
        f"unicycle is 21 instructions, so the call overhead of the external derivatives "
        f"dominates; {how}",
    )


def casadi_derivative_rows(args) -> list[dict]:
    """What IPOPT evaluates in casadi.Opti: the MX Jacobian of hexapod rhs(x, u, p) w.r.t.
    (x, u) and the Hessian of sumsqr(rhs), with the SX function and with its compiled form."""
    import casadi as ca

    from generated.casadi import hexapod as hc

    label = "generated.casadi.hexapod.rhs"
    compiled, how = find_casadi_compiled(hc.rhs, quick=args.quick, label=label)
    cases = ("casadi_compiled_opti_jacobian", "casadi_compiled_opti_hessian")
    if compiled is None:
        return [missing_row(case, how, "ns") for case in cases]
    x, u = ca.MX.sym("x", 12), ca.MX.sym("u", 24)
    xs = np.array([0, 0, -0.15, 0.05, 0.02, 0.1, 0.3, 0.01, 0.02, 0.01, 0.02, 0.03])
    us = np.random.default_rng(0).uniform(-1, 1, 24)
    calls, outs, keep = {}, {}, []
    for key, fn in (("sx", hc.rhs), ("c", ca.Function(compiled))):
        y, xu = fn(x, u, hc.params()), ca.vertcat(x, u)
        for what, expr in (("jac", ca.jacobian(y, xu)), ("hess", ca.hessian(ca.sumsqr(y), xu)[0])):
            expr = ca.densify(expr)  # the two may differ in structural zeros
            out = np.zeros(expr.shape[::-1])  # column-major
            keep.append(_buffer_caller(ca.Function(f"{what}_{key}", [x, u], [expr]), (xs, us), out))
            calls[f"{what}_{key}"], outs[f"{what}_{key}"] = keep[-1][1], out
    for name in calls:
        calls[name]()
    for what in ("jac", "hess"):
        ref = outs[f"{what}_sx"]
        if np.abs(outs[f"{what}_c"] - ref).max() > TOLERANCE * np.abs(ref).max():
            return [missing_row(case, f"{what}: compiled and SX differ", "ns") for case in cases]
    number, repeats = (20, 3) if args.quick else (300, 15)
    timers = {k: timeit.Timer("call()", globals={"call": c}) for k, c in calls.items()}
    ns = _interleaved_ns(timers, number, repeats)
    common = (
        f"{how}; casadi.Function of the MX expression through casadi.FunctionBuffer, timeit "
        f"{number} x {repeats} interleaved, medians; the same numbers (1e-9 rel)"
    )
    return [
        make_row(
            cases[0],
            ns["jac_c"],
            "the same with the SX rhs",
            ns["jac_sx"],
            "ns",
            ops=OPS.get("hexapod_rhs"),
            note=f"d rhs/d(x, u) (12 x 36), forward derivatives fwd1_rhs; {common}",
        ),
        make_row(
            cases[1],
            ns["hess_c"],
            "the same with the SX rhs",
            ns["hess_sx"],
            "ns",
            ops=OPS.get("hexapod_rhs"),
            note=f"Hessian of sumsqr(rhs) w.r.t. (x, u) (36 x 36), forward-over-reverse "
            f"fwd1_adj1_rhs; {common}",
        ),
    ]


def casadi_eval_row(g, compiled, q, p, number: int, repeats: int, ops) -> dict:
    """The evaluation alone (FunctionBuffer), compiled external vs the SX virtual machine."""
    import casadi as ca

    out_c, out_g = np.zeros((22, 22)), np.zeros((22, 22))
    keep = [_buffer_caller(ca.Function(compiled), (q, p), out_c), _buffer_caller(g, (q, p), out_g)]
    keep[0][1](), keep[1][1]()
    if np.abs(out_c - out_g).max() > TOLERANCE * np.abs(out_g).max():
        return missing_row("casadi_compiled_eval_vs_sx_eval", "FunctionBuffer outputs differ")
    calls = dict(zip("cg", (b[1] for b in keep), strict=True))
    timers = {k: timeit.Timer("call()", globals={"call": c}) for k, c in calls.items()}
    ns = _interleaved_ns(timers, 5 * number, repeats)
    return make_row(
        "casadi_compiled_eval_vs_sx_eval",
        ns["c"],
        "the same SX Function evaluated by CasADi's virtual machine",
        ns["g"],
        "ns",
        ops=ops,
        note="quadruped mass_matrix through casadi.FunctionBuffer (inputs and output bound to "
        "NumPy arrays, no per-call conversion: what a numeric call costs besides CasADi's "
        f"Python argument handling); timeit {5 * number} x {repeats} interleaved, medians",
    )


def casadi_c_rows(f, compiled, q, p, args, cflags, ops) -> list[dict]:
    """-fPIC with vs without -fno-semantic-interposition, and vs the same C without -fPIC,
    timed in one C program."""
    plain_flags = tuple(x for x in cflags if x != "-fno-semantic-interposition")
    plain, how = find_casadi_compiled(f, plain_flags, quick=args.quick)
    case = "casadi_compiled_c_semantic_interposition"
    if plain is None:
        return [missing_row(case, how, "ns")]
    calls, repeats = (500, 5) if args.quick else (2000, 201)  # fine interleaving: shared CPU
    static_source = compiled.library.parent / f"{compiled.library.parent.name.split('-')[0]}_0.c"
    libs = {"fnsi": str(compiled.library), "plain": str(plain.library), "static": "static"}
    ns, diff = casadi_c_times(libs, static_source, q, p, calls, repeats)
    if diff > TOLERANCE * np.abs(np.array(compiled(q, p))).max():
        return [missing_row(case, f"the three builds disagree by {diff:.3g}; not reported")]
    common = (
        f"CasADi's generated C of quadruped mass_matrix called through a pointer from one C "
        f"program, {calls} calls x {repeats} interleaved repeats, medians; outputs agree to "
        f"{diff:.1g}"
    )
    return [
        make_row(
            case,
            ns["fnsi"],
            f"the same library built {' '.join(plain_flags)}",
            ns["plain"],
            "ns",
            ops=ops,
            note=f"legdyn's flags {' '.join(cflags)} (gcc may inline casadi_sq) vs without "
            f"-fno-semantic-interposition ({how}); {common}",
        ),
        make_row(
            "casadi_compiled_c_vs_no_pic",
            ns["fnsi"],
            "the same C linked into the program, -O3 -fno-pie -no-pie",
            ns["static"],
            "ns",
            ops=ops,
            note=f"the shared library ({' '.join(cflags)}) vs no -fPIC at all; {common}",
        ),
    ]


# ---------------------------------------------------------------------------------------------
# 5. derive


def _derive_cache_warm() -> bool:
    """Whether ``python -m derive`` would copy every model from its cache (no derivation)."""
    code = (
        "from derive.pipeline import is_cached; from derive.models import MODELS;"
        "print(all(is_cached(m) for m in MODELS))"
    )
    out = subprocess.run([PY, "-c", code], cwd=ROOT, capture_output=True, text=True)
    return out.stdout.strip() == "True"


def _derive(out: Path, *flags: str) -> tuple[float, str]:
    t0 = time.perf_counter()
    proc = subprocess.run(
        [PY, "-m", "derive", "--out", str(out), *flags], cwd=ROOT, capture_output=True, text=True
    )
    dt = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"python -m derive {' '.join(flags)} failed: {proc.stderr[-2000:]}")
    return dt, proc.stdout


def derive_rows(args, tmp: Path) -> list[dict]:
    out = tmp / "derived" / "generated"
    cold_kw = {"bound": 30.0, "bound_on": "legdyn", "anchor": "bound (30 s)", "anchor_value": 30.0}
    noop_kw = {"bound": 2.0, "bound_on": "legdyn", "anchor": "bound (2 s)", "anchor_value": 2.0}
    rows = []
    cold = None
    if args.quick:
        rows.append(missing_row("derive_cold", "skipped in --quick", "s", **cold_kw))
    else:
        log("derive: cold (--no-cache), all models ...")
        try:
            cold, text = _derive(out, "--no-cache")
        except RuntimeError as e:
            rows.append(missing_row("derive_cold", f"FAILED: {e}", "s", error=True, **cold_kw))
            rows.append(
                missing_row("derive_noop", "not run: the cold derive failed", "s", **noop_kw)
            )
            return rows
        n_files = re.search(r"wrote (\d+) files", text)
        rows.append(
            make_row(
                "derive_cold",
                cold,
                cold_kw["anchor"],
                30.0,
                "s",
                bound=30.0,
                bound_on="legdyn",
                note="python -m derive --no-cache --out <tmp>, all models, wall time"
                + (f", {n_files.group(1)} files" if n_files else ""),
            )
        )
    warm = _derive_cache_warm()
    prime_note = ""
    if not warm and args.quick:
        why = (
            "skipped in --quick: the derive cache is not warm for the current sources "
            "(a no-op run would derive)"
        )
        rows.append(missing_row("derive_noop", why, "s", **noop_kw))
        return rows
    prime = None
    try:
        if not warm:
            log("derive: priming the derive cache (the cold run writes none) ...")
            prime, _ = _derive(out)
            prime_note = (
                f"; the cache was cold: a priming run (cached derive, all misses) took "
                f"{prime:.1f} s"
            )
        noop, text = _derive(out)
    except RuntimeError as e:
        rows.append(missing_row("derive_noop", f"FAILED: {e}", "s", error=True, **noop_kw))
        return rows
    hits = len(re.findall(r": cached", text))
    rows.append(
        make_row(
            "derive_noop",
            noop,
            "derive_cold (same run)" if cold else noop_kw["anchor"],
            cold if cold else 2.0,
            "s",
            bound=2.0,
            bound_on="legdyn",
            note=f"python -m derive --out <same tmp> with the cache, wall time; {hits} models "
            f"from the cache{prime_note}",
            priming_s=prime,
        )
    )
    return rows


# ---------------------------------------------------------------------------------------------
# 6. memory


def memory_rows(args) -> list[dict]:
    n = 1_000_000
    out_bytes = n * 22 * 22 * 8
    bound_mb = (out_bytes + 64 * 2**20) / 2**20
    rows = []
    for backend, case in (("numpy", "numpy_batch_peak_memory"), ("c", "c_batch_peak_memory")):
        log(f"memory: {backend} mass_matrix on {n} states (RLIMIT_AS {args.mem_cap_gb} GB) ...")
        proc = subprocess.run(
            [PY, str(BENCH / "memprobe.py"), backend, str(n), "--cap-gb", str(args.mem_cap_gb)],
            cwd=ROOT,
            capture_output=True,
            text=True,
        )
        try:
            res = json.loads(proc.stdout.strip().splitlines()[-1])
        except (IndexError, json.JSONDecodeError):
            rows.append(
                missing_row(
                    case,
                    f"probe crashed (exit {proc.returncode}): {proc.stderr[-500:]}",
                    "MB",
                    bound=bound_mb,
                    bound_on="legdyn",
                )
            )
            continue
        delta_mb = res["delta_bytes"] / 2**20
        note = (
            "fresh process: peak resident set during the call ("
            + ("VmHWM, reset first" if res.get("peak_reset") else "ru_maxrss")
            + f") minus the resident set before it (imports, the {n}x22 input: "
            f"{res['baseline_bytes'] / 2**20:.0f} MB); bound = output + 64 MB; "
            f"{res['seconds']:.1f} s"
        )
        if not res["ok"]:
            note = (
                f"FAILED: {res['error'] or 'bad output'} under RLIMIT_AS {args.mem_cap_gb} GB: "
                f"the figure is the peak reached before failing (a lower bound); " + note
            )
        rows.append(
            make_row(
                case,
                delta_mb,
                f"output size ({n} x 484 doubles)",
                out_bytes / 2**20,
                "MB",
                ops=OPS.get("quadruped_mass_matrix"),
                bound=bound_mb,
                bound_on="legdyn",
                note=note,
                failed=not res["ok"],
            )
        )
        if not res["ok"]:
            rows[-1]["met"] = False
    return rows


# ---------------------------------------------------------------------------------------------
# 7. operation counts


def ops_rows() -> list[dict]:
    rows = []
    for fn, case, bound in (
        ("quadruped_mass_matrix", "quadruped_mass_matrix_ops", 1000),
        ("quadruped_inverse_dynamics", "quadruped_inverse_dynamics_ops", None),
    ):
        ops = OPS.get(fn)
        rows.append(
            make_row(
                case,
                float(ops) if ops is not None else None,
                "bound" if bound else "",
                float(bound) if bound else None,
                "ops",
                ops=ops,
                bound=float(bound) if bound else None,
                bound_on="legdyn" if bound else None,
                note=f"{fn}: operations stated in generated/c/quadruped.h",
            )
        )
    return rows


# ---------------------------------------------------------------------------------------------
# output


def _fmt(x, unit: str = "") -> str:
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "**no**"
    if isinstance(x, int):
        return str(x)
    if unit == "rel" or (x != 0 and abs(x) < 1e-3):
        return f"{x:.2g}"
    if abs(x) >= 100:
        return f"{x:,.0f}"
    return f"{x:.3g}"


def write_markdown(path: Path, rows: list[dict], info: dict, raw: dict, args) -> str:
    b = raw.get("build", {})
    lines = [
        "# legdyn benchmark" + (" (--quick)" if args.quick else ""),
        "",
        f"`python bench/run.py{' --quick' if args.quick else ''} --out {args.out}` "
        f"on {info.get('date')}, git {info.get('git')}"
        f"{' (dirty)' if info.get('git_dirty') else ''}.",
        "ratio = legdyn / anchor, both measured in this run; `met` compares the bounded "
        "quantity (`bound_on`) with `bound`. Timings are medians of interleaved repeats on a "
        "shared machine.",
        "",
        "| machine | |",
        "| --- | --- |",
        f"| CPU | {info.get('cpu')} ({info.get('simd', '')}) |",
        f"| cores | {info.get('logical_cpus')} logical, {info.get('cpus_usable')} usable, "
        f"{info.get('physical_cores')} physical |",
        f"| memory | {info.get('memory_gb')} GB |",
        f"| load average | {', '.join(f'{x:.2f}' for x in info.get('loadavg_start', ()))} at the "
        f"start, {', '.join(f'{x:.2f}' for x in info.get('loadavg_end', ()))} at the end |",
        f"| C compiler | {info.get('cc')} |",
        f"| C++ compiler | {info.get('cxx')} |",
    ]
    for what, flags in b.get("flags", {}).items():
        lines.append(f"| flags: {what} | `{flags}` |")
    if b:
        comp = ", ".join(
            f"{k} {v:.1f} s" if v else f"{k} cached" for k, v in b.get("compile_s", {}).items()
        )
        lines.append(f"| harness build | {comp} (wall {b.get('wall_s', 0):.1f} s) |")
        if b.get("note"):
            lines.append(f"| harness note | {b['note']} |")
    lines.append(
        f"| Python | {info.get('python')}; numpy {info.get('numpy')}, casadi "
        f"{info.get('casadi')}, sympy {info.get('sympy')}, pin {info.get('pinocchio')}, "
        f"cffi {info.get('cffi')} |"
    )
    lines += [
        "",
        "| case | legdyn | anchor | anchor value | ratio | unit | ops | bound | met | note |",
        "| --- | ---: | --- | ---: | ---: | --- | ---: | ---: | --- | --- |",
    ]
    for r in rows:
        bound = _fmt(r["bound"], r["unit"])
        if r["bound"] is not None:
            bound = ("≥ " if r.get("at_least") else "") + bound
            bound += f" ({'ratio' if r['bound_on'] == 'ratio' else r['unit']})"
        lines.append(
            "| "
            + " | ".join(
                [
                    f"`{r['case']}`",
                    _fmt(r["legdyn"], r["unit"]),
                    r["anchor"].replace("|", "/"),
                    _fmt(r["anchor_value"], r["unit"]),
                    _fmt(r["ratio"]) if r["ratio"] is None or r["unit"] != "rel" else "—",
                    r["unit"],
                    _fmt(r["ops"]),
                    bound,
                    _fmt(r["met"]) if r["met"] is not None else "—",
                    r.get("note", "").replace("|", "/"),
                ]
            )
            + " |"
        )
    text = "\n".join(lines) + "\n"
    path.write_text(text, encoding="utf-8")
    return text


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python bench/run.py", description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="smoke-test sizes (see the docstring)")
    parser.add_argument("--out", type=Path, default=ROOT / "out", help="folder for bench.json/.md")
    parser.add_argument("--repeats", type=int, default=25, help="C harness repeats (>= 15)")
    parser.add_argument(
        "--mem-cap-gb", type=float, default=12.0, help="RLIMIT_AS of the memory probes"
    )
    parser.add_argument(
        "--only",
        nargs="*",
        choices=["c", "python", "lambdify", "casadi", "derive", "memory", "ops", "urdf"],
        help="run only these sections (rows of the others are written as not measured)",
    )
    parser.add_argument(
        "--reuse-derived",
        action="store_true",
        help="URDF robots: reuse a cached derivation (its cold time is the one measured then)",
    )
    args = parser.parse_args(argv)
    if not args.quick and args.repeats < 15:
        parser.error("--repeats must be >= 15 (or use --quick)")
    args.out.mkdir(parents=True, exist_ok=True)
    info = machine_info()
    raw: dict = {"machine": info, "quick": args.quick}
    rows: list[dict] = []
    problems: list[str] = []
    tmp = Path(tempfile.mkdtemp(prefix="legdyn-bench-"))
    sections = [
        ("c", lambda: c_rows(args, tmp, raw)),
        ("python", lambda: python_rows(args)),
        ("lambdify", lambda: lambdify_rows(args)),
        ("casadi", lambda: casadi_rows(args)),
        ("derive", lambda: derive_rows(args, tmp)),
        ("memory", lambda: memory_rows(args) if not args.quick else []),
        ("ops", ops_rows),
        ("urdf", lambda: urdf_bench.urdf_rows(args, tmp, raw, make_row, missing_row)),
    ]
    t_start = time.perf_counter()
    try:
        for name, run in sections:
            if args.only and name not in args.only:
                continue
            t0 = time.perf_counter()
            log(f"== {name}")
            try:
                got = run()
            except Exception as e:
                traceback.print_exc()
                problems.append(f"{name}: {type(e).__name__}: {e}")
                rows.append(
                    missing_row(
                        f"{name}_error", f"section failed: {type(e).__name__}: {e}", error=True
                    )
                )
                continue
            if name == "c":
                got, failed = got
                if failed:
                    problems.append("c: M/tau check against Pinocchio failed")
            problems += [f"{r['case']}: {r['note']}" for r in got if r.get("error")]
            rows += got
            raw.setdefault("section_s", {})[name] = time.perf_counter() - t0
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if args.quick:
        names = {r["case"] for r in rows}
        if "numpy_batch_peak_memory" not in names and (not args.only or "memory" in args.only):
            rows.append(missing_row("numpy_batch_peak_memory", "skipped in --quick", "MB"))
    # every named case present, in order, then the extra rows
    present = {r["case"]: r for r in rows}
    for case in CASES:
        if case not in present:
            rows.append(missing_row(case, "not measured in this run"))
    order = {c: i for i, c in enumerate(CASES)}
    rows.sort(key=lambda r: order.get(r["case"], len(CASES)))
    info["loadavg_end"] = os.getloadavg()
    raw["total_s"] = time.perf_counter() - t_start
    raw["problems"] = problems
    (args.out / "bench.json").write_text(json.dumps(rows, indent=1) + "\n", encoding="utf-8")
    (args.out / "bench_raw.json").write_text(json.dumps(raw, indent=1, default=str) + "\n")
    text = write_markdown(args.out / "bench.md", rows, info, raw, args)
    print(text)
    log(
        f"bench: wrote {args.out / 'bench.json'}, bench.md, bench_raw.json "
        f"in {raw['total_s']:.0f} s"
    )
    for p in problems:
        log(f"bench: PROBLEM: {p}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
