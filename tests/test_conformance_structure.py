"""conformance/ keeps its dependencies one way: no module imports the generator, no two
modules import each other (directly or through a longer cycle, counting imports inside
functions too), and verify's modules import neither the spec nor SymPy nor mpmath."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PKG = ROOT / "conformance"


def _module(path):
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path):
    """Every module (of any package) this file imports, resolved to dotted names."""
    name = _module(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")
            if node.level:
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module
            for a in node.names:  # "from . import runner" imports the module runner, not its package's names
                sub = f"{mod}.{a.name}"
                where = PKG.parent / sub.replace(".", "/")
                out.add(sub if where.with_suffix(".py").exists() or (where / "__init__.py").exists() else mod)
    return out


MODULES = {_module(p): p for p in PKG.rglob("*.py")}
GRAPH = {m: {i for i in _imports(p) if i in MODULES and i != m} for m, p in MODULES.items()}


def test_no_module_imports_the_generator():
    bad = {
        m: sorted(i for i in _imports(p) if i == "generator" or i.startswith("generator.")) for m, p in MODULES.items()
    }
    assert {m: v for m, v in bad.items() if v} == {}


def test_no_import_cycles():
    index, low, stack, on, cycles, counter = {}, {}, [], set(), [], [0]

    def visit(v):  # Tarjan's strongly connected components
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in GRAPH[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in GRAPH:
        if v not in index:
            visit(v)
    assert cycles == []


def test_verify_needs_neither_spec_nor_sympy_nor_mpmath():
    """Everything verify can reach (its package, the libraries, the judge, the vector IO)
    imports no spec, sympy or mpmath; the oracle and the vector build are not reachable."""
    roots = [m for m in MODULES if m.startswith(("conformance.verify", "conformance.libraries"))]
    seen, todo = set(), list(roots)
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        seen.add(m)
        todo += GRAPH[m]
    assert "conformance.reference" not in seen and "conformance.vectors" not in seen
    for m in seen:
        banned = {i for i in _imports(MODULES[m]) if i.split(".")[0] in ("spec", "sympy", "mpmath", "generator")}
        assert not banned, (m, banned)
