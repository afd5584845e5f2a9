"""Printing helpers shared by every target's printer: exact constants and names."""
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
