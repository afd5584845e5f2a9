import contextlib
import os
import tempfile
from pathlib import Path

import _cbuild
import pytest

# The NumPy package caches each C library's self-test verdict (quatspec._native); the
# tests start from an empty cache of their own, never the user's ~/.cache, and every child
# process they start inherits it.
os.environ["QUATSPEC_CACHE_DIR"] = tempfile.mkdtemp(prefix="quatspec-test-cache-")


def pytest_sessionfinish(session, exitstatus):
    import shutil

    _cbuild.stop_prefetch()
    shutil.rmtree(os.environ["QUATSPEC_CACHE_DIR"], ignore_errors=True)
    shutil.rmtree(_cbuild.directory(), ignore_errors=True)


def pytest_collection_finish(session):
    """Start compiling, in the background, the C the collected tests will need: the
    session's C library and the traced rows driver (tests/_cbuild.py) and what each
    collected module lists in its ``PREFETCH``, in the order the tests come (never with --update, which rewrites
    generated/ first)."""
    if session.config.getoption("--update"):
        return
    wanted, modules = [], []
    for item in session.items:
        fixtures = set(getattr(item, "fixturenames", ()))
        if C_LIBRARY_USERS & fixtures:
            wanted += C_LIBRARY
        if "traced_driver" in fixtures:
            wanted.append(TRACED_DRIVER)
        module = getattr(item, "module", None)
        if module is not None and module not in modules:
            modules.append(module)
            listed = getattr(module, "PREFETCH", [])
            wanted += listed(session.config) if callable(listed) else listed
    _cbuild.prefetch(list(dict.fromkeys(wanted)))


def pytest_addoption(parser):
    parser.addoption(
        "--update",
        action="store_true",
        help="refresh generated/ and the conformance vectors instead of failing when stale",
    )
    parser.addoption(
        "--full-vectors",
        action="store_true",
        help="compute every conformance vector again (`make vectors-check`) instead of the digests and a sample",
    )


ROOT = Path(__file__).resolve().parent.parent
STRICT = _cbuild.STRICT
C_SOURCES = [ROOT / "generated/c/quatspec.c", ROOT / "generated/c/quatspec_batch.c"]


def build_c_library(cc="cc", flags=None) -> Path:
    """generated/c/quatspec.c and quatspec_batch.c as a shared library (default: the strict
    flags at -O2), compiled once per session per (compiler, flags) (tests/_cbuild.py)."""
    return _cbuild.shared(cc, _cbuild.library_flags() if flags is None else flags, C_SOURCES)


# the session's C library: its compiles, and the fixtures that lead to it
C_LIBRARY = [("cc", tuple(_cbuild.library_flags()), s) for s in C_SOURCES]
C_LIBRARY_USERS = {"c_library", "both_numpy_paths", "rows_driver"}


@pytest.fixture(scope="session")
def c_library(tmp_path_factory):
    """The generated C as a shared library, built fresh from the checked-in source (once
    per session: the -O2 objects tests/test_c_build.py checks for warnings)."""
    return _cbuild.copy_to(build_c_library(), tmp_path_factory.mktemp("c") / "libquatspec.so")


# The NumPy package has two paths: the compiled batch kernels and the pure-NumPy code.  A
# test that says "numpy" must run both, whatever build/ holds: each path is forced with
# quatspec._native.using(), and checked to be the one in force.
NUMPY_PATHS = ["numpy-compiled", "numpy-pure"]


@contextlib.contextmanager
def numpy_path(name, c_library):
    from quatspec import _native

    lib = _native.load(c_library) if name == "numpy-compiled" else None
    assert (lib is None) == (name == "numpy-pure"), "the checked-in C does not match the package"
    with _native.using(lib):
        assert _native.library() is lib, "QUATSPEC_PURE_NUMPY is set: the compiled path cannot run"
        yield


@pytest.fixture(scope="module", params=NUMPY_PATHS)
def both_numpy_paths(request, c_library):
    """Use as an autouse fixture of a module: every test there runs on both NumPy paths."""
    with numpy_path(request.param, c_library):
        yield request.param


@pytest.fixture(scope="session")
def rows_driver(c_library, tmp_path_factory):
    """tests/c/rows_driver.c linked to the session's C library (the equality tests)."""
    from _equality import RowsDriver, build_rows_driver

    return RowsDriver(build_rows_driver(tmp_path_factory.mktemp("rows") / "librows.so", c_library))


def _build_traced_driver():
    from _equality import build_rows_driver

    return build_rows_driver(_cbuild.directory() / "rows-traced" / "librows.so")


# its compile (quatspec.c at -O0 inside the driver) starts in the background when a test
# that needs it is collected (with the compiles, not before them)
TRACED_DRIVER = _cbuild.job("traced rows driver", _build_traced_driver, long=False)


@pytest.fixture(scope="session")
def traced_driver():
    """tests/c/rows_driver.c with quatspec.c compiled in and every libm call counted."""
    from _equality import RowsDriver

    return RowsDriver(TRACED_DRIVER.get())


@pytest.fixture
def registry(monkeypatch):
    """A throwaway registry of spec entries: spec.registry.REGISTRY and spec.OPS are swapped
    for the test's duration, so a toy entry it registers is left nowhere."""
    import spec
    from spec import registry

    fresh: dict = {}
    monkeypatch.setattr(registry, "REGISTRY", fresh)
    monkeypatch.setattr(spec, "OPS", fresh)
    return fresh
