"""The NumPy target's interface: broadcasting, shapes, return types, errors, dependencies."""

import subprocess
import sys

import numpy as np
import pytest

import quatspec as qs
import spec
from quatspec import _native


@pytest.fixture(scope="module", params=["native", "pure"], autouse=True)
def path(request, c_library):
    """Every test here runs on both paths: the compiled batch kernels and pure NumPy."""
    lib = _native.load(c_library) if request.param == "native" else None
    assert (lib is None) == (request.param == "pure"), "the checked-in C does not match the package"
    with _native.using(lib):
        yield request.param


def test_import_pulls_in_numpy_only():
    code = (
        "import sys, quatspec; bad = [m for m in ('sympy', 'jinja2', 'mpmath', 'casadi', 'spec', 'generator')"
        " if m in sys.modules]; print(bad); sys.exit(1 if bad else 0)"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


def test_every_spec_entry_is_exported_with_its_jacobian_variant():
    for name in spec.OPS:
        assert callable(getattr(qs, name)), name
        assert callable(getattr(qs, name + "_with_jacobians")), name
    assert tuple(spec.OPS) == qs.OPERATIONS


def test_docstrings_carry_the_spec_sentence():
    for name, op in spec.OPS.items():
        assert getattr(qs, name).__doc__.startswith(op.doc), name


def test_broadcasting_over_leading_axes():
    rng = np.random.default_rng(1)
    q = qs.random((5, 1), rng)
    p = qs.random((1, 3), rng)
    out = qs.multiply(q, p)
    assert out.shape == (5, 3, 4)
    for i in range(5):
        for j in range(3):
            np.testing.assert_array_equal(out[i, j], qs.multiply(q[i, 0], p[0, j]))
    t = np.linspace(0, 1, 7)
    assert qs.slerp(q[0, 0], p[0, 0], t).shape == (7, 4)
    assert qs.to_matrix(q).shape == (5, 1, 3, 3)
    assert qs.from_matrix(qs.to_matrix(q)).shape == (5, 1, 4)
    assert np.shape(qs.norm(q[0, 0])) == ()


def test_jacobian_shapes():
    q = qs.random(6, 2)
    out, d_q, d_t = qs.power_with_jacobians(q, 0.3)
    assert out.shape == (6, 4) and d_q.shape == (6, 4, 4) and d_t.shape == (6, 4, 1)
    axis, angle, d_q = qs.to_axis_angle_with_jacobians(q)
    assert axis.shape == (6, 3) and angle.shape == (6,) and d_q.shape == (6, 4, 4)
    R, d_q = qs.to_matrix_with_jacobians(q[0])
    assert R.shape == (3, 3) and d_q.shape == (9, 4)
    q2, d_R = qs.from_matrix_with_jacobians(R)
    assert d_R.shape == (4, 9)


def test_integers_and_float32_become_float64():
    assert qs.multiply([1, 0, 0, 0], [0, 1, 0, 0]).dtype == np.float64
    q32 = np.array([1, 0, 0, 0], dtype=np.float32)
    assert qs.conjugate(q32).dtype == np.float64


@pytest.mark.parametrize(
    "bad, exc, words",
    [
        ([1, 0, 0], ValueError, ["multiply", "'q'", "(..., 4)", "(3,)"]),
        ("1,0,0,0", TypeError, ["multiply", "'q'", "str"]),
        ([1j, 0, 0, 0], TypeError, ["multiply", "'q'", "complex"]),
        ([[1, 0, 0, 0], [1, 0]], ValueError, ["multiply", "'q'", "ragged"]),
        (np.array([None, 1, 2, 3], dtype=object), TypeError, ["multiply", "'q'", "objects"]),
        ([True, False, False, False], TypeError, ["multiply", "'q'", "booleans"]),
    ],
)
def test_bad_input_names_op_argument_and_expectation(bad, exc, words):
    with pytest.raises(exc) as info:
        qs.multiply(bad, [1, 0, 0, 0])
    for w in words:
        assert w in str(info.value), (w, str(info.value))


def test_shapes_that_do_not_broadcast():
    with pytest.raises(ValueError, match="slerp: leading"):
        qs.slerp(np.ones((2, 4)), np.ones((3, 4)), 0.5)
    with pytest.raises(TypeError, match="slerp: argument 't' must be real numbers of a scalar"):
        qs.slerp([1, 0, 0, 0], [1, 0, 0, 0], "x")
    with pytest.raises(
        ValueError, match=r"from_matrix: argument 'R' must have shape \(\.\.\., 3, 3\), got shape \(9,\)"
    ):
        qs.from_matrix(np.eye(3).reshape(9))


def test_edge_inputs_raise_no_warning():
    # pytest runs with warnings as errors, so any RuntimeWarning fails this test
    edge = np.array(
        [
            [0, 0, 0, 0],
            [np.nan, 0, 0, 0],
            [np.inf, 1, 0, 0],
            [-1, 0, 0, 0],
            [1e-300, 1e-310, 0, 0],
            [1e300, 1e300, 0, 0],
            [-0.0, 0, 0, 0],
        ]
    )
    for name in spec.OPS:
        op = spec.OPS[name]
        args = []
        for a in op.inputs:
            if a.shape == (4,):
                args.append(edge)
            elif a.shape == (3,):
                args.append(edge[:, 1:])
            elif a.shape == (3, 3):
                args.append(np.broadcast_to(np.array([[np.nan, 0, 0], [0, 0, 0], [0, 0, -1.0]]), (7, 3, 3)))
            else:
                args.append(np.array([0.0, np.nan, np.inf, -1.0, 1e-300, 1e300, -0.0]))
        getattr(qs, name + "_with_jacobians")(*args)


def _random_args(op, batch, rng):
    args = []
    for a in op.inputs:
        if a.shape == (4,):
            args.append(qs.random(batch, rng) * 1.3)
        elif a.shape == (3, 3):
            args.append(qs.to_matrix(qs.random(batch, rng)))
        else:
            args.append(rng.uniform(-0.9, 0.9, batch + a.shape))
    return args


@pytest.mark.parametrize("batch", [(), (5,), (2, 3)])
def test_native_and_pure_paths_agree(c_library, batch):
    """Same shapes, types and (up to libm) values from both paths, with Jacobians."""
    lib = _native.load(c_library)
    rng = np.random.default_rng(7)
    for name, op in spec.OPS.items():
        args = _random_args(op, batch, rng)
        for fname in (name, name + "_with_jacobians"):
            fn = getattr(qs, fname)
            with _native.using(lib):
                got = fn(*args)
            with _native.using(None):
                want = fn(*args)
            got, want = (got, want) if isinstance(want, tuple) else ((got,), (want,))
            assert len(got) == len(want), fname
            for g, w in zip(got, want):
                assert type(g) is type(w) and np.shape(g) == np.shape(w), (fname, type(g), np.shape(g), np.shape(w))
                np.testing.assert_allclose(g, w, rtol=1e-12, atol=1e-12, equal_nan=True, err_msg=fname)


def test_native_path_broadcasts_non_contiguous_inputs(c_library):
    lib = _native.load(c_library)
    q = qs.random((4, 1), 3)
    p = np.asfortranarray(qs.random((1, 6), 4))[:, ::2]
    with _native.using(lib):
        got = qs.multiply(q, p)
    with _native.using(None):
        want = qs.multiply(q, p)
    np.testing.assert_array_equal(got, want)  # products and sums only: the same bits


def _child(env, code):
    res = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env={k: v for k, v in env.items() if v is not None},
    )
    assert res.returncode == 0, res.stdout + res.stderr
    return res.stdout.strip()


def test_library_lookup_and_pure_numpy_switch(c_library, tmp_path):
    import os

    code = (
        "import quatspec; from quatspec import _native; lib = _native.library();"
        " print(quatspec.multiply([1, 0, 0, 0], [0, 1, 0, 0])[1], lib is not None)"
    )
    env = dict(os.environ, QUATSPEC_PURE_NUMPY=None)
    assert _child(dict(env, QUATSPEC_LIBRARY=str(c_library)), code) == "1.0 True"
    assert _child(dict(env, QUATSPEC_LIBRARY=str(c_library), QUATSPEC_PURE_NUMPY="1"), code) == "1.0 False"
    assert _child(dict(env, QUATSPEC_LIBRARY=str(tmp_path / "missing.so")), code) == "1.0 False"
    # a library of another spec (its fingerprint differs) is not used
    src = tmp_path / "other.c"
    src.write_text('const char *qs_batch_fingerprint(void) { return "0000000000000000"; }\n')
    other = tmp_path / "libother.so"
    subprocess.run(["cc", "-shared", "-fPIC", str(src), "-o", str(other)], check=True)
    assert _native.load(other) is None
    assert _child(dict(env, QUATSPEC_LIBRARY=str(other)), code) == "1.0 False"
