"""Build: what a user pays before the first call, each figure from this one run (the
weight goals: sizes and times a user waits for, each against a limit below).

* the generated C files' sizes (generated/c/quatspec.c, generated/c_float/quatspecf.c);
* the conformance vectors as git holds them (the committed files under conformance/vectors,
  at HEAD: the text mirrors made from them at build time are not among them);
* ``import quatspec`` against ``import numpy``: fresh interpreters, bytecode cached, the
  best of several runs of each, interleaved so that load on the machine hits both alike;
* ``pip wheel .`` of a clean checkout (a ``git clone`` of HEAD into a temporary
  directory, no build isolation, no dependencies): the C compile it is made of;
* ``make`` in a fresh clone of HEAD, as a new contributor's first one: the set-up of its
  .venv (pip's cache warm, as on any machine that has installed the tools once), the
  generation (reused where generated/inputs.sha256 records the sources as they are), the
  build and the conformance check of every target.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
C_FILES = ("generated/c/quatspec.c", "generated/c_float/quatspecf.c")
IMPORT_RUNS = 9


def git_bytes(under: str, root: Path = ROOT) -> int:
    """The bytes git holds under ``under`` at HEAD: its committed blobs (``git ls-tree -l``),
    so neither a file made at build time beside them (untracked, ignored) nor an edit not
    yet committed counts."""
    out = subprocess.run(
        ["git", "ls-tree", "-r", "-l", "-z", "HEAD", "--", under], cwd=root, capture_output=True, check=True
    ).stdout
    # each entry: "<mode> blob <object> <size>\t<path>"
    return sum(int(e.split("\t", 1)[0].split()[3]) for e in out.decode().split("\0") if e)


def _import_seconds(code: str) -> float:
    """Wall time of a fresh interpreter running ``code`` (its start-up included)."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT / "generated" / "python"), str(ROOT)]))
    env.pop("PYTHONDONTWRITEBYTECODE", None)  # bytecode cached, as a user's installed package has it
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], env=env, check=True)
    return time.perf_counter() - t0


def import_times(runs: int = IMPORT_RUNS) -> dict:
    _import_seconds("import numpy, quatspec")  # write the bytecode once
    numpy_s, both_s = [], []
    for _ in range(runs):
        numpy_s.append(_import_seconds("import numpy"))
        both_s.append(_import_seconds("import numpy, quatspec"))
    return {"numpy_s": min(numpy_s), "numpy_quatspec_s": min(both_s), "runs": runs}


def wheel_seconds() -> float | None:
    """``pip wheel .`` of a clean checkout of HEAD, or None where it cannot be built here."""
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "src"
        subprocess.run(["git", "clone", "--quiet", "--no-hardlinks", str(ROOT), str(src)], check=True)
        t0 = time.perf_counter()
        p = subprocess.run(
            [sys.executable, "-m", "pip", "wheel", ".", "--no-deps", "--no-build-isolation", "-q", "-w", tmp],
            cwd=src,
            capture_output=True,
            text=True,
        )
        return time.perf_counter() - t0 if p.returncode == 0 else None


def cold_make_seconds() -> float | None:
    """``make`` in a fresh clone of HEAD, or None where it fails here."""
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "src"
        subprocess.run(["git", "clone", "--quiet", "--no-hardlinks", str(ROOT), str(src)], check=True)
        env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH", "MAKEFLAGS", "MAKELEVEL")}
        t0 = time.perf_counter()
        p = subprocess.run(["make"], cwd=src, env=env, capture_output=True, text=True)
        return time.perf_counter() - t0 if p.returncode == 0 else None


def run(log=print) -> dict:
    log("  build: generated C sizes, vectors in git, import quatspec vs numpy, pip wheel, cold make of a fresh clone")
    sizes = {f: (ROOT / f).stat().st_size for f in C_FILES}
    return {
        "c_bytes": sizes,
        "vectors_git_bytes": git_bytes("conformance/vectors"),
        "import": import_times(),
        "wheel_s": wheel_seconds(),
        "cold_make_s": cold_make_seconds(),
    }
