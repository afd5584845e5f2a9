"""The lowered form every target renders: functions of statements, branches and checks.

A :class:`Function` is one generated function.  Its ``body`` is a list of items from
:mod:`generator.schedule`:

- ``Stmt(sym, expr, declare, group)``: an assignment; ``expr`` is arithmetic, a function
  call, a comparison/logic, or one *select* ``Piecewise((a, c), (b, True))`` left unbranched;
  ``declare=False`` assigns a variable declared in front of the enclosing branch;
  ``group`` is the optional result (a Jacobian's index, "shared", or None) it serves;
  ``partner``: for sin(x) (cos(x)), the cos(x) (sin(x)) of the same list, which a target
  may compute in the same call;
- ``Branch(cond, selects, then, other)``: ``if cond: then else: other``; the ``selects``'
  variables are assigned in both arms;
- ``RangeCheck(sym, cond)``: a range assumption of the ordinary program; where it fails, the
  function's result is ``fallback``'s (the full program) instead.

``stores`` say what each output component is, ``jacobian_stores`` each optional Jacobian's
entries (row-major, group index = input index; a ``"tangent"`` function's are 3 columns
for a quaternion input and 3 rows for a quaternion output).  For a ``"jacobians"`` function,
``value_body`` is the value program alone: what to run when no Jacobian is requested (the
same statements as the ``"value"`` function of the entry, so both give the same bits).

Inside an arm its condition is known, so ``body`` decides the selects and guards on it (a
guard inside the arm it protects is just its argument).  That is right only for targets
that run one arm; ``every_arm_body`` is the same program as a flat list with every select
and guard as written (its checks apply to every element), for targets that evaluate both
arms of every branch (NumPy's np.where, CasADi's if_else and its AD).

Targets differ only in how they print these nodes (C: if/else and NULL-able Jacobian
pointers; NumPy: every arm evaluated, selects as np.where, failed checks redone row by row
with the fallback; CasADi: if_else, checks ignored by its declared ordinary range).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from .schedule import Branch, RangeCheck, Stmt, walk


@dataclass(frozen=True)
class Result:
    name: str
    shape: tuple
    size: int
    group: int | None  # the Jacobian group (input index); None for the entry's outputs


@dataclass
class Function:
    name: str
    op: object
    kind: str  # "value", "jacobians" or "tangent" (Jacobians in the tangent space)
    build: object
    inputs: list  # (spec Arg, flat symbols)
    results: list  # Result: outputs, then d_<arg> for "jacobians"
    body: list
    stores: list  # (output name, index, expr)
    jacobian_stores: list  # (d_<arg> name, group, entries)
    value_body: list | None = None
    every_arm_body: list = field(default_factory=list)  # flat, no guard decided away
    fallback: str | None = None  # name of the full-range function to fall back to
    internal: bool = False  # not part of the public API (the full-range fallback)
    # (base function, spec.relabeling.Relabeling) of an entry that is another entry with its
    # components relabeled: the function is a call of the base's function of the same kind,
    # and ``body``, ``stores`` and the rest are empty (see generator.relabel)
    relabeled: tuple | None = None
    comments: dict = field(default_factory=dict)
    # what targets print of this function, by what (see memo); kept with the function in
    # the generator's cache while the generator's sources are unchanged (generator.cache)
    printed: dict = field(default_factory=dict, repr=False, compare=False)

    def statements(self):
        """Every statement and check of the body, depth first."""
        yield from walk(self.body)

    def count_ops(self) -> int:
        """Arithmetic and function operations (every arm counted, as printed)."""
        return memo(self, ("count_ops",), self._count_ops)

    def _count_ops(self) -> int:
        n = 0
        for it in self.statements():
            e = it.expr if isinstance(it, Stmt) else it.cond
            n += int(sp.count_ops(e))
        roots = [e for _, _, e in self.stores] + [e for _, _, ents in self.jacobian_stores for e in ents]
        return n + int(sum(sp.count_ops(e) for e in roots))

    def used_inputs(self) -> set:
        """The input symbols any statement or store reads."""
        syms: set = set()
        for it in walk(self.body + (self.value_body or [])):
            e = it.expr if isinstance(it, Stmt) else it.cond
            syms |= sp.sympify(e).free_symbols
        for _, _, e in self.stores:
            syms |= sp.sympify(e).free_symbols
        for _, _, ents in self.jacobian_stores:
            for e in ents:
                syms |= sp.sympify(e).free_symbols
        return syms & {s for _, ss in self.inputs for s in ss}


def memo(f: Function, what: tuple, compute):
    """``compute()`` once per lowered function ``f`` and ``what`` (a hashable description
    of what is printed: the target, its flavour...): a target's text of a function depends
    on nothing else, so an entry that did not change is not printed again."""
    if what not in f.printed:
        f.printed[what] = compute()
    return f.printed[what]


__all__ = ["Function", "Result", "Stmt", "Branch", "RangeCheck", "memo", "walk"]


def alias(sym, tag) -> sp.Symbol:
    """A new symbol standing for ``sym`` (a copy or an arm's value of it), named so that it
    sorts where ``sym`` does: SymPy orders a sum's terms and a product's factors by symbol
    name, and a rename that moved a symbol in that order would change how a target
    associates the sum, so one target's copy would round differently from another's
    original.  The suffix starts with "!", which sorts below every character of a name,
    then "~", which no name a spec's let gives starts with (spec.vocabulary.let_name)."""
    return sp.Symbol(f"{sym.name}!~{tag}", real=True)
