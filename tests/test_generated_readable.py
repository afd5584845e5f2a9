"""The generated code reads like the spec: what it prints is what the program computes.

Each test reads the checked-in output of every target (tests/test_generated_current.py
proves it is what the generator writes) for one idiom that the printers and the lowering
no longer emit."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
C_FILES = [ROOT / "generated/c/quatspec.c", ROOT / "generated/c_float/quatspecf.c"]
NUMPY_FILES = sorted((ROOT / "generated/python/quatspec").glob("*.py"))
# (not _support.py, the hand-written runtime, whose not_nan is the spec's test itself)
CASADI_FILES = sorted(p for p in (ROOT / "generated/python/quatspec/casadi").glob("*.py") if p.name != "_support.py")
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


def _powers_of_two_in_exponent_form(path) -> list:
    """The decimal literals of a C file in exponent form that are powers of two (exactly,
    in the file's scalar type)."""
    import numpy as np

    single = path.name.endswith("f.c")
    out = []
    for text in re.findall(r"(?<![\w.])\d+(?:\.\d*)?e[+-]?\d+f?", path.read_text()):
        with np.errstate(over="ignore"):
            value = float(np.float32(text.rstrip("f"))) if single else float(text)
        if math.frexp(value)[0] == 0.5:
            out.append(text)
    return sorted(set(out))


@pytest.mark.parametrize("path", C_FILES, ids=lambda p: p.name)
def test_c_powers_of_two_are_hex_floats(path):
    assert _powers_of_two_in_exponent_form(path) == []
    assert re.search(r"0x1p[+-]\d+f?\b", path.read_text())


def test_python_powers_of_two_say_so():
    # 2^256 and 2^-256, the double's ordinary range: 2.0**256, not 1.157920892373162e+77
    assert _offending(PY_FILES, r"1\.157920892373162e\+?77|8\.636168555094445e-78") == []
    assert _offending(NUMPY_FILES, r"2\.0\*\*256") != []


@pytest.mark.parametrize(
    "files, pattern",
    [
        (C_FILES, r"1\.7976931348623157e\+308|3\.4028235e\+38f"),  # DBL_MAX, FLT_MAX
        (PY_FILES, r"1\.7976931348623157e\+?308"),  # np.finfo(np.float64).max, _s.DBL_MAX
    ],
    ids=["c", "python"],
)
def test_the_largest_number_is_named(files, pattern):
    assert _offending(files, pattern) == []


@pytest.mark.parametrize(
    "files, pattern",
    [
        (C_FILES, r">= -(DBL|FLT)_MAX\)|<= (DBL|FLT)_MAX\) \|\|"),
        (NUMPY_FILES, r">= -np\.finfo|<= np\.finfo\(np\.float64\)\.max\) \|"),
        (CASADI_FILES, r"ca\.ge\([^()]*, -"),
    ],
    ids=["c", "numpy", "casadi"],
)
def test_nan_tests_read_as_such(files, pattern):
    # spec.core.not_nan's x <= max or x >= -max is printed isnan (C, NumPy), _s.not_nan (CasADi)
    assert _offending(files, pattern) == []
    test = {"c": "isnan(", "numpy": "np.isnan(", "casadi": "_s.not_nan("}
    assert any(t in p.read_text() for p in files for t in test.values())
