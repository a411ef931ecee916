"""Papers are cited by authors, title and year wherever a reader sees them (DESIGN.md).

The team's shorthand for the papers (their file names, "seed 000", the notes file "AUDIT.md")
must not reach a generated file; every generated function names the paper its equations come
from, and every model's equations document and Python modules give the full reference.
"""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest

from derive.models import MODELS

ROOT = Path(__file__).resolve().parents[2]
SHORTHAND = re.compile(r"seed|audit", re.IGNORECASE)


def _generated_text_files() -> list[Path]:
    files = [p for p in (ROOT / "generated").rglob("*") if p.is_file()]
    return sorted(p for p in files if "__pycache__" not in p.parts and p.suffix != ".so")


def test_no_team_shorthand_in_generated_files():
    hits = [
        f"{p.relative_to(ROOT)}:{k}: {line.strip()[:80]}"
        for p in _generated_text_files()
        for k, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
        if SHORTHAND.search(line)
    ]
    assert hits == []


def _cites() -> tuple[str, ...]:
    """Every short citation a model defines (its own paper and any other it cites)."""
    found = []
    for name in MODELS:
        mod = importlib.import_module(MODELS[name])
        found += [getattr(mod, a) for a in ("CITE", "HEXAPOD_CITE") if hasattr(mod, a)]
    return tuple(sorted(set(found)))


@pytest.mark.parametrize("model", list(MODELS))
def test_every_function_names_its_paper(model):
    generated = importlib.import_module(f"generated.numpy.{model}")
    cites = _cites()
    missing = [
        name
        for name, entry in generated.FUNCTIONS.items()
        if not any(f"({c}, " in entry["doc"] for c in cites)
    ]
    assert missing == [], f"{model}: functions without a cited paper: {missing}"


@pytest.mark.parametrize("model", list(MODELS))
def test_full_reference_in_the_document_and_the_python_modules(model):
    text = (ROOT / "generated" / "equations" / f"{model}.md").read_text(encoding="utf-8")
    paper = re.search(r"^Paper: (.+?)\. Equation numbers", text, re.MULTILINE)
    assert paper and '"' in paper.group(1), f"{model}: no full reference with a title"
    for backend in ("numpy", "casadi"):
        doc = importlib.import_module(f"generated.{backend}.{model}").__doc__
        assert f"Paper: {paper.group(1)}." in doc, f"{backend}.{model}: reference missing"
