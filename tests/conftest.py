"""Shared fixtures: the three backends of each generated model."""

from __future__ import annotations

import importlib

import numpy as np
import pytest

BACKENDS = ("numpy", "c", "casadi")
# DESIGN.md's promise for every generated C source: C99, warning-free under these flags.
STRICT_CFLAGS = ("-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror")


def backend(name: str, model: str = "hexapod"):
    """The generated module ``generated.<name>.<model>``."""
    return importlib.import_module(f"generated.{name}.{model}")


@pytest.fixture(scope="session")
def hx_np():
    return backend("numpy")


@pytest.fixture(scope="session")
def hx_c():
    return backend("c")


@pytest.fixture(scope="session")
def hx_ca():
    return backend("casadi")


@pytest.fixture()
def rng():
    return np.random.default_rng(20261213)


def rot_x(a):
    """Elementary rotation about x by ``a`` (NumPy), for independent kinematics in tests."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a):
    """Elementary rotation about y by ``a`` (NumPy)."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(a):
    """Elementary rotation about z by ``a`` (NumPy)."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def call(module, fn: str, *args):
    """Call a generated function of any backend; outputs as float arrays of the documented
    shapes (a CasADi call returns DM matrices, reshaped here; it is never batched)."""
    out = getattr(module, fn)(*args)
    outs = out if isinstance(out, (tuple, list)) else (out,)
    shapes = [s for _, s in module.FUNCTIONS[fn]["outputs"]]
    res = [
        np.asarray(o.full()).reshape(s) if hasattr(o, "full") else np.asarray(o)
        for o, s in zip(outs, shapes, strict=True)
    ]
    return res[0] if len(res) == 1 else res
