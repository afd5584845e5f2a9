"""spec.vocabulary.waist: differentiating through waists, one after another (slerp_shortest's r,
then its scalars a and b of r), gives the Jacobians of the plain forward mode.

The toy entries live in a throwaway registry (the registry fixture, tests/conftest.py)."""

import sympy as sp

from spec.registry import Q, S, op
from spec.vocabulary import let, waist


def _entry(registry, build):
    build.__module__ = "spec.toy"
    op(doc="A toy entry.", eq=None, inputs={"q": Q, "t": S}, outputs={"out": Q}, tol=4, singular="none")(build)
    return registry[build.__name__]


def _formula(q, t, mark):
    # r mixes the inputs; a and b are scalars of r (and of q directly), as in slerp_shortest
    r = mark(sp.Matrix([q[0] * q[1] - q[2], q[1] + q[3] * t, q[2] * q[0], q[3] - q[1] * q[2]]))
    a = mark(sp.sin(r[0]) * r[1] + t * q[0] ** 2)
    b = mark(sp.exp(r[2] * r[3]) - a * r[0])
    return a * sp.Matrix(q) + b * r


def _jacobians(entry, values):
    jp = entry.jacobian_program()
    env = dict(values)
    for s, e in jp.bindings:
        env[s] = e.xreplace(env)
    return [sp.Matrix(j).xreplace(env) for j in jp.jacobians]


def test_waists_after_waists_give_the_plain_chain_rule(registry):
    def nested(q, t):
        return _formula(q, t, waist)

    def plain(q, t):
        return _formula(q, t, let)

    nested_entry = _entry(registry, nested)
    plain_entry = _entry(registry, plain)
    symbols = [x for arg in nested_entry.jacobian_program().inputs for x in arg]
    values = dict(
        zip(symbols, [sp.Rational(3, 7), sp.Rational(-5, 11), sp.Rational(2, 3), sp.Rational(1, 5), sp.Rational(9, 4)])
    )
    got = _jacobians(nested_entry, values)
    plain_symbols = [x for arg in plain_entry.jacobian_program().inputs for x in arg]
    want = _jacobians(plain_entry, dict(zip(plain_symbols, values.values())))
    # and both are the derivative of the formula itself
    qs, t = sp.Matrix(plain_symbols[:4]), plain_symbols[4]
    direct = _formula(qs, t, lambda x: x)
    exact = [direct.jacobian(qs), direct.jacobian(sp.Matrix([t]))]
    for g, w, e in zip(got, want, exact):
        e = e.xreplace(dict(zip(plain_symbols, values.values())))
        assert sp.simplify(g - w) == sp.zeros(*g.shape)
        assert sp.simplify(g - e) == sp.zeros(*g.shape)


def test_a_waist_of_a_waist_is_composed_where_it_is_named(registry):
    # a and b read r: their derivatives are composed with r's at once (bindings <a>_D<j>),
    # so the outputs never carry r's columns
    def nested(q, t):
        return _formula(q, t, waist)

    names = [s.name for s, _ in _entry(registry, nested).jacobian_program().bindings]
    assert sum("_D" in n for n in names) >= 2
