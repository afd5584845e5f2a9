"""quatspec.casadi._support: argument promotion and result packing (hand-written runtime, copied into the package).

Shared by every generated function.

Kind policy: the first SX or MX argument decides the kind of every argument and of every
result (SX and MX cannot mix in one expression: mixing raises TypeError); with no symbolic
argument everything is DM.  Numbers, (nested) lists and NumPy arrays of real numbers are
converted through DM.  Shapes: scalars are 1x1, vectors n x 1 columns (a 1-D list or array
becomes a column), the rotation matrix 3x3 with R[i, j] = row i, column j.  Wrong shapes
raise ValueError and non-real inputs TypeError, naming the operation and the argument.
"""

import casadi as ca
import numpy as np

_SYMBOLIC = (ca.SX, ca.MX)


def _describe(dims):
    return "a scalar (1x1)" if dims == (1, 1) else f"{dims[0]}x{dims[1]}"


def _convert(op, name, value, dims, kind):
    if isinstance(value, kind):
        x = value
    elif isinstance(value, ca.DM):
        x = kind(value)
    elif isinstance(value, _SYMBOLIC):
        raise TypeError(f"{op}: argument {name!r} is {type(value).__name__}, cannot mix with {kind.__name__}")
    else:
        if isinstance(value, (str, bytes)):
            raise TypeError(
                f"{op}: argument {name!r} must be real numbers ({_describe(dims)}), got {type(value).__name__}"
            )
        try:
            arr = np.asarray(value)
        except ValueError as exc:  # ragged nested lists
            raise ValueError(f"{op}: argument {name!r} must be {_describe(dims)}, got a ragged sequence") from exc
        if arr.dtype.kind not in "iuf":
            what = {"b": "booleans", "c": "complex numbers", "O": "objects", "U": "strings"}.get(
                arr.dtype.kind, str(arr.dtype)
            )
            raise TypeError(f"{op}: argument {name!r} must be real numbers ({_describe(dims)}), got {what}")
        if arr.ndim > 2:
            raise ValueError(f"{op}: argument {name!r} must be {_describe(dims)}, got shape {arr.shape}")
        arr = arr.astype(np.float64).reshape(-1, 1) if arr.ndim < 2 else arr.astype(np.float64)
        x = kind(ca.DM(arr))
    if tuple(x.shape) != dims:
        raise ValueError(f"{op}: argument {name!r} must be {_describe(dims)}, got {x.shape[0]}x{x.shape[1]}")
    return x


def prepare(op, specs):
    """``specs`` = ((name, value, (rows, cols)), ...) -> (converted arguments, kind)."""
    kind = None
    first = None
    for name, value, _ in specs:
        if isinstance(value, _SYMBOLIC):
            if kind is None:
                kind, first = type(value), name
            elif not isinstance(value, kind):
                raise TypeError(
                    f"{op}: cannot mix SX and MX (argument {first!r} is {kind.__name__}, "
                    f"{name!r} is {type(value).__name__})"
                )
    kind = kind or ca.DM
    return tuple(_convert(op, name, value, dims, kind) for name, value, dims in specs), kind


DBL_MAX = float(np.finfo(np.float64).max)  # the generated code's name of the largest double


def not_nan(x):
    """x is not NaN (any finite value or +-inf): x <= max or x >= -max, the test of
    spec.vocabulary.not_nan, which only a NaN fails (CasADi has no NaN test of SX and MX)."""
    return ca.logic_or(ca.le(x, DBL_MAX), ca.ge(x, -DBL_MAX))


def norm(*xs):
    """Euclidean norm of 3 or 4 expressions, scaled by the largest |x| (no overflow or
    underflow of the squares), ~1.3 ulp.  Unlike nested hypot its CasADi derivatives
    x_i / norm are singular only where every x_i is zero (nested hypot gives 0/0 wherever
    an inner pair is zero); by homogeneity the scale's own derivative cancels.  Limits:
    derivatives overflow when the largest |x| is subnormal (< 2.2e-308), inf inputs give inf.
    """
    # In the normal range the plain sqrt of the sum of squares is the more accurate (about
    # 1 ulp, as hypot); the max-scaled form takes over only where the squares would under-
    # or overflow.  Both sides are finite everywhere (safe arguments), as the spec requires.
    n2 = 0.0
    for x in xs:
        n2 = n2 + x * x
    in_range = ca.logic_and(n2 > 2.0**-900, n2 < 2.0**900)
    plain = ca.sqrt(ca.if_else(in_range, n2, 1.0))
    m = ca.fabs(xs[0])
    for x in xs[1:]:
        m = ca.fmax(m, ca.fabs(x))
    m_safe = ca.if_else(ca.logic_and(m > 0, ca.logic_not(in_range)), m, 1.0)
    s = 0.0
    for x in xs:
        r = ca.if_else(in_range, 1.0, x / m_safe)
        s = s + r * r
    scaled = ca.if_else(m < float("inf"), m_safe * ca.sqrt(s), m)
    return ca.if_else(in_range, plain, scaled)


def call(name, args):
    """The results of the cached SX Function of ``name`` applied to MX ``args``.

    On MX arguments every operation is this one call node: an MX graph of a 40-step
    optimal-control problem holds 40 calls of one SX Function instead of 40 copies of its
    scalar expression graph, and CasADi derives the call's derivatives (any order) from the
    SX Function once, for all of them."""
    from . import function

    res = function(name, "SX").call(list(args))
    return res[0] if len(res) == 1 else tuple(res)


def pack(kind, dims, items):
    """A ``kind`` matrix of ``dims`` filled row-major from ``items`` (expressions or numbers)."""
    rows, cols = dims
    if cols == 1:
        m = ca.vertcat(*items)
    else:
        m = ca.vertcat(*[ca.horzcat(*items[i * cols : (i + 1) * cols]) for i in range(rows)])
    return m if isinstance(m, kind) else kind(m)


# scalar_first=False: a quaternion stored (x, y, z, w) is (w, x, y, z) = xyzw[TO_SCALAR_FIRST]
TO_SCALAR_FIRST = (3, 0, 1, 2)


def scalar_first_checked(op, scalar_first) -> bool:
    """``scalar_first`` as a bool; anything but True or False is a TypeError naming ``op``."""
    if not isinstance(scalar_first, (bool, np.bool_)):
        raise TypeError(f"{op}: scalar_first must be True or False, got {scalar_first!r}")
    return bool(scalar_first)


def scalar_first_args(args, quaternion):
    """``args`` with each quaternion (``quaternion[i]``) read as (x, y, z, w) and put scalar
    first, for ``scalar_first=False`` (an argument that is not 4 x 1 is left to ``prepare``,
    which names what it expected)."""
    out = []
    for v, is_q in zip(args, quaternion):
        if is_q:
            try:
                m = v if isinstance(v, (ca.SX, ca.MX, ca.DM)) else ca.DM(np.asarray(v, dtype=float))
            except (TypeError, ValueError, NotImplementedError, RuntimeError):
                m = None
            if m is not None and m.shape == (4, 1):
                v = ca.vertcat(*[m[i] for i in TO_SCALAR_FIRST])
        out.append(v)
    return out


def scalar_last(results, layout):
    """Results of a call with scalar_first=False: per result, (row permutation, column
    permutation) or None for each, putting quaternion components (x, y, z, w) last."""
    single = not isinstance(results, tuple)
    out = []
    for r, (rows, cols) in zip((results,) if single else results, layout):
        if rows is not None:
            r = r[list(rows), :]
        if cols is not None:
            r = r[:, list(cols)]
        out.append(r)
    return out[0] if single else tuple(out)
