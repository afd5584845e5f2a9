"""What the generation of generated/ and docs/reference/ reads, as one digest.

generated/ is checked in, so a fresh clone need not spend minutes regenerating it: the
generator records the digest of everything it reads (spec/, generator/ with its templates
and runtime modules, the version in pyproject.toml) in generated/inputs.sha256, and
``python -m generator --current`` compares it with the working tree in well under a
second.  `make` regenerates only when they differ; the test suite still proves, cold and
from scratch, that generation writes exactly the checked-in files
(tests/test_generated_current.py), and so the recorded digest too.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RECORD = "inputs.sha256"  # under generated/
SUFFIXES = (".py", ".j2")  # the sources and templates; generator/targets/README.md is prose


def files() -> list[Path]:
    """Every file the generation may read: spec/ and generator/ (sources, templates,
    runtime modules, target descriptions), and pyproject.toml (the version)."""
    out = [ROOT / "pyproject.toml"]
    for top in ("spec", "generator"):
        out += [
            p for p in (ROOT / top).rglob("*") if p.is_file() and p.suffix in SUFFIXES and "__pycache__" not in p.parts
        ]
    return sorted(out)


def digest() -> str:
    h = hashlib.sha256()
    for p in files():
        data = p.read_bytes()
        h.update(f"{p.relative_to(ROOT).as_posix()}\n{len(data)}\n".encode())
        h.update(data)
    return h.hexdigest()


def record() -> str:
    """The text of generated/inputs.sha256."""
    return (
        "# what generated/ and docs/reference/ were generated from (generator/inputs.py): the digest\n"
        "# of spec/, generator/ and pyproject.toml; `make` regenerates only when it differs\n"
        f"{digest()}\n"
    )


def current(generated: Path) -> bool:
    """Whether generated/'s recorded digest is the working tree's."""
    path = generated / RECORD
    return path.exists() and path.read_text() == record()
