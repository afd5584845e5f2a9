"""spec.functions.power_coefficients with ``w_nonnegative`` (what slerp_shortest's two-term
form uses): the same (|q|^t, cos t theta, sin(t theta)/|v|) as the general form wherever
w >= 0, on the series side and off it, and refused in the full build, whose range it
relies on.  Both are evaluated from their ordinary programs at 40 digits.

The toy entries live in a throwaway registry (the registry fixture, tests/conftest.py)."""

import mpmath
import pytest
import sympy as sp

from spec.core import Build, Q, S, op
from spec.functions import power_coefficients

ORDINARY = Build(range="ordinary")


def _entry(registry, w_nonnegative):
    def build(q, t):
        return sp.Matrix([*power_coefficients(q, t, w_nonnegative=w_nonnegative), 0])

    build.__name__ = f"coefficients_{'nonnegative' if w_nonnegative else 'general'}"
    build.__module__ = "spec.toy"
    op(doc="A toy entry.", eq=None, inputs={"q": Q, "t": S}, outputs={"out": Q}, tol=4, singular="none")(build)
    return registry[build.__name__]


def _evaluate(program, values):
    env = dict(zip([x for arg in program.inputs for x in arg], values))
    for s, e in program.bindings:
        env[s] = e.xreplace(env)
    assert all(bool(c.xreplace(env)) for c in program.assumptions), "point outside the ordinary range"
    return [sp.N(e.xreplace(env), 40) for e in program.outputs[:3]]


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
]


@pytest.mark.parametrize("point", POINTS, ids=range(len(POINTS)))
def test_w_nonnegative_form_gives_the_general_coefficients(registry, point):
    general = _entry(registry, False).program(ORDINARY)
    nonnegative = _entry(registry, True).program(ORDINARY)
    got, want = _evaluate(nonnegative, point), _evaluate(general, point)
    for g, w in zip(got, want):
        assert mpmath.almosteq(mpmath.mpf(str(g)), mpmath.mpf(str(w)), rel_eps=mpmath.mpf(10) ** -30)


def test_w_nonnegative_form_leaves_out_the_real_q_test(registry):
    # the point of the flag: no all-zero test of v and no side beyond pi/2 in the program
    general = _entry(registry, False).program(ORDINARY)
    nonnegative = _entry(registry, True).program(ORDINARY)

    def conditions(program):
        found = set()
        for _, e in program.bindings:
            found |= {str(c) for c in e.atoms(sp.Eq, sp.GreaterThan, sp.StrictLessThan)}
        return found

    x1 = str(sp.Eq(general.inputs[0][1], 0))
    assert x1 in conditions(general)
    assert x1 not in conditions(nonnegative)


def test_w_nonnegative_is_refused_in_the_full_build(registry):
    with pytest.raises(Exception, match="power_coefficients: w_nonnegative"):
        _entry(registry, True).program(Build(range="full"))
