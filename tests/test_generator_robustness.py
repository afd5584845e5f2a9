"""A malformed spec entry fails generation with one line naming the entry and the fault.

The broken entries live in a throwaway registry: spec.registry.REGISTRY is swapped for the
duration of each test, so nothing is left in spec/."""

import pytest
import sympy as sp

import spec
from generator import __main__ as gen
from generator.validate import validate
from spec.errors import SpecError
from spec.registry import Q, S, op
from spec.vocabulary import Norm, guard, where


def _entry(registry, build, **kw):
    args = dict(doc="A toy entry.", eq=None, inputs={"q": Q}, outputs={"out": S}, tol=4, singular="none")
    args.update(kw)
    # defined as if in spec/toy.py: an entry of quatspec's own catalog (a function of any
    # other module is a user's entry, registered apart: tests/test_user_spec_errors.py)
    build.__module__ = "spec.toy"
    op(**args)(build)
    return registry[build.__name__]


def test_missing_doc_is_refused(registry):
    def no_doc(q):
        return q[0]

    with pytest.raises(SpecError, match="spec entry 'no_doc': doc must be one non-empty line"):
        _entry(registry, no_doc, doc="")


def test_shape_mismatch(registry):
    def wrong_shape(q):
        return sp.Matrix([q[0], q[1]])

    e = _entry(registry, wrong_shape)
    with pytest.raises(SpecError, match=r"spec entry 'wrong_shape': output 'out' has 2 entries, declared shape \(\)"):
        validate(e)


def test_unknown_function(registry):
    def uses_gamma(q):
        return sp.gamma(q[0])

    with pytest.raises(SpecError, match="spec entry 'uses_gamma': uses gamma, which no target can print"):
        validate(_entry(registry, uses_gamma))


def test_unknown_symbol(registry):
    def stray_symbol(q):
        return q[0] * sp.Symbol("k")

    with pytest.raises(SpecError, match="spec entry 'stray_symbol': refers to k, which is neither an input"):
        validate(_entry(registry, stray_symbol))


def test_where_without_safe_argument(registry):
    """|v| sin|v|... the classic: where(|v| small, 1, sin|v|/|v|) without a guard is inf/NaN
    on the untaken side at v = 0 (the identity): refused; the guarded form passes."""

    def unguarded_sinc(q):
        s = Norm(q[1], q[2], q[3])
        return where(s < sp.Rational(1, 100), 1, sp.sin(s) / s)

    with pytest.raises(SpecError, match="spec entry 'unguarded_sinc': .* at ordinary inputs .*safe argument"):
        validate(_entry(registry, unguarded_sinc))

    def guarded_sinc(q):
        s2 = q[1] ** 2 + q[2] ** 2 + q[3] ** 2
        small = s2 < sp.Rational(1, 10000)
        s = Norm(*guard(sp.Matrix(q[1:]), sp.Not(small), sp.Matrix([1, 0, 0])))
        return where(small, 1 - s2 / 6, sp.sin(s) / s)

    validate(_entry(registry, guarded_sinc))


def test_generator_exits_2_with_one_line(registry, capsys):
    def uses_gamma(q):
        return sp.gamma(q[0])

    _entry(registry, uses_gamma)
    assert gen.main(["--out", "/nonexistent", "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        "generator: spec entry 'uses_gamma': uses gamma, which no target can print "
        "(known: Abs, Norm, Piecewise, acos, asin, atan, atan2, cos, exp, log, log1p, sin)"
    ]


def test_every_real_entry_validates():
    for entry in spec.OPS.values():
        validate(entry)
