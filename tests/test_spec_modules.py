"""How spec/ is put together: its modules import one another one way, by public names only."""

import ast
from graphlib import CycleError, TopologicalSorter
from pathlib import Path

import pytest

import spec

SPEC = Path(spec.__file__).parent


def _imports(path: Path) -> list:
    """(module, name) of every ``from .module import name`` of a spec/ file."""
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            for alias in node.names:
                if node.module:
                    out.append((node.module, alias.name))
                elif (SPEC / f"{alias.name}.py").exists():  # from . import module
                    out.append((alias.name, None))
                else:  # a name of the package itself (spec.OPS)
                    out.append(("__init__", alias.name))
    return out


def test_spec_modules_import_one_another_one_way_and_no_private_names():
    graph = {}
    for path in SPEC.glob("*.py"):
        imports = _imports(path)
        private = [f"{m}.{n}" for m, n in imports if n and n.startswith("_")]
        assert not private, f"{path.name} reaches private names {private}"
        graph[path.stem] = {m for m, _ in imports if m != path.stem}
    try:
        order = list(TopologicalSorter(graph).static_order())
    except CycleError as exc:
        pytest.fail(f"an import cycle in spec/: {exc.args[1]}")
    # the core's three parts, below the error both raise: vocabulary, derivation, registry
    assert order.index("errors") < order.index("derivation") < order.index("registry")
    assert order.index("vocabulary") < order.index("derivation")
    assert "registry" not in graph["derivation"] | graph["vocabulary"] | graph["tangent_program"]
