"""conformance.ieee: the IEEE 754 double rules the oracle evaluates the spec in (R1-R10),
each checked against the double arithmetic of this machine (Python floats are IEEE
doubles) where that can express it."""

import math

import mpmath
import pytest

from conformance import ieee
from conformance.ieee import R

M = ieee.MATH


def f(x):
    return float(x)


def sign_bit(x):
    return math.copysign(1.0, f(x)) < 0


@pytest.mark.parametrize("a, b", [(0.0, 0.0), (0.0, -0.0), (-0.0, 0.0), (-0.0, -0.0), (1.5, -1.5), (-2.0, 2.0)])
def test_r1_signed_zero_of_sums_and_products(a, b):
    assert sign_bit(R.of(a) + R.of(b)) == sign_bit(a + b)
    assert sign_bit(R.of(a) * R.of(0.0)) == sign_bit(a * 0.0)
    assert sign_bit(-R.of(a)) == sign_bit(-a)
    assert not sign_bit(abs(R.of(-0.0)))
    assert (R.of(-0.0) == R.of(0.0)) and not (R.of(-0.0) < R.of(0.0))


@pytest.mark.parametrize("x", [1.0, -3.0, 0.0, -0.0, math.nan])
@pytest.mark.parametrize("z", [0.0, -0.0])
def test_r2_division_by_zero(x, z):
    got = f(R.of(x) / R.of(z))
    if x == 0 or math.isnan(x):
        assert math.isnan(got)
    else:
        assert got == math.copysign(math.inf, x) * math.copysign(1.0, z)


def test_r2_division_by_infinity_is_a_signed_zero():
    assert f(R.of(3.0) / R.of(-math.inf)) == 0.0 and sign_bit(R.of(3.0) / R.of(-math.inf))


def test_r3_overflow_to_infinity_and_its_consequences():
    big = R.of(1e300)
    assert f(big * big) == math.inf
    assert math.isnan(f(big * big - big * big))  # inf - inf, as in C
    assert math.isnan(f(M.exp(R.of(710.0)) * R.of(0.0)))
    assert f(R.of(1.7976931348623157e308) * R.of(1.0)) == 1.7976931348623157e308  # DBL_MAX stays


def test_r10_gradual_underflow_rounds_to_multiples_of_2_to_the_minus_1074():
    assert f(R.of(5e-324) / R.of(40.0)) == 0.0  # below half the smallest subnormal
    assert f(R.of(5e-324) * R.of(1.5)) == 1e-323  # 1.5 ulp rounds to even: 2 ulp
    assert f(R.of(2.0**-1074) * R.of(2.5)) == 2.0**-1073  # 2.5 ulp: ties to even
    x = R.of(1e-310) / R.of(3.0)
    assert f(x) == 1e-310 / 3.0


def test_mode_without_ieee_range_keeps_mpmath_exponents():
    ieee.MODE.ieee_overflow = False
    try:
        big = R.of(1e300)
        assert mpmath.isfinite((big * big).v)
    finally:
        ieee.MODE.ieee_overflow = True


def test_r4_nan_propagates_and_compares_false():
    n = R.of(math.nan)
    for y in (n + R.of(1.0), n * R.of(0.0), M.sqrt(n), M.log(n), M.exp(n), M.sin(n), M.atan2(n, R.of(1.0))):
        assert math.isnan(f(y))
    assert not (n < R.of(1.0)) and not (n >= R.of(1.0)) and n != n


def test_r5_hypot_infinity_beats_nan():
    assert f(ieee.hypot(R.of(math.inf), R.of(math.nan))) == math.inf
    assert math.isnan(f(ieee.hypot(R.of(1.0), R.of(math.nan))))
    assert f(ieee.hypot(R.of(1e300), R.of(1e300))) == math.hypot(1e300, 1e300)  # no internal overflow


def test_r6_sqrt_and_log_domains():
    assert sign_bit(ieee.sqrt(R.of(-0.0))) and f(ieee.sqrt(R.of(-0.0))) == 0.0
    assert math.isnan(f(ieee.sqrt(R.of(-1.0))))
    assert f(M.log(R.of(0.0))) == -math.inf and math.isnan(f(M.log(R.of(-1.0))))
    assert f(M.log1p(R.of(-1.0))) == -math.inf and math.isnan(f(M.log1p(R.of(-2.0))))


def test_r7_exp_limits():
    assert f(M.exp(R.of(math.inf))) == math.inf
    assert f(M.exp(R.of(-math.inf))) == 0.0 and f(M.exp(R.of(-20000.0))) == 0.0
    assert f(M.exp(R.of(20000.0))) == math.inf


def test_r8_sin_cos_of_infinity_and_signed_zero():
    assert math.isnan(f(M.sin(R.of(math.inf)))) and math.isnan(f(M.cos(R.of(-math.inf))))
    assert sign_bit(M.sin(R.of(-0.0)))


@pytest.mark.parametrize(
    "y, x",
    [(0.0, 0.0), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0), (0.0, 2.0), (-0.0, -2.0), (1.0, 0.0), (-1.0, -0.0)]
    + [(math.inf, math.inf), (-math.inf, -math.inf), (math.inf, 1.0), (1.0, math.inf), (-1.0, -math.inf)],
)
def test_r9_atan2_as_c99_annex_f(y, x):
    got = f(M.atan2(R.of(y), R.of(x)))
    want = math.atan2(y, x)
    assert got == want and sign_bit(M.atan2(R.of(y), R.of(x))) == (math.copysign(1.0, want) < 0)


def test_powers_are_repeated_products_only():
    assert f(R.of(3.0) ** 3) == 27.0
    with pytest.raises(TypeError):
        R.of(2.0) ** 0.5
