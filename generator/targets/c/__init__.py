"""C99 target: one header and one source, libm only, no allocation, no globals."""

from __future__ import annotations

from pathlib import Path

import sympy as sp
from sympy.printing.c import C99CodePrinter

from ...printing import TargetPrinter, doc_lines, double_literal, fingerprint, local_name, template_env
from ...target import CBuild, Check, Target
from .schedule import Lifter, Stmt, refs, schedule, stmt_refs

NAME = "c"
OUT_DIR = "c"
PREFIX = "qs_"


class Printer(TargetPrinter, C99CodePrinter):
    """C99 printer: where() as ?: (and if/else blocks, see schedule.py), C logic."""

    def _print_Add(self, e, order=None):
        # 2*a + 2*b + 2*c -> 2*(a + b + c): exact (doubling commutes with rounding) as long
        # as no term is subnormal or overflows
        split = [t.as_coeff_Mul() for t in e.args]
        c = split[0][0]
        if (
            len(split) > 1
            and c.is_Rational
            and abs(c) == 2
            and all(k == c for k, _ in split)
            and all(not f.is_Number for _, f in split)
        ):
            return f"{double_literal(c)}*({self._print(sp.Add(*[f for _, f in split]))})"
        return super()._print_Add(e, order)

    lifted: dict = {}
    _top = None

    def stmt_expr(self, stmt):
        """``stmt``'s right-hand side, lifted Piecewise nodes other than itself by name."""
        own = self.lifted.get(stmt.expr, stmt.sym) == stmt.sym
        self._top = stmt.expr if own else None
        try:
            return self.doprint(stmt.expr)
        finally:
            self._top = None

    def _print_Piecewise(self, e):
        if e is not self._top and e in self.lifted:
            return local_name(self.lifted[e])
        (a, cond), (b, _) = e.args
        return f"(({self._print(cond)}) ? ({self._print(a)}) : ({self._print(b)}))"

    def _print_And(self, e):
        return "(" + " && ".join(self._print(a) for a in e.args) + ")"

    def _print_Or(self, e):
        return "(" + " || ".join(self._print(a) for a in e.args) + ")"

    def _print_Not(self, e):
        return f"(!{self._print(e.args[0])})"


def _signature(op, jac: bool):
    parts = []
    for a in op.inputs:
        parts.append(f"double {a.name}" if a.shape == () else f"const double {a.name}[{a.size}]")
    for a in op.outputs:
        parts.append(f"double *{a.name}" if a.shape == () else f"double {a.name}[{a.size}]")
    if jac:
        parts += [f"double *d_{a.name}" for a in op.inputs]
    suffix = "_with_jacobians" if jac else ""
    return f"void {PREFIX}{op.name}{suffix}({', '.join(parts)})"


def signature(op, jac: bool) -> str:
    """The declarations of quatspec.h and quatspec_batch.h, for docs/reference/."""
    return _signature(op, jac) + ";\n" + _batch(op, jac)[0] + ";"


def _batch(op, jac: bool):
    """Signature and loop-body call of qs_<op>[_with_jacobians]_batch."""
    parts, args = ["size_t n"], []
    for a in op.inputs:
        parts.append(f"const double *{a.name}")
        args.append(f"{a.name}[i]" if a.shape == () else f"{a.name} + {a.size}*i")
    for a in op.outputs:
        parts.append(f"double *{a.name}")
        args.append(f"{a.name} + i" if a.shape == () else f"{a.name} + {a.size}*i")
    if jac:
        for a in op.inputs:
            parts.append(f"double *d_{a.name}")
            args.append(f"d_{a.name} + {op.out_size * a.size}*i")
    suffix = "_with_jacobians" if jac else ""
    return (
        f"void {PREFIX}{op.name}{suffix}_batch({', '.join(parts)})",
        f"{PREFIX}{op.name}{suffix}({', '.join(args)})",
    )


def _emit(items, printer, indent, lines):
    for it in items:
        if isinstance(it, Stmt):
            rhs = printer.stmt_expr(it)
            if it.declare:
                lines.append(f"{indent}const {it.ctype} {local_name(it.sym)} = {rhs};")
            else:
                lines.append(f"{indent}{local_name(it.sym)} = {rhs};")
            continue
        for ctype in ("int", "double"):
            names = [local_name(s.sym) for s in it.selects if s.ctype == ctype]
            if names:
                lines.append(f"{indent}{ctype} {', '.join(names)};")
        lines.append(f"{indent}if ({printer.doprint(it.cond)}) {{")
        _emit(it.then, printer, indent + "    ", lines)
        lines.append(f"{indent}}} else {{")
        _emit(it.other, printer, indent + "    ", lines)
        lines.append(f"{indent}}}")


def _body(lw, printer):
    """The function body: loads, guarded value region, Jacobians, then the outputs.

    Each region (values, shared Jacobian temps, each input's Jacobian) is scheduled by
    :func:`.schedule.schedule`, so work a ``where()`` arm alone needs sits in an ``if``.
    """
    op = lw.op
    used = lw.free_symbols()
    lines = []
    for a, syms in zip(op.inputs, lw.inputs):
        if a.shape != ():
            for i, s in enumerate(syms):
                if s in used:
                    lines.append(f"const double {local_name(s)} = {a.name}[{i}];")
        elif syms[0] not in used:
            lines.append(f"(void){a.name};")
    taken = {local_name(s) for s in used}
    taken |= {local_name(a.target) for a in lw.values + lw.shared_jacobian_temps}
    taken |= {local_name(a.target) for temps in lw.jacobian_temps for a in temps}
    lifter = Lifter("w", taken)
    printer.lifted = lifter.names

    def stmts_of(assigns, roots):
        stmts = []
        for asg in assigns:
            stmts += lifter.lift(asg.expr)
            stmts.append(Stmt(asg.target, asg.expr, "int" if asg.is_bool else "double"))
        for e in roots:
            stmts += lifter.lift(e, top=False)
        return stmts

    # One input: its Jacobian is wanted exactly when anything beyond the value is, so the
    # whole function is one region (a select's arm then holds its value and Jacobian work
    # together) behind a values-only fast path for d == NULL.  Several inputs: values,
    # shared Jacobian temps and each input's Jacobian are separate regions, so a NULL
    # d_<arg> still skips that input's work.
    merge = lw.jacobians is not None and len(op.inputs) == 1
    value_stmts = stmts_of(lw.values, lw.outputs)
    regions = [(value_stmts, list(lw.outputs))]
    per_input = []
    if lw.jacobians is not None:
        shared = stmts_of(lw.shared_jacobian_temps, [])
        for temps, jac in zip(lw.jacobian_temps, lw.jacobians):
            entries = [e for row in jac for e in row]
            per_input.append((stmts_of(temps, entries), entries))
        if not merge:
            regions.append((shared, []))
            regions += per_input
        else:
            allst = value_stmts + shared + [st for sts, _ in per_input for st in sts]
            regions = [(allst, list(lw.outputs) + [e for _, ents in per_input for e in ents])]
    # what each region must leave behind: what its own roots and every later region read
    scheduled = []
    later = set()
    for stmts, roots in reversed(regions):
        live = set(later)
        for e in roots:
            live |= refs(e, lifter.names)
        scheduled.append(schedule(stmts, live, lifter.names))
        later = live | set().union(*(stmt_refs(st, lifter.names) for st in stmts))
    scheduled.reverse()

    def root(e):
        return printer.stmt_expr(Stmt(None, e))

    out_lines = []
    k = 0
    for a in op.outputs:
        for i in range(a.size):
            lhs = f"*{a.name}" if a.shape == () else f"{a.name}[{i}]"
            out_lines.append(f"{lhs} = {root(lw.outputs[k])};")
            k += 1
    if lw.jacobians is None:
        _emit(scheduled[0], printer, "", lines)
        return lines + out_lines
    if merge:
        no_jac = " && ".join(f"d_{a.name} == NULL" for a in op.inputs)
        lines.append(f"if ({no_jac}) {{")
        _emit(
            schedule(value_stmts, set().union(*(refs(e, lifter.names) for e in lw.outputs)), lifter.names),
            printer,
            "    ",
            lines,
        )
        lines += ["    " + ln for ln in out_lines] + ["    return;", "}"]
        _emit(scheduled[0], printer, "", lines)
        for a, jac in zip(op.inputs, lw.jacobians):
            lines.append(f"if (d_{a.name} != NULL) {{")
            cols = a.size
            for i, row in enumerate(jac):
                for j, entry in enumerate(row):
                    lines.append(f"    d_{a.name}[{i * cols + j}] = {root(entry)};")
            lines.append("}")
        return lines + out_lines
    _emit(scheduled[0], printer, "", lines)
    any_jac = " || ".join(f"d_{a.name} != NULL" for a in op.inputs)
    jac_lines = []
    _emit(scheduled[1], printer, "    ", jac_lines)
    for a, items, jac in zip(op.inputs, scheduled[2:], lw.jacobians):
        jac_lines.append(f"    if (d_{a.name} != NULL) {{")
        _emit(items, printer, "        ", jac_lines)
        cols = a.size
        for i, row in enumerate(jac):
            for j, entry in enumerate(row):
                jac_lines.append(f"        d_{a.name}[{i * cols + j}] = {root(entry)};")
        jac_lines.append("    }")
    # Jacobians are written before the outputs so that outputs may alias inputs
    return lines + [f"if ({any_jac}) {{"] + jac_lines + ["}"] + out_lines


def render(ops, lowered, conventions):
    env = template_env(Path(__file__).parent)
    printer = Printer({"strict": False})
    funcs = []
    for op in ops:
        for jac in (False, True):
            lw = lowered[(op.name, jac)]
            batch_signature, batch_call = _batch(op, jac)
            funcs.append(
                {
                    "op": op,
                    "jac": jac,
                    "signature": _signature(op, jac),
                    "batch_signature": batch_signature,
                    "batch_call": batch_call,
                    "doc": doc_lines(op),
                    "ops": lw.count_ops("jacobians" if jac else "values"),
                    "body": _body(lw, printer),
                }
            )
    ctx = {"funcs": funcs, "conventions": conventions, "prefix": PREFIX, "fingerprint": fingerprint(ops, lowered)}
    # quatspec_dispatch.{h,c}: by-name table of uniform wrappers for the conformance C
    # runner (not in the library); quatspec_batch.{h,c}: the batch kernels (in the library)
    return {
        f"{OUT_DIR}/{name}": env.get_template(name + ".j2").render(ctx)
        for name in (
            "quatspec.h",
            "quatspec.c",
            "quatspec_dispatch.h",
            "quatspec_dispatch.c",
            "quatspec_batch.h",
            "quatspec_batch.c",
        )
    }


TARGET = Target(
    name=NAME,
    title="C99, double",
    language="c",
    out_dir=OUT_DIR,
    scalar="float64",
    covers="full",
    header_suffixes=(".c", ".h"),
    checks=(
        Check("c-runner", "c-runner", {"exe": f"build/{OUT_DIR}/qs_conformance"}),
        Check("c", "c-abi", {"library": f"build/{OUT_DIR}/libquatspec.so", "prefix": PREFIX, "scalar": "double"}),
    ),
    render=render,
    signature=signature,
    c_build=CBuild(
        sources=(f"generated/{OUT_DIR}/quatspec.c", f"generated/{OUT_DIR}/quatspec_batch.c"),
        headers=(f"generated/{OUT_DIR}/quatspec.h", f"generated/{OUT_DIR}/quatspec_batch.h"),
        library="quatspec",
        runner_sources=(f"generated/{OUT_DIR}/quatspec_dispatch.c",),
    ),
    requires=("cc",),
)
