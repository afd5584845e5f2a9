"""quatspec._validate: input checking and output packing (hand-written runtime, copied into the package).

Shared by every generated function.

dtype policy: inputs may be any real numbers (Python numbers, integer or floating arrays,
lists); they are converted to float64 and every result is float64, float32 inputs included
(computed from their exact float64 values, so float32 in does not mean float32 accuracy out).  Booleans, complex,
strings and object arrays are rejected with TypeError; wrong trailing shapes, ragged lists
and shapes that do not broadcast raise ValueError, naming the operation and the argument.
"""

import numpy as np

from . import _native


def _describe(shape):
    return "a scalar" if shape == () else "shape (..., " + ", ".join(map(str, shape)) + ")"


def _as_float_array(op, name, value, shape):
    if isinstance(value, (str, bytes)):
        raise TypeError(
            f"{op}: argument {name!r} must be real numbers of {_describe(shape)}, got {type(value).__name__}"
        )
    try:
        arr = np.asarray(value)
    except ValueError as exc:  # ragged nested lists
        raise ValueError(f"{op}: argument {name!r} must be {_describe(shape)}, got a ragged sequence") from exc
    if arr.dtype.kind not in "iuf":
        what = {"b": "booleans", "c": "complex numbers", "O": "objects", "U": "strings", "S": "bytes"}.get(
            arr.dtype.kind, str(arr.dtype)
        )
        raise TypeError(f"{op}: argument {name!r} must be real numbers of {_describe(shape)}, got {what}")
    n = len(shape)
    if arr.shape[arr.ndim - n :] != shape or arr.ndim < n:
        raise ValueError(f"{op}: argument {name!r} must have {_describe(shape)}, got shape {arr.shape}")
    # the conversion rounds as IEEE does (float128 1e400 becomes inf, 1e-400 zero) and says
    # nothing: the functions never warn
    with np.errstate(all="ignore"):
        return arr.astype(np.float64, copy=False)


# scalar_first=False: a quaternion stored (x, y, z, w) is (w, x, y, z) = xyzw[TO_SCALAR_FIRST]
TO_SCALAR_FIRST = (3, 0, 1, 2)
TO_SCALAR_LAST = (1, 2, 3, 0)


def prepare(op, specs, scalar_first=True):
    """Checked float64 arrays for ``specs`` = ((name, value, trailing shape), ...), and
    the broadcast batch shape of their leading axes.  With ``scalar_first=False`` every
    quaternion (trailing shape (4,)) is read as (x, y, z, w) and returned scalar first."""
    if not isinstance(scalar_first, (bool, np.bool_)):
        raise TypeError(f"{op}: scalar_first must be True or False, got {scalar_first!r}")
    arrays = []
    batches = []
    for name, value, shape in specs:
        arr = _as_float_array(op, name, value, shape)
        if not scalar_first and shape == (4,):
            arr = arr[..., TO_SCALAR_FIRST]
        arrays.append(arr)
        batches.append(arr.shape[: arr.ndim - len(shape)])
    try:
        batch = np.broadcast_shapes(*batches)
    except ValueError:
        detail = ", ".join(f"{n}: {b}" for (n, _, _), b in zip(specs, batches))
        raise ValueError(f"{op}: leading (batch) shapes do not broadcast ({detail})") from None
    return tuple(arrays), batch


def scalar_last(results, layout):
    """The results of a call with scalar_first=False: each quaternion output, and each
    Jacobian's quaternion rows and columns, in (x, y, z, w) order.  ``layout`` has one
    (permutation of axis -2, permutation of axis -1) per result, None for an axis kept."""
    single = not isinstance(results, tuple)
    out = []
    for r, (second_last, last) in zip((results,) if single else results, layout):
        if last is not None:
            r = r[..., list(last)]
        if second_last is not None:
            r = r[..., list(second_last), :]
        out.append(r)
    return out[0] if single else tuple(out)


def pack(batch, shape, items):
    """An array of ``batch + shape`` filled row-major from the flat list ``items``."""
    out = np.empty(batch + tuple(shape))
    flat = out.reshape(batch + (-1,))
    for i, item in enumerate(items):
        flat[..., i] = item
    return out[()] if out.ndim == 0 else out


def relabel(x, components, shape):
    """``x`` (a block of arguments of trailing ``shape``) relabeled for a relabeling entry's
    base (spec.relabeling): flat component k of the result is ``sign * x``'s component
    ``index`` for ``(index, sign) = components[k]``; a sign change is exact."""
    if shape == ():
        return x if components[0][1] > 0 else -x
    batch = x.shape[: x.ndim - len(shape)]
    flat = x.reshape(batch + (-1,))
    return np.stack([flat[..., j] if sign > 0 else -flat[..., j] for j, sign in components], axis=-1).reshape(x.shape)


BLOCK = 8192  # elements per block: a block's temporaries stay in cache


def blocked(kernel, batch, args, native=None, outs=None, fallback=None):
    """``kernel(batch, *arrays)`` over the flattened batch in blocks of BLOCK elements,
    or the C batch kernel ``native`` (results of trailing shapes ``outs``) when the
    compiled library is in use (see quatspec._native).

    A kernel returns (results, ok): ``ok`` is True, or per element whether the entry's
    range checks passed; the elements that failed are computed again by ``fallback`` (the
    entry's full-range kernel, whose first results are the same outputs).  Every element
    goes through the same elementwise operations as in one call over the whole batch, so
    the results are the same bits; only the temporaries shrink from batch-sized arrays
    (memory-bound, page-faulted on every allocation) to cache-sized ones.  ``args`` =
    ((array, trailing shape), ...), already checked by prepare.
    """
    lib = _native.library() if native is not None else None
    if lib is not None:
        return _native.run(lib, native, batch, args, outs)
    n = 1
    for k in batch:
        n *= k
    flat = [np.broadcast_to(a, batch + t).reshape((n,) + t) for a, t in args]
    res = None
    for i in range(0, max(n, 1), BLOCK):
        m = min(BLOCK, n - i)
        part = [a[i : i + m] for a in flat]
        got, ok = kernel((m,), *part)
        if fallback is not None and ok is not True and not np.all(ok):
            bad = ~np.broadcast_to(ok, (m,))
            redo, _ = fallback(
                (int(np.count_nonzero(bad)),), *(np.broadcast_to(a, (m,) + a.shape[1:])[bad] for a in part)
            )
            for r, x in zip(got, redo):
                r[bad] = x
        if res is None:
            res = [np.empty((n,) + r.shape[1:]) for r in got]
        for o, r in zip(res, got):
            o[i : i + m] = r
    outs = [o.reshape(batch + o.shape[1:]) for o in res]
    outs = [o[()] if o.ndim == 0 else o for o in outs]
    return outs[0] if len(outs) == 1 else tuple(outs)
