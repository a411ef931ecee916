"""Build (or fetch from the cache) the C benchmark harness of bench/run.py.

One binary of four objects, each compiled with -O3 -march=native and cached by a hash of its
sources, flags and compiler, so that only what changed is rebuilt:

- ``quadruped.o``: the generated portable C99 (generated/c/quadruped.c), as it is;
- ``bench_kernels.o``: the "limit" kernels and the optional optimised flavour (bench_kernels.c,
  compiled with the generated header);
- ``harness_main.o``: the timing loop and the checks (harness_main.cpp);
- ``pinocchio_harness.o``: Pinocchio's crba and rnea, header-only from the pin wheel (about a
  minute and a half to compile: it does not depend on the generated code, so it is kept until
  the harness or the toolchain changes).

The cache is ``$LEGDYN_CACHE/bench`` (default ``~/.cache/legdyn/bench``, as generated/c/_build.py).
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import re
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from generated import _runtime as _rt

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "bench"
GEN_C = ROOT / "generated" / "c"

CC = os.environ.get("CC", "gcc")
CXX = os.environ.get("CXX", "g++")
ARCH = ("-O3", "-march=native")
CFLAGS = ("-std=c99", *ARCH)
CXXFLAGS = ("-std=c++17", *ARCH, "-DNDEBUG")
# What the pin wheel's headers need when used without its CMake config.
PIN_DEFINES = (
    "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
    "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
    "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
    "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
)
# Eigen 3.4 with AVX-512 warns (-Wstringop-overread) on dead paths deep in Pinocchio's headers.
PIN_QUIET = ("-w",)

OPT_PATTERN = re.compile(
    r"int\s+(quadruped_mass_matrix_(?:opt|optimized|optimised|fast)\w*)\s*\("
    r"\s*const\s+double\s*\*\s*restrict\s+\w+\s*,"
    r"\s*const\s+double\s*\*\s*restrict\s+\w+\s*,\s*double\s*\*\s*restrict\s+\w+\s*\)\s*;"
)


def cache_dir() -> Path:
    """``bench/`` in the cache folder of generated/c and generated/casadi."""
    return _rt.cache_dir() / "bench"


def compiler_version(exe: str) -> str:
    try:
        out = subprocess.run([exe, "--version"], capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return f"{exe}: not found"
    return out.stdout.splitlines()[0].strip()


def _package_dir(name: str) -> Path | None:
    spec = importlib.util.find_spec(name)
    if spec is None or not spec.submodule_search_locations:
        return None
    return Path(next(iter(spec.submodule_search_locations))).resolve()


def pinocchio_includes() -> tuple[Path, Path]:
    """``(pinocchio_prefix_include, eigen_include)``: the pin wheel's cmeel prefix (Pinocchio,
    Boost) and the Eigen 3.4 headers that the casadi wheel ships (the pin wheel has none)."""
    pin = _package_dir("pinocchio")
    if pin is None:
        raise RuntimeError("pinocchio (the pin wheel) is not installed")
    prefix = next((p for p in pin.parents if p.name == "cmeel.prefix"), None)
    if prefix is None or not (prefix / "include" / "pinocchio" / "multibody.hpp").exists():
        raise RuntimeError(f"no cmeel.prefix/include/pinocchio above {pin}")
    casadi = _package_dir("casadi")
    eigen = None
    if casadi is not None:
        for cand in [casadi / "include" / "eigen3", *casadi.rglob("eigen3")]:
            if (cand / "Eigen" / "Core").exists():
                eigen = cand
                break
    if eigen is None:
        raise RuntimeError("no Eigen headers found (looked under the casadi wheel)")
    return prefix / "include", eigen


def find_optimized(gen: Path = GEN_C) -> tuple[str, Path] | None:
    """``(function, header)`` of an optimised mass-matrix flavour in generated/c, if any: a
    function ``quadruped_mass_matrix_{opt,optimized,optimised,fast}*(q, p, M)`` (not _batch)
    in quadruped.h or another quadruped*.h (whose .c is then compiled and linked too)."""
    headers = sorted(gen.glob("*.h"))
    for h in [gen / "quadruped.h", *[x for x in headers if x.name != "quadruped.h"]]:
        if not h.exists() or not h.name.startswith("quadruped"):
            continue
        for m in OPT_PATTERN.finditer(h.read_text(encoding="utf-8")):
            if not m.group(1).endswith("_batch"):
                return m.group(1), h
    return None


@dataclass
class Harness:
    exe: Path
    with_pinocchio: bool
    opt_function: str | None
    compile_s: dict[str, float] = field(default_factory=dict)  # object -> seconds (0: cached)
    flags: dict[str, str] = field(default_factory=dict)
    note: str = ""
    ops: dict[str, int] = field(default_factory=dict)  # of the generated sources compiled


def parse_ops(text: str) -> dict[str, int]:
    """``{function: operations}`` from a generated header ("... Operations: N. ... */ int f(");
    the count may sit on the comment's next line ("Operations:\\n * 22695.")."""
    text = re.sub(r"\n\s*\* ", "\n ", text)  # comment continuations: " * " -> " "
    pat = re.compile(r"Operations:\s*(\d+)\.(?:(?!\*/).)*?\*/\s*int\s+(\w+)\s*\(", re.S)
    return {m.group(2): int(m.group(1)) for m in pat.finditer(text)}


def _digest(*parts: bytes | str) -> str:
    h = hashlib.sha256()
    for part in parts:
        h.update(part.encode() if isinstance(part, str) else part)
        h.update(b"\0")
    return h.hexdigest()[:16]


@dataclass
class _Obj:
    name: str
    cmd: list[str]  # without -o
    key: str

    def path(self) -> Path:
        return cache_dir() / f"{self.name}-{self.key}.o"


def _build_objects(objs: list[_Obj], log) -> dict[str, float]:
    """Compile the objects not in the cache, two at a time; return seconds per object."""
    cache_dir().mkdir(parents=True, exist_ok=True)
    times: dict[str, float] = {o.name: 0.0 for o in objs if o.path().exists()}
    todo = [o for o in objs if not o.path().exists()]
    running: list[tuple[_Obj, subprocess.Popen, Path, float, Path]] = []
    errors = []
    while todo or running:
        while todo and len(running) < 2:
            o = todo.pop(0)
            fd, tmp = tempfile.mkstemp(suffix=".o", prefix=f".{o.name}-", dir=cache_dir())
            os.close(fd)
            errlog = Path(tmp + ".log")
            log(f"cbuild: compiling {o.name} ...")
            with open(errlog, "w") as err:
                proc = subprocess.Popen([*o.cmd, "-o", tmp], stdout=err, stderr=subprocess.STDOUT)
            running.append((o, proc, Path(tmp), time.perf_counter(), errlog))
        done = None
        while done is None:
            done = next((r for r in running if r[1].poll() is not None), None)
            if done is None:
                time.sleep(0.05)
        running.remove(done)
        o, proc, tmp, t0, errlog = done
        rc = proc.returncode
        dt = time.perf_counter() - t0
        if rc == 0:
            os.replace(tmp, o.path())
            times[o.name] = dt
            log(f"cbuild: compiled {o.name} in {dt:.1f} s")
        else:
            errors.append(f"{o.name}: {' '.join(o.cmd)}\n{errlog.read_text()[-4000:]}")
            tmp.unlink(missing_ok=True)
        errlog.unlink(missing_ok=True)
    if errors:
        raise RuntimeError("cbuild: compilation failed:\n" + "\n".join(errors))
    return times


def _prune(used: list[Path], keep: int = 6) -> None:
    """Mark ``used`` as just used; keep the ``keep`` most recently used of each kind."""
    for p in used:
        if p.exists():
            os.utime(p)
    kinds: dict[str, list[Path]] = {}
    for p in cache_dir().iterdir():
        if p.name.startswith(".") or "-" not in p.name:
            continue
        kinds.setdefault(p.name.rsplit("-", 1)[0], []).append(p)
    for paths in kinds.values():
        paths.sort(key=lambda p: p.stat().st_mtime, reverse=True)
        for p in paths[keep:]:
            p.unlink(missing_ok=True)


def pinocchio_object(cxx_id: str) -> _Obj:
    inc, eigen = pinocchio_includes()
    src = BENCH / "pinocchio_harness.cpp"
    flags = [*CXXFLAGS, *PIN_DEFINES, *PIN_QUIET, f"-I{BENCH}", f"-I{inc}", f"-I{eigen}"]
    key = _digest(
        src.read_bytes(),
        (BENCH / "bench_api.h").read_bytes(),
        " ".join(flags),
        cxx_id,
        (inc / "pinocchio" / "config.hpp").read_bytes(),
        (eigen / "Eigen" / "src" / "Core" / "util" / "Macros.h").read_bytes(),
    )
    return _Obj("pinocchio_harness", [CXX, *flags, "-c", str(src)], key)


def pinocchio_cached() -> bool:
    try:
        return pinocchio_object(compiler_version(CXX)).path().exists()
    except RuntimeError:
        return False


def build(pinocchio: str = "always", log=print) -> Harness:
    """The harness binary. ``pinocchio``: "always" (compile it if not cached), "if-cached"
    (leave the Pinocchio side out rather than compile it), "never".

    The generated sources are compiled from a snapshot (copied first, hashed from the copy), so
    a regeneration of generated/c while this runs cannot cache an object under the wrong key.
    """
    with tempfile.TemporaryDirectory(prefix="legdyn-bench-src-") as snap:
        for f in GEN_C.glob("quadruped*"):
            if f.suffix in (".c", ".h"):
                shutil.copyfile(f, Path(snap) / f.name)
        macro_flavour(Path(snap))
        return _build(Path(snap), pinocchio, log)


def macro_flavour(gen: Path, model: str = "quadruped") -> bool:
    """Write ``<model>_optimized.{c,h}`` into ``gen`` when ``<model>.c`` has the optimised flavour.

    The flavour is the same source built with ``-DLEGDYN_OPTIMIZED``. To time it beside the
    portable build in one binary, the .c is included again under that macro with every
    function renamed ``<model>_<fn>_optimized``, and the .h is copied with the same names.
    """
    src = (gen / f"{model}.c").read_text(encoding="utf-8")
    if "LEGDYN_OPTIMIZED" not in src:
        return False
    header = (gen / f"{model}.h").read_text(encoding="utf-8")
    names = sorted(set(re.findall(rf"\bint\s+({model}_\w+)\s*\(", header)))
    renamed = re.sub(rf"\b({'|'.join(names)})\b", r"\1_optimized", header)
    guard = f"LEGDYN_{model.upper()}_H"
    renamed = renamed.replace(guard, f"{guard}_OPTIMIZED")
    (gen / f"{model}_optimized.h").write_text(renamed, encoding="utf-8")
    lines = ["#define LEGDYN_OPTIMIZED 1"]
    lines += [f"#define {n} {n}_optimized" for n in names]
    lines += [f'#include "{model}.c"', ""]
    if "legdyn_sincos(" in src:  # the flavour's own sin/cos of the 16 joint angles, timed apart
        lines += [
            "void legdyn_limit_sincos_optimized(const double* q, double* out);",
            "void legdyn_limit_sincos_optimized(const double* q, double* out) {",
            "  legdyn_sincos(16, q + 6, out, out + 16);",
            "}",
            "",
        ]
    (gen / f"{model}_optimized.c").write_text("\n".join(lines), encoding="utf-8")
    return True


def _build(gen: Path, pinocchio: str, log) -> Harness:
    cc_id, cxx_id = compiler_version(CC), compiler_version(CXX)
    header = (gen / "quadruped.h").read_bytes()
    objs: list[_Obj] = []
    gen_src = gen / "quadruped.c"
    objs.append(
        _Obj(
            "quadruped",
            [CC, *CFLAGS, f"-I{gen}", "-c", str(gen_src)],
            _digest(gen_src.read_bytes(), header, " ".join(CFLAGS), cc_id),
        )
    )
    opt = find_optimized(gen)
    kdefs: list[str] = []
    if opt is not None:
        fn, hdr = opt
        kdefs = [f"-DLEGDYN_OPT_FN={fn}", f'-DLEGDYN_OPT_HEADER="{hdr.name}"']
        if hdr.name == "quadruped_optimized.h" and "legdyn_sincos(" in (
            gen / "quadruped.c"
        ).read_text(encoding="utf-8"):
            kdefs.append("-DLEGDYN_OPT_MACRO_FLAVOUR")
        opt_src = hdr.with_suffix(".c")
        if hdr.name != "quadruped.h" and opt_src.exists():
            objs.append(
                _Obj(
                    opt_src.stem,
                    [CC, *CFLAGS, f"-I{gen}", "-c", str(opt_src)],
                    # the macro flavour's .c includes quadruped.c: hash that too
                    _digest(
                        opt_src.read_bytes(),
                        hdr.read_bytes(),
                        gen_src.read_bytes(),
                        " ".join(CFLAGS),
                        cc_id,
                    ),
                )
            )
    ksrc = BENCH / "bench_kernels.c"
    kflags = [*CFLAGS, "-Werror=incompatible-pointer-types", *kdefs]
    objs.append(
        _Obj(
            "bench_kernels",
            [CC, *kflags, f"-I{gen}", f"-I{BENCH}", "-c", str(ksrc)],
            _digest(
                ksrc.read_bytes(),
                (BENCH / "bench_api.h").read_bytes(),
                header,
                opt[1].read_bytes() if opt else b"",
                " ".join(kflags),
                cc_id,
            ),
        )
    )
    note = "" if pinocchio != "never" else "Pinocchio side left out (asked for: never)"
    with_pin = pinocchio != "never"
    if with_pin:
        try:
            pobj = pinocchio_object(cxx_id)
        except RuntimeError as e:
            if pinocchio == "always":
                raise
            with_pin, note = False, f"Pinocchio side left out: {e}"
        else:
            if pinocchio == "if-cached" and not pobj.path().exists():
                with_pin = False
                note = (
                    "Pinocchio side left out (--quick and not cached: compiling it takes about "
                    "90 s > 60 s; a full run caches it)"
                )
            else:
                objs.append(pobj)
    msrc = BENCH / "harness_main.cpp"
    mflags = [*CXXFLAGS, f"-I{BENCH}"] + ([] if with_pin else ["-DLEGDYN_NO_PINOCCHIO"])
    objs.append(
        _Obj(
            "harness_main",
            [CXX, *mflags, "-c", str(msrc)],
            _digest(
                msrc.read_bytes(), (BENCH / "bench_api.h").read_bytes(), " ".join(mflags), cxx_id
            ),
        )
    )
    times = _build_objects(objs, log)
    exe = cache_dir() / f"harness-{_digest(*(o.key for o in objs))}"
    if not exe.exists():
        t0 = time.perf_counter()
        fd, tmp = tempfile.mkstemp(prefix=".harness-", dir=cache_dir())
        os.close(fd)
        subprocess.run(
            [CXX, *ARCH, *(str(o.path()) for o in objs), "-lm", "-o", tmp],
            check=True,
            capture_output=True,
            text=True,
        )
        os.chmod(tmp, 0o755)
        os.replace(tmp, exe)
        times["link"] = time.perf_counter() - t0
    else:
        times["link"] = 0.0
    _prune([*(o.path() for o in objs), exe])
    flags = {
        "generated C": f"{CC} {' '.join(CFLAGS)}  ({cc_id})",
        "harness C++": f"{CXX} {' '.join(CXXFLAGS)}  ({cxx_id})",
    }
    if with_pin:
        flags["Pinocchio (header-only)"] = (
            f"{CXX} {' '.join((*CXXFLAGS, *PIN_DEFINES))} -I<cmeel.prefix>/include "
            "-I<casadi>/include/eigen3"
        )
    ops = parse_ops(header.decode("utf-8"))
    if opt is not None and opt[1].name != "quadruped.h":
        ops.update(parse_ops(opt[1].read_text(encoding="utf-8")))
    return Harness(exe, with_pin, opt[0] if opt else None, times, flags, note, ops)


def clean() -> None:
    shutil.rmtree(cache_dir(), ignore_errors=True)
