"""Printing helpers shared by every target: exact constants, names, the common printer mixin and templates."""

from __future__ import annotations

import hashlib
from fractions import Fraction

import sympy as sp


def double_literal(value) -> str:
    """The correctly rounded double of an exact constant, printed so it round-trips."""
    if isinstance(value, sp.Rational):
        f = float(Fraction(int(value.p), int(value.q)))
    else:
        f = float(sp.Float(value, 40))
    text = repr(f)
    return text if ("." in text or "e" in text or "n" in text) else text + ".0"


def quotient(e: sp.Mul):
    """Split a product into (numerator, [divisor, ...]) when it has negative integer powers.

    Targets print a * b^-2 as a / b / b rather than a / (b*b): the product of divisors
    underflows or overflows long before the quotients do (e.g. b = 1e-300).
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


def local_name(sym: sp.Symbol) -> str:
    """Spec bindings are `_tN` (and `_tN_dJ`); print them as `tN`, never a reserved name."""
    return sym.name[1:] if sym.name.startswith("_t") else sym.name


def doc_lines(op):
    """The text every target puts in front of an operation (same words everywhere)."""
    eq = f"seed eq. {op.eq}" if op.eq else "beyond the seed"
    ins = ", ".join(f"{a.name}{list(a.shape) if a.shape else ''}" for a in op.inputs)
    outs = ", ".join(f"{a.name}{list(a.shape) if a.shape else ''}" for a in op.outputs)
    return [
        op.doc,
        f"Spec entry `{op.name}` (spec/{op.group}.py), {eq}; inputs {ins} -> outputs {outs}.",
        f"Singular points: {op.singular}.",
        f"Tolerance: {op.tolerance_eps:g} eps normwise against the spec at 60 digits.",
    ]


def fingerprint(ops, lowered) -> str:
    """A digest of every lowered program: the C batch library and the NumPy package that
    loads it carry it, so a library built from another spec is never used."""
    h = hashlib.sha256()
    for op in ops:
        for jac in (False, True):
            lw = lowered[(op.name, jac)]
            h.update(op.name.encode())
            for a in lw.values + lw.shared_jacobian_temps + [a for t in lw.jacobian_temps for a in t]:
                h.update(f"{a.target}={a.expr};".encode())
            h.update(str(lw.outputs).encode())
            h.update(str(lw.jacobians).encode())
    return h.hexdigest()[:16]


class TargetPrinter:
    """What every target's printer does the same way (mixed in before the SymPy printer).

    Exact double constants, the spec's local names, small integer powers as products,
    negative powers as successive quotients (see :func:`quotient`), Norm as nested hypot,
    log1p and plain relations.  A target sets the function names below and prints its own
    where() (Piecewise) and logic.
    """

    SQRT = "sqrt"
    POW = "pow"
    HYPOT = "hypot"
    LOG1P = "log1p"
    FABS = "fabs"

    def _print_Symbol(self, e):
        return local_name(e)

    def _print_Rational(self, e):
        return double_literal(e)

    _print_Integer = _print_Float = _print_Rational

    def _print_Pi(self, e):
        return double_literal(sp.pi)

    def _print_Pow(self, e, rational=False):
        base, ex = e.args
        b = self.parenthesize(base, 100)  # always parenthesize compound bases
        if ex == sp.Rational(1, 2):
            return f"{self.SQRT}({self._print(base)})"
        if ex == -sp.Rational(1, 2):
            return f"(1.0/{self.SQRT}({self._print(base)}))"
        if ex.is_Integer and 1 <= ex <= 4:
            return "(" + "*".join([b] * int(ex)) + ")"
        if ex.is_Integer and -4 <= ex <= -1:
            return "(1.0/(" + "*".join([b] * int(-ex)) + "))"
        return f"{self.POW}({self._print(base)}, {self._print(ex)})"

    def _print_Mul(self, e):
        split = quotient(e)
        if split is None:
            return super()._print_Mul(e)
        num, dens = split
        return "(" + self.parenthesize(num, 50) + "".join("/" + self.parenthesize(d, 100) for d in dens) + ")"

    def _print_Norm(self, e):
        a = [self._print(x) for x in e.args]
        h = self.HYPOT
        if len(a) == 2:
            return f"{h}({a[0]}, {a[1]})"
        if len(a) == 3:
            return f"{h}({h}({a[0]}, {a[1]}), {a[2]})"
        return f"{h}({h}({a[0]}, {a[1]}), {h}({a[2]}, {a[3]}))"

    def _print_log1p(self, e):
        return f"{self.LOG1P}({self._print(e.args[0])})"

    def _print_Relational(self, e):
        return f"({self._print(e.lhs)} {e.rel_op} {self._print(e.rhs)})"

    def _print_Abs(self, e):
        return f"{self.FABS}({self._print(e.args[0])})"


LICENSE_ID = "MIT"  # the project's license (LICENSE, pyproject.toml); every generated file says so
_COMMENT = {"c": ("/* ", " */"), "#": ("# ", ""), "html": ("<!-- ", " -->")}


def license_line(style: str) -> str:
    """The SPDX line that opens every generated file, in the file's comment syntax:
    ``"c"`` (C), ``"#"`` (Python, Make) or ``"html"`` (Markdown).  Templates call it as their
    first line, ``{{ license_line("c") }}``, so the license is stated in one place."""
    start, end = _COMMENT[style]
    return f"{start}SPDX-License-Identifier: {LICENSE_ID}{end}"


def template_env(target_dir):
    """The Jinja2 environment of a target folder's ``templates/`` (with :func:`license_line`)."""
    from pathlib import Path

    import jinja2

    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(Path(target_dir) / "templates"),
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.globals["license_line"] = license_line
    return env


def by_group(ops) -> dict:
    """Spec entries by spec module (group), in catalog order."""
    groups: dict = {}
    for op in ops:
        groups.setdefault(op.group, []).append(op)
    return groups


def printed_results(lw, printer, jac, dims=lambda shape: shape):
    """(name, dims, printed flat items) of every output, then of every d_<arg> if ``jac``."""
    op = lw.op
    results, k = [], 0
    for a in op.outputs:
        results.append((a.name, dims(a.shape), [printer.doprint(lw.outputs[k + i]) for i in range(a.size)]))
        k += a.size
    if jac:
        for a, rows in zip(op.inputs, lw.jacobians):
            results.append((f"d_{a.name}", (op.out_size, a.size), [printer.doprint(e) for row in rows for e in row]))
    return results


def printed_body(lw, printer, jac, element):
    """Python statements of a lowered program: the used components of each array input,
    unpacked as ``name = <element(arg name, index text)>``, then every temporary (those the
    Jacobians need too when ``jac``).  ``element`` is the target's indexing, e.g. NumPy's
    ``q[..., 0]`` or CasADi's ``q[0]``."""
    op = lw.op
    used = lw.free_symbols()
    body = []
    for a, syms in zip(op.inputs, lw.inputs):
        if a.shape == ():
            continue
        for i, s in enumerate(syms):
            if s in used:
                idx = str(i) if len(a.shape) == 1 else f"{i // a.shape[1]}, {i % a.shape[1]}"
                body.append(f"{local_name(s)} = {element(a.name, idx)}")
    blocks = [lw.values]
    if jac:
        blocks += [lw.shared_jacobian_temps] + list(lw.jacobian_temps)
    for block in blocks:
        for asg in block:
            body.append(f"{local_name(asg.target)} = {printer.doprint(asg.expr)}")
    return body
