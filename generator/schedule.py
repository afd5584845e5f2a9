"""Guarded scheduling: turn ``where()`` selects into branches of the lowered form.

CSE hoists temporaries out of the ``where()`` arms that use them, so evaluated as a flat
list a branch's series polynomial, divisions and libm calls would be computed even when the
other branch is taken.  This pass reschedules a flat list of statements (every select at the
top of its own statement, see :mod:`generator.lower`) into a tree:

1. for each statement, the branch contexts it is needed in are computed; a statement used
   only in the true (false) arm of selects on one condition *c* is local to that arm;
2. the selects on *c* and the locals of their arms become one :class:`Branch`
   ``if (c) { locals; s = a; } else { locals; s = b; }``, scheduled recursively (a local
   may itself hold selects on another condition); inside an arm, *c* is known, so any
   select, guard or logic on it is decided there (no re-test);
3. the items are topologically re-sorted, original order first; a condition whose branch
   would have to sit both before and after some statement is left as a select, which
   every target can print (``?:``, ``np.where``, ``if_else``).

A :class:`RangeCheck` (a range assumption of the ordinary program) is scheduled like a statement
that nobody reads: it sits in the innermost arm that holds everything it reads, so an
assumption about values only one arm uses is tested only when that arm is taken.

Only the order in which independent statements run changes, and whether one runs at all:
every value is computed by the same operations in the same order, bit for bit.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field, replace

import sympy as sp
from sympy.logic.boolalg import Boolean

from spec.vocabulary import functions


@dataclass
class Stmt:
    """``sym = expr``; ``group`` is the optional output it belongs to (None: always)."""

    sym: sp.Symbol
    expr: object
    declare: bool = True  # False: assigns a variable declared in front of its branch
    group: object = None
    partner: object = None  # sin(x) and cos(x) in one list of statements: the other's symbol (tidy)

    @property
    def is_bool(self) -> bool:
        return isinstance(self.expr, Boolean) and not isinstance(self.expr, sp.Expr)


@dataclass
class RangeCheck:
    """Range assumption ``cond``: where it fails, the function falls back to its full program."""

    sym: sp.Symbol  # a name for scheduling only
    cond: object
    group: object = None


@dataclass
class Branch:
    cond: object
    selects: list  # Stmt of the selects (their variables are declared in front of the branch)
    then: list = field(default_factory=list)  # scheduled items
    other: list = field(default_factory=list)
    note: str = ""  # which singular set or range it handles (the spec's where(..., why=))
    key: object = field(default=None, repr=False, compare=False)  # scheduling identity (a Phase)


def is_select(e) -> bool:
    return isinstance(e, sp.Piecewise) and len(e.args) == 2 and e.args[1].cond == sp.true


def _refs(item) -> set:
    e = item.cond if isinstance(item, RangeCheck) else item.expr
    return set(sp.sympify(e).free_symbols)


def _arm_refs(item):
    """(unconditional refs, refs of the true arm only, refs of the false arm only, cond)."""
    if isinstance(item, Stmt) and is_select(item.expr):
        (a, c), (b, _) = item.expr.args
        ra, rb, rc = set(a.free_symbols), set(b.free_symbols), set(c.free_symbols)
        both = ra & rb
        return rc | both, ra - both, rb - both, c
    return _refs(item), set(), set(), None


def decide(expr, known):
    """``expr`` with every condition in ``known`` (condition -> bool) replaced by its value,
    so that selects, guards and logic on a condition the enclosing branch decided vanish."""
    if not known:
        return expr
    repl: dict = {}

    def learn(c, v):
        repl[c] = sp.true if v else sp.false
        if isinstance(c, sp.Not):
            learn(c.args[0], not v)
        else:
            repl[sp.Not(c)] = sp.false if v else sp.true
        if (isinstance(c, sp.And) and v) or (isinstance(c, sp.Or) and not v):
            for a in c.args:  # every part of a true conjunction (false disjunction) is known
                learn(a, v)

    for c, v in known.items():
        learn(c, v)
    return sp.sympify(expr).xreplace(repl)


def _closure(known, bool_defs):
    """``known`` plus every boolean temporary whose definition it decides, and the
    definition of every boolean temporary it holds: a compound condition (a guard's
    ``Or(small, w >= s)``) may hold the comparison itself where the branch tests its name."""
    known = dict(known)
    changed = True
    while changed:
        changed = False
        for sym, e in bool_defs.items():
            if sym in known:
                if e not in known:
                    known[e] = known[sym]
                    changed = True
                continue
            v = decide(e, known)
            if v is sp.true or v is sp.false:
                known[sym] = v is sp.true
                changed = True
    return known


def _decided(item, known):
    if isinstance(item, RangeCheck):
        return RangeCheck(item.sym, decide(item.cond, known), item.group)
    return Stmt(item.sym, decide(item.expr, known), item.declare, item.group)


def _propagate_copies(items, bool_defs):
    """Statements a decision turned into ``a = b`` (b a number) are dropped and b read in
    their place (only locals: a select variable is assigned, never substituted).  A copy of
    a name stays a statement, as in :func:`tidy`."""
    alias: dict = {}
    bools = set(bool_defs)  # truth values (of this list and the enclosing ones) are in no sum
    out = []
    for it in items:
        if alias:
            it = (
                RangeCheck(it.sym, sp.sympify(it.cond).xreplace(alias), it.group)
                if isinstance(it, RangeCheck)
                else Stmt(it.sym, sp.sympify(it.expr).xreplace(alias), it.declare, it.group)
            )
        if isinstance(it, Stmt) and it.is_bool:
            bools.add(it.sym)
        if isinstance(it, Stmt) and it.declare and (sp.sympify(it.expr).is_Number or it.expr in bools):
            alias[it.sym] = it.expr
            continue
        out.append(it)
    return out


def schedule(items, live_out, known=None, bool_defs=None, decide_known=True):  # noqa: C901
    """Items (Stmt, RangeCheck or Branch) computing what ``live_out`` needs from ``items`` (in
    order), and every RangeCheck whose inputs are computed; ``known`` maps the conditions of the
    enclosing branches to their value there.  ``decide_known=False`` keeps every select and
    guard as written: the tree for targets that evaluate both arms of every branch, where a
    guard decided away would expose the unguarded argument to the arm not taken."""
    if bool_defs is None:
        bool_defs = {it.sym: it.expr for it in items if isinstance(it, Stmt) and it.is_bool}
    known = _closure(known or {}, bool_defs) if decide_known else {}
    items = [_decided(s, known) for s in items]
    if known:
        items = _propagate_copies(items, bool_defs)
    items = [s for s in items if not (isinstance(s, RangeCheck) and s.cond is sp.true)]
    info = {s.sym: _arm_refs(s) for s in items}
    # a statement that only fed a select now decided the other way is not needed
    needed = set(live_out)
    for s in reversed(items):
        if isinstance(s, RangeCheck) or s.sym in needed:
            uncond, ra, rb, _ = info[s.sym]
            needed |= uncond | ra | rb
    items = [s for s in items if isinstance(s, RangeCheck) or s.sym in needed]
    order: dict = {}
    for i, s in enumerate(items):
        if isinstance(s, RangeCheck):  # as early as it can run: right after what it reads
            order[s.sym] = max([order[r] for r in info[s.sym][0] if r in order], default=-1) + 0.5
        else:
            order[s.sym] = i
    bad: set = set()  # conditions left as selects
    while True:
        out = _try(items, live_out, info, order, bad, known, bool_defs, decide_known)
        if isinstance(out, list):
            return _fuse_select_copies(out)
        split = {c for c in out if not isinstance(c, Phase) and _split(c, items, info)}
        if not split:  # (a split may break the cycle for the other conditions too: retry first)
            bad |= out


@dataclass(frozen=True)
class Phase:
    """The selects on ``cond`` of one generation: a condition whose selects cannot share one
    branch (one reads, through work outside the branch, what another selects) gets one
    branch per generation, each testing ``cond`` again; a re-test costs a comparison, a
    select left unbranched costs both of its sides."""

    cond: object
    gen: int

    @property
    def free_symbols(self):
        return sp.sympify(self.cond).free_symbols


def _split(cond, items, info) -> bool:
    """Give the selects on ``cond`` generations (0 for those that read no other select on
    it, 1 + the largest generation they read otherwise), in ``info``; False if there is
    only one generation (splitting cannot help)."""
    defs = {s.sym: s for s in items}
    gen: dict = {}
    reach: dict = {}  # statement -> the generations of selects on cond it reads, transitively
    for s in items:
        uncond, ra, rb, c = info[s.sym]
        seen: set = set()
        for r in uncond | ra | rb:
            if r in defs:
                seen |= reach.get(r, set())
        if c == cond:
            gen[s.sym] = max(seen, default=-1) + 1
            seen = seen | {gen[s.sym]}
        reach[s.sym] = seen
    if len(set(gen.values())) < 2:
        return False
    for sym, g in gen.items():
        uncond, ra, rb, _ = info[sym]
        info[sym] = (uncond, ra, rb, Phase(cond, g))
    return True


def _homes(items, live_out, info, bad):
    """Where each item must run: None (this level) or (condition, arm).

    A RangeCheck runs in the one arm that holds the statements it reads (following those only
    checks read to what they read), and what only checks read runs with them; a RangeCheck
    whose reads are not in one arm runs here, and then so does everything it reads."""
    forced: set = set()
    while True:
        home = _statement_homes(items, live_out | forced, info, bad)
        free = {s.sym for s in items if isinstance(s, Stmt) and home.get(s.sym, "free") == "free"}
        claimed: dict = {}
        now = set(forced)
        for s in items:
            if not isinstance(s, RangeCheck):
                continue
            mine, arms, todo = set(), set(), list(info[s.sym][0])
            while todo:
                r = todo.pop()
                if r in free and r not in mine:
                    mine.add(r)
                    todo += list(info[r][0] | info[r][1] | info[r][2])
                elif r in home and r not in free:
                    arms.add(home[r])
            h = arms.pop() if len(arms) == 1 else None
            home[s.sym] = h
            for r in mine:
                claimed.setdefault(r, set()).add(h)
            if h is None:
                now |= {r for r in info[s.sym][0] if r in home}
        for r, hs in claimed.items():
            home[r] = hs.pop() if len(hs) == 1 else None
            if home[r] is None:
                now.add(r)
        for r in free - set(claimed):
            home[r] = None
        if now == forced:
            return home
        forced = now


def _statement_homes(items, live, info, bad):
    """Homes from the statements' readers; "free" for what only checks read."""
    users: dict = {}
    for s in items:
        if isinstance(s, RangeCheck):
            continue
        uncond, ra, rb, c = info[s.sym]
        for r in uncond:
            users.setdefault(r, []).append((s.sym, None))
        for r in ra:
            users.setdefault(r, []).append((s.sym, (c, True) if c not in bad else None))
        for r in rb:
            users.setdefault(r, []).append((s.sym, (c, False) if c not in bad else None))
    home: dict = {}
    for s in reversed(items):
        if isinstance(s, RangeCheck):
            continue
        ctx = set()
        if s.sym in live:
            ctx.add(None)
        for u, arm in users.get(s.sym, ()):
            hu = home[u]
            if hu == "free":
                continue
            ctx.add(hu if hu is not None else arm)
        home[s.sym] = "free" if not ctx else (ctx.pop() if len(ctx) == 1 else None)
    return home


def _fuse_select_copies(items):
    """In each arm, a select variable assigned from the select variable of a branch just
    inside it (``s = t``) is assigned directly there: no copy chains."""
    for it in items:
        if not isinstance(it, Branch):
            continue
        for arm in (it.then, it.other):
            arm[:] = _fuse_select_copies(arm)
            inner = {s.sym: b for b in arm if isinstance(b, Branch) for s in b.selects}
            reads: dict = {}
            for x in walk(arm):
                e = x.expr if isinstance(x, Stmt) else x.cond
                for r in sp.sympify(e).free_symbols:
                    reads[r] = reads.get(r, 0) + 1
            local = {x.sym: x for x in arm if isinstance(x, Stmt) and x.declare}
            keep = []
            for x in arm:
                if (
                    isinstance(x, Stmt)
                    and not x.declare
                    and isinstance(x.expr, sp.Symbol)
                    and reads.get(x.expr, 0) == 1
                ):
                    if x.expr in inner:  # from a branch just inside: it assigns s itself
                        _rename(inner[x.expr], x.expr, x.sym)
                        continue
                    if x.expr in local:  # from a local read only here: the local assigns s
                        target = local[x.expr]
                        target.sym, target.declare = x.sym, False
                        continue
                keep.append(x)
            arm[:] = keep
    return items


def walk(items):
    """Every item of ``items`` and, after each branch, the items of its arms, in order."""
    for it in items:
        yield it
        if isinstance(it, Branch):
            yield from walk(it.then)
            yield from walk(it.other)


def _rename(branch, old, new):
    for s in branch.selects:
        if s.sym == old:
            s.sym = new
            s.declare = False  # declared in front of the enclosing branch already
    for arm in (branch.then, branch.other):
        for x in arm:
            if isinstance(x, Stmt) and not x.declare and x.sym == old:
                x.sym = new
            elif isinstance(x, Branch):
                _rename(x, old, new)


def _try(items, live_out, info, order, bad, known, bool_defs, decide_known):
    home = _homes(items, live_out, info, bad)
    # branches: conditions with selects at this level and at least one local
    has_local = {h[0] for h in home.values() if h is not None}
    branches: dict = {}
    for s in items:
        c = info[s.sym][3]
        if home[s.sym] is None and c is not None and c in has_local:
            branches.setdefault(c, Branch(c.cond if isinstance(c, Phase) else c, [], key=c))
            branches[c].selects.append(s)
    member = {}
    for c, blk in branches.items():
        for s in blk.selects:
            member[s.sym] = c
    for s in items:
        h = home[s.sym]
        if h is not None:
            member[s.sym] = h[0]
    # every local's condition must have a branch here (its selects are at this level)
    orphans = {m for m in member.values() if m not in branches}
    if orphans:
        return orphans
    # items of this level and branches, each with what it defines and reads
    entries = []  # (priority, item, defs, reads)
    for s in items:
        if s.sym not in member:
            uncond, ra, rb, c = info[s.sym]
            entries.append((order[s.sym], s, {s.sym}, uncond | ra | rb))
    for c, blk in branches.items():
        mem = [s for s in items if member.get(s.sym) == c]
        defs = {s.sym for s in mem}
        reads = set(c.free_symbols)
        for s in mem:
            uncond, ra, rb, _ = info[s.sym]
            reads |= uncond | ra | rb
        entries.append((min(order[s.sym] for s in blk.selects), blk, defs, reads - defs))
    # topological sort, original order first
    definer = {}
    for k, (_, _, defs, _) in enumerate(entries):
        for d in defs:
            definer[d] = k
    deps = [{definer[r] for r in reads if r in definer} for (_, _, _, reads) in entries]
    waiting = [len(d) for d in deps]
    rdeps: dict = {}
    for k, d in enumerate(deps):
        for j in d:
            rdeps.setdefault(j, []).append(k)
    heap = [(entries[k][0], k) for k in range(len(entries)) if waiting[k] == 0]
    heapq.heapify(heap)
    out = []
    while heap:
        _, k = heapq.heappop(heap)
        out.append(k)
        for j in rdeps.get(k, ()):
            waiting[j] -= 1
            if waiting[j] == 0:
                heapq.heappush(heap, (entries[j][0], j))
    if len(out) < len(entries):
        stuck = {entries[k][1].key for k in range(len(entries)) if waiting[k] and isinstance(entries[k][1], Branch)}
        assert stuck, "cycle without a branch"
        return stuck
    result = []
    for k in out:
        item = entries[k][1]
        if isinstance(item, Branch):
            c = item.key
            sel = {s.sym for s in item.selects}
            for side, arm in ((True, 0), (False, 1)):
                local = [s for s in items if home[s.sym] == (c, side)]
                assigns = [Stmt(s.sym, s.expr.args[arm][0], False, s.group) for s in item.selects]
                inner = dict(known)
                inner[item.cond] = side
                # in the original (dependency) order: a select may be read by its own arm's locals
                arm_items = sorted(local + assigns, key=lambda x: order[x.sym])
                body = schedule(arm_items, sel, inner, bool_defs, decide_known)
                if side:
                    item.then = body
                else:
                    item.other = body
        result.append(item)
    return result


def tidy(items, live_out):
    """After scheduling: a statement that repeats one computed before it (in its own or an
    enclosing arm) reads that one instead, and what nothing reads is dropped.  Decisions
    inside arms make such repeats (a guard decided to its argument turns |guard(v)|^2 into
    |v|^2, computed above already).  So does a library call that two statements make
    (a value's sin(x)/y, its Jacobian's sin(x)): the first becomes a statement of its own,
    in the same arm, and the second reads it (C compilers do not merge the two calls: sin
    may set errno)."""
    calls = _repeated_calls(items)
    items = _number(items, {}, {}, set(live_out), calls=(calls, sp.numbered_symbols("_call")))
    _prune(items, set(live_out))
    return _pair_sines(items)


def _pair_sines(items) -> list:
    """``items`` with each sin(x) and cos(x) that one list declares marked as partners (in
    each arm, recursively): a target may compute the two in one call (C: sincos).  Copies;
    the first sin or cos of an argument pairs with the first of the other."""
    first: dict = {}  # sin(x) or cos(x) -> the statement that computes it first
    pairs: dict = {}
    for it in items:
        if isinstance(it, Stmt) and it.declare and isinstance(it.expr, (sp.sin, sp.cos)):
            other = first.get(_partner(it.expr))
            if other is not None and other.sym not in pairs:
                pairs[other.sym], pairs[it.sym] = it.sym, other.sym
            else:
                first.setdefault(it.expr, it)
    out = []
    for it in items:
        if isinstance(it, Branch):
            it = replace(it, then=_pair_sines(it.then), other=_pair_sines(it.other))
        elif isinstance(it, Stmt) and it.sym in pairs:
            it = replace(it, partner=pairs[it.sym])
        out.append(it)
    return out


# the spec's functions that are library calls (Norm: hypot); fabs is an instruction, and
# sqrt (a power) one too where it is not a call
LIBRARY_CALLS = functions() - {sp.Abs}


def _unconditional_calls(e) -> list:
    """The library calls in ``e`` that are evaluated whenever ``e`` is: not in a select's
    arms (those a ``?:`` evaluates only when taken), innermost first."""
    out: list = []

    def visit(x):
        if not isinstance(x, sp.Basic) or x.is_Atom or isinstance(x, sp.Piecewise):
            return
        for a in x.args:
            visit(a)
        if type(x) in LIBRARY_CALLS and x not in out:
            out.append(x)

    visit(sp.sympify(e))
    return out


def _repeated_calls(items) -> set:
    """Library calls that more than one statement of the tree makes, and both of sin(x) and
    cos(x) where the tree makes both (the C target makes the pair one sincos call)."""
    count: dict = {}
    for it in walk(items):
        if isinstance(it, Stmt) and not it.is_bool:
            for c in _unconditional_calls(it.expr):
                count[c] = count.get(c, 0) + 1
    partnered = {c for c in count if isinstance(c, (sp.sin, sp.cos)) and _partner(c) in count}
    return {c for c, n in count.items() if n > 1} | partnered


def _partner(c):
    return (sp.cos if isinstance(c, sp.sin) else sp.sin)(*c.args)


def _number(items, seen, alias, keep, bools=None, calls=(frozenset(), None), checked=None, copies=None):
    """Value numbering over the tree: ``seen`` maps an expression to the symbol holding it;
    ``bools`` collects the names of truth values; ``calls`` is (the repeated library calls,
    fresh names for them); ``checked``, the conditions the checks before this point on
    this path test, each written through ``copies`` (a copy -> the name it copies)."""
    seen = dict(seen)
    bools = set() if bools is None else bools
    checked = set() if checked is None else set(checked)
    copies = {} if copies is None else copies
    repeated, fresh = calls
    out = []
    # every item is copied, never edited: other trees tidied from the same statements share them
    for it in items:
        cond = sp.sympify(it.cond).xreplace(alias) if alias and isinstance(it, (Branch, RangeCheck)) else None
        if isinstance(it, Branch):
            then = _number(it.then, seen, dict(alias), keep, bools, calls, checked, copies)
            other = _number(it.other, seen, dict(alias), keep, bools, calls, checked, copies)
            out.append(replace(it, cond=it.cond if cond is None else cond, then=then, other=other))
            continue
        if isinstance(it, RangeCheck):
            it = _uncovered(it if cond is None else replace(it, cond=cond), checked, copies)
            if it is not None:
                out.append(it)
            continue
        e = sp.sympify(it.expr).xreplace(alias) if alias else it.expr
        if not it.is_bool:
            for c in _unconditional_calls(e):
                if c not in repeated or (c == e and it.declare):  # (a declared one is numbered below)
                    continue
                if c not in seen:  # its first call on this path: a statement of its own, here
                    seen[c] = next(fresh)
                    out.append(Stmt(seen[c], c))
                e = e.xreplace({c: seen[c]})
        it = replace(it, expr=e)
        if it.is_bool:
            bools.add(it.sym)
        if it.declare and it.sym not in keep and (e in seen or e.is_Atom):  # (what outputs read keeps its name)
            other = seen.get(e, e)  # a repeat, or a copy of a name or number
            if other.is_Number or other in bools:  # (a truth value is in no sum)
                alias[it.sym] = other
                continue
            # a copy of a name stays a statement (free in C): read in its place, the other
            # name would sort elsewhere in SymPy's order of a sum, which would associate
            # differently here than in the flat form NumPy evaluates, and round differently
            it.expr = other
        if it.declare:
            seen.setdefault(e, it.sym)
            if isinstance(it.expr, sp.Symbol):
                copies[it.sym] = copies.get(it.expr, it.expr)
        out.append(it)
    return out


def _uncovered(check, checked, copies):
    """``check`` without the conditions that a check before it on its path tested already
    (``checked``, to which it adds its own), or None if it tests nothing new.  Helpers'
    assumptions repeat (|q|^2 <= 2^256 from one, 2^-256 <= |q|^2 <= 2^256 from another,
    maybe of a copy): where the first failed, the function has fallen back already."""
    parts = check.cond.args if isinstance(check.cond, sp.And) else (check.cond,)
    new = []
    for p in parts:
        key = p.xreplace(copies) if copies else p
        if key not in checked:
            checked.add(key)
            new.append(p)
    if not new:
        return None
    return check if len(new) == len(parts) else replace(check, cond=sp.And(*new))


def _prune(items, live):
    """Remove statements nothing reads (a select variable is read if the code after its
    branch reads it); returns what ``items`` read from outside."""
    for k in range(len(items) - 1, -1, -1):
        it = items[k]
        if isinstance(it, Branch):
            wanted = {s.sym for s in it.selects} & live
            it.selects = [s for s in it.selects if s.sym in wanted or not s.declare]
            inner = set(live) | wanted
            reads_then = _prune(it.then, inner)
            reads_other = _prune(it.other, inner)
            live |= reads_then | reads_other | set(sp.sympify(it.cond).free_symbols)
            if not it.then and not it.other:
                del items[k]
            continue
        if isinstance(it, RangeCheck):
            live |= set(sp.sympify(it.cond).free_symbols)
            continue
        if it.sym not in live:
            del items[k]
            continue
        if it.declare:
            live.discard(it.sym)
        live |= set(sp.sympify(it.expr).free_symbols)
    return live
