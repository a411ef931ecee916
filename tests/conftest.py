"""Shared fixtures (the three backends of each generated model) and the test lanes.

Lanes: ``make test`` runs everything; ``make test-fast`` (``pytest -m "not slow"``) skips the
costly classes below, and still runs every model and backend at a few states. A test is slow
if it carries ``@pytest.mark.slow`` itself, or if its module or node id is listed here (one
place to see what the fast lane leaves out, and why).
"""

from __future__ import annotations

import importlib

import numpy as np
import pytest

BACKENDS = ("numpy", "c", "casadi")
# DESIGN.md's promise for every generated C source: C99, warning-free under these flags.
STRICT_CFLAGS = ("-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror")


# Whole modules, by the class of cost that makes them slow.
SLOW_MODULES = {
    "tests/backends/test_sanitizers.py": "compiler: ASan/UBSan build and run",
    "tests/backends/test_c_optimized.py": "compiler: flavours, sin/cos ulp programs",
    "tests/backends/test_c_sources.py": "compiler: strict -Werror builds, the C-only program",
    "tests/backends/test_casadi_compiled.py": "compiler: CasADi's generated C",
    "tests/derivation/test_accuracy.py": "50-digit mpmath evaluation of every function",
    "tests/toolchain/test_regeneration.py": "subprocess derives of every model",
    "tests/toolchain/test_toolchain.py": "subprocess derives and cold C builds",
    "tests/toolchain/test_bench_smoke.py": "the benchmark driver and its C harness",
    "tests/studies/": "the studies: integrations and optimisations",
}
# Single tests: symbolic rebuilds and long integrations.
SLOW_TESTS = {
    "tests/derivation/test_derivation.py::test_rotation_is_orthonormal": "symbolic simplify",
    "tests/derivation/test_derivation.py::test_equations_document_names_each_known_slip": (
        "symbolic rebuild of the hexapod"
    ),
    "tests/derivation/test_quadruped.py::test_closed_chain_four_bar": "symbolic rebuild",
    "tests/derivation/test_quadruped.py::test_robot_crba_equals_noc_mass_matrix": "symbolic",
    "tests/derivation/test_quadruped.py::test_energy_conserved_without_friction_and_actuation": (
        "long integration"
    ),
    "tests/derivation/test_tripod_contact.py::test_accelerations_against_central_differences": (
        "limit-cycle integrations"
    ),
    "tests/derivation/test_tripod_contact.py::test_mean_reaction_with_impulses_is_weight": (
        "full-stride integrations"
    ),
    "tests/derivation/test_tripod_contact.py::test_cpg_reaches_requested_limit_cycle": (
        "limit-cycle integrations"
    ),
    "tests/backends/test_fastcall.py::test_no_references_or_memory_leak": "10^5-call loops",
    "tests/backends/test_properties.py::test_huge_batch_in_c_matches_numpy": "10^6-state batch",
}


def pytest_collection_modifyitems(config, items):
    """Mark the tests of :data:`SLOW_MODULES` and :data:`SLOW_TESTS` slow."""
    root = config.rootpath
    for item in items:
        path = item.path.relative_to(root).as_posix()
        node = f"{path}::{item.originalname}"
        if node in SLOW_TESTS or any(path.startswith(m) for m in SLOW_MODULES):
            item.add_marker(pytest.mark.slow)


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
