"""The generator's cache (generator/cache.py): an entry is derived again exactly when its
source, or anything it reaches, changed; a cached run writes what a cold run writes."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

import spec.user
from generator import cache as cache_module
from generator.cache import LOWERING_MODULES, Cache, run_key
from generator.package import Request, build
from generator.target import discover

ROOT = Path(__file__).resolve().parent.parent

MODULE = """
import spec.catalog as qs
from spec import Q, S, V, op

K = 3


def _half(x):
    return x / 2


@op(doc="Half the rotated vector.", inputs={"q": Q, "v": V}, outputs={"r": V}, tol=8)
def half_rotated(q, v):
    return _half(qs.rotate(qs.normalize(q), v))


@op(doc="Half the w component.", inputs={"q": Q}, outputs={"w": S}, tol=4)
def half_w(q):
    return _half(q[0])


@op(doc="K times the w component.", inputs={"q": Q}, outputs={"w": S}, tol=4)
def k_w(q):
    return K * q[0]
"""


def _run(path, directory):
    module = spec.user.load(path)
    c = Cache(directory)
    req = Request(tuple(module.ops.values()), "cached_entries", "ce_", ("c", "numpy", "casadi"), module=module)
    files = build(req, discover(), c)
    return files, sorted(c.hits), sorted(c.misses)


def test_an_edit_derives_again_what_it_reaches_and_nothing_else(tmp_path):
    path = tmp_path / "cached_entries.py"
    path.write_text(MODULE)
    store = tmp_path / "cache"
    first, hits, misses = _run(path, store)
    assert (hits, misses) == ([], ["half_rotated", "half_w", "k_w"])
    again, hits, misses = _run(path, store)
    assert again == first and (hits, misses) == ([], [])  # the whole run from the cache
    edits = [
        ("K times the w", "K times the scalar part", ["half_rotated", "half_w"], ["k_w"]),  # one entry's doc
        ("return x / 2", "return x * 0.5", ["k_w"], ["half_rotated", "half_w"]),  # a helper two entries call
        ("K = 3", "K = 4", ["half_rotated", "half_w"], ["k_w"]),  # a constant one entry reads
    ]
    text = MODULE
    for old, new, hit, missed in edits:
        text = text.replace(old, new)
        path.write_text(text)
        latest, hits, misses = _run(path, store)
        assert (hits, misses) == (hit, missed), old
    assert latest != first
    cold, hits, misses = _run(path, None)  # no cache at all: the same files, bit for bit
    assert cold == latest and hits == []


def test_a_cached_entry_is_the_same_lowering(tmp_path):
    """Lowered from the cache, rendered anew (the run cache is dropped): the same files."""
    path = tmp_path / "cached_entries.py"
    path.write_text(MODULE)
    store = tmp_path / "cache"
    first, _, _ = _run(path, store)
    for old in (store / "outputs").glob("*.json"):
        old.unlink()
    again, hits, misses = _run(path, store)
    assert again == first and misses == [] and len(hits) == 3


def test_entry_keys_are_the_same_in_every_process():
    code = (
        "import spec; from spec.vocabulary import FLOAT64; from generator.cache import entry_key;"
        " print(' '.join(entry_key(op, FLOAT64) for op in spec.OPS.values()))"
    )
    keys = []
    procs = [  # the two processes side by side (each some seconds of imports and hashing)
        subprocess.Popen(
            [sys.executable, "-c", code],
            cwd=ROOT,
            env=dict(os.environ, PYTHONHASHSEED=seed),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for seed in ("1", "2024")
    ]
    for proc in procs:
        out, err = proc.communicate()
        assert proc.returncode == 0, err
        keys.append(out.split())
    assert keys[0] == keys[1]
    assert len(set(keys[0])) == len(keys[0]) > 40  # one per entry


def test_a_run_key_covers_every_generator_source(tmp_path, monkeypatch):
    template = tmp_path / "some.j2"
    template.write_text("a")
    monkeypatch.setattr(cache_module, "generator_sources", lambda: [template])
    before = run_key(["k"], "options")
    template.write_text("b")
    assert run_key(["k"], "options") != before


def test_the_lowering_modules_import_no_other_generator_module():
    """What decides a lowered entry is hashed into its key: those modules alone."""
    import ast

    names = {m[:-3] for m in LOWERING_MODULES}
    for m in LOWERING_MODULES:
        tree = ast.parse((ROOT / "generator" / m).read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("generator")):
                mod = (node.module or "").removeprefix("generator.").split(".")[0]
                assert mod in names, f"generator/{m} imports generator.{mod}, which its cache key does not cover"


def test_printed_texts_are_kept_until_a_printer_changes(tmp_path, monkeypatch):
    """The targets' texts of a cached entry come from the cache while every generator source
    is the same; when one changes (another digest), the entry is printed anew."""
    from spec.vocabulary import FLOAT64

    path = tmp_path / "cached_entries.py"
    path.write_text(MODULE)
    store = tmp_path / "cache"
    first, _, _ = _run(path, store)
    op = spec.user.load(path).ops["half_w"]
    kept = Cache(store).lowered(op, FLOAT64, lambda: pytest.fail("not cached"))
    assert any(("c",) == k[:1] for k in kept[0].printed)  # the C text of half_w, kept
    monkeypatch.setattr(cache_module, "_PRINTERS", ["another generator"])
    reprinted = Cache(store).lowered(op, FLOAT64, lambda: pytest.fail("not cached"))
    assert list(reprinted[0].printed) == [cache_module.PRINTED_BY]
    for old in (store / "outputs").glob("*.json"):
        old.unlink()
    again, hits, _ = _run(path, store)
    assert again == first and len(hits) == 3


def _key_of(tmp_path, text, name="keyed"):
    from spec.vocabulary import FLOAT64

    path = tmp_path / f"{name}.py"
    path.write_text(text)
    return {n: cache_module.entry_key(op, FLOAT64) for n, op in spec.user.load(path).ops.items()}


FACTS = """
from spec import Q, S, op


def _far(x):
    return abs(x["q"][0]) > 0.5


CHECKS = {"far": _far}


@op(doc="The w component.", inputs={"q": Q}, outputs={"w": S}, tol=4,
    near_singular=lambda x: abs(x["q"][0]) < 1e-8, rounding_decided=lambda x, eps: CHECKS["far"](x))
def w_of(q):
    return q[0]


@op(doc="The x component.", inputs={"q": Q}, outputs={"x": S}, tol=4)
def x_of(q):
    return q[1]
"""


@pytest.mark.parametrize(
    "old, new",
    [
        ("< 1e-8", "< 1e-9"),  # a per-op fact's function
        ("> 0.5", "> 0.25"),  # a helper reached only through a table of functions a fact reads
        ("tol=4,\n    near", "tol=5,\n    near"),  # a declared value
    ],
)
def test_an_entrys_key_covers_its_declared_facts_and_what_they_reach(tmp_path, old, new):
    before = _key_of(tmp_path, FACTS)
    assert old in FACTS
    after = _key_of(tmp_path, FACTS.replace(old, new))
    assert after["w_of"] != before["w_of"] and after["x_of"] == before["x_of"]


def test_an_entrys_key_does_not_move_with_its_line(tmp_path):
    """Lines added above an entry (its lambdas' lines move) leave its key alone."""
    before = _key_of(tmp_path, FACTS)
    assert _key_of(tmp_path, FACTS.replace("def _far", "# a comment\n\n\ndef _far")) == before


def test_every_key_covers_the_shared_spec_files(tmp_path, monkeypatch):
    from spec.vocabulary import FLOAT64

    shared = tmp_path / "functions.py"
    shared.write_text("a")
    monkeypatch.setattr(cache_module, "shared_spec_sources", lambda: [shared])
    op = spec.OPS["rotate"]
    before = cache_module.entry_key(op, FLOAT64), run_key(["k"], "options")
    shared.write_text("b")
    assert cache_module.entry_key(op, FLOAT64) != before[0] and run_key(["k"], "options") != before[1]


def test_the_shared_spec_files_are_those_that_define_no_entry():
    names = [p.name for p in cache_module.shared_spec_sources()]
    assert {"vocabulary.py", "derivation.py", "registry.py", "functions.py", "__init__.py"} <= set(names)
    assert not set(names) & {f"{op.group}.py" for op in spec.OPS.values()}


def test_a_run_key_covers_the_tools_and_the_options(monkeypatch):
    from importlib import metadata

    assert f"ruff {metadata.version('ruff')}" in cache_module.tool_versions()  # it formats the Python
    before = run_key(["k"], "options")
    assert run_key(["k"], "other options") != before and run_key(["k2"], "options") != before
    monkeypatch.setattr(cache_module, "tool_versions", lambda: ("another ruff",))
    assert run_key(["k"], "options") != before


def test_an_entry_has_a_key_per_format():
    from spec.vocabulary import FLOAT32, FLOAT64

    op = spec.OPS["log"]
    assert cache_module.entry_key(op, FLOAT64) != cache_module.entry_key(op, FLOAT32)


# What an entry reaches other than by a global name of its own function: each edit must
# change the entry's key (it did not, before these were followed: a stale lowering).
REACHED = {
    "a factory's argument (a closure cell)": (
        "def make(k):\n    def build(q):\n        return k * q[0]\n    return build\n\n\n"
        'op(doc="k w.", inputs={"q": Q}, outputs={"w": S}, tol=4, name="kw")(make(3))\n',
        ("make(3)", "make(4)"),
    ),
    "a constant as a default argument": (
        "K = 3\n\n\ndef _scale(x, k=K):\n    return k * x\n\n\n"
        + '@op(doc="k w.", inputs={"q": Q}, outputs={"w": S}, tol=4)\ndef kw(q):\n    return _scale(q[0])\n',
        ("K = 3", "K = 4"),
    ),
    "a helper as a keyword-only default": (
        "def _half(x):\n    return x / 2\n\n\ndef _apply(x, *, f=_half):\n    return f(x)\n\n\n"
        '@op(doc="k w.", inputs={"q": Q}, outputs={"w": S}, tol=4)\ndef kw(q):\n    return _apply(q[0])\n',
        ("x / 2", "x / 3"),
    ),
    "a static method and a property": (
        "K = 3\n\n\nclass H:\n    @staticmethod\n    def f(x):\n        return K * x\n\n    @property\n    def one(self):\n        return 1\n\n\n"
        '@op(doc="k w.", inputs={"q": Q}, outputs={"w": S}, tol=4)\ndef kw(q):\n    return H.f(q[0]) * H().one\n',
        ("K = 3", "K = 4"),
    ),
    "a helper behind a functools.wraps decorator": (
        "import functools\n\nK = 3\n\n\ndef deco(f):\n    @functools.wraps(f)\n    def w(*a):\n        return f(*a)\n\n    return w\n\n\n"
        "@deco\ndef helper(x):\n    return K * x\n\n\n"
        '@op(doc="k w.", inputs={"q": Q}, outputs={"w": S}, tol=4)\ndef kw(q):\n    return helper(q[0])\n',
        ("K = 3", "K = 4"),
    ),
    "a decorator's wrapper": (
        "import functools\n\n\ndef deco(f):\n    @functools.wraps(f)\n    def w(*a):\n        return f(*a)\n\n    return w\n\n\n"
        "@deco\ndef helper(x):\n    return 3 * x\n\n\n"
        '@op(doc="k w.", inputs={"q": Q}, outputs={"w": S}, tol=4)\ndef kw(q):\n    return helper(q[0])\n',
        ("return f(*a)", "return 2 * f(*a)"),
    ),
    "a NumPy constant": (
        "import numpy as np\n\nC = np.array([3.0, 1.0])\n\n\n"
        '@op(doc="k w.", inputs={"q": Q}, outputs={"w": S}, tol=4)\ndef kw(q):\n    return float(C[0]) * q[0]\n',
        ("[3.0,", "[4.0,"),
    ),
    "a plain value in a table that also holds functions": (
        'def _far(x):\n    return True\n\n\nTABLE = {"far": _far, "k": 3}\n\n\n'
        '@op(doc="k w.", inputs={"q": Q}, outputs={"w": S}, tol=4)\ndef kw(q):\n    return TABLE["k"] * q[0]\n',
        ('"k": 3', '"k": 4'),
    ),
    "a functools.partial as a declared fact": (
        "import functools\n\n\ndef _near(x, eps):\n    return abs(x['q'][0]) < eps\n\n\n"
        '@op(doc="w.", inputs={"q": Q}, outputs={"w": S}, tol=4, near_singular=functools.partial(_near, eps=1e-8))\n'
        "def kw(q):\n    return q[0]\n",
        ("1e-8", "1e-9"),
    ),
}


@pytest.mark.parametrize("what", list(REACHED))
def test_an_entrys_key_covers_what_it_reaches_beyond_global_names(tmp_path, what):
    text, (old, new) = REACHED[what]
    text = "from spec import Q, S, op\n\n" + text
    assert old in text
    before = _key_of(tmp_path, text)
    assert before == _key_of(tmp_path, text)  # stable while nothing changes
    assert _key_of(tmp_path, text.replace(old, new)) != before
