"""Checks a spec entry before anything is printed, so that a malformed entry fails
`make generate` with one line naming the entry and what is wrong:

- the entry builds (declared shapes match what it returns; SpecError from spec.core);
- it uses only the vocabulary every target can print (KNOWN_FUNCTIONS) and no symbol that
  is neither an input nor a named intermediate;
- every side of every where() is finite at a set of ordinary edge inputs (identity, -q,
  angle 1e-300, exactly 180 deg, a generic rotation): targets evaluate both sides, so an
  untaken side that is inf or NaN there lacks its safe argument (spec.core.guard).
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp
from sympy.codegen.cfunctions import log1p
from sympy.logic.boolalg import BooleanFalse, BooleanTrue

from spec.core import Norm, SpecError

KNOWN_FUNCTIONS = {
    sp.sin,
    sp.cos,
    sp.exp,
    sp.log,
    sp.atan2,
    sp.asin,
    sp.acos,
    sp.atan,
    sp.Abs,
    Norm,
    log1p,
    sp.Piecewise,
}

_UNARY = {
    sp.sin: np.sin,
    sp.cos: np.cos,
    sp.exp: np.exp,
    sp.log: np.log,
    sp.asin: np.arcsin,
    sp.acos: np.arccos,
    sp.atan: np.arctan,
    sp.Abs: np.abs,
    log1p: np.log1p,
}


def _edge_quats():
    h = math.sqrt(0.5)
    return [
        np.array(q, dtype=float)
        for q in (
            [1, 0, 0, 0],
            [-1, 0, 0, 0],
            [1, 1e-300, 0, 0],
            [0, 0.6, -0.8, 0],
            [0.5, 0.5, -0.5, 0.5],
            [-h, 0, h, 0],
            [0.9, 0.3, -0.3, 0.1],
        )
    ]


def _matrix(q):
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (w * y + x * z)],
            [2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (w * x + y * z), w * w - x * x - y * y + z * z],
        ]
    )


def edge_inputs(op):
    """A few ordinary but singular-prone input sets for ``op`` (all finite, unit, dt > 0)."""
    quats = _edge_quats()
    vecs = [np.zeros(3), np.array([1e-300, 0, 0]), np.array([0.3, -0.5, 0.8]), np.array([np.pi, 0, 0])]
    sets = []
    for k in range(len(quats)):
        values = {}
        for i, a in enumerate(op.inputs):
            if a.shape == (4,):
                values[a.name] = quats[(k + 3 * i) % len(quats)]
            elif a.shape == (3,):
                values[a.name] = vecs[(k + i) % len(vecs)]
            elif a.shape == (3, 3):
                values[a.name] = _matrix(quats[k])
            elif a.shape == ():
                values[a.name] = np.float64(0.25)
            else:  # other shapes (a user's entry): ordinary values, zero in one set
                values[a.name] = np.full(a.shape, 0.0 if k == 0 else 0.25 + 0.1 * k)
        sets.append(values)
    # and q0 = q1 for every pair of quaternion inputs (zero differences)
    quat_args = [a.name for a in op.inputs if a.shape == (4,)]
    for q in quats[:4]:
        if len(quat_args) > 1:
            values = dict(sets[0])
            for n in quat_args:
                values[n] = q
            sets.append(values)
    return sets


class _Evaluator:
    """IEEE double evaluation of a straight-line program, checking every where() side."""

    def __init__(self, op, env):
        self.op = op
        self.env = env
        self.memo = {}

    def check(self, expr, context):
        self.context = context
        return self.value(expr)

    def fail(self, e, val):
        raise SpecError(
            self.op,
            f"{self.context}: {sp.sstr(e)[:120]} is {val} at ordinary inputs "
            f"({self.where}); feed the side of where() that is not taken a safe argument (guard)",
        )

    def value(self, e):
        if e in self.memo:
            return self.memo[e]
        v = self._value(e)
        if not isinstance(v, (bool, np.bool_)) and not np.isfinite(v):
            self.fail(e, v)
        self.memo[e] = v
        return v

    def _value(self, e):
        if isinstance(e, (BooleanTrue, BooleanFalse)):
            return bool(e)
        if e.is_Symbol:
            return self.env[e]
        if e.is_Number:
            return np.float64(float(e))
        if isinstance(e, sp.NumberSymbol):
            return np.float64(float(e))
        args = e.args
        if isinstance(e, sp.Piecewise):
            vals = [(self.value(a), self.value(c)) for a, c in args]  # every side, as targets do
            for a, c in vals:
                if c:
                    return a
            return vals[-1][0]
        if isinstance(e, sp.Add):
            return np.float64(sum(self.value(a) for a in args))
        if isinstance(e, sp.Mul):
            out = np.float64(1.0)
            for a in args:
                out = out * self.value(a)
            return out
        if isinstance(e, sp.Pow):
            return np.power(self.value(args[0]), self.value(args[1]))
        if isinstance(e, sp.atan2):
            return np.arctan2(self.value(args[0]), self.value(args[1]))
        if isinstance(e, Norm):
            return np.float64(math.hypot(*[float(self.value(a)) for a in args]))
        if e.func in _UNARY:
            return _UNARY[e.func](self.value(args[0]))
        if isinstance(e, sp.And):
            return all([bool(self.value(a)) for a in args])
        if isinstance(e, sp.Or):
            return any([bool(self.value(a)) for a in args])
        if isinstance(e, sp.Not):
            return not bool(self.value(args[0]))
        if isinstance(e, sp.core.relational.Relational):
            a, b = self.value(e.lhs), self.value(e.rhs)
            return bool({"<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b, "==": a == b, "!=": a != b}[e.rel_op])
        raise SpecError(self.op, f"{self.context}: uses {e.func.__name__}, which no target can print")


def _vocabulary(op, prog):
    known = {x for arg in prog.inputs for x in arg} | {s for s, _ in prog.bindings}
    exprs = [e for _, e in prog.bindings] + list(prog.outputs)
    for e in exprs:
        for f in sp.sympify(e).atoms(sp.Function):
            if f.func not in KNOWN_FUNCTIONS:
                raise SpecError(
                    op,
                    f"uses {f.func.__name__}, which no target can print "
                    f"(known: {', '.join(sorted(k.__name__ for k in KNOWN_FUNCTIONS))})",
                )
        unknown = sp.sympify(e).free_symbols - known
        if unknown:
            raise SpecError(
                op,
                f"refers to {', '.join(sorted(map(str, unknown)))}, which is neither an input nor a named intermediate",
            )


def validate(op):
    """Raise SpecError (one line, naming ``op``) if the entry is malformed."""
    prog = op.jacobian_program()  # builds the entry: shape errors surface here
    _vocabulary(op, prog)
    jac_flat = [e for jac in prog.jacobians for row in jac for e in row]
    for inputs in edge_inputs(op):
        env = {}
        for a, syms in zip(op.inputs, prog.inputs):
            for s, v in zip(syms, np.ravel(inputs[a.name])):
                env[s] = np.float64(v)
        ev = _Evaluator(op, env)
        ev.where = ", ".join(f"{k}={np.round(np.ravel(v), 4).tolist()}" for k, v in inputs.items())
        with np.errstate(all="ignore"):
            for sym, expr in prog.bindings:
                env[sym] = ev.check(expr, f"intermediate {sym.name}")
                ev.memo = {}
            for i, e in enumerate(prog.outputs):
                ev.check(e, f"output {i}")
            for i, e in enumerate(jac_flat):
                ev.check(e, f"Jacobian entry {i}")
