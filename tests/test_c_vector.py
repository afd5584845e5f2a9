"""The two-lane C (GCC/Clang vector extensions, generator/targets/c/simd.py) is the scalar
C computed two outputs at a time: the build with it and the build without it
(-DQUATSPEC_NO_VECTOR) give the same bits on every equality input of every function that
has it; and both compile warning-free under the strict flags.  Any NaN matches any NaN:
where both operands of an x86 operation are NaN the result is the first one, and which is
first is the compiler's choice for a commutative operation, in scalar code too."""

from __future__ import annotations

import re

import _cbuild
import numpy as np
import pytest
from _equality import VALUE, RowsDriver, build_rows_driver, inputs_for, same_bits
from conftest import C_SOURCES, ROOT

import spec

SOURCE = (ROOT / "generated/c/quatspec.c").read_text()
# the public functions whose body has a two-lane version
TWO_LANE = re.findall(r"^void qs_(\w+)\(.*\)\n\{\n#if QS__V2D\n", SOURCE, re.M)
SCALAR_ONLY = ("-DQUATSPEC_NO_VECTOR",)
PREFETCH = [(cc, (*_cbuild.library_flags(), *SCALAR_ONLY), s) for cc in ("cc", "gcc", "clang") for s in C_SOURCES]


def test_the_anchor_comparisons_have_two_lanes():
    """multiply is what bench/ compares with Eigen's SSE2 product: it must have them."""
    assert "multiply" in TWO_LANE
    assert all(name in spec.OPS for name in TWO_LANE), TWO_LANE


@pytest.mark.parametrize("cc", ["gcc", "clang"])
def test_scalar_only_build_compiles_without_warnings(cc):
    flags = (*_cbuild.library_flags(), *SCALAR_ONLY)
    res = _cbuild.compile_object(cc, flags, ROOT / "generated/c/quatspec.c")
    assert res.returncode == 0 and res.stderr == "", res.stderr


@pytest.fixture(scope="module")
def drivers(tmp_path_factory):
    """(two-lane build, scalar-only build), the same compiler and flags otherwise."""
    out = tmp_path_factory.mktemp("lanes")
    lanes = _cbuild.shared("cc", _cbuild.library_flags(), C_SOURCES)
    scalar = _cbuild.shared("cc", (*_cbuild.library_flags(), *SCALAR_ONLY), C_SOURCES)
    return (
        RowsDriver(build_rows_driver(out / "lanes" / "librows.so", lanes)),
        RowsDriver(build_rows_driver(out / "scalar" / "librows.so", scalar)),
    )


@pytest.mark.parametrize("name", TWO_LANE)
def test_two_lanes_give_the_scalar_bits(drivers, name):
    op = spec.OPS[name]
    ins = inputs_for(name)
    with_lanes, scalar = (d.run(op, VALUE, ins) for d in drivers)
    for a, b, arg in zip(with_lanes.outputs, scalar.outputs, op.outputs):
        differ = np.flatnonzero(~same_bits(a, b))
        assert differ.size == 0, (
            f"{name}.{arg.name}: {differ.size} of {len(a)} rows differ, first row {differ[0]}: "
            f"inputs {[x[differ[0]].tolist() for x in ins]}, two lanes {a[differ[0]].tolist()}, "
            f"scalar {b[differ[0]].tolist()}"
        )
