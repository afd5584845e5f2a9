"""Euler angles: from_euler_<frame>_<seq> and to_euler_<frame>_<seq> for the 12 sequences,
intrinsic and extrinsic, radians: two programs each (Tait-Bryan and proper), every other
sequence and frame a relabeling of one of them (``_relabeling``).

Names: the frame is a word, ``intrinsic`` (rotations about the moving, body axes) or
``extrinsic`` (about the fixed, world axes), because scipy's upper/lower-case convention
("ZYX" vs "zyx") is easy to misread and is lost in case-insensitive contexts; the sequence
lists the axes in the order their angles appear in ``angles``: angles[i] is the rotation
about axis seq[i].  So intrinsic zyx is q_z(a0) (x) q_y(a1) (x) q_x(a2) (yaw, pitch, roll),
and extrinsic xyz, q_z(a2) (x) q_y(a1) (x) q_x(a0), is the same rotation with the angles
reversed; q_i(t) = (cos(t/2), sin(t/2) e_i) (docs/math.md eq. 20), products by eq. 14.

**The two programs** are intrinsic xyz and intrinsic xyx.  to_euler works on the
quaternion, never on the matrix, and uses no asin.  It is the product form
q = q_A(b1) (x) q_B(b2) (x) q_C(b3) with (A, B) = (x, y), so e_A e_B = e_k for the third
axis k = z.  P = w + i x and Q = y + i z are complex numbers, and multiplying out the
product form gives

  proper (C = A = x):    P = cos(b2/2) e^{i(b1+b3)/2},  Q = sin(b2/2) e^{i(b1-b3)/2};
  Tait-Bryan (C = k = z): P + Q = (c + s) e^{i(b1+b3)/2},  P - Q = (c - s) e^{i(b1-b3)/2}
                          with c, s = cos(b2/2), sin(b2/2).

So with (U, V) = (P, Q) resp. (P + Q, P - Q): b1 = arg(U V) and b3 = arg(U conj(V)), each
one atan2 of a complex product, in (-pi, pi] without wrapping and unchanged by q -> -q
(U, V -> -U, -V), with the negative real axis mapped to +pi.  U and V are the input
components themselves or a single rounded sum of two of them, so they carry full relative
precision even when tiny: near gimbal lock (V or U -> 0) b1 and b3 stay exact.  Away from
the lock (cos b2 >= 1/2) the Tait-Bryan products are expanded in the components instead
(U V = P^2 - Q^2, U conj V = |P|^2 - |Q|^2 + 2i Im(Q conj P)), which keeps the tiny
components that decide the side of the cut at +-pi.  The middle angle is 2 atan2(|Q|, |P|)
in [0, pi] (proper) or atan2(2 Re(P conj Q), |P + Q| |P - Q|) in [-pi/2, pi/2]
(Tait-Bryan: sin b2 and cos b2, the latter a product of two accurate norms).

Gimbal lock is U = 0 or V = 0 exactly (the middle angle at 0 or pi, resp. -+pi/2): only
b1 + b3 or b1 - b3 is defined; as scipy, the third angle of ``angles`` is set to 0 and the
first carries the sum, arg(W^2) for the nonzero W of U, V.

**Every other sequence is one of these in another basis** (spec.relabeling), exactly: for
the sequence (A, B, C) with third axis k (C = k for Tait-Bryan, C = A for proper), the
program reads (w, x_A, x_B, x_k) as its (w, x, y, z).  Two things may flip one sign:

- the handedness: e_A e_B = eps e_k with eps = -1 (e.g. zyx).  Tait-Bryan: then the pair
  (U, V) of the sequence is the base's (V, U) when y is read as -x_B, and b2 changes sign
  (atan2 is odd in its first argument: exact), b1 and b3 are the same products, so the
  same roundings and the same +pi on the cut.  Proper: Q = x_B + i eps x_k, so z is read
  as -x_k.
- the frame: extrinsic (A, B, C) with angles (a0, a1, a2) is q = q_C(a2) (x) q_B(a1) (x)
  q_A(a0).  The conjugate of q after a half turn about the axis the angles do not see
  (Tait-Bryan: B, whose angle's range is symmetric; proper: k) is q_A(a0) (x) q_B(+-a1)
  (x) q_C(a2): the intrinsic product of the same sequence, the first angle first, so the
  lock sets the third angle to 0 as in the intrinsic frame.  On the components that map
  negates the component of that axis only: y (Tait-Bryan, and a1 with it) or z (proper).

Both flips are the same sign, so they cancel (extrinsic zyx is intrinsic xyz read in
(w, z, y, x)).  from_euler is the inverse relabeling of from_euler_intrinsic_xyz / _xyx:
the angles with a1's sign (Tait-Bryan), the base's quaternion components put back where
to_euler took them from.
"""

import sympy as sp

from . import relabeling
from .functions import angle as nonneg_angle
from .registry import Q, V, op
from .vocabulary import all_zero, guard, let, magnitude, not_nan, pow2_rescale, quat, where

SEQUENCES = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz")
FRAMES = ("intrinsic", "extrinsic")
_INDEX = {"x": 1, "y": 2, "z": 3}


def _axis_quat(axis, angle):
    e = [0, 0, 0]
    e[_INDEX[axis] - 1] = 1
    return quat(sp.cos(angle / 2), [sp.sin(angle / 2) * c for c in e])


def _hamilton_sparse(q, p):
    # the Hamilton product (seed eq. 14) expanded, so that the zero components of axis
    # quaternions drop out symbolically
    qw, qx, qy, qz = q
    pw, px, py, pz = p
    return sp.Matrix(
        [
            qw * pw - qx * px - qy * py - qz * pz,
            qw * px + qx * pw + qy * pz - qz * py,
            qw * py - qx * pz + qy * pw + qz * px,
            qw * pz + qx * py - qy * px + qz * pw,
        ]
    )


def from_euler(seq, angles):
    """q_A(a0) (x) q_B(a1) (x) q_C(a2) for the intrinsic sequence seq = (A, B, C)."""
    q = _axis_quat(seq[0], angles[0])
    for axis, angle in zip(seq[1:], list(angles)[1:]):
        q = let(_hamilton_sparse(q, _axis_quat(axis, angle)))
    return q


# ------------------------------------------------------------------- complex helpers
def _cmul(a, b):
    return (a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0])


def _cconj(a):
    return (a[0], -a[1])


def _direction(z):
    """z/|z| for z != 0, formed from 2^k z (an exact power of two bringing a tiny or huge z
    near 1): its argument, with full relative precision, at unit size, so that products of
    directions and the derivative of atan2 (1/|z|^2) neither under- nor overflow, and each
    derivative path carries one scale factor (2^k/|2^k z| = 1/|z|) only."""
    c = pow2_rescale(list(z))
    zs = (let(c * z[0]), let(c * z[1]))
    n = let(magnitude(*zs))
    return (let(zs[0] / n), let(zs[1] / n))


def _arg(z, sign=1):
    """sign * arg(z) in (-pi, pi] (for sign = -1 as arg(conj z)).

    On the negative real axis atan2 gives +-pi by the sign of a zero imaginary part, which
    the order of operations decides (CSE, FMA, a target's own simplification), so there
    the angle is pi - atan2(y, -x) = pi: the same value everywhere, and the same
    derivatives as atan2(y, x)."""
    y, x = let(sign * z[1]), z[0]
    return where(sp.And(sp.Eq(y, 0), x < 0), sp.pi - sp.atan2(y, -x), sp.atan2(y, x), why="negative real axis: +pi")


def _safe(z, usable):
    """z where usable, else the harmless 1 (as the guard of spec.vocabulary, on a complex pair)."""
    return tuple(let(where(sp.Not(usable), s, x)) for x, s in zip(z, (1, 0)))


def _pairs(q, proper):
    """(P, Q, U, V) of the module docstring from the components of q, for the base
    sequences (A, B, k) = (x, y, z), eps = +1."""
    p = (q[0], q[1])
    r = (q[2], q[3])
    if proper:
        return p, r, p, r
    return p, r, (let(p[0] + r[0]), let(p[1] + r[1])), (let(p[0] - r[0]), let(p[1] - r[1]))


def to_euler(proper, q):
    """The angles of intrinsic xyx (``proper``) or xyz: the base of each family."""
    # the angles are invariant under scaling q: exactly (2^k q), so that U and V keep their
    # exact zeros and full relative precision near the lock
    qs = let(pow2_rescale(list(q)) * q, "q_scaled")
    _, _, u, v = _pairs(qs, proper)
    u_zero, v_zero = all_zero(*u), all_zero(*v)
    # a NaN component keeps q off the lock (the zero of V does not hide a NaN in U: every
    # angle is NaN then, as the arithmetic gives off the lock)
    lock = sp.And(sp.Or(u_zero, v_zero), *[not_nan(c) for c in qs])
    # away from the lock: b1 = arg(U V), b3 = sign3 arg(U conj V)
    us, vs = _direction(_safe(u, sp.Not(lock))), _direction(_safe(v, sp.Not(lock)))
    b1 = _arg(_cmul(us, vs))
    b3 = _arg(_cmul(us, _cconj(vs)))
    # the middle angle from the unit quaternion (a rounding of eps changes it by eps only)
    both = sp.And(u_zero, v_zero)  # q = 0
    qn = let(guard(qs, sp.Not(both), sp.Matrix([1, 0, 0, 0])))
    qn = let(qn / let(magnitude(*qn), "q_norm"), "q_unit")
    p, r, un, vn = _pairs(qn, proper)
    nu = let(where(u_zero, 0, magnitude(*_safe(un, sp.Not(u_zero))), why="U = 0: at the lock"), "abs_u")
    nv = let(where(v_zero, 0, magnitude(*_safe(vn, sp.Not(v_zero))), why="V = 0: at the lock"), "abs_v")
    if proper:
        y, x = nv, nu  # 2 atan2(|Q|, |P|) in [0, pi]
    else:
        # atan2(sin b2, cos b2) = atan2(2 Re(P conj Q), |P + Q| |P - Q|) in [-pi/2, pi/2]; at
        # the lock cos b2 = 0 exactly
        y, x = let(2 * (p[0] * r[0] + p[1] * r[1]), "sin_mid"), let(nu * nv, "cos_mid")
        # Away from the lock (cos b2 >= 1/2) the Tait-Bryan products are formed from the
        # components directly, U V = P^2 - Q^2 and U conj V = |P|^2 - |Q|^2 + 2i Im(Q conj P):
        # P + Q rounds away the tiny components that decide on which side of the cut at
        # +-pi b1 and b3 lie (e.g. w = 6e-62 of a rounded 180 deg rotation).
        direct = x >= sp.Rational(1, 2)
        z1 = (p[0] ** 2 - p[1] ** 2 - r[0] ** 2 + r[1] ** 2, 2 * (p[0] * p[1] - r[0] * r[1]))
        z3 = (p[0] ** 2 + p[1] ** 2 - r[0] ** 2 - r[1] ** 2, 2 * (r[1] * p[0] - r[0] * p[1]))
        b1 = where(direct, _arg(_safe(z1, direct)), b1, why="cos b2 >= 1/2: products of the components")
        b3 = where(direct, _arg(_safe(z3, direct)), b3)
    y_safe, x_safe = guard(y, sp.Not(both), 0), guard(x, sp.Not(both), 1)
    b2 = 2 * nonneg_angle(y_safe, x_safe) if proper else sp.atan2(y_safe, x_safe)  # proper: y = |Q| >= 0
    b2 = where(both, 0, b2, why="q = 0: angles 0")
    # at the lock the angle that is not set to 0 (b3) is arg(W^2), W the nonzero one of U, V;
    # q = 0 gives 0
    wz = tuple(let(where(v_zero, x, y, why="V = 0: W = U")) for x, y in zip(u, v))
    ws = _direction(_safe(wz, sp.Not(all_zero(*wz))))
    locked = _arg(_cmul(ws, ws))
    b1 = where(lock, locked, b1, why="gimbal lock: the third angle 0, the first the sum")
    b3 = where(lock, 0, b3)
    return sp.Matrix([b1, b2, b3])


def _names(frame, seq):
    angles = ", ".join(f"a{i} about {axis}" for i, axis in enumerate(seq))
    form = (
        " (x) ".join(f"q_{axis}(a{i})" for i, axis in enumerate(seq))
        if frame == "intrinsic"
        else " (x) ".join(f"q_{axis}(a{i})" for i, axis in reversed(list(enumerate(seq))))
    )
    return angles, form


def _product_latex(frame, seq):
    factors = [rf"\mathbf q_{axis}(a_{i})" for i, axis in enumerate(seq)]
    return r" \otimes ".join(factors if frame == "intrinsic" else factors[::-1])


AXIS_QUATERNION = r"\mathbf q_e(a) = \left(\cos\tfrac a2,\ \mathbf e \sin\tfrac a2\right)"


def _from_formula(frame, seq):
    return rf"\mathrm{{out}} = {_product_latex(frame, seq)}, \quad {AXIS_QUATERNION}"


def _to_formula(frame, seq, mid):
    interval = mid.replace("pi", r"\pi")
    return (
        rf"(a_0, a_1, a_2):\ \hat{{\mathbf q}} = \pm {_product_latex(frame, seq)},\ "
        rf"a_0, a_2 \in (-\pi, \pi],\ a_1 \in {interval}"
    )


def _relabeling(frame, seq):
    """(base sequence, quaternion map, angle map) of the module docstring: the base's
    quaternion component i is sign * q[index] for (index, sign) = quaternion map[i], and
    the sequence's angle i is sign * the base's angle[index] for the angle map."""
    a_, b_ = seq[0], seq[1]
    proper = seq[0] == seq[2]
    k = ({"x", "y", "z"} - {a_, b_}).pop()
    left_handed = (a_ + b_ + k) not in ("xyz", "yzx", "zxy")
    sign = -1 if left_handed != (frame == "extrinsic") else 1
    flipped = 3 if proper else 2  # the base component read with that sign: z (proper) or y
    quaternion = [(0, 1), (_INDEX[a_], 1), (_INDEX[b_], 1), (_INDEX[k], 1)]
    quaternion[flipped] = (quaternion[flipped][0], sign)
    angles = ((0, 1), (1, 1 if proper else sign), (2, 1))
    return ("xyx" if proper else "xyz"), tuple(quaternion), angles


def _register(frame, seq):
    angles_txt, form = _names(frame, seq)
    axes_txt = "moving (body) axes" if frame == "intrinsic" else "fixed (world) axes"
    proper = seq[0] == seq[2]
    mid = "[0, pi]" if proper else "[-pi/2, pi/2]"
    lock_mid = "0 or pi" if proper else "+-pi/2"
    from_entry = dict(
        formula=_from_formula(frame, seq),
        doc=f"Unit quaternion {form} of the {frame} {'-'.join(seq)} sequence about {axes_txt}: angles = ({angles_txt}), radians, any values.",
        eq="20",
        represents={"out": "rotation"},
        euler_sequence=(frame, seq),
        tol=4,
        singular="none: smooth everywhere",
    )
    to_entry = dict(
        formula=_to_formula(frame, seq, mid),
        input_roles={"q": "gimbal_lock"},
        doc=f"{frame.capitalize()} {'-'.join(seq)} angles (a0, a1, a2) with q/|q| = +-{form}: a0, a2 in (-pi, pi], a1 in {mid}; q and -q alike, exact near gimbal lock.",
        eq=None,
        represents={"angles": "euler"},
        euler_sequence=(frame, seq),
        tol=4,
        singular=f"gimbal lock (a1 = {lock_mid}, an exactly zero pair of component combinations): a2 = 0 and a0 carries the sum, Jacobian of that formula; near it a0, a2 are exact, their Jacobian grows like 1/distance; q = 0 gives (0, 0, 0)",
    )
    base, quaternion, angles = _relabeling(frame, seq)
    if (frame, seq) == ("intrinsic", base):  # a family's own program

        def build_from(angles):
            return from_euler(seq, angles)

        def build_to(q):
            return to_euler(proper, q)

        op(inputs={"angles": V}, outputs={"out": Q}, name=f"from_euler_{frame}_{seq}", **from_entry)(build_from)
        op(inputs={"q": Q}, outputs={"angles": V}, name=f"to_euler_{frame}_{seq}", **to_entry)(build_to)
        return
    relabeling.register(
        relabeling.Relabeling(
            f"from_euler_intrinsic_{base}",
            inputs=(("angles", relabeling.inverse(angles)),),
            outputs=(("out", relabeling.inverse(quaternion)),),
            singular_tags=("gimbal-lock",),
        ),
        name=f"from_euler_{frame}_{seq}",
        **from_entry,
    )
    relabeling.register(
        relabeling.Relabeling(
            f"to_euler_intrinsic_{base}",
            inputs=(("q", quaternion),),
            outputs=(("angles", angles),),
            # the locks, and the 180 degree rotations whose angles lie on the cut at +-pi
            singular_tags=("gimbal-lock", "near-gimbal-lock", "near-pi"),
        ),
        name=f"to_euler_{frame}_{seq}",
        **to_entry,
    )


# the bases first: intrinsic xyz and xyx lead SEQUENCES' Tait-Bryan and proper halves
for _frame in FRAMES:
    for _seq in SEQUENCES:
        _register(_frame, _seq)
