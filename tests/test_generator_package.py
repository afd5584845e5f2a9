"""Standalone packages from quatspec's own catalog (--op), mixed ones, and the CLI's refusals."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import STRICT

from conformance.targets import checks
from conformance.verify.cli import CASADI_COVERS

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "user_spec" / "my_residuals.py"


def _generator(*args):
    return subprocess.run([sys.executable, "-m", "generator", *args], cwd=ROOT, capture_output=True, text=True)


def test_a_subset_of_the_catalog_for_firmware_passes_the_shipped_vectors(tmp_path):
    out = tmp_path / "fw"
    res = _generator("--op", "rotate", "--op", "multiply", "--prefix", "fw_", "--target", "c", "--out", str(out))
    assert res.returncode == 0, res.stderr
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()) == [
        "c/quatspec.c",
        "c/quatspec.h",
    ]
    lib = tmp_path / "libfw.so"
    src = str(out / "c" / "quatspec.c")
    subprocess.run(["cc", *STRICT, "-O2", "-fPIC", "-shared", src, "-o", str(lib), "-lm"], check=True)
    nm = subprocess.run(["nm", "-D", "--defined-only", str(lib)], capture_output=True, text=True, check=True).stdout
    exported = sorted(line.split()[-1] for line in nm.splitlines() if " T " in line)
    assert exported == [  # (both have tangent-space Jacobians too)
        "fw_multiply",
        "fw_multiply_with_jacobians",
        "fw_multiply_with_tangent_jacobians",
        "fw_rotate",
        "fw_rotate_with_jacobians",
        "fw_rotate_with_tangent_jacobians",
    ]
    verify = [sys.executable, "-m", "conformance.verify", "--c-source", src, "--prefix", "fw_"]
    ops = [x for op in ("rotate", "multiply", "rotate_tangent", "multiply_tangent") for x in ("--op", op)]
    res = subprocess.run([*verify, *ops], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr
    assert "4 pass, 0 fail (0 with a defect), 0 not provided" in res.stdout  # the tangent functions too


def test_a_package_may_mix_user_entries_and_quatspecs(tmp_path):
    out = tmp_path / "mixed"
    res = _generator(
        "--spec", str(EXAMPLE), "--op", "gravity_residual", "--op", "rotate", "--target", "numpy", "--out", str(out)
    )
    assert res.returncode == 0, res.stderr
    pkg = out / "python" / "my_residuals"
    assert (pkg / "my_residuals.py").is_file() and (pkg / "rotation.py").is_file()
    assert "from my_residuals.py" in (pkg / "my_residuals.py").read_text()
    assert "from spec/rotation.py" in (pkg / "rotation.py").read_text()
    code = (
        "import my_residuals as m; print(m.OPERATIONS); print(m.rotate([0.0, 1.0, 0.0, 0.0], [0.0, 1.0, 0.0]).tolist())"
    )
    run = subprocess.run([sys.executable, "-c", code], cwd=out / "python", capture_output=True, text=True, check=True)
    assert run.stdout.splitlines() == ["('gravity_residual', 'rotate')", "[0.0, -1.0, 0.0]"]


def test_check_says_whether_the_package_is_current(tmp_path):
    out = tmp_path / "pkg"
    args = ("--spec", str(EXAMPLE), "--target", "casadi", "--out", str(out))
    assert _generator(*args).returncode == 0
    assert (out / "python" / "my_residuals" / "__init__.py").is_file()  # a bare one: only CasADi asked
    assert _generator(*args, "--check").returncode == 0
    f = out / "python" / "my_residuals" / "casadi" / "my_residuals.py"
    f.write_text(f.read_text() + "# edited\n")
    res = _generator(*args, "--check")
    assert res.returncode == 1 and "stale: 1 file(s)" in res.stderr


def test_a_float_subset_is_quatspecs_float32_c_and_passes_the_float32_vectors(tmp_path):
    out = tmp_path / "f"
    res = _generator("--op", "rotate", "--op", "log", "--target", "c", "--scalar", "float", "--out", str(out))
    assert res.returncode == 0, res.stderr
    header = (out / "c" / "quatspec.h").read_text()
    assert "void qsf_rotate(const float q[4], const float v[3], float out[3]);" in header  # qsf_ by default
    assert "double" not in (out / "c" / "quatspec.c").read_text()
    # the functions are those of quatspec's own float32 C target, under the same names
    shipped = (ROOT / "generated" / "c_float" / "quatspecf.c").read_text()
    for fn in ("qsf_rotate", "qsf_log_with_jacobians"):
        assert _function(out / "c" / "quatspec.c", fn) == _function_text(shipped, fn)
    src = str(out / "c" / "quatspec.c")
    for cc in ("gcc", "clang"):
        subprocess.run([cc, *STRICT, "-O2", "-c", src, "-o", str(tmp_path / f"{cc}.o")], check=True)
    verify = [sys.executable, "-m", "conformance.verify", "--c-source", src, "--precision", "float32"]
    res = subprocess.run([*verify, "--op", "rotate", "--op", "log"], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr
    assert "2 pass, 0 fail" in res.stdout and "float32" in res.stdout


def _function_text(source: str, name: str) -> str:
    start = source.index(f"void {name}(")
    return source[start : source.index("\n}\n", start) + 3]


def _function(path, name: str) -> str:
    return _function_text(path.read_text(), name)


@pytest.mark.parametrize(
    "args, says",
    [
        (["--spec", str(EXAMPLE)], "--out DIR is required"),
        (["--op", "rotate", "--target", "fortran", "--out", "x"], "unknown target 'fortran'"),
        (["--op", "rotat", "--out", "x"], "unknown entry rotat"),
        (["--prefix", "my_"], "--prefix makes a standalone package"),
        (["--op", "rotate", "--name", "not-a-name", "--out", "x"], "is not a C and Python identifier"),
        (["--op", "rotate", "--scalar", "half", "--out", "x"], "--scalar must be one of double, float"),
    ],
)
def test_usage_errors_say_what_is_wrong(args, says):
    res = _generator(*args)
    assert res.returncode == 2 and says in res.stderr, res.stderr


def test_verify_checks_a_casadi_package_on_the_range_the_casadi_target_declares():
    declared = {c.covers for c in checks() if c.kind == "python-casadi"}
    assert declared == {CASADI_COVERS}


def test_the_generated_target_list_does_not_describe_package_hooks():
    described = json.loads((ROOT / "generated" / "targets.json").read_text())
    assert all("package" not in t for t in described["targets"])
