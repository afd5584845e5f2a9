"""generator/products.py: a product the printers would evaluate twice reads one name, and
every rewrite computes the same operations in the same order (the same bits)."""

import random

import sympy as sp

import spec
from generator.evaluation_order import factor_order, term_order
from generator.lower import LoweredProgram
from generator.products import share_products
from spec.vocabulary import FLOAT64, Build

q0, q1, q2, q3, a, b, c = sp.symbols("q_0 q_1 q_2 q_3 a b c", real=True)


def _share(assigns, roots):
    return share_products(assigns, roots, assigns, sp.numbered_symbols("_xp"))


def _evaluate(assigns, roots, values):
    """Evaluate as every printer does: sums and products left to right in their printed
    order, each operation rounded to a double."""
    env = dict(values)
    table = dict(assigns)  # in any order: a statement is evaluated where it is first read

    def ev(e):
        if e.is_Symbol:
            if e not in env:
                env[e] = ev(table[e])
            return env[e]
        if e.is_Number:
            return float(e)
        if e.is_Pow and e.exp == 2:
            x = ev(e.base)
            return x * x
        if e.is_Add:
            out = None
            for t in term_order(e):
                if out is None:
                    out = ev(t)
                elif t.could_extract_minus_sign():
                    out = out - ev(-t)
                else:
                    out = out + ev(t)
            return out
        if e.is_Mul:
            sign = -1.0 if e.as_coeff_Mul()[0] < 0 else 1.0
            out = None
            for f in factor_order(e):
                out = ev(f) if out is None else out * ev(f)
            return sign * out
        raise AssertionError(f"unexpected node {e}")

    return [ev(r) for r in roots]


def test_a_leading_named_product_is_read():
    assigns = [(sp.Symbol("_x0"), 2 * q1)]
    (s0, e0), *_ = assigns
    new_assigns, roots = _share(assigns, [2 * q1 * q2 - q0 * q3])
    assert roots[0] == s0 * q2 - q0 * q3
    assert new_assigns == assigns


def test_a_product_written_twice_is_computed_once():
    new_assigns, roots = _share([], [2 * q2 * q3 - q0, 2 * q2 * q3 + q1])
    table = dict(new_assigns)
    doubled = next(s for s, e in new_assigns if e == 2 * q2)
    product = next(s for s, e in new_assigns if e == doubled * q3)  # (2*q_2)*q_3, as printed
    assert len(table) == 2
    assert roots == [product - q0, product + q1]


def test_only_the_printed_grouping_is_reused():
    # (2*q_1)*q_2 may read 2*q_1; it must never read q_1*q_2, which rounds differently
    assigns = [(sp.Symbol("_x0"), q1 * q2)]
    _, roots = _share(assigns, [2 * q1 * q2 + q3])
    assert roots == [2 * q1 * q2 + q3]


def test_a_sum_whose_printed_order_would_change_is_left_alone():
    # the printed order of a sum of three terms is its rounding: here reading _x0 would
    # move the product to another place in the sum, so it is left as it was
    x0 = sp.Symbol("_x0")
    root = b * c + 2 * q0 * q3 + q3
    rewritten = b * c + x0 * q3 + q3
    assert [t.xreplace({x0: 2 * q0}) for t in term_order(rewritten)] != term_order(root)
    _, roots = _share([(x0, 2 * q0)], [root])
    assert roots == [root]


def test_rewritten_programs_give_the_same_bits():
    rng = random.Random(7)
    assigns = [(sp.Symbol("_x0"), 2 * q0), (sp.Symbol("_x1"), q1**2)]
    roots = [
        2 * q0 * q3 - 2 * q1 * q2,
        2 * q0 * q1 * q2 + q3,
        -2 * q1 * q2 * q3 + 2 * q0 * q3 + q1**2,
        2 * q1 * q2 + 2 * q0 * q3,
    ]
    new_assigns, new_roots = _share(assigns, roots)
    assert new_roots != roots  # something was shared
    for _ in range(2000):
        values = {s: rng.uniform(-2, 2) * 10.0 ** rng.randint(-5, 5) for s in (q0, q1, q2, q3)}
        before = _evaluate(assigns, roots, values)
        after = _evaluate(new_assigns, new_roots, values)
        assert before == after


def test_to_matrix_computes_each_doubled_product_once():
    prog = LoweredProgram(spec.OPS["to_matrix"], Build(FLOAT64, "ordinary"), False)
    products = [s.expr for s in prog.values if s.expr.is_Mul]
    # six off-diagonal products and three doublings, each one statement, none left in the
    # outputs (which are sums of two names, or of the squares)
    assert len(products) == 9
    for out in prog.outputs:
        for term in sp.Add.make_args(out):
            assert not (term.is_Mul and len(term.free_symbols) > 1), (out, term)
