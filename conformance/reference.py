"""The spec evaluated in high precision (mpmath): the source of every expected value.

Each entry's straight-line program (bindings, outputs and symbolically derived Jacobians)
is printed once as an mpmath function and evaluated at ``DIGITS`` significant digits on
the exact values of double inputs.  No float implementation is involved.
"""
from __future__ import annotations

import functools

import mpmath
import sympy as sp
from sympy.printing.precedence import PRECEDENCE
from sympy.printing.pycode import MpmathPrinter

DIGITS = 60


def _inv(x):
    """1/x with IEEE's answer at zero (mpmath raises): +-inf, or nan for nan."""
    if x == 0:
        return mpmath.inf  # mpmath has no signed zero; the spec never divides by a signed 0
    return 1 / x


def _sqrt(x):
    """Real square root; nan for negative arguments, as IEEE (mpmath would go complex)."""
    return mpmath.nan if x < 0 else mpmath.sqrt(x)


class _Printer(MpmathPrinter):
    def _print_Pow(self, e, rational=False):
        base, ex = e.args
        if ex == sp.Rational(1, 2):
            return f"_sqrt({self._print(base)})"
        if ex.is_negative:
            return f"_inv({self._print(sp.Pow(base, -ex))})"
        return super()._print_Pow(e, rational)

    def _print_Mul(self, e):
        # plain products, so that a negative power goes through _inv rather than "/"
        return "(" + "*".join(self.parenthesize(a, PRECEDENCE["Mul"]) for a in e.args) + ")"

    def _print_Norm(self, e):
        return "mpmath.sqrt(" + " + ".join(f"({self._print(a)})**2" for a in e.args) + ")"

    def _print_log1p(self, e):
        return f"mpmath.log1p({self._print(e.args[0])})"

    def _print_Symbol(self, e):
        return e.name.lstrip("_") if e.name.startswith("_t") else e.name


@functools.lru_cache(maxsize=None)
def _compiled(name: str, with_jacobians: bool):
    import spec

    op = spec.OPS[name]
    pr = _Printer({"fully_qualified_modules": True})
    if with_jacobians:
        prog = op.jacobian_program()
        results = list(prog.outputs) + [e for jac in prog.jacobians for row in jac for e in row]
    else:
        prog = op.program()
        results = list(prog.outputs)
    args = [pr._print(x) for arg in prog.inputs for x in arg]
    lines = [f"def _f({', '.join(args)}):"]
    for sym, expr in prog.bindings:
        lines.append(f"    {pr._print(sym)} = {pr._print(expr)}")
    lines.append("    return [" + ", ".join(pr._print(sp.sympify(r)) for r in results) + "]")
    ns = {"mpmath": mpmath, "_inv": _inv, "_sqrt": _sqrt}
    exec("\n".join(lines), ns)  # noqa: S102 - source printed from our own spec
    return ns["_f"], op


def to_mp(x):
    return mpmath.mpf(x)  # exact for every double, including inf and nan


def evaluate(name: str, inputs: dict, with_jacobians: bool = False):
    """Evaluate entry ``name`` at ``inputs`` ({arg: float or flat list}) in high precision.

    Returns ``(outputs, jacobians)``: outputs as {name: flat list of mpf}, jacobians as
    {"d_<arg>": flat row-major list of mpf} (empty without ``with_jacobians``).
    """
    fn, op = _compiled(name, with_jacobians)
    flat = []
    for a in op.inputs:
        v = inputs[a.name]
        vals = [v] if a.shape == () else list(v)
        if len(vals) != a.size:
            raise ValueError(f"{name}: input {a.name!r} needs {a.size} values, got {len(vals)}")
        flat.extend(to_mp(x) for x in vals)
    with mpmath.workdps(DIGITS):
        res = fn(*flat)
        res = [mpmath.mpf(r) for r in res]
    outs, k = {}, 0
    for a in op.outputs:
        outs[a.name] = res[k:k + a.size]
        k += a.size
    jacs = {}
    if with_jacobians:
        n = op.out_size
        for a in op.inputs:
            jacs[f"d_{a.name}"] = res[k:k + n * a.size]
            k += n * a.size
    return outs, jacs


def error_scale(name: str, inputs: dict):
    """The scale errors of entry ``name`` are measured against, or None for the default."""
    import spec

    op = spec.OPS[name]
    if op.error_scale is None:
        return None
    syms = op.symbols()
    expr = op.error_scale(*syms)
    subs = {}
    for a, s in zip(op.inputs, syms):
        v = inputs[a.name]
        if a.shape == ():
            subs[s] = v
        else:
            for x, val in zip(list(s), list(v)):
                subs[x] = val
    f = sp.lambdify(list(subs), expr, modules=[{"Norm": lambda *a: mpmath.sqrt(sum(x * x for x in a))}, "mpmath"])
    with mpmath.workdps(DIGITS):
        return mpmath.mpf(f(*[to_mp(v) for v in subs.values()]))
