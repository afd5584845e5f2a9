"""How spec/ is put together: the catalog's order is the group list's, and its modules
import one another one way, by public names only."""

import ast
import dataclasses
from graphlib import CycleError, TopologicalSorter
from pathlib import Path

import pytest

import spec
from spec.errors import SpecError

SPEC = Path(spec.__file__).parent
CATALOG = dict(spec.OPS)  # as imported (the registry fixture swaps spec.OPS for an empty one)


def test_the_catalog_is_in_the_order_of_the_group_list():
    runs = [op.group for op in spec.OPS.values()]
    order = [g for i, g in enumerate(runs) if i == 0 or runs[i - 1] != g]  # one run per group
    assert order == list(spec.GROUPS)


def test_the_import_order_cannot_reorder_the_catalog(registry):
    # the group modules imported in reverse order: each registers its entries in file order
    for group in reversed(spec.GROUPS):
        registry.update((name, op) for name, op in CATALOG.items() if op.group == group)
    assert list(registry) != list(CATALOG)
    spec.registry.arrange(spec.GROUPS)
    assert list(registry) == list(CATALOG) and len(CATALOG) > 90


def test_an_entry_of_a_group_the_list_does_not_name_is_an_error(registry):
    registry["add"] = dataclasses.replace(CATALOG["add"], group="unlisted")
    with pytest.raises(SpecError, match="'add'.*'unlisted'.*not in spec.GROUPS"):
        spec.registry.arrange(spec.GROUPS)


def _imports(path: Path) -> list[tuple[str, str | None]]:
    """(module, name) of every ``from .module import name`` of a spec/ file."""
    out: list[tuple[str, str | None]] = []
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


def test_every_module_that_defines_entries_is_in_the_group_list():
    # an unlisted one would register only when something happens to import it
    defining = {p.stem for p in SPEC.glob("*.py") if ("registry", "op") in _imports(p)} - {"__init__"}
    assert defining == set(spec.GROUPS)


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
