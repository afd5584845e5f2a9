"""Rust target: one crate, ``generated/rust/`` (no dependencies, ``#![forbid(unsafe_code)]``).

The lowered form prints as the C target prints it: statements as ``let`` bindings, branches
as ``if``/``else`` (a select variable is declared ``let t: f64;`` in front of its branch and
assigned in both arms), range checks as an early ``return`` of the entry's full-range
program.  Differences from C, each because Rust says it better:

- results are returned, not written through pointers: ``log(q) -> [f64; 4]``,
  ``to_axis_angle(q) -> ([f64; 3], f64)``; ``<op>_with_jacobians`` returns the outputs and
  then every Jacobian (``[f64; rows * cols]``, row-major, as C's ``d_<arg>``).  Every
  Jacobian of such a call is computed (the C functions skip one whose pointer is NULL; in
  Rust the value alone is ``<op>``).  No output can alias an input, so no store order.
- libm through ``f64``'s methods called as functions (``f64::hypot(a, b)``,
  ``f64::ln_1p(x)``): std's, which are the platform's libm, the same calls the C makes.
  Rust never contracts ``a * b + c`` into a fused multiply-add, so no pragma is needed.
- a relabeling entry is a call of its base's function on the relabeled arguments, as in C.

The conformance runner is a binary of the crate (``src/bin/quatspec-conformance/``: the
hand-written protocol in templates/conformance.rs.j2, the by-name table generated here); a
crate that depends on quatspec never builds it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import sympy as sp
from sympy.printing.c import C99CodePrinter

from spec.vocabulary import functions

from ...ir import Function, memo, walk
from ...printing import LICENSE_ID, TargetPrinter, doc_lines, license_line, literal, names, template_env
from ...relabel import input_components, result_sources, twin, unchanged
from ...schedule import Branch, RangeCheck, Stmt
from ...target import Check, Target

NAME = "rust"
OUT_DIR = "rust"
CRATE = "quatspec"
RUNNER = "quatspec-conformance"  # the crate's binary speaking quatspec-verify's --cmd protocol
# where `make` builds it (cargo --target-dir build/rust): the check runs this program
RUNNER_EXE = f"build/{OUT_DIR}/release/{RUNNER}"
HERE = Path(__file__).parent


@dataclass(frozen=True)
class Flavour:
    """What differs between the crate's f64 functions (the crate root) and its f32 ones
    (the module quatspec::f32, the rust_f32 target)."""

    scalar: str  # "float64" or "float32": the lowering and the literals
    ty: str  # "f64" or "f32"
    path: str  # where the functions are, from the crate root: "crate" or "crate::f32"


F64 = Flavour("float64", "f64", "crate")
F32 = Flavour("float32", "f32", "crate::f32")

# std's functions for the spec's elementary functions (SymPy name -> Rust name)
_RUST_NAMES = {"log": "ln", "exp": "exp", "sin": "sin", "cos": "cos", "atan2": "atan2"}
_RUST_NAMES.update({n: n for n in ("asin", "acos", "atan")})


class RustPrinter(TargetPrinter, C99CodePrinter):
    """Arithmetic as the C printer prints it (so both associate every sum and product the
    same way: the same roundings), Rust's syntax for the rest."""

    SQRT, POW, HYPOT, LOG1P, FABS = "f64::sqrt", "f64::powf", "f64::hypot", "f64::ln_1p", "f64::abs"
    SCALAR = "float64"
    TY = "f64"
    # what the shared printer uses where it prints the largest double by name, NaN tests
    # and powers of two (constants only a decimal exponent could give otherwise)
    MAX = "f64::MAX"
    NOT_NAN, IS_NAN = "(!{}.is_nan())", "{}.is_nan()"
    same: dict = {}  # copy -> what it copies: a copy prints as the name it copies

    def _power_of_two(self, k):
        return f"TWO_POW_{'M' if k < 0 else ''}{abs(k)}"  # a named const of the module (powers())

    def _print_Symbol(self, e):
        e = self.same.get(e, e)
        return self.table.get(e, e.name)

    def _print_Piecewise(self, e):
        (a, cond), (b, _) = e.args
        return f"(if {self._print(cond)} {{ {self._print(a)} }} else {{ {self._print(b)} }})"

    def _print_ITE(self, e):
        return self._print(e.rewrite(sp.Piecewise, deep=False))

    def _print_And(self, e):
        return "(" + " && ".join(self._print(a) for a in e.args) + ")"

    def _or(self, parts):
        return "(" + " || ".join(parts) + ")"

    def _not(self, text):
        return f"(!{text})"

    # The shared printer prints Or and Not itself where it has these hooks (NaN tests as
    # is_nan); where it has not yet, they are printed here through the same hooks.
    if not hasattr(TargetPrinter, "_or"):

        def _print_Or(self, e):
            return self._or([self._print(a) for a in e.args])

        def _print_Not(self, e):
            return self._not(self._print(e.args[0]))

    def _print_BooleanTrue(self, e):
        return "true"

    def _print_BooleanFalse(self, e):
        return "false"

    def _print_Function(self, e):
        # (Norm, log1p and Abs have their own printers: TargetPrinter)
        if e.func not in functions() or e.func.__name__ not in _RUST_NAMES:
            raise NotImplementedError(f"Rust printer: no rendering for {e.func.__name__}")
        return f"{self.TY}::{_RUST_NAMES[e.func.__name__]}(" + ", ".join(self._print(a) for a in e.args) + ")"

    _print_sin = _print_cos = _print_exp = _print_log = _print_atan2 = _print_Function
    _print_asin = _print_acos = _print_atan = _print_Function


class RustF32Printer(RustPrinter):
    """The same for f32: std's f32 functions (libm's float ones, as the C float target's),
    literals rounded once to float32 (a decimal that reads back as that float)."""

    SQRT, POW, HYPOT, LOG1P, FABS = "f32::sqrt", "f32::powf", "f32::hypot", "f32::ln_1p", "f32::abs"
    SCALAR = "float32"
    TY = "f32"
    MAX = "f32::MAX"

    def doprint(self, expr, assign_to=None):
        # the shared literal() spells float32 constants with C's suffix (0.5f): in Rust the
        # type comes from the context instead
        return _C_SUFFIX.sub(r"\1", super().doprint(expr, assign_to))


_C_SUFFIX = re.compile(r"(?<![\w.])(\d+(?:\.\d*)?(?:e[+-]?\d+)?)f\b")


def printer_for(flavour: Flavour):
    return (RustPrinter if flavour.ty == "f64" else RustF32Printer)({"strict": False})


def ident(name: str) -> str:
    """A spec argument's name as a Rust binding (snake case: from_matrix's R is r_mat)."""
    return {"R": "r_mat"}.get(name, name)


def rust_name(f: Function) -> str:
    """The function's Rust name; the full-range fallback's is private (no `__`: not snake case)."""
    return f.name.replace("__full", "_full_range") if f.internal else f.name


def rust_type(shape, ty: str = "f64") -> str:
    return ty if shape == () else f"[{ty}; {_size(shape)}]"


def _size(shape) -> int:
    n = 1
    for d in shape:
        n *= d
    return n


def returns(f: Function, ty: str = "f64") -> str:
    types = [rust_type(r.shape, ty) if r.group is None else f"[{ty}; {r.size}]" for r in f.results]
    return types[0] if len(types) == 1 else "(" + ", ".join(types) + ")"


def signature(f: Function, ty: str = "f64") -> str:
    params = [f"{ident(a.name)}: {ty if a.shape == () else '&' + rust_type(a.shape, ty)}" for a, _ in f.inputs]
    vis = "" if f.internal else "pub "
    return f"{vis}fn {rust_name(f)}({', '.join(params)}) -> {returns(f, ty)}"


def _is_copy(it) -> bool:
    """A statement that names the value of another (``a = b``): not printed, its reads print
    the other (the lowering keeps it only where its name orders a sum's terms)."""
    return isinstance(it, Stmt) and it.declare and isinstance(it.expr, sp.Symbol)


def _copies(items) -> dict:
    out: dict = {}
    for it in walk(items):
        if _is_copy(it):
            out[it.sym] = out.get(it.expr, it.expr)
    return out


class _Body:
    """Prints one function's lowered body as Rust lines."""

    def __init__(self, f: Function, printer, fallback: str | None, ty: str = "f64"):
        self.f = f
        self.ty = ty
        self.p = printer
        self.fallback = fallback  # the statement that returns the full-range result
        self.lines: list = []

    def expr(self, e) -> str:
        return self.p.doprint(sp.sympify(e))

    def name(self, sym) -> str:
        return self.p.table[sym]

    def items(self, items, ind):
        checks: list = []
        listed = {it.sym: it for it in items if isinstance(it, Stmt)}
        done: set = set()
        for k, it in enumerate(items):
            if isinstance(it, Stmt) and it.partner in listed and not _is_copy(it):
                if it.sym in done:  # printed with its partner
                    continue
                other = listed[it.partner]
                done.add(other.sym)
                s, c = (it, other) if isinstance(it.expr, sp.sin) else (other, it)
                # one call for both (std's sin_cos: the bits of sin and cos)
                arg = self.expr(s.expr.args[0])
                self.lines.append(f"{ind}let ({self.name(s.sym)}, {self.name(c.sym)}) = {self.ty}::sin_cos({arg});")
                continue
            if isinstance(it, RangeCheck):
                checks.append(it.cond)
                if k + 1 == len(items) or not isinstance(items[k + 1], RangeCheck):
                    parts: list = []
                    for c in checks:  # each condition once (the assumptions of several helpers repeat)
                        for p in c.args if isinstance(c, sp.And) else (c,):
                            if p not in parts:
                                parts.append(p)
                    cond = " && ".join(self.expr(c) for c in parts)
                    # outside the range the ordinary program is written for: the full one
                    self.lines.append(f"{ind}if !({cond}) {{")
                    self.lines.append(f"{ind}    {self.fallback}")
                    self.lines.append(f"{ind}}}")
                    checks = []
            elif _is_copy(it):
                continue
            elif isinstance(it, Branch):
                for s in it.selects:
                    if s.declare:
                        self.lines.append(f"{ind}let {self.name(s.sym)}: {'bool' if s.is_bool else self.ty};")
                if it.note:
                    self.lines.append(f"{ind}// {it.note}")
                self.lines.append(f"{ind}if {self.expr(it.cond)} {{")
                self.items(it.then, ind + "    ")
                self.lines.append(f"{ind}}} else {{")
                self.items(it.other, ind + "    ")
                self.lines.append(f"{ind}}}")
            else:
                text = self.expr(it.expr)
                lhs = f"let {self.name(it.sym)}" if it.declare else self.name(it.sym)
                self.lines.append(f"{ind}{lhs} = {text};")


def _fallback_return(f: Function, fallback: Function) -> str:
    """``return`` of the full-range function's result (what ``f`` returns of it)."""
    args = ", ".join(ident(a.name) for a, _ in f.inputs)
    call = f"{rust_name(fallback)}({args})"
    if [r.name for r in f.results] == [r.name for r in fallback.results]:
        return f"return {call};"
    # a value function: the outputs of the full program (its Jacobians are not returned)
    names_ = [r.name for r in fallback.results]
    picks = [names_.index(r.name) for r in f.results]
    if len(fallback.results) == 1:
        return f"return {call};"
    if len(picks) == 1:
        return f"return {call}.{picks[0]};"
    return f"{{ let full = {call}; return ({', '.join(f'full.{k}' for k in picks)}); }}"


def render_function(f: Function, fallback: Function | None, flavour: Flavour = F64) -> list:
    printer = printer_for(flavour)
    printer.table = names(f)
    printer.same = _copies(f.body)
    for a, syms in f.inputs:
        if a.shape == ():
            printer.table[syms[0]] = ident(a.name)
        else:
            printer.table.update({s: f"{ident(a.name)}_{i}" for i, s in enumerate(syms)})
    body = _Body(f, printer, _fallback_return(f, fallback) if fallback else None, flavour.ty)
    body.items(f.body, "")
    results = []
    for r in f.results:
        if r.group is None:
            items = [body.expr(e) for name, _, e in f.stores if name == r.name]
        else:
            items = [body.expr(e) for name, _, ents in f.jacobian_stores if name == r.name for e in ents]
        assert len(items) == r.size, (f.name, r.name)
        results.append(items[0] if r.shape == () and r.group is None else "[" + ", ".join(items) + "]")
    text = "\n".join(body.lines + results)
    head = []
    for a, _ in f.inputs:  # the components the printed code reads, as locals
        if a.shape == ():
            if not re.search(rf"\b{ident(a.name)}\b", text):
                head.append(f"let _ = {ident(a.name)};")
            continue
        read = [f"let {ident(a.name)}_{i} = {ident(a.name)}[{i}];" for i in range(a.size) if _reads(text, a, i)]
        head += read or ([f"let _ = {ident(a.name)};"] if not re.search(rf"\b{ident(a.name)}\b", text) else [])
    if len(results) == 1:
        return head + body.lines + results
    return head + body.lines + ["(" + ", ".join(results) + ")"]


def _reads(text: str, a, i: int) -> bool:
    return re.search(rf"\b{ident(a.name)}_{i}\b", text) is not None


def render_twin(f: Function, flavour: Flavour = F64) -> list:
    """A relabeling entry's function: the base's function of the relabeled arguments, its
    results relabeled (a signed permutation: exact).  The base does its own range checks."""
    base, relabeling = twin(f)
    lines = [f"// {relabeling.base} of the relabeled arguments (a signed permutation: exact)"]
    args = []
    for a, _ in f.inputs:
        comps = input_components(f, a)
        name = ident(a.name)
        if unchanged(comps):
            args.append(name)
            continue
        read = [("-" if sign < 0 else "") + (name if a.shape == () else f"{name}[{j}]") for j, sign in comps]
        if a.shape == ():
            lines.append(f"let base_{name} = {read[0]};")
            args.append(f"base_{name}")
        else:
            lines.append(f"let base_{name} = [{', '.join(read)}];")
            args.append(f"&base_{name}")
    lines.append(f"let base = {flavour.path}::{rust_name(base)}({', '.join(args)});")
    parts = [f"base.{k}" for k in range(len(base.results))] if len(base.results) > 1 else ["base"]
    out = []
    for r, part in zip(f.results, parts):  # the base's results, in the twin's order and shapes
        entries = result_sources(f, r)
        if r.group is not None and unchanged(entries):
            out.append(part)
        elif r.shape == ():
            out.append(("-" if entries[0][1] < 0 else "") + part)
        else:
            out.append("[" + ", ".join(f"{'-' if s < 0 else ''}{part}[{j}]" for j, s in entries) + "]")
    lines.append(out[0] if len(out) == 1 else "(" + ", ".join(out) + ")")
    return lines


def powers(lines) -> list:
    """The powers of two (TWO_POW_k) the printed lines name: (name, k), each once, sorted."""
    found = set()
    for line in lines:
        for m in re.finditer(r"\bTWO_POW_(M?)(\d+)\b", line):
            found.add((m.group(0), -int(m.group(2)) if m.group(1) else int(m.group(2))))
    return sorted(found, key=lambda x: x[1])


def _power(k: int, flavour: Flavour = F64) -> str:
    """2^k as a decimal literal (its shortest form reads back as exactly 2^k)."""
    return literal(sp.Integer(2) ** k, flavour.scalar).removesuffix("f")


def rustdoc_text(text: str) -> str:
    """Plain text as rustdoc Markdown: q[4] and d_<arg> are not links nor HTML tags."""
    return text.replace("[", "\\[").replace("]", "\\]").replace("<", "\\<")


def _doc(op) -> list:
    """rustdoc lines (the text every target gives an operation), as paragraphs."""
    out = []
    for i, line in enumerate(doc_lines(op)):
        if i:
            out.append("")
        out.append(rustdoc_text(line))
    return out


def _entries(catalog, flavour: Flavour = F64):
    """Per group: its functions as template entries, in catalog order."""
    groups: dict = {}
    for fs in catalog.values():
        fallbacks = {f.name: f for f in fs if f.internal}
        for f in fs:
            if f.relabeled and f.internal:  # the base's function falls back on its own
                continue
            fb = fallbacks.get(f.fallback) if f.fallback and not f.relabeled else None
            if f.relabeled:
                lines = memo(f, ("rust", flavour), lambda f=f: render_twin(f, flavour))
            else:
                lines = memo(f, ("rust", flavour, fb and fb.name), lambda f=f, fb=fb: render_function(f, fb, flavour))
            kind = {
                "value": "value",
                "jacobians": "value and Jacobians",
                "tangent": "value and tangent-space Jacobians",
            }
            groups.setdefault(f.op.group, []).append(
                {
                    "op": f.op,
                    "f": f,
                    "internal": f.internal,
                    "signature": signature(f, flavour.ty),
                    "doc": _doc(f.op),
                    "what": kind[f.kind] + (", full range" if f.internal else ""),
                    "about": f"a relabeling of {f.relabeled[0].op.name}"
                    if f.relabeled
                    else f"{f.count_ops()} operations",
                    "body": lines,
                    "results": [
                        (r.name, r.size if r.group is not None else _size(r.shape), r.group) for r in f.results
                    ],
                }
            )
    return groups


def rust_license_line(style: str = "rust") -> str:
    """The SPDX line in Rust's (and TOML's) comment syntax."""
    if style == "rust":
        return f"// SPDX-License-Identifier: {LICENSE_ID}"
    return license_line(style)


def render_flavour(catalog, conventions, flavour: Flavour) -> dict:
    """The crate's files of one flavour: the f64 functions at the crate root (with the
    crate's Cargo.toml and lib.rs), the f32 ones in src/f32/; each with its runner binary."""
    env = template_env(HERE)
    env.globals["license_line"] = rust_license_line
    env.filters["rustdoc"] = rustdoc_text
    from ...project import version

    groups = _entries(catalog, flavour)
    rust = [rust_name(e["f"]) for es in groups.values() for e in es]
    assert len(set(rust)) == len(rust), "two functions with one Rust name"
    f32 = flavour.ty == "f32"
    src = f"{OUT_DIR}/src/f32" if f32 else f"{OUT_DIR}/src"
    runner = RUNNER + ("-f32" if f32 else "")
    files = {}
    for group, entries in groups.items():
        lines = [line for e in entries for line in e["body"]]
        found = [(n, _power(k, flavour), k) for n, k in powers(lines)]
        ctx = {"group": group, "entries": entries, "powers": found, "ty": flavour.ty, "f32": f32}
        files[f"{src}/{group}.rs"] = env.get_template("group.rs.j2").render(ctx)
    dispatch = []
    for es in groups.values():
        for e in es:
            f = e["f"]
            if f.internal or f.kind == "value":
                continue
            value = f.name if f.kind == "tangent" else f.op.name
            dispatch.append(
                {
                    "entry": f.op.name + ("_tangent" if f.kind == "tangent" else ""),
                    "op": f.op,
                    "value": value,
                    "value_results": len(f.op.outputs),
                    "jac": f.name,
                    "inputs": [(a.name, a.size, a.shape == ()) for a in f.op.inputs],
                    "outputs": [(a.name, a.size) for a in f.op.outputs],
                    "jacobians": [(r.name, r.size) for r in f.results if r.group is not None],
                }
            )
    ctx = {
        "crate": CRATE,
        "version": version(),
        "license": LICENSE_ID,
        "groups": list(groups),
        "conventions": conventions,
        "dispatch": dispatch,
        "runners": [RUNNER, RUNNER + "-f32"],
        "runner": runner,
        "ty": flavour.ty,
        "module": "f32::" if f32 else "",
    }
    if f32:
        files[f"{src}/mod.rs"] = env.get_template("f32.rs.j2").render(ctx)
    else:
        files[f"{OUT_DIR}/Cargo.toml"] = env.get_template("Cargo.toml.j2").render(ctx)
        files[f"{OUT_DIR}/src/lib.rs"] = env.get_template("lib.rs.j2").render(ctx)
    files[f"{OUT_DIR}/src/bin/{runner}/dispatch.rs"] = env.get_template("dispatch.rs.j2").render(ctx)
    # the hand-written protocol (a template so that the generation's digest covers it)
    files[f"{OUT_DIR}/src/bin/{runner}/main.rs"] = env.get_template("conformance.rs.j2").render(ctx)
    return files


def render(catalog, conventions):
    return render_flavour(catalog, conventions, F64)


def declarations(op, jac: bool, ty: str = "f64") -> str:
    """How a user calls spec entry ``op`` in Rust (docs/reference/)."""
    from ...ir import Result

    results = [Result(a.name, a.shape, a.size, None) for a in op.outputs]
    if jac:
        results += [
            Result(f"d_{a.name}", (op.out_size, a.size), op.out_size * a.size, k) for k, a in enumerate(op.inputs)
        ]
    name = op.name + ("_with_jacobians" if jac else "")
    shim = Function(name, op, "jacobians" if jac else "value", None, [(a, []) for a in op.inputs], results, [], [], [])
    return signature(shim, ty) + ";"


TARGET = Target(
    name=NAME,
    title="Rust, f64",
    language="rust",
    out_dir=OUT_DIR,
    scalar="float64",
    covers="full",
    header_suffixes=(".rs", ".toml"),
    checks=(Check("rust", "cmd", {"exe": RUNNER_EXE}),),
    render=render,
    signature=lambda op, jac: declarations(op, jac),
    requires=("cargo",),
)
