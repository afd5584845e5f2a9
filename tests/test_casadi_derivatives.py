"""First and second derivatives of quatspec.casadi graphs at the edge points.

For each op of interest and each point (identity, angle 1e-8, 1e-300, pi - 1e-6, w < 0),
on SX and MX graphs: casadi.jacobian, Function.forward (J v) and Function.reverse (J^T c)
against the spec's Jacobian at 60 digits; casadi.hessian of phi = c . y and the
forward-over-reverse product H v against a high-precision oracle: central differences of
the spec's Jacobian evaluated at ORACLE_DIGITS = 400 digits, step h_j = 1e-25 * |x_j| (or
the block's scale when x_j = 0, e.g. 1e-325 at angle 1e-300), so truncation (~(h/d)^2 with
d the distance to the nearest singularity) and cancellation (~1e-400/h) are both below
1e-40 relative, and no step crosses a branch threshold (nearest: ~5e-7 away at pi - 1e-6).
First derivatives are measured per block with _casadi_cases.jacobian_scale; J v and J^T c
against that scale times |v|_1 or |c|_1.
At points in an op's singular set (kinks) only finiteness is required.
"""

import math
import os as _os

import _casadi_cases as C
import casadi as ca
import mpmath
import numpy as np
import pytest

AXIS = np.array([1.0, 2.0, 3.0]) / math.sqrt(14.0)
Q0 = np.array([0.5, -0.3, 0.7, 0.41])
Q0 = Q0 / np.linalg.norm(Q0)
POINTS = {"identity": 0.0, "1e-8": 1e-8, "1e-300": 1e-300, "pi-1e-6": math.pi - 1e-6, "w<0": None}
# First derivatives: the op's own tolerance (as for the derived Jacobians).  Hessians:
# AD of an expression accumulates the rounding of every partial, and just above the series
# thresholds (s^2 = 0.1) second derivatives lose ~eps/s^2 = 10 eps to cancellation (see
# spec/functions.py).  Measured worst: 12.8 eps (integrate_body at pi - 1e-6: the
# exp-map step in the closed-form branch, |omega dt|^2 ~ 9.9); 32 leaves 2.5x margin.
HESS_TOL = 32


def rot(angle):
    return C.quat_of(AXIS, angle)


def point(name, label):
    """Inputs of op ``name`` at edge ``label`` (the relevant rotation at that angle)."""
    a = POINTS[label]
    rel = -rot(1.0) if a is None else rot(a)
    if name == "exp":
        return {"q": [0.1 if a is not None else -0.3] + list(rel[1:] if a is not None else 0.5 * AXIS)}
    if name in ("log", "to_rotvec", "to_axis_angle"):
        return {"q": list(rel)}
    if name == "power":
        return {"q": list(rel), "t": 0.7}
    if name in ("slerp", "slerp_shortest"):
        return {"q0": list(Q0), "q1": list(C.hamilton(rel, Q0)), "t": 0.3}
    if name in ("integrate_body", "integrate_world"):
        ang = 1.0 if a is None else a
        q = rel if a is None else Q0
        return {"q": list(q), "omega": list(ang / 0.1 * AXIS), "dt": 0.1}
    if name == "from_rotvec":
        return {"r": list((4.0 if a is None else a) * AXIS)}  # angle 4 > pi: w < 0
    if name.startswith("distance_"):
        return {"q": list(C.hamilton(Q0, rel)), "p": list(Q0)}
    if name.startswith("attitude_error_"):
        return {"q": list(C.hamilton(Q0, rel)), "q_ref": list(Q0)}
    raise KeyError(name)


OPS = [
    "exp",
    "log",
    "power",
    "slerp",
    "slerp_shortest",
    "integrate_body",
    "integrate_world",
    "from_rotvec",
    "to_rotvec",
    "to_axis_angle",
    "distance_euclidean",
    "distance_intrinsic",
    "distance_inner",
    "attitude_error_dot",
    "attitude_error_vec",
    "attitude_error_rotvec",
]

# (op, point): why only finiteness is checked there (the op's singular set).
SINGULAR = {
    ("to_axis_angle", "identity"): "axis undefined at angle 0 (spec returns Jacobian 0)",
    ("distance_euclidean", "identity"): "kink at q = p",
    ("distance_intrinsic", "identity"): "kink at q = p",
    # p (x) rot(1e-300) rounds to p in doubles: q = p exactly, the same kink
    ("distance_euclidean", "1e-300"): "kink at q = p",
    ("distance_intrinsic", "1e-300"): "kink at q = p",
}


ORACLE_DIGITS = 400


def hessian_oracle(name, inputs, c):
    """H_ij = d/dx_j (J^T c)_i by central differences of the spec's high-precision Jacobian."""
    xs = [mpmath.mpf(v) for v in C.flat_inputs(name, inputs)]
    blocks, k = [], 0
    for a in C.spec.OPS[name].inputs:
        blk = xs[k : k + a.size]
        k += a.size
        scale = max((abs(v) for v in blk), default=0) or mpmath.mpf(1)
        blocks += [scale] * a.size
    cols = []
    digits, C.reference.DIGITS = C.reference.DIGITS, ORACLE_DIGITS
    try:
        cols = _columns(name, xs, blocks, c)
    finally:
        C.reference.DIGITS = digits
    return [[cols[j][i] for j in range(len(xs))] for i in range(len(xs))]


def _columns(name, xs, blocks, c):
    cols = []
    with mpmath.workdps(ORACLE_DIGITS):
        for j, xj in enumerate(xs):
            h = mpmath.mpf("1e-25") * (abs(xj) if xj != 0 else blocks[j])
            g = []
            for sgn in (1, -1):
                xp = list(xs)
                xp[j] = xj + sgn * h
                J = C.reference_jacobian(name, C.unflat_inputs(name, xp))
                g.append([sum(c[i] * J[i][m] for i in range(len(c))) for m in range(len(xs))])
            cols.append([(g[0][m] - g[1][m]) / (2 * h) for m in range(len(xs))])
    return cols


def _err(exp, got):
    return C.normwise_error([e for row in exp for e in row], np.ravel(got))


@pytest.mark.parametrize("kind", ["SX", "MX"])
@pytest.mark.parametrize("label", list(POINTS))
@pytest.mark.parametrize("name", OPS)
def test_first_and_second_derivatives(name, label, kind):
    inputs = point(name, label)
    why = C.known_issue(name, inputs, "derivatives") or C.known_issue(name, inputs)
    if not why:
        _check(name, label, kind, inputs)
        return
    try:  # a reported spec problem: must still fail (strict), so a fix shows up here
        _check(name, label, kind, inputs)
    except AssertionError as exc:
        pytest.xfail(f"{why} ({str(exc).splitlines()[0][:80]})")
    pytest.fail(
        "known spec issue no longer reproduces: the spec field (conditioning or derivative_overflow) no longer holds there"
    )


def _check(name, label, kind, inputs):
    op = C.spec.OPS[name]
    x, y, _ = C.flat_graph(name, kind)
    n, m = x.shape[0], y.shape[0]
    rng = np.random.default_rng(7)
    c = rng.normal(size=m)
    v = rng.normal(size=n)
    phi = ca.dot(ca.DM(c), y)
    F = ca.Function("F", [x], [y], ["x"], ["y"])
    fwd, rev = F.forward(1), F.reverse(1)
    hvp = rev.forward(1)
    x0 = C.flat_inputs(name, inputs)
    J = np.array(ca.Function("J", [x], [ca.jacobian(y, x)])(x0))
    H = np.array(ca.Function("H", [x], [ca.hessian(phi, x)[0]])(x0))
    Jv = np.array(fwd(x=x0, fwd_x=v)["fwd_y"]).ravel()
    JTc = np.array(rev(x=x0, adj_y=c)["adj_x"]).ravel()
    Hv = np.array(hvp(x=x0, adj_y=c, fwd_x=v, fwd_adj_y=np.zeros(m))["fwd_adj_x"]).ravel()
    for what, val in (("jacobian", J), ("hessian", H), ("forward", Jv), ("reverse", JTc), ("H v", Hv)):
        assert np.all(np.isfinite(val)), f"{what} not finite at {label}: {val}"
    if (name, label) in SINGULAR:
        return  # singular point: finiteness only (reason in SINGULAR)
    Jref = C.reference_jacobian(name, inputs)
    tol = op.tolerance_eps
    k, jscale = 0, 0
    for a in op.inputs:
        blk = [[row[j] for j in range(k, k + a.size)] for row in Jref]
        got = J[:, k : k + a.size]
        k += a.size
        bs = C.jacobian_scale(name, inputs, a.name)
        jscale = max(jscale, bs)
        err = C.normwise_error([e for row in blk for e in row], np.ravel(got), bs)
        assert err <= tol, (f"jacobian d_{a.name}", err)
    Jv_ref = [sum(Jref[i][j] * mpmath.mpf(v[j]) for j in range(n)) for i in range(m)]
    err = C.normwise_error(Jv_ref, Jv, jscale * float(np.abs(v).sum()))
    assert err <= tol, ("forward", err)
    JTc_ref = [sum(Jref[i][j] * mpmath.mpf(c[i]) for i in range(m)) for j in range(n)]
    err = C.normwise_error(JTc_ref, JTc, jscale * float(np.abs(c).sum()))
    assert err <= tol, ("reverse", err)
    Href = hessian_oracle(name, inputs, [mpmath.mpf(ci) for ci in c])
    assert _err(Href, H) <= HESS_TOL, ("hessian", _err(Href, H))
    if _os.environ.get("QS_PRINT_ERRORS"):
        print("HESS", name, label, kind, _err(Href, H))
    Hv_ref = [[sum(Href[i][j] * mpmath.mpf(v[j]) for j in range(n))] for i in range(n)]
    assert _err(Hv_ref, Hv) <= HESS_TOL, ("H v", _err(Hv_ref, Hv))
