"""The spec is the seed document: each entry, however it is written for accuracy, equals
the seed's own formula (docs/math.md, eqs. 1-26) — symbolically where both
are polynomials, and at 60 digits at random points where they are not.

The seed formulas are written out here independently of spec/, in mpmath."""

import random

import mpmath
import pytest
import sympy as sp
from _seed_math import qmul

import spec
from conformance import reference

mp = mpmath.mp
RNG = random.Random(26)
AGREE = mpmath.mpf(10) ** -45  # both are 60-digit evaluations of the same function
# Below their thresholds the spec's series are truncated; the first omitted term is below
# 1e-22 relative (spec/functions.py), far below double rounding (2e-16) but not 60 digits.
AGREE_SERIES = mpmath.mpf(10) ** -22


# ------------------------------------------------------------------ seed, literally
def m(x):
    return [mpmath.mpf(c) for c in x]


def conj(q):  # eq. 8
    return [q[0], -q[1], -q[2], -q[3]]


def norm(q):  # eq. 9
    return mpmath.sqrt(sum(c * c for c in q))


def qexp(q):  # eq. 10
    vn = norm(q[1:])
    if vn == 0:
        return [mpmath.exp(q[0]), 0, 0, 0]
    return [mpmath.exp(q[0]) * mpmath.cos(vn)] + [mpmath.exp(q[0]) * c / vn * mpmath.sin(vn) for c in q[1:]]


def qlog(q):  # eq. 11
    n, vn = norm(q), norm(q[1:])
    return [mpmath.log(n)] + [c / vn * mpmath.acos(q[0] / n) for c in q[1:]]


def unit(q):
    n = norm(q)
    return [c / n for c in q]


SEED = {
    "multiply": lambda q, p: qmul(q, p),
    "rotate": lambda q, v: qmul(qmul(q, [0] + v), conj(q))[1:],  # eq. 15
    "exp": qexp,
    "log": qlog,
    "power": lambda q, t: qexp([t * c for c in qlog(q)]),  # eq. 12
    "power_quat": lambda q, p: qexp(qmul(qlog(q), p)),  # eq. 13
    "slerp": lambda q0, q1, t: qmul(qexp([t * c for c in qlog(qmul(q1, conj(q0)))]), q0),  # eq. 21
    "qdot_body": lambda q, w: [c / 2 for c in qmul(q, [0] + w)],  # eq. 16
    "qdot_world": lambda q, w: [c / 2 for c in qmul([0] + w, q)],  # eq. 17
    "omega_body": lambda q0, q1, dt: [2 * c / dt for c in qmul(conj(q0), q1)[1:]],  # eq. 18
    "omega_world": lambda q0, q1, dt: [2 * c / dt for c in qmul(q1, conj(q0))[1:]],  # eq. 19
    "integrate_body": lambda q, w, dt: qmul(
        q, [mpmath.cos(norm(w) * dt / 2)] + [c / norm(w) * mpmath.sin(norm(w) * dt / 2) for c in w]
    ),  # eq. 20
    "distance_euclidean": lambda q, p: min(
        norm([a - b for a, b in zip(unit(q), unit(p))]), norm([a + b for a, b in zip(unit(q), unit(p))])
    ),  # eq. 22
    "distance_intrinsic": lambda q, p: mpmath.acos(abs(sum(a * b for a, b in zip(unit(q), unit(p))))),  # eq. 23
    "distance_inner": lambda q, p: 1 - abs(sum(a * b for a, b in zip(unit(q), unit(p)))),  # eq. 24
    "random_uniform": lambda r1, r2, r3: [
        mpmath.sqrt(1 - r1) * mpmath.sin(2 * mpmath.pi * r2),
        mpmath.sqrt(1 - r1) * mpmath.cos(2 * mpmath.pi * r2),
        mpmath.sqrt(r1) * mpmath.sin(2 * mpmath.pi * r3),
        mpmath.sqrt(r1) * mpmath.cos(2 * mpmath.pi * r3),
    ],  # eq. 26
}


def _rand_input(a, name):
    if a.shape == (4,):
        if name == "power_quat" and a.name == "p":
            return [RNG.uniform(-1, 1) for _ in range(4)]
        return [RNG.gauss(0, 1) for _ in range(4)]  # non-unit on purpose: the seed formulas are general
    if a.shape == (3,):
        return [RNG.gauss(0, 1) for _ in range(3)]
    if a.name in ("r1", "r2", "r3"):
        return RNG.random()
    return RNG.uniform(0.05, 1.5)


@pytest.mark.parametrize("small", [False, True], ids=["generic", "small-angle"])
@pytest.mark.parametrize("name", sorted(SEED))
def test_entry_equals_seed_formula(name, small):
    op = spec.OPS[name]
    agree = AGREE_SERIES  # random points can fall below a series threshold too
    for _i in range(25):
        inputs = {a.name: _rand_input(a, name) for a in op.inputs}
        if small:  # vector parts (and omega) small enough for the series branches
            size = 10.0 ** -RNG.uniform(0.5, 6)
            for a in op.inputs:
                if a.shape == (4,) and not (name == "power_quat" and a.name == "p"):
                    inputs[a.name][1:] = [c * size for c in inputs[a.name][1:]]
                    inputs[a.name][0] = abs(inputs[a.name][0])
                elif a.shape == (3,) and a.name == "omega":
                    inputs[a.name] = [c * size for c in inputs[a.name]]
        if name == "slerp":  # eq. 21 is for rotations: unit inputs, not antipodal
            inputs = {k: (unit(m(v)) if isinstance(v, list) else v) for k, v in inputs.items()}
            inputs = {k: ([float(c) for c in v] if isinstance(v, list) else v) for k, v in inputs.items()}
        got, _ = reference.evaluate(name, inputs)
        flat = [x for o in op.outputs for x in got[o.name]]
        with mpmath.workdps(60):
            args = [m(inputs[a.name]) if a.shape else mpmath.mpf(inputs[a.name]) for a in op.inputs]
            want = SEED[name](*args)
            want = want if isinstance(want, list) else [want]
            scale = max(abs(mpmath.mpf(w)) for w in want)
            err = max(abs(g - mpmath.mpf(w)) for g, w in zip(flat, want))
        assert err <= agree * max(scale, 1), (name, inputs, flat, want)


def test_to_matrix_is_eq5_and_rotates_like_eq15():
    op = spec.OPS["to_matrix"]
    (q,) = op.symbols()
    w, x, y, z = q
    eq5 = sp.Matrix(
        [
            [w**2 + x**2 - y**2 - z**2, 2 * (x * y - w * z), 2 * (w * y + x * z)],
            [2 * (x * y + w * z), w**2 - x**2 + y**2 - z**2, 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (w * x + y * z), w**2 - x**2 - y**2 + z**2],
        ]
    )
    got = sp.Matrix(3, 3, list(_inline(op)[0]))  # the entry names the diagonal's two differences
    assert sp.expand(got - eq5) == sp.zeros(3, 3)
    # R(q) v is the seed's rotation Im(q (x) v (x) q*) for every q, unit or not
    rot = spec.OPS["rotate"]
    qs_, v = rot.symbols()
    lit = spec.vocabulary.hamilton(
        spec.vocabulary.hamilton(qs_, spec.vocabulary.quat(0, v)), spec.vocabulary.conj(qs_)
    )[1:, 0]
    subs = dict(zip(list(q), list(qs_)))
    assert sp.expand(got.subs(subs) * v - lit) == sp.zeros(3, 1)
    assert sp.expand(_inline(rot)[0] - lit) == sp.zeros(3, 1)


def _inline(op):
    prog = op.program()
    table = dict(prog.bindings)

    def expand(e):
        for _ in range(50):
            e2 = e.xreplace(table)
            if e2 == e:
                return e
            e = e2
        return e

    return [sp.Matrix([expand(o) for o in prog.outputs])]


@pytest.mark.parametrize(
    "name", ["integrate_euler_body", "integrate_rk4_body", "integrate_euler_world", "integrate_rk4_world"]
)
def test_integrators_are_the_seed_methods(name):
    """Euler / RK4 on eq. 16 / 17 with omega constant, then normalized (seed section 6)."""
    body = name.endswith("body")
    f = SEED["qdot_body" if body else "qdot_world"]
    for _ in range(10):
        q = unit(m([RNG.gauss(0, 1) for _ in range(4)]))
        w = m([RNG.gauss(0, 2) for _ in range(3)])
        dt = mpmath.mpf(RNG.uniform(0.01, 0.5))
        inputs = {"q": [float(c) for c in q], "omega": [float(c) for c in w], "dt": float(dt)}
        q = m(inputs["q"])
        got = reference.evaluate(name, inputs)[0]["out"]
        with mpmath.workdps(60):
            add = lambda a, b, s: [x + s * y for x, y in zip(a, b)]
            if "euler" in name:
                nxt = add(q, f(q, w), dt)
            else:
                k1 = f(q, w)
                k2 = f(add(q, k1, dt / 2), w)
                k3 = f(add(q, k2, dt / 2), w)
                k4 = f(add(q, k3, dt), w)
                nxt = [a + dt / 6 * (b1 + 2 * b2 + 2 * b3 + b4) for a, b1, b2, b3, b4 in zip(q, k1, k2, k3, k4)]
            want = unit(nxt)
            assert max(abs(g - x) for g, x in zip(got, want)) < AGREE


def test_from_matrix_inverts_to_matrix_and_picks_w_nonnegative():
    for _ in range(40):
        q = unit(m([RNG.gauss(0, 1) for _ in range(4)]))
        R = reference.evaluate("to_matrix", {"q": [float(c) for c in q]})[0]["out"]
        qf = [float(c) for c in q]
        R = reference.evaluate("to_matrix", {"q": qf})[0]["out"]
        got = reference.evaluate("from_matrix", {"R": [float(r) for r in R]})[0]["out"]
        sign = 1 if qf[0] >= 0 else -1
        with mpmath.workdps(60):
            assert got[0] >= 0
            assert max(abs(g - sign * c) for g, c in zip(got, unit(m(qf)))) < 1e-15  # R rounded to doubles


def test_rotvec_and_axis_angle_agree_with_log():
    """to_rotvec(q) = 2 Im log(q) for w >= 0 (shortest), to_axis_angle consistent with it."""
    for _ in range(25):
        q = [RNG.gauss(0, 1) for _ in range(4)]
        q[0] = abs(q[0])
        r = reference.evaluate("to_rotvec", {"q": q})[0]["out"]
        axis, angle = reference.evaluate("to_axis_angle", {"q": q})[0].values()
        with mpmath.workdps(60):
            lg = qlog(unit(m(q)))
            assert max(abs(a - 2 * b) for a, b in zip(r, lg[1:])) < AGREE
            assert max(abs(a - angle[0] * b) for a, b in zip(r, axis)) < AGREE
