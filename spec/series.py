"""Series for the removable singularities of the tangent-space (Lie) Jacobians.

The coefficients of I + alpha [r]x + beta [r]x^2 (spec/tangent.py) are even functions of
theta = |r| with a removable singularity at 0: (1 - cos t)/t^2, (t - sin t)/t^3 and
(1 - (t/2) cot(t/2))/t^2.  Each is a power series in x = theta^2, used below
TANGENT_SERIES_BELOW; the number of terms is chosen (``coefficients``) so that the first
omitted term and its first two derivatives in x are below TRUNCATION relative to the kept
ones there, far below double rounding, so values, Jacobians and Hessians stay exact.  Above
the threshold the closed forms cancel by at most a factor ~12 (at theta = 1), i.e. they lose
about one eps against the unit-size Jacobian entries.
"""

from __future__ import annotations

from collections.abc import Callable
from math import factorial

import sympy as sp

# x = theta^2 below this uses the series (theta < 1 rad)
TANGENT_SERIES_BELOW = sp.Integer(1)
TRUNCATION = sp.Rational(1, 10**22)


def coefficients(term: Callable[[int], sp.Rational], below=TANGENT_SERIES_BELOW) -> list:
    """[term(0), term(1), ...] up to the first k at which the omitted term c_k x^k and its
    first two x-derivatives, at x = ``below``, fall under TRUNCATION times the (nonzero)
    value of the series' own term of the same order: sum_{k<n} term(k) x^k is then exact
    to far below rounding, in value and in its first two derivatives."""
    kept = [sp.Rational(term(0)), sp.Rational(term(1)), sp.Rational(term(2))]
    while True:
        k = len(kept)
        c = sp.Rational(term(k))
        worst = max(
            abs(c) * sp.ff(k, j) * below ** (k - j) / (abs(kept[j]) * factorial(j)) for j in range(3)
        )  # |d^j/dx^j c x^k| against the series' own j-th Taylor term
        if worst < TRUNCATION:
            return kept
        kept.append(c)


def series(x, coeffs):
    """sum_k coeffs[k] x^k in Horner form."""
    acc = coeffs[-1]
    for c in reversed(coeffs[:-1]):
        acc = c + x * acc
    return acc


# (1 - cos t)/t^2 = sum_k (-x)^k / (2k+2)!
ONE_MINUS_COS = coefficients(lambda k: sp.Rational((-1) ** k, factorial(2 * k + 2)))
# (t - sin t)/t^3 = sum_k (-x)^k / (2k+3)!
T_MINUS_SIN = coefficients(lambda k: sp.Rational((-1) ** k, factorial(2 * k + 3)))
# (1 - (t/2) cot(t/2))/t^2 = sum_{n>=1} |B_2n| x^(n-1) / (2n)!  (converges for t < 2 pi)
HALF_COT = coefficients(lambda k: abs(sp.bernoulli(2 * k + 2)) / factorial(2 * k + 2))
