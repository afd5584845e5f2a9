"""quatspec.mean (Markley's eigenvector method, hand-written in the NumPy runtime) against the
same definition in 50-digit arithmetic: M = sum_i w_i q^_i q^_i^T from the exact double
inputs, its dominant eigenvector by mpmath.eigsy.  The double result can be off by about
eps ||M|| / gap (gap: the two largest eigenvalues' difference), so each check allows
that, and the cases keep the gap away from 0."""

import random

import mpmath
import numpy as np
import pytest

import quatspec as qs

EPS = 2.0**-52
RNG = random.Random(77)


def reference_mean(qs_, ws):
    """(dominant unit eigenvector with the sign convention, gap / largest eigenvalue)."""
    with mpmath.workdps(50):
        M = mpmath.zeros(4, 4)
        for q, w in zip(qs_, ws):
            u = [mpmath.mpf(c) for c in q]
            n = mpmath.sqrt(sum(c * c for c in u))
            u = [c / n for c in u]
            for i in range(4):
                for j in range(4):
                    M[i, j] += mpmath.mpf(w) * u[i] * u[j]
        E, Q = mpmath.eigsy(M)
        order = sorted(range(4), key=lambda k: E[k])
        top = order[-1]
        v = [Q[i, top] for i in range(4)]
        first = next(c for c in v if c != 0)
        if first < 0:
            v = [-c for c in v]
        return [float(c) for c in v], float((E[top] - E[order[-2]]) / E[top])


def cluster(center_angle, spread, n):
    """n rotations scattered by about ``spread`` rad around a rotation of center_angle."""
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    c = np.r_[np.cos(center_angle / 2), np.sin(center_angle / 2) * axis]
    out = []
    for _ in range(n):
        d = np.array([RNG.gauss(0, spread) for _ in range(3)])
        out.append(qs.retract(c, d))
    return np.array(out)


def check(got, want, gap):
    budget = 16 * EPS / gap  # the eigenvector's conditioning, with room for M's rounding
    assert np.max(np.abs(np.asarray(got) - np.asarray(want))) <= budget, (got, want, gap)


@pytest.mark.parametrize("spread", [1e-8, 1e-3, 0.3, 1.0])
def test_mean_matches_the_high_precision_eigenvector(spread):
    for center in (0.0, 2.0, 3.1):
        q = cluster(center, spread, 12)
        w = [RNG.uniform(0.1, 2.0) for _ in range(len(q))]
        want, gap = reference_mean(q, w)
        assert gap > 1e-3
        check(qs.mean(q, weights=w), want, gap)
        check(qs.mean(q), reference_mean(q, [1.0] * len(q))[0], gap)


def test_sign_and_length_of_each_sample_do_not_matter():
    q = cluster(1.0, 0.2, 9)
    flipped = q * np.array([1, -1, 1, -1, -1, 1, 1, -1, 1])[:, None] * np.linspace(0.5, 3, 9)[:, None]
    want, gap = reference_mean(q, [1.0] * 9)
    check(qs.mean(flipped), want, gap)
    assert qs.mean(flipped)[0] >= 0


def test_axis_batches_and_weights_broadcast():
    q = np.stack([cluster(a, 0.1, 5) for a in (0.5, 1.5, 2.5)])  # (3, 5, 4)
    w = np.array([1.0, 2.0, 0.5, 1.0, 3.0])
    got = qs.mean(q, weights=w)  # samples along axis -2, weights broadcast over the batch
    assert got.shape == (3, 4)
    for k in range(3):
        want, gap = reference_mean(q[k], w)
        check(got[k], want, gap)
    # the samples on axis 0 instead
    got0 = qs.mean(np.moveaxis(q, 1, 0), weights=w[:, None], axis=0)
    np.testing.assert_array_equal(got0, got)


def test_scalar_last_layout():
    q = cluster(0.8, 0.2, 6)
    got = qs.mean(q[:, [1, 2, 3, 0]], scalar_first=False)
    want, gap = reference_mean(q, [1.0] * 6)
    check(got, [want[i] for i in (1, 2, 3, 0)], gap)  # (the permuted copy may sum in another order)


def test_zero_weights_and_bad_samples_give_nan_where_no_rotation_is_defined():
    q = cluster(0.8, 0.2, 4)
    assert np.all(np.isnan(qs.mean(q, weights=np.zeros(4))))
    q2 = q.copy()
    q2[1] = np.nan
    assert np.all(np.isnan(qs.mean(q2)))
    q3 = q.copy()
    q3[2] = 0.0
    assert np.all(np.isnan(qs.mean(q3)))
    # a zero weight leaves a bad sample out of consideration only if the sample is finite
    check(qs.mean(q, weights=[1, 1, 0, 1]), reference_mean(np.delete(q, 2, 0), [1.0] * 3)[0], 1e-2)


@pytest.mark.parametrize(
    "call, error, words",
    [
        (lambda: qs.mean(np.zeros(4)), ValueError, "'q' must have shape (..., N, 4)"),
        (lambda: qs.mean(np.ones((3, 3))), ValueError, "argument 'q'"),
        (lambda: qs.mean(np.ones((3, 4)), axis=-1), ValueError, "axis -1"),
        (lambda: qs.mean(np.ones((3, 4)), axis=1.5), TypeError, "axis must be an integer"),
        (lambda: qs.mean(np.ones((3, 4)), weights=[1, 2]), ValueError, "'weights'"),
        (lambda: qs.mean(np.ones((3, 4)), weights=[1, -2, 1]), ValueError, "non-negative"),
        (lambda: qs.mean(np.ones((3, 4)), weights="abc"), TypeError, "'weights'"),
        (lambda: qs.mean(np.ones((3, 4)), scalar_first="no"), TypeError, "scalar_first"),
    ],
)
def test_bad_input_names_the_argument(call, error, words):
    with pytest.raises(error, match="^mean: ") as info:
        call()
    assert words in str(info.value)
