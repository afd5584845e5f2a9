"""generator.schedule.tidy: a library call that two statements make is made once.

A value's sin(x)/y and its Jacobian's sin(x) used to call sin twice in C (compilers do not
merge them: sin may set errno); clang's exp_with_jacobians called sin and cos twice each.
The first call becomes a statement in its own arm, later ones read it; a call in a
select's arm (evaluated only when taken, by ?:) is left where it is, and a sibling arm
gets its own.  sin(x) and cos(x) are both named where a tree makes both, and the C printer
makes such a pair one sincos call."""

import sympy as sp

from generator.schedule import Branch, Stmt, tidy

x, y, c = sp.symbols("x y c", real=True)
a, b, d, e = sp.symbols("a b d e", real=True)


def _calls(items, name="sin"):
    found = []
    for it in items:
        if isinstance(it, Branch):
            found += _calls(it.then, name) + _calls(it.other, name)
        else:
            found += [it.sym for f in sp.sympify(it.expr).atoms(sp.Function) if type(f).__name__ == name]
    return found


def test_a_repeated_call_is_made_once_and_read_by_both():
    out = tidy([Stmt(a, sp.sin(x) / y), Stmt(b, 2 * sp.sin(x))], [a, b])
    assert len(_calls(out)) == 1
    (call,) = [it for it in out if it.expr == sp.sin(x)]
    by_sym = {it.sym: it.expr for it in out}
    assert by_sym[a] == call.sym / y
    assert by_sym[b] == 2 * call.sym


def test_a_call_made_once_is_left_alone():
    out = tidy([Stmt(a, sp.sin(x) / y), Stmt(b, sp.exp(x))], [a, b])
    assert [(it.sym, it.expr) for it in out] == [(a, sp.sin(x) / y), (b, sp.exp(x))]


def test_a_call_in_a_select_arm_is_not_hoisted():
    select = sp.Piecewise((x, x > 0), (sp.exp(x), True))
    out = tidy([Stmt(a, select + 1), Stmt(b, sp.exp(x) * y)], [a, b])
    by_sym = {it.sym: it.expr for it in out}
    assert by_sym[a] == select + 1  # exp stays inside the ?: arm
    assert len(_calls(out, "exp")) == 2


def test_sibling_arms_each_make_their_own_call():
    branch = Branch(
        c,
        [],
        then=[Stmt(a, sp.sin(x) / y), Stmt(b, 3 * sp.sin(x))],
        other=[Stmt(d, sp.sin(x) + y), Stmt(e, sp.sin(x) - y)],
    )
    out = tidy([branch], [a, b, d, e])
    (br,) = out
    assert len(_calls(br.then)) == 1 and len(_calls(br.other)) == 1
    then_call = next(it.sym for it in br.then if it.expr == sp.sin(x))
    other_call = next(it.sym for it in br.other if it.expr == sp.sin(x))
    assert then_call != other_call
    assert {it.expr for it in br.other} >= {other_call + y, other_call - y}


def test_tidy_does_not_change_the_statements_it_was_given():
    # the every-arm form and the scheduled one are tidied from the same statements
    items = [Stmt(a, sp.sin(x) / y), Stmt(b, 2 * sp.sin(x))]
    tidy(items, [a, b])
    assert [it.expr for it in items] == [sp.sin(x) / y, 2 * sp.sin(x)]


def test_sin_and_cos_of_one_argument_are_both_named():
    out = tidy([Stmt(a, sp.sin(x) / y), Stmt(b, 2 * sp.cos(x)), Stmt(d, sp.cos(y) + 1)], [a, b, d])
    exprs = [it.expr for it in out]
    assert sp.sin(x) in exprs and sp.cos(x) in exprs
    assert sp.cos(y) not in exprs  # no sin(y) beside it


def test_the_c_printer_pairs_sin_and_cos_of_one_argument():
    from generator.targets.c import _sincos_partners

    s1, c1, s2 = Stmt(a, sp.sin(x)), Stmt(b, sp.cos(x)), Stmt(d, sp.sin(y))
    other = Stmt(e, x + y)
    pairs = _sincos_partners([s1, other, c1, s2])
    assert pairs == {id(s1): c1, id(c1): None}
    assert _sincos_partners([Stmt(a, sp.cos(x)), Stmt(b, sp.sin(x))]) != {}
