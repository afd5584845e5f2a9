"""quatspec._selftest: what a C library must pass before quatspec loads it (hand-written runtime, copied into the package).

quatspec._native runs ``main(path)`` in a child process, never in the process that will
use the library: a library linked with -ffast-math switches whatever process loads it to
flush-to-zero, and that cannot be undone from Python.  main prints one JSON line,
{"passed": bool, "reason": "<sentence>"}, and returns 0.

The checks, in order: the fingerprint (same spec and lowering); subnormals survive
loading it; a subnormal and a NaN pass through a kernel; q (x) q* has an exactly zero
vector part (what every product rounded before it is added gives, and a build with FMA
contraction does not); every function, with and without Jacobians, agrees with the
package's pure-NumPy code on a few random and edge rows (same NaN/inf pattern, finite
values within 2^-30 of the larger magnitude: far looser than the ops' tolerances, far
tighter than any broken build).
"""

import json
import sys

import numpy as np

from . import _native
from ._catalog import INPUTS

TINY = float.fromhex("0x0.0000000000001p-1022")  # 5e-324, the smallest subnormal
AGREE = 2.0**-30
ROWS = 6  # random rows; the edge rows follow


def _bits(x):
    # compared as bit patterns: with denormals-are-zero set, TINY == 0.0 is true
    return np.asarray(x, dtype=np.float64).view(np.uint64).tolist()


def _subnormals_kept(one):
    # ``one`` is a run-time 1.0, so nothing is folded at compile time
    return _bits(np.float64(TINY) * one) == _bits(TINY) == _bits(TINY * float(one))


def _edge_rows(shape):
    size = int(np.prod(shape, dtype=int))
    rows = []
    # no huge finite values: where products overflow, C and NumPy may differ in inf/NaN
    # pattern until both print the same association (that is the conformance tests' job)
    for special in (0.0, -0.0, np.nan, np.inf, -np.inf, TINY):
        row = np.full(size, 0.25)
        row[0] = special
        rows.append(row.reshape(shape))
    rows.append(np.zeros(shape))
    return np.array(rows)


def _arguments(op, rng):
    args = []
    for _, shape in INPUTS[op]:
        size = int(np.prod(shape, dtype=int))
        rand = rng.uniform(-1.3, 1.3, (ROWS, size)).reshape((ROWS,) + shape)
        args.append(np.concatenate([rand, _edge_rows(shape)]))
    return args


def _disagreement(got, want):
    """Why ``got`` (compiled) is not ``want`` (pure NumPy), or None."""
    got, want = np.asarray(got), np.asarray(want)
    if got.shape != want.shape:
        return f"shape {got.shape}, NumPy gives {want.shape}"
    for where, what in ((np.isnan, "NaN"), (np.isposinf, "+inf"), (np.isneginf, "-inf")):
        if not np.array_equal(where(got), where(want)):
            return f"{what} where the NumPy code gives none, or the reverse"
    finite = np.isfinite(want)
    if finite.any():
        scale = max(1.0, float(np.max(np.abs(want[finite]))))
        err = float(np.max(np.abs(got[finite] - want[finite]))) / scale
        if not err <= AGREE:
            return f"differs from the NumPy code by {err:.3g} (relative to the larger magnitude)"
    return None


def _sweep(lib):
    import quatspec

    rng = np.random.default_rng(0)
    count = 0
    for op in INPUTS:
        args = _arguments(op, rng)
        for name in (op, op + "_with_jacobians"):
            fn = getattr(quatspec, name)
            with _native.using(lib):
                got = fn(*args)
            with _native.using(None):
                want = fn(*args)
            got, want = (got, want) if isinstance(want, tuple) else ((got,), (want,))
            for i, (g, w) in enumerate(zip(got, want)):
                why = _disagreement(g, w)
                if why is not None:
                    return f"{name} (result {i}): {why} (a -ffast-math build?)", count
            count += 1
    return None, count


def _kernel_checks(lib):
    import quatspec

    one = np.float64(len(sys.argv) > 0)
    with _native.using(lib):
        got = quatspec.multiply([one, 0.0, 0.0, 0.0], [TINY, -TINY, 0.0, 0.0])
        if _bits(got) != _bits([TINY, -TINY, 0.0, 0.0]):
            return f"a subnormal does not survive a product with 1 (got {got.tolist()}): subnormals are flushed"
        got = quatspec.multiply([np.nan, 0.0, 0.0, 0.0], [one, 0.0, 0.0, 0.0])
        if not np.isnan(got).all():
            return f"NaN does not propagate through multiply (got {got.tolist()}): built with -ffinite-math-only?"
        q = np.array([[0.1, 0.2, 0.3, 0.4], [0.7, -0.3, 0.11, 0.9], [1.3, 1e-3, -2.7, 0.3]])
        vec = quatspec.multiply(q, q * [1.0, -1.0, -1.0, -1.0])[:, 1:]
        if np.any(vec != 0.0):
            return (
                "q (x) q* has a nonzero vector part: the C was compiled with floating-point contraction (FMA),"
                " from a quatspec.c without its contraction pragmas or by clang -ffp-contract=fast on AArch64"
            )
    return None


def selftest(path):
    """(passed, reason) for the library at ``path``; loads it into this process."""
    one = np.float64(len(sys.argv) > 0)
    if not _subnormals_kept(one):
        return False, "the check cannot run: this process flushes subnormals to zero before loading anything"
    lib, why = _native._open(path)
    if lib is None:
        return False, why
    if not _subnormals_kept(one):
        return False, (
            "loading it switches the process to flush-to-zero (5e-324 * 1.0 == 0.0 afterwards):"
            " it was linked with -ffast-math; rebuild it without"
        )
    with _native.using(lib):
        if _native.library() is not lib:
            return False, "the check cannot run: QUATSPEC_PURE_NUMPY is set in the checking process"
    why = _kernel_checks(lib)
    if why is not None:
        return False, why
    why, count = _sweep(lib)
    if why is not None:
        return False, why
    return True, f"self-test passed (subnormals and NaN kept, q (x) q* exact, {count} functions agree with NumPy)"


def main(path):
    try:
        passed, reason = selftest(path)
    except Exception as exc:  # any failure of the library is a verdict, not a crash
        passed, reason = False, f"its self-test raised {type(exc).__name__}: {exc}"
    print(json.dumps({"passed": passed, "reason": reason}))
    return 0
