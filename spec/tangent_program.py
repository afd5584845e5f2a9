"""Tangent-space Jacobians of an entry, derived from its ambient Jacobian program.

For an entry f with unit-quaternion inputs, ``<op>_with_tangent_jacobians`` gives its
Jacobians with respect to right perturbations q -> q (x) Exp(d) of each quaternion input
(d in R^3) and plain derivatives with respect to the other inputs; a quaternion output y is
differentiated in its own right tangent, Log(y^-1 (x) y').  By the chain rule on the
ambient Jacobian J = d f / d q (conventions "tangent" and "jacobian_layout"):

    quaternion input:  d/dd_j  q (x) Exp(d) |_(d=0) = q (x) (0, e_j / 2) = L(q) e_(j+1) / 2
    quaternion output: d Log(y^-1 (x) y') = 2 Im(y^-1 (x) dy) = 2 [0 I] L(y*) dy  (|y| = 1)

so the tangent Jacobian is [0 I] L(y*) J L(q) [0; I] (quaternion in and out), J L(q) [0; I] / 2
(quaternion in, other out), 2 [0 I] L(y*) J (other in, quaternion out), or J itself, with
L(q) the matrix of p -> q (x) p.

Simplification: the entries (and the values) are expanded over the entry's inputs and
*opaque* bindings (those that are not rational functions of their arguments, or whose
inlined form would be large: square roots, trigonometric functions, selects), and reduced
modulo |q|^2 = 1 for each quaternion input: w^2 -> 1 - x^2 - y^2 - z^2, the normal form of a
polynomial modulo that relation (numerator and denominator separately).  So
[0 I] L((q (x) p)*) R(p) L(q) [0; I] becomes R(p)^T with no trace of q, and the inverse's
q* / |q|^2 becomes q*.  That is valid for unit quaternion inputs only, which is what the
tangent functions document; they are a different function from the entry's own for
non-unit inputs.

Stated forms: an entry may give its tangent function in closed form instead (``tangent_form``
of spec.registry.op: the Lie-group identities, Sola et al., "A micro Lie theory", written with the
value's own intermediates), which is far smaller than the chain rule through every arm of
the value program.  :func:`stated_program` builds it, for the ordinary build only: the
full-range fallback stays :func:`tangent_program`, and generation checks the two agree at 60
digits (generator.validate).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from sympy.logic.boolalg import Boolean

from .derivation import JacobianProgram, Program, chain_rule
from .errors import SpecError
from .vocabulary import DEFAULT_BUILD, Build, Builder, inputs_in_range

# an inlined binding larger than this (SymPy operations) stays a symbol of its own
INLINE_LIMIT = 80


def left_matrix(q):
    """L(q), with q (x) p = L(q) p (seed eq. 14)."""
    w, x, y, z = q
    return sp.Matrix([[w, -x, -y, -z], [x, w, -z, y], [y, z, w, -x], [z, -y, x, w]])


@dataclass
class TangentProgram(JacobianProgram):
    """A JacobianProgram whose ``jacobians[k]`` are the tangent Jacobians (rows: the output's
    tangent dimension, columns: input k's), with the value program it shares."""

    value: Program | None = None

    def shape(self, k: int) -> tuple:
        rows = self.jacobians[k]
        return (len(rows), len(rows[0]) if rows else 0)


def is_quaternion(arg) -> bool:
    return tuple(arg.shape) == (4,)


def tangent_shapes(op) -> list:
    """(rows, cols) of each d_<arg> of ``<op>_with_tangent_jacobians``: rows the output's
    tangent dimension (3 for one quaternion output, else the output size), columns the
    argument's (3 for a quaternion, else its size)."""
    rows = 3 if len(op.outputs) == 1 and is_quaternion(op.outputs[0]) else op.out_size
    return [(rows, 3 if is_quaternion(a) else a.size) for a in op.inputs]


def _inline_map(bindings, quat_syms):
    """binding symbol -> its expression over inputs and opaque bindings, for the bindings
    that depend on a quaternion input (what the unit reduction can act on) or are a single
    operation (a negated value, as derivatives often are), are rational functions of their
    arguments and stay small when inlined; the others stay symbols."""
    table: dict = {}
    for sym, expr in bindings:
        e = sp.sympify(expr).xreplace(table)
        if e.has(sp.Piecewise) or not (e.free_symbols & quat_syms or _scaled_symbol(e)):
            continue
        if e.is_rational_function(*e.free_symbols) and sp.count_ops(e) <= INLINE_LIMIT:
            table[sym] = e
    return table


def _scaled_symbol(e) -> bool:
    """e is c * s for a number c and a symbol s (a copy or a negated value)."""
    coeff, rest = e.as_coeff_Mul()
    return coeff.is_Number and (rest.is_Symbol or rest.is_Number)


def _reduce_condition(c, quats):
    """A range assumption with its sides reduced (true ones drop out: |q|^2 in range)."""
    if isinstance(c, sp.core.relational.Relational):
        return c.func(unit_reduce(c.lhs, quats), unit_reduce(c.rhs, quats))
    if isinstance(c, (sp.And, sp.Or, sp.Not)):
        return c.func(*[_reduce_condition(a, quats) for a in c.args])
    return c


def _reduce_polynomial(p, quats):
    p = sp.expand(p)
    for w, x, y, z in quats:
        if not p.has(w):
            continue
        rest = 1 - x * x - y * y - z * z
        poly = sp.Poly(p, w)
        p = sp.expand(sum((c * w ** (k % 2) * rest ** (k // 2) for (k,), c in poly.terms()), sp.Integer(0)))
    return p


def unit_reduce(e, quats):
    """e with every quaternion input of ``quats`` (tuples of its symbols) unit: the rational
    parts (numerator and denominator) reduced modulo w^2 = 1 - x^2 - y^2 - z^2; the arms of a
    select and the arguments of a function each reduced on their own (conditions kept)."""
    e = sp.sympify(e)
    if e.is_Atom or isinstance(e, Boolean) or not any(e.has(q[0]) for q in quats):
        return e
    if isinstance(e, sp.Piecewise):
        return sp.Piecewise(*[(unit_reduce(x, quats), c) for x, c in e.args])
    if not e.has(sp.Piecewise) and e.is_rational_function(*e.free_symbols):
        num, den = sp.fraction(sp.together(e))
        num, den = _reduce_polynomial(num, quats), _reduce_polynomial(den, quats)
        return num / den if not den.is_number else sp.expand(num / den)
    return e.func(*[unit_reduce(a, quats) for a in e.args])


def rotation_matrix(q):
    """R(q) in the homogeneous form (|q|^2 R(q/|q|), seed eq. 5), so that q (x) (0, v) (x) q*
    = (0, R(q) v) for every q."""
    w, x, y, z = q
    return sp.Matrix(
        [
            [w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z],
        ]
    )


class _Forward:
    """Forward mode along the tangent directions: column c of the tangent of a binding is
    its derivative along direction c (a quaternion input's right perturbation q (x) (0, e_j/2),
    or a unit step of another input's component); tangent bindings are named <sym>_t<c>."""

    def __init__(self, prog, seeds):
        self.tangent = dict(seeds)  # symbol -> {column: expr}
        self.known = set(seeds)
        self.bindings: list = []
        for sym, expr in prog.bindings:
            d = self.total(expr)
            self.known.add(sym)
            self.tangent[sym] = {}
            for c, v in d.items():
                if _scaled_symbol(v):
                    self.tangent[sym][c] = v
                else:
                    t = sp.Symbol(f"{sym.name}_t{c}", real=True)
                    self.bindings.append((t, v))
                    self.tangent[sym][c] = t

    def total(self, expr) -> dict:
        return chain_rule(expr, self.tangent, self.known)

    def column_matrix(self, exprs, n) -> sp.Matrix:
        rows = [self.total(e) for e in exprs]
        return sp.Matrix(len(rows), n, lambda i, c: rows[i].get(c, sp.Integer(0)))


class _Chain:
    """Right tangents of the quaternions of a program: T(X), 3 x n, with
    Log(X^-1 (x) X') = T(X) d to first order, by the group's chain rule where X is an input,
    a Hamilton product a (x) b (T = R(b)^T T(a) + T(b)) or a conjugate a* (T = -R(a) T(a)),
    and by the ambient derivative, 2 Im(X* dX), elsewhere.  For unit quaternions."""

    def __init__(self, prog, forward, input_blocks, n):
        self.forward, self.n = forward, n
        self.inputs = input_blocks  # tuple of an input's symbols -> its first column
        self.bound = dict(prog.bindings)
        self.products = prog.products

    def _same(self, xs, ys) -> bool:
        return all(x == y or self.bound.get(x) == y for x, y in zip(xs, ys))

    def of(self, X) -> sp.Matrix:
        X = tuple(X)
        if X in self.inputs:
            c = self.inputs[X]
            return sp.Matrix(3, self.n, lambda i, j: 1 if j == c + i else 0)
        for result, a, b in self.products:
            if self._same(X, result):
                return rotation_matrix(b).T * self.of(a) + self.of(b)
        a = (X[0], -X[1], -X[2], -X[3])
        if a in self.inputs:
            return -rotation_matrix(a) * self.of(a)
        dX = self.forward.column_matrix(X, self.n)
        return 2 * left_matrix([X[0], -X[1], -X[2], -X[3]])[1:, :] * dX


def _signed_terms(terms: dict):
    """sum of key * coefficient, each coefficient with its sign taken out where it has more
    negative terms (-v (a + b) rather than v (-a - b)), so that the same polynomial of the
    quaternions appears as one expression wherever it is used."""
    out = []
    for key, c in terms.items():
        c = sp.expand(c)
        out.append(sp.Mul(-1, key, -c, evaluate=False) if c.could_extract_minus_sign() else key * c)
    return sp.Add(*out)


def _simplest(e, inline, quats, others=()):
    """The unit-reduced form of e where it is smaller than e itself, else e.  The reduced
    polynomial is collected in the non-quaternion inputs ``others``: its coefficients are
    then polynomials of the quaternions alone (rotate's d_q: the entries of R(q) that d_v
    is made of), which common-subexpression elimination shares between the entries."""
    reduced = unit_reduce(sp.sympify(e).xreplace(inline), quats)
    if others and reduced.free_symbols & set(others):
        collected = _signed_terms(sp.collect(reduced, list(others), evaluate=False))
        if sp.count_ops(collected) <= sp.count_ops(reduced):
            reduced = collected
    elif isinstance(reduced, sp.Add) and reduced.could_extract_minus_sign():
        reduced = sp.Mul(-1, -reduced, evaluate=False)  # the same polynomial as elsewhere, negated
    return reduced if sp.count_ops(reduced) <= sp.count_ops(e) else e


def tangent_program(op, build: Build = DEFAULT_BUILD) -> TangentProgram:
    vp = op.program(build)
    syms = vp.inputs
    quats = [tuple(q) for a, q in zip(op.inputs, syms) if is_quaternion(a)]
    # the tangent directions: 3 per quaternion input, one per component of any other
    seeds, blocks, col = {}, {}, 0
    for a, xs in zip(op.inputs, syms):
        if is_quaternion(a):
            L = left_matrix(xs)
            for i, x in enumerate(xs):
                seeds[x] = {col + j: L[i, j + 1] / 2 for j in range(3) if L[i, j + 1] != 0}
            blocks[tuple(xs)] = col
            col += 3
        else:
            for x in xs:
                seeds[x] = {col: sp.Integer(1)}
                col += 1
    n = col
    forward = _Forward(vp, seeds)
    if len(op.outputs) == 1 and is_quaternion(op.outputs[0]):
        J = _Chain(vp, forward, blocks, n).of(vp.outputs)
    else:
        J = forward.column_matrix(vp.outputs, n)
    bindings = list(vp.bindings) + forward.bindings
    inline = _inline_map(bindings, {x for q in quats for x in q})
    others = [x for a, xs in zip(op.inputs, syms) if not is_quaternion(a) for x in xs]
    outputs = [_simplest(e, inline, quats, others) for e in vp.outputs]
    J = J.applyfunc(lambda e: _simplest(e, inline, quats, others))
    jacobians, col = [], 0
    for a, xs in zip(op.inputs, syms):
        width = 3 if is_quaternion(a) else len(xs)
        jacobians.append([list(J[i, col : col + width]) for i in range(J.rows)])
        col += width
    # the range assumptions, for unit quaternions (|q|^2 = 1 is in range)
    assumptions = [_reduce_condition(sp.sympify(c).xreplace(inline), quats) for c in vp.assumptions]
    assumptions = [c for c in assumptions if c is not sp.true]
    value = Program(vp.inputs, list(vp.bindings), outputs, assumptions, dict(vp.notes))
    return TangentProgram(syms, bindings, outputs, jacobians, assumptions, len(vp.bindings), value=value)


def stated_program(op, build: Build) -> TangentProgram:
    """The tangent program ``op.tangent_form`` states: its outputs, then one Jacobian per
    input (shapes of :func:`tangent_shapes`), built as an entry's program is (lets, where()s,
    range assumptions with the inputs-in-range check first); the bindings the values (and the
    range checks) need come first, the Jacobians' after them."""
    builder = Builder(build)
    syms = op.symbols()
    res = op.run(op.tangent_form, builder, "tangent_form failed")
    res = tuple(res) if isinstance(res, (tuple, list)) else (res,)
    shapes = tangent_shapes(op)
    if len(res) != len(op.outputs) + len(op.inputs):
        raise SpecError(
            op, f"tangent_form returned {len(res)} results, want {len(op.outputs)} outputs and {len(shapes)} Jacobians"
        )
    outputs = op.flat_outputs(res, "tangent_form: ")
    jacobians = []
    for arg, (rows, cols), J in zip(op.inputs, shapes, res[len(op.outputs) :]):
        J = sp.Matrix(J) if not isinstance(J, sp.MatrixBase) else J
        if J.shape != (rows, cols):
            raise SpecError(op, f"tangent_form: d_{arg.name} is {J.rows}x{J.cols}, want {rows}x{cols}")
        jacobians.append([list(J.row(i)) for i in range(rows)])
    # a stated form is for finite inputs (in the ordinary range, as every ordinary program):
    # where an input is inf or NaN the derived full program, and its IEEE behaviour, applies
    assumptions = [c for c in inputs_in_range(syms, build.fmt) if c is not sp.true] + list(builder.assumptions)
    # the value program: the bindings the outputs and the checks reach, in their order
    bound = dict(builder.bindings)
    need: set = set()
    todo = [s for e in outputs + assumptions for s in sp.sympify(e).free_symbols]
    while todo:
        s = todo.pop()
        if s in bound and s not in need:
            need.add(s)
            todo.extend(sp.sympify(bound[s]).free_symbols)
    first = [(s, e) for s, e in builder.bindings if s in need]
    rest = [(s, e) for s, e in builder.bindings if s not in need]
    inputs = op.flat_symbols()
    value = Program(inputs, first, outputs, assumptions, dict(builder.notes), builder.products)
    return TangentProgram(inputs, first + rest, outputs, jacobians, assumptions, len(first), value=value)


class TangentEntry:
    """``<op>_with_tangent_jacobians`` seen as an entry of its own (the vector set has one
    document ``<op>_tangent`` per such function): the base entry's facts (doc, tolerance,
    conditioning, ...), its tangent program as the Jacobian program, its value program as
    the program."""

    def __init__(self, op):
        self.base = op
        self.name = f"{op.name}_tangent"
        self.function = f"{op.name}_with_tangent_jacobians"
        self.doc = f"{op.doc} For unit quaternion inputs, with Jacobians in the tangent space (convention 'tangent')."
        for field in (
            "eq",
            "inputs",
            "outputs",
            "tolerance_eps",
            "singular",
            "group",
            "error_scale",
            "conditioning",
            "near_singular",
            "rounding_decided",
            "discontinuous",
            "formula",
            "input_roles",
            "out_size",
        ):
            setattr(self, field, getattr(op, field))
        self.jacobian_shapes = tangent_shapes(op)
        self.unit_quaternion_inputs = True  # its cases: quaternions unit to rounding (or not finite)
        self.origin, self.where = op.origin, op.where  # (a user's entry: its file, for errors)

    def symbols(self):
        return self.base.symbols()

    def flat_symbols(self):
        return self.base.flat_symbols()

    def program(self, build: Build = DEFAULT_BUILD) -> Program:
        value = self.base.tangent_program(build).value
        assert value is not None
        return value

    def jacobian_program(self, build: Build = DEFAULT_BUILD) -> TangentProgram:
        return self.base.tangent_program(build)


def tangent_entries(ops) -> dict:
    """{name: TangentEntry} of the entries of ``ops`` that declare tangent_jacobians."""
    return {e.name: e for e in (TangentEntry(op) for op in ops.values() if op.tangent_jacobians)}
