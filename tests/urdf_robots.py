"""Derive a URDF robot into a temporary generated-like folder and import its three backends.

The URDF lookup and the isolated import live in :mod:`derive.urdf.examples` (the studies use
them too); this module keeps the session-wide derivations of the tests.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

from derive.pipeline import derive_spec
from derive.urdf.examples import BACKENDS, example_robot
from derive.urdf.examples import import_isolated as _import_isolated
from derive.urdf.model import build_model
from derive.urdf.parse import load

__all__ = ["BACKENDS", "_import_isolated", "example_robot"]


@dataclass(frozen=True)
class DerivedRobot:
    """A derived URDF robot: its model spec, the folder and the imported backend modules."""

    name: str
    path: Path
    spec: object
    folder: Path
    modules: dict[str, ModuleType]
    seconds: float
    cpu_seconds: float


def derive_robot(
    path: Path,
    name: str,
    out: Path,
    frames: tuple[str, ...] = (),
    base: str = "floating",
    derivatives: bool = False,
    backends: tuple[str, ...] = BACKENDS,
) -> DerivedRobot:
    """Parse ``path``, build its model as ``name``, derive it into ``out/generated`` and import
    its NumPy, CasADi and C modules (the C one compiles on import, cached under
    ``$LEGDYN_CACHE``). ``seconds`` and ``cpu_seconds`` time parse, build and derive (not the
    C compile)."""
    t0, c0 = time.perf_counter(), time.process_time()
    tree = dataclasses.replace(load(path, base=base), name=name)
    spec = build_model(tree, frames, derivatives=derivatives)
    derive_spec(spec, out / "generated")
    seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
    modules = _import_isolated(out, name, backends)
    return DerivedRobot(name, Path(path), spec, out / "generated", modules, seconds, cpu)


ROBOTS = {
    "solo12": "solo_description/robots/solo12.urdf",
    "a1": "a1_description/urdf/a1.urdf",
}
_DERIVED: dict[str, DerivedRobot] = {}


def derived_robot(name: str, tmp_path_factory) -> DerivedRobot:
    """``ROBOTS[name]`` derived once a session, shared by every test module that asks
    (``tmp_path_factory``: pytest's session factory, for the folder)."""
    if name not in _DERIVED:
        out = tmp_path_factory.mktemp(f"urdf_{name}")
        _DERIVED[name] = derive_robot(example_robot(ROBOTS[name]), name, out)
    return _DERIVED[name]


SYNTHETIC = {"mixed": "floating", "fixed_base": "fixed"}  # preset -> base
_SYNTHETIC: dict[str, DerivedRobot] = {}


def derived_synthetic(name: str, tmp_path_factory) -> DerivedRobot:
    """The synthetic preset ``name`` (:func:`derive.urdf.synthetic.preset`, seed 3) written to
    a URDF and derived once a session as ``syn_<name>``, with the base of :data:`SYNTHETIC`."""
    from derive.urdf.synthetic import preset

    if name not in _SYNTHETIC:
        folder = tmp_path_factory.mktemp(f"urdf_syn_{name}")
        path = folder / f"{name}.urdf"
        path.write_text(preset(name, seed=3), encoding="utf-8")
        _SYNTHETIC[name] = derive_robot(path, f"syn_{name}", folder, base=SYNTHETIC[name])
    return _SYNTHETIC[name]


_WITH_DERIVATIVES: dict[str, DerivedRobot] = {}


def derived_with_derivatives(name: str, tmp_path_factory) -> DerivedRobot:
    """A robot with the two derivative functions, derived once a session, in every backend:
    ``ROBOTS[name]`` or a synthetic preset of :data:`SYNTHETIC` (seed 3). Their C runs as a
    chain of parts (derive/codegen/c_parts.py): solo12's compiles in about 25 s of CPU."""
    from derive.urdf.synthetic import preset

    if name not in _WITH_DERIVATIVES:
        folder = tmp_path_factory.mktemp(f"urdf_d_{name}")
        if name in ROBOTS:
            path, base = example_robot(ROBOTS[name]), "floating"
        else:
            path, base = folder / f"{name}.urdf", SYNTHETIC[name]
            path.write_text(preset(name, seed=3), encoding="utf-8")
        _WITH_DERIVATIVES[name] = derive_robot(
            path, f"d_{name}", folder, base=base, derivatives=True, backends=BACKENDS
        )
    return _WITH_DERIVATIVES[name]
