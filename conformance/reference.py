"""The spec evaluated in high precision (mpmath): the source of every expected value.

Each entry's straight-line program (bindings, outputs and symbolically derived Jacobians)
is printed once as a Python function and evaluated at ``DIGITS`` significant digits on the
exact values of double inputs, in the IEEE 754 arithmetic of :mod:`conformance.ieee`.  No
float implementation is involved.  The entry's ``error_scale`` and ``conditioning`` (plain
functions of its inputs) are evaluated here too.
"""

from __future__ import annotations

import functools

import mpmath
import sympy as sp
from sympy.printing.precedence import PRECEDENCE
from sympy.printing.pycode import MpmathPrinter

from spec.derivation import quotient
from spec.vocabulary import identifier

from . import catalog, ieee

DIGITS = 60


class _Printer(MpmathPrinter):
    def _print_Pow(self, e, rational=False):
        base, ex = e.args
        if ex == sp.Rational(1, 2):
            return f"_sqrt({self._print(base)})"
        if ex.is_negative:
            return f"_inv({self._print(sp.Pow(base, -ex))})"
        return super()._print_Pow(e, rational)

    def _print_Mul(self, e):
        split = quotient(e)  # (over- or underflow: ieee R3, R10)
        if split is not None:
            num, dens = split
            return (
                "("
                + self.parenthesize(num, PRECEDENCE["Mul"])
                + "".join("/" + self.parenthesize(d, PRECEDENCE["Pow"]) for d in dens)
                + ")"
            )
        # plain products otherwise, so that a lone negative power goes through _inv
        return "(" + "*".join(self.parenthesize(a, PRECEDENCE["Mul"]) for a in e.args) + ")"

    def _print_Norm(self, e):
        return "_hypot(" + ", ".join(self._print(a) for a in e.args) + ")"

    def _print_log1p(self, e):
        return f"mpmath.log1p({self._print(e.args[0])})"

    def _print_Symbol(self, e):
        return identifier(e).lstrip("_") if e.name.startswith("_t") else e.name


def _op(name):
    return catalog.entry(name)  # quatspec's entry, or a user's (conformance.catalog)


def _compiled(name: str, with_jacobians: bool):
    return _compiled_in(catalog.generation(), name, with_jacobians)


@functools.cache
def _compiled_in(generation: int, name: str, with_jacobians: bool):
    op = _op(name)
    pr = _Printer({"fully_qualified_modules": True})
    if with_jacobians:
        jprog = op.jacobian_program()
        inputs, bindings = jprog.inputs, jprog.bindings
        results = list(jprog.outputs) + [e for jac in jprog.jacobians for row in jac for e in row]
    else:
        vprog = op.program()
        inputs, bindings = vprog.inputs, vprog.bindings
        results = list(vprog.outputs)
    args = [pr._print(x) for arg in inputs for x in arg]
    lines = [f"def _f({', '.join(args)}):"]
    for sym, expr in bindings:
        lines.append(f"    {pr._print(sym)} = {pr._print(expr)}")
    lines.append("    return [" + ", ".join(pr._print(sp.sympify(r)) for r in results) + "]")
    ns = {"mpmath": ieee.MATH, "_inv": ieee.inv, "_sqrt": ieee.sqrt, "_hypot": ieee.hypot}
    exec("\n".join(lines), ns)  # noqa: S102 - source printed from our own spec
    return ns["_f"], op


def to_mp(x):
    return mpmath.mpf(x)  # exact for every double, including inf and nan


OVERFLOW_FINDINGS: list = []
"""Whenever R3 or R10 (conformance.ieee) changed a value during an evaluation, the program
is evaluated again with mpmath's unbounded exponent range.  If that gives a result (value
or Jacobian entry) that is representable -- finite, below DBL_MAX -- but the IEEE
evaluation does not agree with it to 1e-12 relative, the spec's printed program overflows
an intermediate where the answer itself does not overflow: a numerics defect of the spec
entry, which R3 must not hide.  Each such (op, inputs, index, ieee, math) is appended here;
the vector build tags those cases range-defect and lists them (conformance/vectors.py)."""


def _run(fn, flat, overflow):
    ieee.MODE.ieee_overflow = overflow
    ieee.MODE.overflowed = False
    try:
        with mpmath.workdps(DIGITS):
            res = [ieee.R.of(r) for r in fn(*[ieee.R.of(x) for x in flat])]
    finally:
        ieee.MODE.ieee_overflow = True
    return res


def _agree(a, b):
    if ieee.isnan(a.v) or ieee.isnan(b.v) or mpmath.isinf(a.v) or mpmath.isinf(b.v):
        return False
    return abs(a.v - b.v) <= mpmath.mpf(10) ** -12 * max(abs(a.v), abs(b.v))


def _flat_inputs(op, inputs, keep_mpf=True):
    flat: list = []
    for a in op.inputs:
        v = inputs[a.name]
        vals = [v] if a.shape == () else list(v)
        if len(vals) != a.size:
            raise ValueError(f"{op.name}: input {a.name!r} needs {a.size} values, got {len(vals)}")
        # doubles exactly (with their sign of zero); mpf inputs at their own precision, so
        # that derivative oracles can perturb inputs below double resolution
        flat.extend(x if keep_mpf and isinstance(x, mpmath.mpf) else float(x) for x in vals)
    return flat


def evaluate_ieee(name: str, inputs: dict, with_jacobians: bool = False) -> list:
    """The flat results (outputs, then Jacobians) as :class:`conformance.ieee.R` values
    (signed zeros kept)."""
    fn, op = _compiled(name, with_jacobians)
    flat = _flat_inputs(op, inputs)
    res = _run(fn, flat, overflow=True)
    if ieee.MODE.overflowed:
        exact = _run(fn, flat, overflow=False)
        for i, (x, m) in enumerate(zip(res, exact)):
            representable = mpmath.isfinite(m.v) and abs(m.v) < ieee.OVERFLOW
            if representable and not _agree(x, m):
                OVERFLOW_FINDINGS.append((name, dict(inputs), i, float(x), mpmath.nstr(m.v, 17)))
    return res


def evaluate(name: str, inputs: dict, with_jacobians: bool = False):
    """Evaluate entry ``name`` at ``inputs`` ({arg: float or flat list}) in high precision.

    Returns ``(outputs, jacobians)``: outputs as {name: flat list of mpf}, jacobians as
    {"d_<arg>": flat row-major list of mpf} (empty without ``with_jacobians``).  The
    vector set does not record the sign of zero (mpf has none; conformance.ieee R1 says
    how it is tracked during the evaluation).
    """
    _, op = _compiled(name, with_jacobians)
    res = [x.v for x in evaluate_ieee(name, inputs, with_jacobians)]
    outs, k = {}, 0
    for a in op.outputs:
        outs[a.name] = res[k : k + a.size]
        k += a.size
    jacs = {}
    if with_jacobians:
        for a, rows in zip(op.inputs, op.jacobian_program().jacobians):
            n = len(rows) * len(rows[0])
            jacs[f"d_{a.name}"] = res[k : k + n]
            k += n
    return outs, jacs


def _hypot_mp(*a):
    return mpmath.sqrt(sum(x * x for x in a))


def _input_function(name: str, field: str):
    """The entry's ``error_scale`` or ``conditioning`` as an mpmath function of its flat
    inputs (built once)."""
    return _input_function_in(catalog.generation(), name, field)


@functools.cache
def _input_function_in(generation: int, name: str, field: str):
    op = _op(name)
    syms = [x for arg in op.flat_symbols() for x in arg]
    expr = getattr(op, field)(*op.symbols())
    return sp.lambdify(syms, expr, modules=[{"Norm": _hypot_mp}, "mpmath"])


def _evaluate_input_function(name: str, field: str, inputs: dict):
    """The value of the entry's ``field`` function at the inputs (NaN where mpmath cannot
    evaluate it: a division by zero or a complex intermediate)."""
    op = _op(name)
    values = _flat_inputs(op, inputs, keep_mpf=False)
    with mpmath.workdps(DIGITS):
        try:
            v = _input_function(name, field)(*[to_mp(x) for x in values])
            return mpmath.mpf(v)
        except (ZeroDivisionError, ValueError, TypeError):
            return mpmath.mpf("nan")


def error_scale(name: str, inputs: dict):
    """The scale errors of entry ``name`` are measured against, or None for the default."""
    if _op(name).error_scale is None:
        return None
    s = _evaluate_input_function(name, "error_scale", inputs)
    # At bad inputs (dt = 0, NaN, inf, |q| = 0) the entry's own scale is 0, inf or NaN and
    # would make every error 0 or NaN: measure against the default (largest output) there.
    if not mpmath.isfinite(s) or s == 0:
        return None
    return s


def conditioning(name: str, inputs: dict):
    """The entry's condition number at the inputs (spec.registry.op ``conditioning``), an mpf
    (NaN or inf at bad inputs), or None if the entry declares none."""
    if _op(name).conditioning is None:
        return None
    return _evaluate_input_function(name, "conditioning", inputs)
