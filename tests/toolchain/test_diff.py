"""``python -m derive diff``: textual and mathematical changes told apart."""

from __future__ import annotations

from derive.diff import compare, parse


def _record(temps=(), **outputs):
    inputs = {"x": ["x", "y", "q", "r", "I_z", "I_I", "S", "N"]}
    fn = {"inputs": inputs, "temps": [list(t) for t in temps], "outputs": outputs}
    return {"m": {"model": "m", "functions": {"f": fn}}}


def test_textual_change_is_not_a_mathematical_one():
    old = _record(y=["x*(y + 1)", "sin(x)**2 + cos(x)**2"])
    new = _record(y=["x*y + x", "1"])
    lines, blocking = compare(old, new, set())
    assert lines == ["m.f.y: textual change only (same mathematics)"] and blocking == 0


def test_mathematical_change_shows_both_forms_and_blocks_unless_allowed():
    old, new = _record(y=["I_z*q*r", "S + N"]), _record(y=["I_I*q*r", "S + N"])
    lines, blocking = compare(old, new, set())
    assert lines[0] == "m.f.y: MATHEMATICAL CHANGE" and blocking == 1
    assert "old: I_z*q*r" in lines[1] and "new: I_I*q*r" in lines[2]
    _, blocking = compare(old, new, {"m.f"})
    assert blocking == 0


def test_new_temporaries_same_result_is_textual():
    old = _record(y=["x*y + x*q"])
    new = _record(temps=[("t0", "x")], y=["t0*(y + q)"])
    lines, blocking = compare(old, new, set())
    assert lines == ["m.f.y: textual change only (same mathematics)"] and blocking == 0


def test_unchanged_added_and_removed():
    old = _record(y=["x"], z=["1"])
    new = _record(y=["x"], w=["2"])
    lines, _ = compare(old, new, set())
    assert lines == ["m.f.w: added", "m.f.y: unchanged", "m.f.z: removed"]


def test_names_that_are_sympy_objects_stay_symbols():
    e = parse("N*S + E*I + Piecewise((x, x > 0), (0, True))")
    assert {s.name for s in e.free_symbols} == {"N", "S", "E", "I", "x"}
