"""A user's own entries (examples/user_spec/), generated, checked and documented.

docs/your-own-functions.md runs as written (its ```sh blocks, in order, in a temporary
workspace that links the repository's folders: the output lands there), with the commands
of an installed wheel (quatspec-generate, quatspec-vectors, quatspec-verify, python) as the
clone's `.venv/bin/python -m ...` (tests/test_packaging.py runs the page from the wheel
itself); on what it wrote,
the C compiles with the strict flags under gcc and clang, and the C (through ctypes), the
NumPy package and the CasADi package (SX and MX) pass the vectors the walkthrough computed.
"""

import re
import subprocess
import sys
from pathlib import Path

import _cbuild
import pytest
from conftest import STRICT

from conformance import adapters, runner
from conformance.vector_io import op_names
from conformance.verify.cli import CASADI_COVERS

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "your-own-functions.md"
LINKED = ("spec", "generator", "conformance", "examples", ".venv", "pyproject.toml")
ENTRIES = ["gravity_residual", "attitude_control_error"]
# the installed wheel's commands, as a clone runs them
COMMANDS = {
    "quatspec-generate": "generator",
    "quatspec-vectors": "conformance.vectors",
    "quatspec-verify": "conformance.verify",
}


def doc_commands() -> str:
    blocks = re.findall(r"^```sh\n(.*?)^```", DOC.read_text(), re.S | re.M)
    assert len(blocks) >= 4, "the walkthrough's commands are its ```sh blocks"
    return "\n".join(blocks)


def _run_the_walkthrough():
    work = _cbuild.directory() / "walkthrough"
    work.mkdir()
    for name in LINKED:
        (work / name).symlink_to(ROOT / name)
    bin_dir = work / "bin"
    bin_dir.mkdir()
    python = ROOT / ".venv" / "bin" / "python"
    for command, module in COMMANDS.items():
        (bin_dir / command).write_text(f'#!/bin/sh\nexec "{python}" -m {module} "$@"\n')
        (bin_dir / command).chmod(0o755)
    # a script, not a link: a linked interpreter would not find its virtualenv
    (bin_dir / "python").write_text(f'#!/bin/sh\nexec "{python}" "$@"\n')
    (bin_dir / "python").chmod(0o755)
    script = f'set -euo pipefail\nexport PATH="{bin_dir}:$PATH"\n' + doc_commands()
    res = _cbuild.run(["bash", "-c", script], cwd=work, capture_output=True, text=True)
    assert res.returncode == 0, f"the walkthrough failed:\n{res.stdout[-3000:]}\n{res.stderr[-3000:]}"
    return work / "build" / "my_residuals", res.stdout


# a quarter of a minute of generation and 60-digit vectors: it starts in the background
# when this module is collected (tests/_cbuild.py)
WALKTHROUGH = _cbuild.job("the walkthrough", _run_the_walkthrough)
PREFETCH = [WALKTHROUGH]


@pytest.fixture(scope="module")
def walkthrough():
    """The walkthrough's output folder, after running its commands as written."""
    return WALKTHROUGH.get()


def test_the_walkthrough_writes_the_example_spec_file_as_it_is():
    """The page's first command writes the spec file it walks through: the example's text."""
    (first, *_) = re.findall(r"^```sh\n(.*?)^```", DOC.read_text(), re.S | re.M)
    written = re.search(r"<<'EOF'\n(.*?)^EOF$", first, re.S | re.M)
    assert written and written.group(1) == (ROOT / "examples" / "user_spec" / "my_residuals.py").read_text()


def test_the_walkthrough_runs_as_written_and_every_package_passes(walkthrough):
    out, stdout = walkthrough
    # four verify runs (C, NumPy, CasADi; the float C at float32), each exiting 0 only if
    # every entry passes (set -e), each a table
    assert stdout.count("2 pass, 0 fail (0 with a defect), 0 not provided") == 4, stdout[-2000:]
    assert "out of range for float32" in stdout
    assert "NumPy: (2, 3) (2, 3, 4) (2, 3, 3)" in stdout
    assert "attitude_control_error_with_jacobians:(q[4],q_ref[4],omega[3],omega_ref[3])" in stdout
    assert re.search(r"r = \(-?\d+\.\d{6}, ", stdout)
    assert op_names(out / "vectors") == ENTRIES


def test_the_walkthrough_wrote_the_package_it_describes(walkthrough):
    out, _ = walkthrough
    files = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file() and "__pycache__" not in p.parts}
    for f in ("c/my_residuals.h", "c/my_residuals.c", "python/my_residuals/__init__.py"):
        assert f in files
    assert "python/my_residuals/casadi/__init__.py" in files
    header = (out / "c" / "my_residuals.h").read_text()
    for e in ENTRIES:
        assert f"void my_{e}(" in header and f"void my_{e}_with_jacobians(" in header
    assert "#ifndef MY_RESIDUALS_H" in header and "QUATSPEC_H" not in header
    source = (out / "c" / "my_residuals.c").read_text()
    assert "#pragma STDC FP_CONTRACT OFF" in source and '#error "quatspec: compiled with -ffast-math' in source
    # standalone: no reference to quatspec's own library or entries' C names
    assert not re.search(r"\bqsf?_", source) and "quatspec.h" not in source


@pytest.mark.parametrize("cc", ["gcc", "clang"])
@pytest.mark.parametrize("folder, prefix", [("c", "my_"), ("float/c", "myf_")])
def test_the_example_c_compiles_with_the_strict_flags(walkthrough, cc, folder, prefix, tmp_path):
    out, _ = walkthrough
    lib = tmp_path / "libmy.so"
    subprocess.run(
        [cc, *STRICT, "-O2", "-fPIC", "-shared", str(out / folder / "my_residuals.c"), "-o", str(lib), "-lm"],
        check=True,
    )
    nm = subprocess.run(["nm", "-D", "--defined-only", str(lib)], capture_output=True, text=True, check=True).stdout
    exported = sorted(line.split()[-1] for line in nm.splitlines() if " T " in line)
    assert exported == sorted(f"{prefix}{e}{s}" for e in ENTRIES for s in ("", "_with_jacobians"))


def test_the_example_in_float_computes_in_float_only(walkthrough):
    out, _ = walkthrough
    header = (out / "float" / "c" / "my_residuals.h").read_text()
    assert "void myf_gravity_residual(const float q[4], const float f_body[3], float r[3]);" in header
    source = (out / "float" / "c" / "my_residuals.c").read_text()
    assert "double" not in source and "#define myf__sqrt sqrtf" in source  # (or SSE's sqrtss under clang)


def _passes(impl, out, covers="full"):
    results = [runner.check_op(impl, n, out / "vectors", covers=covers) for n in ENTRIES]
    for r in results:
        assert r.ok and r.jacobians_provided, (r.op, r.failures[:3])
        assert r.passed > 150
    return results


def test_the_example_c_passes_its_vectors(walkthrough, tmp_path):
    out, _ = walkthrough
    lib = tmp_path / "libmy.so"
    subprocess.run(
        ["cc", *STRICT, "-O2", "-fPIC", "-shared", str(out / "c" / "my_residuals.c"), "-o", str(lib), "-lm"],
        check=True,
    )
    _passes(adapters.CLibrary(lib, prefix="my_"), out)


@pytest.fixture
def on_path(walkthrough, monkeypatch):
    out, _ = walkthrough
    monkeypatch.syspath_prepend(str(out / "python"))
    yield out
    for name in [m for m in sys.modules if m == "my_residuals" or m.startswith("my_residuals.")]:
        del sys.modules[name]


def test_the_example_numpy_package_imports_on_its_own_and_passes_its_vectors(on_path):
    import my_residuals

    assert Path(my_residuals.__file__).resolve().is_relative_to(on_path.resolve())
    assert my_residuals.backend().name == "pure-numpy"  # it has no compiled library to look for
    assert my_residuals.OPERATIONS == tuple(ENTRIES)
    with pytest.raises(ValueError, match="gravity_residual: argument 'q' must have shape"):
        my_residuals.gravity_residual([1.0, 0.0, 0.0], [0.0, 0.0, 9.8])
    _passes(adapters.NumpyPackage("my_residuals", path="pure"), on_path)


@pytest.mark.parametrize("graph", ["SX", "MX"])
def test_the_example_casadi_package_passes_its_vectors(on_path, graph):
    results = _passes(adapters.CasadiPackage("my_residuals.casadi", graph), on_path, covers=CASADI_COVERS)
    # the ordinary range only: the full-range cases are out of range, never passed
    assert all(r.all.out_of_range > 0 for r in results)
