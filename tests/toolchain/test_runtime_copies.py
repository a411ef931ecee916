"""The runtime of generated/ is copied from real sources (derive/codegen/runtime/) with a stamp.

Each backend's PACKAGE_FILES names a source and its copy: the committed copy must be the
source with the stamp line added to its docstring, nothing else, so that the source (linted,
read in an editor) is the truth and a hand edit of the copy shows here.
"""

from __future__ import annotations

import ast

import pytest

from derive.codegen.backend import BACKENDS, Backend
from derive.codegen.common import STAMP
from derive.codegen.render import ROOT, RUNTIME, stamped

FILES = [(src, out) for b in BACKENDS for src, out in b.PACKAGE_FILES]


def test_every_backend_is_a_backend():
    assert all(isinstance(b, Backend) for b in BACKENDS)
    assert len({out for _, out in FILES}) == len(FILES)  # no output written twice


@pytest.mark.parametrize(("source", "output"), FILES, ids=[o for _, o in FILES])
def test_the_committed_copy_is_the_source_with_the_stamp(source, output):
    copy = (ROOT / "generated" / output).read_text(encoding="utf-8")
    assert copy == stamped(source, STAMP)
    stamp = f"{STAMP}; source derive/codegen/runtime/{source}.\n"
    assert copy.count(stamp) == 1
    original = (RUNTIME / source).read_text(encoding="utf-8")
    assert copy.split('"""', 2)[2] == original.split('"""', 2)[2]  # the code, byte for byte
    doc, doc0 = ast.get_docstring(ast.parse(copy)), ast.get_docstring(ast.parse(original))
    assert doc.replace(stamp.strip(), "").split() == doc0.split()  # the docstring's words


def test_a_source_without_a_docstring_is_refused(tmp_path, monkeypatch):
    monkeypatch.setattr("derive.codegen.render.RUNTIME", tmp_path)
    (tmp_path / "bad.py").write_text("import os\n")
    with pytest.raises(ValueError, match=r"bad\.py: expected a Python file opening with a doc"):
        stamped("bad.py", STAMP)
    (tmp_path / "joined.py").write_text('"""Summary.\nno blank line\n"""\n')
    with pytest.raises(ValueError, match=r"joined\.py: the docstring's first line"):
        stamped("joined.py", STAMP)
