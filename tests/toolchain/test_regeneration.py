"""Regeneration is deterministic: two derivations with different PYTHONHASHSEED give the same
bytes, and both equal the committed generated/ (what `make check-generated` enforces)."""

from __future__ import annotations

import filecmp
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _derive(out: Path, seed: str) -> None:
    env = {**os.environ, "PYTHONHASHSEED": seed}
    subprocess.run(
        [sys.executable, "-m", "derive", "hexapod", "--no-cache", "--out", str(out)],
        cwd=ROOT,
        env=env,
        check=True,
        capture_output=True,
    )


def _files(d: Path) -> list[str]:
    return sorted(
        str(p.relative_to(d)) for p in d.rglob("*") if p.is_file() and "__pycache__" not in p.parts
    )


def test_two_hash_seeds_same_bytes_as_committed(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    _derive(a, "1")
    _derive(b, "12345")
    files = _files(a)
    assert files == _files(b)
    assert "c/hexapod.c" in files and "equations/hexapod.md" in files
    for rel in files:
        assert (a / rel).read_bytes() == (b / rel).read_bytes(), rel
    model_files = [f for f in files if "hexapod" in f]
    _, mismatch, errors = filecmp.cmpfiles(a, ROOT / "generated", model_files, shallow=False)
    assert not mismatch and not errors, f"committed generated/ is stale: {mismatch or errors}"


def test_no_dates_paths_or_versions_in_headers(tmp_path):
    text = (ROOT / "generated/c/hexapod.c").read_text()
    assert str(ROOT) not in text
    assert "sympy" not in text.lower().split("*/")[0]
    assert "2026" not in text
