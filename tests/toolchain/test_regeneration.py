"""Regeneration is deterministic: two derivations of every model with different PYTHONHASHSEED
give the same bytes, and both equal the committed generated/ (what `make check-generated`
enforces)."""

from __future__ import annotations

import filecmp
import os
import subprocess
import sys
from pathlib import Path

import pytest

from derive.models import MODELS

ROOT = Path(__file__).resolve().parents[2]


def _derive(out: Path, seed: str) -> None:
    env = {**os.environ, "PYTHONHASHSEED": seed}
    subprocess.run(
        [sys.executable, "-m", "derive", *MODELS, "--no-cache", "--out", str(out)],
        cwd=ROOT,
        env=env,
        check=True,
        capture_output=True,
    )


def _files(d: Path) -> list[str]:
    return sorted(
        str(p.relative_to(d)) for p in d.rglob("*") if p.is_file() and "__pycache__" not in p.parts
    )


@pytest.mark.slow
def test_two_hash_seeds_same_bytes_as_committed(tmp_path):
    """Every model (and the package files), derived under hash seeds 1 and 12345: the same
    file list, the same bytes, and the bytes of the committed generated/."""
    a, b = tmp_path / "a", tmp_path / "b"
    _derive(a, "1")
    _derive(b, "12345")
    files = _files(a)
    assert files == _files(b)
    for model in MODELS:
        assert f"c/{model}.c" in files and f"numpy/{model}.py" in files, model
    for rel in files:
        assert (a / rel).read_bytes() == (b / rel).read_bytes(), rel
    _, mismatch, errors = filecmp.cmpfiles(a, ROOT / "generated", files, shallow=False)
    assert not mismatch and not errors, f"committed generated/ is stale: {mismatch or errors}"


def test_no_dates_paths_or_versions_in_headers(tmp_path):
    text = (ROOT / "generated/c/hexapod.c").read_text()
    assert str(ROOT) not in text
    assert "sympy" not in text.lower().split("*/")[0]
    assert "2026" not in text
