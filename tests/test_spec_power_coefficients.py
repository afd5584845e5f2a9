"""spec.functions.power_coefficients_of_squares (what slerp_shortest's two-term form
uses): (|q|^t, cos t theta, sin(t theta)/|v|) from w >= 0, |v|^2 and |q|^2 alone, on the
series side and off it, against the same three evaluated directly in mpmath at 40 digits
(theta = atan2(|v|, w)); refused in the full build, whose range it does not cover.  The
entry's ordinary program is evaluated exactly (SymPy rationals, then 40 digits).

The toy entry lives in a throwaway registry (the registry fixture, tests/conftest.py)."""

import mpmath
import pytest
import sympy as sp

from spec.functions import power_coefficients_of_squares, power_of_square
from spec.registry import Q, S, op
from spec.vocabulary import Build, dot

ORDINARY = Build(range="ordinary")


def _entry(registry, large=sp.false):
    def coefficients_of_squares(q, t):
        v = q[1:, 0]
        return sp.Matrix([*power_coefficients_of_squares(q[0], dot(v, v), dot(q, q), t, large), 0])

    coefficients_of_squares.__module__ = "spec.toy"
    op(doc="A toy entry.", eq=None, inputs={"q": Q, "t": S}, outputs={"out": Q}, tol=4, singular="none")(
        coefficients_of_squares
    )
    return registry["coefficients_of_squares"]


def _evaluate(program, values):
    env = dict(zip([x for arg in program.inputs for x in arg], values))
    for s, e in program.bindings:
        env[s] = e.xreplace(env)
    assert all(bool(c.xreplace(env)) for c in program.assumptions), "point outside the ordinary range"
    return [mpmath.mpf(str(sp.N(e.xreplace(env), 40))) for e in program.outputs[:3]]


def _direct(point):
    w, x, y, z, t = (mpmath.mpf(sp.Rational(c).p) / sp.Rational(c).q for c in point)
    s = mpmath.sqrt(x * x + y * y + z * z)
    theta = mpmath.atan2(s, w)
    return [mpmath.sqrt(w * w + s * s) ** t, mpmath.cos(t * theta), mpmath.sin(t * theta) / s]


# (w, x, y, z, t) with w >= 0: the series side (w dominates v, t theta small and not),
# the closed side (theta up to pi/2, w = 0), a non-unit q, tiny and large t
POINTS = [
    (1, sp.Rational(1, 1000), sp.Rational(-1, 700), sp.Rational(1, 900), sp.Rational(1, 3)),
    (1, sp.Rational(1, 100), 0, 0, 40),
    (sp.Rational(3, 5), sp.Rational(4, 5), 0, 0, sp.Rational(2, 7)),
    (sp.Rational(1, 10), sp.Rational(-1, 2), sp.Rational(3, 4), sp.Rational(1, 3), sp.Rational(-5, 4)),
    (0, sp.Rational(2, 3), sp.Rational(1, 3), sp.Rational(-2, 3), sp.Rational(1, 2)),
    (sp.Rational(5, 2), sp.Rational(-1, 4), sp.Rational(3, 2), 1, sp.Rational(7, 3)),
    (sp.Rational(9, 10), sp.Rational(1, 5), sp.Rational(-3, 10), sp.Rational(1, 10), sp.Rational(1, 10**9)),
    (1, sp.Rational(1, 25), sp.Rational(1, 25), 0, 3),  # just off the series side (v2 = 0.0032 w^2)
]


@pytest.mark.parametrize("point", POINTS, ids=range(len(POINTS)))
def test_coefficients_of_squares_are_the_power_coefficients(registry, point):
    program = _entry(registry).program(ORDINARY)
    with mpmath.workdps(40):
        got, want = _evaluate(program, point), _direct(point)
        for g, w in zip(got, want):
            # the series are truncated where their first omitted term is below eps/1024
            assert mpmath.almosteq(g, w, rel_eps=mpmath.mpf(2) ** -60, abs_eps=mpmath.mpf(2) ** -60), (g, w)


def _selects(program):
    return sum(e.count(sp.Piecewise) for _, e in program.bindings)


def test_a_known_large_condition_decides_the_series_test(registry):
    """``large`` says the caller knows v2 is off the series side: the series arm is gone
    (fewer selects), and the closed form gives the coefficients, here even at a point the
    series would have taken (exact arithmetic: the closed form holds wherever v != 0)."""
    series_point = POINTS[0]
    series_program = _entry(registry).program(ORDINARY)
    registry.clear()
    closed_program = _entry(registry, large=sp.true).program(ORDINARY)
    assert _selects(closed_program) < _selects(series_program)
    with mpmath.workdps(40):
        for g, w in zip(_evaluate(closed_program, series_point), _direct(series_point)):
            assert mpmath.almosteq(g, w, rel_eps=mpmath.mpf(2) ** -60, abs_eps=mpmath.mpf(2) ** -60), (g, w)


def test_coefficients_of_squares_are_refused_in_the_full_build(registry):
    with pytest.raises(Exception, match="power_coefficients_of_squares"):
        _entry(registry).program(Build(range="full"))


def _power_of_square_entry(registry):
    def power_of_square_toy(q, t):
        return sp.Matrix([power_of_square(dot(q, q), t), 0, 0, 0])

    power_of_square_toy.__module__ = "spec.toy"
    op(doc="A toy entry.", eq=None, inputs={"q": Q, "t": S}, outputs={"out": Q}, tol=4, singular="none")(
        power_of_square_toy
    )
    return registry["power_of_square_toy"]


# |q|^2 - 1 = d within the binomial series' 2^-28 (|d| and |t d|), either sign of d
NEAR_ONE = [
    (1, sp.Rational(1, 2**15), 0, 0, sp.Rational(1, 3)),
    (1, 0, sp.Rational(-1, 2**16), sp.Rational(1, 2**16), 3),
    (1 - sp.Rational(1, 2**31), 0, 0, 0, sp.Rational(-5, 2)),
    (sp.Rational(3, 5), sp.Rational(4, 5), 0, sp.Rational(1, 2**20), 2),
]


@pytest.mark.parametrize("point", NEAR_ONE, ids=range(len(NEAR_ONE)))
def test_power_of_square_and_its_derivatives_are_exact_near_one(registry, point):
    """n2^(t/2) from the binomial series, with its first and second derivatives in t and in
    a component of q (through n2 = |q|^2), against the closed form's at 40 digits: the
    series' truncation is below delta^4 = 2^-112 of the value, 4 delta^3 of the first
    derivatives and 3/8 eps of the second (spec.functions.power_of_square)."""
    program = _power_of_square_entry(registry).program(ORDINARY)
    expr = program.outputs[0]
    for s, e in reversed(program.bindings):
        expr = expr.xreplace({s: e})
    (qs, (tt,)) = program.inputs
    assert expr.atoms(sp.Piecewise), "the binomial series is a where() of its own"
    exact = (qs[0] ** 2 + qs[1] ** 2 + qs[2] ** 2 + qs[3] ** 2) ** (tt / 2)
    at = dict(zip([*qs, tt], point))
    # the series' criteria, relative: value and first derivatives 2^-62, second 3/8 eps
    for d, rel in [
        ((), 2**-62),
        ((tt,), 2**-62),
        ((qs[1],), 2**-62),
        ((tt, tt), 2**-54),
        ((qs[1], tt), 2**-54),
        ((qs[0], qs[0]), 2**-54),
    ]:
        got = sp.N(sp.diff(expr, *d).subs(at), 40) if d else sp.N(expr.subs(at), 40)
        want = sp.N(sp.diff(exact, *d).subs(at), 40) if d else sp.N(exact.subs(at), 40)
        assert abs(got - want) <= rel * max(abs(want), sp.Rational(1, 2**60)), (d, got, want)


def test_power_of_square_is_refused_in_the_full_build(registry):
    with pytest.raises(Exception, match="power_of_square"):
        _power_of_square_entry(registry).program(Build(range="full"))
