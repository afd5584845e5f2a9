"""generator.lower._one_condition: a where() and its derivatives test one condition.

The values and the Jacobian statements are shared out separately, so the derivatives of
a where() can test ``y = c`` (a truth value of their own) or c with a product the
Jacobian statements named; the scheduler then made one branch per form and computed the
work both false arms need in front of both (slerp_shortest's exact |v|^2, its binomial
|r|^t).  The derivatives' selects now read c as the values write it."""

import sympy as sp

from generator import lower
from generator.ir import walk
from generator.schedule import Branch, Stmt
from spec import OPS
from spec.vocabulary import FLOAT64, Build

x, t, a, b, da, db = sp.symbols("x t a b da db", real=True)
v, dv, dw, p, y = sp.symbols("v dv dw p y", real=True)


def _cond(stmt):
    return stmt.expr.args[0][1]


def test_a_named_truth_value_and_a_named_product_read_the_values_condition():
    c = sp.Abs(x * t) < sp.Rational(1, 8)
    values = [Stmt(v, sp.Piecewise((a, c), (b, True)))]
    derivatives = [
        Stmt(p, x * t),
        Stmt(y, sp.Abs(p) < sp.Rational(1, 8)),
        Stmt(dv, sp.Piecewise((da, y), (db, True))),
        Stmt(dw, sp.Piecewise((da, sp.Abs(p) < sp.Rational(1, 8)), (db, True))),
    ]
    out = lower._one_condition(values, derivatives)
    assert _cond(out[2]) == c and _cond(out[3]) == c
    assert out[:2] == derivatives[:2]  # the rest as it was


def test_a_condition_of_the_derivatives_alone_is_left_alone():
    values = [Stmt(v, sp.Piecewise((a, x > 0), (b, True)))]
    derivatives = [Stmt(y, t > 0), Stmt(dv, sp.Piecewise((da, y), (db, True)))]
    assert lower._one_condition(values, derivatives) == derivatives


def test_slerp_shortest_with_jacobians_branches_once_per_condition():
    op = OPS["slerp_shortest"]
    prog = lower.LoweredProgram(op, Build(FLOAT64, "ordinary"), True)
    f = lower._function(op, "slerp_shortest_with_jacobians", "jacobians", prog, None)
    defs = {s.sym: s.expr for s in walk(f.body) if isinstance(s, Stmt)}

    def plain(c):
        for _ in range(50):
            c, before = sp.sympify(c).xreplace(defs), c
            if c == before:
                break
        return c

    conds = [plain(it.cond) for it in walk(f.body) if isinstance(it, Branch)]
    # the binomial series' condition (|d| < delta and |t d| < delta) is one branch's
    t_in = next(syms[0] for arg, syms in f.inputs if arg.name == "t")
    binomial = [c for c in conds if c.has(t_in) and sp.Rational(1, 2**28) in c.atoms(sp.Rational)]
    assert len(binomial) == 1, binomial
