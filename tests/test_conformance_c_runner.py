"""The standalone C runner (conformance/c_runner): built normally, under ASan+UBSan with gcc
and clang, and run under valgrind memcheck, over every vector; it must report every op and
fail (exit 1, naming op and case) when the library is wrong, and reject malformed mirrors
with a one-line error (exit 2)."""

import re
import shutil
import subprocess
from pathlib import Path

import pytest

import spec

ROOT = Path(__file__).resolve().parent.parent
VECTORS = ROOT / "conformance" / "vectors"
STRICT = [
    "-std=c99",
    "-Wall",
    "-Wextra",
    "-Wpedantic",
    "-Wshadow",
    "-Wdouble-promotion",
    "-Wconversion",
    "-Wcast-qual",
    "-Wstrict-prototypes",
    "-Werror",
]
SANITIZE = ["-O1", "-g", "-fno-omit-frame-pointer", "-fsanitize=address,undefined", "-fno-sanitize-recover=all"]
SOURCES = [ROOT / "conformance/c_runner/runner.c", ROOT / "generated/c/quatspec_dispatch.c"]


def _need(tool, package):
    if shutil.which(tool) is None:
        pytest.fail(f"{tool} not found: install it (apt-get install {package}, or `make setup` as root)")


def build(out, cc="cc", flags=("-O2",), library=ROOT / "generated/c/quatspec.c"):
    _need(cc, {"cc": "gcc", "gcc": "gcc", "clang": "clang"}.get(cc, cc))
    out.parent.mkdir(parents=True, exist_ok=True)
    cmd = [cc, *STRICT, *flags, f"-I{ROOT / 'generated/c'}", *map(str, SOURCES), str(library), "-lm", "-o", str(out)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return out


def run(exe, *args, prefix=(), timeout=120):
    return subprocess.run(
        [*prefix, str(exe), "--dir", str(VECTORS), *args], capture_output=True, text=True, timeout=timeout
    )


def _assert_all_pass(p):
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    names = re.findall(r"^result (\S+) (\d+) (\d+) ", p.stdout, re.M)
    assert [n for n, _, _ in names] == list(spec.OPS)
    for n, passed, total in names:
        assert int(total) > 50 and passed == total, n
    assert p.stderr == ""


@pytest.fixture(scope="module")
def runner(tmp_path_factory):
    return build(tmp_path_factory.mktemp("runner") / "qs_conformance")


def test_runner_passes_every_op(runner):
    _assert_all_pass(run(runner, "--machine"))


def test_runner_human_output(runner):
    p = run(runner, "--op", "log", "--op", "slerp")
    assert p.returncode == 0
    assert re.search(r"^log\s+8\s+(\d+)/\1\s", p.stdout, re.M), p.stdout
    assert "all conform:" in p.stdout


@pytest.mark.parametrize("cc", ["gcc", "clang"])
def test_runner_clean_under_sanitizers(tmp_path, cc):
    exe = build(tmp_path / f"qs_conformance-{cc}", cc=cc, flags=SANITIZE)
    _assert_all_pass(run(exe, "--machine", timeout=300))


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
    exe = build(tmp_path / "qs_wrong", library=lib)
    p = run(exe, "--machine")
    assert p.returncode == 1
    failing = re.findall(r"^result (\S+) (\d+) (\d+) \S+ \S+ \d+ (.+)$", p.stdout, re.M)
    bad = [(n, cid) for n, passed, total, cid in failing if passed != total]
    import json

    doc = json.loads((VECTORS / "log.json").read_text())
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
    text = (VECTORS / "log.txt").read_text()
    (tmp_path / "log.txt").write_text(edit(text))
    p = subprocess.run([str(runner), "--dir", str(tmp_path), "--op", "log"], capture_output=True, text=True)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and str(tmp_path / "log.txt") in lines[0] and message in lines[0], p.stderr
