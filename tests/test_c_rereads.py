"""The C printer reads an input element from its array in every statement printed once a
library call may have run on the way to it (generator/targets/c: _Body), and declares the
locals it printed, no others: a local kept across a call is spilled and reloaded, where
the array costs one load.  A call in one arm of a branch counts after the branch, not in
the other arm.  That the bits do not change (an output may be an input's own array) is
tests/test_equality_values.py's test_c_output_may_be_an_input_array."""

from types import SimpleNamespace

import sympy as sp

from generator.schedule import Branch, Stmt
from generator.targets.c import DOUBLE, _Body, printer_for

q = sp.symbols("q_0 q_1", real=True)
a, b, c, d, e = sp.symbols("a b c d e", real=True)
cond = sp.Symbol("k", real=True) > 0


def _body():
    p = printer_for(DOUBLE)
    p.table = {s: s.name for s in (*q, a, b, c, d, e)}
    p.table[cond.lhs] = "k"
    f = SimpleNamespace(inputs=[(SimpleNamespace(name="q", shape=(2,)), list(q))])
    return _Body(f, DOUBLE, p, None)


def test_statements_after_a_call_read_the_arrays():
    body = _body()
    body.items([Stmt(a, q[0] * q[1]), Stmt(b, sp.atan(a)), Stmt(c, b * q[0])], "")
    assert body.lines == ["const double a = q_0*q_1;", "const double b = atan(a);", "const double c = b*q[0];"]
    assert body.locals_read == {q[0], q[1]}


def test_only_the_locals_printed_are_read():
    body = _body()
    body.items([Stmt(b, sp.atan(q[1])), Stmt(c, b * q[0])], "")
    assert body.lines[-1] == "const double c = b*q[0];"
    assert body.locals_read == {q[1]}  # q_0 is never printed: no unused local


def test_a_call_in_one_arm_is_not_on_the_way_to_the_other():
    body = _body()
    branch = Branch(
        cond,
        [Stmt(d, sp.Integer(0), declare=True)],
        then=[Stmt(a, sp.atan(q[0])), Stmt(d, a * q[1], declare=False)],
        other=[Stmt(d, q[0] * q[1], declare=False)],
    )
    body.items([branch, Stmt(e, d + q[0])], "")
    assert "    d = a*q[1];" in body.lines  # after the arm's own call
    assert "    d = q_0*q_1;" in body.lines  # the other arm: no call on its way
    assert body.lines[-1] == "const double e = d + q[0];"  # after the branch: a call may have run
