"""Spherical linear interpolation (seed section 7)."""

import math

import sympy as sp

from .functions import near_sign_change, power_coefficients_of_squares, power_general
from .lie import exp_half, log_unit
from .registry import Q, S, op
from .vocabulary import Norm, all_zero, conj, current_build, dot, hamilton, let, waist, where


def _slerp(q0, q1, t):
    # a waist: the derivatives of r^t are taken with respect to r's 4 components and t,
    # and composed with dr/dq0, dr/dq1 at the end
    r = waist(hamilton(q1, conj(q0)))
    return hamilton(power_general(r, t), q0)


def _near_antipodal(x):
    """q1 (x) q0* (in doubles) near the negative real axis, not on it: the Jacobian contains
    log(q1 (x) q0*), whose axis is known only to about eps |r| / |Im r| (the rounding of the
    product), beyond half the 16 eps tolerance where |Im r| < |r| / 8."""
    (a, b, c, d), (w, x1, y, z) = x["q1"], x["q0"]
    r = [
        a * w + b * x1 + c * y + d * z,
        b * w - a * x1 - c * z + d * y,
        c * w - a * y - d * x1 + b * z,
        d * w - a * z - b * y + c * x1,
    ]
    im = math.hypot(*r[1:])
    return r[0] < 0 and 0 < im < math.hypot(*r) / 8


def _conditioning(q0, q1, t):
    """|t| |log r| (as power) plus the rounding of r = q1 (x) q0* itself: its vector part
    is known to about eps |r|, so the axis of log r to eps |r| / |Im r|, which moves the
    result by |sin(t angle)| times that (unbounded near the negative real axis, where the
    rounding alone decides the axis; exactly on it, Im r = 0 is exact and the spec's
    documented branch is taken)."""
    r = hamilton(q1, conj(q0))
    vr, nr = Norm(r[1], r[2], r[3]), Norm(*r)
    angle = sp.atan2(vr, r[0])
    axis = where(all_zero(r[1], r[2], r[3]), 0, sp.Abs(sp.sin(t * angle)) * nr / vr)
    return sp.Abs(t) * Norm(sp.log(nr), angle) + axis


@op(
    doc="Literal seed slerp (q1 (x) q0*)^t (x) q0: no sign flip, so q1 ~ -q0 takes the long way; any real t.",
    eq="21",
    formula=r"\mathrm{out} = \left(\mathbf q_1 \otimes \mathbf q_0^*\right)^t \otimes \mathbf q_0",
    inputs={"q0": Q, "q1": Q, "t": S},
    outputs={"out": Q},
    represents={"out": "unit-quaternion"},
    input_roles={"t": "interpolation"},  # t outside [0, 1] extrapolates: tagged "t-outside"
    tol=16,
    singular="q1 (x) q0* on the negative real axis (q1 = -q0 exactly): rotates about x, as log does",
    conditioning=_conditioning,
    near_singular=_near_antipodal,
    discontinuous=lambda x: x["q1"] == [-c for c in x["q0"]],
)
def slerp(q0, q1, t):
    return _slerp(q0, q1, t)


@op(
    doc="Shortest-path slerp: docs/math.md eq. 21 with q1 replaced by -q1 when q0 . q1 < 0; any real t.",
    eq="21",
    formula=r"\mathrm{out} = \left(\mathbf q_1' \otimes \mathbf q_0^*\right)^t \otimes \mathbf q_0, \quad \mathbf q_1' = -\mathbf q_1 \ \text{if}\ \mathbf q_0 \cdot \mathbf q_1 < 0,\ \text{else}\ \mathbf q_1",
    inputs={"q0": Q, "q1": Q, "t": S},
    outputs={"out": Q},
    represents={"out": "unit-quaternion"},
    input_roles={"t": "interpolation"},  # t outside [0, 1] extrapolates: tagged "t-outside"
    tol=16,
    singular="switches branch (Jacobian jumps) where q0 . q1 changes sign",
    conditioning=lambda q0, q1, t: _conditioning(q0, where(dot(q0, q1) < 0, -q1, q1), t),
    rounding_decided=lambda x, eps: near_sign_change(x["q0"], x["q1"], 64 * eps),
    tangent_jacobians=True,
    tangent_form=lambda q0, q1, t: _slerp_shortest_tangent(q0, q1, t),
)
def slerp_shortest(q0, q1, t):
    if current_build().range == "full":
        q1s = let(where(dot(q0, q1) < 0, -q1, q1, why="q1 in the other hemisphere: the short way"))
        return _slerp(q0, q1s, t)
    return _slerp_two_terms(q0, q1, t)


def _slerp_two_terms(q0, q1, t):
    """Shortest-path seed eq. 21 as a q0 + b q1' (the form Eigen and Shoemake write).

    r^t = |r|^t (cos t theta, k v) with k = sin(t theta)/|v|
    (spec.functions.power_coefficients_of_squares), and (0, v) (x) q0 = (r - w) (x) q0 = |q0|^2 q1' - w q0, since r (x) q0 = q1' |q0|^2.  So
    r^t (x) q0 = a q0 + b q1' with a = |r|^t (cos t theta - k w) and b = |r|^t k |q0|^2:
    two scalars instead of a second Hamilton product, and the Jacobians are rank-two updates
    (a, b are waists: each is differentiated once, not once per output).

    a and b see r = q1 (x) q0* only through w, |v|^2 and |r|^2, and each has a cheaper form
    than r itself: w = q0 . q1, |r|^2 = |q0|^2 |q1|^2, and |v|^2 = |q0|^2 |q1|^2 - w^2
    (Lagrange's identity) where that difference does not cancel, |v|^2 > |r|^2 / 4 (an angle
    theta above 30 deg: its rounding moves theta by under 2 eps there, and the result by
    under (1 + |t|) 2 eps, within the conditioning's |t| theta).  Nearer, the difference
    would lose eps / sin^2 theta of |v|^2, and an extrapolating t (whose result turns with
    t theta) would carry it, so |v|^2 is formed from the vector part of r, as before.

    The short way needs no second sign test and no flipped copy of q1: flipping q1 flips
    r, while a and b see r only through |w|, |v| and |r|.  So the hemisphere is the sign
    of w, |w| gives a and b, and q1' = -q1 is b -> -b.  With w >= 0 the angle is in
    [0, pi/2] and v = 0 off the series side would make r = 0: the form holds for every
    q0, q1 of the ordinary range, which never meets the negative real axis.

    The ordinary build only, whose inputs have |q|^2 in range: in the full build |q0|^2
    may overflow where r^t (x) q0 does not, and it keeps that form."""
    signed = waist(dot(q0, q1))  # the w of r = q1 (x) q0*
    other_side = signed < 0
    w = let(where(other_side, -signed, signed, why="q1 in the other hemisphere: the short way"))
    n0, n1 = waist(dot(q0, q0)), waist(dot(q1, q1))
    n2 = let(n0 * n1)
    lagrange = let(n2 - signed * signed)
    v = hamilton(q1, conj(q0))[1:, 0]
    large = lagrange > n2 / 4  # off the atan series side: v2 > n2/4 >= w^2/4
    v2 = waist(where(large, lagrange, dot(v, v), why="theta > 30 deg: Lagrange's identity"))
    mag, cos_part, k = power_coefficients_of_squares(w, v2, n2, t, large)
    a = waist(mag * (cos_part - k * w))
    b = waist(mag * k * n0)
    return a * q0 + where(other_side, -b, b) * q1


def _slerp_shortest_tangent(q0, q1, t):
    """slerp_shortest = q0 (x) Exp(t r), r = 2h = local(q0, q1) (the shortest sign), for unit
    q0, q1 (Sola et al., "A micro Lie theory": the chain rules of Exp, Log and the adjoint):
    d/d d_q1 = t J_r(t r) J_r^-1(r), d/d d_q0 = R(Exp(t r))^T - t J_r(t r) J_r^-1(r)^T and
    d/dt = J_r(t r) r = r.  All are matrices about the axis of h (spec.lie.AxisMatrix): the
    products are three scalars each, and only the two results are assembled."""
    h, Jinv = log_unit(let(hamilton(conj(q0), q1)))
    rho = sp.Matrix([let(t * x) for x in h])
    e, Jr, R, _ = exp_half(rho, let(t * t * Jinv.h2))
    y = hamilton(q0, e)
    Jr = Jr.along(h, t, Jinv.h2)
    d_q1 = (Jr @ Jinv).scaled(t)
    d_q0 = R.along(h, t, Jinv.h2).T - (Jr @ Jinv.T).scaled(t)
    return y, d_q0.matrix(), d_q1.matrix(), 2 * h
