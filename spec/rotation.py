"""Rotations of vectors and conversions to and from other rotation representations."""

import math

import mpmath
import sympy as sp

from .functions import angle as atan2_nonneg
from .functions import exp_pure, log_vector, scaled_vector
from .lie import exp_half, log_unit
from .registry import M, Q, S, V, op
from .vocabulary import (
    E1,
    Norm,
    all_zero,
    cross,
    dot,
    guard,
    im,
    let,
    magnitude,
    not_nan,
    pow2_rescale,
    quat,
    vec3,
    where,
)


@op(
    doc="Active rotation Im(q (x) (0, v) (x) q*) of v; for non-unit q this is |q|^2 R(q/|q|) v.",
    eq="15",
    formula=r"\mathrm{out} = \operatorname{Im}(\mathbf q \otimes \bar{\mathbf v} \otimes \mathbf q^*) = \|\mathbf q\|^2 R(\hat{\mathbf q})\,\mathbf v",
    inputs={"q": Q, "v": V},
    outputs={"out": V},
    tol=4,
    singular="none: polynomial, defined and smooth everywhere",
    finite_domain={"values": (), "jacobians": ()},
    tangent_jacobians=True,
)
def rotate(q, v):
    w, u = q[0], im(q)
    # expanded eq. 15, valid for any q (tests check it equals the literal product); u.v is
    # named so that it is doubled once, not each of its terms
    return (w * w - dot(u, u)) * v + 2 * let(dot(u, v)) * u + 2 * w * cross(u, v)


@op(
    doc="Rotation matrix R(q), row-major, active; for non-unit q this is |q|^2 R(q/|q|).",
    eq="5",
    formula=r"\mathrm{out} = \|\mathbf q\|^2 R(\hat{\mathbf q}) \quad \text{(the polynomial of eq. 5)}",
    inputs={"q": Q},
    outputs={"out": M},
    tol=4,
    singular="none: polynomial, defined and smooth everywhere",
    finite_domain={"values": (), "jacobians": ()},
)
def to_matrix(q):
    w, x, y, z = q
    # the diagonal in seven sums instead of nine: the first two share w^2 - z^2 and x^2 - y^2
    # (one sum and one difference of the same two), the last is (w^2 + z^2) - (x^2 + y^2)
    a, b = let(w * w - z * z), let(x * x - y * y)
    return sp.Matrix(
        [
            [a + b, 2 * (x * y - w * z), 2 * (w * y + x * z)],
            [2 * (x * y + w * z), a - b, 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (w * x + y * z), let(w * w + z * z) - let(x * x + y * y)],
        ]
    )


@op(
    doc="Unit quaternion with w >= 0 of rotation matrix R (row-major); branches on the largest of trace and diagonal, exact at 180 deg.",
    eq="5",
    formula=r"\mathrm{out} = \mathbf q \ \text{with}\ R(\mathbf q) = R,\ \|\mathbf q\| = 1,\ q_w \ge 0; \quad \text{e.g. } q_w = \tfrac12\sqrt{1 + \operatorname{tr} R},\ \vec q = \tfrac{1}{4 q_w}(R_{21} - R_{12},\ R_{02} - R_{20},\ R_{10} - R_{01})",
    inputs={"R": M},
    outputs={"out": Q},
    represents={"out": "rotation"},
    tol=8,
    singular="none for rotations; non-rotations get the chosen branch's formula (not a projection, not unit); at w = 0 the branch's own component is positive",
    # the chosen branch's radicand is the largest of 1 + tr and the 1 + 2 d_i - tr: at least 1
    finite_domain={"values": ()},
)
def from_matrix(R):
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    d = [R[0, 0], R[1, 1], R[2, 2]]
    is_w = sp.And(tr >= d[0], tr >= d[1], tr >= d[2])
    is_x = sp.And(sp.Not(is_w), d[0] >= d[1], d[0] >= d[2])
    is_y = sp.And(sp.Not(is_w), sp.Not(is_x), d[1] >= d[2])
    is_z = sp.And(sp.Not(is_w), sp.Not(is_x), sp.Not(is_y))
    a = R[2, 1] - R[1, 2]  # 4 w x
    b = R[0, 2] - R[2, 0]  # 4 w y
    c = R[1, 0] - R[0, 1]  # 4 w z
    xy = R[0, 1] + R[1, 0]
    xz = R[0, 2] + R[2, 0]
    yz = R[1, 2] + R[2, 1]

    def branch(taken, radicand, big, others):
        # big = sqrt(radicand)/2 is the largest component; the others are 4 big c / (4 big)
        r = let(sp.sqrt(guard(radicand, taken, 1)))
        return [r / 2 if k == big else others[k] / (2 * r) for k in "wxyz"]

    qw = branch(is_w, 1 + tr, "w", {"x": a, "y": b, "z": c})
    qx = branch(is_x, 1 + d[0] - d[1] - d[2], "x", {"w": a, "y": xy, "z": xz})
    qy = branch(is_y, 1 - d[0] + d[1] - d[2], "y", {"w": b, "x": xy, "z": yz})
    qz = branch(is_z, 1 - d[0] - d[1] + d[2], "z", {"w": c, "x": xz, "y": yz})
    pick = [
        where(
            is_w,
            qw[i],
            where(is_x, qx[i], where(is_y, qy[i], qz[i], why="largest: R_yy"), why="largest: R_xx"),
            why="largest: the trace",
        )
        for i in range(4)
    ]
    q = let(sp.Matrix(pick))
    # w >= 0 picks one of q, -q; a NaN w picks neither: every component is NaN (w itself)
    w = q[0]
    return where(w < 0, -q, where(not_nan(w), q, sp.Matrix([w] * 4)), why="w >= 0 by convention")


@op(
    doc="(cos(angle/2), sin(angle/2) axis) for the axis as given (unit axis gives unit q), angle in radians.",
    eq="20",
    formula=r"\mathrm{out} = \left(\cos\tfrac{\alpha}{2},\ \mathbf a \sin\tfrac{\alpha}{2}\right), \quad \mathbf a = \mathrm{axis},\ \alpha = \mathrm{angle}",
    inputs={"axis": V, "angle": S},
    outputs={"out": Q},
    represents={"out": "rotation"},
    tol=8,
    singular="none: smooth everywhere",
    # an angle is known to its own rounding, eps |angle|, which moves the result by |angle|/2 eps
    conditioning=lambda axis, angle: sp.Abs(angle) / 2,
)
def from_axis_angle(axis, angle):
    return quat(sp.cos(angle / 2), sp.sin(angle / 2) * axis)


@op(
    doc="Unit axis and angle in [0, pi] of the rotation q/|q| (q and -q alike); axis (1, 0, 0) at angle 0.",
    eq="11",
    formula=r"\mathrm{angle} = 2\operatorname{atan2}(\|\vec q\|, |q_w|), \quad \mathrm{axis} = \sigma\,\vec q / \|\vec q\|, \quad \sigma = \operatorname{sign}(q_w),\ \operatorname{sign}(0) = 1",
    inputs={"q": Q},
    outputs={"axis": V, "angle": S},
    represents={"axis": "axis-angle", "angle": "axis-angle"},
    tol=8,
    singular="axis is undefined at angle 0 (returns (1, 0, 0), Jacobian 0 there) and flips at angle pi; q = 0 gives angle 0",
    finite_domain={"values": ()},
    # the axis's second derivatives grow like 1/angle^2: beyond the double range below 1e-154
    derivative_overflow={"second": lambda x: 0 < max(map(abs, x["q"][1:])) < 1e-154 * max(map(abs, x["q"]))},
)
def to_axis_angle(q):
    w = q[0]
    sign = where(w < 0, -1, 1)
    # q and -q alike: u = sign(w) v; a NaN w has no sign, u is NaN (not the direction of v)
    # and so is the axis.  (Not sign(NaN) = NaN in the angle too, where sign * w would be
    # w^2, shared by CSE with |q|^2's range check, which then moves into one branch.)
    u = let(where(not_nan(w), sign, w) * im(q))
    # angle 0 (the axis convention applies); with a NaN w, u is NaN: never angle 0
    vz = all_zero(*u)
    u_safe, s, c = scaled_vector(u, sp.Not(vz))  # the axis is scale-invariant: c u
    axis = where(vz, E1, u_safe / s, why="angle 0: axis x by convention")
    # the angle is invariant under scaling (u, w) together: a factor from u alone (2^787
    # for |u| = 1e-300 with w = 1) would overflow its derivative's (c w)^2
    ca = pow2_rescale([w, *u])
    r = let(ca / c)  # exact: a ratio of powers of two
    angle = where(vz, 0, 2 * atan2_nonneg(s * r, ca * sign * w))
    return axis, angle


@op(
    doc="Unit quaternion exp((0, r/2)) of rotation vector r (axis * angle); series for small |r|, exact at r = 0.",
    eq="20",
    formula=r"\mathrm{out} = \exp(\bar{\mathbf r}/2) = \left(\cos\tfrac{\|\mathbf r\|}{2},\ \tfrac{\mathbf r}{\|\mathbf r\|}\sin\tfrac{\|\mathbf r\|}{2}\right)",
    inputs={"r": V},
    outputs={"out": Q},
    represents={"out": "rotation"},
    tol=8,
    singular="none: smooth everywhere",
    # the angle |r| is a rounded hypot, known to |r| eps: the result to |r|/2 eps
    conditioning=lambda r: Norm(*r) / 2,
    tangent_jacobians=True,
    tangent_form=lambda r: _from_rotvec_tangent(r),
)
def from_rotvec(r):
    return exp_pure(r / 2)


@op(
    doc="Rotation vector r = angle * axis of q/|q| with |r| <= pi (sign of q chosen with w >= 0); exact at identity.",
    eq="11",
    formula=r"\mathrm{out} = 2\operatorname{atan2}(\|\vec q\|, |q_w|)\,\frac{\sigma\,\vec q}{\|\vec q\|} = 2\operatorname{Im}\ln(\sigma\hat{\mathbf q}), \quad \sigma = \operatorname{sign}(q_w),\ \operatorname{sign}(0) = 1",
    inputs={"q": Q},
    outputs={"out": V},
    represents={"out": "rotvec"},
    tol=8,
    singular="flips to -r across angle pi (w = 0); q = 0 gives r = 0",
    tangent_jacobians=True,
    tangent_form=lambda q: _to_rotvec_tangent(q),
)
def to_rotvec(q):
    sign = let(where(q[0] < 0, -1, 1, why="w < 0: -q, the same rotation"))
    u = let(sign * im(q))
    return 2 * log_vector(u, sign * q[0])


def _from_rotvec_tangent(r):
    """Exp(r) and its tangent Jacobian J_r(r) (Sola et al., eq. 143), in half angles
    (spec.lie.exp_half); |r|^2/4 shares |r|^2 with the range check."""
    rho = let(r / 2)
    e, J, _, _ = exp_half(rho, let(dot(r, r) / 4))
    return e, J.matrix()


def _to_rotvec_tangent(q):
    """to_rotvec(q) = 2h and its tangent Jacobian J_r^-1(2h) (Sola et al., eq. 146), for unit
    q (spec.lie.log_unit)."""
    h, J = log_unit(q)
    return 2 * h, J.matrix()


def _unit(x):
    """x/|x| for nonzero x of any magnitude (formed from 2^k x, exact power of two), or the
    harmless E1 where x = 0 (callers take another branch there)."""
    c = pow2_rescale(x)
    xs = let(guard(c * x, sp.Not(all_zero(*x)), E1))
    return let(xs / let(magnitude(*xs))), xs


def _perpendicular(a):
    """A unit vector perpendicular to the unit vector a: a x e_m for the coordinate axis e_m
    of the smallest |a_m| (first of x, y, z on ties), normalized; the two components it is
    made of hold at least 2/3 of |a|^2, so it never cancels."""
    ax, ay, az = [sp.Abs(c) for c in a]
    pick_x = sp.And(ax <= ay, ax <= az)
    pick_y = sp.And(sp.Not(pick_x), ay <= az)
    crosses = [vec3(0, a[2], -a[1]), vec3(-a[2], 0, a[0]), vec3(a[1], -a[0], 0)]
    p = let(
        where(
            pick_x,
            crosses[0],
            where(pick_y, crosses[1], crosses[2], why="smallest |a_y|: a x e_y, else a x e_z"),
            why="smallest |a_x|: a x e_x",
        )
    )
    return p / let(magnitude(*p))


# Errors are measured against 1/cos(angle/2) = 2|a||b| / ||b| a + |a| b| (error_scale): the
# axis of nearly antiparallel vectors is ill-conditioned, a relative change eps of an input
# turns it by eps/cos(angle/2), and the rounding of a^ and b^ (or of a x b formed from the
# inputs) is such a change in any double implementation without extra precision.  At
# exact antiparallel the scale is infinite and the default (largest output) applies.
@op(
    doc="Smallest rotation (unit q, w >= 0) taking a/|a| to b/|b|, any nonzero lengths: (|h|/2, a^ x b^ / |h|) with h = a^ + b^; exactly antiparallel inputs give 180 deg about a defined axis perpendicular to a.",
    eq=None,
    formula=r"\mathrm{out} = \left(\tfrac{\|\mathbf h\|}{2},\ \frac{\hat{\mathbf a} \times \hat{\mathbf b}}{\|\mathbf h\|}\right), \quad \mathbf h = \hat{\mathbf a} + \hat{\mathbf b},\ \hat{\mathbf a} = \mathbf a / \|\mathbf a\|",
    inputs={"a": V, "b": V},
    outputs={"out": Q},
    represents={"out": "rotation"},
    tol=4,
    singular="exactly antiparallel (a x b = 0, a . b < 0): (0, n) with n = a x e_m / |a x e_m|, e_m the axis of the smallest |a_m|, approached continuously in the plane normal to n, Jacobian of that branch; a = 0 or b = 0 gives the identity (Jacobian 0), NaN if the other holds a NaN; errors against 1/cos(angle/2), the condition number of the axis of nearly antiparallel vectors",
    error_scale=lambda a, b: 2 * Norm(*a) * Norm(*b) / Norm(*(Norm(*b) * a + Norm(*a) * b)),
    near_singular=lambda x: near_antiparallel(x["a"], x["b"]),
)
def from_two_vectors(a, b):
    au, a_scaled = _unit(a)
    bu, _ = _unit(b)
    h = let(au + bu)
    # exactly antiparallel: the cross product of the (exactly scaled) inputs is exactly 0 in
    # any arithmetic (a_i b_j and a_j b_i are the same real number); h = 0 also catches the
    # inputs that are nearly antiparallel and normalize to exact negatives
    bs = pow2_rescale(b) * b
    antiparallel = sp.Or(sp.And(all_zero(*cross(a_scaled, bs)), dot(a_scaled, bs) < 0), all_zero(*h))
    hs = let(guard(h, sp.Not(antiparallel), E1))
    nh = let(magnitude(*hs))
    general = quat(nh / 2, cross(au, bu) / nh)
    half_turn = quat(0, _perpendicular(au))
    # a zero input gives the identity, unless the other holds a NaN (then NaN, as everywhere)
    zero = sp.And(sp.Or(all_zero(*a), all_zero(*b)), *[not_nan(c) for c in list(a) + list(b)])
    return where(
        zero,
        sp.Matrix([1, 0, 0, 0]),
        where(antiparallel, half_turn, general, why="exactly antiparallel: half turn about a x e_m"),
        why="a = 0 or b = 0: the identity",
    )


def near_antiparallel(a, b):
    """Within 1e-2 of antiparallel but not exactly (float inputs): there the rotation axis of
    from_two_vectors, and so its Jacobian ~ 1/|a^ + b^|, is known to eps/|a^ + b^| only."""
    if not all(math.isfinite(c) for c in list(a) + list(b)):
        return False
    with mpmath.workdps(60):
        ma, mb = [mpmath.mpf(c) for c in a], [mpmath.mpf(c) for c in b]
        na, nb = mpmath.sqrt(sum(c * c for c in ma)), mpmath.sqrt(sum(c * c for c in mb))
        if na == 0 or nb == 0:
            return False
        h = mpmath.sqrt(sum((x / na + y / nb) ** 2 for x, y in zip(ma, mb)))
        cross_ab = [ma[1] * mb[2] - ma[2] * mb[1], ma[2] * mb[0] - ma[0] * mb[2], ma[0] * mb[1] - ma[1] * mb[0]]
        return h < mpmath.mpf("1e-2") and any(c != 0 for c in cross_ab)
