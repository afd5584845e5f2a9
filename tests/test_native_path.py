"""The compiled path's handling of arrays (quatspec._native.run): C only ever sees aligned,
native-order, contiguous float64 memory; broadcast inputs are never materialized beyond
what the pure path does (peak memory measured with tracemalloc, which NumPy reports its
buffers to); block-by-block calls give the same bits as one call."""

import tracemalloc

import numpy as np
import pytest

import quatspec as qs
from quatspec import _native

N = 3 * _native.COPY_BLOCK + 17  # several blocks and a short last one


@pytest.fixture(scope="module")
def lib(c_library):
    loaded = _native.load(c_library)
    assert loaded is not None, "the checked-in C does not match the package"
    return loaded


@pytest.fixture
def pointers(monkeypatch):
    """Every pointer the batch kernels receive, in calls made during the test."""
    seen = []
    real = _native._kernel

    def recording(lib, name, nargs):
        fn = real(lib, name, nargs)

        def call(n, *ptrs):
            seen.extend(ptrs)
            return fn(n, *ptrs)

        return call

    monkeypatch.setattr(_native, "_kernel", recording)
    return seen


def _unaligned(a):
    buf = np.zeros(a.nbytes + 1, dtype=np.uint8)
    out = np.frombuffer(buf.data, dtype=a.dtype, count=a.size, offset=1).reshape(a.shape)
    out[...] = a
    assert not out.flags.aligned
    return out


def _inputs(rng):
    q = qs.random((N,), rng)
    v = rng.uniform(-2, 2, (N, 3))
    return q, v


@pytest.mark.parametrize(
    "layout",
    ["unaligned", "big-endian", "strided", "broadcast-q", "broadcast-v", "fortran"],
)
def test_odd_layouts_reach_c_aligned_and_give_the_same_bits(lib, pointers, layout):
    rng = np.random.default_rng(1)
    q, v = _inputs(rng)
    if layout == "broadcast-q":
        q = q[:1]
    if layout == "broadcast-v":
        v = v[5]
    with _native.using(lib):
        want = qs.rotate_with_jacobians(np.ascontiguousarray(q), np.ascontiguousarray(v))
    odd_q, odd_v = {
        "unaligned": (_unaligned(q), _unaligned(v)),
        "big-endian": (q.astype(">f8"), v.astype(">f8")),
        "strided": (np.repeat(q, 2, axis=0)[::2], np.repeat(v, 3, axis=0)[::3]),
        "broadcast-q": (q, v),
        "broadcast-v": (q, v),
        "fortran": (np.asfortranarray(q), np.asfortranarray(v)),
    }[layout]
    pointers.clear()
    with _native.using(lib):
        got = qs.rotate_with_jacobians(odd_q, odd_v)
    assert pointers, "the compiled path was not taken"
    assert all(p % 8 == 0 for p in pointers), "C received a misaligned pointer"
    for g, w in zip(got, want):
        assert np.array_equal(g, w)


def _peak(fn, *args):
    tracemalloc.start()
    try:
        out = fn(*args)
        return tracemalloc.get_traced_memory()[1], out
    finally:
        tracemalloc.stop()


@pytest.mark.parametrize("jac", [False, True])
def test_broadcast_inputs_are_not_materialized(lib, jac):
    """One q against 2*10^6 vectors: the compiled path needs the outputs and a few blocks,
    never a 2*10^6-row copy of q (64 MB), and no more than the pure path."""
    fn = qs.rotate_with_jacobians if jac else qs.rotate
    q = np.array([0.5, 0.5, 0.5, 0.5])
    v = np.ones((2_000_000, 3))
    with _native.using(lib):
        compiled, out = _peak(fn, q, v)
    outputs = sum(o.nbytes for o in (out if jac else (out,)))
    del out
    with _native.using(None):
        pure, _ = _peak(fn, q, v)
    slack = 2**20  # a few COPY_BLOCK-row copies and NumPy's small objects
    assert compiled <= outputs + slack, (compiled, outputs)
    assert compiled <= pure + slack, (compiled, pure)


def test_two_sided_broadcast_costs_no_more_than_the_pure_path(lib):
    """q (K, 1, 4) against v (1, K, 3): neither path can flatten without copying; the
    compiled one copies no more than the pure one."""
    k = 700
    q = qs.random((k, 1), 2)
    v = np.ones((1, k, 3))
    with _native.using(lib):
        compiled, got = _peak(qs.rotate, q, v)
    with _native.using(None):
        pure, want = _peak(qs.rotate, q, v)
    np.testing.assert_allclose(got, want, rtol=0, atol=8 * 2.0**-52 * 4)  # rotate: 4 eps of |q|^2 |v|
    assert compiled <= pure + 2**20, (compiled, pure)
