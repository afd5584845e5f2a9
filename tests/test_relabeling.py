"""Relabelings (spec.relabeling): an entry that is another entry read in another basis is one
program, printed once.

What the relabeled entries compute is checked elsewhere against independent definitions
(tests/test_tangent_euler_two_vectors.py: the Euler products, decompositions, locks and
J_l = J_r^T; tests/test_spec_matches_seed.py: the world-frame integrators against the seed)
and against the vectors by every target (tests/test_targets_conform.py).  Here: that the
targets print each one as a call of its base and nothing else, that the maps are what
their names say (a sign flip or a reordering, never arithmetic), and that a malformed
relabeling is refused naming the entry."""

import re
from pathlib import Path

import numpy as np
import pytest

import quatspec
import spec
from spec.errors import SpecError
from spec.registry import REGISTRY
from spec.relabeling import Relabeling, register

ROOT = Path(__file__).resolve().parent.parent
RELABELED = [op for op in spec.OPS.values() if op.relabeling is not None]


def test_the_families_are_relabelings():
    # 44 of the 48 Euler entries (two programs per direction), the three world-frame
    # twins of body-frame entries without tangent Jacobians, the two left Jacobians
    names = {op.name for op in RELABELED}
    assert len([n for n in names if "euler_" in n and "integrate" not in n]) == 44
    assert {
        "qdot_world",
        "integrate_euler_world",
        "integrate_rk4_world",
        "left_jacobian",
        "left_jacobian_inverse",
    } <= names
    bases = {op.relabeling.base for op in RELABELED}
    assert {"to_euler_intrinsic_xyz", "to_euler_intrinsic_xyx", "from_euler_intrinsic_xyz"} <= bases
    assert all(spec.OPS[b].relabeling is None for b in bases)


def _c_function(text, name):
    m = re.search(rf"\nvoid {name}\([^)]*\)\n\{{\n(.*?)\n\}}\n", text, re.S)
    assert m, name
    return m.group(1)


@pytest.mark.parametrize("header,prefix", [("c/quatspec.c", "qs_"), ("c_float/quatspecf.c", "qsf_")])
def test_c_prints_a_relabeling_as_one_call_of_its_base(header, prefix):
    text = (ROOT / "generated" / header).read_text()
    for op in RELABELED:
        for suffix in ("", "_with_jacobians"):
            body = _c_function(text, f"{prefix}{op.name}{suffix}")
            calls = re.findall(r"\b(qsf?_\w+)\(", body)
            assert calls == [f"{prefix}{op.relabeling.base}{suffix}"], (op.name, calls)
            # nothing but copies with a sign: no operator other than unary minus
            for line in body.splitlines():
                if "=" in line and "(" not in line:
                    rhs = line.split("=", 1)[1]
                    assert not re.search(r"[*/+]|\w\s*-", rhs), line
    # and no full-range fallback of their own
    for op in RELABELED:
        assert f"{prefix}_{op.name}_full" not in text


def test_numpy_and_casadi_call_the_base():
    for op in RELABELED:
        group = (ROOT / "generated/python/quatspec" / f"{op.group}.py").read_text()
        kernel = re.search(rf"\ndef _{op.name}\(shape.*?\n(?=\n\ndef |\Z)", group, re.S).group(0)
        assert f"= _{op.relabeling.base}(shape" in kernel, op.name
        casadi = (ROOT / "generated/python/quatspec/casadi" / f"{op.group}.py").read_text()
        body = re.search(rf"\ndef {op.name}\(.*?\n(?=\n\ndef |\Z)", casadi, re.S).group(0)
        assert f"= {op.relabeling.base}(" in body, op.name


def test_a_relabeling_is_a_sign_and_a_reordering_on_the_numpy_target():
    # the public functions: to_euler_intrinsic_zyx(q) is to_euler_intrinsic_xyz of
    # (w, z, -y, x) with the middle angle negated, bit for bit (its documented map)
    rng = np.random.default_rng(7)
    q = rng.normal(size=(1000, 4))
    base = quatspec.to_euler_intrinsic_xyz(q[:, [0, 3, 2, 1]] * [1, 1, -1, 1])
    got = quatspec.to_euler_intrinsic_zyx(q)
    assert np.array_equal(got, base * [1, -1, 1])
    a, d = quatspec.to_euler_intrinsic_zyx_with_jacobians(q)
    b, db = quatspec.to_euler_intrinsic_xyz_with_jacobians(q[:, [0, 3, 2, 1]] * [1, 1, -1, 1])
    # d a_i / d q_j = s_i s_k d b_i / d p_k for p_k = s_k q_j
    want = (db * np.array([1, -1, 1])[:, None])[:, :, [0, 3, 2, 1]] * [1, 1, -1, 1]
    assert np.array_equal(d, want) and np.array_equal(a, got)


def _register(name, relabeling, **kw):
    entry = dict(doc="a test entry.", eq=None, tol=4, singular="none")
    try:
        register(relabeling, name=name, **{**entry, **kw})
    finally:
        REGISTRY.pop(name, None)


@pytest.mark.parametrize(
    "relabeling,kw,message",
    [
        (Relabeling("no_such_entry"), {}, "the base must be registered first"),
        (Relabeling("left_jacobian"), {}, "itself a relabeling"),
        (Relabeling("right_jacobian", outputs=(("out", ((0, 1),) * 9),)), {}, "signed permutation"),
        (Relabeling("right_jacobian", outputs=(("out", tuple((i, 2) for i in range(9))),)), {}, "signed permutation"),
        (Relabeling("right_jacobian", inputs=(("x", ((0, 1), (1, 1), (2, 1))),)), {}, "input 'x'"),
        (Relabeling("integrate_body"), {"tangent_jacobians": True}, "no tangent Jacobians"),
    ],
)
def test_a_malformed_relabeling_is_refused_naming_the_entry(relabeling, kw, message):
    with pytest.raises(SpecError, match=f"test_relabeled.*{message}"):
        _register("test_relabeled", relabeling, **kw)
