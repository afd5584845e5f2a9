"""CasADi target: the `quatspec.casadi` subpackage, one module per spec group.

Every op becomes a Python function of CasADi SX, MX or DM arguments (or numbers, lists,
NumPy arrays) that builds its result with CasADi free functions only: where() becomes
``casadi.if_else``, And/Or/Not ``logic_and``/``logic_or``/``logic_not``, Norm ``hypot``
(2 arguments) or the max-scaled ``_support.norm`` (3, 4: AD-safe, see _print_Norm), relations ``casadi.lt``/``le``/``eq``/...; constants are printed as exact
doubles.  There is no preallocation, no ``SX.sym`` and no Python branching on values, so the
same code builds SX graphs, MX graphs and DM numbers, and CasADi's own AD (first and second
order) sees the spec's safe arguments: both sides of every ``if_else`` stay finite.

The lowered program (CSE'd assignments) is the one the C and NumPy targets print, so all
targets compute the same sequence of operations.
"""

from __future__ import annotations

from pathlib import Path

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from ...ir import memo
from ...printing import (
    TargetPrinter,
    by_group,
    doc_lines,
    flat_lines,
    flat_results,
    runtime_files,
    scalar_last_layout,
    template_env,
)
from ...relabel import input_components, result_sources, twin, unchanged
from ...target import QUATSPEC, Check, Package, Target

NAME = "casadi"
OUT_DIR = "python/quatspec/casadi"

_FUNCS = {
    "sin": "sin",
    "cos": "cos",
    "tan": "tan",
    "exp": "exp",
    "log": "log",
    "atan2": "atan2",
    "asin": "asin",
    "acos": "acos",
    "atan": "atan",
    "sqrt": "sqrt",
}
_RELS = {"<": "lt", "<=": "le", ">": "gt", ">=": "ge", "==": "eq", "!=": "ne"}


class Printer(TargetPrinter, PythonCodePrinter):
    """Python source over CasADi free functions (module imported as ``ca``)."""

    SQRT, POW, HYPOT, LOG1P, FABS = "ca.sqrt", "ca.power", "ca.hypot", "ca.log1p", "ca.fabs"

    def __init__(self):
        super().__init__({"fully_qualified_modules": True, "allow_unknown_functions": False})
        self.module_imports.clear()
        self.negated: set[str] = set()  # named conditions some select read negated
        self.pending: list[str] = []  # their <name>_not definitions, not yet placed

    def _print_BooleanTrue(self, e):
        raise NotImplementedError("casadi printer: a literal True survived lowering")

    _print_BooleanFalse = _print_BooleanTrue

    def _print_Norm(self, e):
        # Not nested hypot for 3 or 4 arguments: CasADi differentiates hypot(hypot(a, b),
        # hypot(c, d)) through the inner a/hypot(a, b), which is 0/0 wherever one inner pair
        # is zero (normalize at the identity, any axis-aligned vector), although the Norm
        # itself is smooth there.  _support.norm scales by the largest |argument| instead:
        # same overflow/underflow safety, derivatives singular only where all are zero.
        a = [self._print(x) for x in e.args]
        if len(a) == 2:
            return f"ca.hypot({a[0]}, {a[1]})"
        return "_s.norm(" + ", ".join(a) + ")"

    def _print_Piecewise(self, e):
        *pieces, (last, cond) = e.args
        if cond is not sp.true:
            raise NotImplementedError("casadi printer: Piecewise without an otherwise branch")
        out = self._print(last)
        for a, c in reversed(pieces):
            out = self._select(c, self._print(a), out)
        return out

    def _select(self, c, a: str, b: str) -> str:
        # CasADi builds if_else(c, a, b) as (c ? a : 0) + (!c ? b : 0), with a new !c node
        # each time unless c is itself a negation (!!x folds to x).  So a named condition is
        # negated once, as <name>_not (see definitions()), and every select on it reads that.
        # A condition named as a negation already (t = not u) is selected on as it is.
        if isinstance(c, sp.Not) and isinstance(c.args[0], sp.Symbol):
            c, a, b = c.args[0], b, a  # (c ? b : a)
        if isinstance(c, sp.Symbol):
            if self._negated(c) is not None:
                return f"ca.if_else({self._print(c)}, {a}, {b})"
            return f"ca.if_else({self._negation(c)}, {b}, {a})"
        return f"ca.if_else({self._print(c)}, {a}, {b})"

    def _negation(self, c: sp.Symbol) -> str:
        name = self._print(c)
        if name not in self.negated:
            self.negated.add(name)
            self.pending.append(f"{name}_not = ca.logic_not({name})")
        return f"{name}_not"

    def definitions(self) -> list:
        """The first negation of each named condition: flat_lines places it before the line
        that asked for it (after the condition's own definition, which that line reads)."""
        out, self.pending = self.pending, []
        return out

    def _print_Relational(self, e):
        return f"ca.{_RELS[e.rel_op]}({self._print(e.lhs)}, {self._print(e.rhs)})"

    # CasADi has no NaN test of its own: _support.not_nan is the spec's (spec.vocabulary.not_nan)
    NOT_NAN, IS_NAN = "_s.not_nan({})", "ca.logic_not(_s.not_nan({}))"
    MAX = "_s.DBL_MAX"

    def _logic(self, fn, parts):
        out = parts[0]
        for a in parts[1:]:
            out = f"ca.{fn}({out}, {a})"
        return out

    def _print_And(self, e):
        return self._logic("logic_and", [self._print(a) for a in e.args])

    def _or(self, parts):
        return self._logic("logic_or", parts)

    def _not(self, text):
        return f"ca.logic_not({text})"

    def _print_Function(self, e):
        name = _FUNCS.get(e.func.__name__)
        if name is None:
            raise NotImplementedError(f"casadi printer: no rendering for {e.func.__name__}")
        return f"ca.{name}(" + ", ".join(self._print(a) for a in e.args) + ")"

    _print_sin = _print_cos = _print_tan = _print_exp = _print_log = _print_Function
    _print_atan2 = _print_asin = _print_acos = _print_atan = _print_Function

    def _print_sign(self, e):
        raise NotImplementedError("casadi printer: write sign() with where() in the spec")


def _dims(shape):
    """CasADi (rows, cols) of a spec shape: scalars 1x1, vectors columns, matrices as is."""
    if shape == ():
        return (1, 1)
    if len(shape) == 1:
        return (shape[0], 1)
    return tuple(shape)


def _casadi_layout(layout, f):
    """NumPy's (axis -2, axis -1) permutations as CasADi's (rows, columns): a vector result
    is a column, so its permutation is of rows; None where the entry has no scalar_first."""
    if layout is None:
        return None
    return [
        (last, None) if r.group is None else (second_last, last) for r, (second_last, last) in zip(f.results, layout)
    ]


def signature(op, jac: bool) -> str:
    """Both call styles with CasADi shapes, for docs/reference/."""
    name = op.name + ("_with_jacobians" if jac else "")
    dims = lambda shape: "x".join(map(str, _dims(shape)))
    results = [(a.name, a.shape) for a in op.outputs]
    if jac:
        results += [(f"d_{a.name}", (op.out_size, a.size)) for a in op.inputs]
    ins = ", ".join(f"{a.name}: {dims(a.shape)}" for a in op.inputs)
    outs = ", ".join(f"{n}: {dims(s)}" for n, s in results)
    outs = outs if len(results) == 1 else f"({outs})"
    return (
        f"quatspec.casadi.{name}({ins}) -> {outs}  # SX, MX or DM in, the same kind out\n"
        f'quatspec.casadi.function("{name}", kind="SX")  # casadi.Function of the same inputs and outputs'
    )


def _kernel(f, printer):
    """(kernel lines, results) of ``f`` (flat_lines names its values)."""
    printer.negated, printer.pending = set(), []
    body, _ = flat_lines(f, printer, lambda name, idx: f"{name}[{idx}]", check_name="_in_range")
    results = flat_results(f, printer, _dims)
    return body + printer.definitions(), results  # (what the results asked for: before them)


def _twin_kernel(f):
    """(body lines, results) of a relabeling entry's function (generator.relabel): the
    base's function of the relabeled arguments, its results relabeled."""
    base, _ = twin(f)
    lines, args = [], []

    def element(name, shape, index):
        if shape == ():
            return name
        cols = shape[1] if len(shape) == 2 else 1
        return f"{name}[{index}]" if cols == 1 else f"{name}[{index // cols}, {index % cols}]"

    for a, _ in f.inputs:
        comps = input_components(f, a)
        if unchanged(comps):
            args.append(a.name)
            continue
        items = [("-" if sign < 0 else "") + element(a.name, a.shape, j) for j, sign in comps]
        lines.append(f"base_{a.name} = pack(kind, {_dims(a.shape)}, [{', '.join(items)}])")
        args.append(f"base_{a.name}")
    names = [f"base_{r.name}" for r in f.results]
    call = f"{base.name}({', '.join(args)})"
    lines.append(f"{names[0]} = {call}" if len(names) == 1 else f"{', '.join(names)} = {call}")
    results = []
    for r in f.results:
        items = [("-" if sign < 0 else "") + element(f"base_{r.name}", r.shape, j) for j, sign in result_sources(f, r)]
        results.append((r.name, _dims(r.shape), items))
    return lines, results


def render(catalog, conventions, package: Package = QUATSPEC, out_dir: str = OUT_DIR):
    """The subpackage's files under ``out_dir``: quatspec's own (the defaults), or that of a
    standalone package named ``package.name`` (generator/package.py)."""
    env = template_env(Path(__file__).parent)
    printer = Printer()
    groups = by_group([fs[0].op for fs in catalog.values()])
    files = {}
    for group, members in groups.items():
        funcs = []
        for op in members:
            for f in catalog[op.name]:
                if f.internal:  # the declared range is the ordinary one: no fallback
                    continue
                kernel = _twin_kernel if f.relabeled else (lambda f: _kernel(f, printer))
                body, printed = memo(f, ("casadi",), lambda f=f, kernel=kernel: kernel(f))
                funcs.append(
                    {
                        "op": op,
                        "fname": f.name,
                        "kind": f.kind,
                        "jac": f.kind != "value",
                        "doc": doc_lines(op),
                        "body": [line for line in body if not line.startswith("_in_range = ")],
                        "results": printed,
                        "dims": [_dims(a.shape) for a in op.inputs],
                        "layout": _casadi_layout(scalar_last_layout(f), f),
                        "quaternion": tuple(a.shape == (4,) for a in op.inputs),
                    }
                )
        files[f"{out_dir}/{group}.py"] = env.get_template("group.py.j2").render(
            group=group, funcs=funcs, package=package
        )
    signatures = {
        op.name: {
            "inputs": [(a.name, _dims(a.shape)) for a in op.inputs],
            "outputs": [(a.name, _dims(a.shape)) for a in op.outputs],
            "group": op.group,
        }
        for op in (fs[0].op for fs in catalog.values())
    }
    files[f"{out_dir}/__init__.py"] = env.get_template("__init__.py.j2").render(
        groups=groups, conventions=conventions, signatures=signatures, package=package
    )
    files.update(runtime_files(Path(__file__).parent, out_dir))  # _support
    return files


def render_package(catalogs, conventions, package: Package, scalar: str = "double") -> dict:
    """``python/<name>/casadi/``: the CasADi subpackage of a standalone package (float64)."""
    from spec.vocabulary import FLOAT64

    return render(catalogs[FLOAT64], conventions, package, f"python/{package.name}/casadi")


TARGET = Target(
    name=NAME,
    title="CasADi (SX and MX graphs)",
    language="python",
    out_dir=OUT_DIR,
    scalar="float64",
    covers="ordinary",
    header_suffixes=(".py",),
    checks=(
        Check("casadi-sx", "python-casadi", {"module": "quatspec.casadi", "graph": "SX"}),
        Check("casadi-mx", "python-casadi", {"module": "quatspec.casadi", "graph": "MX"}),
    ),
    render=render,
    signature=signature,
    package=render_package,
    requires=("casadi",),
)
