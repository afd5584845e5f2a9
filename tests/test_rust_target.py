"""The Rust target (generated/rust/): the crate builds warning-free (rustc, rustdoc, and
clippy where it is installed) from the checked-in sources, its conformance runner passes every float64
vector through the loader `make`'s check uses (conformance.adapters.Program), bad input
propagates NaN as the C target does, and the example of docs/rust.md runs as printed.

The crate is built once per session into a directory of its own (not build/rust/, which
`make` owns), with every warning an error."""

import json
import math
import os
import re
import shutil
import subprocess

import _cbuild
import pytest
from conftest import ROOT

from conformance import adapters, judge, targets
from conformance.runner import check_op
from conformance.vector_io import decode, decoded_inputs, load, op_names

CRATE = ROOT / "generated" / "rust"
CARGO = shutil.which("cargo")
pytestmark = pytest.mark.skipif(CARGO is None, reason="the Rust target needs cargo (rustup)")
RUNNER = "quatspec-conformance"
# the C target's library, for the bit-for-bit comparison (compiled in the background,
# shared with the other tests that link the same objects: tests/_cbuild.py)
C_FLAGS = _cbuild.library_flags("-O2", ROOT / "generated" / "c")
C_SOURCES = [ROOT / "generated" / "c" / "quatspec.c", ROOT / "generated" / "c" / "quatspec_batch.c"]
PREFETCH = [("cc", tuple(C_FLAGS), s) for s in C_SOURCES]


def _cargo(args, target_dir, cwd=CRATE, **kw):
    env = dict(os.environ, RUSTFLAGS="-D warnings", RUSTDOCFLAGS="-D warnings", CARGO_TARGET_DIR=str(target_dir))
    return subprocess.run([CARGO, *args], cwd=cwd, env=env, capture_output=True, text=True, **kw)


@pytest.fixture(scope="module")
def target_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("rust-target")


@pytest.fixture(scope="module")
def runner(target_dir):
    """The crate and its runner, built fresh in release with warnings as errors."""
    res = _cargo(["build", "--release", "--quiet"], target_dir)
    assert res.returncode == 0, res.stderr[-4000:]
    assert res.stderr.strip() == "", res.stderr[-4000:]  # (warnings would fail the build above)
    exe = target_dir / "release" / RUNNER
    assert exe.exists()
    return exe


def test_crate_builds_without_warnings(runner):
    """rustc (the fixture: -D warnings) and, where installed, clippy's default lints."""
    assert runner.stat().st_size > 0
    if subprocess.run([CARGO, "clippy", "--version"], capture_output=True).returncode != 0:
        pytest.skip("clippy is not installed")
    res = _cargo(["clippy", "--release", "--quiet", "--", "-D", "warnings"], runner.parent.parent)
    assert res.returncode == 0, res.stderr[-4000:]


def test_rustdoc_of_the_spec_docs_is_warning_free(runner):
    """The spec's doc text as rustdoc: q[4] or d_<arg> read as links or HTML tags would warn."""
    res = _cargo(["doc", "--no-deps", "--quiet"], runner.parent.parent)
    assert res.returncode == 0, res.stderr[-4000:]


def test_every_generated_rust_file_forbids_nothing_unsafe():
    lib = (CRATE / "src" / "lib.rs").read_text()
    assert "#![forbid(unsafe_code)]" in lib
    main = (CRATE / "src" / "bin" / RUNNER / "main.rs").read_text()
    assert "#![forbid(unsafe_code)]" in main
    for path in (CRATE / "src").rglob("*.rs"):
        text = path.read_text()
        assert "unsafe " not in text.replace("unsafe_code", ""), path
        assert "mul_add" not in text, path  # no fused multiply-add: the spec rounds each product


def test_crate_has_no_dependency():
    toml = (CRATE / "Cargo.toml").read_text()
    assert "[dependencies]" not in toml


def test_runner_passes_every_vector(runner):
    """Every op of the float64 set, values and Jacobians, through the same loader as the
    conformance report (a check of kind "cmd"), at today's tolerances."""
    check = next(c for c in targets.checks() if c.target == "rust")
    assert check.kind == "cmd" and check.precision is judge.FLOAT64 and check.covers == "full"
    impl = targets.implementation(check, exe=runner)
    try:
        results = [check_op(impl, n, precision=check.precision, covers=check.covers) for n in op_names()]
    finally:
        impl.close()
    assert len(results) > 100
    for r in results:
        worst = r.worst_failures(1)
        detail = f" worst {worst[0].case}: {worst[0].error:.3g} eps" if worst else ""
        assert r.provided and r.ok, f"{r.op}: {r.passed}/{r.total}{detail}"
        assert r.total >= 20 and r.passed > 0.5 * r.total, (r.op, r.passed, r.total)
        assert r.worst_jacobian is not None, f"{r.op}: no Jacobian compared"
    assert sum(r.passed for r in results) > 15000


def test_f32_runner_passes_every_float32_vector(runner):
    """quatspec::f32 through its own runner, on the float32 set at float eps (the check of
    the rust_f32 target): values and Jacobians, every op."""
    check = next(c for c in targets.checks() if c.target == "rust_f32")
    assert check.kind == "cmd" and check.precision is judge.FLOAT32
    impl = targets.implementation(check, exe=runner.parent / (RUNNER + "-f32"))
    try:
        results = [check_op(impl, n, precision=check.precision, covers=check.covers) for n in op_names()]
    finally:
        impl.close()
    for r in results:
        assert r.provided and r.ok, (r.op, r.passed, r.total, r.worst_failures(1)[:1])
        assert r.worst_jacobian is not None, f"{r.op}: no Jacobian compared"
    assert sum(r.passed for r in results) > 15000


def _bits(x: float):
    return "nan" if math.isnan(x) else x.hex()


def test_bit_for_bit_the_c_target(runner):
    """The two print the same lowered statements with the same arithmetic and call the same
    libm: every output and Jacobian entry of every vector case is the C target's double,
    bit for bit (a NaN as a NaN), with and without Jacobians."""
    impl = adapters.Program(runner)
    c = adapters.CLibrary(_cbuild.shared("cc", C_FLAGS, C_SOURCES))
    compared, differ = 0, []
    try:
        for name in op_names():
            doc = load(name)
            inputs = [decoded_inputs(k) for k in doc["cases"]]
            for jacobians in (False, True):
                for case, a, b in zip(doc["cases"], impl.run(doc, inputs, jacobians), c.run(doc, inputs, jacobians)):
                    for block in ("outputs", "jacobians"):
                        theirs = getattr(b, block)
                        for key, values in getattr(a, block).items():
                            for x, y in zip(values, theirs[key], strict=True):
                                compared += 1
                                if _bits(x) != _bits(y):
                                    differ.append((name, case["id"], key, x, y))
    finally:
        impl.close()
    assert compared > 400000
    assert differ == [], differ[:5]


def _ask(exe, requests):
    lines = "".join(json.dumps(r) + "\n" for r in requests)
    res = subprocess.run([str(exe)], input=lines, capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    return [json.loads(line) for line in res.stdout.splitlines()]


def _nan_pattern(values):
    return [isinstance(x, str) and x == "nan" for x in values]


def test_bad_input_propagates_nan_as_the_vectors_state(runner):
    """Every NaN/inf case of the vectors (tag nan-inf), asked directly: each output
    component is NaN exactly where the spec's IEEE evaluation (the vectors, which the C
    target matches) is NaN, and the runner exits 0 (nothing panics)."""
    asked = 0
    for name in op_names():
        doc = load(name)
        cases = [c for c in doc["cases"] if "nan-inf" in c["tags"]]
        if not cases:
            continue
        answers = _ask(
            runner, [{"op": name, "case": c["id"], "inputs": c["inputs"], "jacobians": False} for c in cases]
        )
        for c, a in zip(cases, answers):
            for o in doc["outputs"]:
                want = [math.isnan(decode(x)) for x in c["expected"][o["name"]]]
                assert _nan_pattern(a["outputs"][o["name"]]) == want, (name, c["id"], o["name"])
            asked += 1
    assert asked > 500


def test_nan_in_every_component_gives_nan_out(runner):
    """A NaN quaternion: log, exp, normalize, multiply and to_matrix give NaN in every
    output (docs/bad-input.md: NaN propagates), not a number made up."""
    nan = ["nan", 0.0, 0.0, 0.0]
    q = [0.5, 0.5, 0.5, 0.5]
    asks = [
        {"op": "log", "inputs": {"q": nan}},
        {"op": "exp", "inputs": {"q": nan}},
        {"op": "normalize", "inputs": {"q": nan}},
        {"op": "multiply", "inputs": {"q": nan, "p": q}},
        {"op": "to_matrix", "inputs": {"q": nan}},
    ]
    for a, got in zip(asks, _ask(runner, [{**a, "case": "nan", "jacobians": True} for a in asks])):
        assert all(all(_nan_pattern(v)) for v in got["outputs"].values()), (a["op"], got)
    # an op the crate does not have is refused as the protocol says, not a crash
    assert _ask(runner, [{"op": "no_such_op", "case": "x", "inputs": {}}]) == [{"not_provided": True}]


def test_docs_example_runs_as_printed(runner, tmp_path):
    """docs/rust.md's example, compiled against the crate and run: it prints what the page says."""
    text = (ROOT / "docs" / "rust.md").read_text()
    code = re.search(r"## Example\n.*?```rust\n(.*?)```", text, re.S).group(1)
    printed = re.search(r"\nprints\n\n```text\n(.*?)```", text, re.S).group(1)
    (tmp_path / "src").mkdir()
    (tmp_path / "src" / "main.rs").write_text(code)
    (tmp_path / "Cargo.toml").write_text(
        '[package]\nname = "example"\nversion = "0.0.0"\nedition = "2021"\n\n'
        f"[dependencies]\nquatspec = {{ path = {json.dumps(str(CRATE))} }}\n"
    )
    res = _cargo(["run", "--release", "--quiet"], runner.parent.parent, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    assert res.stdout == printed


def test_program_loader_says_what_to_do_when_not_built(tmp_path):
    with pytest.raises(adapters.ConformanceError, match="make build"):
        adapters.Program(tmp_path / "missing")
