"""quatspec._random: uniform random rotations (hand-written runtime, copied into the package)."""

import numpy as np

from .sampling import random_uniform


def random(shape=(), rng=None):
    """Uniformly distributed unit quaternions of shape ``shape + (4,)`` (docs/math.md eqs. 25-26).

    ``rng`` is a ``numpy.random.Generator`` (or a seed for one); r1, r2, r3 are drawn from
    U[0, 1) and passed to ``random_uniform``.
    """
    rng = np.random.default_rng(rng)
    shape = (shape,) if np.isscalar(shape) else tuple(shape)
    r = rng.random(shape + (3,))
    return random_uniform(r[..., 0], r[..., 1], r[..., 2])
