"""Distances between rotations (seed section 8), acting on the normalized inputs.

All three are written in terms of e = q/|q| - p/|p| and f = q/|q| + p/|p|, formed without
cancellation, because with unit a, b at angle alpha in R^4: |e| = 2 sin(alpha/2),
|f| = 2 cos(alpha/2).  Then eq. 22 is min(|e|, |f|), eq. 23 is 2 atan2(min, max) and
eq. 24 is min(|e|, |f|)^2 / 2: none goes through arccos of a rounded dot product.
"""

import sympy as sp

from .functions import angle, near_sign_change
from .registry import Q, S, op
from .vocabulary import all_zero, dot, guard, let, magnitude, pow2_rescale, where


def _e_f(q, p):
    # every metric is invariant under scaling q and p separately: bring each near norm 1
    # with an exact power of two, so that a subnormal or 1e+-300 input keeps full precision
    # (|p| of a subnormal p is itself subnormal, known only to 2^-1074 absolute)
    q = let(pow2_rescale(list(q)) * q)
    p = let(pow2_rescale(list(p)) * p)
    nq, np_ = let(magnitude(*q)), let(magnitude(*p))
    d = let(q - p)
    s = let(q + p)
    # q^ - p^ = d/|q| - k p with k = (|q|^2 - |p|^2) / (|q||p|(|q|+|p|)); |q|^2 - |p|^2 is
    # formed as d . s so that nearby (or antipodal) inputs lose nothing to cancellation
    k = let(dot(d, s) / (nq * np_ * (nq + np_)))
    # that form cancels when |q| and |p| differ a lot; then normalizing first is exact enough
    alike = sp.And(nq < 2 * np_, np_ < 2 * nq)
    qh, ph = let(q / nq), let(p / np_)
    e = let(where(alike, d / nq - k * p, qh - ph, why="norms alike: no cancellation in the difference"))
    f = let(where(alike, s / nq + k * p, qh + ph))
    return e, f


def _safe_norm(x):
    zero = all_zero(*x)
    return let(where(zero, 0, magnitude(*guard(x, sp.Not(zero), sp.Matrix([1, 0, 0, 0]))), why="q = +-p exactly"))


def _on_ridge(x, eps=2.0**-52):
    """Within 4096 eps (relative; 1e-12 at double) of q . p = 0, where min(|e|, |f|)
    switches sides and the Jacobian jumps: which side is taken there is decided by rounding."""
    return near_sign_change(x["q"], x["p"], 4096 * eps, zero=True)


def _rounding_decided(x, eps):
    """At a precision of ``eps``, the side of q . p = 0 is decided by the rounding of the
    dot product (64 eps relative), unless it is exactly 0 (the spec's convention)."""
    return near_sign_change(x["q"], x["p"], 64 * eps)


DIST_SING = "kink (Jacobian undefined, 0 returned) where q = +-p; NaN if q or p is 0"


@op(
    doc="min(|q^ - p^|, |q^ + p^|) in [0, sqrt 2] for the normalized inputs q^, p^ (q and -q alike).",
    eq="22",
    formula=r"\mathrm{out} = \min\left(\|\hat{\mathbf q} - \hat{\mathbf p}\|,\ \|\hat{\mathbf q} + \hat{\mathbf p}\|\right)",
    inputs={"q": Q, "p": Q},
    outputs={"out": S},
    tol=8,
    singular=DIST_SING,
    near_singular=_on_ridge,
    rounding_decided=_rounding_decided,
    finite_domain={"values": ("q", "p")},
)
def distance_euclidean(q, p):
    e, f = _e_f(q, p)
    return where(dot(e, e) <= dot(f, f), _safe_norm(e), _safe_norm(f), why="nearer to p than to -p")


@op(
    doc="arccos|q^ . p^| in [0, pi/2] for the normalized inputs (half the rotation angle between them).",
    eq="23",
    formula=r"\mathrm{out} = \arccos|\hat{\mathbf q} \cdot \hat{\mathbf p}| = 2\operatorname{atan2}(a, b), \quad a, b = \min, \max\left(\|\hat{\mathbf q} - \hat{\mathbf p}\|,\ \|\hat{\mathbf q} + \hat{\mathbf p}\|\right)",
    inputs={"q": Q, "p": Q},
    outputs={"out": S},
    tol=8,
    singular=DIST_SING,
    near_singular=_on_ridge,
    rounding_decided=_rounding_decided,
    finite_domain={"values": ("q", "p")},
)
def distance_intrinsic(q, p):
    e, f = _e_f(q, p)
    ne, nf = _safe_norm(e), _safe_norm(f)
    return where(dot(e, e) <= dot(f, f), 2 * angle(ne, nf), 2 * angle(nf, ne), why="nearer to p than to -p")


@op(
    doc="1 - |q^ . p^| in [0, 1] for the normalized inputs, exact for nearby rotations.",
    eq="24",
    formula=r"\mathrm{out} = 1 - |\hat{\mathbf q} \cdot \hat{\mathbf p}| = a^2 / 2, \quad a = \min\left(\|\hat{\mathbf q} - \hat{\mathbf p}\|,\ \|\hat{\mathbf q} + \hat{\mathbf p}\|\right)",
    inputs={"q": Q, "p": Q},
    outputs={"out": S},
    tol=8,
    singular="kink where q^ . p^ = 0 (rotations 180 deg apart); NaN if q or p is 0",
    near_singular=_on_ridge,
    rounding_decided=_rounding_decided,
    finite_domain={"values": ("q", "p")},
)
def distance_inner(q, p):
    e, f = _e_f(q, p)
    ee, ff = let(dot(e, e)), let(dot(f, f))
    return where(ee <= ff, ee / 2, ff / 2, why="nearer to p than to -p")
