"""NumPy target: the `quatspec` Python package, one module per spec group.

The package's ``__init__`` imports no group: a module-level ``__getattr__`` (PEP 562) imports
the group defining a name the first time it is used (so ``import quatspec`` stays cheap), ``__all__``/``__dir__`` list
every name, and type checkers read the group stubs through imports under TYPE_CHECKING.

Every function broadcasts over leading axes; where() becomes np.where, and the spec's safe
arguments keep both sides finite, so no NumPy warning is ever raised.
"""

from __future__ import annotations

from pathlib import Path

from sympy.printing.numpy import NumPyPrinter

from spec.tangent_program import tangent_shapes

from ...ir import memo
from ...printing import (
    TargetPrinter,
    by_group,
    doc_lines,
    fingerprint,
    flat_lines,
    flat_results,
    runtime_files,
    scalar_last_layout,
    template_env,
)
from ...project import version
from ...relabel import input_components, result_sources, twin, unchanged
from ...target import QUATSPEC, Check, Package, Target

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

    MAX = "np.finfo(np.float64).max"
    NOT_NAN, IS_NAN = "(~np.isnan({}))", "np.isnan({})"

    def _or(self, parts):
        return "(" + " | ".join(parts) + ")"

    def _not(self, text):
        return f"(~{text})"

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


def stubs(ops, env, package: Package = QUATSPEC, out_dir: str = OUT_DIR) -> dict:
    """``<group>.pyi`` for every group, and ``py.typed``: each function's signature and
    result shapes, so editors and type checkers see them (the .py files are untyped)."""
    files = {f"{out_dir}/py.typed": ""}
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
        files[f"{out_dir}/{group}.pyi"] = env.get_template("group.pyi.j2").render(
            group=group, funcs=funcs, package=package
        )
    return files


def _kernel(f, printer):
    """(kernel lines, whether it has checks, results) of ``f`` (flat_lines names its values)."""
    body, checked = flat_lines(f, printer, lambda name, idx: f"{name}[..., {idx}]")
    return body, checked, flat_results(f, printer)


def _twin_kernel(f):
    """(kernel lines, whether it has checks, results) of a relabeling entry's function
    (generator.relabel): the base's kernel of the relabeled inputs, its results relabeled
    (their flat components as the template packs them)."""
    base, _ = twin(f)
    if base.op.group != f.op.group:
        raise NotImplementedError(f"numpy: {f.op.name} relabels {base.op.name} of another group")
    lines, args = [], []
    for a, _ in f.inputs:
        comps = input_components(f, a)
        if unchanged(comps):
            args.append(a.name)
            continue
        lines.append(f"base_{a.name} = relabel({a.name}, {tuple(comps)}, {a.shape})")
        args.append(f"base_{a.name}")
    names = [f"base_{r.name}" for r in f.results]
    lines.append(f"({', '.join(names)},), ok = _{base.name}(shape, {', '.join(args)})")
    checked = base.fallback is not None
    lines += [f"base_{r.name} = base_{r.name}.reshape(shape + (-1,))" for r in f.results if r.shape != ()]

    def item(r, index, sign):
        element = f"base_{r.name}" if r.shape == () else f"base_{r.name}[..., {index}]"
        return ("-" if sign < 0 else "") + element

    results = [(r.name, r.shape, [item(r, j, sign) for j, sign in result_sources(f, r)]) for r in f.results]
    return lines, checked, results


def render(catalog, conventions, package: Package = QUATSPEC, out_dir: str = OUT_DIR):
    """The package's files under ``out_dir``: quatspec's own (the defaults), or a standalone
    package named ``package.name`` (generator/package.py), which has no compiled library
    unless ``package.native``."""
    env = template_env(Path(__file__).parent)
    printer = Printer()
    functions = [f for fs in catalog.values() for f in fs]
    groups = by_group([fs[0].op for fs in catalog.values()])
    files = {}
    for group, members in groups.items():
        funcs = []
        for op in members:
            for f in catalog[op.name]:
                kernel = _twin_kernel if f.relabeled else (lambda f: _kernel(f, printer))
                body, checked, printed = memo(f, ("numpy",), lambda f=f, kernel=kernel: kernel(f))
                funcs.append(
                    {
                        "op": op,
                        "f": f,
                        "jac": f.kind != "value",
                        "layout": scalar_last_layout(f),
                        "doc": doc_lines(op),
                        "body": body,
                        "checked": checked,
                        "results": printed,
                        "n_outputs": len(op.outputs),
                    }
                )
        files[f"{out_dir}/{group}.py"] = env.get_template("group.py.j2").render(
            group=group, funcs=funcs, package=package
        )
    # _random draws the inputs of the random_uniform entry (runtime/_random.py)
    random = "random_uniform" in catalog
    # what __init__ binds on first use: each group's public functions (its __all__), and
    # the runtime modules' public functions
    extras = {"_mean": ["mean"], "_native": ["backend"]} | ({"_random": ["random"]} if random else {})
    exports = {
        group: [f.name for op in members for f in catalog[op.name] if not f.internal]
        for group, members in groups.items()
    } | extras
    submodules = sorted({*exports, "_catalog", "_validate"})
    files[f"{out_dir}/__init__.py"] = env.get_template("__init__.py.j2").render(
        groups=groups,
        conventions=conventions,
        version=version(),
        package=package,
        exports=exports,
        extras=extras,
        submodules=submodules,
    )
    ops = [fs[0].op for fs in catalog.values()]
    files[f"{out_dir}/_catalog.py"] = env.get_template("_catalog.py.j2").render(
        fingerprint=fingerprint(functions), ops=ops, package=package
    )
    runtime = runtime_files(Path(__file__).parent, out_dir)  # _native, _validate, _selftest, _random
    unused = ([] if random else ["_random.py"]) + ([] if package.native else ["_selftest.py"])
    files.update({k: v for k, v in runtime.items() if k.rsplit("/", 1)[-1] not in unused})
    files.update(stubs(ops, env, package, out_dir))
    return files


def render_package(catalogs, conventions, package: Package, scalar: str = "double") -> dict:
    """``python/<name>/``: the NumPy package of a standalone package (float64)."""
    from spec.vocabulary import FLOAT64

    return render(catalogs[FLOAT64], conventions, package, f"python/{package.name}")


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
    package=render_package,
    requires=("numpy",),
)
