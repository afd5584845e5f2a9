"""The two-lane C (GCC/Clang vector extensions, generator/targets/c/simd.py) is the scalar
C computed two outputs at a time: the build with it and the portable build without it
(-DQUATSPEC_NO_VECTOR, tests/_cbuild.py PORTABLE; tests/test_c_build.py checks it
compiles warning-free) give the same bits on every equality input of every function that
has it.  Any NaN matches any NaN:
where both operands of an x86 operation are NaN the result is the first one, and which is
first is the compiler's choice for a commutative operation, in scalar code too."""

from __future__ import annotations

import re

import _cbuild
import numpy as np
import pytest
from _equality import VALUE, all_jacobians, inputs_for, library_drivers, same_bits
from conftest import C_SOURCES, ROOT

import spec

SOURCE = (ROOT / "generated/c/quatspec.c").read_text()
# the public functions whose body has a two-lane version: value functions, and the
# _with_jacobians functions with a part in two lanes (their outputs, a Jacobian's block)
FUNCTIONS = re.findall(r"^void qs_(\w+)\([^\n]*\)\n\{\n(.*?)\n\}\n", SOURCE, re.M | re.S)
TWO_LANE = [name for name, body in FUNCTIONS if not name.endswith("_jacobians") and "QS__V2D" in body]
TWO_LANE_JACOBIANS = [
    name[: -len("_with_jacobians")]
    for name, body in FUNCTIONS
    if name.endswith("_with_jacobians") and "QS__V2D" in body
]
# the portable library's objects these tests use
PREFETCH = [("cc", _cbuild.PORTABLE_FLAGS, s) for s in C_SOURCES]


def test_the_anchor_comparisons_have_two_lanes():
    """multiply is what bench/ compares with Eigen's SSE2 product: it must have them; to_matrix
    stores its matrix two entries at a time, as Eigen's code does."""
    assert "multiply" in TWO_LANE and "multiply" in TWO_LANE_JACOBIANS
    assert "to_matrix" in TWO_LANE
    assert all(name in spec.OPS for name in TWO_LANE + TWO_LANE_JACOBIANS), (TWO_LANE, TWO_LANE_JACOBIANS)


@pytest.fixture(scope="module")
def drivers(tmp_path_factory):
    """(two-lane build, portable build), the same compiler and flags otherwise."""
    return library_drivers(tmp_path_factory.mktemp("lanes"), C_SOURCES, _cbuild.PORTABLE_FLAGS)


@pytest.mark.parametrize("name, jacobians", [(n, False) for n in TWO_LANE] + [(n, True) for n in TWO_LANE_JACOBIANS])
def test_two_lanes_give_the_scalar_bits(drivers, name, jacobians):
    op = spec.OPS[name]
    ins = inputs_for(name)
    mode = all_jacobians(op) if jacobians else VALUE
    with_lanes, scalar = (d.run(op, mode, ins) for d in drivers)
    names = [a.name for a in op.outputs] + [f"d_{a.name}" for a in op.inputs]
    for a, b, what in zip(with_lanes.outputs + with_lanes.jacobians, scalar.outputs + scalar.jacobians, names):
        differ = np.flatnonzero(~same_bits(a, b))
        assert differ.size == 0, (
            f"{name}.{what}: {differ.size} of {len(a)} rows differ, first row {differ[0]}: "
            f"inputs {[x[differ[0]].tolist() for x in ins]}, two lanes {a[differ[0]].tolist()}, "
            f"scalar {b[differ[0]].tolist()}"
        )


# -- the packer itself (generator/targets/c/simd.py), on printed lines -------------------
def _lines(*stores, inputs=("q", "p")):
    head = [f"const double {a}_{i} = {a}[{i}];" for a in inputs for i in range(4)]
    return head + list(stores)


def _two_lanes(lines, ctype="double"):
    from generator.targets.c.simd import two_lane_body

    return two_lane_body(lines, ctype, "qs__")


def test_operations_of_different_kinds_stay_scalar():
    assert _two_lanes(_lines("out[0] = q_0*p_0;", "out[1] = q_1 + p_1;")) is None


def test_many_pairs_of_scalar_values_are_stored_two_at_a_time():
    """Nothing to compute in two lanes, but two pairs and a single output: the scalar code as
    it is, the single store first, each pair stored by one qs__store2; one pair stays scalar."""
    stores = ("out[0] = q_0*p_0;", "out[1] = q_1 + p_1;", "out[2] = q_2 - p_2;", "out[3] = q_3*p_0;", "out[4] = q_0;")
    lines = _lines("const double t0 = q_1*p_3;", *stores)
    got = _two_lanes(lines)
    assert got == [
        *lines[:-5],
        "out[4] = q_0;",
        "qs__store2(out + 0, (qs__v2d){q_0*p_0, q_1 + p_1});",
        "qs__store2(out + 2, (qs__v2d){q_2 - p_2, q_3*p_0});",
    ], got
    assert _two_lanes(_lines(*stores[:2], "out[2] = q_0;")) is None
    # a part of a function (its outputs after its Jacobians) keeps its stores as they are
    from generator.targets.c.simd import two_lane_body

    assert two_lane_body(lines, "double", "qs__", opaque=True) is None


def test_a_line_it_does_not_read_keeps_the_function_scalar():
    assert _two_lanes(_lines("out[0] = ((q_0 > 0.0) ? (q_0) : (p_0));", "out[1] = q_1*p_1;")) is None
    assert _two_lanes(_lines("out[0] = q_0*p_0;", "out[1] = q_1*p_1;"), "float") is None


def test_a_product_pair_is_loaded_not_assembled():
    """(q0 p0, q1 p1) is one product of two loads."""
    text = "\n".join(_two_lanes(_lines("out[0] = q_0*p_0;", "out[1] = q_1*p_1;")) or [])
    assert "qs__load2(q + 0)" in text and "qs__load2(p + 0)" in text and "qs__store2(out + 0" in text, text
    assert "(qs__v2d){q_" not in text and "= q[" not in text, text  # nothing put together from scalars


def test_a_difference_beside_a_sum_multiplies_one_lane_by_minus_one():
    """(q0 p0 - q3 p3, q0 p1 + q3 p2): x - y = x + (-1) y exactly, and (p3, p2) is a shuffle of
    one load: the Hamilton product's first pair."""
    lines = _lines("out[0] = q_0*p_0 - q_3*p_3;", "out[1] = q_0*p_1 + q_3*p_2;", "out[2] = q_0;", "out[3] = q_1;")
    text = "\n".join(_two_lanes(lines) or [])
    assert "QS__SWAP(" in text and "qs__load2(p + 2)" in text, text
    assert "(qs__v2d){-1.0, 1.0}" in text, text
