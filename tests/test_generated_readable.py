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
        # C: a temporary declared as another name or an input element (the input unpacks
        # q_0 = q[0] name the inputs, no temporary)
        (C_FILES, r"^\s*const (double|float|int) t\d+ = [A-Za-z_]\w*(\[\d+\])?;$"),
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
    # spec.vocabulary.not_nan's x <= max or x >= -max is printed isnan (C, NumPy), _s.not_nan (CasADi)
    assert _offending(files, pattern) == []
    test = {"c": "isnan(", "numpy": "np.isnan(", "casadi": "_s.not_nan("}
    assert any(t in p.read_text() for p in files for t in test.values())


def _function(path, name) -> str:
    """The text of C function ``name`` in ``path`` (from its signature to its closing brace)."""
    text = path.read_text()
    found = re.search(rf"^(static )?void {name}\(", text, re.M)
    assert found, name
    start = found.start()
    return text[start : text.index("\n}\n", start)]


def test_a_check_an_earlier_one_covers_is_not_printed():
    # log: |q|^2 <= 2^256 (the norm's assumption), then 2^-256 <= |q|^2 <= 2^256 (log's own)
    body = _function(C_FILES[0], "qs_log")
    assert body.count("t1 <= 0x1p+256") == 1
    assert body.count("t1 >= 0x1p-256") == 1


def test_tidy_drops_what_an_earlier_check_on_the_path_tested():
    import sympy as sp

    from generator.schedule import Branch, RangeCheck, Stmt, tidy

    a, b, c, x = sp.symbols("a b c x", real=True)
    hi, lo = a <= 2**256, a >= sp.Rational(1, 2**256)
    items = [
        Stmt(a, x * x),
        RangeCheck(sp.Symbol("ok0"), hi),
        Stmt(b, x * x),  # a repeat of a: tidy makes it a copy of a
        RangeCheck(sp.Symbol("ok1"), sp.And(b <= 2**256, b >= sp.Rational(1, 2**256))),
        Branch(c > 0, [], then=[RangeCheck(sp.Symbol("ok2"), lo), RangeCheck(sp.Symbol("ok3"), x > 1)]),
        RangeCheck(sp.Symbol("ok4"), x > 1),  # tested in one arm only: still tested here
    ]
    out = tidy(items, [a])
    checks = [it.cond for it in out if isinstance(it, RangeCheck)]
    assert checks == [hi, b >= sp.Rational(1, 2**256), x > 1]
    (branch,) = [it for it in out if isinstance(it, Branch)]
    assert [it.cond for it in branch.then] == [x > 1]


def test_no_double_negation():
    # CasADi selects on a condition named as a negation as it is, without <name>_not
    found: list = []
    for path in CASADI_FILES:
        negations: set = set()  # the names defined as a negation, in this function
        for n, line in enumerate(path.read_text().splitlines(), 1):
            if line.startswith("def "):
                negations = set()
            m = re.match(r"\s+t\d+(_not)? = ca\.logic_not\((t\d+)\)$", line)
            if m and m.group(2) in negations:
                found.append(f"{path.name}:{n}: {line.strip()}")
            m = re.match(r"\s+(t\d+) = ca\.logic_not\(", line)
            if m:
                negations.add(m.group(1))
    assert found == []
    assert _offending(CASADI_FILES, r"logic_not\(ca\.logic_not\(") == []
    assert _offending(C_FILES, r"\(!\(!|!\(\(!") == []
    assert _offending(NUMPY_FILES, r"~\(~|~\(\(~") == []


def test_not_of_a_negated_name_prints_the_name():
    import sympy as sp

    from generator.printing import negations
    from generator.schedule import Stmt
    from generator.targets.c import DOUBLE, printer_for

    a, b, x = sp.symbols("a b x", real=True)
    p = printer_for(DOUBLE)
    p.table = {a: "a", b: "b", x: "x"}
    p.defs = negations([Stmt(b, x > 0), Stmt(a, sp.Not(b))])
    assert p.doprint(sp.Not(a)) == "b"


def test_temporaries_carry_the_name_of_their_let():
    # spec/euler.py names its lets (abs_u, sin_mid, ...), spec/functions.py those of exp_pure
    # (angle, cos_angle, ...): every target prints them after the temporary's number
    c = re.search(r"\nvoid qs_to_euler_intrinsic_xyz\(.*?\n\}\n", (ROOT / "generated/c/quatspec.c").read_text(), re.S)
    assert c and re.search(r"\bt\d+_abs_u\b", c.group(0)), "C: no t<n>_abs_u"
    assert re.search(r"\bt\d+_cos_mid\b", c.group(0))
    py = (ROOT / "generated/python/quatspec/euler.py").read_text()
    ca = (ROOT / "generated/python/quatspec/casadi/euler.py").read_text()
    assert re.search(r"\bt\d+_sin_mid = ", py) and re.search(r"\bt\d+_sin_mid = ", ca)
    exp = re.search(r"\nvoid qs_exp\(.*?\n\}\n", (ROOT / "generated/c/quatspec.c").read_text(), re.S).group(0)
    assert re.search(r"\bt\d+_cos_angle\b", exp), exp[:2000]


def test_a_let_name_is_read_back_and_sorts_where_its_number_does():
    import sympy as sp

    from generator.ir import alias
    from spec.vocabulary import DEFAULT_BUILD, Builder, building, let, let_name

    with building(Builder(DEFAULT_BUILD)):
        x = sp.Symbol("x", real=True)
        named = let(x + 1, "half_angle")
        plain = let(x + 2)
    assert let_name(named) == "half_angle" and let_name(plain) is None
    # an arm's alias of it is not a let name of its own
    assert let_name(alias(plain, "arm3")) is None and let_name(alias(named, "arm3")) == "half_angle"
    # a derivative the derivation names after it is not the value the name says
    assert let_name(sp.Symbol(f"{named.name}_d0")) is None
    # "_t0!half_angle!" sorts before "_t1" and "_t10" as "_t0" does
    assert sorted(["_t10", "_t1", named.name]) == [named.name, "_t1", "_t10"]
    with pytest.raises(ValueError, match="identifier"):
        let(x, "not a name")
