"""quatspec._native: the optional compiled path (hand-written runtime, copied into the package).

When the C target's shared library (generated/c/quatspec.c and quatspec_batch.c, built by
`make build`) is found and passes its self-test, every generated function runs its
qs_<op>_batch kernel through ctypes instead of the NumPy expressions: same lowered
program, one C loop instead of one ufunc per operation.  Without it the pure-NumPy code
runs.  ``quatspec.backend()`` says which path is taken and why.

Where the library is looked for, first match wins:
  QUATSPEC_LIBRARY      the path of a libquatspec.so (only that one is tried; a missing
                        or rejected library there is a warning, never a silent fallback)
  <package>/libquatspec.so, then <repository>/build/c/libquatspec.so
QUATSPEC_PURE_NUMPY=1 forces the NumPy code at any time.  A standalone package generated
without compiled kernels (``python -m generator --spec``) has LIBRARY = None in its
_catalog and never looks for a library.

A library is loaded into this process only after a child process has loaded it and run
quatspec._selftest (its qs_batch_fingerprint() is this package's FINGERPRINT; loading it
leaves subnormals alone, as a library linked with -ffast-math does not; subnormals and
NaN go through a kernel; q (x) q* has an exactly zero vector part, as no contracted build
gives; every op agrees with the pure-NumPy code on a few rows).  The check runs in a
child because loading is what can switch the whole process to flush-to-zero.  Its verdict
is cached per library content in QUATSPEC_CACHE_DIR (default $XDG_CACHE_HOME/quatspec or
~/.cache/quatspec).  A rejected library gives a RuntimeWarning naming it and the reason.
"""

import ctypes
import hashlib
import json
import os
import subprocess
import sys
import warnings
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _catalog
from ._catalog import FINGERPRINT

# a standalone package generated without compiled kernels (python -m generator --spec)
# says LIBRARY = None: it never looks for a library
_HAS_LIBRARY = getattr(_catalog, "LIBRARY", "libquatspec.so") is not None

_UNSET = object()
_found = _UNSET  # (Backend, library or None) from the search, done once, on first use
_forced = _UNSET  # set by using()


@dataclass(frozen=True)
class Backend:
    """The path quatspec's functions take: ``name`` is "compiled" or "pure-numpy",
    ``library`` the path of the C library in use (or None), ``reason`` a sentence."""

    name: str
    library: str | None
    reason: str


def _pure_forced():
    return os.environ.get("QUATSPEC_PURE_NUMPY", "") not in ("", "0")


def _candidates():
    env = os.environ.get("QUATSPEC_LIBRARY")
    if env:
        return [Path(env)], True
    here = Path(__file__).resolve().parent
    return [here / "libquatspec.so", here.parent.parent.parent / "build" / "c" / "libquatspec.so"], False


def _open(path):
    """(library, None) if ``path`` loads and holds this package's batch kernels, else
    (None, why not).  Loads into this process: only for libraries already checked."""
    try:
        lib = ctypes.CDLL(str(path))
    except OSError as exc:
        return None, f"it does not load ({exc})"
    try:
        fp = lib.qs_batch_fingerprint
    except AttributeError:
        return None, "it has no qs_batch_fingerprint(): not a quatspec batch library"
    fp.restype = ctypes.c_char_p
    fp.argtypes = []
    got = fp().decode(errors="replace")
    if got != FINGERPRINT:
        return None, f"it was built from another spec (fingerprint {got}, this package has {FINGERPRINT}); rebuild it"
    return lib, None


def load(path):
    """The library at ``path`` if it holds this package's batch kernels, else None.

    No self-test: for checkers that judge the library themselves (conformance, tests)."""
    return _open(path)[0]


def _cache_dir():
    if os.environ.get("QUATSPEC_CACHE_DIR"):
        return Path(os.environ["QUATSPEC_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "quatspec"


def _cache_key(path):
    h = hashlib.sha256(Path(path).read_bytes())
    here = Path(__file__).resolve().parent
    for name in ("_native.py", "_selftest.py"):  # a changed check invalidates old verdicts
        try:
            h.update((here / name).read_bytes())
        except OSError:  # e.g. a zipped install: the fingerprint and Python version still count
            h.update(name.encode())
    h.update(f"{FINGERPRINT} {sys.version}".encode())
    return h.hexdigest()[:32]


def _run_selftest(path):
    """(passed, reason) from quatspec._selftest run on ``path`` in a child process."""
    package_parent = str(Path(__file__).resolve().parent.parent)
    code = (
        "import sys; sys.path.insert(0, sys.argv[1]); from quatspec._selftest import main; sys.exit(main(sys.argv[2]))"
    )
    # the child picks each path with using(), so it never searches; the switches would only
    # get in the way (QUATSPEC_PURE_NUMPY overrides using())
    env = {k: v for k, v in os.environ.items() if k not in ("QUATSPEC_LIBRARY", "QUATSPEC_PURE_NUMPY")}
    try:
        res = subprocess.run(
            [sys.executable, "-c", code, package_parent, str(path)],
            env=env,
            capture_output=True,
            text=True,
            timeout=300,
        )
    except (OSError, subprocess.SubprocessError) as exc:
        return False, f"its self-test could not run in a child process ({sys.executable!r}: {exc})"
    lines = res.stdout.strip().splitlines()
    try:
        verdict = json.loads(lines[-1])
        return bool(verdict["passed"]), str(verdict["reason"])
    except (IndexError, ValueError, KeyError, TypeError):
        tail = (res.stderr or res.stdout).strip().splitlines()[-3:]
        return False, f"its self-test crashed (exit status {res.returncode}): {' / '.join(tail)}"


def check(path):
    """(passed, reason): the self-test verdict for the library at ``path``, cached."""
    try:
        key = _cache_key(path)
    except OSError as exc:
        return False, f"it cannot be read ({exc})"
    cached = _cache_dir() / f"selftest-{key}.json"
    try:
        verdict = json.loads(cached.read_text())
        return bool(verdict["passed"]), str(verdict["reason"])
    except (OSError, ValueError, KeyError, TypeError):
        pass
    passed, reason = _run_selftest(path)
    try:
        cached.parent.mkdir(parents=True, exist_ok=True)
        tmp = cached.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(json.dumps({"passed": passed, "reason": reason, "library": str(path)}))
        os.replace(tmp, cached)
    except OSError:
        pass  # an unwritable cache only costs a child process per import
    return passed, reason


def _search():
    if not _HAS_LIBRARY:
        return Backend("pure-numpy", None, "this package has no compiled library: its NumPy kernels run"), None
    paths, explicit = _candidates()
    looked = []
    for path in paths:
        where = f"{path} (QUATSPEC_LIBRARY)" if explicit else str(path)
        if not path.is_file():
            if explicit:
                warnings.warn(f"quatspec: {where}: no such file; using pure NumPy", RuntimeWarning, stacklevel=2)
                return Backend("pure-numpy", None, f"QUATSPEC_LIBRARY={path} does not exist"), None
            looked.append(str(path))
            continue
        passed, reason = check(path)
        lib, why = _open(path) if passed else (None, reason)
        if lib is not None:
            return Backend("compiled", str(path), f"C batch kernels of {path}: {reason}"), lib
        warnings.warn(f"quatspec: not using {where}: {why}; using pure NumPy", RuntimeWarning, stacklevel=2)
        return Backend("pure-numpy", None, f"{where} was rejected: {why}"), None
    return Backend("pure-numpy", None, f"no compiled library found (looked for {', '.join(looked)})"), None


def _state():
    global _found
    if _found is _UNSET:
        _found = _search()
    return _found


def library():
    """The batch library in use, or None (pure NumPy)."""
    if _pure_forced():
        return None
    if _forced is not _UNSET:
        return _forced
    return _state()[1]


def backend():
    """Which path quatspec's functions take in this process, and why (a Backend)."""
    if _pure_forced():
        return Backend("pure-numpy", None, "QUATSPEC_PURE_NUMPY is set")
    if _forced is not _UNSET:
        if _forced is None:
            return Backend("pure-numpy", None, "forced by quatspec._native.using(None)")
        return Backend("compiled", getattr(_forced, "_name", None), "forced by quatspec._native.using()")
    return _state()[0]


@contextmanager
def using(lib):
    """Within the block, use ``lib`` (a load() result, or None for pure NumPy)."""
    global _forced
    old, _forced = _forced, lib
    try:
        yield
    finally:
        _forced = old


def _kernel(lib, name, nargs):
    fn = getattr(lib, name)
    if fn.argtypes is None:
        fn.restype = None
        fn.argtypes = [ctypes.c_size_t] + [ctypes.c_void_p] * nargs
    return fn


COPY_BLOCK = 8192  # rows per copy of an input C cannot read in place: the copies stay small


def _readable(a):
    """True if C can read ``a`` in place: native float64, aligned, C-contiguous."""
    return a.dtype == np.float64 and a.dtype.isnative and a.flags.aligned and a.flags.c_contiguous


def run(lib, name, batch, args, outs):
    """``name`` over the broadcast batch: ``args`` = ((array, trailing shape), ...) as
    checked by prepare, ``outs`` the trailing shapes of the results, in order.

    Each input is flattened to (n,) + trailing shape the way the pure path flattens it (a
    view wherever NumPy can make one, so one q broadcast against 10^7 vectors is never
    copied 10^7 times).  Inputs C can read in place are passed as they are; any other
    (broadcast, strided, unaligned or non-native byte order) is copied COPY_BLOCK rows at
    a time, the kernel running block by block: a broadcast single row is copied once.
    """
    n = 1
    for k in batch:
        n *= k
    flat = [np.broadcast_to(a, batch + t).reshape((n,) + t) for a, t in args]
    res = [np.empty((n,) + tuple(s)) for s in outs]
    fn = _kernel(lib, name, len(flat) + len(res))
    out_ptrs = [r.ctypes.data for r in res]
    if all(_readable(a) for a in flat):
        if n:
            fn(n, *[a.ctypes.data for a in flat], *out_ptrs)
    else:
        # a row repeated along the batch (stride 0) is copied once, COPY_BLOCK times over
        repeated = [
            np.ascontiguousarray(a[: min(n, COPY_BLOCK)], dtype=np.float64) if a.strides[0] == 0 else None for a in flat
        ]
        row_bytes = [r.itemsize * int(np.prod(r.shape[1:], dtype=int)) for r in res]
        for i in range(0, n, COPY_BLOCK):
            m = min(COPY_BLOCK, n - i)
            keep = []
            for a, rep in zip(flat, repeated):
                if rep is not None:
                    keep.append(rep)
                elif _readable(a):
                    keep.append(a[i : i + m])
                else:
                    keep.append(np.require(a[i : i + m], np.float64, ["C_CONTIGUOUS", "ALIGNED"]))
            fn(m, *[a.ctypes.data for a in keep], *[p + i * b for p, b in zip(out_ptrs, row_bytes)])
    res = [r.reshape(batch + r.shape[1:]) for r in res]
    res = [r[()] if r.ndim == 0 else r for r in res]
    return res[0] if len(res) == 1 else tuple(res)
