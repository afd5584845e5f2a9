"""scalar_first=False on every Python operation (NumPy, both paths, and CasADi): quaternion
inputs and outputs in (x, y, z, w), ambient Jacobians with their quaternion rows and columns
permuted alike, tangent-space Jacobians unchanged (their rows and columns are not quaternion
components).  The expected results are the scalar-first call's, permuted here; and the C and
Python to_xyzw / from_xyzw are the permutations themselves."""

import random

import numpy as np
import pytest
from conftest import NUMPY_PATHS, numpy_path

import quatspec as qs
import quatspec.casadi as qc
import spec
from spec.tangent_program import tangent_shapes

LAST = [1, 2, 3, 0]  # (w, x, y, z)[LAST] = (x, y, z, w)
FIRST = [3, 0, 1, 2]
RNG = np.random.default_rng(2024)
ENTRIES = [op for op in spec.OPS.values() if not op.layout_fixed]


def sample(op):
    out = []
    for a in op.inputs:
        if a.shape == (4,):
            q = RNG.normal(size=(3, 4))
            out.append(q / np.linalg.norm(q, axis=-1, keepdims=True))
        elif a.shape == (3, 3):
            out.append(qs.to_matrix(RNG.normal(size=(3, 4))))
        elif a.shape == ():
            out.append(RNG.uniform(0.1, 0.9, size=3))
        else:
            out.append(RNG.normal(size=(3,) + a.shape))
    return out


def flat_permutation(args):
    """Index permutation of the concatenated flat components that puts each quaternion
    scalar last."""
    idx, k = [], 0
    for a in args:
        block = list(range(k, k + a.size))
        idx += [block[i] for i in LAST] if a.shape == (4,) else block
        k += a.size
    return idx


def as_xyzw(op, values):
    return [v[..., LAST] if a.shape == (4,) else v for a, v in zip(op.inputs, values)]


def expected_scalar_last(op, results, kind):
    """The scalar-first results of ``op``'s function of ``kind``, permuted."""
    results = list(results) if isinstance(results, tuple) else [results]
    n = len(op.outputs)
    out = [r[..., LAST] if a.shape == (4,) else r for a, r in zip(op.outputs, results[:n])]
    rows = flat_permutation(op.outputs)
    for a, J in zip(op.inputs, results[n:]):
        if kind == "jacobians":
            J = J[..., rows, :]
            if a.shape == (4,):
                J = J[..., LAST]
        out.append(J)
    return out


def as_list(results):
    return list(results) if isinstance(results, tuple) else [results]


@pytest.mark.parametrize("path", NUMPY_PATHS)
@pytest.mark.parametrize("op", ENTRIES, ids=[op.name for op in ENTRIES])
def test_numpy_scalar_last(op, path, c_library):
    args = sample(op)
    kinds = [("", "value"), ("_with_jacobians", "jacobians")]
    if op.tangent_jacobians:
        kinds.append(("_with_tangent_jacobians", "tangent"))
    with numpy_path(path, c_library):
        for suffix, kind in kinds:
            f = getattr(qs, op.name + suffix)
            want = expected_scalar_last(op, f(*args), kind)
            got = as_list(f(*as_xyzw(op, args), scalar_first=False))
            assert len(got) == len(want)
            for g, w in zip(got, want):
                np.testing.assert_array_equal(g, w, err_msg=f"{op.name}{suffix}")


def test_tangent_jacobians_keep_their_shape_and_layout():
    q, p = sample(spec.OPS["multiply"])
    _, dq, dp = qs.multiply_with_tangent_jacobians(q[..., LAST], p[..., LAST], scalar_first=False)
    _, dq1, dp1 = qs.multiply_with_tangent_jacobians(q, p)
    assert dq.shape == (3,) + tangent_shapes(spec.OPS["multiply"])[0]
    np.testing.assert_array_equal(dq, dq1)
    np.testing.assert_array_equal(dp, dp1)


@pytest.mark.parametrize(
    "name", ["multiply", "rotate", "to_matrix", "slerp_shortest", "to_euler_intrinsic_zyx", "from_rotvec", "local"]
)
def test_casadi_scalar_last(name):
    op = spec.OPS[name]
    args = [a[0] for a in sample(op)]
    kinds = [("", "value"), ("_with_jacobians", "jacobians")]
    if op.tangent_jacobians:
        kinds.append(("_with_tangent_jacobians", "tangent"))
    for suffix, kind in kinds:
        f = getattr(qc, name + suffix)
        ref = [np.array(r) for r in as_list(f(*args))]
        # CasADi vectors are columns: the NumPy-shaped view of each result, permuted
        n = len(op.outputs)
        shaped = [r.reshape(-1) if i < n and r.shape[1] == 1 else r for i, r in enumerate(ref)]
        want = expected_scalar_last(op, tuple(shaped), kind)
        got = [np.array(r) for r in as_list(f(*as_xyzw(op, args), scalar_first=False))]
        for g, w in zip(got, want):
            np.testing.assert_array_equal(g.reshape(w.shape), w, err_msg=f"casadi {name}{suffix}")


def test_scalar_first_must_be_a_bool():
    with pytest.raises(TypeError, match="^multiply: scalar_first must be True or False"):
        qs.multiply([1, 0, 0, 0], [1, 0, 0, 0], scalar_first="xyzw")
    with pytest.raises(TypeError, match="^multiply: scalar_first must be True or False"):
        qc.multiply([1, 0, 0, 0], [1, 0, 0, 0], scalar_first=None)


def test_to_and_from_xyzw_are_the_permutations():
    q = RNG.normal(size=(5, 4))
    np.testing.assert_array_equal(qs.to_xyzw(q), q[:, LAST])
    np.testing.assert_array_equal(qs.from_xyzw(q[:, LAST]), q)
    np.testing.assert_array_equal(qs.from_xyzw(qs.to_xyzw(q)), q)
    _, J = qs.to_xyzw_with_jacobians(q[0])
    np.testing.assert_array_equal(J, np.eye(4)[LAST])
    with pytest.raises(TypeError):  # a fixed-order conversion has no scalar_first option
        qs.to_xyzw(q, scalar_first=False)


def test_c_to_and_from_xyzw(c_library):
    import ctypes

    lib = ctypes.CDLL(str(c_library))
    arr = ctypes.c_double * 4
    q = [random.Random(3).uniform(-1, 1) for _ in range(4)]
    out = arr()
    lib.qs_to_xyzw(arr(*q), out)
    assert list(out) == [q[i] for i in LAST]
    back = arr()
    lib.qs_from_xyzw(out, back)
    assert list(back) == q
    assert FIRST == [LAST.index(i) for i in range(4)]
