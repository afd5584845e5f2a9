"""quatspec._native: the optional compiled path (hand-written runtime, copied into the package).

When the C target's shared library (generated/c/quatspec.c
and quatspec_batch.c, built by `make build`) is found, every generated function runs its
qs_<op>_batch kernel through ctypes instead of the NumPy expressions: same lowered
program, one C loop instead of one ufunc per operation.  Inputs are broadcast and made
contiguous float64 first.  Without the library the pure-NumPy code runs.

Where the library is looked for, first match wins:
  QUATSPEC_LIBRARY      the path of a libquatspec.so (only that one is tried)
  <package>/libquatspec.so, then <repository>/build/c/libquatspec.so
A library is used only if its qs_batch_fingerprint() is this package's FINGERPRINT (the
same spec and lowering).  QUATSPEC_PURE_NUMPY=1 forces the NumPy code at any time.
"""

import ctypes
import os
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from ._catalog import FINGERPRINT

_UNSET = object()
_found = _UNSET  # the library found by the search, or None; searched once, on first use
_forced = _UNSET  # set by using()


def _candidates():
    env = os.environ.get("QUATSPEC_LIBRARY")
    if env:
        return [Path(env)]
    here = Path(__file__).resolve().parent
    return [here / "libquatspec.so", here.parent.parent.parent / "build" / "c" / "libquatspec.so"]


def load(path):
    """The library at ``path`` if it holds this package's batch kernels, else None."""
    try:
        lib = ctypes.CDLL(str(path))
        fp = lib.qs_batch_fingerprint
    except (OSError, AttributeError):
        return None
    fp.restype = ctypes.c_char_p
    fp.argtypes = []
    return lib if fp() == FINGERPRINT.encode() else None


def library():
    """The batch library in use, or None (pure NumPy)."""
    global _found
    if os.environ.get("QUATSPEC_PURE_NUMPY", "") not in ("", "0"):
        return None
    if _forced is not _UNSET:
        return _forced
    if _found is _UNSET:
        _found = None
        for path in _candidates():
            if path.is_file():
                _found = load(path)
                if _found is not None:
                    break
    return _found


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


def run(lib, name, batch, args, outs):
    """``name`` over the broadcast batch: ``args`` = ((array, trailing shape), ...) as
    checked by prepare, ``outs`` the trailing shapes of the results, in order."""
    n = 1
    for k in batch:
        n *= k
    ins = [np.ascontiguousarray(np.broadcast_to(a, batch + t)) for a, t in args]
    res = [np.empty(batch + tuple(s)) for s in outs]
    fn = _kernel(lib, name, len(ins) + len(res))
    fn(n, *[a.ctypes.data for a in ins], *[r.ctypes.data for r in res])
    res = [r[()] if r.ndim == 0 else r for r in res]
    return res[0] if len(res) == 1 else tuple(res)
