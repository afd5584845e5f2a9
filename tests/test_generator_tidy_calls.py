"""generator.schedule.tidy: a library call that two statements make is made once.

A value's sin(x)/y and its Jacobian's sin(x) used to call sin twice in C (compilers do not
merge them: sin may set errno); clang's exp_with_jacobians called sin and cos twice each.
The first call becomes a statement in its own arm, later ones read it; a call in a
select's arm (evaluated only when taken, by ?:) is left where it is, and a sibling arm
gets its own.  sin(x) and cos(x) are both named where a tree makes both, and the C printer
makes such a pair one sincos call."""

from types import SimpleNamespace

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


def test_tidy_marks_sin_and_cos_of_one_argument_as_partners():
    out = tidy([Stmt(a, sp.sin(x) / y), Stmt(e, x + y), Stmt(b, 2 * sp.cos(x)), Stmt(d, sp.sin(y) * b)], [a, d])
    by_expr = {it.expr: it for it in out}
    sin_x, cos_x = by_expr[sp.sin(x)], by_expr[sp.cos(x)]
    assert (sin_x.partner, cos_x.partner) == (cos_x.sym, sin_x.sym)
    assert all(it.partner is None for it in out if it not in (sin_x, cos_x))  # sin(y): no cos(y)


def test_partners_are_marked_in_each_arm_of_their_own():
    br = Branch(c, [], then=[Stmt(a, sp.sin(x)), Stmt(b, sp.cos(x))], other=[Stmt(d, sp.sin(x))])
    (out,) = tidy([br], [a, b, d])
    assert [it.partner for it in out.then] == [b, a]
    assert [it.partner for it in out.other] == [None]


def test_the_c_printer_makes_one_sincos_call_of_partners_it_prints_together():
    from generator.targets.c import DOUBLE, _Body, printer_for

    p = printer_for(DOUBLE)
    p.table = {s: s.name for s in (a, b, d, e, x, y)}
    f = SimpleNamespace(inputs=[])  # no array inputs: what is printed is the pairing
    body = _Body(f, DOUBLE, p, None)
    s1, c1 = Stmt(a, sp.sin(x), partner=b), Stmt(b, sp.cos(x), partner=a)
    body.items([s1, Stmt(e, x + y), c1], "")
    assert body.lines == ["double a, b;", "qs__sincos(x, &a, &b);", "const double e = x + y;"]
    alone = _Body(f, DOUBLE, p, None)  # its partner printed elsewhere (a Jacobian's block)
    alone.items([c1], "")
    assert alone.lines == ["const double b = cos(x);"]
