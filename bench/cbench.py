"""C: generated qs_* against Eigen 3.4, ns/op and callgrind instructions/op (bench/c/)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SRC = Path(__file__).resolve().parent / "c"
BUILD = ROOT / "build" / "bench"
CSTD = "-std=c99 -Wall -Wextra -Wpedantic -Wshadow -Wdouble-promotion -Wconversion -Wcast-qual -Wstrict-prototypes -Werror".split()
OPT = ["-O2"]

# op -> (quatspec kernel, Eigen kernel or None, baseline, Eigen is a proxy, FIELD-NOTES Eigen Ir/op)
OPS = {
    "multiply": ("qs_multiply", "eigen_multiply", "empty_ab_o", False, 38.0),
    "rotate": ("qs_rotate", "eigen_rotate", "empty_ab_o", False, 55.0),
    "to_matrix": ("qs_to_matrix", "eigen_to_matrix", "empty_a_o", False, 55.0),
    "slerp_shortest": ("qs_slerp_shortest", "eigen_slerp", "empty_abt_o", False, 364.5),
    "log": ("qs_log", "eigen_log", "empty_a_o", True, None),
    "exp": ("qs_exp", "eigen_exp", "empty_a_o", True, None),
}
JAC_BASE = {
    "multiply": "empty_ab_ojj",
    "rotate": "empty_ab_ojj",
    "to_matrix": "empty_a_oj",
    "slerp_shortest": "empty_abt_ojjj",
    "log": "empty_a_oj",
    "exp": "empty_a_oj",
}


def build(cc="cc", cxx="c++") -> Path:
    BUILD.mkdir(parents=True, exist_ok=True)
    inc = ["-I", str(ROOT / "generated" / "c")]
    steps = [
        [cc, *CSTD, *OPT, "-c", str(ROOT / "generated/c/quatspec.c"), "-o", str(BUILD / "quatspec.o")],
        [cc, "-std=c99", "-Wall", "-Wextra", "-Werror", *OPT, "-c", str(SRC / "empty.c"), "-o", str(BUILD / "empty.o")],
        [
            cc,
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            *OPT,
            *inc,
            "-c",
            str(SRC / "harness.c"),
            "-o",
            str(BUILD / "harness.o"),
        ],
        [cxx, *OPT, "-I/usr/include/eigen3", "-c", str(SRC / "eigen_ops.cpp"), "-o", str(BUILD / "eigen_ops.o")],
        [
            cxx,
            "-o",
            str(BUILD / "harness"),
            *(str(BUILD / f) for f in ("harness.o", "empty.o", "eigen_ops.o", "quatspec.o")),
            "-lm",
        ],
    ]
    for cmd in steps:
        subprocess.run(cmd, check=True)
    return BUILD / "harness"


def kernels(exe):
    return subprocess.run([str(exe), "list"], capture_output=True, text=True, check=True).stdout.split()


def time_ns(exe, names) -> dict:
    out = subprocess.run([str(exe), "time", *names], capture_output=True, text=True, check=True).stdout
    return {k: float(v) for k, v in (line.split() for line in out.splitlines())}


def instructions(exe, name, n=4096) -> float:
    """Callgrind Ir inside bench_run (loop + callees, libm included) per element."""
    out = BUILD / f"callgrind.{name}.out"
    env = dict(os.environ, LD_BIND_NOW="1")  # no lazy-binding resolver in the count
    subprocess.run(
        [
            "valgrind",
            "--tool=callgrind",
            "--collect-atstart=no",
            "--toggle-collect=bench_run",
            f"--callgrind-out-file={out}",
            str(exe),
            "count",
            name,
        ],
        capture_output=True,
        text=True,
        check=True,
        env=env,
    )
    m = re.search(r"^summary:\s+(\d+)", out.read_text(), re.M)
    if not m:
        m = re.search(r"^totals:\s+(\d+)", out.read_text(), re.M)
    assert m, f"{out}: no instruction total"
    return int(m.group(1)) / n


def run(log=print, cc="cc", cxx="c++") -> dict:
    if shutil.which(cxx) is None or not Path("/usr/include/eigen3/Eigen/Geometry").exists():
        return {"error": "Eigen 3 headers or a C++ compiler not found"}
    exe = build(cc, cxx)
    names = kernels(exe)
    log(f"  C: timing {len(names)} kernels")
    ns: dict[str, float] = {}
    for _ in range(3):  # best of 3 runs of best-of-7
        for k, v in time_ns(exe, names).items():
            ns[k] = min(v, ns.get(k, float("inf")))
    have_valgrind = shutil.which("valgrind") is not None
    ir = {}
    if have_valgrind:
        log(f"  C: callgrind over {len(names)} kernels")
        ir = {k: instructions(exe, k) for k in names}
    rows = []
    for op, (qk, ek, base, proxy, anchor) in OPS.items():
        jk = qk + "_with_jacobians"
        row = {"op": op, "proxy": proxy, "anchor_ir": anchor}
        for key, k, b in (("qs", qk, base), ("eigen", ek, base), ("jac", jk, JAC_BASE[op])):
            row[f"{key}_ns"] = ns[k] - ns[b]
            row[f"{key}_ir"] = (ir[k] - ir[b]) if ir else None
        rows.append(row)
    return {
        "rows": rows,
        "baselines": {k: (ns[k], ir.get(k)) for k in names if k.startswith("empty")},
        "raw_ns": ns,
        "raw_ir": ir,
    }
