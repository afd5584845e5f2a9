"""Every generated target against the vector set, as generated/targets.json describes them:
each check of each target (c-abi, python-numpy, python-casadi, c-runner) through its one
generic loader in conformance/, values and Jacobians of every operation on every case
within the operation's tolerance (conformance/judge.py), at the target's own precision
and declared range.  A new target needs no edit here."""

import json
import subprocess

import pytest
from conftest import ROOT, STRICT

from conformance import adapters, judge, targets
from conformance.implementation import Answer
from conformance.runner import check_op
from conformance.vector_io import op_names

CHECKS = targets.checks()
OPS = op_names()
DESCRIPTIONS = {t["name"]: t for t in json.loads(targets.TARGETS_JSON.read_text())["targets"]}


def _compile(target, out, extra_sources=(), shared=True):
    b = DESCRIPTIONS[target]["c_build"]
    srcs = [*extra_sources, *b["sources"]]
    flags = ["-O2", "-fPIC", "-shared"] if shared else ["-O2", f"-Igenerated/{DESCRIPTIONS[target]['out_dir']}"]
    cmd = ["cc", *STRICT, *flags, *srcs, "-o", str(out), "-lm"]
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return out


@pytest.fixture(scope="session")
def built(tmp_path_factory):
    """Every target with a C build, compiled fresh from the checked-in sources: {target: library}."""
    d = tmp_path_factory.mktemp("targets")
    return {name: _compile(name, d / f"lib{name}.so") for name, t in DESCRIPTIONS.items() if t["c_build"]}


def _overrides(check, built):
    """Load the fresh builds instead of build/: a c-abi check its target's library, the
    compiled NumPy path the first fresh library the package accepts (its fingerprint)."""
    if check.kind == "c-abi":
        return {"library": built[check.target]}
    if check.kind == "python-numpy" and check.params.get("path") == "native":
        import importlib

        native = importlib.import_module(check.params["module"] + "._native")
        fits = [lib for lib in built.values() if native.load(lib) is not None]
        assert fits, f"{check.id}: no fresh library holds this package's batch kernels"
        return {"library": fits[0]}
    return {}


IMPLEMENTED = [c for c in CHECKS if c.kind != "c-runner"]


@pytest.fixture(scope="module", params=IMPLEMENTED, ids=[c.id for c in IMPLEMENTED])
def checked(request, built):
    check = request.param
    impl = targets.implementation(check, **_overrides(check, built))
    yield check, impl
    impl.close()


def _assert_conforms(result):
    assert result.provided, f"{result.op}: not provided"
    assert result.total > 50, f"{result.op}: only {result.total} cases"
    msgs = [
        f"{f.case} {f.what}: {f.error:.3g} eps\n  expected {f.expected}\n  got      {f.got}"
        for f in result.failures[:5]
    ]
    assert result.ok, f"{result.op}: {len(result.failures)} cases fail\n" + "\n".join(msgs)
    assert result.passed > 0.5 * result.total, f"{result.op}: most cases out of range"
    assert result.worst_jacobian is not None, f"{result.op}: no Jacobian was compared"


@pytest.mark.parametrize("name", OPS)
def test_target_conforms(checked, name):
    check, impl = checked
    _assert_conforms(check_op(impl, name, precision=check.precision, covers=check.covers))


RUNNERS = [c for c in CHECKS if c.kind == "c-runner"]


@pytest.mark.parametrize("check", RUNNERS, ids=[c.id for c in RUNNERS])
def test_c_runner_conforms(check, tmp_path):
    """The target's standalone C runner, built fresh (runner.c, the target's dispatch table
    and library sources), judges every op itself and passes it."""
    b = DESCRIPTIONS[check.target]["c_build"]
    exe = _compile(
        check.target, tmp_path / "qs_conformance", ["conformance/c_runner/runner.c", *b["runner_sources"]], False
    )
    results = targets.run(check, OPS, exe=exe)
    for r in results:
        assert r.total > 50 and r.ok and r.passed > 0.5 * r.total, (r.op, r.passed, r.total, r.failures[:1])


def test_every_check_kind_has_a_loader():
    assert {c.kind for c in CHECKS} <= set(adapters.LOADERS) | {"c-runner"}
    assert {c.target for c in CHECKS} == set(DESCRIPTIONS)


def test_comparison_can_fail(checked):
    """The check is not vacuous: a result one part in 10^13 off fails it."""
    check, impl = checked

    class Perturbed:
        name, conventions, notes = "perturbed", {}, {}

        def run(self, doc, inputs, jacobians):
            res = impl.run(doc, inputs, jacobians)
            return [Answer({k: [x * (1 + 1e-13) + 1e-300 for x in v] for k, v in a.outputs.items()}) for a in res]

        def close(self):
            pass

    r = check_op(Perturbed(), "multiply", precision=judge.FLOAT64, with_jacobians=False)
    assert r.provided and r.passed < r.total
