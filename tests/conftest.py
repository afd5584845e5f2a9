import contextlib
import os
import subprocess
import tempfile
from pathlib import Path

import pytest

# The NumPy package caches each C library's self-test verdict (quatspec._native); the
# tests start from an empty cache of their own, never the user's ~/.cache, and every child
# process they start inherits it.
os.environ["QUATSPEC_CACHE_DIR"] = tempfile.mkdtemp(prefix="quatspec-test-cache-")


def pytest_sessionfinish(session, exitstatus):
    import shutil

    shutil.rmtree(os.environ["QUATSPEC_CACHE_DIR"], ignore_errors=True)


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
STRICT = [
    "-std=c99",
    "-Wall",
    "-Wextra",
    "-Wpedantic",
    "-Wshadow",
    "-Wdouble-promotion",
    "-Wconversion",
    "-Wcast-qual",
    "-Wstrict-prototypes",
    "-Werror",
]


def build_c_library(out: Path, cc="cc", extra=()):
    """Compile generated/c/quatspec.c and quatspec_batch.c into a shared library at ``out``."""
    out.parent.mkdir(parents=True, exist_ok=True)
    subprocess.run(
        [
            cc,
            *STRICT,
            "-O2",
            "-fPIC",
            "-shared",
            *extra,
            str(ROOT / "generated/c/quatspec.c"),
            str(ROOT / "generated/c/quatspec_batch.c"),
            "-o",
            str(out),
            "-lm",
        ],
        check=True,
    )
    return out


@pytest.fixture(scope="session")
def c_library(tmp_path_factory):
    """The generated C as a shared library, built fresh from the checked-in source."""
    return build_c_library(tmp_path_factory.mktemp("c") / "libquatspec.so")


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


@pytest.fixture(scope="session")
def traced_driver(tmp_path_factory):
    """tests/c/rows_driver.c with quatspec.c compiled in and every libm call counted."""
    from _equality import RowsDriver, build_rows_driver

    return RowsDriver(build_rows_driver(tmp_path_factory.mktemp("rows-traced") / "librows.so"))
