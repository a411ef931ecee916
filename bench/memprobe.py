"""Peak memory of one big quadruped mass-matrix batch, in a fresh process (bench/run.py).

``python bench/memprobe.py {numpy,c} N [--cap-gb G]``: prints one JSON object with the
resident set just before the call (imports and the N x 22 input made: the baseline), the peak
resident set during the call (VmHWM, reset to the baseline first through /proc/self/clear_refs;
``ru_maxrss`` where that is not available), the output size, and the error if the call failed.
The address space is capped (RLIMIT_AS, default 12 GB) so that a backend holding all its
temporaries fails with MemoryError instead of taking the machine.
"""

from __future__ import annotations

import json
import resource
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


def _status_bytes(field: str) -> int | None:
    """``VmRSS`` / ``VmHWM`` of this process from /proc/self/status, in bytes (None elsewhere)."""
    try:
        text = Path("/proc/self/status").read_text()
    except OSError:
        return None
    for line in text.splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) * 1024
    return None


def _reset_peak() -> bool:
    """Reset the peak resident set (VmHWM) to the current one (Linux >= 4.0)."""
    try:
        Path("/proc/self/clear_refs").write_text("5")
    except OSError:
        return False
    return True


def _peak_bytes() -> int:
    hwm = _status_bytes("VmHWM")
    if hwm is not None:
        return hwm
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # KiB on Linux


def main(argv: list[str]) -> int:
    import argparse

    parser = argparse.ArgumentParser()
    parser.add_argument("backend", choices=["numpy", "c"])
    parser.add_argument("n", type=int)
    parser.add_argument("--cap-gb", type=float, default=12.0)
    args = parser.parse_args(argv)

    import numpy as np

    if args.backend == "numpy":
        from generated.numpy import quadruped as mod
    else:
        from generated.c import quadruped as mod
    p = mod.default_params()
    rng = np.random.default_rng(0)
    q = rng.random((args.n, 22))  # one array, no temporaries
    q *= 2.0
    q -= 1.0
    mod.mass_matrix(q[:2], p)  # warm: first-call costs are not the batch's
    cap = int(args.cap_gb * 1e9)
    resource.setrlimit(resource.RLIMIT_AS, (cap, resource.getrlimit(resource.RLIMIT_AS)[1]))
    reset = _reset_peak()
    # the baseline: what is resident now (imports, the input); the peak is reset to it when the
    # kernel allows, else it is the peak so far (then transient earlier peaks hide some growth)
    base = _status_bytes("VmRSS") if reset else _peak_bytes()
    if base is None:
        base = _peak_bytes()
    out = {"backend": args.backend, "n": args.n, "cap_bytes": cap, "baseline_bytes": base}
    out["peak_reset"] = reset
    out["output_bytes"] = args.n * 22 * 22 * 8
    t0 = time.perf_counter()
    try:
        M = mod.mass_matrix(q, p)
        out["ok"] = bool(M.shape == (args.n, 22, 22) and np.isfinite(M[-1]).all())
        out["error"] = None
    except MemoryError as e:
        out["ok"] = False
        out["error"] = f"MemoryError: {e}"[:300]
    out["seconds"] = time.perf_counter() - t0
    out["peak_bytes"] = _peak_bytes()
    out["delta_bytes"] = out["peak_bytes"] - base
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
