"""A user's spec module: entries written with quatspec's vocabulary, outside quatspec.

    from spec import op, Q, V, S         # the decorator and shapes of spec/
    import spec.catalog as qs            # every quatspec entry, callable on symbols

    @op(doc="...", inputs={"q": Q, "v": V}, outputs={"r": V}, tol=8)
    def my_entry(q, v):
        return qs.rotate(q, v)

:func:`load` runs such a file and returns its entries in a registry of their own (a
:class:`SpecModule`); they never join quatspec's catalog (spec.OPS).  The generator
(``python -m generator --spec FILE``) and the vector builder (``python -m
conformance.vectors --spec FILE``) both read a module through it.  An error in the file
names the file (and the entry and line where there is one).
"""

from __future__ import annotations

import importlib.util
import keyword
import linecache
import sys
from dataclasses import dataclass, field
from pathlib import Path

from .errors import SpecError, line_in
from .registry import REGISTRY, Op, loading

# module names a user's package cannot take: they would shadow quatspec's own packages
RESERVED = ("spec", "quatspec", "generator", "conformance", "casadi", "numpy")

# the user's own helper modules each spec file's last load imported (files in its folder)
_HELPERS: dict[Path, set[str]] = {}


class SpecModuleError(SpecError):
    """A user's spec module that cannot be loaded (the message names the file)."""

    def __init__(self, path, what):
        ValueError.__init__(self, f"{path}: {what}")


@dataclass
class SpecModule:
    """A loaded user spec module: ``name`` (the file's stem: the package and header name
    of what is generated from it), ``path``, and ``ops``, its entries in file order."""

    name: str
    path: Path
    ops: dict = field(default_factory=dict)

    @property
    def label(self) -> str:
        """What generated files say they come from: the file name, not where it lies (so the
        output does not depend on the directory it is generated in)."""
        return self.path.name


def module_name(path) -> str:
    """The package name a spec file gives: its stem, which must be a Python identifier."""
    stem = Path(path).stem
    if not stem.isidentifier() or keyword.iskeyword(stem):
        raise SpecModuleError(path, f"{stem!r} is not a Python identifier: rename the file (it names the package)")
    if stem in RESERVED:
        raise SpecModuleError(path, f"{stem!r} would shadow a package of the same name; rename the file")
    return stem


def load(path) -> SpecModule:
    """Run the spec file ``path`` and return its entries (see the module docstring)."""
    path = Path(path).resolve()
    if not path.is_file():
        raise SpecModuleError(path, "no such file")
    name = module_name(path)
    registry: dict[str, Op] = {}
    # a private module name: the user's file never replaces a module of the same name
    loaded_as = f"_quatspec_user_spec_{name}"
    spec_obj = importlib.util.spec_from_file_location(loaded_as, path)
    if spec_obj is None or spec_obj.loader is None:
        raise SpecModuleError(path, "cannot be loaded as a Python module")
    module = importlib.util.module_from_spec(spec_obj)
    before = set(REGISTRY)
    _forget(_HELPERS.pop(path, ()))
    modules_before = set(sys.modules)
    with loading(name, str(path), registry):
        sys.modules[loaded_as] = module
        sys.path.insert(0, str(path.parent))  # the module may import its own helpers
        try:
            spec_obj.loader.exec_module(module)
        except SpecError:
            raise
        except Exception as exc:
            line = line_in(exc, str(path))
            first = str(exc).splitlines()[0] if str(exc) else ""
            raise SpecModuleError(f"{path}:{line}" if line else path, f"{type(exc).__name__}: {first}") from exc
        finally:
            sys.path.remove(str(path.parent))
            # inspect.getsource (the generator's cache keys) must read the file as it is now,
            # not as linecache kept it from an earlier load in this process
            linecache.cache.pop(str(path), None)
            _HELPERS[path] = _helpers(set(sys.modules) - modules_before - {loaded_as}, path.parent)
    if set(REGISTRY) != before:  # never: the decorator routes user entries elsewhere
        raise SpecModuleError(path, "added entries to quatspec's own catalog")
    if not registry:
        raise SpecModuleError(path, "defines no entry (decorate functions with spec.op)")
    return SpecModule(name, path, registry)


def _helpers(names, folder: Path) -> set[str]:
    """The modules among ``names`` that are files below ``folder``: the spec module's own
    helpers.  quatspec's packages and third-party modules are not (a spec file may lie at
    the top of a checkout)."""
    out = set()
    for mod in names:
        file = getattr(sys.modules.get(mod), "__file__", None)
        if mod.split(".")[0] not in RESERVED and file is not None and Path(file).resolve().is_relative_to(folder):
            out.add(mod)
    return out


def _forget(helpers) -> None:
    """Drop an earlier load's helpers, so that this load runs them again as they are now (a
    second load in one process: a notebook).  They stay loaded until then: the generator
    reads their source through them (inspect, for its cache keys)."""
    for mod in helpers:
        module = sys.modules.pop(mod, None)
        file = getattr(module, "__file__", None)
        if file:
            for cached in (file, str(Path(file).resolve())):
                linecache.cache.pop(cached, None)
