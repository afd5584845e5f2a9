"""Building blocks with removable singularities, written once and shared by the entries.

Each block switches to a series in a squared quantity below a threshold where the series,
truncated as here, is exact to well below double rounding, *including its first and second
derivatives* (so Jacobians and Hessians stay exact), and feeds the other branch a safe
argument so that it stays finite everywhere.
"""
from __future__ import annotations

from math import factorial

import sympy as sp

from .core import E1, Norm, all_zero, dot, guard, let, log1p, quat, where


def horner(x, coeffs):
    """sum_k coeffs[k] * x**k, in Horner form (kept as written by SymPy)."""
    acc = sp.Rational(coeffs[-1])
    for c in reversed(coeffs[:-1]):
        acc = sp.Rational(c) + x * acc
    return acc


# sin(s)/s and cos(s) as series in s^2, used for s^2 < EXP_SERIES_BELOW.  Nine terms: the
# first omitted term is below 3e-23 relative there, and so are its first two derivatives
# in s^2, which keeps Hessians exact; just above the threshold the closed forms lose at
# most ~eps/s^2 = 10 eps to cancellation in second derivatives.
EXP_SERIES_BELOW = sp.Rational(1, 10)
SINC_COEFFS = [sp.Rational((-1) ** k, factorial(2 * k + 1)) for k in range(9)]
COS_COEFFS = [sp.Rational((-1) ** k, factorial(2 * k)) for k in range(9)]

# atan(t)/t as a series in t^2 = |v|^2/w^2, used where every |v_i| < LOG_SERIES_RATIO * w
# (so t^2 < 1.9e-3).  Eight terms: the first omitted term is below 1e-23, its second
# derivative below 2 eps relative to the coefficient it perturbs.
LOG_SERIES_RATIO = sp.Rational(1, 40)
ATAN_COEFFS = [sp.Rational((-1) ** k, 2 * k + 1) for k in range(8)]


def exp_pure(v):
    """exp of the pure quaternion (0, v): (cos|v|, v sin|v|/|v|); exact as v -> 0."""
    v = let(v)
    s2 = let(dot(v, v))
    small = s2 < EXP_SERIES_BELOW  # an underflowed s2 = 0 correctly picks the series
    s = let(Norm(*guard(v, sp.Not(small), E1)))
    c = let(where(small, horner(-s2, COS_COEFFS), sp.cos(s)))
    k = let(where(small, horner(-s2, SINC_COEFFS), sp.sin(s) / s))
    return quat(c, let(k * v))


def atan2_over_norm(v, w):
    """f = atan2(|v|, w) / |v|, so that v * f is the log's vector part.

    Series in t^2 = |v|^2/w^2 when w > 0 dominates v (exact at v = 0, f = 1/w); elsewhere
    the closed form with hypot-scaled |v| (accurate down to subnormal |v|).  Genuinely
    singular at v = 0 with w <= 0 (returns a finite placeholder there; callers override).
    """
    c = LOG_SERIES_RATIO
    small = sp.And(w > 0, *[sp.Abs(vi) < c * w for vi in v])
    w_safe = let(guard(w, small, 1))
    ratios = [let(vi / w_safe) for vi in v]  # named, so SymPy cannot fold them into v^2/w^2
    t2 = let(sum((r**2 for r in ratios), sp.Integer(0)))  # scaled: no underflow for tiny w
    f_series = horner(-t2, ATAN_COEFFS) / w_safe
    s = let(Norm(*guard(v, sp.And(sp.Not(small), sp.Not(all_zero(*v))), E1)))
    return let(where(small, f_series, sp.atan2(s, w) / s))


def log_norm(q):
    """ln|q|, with log1p near |q| = 1 so that it stays accurate when it is tiny."""
    w = q[0]
    n2 = dot(q, q)
    near = sp.And(n2 > sp.Rational(1, 2), n2 < 2)
    # (w-1)(w+1) is exact to rounding for w near 1, unlike w*w - 1
    arg = (w - 1) * (w + 1) + dot(q[1:], q[1:])
    return let(where(near, log1p(guard(arg, near, 0)) / 2, sp.log(Norm(*q))))


def log_general(q):
    """Seed eq. 11 with atan2(|v|, w) for arccos(w/|q|): angle in [0, pi].

    At v = 0 with w < 0 (the negative real axis) the seed formula is 0/0; we return
    (ln|w|, pi, 0, 0) so that exp(log(q)) = q still holds.
    """
    q = let(q)
    v = sp.Matrix(q[1:])
    w = q[0]
    f = atan2_over_norm(v, w)
    neg_real = sp.And(w < 0, all_zero(*v))
    vec = let(where(neg_real, sp.pi * E1, f * v))
    return quat(log_norm(q), vec)


def exp_general(q):
    """Seed eq. 10: exp(w) (cos|v|, v sin|v|/|v|)."""
    q = let(q)
    return let(sp.exp(q[0]) * exp_pure(sp.Matrix(q[1:])))
