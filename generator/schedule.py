"""Guarded scheduling for the C target: turn ``where()`` selects into ``if``/``else`` blocks.

The lowering (:mod:`generator.lower`) is one straight-line program shared by every target;
CSE hoists temporaries out of the ``where()`` arms that use them, so printed as ``?:`` a
branch's series polynomial, divisions and libm calls are computed even when the other
branch is taken.  This pass reschedules one region of that program for C only:

1. every ``Piecewise`` that is not the whole right-hand side of an assignment is *lifted*
   into its own assignment; the printer prints the enclosing expression from the original
   tree with the lifted node's name in its place, so operand order (and rounding) is
   unchanged;
2. for each temporary, the branch contexts it is needed in are computed; a temporary used
   only in the true (false) arm of selects on one condition *c* is local to that arm;
3. the selects on *c* and the locals of their arms become one block
   ``double s...; if (c) { locals; s = a; } else { locals; s = b; }``, scheduled
   recursively (a local may itself hold selects on another condition);
4. the items are topologically re-sorted, original order first; a condition whose block
   would have to sit both before and after some statement is left as ``?:``.

Only the order in which independent assignments run changes, and whether one runs at
all: every value is computed by the same operations in the same order, bit for bit.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field

import sympy as sp


@dataclass
class Stmt:
    sym: sp.Symbol
    expr: object
    ctype: str = "double"
    declare: bool = True  # False: assign to a variable declared in front of its block


@dataclass
class Block:
    cond: object
    selects: list  # Stmt of the selects (declared in front of the block)
    then: list = field(default_factory=list)  # scheduled items
    other: list = field(default_factory=list)


def _is_select(e):
    return isinstance(e, sp.Piecewise) and len(e.args) == 2 and e.args[1].cond == sp.true


class Lifter:
    """Names every non-top-level Piecewise of a function (one name per distinct node)."""

    def __init__(self, prefix, taken):
        self.names: dict = {}
        self.prefix = prefix
        self.taken = taken

    def lift(self, expr, top=True):
        """Piecewise nodes inside ``expr`` not yet named, innermost first, as new Stmts."""
        new = []

        def visit(e, is_top):
            if not isinstance(e, sp.Basic) or e.is_Atom:
                return
            if isinstance(e, sp.Piecewise) and not is_top and e in self.names:
                return
            for a in e.args:
                visit(a, False)
            if isinstance(e, sp.Piecewise) and not is_top:
                name = f"{self.prefix}{len(self.names)}"
                assert name not in self.taken, name
                s = sp.Symbol(name)
                self.names[e] = s
                new.append(Stmt(s, e))

        visit(expr, top)
        return new


def refs(e, lifted, own=False):
    """Symbols ``e`` reads, a lifted Piecewise counting as its name (``own``: except ``e``)."""
    out = set()

    def visit(x, top=False):
        if isinstance(x, sp.Symbol):
            out.add(x)
            return
        if not isinstance(x, sp.Basic) or x.is_Atom:
            return
        if isinstance(x, sp.Piecewise) and x in lifted and not (top and own):
            out.add(lifted[x])
            return
        for a in x.args:
            visit(a)

    visit(e, True)
    return out


def stmt_refs(stmt, lifted):
    """Everything ``stmt`` reads."""
    uncond, ra, rb, _ = _arm_refs(stmt, lifted)
    return uncond | ra | rb


def _arm_refs(stmt, lifted):
    """(unconditional refs, refs of the true arm only, refs of the false arm only, cond)."""
    e = stmt.expr
    own = lifted.get(e, stmt.sym) == stmt.sym
    if _is_select(e) and own:
        (a, c), (b, _) = e.args
        ra, rb, rc = refs(a, lifted), refs(b, lifted), refs(c, lifted)
        both = ra & rb
        return rc | both, ra - both, rb - both, c
    return refs(e, lifted, own), set(), set(), None


def _known(stmt, known, lifted):
    """``stmt`` with a select on a condition known inside this block replaced by its arm."""
    e = stmt.expr
    if _is_select(e) and lifted.get(e, stmt.sym) == stmt.sym and e.args[0].cond in known:
        arm = e.args[0][0] if known[e.args[0].cond] else e.args[1][0]
        return Stmt(stmt.sym, arm, stmt.ctype, stmt.declare)
    return stmt


def schedule(stmts, live_out, lifted, known=None):
    """Items (Stmt or Block) computing what ``live_out`` needs from ``stmts`` (in order);
    ``known`` maps the conditions of the enclosing blocks to their value there."""
    known = known or {}
    stmts = [_known(s, known, lifted) for s in stmts]
    info = {s.sym: _arm_refs(s, lifted) for s in stmts}
    # a statement that only fed a select now known to take the other arm is not needed
    needed = set(live_out)
    for s in reversed(stmts):
        if s.sym in needed:
            uncond, ra, rb, _ = info[s.sym]
            needed |= uncond | ra | rb
    stmts = [s for s in stmts if s.sym in needed]
    order = {s.sym: i for i, s in enumerate(stmts)}
    bad: set = set()  # conditions left as ?:
    while True:
        items = _try(stmts, live_out, info, order, lifted, bad, known)
        if isinstance(items, list):
            return items
        bad |= items


def _try(stmts, live_out, info, order, lifted, bad, known):
    users: dict = {}
    for s in stmts:
        uncond, ra, rb, c = info[s.sym]
        for r in uncond:
            users.setdefault(r, []).append((s.sym, None))
        for r in ra:
            users.setdefault(r, []).append((s.sym, (c, True) if c not in bad else None))
        for r in rb:
            users.setdefault(r, []).append((s.sym, (c, False) if c not in bad else None))
    home = {}
    for s in reversed(stmts):
        ctx = set()
        if s.sym in live_out:
            ctx.add(None)
        for u, arm in users.get(s.sym, ()):
            hu = home[u]
            ctx.add(hu if hu is not None else arm)
        home[s.sym] = ctx.pop() if len(ctx) == 1 else None
    # blocks: conditions with selects at this level and at least one local
    has_local = {h[0] for h in home.values() if h is not None}
    blocks = {}
    for s in stmts:
        c = info[s.sym][3]
        if home[s.sym] is None and c is not None and c in has_local:
            blocks.setdefault(c, Block(c, []))
            blocks[c].selects.append(s)
    member = {}
    for c, blk in blocks.items():
        for s in blk.selects:
            member[s.sym] = c
    for s in stmts:
        h = home[s.sym]
        if h is not None:
            member[s.sym] = h[0]
    # every local's condition must have a block here (its selects are at this level)
    orphans = {m for m in member.values() if m not in blocks}
    if orphans:
        return orphans
    # items: statements of this level and blocks, each with what it defines and reads
    items = []  # (priority, item, defs, reads)
    for s in stmts:
        if s.sym not in member:
            uncond, ra, rb, c = info[s.sym]
            items.append((order[s.sym], s, {s.sym}, uncond | ra | rb))
    for c, blk in blocks.items():
        mem = [s for s in stmts if member.get(s.sym) == c]
        defs = {s.sym for s in mem}
        reads = set(refs(c, lifted))
        for s in mem:
            uncond, ra, rb, _ = info[s.sym]
            reads |= uncond | ra | rb
        items.append((min(order[s.sym] for s in blk.selects), blk, defs, reads - defs))
    # topological sort, original order first
    definer = {}
    for k, (_, _, defs, _) in enumerate(items):
        for d in defs:
            definer[d] = k
    deps = [{definer[r] for r in reads if r in definer} for (_, _, _, reads) in items]
    waiting = [len(d) for d in deps]
    rdeps: dict = {}
    for k, d in enumerate(deps):
        for j in d:
            rdeps.setdefault(j, []).append(k)
    heap = [(items[k][0], k) for k in range(len(items)) if waiting[k] == 0]
    heapq.heapify(heap)
    out = []
    while heap:
        _, k = heapq.heappop(heap)
        out.append(k)
        for j in rdeps.get(k, ()):
            waiting[j] -= 1
            if waiting[j] == 0:
                heapq.heappush(heap, (items[j][0], j))
    if len(out) < len(items):
        stuck = {items[k][1].cond for k in range(len(items)) if waiting[k] and isinstance(items[k][1], Block)}
        assert stuck, "cycle without a block"
        return stuck
    result = []
    for k in out:
        item = items[k][1]
        if isinstance(item, Block):
            c = item.cond
            sel = {s.sym for s in item.selects}
            for side, arm in ((True, 0), (False, 1)):
                local = [s for s in stmts if home[s.sym] == (c, side)]
                assigns = [Stmt(s.sym, s.expr.args[arm][0], s.ctype, declare=False) for s in item.selects]
                inner = dict(known)
                inner[c] = side
                body = schedule(local + assigns, sel, lifted, inner)
                if side:
                    item.then = body
                else:
                    item.other = body
        result.append(item)
    return result
