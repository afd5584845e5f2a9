"""quatspec.casadi's calling conventions: kinds, shapes, Functions, generated-code style."""

import re
import subprocess
import sys

import _casadi_cases as C
import casadi as ca
import numpy as np
import pytest

import quatspec.casadi as qc


def test_operations_cover_the_catalog():
    assert list(qc.OPERATIONS) == list(C.spec.OPS)
    for name in qc.OPERATIONS:
        assert callable(getattr(qc, name)) and callable(getattr(qc, name + "_with_jacobians"))


@pytest.mark.parametrize("kind", [ca.SX, ca.MX])
def test_symbolic_kind_is_kept_and_numbers_promoted(kind):
    q = kind.sym("q", 4)
    out = qc.multiply(q, [1.0, 0.0, 0.0, 0.0])  # list promoted to the kind of q
    assert isinstance(out, kind) and out.shape == (4, 1)
    out = qc.multiply(np.array([0.0, 1.0, 0.0, 0.0]), q)
    assert isinstance(out, kind)
    R = qc.to_matrix(q)
    assert isinstance(R, kind) and R.shape == (3, 3)
    n = qc.norm(q)
    assert isinstance(n, kind) and n.shape == (1, 1)
    res = qc.slerp_with_jacobians(q, q, 0.5)
    assert all(isinstance(r, kind) for r in res)
    assert [r.shape for r in res] == [(4, 1), (4, 4), (4, 4), (4, 1)]


def test_numbers_give_dm_and_the_matrix_is_row_major():
    R = qc.to_matrix([0.0, 0.0, 0.0, 1.0])  # 180 deg about z
    assert isinstance(R, ca.DM)
    np.testing.assert_array_equal(np.array(R), np.diag([-1.0, -1.0, 1.0]))
    q = qc.from_axis_angle([0, 0, 1], np.pi / 2)
    R = np.array(qc.to_matrix(q))
    np.testing.assert_allclose(R @ [1, 0, 0], [0, 1, 0], atol=1e-15)  # active rotation
    # composition order: Rz90 (x) Rx90 applied to y gives z
    rz, rx = qc.from_axis_angle([0, 0, 1], np.pi / 2), qc.from_axis_angle([1, 0, 0], np.pi / 2)
    np.testing.assert_allclose(np.array(qc.rotate(qc.multiply(rz, rx), [0, 1, 0])).ravel(), [0, 0, 1], atol=1e-15)


def test_errors_name_op_and_argument():
    with pytest.raises(TypeError, match="multiply.*cannot mix SX and MX"):
        qc.multiply(ca.SX.sym("q", 4), ca.MX.sym("p", 4))
    with pytest.raises(ValueError, match="multiply: argument 'p' must be 4x1"):
        qc.multiply([1, 0, 0, 0], [1, 0, 0])
    with pytest.raises(ValueError, match="rotate: argument 'v' must be 3x1"):
        qc.rotate(ca.SX.sym("q", 4), ca.SX.sym("v", 1, 3))
    with pytest.raises(TypeError, match="argument 'q' must be real numbers"):
        qc.log([True, False, False, False])


def test_functions_are_named_cached_and_typed():
    f = qc.function("multiply")
    assert f is qc.function("multiply")
    assert f.name() == "multiply" and f.is_a("SXFunction")
    assert f.name_in() == ["q", "p"] and f.name_out() == ["out"]
    g = qc.function("multiply_with_jacobians")
    assert g.name_out() == ["out", "d_q", "d_p"] and g.size_out(1) == (4, 4)
    h = qc.function("to_axis_angle_with_jacobians", kind="MX")
    assert h.is_a("MXFunction") and h.name_out() == ["axis", "angle", "d_q"]
    assert h.size_out(2) == (4, 4)
    m = qc.function("from_matrix")
    assert m.size_in(0) == (3, 3)
    with pytest.raises(ValueError, match="unknown operation"):
        qc.function("no_such_op")
    with pytest.raises(ValueError, match="kind"):
        qc.function("multiply", kind="DM")


def test_generated_code_style():
    """No preallocation, no symbols, no Python branching (but on the argument kind and the
    layout option) or loops inside the ops, headers."""
    pkg = C.ROOT / "generated" / "python" / "quatspec" / "casadi"
    for group in C.spec.GROUPS:
        text = (pkg / f"{group}.py").read_text()
        license_line, text = text.split("\n", 1)  # the SPDX line opens every generated file
        assert license_line == "# SPDX-License-Identifier: MIT"
        assert text.startswith(f'"""quatspec.casadi.{group}: GENERATED') and "DO NOT EDIT" in text.splitlines()[0]
        assert f"spec/{group}.py" in text.splitlines()[0]
        code = re.sub(r'"""(?:.|\n)*?"""', "", text)
        # the one branch allowed is on the argument kind, not on a value: MX arguments become
        # one call of the cached SX Function (and it is there in every function)
        dispatch = re.compile(r"^    if kind is ca\.MX:.*\n        return call\(.*\n", re.M)
        assert len(dispatch.findall(code)) == code.count("\ndef ")
        code = dispatch.sub("", code)
        # and on the layout option (a Python bool, checked): scalar_first=False permutes the
        # arguments, calls the scalar-first function and permutes its results
        layout = re.compile(r'^    if not _s\.scalar_first_checked\("\w+", scalar_first\):\n(?:        .*\n)+', re.M)
        blocks = layout.findall(code)
        assert len(blocks) == code.count("scalar_first=True")
        for block in blocks:  # nothing but the permutations and the scalar-first call
            assert "_s.scalar_first_args(" in block and "(*args)" in block, block
            assert not re.search(r"^\s+(if|for)\b", block.split("\n", 1)[1], re.M), block
        code = layout.sub("", code)
        for bad in (
            r"\.sym\(",
            r"\bSX\(",
            r"\bMX\(",
            r"\bzeros\(",
            r"^\s+if\b",
            r"^\s+for\b",
            r"\bwhile\b",
            r"\band\b",
            r"\bor\b",
            r"\bnot\b",
        ):
            assert not re.search(bad, code, re.M), (group, bad)


def test_quatspec_imports_without_casadi():
    code = (
        "import sys\n"
        "class Block:\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name == 'casadi' or name.startswith('casadi.'):\n"
        "            raise ImportError('casadi blocked')\n"
        "sys.meta_path.insert(0, Block())\n"
        f"sys.path.insert(0, {str(C.ROOT / 'generated' / 'python')!r})\n"
        "import quatspec\n"
        "assert 'casadi' not in sys.modules and 'quatspec.casadi' not in sys.modules\n"
        "print(quatspec.multiply([1, 0, 0, 0], [0, 1, 0, 0]))\n"
        "try:\n"
        "    import quatspec.casadi\n"
        "except ImportError:\n"
        "    print('explicit import fails cleanly')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert "explicit import fails cleanly" in out


def test_derivatives_at_identity_are_finite_for_ipopt():
    """normalize/inverse/distances at the identity: CasADi's own AD must not hit 0/0."""
    x = ca.SX.sym("x", 4)
    for y in (qc.normalize(x), qc.inverse(x), qc.norm(x), qc.integrate_euler_body(x, [0.1, 0.2, 0.3], 0.1)):
        f = ca.Function("f", [x], [ca.jacobian(y, x), ca.hessian(ca.sum1(y), x)[0]])
        for v in ([1, 0, 0, 0], [0, 0, 0, 1], [0, 0.6, 0, 0.8]):
            assert all(np.all(np.isfinite(np.array(r))) for r in f(v))
