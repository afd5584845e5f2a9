"""The derivation: what an entry's program is, and its Jacobians by forward mode.

A :class:`Program` is straight-line code (bindings, then outputs) that building an entry's
function records (spec.vocabulary.Builder; spec.registry.Op.program makes one per build);
:func:`quotient` is how its divisions are evaluated in floating point.  :func:`differentiate`
derives the :class:`JacobianProgram` from it by the forward-mode chain rule
(:func:`chain_rule`, selects arm by arm, through waists); spec.tangent_program derives the
tangent-space Jacobians from that.  Nothing here knows the registry: an entry is read
through the programs it gives.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp


def quotient(e: sp.Mul):
    """Split a product into (numerator, [divisor, ...]) when it has negative integer powers,
    else None: how a program's a * b^-2 is evaluated in floating point, a / b / b, never
    a * (1 / (b * b)).

    The product of divisors underflows or overflows long before the quotients do (e.g. at
    b = 1e-300), so every target prints a quotient this way and the vectors' reference
    evaluation (conformance/reference.py) follows the same rule: the expected value is what
    a correct evaluation of the program in the format gives.
    """
    num, dens = [], []
    for f in e.args:
        if f.is_Pow and f.exp.is_Integer and f.exp < 0 and not f.base.is_Number:
            dens.extend([f.base] * int(-f.exp))
        else:
            num.append(f)
    if not dens:
        return None
    return sp.Mul(*num), dens


@dataclass
class Program:
    """Straight-line code: ``bindings`` are (symbol, expr) in evaluation order.

    ``assumptions`` (ordinary build only): boolean expressions over inputs and bindings;
    the program computes the entry wherever all of them hold (and the full program is the
    fallback elsewhere).  The full build has none.
    """

    inputs: list  # per input argument, its flat list of symbols
    bindings: list
    outputs: list
    assumptions: list = field(default_factory=list)
    notes: dict = field(default_factory=dict)  # branch condition -> why it exists
    products: list = field(default_factory=list)  # (result, q, p): entries of each hamilton(q, p)
    waists: set = field(default_factory=set)  # bound symbols differentiated through (see waist)


@dataclass
class JacobianProgram:
    inputs: list
    bindings: list
    outputs: list
    jacobians: list  # per input argument: rows (out_size) of entries (arg size)
    assumptions: list = field(default_factory=list)
    n_value_bindings: int = 0  # bindings[:n] are the value program's, in its order


# a binding with more selects than this inside it is differentiated as a whole (arm by arm
# would make 2^k copies of it); the spec names its selects (let), so few bindings have two
ARM_SPLIT_LIMIT = 3


def _selects(expr) -> list:
    """The selects (Piecewise) of expr that are not inside another one, outermost first."""
    found: list = []

    def visit(e):
        if isinstance(e, sp.Piecewise):
            if e not in found:
                found.append(e)
            return
        for a in e.args:
            visit(a)

    visit(expr)
    return found


def chain_rule(expr, tangent: dict, known) -> dict:
    """{column j: d expr / d column j}, with tangent[s][j] the derivatives of the symbols
    ``known`` that expr reads (missing: 0).  A select is differentiated arm by arm,
    where(c, a, b)' = where(c, a', b') (the condition is piecewise constant), rather than by
    SymPy's rule, which gives [c] a' + [not c] b' with 0/1 indicators: that form needs both
    arms' derivatives wherever either is taken, and 0 * inf = NaN from the arm not taken; the
    arm-wise one lets each branch compute only its own derivative work."""
    expr = sp.sympify(expr)
    selects = _selects(expr)
    if selects and len(selects) <= ARM_SPLIT_LIMIT:
        first = selects[0]
        arms = [(chain_rule(expr.xreplace({first: a}), tangent, known), c) for a, c in first.args]
        cols = sorted(set().union(*[d.keys() for d, _ in arms]))
        out = {j: sp.Piecewise(*[(d.get(j, sp.Integer(0)), c) for d, c in arms]) for j in cols}
        return {j: v for j, v in out.items() if v != 0}
    d: dict = {}
    for s in sorted(expr.free_symbols & known, key=lambda x: x.name):
        ts = tangent.get(s)
        if not ts:
            continue
        de = sp.diff(expr, s)
        if de == 0:
            continue
        for j, dsj in ts.items():
            d[j] = d.get(j, sp.Integer(0)) + de * dsj
    return {j: d[j] for j in sorted(d) if d[j] != 0}


def differentiate(prog: Program) -> JacobianProgram:
    """Values and every d_<arg> of ``prog``, by the forward-mode chain rule.

    Each binding t = e(s...) gets tangent bindings dt/dx_j = sum_s de/ds ds/dx_j, so
    expression size stays linear in the program (composed entries such as slerp would
    otherwise swell exponentially).
    """
    xs = [x for arg in prog.inputs for x in arg]
    bindings = list(prog.bindings)
    # tangent[s][j] = d s / d column j for inputs and bound symbols (missing = 0); the
    # columns are the inputs, then one per component of a waist (after the inputs')
    tangent = {x: {j: sp.Integer(1)} for j, x in enumerate(xs)}
    known = set(xs)
    through: dict = {}  # waist column -> d waist / d (columns before it)

    def total(expr):
        return chain_rule(expr, tangent, known)

    def bound(sym, d, tag="d"):
        out = {}
        for j, v in d.items():
            if v.is_Atom:
                out[j] = v
            else:
                ds = sp.Symbol(f"{sym.name}_{tag}{j}", real=True)
                bindings.append((ds, v))
                out[j] = ds
        return out

    def composed(d):
        """d in the input columns alone: an earlier waist's column through its own row."""
        out: dict = {}
        for j, v in d.items():
            for i, u in through[j].items() if j in through else ((j, sp.Integer(1)),):
                out[i] = out.get(i, sp.Integer(0)) + v * u
        return out

    for sym, expr in prog.bindings:
        known.add(sym)
        tangent[sym] = bound(sym, total(expr))
        if sym in prog.waists:
            # a waist after another (slerp's a and b, scalars of r) is composed here, once,
            # rather than once per output row that reads it
            row = tangent[sym]
            if any(j in through for j in row):
                row = bound(sym, composed(row), "D")
            column = len(xs) + len(through)
            through[column] = row
            tangent[sym] = {column: sp.Integer(1)}
    rows = [total(e) for e in prog.outputs]
    for column in sorted(through, reverse=True):
        for r in rows:
            c = r.pop(column, None)
            if c is not None:
                for j, v in through[column].items():
                    r[j] = r.get(j, sp.Integer(0)) + c * v
    jacobians = []
    start = 0
    for arg in prog.inputs:
        idx = range(start, start + len(arg))
        jacobians.append([[r.get(j, sp.Integer(0)) for j in idx] for r in rows])
        start += len(arg)
    return JacobianProgram(prog.inputs, bindings, prog.outputs, jacobians, list(prog.assumptions), len(prog.bindings))
