"""Hypothesis property tests for every op family, on both paths of the NumPy target and the C.

The inputs are drawn to sit on the edges where quaternion code breaks: rotation angles mixing
uniform ones with tiny ones (1e-300..1e-3 and the subnormal 5e-324), near pi (pi - 10^-k) and
exactly pi; coordinate and random axes; w = +0.0 and -0.0; q and -q; non-unit scales
1e-8..1e8 where the property is scale-aware.  Rotations are built in 60-digit arithmetic and
rounded once (conformance.cases.quat_axis_angle), so "angle 1e-300" is the nearest double to it.

Every tolerance is in units of EPS = 2^-52 and says in a comment where it comes from.  "Exact"
means bitwise-identical doubles: used where IEEE arithmetic guarantees it (negation, products
of negated factors, a flipped argument that becomes the same argument).
"""

import math

import mpmath
import numpy as np
import pytest
from conftest import NUMPY_PATHS, numpy_path
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from test_field_notes_cases import CTarget

import quatspec as qs
import spec
from conformance.inputs import quat_axis_angle

EPS = 2.0**-52
SUB = 2.0**-1074  # smallest subnormal: one ulp of absolute slack where results go subnormal
PI = math.pi
IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])

# derandomize: the same examples every run; deadline=None: the first C call pays for the build
PROPS = settings(max_examples=200, deadline=None, derandomize=True)


@pytest.fixture(scope="module", params=NUMPY_PATHS + ["c"])
def t(request, c_library):
    """The NumPy package on each of its paths (compiled kernels, pure NumPy), and the C."""
    if request.param == "c":
        yield CTarget(c_library)
        return
    with numpy_path(request.param, c_library):
        yield qs


# ------------------------------------------------------------------------------ strategies
def _pow10(lo, hi):
    return st.floats(lo, hi).map(lambda e: 10.0**e)


TINY = st.one_of(st.sampled_from([5e-324, 1e-300, 1e-150, 1e-8, 1e-3]), _pow10(-300, -3))
NEAR_PI = st.integers(1, 16).map(lambda k: PI - 10.0**-k)  # k = 16 rounds to the double pi
ANGLES = st.one_of(st.floats(0.0, PI), TINY, NEAR_PI, st.just(PI), st.just(0.0))
COORD_AXES = [tuple(s * float(i == j) for j in range(3)) for i in range(3) for s in (1, -1)]
AXES = st.one_of(
    st.sampled_from(COORD_AXES + [(1.0, 1.0, 1.0), (1.0, -1.0, 0.0), (0.6, -0.8, 0.0)]),
    st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda a: sum(c * c for c in a) > 1e-2),
)
SCALES = st.one_of(st.sampled_from([1e-8, 1.0, 1e8]), _pow10(-8, 8))


def unit_axis(axis):
    with mpmath.workdps(40):
        n = mpmath.sqrt(sum(mpmath.mpf(c) ** 2 for c in axis))
        return np.array([float(mpmath.mpf(c) / n) for c in axis])


@st.composite
def rotations(draw):
    """(q, axis, angle, negated): q is the rounded unit quaternion of `angle` about `axis`,
    negated (q -> -q) half the time; a quarter of the draws are exact half-turns w = +-0.0."""
    axis = draw(AXES)
    if draw(st.integers(0, 3)) == 0:
        q = np.concatenate([[draw(st.sampled_from([0.0, -0.0]))], unit_axis(axis)])
        return q, axis, PI, False
    angle, neg = draw(ANGLES), draw(st.booleans())
    q = np.array(quat_axis_angle(axis, angle))
    return (-q if neg else q), axis, angle, neg


UNIT_Q = rotations().map(lambda r: r[0])


@st.composite
def vectors(draw, lo=-100, hi=100):
    """Edge axes times lengths 10^lo..10^hi."""
    return unit_axis(draw(AXES)) * 10.0 ** draw(st.floats(lo, hi))


def _mp_mul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return [
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
    ]


@st.composite
def pairs(draw):
    """(q0, q1, theta): q1 = r (x) q0 computed in 60 digits and rounded once, r the rotation of
    `theta` (an edge angle) about an edge axis, so the relative angle is theta to within the
    rounding of q0 and q1 (a few eps absolute); q1 -> -q1 half the time."""
    q0 = draw(UNIT_Q)
    axis, theta, neg = draw(AXES), draw(ANGLES), draw(st.booleans())
    with mpmath.workdps(60):
        r = [mpmath.mpf(c) for c in quat_axis_angle(axis, theta)]  # rounded: its angle is theta to ~1 eps
        q1 = np.array([float(c) for c in _mp_mul(r, [mpmath.mpf(c) for c in q0])])
    return q0, (-q1 if neg else q1), theta


def check(got, want, tol, what=""):
    got, want = np.asarray(got, float), np.asarray(want, float)
    err = float(np.max(np.abs(got - want))) if got.size else 0.0
    assert err <= tol, (
        f"{what}: error {err / EPS:.3g} eps > tolerance {tol / EPS:.3g} eps\n got  {got!r}\n want {want!r}"
    )


def exact(got, want, what="", signed_zeros=False):
    """Equal doubles (and, if asked, equal signs of zero: a zero residual's sign carries nothing)."""
    got, want = np.asarray(got, float), np.asarray(want, float)
    assert np.array_equal(got, want) and (not signed_zeros or np.array_equal(np.signbit(got), np.signbit(want))), (
        f"{what}: not bitwise equal\n got  {got!r}\n want {want!r}"
    )


def signed_like(q, ref):
    """+q or -q, whichever is nearer ref (the representative a sign-free op may return)."""
    return q if np.dot(q, ref) >= 0 else -q


def n2(q):
    return math.fsum(float(c) * float(c) for c in q)  # within 1/2 eps of |q|^2 (rounded products)


# ------------------------------------------------------------------------------ algebra
@PROPS
@given(q=UNIT_Q, s=SCALES)
def test_q_times_conjugate_is_norm_squared(t, q, s):
    q = s * q
    for out in (t.multiply(q, t.conjugate(q)), t.multiply(t.conjugate(q), q)):
        # w = 4 rounded squares summed by 3 rounded adds of positives: <= 1.75 eps |q|^2 (+ 1/2 eps
        # for the fsum reference)
        check(out[0], n2(q), 2.5 * EPS * n2(q), "w of q (x) q*")
        # the printed product pairs the terms as (w x - x w) + (z y - y z): exact zeros
        exact(out[1:], np.zeros(3), "Im(q (x) q*)")


@PROPS
@given(q=UNIT_Q, s=SCALES)
def test_inverse_times_q_is_identity(t, q, s):
    q = s * q
    # inverse: q*/|q|^2, 1.5 eps relative per component (|q|^2 rounds 1 eps, the division 1/2);
    # the product 2 eps more (4 terms of unit size); 2 eps seen
    check(t.multiply(t.inverse(q), q), IDENTITY, 4 * EPS, "inverse(q) (x) q")
    check(t.multiply(q, t.inverse(q)), IDENTITY, 4 * EPS, "q (x) inverse(q)")
    # inverse twice: two 1.5-eps-relative steps
    check(t.inverse(t.inverse(q)), q, 3 * EPS * s, "inverse(inverse(q))")


@PROPS
@given(q=UNIT_Q, s=SCALES)
def test_normalize_gives_unit(t, q, s):
    u = t.normalize(s * q)
    # |q| to <= 1 eps relative (hypot), one division: 1.5 eps; the fsum check adds 1/2 eps
    check(math.sqrt(n2(u)), 1.0, 2 * EPS, "|normalize(q)|")
    check(u, q, 2 * EPS, "normalize(s q) = q")  # q itself is unit to 1 eps: same budget
    assert np.all(np.signbit(u) == np.signbit(q)), (u, q)  # direction and signed zeros kept


@PROPS
@given(q=UNIT_Q, p=UNIT_Q, s=SCALES)
def test_conjugate_negate_involutions(t, q, p, s):
    q = s * q
    # sign flips only: IEEE negation is exact, signed zeros included
    exact(t.conjugate(t.conjugate(q)), q, "conjugate twice", signed_zeros=True)
    exact(t.negate(t.negate(q)), q, "negate twice", signed_zeros=True)
    exact(t.conjugate(t.negate(q)), t.negate(t.conjugate(q)), "conjugate o negate", signed_zeros=True)
    exact(t.conjugate(q), np.concatenate([q[:1], -q[1:]]), "conjugate", signed_zeros=True)
    # (q p)* = p* q*: the printed product forms the same products, commuted, and sums them as
    # negated, commuted pairs (p0 q1 + p1 q0 vs -(q0 p1) - q1 p0): IEEE-exact, so bitwise equal
    exact(t.conjugate(t.multiply(q, p)), t.multiply(t.conjugate(p), t.conjugate(q)), "(q p)* = p* q*")


@PROPS
@given(q=UNIT_Q, p=UNIT_Q, v=vectors())
def test_multiply_composes_p_first(t, q, p, v):
    # multiply(q, p) applies p first: R(q p) = R(q) R(p) and rotate(q p, v) = rotate(q, rotate(p, v)).
    # Each side ~2-3 eps relative (products of unit-size terms; 1.5 eps seen): 4 eps apart.
    # rotate(q, rotate(p, v)) rounds twice (rotate: <= 2.72 eps each in the conformance table)
    # and rotate(q p, v) once more after multiply's (<= 1.09 eps, doubled by the rotation): 8
    # eps apart (4.5 eps seen: q = p a half turn, q p = -1 exactly)
    check(t.to_matrix(t.multiply(q, p)), t.to_matrix(q) @ t.to_matrix(p), 4 * EPS, "R(q p) = R(q) R(p)")
    nv = np.linalg.norm(v)
    check(t.rotate(t.multiply(q, p), v), t.rotate(q, t.rotate(p, v)), 8 * EPS * nv, "rotate(q p, v)")


# ------------------------------------------------------------------------------ rotation
@PROPS
@given(q=UNIT_Q)
def test_to_matrix_orthonormal_det_one(t, q):
    R = t.to_matrix(q)
    # q is unit to |q|^2 = 1 +- 1 eps, so R = |q|^2 R^ is orthogonal to 2 eps; the entries' own
    # rounding (sums of unit-size squares) and the check's matmul add ~1 eps each (2 eps seen)
    check(R @ R.T, np.eye(3), 4 * EPS, "R R^T")
    check(np.linalg.det(R), 1.0, 6 * EPS, "det R")  # |q|^6: 3 eps, + entries + LU rounding (3 eps seen)


@PROPS
@given(q=UNIT_Q, s=SCALES)
def test_to_matrix_even_in_q(t, q, s):
    # every entry is a quadratic form: (-a)(-b) = ab exactly, so R(-q) = R(q) bitwise
    exact(t.to_matrix(-s * q), t.to_matrix(s * q), "to_matrix(-q)", signed_zeros=True)


@PROPS
@given(q=UNIT_Q)
def test_from_matrix_inverts_to_matrix(t, q):
    out = t.from_matrix(t.to_matrix(q))
    assert out[0] >= 0, out
    # branch on the largest of trace/diagonal keeps the divisor >= 1/2, so R's ~1 eps entries
    # give ~1 eps per component (0.5 eps seen)
    check(out, signed_like(q, out), 2 * EPS, "from_matrix(to_matrix(q))")


@PROPS
@given(q=UNIT_Q, s=SCALES, v=vectors())
def test_rotate_is_matrix_times_vector(t, q, s, v):
    q = s * q
    # both sides are |q|^2 R^ v, each to ~2 eps relative to |q|^2 |v| (R entries 1 eps + the
    # 3-term mat-vec; rotate's nested products): 4 eps apart (2 eps seen)
    check(t.rotate(q, v), t.to_matrix(q) @ v, 4 * EPS * n2(q) * np.linalg.norm(v), "rotate vs R v")


@PROPS
@given(q=UNIT_Q, v=vectors())
def test_rotate_preserves_length(t, q, v):
    nv = np.linalg.norm(v)
    # |q|^2 = 1 +- 1 eps, rotate's rounding ~2 eps, the two norms 1/2 eps each (2 eps seen)
    check(np.linalg.norm(t.rotate(q, v)), nv, 4 * EPS * nv, "|rotate(q, v)|")


# ------------------------------------------------------------------------------ exp, log, power
@PROPS
@given(q=UNIT_Q, s=SCALES)
def test_exp_inverts_log(t, q, s):
    assume(not (q[0] < 0 and not q[1:].any()))  # the negative real axis: log's axis is arbitrary
    q = s * q
    # exp multiplies by e^(ln|q|): the half-ulp of ln|q| (|ln s| <= 18.5) turns into a relative
    # error |ln s| eps/2 (+ ulp(|ln|q||) granularity); angle and axis add <= 4 eps
    tol = (4 + abs(math.log(s))) * EPS * s
    check(t.exp(t.log(q)), q, tol, "exp(log(q))")


@PROPS
@given(rot=rotations())
def test_log_of_unit_is_pure_with_half_angle(t, rot):
    q, axis, angle, neg = rot
    out = t.log(q)
    # ln|q| with |q| = 1 +- 1 eps (rounded unit q): |ln|q|| <= 1 eps
    check(out[0], 0.0, EPS, "scalar part of log(unit q)")
    # |Im log q| = atan2(|v|, w) in [0, pi] (pi at q = -1); recomputing the norm rounds 1 eps
    assert np.linalg.norm(out[1:]) <= PI * (1 + 2 * EPS), out
    if q[1:].any():
        # log(q) = (0, axis angle/2), and for -q: (0, -axis (pi - angle/2)); atan2 of the rounded
        # q is within 2 eps relative of the angle (half-ulp inputs, hypot, atan2), plus
        # subnormal slack where the vector part is subnormal
        half = (PI - angle / 2) if neg else angle / 2
        want = (-1 if neg else 1) * unit_axis(axis) * half
        check(out[1:], want, 3 * EPS * half + 2 * SUB, "Im log(q)")


def _exact_norm(v):
    with mpmath.workdps(40):
        return mpmath.sqrt(sum(mpmath.mpf(float(c)) ** 2 for c in v))


@PROPS
@given(axis=AXES, angle=ANGLES)
def test_to_rotvec_inverts_from_rotvec(t, axis, angle):
    r = unit_axis(axis) * angle
    margin = mpmath.pi - _exact_norm(r)
    # |r| < pi strictly.  Within ~8 eps of pi the rounding of |r| inside from_rotvec may cross
    # w = 0 and to_rotvec then returns the other representative r - 2 pi r^ of the same rotation
    # (ill-conditioned, not a defect; seen at |r| = pi - 4.4e-16 about a random axis): keep those
    # only where |r| is computed exactly (one nonzero component); from_rotvec(to_rotvec(q))
    # covers the half-turns
    assume(margin > 0 and (margin > 64 * EPS or np.count_nonzero(r) == 1))
    out = t.to_rotvec(t.from_rotvec(r))
    # sin/cos of |r|/2 to 1 eps, atan2 and the axis 2 eps: relative to |r|; subnormal r halves
    # to a rounded value, 2 ulps of absolute slack
    check(out, r, 4 * EPS * angle + 2 * SUB, "to_rotvec(from_rotvec(r))")


@PROPS
@given(q=UNIT_Q)
def test_from_rotvec_inverts_to_rotvec(t, q):
    r = t.to_rotvec(q)
    assert np.linalg.norm(r) <= PI * (1 + 2 * EPS), r
    # to_rotvec 3 eps relative, from_rotvec 2 eps: unit-size quaternion components
    check(t.from_rotvec(r), signed_like(q, t.from_rotvec(r)), 4 * EPS, "from_rotvec(to_rotvec(q))")
    if q[0] != 0:  # q and -q give bitwise the same input after to_rotvec's sign choice
        exact(t.to_rotvec(-q), r, "to_rotvec(-q)")


@PROPS
@given(q=UNIT_Q, s=SCALES)
def test_from_axis_angle_inverts_to_axis_angle(t, q, s):
    axis, angle = t.to_axis_angle(s * q)
    assert 0 <= angle <= PI and abs(np.linalg.norm(axis) - 1) <= 2 * EPS, (axis, angle)
    # to_axis_angle ~1 eps (scale-invariant), from_axis_angle sin/cos 1 eps (0.5 eps seen)
    check(
        t.from_axis_angle(axis, angle),
        signed_like(q, t.from_axis_angle(axis, angle)),
        2 * EPS,
        "from_axis_angle(to_axis_angle(q))",
    )


@PROPS
@given(axis=AXES, angle=ANGLES)
def test_to_axis_angle_inverts_from_axis_angle(t, axis, angle):
    a = unit_axis(axis)
    q = t.from_axis_angle(a, angle)
    axis2, angle2 = t.to_axis_angle(q)
    # 2 atan2(|v|, w) of the rounded q: 2 eps relative, 2 ulps of slack once v is subnormal
    check(angle2, angle, 2 * EPS * angle + 2 * SUB, "angle")
    if not q[1:].any():  # angle/2 underflowed sin(angle/2) axis to zero: the documented default
        exact(axis2, [1.0, 0.0, 0.0], "axis at angle 0")
    elif angle >= 1e-290:  # below, v = sin(angle/2) axis is subnormal and its direction rounded
        check(axis2, a, 2 * EPS, "axis")  # v/|v| of the rounded v: 1 eps + hypot's 1/2 (0.5 seen)


@PROPS
@given(q=UNIT_Q, s=SCALES)
def test_power_zero_and_one(t, q, s):
    assume(not (q[0] < 0 and not q[1:].any()))  # negative real axis: power(q, 1) picks an axis
    q = s * q
    # |q|^0 = 1 and angle 0 * theta = 0 exactly: cos 0 = 1, sin 0 = 0
    check(t.power(q, 0.0), IDENTITY, 0.0, "power(q, 0)")
    # |q|^1 via exp(ln|q|): as exp(log q), the half-ulp of ln|q| becomes |ln s| eps/2 relative
    check(t.power(q, 1.0), q, (4 + abs(math.log(s))) * EPS * s, "power(q, 1)")


@PROPS
@given(q=UNIT_Q, a=st.floats(-3, 3), b=st.floats(-3, 3))
def test_power_adds_exponents(t, q, a, b):
    lhs = t.multiply(t.power(q, a), t.power(q, b))
    # the angles t theta (theta <= pi) are each within (|t| pi/2 + 1) eps absolute (rounding of
    # theta, of the product and of sin/cos); a + b rounds once more; the product 2 eps
    tol = (4 + 2 * (abs(a) + abs(b))) * EPS
    check(lhs, t.power(q, a + b), tol, "power(q, a) (x) power(q, b)")


# ------------------------------------------------------------------------------ interpolation
@PROPS
@given(pq=pairs())
def test_slerp_endpoints(t, pq):
    q0, q1, _ = pq
    # t = 0: (q1 q0*)^0 = identity exactly, times q0: the product rounds once per component
    check(t.slerp(q0, q1, 0.0), q0, 2 * EPS, "slerp(t=0)")
    check(t.slerp_shortest(q0, q1, 0.0), q0, 2 * EPS, "slerp_shortest(t=0)")
    # t = 1: exp(log(q1 q0*)) q0 = q1: two products 1 eps each, exp(log) ~1 eps (1.5 eps seen)
    check(t.slerp(q0, q1, 1.0), q1, 4 * EPS, "slerp(t=1)")
    # the flip is decided on the target's own dot (same summation order), exact at |dot| ~ eps too
    check(t.slerp_shortest(q0, q1, 1.0), -q1 if t.dot(q0, q1) < 0 else q1, 4 * EPS, "slerp_shortest(t=1)")


@PROPS
@given(pq=pairs(), u=st.floats(-1, 2))
def test_slerp_shortest_ignores_sign_of_q1(t, pq, u):
    q0, q1, _ = pq
    # at q0 . q1 = 0 exactly neither call flips (0 < 0 is false): two different, equally short
    # half-turn paths; elsewhere exactly one call flips and both see bitwise the same q1
    assume(t.dot(q0, q1) != 0)  # dot(q0, -q1) = -dot(q0, q1) exactly: negated products, same order
    exact(t.slerp_shortest(q0, -q1, u), t.slerp_shortest(q0, q1, u), "slerp_shortest(q0, -q1)")


@PROPS
@given(pq=pairs(), u=st.floats(0, 1))
def test_slerp_constant_angular_rate(t, pq, u):
    q0, q1, _ = pq
    d = t.distance_intrinsic(q0, q1)
    # slerp's output is a rounded unit-size quaternion (~1 eps absolute per component) and the
    # distance of nearby doubles is only known to that absolute precision; the angles u d carry
    # 2 eps relative (2 eps seen in all)
    tol = 4 * EPS + 2 * EPS * d
    check(t.distance_intrinsic(q0, t.slerp_shortest(q0, q1, u)), u * d, tol, "d(q0, slerp(u))")
    check(t.distance_intrinsic(t.slerp_shortest(q0, q1, u), q1), (1 - u) * d, tol, "d(slerp(u), q1)")


# ------------------------------------------------------------------------------ metrics
METRICS = ("distance_euclidean", "distance_intrinsic", "distance_inner")
DISTANCE_MAX = {"distance_euclidean": math.sqrt(2), "distance_intrinsic": PI / 2, "distance_inner": 1.0}


@PROPS
@given(pq=pairs(), s0=SCALES, s1=SCALES)
def test_metrics_symmetric_in_range_sign_invariant(t, pq, s0, s1):
    q, p = pq[0] * s0, pq[1] * s1
    for m in METRICS:
        d = getattr(t, m)(q, p)
        # the exact distance is within the range; the computed one within the op's tolerance
        # of it (distance_inner = 1 + 2 eps at a pair exactly 180 deg apart, found by the
        # pure-path run), and the bound itself rounds once
        assert 0 <= d <= DISTANCE_MAX[m] * (1 + EPS) + spec.OPS[m].tolerance_eps * EPS * DISTANCE_MAX[m], (m, d)

        # symmetric formulas evaluated in another order (.../|q|/|p| vs .../|p|/|q|, the
        # |q| != |p| correction on one side): 2 eps relative, and for nearby rotations each
        # evaluation keeps the normalization's rounding, < 1/2 eps absolute (0.27 eps seen at
        # q vs 10^0.25 q, exact distance 1.6e-18), so 1 eps absolute apart
        # (relative to the larger of the two: at d = 1 - 2 eps vs 1 + eps, found by the
        # compiled-path run, the two are exactly 3 eps apart)
        def budget(other, d=d):
            return 2 * EPS * max(d, other) + EPS

        d_pq = getattr(t, m)(p, q)
        check(d_pq, d, budget(d_pq), f"{m} symmetric")
        # all three take min over |q^ - p^|^2 and |q^ + p^|^2, computed by the same formula on
        # different sums: negation swaps the two, so near a half turn (both equal) min() picks
        # the other rounding; same budget as for symmetry
        for name, other in ((f"{m}(-q, p)", getattr(t, m)(-q, p)), (f"{m}(q, -p)", getattr(t, m)(q, -p))):
            check(other, d, budget(other), name)
        exact(getattr(t, m)(-q, -p), d, f"{m}(-q, -p)")  # every sum and difference negated exactly


@PROPS
@given(pq=pairs(), s0=SCALES, s1=SCALES)
def test_metrics_zero_iff_same_rotation(t, pq, s0, s1):
    q, p, theta = pq
    for m in METRICS:
        f = getattr(t, m)
        assert f(s0 * q, s0 * q) == 0 and f(s0 * q, -s0 * q) == 0, m  # identical normalized inputs
        # q vs s q: normalizing each rounds it by <= 1.5 eps; d_inner is quadratic in that
        check(f(s0 * q, s1 * q), 0.0, 4 * EPS, f"{m}(q, s q)")
        if theta > 64 * EPS:  # relative angle beyond the rounding of q and p: must be positive
            assert f(s0 * q, s1 * p) > 0, (m, q, p, theta)


@PROPS
@given(pq=pairs(), s0=SCALES, s1=SCALES)
def test_metrics_match_relative_angle_and_each_other(t, pq, s0, s1):
    q, p, theta = pq
    h = theta / 2  # half the relative angle, theta in [0, pi]
    de, di, dn = (getattr(t, m)(s0 * q, s1 * p) for m in METRICS)
    # q and p are rounded unit quaternions (<= 1/2 eps per component): their distance is known
    # to ~2 eps absolute; the metrics add ~2 eps each.  d_inner = 2 sin^2(h/2) moves by
    # 2 sin(h) times the error in h
    check(di, h, 4 * EPS, "distance_intrinsic vs theta/2")
    check(de, 2 * math.sin(h / 2), 4 * EPS, "distance_euclidean vs 2 sin(theta/4)")
    check(dn, 2 * math.sin(h / 2) ** 2, 4 * EPS * (math.sin(h) + EPS), "distance_inner vs 1 - cos(theta/2)")
    # consistency on the same doubles (no input rounding between them): relative accuracy,
    # 4 eps each side (squaring doubles the relative error of d_euclid) -- where the norms are
    # alike.  Otherwise the spec normalizes first (metrics._e_f), exact to ~1 eps absolute in
    # q^ - p^, and two programs may round it differently (one falls back to the full range
    # where |q^ - p^|^2 underflows): an absolute error d <= 2 eps in d_euclid moves
    # d_euclid^2 / 2 by d_euclid d + d^2 / 2 and 2 asin(d_euclid / 2) by ~d, for each of the two
    alike = s0 < 2 * s1 and s1 < 2 * s0
    d = 0.0 if alike else 2 * EPS
    check(dn, de * de / 2, 6 * EPS * dn + 2 * (de * d + d * d / 2) + SUB, "d_inner = d_euclid^2 / 2")
    check(di, 2 * math.asin(de / 2), 6 * EPS * di + 2 * d + SUB, "d_intrinsic = 2 asin(d_euclid / 2)")


# ------------------------------------------------------------------------------ kinematics
DTS = st.one_of(st.sampled_from([1e-3, 0.01, 1.0, -0.5, 1e-150]), _pow10(-6, 1))


@st.composite
def steps(draw, max_step=10.0):
    """(omega, dt) with |omega dt| an edge angle (tiny, near pi, pi) or uniform up to max_step."""
    axis, dt = unit_axis(draw(AXES)), draw(DTS)
    step = draw(st.one_of(ANGLES, st.floats(0, max_step)))
    return axis * (step / dt), dt


@PROPS
@given(q=UNIT_Q, w=vectors(-10, 10))
def test_qdot_body_world_agree(t, q, w):
    # 1/2 q (x) w_b = 1/2 (R w_b) (x) q: rotate ~2 eps |w|, each product ~1 eps |w| (1 eps seen)
    check(t.qdot_body(q, w), t.qdot_world(q, t.rotate(q, w)), 3 * EPS * np.linalg.norm(w), "qdot")


@PROPS
@given(q=UNIT_Q, wdt=steps())
def test_integrate_body_world_agree(t, q, wdt):
    w, dt = wdt
    step = np.linalg.norm(w) * abs(dt)
    # the rotated omega differs by 4 eps relative, which moves the angle |w dt|/2 by 2 eps step;
    # exp and the product 4 eps more
    check(
        t.integrate_body(q, w, dt),
        t.integrate_world(q, t.rotate(q, w), dt),
        (6 + 2 * step) * EPS,
        "integrate_body vs integrate_world",
    )


@PROPS
@given(q=UNIT_Q, wdt=steps(max_step=3.0))
def test_omega_body_inverts_integrate_body(t, q, wdt):
    w, dt = wdt
    step = np.linalg.norm(w) * abs(dt)
    assume(step < PI - 1e-6)
    q1 = t.integrate_body(q, w, dt)
    # omega_body is the seed's finite difference 2 Im(q0* q1)/dt (eq. 18), not a logarithm: for
    # the exact step it returns w sin(|w dt|/2) / (|w dt|/2), which is w only to first order.
    # The property it does satisfy, with q0* q1 rounded to ~4 eps absolute, 2/dt amplified:
    factor = math.sin(step / 2) / (step / 2) if step > 0 else 1.0
    check(
        t.omega_body(q, q1, dt),
        factor * w,
        4 * EPS / abs(dt) + 4 * EPS * np.linalg.norm(w),
        "omega_body(q, integrate_body(q, w, dt)) = sinc w",
    )
    if step < 1e-8:  # then 1 - sinc = step^2/24 < eps/2: omega_body returns w itself
        check(t.omega_body(q, q1, dt), w, 4 * EPS / abs(dt) + 4 * EPS * np.linalg.norm(w), "omega_body = w")
    # the exact inverse: 2 log(q0* q1)/dt = to_rotvec(q0* q1)/dt = w for |w dt| < pi
    check(
        t.to_rotvec(t.multiply(t.conjugate(q), q1)) / dt,
        w,
        4 * EPS / abs(dt) + 4 * EPS * np.linalg.norm(w),
        "to_rotvec(q0* q1)/dt",
    )


INTEGRATORS = [
    "integrate_body",
    "integrate_world",
    "integrate_euler_body",
    "integrate_euler_world",
    "integrate_rk4_body",
    "integrate_rk4_world",
]


@PROPS
@given(q=UNIT_Q, s=SCALES, wdt=steps())
def test_integrators_keep_norm(t, q, s, wdt):
    w, dt = wdt
    for name in INTEGRATORS:
        out = getattr(t, name)(s * q, w, dt)
        # exponential map: |q| times a unit factor (cos^2 + sin^2 with 1 eps each) and the
        # product 1 eps (1.7 eps seen); Euler/RK4 normalize their result: 1.5 eps (1 eps seen)
        want = s if name in INTEGRATORS[:2] else 1.0
        check(math.sqrt(n2(out)), want, (3 if name in INTEGRATORS[:2] else 2) * EPS * want, f"|{name}|")


# ------------------------------------------------------------------------------ attitude errors
@PROPS
@given(q=UNIT_Q)
def test_attitude_errors_zero_at_reference(t, q):
    for ref in (q, -q):  # -q is the same attitude
        # 1 - (q . q)^2 with q . q = 1 +- 1 eps (rounded unit q): 2 eps, + the rounding of 1 -
        check(t.attitude_error_dot(q, ref), 0.0, 4 * EPS, "attitude_error_dot")
        # Im(q* (x) q): the printed product pairs the terms as (a b - b a): exact zeros, and
        # to_rotvec maps a zero vector part to zero exactly
        exact(t.attitude_error_vec(q, ref), np.zeros(3), "attitude_error_vec")
        exact(t.attitude_error_rotvec(q, ref), np.zeros(3), "attitude_error_rotvec")


@PROPS
@given(pq=pairs())
def test_attitude_errors_sign_invariant(t, pq):
    q, ref, _ = pq
    # e = ref* (x) q flips sign exactly with q or ref; every residual depends on e only through
    # (e . e) or the sign choice sign(w_e) e, so the flip cancels bitwise.  At w_e = +-0 (a half
    # turn) the sign choice sees +0 both times and the two representatives +-axis are both valid
    # w of ref* (x) q as spec.vocabulary.hamilton groups it, (r0 q0 + r3 q3) + (r1 q1 + r2 q2): the
    # same roundings (x - (-y) = x + y exactly)
    w_e = (float(ref[0]) * float(q[0]) + float(ref[3]) * float(q[3])) + (
        float(ref[1]) * float(q[1]) + float(ref[2]) * float(q[2])
    )
    for name in ("attitude_error_dot", "attitude_error_vec", "attitude_error_rotvec"):
        f = getattr(t, name)
        want = f(q, ref)
        if name == "attitude_error_dot" or w_e != 0:
            exact(f(-q, ref), want, f"{name}(-q, ref)")
            exact(f(q, -ref), want, f"{name}(q, -ref)")
        exact(f(-q, -ref), want, f"{name}(-q, -ref)")
