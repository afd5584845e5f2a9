"""Target-independent lowering: each spec entry becomes the functions every target renders.

For one entry and one format, :func:`lower_entry` returns its :class:`ir.Function` s:

- ``<op>``: the value program; ``<op>_with_jacobians``: the same value program plus the
  symbolically derived Jacobians, each in an optional group (a target may skip a group whose
  output is not requested).  The value statements are lowered once and shared, so the value
  part of ``<op>_with_jacobians`` is the very program ``<op>`` runs, bit for bit.
- Both are the entry's *ordinary* build (spec.vocabulary.Build): no power-of-two rescaling, plain
  ``sqrt`` norms.  Where that build needed range assumptions, they become :class:`RangeCheck` s in
  the body, and ``<op>__full`` (the full build, values and optional Jacobians) is the
  fallback wherever a check fails.  Entries without assumptions have no fallback.
- For entries with ``tangent_jacobians``: ``<op>_with_tangent_jacobians`` (kind "tangent"),
  the same lowering of ``Op.tangent_program`` (unit quaternion inputs, Jacobians in the
  tangent space), with its own full-range fallback where it has checks.

Each program is: CSE over its expressions; every select (``where``) lifted to the top of
its own statement; copies (``a = b``) substituted away; then scheduled into branches by
:mod:`generator.schedule`.  Every target prints these same statements, so all targets
compute the same operations in the same order (up to each language's libm).
"""

from __future__ import annotations

from dataclasses import replace

import sympy as sp
from sympy.logic.boolalg import Boolean

from spec.vocabulary import Build

from .ir import Function, Result, walk
from .products import share_products
from .schedule import Branch, RangeCheck, Stmt, is_select, schedule, tidy


def _cse(named, results, prefix):
    """CSE over named bindings and result expressions: (assignments, results); the
    temporaries are named ``<prefix>N`` (and ``<prefix>bN`` for divisors, see below)."""
    exprs = [e for _, e in named] + list(results)
    repl, reduced = sp.cse(exprs, symbols=sp.numbered_symbols(prefix), order="none")
    # A temporary b^-k would be printed 1/(b*...*b) and under- or overflow where a/b/b
    # does not: put such powers back into the products that use them.
    inline: dict = {}
    kept = []
    bases: dict = {}
    fresh = sp.numbered_symbols(prefix + "b")
    for s, e in repl:
        e = e.xreplace(inline)
        if e.is_Mul and e.could_extract_minus_sign() and len(e.args) == 2 and e.args[0] == -1:
            inline[s] = e  # a negation is no temporary: -x inside a sum prints as a subtraction
            continue
        if e.is_Pow and e.exp.is_Integer and e.exp < 0:
            base = e.base
            if not base.is_Atom:  # the base itself stays a temporary
                if base not in bases:
                    bases[base] = next(fresh)
                    kept.append((bases[base], base))
                base = bases[base]
            inline[s] = base**e.exp
        else:
            kept.append((s, e))
    reduced = [r.xreplace(inline) for r in reduced]
    named = [(s, e.xreplace(inline)) for s, e in named]
    n = len(named)
    assigns = kept + [(s, r) for (s, _), r in zip(named, reduced[:n])]
    return assigns, reduced[n:]


class _Namer:
    """Fresh symbols for lifted selects (one per distinct node)."""

    def __init__(self):
        self.n = 0

    def __call__(self):
        self.n += 1
        return sp.Symbol(f"_w{self.n}", real=True)


def _lift(assigns, roots, namer, lifted):
    """Every Piecewise that is not the whole right-hand side of an assignment becomes its
    own assignment (innermost first); returns (assignments, roots) with those replaced."""
    out = []

    def visit(e, top):
        if not isinstance(e, sp.Basic) or e.is_Atom:
            return e
        if isinstance(e, sp.Piecewise) and not top and e in lifted:
            return lifted[e]
        args = [visit(a, False) for a in e.args]
        new = e.func(*args) if any(a is not b for a, b in zip(args, e.args)) else e
        if isinstance(e, sp.Piecewise) and not top:
            s = namer()
            lifted[e] = s
            out.append((s, new))
            return s
        return new

    for s, e in assigns:
        out.append((s, visit(e, True)))
    roots = [visit(r, False) if isinstance(r, sp.Basic) else r for r in roots]
    return out, roots


def _substitute_copies(assigns, roots, alias):
    """Drop assignments ``a = b`` (b a symbol or number), reading b where a was read;
    ``alias`` (updated) maps each dropped name to what replaces it."""
    out = []
    for s, e in assigns:
        e = e.xreplace(alias) if alias else e
        if e.is_Atom and not isinstance(e, Boolean):
            alias[s] = e
        else:
            out.append((s, e))
    roots = [r.xreplace(alias) if isinstance(r, sp.Basic) else r for r in roots]
    return out, roots


def _order(assigns, roots, done, ranked=0):
    """Assignments needed by ``roots`` and not in ``done``, dependencies first.

    The first ``ranked`` roots (the outputs; the rest, range assumptions, follow them in their
    own order) are visited smallest dependency cone first, ties in their own order: what a
    small root needs is computed and read while few other values are live, and the values a
    large root needs are computed last, next to their reads.  A compiler keeps the order it is
    given more or less, and on two-operand x86 every value live across another's computation
    can cost a register copy (gcc 12 -O2, to_matrix: 54 instructions with the diagonal's
    squares first, 50 with the off-diagonal products first)."""
    table = dict(assigns)
    index = {s: i for i, (s, _) in enumerate(assigns)}
    out = []

    def needs(e) -> list:
        """The assignments ``e`` reads directly, in their order."""
        return sorted(sp.sympify(e).free_symbols & table.keys(), key=index.__getitem__)

    def cone(r) -> int:
        seen: set = set()
        todo = [s for s in needs(r) if s not in done]
        while todo:
            s = todo.pop()
            if s not in seen:
                seen.add(s)
                todo.extend(d for d in needs(table[s]) if d not in done)
        return len(seen)

    def visit(sym):
        if sym in done:
            return
        done.add(sym)
        for dep in needs(table[sym]):
            visit(dep)
        out.append((sym, table[sym]))

    first = sorted(range(min(ranked, len(roots))), key=lambda k: (cone(roots[k]), k))
    for k in [*first, *range(len(first), len(roots))]:
        for sym in needs(roots[k]):
            visit(sym)
    return out


def _frozen_map(assigns) -> dict:
    """CSE temporary or lifted select -> its expression in spec bindings and inputs (what a
    branch condition stands for in the spec's own terms)."""
    full: dict = {}
    for s, e in assigns:
        if s.name.startswith(("_x", "_w")):
            full[s] = e.xreplace(full)
    return full


def _frozen(assigns) -> dict:
    """expression -> name of every value statement, each expression written in the atoms
    Jacobian expressions use (inputs and spec bindings: CSE temporaries and lifted selects
    expanded), so that a Jacobian reads the value program's results instead of recomputing."""
    full: dict = {}
    table: dict = {}
    for s, e in assigns:
        e = e.xreplace(full)
        if s.name.startswith(("_x", "_w")):  # CSE temporaries (and their divisors), lifted selects
            full[s] = e
        if not e.is_Atom:
            table.setdefault(e, s)
    return table


class LoweredProgram:
    """One lowered build of an entry: value statements, Jacobian statements (grouped by
    the input they differentiate), checks, flat outputs and Jacobian entries."""

    def __init__(self, op, build: Build, with_jacobians: bool, tangent_space: bool = False):
        self.op = op
        self.build = build
        # tangent: values and Jacobians of Op.tangent_program (unit quaternion inputs)
        source = op.tangent_program(build) if tangent_space else None
        prog = source.value if source else op.program(build)
        namer = _Namer()
        lifted: dict = {}
        # values (with the range assumptions, so they share subexpressions)
        roots = list(prog.outputs) + list(prog.assumptions)
        assigns, reduced = _cse(prog.bindings, roots, "_x")
        assigns, reduced = share_products(assigns, reduced, assigns, sp.numbered_symbols("_xp"))
        n_out = len(prog.outputs)
        assigns = _order(assigns, reduced, set(), ranked=n_out)
        assigns, reduced = _lift(assigns, reduced, namer, lifted)
        alias: dict = {}
        assigns, reduced = _substitute_copies(assigns, reduced, alias)
        self.inputs = prog.inputs
        self.notes = dict(prog.notes)
        self.expanded = {s: e for s, e in _frozen_map(assigns).items()}
        self.outputs = reduced[:n_out]
        self.values = [Stmt(s, e) for s, e in _order(assigns, reduced, set(), ranked=n_out)]
        self.checks = [RangeCheck(sp.Symbol(f"_ok{i}"), c) for i, c in enumerate(reduced[n_out:])]
        self.jacobians = None
        self.jacobian_stmts: list = []
        if not with_jacobians:
            return
        jp = source or op.jacobian_program(build)
        tangent = jp.bindings[jp.n_value_bindings :]
        flat = [e for jac in jp.jacobians for row in jac for e in row]
        # read the value program's names (copies it dropped under what replaced them), and
        # reuse its temporaries: their expressions are replaced by their names
        frozen = _frozen(assigns)
        tangent = [(s, e.xreplace(alias).xreplace(frozen)) for s, e in tangent]
        flat = [sp.sympify(e).xreplace(alias).xreplace(frozen) for e in flat]
        j_assigns, j_reduced = _cse(tangent, flat, "_y")
        j_assigns, j_reduced = share_products(j_assigns, j_reduced, assigns + j_assigns, sp.numbered_symbols("_yp"))
        j_assigns = _order(j_assigns, j_reduced, {s for s, _ in assigns})
        j_assigns, j_reduced = _lift(j_assigns, j_reduced, namer, lifted)
        j_assigns, j_reduced = _substitute_copies(j_assigns, j_reduced, alias)
        self.jacobians = []
        rest = list(j_reduced)
        for arg_syms, jac_rows in zip(jp.inputs, jp.jacobians):
            rows, cols = len(jac_rows), len(arg_syms) if not source else len(jac_rows[0])
            take, rest = rest[: rows * cols], rest[rows * cols :]
            self.jacobians.append([take[i * cols : (i + 1) * cols] for i in range(rows)])
        # group: the input whose Jacobian alone needs a statement, "shared" if several do
        value_syms = {s.sym for s in self.values}
        needs = []
        for jac in self.jacobians:
            roots_k = [e for row in jac for e in row]
            needs.append({s for s, _ in _order(j_assigns, roots_k, set(value_syms))})
        for s, e in _order(j_assigns, j_reduced, set(value_syms)):
            owners = [k for k, need in enumerate(needs) if s in need]
            self.jacobian_stmts.append(Stmt(s, e, group=owners[0] if len(owners) == 1 else "shared"))


def _results(prog: LoweredProgram, with_jacobians):
    res = [Result(a.name, a.shape, a.size, None) for a in prog.op.outputs]
    if with_jacobians:
        for k, (a, rows) in enumerate(zip(prog.op.inputs, prog.jacobians)):
            shape = (len(rows), len(rows[0]))
            res.append(Result(f"d_{a.name}", shape, shape[0] * shape[1], k))
    return res


def _stores(prog: LoweredProgram, with_jacobians):
    stores = []
    k = 0
    for a in prog.op.outputs:
        for i in range(a.size):
            stores.append((a.name, i, prog.outputs[k]))
            k += 1
    jac_stores = []
    if with_jacobians:
        for g, (a, rows) in enumerate(zip(prog.op.inputs, prog.jacobians)):
            entries = [e for row in rows for e in row]
            jac_stores.append((f"d_{a.name}", g, entries))
    return stores, jac_stores


def _roots(stores, jac_stores):
    roots = [e for _, _, e in stores]
    for _, _, entries in jac_stores:
        roots += entries
    return roots


def _live(roots) -> set:
    out: set = set()
    for r in roots:
        out |= set(sp.sympify(r).free_symbols)
    return out


def _one_condition(values, derivatives):
    """The derivatives' statements with each select on a condition the values' selects also
    test reading it as the values write it.  The two are shared out separately (_cse), so a
    where() and its derivatives can meet as ``c`` and ``y = c``, or with a product of ``c``
    named in one only: to the scheduler two conditions, each with its branch, and the work
    both false arms need computed in front of both.  Conditions are compared with the
    derivatives' own temporaries written out.  For the branching body only: a target that
    evaluates every arm (every_arm) keeps the named truth value, computed once."""
    defs = {s.sym: s.expr for s in derivatives if not is_select(s.expr)}

    def plain(c):
        for _ in range(len(defs) + 1):
            wider = c.xreplace(defs)
            if wider == c:
                return c
            c = wider
        return c

    written = {plain(s.expr.args[0][1]): s.expr.args[0][1] for s in values if is_select(s.expr)}
    out = []
    for s in derivatives:
        if is_select(s.expr):
            (a, c), (b, _) = s.expr.args
            w = written.get(plain(c))
            if w is not None and w != c:
                s = replace(s, expr=sp.Piecewise((a, w), (b, True)))
        out.append(s)
    return out


def _function(op, name, kind, prog: LoweredProgram, fallback):
    jac = kind != "value"
    stores, jac_stores = _stores(prog, jac)
    items = prog.values + (prog.jacobian_stmts if jac else []) + prog.checks
    every_arm = tidy(list(items), _live(_roots(stores, jac_stores)))  # flat: every select and guard as written
    live_values = _live([e for _, _, e in stores])
    value_body = tidy(schedule(prog.values + prog.checks, live_values), live_values)
    body = value_body
    if jac:
        # values and derivatives are one region: an arm holds both kinds of work, so a value
        # left inside an arm (a series, a closed form, its libm calls) is computed once and
        # read by the derivatives there.  Top-level work that only one Jacobian reads is a
        # group of its own, which a target may skip when that Jacobian is not requested.
        live = _live(_roots(stores, jac_stores))
        derivatives = _one_condition(prog.values, prog.jacobian_stmts)
        body = tidy(schedule(prog.values + derivatives + prog.checks, live), live)
    for it in walk(body + every_arm + (value_body or [])):
        if isinstance(it, Branch) and not it.note:
            cond = sp.sympify(it.cond).xreplace(prog.expanded)
            it.note = str(prog.notes.get(cond, prog.notes.get(sp.Not(cond), "")))
    return Function(
        name=name,
        op=op,
        kind=kind,
        build=prog.build,
        inputs=list(zip(op.inputs, prog.inputs)),
        results=_results(prog, jac),
        body=body,
        stores=stores,
        jacobian_stores=jac_stores,
        value_body=value_body,
        every_arm_body=every_arm,
        fallback=fallback,
    )


def lower_entry(op, fmt) -> list[Function]:
    """The functions of one spec entry for format ``fmt`` (see the module docstring)."""
    fast = Build(fmt, "ordinary")
    value = LoweredProgram(op, fast, False)
    jac = LoweredProgram(op, fast, True)
    fallback = None
    out = []
    if value.checks:
        fallback = f"{op.name}__full"
        full = LoweredProgram(op, Build(fmt, "full"), True)
        f = _function(op, fallback, "jacobians", full, None)
        f.internal = True
        out.append(f)
    out.insert(0, _function(op, op.name, "value", value, fallback))
    out.insert(1, _function(op, f"{op.name}_with_jacobians", "jacobians", jac, fallback))
    if op.tangent_jacobians:
        out += _tangent_functions(op, fmt)
    return out


def _tangent_functions(op, fmt) -> list[Function]:
    """``<op>_with_tangent_jacobians`` (kind "tangent": unit quaternion inputs, Jacobians in
    the tangent space) and, where its ordinary build has range checks, its full-range
    fallback ``<op>_with_tangent_jacobians__full``."""
    name = f"{op.name}_with_tangent_jacobians"
    prog = LoweredProgram(op, Build(fmt, "ordinary"), True, tangent_space=True)
    fallback = f"{name}__full" if prog.checks else None
    out = [_function(op, name, "tangent", prog, fallback)]
    if fallback:
        full = _function(
            op, fallback, "tangent", LoweredProgram(op, Build(fmt, "full"), True, tangent_space=True), None
        )
        full.internal = True
        out.insert(0, full)
    return out


__all__ = ["LoweredProgram", "lower_entry"]
