"""The hex-float text mirrors of the vectors are made at build time from the checked-in
JSON (conformance.mirror.write_mirrors, into build/vectors-text/): each is mirror_text of
its JSON, byte for byte, for every document of both precisions; a missing or stale one is
remade and a current one left alone; and git holds the JSON alone."""

import json
import os
import subprocess
import time
from pathlib import Path

import pytest

from conformance import judge, mirror, vectors
from conformance.catalog import documents
from conformance.errors import VectorFileError
from conformance.mirror import TEXT_DIR, mirror_text, text_dir, write_mirrors
from conformance.vector_io import VECTOR_DIR, vector_dir

ROOT = Path(__file__).resolve().parent.parent
DOCUMENTS = list(documents())
PRECISIONS = list(judge.PRECISIONS)


def test_quatspecs_mirrors_go_under_build_any_other_beside_its_json(tmp_path):
    assert TEXT_DIR == ROOT / "build" / "vectors-text"
    assert text_dir(VECTOR_DIR) == TEXT_DIR
    assert text_dir(vector_dir(VECTOR_DIR, "float32")) == TEXT_DIR / "float32"
    assert text_dir(tmp_path) == tmp_path.resolve()


@pytest.mark.parametrize("precision", PRECISIONS)
def test_every_build_time_mirror_is_mirror_text_of_its_json(precision):
    directory = vector_dir(VECTOR_DIR, precision)
    out = write_mirrors(directory)
    assert out == text_dir(directory)
    for name in DOCUMENTS:
        expected = mirror_text(json.loads((directory / f"{name}.json").read_text()))
        assert (out / f"{name}.txt").read_text() == expected, name
        assert expected.splitlines()[1:3] == [f"op {name}", f"precision {precision}"]


def test_git_holds_the_json_and_not_the_mirrors():
    tracked = subprocess.run(
        ["git", "ls-files", "conformance/vectors"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    assert not [f for f in tracked if f.endswith(".txt")]
    for precision in PRECISIONS:
        rel = vector_dir(Path("conformance/vectors"), precision)
        assert {f"{rel / n}.json" for n in DOCUMENTS} | {f"{rel}/index.json"} <= set(tracked)
    ignored = subprocess.run(["git", "check-ignore", "-q", "build/vectors-text/log.txt"], cwd=ROOT)
    assert ignored.returncode == 0, "the build-time mirrors must be ignored by git"


def _set(tmp_path, names=("log", "slerp")):
    """A vector set of ``names`` in ``tmp_path``, its JSON made a minute ago."""
    t = time.time() - 60
    for n in names:
        (tmp_path / f"{n}.json").write_text((VECTOR_DIR / f"{n}.json").read_text())
        os.utime(tmp_path / f"{n}.json", (t, t))
    return list(names)


def _touch(path, t):
    os.utime(path, (t, t))
    return path.stat().st_mtime_ns


def test_a_missing_or_stale_mirror_is_remade_and_a_current_one_kept(tmp_path):
    names = _set(tmp_path)
    assert write_mirrors(tmp_path, names) == tmp_path.resolve()
    log, slerp = tmp_path / "log.txt", tmp_path / "slerp.txt"
    for n in names:
        assert (tmp_path / f"{n}.txt").read_text() == mirror_text(json.loads((tmp_path / f"{n}.json").read_text()))
    # the mirrors newer than their JSON and than the code that writes them: current, kept
    made = max(time.time(), *(p.stat().st_mtime + 1 for p in mirror.MIRROR_SOURCES))
    kept = {p: _touch(p, made) for p in (log, slerp)}
    write_mirrors(tmp_path, names)
    assert {p: p.stat().st_mtime_ns for p in (log, slerp)} == kept, "current mirrors rewritten"

    # the JSON changes after its mirror was made: that mirror alone is remade, to the new text
    doc = json.loads((tmp_path / "log.json").read_text())
    doc["cases"] = doc["cases"][:3]
    (tmp_path / "log.json").write_text(json.dumps(doc))
    _touch(tmp_path / "log.json", made + 10)
    write_mirrors(tmp_path, names)
    assert log.read_text() == mirror_text(doc) and log.read_text().count("\nend") == 3
    assert slerp.stat().st_mtime_ns == kept[slerp]

    # older than the code that writes it (the format may have changed): remade
    slerp.write_text("stale")
    _touch(slerp, min(p.stat().st_mtime for p in mirror.MIRROR_SOURCES) - 1)
    _touch(tmp_path / "slerp.json", min(p.stat().st_mtime for p in mirror.MIRROR_SOURCES) - 2)
    write_mirrors(tmp_path, names)
    assert slerp.read_text() == mirror_text(json.loads((tmp_path / "slerp.json").read_text()))

    # missing: made; and with force every one is written again, whatever its age
    log.unlink()
    write_mirrors(tmp_path, names)
    assert log.read_text() == mirror_text(doc)
    before = _touch(slerp, made + 20)
    write_mirrors(tmp_path, names, force=True)
    assert slerp.stat().st_mtime_ns != before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["log.json", "log.txt", "slerp.json", "slerp.txt"]


def test_a_missing_json_is_a_one_line_error(tmp_path):
    with pytest.raises(VectorFileError, match=r"log\.json: no text mirror made"):
        write_mirrors(tmp_path, ["log"])


def test_the_vectors_cli_writes_the_mirrors_into_build(capsys):
    assert vectors.main(["--mirror", "--op", "log"]) == 0
    assert str(TEXT_DIR) in capsys.readouterr().out
    for precision in PRECISIONS:
        directory = vector_dir(VECTOR_DIR, precision)
        text = (text_dir(directory) / "log.txt").read_text()
        assert text == mirror_text(json.loads((directory / "log.json").read_text()))
    assert vectors.main(["--mirror", "--check"]) == 2  # nothing to check: the JSON is the one source
