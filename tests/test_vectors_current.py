"""The checked-in conformance vectors are what the spec gives at 60 digits today.

Computing all 22,000 cases again takes two minutes on two cores, so the suite asks the
cheaper question of ``python -m conformance.vectors --check --sample`` (its docstring): the
digests index.json records (of the sources the vectors are computed from, and of every
vector file) must match, and a sample of every op's cases (the first of every kind and every
16th) is computed again and compared byte for byte.  A vector left stale by a change of the
spec or of conformance/ fails on the first digest, a file changed by other means on the
second, and a change of the environment (mpmath, SymPy) that moves a value shows in the
sample.  ``pytest --full-vectors`` (or ``make vectors-check``) computes every case.  The
tests after the first show, on scratch copies, that each of these checks fails."""

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import _cbuild
import pytest

ROOT = Path(__file__).resolve().parent.parent
VECTORS = ROOT / "conformance" / "vectors"


def _check(*args):
    cmd = [sys.executable, "-m", "conformance.vectors", "--check", *args]
    return _cbuild.run(cmd, cwd=ROOT, capture_output=True, text=True)


# the sampled check (a minute on one core) starts in the background when this module is
# collected (tests/_cbuild.py), unless the whole set is to be checked or rewritten
SAMPLED = _cbuild.job("the sampled vector check", lambda: _check("--sample", "--jobs", "1"))


def PREFETCH(config):
    return [] if config.getoption("--update") or config.getoption("--full-vectors") else [SAMPLED]


def test_vectors_are_current(request):
    if request.config.getoption("--update"):
        subprocess.run([sys.executable, "-m", "conformance.vectors"], cwd=ROOT, check=True, capture_output=True)
    if request.config.getoption("--update") or request.config.getoption("--full-vectors"):
        res = _check() if request.config.getoption("--full-vectors") else _check("--sample")
    else:
        res = SAMPLED.get()
    assert res.returncode == 0, res.stderr + res.stdout[-2000:]


@pytest.fixture
def scratch(tmp_path):
    """A copy of the vector set to corrupt."""
    return Path(shutil.copytree(VECTORS, tmp_path / "vectors"))


def _rewrite_digest(directory, **changes):
    """index.json with the digests as the writer would record them for ``directory``'s files
    now (or as given), so that only the sample can tell what was changed."""
    from conformance import catalog, vectors

    names = list(catalog.entries())
    files = {n: (directory / n).read_text() for n in vectors._set_names(names)}
    built = {"sources": vectors.sources_digest(), "vectors": vectors.files_digest(files), **changes}
    (directory / "index.json").write_text(vectors.index_text(names, built))


def _corrupt_a_sampled_case(directory, op="multiply"):
    """One expected value of a case the sample computes (the first), one ulp off."""
    path = directory / f"{op}.json"
    lines = path.read_text().split("\n")
    case = json.loads(lines[1].rstrip(","))
    values = next(iter(case["expected"].values()))
    i = next(k for k, x in enumerate(values) if isinstance(x, float) and math.isfinite(x))
    values[i] = math.nextafter(values[i], math.inf)
    lines[1] = json.dumps(case, separators=(",", ":")) + ","
    path.write_text("\n".join(lines))
    return case["id"]


def test_the_sampled_check_passes_on_a_faithful_copy(scratch):
    res = _check("--sample", "--out", scratch, "--op", "multiply")
    assert res.returncode == 0, res.stderr


def test_a_changed_vector_file_fails_the_files_digest(scratch):
    _corrupt_a_sampled_case(scratch)
    res = _check("--sample", "--out", scratch, "--op", "multiply")
    assert res.returncode == 1 and "the vector files are not those written with it" in res.stderr, res.stderr


def test_a_stale_vector_with_a_forged_digest_fails_the_sample(scratch):
    cid = _corrupt_a_sampled_case(scratch)
    _rewrite_digest(scratch)
    res = _check("--sample", "--out", scratch, "--op", "multiply")
    assert res.returncode == 1 and f"multiply.json: case {cid}" in res.stderr, res.stderr
    assert "not those written" not in res.stderr and "other sources" not in res.stderr, res.stderr


def test_vectors_built_from_other_sources_fail_the_sources_digest(scratch):
    """As after an edit of spec/ or conformance/ without `make vectors`."""
    _rewrite_digest(scratch, sources="0" * 64)
    res = _check("--sample", "--out", scratch, "--op", "multiply")
    assert res.returncode == 1 and "built from other sources" in res.stderr, res.stderr


def test_the_sources_are_the_spec_and_the_vector_builder():
    import spec
    from conformance import vectors

    names = {p.relative_to(ROOT).as_posix() for p in vectors.sources()}
    parts = ("vocabulary", "derivation", "registry", "errors", "functions", "tangent_program", "relabeling")
    entry_modules = {f"spec/{m}.py" for m in parts + tuple(spec.GROUPS)}
    builders = {f"conformance/{m}.py" for m in ("vectors", "cases", "inputs", "bad_input_cases", "reference", "ieee")}
    assert entry_modules | builders <= names
    assert not [n for n in names if n.startswith(("generator/", "tests/", "conformance/verify/"))]
