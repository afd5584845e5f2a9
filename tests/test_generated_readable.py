"""The generated code reads like the spec: what it prints is what the program computes.

Each test reads the checked-in output of every target (tests/test_generated_current.py
proves it is what the generator writes) for one idiom that the printers and the lowering
no longer emit."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
C_FILES = [ROOT / "generated/c/quatspec.c", ROOT / "generated/c_float/quatspecf.c"]
NUMPY_FILES = sorted((ROOT / "generated/python/quatspec").glob("*.py"))
CASADI_FILES = sorted((ROOT / "generated/python/quatspec/casadi").glob("*.py"))
PY_FILES = NUMPY_FILES + CASADI_FILES


def _offending(files, pattern, limit=5) -> list:
    """The first ``limit`` lines of ``files`` matching ``pattern``, as "file:line: text"."""
    rx = re.compile(pattern)
    out = []
    for path in files:
        for n, line in enumerate(path.read_text().splitlines(), 1):
            if rx.search(line):
                out.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
                if len(out) == limit:
                    return out
    return out


@pytest.mark.parametrize(
    "files, pattern",
    [
        # C: a temporary declared as another name (the input unpacks q_0 = q[0] are no copy)
        (C_FILES, r"^\s*const (double|float|int) t\d+ = [A-Za-z_]\w*;$"),
        # NumPy and CasADi: a temporary bound to another name
        (PY_FILES, r"^\s+t\d+ = [A-Za-z_]\w*$"),
    ],
    ids=["c", "python"],
)
def test_no_statement_is_a_bare_copy(files, pattern):
    assert _offending(files, pattern) == []
