"""Target-independent lowering: a spec entry becomes CSE'd straight-line assignments.

Every target prints the same :class:`Lowered` program, so all targets compute exactly the
same sequence of operations (up to each language's libm).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from sympy.logic.boolalg import Boolean


@dataclass
class Assignment:
    target: sp.Symbol
    expr: sp.Expr
    is_bool: bool


@dataclass
class Lowered:
    """``values`` computes everything the outputs need; ``jacobian_temps[k]`` (with
    ``shared_jacobian_temps`` first) what d_<arg k> additionally needs."""

    op: object
    inputs: list  # per input argument: its flat symbols
    values: list  # Assignment, in dependency order
    outputs: list  # flat output expressions
    shared_jacobian_temps: list
    jacobian_temps: list  # per input argument
    jacobians: list | None  # per input argument: rows of entries

    def free_symbols(self) -> set:
        """Every symbol any printed expression refers to."""
        items = [a.expr for a in self.values] + list(self.outputs)
        if self.jacobians is not None:
            items += [a.expr for a in self.shared_jacobian_temps]
            items += [a.expr for temps in self.jacobian_temps for a in temps]
            items += [e for jac in self.jacobians for row in jac for e in row]
        out = set()
        for e in items:
            out |= sp.sympify(e).free_symbols
        return out

    def count_ops(self, which="values") -> int:
        """Arithmetic and function operations executed (all branches, as evaluated)."""
        items = [a.expr for a in self.values] + list(self.outputs)
        if which == "jacobians":
            items += [a.expr for a in self.shared_jacobian_temps]
            items += [a.expr for temps in self.jacobian_temps for a in temps]
            items += [e for jac in self.jacobians or [] for row in jac for e in row]
        return int(sum(sp.count_ops(e) for e in items))


def _cse(named, results):
    """CSE over named bindings and result expressions; returns (assignments, results)."""
    exprs = [e for _, e in named] + list(results)
    repl, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x"), order="none")
    # A temporary b^-k would be printed 1/(b*...*b) and under- or overflow where a/b/b
    # does not: put such powers back into the products that use them.
    inline = {}
    kept = []
    for s, e in repl:
        e = e.xreplace(inline)
        if e.is_Pow and e.exp.is_Integer and e.exp < 0:
            inline[s] = e
        else:
            kept.append((s, e))
    repl = kept
    reduced = [r.xreplace(inline) for r in reduced]
    named = [(s, e.xreplace(inline)) for s, e in named]
    n = len(named)
    assigns = [(s, e) for s, e in repl] + [(s, r) for (s, _), r in zip(named, reduced[:n])]
    return assigns, reduced[n:]


def _order(assigns, roots, done):
    """Assignments needed by ``roots`` and not in ``done``, dependencies first."""
    table = {s: e for s, e in assigns}
    index = {s: i for i, (s, _) in enumerate(assigns)}
    out = []

    def visit(sym):
        if sym in done or sym not in table:
            return
        done.add(sym)
        for dep in sorted(table[sym].free_symbols & table.keys(), key=index.__getitem__):
            visit(dep)
        e = table[sym]
        out.append(Assignment(sym, e, isinstance(e, Boolean) and not isinstance(e, sp.Expr)))

    for r in roots:
        for sym in sorted(r.free_symbols & table.keys(), key=index.__getitem__):
            visit(sym)
    return out


def lower(op, with_jacobians: bool) -> Lowered:
    if not with_jacobians:
        prog = op.program()
        assigns, outs = _cse(prog.bindings, prog.outputs)
        values = _order(assigns, outs, set())
        return Lowered(op, prog.inputs, values, outs, [], [], None)

    jp = op.jacobian_program()
    flat_jacs = [e for jac in jp.jacobians for row in jac for e in row]
    assigns, reduced = _cse(jp.bindings, list(jp.outputs) + flat_jacs)
    n_out = len(jp.outputs)
    outs, rest = reduced[:n_out], reduced[n_out:]
    jacobians = []
    for k, _jac in enumerate(jp.jacobians):
        cols = len(jp.inputs[k])
        take = n_out * cols
        entries, rest = rest[:take], rest[take:]
        jacobians.append([entries[i * cols : (i + 1) * cols] for i in range(n_out)])
    done: set = set()
    values = _order(assigns, outs, done)
    # temps needed by more than one Jacobian are computed once, before any of them
    needs = []
    for jac in jacobians:
        needs.append({a.target for a in _order(assigns, [e for row in jac for e in row], set(done))})
    counts: dict = {}
    for need in needs:
        for s in need:
            counts[s] = counts.get(s, 0) + 1
    shared_roots = [s for s in sorted(counts, key=str) if counts[s] > 1]
    shared = _order(assigns, shared_roots, done)
    per_jac = [_order(assigns, [e for row in jac for e in row], done) for jac in jacobians]
    return Lowered(op, jp.inputs, values, outs, shared, per_jac, jacobians)
