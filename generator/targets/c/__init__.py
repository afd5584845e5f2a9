"""C99 target: one header and one source, libm only, no allocation, no globals.

The lowered form prints as it is: statements as ``const`` locals, branches as if/else,
checks as an early call of the entry's full-range fallback, optional Jacobians behind
``d_<arg> != NULL`` tests.  Straight-line parts whose outputs pair up (a value function,
a Jacobian's block, the outputs at the end) are printed in two lanes as well, behind a
feature test with the scalar code as the fallback (simd.py).  One renderer serves every C
scalar type (see ``CTarget``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import sympy as sp
from sympy.printing.c import C99CodePrinter

from spec.vocabulary import functions

from ...ir import Function, memo, walk
from ...printing import (
    TargetPrinter,
    by_group,
    copies,
    doc_lines,
    fingerprint,
    is_copy,
    literal,
    names,
    negations,
    template_env,
)
from ...relabel import input_components, result_sources, twin, unchanged
from ...schedule import LIBRARY_CALLS, Branch, RangeCheck, Stmt
from ...target import QUATSPEC, CBuild, Check, Package, Target
from .simd import two_lane_body

NAME = "c"
OUT_DIR = "c"


@dataclass(frozen=True)
class CFlavour:
    """What differs between C targets of different scalar types."""

    scalar: str  # "float64" or "float32"
    ctype: str  # "double" or "float"
    prefix: str  # "qs_" or "qsf_"
    header: str  # "quatspec" or "quatspecf" (file stem)
    suffix: str  # libm suffix: "" or "f"


DOUBLE = CFlavour("float64", "double", "qs_", "quatspec", "")
FLOAT = CFlavour("float32", "float", "qsf_", "quatspecf", "f")  # the c_float target's


def printer_for(flavour: CFlavour):
    class Printer(TargetPrinter, C99CodePrinter):
        """C99 printer: selects as ?:, C logic, libm names of the scalar type."""

        POW, HYPOT, LOG1P, FABS = (f"{n}{flavour.suffix}" for n in ("pow", "hypot", "log1p", "fabs"))
        SQRT = f"{flavour.prefix}_sqrt"  # libm's, or the instruction where clang would call it (quatspec.c)
        SCALAR = flavour.scalar
        MAX = {"double": "DBL_MAX", "float": "FLT_MAX"}[flavour.ctype]  # float.h's
        NOT_NAN, IS_NAN = "(!isnan({}))", "isnan({})"  # math.h's, of any floating type

        def _power_of_two(self, k):
            return f"0x1p{k:+d}{flavour.suffix}"  # a C99 hexadecimal floating constant

        def _print_Piecewise(self, e):
            (a, cond), (b, _) = e.args
            return f"(({self._print(cond)}) ? ({self._print(a)}) : ({self._print(b)}))"

        def _print_And(self, e):
            return "(" + " && ".join(self._print(a) for a in e.args) + ")"

        def _or(self, parts):
            return "(" + " || ".join(parts) + ")"

        def _not(self, text):
            return f"(!{text})"

        def _print_BooleanTrue(self, e):
            return "1"

        def _print_BooleanFalse(self, e):
            return "0"

        def _print_Function(self, e):
            # (Norm, log1p and Abs have their own printers: TargetPrinter)
            if e.func not in functions():
                raise NotImplementedError(f"C printer: no rendering for {e.func.__name__}")
            return f"{e.func.__name__}{flavour.suffix}(" + ", ".join(self._print(a) for a in e.args) + ")"

        _print_sin = _print_cos = _print_exp = _print_log = _print_atan2 = _print_Function
        _print_asin = _print_acos = _print_atan = _print_Function

    return Printer({"strict": False})


def c_name(f: Function, flavour: CFlavour) -> str:
    if f.internal:  # the full-range fallback: file-local
        return f"{flavour.prefix}_{f.name.replace('__full', '_full')}"
    return f"{flavour.prefix}{f.name}"


def signature(f: Function, flavour: CFlavour) -> str:
    t = flavour.ctype
    parts = []
    for a, _ in f.inputs:
        parts.append(f"{t} {a.name}" if a.shape == () else f"const {t} {a.name}[{a.size}]")
    for r in f.results:
        if r.group is None:
            parts.append(f"{t} *{r.name}" if r.shape == () else f"{t} {r.name}[{r.size}]")
        else:
            parts.append(f"{t} *{r.name}")
    static = "static " if f.internal else ""
    return f"{static}void {c_name(f, flavour)}({', '.join(parts)})"


class _Body:
    """Prints one function's lowered body."""

    def __init__(self, f: Function, flavour: CFlavour, printer, fallback_call):
        self.f = f
        self.flavour = flavour
        self.p = printer
        self.fallback_call = fallback_call
        self.lines: list = []
        # input element -> its array element: what statements read once a library call may
        # have run on the way to them (every xmm register is caller-saved, so a local kept
        # across the call costs a spill and a reload, the array one load); ``called`` says
        # whether one may have, ``locals_read`` which locals were printed (the ones declared)
        self.arrays = {s: f"{a.name}[{i}]" for a, syms in f.inputs if a.shape != () for i, s in enumerate(syms)}
        self.element = {s: i for a, syms in f.inputs if a.shape != () for i, s in enumerate(syms)}
        self.called = False
        self.locals_read: set = set()

    def expr(self, e) -> str:
        return self.printed(e, self.arrays if self.called else {})

    def printed(self, e, arrays: dict) -> str:
        """``e`` printed with the inputs in ``arrays`` read from their array elements."""
        e = sp.sympify(e)
        read = {self.p.same.get(s, s) for s in e.free_symbols}  # (a copy reads what it copies)
        self.locals_read |= (read & self.arrays.keys()) - arrays.keys()
        keep = {s: self.p.table[s] for s in arrays}
        self.p.table.update(arrays)
        try:
            return self.p.doprint(e)
        finally:
            self.p.table.update(keep)

    def lines_of(self, items) -> list:
        """The lines ``items`` print as, unindented, without adding them to the body."""
        return self.captured(lambda: self.items(items, ""))

    def captured(self, print_) -> list:
        """The lines ``print_()`` prints, without adding them to the body (nor its calls to
        what the body reads next)."""
        keep, self.lines, called = self.lines, [], self.called
        print_()
        out, self.lines, self.called = self.lines, keep, called
        return out

    def name(self, sym) -> str:
        return self.p.table[sym]

    def ctype(self, stmt: Stmt) -> str:
        return "int" if stmt.is_bool else self.flavour.ctype

    def items(self, items, ind):
        checks: list = []
        # the partners tidy paired, where both are in this list (a Jacobian's block may have
        # taken one): one sincos call where the first stood
        listed = {it.sym: it for it in items if isinstance(it, Stmt)}
        done: set = set()
        for k, it in enumerate(items):
            if isinstance(it, Stmt) and it.partner in listed:
                if it.sym in done:  # printed with its partner
                    continue
                other = listed[it.partner]
                done.add(other.sym)
                s, c = (it, other) if isinstance(it.expr, sp.sin) else (other, it)
                self.lines.append(f"{ind}{self.flavour.ctype} {self.name(s.sym)}, {self.name(c.sym)};")
                arg = self.expr(s.expr.args[0])
                self.lines.append(
                    f"{ind}{self.flavour.prefix}_sincos({arg}, &{self.name(s.sym)}, &{self.name(c.sym)});"
                )
                self.called = True
                continue
            if isinstance(it, RangeCheck):
                checks.append(it.cond)
                # checks one after the other (copies, not printed, aside) are one test
                after = next((x for x in items[k + 1 :] if not is_copy(x)), None)
                if not isinstance(after, RangeCheck):
                    parts = []
                    for c in checks:  # each condition once (the assumptions of several helpers repeat)
                        for p in c.args if isinstance(c, sp.And) else (c,):
                            if p not in parts:
                                parts.append(p)
                    cond = " && ".join(self.expr(c) for c in parts)
                    # outside the range the ordinary program is written for: the full one
                    self.lines.append(f"{ind}if (!({cond})) {{")
                    self.lines.append(f"{ind}    {self.fallback_call};")
                    self.lines.append(f"{ind}    return;")
                    self.lines.append(f"{ind}}}")
                    checks = []
            elif is_copy(it):  # not printed: its reads print what it copies
                continue
            elif isinstance(it, Branch):
                for ctype in ("int", self.flavour.ctype):
                    declared = [self.name(s.sym) for s in it.selects if s.declare and self.ctype(s) == ctype]
                    if declared:
                        self.lines.append(f"{ind}{ctype} {', '.join(declared)};")
                if it.note:
                    self.lines.append(f"{ind}/* {it.note} */")
                self.lines.append(f"{ind}if ({self.expr(it.cond)}) {{")
                before = self.called
                self.items(it.then, ind + "    ")
                self.called, then_called = before, self.called
                self.lines.append(f"{ind}}} else {{")
                self.items(it.other, ind + "    ")
                self.called = self.called or then_called
                self.lines.append(f"{ind}}}")
            else:
                text = self.expr(it.expr)
                lhs = f"const {self.ctype(it)} {self.name(it.sym)}" if it.declare else self.name(it.sym)
                self.lines.append(f"{ind}{lhs} = {text};")
                self.called = self.called or sp.sympify(it.expr).has(*LIBRARY_CALLS)

    def stores(self, ind):
        """The outputs' stores.  Once a library call may have run, they read the inputs from
        their arrays as the statements do, but element k of an input only while no earlier
        store has written element k of an output: an output may be the very array of an
        input (quatspec.h), and each store then overwrites only its own element."""
        written: set = set()
        for out, i, e in self.f.stores:
            r = next(r for r in self.f.results if r.name == out)
            lhs = f"*{out}" if r.shape == () else f"{out}[{i}]"
            again = {s: t for s, t in self.arrays.items() if self.element[s] not in written} if self.called else {}
            self.lines.append(f"{ind}{lhs} = {self.printed(e, again)};")
            written.add(i)


def _readers(f: Function) -> dict:
    """symbol -> who reads it: a top-level statement or check (its symbol), a Jacobian's
    entries (("store", group)), the outputs' stores ("out"), or anything inside a branch
    and a branch's condition (None)."""
    readers: dict = {}

    def read(e, who):
        for s in sp.sympify(e).free_symbols:
            readers.setdefault(s, set()).add(who)

    for it in f.body:
        if isinstance(it, Branch):
            read(it.cond, None)
            for x in walk(it.then + it.other):
                read(x.expr if isinstance(x, Stmt) else x.cond, None)
        else:
            read(it.expr if isinstance(it, Stmt) else it.cond, it.sym)
    for _, g, entries in f.jacobian_stores:
        for e in entries:
            read(e, ("store", g))
    for _, _, e in f.stores:
        read(e, "out")
    return readers


def _split_tails(f: Function, readers: dict):
    """Top-level Jacobian statements that only their own d_<arg> reads: they move into
    that Jacobian's ``if (d_<arg> != NULL)`` block, so an unrequested Jacobian costs nothing."""
    n_groups = len(f.inputs)
    if f.kind == "value" or n_groups == 1:
        return f.body, {}
    owner: dict = {}
    tails: dict = {}
    keep: list = []
    for it in reversed(f.body):
        if isinstance(it, Stmt) and isinstance(it.group, int) and it.declare:
            rs = readers.get(it.sym, set())
            ok = all(r == ("store", it.group) or owner.get(r) == it.group for r in rs)
            if ok:
                owner[it.sym] = it.group
                tails.setdefault(it.group, []).insert(0, it)
                continue
        keep.insert(0, it)
    return keep, tails


def render_function(f: Function, flavour: CFlavour, fallback: Function | None, value: Function | None = None) -> list:
    """The body of ``f``; ``value``: the entry's value function, which a Jacobian function
    calls when no Jacobian is requested (the same statements: ``Function.value_body``)."""
    printer = printer_for(flavour)
    printer.table = names(f)
    printer.same, printer.defs = copies(walk(f.body)), negations(walk(f.body))
    args = [a.name for a, _ in f.inputs] + [r.name for r in f.results if r.group is None]
    nulls = [("NULL" if f.kind == "value" else f"d_{a.name}") for a, _ in f.inputs]
    call = f"{c_name(fallback, flavour)}({', '.join(args + nulls)})" if fallback else None
    body = _Body(f, flavour, printer, call)
    used = f.used_inputs()
    for a, syms in f.inputs:
        printer.table.update({s: s.name for s in syms} if a.shape != () else {syms[0]: a.name})

    def inputs(lines: list) -> list:
        """``lines`` after the inputs' locals (those printed: body.locals_read)."""
        head = []
        for a, syms in f.inputs:
            if a.shape == ():
                if syms[0] not in used and not call:
                    head.append(f"(void){a.name};")
                continue
            head += [
                f"const {flavour.ctype} {s.name} = {a.name}[{i}];" for i, s in enumerate(syms) if s in body.locals_read
            ]
        return head + lines

    if f.kind == "value":
        body.items(f.body, "")
        body.stores("")
        body.lines = inputs(body.lines)
        lanes = two_lane_body(body.lines, flavour.ctype, _runtime(flavour))
        # the same operations two at a time where the compiler has two-lane vectors (simd.py)
        return body.lines if lanes is None else _either(flavour, lanes, body.lines)
    # no Jacobian requested: the value program, the same statements as the value function,
    # which runs them (one copy of the value program in the file)
    no_jac = " && ".join(f"d_{a.name} == NULL" for a, _ in f.inputs)
    if value is not None:
        body.lines += [f"if ({no_jac}) {{", f"    {c_name(value, flavour)}({', '.join(args)});", "    return;", "}"]
    elif f.internal and len(f.inputs) == 1:
        # the full-range fallback (only inputs outside the ordinary range reach it) computes
        # its Jacobian anyway, into a scratch array: the values are the same statements
        r = next(r for r in f.results if r.group is not None)
        body.lines += [
            f"{flavour.ctype} scratch_{r.name}[{r.size}];",
            f"if ({r.name} == NULL) {r.name} = scratch_{r.name};",
        ]
    elif not f.internal:
        body.lines.append(f"if ({no_jac}) {{")
        value_call = f"{c_name(fallback, flavour)}({', '.join(args + ['NULL'] * len(f.inputs))})" if fallback else None
        body.fallback_call = value_call
        main = printer.same, printer.defs
        printer.same, printer.defs = copies(walk(f.value_body)), negations(walk(f.value_body))
        body.items(f.value_body, "    ")
        body.stores("    ")
        body.lines += ["    return;", "}"]
        printer.same, printer.defs = main
    # (a full-range fallback of several inputs skips each Jacobian not requested: its groups)
    body.fallback_call = call
    body.called = False
    readers = _readers(f)
    main, tails = _split_tails(f, readers)
    # the end of the function (the outputs' stores and the top-level statements only they
    # read) in two lanes where simd.py finds that cheaper, as for a value function; those
    # statements then move from main to the end, beside the stores
    tail = _value_only(main, readers)
    stores = body.captured(lambda: body.stores(""))
    printed = set(body.locals_read)
    scalar_tail = body.lines_of(tail) + stores
    tail_lanes = two_lane_body(scalar_tail, flavour.ctype, _runtime(flavour), opaque=True, prefix="out_")
    moved = {id(it) for it in tail} if tail_lanes is not None else set()
    if not moved:  # the tail is printed with main below: the locals this copy read may not be
        body.locals_read = printed
    body.items([it for it in main if id(it) not in moved], "")
    single = len(f.inputs) == 1
    for name, g, entries in f.jacobian_stores:
        ind = "" if single else "    "
        if not single:
            body.lines.append(f"if ({name} != NULL) {{")
        scalar = body.lines_of(tails.get(g, [])) + [f"{name}[{i}] = {body.expr(e)};" for i, e in enumerate(entries)]
        # a Jacobian's entries two at a time, as the outputs (its statements and stores)
        lanes = two_lane_body(scalar, flavour.ctype, _runtime(flavour), opaque=True, prefix=f"{name}_")
        for line in scalar if lanes is None else _either(flavour, lanes, scalar):
            body.lines.append(line if line.startswith("#") else ind + line)
        if not single:
            body.lines.append("}")
    # the outputs last, so that they may alias the inputs
    if tail_lanes is None:
        return inputs(body.lines + stores)
    return inputs([*body.lines, *_either(flavour, tail_lanes, scalar_tail)])


def render_twin(f: Function, flavour: CFlavour) -> list:
    """The body of a relabeling entry's function (generator.relabel): the base's function
    of the relabeled arguments, its results relabeled; an argument or result the relabeling
    keeps is passed as it is.  The base's function does its own range checks and fallback."""
    base, _ = twin(f)
    t = flavour.ctype
    entry: Any = f.op
    lines = [f"/* {entry.relabeling.base} of the relabeled arguments (a signed permutation: exact) */"]
    args = []
    for a, _ in f.inputs:
        comps = input_components(f, a)
        if unchanged(comps):
            args.append(a.name)
            continue
        read = [("-" if sign < 0 else "") + (a.name if a.shape == () else f"{a.name}[{j}]") for j, sign in comps]
        if a.shape == ():
            lines.append(f"const {t} base_{a.name} = {read[0]};")
        else:
            lines.append(f"const {t} base_{a.name}[{a.size}] = {{{', '.join(read)}}};")
        args.append(f"base_{a.name}")
    copies = []
    for r in (r for r in f.results if r.group is None):
        own = result_sources(f, r)
        if unchanged(own):
            args.append(r.name)
            continue
        lines.append(f"{t} base_{r.name}[{r.size}];")
        args.append(f"base_{r.name}")
        for i, (j, sign) in enumerate(own):
            lhs = f"*{r.name}" if r.shape == () else f"{r.name}[{i}]"
            copies.append(f"{lhs} = {'-' if sign < 0 else ''}base_{r.name}[{j}];")
    jacobians = []
    for r in (r for r in f.results if r.group is not None):
        entries = result_sources(f, r)
        if unchanged(entries):
            args.append(r.name)
            continue
        lines.append(f"{t} base_{r.name}[{r.size}];")
        args.append(f"{r.name} != NULL ? base_{r.name} : NULL")
        jacobians.append(f"if ({r.name} != NULL) {{")
        jacobians += [
            f"    {r.name}[{i}] = {'-' if sign < 0 else ''}base_{r.name}[{j}];" for i, (j, sign) in enumerate(entries)
        ]
        jacobians.append("}")
    lines.append(f"{c_name(base, flavour)}({', '.join(args)});")
    return lines + copies + jacobians


def _runtime(flavour: CFlavour) -> str:
    """The prefix of the two-lane type and helpers lanes.inc.j2 defines (qs__v2d, ...)."""
    return f"{flavour.prefix}_"


def _either(flavour: CFlavour, lanes: list, scalar: list) -> list:
    """``lanes`` where the compiler has two-lane vectors, else ``scalar``; the lines they
    begin with in common (simd._paired_stores changes only the stores) printed once."""
    n = 0
    while n < min(len(lanes), len(scalar)) and lanes[n] == scalar[n]:
        n += 1
    return [*scalar[:n], f"#if {_runtime(flavour).upper()}V2D", *lanes[n:], "#else", *scalar[n:], "#endif"]


def _value_only(main: list, readers: dict) -> list:
    """The top-level statements of ``main`` that only the outputs' stores read, directly or
    through each other (they may move to the end of the function)."""
    tail: list = []
    allowed = {"out"}
    for it in reversed(main):
        if isinstance(it, Stmt) and it.declare and not it.is_bool and readers.get(it.sym, {None}) <= allowed:
            tail.insert(0, it)
            allowed.add(it.sym)
    return tail


def declarations(op, jac: bool, flavour: CFlavour) -> str:
    """The declarations of <header>.h and <header>_batch.h for spec entry ``op``, for
    docs/reference/ (the same text the headers carry)."""
    from ...ir import Result

    results = [Result(a.name, a.shape, a.size, None) for a in op.outputs]
    if jac:
        results += [
            Result(f"d_{a.name}", (op.out_size, a.size), op.out_size * a.size, k) for k, a in enumerate(op.inputs)
        ]
    name = op.name + ("_with_jacobians" if jac else "")
    shim = Function(name, op, "jacobians" if jac else "value", None, [(a, []) for a in op.inputs], results, [], [], [])
    return signature(shim, flavour) + ";\n" + _batch(shim, flavour)[0] + ";"


def _batch(f: Function, flavour: CFlavour):
    """Signature and loop-body call of <prefix><op>[_with_jacobians]_batch."""
    t = flavour.ctype
    parts, args = ["size_t n"], []
    for a, _ in f.inputs:
        parts.append(f"const {t} *{a.name}")
        args.append(f"{a.name}[i]" if a.shape == () else f"{a.name} + {a.size}*i")
    for r in f.results:
        parts.append(f"{t} *{r.name}")
        args.append(f"{r.name} + i" if r.shape == () and r.group is None else f"{r.name} + {r.size}*i")
    return (f"void {c_name(f, flavour)}_batch({', '.join(parts)})", f"{c_name(f, flavour)}({', '.join(args)})")


def two_space(lines: list) -> list:
    """``lines`` indented two spaces a level (the LLVM style) instead of the four they are
    printed with: the branches of a program nest deep, and at four spaces a level the
    indentation was a fifth of quatspec.c."""
    out = []
    for line in lines:
        text = line.lstrip(" ")
        out.append(" " * ((len(line) - len(text)) // 2) + text)
    return out


def render_flavour(catalog, conventions, flavour: CFlavour, out_dir: str, package: Package = QUATSPEC):
    env = template_env(Path(__file__).parent)
    funcs, internal = [], []
    functions = [f for fs in catalog.values() for f in fs]
    for fs in catalog.values():
        fallbacks = {f.name: f for f in fs if f.internal}
        values = {f.name: f for f in fs if f.kind == "value"}
        for f in fs:
            if f.relabeled and f.internal:  # the base's function falls back on its own
                continue
            fb = fallbacks.get(f.fallback) if not f.internal else None
            # an ambient-Jacobian function's value part is its entry's value function
            value = values.get(f.name.removesuffix("_with_jacobians")) if f.kind == "jacobians" else None
            if f.relabeled:
                lines = memo(f, ("c", flavour), lambda f=f: render_twin(f, flavour))
            else:
                lines = memo(
                    f,
                    ("c", flavour, fb and fb.name, value and value.name),
                    lambda f=f, fb=fb, value=value: render_function(f, flavour, fb, value),
                )
            entry = {
                "op": f.op,
                "jac": f.kind != "value",
                "kind": f.kind,
                "fname": f.name,
                "jac_sizes": [r.size for r in f.results if r.group is not None],
                "name": c_name(f, flavour),
                "signature": signature(f, flavour),
                "doc": doc_lines(f.op),
                "ops": f.count_ops(),
                "base": f.relabeled[0].op.name if f.relabeled else None,
                "body": two_space(lines),
            }
            if f.internal:
                internal.append(entry)
            else:
                entry["batch_signature"], entry["batch_call"] = _batch(f, flavour)
                funcs.append(entry)
    ctx = {
        "funcs": funcs,
        "internal": internal,
        "conventions": conventions,
        "prefix": flavour.prefix,
        "header": flavour.header,
        "guard": flavour.header.upper(),
        "package": package,
        "ctype": flavour.ctype,
        "scalar_bits": 64 if flavour.scalar == "float64" else 32,
        "fingerprint": fingerprint(functions),
        "groups": by_group([fs[0].op for fs in catalog.values()]),
        "lit": lambda v: literal(sp.sympify(v), flavour.scalar),
    }
    files = {}
    for name in ("quatspec.h", "quatspec.c", "quatspec_batch.h", "quatspec_batch.c"):
        files[f"{out_dir}/{name.replace('quatspec', flavour.header)}"] = env.get_template(name + ".j2").render(ctx)
    # the conformance runner's table keeps one name in every C target's folder
    for name in ("quatspec_dispatch.h", "quatspec_dispatch.c"):
        files[f"{out_dir}/{name}"] = env.get_template(name + ".j2").render(ctx)
    return files


def render(catalog, conventions):
    return render_flavour(catalog, conventions, DOUBLE, OUT_DIR)


def flavours() -> dict:
    """Every C flavour there is, by C scalar type ("double", "float")."""
    return {f.ctype: f for f in (DOUBLE, FLOAT)}


def scalar_format(ctype: str):
    """The spec format a flavour's functions are lowered for."""
    from spec.vocabulary import FLOAT32, FLOAT64

    return {"float64": FLOAT64, "float32": FLOAT32}[flavours()[ctype].scalar]


def render_package(catalogs, conventions, package: Package, scalar: str = "double") -> dict:
    """``c/<name>.h`` and ``c/<name>.c`` of a standalone package: the flavour of ``scalar``
    with the package's prefix and name (no batch or dispatch files)."""
    flavour = replace(flavours()[scalar], prefix=package.prefix, header=package.name)
    files = render_flavour(catalogs[scalar_format(scalar)], conventions, flavour, "c", package)
    return {k: files[k] for k in (f"c/{package.name}.h", f"c/{package.name}.c")}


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
        Check(
            "c", "c-abi", {"library": f"build/{OUT_DIR}/libquatspec.so", "prefix": DOUBLE.prefix, "scalar": "double"}
        ),
    ),
    render=render,
    signature=lambda op, jac: declarations(op, jac, DOUBLE),
    package=render_package,
    c_build=CBuild(
        sources=(f"generated/{OUT_DIR}/quatspec.c", f"generated/{OUT_DIR}/quatspec_batch.c"),
        headers=(f"generated/{OUT_DIR}/quatspec.h", f"generated/{OUT_DIR}/quatspec_batch.h"),
        library="quatspec",
        runner_sources=(f"generated/{OUT_DIR}/quatspec_dispatch.c",),
    ),
    requires=("cc",),
)
