"""The toolchain loses nothing: atomic derive, the C build cache, threads."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import derive.__main__ as derive_main
from derive import pipeline
from generated.c import _build
from generated.c import hexapod as hx_c

ROOT = Path(__file__).resolve().parents[2]


def _snapshot(d: Path) -> dict[str, bytes]:
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


@pytest.mark.parametrize("step", ["derive", "render", "interrupt"])
def test_failed_derive_leaves_the_output_untouched(tmp_path, monkeypatch, capsys, step):
    """A model that raises, a template that fails, or Ctrl-C: exit 1, the output folder is
    byte-for-byte as before, and the message names the model and the step."""
    out = tmp_path / "generated"
    out.mkdir()
    (out / "sentinel.txt").write_text("committed")
    before = _snapshot(out)

    def boom(*_a, **_k):
        if step == "interrupt":
            raise KeyboardInterrupt
        raise RuntimeError("injected failure")

    class Broken:
        build = staticmethod(boom)

    if step == "render":
        monkeypatch.setattr(pipeline, "render", boom)
    else:
        monkeypatch.setattr(pipeline, "load", lambda name: Broken)
    rc = derive_main.main(["hexapod", "--no-cache", "--out", str(out)])
    assert rc == 1
    assert _snapshot(out) == before
    assert not any(p.name.startswith(".derive-") for p in tmp_path.iterdir())
    err = capsys.readouterr().err
    want = {
        "derive": "hexapod: derive failed",
        "render": "hexapod: render failed",
        "interrupt": "hexapod: derive interrupted",
    }[step]
    assert want in err and "left untouched" in err


def _import_in_subprocess(env: dict[str, str]) -> subprocess.CompletedProcess:
    code = "from generated.c import hexapod; print(hexapod.kinematics([0]*6, [1]*6)[0])"
    return subprocess.Popen(
        [sys.executable, "-c", code],
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def test_two_cold_imports_at_once_both_succeed(tmp_path):
    """Two processes importing generated.c on an empty cache both build and load (atomic
    rename), and the cache ends with one module for the source hash."""
    env = {**os.environ, "LEGDYN_CACHE": str(tmp_path / "cache")}
    procs = [_import_in_subprocess(env) for _ in range(2)]
    for p in procs:
        out, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
        assert float(out) == 1.0
    built = list((tmp_path / "cache").glob("_legdyn_hexapod_*"))
    assert len(built) == 1
    assert not list((tmp_path / "cache").glob(".build-*"))


def test_changed_source_is_rebuilt(tmp_path, monkeypatch):
    """Editing the C source changes the hash, so the next load compiles a new module."""
    src = tmp_path / "src"
    src.mkdir()
    for f in ("hexapod.c", "hexapod.h"):
        shutil.copy(ROOT / "generated/c" / f, src / f)
    monkeypatch.setenv("LEGDYN_CACHE", str(tmp_path / "cache"))
    cdef = hx_c._CDEF
    _build.load("hexapod", cdef, here=src)
    with (src / "hexapod.c").open("a") as fh:
        fh.write("\n/* edited */\n")
    _ffi, lib = _build.load("hexapod", cdef, here=src)
    assert len(list((tmp_path / "cache").glob("_legdyn_hexapod_*"))) == 2
    assert hasattr(lib, "hexapod_body_dynamics")


def test_missing_compiler_says_what_to_install(tmp_path):
    env = {**os.environ, "LEGDYN_CACHE": str(tmp_path / "cache"), "CC": "/nonexistent/cc"}
    p = _import_in_subprocess(env)
    _out, err = p.communicate(timeout=300)
    assert p.returncode != 0
    assert "could not compile hexapod.c" in err and "Install a C compiler" in err


def test_batch_functions_are_thread_safe():
    """Four threads calling the C batch path at once (cffi releases the GIL) give the same
    bytes as serial calls."""
    rng = np.random.default_rng(7)
    p = hx_c.default_params()
    xs = [
        np.concatenate(
            [
                rng.uniform(-0.3, 0.3, (20_000, 6)) + np.array([0, 0, -0.14, 0, 0, 0]),
                rng.uniform(-0.3, 0.3, (20_000, 6)),
            ],
            axis=1,
        )
        for _ in range(8)
    ]
    us = [
        np.concatenate([rng.uniform(-0.3, 0.3, (20_000, 18)), np.ones((20_000, 6))], axis=1)
        for _ in range(8)
    ]
    serial = [hx_c.rhs(x, u, p) for x, u in zip(xs, us, strict=True)]
    with ThreadPoolExecutor(max_workers=4) as pool:
        threaded = list(pool.map(lambda xu: hx_c.rhs(xu[0], xu[1], p), zip(xs, us, strict=True)))
    for a, b in zip(serial, threaded, strict=True):
        assert a.tobytes() == b.tobytes()


def test_unchanged_model_comes_from_the_cache(tmp_path, monkeypatch, capsys):
    """A second derivation with nothing changed copies the model's files from the cache (same
    bytes); a changed source (another cache key) derives it again."""
    monkeypatch.setattr(pipeline, "CACHE", tmp_path / "cache")
    a, b = tmp_path / "a", tmp_path / "b"
    assert derive_main.main(["hexapod", "--out", str(a)]) == 0
    assert "hexapod: cached" not in capsys.readouterr().out
    assert derive_main.main(["hexapod", "--out", str(b)]) == 0
    assert "hexapod: cached" in capsys.readouterr().out
    assert _snapshot(a) == _snapshot(b)
    monkeypatch.setattr(pipeline, "cache_key", lambda name: "changed")
    assert derive_main.main(["hexapod", "--out", str(b)]) == 0
    assert "hexapod: cached" not in capsys.readouterr().out


def _fake_derive(version: str):
    """A stand-in for :func:`pipeline.derive_model` that writes three small files a model
    (valid Python and C, so the real format step runs on them), tagged with ``version``."""

    def derive_model(name: str, out: Path) -> list[Path]:
        files = {
            out / "numpy" / f"{name}.py": f"VERSION = {version!r}\n",
            out / "c" / f"{name}.c": f"/* {version} */\nint {name}_version(void) {{ return 1; }}\n",
            out / "c" / f"{name}.h": f"/* {version} */\nint {name}_version(void);\n",
        }
        for path, text in files.items():
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
        return list(files)

    return derive_model


TWO_MODELS = ["hexapod", "tripod_contact"]


@pytest.fixture()
def committed(tmp_path, monkeypatch):
    """An output tree written by a successful run of two models (version "old")."""
    monkeypatch.setenv("LEGDYN_JOBS", "1")  # in-process, so the patches below apply
    monkeypatch.setattr(pipeline, "derive_model", _fake_derive("old"))
    out = tmp_path / "generated"
    pipeline.generate(TWO_MODELS, out, use_cache=False)
    assert 'VERSION = "old"' in (out / "numpy" / "tripod_contact.py").read_text()
    monkeypatch.setattr(pipeline, "derive_model", _fake_derive("new"))
    return out


def test_two_models_replace_the_tree(committed):
    """The control: without a failure the new files replace the old ones."""
    pipeline.generate(TWO_MODELS, committed, use_cache=False)
    for name in TWO_MODELS:
        assert 'VERSION = "new"' in (committed / "numpy" / f"{name}.py").read_text()


def test_failure_in_the_format_step_leaves_the_tree(committed, monkeypatch):
    before = _snapshot(committed)

    def broken(_files):
        raise RuntimeError("injected format failure")

    monkeypatch.setattr(pipeline, "format_python", broken)
    with pytest.raises(pipeline.StepError, match="format failed"):
        pipeline.generate(TWO_MODELS, committed, use_cache=False)
    assert _snapshot(committed) == before
    assert not any(p.name.startswith(".derive-") for p in committed.parent.iterdir())


@pytest.mark.parametrize(
    "when",
    [
        "first",
        "middle",
    ],
)
def test_failure_while_moving_files_leaves_the_tree(committed, monkeypatch, when):
    """os.replace fails on the first or on a middle file of the move into the output: the
    tree must stay as it was (old files, none new), and no temporary folder is left."""
    before = _snapshot(committed)
    real_replace, real_derive_all = os.replace, pipeline.derive_all
    state = {"armed": False, "calls": 0, "fail_at": 1 if when == "first" else len(before) // 2}

    def derive_all(*args, **kwargs):
        files = real_derive_all(*args, **kwargs)
        state["armed"] = True  # only the moves into the output count
        return files

    def replace(src, dst):
        if state["armed"]:
            state["calls"] += 1
            if state["calls"] == state["fail_at"]:
                state["failed"] = True
                raise OSError(28, "injected: no space left on device")
        return real_replace(src, dst)

    monkeypatch.setattr(pipeline, "derive_all", derive_all)
    monkeypatch.setattr(pipeline.os, "replace", replace)
    with pytest.raises(OSError, match="injected"):
        pipeline.generate(TWO_MODELS, committed, use_cache=False)
    monkeypatch.setattr(pipeline.os, "replace", real_replace)
    assert state.get("failed") and state["fail_at"] >= 1  # the rollback moves files back
    assert not any(p.name.startswith(".derive-") for p in committed.parent.iterdir())
    assert _snapshot(committed) == before
