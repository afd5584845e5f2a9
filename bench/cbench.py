"""C: generated qs_* against Eigen 3.4 and Sophus SO3, ns/op and callgrind instructions/op
(bench/c/), once per compiler (gcc and clang, -O2; the C++ anchors with the same compiler);
the generated float32 qsf_* in the same harness, beside cmath3d's figures quoted from
FIELD-NOTES (cmath3d is not installed here: its figures are never measured by this run)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SRC = Path(__file__).resolve().parent / "c"
BUILD = ROOT / "build" / "bench"
CSTD = "-std=c99 -Wall -Wextra -Wpedantic -Wshadow -Wdouble-promotion -Wconversion -Wcast-qual -Wstrict-prototypes -Werror".split()
OPT = ["-O2"]
CXXSTD = ["-std=c++17"]  # Sophus 1.24 needs C++17 (std::optional); clang 14 defaults to C++14
EIGEN_INCLUDE = Path("/usr/include/eigen3")
N = 4096  # elements per loop in bench/c/harness.c
# best of this many harness runs of best-of-7 rounds: a run takes about 0.5 s, and this VM
# has slow spells of seconds, so three runs (the count before) could all fall in one and
# flip a row near 1 between bench runs (clang's multiply: 1.02x, then 0.89x directly after)
TIME_RUNS = 25
COMPILERS = (("gcc", "g++"), ("clang", "clang++"))  # (C compiler, C++ compiler of the same family)


@dataclass(frozen=True)
class Row:
    op: str
    kernel: str  # quatspec kernel; its _with_jacobians is kernel + "_with_jacobians"
    anchor: str  # anchor kernel in the harness
    anchor_name: str
    base: str  # empty kernel of the plain signature
    jac_base: str  # empty kernel of the _with_jacobians signature


ROWS = (
    Row("multiply", "qs_multiply", "eigen_multiply", "Eigen 3.4", "empty_ab_o", "empty_ab_ojj"),
    Row("rotate", "qs_rotate", "eigen_rotate", "Eigen 3.4", "empty_ab_o", "empty_ab_ojj"),
    Row("to_matrix", "qs_to_matrix", "eigen_to_matrix", "Eigen 3.4", "empty_a_o", "empty_a_oj"),
    Row("slerp_shortest", "qs_slerp_shortest", "eigen_slerp", "Eigen 3.4", "empty_abt_o", "empty_abt_ojjj"),
    Row("log", "qs_log", "sophus_log", "Sophus SO3::log", "empty_a_o", "empty_a_oj"),
    Row("exp", "qs_exp", "sophus_exp", "Sophus SO3::exp", "empty_a_o", "empty_a_oj"),
    Row("to_rotvec", "qs_to_rotvec", "sophus_log", "Sophus SO3::log", "empty_a_o", "empty_a_oj"),
    Row("from_rotvec", "qs_from_rotvec", "sophus_exp", "Sophus SO3::exp", "empty_a_o", "empty_a_oj"),
)


@dataclass(frozen=True)
class FloatRow:
    op: str
    kernel: str
    base: str  # float empty kernel of the same signature
    quoted_ir: float  # cmath3d float instructions/op, QUOTED_SOURCE
    note: str  # how comparable the quoted op is


QUOTED_NAME = "cmath3d"
QUOTED_SOURCE = "FIELD-NOTES figure, x86-64 gcc -O2, arrays of 4096; not measured here"

FLOAT_ROWS = (
    FloatRow("multiply", "qsf_multiply", "emptyf_ab_o", 22.8, "cmath3d's qqmul(q, p) computes p (x) q: same work"),
    FloatRow("rotate", "qsf_rotate", "emptyf_ab_o", 69.0, ""),
    FloatRow("to_matrix", "qsf_to_matrix", "emptyf_a_o", 54.0, ""),
    FloatRow("slerp_shortest", "qsf_slerp_shortest", "emptyf_abt_o", 204.9, "cmath3d's qslerp: nlerp above dot 0.99"),
)


def find_sophus(environ=os.environ) -> Path | None:
    """The include root holding sophus/so3.hpp: $SOPHUS_DIR (a checkout), else a system install."""
    candidates = [Path(environ["SOPHUS_DIR"])] if environ.get("SOPHUS_DIR") else []
    candidates += [Path("/usr/local/include"), Path("/usr/include")]
    for c in candidates:
        if (c / "sophus" / "so3.hpp").is_file():
            return c
    return None


def sophus_version(include: Path) -> str:
    for f in (include / "SOPHUS_VERSION", include.parent / "SOPHUS_VERSION"):
        if f.is_file():
            return f.read_text().strip()
    return "unknown version"


def build(cc: str, cxx: str, sophus: Path | None) -> Path:
    out = BUILD / cc
    out.mkdir(parents=True, exist_ok=True)
    inc = ["-I", str(ROOT / "generated" / "c"), "-I", str(ROOT / "generated" / "c_float")]
    harness_defs = ["-DQS_BENCH_SOPHUS"] if sophus else []
    objs = ["harness.o", "empty.o", "eigen_ops.o", "quatspec.o", "quatspecf.o"] + (["sophus_ops.o"] if sophus else [])
    steps = [
        [cc, *CSTD, *OPT, "-c", str(ROOT / "generated/c/quatspec.c"), "-o", str(out / "quatspec.o")],
        [cc, *CSTD, *OPT, "-c", str(ROOT / "generated/c_float/quatspecf.c"), "-o", str(out / "quatspecf.o")],
        [cc, "-std=c99", "-Wall", "-Wextra", "-Werror", *OPT, "-c", str(SRC / "empty.c"), "-o", str(out / "empty.o")],
        [cc, "-std=c99", "-Wall", "-Wextra", "-Werror", *OPT, *inc, *harness_defs, "-c", str(SRC / "harness.c")]
        + ["-o", str(out / "harness.o")],
        [cxx, *CXXSTD, *OPT, f"-I{EIGEN_INCLUDE}", "-c", str(SRC / "eigen_ops.cpp"), "-o", str(out / "eigen_ops.o")],
    ]
    if sophus:
        steps.append(
            [cxx, *CXXSTD, *OPT, f"-I{EIGEN_INCLUDE}", f"-I{sophus}", "-c", str(SRC / "sophus_ops.cpp")]
            + ["-o", str(out / "sophus_ops.o")]
        )
    steps.append([cxx, "-o", str(out / "harness"), *(str(out / f) for f in objs), "-lm"])
    for cmd in steps:
        subprocess.run(cmd, check=True)
    return out / "harness"


def kernels(exe) -> list[str]:
    return subprocess.run([str(exe), "list"], capture_output=True, text=True, check=True).stdout.split()


def parse_times(text: str) -> dict[str, float]:
    """`harness time` output: one "name ns_per_element" line per kernel."""
    return {k: float(v) for k, v in (line.split() for line in text.splitlines() if line.strip())}


def time_ns(exe, names) -> dict[str, float]:
    out = subprocess.run([str(exe), "time", *names], capture_output=True, text=True, check=True).stdout
    return parse_times(out)


def parse_total(text: str) -> int:
    """Total Ir of a callgrind output file ("summary:" line, else "totals:")."""
    m = re.search(r"^summary:\s+(\d+)", text, re.M) or re.search(r"^totals:\s+(\d+)", text, re.M)
    if not m:
        raise ValueError("callgrind output: no summary or totals line")
    return int(m.group(1))


_ANNOTATE_LINE = re.compile(r"^\s*([\d,]+)\s+(?:\([^)]*\)\s+)?(\S[^\[]*?)(?:\s+\[[^\]]*\])?\s*$")


def parse_breakdown(text: str) -> dict[str, int]:
    """Self Ir per function from `callgrind_annotate` output, summed over source files
    (glibc's __atan_fma shows once for s_atan.c and once for the inlined fenv_private.h)."""
    out: dict[str, int] = {}
    for line in text.splitlines():
        m = _ANNOTATE_LINE.match(line)
        if not m or "PROGRAM TOTALS" in line:
            continue
        fn = short_name(m.group(2).partition(":")[2].strip())  # "file:function"
        out[fn] = out.get(fn, 0) + int(m.group(1).replace(",", ""))
    return out


def short_name(fn: str) -> str:
    """A C++ symbol without template arguments and parameter lists
    (`Eigen::QuaternionBase<...>::slerp<...>(double, ...) const` -> `Eigen::QuaternionBase::slerp`)."""
    out, depth = [], 0
    for ch in fn:
        if ch in "<(":
            depth += 1
        elif ch in ">)" and depth:
            depth -= 1
        elif depth == 0:
            out.append(ch)
    return "".join(out).replace(" const", "").strip() or fn


def callgrind(exe, name) -> tuple[float, dict[str, float]]:
    """Ir per element inside bench_run (loop + callees, libm included) and the self Ir per
    element of each function called from it."""
    out = exe.parent / f"callgrind.{name}.out"
    env = dict(os.environ, LD_BIND_NOW="1")  # no lazy-binding resolver in the count
    subprocess.run(
        ["valgrind", "--tool=callgrind", "--collect-atstart=no", "--toggle-collect=bench_run"]
        + [f"--callgrind-out-file={out}", str(exe), "count", name],
        capture_output=True,
        text=True,
        check=True,
        env=env,
    )
    total = parse_total(out.read_text()) / N
    ann = subprocess.run(
        ["callgrind_annotate", "--threshold=100", "--auto=no", str(out)], capture_output=True, text=True, check=False
    ).stdout
    return total, {fn: ir / N for fn, ir in parse_breakdown(ann).items() if fn != "bench_run"}


def compiler_version(cc: str) -> str:
    try:
        return subprocess.run([cc, "--version"], capture_output=True, text=True, check=False).stdout.splitlines()[0]
    except (OSError, IndexError):
        return "not found"


def net(table: dict[str, float], k: str, base: str) -> float | None:
    """Kernel k minus the empty baseline of its signature; None where either was not measured."""
    return table[k] - table[base] if k in table and base in table else None


def rows_from(ns: dict[str, float], ir: dict[str, float]) -> list[dict]:
    """Per op: quatspec, its anchor and its _with_jacobians, each minus the empty baseline
    of its own signature; None where a kernel was not measured (no Sophus, no valgrind)."""
    rows = []
    for r in ROWS:
        jk = r.kernel + "_with_jacobians"
        rows.append(
            {
                "op": r.op,
                "anchor": r.anchor_name,
                "anchor_kernel": r.anchor,
                "qs_ns": net(ns, r.kernel, r.base),
                "anchor_ns": net(ns, r.anchor, r.base),
                "jac_ns": net(ns, jk, r.jac_base),
                "qs_ir": net(ir, r.kernel, r.base),
                "anchor_ir": net(ir, r.anchor, r.base),
                "jac_ir": net(ir, jk, r.jac_base),
            }
        )
    return rows


def float_rows_from(ns: dict[str, float], ir: dict[str, float]) -> list[dict]:
    """Per op: qsf_* minus its float empty baseline (None where not measured) beside the
    quoted cmath3d figure, which is carried as quoted so no reader mistakes it for this run's."""
    rows = []
    for r in FLOAT_ROWS:
        rows.append(
            {
                "op": r.op,
                "kernel": r.kernel,
                "qsf_ns": net(ns, r.kernel, r.base),
                "qsf_ir": net(ir, r.kernel, r.base),
                "quoted": {"name": QUOTED_NAME, "ir": r.quoted_ir, "source": QUOTED_SOURCE, "note": r.note},
            }
        )
    return rows


def run_compiler(cc: str, cxx: str, sophus: Path | None, log=print) -> dict:
    exe = build(cc, cxx, sophus)
    names = kernels(exe)
    log(f"  C ({cc}): timing {len(names)} kernels")
    ns: dict[str, float] = {}
    for _ in range(TIME_RUNS):
        for k, v in time_ns(exe, names).items():
            ns[k] = min(v, ns.get(k, float("inf")))
    ir: dict[str, float] = {}
    breakdown: dict[str, dict[str, float]] = {}
    if shutil.which("valgrind"):
        log(f"  C ({cc}): callgrind over {len(names)} kernels")
        for k in names:
            ir[k], breakdown[k] = callgrind(exe, k)
    return {
        "cc": f"{cc}: {compiler_version(cc)}",
        "cxx": f"{cxx}: {compiler_version(cxx)}",
        "rows": rows_from(ns, ir),
        "float_rows": float_rows_from(ns, ir),
        "baselines": {k: (ns[k], ir.get(k)) for k in names if k.startswith("empty")},
        "breakdown": breakdown,
        "raw_ns": ns,
        "raw_ir": ir,
    }


def run(log=print) -> dict:
    if not (EIGEN_INCLUDE / "Eigen" / "Geometry").exists():
        return {"error": f"Eigen 3 headers not found under {EIGEN_INCLUDE}"}
    sophus = find_sophus()
    res: dict[str, object] = {
        "sophus": f"{sophus} ({sophus_version(sophus)})"
        if sophus
        else "Sophus not available (set SOPHUS_DIR to a checkout, see docs/benchmarks.md)",
        "compilers": {},
        "valgrind": shutil.which("valgrind") is not None,
    }
    for cc, cxx in COMPILERS:
        if shutil.which(cc) is None or shutil.which(cxx) is None:
            res["compilers"][cc] = {"error": f"{cc} or {cxx} not found"}  # type: ignore[index]
            continue
        res["compilers"][cc] = run_compiler(cc, cxx, sophus, log)  # type: ignore[index]
    return res
