"""NumPy target: the `quatspec` Python package, one module per spec group.

Every function broadcasts over leading axes; where() becomes np.where, and the spec's safe
arguments keep both sides finite, so no NumPy warning is ever raised.
"""
from __future__ import annotations

from pathlib import Path

import jinja2
import sympy as sp
from sympy.printing.numpy import NumPyPrinter

from ...printing import doc_lines, double_literal, fingerprint, local_name, quotient

NAME = "numpy"
OUT_DIR = "python/quatspec"


class Printer(NumPyPrinter):
    def __init__(self):
        super().__init__({"fully_qualified_modules": True, "allow_unknown_functions": False})
        self.module_imports.clear()

    def _print_Symbol(self, e):
        return local_name(e)

    def _print_Rational(self, e):
        return double_literal(e)

    def _print_Integer(self, e):
        return double_literal(e)

    def _print_Float(self, e):
        return double_literal(e)

    def _print_Pi(self, e):
        return double_literal(sp.pi)

    def _print_Pow(self, e, rational=False):
        base, ex = e.args
        b = self.parenthesize(base, 100)
        if ex == sp.Rational(1, 2):
            return f"np.sqrt({self._print(base)})"
        if ex.is_Integer and 1 <= ex <= 4:
            return "(" + "*".join([b] * int(ex)) + ")"
        if ex.is_Integer and -4 <= ex <= -1:
            return "(1.0/(" + "*".join([b] * int(-ex)) + "))"
        return f"np.power({self._print(base)}, {self._print(ex)})"

    def _print_Mul(self, e):
        split = quotient(e)
        if split is None:
            return super()._print_Mul(e)
        num, dens = split
        return "(" + self.parenthesize(num, 50) + "".join("/" + self.parenthesize(d, 100) for d in dens) + ")"

    def _print_Norm(self, e):
        a = [self._print(x) for x in e.args]
        if len(a) == 2:
            return f"np.hypot({a[0]}, {a[1]})"
        if len(a) == 3:
            return f"np.hypot(np.hypot({a[0]}, {a[1]}), {a[2]})"
        return f"np.hypot(np.hypot({a[0]}, {a[1]}), np.hypot({a[2]}, {a[3]}))"

    def _print_log1p(self, e):
        return f"np.log1p({self._print(e.args[0])})"

    def _print_Piecewise(self, e):
        (a, cond), (b, _) = e.args
        return f"np.where({self._print(cond)}, {self._print(a)}, {self._print(b)})"

    def _print_Relational(self, e):
        return f"({self._print(e.lhs)} {e.rel_op} {self._print(e.rhs)})"

    def _print_And(self, e):
        return "(" + " & ".join(self._print(a) for a in e.args) + ")"

    def _print_Or(self, e):
        return "(" + " | ".join(self._print(a) for a in e.args) + ")"

    def _print_Not(self, e):
        return f"(~{self._print(e.args[0])})"

    def _print_Abs(self, e):
        return f"np.abs({self._print(e.args[0])})"

    def _print_Function(self, e):
        name = {"sin": "sin", "cos": "cos", "exp": "exp", "log": "log", "atan2": "arctan2",
                "asin": "arcsin", "acos": "arccos", "atan": "arctan", "sqrt": "sqrt"}.get(e.func.__name__)
        if name is None:
            raise NotImplementedError(f"numpy printer: no rendering for {e.func.__name__}")
        return f"np.{name}(" + ", ".join(self._print(a) for a in e.args) + ")"

    _print_sin = _print_cos = _print_exp = _print_log = _print_atan2 = _print_Function
    _print_asin = _print_acos = _print_atan = _print_Function


def _function(lw, printer, jac):
    op = lw.op
    used = lw.free_symbols()
    body = []
    for a, syms in zip(op.inputs, lw.inputs):
        if a.shape == ():
            continue
        for i, s in enumerate(syms):
            if s in used:
                idx = i if len(a.shape) == 1 else f"{i // a.shape[1]}, {i % a.shape[1]}"
                body.append(f"{local_name(s)} = {a.name}[..., {idx}]")
    blocks = [lw.values]
    if jac:
        blocks += [lw.shared_jacobian_temps] + list(lw.jacobian_temps)
    for block in blocks:
        for asg in block:
            body.append(f"{local_name(asg.target)} = {printer.doprint(asg.expr)}")
    results = []
    k = 0
    for a in op.outputs:
        items = [printer.doprint(lw.outputs[k + i]) for i in range(a.size)]
        k += a.size
        results.append((a.name, a.shape, items))
    if jac:
        for a, rows in zip(op.inputs, lw.jacobians):
            items = [printer.doprint(e) for row in rows for e in row]
            results.append((f"d_{a.name}", (op.out_size, a.size), items))
    return body, results


def render(ops, lowered, conventions):
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(Path(__file__).parent / "templates"),
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    printer = Printer()
    groups: dict = {}
    for op in ops:
        groups.setdefault(op.group, []).append(op)
    files = {}
    for group, members in groups.items():
        funcs = []
        for op in members:
            for jac in (False, True):
                body, results = _function(lowered[(op.name, jac)], printer, jac)
                funcs.append({"op": op, "jac": jac, "doc": doc_lines(op), "body": body, "results": results})
        files[f"{OUT_DIR}/{group}.py"] = env.get_template("group.py.j2").render(group=group, funcs=funcs)
    files[f"{OUT_DIR}/__init__.py"] = env.get_template("__init__.py.j2").render(
        groups=groups, conventions=conventions)
    files[f"{OUT_DIR}/_validate.py"] = env.get_template("_validate.py.j2").render()
    files[f"{OUT_DIR}/_random.py"] = env.get_template("_random.py.j2").render()
    files[f"{OUT_DIR}/_native.py"] = env.get_template("_native.py.j2").render(fingerprint=fingerprint(ops, lowered))
    return files
