"""quatspec.mean: the average rotation of many (hand-written runtime, copied into the package).

Markley, Cheng, Crassidis and Oshman, "Averaging Quaternions" (J. Guidance, Control, and
Dynamics 30(4), 2007): the average of rotations q_i with weights w_i is the unit eigenvector
of the largest eigenvalue of M = sum_i w_i q_i q_i^T (4 x 4, symmetric, positive
semidefinite).  It maximizes sum_i w_i (q . q_i)^2, so q_i and -q_i count alike: the outer
product does not see the sign.  Not an elementwise operation, so not a spec entry: the
tests check it against the eigenvector computed in 50-digit arithmetic.
"""

import numpy as np

from ._validate import TO_SCALAR_FIRST, TO_SCALAR_LAST, _as_float_array


def mean(q, weights=None, axis=-2, scalar_first=True):
    """Weighted average rotation of the quaternions along ``axis`` of ``q`` (..., N, 4).

    Each q_i is normalized first (its length does not weigh it), q_i and -q_i are the same
    rotation, and the result is the unit quaternion (w >= 0; for w = 0 the first nonzero
    component positive) maximizing sum_i w_i (q . q_i)^2.  ``weights``: non-negative, of
    q's shape without its last axis (or broadcasting to it); default all 1.  ``axis``: the
    axis of q that holds the samples (not the last, which holds the components); the result
    has q's shape without it.  NaN where a q_i is zero or not finite, or where every weight
    is 0 (no rotation is preferred); where the two largest eigenvalues are equal (e.g. two
    rotations 180 deg apart with equal weights) the average is not unique and the result is
    one of them.  ``scalar_first=False``: q and the result are (x, y, z, w).
    """
    if not isinstance(scalar_first, (bool, np.bool_)):
        raise TypeError(f"mean: scalar_first must be True or False, got {scalar_first!r}")
    q = _as_float_array("mean", "q", q, (4,))
    if q.ndim < 2:
        raise ValueError(f"mean: argument 'q' must have shape (..., N, 4) with N samples, got shape {q.shape}")
    if isinstance(axis, (bool, np.bool_)) or not isinstance(axis, (int, np.integer)):
        raise TypeError(f"mean: axis must be an integer, got {axis!r}")
    if not -q.ndim <= axis < q.ndim or axis % q.ndim == q.ndim - 1:
        raise ValueError(
            f"mean: axis {axis} is not a sample axis of q with shape {q.shape} (the last holds components)"
        )
    if not scalar_first:
        q = q[..., TO_SCALAR_FIRST]
    samples = q.shape[:-1]
    if weights is None:
        w = np.ones(samples)
    else:
        w = _as_float_array("mean", "weights", weights, ())
        try:
            w = np.broadcast_to(w, samples)
        except ValueError:
            raise ValueError(
                f"mean: argument 'weights' of shape {w.shape} does not broadcast to q's samples {samples}"
            ) from None
        if np.any(w < 0):
            raise ValueError("mean: argument 'weights' must be non-negative")
    ax = axis % q.ndim
    q, w = np.moveaxis(q, ax, -2), np.moveaxis(w, ax, -1)  # (..., N, 4) and (..., N)
    with np.errstate(all="ignore"):
        n = np.sqrt(np.einsum("...i,...i->...", q, q))
        u = q / n[..., None]
        M = np.einsum("...n,...ni,...nj->...ij", w, u, u)
        bad = ~np.all(np.isfinite(M), axis=(-2, -1)) | ~(np.sum(w, axis=-1) > 0)
        M = np.where(bad[..., None, None], np.eye(4), M)
        _, vectors = np.linalg.eigh(M)
        out = vectors[..., :, -1]
        # the sign: w >= 0, at w = 0 the first nonzero component positive
        key = np.where(out != 0, out, 0.0)
        first = np.take_along_axis(key, np.argmax(key != 0, axis=-1)[..., None], axis=-1)[..., 0]
        out = out * np.where(first < 0, -1.0, 1.0)[..., None]
        out = np.where(bad[..., None], np.nan, out)
    return out if scalar_first else out[..., TO_SCALAR_LAST]
