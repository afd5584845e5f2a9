"""generated/ is exactly what the generator makes from spec/, and the generator is
deterministic (no dependence on Python's hash seed).  The check uses the generator's cache
(build/cache/generator, cheap when nothing changed); the determinism test derives every
entry afresh (--no-cache) and compares with the checked-in files too, so a cached run that
differed from a cold one could not pass both."""

import json
import os
import subprocess
import sys
from pathlib import Path

import _cbuild

ROOT = Path(__file__).resolve().parent.parent


def _generate(out, seed):
    """Everything the generator writes (code and reference pages) into ``out``, from
    scratch (no cache), at hash seed ``seed``; returns ``out``."""
    env = dict(os.environ, PYTHONHASHSEED=str(seed))
    args = ["--quiet", "--no-cache", "--out", str(out / "generated"), "--docs", str(out / "docs")]
    res = _cbuild.run([sys.executable, "-m", "generator", *args], cwd=ROOT, env=env, capture_output=True, text=True)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    return out


def test_generated_code_is_current(request):
    args = [sys.executable, "-m", "generator", "--quiet"]
    if request.config.getoption("--update"):
        subprocess.run(args, cwd=ROOT, check=True)
    res = subprocess.run(args + ["--check"], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0, (
        "generated/ or docs/reference/ is stale (run `make generate` or `pytest --update`):\n"
        + res.stdout[-4000:]
        + res.stderr
    )


# The cold run is a minute of SymPy on one core: it starts in the background when this
# module is collected (tests/_cbuild.py, conftest.py) and the test below waits for it (and
# reads what it wrote: the background allocates little, tests/test_native_path.py measures
# this process's peak memory).
COLD = _cbuild.job("cold generation", lambda: _generate(_cbuild.directory() / "cold-generation", 2024))
PREFETCH = [COLD]


def test_generation_is_deterministic_and_a_cold_run_writes_the_checked_in_files():
    # one cold run at a fixed hash seed against the checked-in files, which another process
    # wrote (at its own random seed, through the cache): two processes, two seeds, no cache
    # on one side, so neither the seed nor the cache can change a byte unnoticed
    out = COLD.get()
    a = {p.relative_to(out): p.read_bytes() for p in sorted(out.rglob("*")) if p.is_file()}
    checked_in = {Path("generated") / k: (ROOT / "generated" / k).read_bytes() for k in _relative(a, "generated")}
    checked_in.update({Path("docs") / k: (ROOT / "docs" / "reference" / k).read_bytes() for k in _relative(a, "docs")})
    assert [k for k in a if a[k] != checked_in[k]] == [], "a cold run differs from generated/ (run `make generate`)"


def _relative(files, top):
    return [k.relative_to(top) for k in files if k.parts[0] == top]


def test_every_generated_file_says_it_is_generated():
    """Each target's files (the suffixes its description names) and the target list itself."""
    described = json.loads((ROOT / "generated" / "targets.json").read_text())
    assert "GENERATED" in described["about"] and "DO NOT EDIT" in described["about"]
    checked = [ROOT / "generated" / "targets.mk", ROOT / "generated" / "install.mk"]
    checked += sorted((ROOT / "generated" / "install").iterdir()) + sorted((ROOT / "docs" / "reference").glob("*.md"))
    for t in described["targets"]:
        checked += [p for p in (ROOT / "generated" / t["out_dir"]).rglob("*") if p.suffix in t["header_suffixes"]]
    assert len(checked) > 10
    for path in checked:
        head = path.read_text().splitlines()[:4]  # the SPDX line, then the header within 3 lines
        assert any("GENERATED" in line and "DO NOT EDIT" in line for line in head), path
        assert "SPDX-License-Identifier: MIT" in head[0], path


def test_license_is_stated_once_and_everywhere():
    """MIT in LICENSE, in the package metadata, and in targets.json (the rest: the test above)."""
    import tomllib

    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert meta["license"] == "MIT" and "LICENSE" in meta["license-files"]
    described = json.loads((ROOT / "generated" / "targets.json").read_text())
    assert described["license"] == "SPDX-License-Identifier: MIT"


def test_readme_tables_are_current():
    res = subprocess.run([sys.executable, "-m", "tools.readme", "--check"], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
