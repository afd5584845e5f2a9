"""The tangent space of SO(3): Lie Jacobians, retract and local (right perturbations).

Convention (spec.CONVENTIONS "tangent"): Exp(d) = from_rotvec(d), retract(q, d) = q (x) Exp(d),
local(q, p) = to_rotvec(q* (x) p), so local(q, retract(q, d)) = d for |d| < pi.  The right
Jacobian J_r(r) is the derivative that makes Exp(r + dr) = Exp(r) (x) Exp(J_r(r) dr) to first
order; the left one makes Exp(r + dr) = Exp(J_l(r) dr) (x) Exp(r); J_l(r) = J_r(-r) = J_r(r)^T.
Each is I + alpha [r]x + beta [r]x^2 with even coefficients (Sola et al., "A micro Lie theory",
eqs. 143-146), written once in ``_tangent_matrix``: series in |r|^2 below 1, closed forms in
theta = |r| and the unit axis u = r/theta above, so that neither the series nor huge |r|
over- or underflows.  The coefficients are even functions of theta with a removable
singularity at 0, (1 - cos t)/t^2, (t - sin t)/t^3 and (1 - (t/2) cot(t/2))/t^2, each a power
series in x = theta^2 whose length follows from the format (spec.functions.series); above
x = 1 the closed forms cancel by at most a factor ~12 (at theta = 1), about one eps against
the unit-size Jacobian entries.
"""

from math import factorial

import sympy as sp

from . import relabeling
from .functions import exp_pure, horner, near_sign_change, series
from .lie import log_unit
from .registry import M, Q, V, op
from .rotation import to_rotvec
from .vocabulary import E1, Norm, conj, dot, guard, hamilton, let, magnitude, pow2_rescale, where

# x = |r|^2 below this uses the series (|r| < 1 rad)
TANGENT_SERIES_BELOW = sp.Integer(1)


def _one_minus_cos_coeff(k):  # (1 - cos t)/t^2 = sum_k (-x)^k / (2k+2)!
    return sp.Rational((-1) ** k, factorial(2 * k + 2))


def _t_minus_sin_coeff(k):  # (t - sin t)/t^3 = sum_k (-x)^k / (2k+3)!
    return sp.Rational((-1) ** k, factorial(2 * k + 3))


def _half_cot_coeff(k):  # (1 - (t/2) cot(t/2))/t^2 = sum_{n>=1} |B_2n| x^(n-1) / (2n)!, t < 2 pi
    return abs(sp.bernoulli(2 * k + 2)) / factorial(2 * k + 2)


def _series(x, coeff):
    return horner(x, series(coeff, TANGENT_SERIES_BELOW))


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
    theta = let(magnitude(*r_far))
    u = let(r_far / theta)
    alpha, beta = near(x_near)
    alpha, beta = let(alpha), let(beta)
    alpha_u, beta_u = far(theta)
    alpha_u, beta_u = let(alpha_u), let(beta_u)
    eye = sp.eye(3)
    series_side = eye + alpha * skew(r_near) + beta * (_outer(r_near, r_near) - x_near * eye)
    closed_side = eye + alpha_u * skew(u) + beta_u * (_outer(u, u) - eye)
    return where(small, series_side, closed_side, why="|r| < 1: series in |r|^2, exact at r = 0")


def _one_minus_cos_over_t(theta):
    h = theta / 2
    return 2 * sp.sin(h) ** 2 / theta  # (1 - cos t)/t without cancellation


def _jr_near(x):
    return -_series(x, _one_minus_cos_coeff), _series(x, _t_minus_sin_coeff)


def _jr_far(theta):
    return -_one_minus_cos_over_t(theta), 1 - sp.sin(theta) / theta


def _half_cot_far(theta):
    h = theta / 2
    return 1 - h * sp.cos(h) / sp.sin(h)  # 1 - (t/2) cot(t/2) = beta t^2


def _jr_inv_near(x):
    return sp.Rational(1, 2), _series(x, _half_cot_coeff)


def _jr_inv_far(theta):
    return theta / 2, _half_cot_far(theta)


def _jacobian_conditioning(r):
    """J_r, J_l: their values are bounded in the angle theta = |r| (a rounded hypot, known to
    theta eps), their Jacobians are not: the sin and cos of theta in dJ/dr move by theta eps
    against entries of size ~1/theta, measured theta/2 eps for theta from 10 to 1e5."""
    return Norm(*r) / 2


def _inverse_conditioning(r):
    """J^-1 = I +- [r]x/2 + b(theta) (u u^T - I), b = 1 - h cot h, h = theta/2: a rounding of
    theta by theta eps moves b by theta b'(theta) eps = h (h / sin^2 h - cot h) eps, against
    entries of size max(1, h, |b|) (unbounded towards theta = 2 pi; measured within 1 eps of
    this at theta = 3 and 5).  Evaluated at max(theta, 1): it grows with theta, and its
    closed form cancels below 1 (where the series is used)."""
    h = sp.Max(Norm(*r), 1) / 2
    b = 1 - h * sp.cos(h) / sp.sin(h)
    return sp.Abs(h * (h / sp.sin(h) ** 2 - sp.cos(h) / sp.sin(h))) / sp.Max(1, h, sp.Abs(b))


JACOBIAN_SMOOTH = "none: smooth for every r (series below |r| = 1, exact at r = 0)"
INVERSE_SINGULAR = (
    "exact at r = 0 and smooth for |r| < 2 pi; singular at |r| = 2 pi k (k >= 1), where"
    " J is not invertible: entries grow like 1/(2 pi - |r|) (finite in doubles, 2 pi is not exact)"
)


@op(
    doc="Right Jacobian J_r(r) of Exp = from_rotvec (3x3, row-major): Exp(r + dr) = Exp(r) (x) Exp(J_r dr) to first order; J_r = I - (1 - cos t)/t^2 [r]x + (t - sin t)/t^3 [r]x^2, t = |r|.",
    eq=None,
    formula=r"J_r(\mathbf r) = I - \frac{1 - \cos\theta}{\theta^2}[\mathbf r]_\times + \frac{\theta - \sin\theta}{\theta^3}[\mathbf r]_\times^2, \quad \theta = \|\mathbf r\|",
    inputs={"r": V},
    outputs={"out": M},
    tol=4,
    singular=JACOBIAN_SMOOTH,
    conditioning=_jacobian_conditioning,
)
def right_jacobian(r):
    return _tangent_matrix(r, _jr_near, _jr_far)


@op(
    doc="Inverse right Jacobian J_r(r)^-1 (3x3, row-major): d to_rotvec(Exp(r) (x) Exp(dr))/d dr at dr = 0; = I + [r]x/2 + (1/t^2 - (1 + cos t)/(2 t sin t)) [r]x^2, t = |r|; series below |r| = 1, exact at r = 0.",
    eq=None,
    formula=r"J_r^{-1}(\mathbf r) = I + \tfrac12[\mathbf r]_\times + \left(\frac{1}{\theta^2} - \frac{1 + \cos\theta}{2\theta\sin\theta}\right)[\mathbf r]_\times^2, \quad \theta = \|\mathbf r\|",
    inputs={"r": V},
    outputs={"out": M},
    tol=4,
    singular=INVERSE_SINGULAR,
    conditioning=_inverse_conditioning,
)
def right_jacobian_inverse(r):
    return _tangent_matrix(r, _jr_inv_near, _jr_inv_far)


# J_l(r) = J_r(r)^T and J_l(r)^-1 = J_r(r)^-T: the right ones with their entries transposed
# (spec.relabeling), so each pair is one program
TRANSPOSED = tuple((3 * (i % 3) + i // 3, 1) for i in range(9))

relabeling.register(
    relabeling.Relabeling("right_jacobian", outputs=(("out", TRANSPOSED),)),
    name="left_jacobian",
    doc="Left Jacobian J_l(r) = J_r(-r) = J_r(r)^T (3x3, row-major): Exp(r + dr) = Exp(J_l dr) (x) Exp(r) to first order; exact at r = 0.",
    eq=None,
    formula=r"J_l(\mathbf r) = J_r(-\mathbf r) = I + \frac{1 - \cos\theta}{\theta^2}[\mathbf r]_\times + \frac{\theta - \sin\theta}{\theta^3}[\mathbf r]_\times^2, \quad \theta = \|\mathbf r\|",
    tol=4,
    singular=JACOBIAN_SMOOTH,
    conditioning=_jacobian_conditioning,
)
relabeling.register(
    relabeling.Relabeling("right_jacobian_inverse", outputs=(("out", TRANSPOSED),)),
    name="left_jacobian_inverse",
    doc="Inverse left Jacobian J_l(r)^-1 = J_r(r)^-T (3x3, row-major) = I - [r]x/2 + (1/t^2 - (1 + cos t)/(2 t sin t)) [r]x^2, t = |r|; exact at r = 0.",
    eq=None,
    formula=r"J_l^{-1}(\mathbf r) = I - \tfrac12[\mathbf r]_\times + \left(\frac{1}{\theta^2} - \frac{1 + \cos\theta}{2\theta\sin\theta}\right)[\mathbf r]_\times^2, \quad \theta = \|\mathbf r\|",
    tol=4,
    singular=INVERSE_SINGULAR,
    conditioning=_inverse_conditioning,
)


@op(
    doc="q (x) Exp(d), Exp = from_rotvec: q perturbed on the right by the body-frame rotation vector d (rad); keeps |q|, exact at d = 0.",
    eq="20",
    formula=r"\mathrm{out} = \mathbf q \otimes \operatorname{Exp}(\mathbf d), \quad \operatorname{Exp}(\mathbf d) = \left(\cos\tfrac{\|\mathbf d\|}{2},\ \tfrac{\mathbf d}{\|\mathbf d\|}\sin\tfrac{\|\mathbf d\|}{2}\right)",
    inputs={"q": Q, "d": V},
    outputs={"out": Q},
    represents={"out": "unit-quaternion"},
    tol=4,
    singular="none: smooth everywhere (series for small |d|)",
    # the rotation angle |d|/2 is known to its own size in eps (|d| is a rounded hypot)
    conditioning=lambda q, d: Norm(*d) / 2,
    tangent_jacobians=True,
)
def retract(q, d):
    return hamilton(q, exp_pure(d / 2))


@op(
    doc="Rotation vector to_rotvec(q* (x) p) taking q to p in q's body frame, |result| <= pi, the same for q, -q, p, -p (non-unit inputs act normalized); local(q, retract(q, d)) = d for |d| < pi.",
    eq="11",
    formula=r"\mathrm{out} = 2\operatorname{atan2}(\|\vec r\|, |r_w|)\,\frac{\sigma\,\vec r}{\|\vec r\|}, \quad \mathbf r = \hat{\mathbf q}^* \otimes \hat{\mathbf p},\ \sigma = \operatorname{sign}(r_w),\ \operatorname{sign}(0) = 1",
    inputs={"q": Q, "p": Q},
    outputs={"out": V},
    represents={"out": "rotvec"},
    tol=8,
    singular="flips to -r across 180 deg (w of q* (x) p = 0); q or p = 0 gives 0 (errors against 2 rad: q* (x) p cancels for nearby rotations, the result is scale-free)",
    error_scale=lambda q, p: sp.Integer(2),
    # the jump is where q . p (the w of q* (x) p) changes sign: within rounding of it, the
    # side is decided by the format's rounding (float32 at 180 deg - 1e-9), as for
    # attitude_error_rotvec, which is the same function of (q_ref, q)
    rounding_decided=lambda x, eps: near_sign_change(x["q"], x["p"], 64 * eps),
    tangent_jacobians=True,
    tangent_form=lambda q, p: _local_tangent(q, p),
)
def local(q, p):
    # scale-free: each input brought near norm 1 by an exact power of two first, so that the
    # product and its derivatives neither under- nor overflow for |q|, |p| near 1e+-300
    q = let(pow2_rescale(list(q)) * q)
    p = let(pow2_rescale(list(p)) * p)
    return to_rotvec(let(hamilton(conj(q), p)))


def _local_tangent(q, p):
    """local(q, p) = 2h = to_rotvec(q* (x) p) for unit q, p, with d/d d_p = J_r^-1(2h) and
    d/d d_q = -J_r^-1(2h)^T = -J_l^-1(2h) (Sola et al., eqs. 146 and the chain rule of
    Log(Exp(-d) (x) X)), spec.lie.log_unit."""
    h, J = log_unit(let(hamilton(conj(q), p)))
    Jp = J.matrix()
    return 2 * h, -Jp.T, Jp
