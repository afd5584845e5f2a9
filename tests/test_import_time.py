"""`import quatspec` is cheap: the package defines its public names without
importing any op group, and a group loads the first time one of its names is used.

What is checked here is the mechanism, never a time (speed is the benchmarks' business):
after `import quatspec` in a fresh process no submodule is loaded, accessing one name
loads its group and the runtime it needs (never another group, never the compiled
library: that is found on the first call), and the lazy namespace is the eager one it
replaced (every name of the group stubs, `__all__`, `dir()`, `from quatspec import *`,
the same objects and the same errors).
"""

import ast
import json
import subprocess
import sys

from conftest import ROOT

import spec

PACKAGE = ROOT / "generated/python/quatspec"
GROUPS = sorted({op.group for op in spec.OPS.values()})
# the names the package bound before it loaded lazily: each group's functions (its stub's
# __all__), the hand-written runtime's, and the package's own data
RUNTIME = {"mean": "_mean", "backend": "_native", "random": "_random"}
DATA = ("CONVENTIONS", "OPERATIONS")
# what any group needs to run (the input checks and the compiled path's loader)
SUPPORT = {"quatspec._validate", "quatspec._native", "quatspec._catalog"}


def _stubbed(group: str) -> list[str]:
    tree = ast.parse((PACKAGE / f"{group}.pyi").read_text())
    (names,) = [
        ast.literal_eval(node.value)
        for node in tree.body
        if isinstance(node, ast.Assign) and [getattr(t, "id", None) for t in node.targets] == ["__all__"]
    ]
    return list(names)


EXPECTED = {name: group for group in GROUPS for name in _stubbed(group)} | RUNTIME


def _child(code: str) -> dict:
    """Run ``code`` in a fresh interpreter (after ``import sys, json``); it prints one JSON value."""
    res = subprocess.run(
        [sys.executable, "-c", "import sys, json\n" + code], capture_output=True, text=True, cwd=ROOT, timeout=300
    )
    assert res.returncode == 0, res.stdout + res.stderr
    return json.loads(res.stdout.strip().splitlines()[-1])


def _loaded() -> str:
    return "sorted(m for m in sys.modules if m.startswith('quatspec.'))"


def test_the_groups_are_what_the_package_holds():
    assert len(GROUPS) >= 8
    for group in GROUPS:
        assert (PACKAGE / f"{group}.py").is_file(), group
    assert {name for name, g in EXPECTED.items() if g in GROUPS} >= {
        n for o in spec.OPS for n in (o, f"{o}_with_jacobians")
    }


def test_import_loads_no_group_and_no_runtime_module():
    got = _child(
        "import quatspec\n"
        f"print(json.dumps({{'file': quatspec.__file__, 'loaded': {_loaded()}, "
        "'version': quatspec.__version__, 'conventions': quatspec.CONVENTIONS, 'ops': list(quatspec.OPERATIONS)}))"
    )
    assert got["file"] == str(PACKAGE / "__init__.py")
    assert got["loaded"] == [], "import quatspec loaded these at once"
    assert got["conventions"] == spec.CONVENTIONS and got["ops"] == list(spec.OPS)
    assert got["version"]


def test_one_name_loads_its_group_only():
    """For each group, in a fresh process: accessing a name of it loads that module and what
    it needs, nothing else; the name is the group's object; its sibling names come with it."""
    first = {group: next(n for n, g in EXPECTED.items() if g == group) for group in GROUPS}
    first |= {module: name for name, module in RUNTIME.items()}
    code = (
        "import quatspec\n"
        f"groups = json.loads({json.dumps(json.dumps(first))})\n"
        "out = {}\n"
        "for module, name in groups.items():\n"
        f"    before = set({_loaded()})\n"
        "    obj = getattr(quatspec, name)\n"
        "    mod = sys.modules['quatspec.' + module]\n"
        f"    out[module] = [sorted(set({_loaded()}) - before), obj is getattr(mod, name),\n"
        "        all(vars(quatspec)[n] is getattr(mod, n) for n in getattr(mod, '__all__', [name]) if n in quatspec.__all__)]\n"
        "out['library searched'] = quatspec._native._found is not quatspec._native._UNSET\n"
        "print(json.dumps(out))"
    )
    got = _child(code)
    seen: set[str] = set()
    for module in first:
        new, same, bound = set(got[module][0]), got[module][1], got[module][2]
        # _random draws through random_uniform; the runtime modules may have come with a group
        allowed = {f"quatspec.{module}"} | ({"quatspec.sampling"} if module == "_random" else set()) | SUPPORT
        assert f"quatspec.{module}" in new | seen and new <= allowed, (module, sorted(new))
        assert same and bound, module
        seen |= new
    assert got["library searched"] is False, "accessing names searched for the compiled library"


def test_namespace_lists_every_name_it_had():
    got = _child(
        "import quatspec\n"
        "names = {'all': list(quatspec.__all__), 'dir': dir(quatspec)}\n"
        "star = {}\n"
        "exec('from quatspec import *', star)\n"
        "names['star'] = sorted(n for n, v in star.items() if n != '__builtins__' and v is getattr(quatspec, n))\n"
        "names['modules'] = {n: getattr(quatspec, n).__module__ for n in quatspec.__all__ if callable(getattr(quatspec, n))}\n"
        "print(json.dumps(names))"
    )
    assert len(got["all"]) == len(set(got["all"])), "__all__ names a function twice"
    assert set(got["all"]) == set(EXPECTED) | set(DATA)
    assert set(got["dir"]) >= set(EXPECTED) | set(DATA) | set(GROUPS) | {"__version__"}
    assert got["star"] == sorted(got["all"])
    assert got["modules"] == {n: f"quatspec.{g}" for n, g in EXPECTED.items()}


def test_submodules_errors_and_patched_names_behave_as_before():
    got = _child(
        "import quatspec\n"
        "out = {}\n"
        "out['submodule'] = quatspec.rotation.__name__, quatspec._native.__name__\n"
        "try:\n"
        "    quatspec.no_such_op\n"
        "except AttributeError as exc:\n"
        "    out['attr'] = str(exc), exc.name, exc.obj is quatspec\n"
        "try:\n"
        "    from quatspec import no_such_op  # noqa: F401\n"
        "except ImportError as exc:\n"
        "    out['import'] = str(exc)\n"
        "quatspec.to_matrix = 'patched'\n"  # set before its group loads: a sibling's loading keeps it
        "quatspec.from_matrix\n"
        "out['patched'] = quatspec.to_matrix\n"
        "print(json.dumps(out))"
    )
    assert got["submodule"] == ["quatspec.rotation", "quatspec._native"]
    assert got["attr"] == ["module 'quatspec' has no attribute 'no_such_op'", "no_such_op", True]
    assert got["import"].startswith("cannot import name 'no_such_op' from 'quatspec'")
    assert got["patched"] == "patched"
