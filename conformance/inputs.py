"""Input values for the conformance cases, built in high precision and rounded once.

An "angle 1e-300 about (1, 1, 1)/sqrt 3" quaternion is the double nearest to that rotation
(mpmath at 60 digits, one rounding).  Every argument of every spec entry gets its values
from its *role*: quaternions and matrices by shape, the other arguments by name through
the one table :data:`ROLES` (t, dt, axis, angle, ...), or by the role its spec entry names
(``input_roles``: :data:`NAMED_ROLES`); what each op does with them is a field of its spec
entry, never decided here.  A role may tag its values wherever they appear
(``Role.value_tags``: slerp's t outside [0, 1] is "t-outside" in random cases too).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import mpmath

NAN, INF = math.nan, math.inf
SMALL_ANGLES = [1e-3, 1e-4, 1e-5, 1.5e-7, 2e-8, 1e-10, 1e-15, 1e-300, 5e-324]
NEAR_PI = ["pi-1e-3", "pi-1e-6", "pi-1e-9", "pi", "pi+1e-9"]
AXES = {
    "x": (1, 0, 0),
    "y": (0, 1, 0),
    "z": (0, 0, 1),
    "(1,-1,0)/sqrt2": (1, -1, 0),
    "(0.6,-0.8,0)": (mpmath.mpf("0.6"), mpmath.mpf("-0.8"), 0),
    "(1,1,1)/sqrt3": (1, 1, 1),
    "generic": (mpmath.mpf("0.3"), mpmath.mpf("-0.5"), mpmath.mpf("0.8")),
}


# ------------------------------------------------------------------ exact constructions
def angle_value(spec):
    """An angle given as a number or as "pi", "pi-1e-9", ... (exact at 60 digits)."""
    with mpmath.workdps(60):
        if isinstance(spec, str):
            _, _, delta = spec.partition("pi")
            d = mpmath.mpf(delta) if delta else 0
            return mpmath.pi + d
        return mpmath.mpf(spec)


def quat_axis_angle(axis, angle):
    """Nearest doubles to the unit quaternion of rotation ``angle`` about ``axis``."""
    with mpmath.workdps(60):
        a = [mpmath.mpf(c) for c in axis]
        n = mpmath.sqrt(sum(c * c for c in a))
        th = angle_value(angle) / 2
        s = mpmath.sin(th)
        return [float(mpmath.cos(th))] + [float(s * c / n) for c in a]


def unit_quat(q):
    """Nearest doubles to q / |q| (exact division)."""
    with mpmath.workdps(60):
        m = [mpmath.mpf(c) for c in q]
        n = mpmath.sqrt(sum(c * c for c in m))
        return [float(c / n) for c in m]


def matrix_of(q):
    """Nearest doubles to the rotation matrix of the exact unit quaternion along q."""
    with mpmath.workdps(60):
        w, x, y, z = [mpmath.mpf(c) for c in q]
        n2 = w * w + x * x + y * y + z * z
        w, x, y, z = [c / mpmath.sqrt(n2) for c in (w, x, y, z)]
        R = [
            w * w + x * x - y * y - z * z,
            2 * (x * y - w * z),
            2 * (w * y + x * z),
            2 * (x * y + w * z),
            w * w - x * x + y * y - z * z,
            2 * (y * z - w * x),
            2 * (x * z - w * y),
            2 * (w * x + y * z),
            w * w - x * x - y * y + z * z,
        ]
        return [float(r) for r in R]


def hamilton_exact(q, p):
    """Nearest doubles to the exact Hamilton product q (x) p of two double quaternions."""
    with mpmath.workdps(60):
        qw, qx, qy, qz = [mpmath.mpf(c) for c in q]
        pw, px, py, pz = [mpmath.mpf(c) for c in p]
        r = [
            qw * pw - qx * px - qy * py - qz * pz,
            qx * pw + qw * px - qz * py + qy * pz,
            qy * pw + qz * px + qw * py - qx * pz,
            qz * pw - qy * px + qx * py + qw * pz,
        ]
        return [float(c) for c in r]


def scaled_axis(axis, length):
    """Nearest doubles to length * axis / |axis| (length a number or "pi-...")."""
    with mpmath.workdps(60):
        a = [mpmath.mpf(c) for c in axis]
        n = mpmath.sqrt(sum(c * c for c in a))
        L = angle_value(length)
        return [float(L * c / n) for c in a]


def neg(q):
    return [-c for c in q]


def unit(v):
    n = sum(c * c for c in v) ** 0.5
    return [c / n for c in v]


def scaled(v, s):
    return [c * s for c in v]


def random_unit_quat(rng):
    while True:
        q = [rng.gauss(0, 1) for _ in range(4)]
        n = sum(c * c for c in q) ** 0.5
        if n > 1e-3:
            return [c / n for c in q]


def random_vec(rng, scale=1.0):
    return [rng.gauss(0, scale) for _ in range(3)]


# ------------------------------------------------------------ quaternions and matrices
def edge_quats():
    """(tags, id, q) for the quaternion edge cases of FIELD-NOTES.md items 1-5."""
    out = [
        (["identity"], "identity", [1.0, 0.0, 0.0, 0.0]),
        (["identity", "antipodal"], "-identity", [-1.0, 0.0, 0.0, 0.0]),
        (["identity", "signed-zero"], "identity-negzero", [1.0, -0.0, -0.0, -0.0]),
    ]
    for ang in SMALL_ANGLES:
        for axn in ("x", "generic", "(1,1,1)/sqrt3"):
            q = quat_axis_angle(AXES[axn], ang)
            out.append((["small-angle"], f"angle={ang:g}@{axn}", q))
            out.append((["small-angle", "antipodal"], f"-angle={ang:g}@{axn}", neg(q)))
    for ang in NEAR_PI:
        for axn in ("x", "(1,-1,0)/sqrt2", "(0.6,-0.8,0)", "(1,1,1)/sqrt3"):
            q = quat_axis_angle(AXES[axn], ang)
            out.append((["near-pi"], f"angle={ang}@{axn}", q))
            out.append((["near-pi", "antipodal"], f"-angle={ang}@{axn}", neg(q)))
    # exactly 180 deg with w = +0.0 and -0.0
    out.append((["near-pi", "signed-zero"], "180@x,w=+0", [0.0, 1.0, 0.0, 0.0]))
    out.append((["near-pi", "signed-zero"], "180@x,w=-0", [-0.0, 1.0, 0.0, 0.0]))
    out.append((["near-pi", "signed-zero"], "180@(0.6,-0.8,0),w=-0", [-0.0, 0.6, -0.8, 0.0]))
    # either side of the spec's series thresholds (spec/functions.py): the log's
    # max|v_i| < w/40 and exp's |v|^2 < 0.1, each at a relative distance of 1e-12
    with mpmath.workdps(60):
        for side, f in (("below", 1 - 1e-12), ("above", 1 + 1e-12)):
            c = 0.025 * f
            out.append((["branch-threshold"], f"log-series {side}@x", unit_quat([1, c, 0, 0])))
            out.append((["branch-threshold"], f"log-series {side}@generic", unit_quat([1, c, -c * 0.5, c * 0.25])))
            out.append(
                (["branch-threshold", "non-unit"], f"exp-series {side}", [0.0, float(mpmath.sqrt(0.1 * f)), 0.0, 0.0])
            )
    base = quat_axis_angle(AXES["generic"], 0.7)
    for s in (1e-8, 1e8, 1 + 1e-7, 1 - 1e-7):
        out.append((["non-unit"], f"generic*{s:.8g}", scaled(base, s)))
    small = quat_axis_angle(AXES["generic"], 1e-5)
    out.append((["non-unit", "small-angle"], "small*1e8", scaled(small, 1e8)))
    out.append((["non-unit", "small-angle"], "small*1e-8", scaled(small, 1e-8)))
    return out


# A matrix that is not a rotation is tagged "non-rotation" and, as a non-unit quaternion
# is, "non-unit": the category of a verdict (conformance.judge.category) and
# `--exclude-tags non-unit` name both by the one word.
NON_ROTATION = ("non-rotation", "non-unit")


def edge_matrices():
    """Rotation matrices hitting each from_matrix branch, ties, exact 180 deg, det = -1."""
    out = []
    for tags, cid, q in edge_quats():
        if "non-unit" in tags:
            continue
        out.append((tags + ["matrix"], cid, matrix_of(q)))
    exact = {
        "180@x": [1, 0, 0, 0, -1, 0, 0, 0, -1],
        "180@y": [-1, 0, 0, 0, 1, 0, 0, 0, -1],
        "180@z": [-1, 0, 0, 0, -1, 0, 0, 0, 1],
        "180@(1,-1,0)/sqrt2": [0, -1, 0, -1, 0, 0, 0, 0, -1],
        "180@(1,1,0)/sqrt2": [0, 1, 0, 1, 0, 0, 0, 0, -1],
        "90@z": [0, -1, 0, 1, 0, 0, 0, 0, 1],
        "120@(1,1,1)": [0, 0, 1, 1, 0, 0, 0, 1, 0],
    }
    for cid, R in exact.items():
        tie = "branch-tie" if "180@(1" in cid or "120" in cid else "exact"
        out.append((["matrix", "exact", tie], cid, [float(r) for r in R]))
    out.append((["matrix", *NON_ROTATION, "det=-1"], "det=-1 (-I)", [-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0]))
    out.append((["matrix", *NON_ROTATION, "det=-1"], "reflection z", [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0]))
    out.append((["matrix", *NON_ROTATION], "2*I", [2.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 2.0]))
    return out


def pair_cases():
    """(tags, id, q0, q1) pairs for two-quaternion entries (slerp, distances, omega)."""
    out = []
    q = quat_axis_angle(AXES["generic"], 0.9)
    out.append((["identical"], "identical", q, list(q)))
    out.append((["antipodal"], "q,-q", q, neg(q)))
    # (a rounded 180 deg pair is left out: its dot product's sign is rounding noise, so
    # branch decisions such as slerp_shortest's are ambiguous; "180 apart exact" covers it)
    for ang in (1e-300, 1e-15, 1e-8, 1e-4, 0.5, "pi-1e-9"):
        r = quat_axis_angle(AXES["(1,1,1)/sqrt3"], ang)
        q1 = hamilton_exact(r, q)
        if isinstance(ang, str):
            tag = "near-pi"
        else:
            tag = "small-angle" if ang < 1e-3 else "generic"
        out.append(([tag], f"apart={ang}", q, q1))
        out.append(([tag, "antipodal"], f"apart={ang},-q1", q, neg(q1)))
    for d in (0.99, 0.9995, 1 - 2.0**-52, -(1 - 2.0**-52)):
        # a pair with dot product d (rotation about x)
        with mpmath.workdps(60):
            half = mpmath.acos(d)
        q1 = quat_axis_angle((1, 0, 0), 2 * float(half))
        out.append((["dot"], f"dot={d!r}", [1.0, 0.0, 0.0, 0.0], q1))
    out.append((["near-pi"], "180 apart exact", [1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]))
    pair = [c * 0.25 for c in hamilton_exact(quat_axis_angle(AXES["x"], 0.3), q)]
    out.append((["non-unit"], "scaled pair", scaled(q, 3.0), pair))
    return out


# -------------------------------------------------------------------- bad values
# Ordinary values for the arguments that are not the bad one of a bad-input case.
ORDINARY_Q = quat_axis_angle(AXES["generic"], 0.7)
ORDINARY_P = quat_axis_angle(AXES["(1,1,1)/sqrt3"], 1.9)
ORDINARY_V = [0.3, -0.5, 0.8]
ORDINARY_R = matrix_of(ORDINARY_Q)


def bad_quats(base=ORDINARY_Q):
    """(tags, id, q) bad quaternions; the scaled ones point along ``base`` (the argument's
    ordinary value, so a scaled q is never a rotation near the other argument: two
    nearby rotations of very different norms are a documented accuracy limit of the
    distances, not a bad input)."""
    q = ORDINARY_Q
    return [
        (["nan-inf"], "w=nan", [NAN, q[1], q[2], q[3]]),
        (["nan-inf"], "x=nan", [q[0], NAN, q[2], q[3]]),
        (["nan-inf"], "all nan", [NAN, NAN, NAN, NAN]),
        (["nan-inf"], "w=+inf", [INF, 0.0, 0.0, 0.0]),
        (["nan-inf"], "w=-inf", [-INF, 0.0, 0.0, 0.0]),
        (["nan-inf"], "y=+inf", [q[0], q[1], INF, q[3]]),
        (["nan-inf"], "z=-inf,w=+inf", [INF, 0.0, 0.0, -INF]),
        (["nan-inf"], "x=inf,y=nan", [0.5, INF, NAN, 0.0]),
        (["zero"], "zero", [0.0, 0.0, 0.0, 0.0]),
        (["zero"], "-zero", [-0.0, -0.0, -0.0, -0.0]),
        (["subnormal"], "w=5e-324", [5e-324, 0.0, 0.0, 0.0]),
        (["subnormal"], "y=-5e-324", [0.0, 0.0, -5e-324, 0.0]),
        (["subnormal"], "generic*1e-310", scaled(base, 1e-310)),
        (["huge"], "generic*1e300", scaled(base, 1e300)),
        (["huge"], "generic*1e-300", scaled(base, 1e-300)),
        (["huge"], "w=1e300,v=1", [1e300, 1.0, -1.0, 0.5]),
    ]


def bad_vectors():
    v = ORDINARY_V
    return [
        (["nan-inf"], "x=nan", [NAN, v[1], v[2]]),
        (["nan-inf"], "all nan", [NAN, NAN, NAN]),
        (["nan-inf"], "x=+inf", [INF, 0.0, 0.0]),
        (["nan-inf"], "y=-inf", [0.1, -INF, 0.2]),
        (["zero"], "zero", [0.0, 0.0, 0.0]),
        (["zero"], "-zero", [-0.0, -0.0, -0.0]),
        (["subnormal"], "x=5e-324", [5e-324, 0.0, 0.0]),
        (["subnormal"], "generic*1e-310", scaled(v, 1e-310)),
        (["huge"], "generic*1e300", scaled(v, 1e300)),
        (["huge"], "generic*1e-300", scaled(v, 1e-300)),
    ]


def bad_matrices():
    R = ORDINARY_R
    shear = [1.0, 0.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    with_nan = list(R)
    with_nan[4] = NAN
    with_inf = list(R)
    with_inf[0] = INF
    return [
        (["nan-inf", *NON_ROTATION, "NaN"], "R[1,1]=nan", with_nan),
        (["nan-inf", *NON_ROTATION, "NaN"], "all nan", [NAN] * 9),
        (["nan-inf", *NON_ROTATION], "R[0,0]=inf", with_inf),
        (["zero", *NON_ROTATION, "det<=0"], "zero", [0.0] * 9),
        (["zero", *NON_ROTATION, "det<=0"], "-zero", [-0.0] * 9),
        ([*NON_ROTATION, "det<=0"], "det=0 (rank 2)", [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]),
        ([*NON_ROTATION, "det<=0"], "-R (det=-1)", [-r for r in R]),
        ([*NON_ROTATION, "det<=0"], "reflection x", [-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]),
        ([*NON_ROTATION, "non-orthogonal"], "shear", shear),
        ([*NON_ROTATION, "non-orthogonal"], "R*(1+1e-8)", scaled(R, 1 + 1e-8)),
        ([*NON_ROTATION, "non-orthogonal"], "diag(1,2,3)", [1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 3.0]),
        ([*NON_ROTATION, "non-orthogonal", "subnormal"], "R*1e-310", scaled(R, 1e-310)),
        ([*NON_ROTATION, "non-orthogonal", "huge"], "R*1e300", scaled(R, 1e300)),
        ([*NON_ROTATION, "non-orthogonal", "huge"], "R*1e-300", scaled(R, 1e-300)),
    ]


_NONFINITE = [(["nan-inf"], "nan", NAN), (["nan-inf"], "+inf", INF), (["nan-inf"], "-inf", -INF)]


# ------------------------------------------------------------------------- roles
@dataclass(frozen=True)
class Role:
    """What an argument's values look like: ``edges()`` (tags, id, value) edge values,
    ``random(rng)`` one random ordinary value, ``ordinary`` the value it keeps while
    another argument is the bad one, ``bad()`` (tags, id, value) bad values (the "nan-inf"
    ones first, then the role's own), ``pairs()`` joint values of two such arguments."""

    edges: Callable
    random: Callable
    ordinary: object
    bad: Callable
    # (tags, id, x0, x1) values chosen together for an entry with two arguments of this
    # role (two quaternions, two directions), or None
    pairs: Callable | None = None
    # the tags a value of this role carries in every case it is in (random, edge, paired
    # or bad), decided by the value itself: value -> list of tags; None: none
    value_tags: Callable | None = None

    def tags_of(self, value) -> list:
        return list(self.value_tags(value)) if self.value_tags is not None else []


_VECTOR_EDGES = [
    (["zero"], "zero", [0.0, 0.0, 0.0]),
    (["small-angle"], "tiny-1e-300", [1e-300, -2e-300, 3e-300]),
    (["small-angle"], "tiny-1e-8", [1e-8, 0.0, 0.0]),
    (["unit"], "x", [1.0, 0.0, 0.0]),
    (["generic"], "generic", [0.3, -0.5, 0.8]),
]
_ROTVEC_EDGES = [
    (["near-pi"], "|r|=pi-1e-9@generic", scaled_axis(AXES["generic"], "pi-1e-9")),
    (["near-pi"], "|r|=pi@x", [float(mpmath.pi), 0.0, 0.0]),
    (["branch-threshold"], "|r|^2/4 just below 0.1", scaled_axis(AXES["generic"], 2 * 0.1**0.5 * (1 - 1e-12))),
    (["branch-threshold"], "|r|^2/4 just above 0.1", scaled_axis(AXES["generic"], 2 * 0.1**0.5 * (1 + 1e-12))),
]
_AXIS_EDGES = [(t, i, unit(v)) for t, i, v in _VECTOR_EDGES if i in ("x", "generic")] + [
    (["unit"], "(1,1,1)/sqrt3", unit([1, 1, 1]))
]

QUATERNION = Role(edge_quats, random_unit_quat, ORDINARY_Q, bad_quats, pair_cases)
MATRIX = Role(edge_matrices, lambda rng: matrix_of(random_unit_quat(rng)), ORDINARY_R, bad_matrices)
VECTOR = Role(lambda: list(_VECTOR_EDGES), random_vec, ORDINARY_V, bad_vectors)


def _bad_scalars():
    return _NONFINITE + [
        (["zero"], "-0", -0.0),
        (["subnormal"], "5e-324", 5e-324),
        (["huge"], "1e300", 1e300),
        (["huge"], "1e-300", 1e-300),
    ]


def _scalar_role(ordinary):
    return Role(
        lambda: [(["scalar"], f"{s:g}", s) for s in (0.0, 1.0, -2.5, 1e-300, 1e300)],
        lambda rng: rng.uniform(-3.0, 3.0),
        ordinary,
        _bad_scalars,
    )


SCALAR = _scalar_role(0.7)


def _uniform_role(name, ordinary):
    """random_uniform's r1, r2, r3: [0, 1) and outside it."""
    return Role(
        lambda: [([name], f"{name}={r}", r) for r in (0.0, 0.25, 0.5, 0.999999)],
        lambda rng: rng.random(),
        ordinary,
        lambda: (
            _NONFINITE + [(["r-outside"], f"{name}={r:g}", r) for r in (-0.5, 1.5)] + [(["zero"], f"{name}=-0", -0.0)]
        ),
    )


# a real parameter t: power's exponent, and (NAMED_ROLES["interpolation"]) slerp's t
T_ROLE = Role(
    lambda: [(["t"], f"t={t}", t) for t in (0.0, 0.5, 1.0, -0.5, 1.5)],
    lambda rng: rng.uniform(-0.5, 1.5),
    0.3,
    lambda: _NONFINITE + [(["t-outside"], f"t={t:g}", t) for t in (-1.0, 2.0, 10.0, -3.5)] + [(["zero"], "t=-0", -0.0)],
)


def t_outside(t) -> list:
    """["t-outside"] for an interpolation parameter that is not in [0, 1]: beyond it
    (extrapolation, +-inf included) or NaN (as a contract's t range counts it,
    conformance.contract), else []."""
    return [] if 0 <= t <= 1 else ["t-outside"]


# The one table of argument roles by name (the other names get VECTOR or SCALAR by shape).
ROLES = {
    "t": T_ROLE,  # power's exponent; slerp's t is NAMED_ROLES["interpolation"]
    "dt": Role(  # time step
        # (dt = 1e-150, not 1e-300: d out/d dt ~ 1/dt^2 would overflow and compare only
        # the rounding noise of Im(q1 q0*) against infinities)
        lambda: [(["dt"], f"dt={d:g}", d) for d in (0.01, 1.0, -0.5, 1e-150)],
        lambda rng: rng.uniform(0.001, 0.5),
        0.1,
        lambda: (
            _NONFINITE
            + [
                (["dt=0"], "dt=+0", 0.0),
                (["dt=0"], "dt=-0", -0.0),
                (["subnormal"], "dt=5e-324", 5e-324),
                (["huge"], "dt=1e300", 1e300),
                (["huge"], "dt=1e-300", 1e-300),
            ]
        ),
    ),
    "angle": Role(  # rotation angle in radians
        lambda: [(["angle"], f"angle={a}", float(angle_value(a))) for a in (0.0, 1e-300, 1e-8, 1.0, "pi", "pi-1e-9")],
        lambda rng: rng.uniform(-7.0, 7.0),
        0.7,
        _bad_scalars,
    ),
    "s": _scalar_role(2.0),  # a scale factor
    "axis": Role(lambda: list(_AXIS_EDGES), lambda rng: unit(random_vec(rng)), ORDINARY_V, bad_vectors),
    # rotation vectors: from_rotvec's and the Lie Jacobians' r, retract's step d
    "r": Role(lambda: _VECTOR_EDGES + _ROTVEC_EDGES + rotation_vector_edges(), random_vec, ORDINARY_V, bad_vectors),
    "d": Role(lambda: _VECTOR_EDGES + rotation_vector_edges(), random_vec, ORDINARY_V, bad_vectors),
    "angles": Role(lambda: _VECTOR_EDGES + euler_angle_edges(), random_vec, ORDINARY_V, bad_vectors),  # Euler angles
    # from_two_vectors' directions (any nonzero length)
    "a": Role(lambda: list(_VECTOR_EDGES), random_vec, ORDINARY_V, bad_vectors, lambda: direction_pairs()),
    "b": Role(lambda: list(_VECTOR_EDGES), random_vec, ORDINARY_V, bad_vectors, lambda: direction_pairs()),
    "r1": _uniform_role("r1", 0.3),
    "r2": _uniform_role("r2", 0.6),
    "r3": _uniform_role("r3", 0.8),
}


# Roles an entry names for an argument (spec.registry.op ``input_roles``) whose values are not
# those of its shape and name.
NAMED_ROLES = {
    # to_euler: the quaternions at and next to every sequence's gimbal lock as well
    "gimbal_lock": Role(lambda: edge_quats() + euler_lock_quats(), random_unit_quat, ORDINARY_Q, bad_quats),
    # slerp's t: power's values (the same cases), each outside [0, 1] tagged "t-outside"
    "interpolation": replace(T_ROLE, value_tags=t_outside),
}


def role(arg, op=None) -> Role:
    """The role of spec argument ``arg`` (a spec.registry.Arg) of entry ``op`` (a spec.registry.Op,
    whose ``input_roles`` name a role of :data:`NAMED_ROLES` for some arguments)."""
    named = (op.input_roles or {}).get(arg.name) if op is not None else None
    if named is not None:
        return NAMED_ROLES[named]
    if arg.shape == (4,):
        return QUATERNION
    if arg.shape == (3, 3):
        return MATRIX
    if arg.name in ROLES:
        return ROLES[arg.name]
    return VECTOR if arg.shape == (3,) else SCALAR


# ---------------------------------------------------- tangent space, Euler angles, two vectors
def rotation_vector_edges():
    """Rotation vectors on the tangent Jacobians' series threshold |r|^2 = 1 (both sides, at a
    relative distance of 1e-12) and near 2 pi, where the inverse Jacobians are singular.  The
    near-2-pi ones lie along x so that |r| is exact: about a generic axis the rounding of |r|
    alone moves 2 pi - |r| by ~1e-15, a relative change of 1e-15/(2 pi - |r|) in the inverse."""
    out = []
    for side, f in (("below", 1 - 1e-12), ("above", 1 + 1e-12)):
        out.append((["branch-threshold"], f"|r|^2 = 1 {side}@generic", scaled_axis(AXES["generic"], f)))
    two_pi = 2 * angle_value("pi")
    for delta in ("-1e-3", "-1e-6", ""):
        length = float(two_pi + (mpmath.mpf(delta) if delta else 0))
        out.append((["near-2pi"], f"|r|=2pi{delta}@x", [length, 0.0, 0.0]))
    out.append((["generic"], "|r|=4@generic", scaled_axis(AXES["generic"], 4)))
    return out


def euler_angle_edges():
    """Euler angle triples: the middle angle at every gimbal lock (0, pi, +-pi/2) and next to
    it (+-1e-9, and 1e-300 next to 0), the outer angles generic, at +-pi, or zero."""
    out = [(["euler"], "angles=0", [0.0, 0.0, 0.0]), (["euler"], "angles=big", [7.0, -8.5, 10.0])]
    pi = float(angle_value("pi"))
    for mid, label in ((0.0, "0"), (pi, "pi"), (pi / 2, "pi/2"), (-pi / 2, "-pi/2")):
        for d in (0.0, 1e-9, -1e-9):
            out.append((["euler", "gimbal-lock"], f"a1={label}{d:+g}", [0.3, mid + d, -0.7]))
    out.append((["euler", "gimbal-lock"], "a1=1e-300", [0.3, 1e-300, -0.7]))
    out.append((["euler"], "outer=+-pi", [pi, 0.4, -pi]))
    return out


def euler_lock_quats():
    """Quaternions at and next to the gimbal locks of every sequence, with the lock exact in
    doubles (non-unit on purpose: the angles are scale-free).  Proper sequences about axis A
    lock where x_B = x_k = 0 (a rotation about A) or w = x_A = 0 (a half-turn about an axis
    perpendicular to A); Tait-Bryan ones where w = +-x_B and x_A = +-x_C (middle angle
    +-pi/2).  Next to the lock: one component moved by 1e-9 relative, by 1 ulp, or 1e-300."""
    out = []
    for a in "xyz":
        rest = [c for c in "xyz" if c != a]
        about = {"w": 0.6, a: 0.8, rest[0]: 0.0, rest[1]: 0.0}
        half = {"w": 0.0, a: 0.0, rest[0]: 0.6, rest[1]: -0.8}
        for name, q, key, tiny in (("about", about, rest[0], 1e-300), ("half-turn", half, "w", -1e-300)):
            out.append(_lock(_AT_LOCK, f"lock {name} {a}", q))
            out.append(_lock(_NEXT_TO_LOCK, f"lock {name} {a}, {key} {tiny:+g}", {**q, key: tiny}))
            out.append(_lock(_NEXT_TO_LOCK, f"lock {name} {a}, {key} +1e-9", {**q, key: q[key] + 1e-9}))
    for b in "xyz":
        a, c = [x for x in "xyz" if x != b]
        for sb in (1, -1):
            for sc in (1, -1):
                q = {"w": 0.6, b: sb * 0.6, a: 0.8, c: sc * 0.8}
                label = f"lock w={'+' if sb > 0 else '-'}{b}, {c}={'+' if sc > 0 else '-'}{a}"
                out.append(_lock(_AT_LOCK, label, q))
                out.append(_lock(_NEXT_TO_LOCK, label + " +1ulp", {**q, b: math.nextafter(q[b], math.inf)}))
                out.append(_lock(_NEXT_TO_LOCK, label + " +1e-9", {**q, c: q[c] * (1 + 1e-9)}))
    return out


_AT_LOCK, _NEXT_TO_LOCK = ["gimbal-lock"], ["near-gimbal-lock"]


def _lock(tags, cid, comps):
    return list(tags), cid, [float(comps[k]) for k in "wxyz"]


def direction_pairs():
    """(tags, id, a, b) for the two-vector rotation: parallel and exactly antiparallel pairs
    (ratios exact in doubles), antiparallel +- tiny angles about a generic and an axis-aligned
    direction, ties of the perpendicular-axis choice, and lengths 1e-300 .. 1e300."""
    g = [0.3, -0.5, 0.8]
    out = [
        (["parallel"], "a=b", g, list(g)),
        (["parallel"], "b=4a", g, scaled(g, 4)),
        (["antiparallel"], "b=-a", g, neg(g)),
        (["antiparallel"], "b=-2a", g, scaled(g, -2)),
        (["antiparallel"], "(1,2,3),(-3,-6,-9)", [1.0, 2.0, 3.0], [-3.0, -6.0, -9.0]),
        (["antiparallel"], "x,-x", [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        (["antiparallel", "tie"], "(1,1,1),-(1,1,1)", [1.0, 1.0, 1.0], [-1.0, -1.0, -1.0]),
        (["antiparallel", "tie"], "(0,1,-1),-(0,1,-1)", [0.0, 1.0, -1.0], [0.0, -1.0, 1.0]),
        (["antiparallel", "huge"], "2^996 g,-2^-996 g", scaled(g, 2.0**996), scaled(g, -(2.0**-996))),
        (["orthogonal"], "x,y", [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        (["huge"], "1e-300 x,1e300 y", [1e-300, 0.0, 0.0], [0.0, 1e300, 0.0]),
        (["subnormal"], "5e-324 x,g", [5e-324, 0.0, 0.0], g),
    ]
    for delta in (1e-6, 1e-12, 1e-15):
        out.append((["near-antiparallel"], f"x,-x rotated {delta:g}", [1.0, 0.0, 0.0], [-1.0, delta, 0.0]))
        b = rotated(neg(g), (0.8, 0.0, -0.3), delta)
        out.append((["near-antiparallel"], f"g,-g rotated {delta:g}", g, scaled(b, 3)))
    out.append((["near-parallel"], "g,g rotated 1e-12", g, rotated(g, (0.8, 0.0, -0.3), 1e-12)))
    return out


def rotated(v, axis, angle):
    """Nearest doubles to v rotated by ``angle`` about ``axis`` (Rodrigues, 60 digits)."""
    with mpmath.workdps(60):
        k = [mpmath.mpf(c) for c in axis]
        n = mpmath.sqrt(sum(c * c for c in k))
        k = [c / n for c in k]
        x = [mpmath.mpf(c) for c in v]
        c, s = mpmath.cos(angle), mpmath.sin(angle)
        kx = [k[1] * x[2] - k[2] * x[1], k[2] * x[0] - k[0] * x[2], k[0] * x[1] - k[1] * x[0]]
        kv = sum(a * b for a, b in zip(k, x))
        return [float(x[i] * c + kx[i] * s + k[i] * kv * (1 - c)) for i in range(3)]
