"""Building blocks with removable singularities, written once and shared by the entries.

Each block switches to a series in a squared quantity below a threshold where the series,
truncated as here, is exact to well below double rounding, *including its first and second
derivatives* (so Jacobians and Hessians stay exact), and feeds the other branch a safe
argument so that it stays finite everywhere.
"""

from __future__ import annotations

from math import factorial

import sympy as sp

from .core import E1, Norm, all_zero, dot, guard, let, log1p, pow2_rescale, quat, where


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
# (coefficients of powers of -s^2: the alternating sign comes from the argument)
SINC_COEFFS = [sp.Rational(1, factorial(2 * k + 1)) for k in range(9)]
COS_COEFFS = [sp.Rational(1, factorial(2 * k)) for k in range(9)]

# atan(t)/t as a series in t^2 = |v|^2/w^2, used where every |v_i| < LOG_SERIES_RATIO * w
# (so t^2 < 1.9e-3).  Eight terms: the first omitted term is below 1e-23, its second
# derivative below 2 eps relative to the coefficient it perturbs.
LOG_SERIES_RATIO = sp.Rational(1, 40)
ATAN_COEFFS = [sp.Rational(1, 2 * k + 1) for k in range(8)]  # of powers of -t^2


def exp_pure(v):
    """exp of the pure quaternion (0, v): (cos|v|, v sin|v|/|v|); exact as v -> 0."""
    v = let(v)
    s2 = let(dot(v, v))
    small = s2 < EXP_SERIES_BELOW  # an underflowed s2 = 0 correctly picks the series
    s = let(Norm(*guard(v, sp.Not(small), E1)))
    c = let(where(small, horner(-s2, COS_COEFFS), sp.cos(s)))
    k = let(where(small, horner(-s2, SINC_COEFFS), sp.sin(s) / s))
    return quat(c, let(k * v))


def log_vector(v, w):
    """v atan2(|v|, w) / |v|: the vector part of log((w, v)), angle atan2(|v|, w) in [0, pi].

    Series in t^2 = |v|^2/w^2 when w > 0 dominates v (exact at v = 0: v / w); elsewhere
    atan2(|v|, w) times the unit vector v/|v|, formed from 2^k v with an exact power of
    two so that neither it nor its derivatives under- or overflow for |v| near 1e-300.
    At v = 0 it is 0 (the log of a positive real, or of 0), although the negative real axis
    is genuinely singular there (callers override with their own convention).
    """
    small, ratios, t2 = _log_series_domain(v, w)
    series = horner(-t2, ATAN_COEFFS) * sp.Matrix(ratios)  # = v atan(|v|/w)/|v|
    c = pow2_rescale(v)
    zero = all_zero(*v)
    v_safe = let(guard(c * v, sp.And(sp.Not(small), sp.Not(zero)), E1))
    s = let(Norm(*v_safe))  # = c |v| when the closed form is taken
    angle = let(sp.atan2(s / c, w))
    return let(where(small, series, where(zero, sp.zeros(3, 1), angle * (v_safe / s))))


def _log_series_domain(v, w):
    """Where the atan series applies (w > 0 and every |v_i| < w/40, tested as 40|v_i| < w so
    that it does not underflow for subnormal w), and its variables v/w and |v/w|^2."""
    small = sp.And(w > 0, *[sp.Abs(vi) / LOG_SERIES_RATIO < w for vi in v])
    w_safe = let(guard(w, small, 1))
    ratios = [let(vi / w_safe) for vi in v]  # named, so SymPy cannot fold them into v^2/w^2
    t2 = let(sum((r**2 for r in ratios), sp.Integer(0)))  # scaled: no underflow for tiny w
    return small, ratios, t2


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
    neg_real = sp.And(w < 0, all_zero(*v))
    vec = let(where(neg_real, sp.pi * E1, log_vector(v, w)))
    return quat(log_norm(q), vec)


def _sinc_cos_of_square(y):
    """(sin(a)/a, cos(a)) for a = sqrt(y) >= 0, smooth in y >= 0 (series below the threshold)."""
    small = y < EXP_SERIES_BELOW
    a = let(sp.sqrt(guard(y, sp.Not(small), 1)))
    sinc = let(where(small, horner(-y, SINC_COEFFS), sp.sin(a) / a))
    cos = let(where(small, horner(-y, COS_COEFFS), sp.cos(a)))
    return sinc, cos


def power_general(q, t):
    """q^t = exp(t log q) (seed eq. 12) in polar form |q|^t (cos t theta, u sin t theta).

    Composing exp with log would differentiate |t log_v(q)| again, which cancels badly near
    the negative real axis; the polar form keeps theta and the unit axis u apart.  Series
    where w > 0 dominates v (as log_vector); the negative real axis uses axis x (as log).
    """
    q = let(q)
    w, v = q[0], sp.Matrix(q[1:])
    # series side: theta = |v/w| g with g = atan(|v/w|)/|v/w|, as functions of |v/w|^2 only
    small, ratios, t2 = _log_series_domain(v, w)
    g = let(horner(-t2, ATAN_COEFFS))
    y = let(t**2 * g**2 * t2)  # (t theta)^2
    sinc, cos_small = _sinc_cos_of_square(y)
    # closed form: theta = atan2(|v|, w), u = v/|v| (from 2^k v, as log_vector)
    c = pow2_rescale(v)
    zero = all_zero(*v)
    v_safe = let(guard(c * v, sp.And(sp.Not(small), sp.Not(zero)), E1))
    s = let(Norm(*v_safe))
    # v = 0 off the series side: the negative real axis (pi, about x, as log) or w = 0, tiny w
    theta = let(where(zero, where(w < 0, sp.pi, 0), sp.atan2(s / c, w)))
    u = let(v_safe / s)
    cos_part = where(small, cos_small, sp.cos(t * theta))
    vec = where(small, (t * g * sinc) * sp.Matrix(ratios), sp.sin(t * theta) * u)
    mag = let(sp.exp(t * log_norm(q)))
    return let(mag * quat(cos_part, vec))


def exp_general(q):
    """Seed eq. 10: exp(w) (cos|v|, v sin|v|/|v|)."""
    q = let(q)
    return let(sp.exp(q[0]) * exp_pure(sp.Matrix(q[1:])))
