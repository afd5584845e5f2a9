"""Products computed once: a product the printed code would evaluate twice reads the first.

Every target prints ``2*q_1*q_2`` left to right, ``(2*q_1)*q_2``; where ``t = 2*q_1`` is
already a statement that is the same value as ``t*q_2``, and SymPy's CSE does not always
see it (nor does it always merge one product written in two sums).  gcc merges such
products itself; clang under ``fp exceptions(maytrap)`` (quatspec.c) does not, and neither
do NumPy or CasADi SX.  So a product whose leading factors are a named product, or which
occurs twice, is rewritten to read that name.

Only the grouping the printers already evaluate is reused: ``(a*b)*c`` may read ``a*b``,
never ``b*c``, and a sum or product whose printed order of terms or factors would change is
left as it was.  Every rewrite therefore computes the same operations in the same order,
and the results are the same bits.
"""

from __future__ import annotations

from collections import Counter

import sympy as sp

from .evaluation_order import factor_order, term_order


def _factors(e):
    """(sign, factors in printed order) of a product the printers evaluate left to right,
    or None (a quotient, printed a/b/b, or a constant)."""
    if not e.is_Mul or not e.free_symbols:
        return None
    if any(f.is_Pow and f.exp.is_Integer and f.exp < 0 for f in e.args):
        return None
    c, rest = e.as_coeff_Mul()
    sign = -1 if c < 0 else 1
    body = (-c) * rest if c < 0 else e
    return sign, factor_order(body)


def _key(fs):
    """A product's identity: the first two factors commute, the rest are taken in order."""
    head = tuple(sorted(fs[:2], key=sp.default_sort_key))
    return head + tuple(fs[2:])


class _Sharer:
    def __init__(self, named: dict, fresh):
        self.named = dict(named)  # key -> symbol
        self.fresh = fresh
        self.counts: Counter = Counter()
        self.new: list = []  # (symbol, product) statements made here

    def count(self, e):
        for node in sp.preorder_traversal(e):
            split = _factors(node) if isinstance(node, sp.Basic) else None
            if split:
                fs = split[1]
                for j in range(2, len(fs) + 1):
                    self.counts[_key(fs[:j])] += 1

    def _name_of(self, fs):
        """The symbol computing the product of ``fs`` (len >= 2), made if it occurs twice."""
        k = _key(fs)
        if k in self.named:
            return self.named[k]
        if self.counts[k] < 2:
            return None
        value = self._product(fs) or sp.Mul(*fs)
        sym = next(self.fresh)
        self.new.append((sym, value))
        self.named[k] = sym
        return sym

    def _product(self, fs, rest=None):
        """The product of ``fs`` evaluated left to right, reading the longest named prefix
        (its remaining factors as ``rest`` gives them, rewritten), or None."""
        rest = rest or fs
        for j in range(len(fs) - 1, 1, -1):
            head = self._name_of(fs[:j])
            if head is None:
                continue
            out = sp.Mul(head, *rest[j:])
            if len(fs) - j == 1 or factor_order(out) == [head, *rest[j:]]:
                return out
        return None

    def rewrite(self, e):
        if not isinstance(e, sp.Basic) or e.is_Atom:
            return e
        split = _factors(e)
        if split:
            sign, fs = split
            new = self._name_of(fs) or self._product(fs, [self.rewrite(f) for f in fs])
            if new is not None:
                return -new if sign < 0 else new
        args = [self.rewrite(a) for a in e.args]
        if all(a is b for a, b in zip(args, e.args)):
            return e
        new = e.func(*args)
        mapping = dict(zip(e.args, args))
        for kind, order in (("Add", term_order), ("Mul", factor_order)):
            if getattr(e, f"is_{kind}") and len(e.args) > 2:
                if [mapping.get(x, x) for x in order(e)] != order(new):
                    return e  # printed in another order: other roundings
        return new


def share_products(assigns, roots, named_assigns, fresh):
    """``assigns`` and ``roots`` with every product the printers would evaluate twice
    reading one name (module docstring), to a fixed point: a product rewritten to read a
    name may then occur twice itself.  ``named_assigns`` are the statements whose products
    may be read (these and earlier ones); new statements take names from ``fresh`` and
    are appended, so a statement may now read one after it: the caller puts dependencies
    first (lower._order does).  Returns (assignments, roots)."""
    own = {s for s, _ in assigns}
    for _ in range(4):
        before = (assigns, roots)
        named = [(s, e) for s, e in named_assigns if s not in own] + assigns
        assigns, roots = _share_once(assigns, roots, named, fresh)
        if (assigns, roots) == before:
            break
        own |= {s for s, _ in assigns}
    return assigns, roots


def _share_once(assigns, roots, named_assigns, fresh):
    named = {}
    for s, e in named_assigns:
        split = _factors(e)
        if split and split[0] > 0 and len(split[1]) >= 2:
            named.setdefault(_key(split[1]), s)
    sharer = _Sharer(named, fresh)
    for _, e in assigns:
        sharer.count(e)
    for r in roots:
        sharer.count(r)
    out = []
    for s, e in assigns:
        split = _factors(e)
        own = split is not None and split[0] > 0 and sharer.named.get(_key(split[1])) == s
        out.append((s, e if own else sharer.rewrite(e)))
    roots = [sharer.rewrite(r) if isinstance(r, sp.Basic) else r for r in roots]
    return out + sharer.new, roots
