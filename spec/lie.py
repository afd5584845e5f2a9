"""SO(3) identities in quaternion half-angle terms, for the stated tangent forms.

The tangent functions' Jacobians are, by the Lie-group identities (Sola et al., "A micro Lie
theory", eqs. 143-146 and the chain rules of its section on Jacobians), products of the
right Jacobian J_r, its inverse and rotation matrices, all about one axis.  Each is a matrix
of the form

    alpha I + beta [h]x + gamma h h^T

for a vector h along the axis; such matrices form an algebra ([h]x^2 = h h^T - |h|^2 I,
[h]x h h^T = 0), so their products and transposes are three scalars again (:class:`AxisMatrix`)
and only the final Jacobian is assembled into nine entries.  The scalars reuse the value's
own intermediates: for a unit quaternion q = (w, v) with w >= 0, n = |v|, the half angle
a = atan2(n, w) and the half rotation vector h = r/2 = (a/n) v:

    J_r^-1(r) = (a w/n) I + [h]x + ((1 - a w/n)/a^2) h h^T          (:func:`log_unit`)

and for the half rotation vector rho = r/2, phi = |rho|, k = sin(phi)/phi, c = cos(phi):

    Exp(r) = (c, k rho),  J_r(r) = k c I - k^2 [rho]x + ((1 - k c)/phi^2) rho rho^T
    R(Exp(r)) = (c^2 - k^2 phi^2) I + 2 c k [rho]x + 2 k^2 rho rho^T          (:func:`exp_half`)

Where the squared half angle is below a threshold the coefficients are their series'
leading terms; the threshold is where the first omitted term is below eps/1024 of the format
being built (:func:`leading_terms_below`), so the switch is exact to rounding in the values
and Jacobians.  Above it the closed forms' cancellation (1 - a w/n and 1 - k c, both of
order a^2) costs ~eps relative to a^2, and it multiplies h h^T (of size a^2): ~eps absolute
in a Jacobian of size 1.  These are for unit-quaternion inputs (what the tangent functions
document), and valid at the identity and tiny angles with no rescaling (|v|^2 may
underflow to 0: the series side is taken).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import sympy as sp

from .vocabulary import current_build, dot, guard, let, quat, where


def leading_terms_below(*omitted):
    """The largest power of two x such that each first omitted term c x^k of the series in
    use, given as pairs (c, k), is at most eps/1024 of the format being built (relative to
    the leading 1 of the series)."""
    eps = current_build().fmt.eps
    e = 0
    while any(sp.Rational(c) * sp.Rational(2) ** (e * k) > eps / 1024 for c, k in omitted):
        e -= 1
    return sp.Rational(2) ** e


@dataclass
class AxisMatrix:
    """alpha I + beta [h]x + gamma h h^T, with h2 = |h|^2: the algebra of the Jacobians and
    rotations about the axis of h (each coefficient a scalar expression)."""

    alpha: Any
    beta: Any
    gamma: Any
    h: sp.Matrix
    h2: Any

    def __matmul__(self, o: AxisMatrix) -> AxisMatrix:
        # [h]x [h]x = h h^T - h2 I; [h]x h h^T = h h^T [h]x = 0; (h h^T)^2 = h2 h h^T
        a1, b1, c1, a2, b2, c2 = self.alpha, self.beta, self.gamma, o.alpha, o.beta, o.gamma
        return AxisMatrix(
            let(a1 * a2 - b1 * b2 * self.h2),
            let(a1 * b2 + b1 * a2),
            let(a1 * c2 + c1 * a2 + b1 * b2 + c1 * c2 * self.h2),
            self.h,
            self.h2,
        )

    @property
    def T(self) -> AxisMatrix:
        return AxisMatrix(self.alpha, -self.beta, self.gamma, self.h, self.h2)

    def scaled(self, s) -> AxisMatrix:
        return AxisMatrix(let(s * self.alpha), let(s * self.beta), let(s * self.gamma), self.h, self.h2)

    def along(self, h, t, h2) -> AxisMatrix:
        """The same matrix over h, where this one's vector is t h (|h|^2 = h2)."""
        return AxisMatrix(self.alpha, let(self.beta * t), let(self.gamma * t * t), h, h2)

    def __sub__(self, o: AxisMatrix) -> AxisMatrix:
        return AxisMatrix(
            let(self.alpha - o.alpha), let(self.beta - o.beta), let(self.gamma - o.gamma), self.h, self.h2
        )

    def matrix(self) -> sp.Matrix:
        h = self.h
        gh = [let(self.gamma * x) for x in h]
        bh = [x if self.beta == 1 else let(self.beta * x) for x in h]

        def entry(i, j):
            if i == j:
                return self.alpha + gh[i] * h[i]
            k = 3 - i - j  # [h]x_ij = -eps_ijk h_k
            sign = -1 if (j - i) % 3 == 1 else 1
            return gh[min(i, j)] * h[max(i, j)] + sign * bh[k]

        return sp.Matrix(3, 3, entry)


def log_unit(q):
    """(h, J) for a unit quaternion q: h = to_rotvec(q)/2 (q and -q alike: the sign with
    w >= 0, as to_rotvec) and J = J_r^-1(2h) as an :class:`AxisMatrix` over h, so that
    to_rotvec(q (x) Exp(d)) = 2h + J d to first order.

    With w >= 0, n = |v| and the half angle a = atan2(n, w): h = (a/n) v, J_r^-1 = (a w/n) I
    + [h]x + ((1 - a w/n)/a^2) h h^T (Sola et al., eq. 146, with cot(a) = w/n).  Below
    n^2 = T: a/n = (1 - n^2/3)/w and a w/n = 1 - n^2/3 (atan(t)/t with t^2 = n^2/w^2 = n^2 to
    the order kept, for unit q), and the h h^T coefficient 1/3: its next terms, 2 n^4/15 and
    n^2/45 |h|^2, are below eps/1024 there."""
    w, v = q[0], sp.Matrix(q[1:])
    sign = let(where(w < 0, -1, 1, why="w < 0: -q, the same rotation"), "sign")
    ws = let(sign * w, "w_nonneg")
    n2 = let(dot(v, v), "v_norm2")
    small = n2 < leading_terms_below((sp.Rational(2, 15), 2), (sp.Rational(1, 45), 2))
    # series side: w near 1 (guarded: at 180 deg w = 0 and the other side is taken)
    g = let(1 - n2 / 3)
    ws_g = guard(ws, small, 1)
    # closed side: the half angle a = atan2(n, w) in [0, pi/2]
    n = let(sp.sqrt(guard(n2, sp.Not(small), 1)), "v_norm")
    a = let(sp.atan2(n, ws), "half_angle")
    a_n = let(a / n)
    diag_closed = let(ws * a_n)
    a_over_n = let(where(small, g / ws_g, a_n, why="small angle: series, exact at 0"))
    diag = let(where(small, g, diag_closed))
    gamma = let(where(small, sp.Rational(1, 3), (1 - diag_closed) / (a * a)))
    h = let(sign * a_over_n * v, "half_rotvec")
    return h, AxisMatrix(diag, sp.Integer(1), gamma, h, let(dot(h, h)))


def exp_half(rho, phi2=None):
    """(e, J, R, phi2) for the half rotation vector rho = r/2: e = Exp(r) = (c, k rho), with
    phi = |rho|, k = sin(phi)/phi, c = cos(phi); J = J_r(r) and R = R(e) as
    :class:`AxisMatrix` es over rho (Sola et al., eqs. 143-144, in half angles); phi2 = phi^2
    (given, or formed here).
    Below phi^2 = T: k = 1 - phi^2/6, c = 1 - phi^2/2, the rho rho^T coefficient of J_r 2/3
    (next terms phi^4/120, phi^4/24 and 2 phi^2/15 |rho|^2 below eps/1024)."""
    phi2 = let(dot(rho, rho)) if phi2 is None else phi2
    small = phi2 < leading_terms_below((sp.Rational(1, 120), 2), (sp.Rational(1, 24), 2), (sp.Rational(2, 15), 2))
    phi2_g = guard(phi2, sp.Not(small), 1)
    phi = let(sp.sqrt(phi2_g), "phi")
    k = let(where(small, 1 - phi2 / 6, sp.sin(phi) / phi, why="small angle: series, exact at 0"), "sinc_phi")
    c = let(where(small, 1 - phi2 / 2, sp.cos(phi)), "cos_phi")
    kc = let(k * c)
    gamma = let(where(small, sp.Rational(2, 3), (1 - kc) / phi2_g))
    k2 = let(k * k)
    e = quat(c, [let(k * x) for x in rho])
    J = AxisMatrix(kc, -k2, gamma, rho, phi2)
    R = AxisMatrix(let(c * c - k2 * phi2), let(2 * c * k), let(2 * k2), rho, phi2)
    return e, J, R, phi2
