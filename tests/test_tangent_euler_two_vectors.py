"""The issue-14 entries (spec/tangent.py, spec/euler.py, from_two_vectors in spec/rotation.py)
against independent references written out here in mpmath: the textbook closed forms of
the Lie Jacobians (Sola et al., "A micro Lie theory", eqs. 143-146), quaternion products of
axis rotations (seed eqs. 14 and 20), the rotation-matrix formulas for Euler angles, and the
defining properties of the two-vector rotation.  The spec is evaluated at 60 digits
(conformance.reference), never through a generated target, except where a test says it
checks a target."""

import math
import random

import mpmath
import numpy as np
import pytest
from _seed_math import qmul

import quatspec as qs
import spec
from conformance import reference
from conformance.inputs import direction_pairs, euler_lock_quats
from spec.euler import FRAMES, SEQUENCES

RNG = random.Random(14)
AGREE = mpmath.mpf(10) ** -45  # two 60-digit evaluations of the same function
# the spec's series are truncated below 1e-22 relative (spec/series.py)
AGREE_SERIES = mpmath.mpf(10) ** -21
EPS = 2.0**-52


def mp(x):
    return [mpmath.mpf(c) for c in x]


def conj(q):
    return [q[0], -q[1], -q[2], -q[3]]


def unit(x):
    n = mpmath.sqrt(sum(c * c for c in x))
    return [c / n for c in x]


def exp_rotvec(r):  # seed eq. 20: (cos(t/2), sin(t/2) r/t)
    t = mpmath.sqrt(sum(c * c for c in r))
    if t == 0:
        return [mpmath.mpf(1), 0, 0, 0]
    return [mpmath.cos(t / 2)] + [mpmath.sin(t / 2) * c / t for c in r]


def rotvec(q):  # 2 Im log(q), w >= 0, angle in [0, pi]
    q = unit(q)
    if q[0] < 0:
        q = [-c for c in q]
    s = mpmath.sqrt(sum(c * c for c in q[1:]))
    if s == 0:
        return [mpmath.mpf(0)] * 3
    return [2 * mpmath.atan2(s, q[0]) * c / s for c in q[1:]]


def rotate(q, v):
    return qmul(qmul(q, [0] + list(v)), conj(q))[1:]


def spec_out(name, inputs):
    out, _ = reference.evaluate(name, inputs)
    return [x for o in spec.OPS[name].outputs for x in out[o.name]]


def close(got, want, tol, scale=None):
    scale = scale if scale is not None else max([abs(w) for w in want] + [mpmath.mpf(1)])
    err = max(abs(g - w) for g, w in zip(got, want))
    assert err <= tol * scale, (
        mpmath.nstr(err, 5),
        [mpmath.nstr(g, 17) for g in got],
        [mpmath.nstr(w, 17) for w in want],
    )


# ------------------------------------------------------------------------ Lie Jacobians
def skew(r):
    return mpmath.matrix([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])


def textbook(name, r):
    r = mp(r)
    t = mpmath.sqrt(sum(c * c for c in r))
    K, eye = skew(r), mpmath.eye(3)
    if t == 0:
        return eye
    a = (1 - mpmath.cos(t)) / t**2
    b = (t - mpmath.sin(t)) / t**3
    c = 1 / t**2 - (1 + mpmath.cos(t)) / (2 * t * mpmath.sin(t))
    return {
        "right_jacobian": eye - a * K + b * K * K,
        "left_jacobian": eye + a * K + b * K * K,
        "right_jacobian_inverse": eye + K / 2 + c * K * K,
        "left_jacobian_inverse": eye - K / 2 + c * K * K,
    }[name]


def _rotation_vectors():
    out = [[0.0, 0.0, 0.0], [1e-300, -2e-300, 3e-300], [0.0, 0.0, 1e-8]]
    for k in range(40):
        length = 10 ** RNG.uniform(-9, 0.3) if k % 2 else RNG.uniform(0.9, 6.2)  # both sides of |r| = 1
        out.append([c * length for c in map(float, unit(mp([RNG.gauss(0, 1) for _ in range(3)])))])
    return out


LIE = ["right_jacobian", "right_jacobian_inverse", "left_jacobian", "left_jacobian_inverse"]


@pytest.mark.parametrize("name", LIE)
def test_lie_jacobians_equal_the_textbook_closed_forms(name):
    with mpmath.workdps(60):
        for r in _rotation_vectors():
            want = textbook(name, r)
            close(spec_out(name, {"r": r}), [want[i, j] for i in range(3) for j in range(3)], AGREE_SERIES)


def test_right_jacobian_is_the_derivative_of_exp_on_the_right():
    """Exp(r + dr) = Exp(r) Exp(J_r dr) + O(dr^2): J_r = d/dd rotvec(Exp(r)* Exp(r + d)) at 0,
    by central differences at 60 digits (step 1e-25, error ~1e-50)."""
    with mpmath.workdps(60):
        for r in _rotation_vectors()[3:12]:
            J = spec_out("right_jacobian", {"r": r})
            Jl = spec_out("left_jacobian", {"r": r})
            h = mpmath.mpf("1e-25")
            for j in range(3):
                col, coll = [], []
                for s in (1, -1):
                    d = [mpmath.mpf(0)] * 3
                    d[j] = s * h
                    q0, q1 = exp_rotvec(mp(r)), exp_rotvec([a + b for a, b in zip(mp(r), d)])
                    col.append(rotvec(qmul(conj(q0), q1)))
                    coll.append(rotvec(qmul(q1, conj(q0))))
                close(
                    [J[3 * i + j] for i in range(3)], [(a - b) / (2 * h) for a, b in zip(*col)], mpmath.mpf(10) ** -20
                )
                close(
                    [Jl[3 * i + j] for i in range(3)], [(a - b) / (2 * h) for a, b in zip(*coll)], mpmath.mpf(10) ** -20
                )


def test_inverse_jacobians_invert_and_left_is_right_transposed():
    with mpmath.workdps(60):
        for r in _rotation_vectors():
            Jr, Jri, Jl = (mpmath.matrix(3, 3) for _ in range(3))
            for name, m in (("right_jacobian", Jr), ("right_jacobian_inverse", Jri), ("left_jacobian", Jl)):
                out = spec_out(name, {"r": r})
                for i in range(3):
                    for j in range(3):
                        m[i, j] = out[3 * i + j]
            assert mpmath.mnorm(Jr * Jri - mpmath.eye(3), 1) < AGREE_SERIES * 10
            assert mpmath.mnorm(Jl - Jr.T, 1) < AGREE_SERIES


def test_inverse_jacobian_grows_like_one_over_distance_to_2pi():
    """The documented singularity: |J_r^-1| ~ 2/(2 pi - |r|) along x (|r| exact)."""
    with mpmath.workdps(60):
        for d in (1e-3, 1e-6):
            r = [float(2 * mpmath.pi) - d, 0.0, 0.0]
            big = max(abs(x) for x in spec_out("right_jacobian_inverse", {"r": r}))
            dist = 2 * mpmath.pi - mpmath.mpf(r[0])
            assert 1 < big * dist < 8


# ------------------------------------------------------------------------ retract, local
def test_retract_is_q_times_exp_d_and_local_inverts_it():
    with mpmath.workdps(60):
        for k in range(30):
            q = [RNG.gauss(0, 1) for _ in range(4)]
            d = [
                c * (10 ** RNG.uniform(-8, 0) if k % 2 else RNG.uniform(0.1, 3.1))
                for c in map(float, unit(mp([RNG.gauss(0, 1) for _ in range(3)])))
            ]
            got = spec_out("retract", {"q": q, "d": d})
            close(got, qmul(mp(q), exp_rotvec(mp(d))), AGREE_SERIES)
            qu = [float(c) for c in unit(mp(q))]
            p = [float(c) for c in got]
            close(spec_out("local", {"q": qu, "p": p}), rotvec(qmul(conj(mp(qu)), mp(p))), AGREE_SERIES)
            # local(q, retract(q, d)) = d for |d| < pi, for q and -q alike (rounding of p only)
            for sign in (1, -1):
                back = spec_out("local", {"q": [sign * c for c in qu], "p": p})
                close(back, mp(d), mpmath.mpf(10) ** -14)
            n = math.sqrt(sum(float(c) ** 2 for c in spec_out("local", {"q": qu, "p": [-c for c in p]})))
            assert n <= math.pi + 1e-15


# ----------------------------------------------------------------------------- Euler
def axis_quat(axis, t):
    e = [0, 0, 0]
    e["xyz".index(axis)] = 1
    return [mpmath.cos(t / 2)] + [mpmath.sin(t / 2) * c for c in e]


def compose(frame, seq, angles):
    """intrinsic: q_seq0(a0) q_seq1(a1) q_seq2(a2); extrinsic: q_seq2(a2) q_seq1(a1) q_seq0(a0)."""
    pairs = list(zip(seq, angles))
    if frame == "extrinsic":
        pairs.reverse()
    q = [mpmath.mpf(1), 0, 0, 0]
    for axis, t in pairs:
        q = qmul(q, axis_quat(axis, t))
    return q


SEQS = [(f, s) for f in FRAMES for s in SEQUENCES]


@pytest.mark.parametrize("frame,seq", SEQS, ids=[f"{f}_{s}" for f, s in SEQS])
def test_from_euler_is_the_product_of_axis_rotations(frame, seq):
    with mpmath.workdps(60):
        for _ in range(10):
            angles = [RNG.uniform(-7, 7) for _ in range(3)]
            close(spec_out(f"from_euler_{frame}_{seq}", {"angles": angles}), compose(frame, seq, mp(angles)), AGREE)


def _quats_for_euler():
    out = [[RNG.gauss(0, 1) for _ in range(4)] for _ in range(15)]
    out += [q for _, _, q in euler_lock_quats()]
    out += [[1.0, 0.0, 0.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [1.0, 1e-300, -2e-300, 0.0]]
    return out


@pytest.mark.parametrize("frame,seq", SEQS, ids=[f"{f}_{s}" for f, s in SEQS])
def test_to_euler_decomposes_q_within_its_ranges(frame, seq):
    """The angles rebuild +-q/|q| (at 60 digits: near the lock too, where they are the exact
    decomposition), lie in the documented ranges, and the third is 0 at exact lock."""
    proper = seq[0] == seq[2]
    with mpmath.workdps(60):
        for q in _quats_for_euler():
            a = spec_out(f"to_euler_{frame}_{seq}", {"q": q})
            want = unit(mp(q))
            got = compose(frame, seq, a)
            err = min(max(abs(g - s * w) for g, w in zip(got, want)) for s in (1, -1))
            assert err < AGREE, (q, a, mpmath.nstr(err, 5))
            # (-pi, pi]: -pi itself only where the exact angle is within ~1e-300 of it, which
            # 60 digits round to -pi (a tiny nonzero component); the negative real axis is +pi
            tiny = any(0 < abs(c) < 1e-290 for c in q)
            for x in (a[0], a[2]):
                assert -mpmath.pi <= x <= mpmath.pi and (x != -mpmath.pi or tiny), (q, a)
            lo, hi = (0, mpmath.pi) if proper else (-mpmath.pi / 2, mpmath.pi / 2)
            assert lo <= a[1] <= hi
            if a[1] in (lo, hi) and not tiny:  # (tiny: within 1e-300 of the lock, not at it)
                assert a[2] == 0, (q, a)


def test_to_euler_matches_the_rotation_matrix_formulas():
    """Intrinsic zyx (yaw, pitch, roll) = (atan2(R10, R00), asin(-R20), atan2(R21, R22)) and
    intrinsic zxz = (atan2(R02, -R12), acos(R22), atan2(R20, R21)), away from the locks."""
    with mpmath.workdps(60):
        for _ in range(20):
            qf = [RNG.gauss(0, 1) for _ in range(4)]
            w, x, y, z = unit(mp(qf))
            R = [
                [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
            ]
            zyx = [mpmath.atan2(R[1][0], R[0][0]), mpmath.asin(-R[2][0]), mpmath.atan2(R[2][1], R[2][2])]
            zxz = [mpmath.atan2(R[0][2], -R[1][2]), mpmath.acos(R[2][2]), mpmath.atan2(R[2][0], R[2][1])]
            close(spec_out("to_euler_intrinsic_zyx", {"q": qf}), zyx, mpmath.mpf(10) ** -40)
            close(spec_out("to_euler_intrinsic_zxz", {"q": qf}), zxz, mpmath.mpf(10) ** -40)
            # extrinsic xyz is intrinsic zyx with the angles reversed
            close(spec_out("to_euler_extrinsic_xyz", {"q": qf}), zyx[::-1], mpmath.mpf(10) ** -40)


@pytest.mark.parametrize("frame,seq", SEQS, ids=[f"{f}_{s}" for f, s in SEQS])
def test_gimbal_lock_sets_the_third_angle_to_zero_as_scipy(frame, seq):
    """Both locks of every sequence are among the exact-lock quaternions of the vector set;
    there the middle angle is exactly at the lock and the third angle of ``angles`` is 0."""
    proper = seq[0] == seq[2]
    hit = set()
    with mpmath.workdps(60):
        locks = (0, mpmath.pi) if proper else (-mpmath.pi / 2, mpmath.pi / 2)
        for _, _, q in (c for c in euler_lock_quats() if "gimbal-lock" in c[0]):  # exact locks
            a = spec_out(f"to_euler_{frame}_{seq}", {"q": q})
            if a[1] in locks:
                hit.add(a[1])
                assert a[2] == 0, (q, a)
    assert len(hit) == 2, (frame, seq, hit)


@pytest.mark.parametrize("frame,seq", SEQS, ids=[f"{f}_{s}" for f, s in SEQS])
def test_numpy_target_round_trips_euler_angles(frame, seq):
    """On the generated NumPy target: from_euler(to_euler(q)) is q or -q (to a few eps), at
    random, lock and near-lock quaternions, and to_euler(from_euler(a)) = a inside the ranges."""
    to_e, from_e = getattr(qs, f"to_euler_{frame}_{seq}"), getattr(qs, f"from_euler_{frame}_{seq}")
    quats = np.array([list(map(float, unit(mp(q)))) for q in _quats_for_euler()])
    back = from_e(to_e(quats))
    sign = np.where(np.sum(back * quats, axis=1) < 0, -1.0, 1.0)[:, None]
    assert np.max(np.abs(back * sign - quats)) < 8 * EPS
    rng = np.random.default_rng(14)
    proper = seq[0] == seq[2]
    angles = rng.uniform(-3.1, 3.1, (50, 3))
    angles[:, 1] = rng.uniform(0.1, 3.0, 50) if proper else rng.uniform(-1.5, 1.5, 50)
    assert np.max(np.abs(to_e(from_e(angles)) - angles)) < 64 * EPS  # conditioning ~1/sin(a1) or 1/cos(a1)


# ----------------------------------------------------------------------- two vectors
def test_from_two_vectors_is_the_smallest_rotation_taking_a_to_b():
    """rotate(q, a^) = b^ and w = cos(angle(a, b)/2) >= 0, for lengths 1e-300 .. 1e300 and
    the antiparallel, tied and near-antiparallel pairs of the vector set."""
    pairs = [(tuple(a), tuple(b)) for _, _, a, b in direction_pairs()]
    for _ in range(30):
        s, t = 10 ** RNG.uniform(-300, 300), 10 ** RNG.uniform(-300, 300)
        pairs.append(tuple([c * s for c in (RNG.gauss(0, 1) for _ in range(3))] for s in (s, t)))
    with mpmath.workdps(60):
        for a, b in pairs:
            q = spec_out("from_two_vectors", {"a": list(a), "b": list(b)})
            au, bu = unit(mp(a)), unit(mp(b))
            cos_ab = sum(x * y for x, y in zip(au, bu))
            # the antiparallel branch is taken where a x b is exactly 0, or where a^ + b^
            # rounds to 0 at 60 digits: a rotation within ~1e-60 of the exact one
            tol = mpmath.mpf(10) ** -40 if 1 + cos_ab > mpmath.mpf(10) ** -40 else mpmath.mpf(10) ** -25
            close(rotate(q, au), bu, tol)
            assert q[0] >= 0
            close([q[0]], [mpmath.sqrt(max(1 + cos_ab, 0) / 2)], tol)
            if 1 + cos_ab == 0:
                axis = q[1:]
                assert abs(sum(x * y for x, y in zip(axis, au))) < AGREE  # perpendicular to a


def test_from_two_vectors_antiparallel_axis_and_zero_inputs():
    with mpmath.workdps(60):
        # a x e_m for the smallest |a_m|: (1, 2, 3) -> e_x, so the axis is (0, 3, -2)/sqrt 13
        q = spec_out("from_two_vectors", {"a": [1.0, 2.0, 3.0], "b": [-2.0, -4.0, -6.0]})
        close(q, [0, 0, 3 / mpmath.sqrt(13), -2 / mpmath.sqrt(13)], AGREE)
        for a, b in (([0.0, 0.0, 0.0], [1.0, 2.0, 3.0]), ([1.0, 2.0, 3.0], [0.0, -0.0, 0.0])):
            assert spec_out("from_two_vectors", {"a": a, "b": b}) == [1, 0, 0, 0]


def test_from_two_vectors_approaches_the_half_turn_continuously():
    """Rotating b^ = -a^ away by delta in the plane normal to the defined axis n, the result
    tends to (0, n) linearly in delta (no jump at the branch)."""
    a = [1.0, 2.0, 3.0]
    with mpmath.workdps(60):
        n = [0, 3 / mpmath.sqrt(13), -2 / mpmath.sqrt(13)]
        au = unit(mp(a))
        m = [au[1] * n[2] - au[2] * n[1], au[2] * n[0] - au[0] * n[2], au[0] * n[1] - au[1] * n[0]]
        for delta in (1e-3, 1e-6, 1e-9):
            # b^ at pi - delta from a^ about n: a^ x b = sin(delta) n
            b = [float(-mpmath.cos(delta) * x - mpmath.sin(delta) * y) for x, y in zip(au, m)]
            q = spec_out("from_two_vectors", {"a": a, "b": b})
            assert abs(q[0]) < delta and max(abs(q[i + 1] - n[i]) for i in range(3)) < 2 * delta
