"""The C target compiles warning-free under gcc and clang with the project's strict flags,
runs clean under AddressSanitizer + UBSan over the whole vector set, and `make build`
produces the static and shared libraries.

The objects compiled here are the session's (tests/_cbuild.py): the -O2 one checked for
warnings is the library the NumPy tests load, the sanitizer build the one
tests/test_conformance_c_runner.py links into its sanitizer runner."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import _cbuild
import pytest
from conftest import C_SOURCES, ROOT, STRICT, build_c_library

# every build cell (tests/_cbuild.py: -O2 and -O3 -march=native, with and without FMA
# contraction; tests/test_conformance_c_runner.py runs each over the vectors), -O0, and the
# portable build (_cbuild.PORTABLE)
BUILDS = {
    **{f"{cc} -O0": (cc, tuple(_cbuild.library_flags("-O0"))) for cc in ("gcc", "clang")},
    **_cbuild.CELLS,
    **{f"{cc} -O2 portable": (cc, _cbuild.PORTABLE_FLAGS) for cc in ("gcc", "clang")},
}
# the sanitizer build, as a library for ctypes (and linked into the sanitizer runner)
SANITIZED = ("gcc", (*STRICT, *_cbuild.SANITIZE, "-fPIC", f"-I{_cbuild.GEN_C}"))
PREFETCH: list = [(*BUILDS[b], s) for b in BUILDS for s in C_SOURCES]
PREFETCH += [(*SANITIZED, s) for s in C_SOURCES]


@pytest.mark.parametrize("src", ["quatspec.c", "quatspec_batch.c"])
@pytest.mark.parametrize("build", list(BUILDS))
def test_compiles_without_warnings(build, src):
    """(With -fPIC, as the libraries are compiled: these objects are the session's.)"""
    cc, flags = BUILDS[build]
    assert shutil.which(cc), f"{cc} is not installed (tools/setup.sh installs it with apt-get)"
    res = _cbuild.compile_object(cc, flags, ROOT / "generated/c" / src)
    assert res.returncode == 0 and res.stderr == "", res.stderr


def test_header_is_valid_cplusplus(tmp_path):
    src = tmp_path / "t.cpp"
    src.write_text(
        '#include "quatspec.h"\nint main() { double q[4] = {1, 0, 0, 0}, o[4];\n'
        " qs_multiply(q, q, o); return o[0] == 1.0 ? 0 : 1; }\n"
    )
    subprocess.run(
        [
            "g++",
            "-std=c++11",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-c",
            str(src),
            "-I",
            str(ROOT / "generated/c"),
            "-o",
            str(tmp_path / "t.o"),
        ],
        check=True,
    )


def test_make_build_makes_both_libraries():
    """Each C target's libraries where generated/targets.mk puts them, build/<out_dir>/
    (the build rules come from the target descriptions, so the paths are fixed there)."""
    subprocess.run(["make", "-s", "build"], cwd=ROOT, check=True)
    described = json.loads((ROOT / "generated" / "targets.json").read_text())["targets"]
    built = [t for t in described if t["c_build"]]
    assert built
    for t in built:
        stem = ROOT / "build" / t["out_dir"] / f"lib{t['c_build']['library']}"
        assert Path(f"{stem}.a").stat().st_size > 0
        assert Path(f"{stem}.so").stat().st_size > 0
    from quatspec import _native

    assert _native.load(ROOT / "build/c/libquatspec.so") is not None, "no batch kernels in libquatspec.so"


def _sanitized_run():
    """The ASan + UBSan library driven over every vector through ctypes by a child Python
    with the runtime preloaded: its CompletedProcess."""
    lib = build_c_library(*SANITIZED)
    asan = subprocess.run(["gcc", "-print-file-name=libasan.so"], capture_output=True, text=True).stdout.strip()
    ubsan = subprocess.run(["gcc", "-print-file-name=libubsan.so"], capture_output=True, text=True).stdout.strip()
    code = (
        "import sys, spec\n"
        "from conformance import adapters\n"
        "from conformance.runner import check_op\n"
        f"lib = adapters.CLibrary({str(lib)!r})\n"
        "bad = [r.op for r in (check_op(lib, n) for n in spec.OPS) if not r.ok]\n"
        "print('checked', len(spec.OPS), 'ops; failing:', bad)\n"
        "sys.exit(1 if bad else 0)\n"
    )
    env = dict(
        os.environ,
        LD_PRELOAD=f"{asan} {ubsan}",
        ASAN_OPTIONS="detect_leaks=0:abort_on_error=1",
        UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1",
        PYTHONPATH=str(ROOT),
    )
    return _cbuild.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True)


# the compile and the run (half a minute) start in the background when this module is collected
SANITIZED_RUN = _cbuild.job("the sanitizer run over ctypes", _sanitized_run)
PREFETCH.append(SANITIZED_RUN)


def test_sanitizers_over_all_vectors():
    """ASan + UBSan build (-O1, as `make c-runner-sanitize`), driven through ctypes by a
    child Python with the runtime preloaded."""
    res = SANITIZED_RUN.get()
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    assert "runtime error" not in res.stderr and "AddressSanitizer" not in res.stderr, res.stderr[-3000:]
    assert "failing: []" in res.stdout


@pytest.mark.parametrize("src", ["quatspec.c", "quatspec_batch.c"])
@pytest.mark.parametrize("cc", ["gcc", "clang"])
@pytest.mark.parametrize("flag", ["-ffast-math", "-Ofast", "-ffinite-math-only"])
def test_fast_math_is_refused_unless_allowed(cc, flag, src):
    """The library's sources stop with an #error naming the flag and the opt-in macro."""
    path = str(ROOT / "generated/c" / src)
    res = subprocess.run([cc, *STRICT, flag, "-fsyntax-only", path], capture_output=True, text=True)
    assert res.returncode != 0 and "QUATSPEC_ALLOW_FAST_MATH" in res.stderr, res.stderr
    assert flag.lstrip("-") in res.stderr or "__FAST_MATH__" in res.stderr, res.stderr
    allowed = subprocess.run(
        [cc, *STRICT, flag, "-DQUATSPEC_ALLOW_FAST_MATH", "-fsyntax-only", path], capture_output=True, text=True
    )
    assert allowed.returncode == 0, allowed.stderr
