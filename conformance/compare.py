"""How far a result is from the spec, in units of eps = 2^-52 (one ulp of 1.0).

Errors are normwise: the largest absolute componentwise error divided by eps times the
scale of the expected result, which is its largest component (or the entry's own
``error_scale``, e.g. 2|q0||q1|/dt for omega_*, whose formula cancels).  The scale never
drops below the smallest normal double, so a subnormal result counts its spacing 2^-1074
as about one eps.  A non-finite expected value must be matched exactly (NaN by NaN, inf by
inf of the same sign); any mismatch there is an infinite error.
"""

from __future__ import annotations

import math

import mpmath

EPS = 2.0**-52
TINY = 2.0**-1022


def _finite(x) -> bool:
    return not (mpmath.isnan(x) or mpmath.isinf(x))


def _class(x):
    """nan, +inf, -inf or finite, for the double nearest to x (so 1e400 counts as inf)."""
    f = float(x)
    if math.isnan(f):
        return "nan"
    if math.isinf(f):
        return "+inf" if f > 0 else "-inf"
    return "finite"


def error_eps(got, expected, scale=None) -> float:
    """Normwise error of ``got`` (floats) against ``expected`` (mpf or float), in eps."""
    if len(got) != len(expected):
        raise ValueError(f"length mismatch: got {len(got)} values, expected {len(expected)}")
    worst = 0.0
    finite_exp = []
    for g, e in zip(got, expected):
        ge, ee = _class(mpmath.mpf(g)), _class(mpmath.mpf(e))
        if ee != "finite" or ge != "finite":
            if ge != ee:
                return math.inf
            continue
        finite_exp.append((mpmath.mpf(g), mpmath.mpf(e)))
    if not finite_exp:
        return 0.0
    if scale is None:
        scale = max(abs(e) for _, e in finite_exp)
    scale = max(mpmath.mpf(scale), TINY)
    for g, e in finite_exp:
        worst = max(worst, float(abs(g - e) / (scale * EPS)))
    return worst


def jacobian_scale(expected, value_scale, arg_values, custom=False):
    """Scale for d out / d arg: its largest entry, but at least |out| / max(|arg|, 1),
    the size a derivative has when out is known to |out| eps (e.g. d slerp/dt at q0 = q1 is
    log(q1 q0*), exactly tiny but only known to eps).  For entries with their own
    ``error_scale`` (omega_* in 1/dt) the argument's own size is used: scale / |arg|."""
    big = max((abs(mpmath.mpf(e)) for e in expected if _finite(mpmath.mpf(e))), default=mpmath.mpf(0))
    size = max((abs(mpmath.mpf(a)) for a in arg_values), default=mpmath.mpf(0))
    if value_scale is None or not _finite(size):
        return big
    if custom:
        return big if size == 0 else max(big, mpmath.mpf(value_scale) / size)
    return max(big, mpmath.mpf(value_scale) / max(size, 1))


def case_errors(op, inputs, expected, got, custom_scale=None):
    """Errors in eps of one case: {"value": e, "d_<arg>": e, ...}.

    ``expected`` and ``got`` are (outputs, jacobians) pairs of {name: flat list}; a
    Jacobian missing from ``got`` is left out of the result.  ``custom_scale`` is the
    entry's ``error_scale`` evaluated at the inputs (None for the default).
    """
    exp_out, exp_jac = expected
    got_out, got_jac = got
    names = [a.name for a in op.outputs]
    flat_exp = [x for n in names for x in exp_out[n]]
    flat_got = [x for n in names for x in got_out[n]]
    errors = {"value": error_eps(flat_got, flat_exp, custom_scale)}
    finite = [abs(mpmath.mpf(e)) for e in flat_exp if _finite(mpmath.mpf(e))]
    value_scale = custom_scale if custom_scale is not None else max(finite, default=mpmath.mpf(0))
    for a in op.inputs:
        key = f"d_{a.name}"
        if key not in got_jac or key not in exp_jac:
            continue
        v = inputs[a.name]
        arg_values = [v] if a.shape == () else list(v)
        scale = jacobian_scale(exp_jac[key], value_scale, arg_values, custom_scale is not None)
        errors[key] = error_eps(got_jac[key], exp_jac[key], scale)
    return errors
