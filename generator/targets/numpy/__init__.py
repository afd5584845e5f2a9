"""NumPy target: the `quatspec` Python package, one module per spec group.

Every function broadcasts over leading axes; where() becomes np.where, and the spec's safe
arguments keep both sides finite, so no NumPy warning is ever raised.
"""

from __future__ import annotations

from pathlib import Path

import sympy as sp
from sympy.printing.numpy import NumPyPrinter

from spec.tangent_program import tangent_shapes

from ...printing import (
    TargetPrinter,
    by_group,
    doc_lines,
    fingerprint,
    flat_names,
    flatten,
    runtime_files,
    template_env,
)
from ...project import version
from ...target import Check, Target

NAME = "numpy"
OUT_DIR = "python/quatspec"


class Printer(TargetPrinter, NumPyPrinter):
    SQRT, POW, HYPOT, LOG1P, FABS = "np.sqrt", "np.power", "np.hypot", "np.log1p", "np.abs"

    def __init__(self):
        super().__init__({"fully_qualified_modules": True, "allow_unknown_functions": False})
        self.module_imports.clear()

    def _print_Piecewise(self, e):
        (a, cond), (b, _) = e.args
        return f"np.where({self._print(cond)}, {self._print(a)}, {self._print(b)})"

    def _print_And(self, e):
        return "(" + " & ".join(self._print(a) for a in e.args) + ")"

    def _print_Or(self, e):
        return "(" + " | ".join(self._print(a) for a in e.args) + ")"

    def _print_Not(self, e):
        return f"(~{self._print(e.args[0])})"

    def _print_BooleanTrue(self, e):
        return "True"

    def _print_BooleanFalse(self, e):
        return "False"

    def _print_Function(self, e):
        name = {
            "sin": "sin",
            "cos": "cos",
            "exp": "exp",
            "log": "log",
            "atan2": "arctan2",
            "asin": "arcsin",
            "acos": "arccos",
            "atan": "arctan",
            "sqrt": "sqrt",
        }.get(e.func.__name__)
        if name is None:
            raise NotImplementedError(f"numpy printer: no rendering for {e.func.__name__}")
        return f"np.{name}(" + ", ".join(self._print(a) for a in e.args) + ")"

    _print_sin = _print_cos = _print_exp = _print_log = _print_atan2 = _print_Function
    _print_asin = _print_acos = _print_atan = _print_Function


def kernel_lines(f, printer, element, check_name="ok"):
    """Python statements of ``f``'s flat form: the used components of each array input
    unpacked as ``name = <element(arg name, index text)>``, every assignment, and the
    conjunction of its checks (where each applies) as ``check_name`` (True if none)."""
    flat = flatten(f.every_arm_body)  # every arm is evaluated: keep every guard
    printer.table = flat_names(flat, f.inputs)
    used = f.used_inputs()
    lines = []
    for a, syms in f.inputs:
        if a.shape == ():
            printer.table[syms[0]] = a.name
            continue
        for i, s in enumerate(syms):
            if s in used:
                printer.table[s] = s.name
                idx = str(i) if len(a.shape) == 1 else f"{i // a.shape[1]}, {i % a.shape[1]}"
                lines.append(f"{s.name} = {element(a.name, idx)}")
    conds = []
    for kind, x, e in flat:
        if kind == "let":
            lines.append(f"{printer.table[x]} = {printer.doprint(e)}")
        elif kind == "note":
            lines.append(f"# {e}")
        else:  # where the path to it holds, the check must
            conds.append(sp.Or(sp.Not(x), e) if x is not sp.true else e)
    if conds:
        lines.append(f"{check_name} = {printer.doprint(sp.And(*conds))}")
    return lines, conds != []


SCALAR_LAST = (1, 2, 3, 0)  # (w, x, y, z)[SCALAR_LAST] = (x, y, z, w)


def scalar_last_layout(f) -> list | None:
    """For ``scalar_first=False``: per result of ``f``, the permutations of its last two
    axes (None: kept) that put its quaternions in (x, y, z, w) order: a quaternion output's
    components, an ambient Jacobian's rows of a quaternion output and columns of a quaternion
    input (tangent-space rows and columns are not quaternion components); None for an entry
    whose arguments are in a fixed order (``layout_fixed``)."""
    op = f.op
    if op.layout_fixed:
        return None
    rows: list = []
    for a in op.outputs:
        idx = list(range(len(rows), len(rows) + a.size))
        rows += [idx[i] for i in SCALAR_LAST] if a.shape == (4,) else idx
    row_perm = tuple(rows) if rows != sorted(rows) else None
    out: list = []
    for r in f.results:
        if r.group is None:
            out.append((None, SCALAR_LAST if r.shape == (4,) else None))
        elif f.kind == "tangent":
            out.append((None, None))
        else:
            out.append((row_perm, SCALAR_LAST if op.inputs[r.group].shape == (4,) else None))
    return out


def _shape(shape) -> str:
    return "(" + ", ".join(["..."] + [str(d) for d in shape]) + ")"


def _results(op, jac, tangent=False):
    """(name, shape) of what the function returns: the outputs, then d_<arg> if ``jac`` (in
    the tangent space if ``tangent``)."""
    results = [(a.name, a.shape) for a in op.outputs]
    if tangent:
        results += [(f"d_{a.name}", s) for a, s in zip(op.inputs, tangent_shapes(op))]
    elif jac:
        results += [(f"d_{a.name}", (op.out_size, a.size)) for a in op.inputs]
    return results


def signature(op, jac: bool) -> str:
    """The call with its broadcast shapes, for docs/reference/."""
    results = _results(op, jac)
    ins = ", ".join(f"{a.name}: {_shape(a.shape)}" for a in op.inputs)
    outs = ", ".join(f"{n}: {_shape(s)}" for n, s in results)
    name = op.name + ("_with_jacobians" if jac else "")
    return f"quatspec.{name}({ins}) -> {outs if len(results) == 1 else f'({outs})'}"


def stubs(ops, env) -> dict:
    """``<group>.pyi`` for every group, and ``py.typed``: each function's signature and
    result shapes, so editors and type checkers see them (the .py files are untyped)."""
    files = {f"{OUT_DIR}/py.typed": ""}
    array = "NDArray[np.float64]"
    for group, members in by_group(ops).items():
        funcs = []
        for op in members:
            for jac, suffix in ((False, ""), (True, "_with_jacobians"), ("tangent", "_with_tangent_jacobians")):
                if jac == "tangent" and not op.tangent_jacobians:
                    continue
                results = _results(op, bool(jac), jac == "tangent")
                ins = ", ".join(f"{a.name} {_shape(a.shape)}" for a in op.inputs)
                outs = ", ".join(f"{n} {_shape(s)}" for n, s in results)
                funcs.append(
                    {
                        "name": op.name + suffix,
                        "op": op,
                        "doc": doc_lines(op),
                        "shapes": f"Shapes: {ins} -> {outs}.",
                        "returns": array if len(results) == 1 else f"tuple[{', '.join([array] * len(results))}]",
                    }
                )
        files[f"{OUT_DIR}/{group}.pyi"] = env.get_template("group.pyi.j2").render(group=group, funcs=funcs)
    return files


def results(f, printer, dims=lambda shape: shape):
    """(name, dims, printed flat items) of every output, then every d_<arg>."""
    out = []
    for r in f.results:
        if r.group is None:
            items = [printer.doprint(e) for name, _, e in f.stores if name == r.name]
        else:
            items = [printer.doprint(e) for name, g, ents in f.jacobian_stores if name == r.name for e in ents]
        out.append((r.name, dims(r.shape), items))
    return out


def render(catalog, conventions):
    env = template_env(Path(__file__).parent)
    printer = Printer()
    functions = [f for fs in catalog.values() for f in fs]
    groups = by_group([fs[0].op for fs in catalog.values()])
    files = {}
    for group, members in groups.items():
        funcs = []
        for op in members:
            for f in catalog[op.name]:
                body, checked = kernel_lines(f, printer, lambda name, idx: f"{name}[..., {idx}]")
                funcs.append(
                    {
                        "op": op,
                        "f": f,
                        "jac": f.kind != "value",
                        "layout": scalar_last_layout(f),
                        "doc": doc_lines(op),
                        "body": body,
                        "checked": checked,
                        "results": results(f, printer),
                        "n_outputs": len(op.outputs),
                    }
                )
        files[f"{OUT_DIR}/{group}.py"] = env.get_template("group.py.j2").render(group=group, funcs=funcs)
    files[f"{OUT_DIR}/__init__.py"] = env.get_template("__init__.py.j2").render(
        groups=groups, conventions=conventions, version=version()
    )
    ops = [fs[0].op for fs in catalog.values()]
    files[f"{OUT_DIR}/_catalog.py"] = env.get_template("_catalog.py.j2").render(
        fingerprint=fingerprint(functions), ops=ops
    )
    files.update(runtime_files(Path(__file__).parent, OUT_DIR))  # _native, _validate, _random
    files.update(stubs(ops, env))
    return files


TARGET = Target(
    name=NAME,
    title="NumPy (compiled batch kernels, pure NumPy fallback)",
    language="python",
    out_dir=OUT_DIR,
    scalar="float64",
    covers="full",
    header_suffixes=(".py", ".pyi"),
    checks=(
        Check("numpy", "python-numpy", {"module": "quatspec", "path": "native"}),
        Check("numpy-pure", "python-numpy", {"module": "quatspec", "path": "pure"}),
    ),
    render=render,
    signature=signature,
    requires=("numpy",),
)
