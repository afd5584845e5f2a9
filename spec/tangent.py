"""The tangent space of SO(3): Lie Jacobians, retract and local (right perturbations).

Convention (spec.CONVENTIONS "tangent"): Exp(d) = from_rotvec(d), retract(q, d) = q (x) Exp(d),
local(q, p) = to_rotvec(q* (x) p), so local(q, retract(q, d)) = d for |d| < pi.  The right
Jacobian J_r(r) is the derivative that makes Exp(r + dr) = Exp(r) (x) Exp(J_r(r) dr) to first
order; the left one makes Exp(r + dr) = Exp(J_l(r) dr) (x) Exp(r); J_l(r) = J_r(-r) = J_r(r)^T.
Each is I + alpha [r]x + beta [r]x^2 with even coefficients (Sola et al., "A micro Lie theory",
eqs. 143-146), written once in ``_tangent_matrix``: series in |r|^2 below 1 (spec/series.py),
closed forms in theta = |r| and the unit axis u = r/theta above, so that neither the series
nor huge |r| over- or underflows.
"""

import sympy as sp

from .core import E1, M, Norm, Q, V, conj, dot, guard, hamilton, let, op, pow2_rescale, where
from .functions import exp_pure
from .rotation import to_rotvec
from .series import HALF_COT, ONE_MINUS_COS, T_MINUS_SIN, TANGENT_SERIES_BELOW, series


def skew(v):
    """[v]x, the matrix with [v]x w = v x w."""
    return sp.Matrix([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def _outer(a, b):
    return sp.Matrix(3, 3, [a[i] * b[j] for i in range(3) for j in range(3)])


def _tangent_matrix(r, near, far):
    """I + alpha [r]x + beta [r]x^2 for the even coefficients of one Lie Jacobian.

    ``near(x)`` gives (alpha, beta) as series in x = |r|^2, used for x < 1 (an underflowed
    x = 0 correctly picks it); ``far(theta)`` gives (alpha theta, beta theta^2), the
    coefficients of [u]x and [u]x^2 = u u^T - I for the unit axis u = r/theta, used above.
    [u]x^2 is written u u^T - I: equal to it as a function of r (|u| = 1 identically), so its
    derivatives are exact, and it stays bounded for |r| up to the double range.
    """
    r = let(r)
    x = let(dot(r, r))
    small = x < TANGENT_SERIES_BELOW
    # each side gets a safe argument, so that its values *and derivatives* stay finite where
    # the other side is taken (a derivative is a sum of products with where()'s zeros)
    r_near, x_near = let(guard(r, small, sp.zeros(3, 1))), let(guard(x, small, 0))
    r_far = let(guard(r, sp.Not(small), E1))
    theta = let(Norm(*r_far))
    u = let(r_far / theta)
    alpha, beta = near(x_near)
    alpha, beta = let(alpha), let(beta)
    alpha_u, beta_u = far(theta)
    alpha_u, beta_u = let(alpha_u), let(beta_u)
    eye = sp.eye(3)
    series_side = eye + alpha * skew(r_near) + beta * (_outer(r_near, r_near) - x_near * eye)
    closed_side = eye + alpha_u * skew(u) + beta_u * (_outer(u, u) - eye)
    return where(small, series_side, closed_side)


def _one_minus_cos_over_t(theta):
    h = theta / 2
    return 2 * sp.sin(h) ** 2 / theta  # (1 - cos t)/t without cancellation


def _jr_near(x):
    return -series(x, ONE_MINUS_COS), series(x, T_MINUS_SIN)


def _jr_far(theta):
    return -_one_minus_cos_over_t(theta), 1 - sp.sin(theta) / theta


def _jl_near(x):
    a, b = _jr_near(x)
    return -a, b


def _jl_far(theta):
    a, b = _jr_far(theta)
    return -a, b


def _half_cot_far(theta):
    h = theta / 2
    return 1 - h * sp.cos(h) / sp.sin(h)  # 1 - (t/2) cot(t/2) = beta t^2


def _jr_inv_near(x):
    return sp.Rational(1, 2), series(x, HALF_COT)


def _jr_inv_far(theta):
    return theta / 2, _half_cot_far(theta)


def _jl_inv_near(x):
    return -sp.Rational(1, 2), series(x, HALF_COT)


def _jl_inv_far(theta):
    return -theta / 2, _half_cot_far(theta)


JACOBIAN_SMOOTH = "none: smooth for every r (series below |r| = 1, exact at r = 0)"
INVERSE_SINGULAR = (
    "exact at r = 0 and smooth for |r| < 2 pi; singular at |r| = 2 pi k (k >= 1), where"
    " J is not invertible: entries grow like 1/(2 pi - |r|) (finite in doubles, 2 pi is not exact)"
)


@op(
    doc="Right Jacobian J_r(r) of Exp = from_rotvec (3x3, row-major): Exp(r + dr) = Exp(r) (x) Exp(J_r dr) to first order; J_r = I - (1 - cos t)/t^2 [r]x + (t - sin t)/t^3 [r]x^2, t = |r|.",
    eq=None,
    inputs={"r": V},
    outputs={"out": M},
    tol=4,
    singular=JACOBIAN_SMOOTH,
)
def right_jacobian(r):
    return _tangent_matrix(r, _jr_near, _jr_far)


@op(
    doc="Inverse right Jacobian J_r(r)^-1 (3x3, row-major): d to_rotvec(Exp(r) (x) Exp(dr))/d dr at dr = 0; = I + [r]x/2 + (1/t^2 - (1 + cos t)/(2 t sin t)) [r]x^2, t = |r|; series below |r| = 1, exact at r = 0.",
    eq=None,
    inputs={"r": V},
    outputs={"out": M},
    tol=4,
    singular=INVERSE_SINGULAR,
)
def right_jacobian_inverse(r):
    return _tangent_matrix(r, _jr_inv_near, _jr_inv_far)


@op(
    doc="Left Jacobian J_l(r) = J_r(-r) = J_r(r)^T (3x3, row-major): Exp(r + dr) = Exp(J_l dr) (x) Exp(r) to first order; exact at r = 0.",
    eq=None,
    inputs={"r": V},
    outputs={"out": M},
    tol=4,
    singular=JACOBIAN_SMOOTH,
)
def left_jacobian(r):
    return _tangent_matrix(r, _jl_near, _jl_far)


@op(
    doc="Inverse left Jacobian J_l(r)^-1 = J_r(r)^-T (3x3, row-major) = I - [r]x/2 + (1/t^2 - (1 + cos t)/(2 t sin t)) [r]x^2, t = |r|; exact at r = 0.",
    eq=None,
    inputs={"r": V},
    outputs={"out": M},
    tol=4,
    singular=INVERSE_SINGULAR,
)
def left_jacobian_inverse(r):
    return _tangent_matrix(r, _jl_inv_near, _jl_inv_far)


@op(
    doc="q (x) Exp(d), Exp = from_rotvec: q perturbed on the right by the body-frame rotation vector d (rad); keeps |q|, exact at d = 0.",
    eq="20",
    inputs={"q": Q, "d": V},
    outputs={"out": Q},
    tol=4,
    singular="none: smooth everywhere (series for small |d|)",
)
def retract(q, d):
    return hamilton(q, exp_pure(d / 2))


@op(
    doc="Rotation vector to_rotvec(q* (x) p) taking q to p in q's body frame, |result| <= pi, the same for q, -q, p, -p (non-unit inputs act normalized); local(q, retract(q, d)) = d for |d| < pi.",
    eq="11",
    inputs={"q": Q, "p": Q},
    outputs={"out": V},
    tol=8,
    singular="flips to -r across 180 deg (w of q* (x) p = 0); q or p = 0 gives 0 (errors against 2 rad: q* (x) p cancels for nearby rotations, the result is scale-free)",
    error_scale=lambda q, p: sp.Integer(2),
)
def local(q, p):
    # scale-free: each input brought near norm 1 by an exact power of two first, so that the
    # product and its derivatives neither under- nor overflow for |q|, |p| near 1e+-300
    q = let(pow2_rescale(list(q)) * q)
    p = let(pow2_rescale(list(p)) * p)
    return to_rotvec(let(hamilton(conj(q), p)))
