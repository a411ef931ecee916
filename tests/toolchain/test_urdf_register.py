"""``python -m derive add-urdf`` and ``package`` (derive/urdf/register.py), in temporary folders.

add-urdf writes a model module and a URDF copy, derives them, and on bad input exits 2 with a
message naming the file and element and writes nothing; package makes a standalone copy that
runs with numpy, cffi and casadi only. The numbers the packaged functions return are checked
against Pinocchio on the same URDF.
"""

from __future__ import annotations

import importlib.metadata
import json
import os
import re
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import derive.models
from derive.__main__ import main
from derive.codegen.render import ROOT
from derive.urdf import register
from derive.urdf.parse import load
from derive.urdf.synthetic import Features, synthetic_urdf

ROBOTS = Path(
    str(
        importlib.metadata.distribution("example-robot-data").locate_file(
            "cmeel.prefix/share/example-robot-data/robots"
        )
    )
)
SOLO12 = ROBOTS / "solo_description/robots/solo12.urdf"
TINY = synthetic_urdf(Features(links=1, branching=False, continuous=0.0), seed=1, name="tiny")


def dirs(tmp_path: Path) -> tuple[Path, Path, list[str]]:
    models, generated = tmp_path / "models", tmp_path / "generated"
    models.mkdir(parents=True, exist_ok=True)
    return models, generated, ["--models-dir", str(models), "--generated", str(generated)]


def everything(folder: Path) -> list[Path]:
    return sorted(p for p in folder.rglob("*")) if folder.exists() else []


def run_package(pkg_dir: Path, code: str, cache: Path, python: str = sys.executable) -> dict:
    """Run ``code`` in a fresh interpreter that sees only ``pkg_dir`` (no repo, no derive),
    with its own C cache ``cache`` (so the C backend is compiled there)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["LEGDYN_CACHE"] = str(cache)
    prelude = f"import json, sys\nsys.path.insert(0, {str(pkg_dir)!r})\n"
    done = subprocess.run(
        [python, "-I", "-c", prelude + textwrap.dedent(code)],
        cwd=pkg_dir,
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def pinocchio_mass_matrix(path: Path, q: np.ndarray, fixed: bool) -> np.ndarray:
    pin = pytest.importorskip("pinocchio")
    model = (
        pin.buildModelFromUrdf(str(path))
        if fixed
        else pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    )
    data = model.createData()
    mass = pin.crba(model, data, q)
    return np.triu(mass) + np.triu(mass, 1).T


CALL = """
import numpy as np
from {name}.numpy import {name} as a
from {name}.c import {name} as b
from {name}.casadi import {name} as c
q = np.array({q})
p = a.params()
out = {{k: np.asarray(m.mass_matrix(q, p), dtype=float).tolist() for k, m in
        (("numpy", a), ("c", b), ("casadi", c))}}
tops = {{m.split(".")[0] for m in sys.modules}}
out["modules"] = sorted(tops & {{"derive", "generated", "sympy"}})
print(json.dumps(out))
"""


def test_add_urdf_and_package_tiny(tmp_path, capsys):
    """A 2-joint fixed-base robot: registered, derived, packaged, equal to Pinocchio's M."""
    models, generated, hidden = dirs(tmp_path)
    urdf = tmp_path / "tiny.urdf"
    urdf.write_text(TINY)
    rc = main(["add-urdf", str(urdf), "--name", "tiny_arm", "--base", "fixed", *hidden])
    assert rc == 0, capsys.readouterr().err
    assert "add-urdf: model 'tiny_arm': wrote tiny_arm.py, tiny_arm.urdf" in capsys.readouterr().out
    assert (models / "tiny_arm.urdf").read_bytes() == urdf.read_bytes()
    model = (models / "tiny_arm.py").read_text()
    assert 'BASE = "fixed"' in model and 'URDF = Path(__file__).with_name("tiny_arm.urdf")' in model
    lint = subprocess.run(
        [
            str(Path(sys.executable).parent / "ruff"),
            "check",
            "--config",
            str(ROOT / "pyproject.toml"),
            str(models / "tiny_arm.py"),
        ],
        capture_output=True,
        text=True,
    )
    assert lint.returncode == 0, lint.stdout
    for rel in (
        "numpy/tiny_arm.py",
        "casadi/tiny_arm.py",
        "c/tiny_arm.py",
        "c/tiny_arm.c",
        "c/tiny_arm.h",
        "equations/tiny_arm.md",
    ):
        assert (generated / rel).is_file(), rel
    # the same name again is refused, and nothing changes
    before = [(p, p.stat().st_mtime_ns) for p in everything(tmp_path)]
    assert main(["add-urdf", str(urdf), "--name", "tiny_arm", *hidden]) == 2
    assert "--name 'tiny_arm': a model of that name exists" in capsys.readouterr().err
    assert [(p, p.stat().st_mtime_ns) for p in everything(tmp_path)] == before

    out = tmp_path / "pkg"
    assert main(["package", "tiny_arm", "--out", str(out), "--generated", str(generated)]) == 0
    assert (out / "tiny_arm" / "c" / "tiny_arm.c").is_file()
    q = np.array([0.4])
    result = run_package(out, CALL.format(name="tiny_arm", q=q.tolist()), tmp_path / "cache")
    assert result.pop("modules") == []  # neither derive, generated nor sympy imported
    expected = pinocchio_mass_matrix(urdf, q, fixed=True)
    for backend, mass in result.items():
        np.testing.assert_allclose(mass, expected, rtol=1e-12, atol=1e-14, err_msg=backend)
    # a second package into the same folder is refused
    assert main(["package", "tiny_arm", "--out", str(out), "--generated", str(generated)]) == 2
    assert "exists" in capsys.readouterr().err


BAD_URDF = TINY.replace('<axis xyz="', '<axis xyz="0 0 0" old="', 1)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["{bad}", "--name", "robot"], r"bad.urdf:\d+: joint '\w+': axis must be non-zero"),
        (["{dir}/none.urdf", "--name", "robot"], r"none.urdf: no such file"),
        (["{good}", "--name", "2legs"], r"--name '2legs': must be a Python identifier"),
        (["{good}", "--name", "class"], r"--name 'class': is a Python keyword"),
        (["{good}", "--name", "hexapod"], r"--name 'hexapod': a model of that name exists"),
        (["{good}", "--name", "numpy"], r"--name 'numpy': would shadow the Python module"),
        (["{good}", "--name", "_x"], r"--name '_x': must not start with '_'"),
        (
            ["{good}", "--name", "robot", "--frames", "link_0,toe"],
            r"good.urdf: frame 'toe': not a link of robot 'tiny'",
        ),
    ],
)
def test_add_urdf_bad_input_writes_nothing(tmp_path, capsys, args, message):
    models, generated, hidden = dirs(tmp_path / "root")
    (tmp_path / "bad.urdf").write_text(BAD_URDF)
    (tmp_path / "good.urdf").write_text(TINY)
    paths = {"bad": tmp_path / "bad.urdf", "good": tmp_path / "good.urdf", "dir": tmp_path}
    argv = [a.format(**paths) for a in args]
    assert main(["add-urdf", *argv, *hidden]) == 2
    err = capsys.readouterr().err
    assert err.startswith("add-urdf: ")
    assert re.search(message, err), err
    assert everything(models) == [] and not generated.exists()


def test_add_urdf_rolls_back_when_the_derive_fails(tmp_path, capsys):
    """A <mimic> joint parses but the engine refuses it: exit 2, both files removed."""
    models, generated, hidden = dirs(tmp_path)
    urdf = tmp_path / "mimic.urdf"
    urdf.write_text(synthetic_urdf(Features(links=2, branching=False, mimic=True), seed=2))
    assert main(["add-urdf", str(urdf), "--name", "mimicry", *hidden]) == 2
    err = capsys.readouterr().err
    assert "mimic" in err and "nothing written" in err
    assert everything(models) == [] and not generated.exists()
    assert "mimicry" not in derive.models.MODELS


def test_add_urdf_bad_base_is_an_argument_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        main(["add-urdf", str(SOLO12), "--name", "x", "--base", "hovering"])
    assert stop.value.code == 2
    assert "--base: invalid choice: 'hovering'" in capsys.readouterr().err


def test_package_refuses_an_underived_model(tmp_path, capsys):
    assert main(["package", "ghost", "--out", str(tmp_path)]) == 2
    assert "NAME 'ghost': not derived" in capsys.readouterr().err
    assert everything(tmp_path) == []


def test_rewrite_imports():
    text = (
        "from generated import _runtime as _rt\nfrom generated.c import _build\n"
        'importlib.import_module(f"generated.c.{_name}")\n"generated by derive"\n'
    )
    assert register.rewrite_imports(text, "solo12") == (
        "from solo12 import _runtime as _rt\nfrom solo12.c import _build\n"
        'importlib.import_module(f"solo12.c.{_name}")\n"generated by derive"\n'
    )


def register_and_package(root: Path, urdf: Path, name: str, *extra: str) -> tuple[Path, float]:
    """``add-urdf`` in a subprocess (as a user runs it), then ``package``; the package folder
    and the add-urdf wall time."""
    _, generated, hidden = dirs(root)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "derive", "add-urdf", str(urdf), "--name", name, *extra, *hidden],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    seconds = time.perf_counter() - start
    assert done.returncode == 0, done.stderr[-3000:]
    out = root / "pkg"
    assert register.package(name, out, generated_dir=generated) == out / name
    return out, seconds


@pytest.fixture(scope="module")
def solo12_package(tmp_path_factory):
    return register_and_package(tmp_path_factory.mktemp("solo12"), SOLO12, "solo12")


@pytest.mark.slow
def test_solo12_add_urdf_and_package(solo12_package, tmp_path):
    out, seconds = solo12_package
    print(f"add-urdf solo12: {seconds:.1f} s")
    rng = np.random.default_rng(7)
    quaternion = rng.normal(size=4)
    q = np.concatenate(
        [rng.normal(size=3), quaternion / np.linalg.norm(quaternion), rng.uniform(-1, 1, 12)]
    )
    result = run_package(out, CALL.format(name="solo12", q=q.tolist()), tmp_path / "cache")
    assert result.pop("modules") == []
    expected = pinocchio_mass_matrix(SOLO12, q, fixed=False)
    for backend, mass in result.items():
        np.testing.assert_allclose(mass, expected, rtol=1e-10, atol=1e-12, err_msg=backend)


@pytest.mark.slow
def test_package_runs_in_a_fresh_venv(solo12_package, tmp_path):
    """Only numpy, cffi, casadi (and setuptools, for cffi's build) installed: it imports and
    computes solo12's M equal to Pinocchio's (rtol 1e-10)."""
    out, _ = solo12_package
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    python = str(venv / "bin" / "python")
    pins = ["numpy==2.4.6", "cffi==2.1.1", "casadi==3.8.2", "setuptools"]
    install = subprocess.run(
        [python, "-m", "pip", "install", "--quiet", *pins],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert install.returncode == 0, install.stderr[-3000:]
    listed = subprocess.run(
        [python, "-m", "pip", "list", "--format=json"], capture_output=True, text=True, check=True
    )
    installed = {p["name"].lower() for p in json.loads(listed.stdout)}
    assert not installed & {"sympy", "pin", "legdyn", "yourdfpy", "jinja2"}
    q = np.concatenate([[0.1, -0.2, 0.3], [0.0, 0.0, 0.0, 1.0], np.linspace(-1, 1, 12)])
    cache = tmp_path / "cache"  # empty: the fresh venv compiles the C with its own cffi
    result = run_package(out, CALL.format(name="solo12", q=q.tolist()), cache, python=python)
    assert any(cache.rglob("*solo12*")), "the C backend was not compiled in the fresh venv"
    assert result.pop("modules") == []
    expected = pinocchio_mass_matrix(SOLO12, q, fixed=False)
    for backend, mass in result.items():
        np.testing.assert_allclose(mass, expected, rtol=1e-10, atol=1e-12, err_msg=backend)


@pytest.mark.slow
def test_a1_add_urdf_with_frames(tmp_path):
    """a1 (rotated and omitted origins, many fixed joints) with --frames: M and the frame
    positions of the leaves and the extra frames equal Pinocchio's (rtol 1e-10)."""
    pin = pytest.importorskip("pinocchio")
    a1 = ROBOTS / "a1_description/urdf/a1.urdf"
    out, seconds = register_and_package(tmp_path, a1, "a1", "--frames", "trunk,FR_thigh")
    print(f"add-urdf a1: {seconds:.1f} s")
    rng = np.random.default_rng(11)
    quaternion = rng.normal(size=4)
    q = np.concatenate(
        [rng.normal(size=3), quaternion / np.linalg.norm(quaternion), rng.uniform(-1, 1, 12)]
    )
    code = CALL.format(name="a1", q=q.tolist()).replace(
        "print(json.dumps(out))",
        'out["frames"] = list(a.FRAME_NAMES)\n'
        "n = len(b.FUNCTIONS['frame_positions']['inputs'])\n"  # (q): kinematics only
        'out["positions"] = np.asarray(b.frame_positions(*(q, p)[:n])).tolist()\n'
        "print(json.dumps(out))",
    )
    result = run_package(out, code, tmp_path / "cache")
    assert result.pop("modules") == []
    frames, positions = result.pop("frames"), np.array(result.pop("positions"))
    leaves = list(load(a1).leaves)  # every leaf link, in file order: feet, imu, shoulders
    assert {"FR_foot", "FL_foot", "RR_foot", "RL_foot"} <= set(leaves)
    assert frames == [*leaves, "trunk", "FR_thigh"]
    expected = pinocchio_mass_matrix(a1, q, fixed=False)
    for backend, mass in result.items():
        np.testing.assert_allclose(mass, expected, rtol=1e-10, atol=1e-12, err_msg=backend)
    model = pin.buildModelFromUrdf(str(a1), pin.JointModelFreeFlyer())
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    for name, position in zip(frames, positions, strict=True):
        frame = model.getFrameId(name, pin.FrameType.BODY)
        np.testing.assert_allclose(position, data.oMf[frame].translation, rtol=0, atol=1e-12)
