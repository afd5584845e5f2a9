"""The order every target evaluates a sum's terms and a product's factors in.

Each printer writes them left to right in this order, and C, Python and CasADi evaluate
left to right, so it is the rounding of every sum and product: the printers follow it
(printing.TargetPrinter), and the lowering relies on it (products.py).
"""

from __future__ import annotations


def term_order(e) -> list:
    """A sum's terms: SymPy's canonical order, positive terms first (``a + b - c`` rather
    than ``-c + a + b``, which costs a negation)."""
    return sorted(e.as_ordered_terms(), key=lambda t: t.could_extract_minus_sign())


def factor_order(e) -> list:
    """A product's factors, its sign aside (``-2*x*y`` prints as ``-`` then ``2*x*y``;
    SymPy's code printers)."""
    c, rest = e.as_coeff_Mul()
    body = (-c) * rest if c < 0 else e
    return body.as_ordered_factors() if body.is_Mul else [body]
