"""Inputs for every spec entry: seeded random cases and the edge cases of FIELD-NOTES.md.

Inputs are built in high precision (mpmath) and rounded once to doubles, so an "angle
1e-300 about (1, 1, 1)/sqrt 3" case is the double nearest to that rotation.  Every case
carries tags saying why it is there.
"""

from __future__ import annotations

import math
import random
import zlib
from dataclasses import dataclass

import mpmath

N_RANDOM = 50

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


@dataclass
class Case:
    id: str
    tags: list
    inputs: dict  # name -> float or list of floats (flat, row-major)

    @property
    def jacobian_checked(self) -> bool:
        return "near-singular" not in self.tags


def _near_negative_real_axis(q):
    return q[0] < 0 and max(abs(c) for c in q[1:]) < 1e-6 * abs(q[0])


def _near_antiparallel(a, b):
    """Within 1e-2 of antiparallel but not exactly (issue 14): there the rotation axis of
    from_two_vectors, and so its Jacobian ~ 1/|a^ + b^|, is known to eps/|a^ + b^| only."""
    if not all(math.isfinite(c) for c in a + b):
        return False
    with mpmath.workdps(60):
        ma, mb = [mpmath.mpf(c) for c in a], [mpmath.mpf(c) for c in b]
        na, nb = mpmath.sqrt(sum(c * c for c in ma)), mpmath.sqrt(sum(c * c for c in mb))
        if na == 0 or nb == 0:
            return False
        h = mpmath.sqrt(sum((x / na + y / nb) ** 2 for x, y in zip(ma, mb)))
        cross = [ma[1] * mb[2] - ma[2] * mb[1], ma[2] * mb[0] - ma[0] * mb[2], ma[0] * mb[1] - ma[1] * mb[0]]
        return h < mpmath.mpf("1e-2") and any(c != 0 for c in cross)


# Inputs within 1e-6 (relative) of an entry's singular set, where its Jacobian grows like 1/|v| and is
# only known to about eps / |sin(t theta)| relative: values are checked there, Jacobians
# are reported as "near-singular, not checked" (never counted as passed).
NEAR_SINGULAR = {
    "power": lambda x: _near_negative_real_axis(x["q"]) and x["q"][1:] != [0.0, 0.0, 0.0],
    "from_two_vectors": lambda x: _near_antiparallel(x["a"], x["b"]),
}


# ---------------------------------------------------------------------------- values
def _angle(spec):
    with mpmath.workdps(60):
        if isinstance(spec, str):
            base, _, delta = spec.partition("pi")
            d = mpmath.mpf(delta) if delta else 0
            return mpmath.pi + d
        return mpmath.mpf(spec)


def quat_axis_angle(axis, angle):
    """Nearest doubles to the unit quaternion of rotation ``angle`` about ``axis``."""
    with mpmath.workdps(60):
        a = [mpmath.mpf(c) for c in axis]
        n = mpmath.sqrt(sum(c * c for c in a))
        th = _angle(angle) / 2
        s = mpmath.sin(th)
        return [float(mpmath.cos(th))] + [float(s * c / n) for c in a]


def _unitq(q):
    with mpmath.workdps(60):
        m = [mpmath.mpf(c) for c in q]
        n = mpmath.sqrt(sum(c * c for c in m))
        return [float(c / n) for c in m]


def random_unit_quat(rng):
    while True:
        q = [rng.gauss(0, 1) for _ in range(4)]
        n = sum(c * c for c in q) ** 0.5
        if n > 1e-3:
            return [c / n for c in q]


def random_vec(rng, scale=1.0):
    return [rng.gauss(0, scale) for _ in range(3)]


def neg(q):
    return [-c for c in q]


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


def edge_quats():
    """(tag list, id, q) for the quaternion edge cases of FIELD-NOTES.md items 1-5."""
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
            out.append((["branch-threshold"], f"log-series {side}@x", _unitq([1, c, 0, 0])))
            out.append((["branch-threshold"], f"log-series {side}@generic", _unitq([1, c, -c * 0.5, c * 0.25])))
            out.append(
                (["branch-threshold", "non-unit"], f"exp-series {side}", [0.0, float(mpmath.sqrt(0.1 * f)), 0.0, 0.0])
            )
    base = quat_axis_angle(AXES["generic"], 0.7)
    for s in (1e-8, 1e8, 1 + 1e-7, 1 - 1e-7):
        out.append((["non-unit"], f"generic*{s:g}", [c * s for c in base]))
    small = quat_axis_angle(AXES["generic"], 1e-5)
    out.append((["non-unit", "small-angle"], "small*1e8", [c * 1e8 for c in small]))
    out.append((["non-unit", "small-angle"], "small*1e-8", [c * 1e-8 for c in small]))
    return out


# ------------------------------------------------------------------- per-argument pools
def _pool(arg, rng):
    """Edge values for one argument, by its role: (tags, id, value)."""
    name, shape = arg.name, arg.shape
    if shape == (4,):
        return edge_quats()
    if shape == (3, 3):
        return edge_matrices()
    if shape == (3,):
        vs = [
            (["zero"], "zero", [0.0, 0.0, 0.0]),
            (["small-angle"], "tiny-1e-300", [1e-300, -2e-300, 3e-300]),
            (["small-angle"], "tiny-1e-8", [1e-8, 0.0, 0.0]),
            (["unit"], "x", [1.0, 0.0, 0.0]),
            (["generic"], "generic", [0.3, -0.5, 0.8]),
        ]
        if name in ROTATION_VECTOR_ROLES:  # issue 14: tangent-series threshold, |r| near 2 pi
            vs += rotation_vector_cases()
        if name == "angles":  # issue 14: Euler angle triples, gimbal lock +- tiny
            vs += euler_angle_cases()
        if name in ("r",):  # rotation vectors: |r| near pi and 2 pi
            vs += [
                (["near-pi"], "|r|=pi-1e-9@generic", _scaled_axis(AXES["generic"], "pi-1e-9")),
                (["near-pi"], "|r|=pi@x", [float(mpmath.pi), 0.0, 0.0]),
                (
                    ["branch-threshold"],
                    "|r|^2/4 just below 0.1",
                    _scaled_axis(AXES["generic"], 2 * 0.1**0.5 * (1 - 1e-12)),
                ),
                (
                    ["branch-threshold"],
                    "|r|^2/4 just above 0.1",
                    _scaled_axis(AXES["generic"], 2 * 0.1**0.5 * (1 + 1e-12)),
                ),
            ]
        if name == "axis":
            vs = [v for v in vs if v[1] in ("x", "generic")]
            vs = [(t, i, _unit(v)) for t, i, v in vs] + [(["unit"], "(1,1,1)/sqrt3", _unit([1, 1, 1]))]
        return vs
    # scalars
    if name == "t":
        return [(["t"], f"t={t}", t) for t in (0.0, 0.5, 1.0, -0.5, 1.5)]
    if name == "dt":
        # (dt = 1e-150, not 1e-300: d out/d dt ~ 1/dt^2 would overflow and compare only
        # the rounding noise of Im(q1 q0*) against infinities)
        return [(["dt"], f"dt={d:g}", d) for d in (0.01, 1.0, -0.5, 1e-150)]
    if name in ("r1", "r2", "r3"):
        return [([name], f"{name}={r}", r) for r in (0.0, 0.25, 0.5, 0.999999)]
    if name == "angle":
        return [(["angle"], f"angle={a}", float(_angle(a))) for a in (0.0, 1e-300, 1e-8, 1.0, "pi", "pi-1e-9")]
    return [(["scalar"], f"{name}={s:g}", s) for s in (0.0, 1.0, -2.5, 1e-300, 1e300)]


def _unit(v):
    n = sum(c * c for c in v) ** 0.5
    return [c / n for c in v]


def _scaled_axis(axis, length):
    with mpmath.workdps(60):
        a = [mpmath.mpf(c) for c in axis]
        n = mpmath.sqrt(sum(c * c for c in a))
        L = _angle(length)
        return [float(L * c / n) for c in a]


def _random_value(arg, rng):
    name, shape = arg.name, arg.shape
    if shape == (4,):
        return random_unit_quat(rng)
    if shape == (3, 3):
        return matrix_of(random_unit_quat(rng))
    if shape == (3,):
        return _unit(random_vec(rng)) if name == "axis" else random_vec(rng)
    if name == "t":
        return rng.uniform(-0.5, 1.5)
    if name == "dt":
        return rng.uniform(0.001, 0.5)
    if name in ("r1", "r2", "r3"):
        return rng.random()
    if name == "angle":
        return rng.uniform(-7.0, 7.0)
    return rng.uniform(-3.0, 3.0)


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
        out.append(
            (
                ["matrix", "exact", "branch-tie" if "180@(1" in cid or "120" in cid else "exact"],
                cid,
                [float(r) for r in R],
            )
        )
    out.append((["matrix", "non-rotation", "det=-1"], "det=-1 (-I)", [-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0]))
    out.append((["matrix", "non-rotation", "det=-1"], "reflection z", [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0]))
    out.append((["matrix", "non-rotation"], "2*I", [2.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 2.0]))
    return out


# --------------------------------------------------------------------- special pairs
def pair_cases(rng):
    """(tags, id, q0, q1) pairs for two-quaternion entries (slerp, distances, omega)."""
    out = []
    q = quat_axis_angle(AXES["generic"], 0.9)
    out.append((["identical"], "identical", q, list(q)))
    out.append((["antipodal"], "q,-q", q, neg(q)))
    # (a rounded 180 deg pair is left out: its dot product's sign is rounding noise, so
    # branch decisions such as slerp_shortest's are ambiguous; "180 apart exact" covers it)
    for ang in (1e-300, 1e-15, 1e-8, 1e-4, 0.5, "pi-1e-9"):
        r = quat_axis_angle(AXES["(1,1,1)/sqrt3"], ang)
        q1 = _mul(r, q)
        tag = (
            "small-angle"
            if not isinstance(ang, str) and ang < 1e-3
            else ("near-pi" if isinstance(ang, str) else "generic")
        )
        out.append(([tag], f"apart={ang}", q, q1))
        out.append(([tag, "antipodal"], f"apart={ang},-q1", q, neg(q1)))
    for d in (0.99, 0.9995, 1 - 2.0**-52, -(1 - 2.0**-52)):
        # a pair with dot product d (rotation about x)
        with mpmath.workdps(60):
            half = mpmath.acos(d)
        q1 = quat_axis_angle((1, 0, 0), 2 * float(half))
        out.append((["dot"], f"dot={d!r}", [1.0, 0.0, 0.0, 0.0], q1))
    out.append((["near-pi"], "180 apart exact", [1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]))
    out.append(
        (
            ["non-unit"],
            "scaled pair",
            [c * 3.0 for c in q],
            [c * 0.25 for c in _mul(quat_axis_angle(AXES["x"], 0.3), q)],
        )
    )
    return out


def _mul(q, p):
    with mpmath.workdps(60):
        a = [mpmath.mpf(c) for c in q]
        b = [mpmath.mpf(c) for c in p]
        qw, qx, qy, qz = a
        pw, px, py, pz = b
        r = [
            qw * pw - qx * px - qy * py - qz * pz,
            qx * pw + qw * px - qz * py + qy * pz,
            qy * pw + qz * px + qw * py - qx * pz,
            qz * pw - qy * px + qx * py + qw * pz,
        ]
        return [float(c) for c in r]


# ------------------------------------------------------------------------- per op
# Entries whose value has a factor |q|^t = exp(t ln|q|) (or exp(ln(q) (x) p)): its
# condition number is |t ln|q||, about 20 at |q| = 1e+-8, which no double implementation
# can meet at 16 eps.  They keep the non-unit cases with |q| = 1 +- 1e-7 only.
POWER_LIKE = ("power", "power_quat", "slerp", "slerp_shortest")


def cases_for(op) -> list[Case]:
    """Every case for spec entry ``op``: random ones, then edge ones (deterministic)."""
    rng = random.Random(zlib.crc32(op.name.encode()))
    cases = []
    for i in range(N_RANDOM):
        cases.append(Case(f"random-{i}", ["random"], {a.name: _random_value(a, rng) for a in op.inputs}))
    seen = set()

    def add(tags, cid, inputs):
        key = repr(sorted(inputs.items()))
        if key in seen:
            return
        seen.add(key)
        if op.name in NEAR_SINGULAR and NEAR_SINGULAR[op.name](inputs):
            tags = tags + ["near-singular"]
        cases.append(Case(cid, sorted(set(tags)), inputs))

    quats = [a for a in op.inputs if a.shape == (4,)]
    if len(quats) == 2 and len(op.inputs) >= 2:
        a0, a1 = quats
        rest = [a for a in op.inputs if a.shape != (4,)]
        for tags, cid, q0, q1 in pair_cases(rng):
            if op.name in POWER_LIKE and "non-unit" in tags:
                continue
            if op.name == "slerp" and "antipodal" in tags and cid != "q,-q":
                # literal slerp of nearly antipodal inputs rotates about the direction of
                # Im(q1 q0*), which rounding of the inputs alone decides: ill-posed in
                # floating point; the exactly antipodal pair (exact zero) stays in
                continue
            if rest:
                for a in rest:
                    for t2, c2, v in _pool(a, rng):
                        base = {r.name: _random_value(r, rng) for r in rest}
                        base[a.name] = v
                        add(tags + t2, f"{cid};{c2}", {a0.name: q0, a1.name: q1, **base})
            else:
                add(tags, cid, {a0.name: q0, a1.name: q1})
    # each argument's edge pool with the other arguments random
    for a in op.inputs:
        for tags, cid, v in _pool(a, rng):
            if (
                op.name in POWER_LIKE
                and "non-unit" in tags
                and ("1e+08" in cid or "1e8" in cid or "1e-08" in cid or "1e-8" in cid)
            ):
                continue
            inputs = {b.name: _random_value(b, rng) for b in op.inputs}
            inputs[a.name] = v
            add(tags, f"{a.name}={cid}", inputs)
    # cases for argument roles that need values chosen jointly (issue 14, section below)
    for tags, cid, inputs in role_cases(op):
        add(tags, cid, inputs)
    # non-finite and degenerate inputs (issue 6), kept in their own module
    from .bad_input_cases import bad_cases

    for tags, cid, inputs in bad_cases(op):
        add(tags, cid, inputs)
    return cases


# ------------------------------------------------- issue 14: tangent space, Euler, two vectors
# Each function below serves one argument role of the issue-14 entries; cases_for and _pool
# call them through role_cases, ROTATION_VECTOR_ROLES and the "angles" role only.
ROTATION_VECTOR_ROLES = ("r", "d")  # rotation vectors: Lie-Jacobian argument, retract step


def rotation_vector_cases():
    """Rotation vectors on the tangent Jacobians' series threshold |r|^2 = 1 (both sides, at a
    relative distance of 1e-12) and near 2 pi, where the inverse Jacobians are singular.  The
    near-2-pi ones lie along x so that |r| is exact: about a generic axis the rounding of |r|
    alone moves 2 pi - |r| by ~1e-15, a relative change of 1e-15/(2 pi - |r|) in the inverse."""
    out = []
    for side, f in (("below", 1 - 1e-12), ("above", 1 + 1e-12)):
        out.append((["branch-threshold"], f"|r|^2 = 1 {side}@generic", _scaled_axis(AXES["generic"], f)))
    for delta in ("-1e-3", "-1e-6", ""):
        out.append(
            (["near-2pi"], f"|r|=2pi{delta}@x", [float(2 * _angle("pi") + (float(delta) if delta else 0)), 0.0, 0.0])
        )
    out.append((["generic"], "|r|=4@generic", _scaled_axis(AXES["generic"], 4)))
    return out


def euler_angle_cases():
    """Euler angle triples: the middle angle at every gimbal lock (0, pi, +-pi/2) and next to
    it (+-1e-9, and 1e-300 next to 0), the outer angles generic, at +-pi, or zero."""
    out = [(["euler"], "angles=0", [0.0, 0.0, 0.0]), (["euler"], "angles=big", [7.0, -8.5, 10.0])]
    pi = float(_angle("pi"))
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
            out.append(_lock(AT, f"lock {name} {a}", q))
            out.append(_lock(NEXT, f"lock {name} {a}, {key} {tiny:+g}", {**q, key: tiny}))
            out.append(_lock(NEXT, f"lock {name} {a}, {key} +1e-9", {**q, key: q[key] + 1e-9}))
    for b in "xyz":
        a, c = [x for x in "xyz" if x != b]
        for sb in (1, -1):
            for sc in (1, -1):
                q = {"w": 0.6, b: sb * 0.6, a: 0.8, c: sc * 0.8}
                label = f"lock w={'+' if sb > 0 else '-'}{b}, {c}={'+' if sc > 0 else '-'}{a}"
                out.append(_lock(AT, label, q))
                out.append(_lock(NEXT, label + " +1ulp", {**q, b: math.nextafter(q[b], math.inf)}))
                out.append(_lock(NEXT, label + " +1e-9", {**q, c: q[c] * (1 + 1e-9)}))
    return out


AT, NEXT = ["gimbal-lock"], ["near-gimbal-lock"]


def _lock(tags, cid, comps):
    return list(tags), cid, [float(comps[k]) for k in "wxyz"]


def direction_pairs():
    """(tags, id, a, b) for the two-vector rotation: parallel and exactly antiparallel pairs
    (ratios exact in doubles), antiparallel +- tiny angles about a generic and an axis-aligned
    direction, ties of the perpendicular-axis choice, and lengths 1e-300 .. 1e300."""
    g = [0.3, -0.5, 0.8]
    out = [
        (["parallel"], "a=b", g, list(g)),
        (["parallel"], "b=4a", g, [4 * c for c in g]),
        (["antiparallel"], "b=-a", g, [-c for c in g]),
        (["antiparallel"], "b=-2a", g, [-2 * c for c in g]),
        (["antiparallel"], "(1,2,3),(-3,-6,-9)", [1.0, 2.0, 3.0], [-3.0, -6.0, -9.0]),
        (["antiparallel"], "x,-x", [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        (["antiparallel", "tie"], "(1,1,1),-(1,1,1)", [1.0, 1.0, 1.0], [-1.0, -1.0, -1.0]),
        (["antiparallel", "tie"], "(0,1,-1),-(0,1,-1)", [0.0, 1.0, -1.0], [0.0, -1.0, 1.0]),
        (["antiparallel", "huge"], "2^996 g,-2^-996 g", [c * 2.0**996 for c in g], [-c * 2.0**-996 for c in g]),
        (["orthogonal"], "x,y", [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        (["huge"], "1e-300 x,1e300 y", [1e-300, 0.0, 0.0], [0.0, 1e300, 0.0]),
        (["subnormal"], "5e-324 x,g", [5e-324, 0.0, 0.0], g),
    ]
    for delta in (1e-6, 1e-12, 1e-15):
        out.append((["near-antiparallel"], f"x,-x rotated {delta:g}", [1.0, 0.0, 0.0], [-1.0, delta, 0.0]))
        b = _rotated([-c for c in g], (0.8, 0.0, -0.3), delta)
        out.append((["near-antiparallel"], f"g,-g rotated {delta:g}", g, [3 * c for c in b]))
    out.append((["near-parallel"], "g,g rotated 1e-12", g, _rotated(g, (0.8, 0.0, -0.3), 1e-12)))
    return out


def _rotated(v, axis, angle):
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


def role_cases(op):
    """Cases whose arguments are chosen together, by the roles of the entry's arguments:
    quaternion -> Euler angles entries get euler_lock_quats, two-direction entries (a, b)
    get direction_pairs."""
    roles = [(a.name, a.shape) for a in op.inputs]
    if roles == [("q", (4,))] and [a.name for a in op.outputs] == ["angles"]:
        return [(tags, f"q={cid}", {"q": q}) for tags, cid, q in euler_lock_quats()]
    if roles == [("a", (3,)), ("b", (3,))]:
        return [(tags, cid, {"a": a, "b": b}) for tags, cid, a, b in direction_pairs()]
    return []
