"""URDF robots in the benchmark: the generated C of solo12 and a1 against Pinocchio C++.

The rows of ``python bench/run.py`` (section ``urdf``; ``--only urdf`` runs it alone). For each
robot of example-robot-data (the URDF stays in the installed package, never copied into the
repository):

1. the URDF is derived at bench time (parse, build, derive: :func:`derive_cold`, in a fresh
   interpreter, timed) into ``<cache>/urdfrobots/<robot>-<key>/generated``, ``<cache>`` being
   bench/cbuild.py's :func:`cbuild.cache_dir`; ``key`` hashes the URDF and the derive and
   template sources, so a later ``--quick`` run reuses it;
2. one binary (bench/urdf_harness.cpp) links the generated ``<robot>.c`` built three ways (the
   portable source -O3 -march=native; the same with -DLEGDYN_OPTIMIZED; and -O2 without
   -march, what a portable build gives; ``--quick``: not the -O2 one), adam's CasADi functions
   generated to C when adam-robotics (the bench extra) is installed and reads the URDF,
   bench/urdf_kernels.c (the floor: the joint angles' sines and cosines alone, and the stores
   of the function's nonzero outputs alone: structural zeros can be stored wider) and
   bench/urdf_pinocchio.cpp (Pinocchio 4.1, header-only, the same flags); every object is
   cached by a hash of what it is built from;
3. the harness checks, at the one timed state, that every flavour equals Pinocchio (M against
   crba symmetrised, LOCAL and WORLD; tau against rnea; ddq against aba, LOCAL and WORLD; nle
   against nonLinearEffects; the frame Jacobians against computeJointJacobians +
   getFrameJacobian LOCAL_WORLD_ALIGNED) to 1e-10 relative, else nothing is timed; its
   portable outputs are checked again here against Pinocchio from Python (the same tolerance),
   which is also the check when the harness has no Pinocchio side (``--quick`` when the
   Pinocchio object is not cached);
4. the cases run interleaved (every repeat runs every case once, in a rotated order); a row's
   ``legdyn`` and ``anchor_value`` are medians, ``ratio`` their quotient, ``ratio_paired`` the
   median of the per-repeat quotients with a distribution-free 95 % interval (order
   statistics of the binomial(n, 1/2)).

Rows per robot: ``<robot>_{rnea,crba,aba,frame_jacobians}_c`` and ``..._c_optimized`` (targets
of issue 13 beside them), ``<robot>_nle_c``, ``solo12_*_c_o2`` (the -O2 build),
``<robot>_check``, ``<robot>_derive_cold``, ``<robot>_c_compile``, ``<robot>_ops``.

The derivatives (issue 15; :func:`derivative_rows`): the robot derived a second time with
``build_model(..., derivatives=True)`` (its own cache entry, ``d<robot>-<key>``; its C is 14x
the plain one's and compiles in minutes, so the plain rows keep the plain build), its portable
and optimised C in a second binary of the same harness with Pinocchio's
``computeRNEADerivatives`` / ``computeABADerivatives`` (urdf_pinocchio_derivatives.cpp,
-DURDF_PIN_DERIVATIVES), checked at the timed state to 1e-9 relative (each matrix; Pinocchio's
Minv symmetrised) in the harness and from Python, a failed check an error row. Rows
``<robot>_{rnea,aba}_derivatives_c`` (targets 0.30, 0.35) and ``..._c_optimized``,
``<robot>_derivatives_check``, ``<robot>_derivatives_c_compile``,
``<robot>_derivatives_derive_cold``; and CasADi: ``<robot>_aba_derivatives_casadi_explicit_vs_ad``
(the generated ``forward_dynamics_derivatives`` against CasADi's AD of the generated
``forward_dynamics`` through ``integrate``, SX) and ``..._casadi_compiled_explicit_vs_ad``.
``--quick``: all of these only from the cache (the derivation, the compiled C), else rows that
say they were skipped (CI's cold cache: deriving takes about a minute, the C minutes).
"""

from __future__ import annotations

import ast
import json
import math
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
import timeit
from dataclasses import dataclass
from pathlib import Path

BENCH = Path(__file__).resolve().parent
ROOT = BENCH.parent
for _p in (str(BENCH), str(ROOT), str(ROOT / "tests")):
    if _p not in sys.path:
        sys.path.insert(0, _p)

import cbuild  # noqa: E402
import numpy as np  # noqa: E402

ROBOTS = {
    "solo12": "solo_description/robots/solo12.urdf",
    "a1": "a1_description/urdf/a1.urdf",
}
"""The benchmarked robots: example-robot-data's URDF, below its ``robots`` folder."""

ALGORITHMS = ("rnea", "crba", "aba", "frame_jacobians")
TARGETS = {"rnea": 0.15, "crba": 0.25, "aba": 0.18, "frame_jacobians": 0.25}
"""Issue 13's targets, legdyn / Pinocchio, portable C; the optimised flavour: 0.12 each."""
TARGET_OPTIMIZED = 0.12
TOLERANCE = 1e-10
O2_ROBOTS = ("solo12",)
"""Robots whose generated C is also built -O2 without -march (what a portable build gives)."""

FUNCTION = {
    "rnea": "inverse_dynamics",
    "crba": "mass_matrix",
    "aba": "forward_dynamics",
    "frame_jacobians": "frame_jacobians",
    "nle": "nonlinear_effects",
}
ANCHOR = {
    "rnea": "pinocchio::rnea",
    "crba": "pinocchio::crba (upper triangle only)",
    "aba": "pinocchio::aba",
    "frame_jacobians": "pinocchio::computeJointJacobians + getFrameJacobian "
    "LOCAL_WORLD_ALIGNED for each frame",
    "nle": "pinocchio::nonLinearEffects",
}
STORES = {"rnea": "v", "crba": "M", "aba": "v", "frame_jacobians": "J", "nle": "v"}
O2_FLAGS = ("-std=c99", "-O2")
FLAVOUR_DOC = {
    "c": "portable C99, libm, -O3 -march=native",
    "c_optimized": "-DLEGDYN_OPTIMIZED (vectorised sin/cos), -O3 -march=native",
    "c_o2": "portable C99, -O2, no -march",
}


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


# ---------------------------------------------------------------------------------------------
# deriving a robot (in the cache folder)


def robot_urdf(robot: str) -> Path:
    from derive.urdf.examples import example_robot

    return example_robot(ROBOTS[robot])


def derive_folder(robot: str, derivatives: bool) -> Path:
    """The cache folder of ``robot``'s derivation, ``[d]<robot>-<key>``: the key hashes the
    URDF, the flag and every source a derivation depends on (derive/, templates/), as the
    studies' cache does (:func:`derive.urdf.examples.derive_key`)."""
    from derive.urdf.examples import derive_key

    key = derive_key(robot_urdf(robot), robot, (), "floating", derivatives)
    return robots_dir() / f"{'d' if derivatives else ''}{robot}-{key}"


def robots_dir() -> Path:
    # no "-" in the name: bench/cbuild.py's pruning of cached objects leaves it alone
    return cbuild.cache_dir() / "urdfrobots"


def derive_one(robot: str, out: Path, derivatives: bool = False) -> None:
    """Parse, build and derive ``robot`` into ``out/generated`` (run in a fresh interpreter by
    :func:`derive_cold`; ``derivatives``: with ``inverse_dynamics_derivatives`` and
    ``forward_dynamics_derivatives``); prints the seconds as JSON."""
    import dataclasses

    t0 = time.perf_counter()
    from derive.pipeline import derive_spec
    from derive.urdf.model import build_model
    from derive.urdf.parse import load

    t_import = time.perf_counter() - t0
    tree = dataclasses.replace(load(robot_urdf(robot), base="floating"), name=robot)
    spec = build_model(tree, (), derivatives=derivatives)
    t_build = time.perf_counter() - t0
    derive_spec(spec, out / "generated")
    print(
        json.dumps({"import_s": t_import, "build_s": t_build, "total_s": time.perf_counter() - t0})
    )


def derive_cold(robot: str, reuse: bool, derivatives: bool = False) -> tuple[Path, dict]:
    """The generated folder of ``robot`` and how it was derived (``{"wall_s", "cpu_s", ...,
    "cached"}``). ``reuse``: take the cached derivation when there is one (its figures are
    those measured when it was made); else derive afresh, cold, in a new interpreter.
    ``derivatives``: the model with its two derivative functions (build_model's flag), its
    own cache entry ``d<robot>-<key>`` (the key hashes the flag too)."""
    urdf = robot_urdf(robot)
    final = derive_folder(robot, derivatives)
    info_path = final / "derive.json"
    if reuse and info_path.exists():
        info = json.loads(info_path.read_text())
        info["cached"] = True
        return final / "generated", info
    robots_dir().mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f".{robot}-", dir=robots_dir()))
    log(f"urdf: deriving {robot} from {urdf.name} (cold, a new interpreter) ...")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(
        [
            sys.executable,
            str(Path(__file__).resolve()),
            "--derive-one",
            robot,
            str(work),
            *(["--derivatives"] if derivatives else []),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        shutil.rmtree(work, ignore_errors=True)
        raise RuntimeError(f"deriving {robot} failed: {proc.stderr[-3000:]}")
    inner = json.loads(proc.stdout.strip().splitlines()[-1])
    info = {
        "wall_s": wall,
        "cpu_s": (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime),
        **inner,
        "steps": [ln.strip() for ln in proc.stderr.splitlines() if f"{robot}: " in ln],
        "date": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
        "loadavg": os.getloadavg(),
        "urdf": urdf.name,
        "derivatives": derivatives,
        "cached": False,
    }
    (work / "derive.json").write_text(json.dumps(info, indent=1) + "\n")
    if final.exists():
        shutil.rmtree(final, ignore_errors=True)
    os.replace(work, final)
    log(f"urdf: derived {robot} in {wall:.1f} s wall, {info['cpu_s']:.1f} s CPU")
    return final / "generated", info


@dataclass(frozen=True)
class Names:
    q: tuple[str, ...]
    v: tuple[str, ...]
    frames: tuple[str, ...]
    params: tuple[str, ...]
    defaults: tuple[float, ...]


def read_names(gen: Path, robot: str) -> Names:
    """Q_NAMES, V_NAMES, FRAME_NAMES, PARAM_NAMES and the default parameters, read (as
    literals) from the generated NumPy module, which is not imported."""
    tree = ast.parse((gen / "numpy" / f"{robot}.py").read_text(encoding="utf-8"))
    found = {}
    for node in tree.body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1:
            target = node.targets[0]
            if isinstance(target, ast.Name) and target.id in (
                "Q_NAMES",
                "V_NAMES",
                "FRAME_NAMES",
                "PARAM_NAMES",
                "_DEFAULTS",
            ):
                found[target.id] = ast.literal_eval(node.value)
    return Names(
        found["Q_NAMES"],
        found["V_NAMES"],
        found["FRAME_NAMES"],
        found["PARAM_NAMES"],
        tuple(float(x) for x in found["_DEFAULTS"]),
    )


def trig_angles(c_source: str, robot: str) -> list[int]:
    """Indices in q of the angles whose sines and cosines ``<robot>_mass_matrix`` takes."""
    body = c_source.split(f"int {robot}_mass_matrix(", 1)[1].split("\n}\n", 1)[0]
    m = re.search(r"const double a_\[(\d+)\] = \{([^}]*)\};", body)
    if m is None:
        return []
    names = [x.strip() for x in m.group(2).split(",") if x.strip()]
    where = dict(re.findall(r"const double (\w+) = q\[(\d+)\];", body))
    return [int(where[n]) for n in names]


# ---------------------------------------------------------------------------------------------
# adam-robotics (the bench extra)


def adam_sources(robot: str, names: Names, out: Path) -> tuple[dict | None, str]:
    """Generate adam's mass-matrix and bias-force CasADi functions of ``robot`` as C into
    ``out/adam_<robot>.{c,h}`` (CasADi's code generator; the functions built as adam builds
    them, with its own CSE); returns their work sizes (None when adam is not installed) and
    a note."""
    try:
        from adam.casadi import KinDynComputations
        from adam.core.constants import Representations
    except ImportError as e:
        return None, f"adam-robotics not installed (the bench extra): {e}"
    g = names.defaults[names.params.index("g")]
    t0 = time.perf_counter()
    try:
        return _adam_sources(robot, names, out, g, t0, KinDynComputations, Representations)
    except Exception as e:  # adam's own limits (a1: a joint without <origin>) are a row note
        return None, f"adam-robotics failed on {robot_urdf(robot).name}: {type(e).__name__}: {e}"


def _adam_sources(robot, names, out, g, t0, KinDynComputations, Representations):
    """:func:`adam_sources` once adam is imported."""
    import casadi as cs

    kd = KinDynComputations(
        str(robot_urdf(robot)),
        joints_name_list=list(names.v[6:]),
        gravity=np.array([0.0, 0.0, -g, 0.0, 0.0, 0.0]),
    )
    kd.set_frame_velocity_representation(Representations.BODY_FIXED_REPRESENTATION)
    fns = {"adam_M": kd.mass_matrix_fun(), "adam_h": kd.bias_force_fun()}
    renamed = {}
    for name, f in fns.items():
        syms = f.sx_in()
        renamed[name] = cs.Function(name, syms, f.call(syms), {"cse": True})
    cg = cs.CodeGenerator(f"adam_{robot}.c", {"with_header": True})
    for f in renamed.values():
        cg.add(f)
    cg.generate(str(out) + os.sep)
    sizes = {
        name: {
            "arg": f.sz_arg(),
            "res": f.sz_res(),
            "iw": f.sz_iw(),
            "w": f.sz_w(),
            "instructions": f.n_instructions(),
        }
        for name, f in renamed.items()
    }
    sizes["build_s"] = time.perf_counter() - t0
    import adam

    version = getattr(adam, "__version__", None) or importlib_version("adam-robotics")
    return sizes, f"adam-robotics {version}, CasADi {cs.__version__} codegen"


def importlib_version(dist: str) -> str:
    import importlib.metadata

    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return "?"


def adam_glue(robot: str, adam: dict | None) -> list[str]:
    """C wrappers of adam's generated functions with static work arrays (urdf_api.h)."""
    if not adam:
        return ["", "const urdf_adam* const urdf_the_adam = NULL;"]
    lines = [""]
    for name in ("adam_M", "adam_h"):
        sz = adam[name]
        lines += [
            f"static const casadi_real* {name}_arg[{max(sz['arg'], 1)}];",
            f"static casadi_real* {name}_res[{max(sz['res'], 1)}];",
            f"static casadi_int {name}_iw[{max(sz['iw'], 1)}];",
            f"static casadi_real {name}_w[{max(sz['w'], 1)}];",
        ]
    lines += [
        "static int adam_mass_matrix(const double* H, const double* s, double* M) {",
        "  adam_M_arg[0] = H;",
        "  adam_M_arg[1] = s;",
        "  adam_M_res[0] = M;",
        "  return adam_M(adam_M_arg, adam_M_res, adam_M_iw, adam_M_w, 0);",
        "}",
        "static int adam_bias_force(const double* H, const double* s, const double* vb,",
        "                           const double* sdot, double* h) {",
        "  adam_h_arg[0] = H;",
        "  adam_h_arg[1] = s;",
        "  adam_h_arg[2] = vb;",
        "  adam_h_arg[3] = sdot;",
        "  adam_h_res[0] = h;",
        "  return adam_h(adam_h_arg, adam_h_res, adam_h_iw, adam_h_w, 0);",
        "}",
        "static const urdf_adam adam_table = {adam_mass_matrix, adam_bias_force};",
        "const urdf_adam* const urdf_the_adam = &adam_table;",
    ]
    return lines


# ---------------------------------------------------------------------------------------------
# the harness sources of one robot


def flavour_source(src: Path, robot: str, suffix: str, defines: tuple[str, ...], trig: list[int]):
    """Write ``<robot>_<suffix>.{c,h}`` beside ``src``: the generated C again, every function
    renamed ``<fn>_<suffix>``, under ``defines``; for the optimised flavour also its own sines
    and cosines of the joint angles (the static ``legdyn_sincos`` of the .c)."""
    gen = src.parent
    header = (gen / f"{robot}.h").read_text(encoding="utf-8")
    names = sorted(set(re.findall(rf"\bint\s+({robot}_\w+)\s*\(", header)))
    renamed = re.sub(rf"\b({'|'.join(names)})\b", rf"\1_{suffix}", header)
    guard = f"LEGDYN_{robot.upper()}_H"
    renamed = renamed.replace(guard, f"{guard}_{suffix.upper()}")
    (gen / f"{robot}_{suffix}.h").write_text(renamed, encoding="utf-8")
    lines = [f"#define {d} 1" for d in defines]
    lines += [f"#define {n} {n}_{suffix}" for n in names]
    lines += [f'#include "{robot}.c"', ""]
    if "LEGDYN_OPTIMIZED" in defines and trig:
        init = ", ".join(f"q[{k}]" for k in trig)
        lines += [
            f"void {robot}_limit_sincos_{suffix}(const double* q, double* s, double* c);",
            f"void {robot}_limit_sincos_{suffix}(const double* q, double* s, double* c) {{",
            f"  const double a[{len(trig)}] = {{{init}}};",
            f"  legdyn_sincos({len(trig)}, a, s, c);",
            "}",
            "",
        ]
    (gen / f"{robot}_{suffix}.c").write_text("\n".join(lines), encoding="utf-8")


def adapter_source(
    robot: str,
    flavours: list[tuple[str, str, str]],
    dims: dict,
    trig: list[int],
    adam: dict | None = None,
):
    """The C of ``urdf_the_robot`` (urdf_api.h): each flavour's functions behind one table,
    assigned with the real headers in view (so their types are checked); with ``adam`` (work
    sizes of adam's two CasADi functions), ``urdf_the_adam`` wrapping them."""
    lines = [
        f"/* The {robot} table of bench/urdf_harness.cpp, written by bench/urdf.py. */",
        "#include <stddef.h>",
        '#include "urdf_api.h"',
    ]
    if adam:
        lines.append(f'#include "adam_{robot}.h"')
    lines += adam_glue(robot, adam)
    for _, suffix, _ in flavours:
        lines.append(f'#include "{robot}{"_" + suffix if suffix else ""}.h"')
    init = ", ".join(f"q[{k}]" for k in trig) or "0.0"
    n = len(trig)
    lines += [
        "",
        "static void sincos_libm(const double* q, double* s, double* c) {",
        f"  const double a[{max(n, 1)}] = {{{init}}};",
        f"  urdf_limit_sincos_libm({n}, a, s, c);",
        "}",
    ]
    if any(s == "optimized" for _, s, _ in flavours) and trig:
        lines.append(f"void {robot}_limit_sincos_optimized(const double* q, double* s, double* c);")
    derivatives = dims.get("derivatives", False)
    lines.insert(3, '#include "urdf_derivatives_api.h"')
    lines += ["", f"static const urdf_flavour flavours[{len(flavours)}] = {{"]
    for name, suffix, flags in flavours:
        sfx = f"_{suffix}" if suffix else ""
        sincos = "sincos_libm" if not suffix else "NULL"
        if suffix == "optimized" and trig:
            sincos = f"{robot}_limit_sincos_optimized"
        fns = ", ".join(
            f"{robot}_{fn}{sfx}"
            for fn in (
                "mass_matrix",
                "inverse_dynamics",
                "forward_dynamics",
                "nonlinear_effects",
                "frame_jacobians",
            )
        )
        lines.append(f'    {{"{name}", "{flags}", {fns}, {sincos}}},')
    lines += [
        "};",
        "",
        f'const urdf_robot urdf_the_robot = {{"{robot}", {dims["nq"]}, {dims["nv"]}, '
        f"{dims['np']}, {dims['nf']}, {n}, {len(flavours)}, flavours}};",
        "",
    ]
    if derivatives:
        lines.append(f"static const urdf_derivative_flavour derivatives[{len(flavours)}] = {{")
        for _, suffix, _ in flavours:
            sfx = f"_{suffix}" if suffix else ""
            lines.append(
                f"    {{{robot}_inverse_dynamics_derivatives{sfx}, "
                f"{robot}_forward_dynamics_derivatives{sfx}}},"
            )
        lines += ["};", "const urdf_derivative_flavour* const urdf_the_derivatives = derivatives;"]
    else:
        lines.append("const urdf_derivative_flavour* const urdf_the_derivatives = NULL;")
    lines.append("")
    return "\n".join(lines)


def pinocchio_object(cxx_id: str, derivatives: bool = False) -> cbuild._Obj:
    """urdf_pinocchio.cpp's object (``derivatives``: urdf_pinocchio_derivatives.cpp's, which
    includes it and adds computeRNEADerivatives and computeABADerivatives)."""
    inc, eigen = cbuild.pinocchio_includes()
    src = BENCH / ("urdf_pinocchio_derivatives.cpp" if derivatives else "urdf_pinocchio.cpp")
    flags = [
        *cbuild.CXXFLAGS,
        *cbuild.PIN_DEFINES,
        *cbuild.PIN_QUIET,
        f"-I{BENCH}",
        f"-I{inc}",
        f"-I{eigen}",
    ]
    extra = (
        [(BENCH / n).read_bytes() for n in ("urdf_pinocchio.cpp", "urdf_derivatives_api.h")]
        if derivatives
        else []
    )
    key = cbuild._digest(
        src.read_bytes(),
        *extra,
        (BENCH / "urdf_api.h").read_bytes(),
        " ".join(flags),
        cxx_id,
        (inc / "pinocchio" / "config.hpp").read_bytes(),
        (eigen / "Eigen" / "src" / "Core" / "util" / "Macros.h").read_bytes(),
    )
    name = "urdf_pinocchio_derivatives" if derivatives else "urdf_pinocchio"
    return cbuild._Obj(name, [cbuild.CXX, *flags, "-c", str(src)], key)


@dataclass
class Built:
    exe: Path
    with_pinocchio: bool
    compile_s: dict[str, float]
    flags: dict[str, str]
    note: str
    ops: dict[str, int]
    ntrig: int
    adam: dict | None
    adam_note: str


class NotCached(RuntimeError):
    """A build that ``generated_cached_only`` allows only from the cache is not there."""


def build_harness(
    robot: str,
    gen: Path,
    names: Names,
    pinocchio: str,
    with_o2: bool = True,
    derivatives: bool = False,
    generated_cached_only: bool = False,
) -> Built:
    """The harness binary of ``robot`` (``pinocchio``: "always", "if-cached", "never";
    ``with_o2``: also the -O2 build, for the robots of O2_ROBOTS). ``derivatives``: ``gen``
    holds the model built with derivatives; the binary of its portable and optimised flavours
    (no -O2, no adam) checks and times them against Pinocchio's derivatives (objects named
    ``urdf_d<robot>_*``). ``generated_cached_only``: raise :class:`NotCached` rather than
    compile the generated C."""
    cc_id, cxx_id = cbuild.compiler_version(cbuild.CC), cbuild.compiler_version(cbuild.CXX)
    tag = f"d{robot}" if derivatives else robot
    api = (BENCH / "urdf_api.h").read_bytes()
    dapi = (BENCH / "urdf_derivatives_api.h").read_bytes()
    with tempfile.TemporaryDirectory(prefix=f"legdyn-urdf-{robot}-") as snap:
        snapdir = Path(snap)
        for ext in (".c", ".h"):
            shutil.copyfile(gen / "c" / f"{robot}{ext}", snapdir / f"{robot}{ext}")
        src = snapdir / f"{robot}.c"
        text = src.read_text(encoding="utf-8")
        header = (snapdir / f"{robot}.h").read_text(encoding="utf-8")
        trig = trig_angles(text, robot)
        flavours = [("c", "", " ".join((*cbuild.CFLAGS,)))]
        objs: list[cbuild._Obj] = []

        def gen_obj(name: str, path: Path, flags: tuple[str, ...]) -> None:
            key = cbuild._digest(path.read_bytes(), text, header, " ".join(flags), cc_id, str(trig))
            cmd = [cbuild.CC, *flags, f"-I{snapdir}", "-c", str(path)]
            objs.append(cbuild._Obj(f"urdf_{tag}_{name}", cmd, key))

        gen_obj("c", src, cbuild.CFLAGS)
        if "LEGDYN_OPTIMIZED" in text:
            flavour_source(src, robot, "optimized", ("LEGDYN_OPTIMIZED",), trig)
            gen_obj("c_optimized", snapdir / f"{robot}_optimized.c", cbuild.CFLAGS)
            flavours.append(
                ("c_optimized", "optimized", " ".join((*cbuild.CFLAGS, "-DLEGDYN_OPTIMIZED")))
            )
        if with_o2 and robot in O2_ROBOTS and not derivatives:
            flavour_source(src, robot, "o2", (), trig)
            gen_obj("c_o2", snapdir / f"{robot}_o2.c", O2_FLAGS)
            flavours.append(("c_o2", "o2", " ".join(O2_FLAGS)))
        dims = {"nq": len(names.q), "nv": len(names.v), "np": len(names.params)}
        dims["nf"] = len(names.frames)
        dims["derivatives"] = derivatives
        if generated_cached_only:
            missing = [o.name for o in objs if not o.path().exists()]
            if missing:
                raise NotCached(f"not in the cache: {', '.join(missing)}")
        adam, adam_note = (
            adam_sources(robot, names, snapdir)
            if not derivatives
            else (None, "adam not built into the derivative harness")
        )
        if adam:
            asrc = snapdir / f"adam_{robot}.c"
            objs.append(
                cbuild._Obj(
                    f"urdf_adam_{robot}",
                    [cbuild.CC, *cbuild.CFLAGS, f"-I{snapdir}", "-c", str(asrc)],
                    cbuild._digest(asrc.read_bytes(), " ".join(cbuild.CFLAGS), cc_id),
                )
            )
        adapter = snapdir / f"{robot}_adapter.c"
        adapter.write_text(adapter_source(robot, flavours, dims, trig, adam), encoding="utf-8")
        api_h = api + dapi + ((snapdir / f"adam_{robot}.h").read_bytes() if adam else b"")
        aflags = (*cbuild.CFLAGS, "-Werror=incompatible-pointer-types")
        objs.append(
            cbuild._Obj(
                f"urdf_{tag}_adapter",
                [cbuild.CC, *aflags, f"-I{snapdir}", f"-I{BENCH}", "-c", str(adapter)],
                cbuild._digest(adapter.read_bytes(), header, api_h, " ".join(aflags), cc_id),
            )
        )
        ksrc = BENCH / "urdf_kernels.c"
        objs.append(
            cbuild._Obj(
                "urdf_kernels",
                [cbuild.CC, *cbuild.CFLAGS, f"-I{BENCH}", "-c", str(ksrc)],
                cbuild._digest(ksrc.read_bytes(), api, " ".join(cbuild.CFLAGS), cc_id),
            )
        )
        with_pin, note = pinocchio != "never", ""
        if with_pin:
            try:
                pobj = pinocchio_object(cxx_id, derivatives)
            except RuntimeError as e:
                if pinocchio == "always":
                    raise
                with_pin, note = False, f"Pinocchio side left out: {e}"
            else:
                if pinocchio == "if-cached" and not pobj.path().exists():
                    with_pin = False
                    note = (
                        "Pinocchio side left out (--quick and not cached; a full run compiles "
                        "and caches it); outputs checked against Pinocchio from Python"
                    )
                else:
                    objs.append(pobj)
        msrc = BENCH / "urdf_harness.cpp"
        mflags = [*cbuild.CXXFLAGS, f"-I{BENCH}"] + ([] if with_pin else ["-DLEGDYN_NO_PINOCCHIO"])
        mflags += ["-DURDF_DERIVATIVES"] if derivatives else []
        objs.append(
            cbuild._Obj(
                "urdf_harness_derivatives" if derivatives else "urdf_harness",
                [cbuild.CXX, *mflags, "-c", str(msrc)],
                cbuild._digest(msrc.read_bytes(), api, dapi, " ".join(mflags), cxx_id),
            )
        )
        times = compile_timed(objs)
    exe = cbuild.cache_dir() / f"urdf_{tag}_harness-{cbuild._digest(*(o.key for o in objs))}"
    if not exe.exists():
        fd, tmp = tempfile.mkstemp(prefix=".urdf-harness-", dir=cbuild.cache_dir())
        os.close(fd)
        subprocess.run(
            [cbuild.CXX, *cbuild.ARCH, *(str(o.path()) for o in objs), "-lm", "-o", tmp],
            check=True,
            capture_output=True,
            text=True,
        )
        os.chmod(tmp, 0o755)
        os.replace(tmp, exe)
    cbuild._prune([*(o.path() for o in objs), exe, *(sidecar(o) for o in objs)])
    flags = {
        f"{robot} generated C": " | ".join(f"{n}: {cbuild.CC} {f}" for n, _, f in flavours),
        "harness C++": f"{cbuild.CXX} {' '.join(cbuild.CXXFLAGS)}  ({cxx_id})",
    }
    if with_pin:
        flags["Pinocchio (header-only)"] = (
            f"{cbuild.CXX} {' '.join((*cbuild.CXXFLAGS, *cbuild.PIN_DEFINES))}"
        )
    if adam:
        flags["adam (CasADi's C)"] = f"{cbuild.CC} {' '.join(cbuild.CFLAGS)}"
    ops = cbuild.parse_ops(header)
    return Built(exe, with_pin, times, flags, note, ops, len(trig), adam, adam_note)


def sidecar(o: cbuild._Obj) -> Path:
    return o.path().with_suffix(".json")


def compile_alone(src: Path, tmp: Path, o2: bool = True) -> dict[str, float]:
    """Wall and CPU seconds of one compilation of ``src`` with the harness's flags (and, with
    ``o2``, -O2 without -march), nothing else of this run compiled beside it."""
    out = {}
    for key, flags in (("", cbuild.CFLAGS), ("o2_", O2_FLAGS))[: 2 if o2 else 1]:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(
            [cbuild.CC, *flags, "-c", str(src), "-o", str(tmp / f"{src.stem}-{key}alone.o")],
            check=True,
            capture_output=True,
        )
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        out[f"{key}wall_s"] = time.perf_counter() - t0
        out[f"{key}cpu_s"] = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
    return out


def compile_timed(objs: list[cbuild._Obj]) -> dict[str, float]:
    """Compile what is not cached (cbuild: two at a time); seconds per object, those of a
    cached object as measured when it was compiled (kept in a file beside it)."""
    fresh = cbuild._build_objects(objs, log)
    times = {}
    for o in objs:
        name = o.name
        if fresh.get(name):
            times[name] = fresh[name]
            sidecar(o).write_text(json.dumps({"compile_s": fresh[name]}))
        elif sidecar(o).exists():
            times[name] = json.loads(sidecar(o).read_text())["compile_s"]
        else:
            times[name] = None
    return times


# ---------------------------------------------------------------------------------------------
# the Pinocchio model and the state


def pin_model(robot: str, names: Names):
    """Pinocchio's model of the URDF (free-flyer root), its joint order checked against ours."""
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(robot_urdf(robot)), pin.JointModelFreeFlyer())
    joints = list(model.names)[2:]
    if model.nq != len(names.q) or model.nv != len(names.v) or joints != list(names.q[7:]):
        raise RuntimeError(f"{robot}: Pinocchio's joints {joints} are not Q_NAMES {names.q}")
    for f in names.frames:
        if not model.existFrame(f):
            raise RuntimeError(f"{robot}: Pinocchio has no frame {f}")
    return model


def write_pin_model(path: Path, model, frames) -> None:
    """The model as urdf_pinocchio.cpp reads it (the joints after the universe, the frames)."""

    def nums(xs) -> str:
        return " ".join(f"{float(x):.17g}" for x in xs)

    lines = ["urdf-pinocchio-model 1", f"njoints {model.njoints - 1}"]
    for j in range(1, model.njoints):
        M, Y, kind = model.jointPlacements[j], model.inertias[j], model.joints[j].shortname()
        row = [*np.asarray(M.rotation).ravel(), *np.asarray(M.translation), Y.mass]
        row += [*np.asarray(Y.lever), *np.asarray(Y.inertia).ravel()]
        if kind == "JointModelRevoluteUnaligned":
            row += list(np.asarray(model.joints[j].extract().axis))
        lines.append(f"joint {model.names[j]} {kind} {model.parents[j]} {nums(row)}")
    lines.append(f"nframes {len(frames)}")
    for name in frames:
        fr = model.frames[model.getFrameId(name)]
        M = fr.placement
        row = [*np.asarray(M.rotation).ravel(), *np.asarray(M.translation)]
        lines.append(f"frame {name} {fr.parentJoint} {nums(row)}")
    path.write_text("\n".join(lines) + "\n")


def make_state(model, seed: int = 20261216) -> dict[str, np.ndarray]:
    """One state: a random position, a random unit quaternion (normal deviates, normalised),
    joint angles in [-pi, pi], rates, accelerations and torques in [-1, 1]."""
    rng = np.random.default_rng(seed)
    quat = rng.normal(size=4)
    q = np.concatenate(
        [
            rng.uniform(-1, 1, 3),
            quat / np.linalg.norm(quat),
            rng.uniform(-np.pi, np.pi, model.nq - 7),
        ]
    )
    v, a, tau = (rng.uniform(-1, 1, model.nv) for _ in range(3))
    return {"q": q, "v": v, "a": a, "tau": tau}


def write_input(path: Path, state, p, nf: int) -> None:
    nq, nv = len(state["q"]), len(state["v"])
    lines = [f"urdf-bench-input 1 {nq} {nv} {len(p)} {nf}"]
    for arr in (p, state["q"], state["v"], state["a"], state["tau"]):
        lines.append(" ".join(f"{float(x):.17g}" for x in arr))
    path.write_text("\n".join(lines) + "\n")


def python_check(model, frames, state, outputs) -> dict[str, float]:
    """Max relative difference (max |diff| / max |value|) of the harness's portable outputs
    against Pinocchio from Python, at the state."""
    import pinocchio as pin

    data = model.createData()
    q, v, a, tau = state["q"], state["v"], state["a"], state["tau"]
    nv = model.nv
    M = np.array(pin.crba(model, data, q))
    M = np.triu(M) + np.triu(M, 1).T
    ref = {
        "M": M.ravel(),
        "tau": np.array(pin.rnea(model, data, q, v, a)),
        "ddq": np.array(pin.aba(model, data, q, v, tau)),
        "nle": np.array(pin.nonLinearEffects(model, data, q, v)),
    }
    pin.computeJointJacobians(model, data, q)
    J = [
        pin.getFrameJacobian(model, data, model.getFrameId(f), pin.LOCAL_WORLD_ALIGNED)
        for f in frames
    ]
    ref["J"] = np.array(J).reshape(len(frames) * 6 * nv)
    out = {}
    for key, r in ref.items():
        mine = np.asarray(outputs[key])
        out[key] = float(np.abs(mine - r).max() / max(np.abs(r).max(), 1e-300))
    return out


# ---------------------------------------------------------------------------------------------
# statistics


def paired(num: list[float], den: list[float]) -> tuple[float, float, float]:
    """Median of the per-repeat ratios num/den and its distribution-free 95 % interval: the
    order statistics j, n + 1 - j with P(Binomial(n, 1/2) < j) <= 0.025."""
    r = sorted(x / y for x, y in zip(num, den, strict=True))
    n = len(r)
    medv = float(np.median(r))
    cdf, j = 0.0, 0
    while j < n:
        nxt = cdf + math.comb(n, j) / 2.0**n
        if nxt > 0.025:
            break
        cdf, j = nxt, j + 1
    if j == 0:
        return medv, float("nan"), float("nan")
    return medv, r[j - 1], r[n - j]


# ---------------------------------------------------------------------------------------------
# the rows


def robot_rows(robot: str, args, tmp: Path, raw: dict, make_row, missing_row) -> list[dict]:
    reuse = args.quick or getattr(args, "reuse_derived", False)
    gen, dinfo = derive_cold(robot, reuse=reuse)
    names = read_names(gen, robot)
    model = pin_model(robot, names)
    state = make_state(model)
    p = np.array(names.defaults)
    inp, mdl = tmp / f"{robot}_input.txt", tmp / f"{robot}_pinocchio.txt"
    write_input(inp, state, p, len(names.frames))
    write_pin_model(mdl, model, names.frames)
    mode = "if-cached" if args.quick else "always"
    if os.environ.get("LEGDYN_BENCH_PINOCCHIO") in ("always", "never", "if-cached"):
        mode = os.environ["LEGDYN_BENCH_PINOCCHIO"]
    t0 = time.perf_counter()
    b = build_harness(robot, gen, names, mode, with_o2=not args.quick)
    rraw: dict = {
        "derive": dinfo,
        "build": {
            "exe": str(b.exe),
            "with_pinocchio": b.with_pinocchio,
            "compile_s": b.compile_s,
            "wall_s": time.perf_counter() - t0,
            "flags": b.flags,
            "note": b.note,
        },
        "state": {k: v.tolist() for k, v in state.items()},
    }
    raw.setdefault("urdf", {})[robot] = rraw
    # short measurements, many repeats: on a loaded machine a preemption then spoils few of
    # them (a 2 ms measurement was spoilt about half the time, a 0.25 ms one rarely)
    repeats, target = (21, 0.1) if args.quick else (max(args.repeats, 15) * 16 + 1, 0.25)
    cmd = [str(b.exe), str(inp), *([str(mdl)] if b.with_pinocchio else [])]
    cmd += ["--repeats", str(repeats), "--target-ms", str(target)]
    log("urdf: " + " ".join(cmd))
    proc = subprocess.run(cmd, capture_output=True, text=True)
    sys.stderr.write(proc.stderr)
    if proc.returncode not in (0, 3):
        raise RuntimeError(f"{robot} harness exited {proc.returncode}: {proc.stderr[-2000:]}")
    res = json.loads(proc.stdout)
    rraw["harness"] = res
    pycheck = python_check(model, names.frames, state, res["outputs"])
    rraw["python_check"] = pycheck
    ops = b.ops
    rows: list[dict] = []

    # the check
    worst_h = 0.0
    for fl in res["check"].values():
        for key, d in fl.items():
            if key != "status":
                worst_h = max(worst_h, d["max_rel"])
    worst_py = max(pycheck.values())
    failed = bool(res["check_failed"]) or not worst_py <= TOLERANCE
    flav = ", ".join(res["check"])
    rows.append(
        make_row(
            f"{robot}_check",
            max(worst_h, worst_py),
            "Pinocchio at the timed state",
            None,
            "rel",
            bound=TOLERANCE,
            bound_on="legdyn",
            note="max |ours - Pinocchio| / max |Pinocchio| over M (crba LOCAL, WORLD), tau "
            f"(rnea), ddq (aba LOCAL, WORLD), nle, the {len(names.frames)} frame Jacobians "
            f"({', '.join(names.frames)}), flavours {flav}: in the harness "
            + (
                f"{worst_h:.2g}"
                if b.with_pinocchio
                else f"(no Pinocchio side: flavours vs portable {worst_h:.2g})"
            )
            + "; from Python (pin) "
            + ", ".join(f"{k} {v:.2g}" for k, v in pycheck.items()),
            error=failed,
        )
    )
    if failed:
        why = f"not timed: {robot}'s outputs disagree with Pinocchio beyond {TOLERANCE} (check row)"
        for alg in ALGORITHMS:
            for sfx in ("c", "c_optimized"):
                rows.append(missing_row(f"{robot}_{alg}_{sfx}", why, "ns"))
        return rows

    cases = res["cases"]
    nreps = res["repeats"]

    def ns(name):
        return cases[name]["ns"] if name in cases else None

    def m(name):
        return cases[name]["median_ns"] if name in cases else None

    def anchor_of(alg) -> tuple[str | None, str]:
        """The anchor case of ``alg``: the faster convention where there are two."""
        if not b.with_pinocchio:
            return None, ANCHOR[alg] + " (skipped: " + b.note + ")"
        if alg in ("crba", "aba"):
            loc, wor = m(f"pin_{alg}_local"), m(f"pin_{alg}_world")
            best = f"pin_{alg}_world" if wor < loc else f"pin_{alg}_local"
            conv = "WORLD" if wor < loc else "LOCAL"
            return best, (
                f"{ANCHOR[alg]}, {conv} convention (the faster: LOCAL {loc:.0f} / WORLD "
                f"{wor:.0f} ns)"
            )
        return f"pin_{alg}", ANCHOR[alg]

    nstore = {"M": len(names.v) ** 2, "v": len(names.v), "J": len(names.frames) * 6 * len(names.v)}
    rep = f"{nreps} interleaved repeats of ~{res['target_ms']:g} ms, medians; one state"
    for alg in (*ALGORITHMS, "nle"):
        anchor_case, anchor = anchor_of(alg)
        anchor_ns = m(anchor_case) if anchor_case else None
        for fl, target in (
            ("c", TARGETS.get(alg)),
            ("c_optimized", TARGET_OPTIMIZED),
            ("c_o2", None),
        ):
            case = f"{fl}_{alg}"
            row_name = f"{robot}_{alg}_{fl}"
            if alg == "nle" and fl != "c":
                continue
            if case not in cases:
                if fl == "c_optimized" and alg != "nle":
                    rows.append(
                        missing_row(
                            row_name, "the generated C has no LEGDYN_OPTIMIZED flavour", "ns"
                        )
                    )
                continue
            if alg == "nle":
                target = None
            ours = m(case)
            sincos_case = "limit_sincos_c_optimized" if fl == "c_optimized" else "limit_sincos_c"
            sincos = m(sincos_case) or m("limit_sincos_c")
            kind = STORES[alg]
            full_store = m(f"limit_store_{kind}")
            store = m(f"limit_store_{kind}_nonzero") or full_store
            nstored = (
                res.get("nonzeros", {}).get(kind, nstore[kind]) if kind != "v" else nstore[kind]
            )
            floor = sincos + store
            extra: dict = {
                "floor_ns": floor,
                "floor_sincos_ns": sincos,
                "floor_store_ns": store,
                "floor_stores": nstored,
                "all_stores_ns": full_store,
                "repeats": nreps,
            }
            note = [f"{robot}_{FUNCTION[alg]} ({FLAVOUR_DOC[fl]})"]
            if anchor_ns:
                rp, lo, hi = paired(ns(case), ns(anchor_case))
                rmin = cases[case]["min_ns"] / cases[anchor_case]["min_ns"]
                extra.update(
                    ratio_paired=rp,
                    ratio_ci95=[lo, hi],
                    ratio_min=rmin,
                    floor_ratio=floor / anchor_ns,
                )
                note.append(
                    f"median of paired ratios {rp:.3f} (95 % CI {lo:.3f}-{hi:.3f}); ratio of "
                    f"the fastest repeats {rmin:.3f}"
                )
                ratio = ours / anchor_ns
                if target is not None:
                    if ratio <= target:
                        note.append(f"target {target} met")
                    else:
                        note.append(
                            f"target {target} MISSED by {ratio / target:.2f}x "
                            f"({ours - target * anchor_ns:.0f} ns over)"
                        )
                note.append(
                    f"floor {floor:.0f} ns = {b.ntrig} sin/cos pairs {sincos:.0f} + "
                    f"{nstored} stores of the nonzero outputs {store:.0f} = "
                    f"{floor / anchor_ns:.3f} of Pinocchio (all {nstore[kind]} stores: "
                    f"{full_store:.0f} ns); ours is {ours / floor:.1f}x the floor"
                )
                if alg == "crba" and m("pin_crba_local_symmetrised"):
                    sym = m("pin_crba_local_symmetrised")
                    extra["anchor_symmetrised_ns"] = sym
                    note.append(
                        f"Pinocchio's crba fills the upper triangle only; crba LOCAL + "
                        f"symmetrising (the full matrix, as ours) {sym:.0f} ns: ratio "
                        f"{ours / sym:.3f}"
                    )
            else:
                note.append(f"floor {floor:.0f} ns ({b.ntrig} sin/cos pairs + stores)")
            if fl == "c_o2" and m(f"c_{alg}"):
                extra["o2_over_native"] = ours / m(f"c_{alg}")
                note.append(f"-O2 / (-O3 -march=native) = {ours / m(f'c_{alg}'):.2f}")
            note.append(rep)
            rows.append(
                make_row(
                    row_name,
                    ours,
                    anchor,
                    anchor_ns,
                    "ns",
                    ops=ops.get(f"{robot}_{FUNCTION[alg]}"),
                    bound=target if anchor_ns else None,
                    bound_on="ratio" if anchor_ns and target is not None else None,
                    note="; ".join(note),
                    **extra,
                )
            )

    # adam
    for alg, adam_case in (("crba", "adam_crba"), ("nle", "adam_nle")):
        row_name = f"{robot}_{alg}_c_vs_adam"
        if adam_case not in cases:
            rows.append(
                missing_row(
                    row_name, f"adam not timed: {b.adam_note}", "ns", bound=0.5, bound_on="ratio"
                )
            )
            continue
        ours, theirs = m(f"c_{alg}"), m(adam_case)
        rp, lo, hi = paired(ns(f"c_{alg}"), ns(adam_case))
        fn = "adam_M" if alg == "crba" else "adam_h"
        chk = res["check"].get("adam", {})
        key = "M_vs_portable" if alg == "crba" else "h_vs_portable_nle"
        rows.append(
            make_row(
                row_name,
                ours,
                f"adam {'mass_matrix_fun' if alg == 'crba' else 'bias_force_fun'} "
                "(BODY_FIXED), CasADi-generated C, same flags",
                theirs,
                "ns",
                ops=ops.get(f"{robot}_{FUNCTION[alg]}"),
                bound=0.5,
                bound_on="ratio",
                note=f"{robot}_{FUNCTION[alg]} (portable C, -O3 -march=native) vs adam's "
                f"{fn} ({b.adam[fn]['instructions']} CasADi instructions; {b.adam_note}; "
                f"adam is handed the 4 x 4 base pose H ready-made, ours normalises the "
                f"quaternion inside); agree to {chk.get(key, {}).get('max_rel', float('nan')):.2g} "
                f"rel at the state; median of paired ratios {rp:.3f} (95 % CI {lo:.3f}-{hi:.3f}); "
                f"{rep}",
                ratio_paired=rp,
                ratio_ci95=[lo, hi],
            )
        )

    # derive, compile, ops
    steps = "; ".join(" ".join(x.split()) for x in dinfo.get("steps", []))
    rows.append(
        make_row(
            f"{robot}_derive_cold",
            dinfo["wall_s"],
            "",
            None,
            "s",
            bound=30.0,
            bound_on="legdyn",
            note=f"parse + build + derive of {dinfo.get('urdf')} in a new interpreter (the work of "
            f"add-urdf), wall; CPU {dinfo['cpu_s']:.1f} s; "
            + (
                f"derived {dinfo.get('date')} (cached, this run reused it)"
                if dinfo.get("cached")
                else "measured in this run"
            )
            + f"; load average then {', '.join(f'{x:.1f}' for x in dinfo.get('loadavg', ()))}; "
            f"issue 13's bound: cold add-urdf of a 12-joint quadruped <= 30 s"
            + (f"; {steps}" if steps else ""),
            cpu_s=dinfo["cpu_s"],
            cached=bool(dinfo.get("cached")),
        )
    )
    cs = b.compile_s
    size = (gen / "c" / f"{robot}.c").stat().st_size
    others = ", ".join(
        f"{k.removeprefix(f'urdf_{robot}_')} " + (f"{v:.1f} s" if v is not None else "unknown")
        for k, v in cs.items()
        if k.startswith(f"urdf_{robot}_c")
    )
    alone = None if args.quick else compile_alone(gen / "c" / f"{robot}.c", tmp)
    rraw["compile_alone"] = alone
    rows.append(
        make_row(
            f"{robot}_c_compile",
            alone["wall_s"] if alone else cs.get(f"urdf_{robot}_c"),
            "",
            None,
            "s",
            note=f"gcc {' '.join(cbuild.CFLAGS)} -c {robot}.c ({size / 1e3:.0f} kB), wall, "
            + (
                f"compiled alone in this run (CPU {alone['cpu_s']:.1f} s; -O2 without -march: "
                f"{alone['o2_wall_s']:.1f} s wall)"
                if alone
                else "as measured when the harness object was compiled"
            )
            + f"; the harness's cached builds (two compilations at a time): {others}",
            source_kb=size / 1e3,
            cpu_s=alone["cpu_s"] if alone else None,
        )
    )
    total = sum(ops.get(f"{robot}_{f}", 0) for f in set(FUNCTION.values()))
    fn_ops = {k.removeprefix(f"{robot}_"): v for k, v in ops.items()}
    rows.append(
        make_row(
            f"{robot}_ops",
            sum(fn_ops.values()),
            "",
            None,
            "ops",
            note="operations of every generated function (from the header): "
            + ", ".join(f"{k} {v}" for k, v in fn_ops.items())
            + f"; the five benchmarked {total}",
            per_function=fn_ops,
        )
    )
    return rows


# ---------------------------------------------------------------------------------------------
# the derivatives (issue 15): the model built with derivatives=True, its own harness binary

DERIVATIVE_TARGETS = {"rnea_derivatives": 0.30, "aba_derivatives": 0.35}
"""Issue 15's targets, legdyn / Pinocchio, portable C; the optimised flavour has none."""
DERIVATIVE_FUNCTION = {
    "rnea_derivatives": "inverse_dynamics_derivatives",
    "aba_derivatives": "forward_dynamics_derivatives",
}
DERIVATIVE_ANCHOR = {
    "rnea_derivatives": "pinocchio::computeRNEADerivatives(model, data, q, v, a)",
    "aba_derivatives": "pinocchio::computeABADerivatives(model, data, q, v, tau) (its Minv "
    "filled in the upper triangle only)",
}
DERIVATIVE_OUTPUTS = ("dtau_dq", "dtau_dv", "da_dq", "da_dv", "da_dtau")
TOLERANCE_DERIVATIVES = 1e-9
CASADI_CASES = (
    "aba_derivatives_casadi_explicit_vs_ad",
    "aba_derivatives_casadi_compiled_explicit_vs_ad",
)


def derived_cached(robot: str, derivatives: bool) -> bool:
    """Whether :func:`derive_cold` would find ``robot`` in the cache."""
    return (derive_folder(robot, derivatives) / "derive.json").exists()


def derivative_c_missing(robot: str, why: str, missing_row) -> list[dict]:
    """The four C rows of the derivatives, not measured (``why``), the portable ones with
    their bound."""
    rows = []
    for alg, bound in DERIVATIVE_TARGETS.items():
        rows.append(missing_row(f"{robot}_{alg}_c", why, "ns", bound=bound, bound_on="ratio"))
        rows.append(missing_row(f"{robot}_{alg}_c_optimized", why, "ns"))
    return rows


def python_derivative_check(model, state, outputs) -> dict[str, float]:
    """Max relative difference (max |diff| / max |value|, each matrix) of the harness's portable
    derivatives against Pinocchio's computeRNEADerivatives and computeABADerivatives from
    Python at the state (Minv symmetrised: Pinocchio fills its upper triangle)."""
    import pinocchio as pin

    q, v, a, tau = state["q"], state["v"], state["a"], state["tau"]
    nv = model.nv
    d = model.createData()
    dq, dv, _ = (np.array(x, copy=True) for x in pin.computeRNEADerivatives(model, d, q, v, a))
    d = model.createData()
    pin.computeABADerivatives(model, d, q, v, tau)
    Minv = np.triu(d.Minv) + np.triu(d.Minv, 1).T
    ref = {"dtau_dq": dq, "dtau_dv": dv, "da_dq": np.array(d.ddq_dq), "da_dv": np.array(d.ddq_dv)}
    ref["da_dtau"] = Minv
    out = {}
    for key, r in ref.items():
        mine = np.asarray(outputs[key]).reshape(nv, nv)
        out[key] = float(np.abs(mine - r).max() / max(np.abs(r).max(), 1e-300))
    return out


def derivative_rows(robot: str, args, tmp: Path, raw: dict, make_row, missing_row) -> list[dict]:
    """The rows of ``robot``'s derivatives: the C against Pinocchio (``<robot>_{rnea,aba}_
    derivatives_c[_optimized]``, ``<robot>_derivatives_check``, ``..._c_compile``,
    ``..._derive_cold``) and CasADi's explicit functions against its AD (:func:`casadi_rows`).
    ``--quick``: only from the cache (the derivation, the compiled C), else rows that say so."""
    if args.quick and not derived_cached(robot, True):
        why = (
            "skipped in --quick: the model with derivatives is not in the bench cache (deriving "
            "it takes about a minute of CPU, compiling its C two flavours of about 25 s CPU "
            "each, Pinocchio's derivatives minutes: more than the minute a quick run may add); "
            "a full run derives, compiles and caches it"
        )
        return derivative_c_missing(robot, why, missing_row) + [
            missing_row(f"{robot}_{c}", why, "ns") for c in CASADI_CASES
        ]
    reuse = args.quick or getattr(args, "reuse_derived", False)
    gen, dinfo = derive_cold(robot, reuse=reuse, derivatives=True)
    rraw = raw.setdefault("urdf_derivatives", {}).setdefault(robot, {"derive": dinfo})
    names = read_names(gen, robot)
    model = pin_model(robot, names)
    state = make_state(model)
    p = np.array(names.defaults)
    rows = [
        make_row(
            f"{robot}_derivatives_derive_cold",
            dinfo["wall_s"],
            "",
            None,
            "s",
            note=f"parse + build_model(derivatives=True) + derive of {dinfo.get('urdf')} in a "
            f"new interpreter, wall; CPU {dinfo['cpu_s']:.1f} s; "
            + (
                f"derived {dinfo.get('date')} (cached, this run reused it)"
                if dinfo.get("cached")
                else "measured in this run"
            )
            + f"; load average then {', '.join(f'{x:.1f}' for x in dinfo.get('loadavg', ()))}",
            cpu_s=dinfo["cpu_s"],
            cached=bool(dinfo.get("cached")),
        )
    ]
    try:
        rows += derivative_c_rows(
            robot, args, tmp, rraw, gen, names, model, state, p, make_row, missing_row
        )
    except NotCached as e:
        why = (
            f"skipped in --quick: the C of the model with derivatives is {e} (about 25 s of "
            "CPU a flavour at -O3); a full run compiles and caches it"
        )
        rows += derivative_c_missing(robot, why, missing_row)
    rows += casadi_rows(robot, args, rraw, gen, names, state, p, make_row, missing_row)
    return rows


def derivative_c_rows(
    robot, args, tmp, rraw, gen, names, model, state, p, make_row, missing_row
) -> list[dict]:
    """The derivative harness of ``robot``: built, checked, timed; its rows."""
    inp, mdl = tmp / f"d{robot}_input.txt", tmp / f"d{robot}_pinocchio.txt"
    write_input(inp, state, p, len(names.frames))
    write_pin_model(mdl, model, names.frames)
    mode = "if-cached" if args.quick else "always"
    if os.environ.get("LEGDYN_BENCH_PINOCCHIO") in ("always", "never", "if-cached"):
        mode = os.environ["LEGDYN_BENCH_PINOCCHIO"]
    t0 = time.perf_counter()
    b = build_harness(
        robot, gen, names, mode, with_o2=False, derivatives=True, generated_cached_only=args.quick
    )
    rraw["build"] = {
        "exe": str(b.exe),
        "with_pinocchio": b.with_pinocchio,
        "compile_s": b.compile_s,
        "wall_s": time.perf_counter() - t0,
        "flags": b.flags,
        "note": b.note,
    }
    repeats, target = (21, 0.1) if args.quick else (max(args.repeats, 15) * 16 + 1, 0.25)
    cmd = [str(b.exe), str(inp), *([str(mdl)] if b.with_pinocchio else [])]
    cmd += ["--repeats", str(repeats), "--target-ms", str(target), "--only", "derivatives"]
    log("urdf: " + " ".join(cmd))
    proc = subprocess.run(cmd, capture_output=True, text=True)
    sys.stderr.write(proc.stderr)
    if proc.returncode not in (0, 3):
        raise RuntimeError(
            f"{robot} derivative harness exited {proc.returncode}: {proc.stderr[-2000:]}"
        )
    res = json.loads(proc.stdout)
    rraw["harness"] = res
    pycheck = python_derivative_check(model, state, res["outputs"])
    rraw["python_check"] = pycheck
    worst_h = max(
        (
            d["max_rel"]
            for fl in res["check"].values()
            for key, d in fl.items()
            if key != "status" and key.split("_vs_")[0] in DERIVATIVE_OUTPUTS
        ),
        default=float("nan"),
    )
    worst_py = max(pycheck.values())
    failed = bool(res["check_failed"]) or not worst_py <= TOLERANCE_DERIVATIVES
    against = "Pinocchio" if res.get("derivatives_vs_pinocchio") else "the portable flavour"
    rows = [
        make_row(
            f"{robot}_derivatives_check",
            max(worst_h, worst_py) if math.isfinite(worst_h) else worst_py,
            "Pinocchio's derivatives at the timed state",
            None,
            "rel",
            bound=TOLERANCE_DERIVATIVES,
            bound_on="legdyn",
            note="max |ours - Pinocchio| / max |Pinocchio|, each of dtau_dq, dtau_dv "
            "(computeRNEADerivatives), da_dq, da_dv, da_dtau (computeABADerivatives, Minv "
            f"symmetrised), flavours {', '.join(res['check'])}: in the harness against {against} "
            f"{worst_h:.2g} (and the model's other functions to {TOLERANCE:g}, as "
            f"{robot}_check); from Python (pin) "
            + ", ".join(f"{k} {v:.2g}" for k, v in pycheck.items()),
            error=failed,
        )
    ]
    if failed:
        why = (
            f"not timed: {robot}'s derivatives disagree with Pinocchio beyond "
            f"{TOLERANCE_DERIVATIVES} ({robot}_derivatives_check)"
        )
        return rows + derivative_c_missing(robot, why, missing_row)
    cases, nreps = res["cases"], res["repeats"]
    ops = b.ops
    size = (gen / "c" / f"{robot}.c").stat().st_size
    cs = {k.removeprefix(f"urdf_d{robot}_"): v for k, v in b.compile_s.items()}
    compile_note = (
        f"the C with derivatives ({size / 1e3:.0f} kB) compiled by the harness build (two "
        "compilations at a time, wall): "
        + ", ".join(
            f"{k} " + (f"{v:.1f} s" if v is not None else "unknown")
            for k, v in cs.items()
            if k in ("c", "c_optimized")
        )
    )
    rep = f"{nreps} interleaved repeats of ~{res['target_ms']:g} ms, medians; one state"
    for alg, target in DERIVATIVE_TARGETS.items():
        fn = DERIVATIVE_FUNCTION[alg]
        anchor_case = f"pin_{alg}" if f"pin_{alg}" in cases else None
        anchor_ns = cases[anchor_case]["median_ns"] if anchor_case else None
        base_fn = "inverse_dynamics" if alg == "rnea_derivatives" else "forward_dynamics"
        nops, base_ops = ops.get(f"{robot}_{fn}"), ops.get(f"{robot}_{base_fn}")
        ops_note = f"{nops} operations (the header), {base_fn} {base_ops}" + (
            f" ({nops / base_ops:.1f}x)" if nops and base_ops else ""
        )
        for fl, bound in (("c", target), ("c_optimized", None)):
            case = f"{fl}_{alg}"
            ours = cases[case]["median_ns"]
            note = [f"{robot}_{fn} ({FLAVOUR_DOC[fl]})", ops_note]
            extra: dict = {"repeats": nreps}
            if anchor_ns:
                rp, lo, hi = paired(cases[case]["ns"], cases[anchor_case]["ns"])
                rmin = cases[case]["min_ns"] / cases[anchor_case]["min_ns"]
                extra.update(ratio_paired=rp, ratio_ci95=[lo, hi], ratio_min=rmin)
                note.append(
                    f"median of paired ratios {rp:.3f} (95 % CI {lo:.3f}-{hi:.3f}); ratio of "
                    f"the fastest repeats {rmin:.3f}"
                )
                ratio = ours / anchor_ns
                if bound is not None:
                    note.append(
                        f"target {bound} met"
                        if ratio <= bound
                        else f"target {bound} MISSED by {ratio / bound:.2f}x "
                        f"({ours - bound * anchor_ns:.0f} ns over)"
                    )
                else:
                    note.append("no target: says what the optimised flavour reaches")
            note += [compile_note, rep]
            rows.append(
                make_row(
                    f"{robot}_{alg}_{fl}",
                    ours,
                    DERIVATIVE_ANCHOR[alg]
                    if anchor_ns
                    else DERIVATIVE_ANCHOR[alg] + " (skipped: " + b.note + ")",
                    anchor_ns,
                    "ns",
                    ops=nops,
                    bound=bound,
                    bound_on="ratio" if bound is not None else None,
                    note="; ".join(note),
                    **extra,
                )
            )
    alone = None if args.quick else compile_alone(gen / "c" / f"{robot}.c", tmp, o2=False)
    rraw["compile_alone"] = alone
    alone_note = (
        f"compiled alone in this run: {alone['wall_s']:.1f} s wall, {alone['cpu_s']:.1f} s CPU; "
        if alone
        else ""
    )
    rows.append(
        make_row(
            f"{robot}_derivatives_c_compile",
            alone["wall_s"] if alone else cs.get("c"),
            "",
            None,
            "s",
            note=f"gcc {' '.join(cbuild.CFLAGS)} -c of {robot}.c with derivatives: {alone_note}"
            f"{compile_note}"
            f"; the ops of the two derivative functions: inverse_dynamics_derivatives "
            f"{ops.get(f'{robot}_inverse_dynamics_derivatives')}, forward_dynamics_derivatives "
            f"{ops.get(f'{robot}_forward_dynamics_derivatives')}",
            source_kb=size / 1e3,
            cpu_s=alone["cpu_s"] if alone else None,
            harness_build_s=cs.get("c"),
            optimized_s=cs.get("c_optimized"),
        )
    )
    return rows


# ---------------------------------------------------------------------------------------------
# CasADi: the explicit derivative function against CasADi's AD of forward_dynamics


def _buffer_all(fn, args, outs):
    """A casadi.FunctionBuffer evaluation of ``fn``, every input and output bound to NumPy
    arrays (the evaluation alone, as bench/run.py's ``_buffer_caller``, with every output)."""
    buf, caller = fn.buffer()
    for i, a in enumerate(args):
        buf.set_arg(i, memoryview(a))
    for i, o in enumerate(outs):
        buf.set_res(i, memoryview(o))
    return buf, caller


def ad_forward_dynamics_derivatives(fd, integ, sym, nv: int):
    """``(∂a/∂q, ∂a/∂v, ∂a/∂τ)`` by CasADi's AD of ``fd`` (forward_dynamics): the Jacobian of
    ``fd(integ(q, δ), v, τ, p)`` w.r.t. ``(δ, v, τ)`` at ``δ = 0`` (∂/∂q in the tangent space,
    as Pinocchio's), ``integ`` the generated integrate; ``sym`` ``casadi.SX`` or ``casadi.MX``
    (MX for compiled functions, which take no SX). Returns the inputs and the three outputs."""
    import casadi as ca

    q, v, tau = sym.sym("q", fd.size1_in(0)), sym.sym("v", nv), sym.sym("tau", nv)
    p, d = sym.sym("p", fd.size1_in(3)), sym.sym("d", nv)
    a = fd(integ(q, d), v, tau, p)
    J = ca.jacobian(a, ca.vertcat(d, v, tau))
    J = ca.substitute(J, d, sym.zeros(nv))
    return [q, v, tau, p], [J[:, :nv], J[:, nv : 2 * nv], J[:, 2 * nv :]]


def explicit_compiled_alone(fdd, robot: str, quick: bool):
    """``forward_dynamics_derivatives`` compiled alone (``casadi.external``), by the CasADi
    backend's ``_build.build`` with its flags, or ``(None, why not)``; ``quick``: only from its
    cache. Not ``.compiled()``: that also builds the function's forward, reverse and
    forward-over-reverse derivatives (for solo12 1.9 MB of CasADi C become 18 MB, beyond what
    a bench run can compile on two cores) which a solver of the explicit derivatives does not
    call."""
    import casadi as ca

    _build = type(fdd).compiled.__globals__["_build"]
    plain = fdd._checks.plain
    what = (
        f"generated.casadi.{robot}.forward_dynamics_derivatives compiled alone (_build.build, "
        f"{' '.join(_build.CFLAGS)}; not .compiled(), which adds the C of its forward, reverse "
        "and forward-over-reverse derivatives: 16 MB more for solo12)"
    )
    stem, units = f"{robot}_fdd_alone", [[plain]]
    try:
        lib = _build.build(stem, units, _build.CFLAGS, compile_missing=False)
        how = f"{what} (from the cache)"
    except FileNotFoundError:
        if quick:
            return None, f"{what}: not in the cache, not compiled in --quick (a full run does)"
        t0 = time.perf_counter()
        try:
            lib = _build.build(stem, units, _build.CFLAGS)
        except RuntimeError as e:
            return None, f"{what} failed: {e}"
        how = f"{what} (compiled in {time.perf_counter() - t0:.1f} s)"
    return ca.external(plain.name(), _build.load(lib)), how


def casadi_rows(robot, args, rraw, gen, names, state, p, make_row, missing_row) -> list[dict]:
    """Which is faster for a solver: the generated ``forward_dynamics_derivatives`` (explicit)
    or CasADi's AD of the generated ``forward_dynamics`` (:func:`ad_forward_dynamics_derivatives`),
    as SX functions (one evaluation through casadi.FunctionBuffer) and compiled (``.compiled()``:
    only from the cache in ``--quick``)."""
    import casadi as ca
    import run as bench_run

    from derive.urdf.examples import import_isolated

    cases = [f"{robot}_{c}" for c in CASADI_CASES]
    t0 = time.perf_counter()
    mod = import_isolated(gen.parent, robot, ("casadi",))["casadi"]
    t_import = time.perf_counter() - t0
    fdd, fd, integ = mod.forward_dynamics_derivatives, mod.forward_dynamics, mod.integrate
    nv = len(names.v)
    x = [np.array(state[k], dtype=float) for k in ("q", "v", "tau")] + [np.array(p, dtype=float)]
    t0 = time.perf_counter()
    # dense outputs: a FunctionBuffer writes the nonzeros, and the two differ in structural zeros
    explicit = ca.Function(
        "fdd_explicit", fdd.sx_in(), [ca.densify(y) for y in fdd.call(fdd.sx_in())]
    )
    ins, outs = ad_forward_dynamics_derivatives(fd, integ, ca.SX, nv)
    ad = ca.Function("fdd_ad", ins, [ca.densify(y) for y in outs])
    t_build = time.perf_counter() - t0
    flavours = {"explicit": explicit, "ad": ad}
    info = {"import_s": t_import, "ad_build_s": t_build}
    how: dict[str, str] = {}
    compiled = {}
    for key, f in (("fd", fd), ("integrate", integ)):
        label = f"generated.casadi.{robot}.{f.name()}"
        c, note = bench_run.find_casadi_compiled(f, quick=args.quick, label=label)
        compiled[key], how[key] = c, note
    compiled["explicit"], how["explicit"] = explicit_compiled_alone(fdd, robot, args.quick)
    if compiled["explicit"] is not None:
        ec = compiled["explicit"]
        sym = [ca.MX.sym(ec.name_in(i), ec.sparsity_in(i)) for i in range(ec.n_in())]
        flavours["explicit_compiled"] = ca.Function(
            "fdd_explicit_compiled", sym, [ca.densify(y) for y in ec(*sym)]
        )
    if compiled["fd"] is not None and compiled["integrate"] is not None:
        fdc, ic = ca.Function(compiled["fd"]), ca.Function(compiled["integrate"])
        ins, outs = ad_forward_dynamics_derivatives(fdc, ic, ca.MX, nv)
        flavours["ad_compiled"] = ca.Function("fdd_ad_compiled", ins, [ca.densify(y) for y in outs])
    results, keep, calls = {}, [], {}
    for key, f in flavours.items():
        out = [np.zeros((nv, nv)) for _ in range(3)]  # column-major = the transposes
        keep.append(_buffer_all(f, x, out))
        calls[key], results[key] = keep[-1][1], out
        calls[key]()
    ref = results["explicit"]
    agree = {}
    for key, out in results.items():
        agree[key] = max(
            float(np.abs(o - r).max() / max(np.abs(r).max(), 1e-300))
            for o, r in zip(out, ref, strict=True)
        )
    info["agree"] = agree
    number, repeats = (20, 3) if args.quick else (200, 15)
    timers = {k: timeit.Timer("call()", globals={"call": c}) for k, c in calls.items()}
    times: dict[str, list[float]] = {k: [] for k in timers}
    for _ in range(repeats):
        for k, t in timers.items():
            times[k].append(1e9 * t.timeit(number) / number)
    ns = {k: float(np.median(v)) for k, v in times.items()}
    info.update(ns=ns, times=times, how=how)
    instr = {k: f.n_instructions() for k, f in flavours.items() if k in ("explicit", "ad")}
    info["instructions"] = instr
    rraw["casadi"] = info
    bad = [k for k, e in agree.items() if not e <= TOLERANCE_DERIVATIVES]
    common = (
        f"one evaluation through casadi.FunctionBuffer (inputs and outputs bound to NumPy), "
        f"timeit {number} x {repeats} interleaved, medians; one state; the explicit one is "
        f"generated.casadi.{robot}.forward_dynamics_derivatives as a plain SX Function; AD: "
        "casadi.jacobian of forward_dynamics(integrate(q, d), v, tau, p) w.r.t. (d, v, tau) at "
        f"d = 0 (d/dq in the tangent space); SX instructions explicit {instr['explicit']}, AD "
        f"{instr['ad']}"
    )
    rows = []
    if bad:
        why = f"explicit and AD differ beyond {TOLERANCE_DERIVATIVES}: " + ", ".join(
            f"{k} {agree[k]:.2g}" for k in bad
        )
        return [missing_row(c, why, "ns", error=True) for c in cases]
    rp, lo, hi = paired(times["explicit"], times["ad"])
    rows.append(
        make_row(
            cases[0],
            ns["explicit"],
            "casadi.Function of CasADi's AD of the generated forward_dynamics (SX)",
            ns["ad"],
            "ns",
            note=f"{common}; the same numbers ({agree['ad']:.2g} rel); median of paired ratios "
            f"{rp:.3f} (95 % CI {lo:.3f}-{hi:.3f})",
            explicit_instructions=instr["explicit"],
            ad_instructions=instr["ad"],
            agree_rel=agree["ad"],
            ratio_paired=rp,
            ratio_ci95=[lo, hi],
        )
    )
    if "explicit_compiled" in ns and "ad_compiled" in ns:
        rp, lo, hi = paired(times["explicit_compiled"], times["ad_compiled"])
        rows.append(
            make_row(
                cases[1],
                ns["explicit_compiled"],
                "CasADi's AD (MX jacobian) of forward_dynamics.compiled() and integrate.compiled()",
                ns["ad_compiled"],
                "ns",
                note=f"{how['explicit']}; {how['fd']}; {how['integrate']}; the same numbers "
                f"({agree['explicit_compiled']:.2g}, {agree['ad_compiled']:.2g} rel of the SX "
                f"explicit); median of paired ratios {rp:.3f} (95 % CI {lo:.3f}-{hi:.3f}); "
                + common,
                agree_rel=max(agree["explicit_compiled"], agree["ad_compiled"]),
                ratio_paired=rp,
                ratio_ci95=[lo, hi],
            )
        )
    else:
        rows.append(
            missing_row(
                cases[1],
                "not timed: " + "; ".join(how[k] for k in ("explicit", "fd", "integrate")),
                "ns",
            )
        )
    return rows


def urdf_rows(args, tmp: Path, raw: dict, make_row, missing_row) -> list[dict]:
    """The rows of every robot (``--quick``: solo12 only)."""
    robots = ("solo12",) if args.quick else tuple(ROBOTS)
    rows: list[dict] = []
    for robot in robots:
        try:
            rows += robot_rows(robot, args, tmp, raw, make_row, missing_row)
        except Exception as e:  # one robot's failure is its row, not the others'
            log(f"urdf: {robot}: {type(e).__name__}: {e}")
            rows.append(missing_row(f"{robot}_error", f"{type(e).__name__}: {e}", error=True))
        try:
            rows += derivative_rows(robot, args, tmp, raw, make_row, missing_row)
        except Exception as e:
            log(f"urdf: {robot} derivatives: {type(e).__name__}: {e}")
            rows.append(
                missing_row(f"{robot}_derivatives_error", f"{type(e).__name__}: {e}", error=True)
            )
    return rows


if __name__ == "__main__":
    if len(sys.argv) in (4, 5) and sys.argv[1] == "--derive-one":
        if len(sys.argv) == 5 and sys.argv[4] != "--derivatives":
            sys.exit(f"--derive-one ROBOT OUT [--derivatives]: not {sys.argv[4]!r}")
        derive_one(sys.argv[2], Path(sys.argv[3]), derivatives=len(sys.argv) == 5)
    else:
        sys.exit("usage: python bench/run.py --only urdf [--quick] (this module's rows)")
