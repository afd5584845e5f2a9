"""Every generated target against the vector set, as generated/targets.json describes them:
each check of each target (c-abi, python-numpy, python-casadi, c-runner) through its one
generic loader in conformance/, values and Jacobians of every operation on every case
within the operation's tolerance (conformance/judge.py), at the target's own precision
and declared range.  A new target needs no edit here."""

import json

import _cbuild
import pytest
from conftest import ROOT

from conformance import adapters, judge, targets
from conformance.implementation import Answer
from conformance.runner import check_op
from conformance.vector_io import op_names
from generator.target import CHECK_KINDS

CHECKS = targets.checks()
OPS = op_names()
DESCRIPTIONS = {t["name"]: t for t in json.loads(targets.TARGETS_JSON.read_text())["targets"]}


def _flags(target):
    return _cbuild.library_flags("-O2", ROOT / "generated" / DESCRIPTIONS[target]["out_dir"])


def _compile(target, extra_sources=(), shared=True):
    """The target's library (or, not shared, an executable with ``extra_sources``) from its
    c_build sources at -O2, each compiled once per session (tests/_cbuild.py: the C
    target's objects are the ones tests/test_c_build.py checks)."""
    b = DESCRIPTIONS[target]["c_build"]
    srcs = [ROOT / s for s in [*extra_sources, *b["sources"]]]
    return (_cbuild.shared if shared else _cbuild.executable)("cc", _flags(target), srcs)


C_TARGETS = [name for name, t in DESCRIPTIONS.items() if t["c_build"]]
PREFETCH = [
    ("cc", tuple(_flags(name)), ROOT / s)
    for name in C_TARGETS
    for s in [*DESCRIPTIONS[name]["c_build"]["sources"], *DESCRIPTIONS[name]["c_build"]["runner_sources"]]
]
PREFETCH += [("cc", tuple(_flags(name)), ROOT / "conformance/c_runner/runner.c") for name in C_TARGETS]


@pytest.fixture(scope="session")
def built():
    """Every target with a C build, compiled fresh from the checked-in sources: {target: library}."""
    return {name: _compile(name) for name in C_TARGETS}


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
    # (a relabeling's vectors keep its own singular points and 24 other cases: the base has the rest)
    assert result.total >= 24, f"{result.op}: only {result.total} cases"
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
def test_c_runner_conforms(check):
    """The target's standalone C runner, built fresh (runner.c, the target's dispatch table
    and library sources), judges every op itself and passes it."""
    b = DESCRIPTIONS[check.target]["c_build"]
    exe = _compile(check.target, ["conformance/c_runner/runner.c", *b["runner_sources"]], False)
    results = targets.run(check, OPS, exe=exe)
    for r in results:
        assert r.total > 50 and r.ok and r.passed > 0.5 * r.total, (r.op, r.passed, r.total, r.failures[:1])


def test_every_check_kind_has_a_loader():
    assert {c.kind for c in CHECKS} <= set(adapters.LOADERS) | {"c-runner"}
    assert set(CHECK_KINDS) == set(adapters.LOADERS) | {"c-runner"}  # the generator's list, the same kinds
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
