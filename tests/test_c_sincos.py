"""Where a block needs sin(x) and cos(x), the C calls qs__sincos (generator/targets/c:
_sincos_partners; glibc's sincos, else the two calls): the default build and the one with
-DQUATSPEC_NO_SINCOS give the same bits on every equality input of every function that
makes the call, and that build compiles warning-free under the strict flags."""

from __future__ import annotations

import re

import _cbuild
import pytest
from _equality import VALUE, all_jacobians, assert_same_bits, inputs_for, library_drivers, rows
from conftest import C_SOURCES, ROOT

import spec

NO_SINCOS = ("-DQUATSPEC_NO_SINCOS",)
# the objects these tests use, compiled in the background from the session's start
PREFETCH = [("cc", (*_cbuild.library_flags(), *NO_SINCOS), s) for s in C_SOURCES]
PREFETCH += [(cc, (*_cbuild.library_flags(), *NO_SINCOS), ROOT / "generated/c/quatspec.c") for cc in ("gcc", "clang")]
FUNCTIONS = re.findall(
    r"^void qs_(\w+)\([^\n]*\)\n\{\n(.*?)\n\}\n", (ROOT / "generated/c/quatspec.c").read_text(), re.M | re.S
)
# (op, with Jacobians) of the public functions that call it (the rows driver runs the
# ambient ones; <op>_with_tangent_jacobians has its own tests)
CALLERS = [
    (name.removesuffix("_with_jacobians"), name.endswith("_with_jacobians"))
    for name, body in FUNCTIONS
    if "qs__sincos(" in body and not name.endswith("_with_tangent_jacobians")
]


def test_the_slerp_and_exp_maps_use_it():
    assert {("slerp_shortest", False), ("exp", False), ("from_rotvec", True)} <= set(CALLERS), CALLERS


@pytest.mark.parametrize("cc", ["gcc", "clang"])
def test_the_build_without_it_compiles_without_warnings(cc):
    res = _cbuild.compile_object(cc, (*_cbuild.library_flags(), *NO_SINCOS), ROOT / "generated/c/quatspec.c")
    assert res.returncode == 0 and res.stderr == "", res.stderr


@pytest.fixture(scope="module")
def drivers(tmp_path_factory):
    """(the build with sincos, the build without it)."""
    return library_drivers(tmp_path_factory.mktemp("sincos"), C_SOURCES, NO_SINCOS)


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
