"""generated/inputs.sha256: the digest of what generated/ is made from, so that `make` on
a fresh clone reuses the checked-in output instead of regenerating it (minutes).  It is
current for the working tree, and any change to spec/, generator/ or the version makes it
stale; the file itself is generator output (tests/test_generated_current.py regenerates it
cold along with the rest)."""

import shutil
import subprocess
import sys
from pathlib import Path

from generator import inputs

ROOT = Path(__file__).resolve().parent.parent


def test_the_recorded_digest_is_the_working_trees():
    assert inputs.current(ROOT / "generated")
    p = subprocess.run([sys.executable, "-m", "generator", "--current"], cwd=ROOT)
    assert p.returncode == 0


def test_every_input_counts(tmp_path, monkeypatch):
    for top in ("spec", "generator"):
        shutil.copytree(ROOT / top, tmp_path / top, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path)
    (tmp_path / "generated").mkdir()
    monkeypatch.setattr(inputs, "ROOT", tmp_path)
    (tmp_path / "generated" / inputs.RECORD).write_text(inputs.record())
    assert inputs.current(tmp_path / "generated")
    for edited in ("spec/algebra.py", "generator/targets/c/printer.py", "pyproject.toml"):
        path = tmp_path / edited
        if not path.exists():
            path = next((tmp_path / edited.split("/")[0]).rglob("*.py"))
        old = path.read_text()
        path.write_text(old + "\n# an edit\n")
        assert not inputs.current(tmp_path / "generated"), edited
        path.write_text(old)
        assert inputs.current(tmp_path / "generated")
    readme = tmp_path / "generator" / "targets" / "README.md"
    if readme.exists():  # prose: not an input
        readme.write_text(readme.read_text() + "\nmore prose\n")
        assert inputs.current(tmp_path / "generated")
