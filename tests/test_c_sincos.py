"""Where a block needs sin(x) and cos(x), the C calls qs__sincos (the partners tidy marks,
generator/schedule.py; glibc's sincos, else the two calls): the default build and the one with
-DQUATSPEC_NO_SINCOS give the same bits on every equality input of every function that
makes the call.  That build is the portable one (tests/_cbuild.py PORTABLE, without the
two-lane code too; tests/test_c_build.py checks it compiles warning-free): no call is in
two-lane code, so each option is checked on its own code."""

from __future__ import annotations

import re

import _cbuild
import pytest
from _equality import VALUE, all_jacobians, assert_same_bits, inputs_for, library_drivers, rows
from conftest import C_SOURCES, ROOT

import spec

# the objects these tests use, compiled in the background from the session's start
PREFETCH = [("cc", _cbuild.PORTABLE_FLAGS, s) for s in C_SOURCES]
SOURCE = (ROOT / "generated/c/quatspec.c").read_text()
FUNCTIONS = re.findall(r"^void qs_(\w+)\([^\n]*\)\n\{\n(.*?)\n\}\n", SOURCE, re.M | re.S)
# (op, with Jacobians) of the public functions that call it (the rows driver runs the
# ambient ones; <op>_with_tangent_jacobians has its own tests)
CALLERS = [
    (name.removesuffix("_with_jacobians"), name.endswith("_with_jacobians"))
    for name, body in FUNCTIONS
    if "qs__sincos(" in body and not name.endswith("_with_tangent_jacobians")
]


def test_the_slerp_and_exp_maps_use_it():
    assert {("slerp_shortest", False), ("exp", False), ("from_rotvec", True)} <= set(CALLERS), CALLERS


def test_no_call_is_in_two_lane_code():
    """What lets one portable build check both options: -DQUATSPEC_NO_VECTOR changes only
    the `#if QS__V2D` blocks, and -DQUATSPEC_NO_SINCOS only the calls outside them."""
    inside = 0
    for block in re.split(r"^#if QS__V2D\n", SOURCE, flags=re.M)[1:]:
        two_lane = block[: re.search(r"^#(else|endif)\b", block, re.M).start()]
        assert "#if" not in two_lane, "a nested conditional: the block's end above would be wrong"
        inside += two_lane.count("qs__sincos(")
    outside = SOURCE.count("qs__sincos(") - inside
    # every sin/cos pair of the catalog's programs calls it (75 of them; a relabeling calls
    # its base's function and has none of its own)
    assert inside == 0 and outside > 50, (inside, outside)


@pytest.fixture(scope="module")
def drivers(tmp_path_factory):
    """(the build with sincos, the portable build without it)."""
    return library_drivers(tmp_path_factory.mktemp("sincos"), C_SOURCES, _cbuild.PORTABLE_FLAGS)


@pytest.mark.parametrize("name, jacobians", CALLERS)
def test_sincos_gives_the_bits_of_sin_and_cos(drivers, name, jacobians):
    op = spec.OPS[name]
    ins = inputs_for(name)
    mode = all_jacobians(op) if jacobians else VALUE
    with_sincos, separate = (d.run(op, mode, ins) for d in drivers)
    n = len(ins[0])
    want = rows(separate.outputs + separate.jacobians, n)
    got = rows(with_sincos.outputs + with_sincos.jacobians, n)
    assert_same_bits(op, ins, want, got, f"{name}{'_with_jacobians' if jacobians else ''} with sincos")
