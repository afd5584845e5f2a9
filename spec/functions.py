"""Building blocks with removable singularities, written once and shared by the entries.

Each block switches to a series in a squared quantity below a threshold where the series,
truncated as here, is exact to well below rounding, *including its first and second
derivatives* (so Jacobians and Hessians stay exact), and feeds the other branch a safe
argument so that it stays finite everywhere.  Series lengths follow from the format being
built (see :func:`series`); the thresholds are set by the closed forms' cancellation in
second derivatives (~eps/s^2) and are the same for every format.
"""

from __future__ import annotations

import math
from math import factorial

import sympy as sp

from .vocabulary import (
    E1,
    all_zero,
    assume,
    current_build,
    dot,
    finite,
    guard,
    let,
    log1p,
    magnitude,
    not_nan,
    ordinary_exponent,
    pow2_rescale,
    quat,
    where,
)


def horner(x, coeffs):
    """sum_k coeffs[k] * x**k, in Horner form (kept as written by SymPy)."""
    acc = sp.Rational(coeffs[-1])
    for c in reversed(coeffs[:-1]):
        acc = sp.Rational(c) + x * acc
    return acc


def series(coeff, x_max):
    """The coefficients c_0..c_{n-1} of a power series sum c_k x^k for |x| <= x_max, with
    n the smallest length for which the first omitted term is negligible for the format
    being built: its value and first derivative below eps/1024 and its second derivative
    below 2 eps, each relative to the series' own (c_0, c_1, 2 c_2).  For float64 that is 8
    terms of sin(s)/s below s^2 = 0.1 and 8 of atan(t)/t below t^2 = 3/1600."""
    eps = current_build().fmt.eps
    c = [sp.Rational(coeff(k)) for k in range(3)]
    n = 3
    while True:
        cn = abs(sp.Rational(coeff(n)))
        x = sp.Rational(x_max)
        if (
            cn * x**n <= eps / 1024 * abs(c[0])
            and n * cn * x ** (n - 1) <= eps / 1024 * abs(c[1])
            and n * (n - 1) * cn * x ** (n - 2) <= 2 * eps * 2 * abs(c[2])
        ):
            return [sp.Rational(coeff(k)) for k in range(n)]
        n += 1


# sin(s)/s as a series in s^2 (coefficients of powers of -s^2: the alternating sign
# comes from the argument), used for s^2 < EXP_SERIES_BELOW: just above it the closed forms
# lose at most ~eps/s^2 = 10 eps to cancellation in second derivatives.
EXP_SERIES_BELOW = sp.Rational(1, 10)


def _sinc_coeff(k):
    return sp.Rational(1, factorial(2 * k + 1))


# atan(t)/t as a series in t^2 = |v|^2/w^2, used where every |v_i| < LOG_SERIES_RATIO * w
# (so t^2 < 3/1600).
LOG_SERIES_RATIO = sp.Rational(1, 40)
LOG_SERIES_T2 = 3 * LOG_SERIES_RATIO**2


def _atan_coeff(k):
    return sp.Rational(1, 2 * k + 1)


# exp(x) and log1p(x) by their series for |x| below TINY_ARGUMENT in the ordinary build:
# ln|q| of a unit quaternion is ~1e-16 and the w of a pure quaternion 0, where a libm call
# would cost more than the rest of the formula; the series' lengths follow from the format.
TINY_ARGUMENT = sp.Rational(1, 2**20)


def exp_of(x):
    """e^x (series for tiny |x| in the ordinary build: exact, with exact derivatives)."""
    if current_build().range == "full":
        return sp.exp(x)
    x = let(x)
    tiny = sp.Abs(x) < TINY_ARGUMENT
    return where(
        tiny,
        horner(x, series(lambda k: sp.Rational(1, factorial(k)), TINY_ARGUMENT)),
        sp.exp(x),
        why="tiny argument: series",
    )


def log1p_of(x):
    """log(1 + x) (series for tiny |x| in the ordinary build, as exp_of)."""
    if current_build().range == "full":
        return log1p(x)
    x = let(x)
    tiny = sp.Abs(x) < TINY_ARGUMENT
    return where(
        tiny,
        x * horner(-x, series(lambda k: sp.Rational(1, k + 1), TINY_ARGUMENT)),
        log1p(x),
        why="tiny argument: series",
    )


def angle(y, x, x_nonnegative=False, inverse_y=None):
    """atan2(y, x) for y >= 0 (an angle in [0, pi]).  In the ordinary build through atan of
    a ratio in [-1, 1] on the side of |x| >= y, pi/2 - atan(x/y) on the other: the same
    angle, where a libm's atan2 costs twice its atan and the ratio and its derivatives stay
    bounded (the ordinary range has finite inputs).  ``x_nonnegative``: the caller knows
    x >= 0 (or x = -0.0 with y > 0, which takes the steep side), so the side beyond pi/2
    is never taken and is not written.  ``inverse_y``: 1/y, which the caller forms for its
    own use; both ratios are then products, y (1/x) and x (1/y), whose divisions need not
    wait for y (often a square root just formed) and leave the path into atan (the
    rounding of one more product: 1/2 ulp of the ratio).  It replaces the guarded 1/y of
    the steep side, so it must be finite everywhere, on the side of |x| >= y too, which
    NumPy and CasADi evaluate as well: a y the caller keeps nonzero (slerp's |v|, 1 on its
    series side)."""
    if current_build().range == "full":
        return sp.atan2(y, x)
    by_x = sp.Abs(x) >= y
    x_safe = guard(x, sp.And(by_x, sp.Not(sp.Eq(x, 0))), 1)
    y_safe = guard(y, sp.Not(by_x), 1)
    fmt = current_build().fmt
    near_x = let(
        sp.atan(y / x_safe if inverse_y is None else y * let(1 / x_safe, "inverse_x")), "atan_y_over_x"
    )  # in [-pi/4, pi/4]
    # pi + t and pi/2 - t with the constant split in two (hi + (lo + t)), as libm's atan2 does:
    # rounded pi alone is off by 0.55 eps, which near 180 deg is the whole error budget of log
    pi_hi, pi_lo = fmt.split(sp.pi)
    half_hi, half_lo = fmt.split(sp.pi / 2)
    if x_nonnegative:
        side = near_x
    else:
        beyond = pi_hi + let(pi_lo + near_x, "beyond_lo")
        side = where(x >= 0, near_x, beyond, why="x < 0: the angle beyond pi/2")
    steep = half_hi + let(half_lo - sp.atan(x / y_safe if inverse_y is None else x * inverse_y), "steep_lo")
    return where(by_x, side, steep, why="|x| >= y: atan of y/x")


def exp_pure(v):
    """exp of the pure quaternion (0, v): (cos|v|, v sin|v|/|v|); exact as v -> 0."""
    v = let(v)
    s2 = let(dot(v, v), "angle2")
    small = s2 < EXP_SERIES_BELOW  # an underflowed s2 = 0 correctly picks the series
    if current_build().range == "ordinary":
        # |v| from s2 itself: it is in range (assumed), so no second sum of squares
        assume_in_range(s2)
        s = let(sp.sqrt(guard(s2, sp.Not(small), 1)), "angle")
    else:
        s = let(magnitude(*guard(v, sp.Not(small), E1)), "angle")
    k_series, c_series = _series_sinc_cos(s2)
    c = let(where(small, c_series, sp.cos(s), why="small angle: series, exact at 0"), "cos_angle")
    k = let(where(small, k_series, sp.sin(s) / s), "sinc_angle")
    return quat(c, let(k * v))


def _series_sinc_cos(y):
    """(sin(a)/a, cos(a)) for a^2 = y below EXP_SERIES_BELOW: sin(a)/a by its series, and
    cos(a) = sqrt(1 - y (sin(a)/a)^2) from it (a < pi/2 there, so cos a > 0.9): one series
    instead of two, with no cancellation (1 - y k^2 > 0.9) in it or its derivatives."""
    k = let(horner(-y, series(_sinc_coeff, EXP_SERIES_BELOW)), "sinc_series")
    return k, sp.sqrt(1 - y * k * k)


def assume_in_range(n2):
    """In the ordinary build: assume the squared magnitude n2 is at most 2^(2L) (its square
    root, and what is formed from it, then neither overflows nor needs rescaling)."""
    assume(n2 <= sp.Integer(2) ** (2 * ordinary_exponent(current_build().fmt)))


def scaled_vector(v, usable):
    """(w, s, c) for the closed-form side of a log-like formula: w = c v_g for the safe
    argument v_g = guard(v, usable, E1) and c an exact power of two bringing it near 1 (1 in
    the ordinary build), and s = |w| (so |v| = s / c and w / s is the direction of v).
    Formed from 2^k v so that neither the direction nor its derivatives under- or overflow
    for |v| near 1e-300; the rescaling is decided on the guarded value, so where ``usable``
    fails it costs nothing (and the ordinary build's range assumption holds there)."""
    v_g = guard(v, usable, E1)
    # the ordinary build's magnitude assumes |v_g|^2 in range: no rescaling needed there
    c = pow2_rescale(list(v_g)) if current_build().range == "full" else sp.Integer(1)
    v_safe = let(c * v_g)
    return v_safe, let(magnitude(*v_safe)), c


def log_vector(v, w):
    """v atan2(|v|, w) / |v|: the vector part of log((w, v)), angle atan2(|v|, w) in [0, pi].

    Series in t^2 = |v|^2/w^2 when w > 0 dominates v (exact at v = 0: v / w); elsewhere
    atan2(|v|, w) times the unit vector v/|v| (see :func:`scaled_vector`).  At v = 0 with
    w >= 0 it is 0 (the log of a non-negative real), although the negative real axis is
    genuinely singular there (callers override with their own convention); at v = 0 with a
    NaN w it is (w, w, w): the NaN reaches every component by itself, not as NaN * 0 (the
    closed form on its safe argument E1), which CasADi folds to 0 when it builds the graph.
    """
    small, ratios, t2, _ = _log_series_domain(v, w)
    series_side = horner(-t2, series(_atan_coeff, LOG_SERIES_T2)) * sp.Matrix(ratios)  # v atan(|v|/w)/|v|
    v_zero = all_zero(*v)
    zero = sp.And(v_zero, w >= 0)
    v_safe, s, c = scaled_vector(v, sp.And(sp.Not(small), sp.Not(v_zero)))
    closed = along(angle(s / c, w), v_safe, s)
    return let(
        where(
            small,
            series_side,
            where(
                zero,
                sp.zeros(3, 1),
                where(sp.Or(sp.Not(v_zero), not_nan(w)), closed, sp.Matrix([w, w, w]), why="v = 0, w NaN"),
                why="v = 0: log of a real",
            ),
            why="w dominates v: atan series",
        )
    )


def along(length, v_safe, s):
    """length * v_safe / s.  In the ordinary build as (length / s) v_safe, one division for
    the three components (|v_safe|^2 is in range there); in the full build as length times
    the unit vector v_safe / s, whose derivatives stay of order c / s = 1/|v| whatever the
    rescaling c, where (length / s)' ~ 1/s^2 times c would overflow for |v| ~ 1e-300."""
    if current_build().range == "ordinary":
        return let(length / s) * v_safe
    return length * let(v_safe / s)


def _log_series_domain(v, w):
    """Where the atan series applies (w > 0 and every |v_i| < w/40, tested as 40|v_i| < w so
    that it does not underflow for subnormal w), its variables v/w and |v/w|^2, and w
    there (1 elsewhere)."""
    small = sp.And(w > 0, *[sp.Abs(vi) / LOG_SERIES_RATIO < w for vi in v])
    w_safe = let(guard(w, small, 1))
    ratios = [let(vi / w_safe) for vi in v]  # named, so SymPy cannot fold them into v^2/w^2
    t2 = let(sum((r**2 for r in ratios), sp.Integer(0)))  # scaled: no underflow for tiny w
    return small, ratios, t2, w_safe


def log_norm(q):
    """ln|q|, with log1p near |q| = 1 so that it stays accurate when it is tiny."""
    w = q[0]
    n2 = let(dot(q, q))
    # (w-1)(w+1) is exact to rounding for w near 1, unlike w*w - 1
    return half_log_of_square(n2, (w - 1) * (w + 1) + dot(q[1:], q[1:]), q)


def half_log_of_square(n2, arg, q=None):
    """ln sqrt(n2) for a squared magnitude n2 the caller has formed, through log1p(arg) near
    n2 = 1, where arg is n2 - 1 formed without cancelling (:func:`log_norm`).  The full
    build takes the magnitude of q itself (rescaled: n2 may over- or underflow there)."""
    near = sp.And(n2 > sp.Rational(1, 2), n2 < 2)
    if current_build().range == "ordinary":
        far = sp.log(guard(n2, sp.Not(near), 1)) / 2  # n2 in range (assumed below)
        assume_in_range(n2)
        assume(n2 >= 1 / sp.Integer(2) ** (2 * ordinary_exponent(current_build().fmt)))
    else:
        far = sp.log(magnitude(*q))
    return let(where(near, log1p_of(guard(arg, near, 0)) / 2, far, why="|q| near 1: log1p keeps ln|q| exact"))


def log_general(q):
    """Seed eq. 11 with atan2(|v|, w) for arccos(w/|q|): angle in [0, pi].

    At v = 0 with w < 0 (the negative real axis) the seed formula is 0/0; we return
    (ln|w|, pi, 0, 0) so that exp(log(q)) = q still holds.
    """
    q = let(q)
    v = sp.Matrix(q[1:])
    w = q[0]
    neg_real = sp.And(w < 0, all_zero(*v))
    vec = let(where(neg_real, sp.pi * E1, log_vector(v, w), why="negative real axis: angle pi about x"))
    return quat(log_norm(q), vec)


def _sinc_cos_of_square(y):
    """(sin(a)/a, cos(a)) for a = sqrt(y) >= 0, smooth in y >= 0 (series below the threshold)."""
    small = y < EXP_SERIES_BELOW
    a = let(sp.sqrt(guard(y, sp.Not(small), 1)))
    k_series, c_series = _series_sinc_cos(y)
    sinc = let(where(small, k_series, sp.sin(a) / a, why="small angle: series, exact at 0"))
    cos = let(where(small, c_series, sp.cos(a)))
    return sinc, cos


def finite_nonzero(q):
    """Every component finite and not all zero: where ln|q| and the direction of q exist."""
    return sp.And(*[finite(x) for x in q], sp.Not(all_zero(*q)))


def _series_power(t2, t):
    """The atan series side of a power q^t, in t2 = |v/w|^2 only: g = atan(|v/w|)/|v/w|
    (so theta = |v/w| g) and sinc(t theta), cos(t theta) from (t theta)^2 = t^2 g^2 t2."""
    g = let(horner(-t2, series(_atan_coeff, LOG_SERIES_T2)))
    sinc, cos_small = _sinc_cos_of_square(let(t**2 * g**2 * t2))
    return g, sinc, cos_small


def _polar_power(q, t):
    """The parts of q^t = |q|^t (cos t theta, u sin t theta) (seed eq. 12) that
    :func:`power_general` composes, in this order of naming."""
    w, v = q[0], sp.Matrix(q[1:])
    small, ratios, t2, _ = _log_series_domain(v, w)
    g, sinc, cos_small = _series_power(t2, t)
    # closed form: theta = atan2(|v|, w), u = v/|v| (as log_vector)
    zero = all_zero(*v)
    v_safe, s, c = scaled_vector(v, sp.And(sp.Not(small), sp.Not(zero)))
    # v = 0 off the series side: the negative real axis (pi, about x, as log) or w = 0, tiny w
    theta = let(where(zero, where(w < 0, sp.pi, 0), angle(s / c, w), why="v = 0: a real q"))
    cos_part = where(small, cos_small, sp.cos(t * theta), why="w dominates v: atan series")
    return small, ratios, g, sinc, v_safe, s, theta, cos_part


def power_general(q, t):
    """q^t = exp(t log q) (seed eq. 12) in polar form |q|^t (cos t theta, u sin t theta).

    Composing exp with log would differentiate |t log_v(q)| again, which cancels badly near
    the negative real axis; the polar form keeps theta and the unit axis u apart.  Series
    where w > 0 dominates v (as log_vector); the negative real axis uses axis x (as log).
    q^0 is the identity for every q, as IEEE pow(x, 0) = 1: the polar form gives it wherever
    ln|q| exists, and q = 0, infinite or NaN components get it explicitly.
    """
    q = let(q)
    small, ratios, g, sinc, v_safe, s, theta, cos_part = _polar_power(q, t)
    vec = where(small, (t * g * sinc) * sp.Matrix(ratios), along(sp.sin(t * theta), v_safe, s))
    mag = let(exp_of(t * log_norm(q)))
    general = let(mag * quat(cos_part, vec))
    if current_build().range == "ordinary":
        return general  # q finite and nonzero there (log_norm's range assumption)
    q0 = sp.And(sp.Eq(t, 0), sp.Not(finite_nonzero(q)))
    return let(where(q0, quat(1, sp.zeros(3, 1)), general, why="q^0 = 1 where ln|q| does not exist"))


def power_coefficients_of_squares(w, v2, n2, t, large=sp.false):
    """(|q|^t, cos t theta, sin(t theta)/|v|) for q = (w, v) known through w >= 0, v2 = |v|^2
    and n2 = |q|^2, each formed by the caller, where q^t = |q|^t (cos t theta, v sin(t
    theta)/|v|) (seed eq. 12): the coefficients of a power whose axis the caller does not
    need (slerp_shortest's two-term form).  Ordinary build only: n2 is assumed in range
    (and bounds v2 off the series side), and with w >= 0 and q != 0 the angle is in
    [0, pi/2] and v != 0 off the series side, so no test for a real q and no side beyond
    pi/2 is written.  ``large``: a condition the caller has branched on that puts v2 off
    the series side; it is the series test's first conjunct, so compilers thread the
    branch the caller took into it (gcc and clang do: 2 to 5 instructions a call).
    The series side is v2 < LOG_SERIES_T2 w^2, the bound the atan series' length is chosen
    for (power_general's 40 |v_i| < w implies it), where the last coefficient is
    t g sinc(t theta) / w, exact as v -> 0 where it tends to t / w; off it sin(t theta)
    (1/|v|), the reciprocal formed while the libm calls run; |q|^t is :func:`power_of_square`."""
    if current_build().range == "full":
        raise ValueError("power_coefficients_of_squares: relies on the ordinary build's range assumptions")
    small = sp.And(sp.Not(large), w > 0, v2 < LOG_SERIES_T2 * w * w)
    w_small = let(guard(w, small, 1))
    t2 = let(v2 / w_small / w_small)
    g, sinc, cos_small = _series_power(t2, t)
    # no range assumption of its own: off the series side v2 >= (3/1600) w^2, and with
    # w^2 + v2 = n2 that is v2 > n2 / 535, so n2's range (assumed for ln|q|) bounds v2 to
    # within 2^-10 of it, where neither sqrt(v2) nor a division by it under- or overflows
    s = let(sp.sqrt(let(guard(v2, sp.Not(small), 1))))
    inverse_s = let(1 / s)
    theta = let(angle(s, w, x_nonnegative=True, inverse_y=inverse_s))
    cos_part = where(small, cos_small, sp.cos(t * theta), why="w dominates v: atan series")
    k = where(small, (t * g * sinc) / w_small, sp.sin(t * theta) * inverse_s)
    return let(power_of_square(n2, t)), let(cos_part), let(k)


def power_of_square(n2, t):
    """n2^(t/2), the |q|^t of a squared magnitude n2 the caller has formed (ordinary build).

    Near n2 = 1, where the inputs of unit quaternions put it, the binomial series
    1 + h d + C(h, 2) d^2 + C(h, 3) d^3 in d = n2 - 1 (h = t/2) for |d| and |t d| below
    delta = 2^-(p/2 + 2) (2^-28 for float64): each factor (h - k) d of the first omitted
    term C(h, 4) d^4 is then below (k + 1) delta, so that term is below delta^4 of the
    value, its first derivatives below 4 delta^3 of theirs and its second below 6 delta^2
    = 3/8 eps of theirs (the criteria of :func:`series`), and no libm call is needed.
    Elsewhere exp(t ln sqrt(n2)), ln sqrt(n2) by log1p(d) / 2 near 1."""
    if current_build().range == "full":
        raise ValueError("power_of_square: relies on the ordinary build's range assumption on n2")
    d = let(n2 - 1)
    delta = sp.Rational(1, 2 ** (current_build().fmt.p // 2 + 2))
    near = sp.And(sp.Abs(d) < delta, sp.Abs(t * d) < delta)
    h = t / 2
    binomial = 1 + h * d * (1 + (h - 1) * d / 2 * (1 + (h - 2) * d / 3))
    return where(near, binomial, exp_of(t * half_log_of_square(n2, d)), why="|q|^2 near 1: binomial series")


def exp_general(q):
    """Seed eq. 10: exp(w) (cos|v|, v sin|v|/|v|)."""
    q = let(q)
    return let(exp_of(q[0]) * exp_pure(sp.Matrix(q[1:])))


def near_sign_change(q, p, margin, zero=False):
    """0 < |q . p| <= margin |q| |p| (or = 0 as well with ``zero``): the sign of the dot
    product, on which shortest-path and attitude conventions branch, is within ``margin``
    (relative) of changing, so rounding of that size decides it."""
    nq, np_ = math.hypot(*q), math.hypot(*p)
    d = abs(sum(a * b for a, b in zip(q, p)))
    return 0 < nq * np_ < math.inf and (zero or d > 0) and d <= margin * nq * np_
