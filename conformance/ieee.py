"""IEEE 754 double semantics on top of mpmath: the arithmetic the oracle evaluates in.

conformance.reference prints each spec entry as a Python function and evaluates it on
:class:`R`, an mpmath number (at the oracle's working precision) that follows IEEE 754
(round-to-nearest, as C99 and NumPy) wherever plain mpmath would differ.  The rules, each
one an IEEE 754 rule the generated C and NumPy obey:

  R1 signed zero: every value carries a sign, zeros included.  x + y of two zeros is -0
     only if both are -0; an exact cancellation x - x is +0; a product or quotient that
     is zero has the xor of the operand signs; -(+0) = -0; |-0| = +0.  Comparisons
     ignore the sign of zero (-0 == +0, -0 < 0 is false).
  R2 division by zero: x / +-0 is +-inf with the xor of the signs for x != 0, NaN for
     x = 0 or NaN (mpmath raises); x / +-inf is a signed zero for finite x.
  R3 overflow: a result whose magnitude rounds above DBL_MAX (|x| >= 2^1024 - 2^970) is
     +-inf, as in double arithmetic (mpmath's exponent range is unbounded).  So
     exp(710) * 0 is NaN and (1e300)^2 - (1e300)^2 is inf - inf = NaN, as in C.  Whether
     this ever changes a *representable* result is checked, see below.
  R10 gradual underflow: a result below 2^-1022 in magnitude is rounded to the nearest
     multiple of 2^-1074 (ties to even; zero keeps the sign of the exact value), as
     doubles do; so (5e-324 / 40) is +0 and a test |v| < w / 40 decides as in C.
  R3 and R10 together are "the double exponent range".  Whether they ever change a
  *representable* result is checked (conformance.reference.OVERFLOW_FINDINGS): such
  cases are tagged range-defect in the vector set, as defects of the spec entry.
  R4 NaN: every arithmetic operation and function with a NaN operand is NaN, except
     hypot (R5); comparisons with NaN are false (so where() takes its false side).
  R5 hypot (the spec's Norm): +inf if any argument is +-inf, even when another is NaN;
     otherwise NaN if any is NaN; else sqrt(sum of squares) exactly (never overflows
     internally, as C's hypot).
  R6 sqrt: sqrt(-0) = -0, sqrt(x < 0) = NaN (mpmath would go complex), sqrt(+inf) = inf;
     log(+-0) = -inf, log(x < 0) = NaN; log1p(-1) = -inf, log1p(x < -1) = NaN.
  R7 exp: exp(+inf) = inf, exp(-inf) = +0, exp(x) for x < -1e4 is +0 (below 2^-1075
     even after multiplying by DBL_MAX, so no double result can tell); overflow by R3.
  R8 sin/cos of +-inf are NaN; sin(+-0) = +-0.
  R9 atan2(y, x) follows C99 Annex F: atan2(+-0, +0 or x > 0) = +-0,
     atan2(+-0, -0 or x < 0) = +-pi, atan2(y != 0, +-0) = +-pi/2, atan2(+-inf, +inf) =
     +-pi/4, atan2(+-inf, -inf) = +-3pi/4, atan2(+-inf, finite) = +-pi/2,
     atan2(finite y, +inf) = +-0 (sign of y), atan2(finite y, -inf) = +-pi.

``MODE.ieee_overflow = False`` switches R3 and R10 off (mpmath's unbounded exponent
range), so the oracle can tell whether the double range changed a representable result.
"""

from __future__ import annotations

import math

import mpmath

OVERFLOW = mpmath.mpf(2) ** 1024 - mpmath.mpf(2) ** 970
MIN_NORMAL = mpmath.mpf(2) ** -1022
QUANTUM = mpmath.mpf(2) ** -1074
_NAN = mpmath.mpf("nan")
_INF = mpmath.inf


class Mode:
    ieee_overflow = True  # R3 and R10 on (False: mpmath's unbounded range)
    overflowed = False  # set when R3 or R10 changed a value


MODE = Mode()


def isnan(v):
    return v != v


class R:
    """A real at mpmath's working precision with IEEE 754 signed zeros, infinities and NaN."""

    __slots__ = ("v", "neg")

    def __init__(self, v, neg=None):
        if not isinstance(v, mpmath.mpf):
            v = mpmath.mpf(v)
        # mpmath's raw form (sign, mantissa, exponent, bit count): a nonzero finite v has a
        # mantissa, and 2^(exponent + bits - 1) <= |v| < 2^(exponent + bits), so the range
        # tests are integer comparisons (this constructor runs ~10^6 times per vector file)
        sign, man, exp, bits = v._mpf_
        if man and MODE.ieee_overflow:
            top = exp + bits
            if top > 1024 or (top == 1024 and abs(v) >= OVERFLOW):  # R3
                MODE.overflowed = True
                v = _INF if not sign else -_INF
            elif top <= -1022:  # R10: |v| < 2^-1022
                r = mpmath.nint(v / QUANTUM) * QUANTUM
                if r != v:
                    MODE.overflowed = True
                    if neg is None:
                        neg = bool(sign)
                    v = r
            sign, man, exp, bits = v._mpf_
        self.v = v
        # sign bit: for nonzero values it is the sign of v; for zero it is given (R1); mpmath
        # has one zero, (0, 0, 0, 0), and NaN has sign 0
        self.neg = bool(neg) if (not man and not exp) else bool(sign)

    # --- helpers
    @staticmethod
    def of(x):
        if isinstance(x, R):
            return x
        # the printed programs' constants (2, 0.5, mpf('...')) recur ~10^5 times per vector
        # file: an R is never changed after construction, so one per constant is shared;
        # keyed by the range mode, and by the sign for floats (0.0 == -0.0)
        key = (MODE.ieee_overflow, type(x), x, math.copysign(1.0, x) if isinstance(x, float) else 0)
        hit = _CONSTANTS.get(key)
        if hit is not None:
            return hit
        before = MODE.overflowed
        if isinstance(x, float):
            r = R(mpmath.mpf(x), neg=math.copysign(1.0, x) < 0)
        else:
            r = R(mpmath.mpf(x))
        if isinstance(x, (int, float, str)) and x == x and MODE.overflowed == before and len(_CONSTANTS) < 4096:
            _CONSTANTS[key] = r  # (one whose construction flagged a range change is made anew)
        return r

    def __float__(self):
        f = float(self.v)
        return -0.0 if (f == 0 and self.neg) else f

    def __repr__(self):
        return f"R({'-0' if self.v == 0 and self.neg else mpmath.nstr(self.v, 20)})"

    # --- arithmetic
    def __neg__(self):
        return R(-self.v, neg=not self.neg)

    def __pos__(self):
        return self

    def __abs__(self):
        return R(abs(self.v), neg=False)

    def __add__(self, o):
        o = R.of(o)
        if self.v == 0 and o.v == 0:
            return R(0, neg=self.neg and o.neg)  # R1
        return R(self.v + o.v, neg=False)  # exact cancellation gives +0 (R1)

    __radd__ = __add__

    def __sub__(self, o):
        return self + (-R.of(o))

    def __rsub__(self, o):
        return R.of(o) + (-self)

    def __mul__(self, o):
        o = R.of(o)
        return R(self.v * o.v, neg=self.neg != o.neg)  # inf * 0 is NaN in mpmath too

    __rmul__ = __mul__

    def __truediv__(self, o):
        o = R.of(o)
        sign = self.neg != o.neg
        if o.v == 0:  # R2
            if self.v == 0 or isnan(self.v):
                return R(_NAN)
            return R(-_INF if sign else _INF)
        if mpmath.isinf(o.v) and mpmath.isfinite(self.v):
            return R(0, neg=sign)
        return R(self.v / o.v, neg=sign)

    def __rtruediv__(self, o):
        return R.of(o) / self

    def __pow__(self, k):
        if not isinstance(k, int) or k < 0:
            raise TypeError(f"IEEE evaluator: only non-negative integer powers are printed, got {k!r}")
        acc = R(1)
        for _ in range(k):
            acc = acc * self
        return acc

    # --- comparisons (R1, R4): plain mpmath comparisons, where -0 == +0 and NaN is unordered
    def __lt__(self, o):
        return self.v < R.of(o).v

    def __le__(self, o):
        return self.v <= R.of(o).v

    def __gt__(self, o):
        return self.v > R.of(o).v

    def __ge__(self, o):
        return self.v >= R.of(o).v

    def __eq__(self, o):
        return self.v == R.of(o).v

    def __ne__(self, o):
        return not self.v == R.of(o).v

    __hash__ = None  # type: ignore[assignment]  # mutable value type: unhashable


_CONSTANTS: dict = {}  # R.of's shared constants


def inv(x):
    """1 / x (printed for every negative power), with R2."""
    return R(1) / R.of(x)


def sqrt(x):
    x = R.of(x)
    if x.v == 0:
        return R(0, neg=x.neg)  # R6
    if x.v < 0:
        return R(_NAN)
    return R(mpmath.sqrt(x.v))


def hypot(*xs):
    xs = [R.of(x) for x in xs]
    if any(mpmath.isinf(x.v) for x in xs):  # R5
        return R(_INF)
    if any(isnan(x.v) for x in xs):
        return R(_NAN)
    return R(mpmath.sqrt(sum((x.v * x.v for x in xs), mpmath.mpf(0))))


class IEEEMath:
    """What the printed program calls ``mpmath.*``: mpmath functions under rules R1-R9."""

    pi = property(lambda self: R(mpmath.pi))

    @staticmethod
    def mpf(x):
        return R.of(x)

    @staticmethod
    def sqrt(x):
        return sqrt(x)

    @staticmethod
    def exp(x):
        x = R.of(x)
        if isnan(x.v):
            return R(_NAN)
        if x.v == _INF:
            return R(_INF)
        if x.v < -10000:  # R7 (also exp(-inf))
            return R(0)
        if x.v > 10000:  # certainly above DBL_MAX: R3 without computing e^x
            return R(mpmath.mpf(2) ** 1100) if MODE.ieee_overflow else R(mpmath.exp(x.v))
        return R(mpmath.exp(x.v))

    @staticmethod
    def log(x):
        x = R.of(x)
        if x.v == 0:
            return R(-_INF)
        if x.v < 0 or isnan(x.v):
            return R(_NAN)
        return R(mpmath.log(x.v))

    @staticmethod
    def log1p(x):
        x = R.of(x)
        if x.v == 0:
            return R(0, neg=x.neg)
        if x.v == -1:
            return R(-_INF)
        if x.v < -1 or isnan(x.v):
            return R(_NAN)
        return R(mpmath.log1p(x.v))

    @staticmethod
    def sin(x):
        x = R.of(x)
        if x.v == 0:
            return R(0, neg=x.neg)
        if not mpmath.isfinite(x.v):
            return R(_NAN)
        return R(mpmath.sin(x.v))

    @staticmethod
    def cos(x):
        x = R.of(x)
        if not mpmath.isfinite(x.v):
            return R(_NAN)
        return R(mpmath.cos(x.v))

    @staticmethod
    def atan2(y, x):
        y, x = R.of(y), R.of(x)
        if isnan(y.v) or isnan(x.v):
            return R(_NAN)
        s = -1 if y.neg else 1
        if y.v == 0:
            return R(0, neg=y.neg) if not x.neg else R(s * mpmath.pi)
        if mpmath.isinf(y.v):
            if mpmath.isinf(x.v):
                return R(s * mpmath.pi / 4) if x.v > 0 else R(s * 3 * mpmath.pi / 4)
            return R(s * mpmath.pi / 2)
        if x.v == 0:
            return R(s * mpmath.pi / 2)
        if mpmath.isinf(x.v):
            return R(0, neg=y.neg) if x.v > 0 else R(s * mpmath.pi)
        return R(mpmath.atan2(y.v, x.v))


MATH = IEEEMath()
