"""The spec evaluated in high precision (mpmath): the source of every expected value.

Each entry's straight-line program (bindings, outputs and symbolically derived Jacobians)
is printed once as an mpmath function and evaluated at ``DIGITS`` significant digits on
the exact values of double inputs.  No float implementation is involved.
"""

from __future__ import annotations

import functools

import mpmath
import sympy as sp
from sympy.printing.precedence import PRECEDENCE
from sympy.printing.pycode import MpmathPrinter

from generator.printing import quotient

DIGITS = 60


# ------------------------------------------------------------- IEEE 754 semantics
# The printed program is evaluated on :class:`R`, an mpmath number at DIGITS significant
# digits that follows IEEE 754 (round-to-nearest, as C99 and NumPy) wherever plain mpmath
# would differ.  The rules, each one an IEEE 754 rule the generated C and NumPy obey:
#
#   R1 signed zero: every value carries a sign, zeros included.  x + y of two zeros is -0
#      only if both are -0; an exact cancellation x - x is +0; a product or quotient that
#      is zero has the xor of the operand signs; -(+0) = -0; |-0| = +0.  Comparisons
#      ignore the sign of zero (-0 == +0, -0 < 0 is false).
#   R2 division by zero: x / +-0 is +-inf with the xor of the signs for x != 0, NaN for
#      x = 0 or NaN (mpmath raises); x / +-inf is a signed zero for finite x.
#   R3 overflow: a result whose magnitude rounds above DBL_MAX (|x| >= 2^1024 - 2^970) is
#      +-inf, as in double arithmetic (mpmath's exponent range is unbounded).  So
#      exp(710) * 0 is NaN and (1e300)^2 - (1e300)^2 is inf - inf = NaN, as in C.  Whether
#      this ever changes a *representable* result is checked: see OVERFLOW_CHECK.
#   R10 gradual underflow: a result below 2^-1022 in magnitude is rounded to the nearest
#      multiple of 2^-1074 (ties to even; zero keeps the sign of the exact value), as
#      doubles do; so (5e-324 / 40) is +0 and a test |v| < w / 40 decides as in C.
#   R3 and R10 together are "the double exponent range".  Whether they ever change a
#   *representable* result is checked (OVERFLOW_CHECK below): such cases are tagged
#   range-defect in the vector set, as defects of the spec entry.
#   R4 NaN: every arithmetic operation and function with a NaN operand is NaN, except
#      hypot (R5); comparisons with NaN are false (so where() takes its false side).
#   R5 hypot (the spec's Norm): +inf if any argument is +-inf, even when another is NaN;
#      otherwise NaN if any is NaN; else sqrt(sum of squares) exactly (never overflows
#      internally, as C's hypot).
#   R6 sqrt: sqrt(-0) = -0, sqrt(x < 0) = NaN (mpmath would go complex), sqrt(+inf) = inf;
#      log(+-0) = -inf, log(x < 0) = NaN; log1p(-1) = -inf, log1p(x < -1) = NaN.
#   R7 exp: exp(+inf) = inf, exp(-inf) = +0, exp(x) for x < -1e4 is +0 (below 2^-1075
#      even after multiplying by DBL_MAX, so no double result can tell); overflow by R3.
#   R8 sin/cos of +-inf are NaN; sin(+-0) = +-0.
#   R9 atan2(y, x) follows C99 Annex F: atan2(+-0, +0 or x > 0) = +-0,
#      atan2(+-0, -0 or x < 0) = +-pi, atan2(y != 0, +-0) = +-pi/2, atan2(+-inf, +inf) =
#      +-pi/4, atan2(+-inf, -inf) = +-3pi/4, atan2(+-inf, finite) = +-pi/2,
#      atan2(finite y, +inf) = +-0 (sign of y), atan2(finite y, -inf) = +-pi.
_OVERFLOW = mpmath.mpf(2) ** 1024 - mpmath.mpf(2) ** 970
_MIN_NORMAL = mpmath.mpf(2) ** -1022
_QUANTUM = mpmath.mpf(2) ** -1074
_NAN = mpmath.mpf("nan")
_INF = mpmath.inf


class _Mode:
    ieee_overflow = True  # R3 and R10 on (False: mpmath's unbounded range, for OVERFLOW_CHECK)
    overflowed = False  # set when R3 or R10 changed a value


_MODE = _Mode()


def _isnan(v):
    return v != v


class R:
    """A real at DIGITS digits with IEEE 754 signed zeros, infinities and NaN."""

    __slots__ = ("v", "neg")

    def __init__(self, v, neg=None):
        v = v if isinstance(v, mpmath.mpf) else mpmath.mpf(v)
        if _MODE.ieee_overflow and v != 0 and mpmath.isfinite(v):
            if abs(v) >= _OVERFLOW:  # R3
                _MODE.overflowed = True
                v = _INF if v > 0 else -_INF
            elif abs(v) < _MIN_NORMAL:  # R10
                r = mpmath.nint(v / _QUANTUM) * _QUANTUM
                if r != v:
                    _MODE.overflowed = True
                    if neg is None:
                        neg = v < 0
                    v = r
        self.v = v
        # sign bit: for nonzero values it is the sign of v; for zero it is given (R1)
        self.neg = bool(neg) if v == 0 else (v < 0)

    # --- helpers
    @staticmethod
    def of(x):
        if isinstance(x, R):
            return x
        if isinstance(x, float):
            return R(mpmath.mpf(x), neg=(str(x)[0] == "-"))
        return R(mpmath.mpf(x))

    def is_zero(self):
        return self.v == 0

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
            if self.v == 0 or _isnan(self.v):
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


def _inv(x):
    """1 / x (printed for every negative power), with R2."""
    return R(1) / R.of(x)


def _sqrt(x):
    x = R.of(x)
    if x.v == 0:
        return R(0, neg=x.neg)  # R6
    if x.v < 0:
        return R(_NAN)
    return R(mpmath.sqrt(x.v))


def _hypot(*xs):
    xs = [R.of(x) for x in xs]
    if any(mpmath.isinf(x.v) for x in xs):  # R5
        return R(_INF)
    if any(_isnan(x.v) for x in xs):
        return R(_NAN)
    return R(mpmath.sqrt(sum((x.v * x.v for x in xs), mpmath.mpf(0))))


class _IEEEMath:
    """What the printed program calls ``mpmath.*``: mpmath functions under rules R1-R9."""

    pi = property(lambda self: R(mpmath.pi))

    @staticmethod
    def mpf(x):
        return R.of(x)

    @staticmethod
    def sqrt(x):
        return _sqrt(x)

    @staticmethod
    def exp(x):
        x = R.of(x)
        if _isnan(x.v):
            return R(_NAN)
        if x.v == _INF:
            return R(_INF)
        if x.v < -10000:  # R7 (also exp(-inf))
            return R(0)
        if x.v > 10000:  # certainly above DBL_MAX: R3 without computing e^x
            return R(mpmath.mpf(2) ** 1100) if _MODE.ieee_overflow else R(mpmath.exp(x.v))
        return R(mpmath.exp(x.v))

    @staticmethod
    def log(x):
        x = R.of(x)
        if x.v == 0:
            return R(-_INF)
        if x.v < 0 or _isnan(x.v):
            return R(_NAN)
        return R(mpmath.log(x.v))

    @staticmethod
    def log1p(x):
        x = R.of(x)
        if x.v == 0:
            return R(0, neg=x.neg)
        if x.v == -1:
            return R(-_INF)
        if x.v < -1 or _isnan(x.v):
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
        if _isnan(y.v) or _isnan(x.v):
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


_IEEE = _IEEEMath()


class _Printer(MpmathPrinter):
    def _print_Pow(self, e, rational=False):
        base, ex = e.args
        if ex == sp.Rational(1, 2):
            return f"_sqrt({self._print(base)})"
        if ex.is_negative:
            return f"_inv({self._print(sp.Pow(base, -ex))})"
        return super()._print_Pow(e, rational)

    def _print_Mul(self, e):
        # As every target (generator.printing.quotient): a * b^-2 is a / b / b, never
        # a * (1 / (b * b)), whose b * b overflows (R3) where the quotients do not.
        split = quotient(e)
        if split is not None:
            num, dens = split
            return (
                "("
                + self.parenthesize(num, PRECEDENCE["Mul"])
                + "".join("/" + self.parenthesize(d, PRECEDENCE["Pow"]) for d in dens)
                + ")"
            )
        # plain products otherwise, so that a lone negative power goes through _inv
        return "(" + "*".join(self.parenthesize(a, PRECEDENCE["Mul"]) for a in e.args) + ")"

    def _print_Norm(self, e):
        return "_hypot(" + ", ".join(self._print(a) for a in e.args) + ")"

    def _print_log1p(self, e):
        return f"mpmath.log1p({self._print(e.args[0])})"

    def _print_Symbol(self, e):
        return e.name.lstrip("_") if e.name.startswith("_t") else e.name


@functools.cache
def _compiled(name: str, with_jacobians: bool):
    import spec

    op = spec.OPS[name]
    pr = _Printer({"fully_qualified_modules": True})
    if with_jacobians:
        jprog = op.jacobian_program()
        inputs, bindings = jprog.inputs, jprog.bindings
        results = list(jprog.outputs) + [e for jac in jprog.jacobians for row in jac for e in row]
    else:
        vprog = op.program()
        inputs, bindings = vprog.inputs, vprog.bindings
        results = list(vprog.outputs)
    args = [pr._print(x) for arg in inputs for x in arg]
    lines = [f"def _f({', '.join(args)}):"]
    for sym, expr in bindings:
        lines.append(f"    {pr._print(sym)} = {pr._print(expr)}")
    lines.append("    return [" + ", ".join(pr._print(sp.sympify(r)) for r in results) + "]")
    ns = {"mpmath": _IEEE, "_inv": _inv, "_sqrt": _sqrt, "_hypot": _hypot}
    exec("\n".join(lines), ns)  # noqa: S102 - source printed from our own spec
    return ns["_f"], op


def to_mp(x):
    return mpmath.mpf(x)  # exact for every double, including inf and nan


OVERFLOW_FINDINGS: list = []
"""OVERFLOW_CHECK: whenever R3 or R10 changed a value during an evaluation, the program is evaluated again
with mpmath's unbounded exponent range.  If that gives a result (value or Jacobian entry)
that is representable -- finite, below DBL_MAX -- but the IEEE evaluation does not agree
with it to 1e-12 relative, the spec's printed program overflows an intermediate where the
answer itself does not overflow: a numerics defect of the spec entry, which R3 must not
hide.  Each such (op, inputs, index, ieee, math) is appended here; the vector build fails
on any (conformance/vectors.py)."""


def _run(fn, flat, overflow):
    _MODE.ieee_overflow = overflow
    _MODE.overflowed = False
    try:
        with mpmath.workdps(DIGITS):
            res = [R.of(r) for r in fn(*[R.of(x) for x in flat])]
    finally:
        _MODE.ieee_overflow = True
    return res


def _agree(a, b):
    if _isnan(a.v) or _isnan(b.v) or mpmath.isinf(a.v) or mpmath.isinf(b.v):
        return False
    return abs(a.v - b.v) <= mpmath.mpf(10) ** -12 * max(abs(a.v), abs(b.v))


def evaluate_ieee(name: str, inputs: dict, with_jacobians: bool = False) -> list:
    """The flat results (outputs, then Jacobians) as :class:`R` values (signed zeros kept)."""
    fn, op = _compiled(name, with_jacobians)
    flat: list = []
    for a in op.inputs:
        v = inputs[a.name]
        vals = [v] if a.shape == () else list(v)
        if len(vals) != a.size:
            raise ValueError(f"{name}: input {a.name!r} needs {a.size} values, got {len(vals)}")
        # doubles exactly (with their sign of zero); mpf inputs at their own precision, so
        # that derivative oracles can perturb inputs below double resolution
        flat.extend(x if isinstance(x, mpmath.mpf) else float(x) for x in vals)
    res = _run(fn, flat, overflow=True)
    if _MODE.overflowed:
        exact = _run(fn, flat, overflow=False)
        for i, (x, m) in enumerate(zip(res, exact)):
            representable = mpmath.isfinite(m.v) and abs(m.v) < _OVERFLOW
            if representable and not _agree(x, m):
                OVERFLOW_FINDINGS.append((name, dict(inputs), i, float(x), mpmath.nstr(m.v, 17)))
    return res


def evaluate(name: str, inputs: dict, with_jacobians: bool = False):
    """Evaluate entry ``name`` at ``inputs`` ({arg: float or flat list}) in high precision.

    Returns ``(outputs, jacobians)``: outputs as {name: flat list of mpf}, jacobians as
    {"d_<arg>": flat row-major list of mpf} (empty without ``with_jacobians``).  The
    vector set does not record the sign of zero (mpf has none; see R1 for how it is
    tracked during the evaluation).
    """
    _, op = _compiled(name, with_jacobians)
    res = [x.v for x in evaluate_ieee(name, inputs, with_jacobians)]
    outs, k = {}, 0
    for a in op.outputs:
        outs[a.name] = res[k : k + a.size]
        k += a.size
    jacs = {}
    if with_jacobians:
        n = op.out_size
        for a in op.inputs:
            jacs[f"d_{a.name}"] = res[k : k + n * a.size]
            k += n * a.size
    return outs, jacs


@functools.cache
def _scale_function(name: str):
    """Entry ``name``'s error_scale as an mpmath function of its flat inputs (built once)."""
    import spec

    op = spec.OPS[name]
    assert op.error_scale is not None
    syms = [x for arg in op.flat_symbols() for x in arg]
    return sp.lambdify(
        syms, op.error_scale(*op.symbols()), modules=[{"Norm": lambda *a: mpmath.sqrt(sum(x * x for x in a))}, "mpmath"]
    )


def error_scale(name: str, inputs: dict):
    """The scale errors of entry ``name`` are measured against, or None for the default."""
    import spec

    op = spec.OPS[name]
    if op.error_scale is None:
        return None
    values = []
    for a in op.inputs:
        v = inputs[a.name]
        values.extend([v] if a.shape == () else list(v))
    with mpmath.workdps(DIGITS):
        try:
            s = mpmath.mpf(_scale_function(name)(*[to_mp(v) for v in values]))
        except (ZeroDivisionError, ValueError):
            return None
    # At bad inputs (dt = 0, NaN, inf, |q| = 0) the entry's own scale is 0, inf or NaN and
    # would make every error 0 or NaN: measure against the default (largest output) there.
    if not mpmath.isfinite(s) or s == 0:
        return None
    return s
