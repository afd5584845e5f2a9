"""The generated Python as `ruff format` writes it: one pass over every .py/.pyi a run
writes (quatspec's own generated/ and a standalone package alike)."""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path


def formatted(files: dict) -> dict:
    """The generated Python as `ruff format` writes it (line length 120, as the project's own
    code): readable, and as deterministic as the text it is given."""
    py = {rel: text for rel, text in files.items() if rel.endswith((".py", ".pyi"))}
    if not py:
        return files
    with tempfile.TemporaryDirectory() as tmp:
        for rel, text in py.items():
            path = Path(tmp) / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
        subprocess.run(
            [
                sys.executable,
                "-m",
                "ruff",
                "format",
                "--quiet",
                "--no-cache",
                "--isolated",
                "--line-length",
                "120",
                tmp,
            ],
            check=True,
        )
        return {**files, **{rel: (Path(tmp) / rel).read_text() for rel in py}}
