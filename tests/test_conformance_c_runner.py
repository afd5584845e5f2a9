"""The standalone C runner (conformance/c_runner): built normally, under ASan+UBSan with gcc
and clang, and run under valgrind memcheck, over every vector; it must report every op and
fail (exit 1, naming op and case) when the library is wrong, and reject malformed mirrors
with a one-line error (exit 2); it reads the text mirrors made from the JSON at build time.  It judges as conformance/judge.py does: a float library
(QS_DISPATCH_SCALAR_BITS 32) on the float32 set at float eps, cases tagged full-range out
of range with --covers ordinary; checked here on synthetic libraries."""

import re
import shutil
import subprocess
from pathlib import Path

import _cbuild
import pytest

import spec
from conformance.catalog import documents
from conformance.mirror import text_dir, write_mirrors
from conformance.vector_io import vector_dir
from spec.tangent_program import tangent_shapes

# every vector document (the spec entries and their <op>_tangent), in the runner's order
DOCUMENTS = list(documents())
ROOT = Path(__file__).resolve().parent.parent
JSON_DIR = ROOT / "conformance" / "vectors"
# what the runner reads: the text mirrors of the JSON, made at build time (build/vectors-text/)
TEXT = text_dir(JSON_DIR)
STRICT = _cbuild.STRICT
SANITIZE = _cbuild.SANITIZE
SOURCES = [ROOT / "conformance/c_runner/runner.c", ROOT / "generated/c/quatspec_dispatch.c"]
LIBRARY = ROOT / "generated/c/quatspec.c"


def _need(tool, package):
    if shutil.which(tool) is None:
        pytest.fail(f"{tool} not found: install it (apt-get install {package}, or `make setup` as root)")


def _flags(flags):
    return (*STRICT, *flags, "-fPIC", f"-I{_cbuild.GEN_C}")


def build(cc="cc", flags=("-O2",), library=LIBRARY):
    """The runner linked to ``library``: runner.c, the dispatch table and the library, each
    compiled once per session per (compiler, flags) (tests/_cbuild.py; the -O2 quatspec.c
    is the one tests/test_c_build.py checks, the sanitizer one its ctypes library)."""
    _need(cc, {"cc": "gcc", "gcc": "gcc", "clang": "clang"}.get(cc, cc))
    return _cbuild.executable(cc, _flags(flags), [*SOURCES, library])


PREFETCH = [("cc", _flags(("-O2",)), s) for s in [*SOURCES, LIBRARY]]
PREFETCH += [(cc, _flags(("-O2",)), s) for cc, _ in _cbuild.CELLS.values() for s in SOURCES]
PREFETCH += [(cc, flags, LIBRARY) for cc, flags in _cbuild.CELLS.values()]
PREFETCH += [(cc, _flags(SANITIZE), s) for cc in ("gcc", "clang") for s in [*SOURCES, LIBRARY]]
# the wrong library: -O0 (what is checked is that the runner catches it, not its speed)
PREFETCH += [("clang", _flags(("-O0",)), s) for s in SOURCES]


def build_object():
    """The session's -O2 quatspec.o."""
    return _cbuild.compile_object("cc", _flags(("-O2",)), LIBRARY).ok()


def run(exe, *args, prefix=(), timeout=120):
    return subprocess.run(
        [*prefix, str(exe), "--dir", str(TEXT), *args], capture_output=True, text=True, timeout=timeout
    )


def _assert_all_pass(p):
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    names = re.findall(r"^result (\S+) (\d+) (\d+) ", p.stdout, re.M)
    assert [n for n, _, _ in names] == DOCUMENTS
    for n, passed, total in names:
        assert int(total) > 50 and passed == total, n
    assert p.stderr == ""


@pytest.fixture(scope="module", autouse=True)
def text_mirrors():
    """The mirrors made from the JSON as it is (those missing or stale), float64 and float32."""
    for precision in ("float64", "float32"):
        write_mirrors(vector_dir(JSON_DIR, precision))


@pytest.fixture(scope="module")
def runner():
    return build()


def test_runner_passes_every_op(runner):
    _assert_all_pass(run(runner, "--machine"))


def test_runner_reads_the_build_time_mirrors_by_default(runner):
    """Run from the repository with no --dir, as docs/verify.md shows it: build/vectors-text."""
    p = subprocess.run([str(runner), "--machine", "--op", "log"], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 0 and p.stdout.startswith("result log "), p.stdout + p.stderr
    q = subprocess.run([str(runner), "--op", "log"], cwd=ROOT / "conformance", capture_output=True, text=True)
    assert q.returncode == 2 and "build/vectors-text/log.txt" in q.stderr and "make vectors-text" in q.stderr


def test_runner_human_output(runner):
    p = run(runner, "--op", "log", "--op", "slerp")
    assert p.returncode == 0
    assert re.search(r"^log\s+8\s+(\d+)/\1\s", p.stdout, re.M), p.stdout
    assert "all conform:" in p.stdout


@pytest.mark.parametrize("cc", ["gcc", "clang"])
def test_runner_clean_under_sanitizers(cc):
    exe = build(cc=cc, flags=SANITIZE)
    _assert_all_pass(run(exe, "--machine", timeout=300))


@pytest.mark.parametrize("cell", list(_cbuild.CELLS))
def test_every_build_cell_passes_every_op(cell):
    """The library as each build cell compiles it (tests/_cbuild.py: gcc and clang, -O2 and
    -O3 -march=native, FMA contraction by default and fast), the runner at -O2."""
    cc, flags = _cbuild.CELLS[cell]
    _need(cc, cc)
    exe = _cbuild.executable(cc, _flags(("-O2",)), [*SOURCES, (flags, LIBRARY)])
    _assert_all_pass(run(exe, "--machine"))


def test_runner_clean_under_valgrind(runner):
    # The whole set: about 7400 cases, a few seconds under memcheck, so no subset is needed.
    _need("valgrind", "valgrind")
    p = run(
        runner,
        "--machine",
        prefix=["valgrind", "-q", "--error-exitcode=97", "--leak-check=full", "--errors-for-leak-kinds=definite"],
        timeout=300,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    _assert_all_pass(p)


def test_runner_catches_a_wrong_library(tmp_path):
    """A library whose qs_log zeroes the vector part below |v| = 1e-8 (rowan's behaviour):
    the runner must fail log at its first such case, and nothing else."""
    src = (ROOT / "generated/c/quatspec.c").read_text()
    wrong = src.replace(
        "void qs_log(const double q[4], double out[4])\n{",
        "void qs_log(const double q[4], double out[4])\n{\n"
        "    if (q[1]*q[1] + q[2]*q[2] + q[3]*q[3] < 1e-16 && (q[1] != 0.0 || q[2] != 0.0 || q[3] != 0.0)) {\n"
        "        out[0] = 0.5 * log(q[0]*q[0]); out[1] = out[2] = out[3] = 0.0; return;\n    }",
        1,
    )
    assert wrong != src
    lib = tmp_path / "wrong.c"
    lib.write_text(wrong)
    # -O0 and clang, the quickest compile of 2.7 MB of C: the runner's verdict is checked,
    # not the optimizer, and "log fails, nothing else does" holds at every level
    exe = build("clang", ("-O0",), library=lib)
    p = run(exe, "--machine")
    assert p.returncode == 1
    failing = re.findall(r"^result (\S+) (\d+) (\d+) \d+ \S+ \S+ \d+ (.+)$", p.stdout, re.M)
    bad = [(n, cid) for n, passed, total, cid in failing if passed != total]
    import json

    doc = json.loads((JSON_DIR / "log.json").read_text())
    first = next(
        c["id"]
        for c in doc["cases"]
        if all(isinstance(x, float) for x in c["inputs"]["q"]) and 0 < sum(x * x for x in c["inputs"]["q"][1:]) < 1e-16
    )
    assert bad == [("log", first)], bad


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda t: t.replace("\nscale ", "\nscale 0x1p+0 ", 1), "scale: unexpected extra field"),
        (lambda t: t.replace("\nout ", "\nout zz ", 1), "'zz' is not a number"),
        (lambda t: t.replace("inputs 1 q 4", "inputs 1 q 3", 1), "size of 'q' differs"),
        (lambda t: t.rsplit("\nend", 1)[0], "file ends"),
    ],
)
def test_runner_rejects_malformed_mirror(runner, tmp_path, edit, message):
    text = (TEXT / "log.txt").read_text()
    (tmp_path / "log.txt").write_text(edit(text))
    p = subprocess.run([str(runner), "--dir", str(tmp_path), "--op", "log"], capture_output=True, text=True)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and str(tmp_path / "log.txt") in lines[0] and message in lines[0], p.stderr


# ------------------------------------------------ float libraries and the declared range
def _float_rounding_library(tmp_path):
    """The generated C with every result rounded to float: a stand-in for a correct float
    library (its functions take and return doubles, as the dispatch wrappers do), and the
    dispatch header saying 32 bits."""
    hdr = tmp_path / "inc"
    hdr.mkdir()
    text = (ROOT / "generated/c/quatspec_dispatch.h").read_text()
    assert "#define QS_DISPATCH_SCALAR_BITS 64" in text
    (hdr / "quatspec_dispatch.h").write_text(text.replace("QS_DISPATCH_SCALAR_BITS 64", "QS_DISPATCH_SCALAR_BITS 32"))
    (hdr / "quatspec.h").write_text((ROOT / "generated/c/quatspec.h").read_text())
    tangent = [op for op in spec.OPS if spec.OPS[op].tangent_jacobians]
    renamed = (
        [f"-Dqs_{op}=qsd_{op}" for op in spec.OPS]
        + [f"-Dqs_{op}_with_jacobians=qsd_{op}_wj" for op in spec.OPS]
        + [f"-Dqs_{op}_with_tangent_jacobians=qsd_{op}_wt" for op in tangent]
    )
    shim = ["#include <stddef.h>", '#include "quatspec.h"']
    shim.append(
        "static void to_float_(double *x, size_t n) { size_t i; if (!x) return; for (i = 0; i < n; i++) x[i] = (double)(float)x[i]; }"
    )
    for name, op in spec.OPS.items():
        ins = [f"double {a.name}" if not a.shape else f"const double {a.name}[{a.size}]" for a in op.inputs]
        outs = [f"double *{a.name}" if not a.shape else f"double {a.name}[{a.size}]" for a in op.outputs]
        jacs = [f"double *d_{a.name}" for a in op.inputs]
        args = [a.name for a in op.inputs] + [a.name for a in op.outputs]
        jargs = args + [f"d_{a.name}" for a in op.inputs]
        rounds = "".join(f" to_float_({a.name}, {a.size});" for a in op.outputs)
        jrounds = rounds + "".join(f" to_float_(d_{a.name}, {op.out_size * a.size});" for a in op.inputs)
        shim.append(f"void qsd_{name}({', '.join(ins + outs)});")
        shim.append(f"void qsd_{name}_wj({', '.join(ins + outs + jacs)});")
        shim.append(f"void qs_{name}({', '.join(ins + outs)}) {{ qsd_{name}({', '.join(args)});{rounds} }}")
        shim.append(
            f"void qs_{name}_with_jacobians({', '.join(ins + outs + jacs)}) {{ qsd_{name}_wj({', '.join(jargs)});{jrounds} }}"
        )
        if op.tangent_jacobians:  # its tangent Jacobians have their own shapes (NULL: not wanted)
            trounds = rounds + "".join(
                f" to_float_(d_{a.name}, {r * c});" for a, (r, c) in zip(op.inputs, tangent_shapes(op))
            )
            shim.append(f"void qsd_{name}_wt({', '.join(ins + outs + jacs)});")
            shim.append(
                f"void qs_{name}_with_tangent_jacobians({', '.join(ins + outs + jacs)})"
                f" {{ qsd_{name}_wt({', '.join(jargs)});{trounds} }}"
            )
    (tmp_path / "shim.c").write_text("\n".join(shim) + "\n")
    # the session's -O2 quatspec.o with its functions renamed qs_* -> qsd_* (objcopy: what
    # compiling it again with -Dqs_x=qsd_x gives, without a second compile of 2.7 MB)
    lib_obj = tmp_path / "double.o"
    (tmp_path / "renamed.txt").write_text("".join(f"{r[2:].replace('=', ' ')}\n" for r in renamed))
    subprocess.run(
        ["objcopy", f"--redefine-syms={tmp_path / 'renamed.txt'}", str(build_object()), str(lib_obj)], check=True
    )
    exe = tmp_path / "qs_conformance_f32"
    cmd = [
        "cc",
        *STRICT,
        "-O2",
        f"-I{hdr}",
        *map(str, SOURCES),
        str(tmp_path / "shim.c"),
        str(lib_obj),
        "-lm",
        "-o",
        str(exe),
    ]
    p = subprocess.run(cmd, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return exe


def test_float_library_is_judged_on_the_float32_set(tmp_path):
    exe = _float_rounding_library(tmp_path)
    p = subprocess.run([str(exe), "--machine", "--dir", str(TEXT / "float32")], capture_output=True, text=True)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr
    rows = re.findall(r"^result (\S+) (\d+) (\d+) (\d+) (\S+) ", p.stdout, re.M)
    assert [r[0] for r in rows] == DOCUMENTS
    for name, passed, total, oor, worst in rows:
        assert int(passed) + int(oor) == int(total) and int(passed) > int(total) / 2, name
        assert float.fromhex(worst) <= 2.5, name  # rounded to float: within a couple of float eps
    assert sum(int(r[3]) for r in rows) > 500  # 1e-300, subnormals, 1e300: out of range for float
    # and the double set is refused: the library computes in float
    q = subprocess.run([str(exe), "--dir", str(TEXT), "--op", "log"], capture_output=True, text=True)
    assert q.returncode == 2 and "vectors for float64, the library computes in float32" in q.stderr


def test_double_library_refuses_the_float32_set(runner):
    p = run(runner, "--op", "log")
    assert p.returncode == 0
    q = subprocess.run([str(runner), "--dir", str(TEXT / "float32"), "--op", "log"], capture_output=True, text=True)
    assert q.returncode == 2 and "vectors for float32, the library computes in float64" in q.stderr


def test_covers_ordinary_puts_full_range_cases_out_of_range(runner, tmp_path):
    """Cases tagged full-range are out of range for a library covering the ordinary range
    only (--covers ordinary): counted apart, never passed; with --covers full they are judged."""
    text = (TEXT / "log.txt").read_text()
    lines = text.splitlines()
    tagged = 0
    for i, line in enumerate(lines):
        if line.startswith("case "):
            n, *tags = lines[i + 1].split()[1:]
            if line.startswith("case bad:") and "full-range" not in tags:
                tags.append("full-range")
                lines[i + 1] = " ".join(["tags", str(len(tags)), *tags])
            tagged += "full-range" in tags
    assert tagged > 10
    (tmp_path / "log.txt").write_text("\n".join(lines) + "\n")
    full = subprocess.run(
        [str(runner), "--machine", "--dir", str(tmp_path), "--op", "log"], capture_output=True, text=True
    )
    ordinary = subprocess.run(
        [str(runner), "--machine", "--dir", str(tmp_path), "--op", "log", "--covers", "ordinary"],
        capture_output=True,
        text=True,
    )
    assert full.returncode == 0 and ordinary.returncode == 0, ordinary.stderr
    f = full.stdout.split()
    o = ordinary.stdout.split()
    assert f[4] == "0" and int(o[4]) == tagged  # out of range
    assert int(o[2]) == int(f[2]) - tagged and o[3] == f[3]  # passed drops by them, total stays


def test_out_of_range_tag_is_never_judged(runner, tmp_path):
    """A case tagged out-of-range is not judged even if the library gets it wrong: here
    its expected value is corrupted, and the runner still passes, counting it apart."""
    text = (TEXT / "log.txt").read_text()
    lines = text.splitlines()
    i = lines.index("case random-0")
    n, *tags = lines[i + 1].split()[1:]
    lines[i + 1] = " ".join(["tags", str(int(n) + 1), *tags, "out-of-range"])
    lines[i + 3] = "out " + " ".join(["0x1p+9"] * 4)
    (tmp_path / "log.txt").write_text("\n".join(lines) + "\n")
    p = subprocess.run(
        [str(runner), "--machine", "--dir", str(tmp_path), "--op", "log"], capture_output=True, text=True
    )
    assert p.returncode == 0 and p.stdout.split()[4] == "1", p.stdout
    lines[i + 1] = " ".join(["tags", n, *tags])
    (tmp_path / "log.txt").write_text("\n".join(lines) + "\n")
    p = subprocess.run(
        [str(runner), "--machine", "--dir", str(tmp_path), "--op", "log"], capture_output=True, text=True
    )
    assert p.returncode == 1 and p.stdout.rstrip().endswith("random-0"), p.stdout
