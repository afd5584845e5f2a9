"""The generator's cache: each entry validated and lowered once per version of its source.

Deriving and lowering an entry is SymPy work (up to ~3 s for slerp, with validation); the
printers are cheap by comparison only when they are not run.  So two things are cached
under ``build/cache/generator/`` (or ``--cache DIR``, or $QUATSPEC_GENERATOR_CACHE; "off"
or ``--no-cache`` disables it):

- ``lowered/<group>.<entry>.<format>-<key>.pickle``: the entry's lowered functions
  (generator.ir.Function, without the spec entry itself, which is attached again on load),
  keyed by :func:`entry_key`, with what the targets printed of them (``Function.printed``,
  generator.ir.memo), kept while the generator's sources are the same (:func:`printers_digest`);
- ``outputs/<what>-<key>.json``: everything one run writes (files and texts), keyed by the
  keys of every entry it contains, the conventions, the options, and every source file of
  the generator (printers, templates, runtime files), so a run in which nothing changed
  prints nothing.

An entry's key is a SHA-256 of: the cache format, quatspec's version, the Python and SymPy
versions, the generator's lowering modules (:data:`LOWERING_MODULES`), every file of spec/
that defines no entry (:func:`shared_spec_sources`: vocabulary.py with the primitives and
Build/Format, derivation.py and tangent_program.py with the symbolic differentiation,
registry.py with Op.program, errors.py, functions.py with the shared numerics,
__init__.py, catalog.py, user.py), the format lowered for, every declared field of the
entry (:func:`declared`: doc, tolerance, shapes, the per-op facts and the functions they
are given by), and the source of the entry's function and of everything it reaches by name
(:func:`closure`): helper functions and classes of its spec/ module and of the user's
module's folder (methods, static methods and properties of its classes included),
quatspec entries called through spec.catalog (their functions, in turn), the values of the
constants they read (module-level ones, default arguments, variables of an enclosing
function such as a factory's arguments), and what such constants hold (functions, classes,
plain values in a table, an object's attributes).  Changing one entry therefore
re-derives that entry and every entry that calls it; changing a shared spec file
re-derives every entry.  What a function reaches only
through computed names (getattr with a string built at run time) is not seen: spec/ has none.
A run's key adds every generator source, the targets and scalar asked for, and the versions
of SymPy, NumPy, Jinja2 and ruff (:func:`run_key`).

The cache never changes what is written: a cached entry is the pickled result of the same
lowering, and tests compare a cached run with a cold one (tests/test_generator_cache.py).
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import inspect
import json
import os
import pickle
import platform
import sys
import types
from fractions import Fraction
from importlib import metadata
from pathlib import Path

import sympy as sp

from .project import version

GENERATOR = Path(__file__).resolve().parent
ROOT = GENERATOR.parent
SPEC = ROOT / "spec"
DEFAULT_DIR = ROOT / "build" / "cache" / "generator"
ENV = "QUATSPEC_GENERATOR_CACHE"
FORMAT = 1  # bump when what is pickled changes shape

# the generator modules whose code decides a lowered entry (a test checks that they import
# no other generator module)
LOWERING_MODULES = (
    "cache.py",
    "evaluation_order.py",
    "ir.py",
    "lower.py",
    "products.py",
    "project.py",
    "schedule.py",
    "validate.py",
)


def _sha(*parts) -> str:
    h = hashlib.sha256()
    for p in parts:
        h.update(p if isinstance(p, bytes) else str(p).encode())
        h.update(b"\0")
    return h.hexdigest()


def _files_digest(paths) -> str:
    return _sha(*[f"{p.relative_to(ROOT) if p.is_relative_to(ROOT) else p}\n{p.read_bytes().hex()}" for p in paths])


def generator_sources() -> list[Path]:
    """Every file of the generator (code, templates, runtime files, whatever their suffix),
    in a fixed order."""
    return sorted(p for p in GENERATOR.rglob("*") if p.is_file() and "__pycache__" not in p.parts)


PRINTED_BY = ("printed by",)  # Function.printed: the digest of the generator that printed it
_PRINTERS: list = []


def printers_digest() -> str:
    """A digest of every generator source (this process's, computed once): the printed
    texts a cached function keeps are valid while it is the same."""
    if not _PRINTERS:
        _PRINTERS.append(_files_digest(generator_sources()))
    return _PRINTERS[0]


# ------------------------------------------------------------------ what an entry reaches
def _tracked_file(path, roots) -> bool:
    if not path:
        return False
    p = _resolved(path)
    return any(p.is_relative_to(r) for r in roots)


@functools.cache
def _resolved(path) -> Path:
    return Path(path).resolve()


def _plain(value, depth=0):
    """A stable text of a constant, or None if it is not plain data (then only its type
    counts: a repr holding object addresses would change on every run)."""
    if depth > 6:
        return None
    if value is None or isinstance(value, (bool, int, float, str, bytes, Fraction)):
        return repr(value)
    if isinstance(value, (sp.Basic, sp.MatrixBase)):
        return sp.srepr(value)
    if isinstance(value, types.BuiltinFunctionType):  # math.isnan: by name (it has no source)
        return f"<built-in {value.__module__}.{value.__qualname__}>"
    if type(value).__module__ == "numpy" and hasattr(value, "tolist"):  # an array or a NumPy scalar
        return f"numpy({value.dtype}, {value.tolist()!r})"
    if isinstance(value, (tuple, list, frozenset, set)):
        items = [_plain(v, depth + 1) for v in value]
        if None in items:
            return None
        return f"{type(value).__name__}({', '.join(sorted(items) if isinstance(value, (set, frozenset)) else items)})"
    if isinstance(value, dict):
        items = [(_plain(k, depth + 1), _plain(v, depth + 1)) for k, v in value.items()]
        if any(k is None or v is None for k, v in items):
            return None
        return "{" + ", ".join(f"{k}: {v}" for k, v in items) + "}"
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        fields = [_plain(getattr(value, f.name), depth + 1) for f in dataclasses.fields(value) if f.repr]
        if None in fields:
            return None
        return f"{type(value).__qualname__}({', '.join(fields)})"
    return None


def _names(code) -> set:
    """Every global or attribute name a code object (and the code nested in it) reads."""
    out = set(code.co_names)
    for c in code.co_consts:
        if isinstance(c, types.CodeType):
            out |= _names(c)
    return out


@functools.cache
def _source(obj) -> str:
    """The source of a class, or of a function's own code (not of what functools.wraps
    says it wraps: a decorator's wrapper is code of its own).  Once per object: every
    entry's closure reaches the same helpers of spec/vocabulary.py, and a class's source costs
    a parse of its module (~2 s for the catalog's keys otherwise); a module loaded again
    (a user's file, edited) has new objects."""
    try:
        return inspect.getsource(obj.__code__ if inspect.isfunction(obj) else obj)
    except (OSError, TypeError):  # no source file: the compiled code stands for it
        code = getattr(obj, "__code__", None)
        return code.co_code.hex() if code is not None else repr(type(obj))


def _members(cls) -> list:
    """(name, function or class) of what a class defines: its methods, static and class
    methods, property accessors and nested classes."""
    out = []
    for name, m in vars(cls).items():
        if isinstance(m, (staticmethod, classmethod)):
            m = m.__func__
        if isinstance(m, property):
            out += [(f"{name}.{a}", f) for a in ("fget", "fset", "fdel") if (f := getattr(m, a)) is not None]
        elif inspect.isfunction(m) or isinstance(m, type):
            out.append((name, m))
    return out


def _parts(value) -> list:
    """(suffix, item) of what a constant that is not plain data holds, for :func:`closure`
    to follow: a container's items (and a dict's keys that are not plain), an object's
    class and attributes."""
    if isinstance(value, (types.ModuleType, sp.Basic, sp.MatrixBase)):
        return []
    if isinstance(value, dict):
        out = []
        for i, (k, v) in enumerate(value.items()):
            label = _plain(k)
            out.append((f"[{label if label is not None else f'<key {i}>'}]", v))
            if label is None:
                out.append((f".<key {i}>", k))
        return out
    if isinstance(value, (tuple, list)):
        return [(f"[{i}]", v) for i, v in enumerate(value)]
    if isinstance(value, (set, frozenset)):
        return [(f"{{{type(v).__qualname__}}}", v) for v in value]
    return [(".<class>", type(value))] + [(f".{a}", v) for a, v in sorted(getattr(value, "__dict__", {}).items())]


def closure(fn, roots) -> list:
    """(name, text) of ``fn`` and of everything it reaches by name within ``roots``
    (folders): functions and classes by their source, quatspec entries (spec.registry.Op) by
    their function and declared shapes, and by value every constant they read (a global of
    their module, a default argument, a variable of an enclosing function: a factory's
    arguments), with what a constant that is not plain data holds (a table of functions, an
    object's attributes); a partial or a bound method by its function and arguments."""
    from spec.registry import Op

    seen: dict = {}
    # (where it is read, value, whether its value counts (read by code in roots), the names
    # the reader reads (what of a module it reaches), depth in a constant)
    todo: list = [("", fn, True, (), 0)]
    while todo:
        where, v, counts, names, depth = todo.pop()
        if isinstance(v, types.ModuleType):
            if _tracked_file(getattr(v, "__file__", None), roots):
                todo.extend(
                    (f"{v.__name__}.{n}", getattr(v, n), True, names, 0) for n in sorted(names) if hasattr(v, n)
                )
        elif isinstance(v, Op):
            key = f"entry {v.group}.{v.name}"
            if key not in seen:
                seen[key] = repr((v.inputs, v.outputs))
                todo.extend(_read(v.build, seen, _tracked_file(_file_of(v.build), roots)))
        elif inspect.isfunction(v) or isinstance(v, type):
            tracked = _tracked_file(_file_of(v), roots)
            if tracked or not where:  # the function asked about is read wherever it lies
                todo.extend(_read(v, seen, tracked))
        elif isinstance(v, functools.partial):
            todo += [(f"{where}.func", v.func, counts, (), depth), (f"{where}.args", v.args, counts, (), depth)]
            todo.append((f"{where}.keywords", v.keywords, counts, (), depth))
        elif isinstance(v, types.MethodType):
            todo += [
                (f"{where}.__func__", v.__func__, counts, (), depth),
                (f"{where}.__self__", v.__self__, counts, (), depth),
            ]
        elif counts:
            text = _plain(v)
            seen[f"value {where}"] = text if text is not None else f"<{type(v).__qualname__}>"
            if text is None and depth < 4:
                todo.extend((f"{where}{s}", x, True, (), depth + 1) for s, x in _parts(v))
    return sorted(seen.items())


def _read(obj, seen, tracked) -> list:
    """Record function or class ``obj`` in ``seen`` (once) and return what it reads, as
    :func:`closure`'s to-do items."""
    code = getattr(obj, "__code__", None)
    # a function by its code's name: a functools.wraps wrapper is not the function it wraps
    name = code.co_qualname if code is not None else obj.__qualname__
    key = f"{getattr(obj, '__module__', '?')}.{name}"
    if code is not None and "<lambda>" in key:  # lambdas share a name: each is one of its own (by text, not line)
        key += f":{_sha(_source(obj), code.co_code)[:16]}"
    if key in seen:
        return []
    seen[key] = _source(obj)
    if code is None:  # a class: its members
        return [(f"{key}.{n}", m, tracked, (), 0) for n, m in _members(obj)]
    names = _names(code)
    fn_globals = obj.__globals__
    module = getattr(obj, "__module__", "?")
    out = [(f"{module}.{n}", fn_globals[n], tracked, names, 0) for n in sorted(names) if n in fn_globals]
    for i, cell in enumerate(obj.__closure__ or ()):
        try:
            out.append((f"{key}.<cell {i}>", cell.cell_contents, tracked, names, 0))
        except ValueError:  # an empty cell
            pass
    out += [(f"{key}.<default {i}>", d, tracked, names, 0) for i, d in enumerate(obj.__defaults__ or ())]
    out += [(f"{key}.<default {k}>", d, tracked, names, 0) for k, d in sorted((obj.__kwdefaults__ or {}).items())]
    return out


def _file_of(obj):
    try:
        return inspect.getsourcefile(obj) if obj is not None else None
    except TypeError:  # built-in
        return None


def shared_spec_sources() -> list[Path]:
    """spec/'s files that define none of quatspec's entries (the vocabulary, the derivation
    and the registry with Op, the shared numerics in functions.py, the catalog and the
    user-module loader),
    hashed whole into every entry's key: an entry reaches them in ways a name does not show
    (methods of their objects, Build and Format, tables of functions), and a stale lowering
    costs more than deriving again after an edit there."""
    import spec

    defining = {_resolved(inspect.getfile(op.build)) for op in spec.OPS.values()}
    return sorted(p for p in SPEC.glob("*.py") if _resolved(p) not in defining)


# Op fields that do not describe what is derived: the function (its closure is hashed), the
# user's file (by name only, below) and line (only error messages quote it), the memo
_NOT_DECLARED = ("build", "origin", "line", "_cache")


def declared(op, roots) -> list:
    """(field, text) of every declared field of entry ``op``: plain values by value, the
    functions it declares (error_scale, conditioning, near_singular, ...) by their closure."""
    out = [("origin", Path(op.origin).name if op.origin else "")]
    for f in dataclasses.fields(op):
        if f.name not in _NOT_DECLARED:
            out += _declared_value(f.name, getattr(op, f.name), roots)
    return out


def _declared_value(where: str, value, roots, depth=0) -> list:
    """(where, text) of a declared value: functions by their closure, dicts and sequences
    item by item (derivative_overflow holds functions), plain data by value; never a repr
    holding an address, which would change the key in every process."""
    if callable(value) and not isinstance(value, type):
        return [(f"{where}: {k}", v) for k, v in closure(value, roots)]
    text = _plain(value)
    if text is not None or depth > 4:
        return [(where, text if text is not None else f"<{type(value).__qualname__}>")]
    if isinstance(value, dict):
        items = sorted(((_plain(k) or repr(type(k))), v) for k, v in value.items())
        return [x for k, v in items for x in _declared_value(f"{where}[{k}]", v, roots, depth + 1)]
    if isinstance(value, (tuple, list)):
        return [x for i, v in enumerate(value) for x in _declared_value(f"{where}[{i}]", v, roots, depth + 1)]
    return [(where, f"<{type(value).__qualname__}>")]


def entry_digest(op) -> str:
    """Everything of :func:`entry_key` but the format (the costly part: the closure)."""
    roots = [SPEC.resolve()]
    if op.origin:
        roots.append(Path(op.origin).resolve().parent)
    return _sha(
        FORMAT,
        version(),
        platform.python_version(),
        sp.__version__,
        _files_digest([GENERATOR / m for m in LOWERING_MODULES] + shared_spec_sources()),
        *[f"{k}\n{v}" for k, v in declared(op, roots)],
        *[f"{k}\n{v}" for k, v in closure(op.build, roots)],
    )


def entry_key(op, fmt, digest: str | None = None) -> str:
    """The cache key of spec entry ``op`` lowered for ``fmt`` (see the module docstring);
    ``digest``: its :func:`entry_digest`, if known."""
    return _sha(digest or entry_digest(op), repr(fmt))[:32]


# ------------------------------------------------------------------------------ the cache
def directory_from(option=None, disabled=False) -> Path | None:
    """The cache folder: ``option`` (--cache), else $QUATSPEC_GENERATOR_CACHE, else
    build/cache/generator; None (no cache) with ``disabled`` or the value "off"."""
    if disabled:
        return None
    value = option or os.environ.get(ENV)
    if value in ("off", "0", ""):
        return None
    return Path(value) if value else DEFAULT_DIR


def detached(functions) -> bytes:
    """An entry's lowered functions pickled without the spec entry (what the cache stores,
    and what a worker process of generator.catalog returns)."""
    return pickle.dumps([dataclasses.replace(f, op=None) for f in functions], protocol=pickle.HIGHEST_PROTOCOL)


def attached(data: bytes, op) -> list:
    """:func:`detached`'s functions again, with ``op`` attached."""
    # the stored expressions are canonical already: rebuilding them without SymPy's
    # evaluation gives the same trees at a fraction of the cost
    with sp.evaluate(False):
        functions = pickle.loads(data)
    for f in functions:
        f.op = op
    return functions


class Cache:
    """Cached lowered entries and run outputs under ``directory`` (None: nothing cached).
    ``hits`` and ``misses`` count the entries found and computed in this process."""

    def __init__(self, directory: Path | None = None):
        self.directory = Path(directory) if directory is not None else None
        self.hits: list = []
        self.misses: list = []
        self._keys: dict = {}
        self._kept: list = []  # (path, functions, how much of them was printed when kept)

    def key(self, op, fmt) -> str:
        """:func:`entry_key`, once per entry and format in this process (the closure once
        per entry, whatever the formats)."""
        k = (id(op), fmt)
        if k not in self._keys:
            if id(op) not in self._keys:
                self._keys[id(op)] = (op, entry_digest(op))  # the entry is kept: its id stays its own
            self._keys[k] = (op, entry_key(op, fmt, self._keys[id(op)][1]))
        return self._keys[k][1]

    def _write(self, path: Path, data: bytes):
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
            tmp.write_bytes(data)
            os.replace(tmp, path)
        except OSError as exc:  # an unwritable cache costs time, never a result
            print(f"generator: cache not written ({exc}); continuing without it", file=sys.stderr)
            self.directory = None

    def _path(self, op, fmt) -> Path:
        assert self.directory is not None
        return self.directory / "lowered" / f"{op.group}.{op.name}.{fmt.name}-{self.key(op, fmt)}.pickle"

    def has(self, op, fmt) -> bool:
        """Whether :meth:`lowered` would find the entry stored (a cold run has none)."""
        return self.directory is not None and self._path(op, fmt).is_file()

    def lowered(self, op, fmt, compute):
        """``compute()`` (the entry's validated, lowered functions), or its cached result."""
        if self.directory is None:
            self.misses.append(op.name)
            return compute()
        stem = f"{op.group}.{op.name}.{fmt.name}"
        path = self._path(op, fmt)
        try:
            functions = attached(path.read_bytes(), op)
        except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError):
            functions = None
        digest = printers_digest()
        if functions is not None:
            self.hits.append(op.name)
            _touch(path)
            for f in functions:
                if f.printed.get(PRINTED_BY) != digest:  # printed by other printers: print anew
                    f.printed = {PRINTED_BY: digest}
        else:
            self.misses.append(op.name)
            functions = compute()
            for f in functions:
                f.printed = {PRINTED_BY: digest}
            self._store(path, functions)
            _prune(path.parent.glob(f"{stem}-*.pickle"))
        self._kept.append((path, functions, [len(f.printed) for f in functions]))
        return functions

    def _store(self, path: Path, functions):
        self._write(path, detached(functions))

    def keep_printed(self):
        """Store again every entry the targets printed more of since it was loaded (its
        printed texts then come from the cache too, until a printer changes)."""
        if self.directory is None:
            return
        for i, (path, functions, sizes) in enumerate(self._kept):
            now = [len(f.printed) for f in functions]
            if now != sizes:
                self._store(path, functions)
                self._kept[i] = (path, functions, now)

    def outputs(self, what: str, key: str, compute):
        """``compute()`` (a JSON-able result of a whole run), or its cached copy."""
        if self.directory is None:
            return compute()
        path = self.directory / "outputs" / f"{what}-{key}.json"
        try:
            result = json.loads(path.read_text())
            _touch(path)
            return result
        except (OSError, ValueError):
            pass
        result = compute()
        self._write(path, json.dumps(result, sort_keys=True).encode())
        _prune(path.parent.glob(f"{what}-*.json"))
        return result


KEEP = 4  # versions kept per entry (and per kind of run): switching branches back and forth hits


def _touch(path: Path):
    try:
        os.utime(path)
    except OSError:
        pass


def _prune(versions):
    """Drop all but the KEEP most recently used versions (a bounded cache)."""
    try:
        ordered = sorted(versions, key=lambda p: p.stat().st_mtime_ns, reverse=True)
    except OSError:  # one went away meanwhile (another process pruned it)
        return
    for old in ordered[KEEP:]:
        old.unlink(missing_ok=True)


# what turns lowered entries into text: SymPy's printers, NumPy (float32 literals), Jinja2
# (templates) and ruff (the generated Python is ruff-formatted, generator.formatting)
TOOLS = ("sympy", "numpy", "jinja2", "ruff")


def tool_versions() -> tuple:
    """The Python version and the installed version of each of :data:`TOOLS`."""
    versions = [platform.python_version()]
    for name in TOOLS:
        try:
            versions.append(f"{name} {metadata.version(name)}")
        except metadata.PackageNotFoundError:
            versions.append(f"{name} none")
    return tuple(versions)


def run_key(entry_keys, *options) -> str:
    """The key of a whole run's output: its entries' keys (each of its format), its options
    (targets, scalar, package...), every generator source file (a printer, template or
    runtime file changes the output, not the entries), every spec file that is not an
    entry's (conventions, groups) and the tools' versions."""
    sources = generator_sources() + shared_spec_sources()
    return _sha(FORMAT, version(), *tool_versions(), _files_digest(sources), *entry_keys, *options)[:32]
