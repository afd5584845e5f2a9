"""Shared inputs and comparisons for the CasADi tests (not a test module itself).

Expected values come only from ``conformance.reference`` (the spec at 60 digits).  The
error measure is the one judge of conformance/judge.py: max |got - expected| / (eps *
scale), with scale = the op's error_scale if it has one, else max |expected| (at least
the smallest normal double); non-finite expected entries must be matched exactly.
"""

from __future__ import annotations

import functools
import math
import sys
from pathlib import Path

import mpmath
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "generated" / "python"))
sys.path.insert(0, str(ROOT))

import quatspec  # noqa: E402

assert Path(quatspec.__file__).resolve().is_relative_to(ROOT), (
    f"tests import quatspec from {quatspec.__file__}, not from {ROOT}/generated/python"
)

import spec  # noqa: E402
from conformance import judge, reference  # noqa: E402

EPS = 2.0**-52

AXES = [np.array([1.0, 0.0, 0.0]), np.array([1.0, 2.0, 3.0]) / math.sqrt(14.0), np.array([0.6, -0.8, 0.0])]
# rotation angles of the edge cases: identity, tiny, underflowing, near pi, generic
EDGE_ANGLES = [0.0, 1e-8, 1e-300, math.pi - 1e-6, 1.0, 2.5]


def quat_of(axis, angle):
    """A double quaternion (rounded, so not exactly unit) of a rotation."""
    return np.concatenate([[math.cos(angle / 2)], math.sin(angle / 2) * np.asarray(axis)])


def hamilton(q, p):
    qw, qx, qy, qz = q
    pw, px, py, pz = p
    return np.array(
        [
            qw * pw - qx * px - qy * py - qz * pz,
            qx * pw + qw * px - qz * py + qy * pz,
            qy * pw + qz * px + qw * py - qx * pz,
            qz * pw - qy * px + qx * py + qw * pz,
        ]
    )


def rng_quats(rng, n):
    out = rng.normal(size=(n, 4))
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def edge_quats():
    """Edge rotations: each angle about each axis, as q, -q, plus w = +0 exactly."""
    out = []
    for k, a in enumerate(EDGE_ANGLES):
        q = quat_of(AXES[k % len(AXES)], a)
        out += [q, -q]
    out.append(np.array([0.0, 0.0, 0.6, -0.8]))  # exactly 180 deg, w = +0
    return out


def _matrix(q):
    return np.asarray(quatspec.to_matrix(q / np.linalg.norm(q)), dtype=float)


def _scalars(name, rng):
    table = {
        "t": [0.0, 0.5, 1.0, -0.5, 1.5, 0.3],
        "dt": [0.1, 1e-3, 2.0, -0.25],
        "s": [2.0, -0.5, 1e-8],
        "angle": [0.0, 1e-8, 1.0, math.pi - 1e-6, 3.0, -2.0],
        "r1": [0.25, 0.5, 0.9],
        "r2": [0.1, 0.6, 0.99],
        "r3": [0.3, 0.75, 0.05],
    }
    return table[name] + list(rng.uniform(0.05, 0.95, 2))


def cases(name, n_random=4, seed=1):
    """Inputs ({arg: float or flat list}) for op ``name`` within the CasADi target's declared
    range: edge cases then random ones (see all_cases and out_of_range_cases)."""
    return [x for x in all_cases(name, n_random, seed) if not _beyond_declared(name, x)]


def out_of_range_cases(name, n_random=4, seed=1):
    """The inputs of all_cases the CasADi target does not claim (outside its declared range)."""
    return [x for x in all_cases(name, n_random, seed) if _beyond_declared(name, x)]


@functools.lru_cache(maxsize=1)
def declared_range():
    """The CasADi target's ``covers`` (generated/targets.json)."""
    import json

    described = json.loads((ROOT / "generated" / "targets.json").read_text())
    return next(t["covers"] for t in described["targets"] if t["name"] == "casadi")


def _beyond_declared(name, inputs):
    from conformance.ranges import beyond_ordinary

    return declared_range() == "ordinary" and beyond_ordinary(name, inputs)


def all_cases(name, n_random=4, seed=1):
    """Inputs ({arg: float or flat list}) for op ``name``: edge cases then random ones."""
    op = spec.OPS[name]
    rng = np.random.default_rng(seed + sum(map(ord, name)))
    edges = edge_quats()
    rand = list(rng_quats(rng, n_random))
    vecs = [np.zeros(3)] + [a * AXES[k % 3] for k, a in enumerate(EDGE_ANGLES + [4.0])]
    vecs += list(rng.normal(size=(n_random, 3)))
    qs = [a.name for a in op.inputs if a.shape == (4,)]
    rows = []
    if len(qs) >= 2:
        # pairs: the second is the first rotated by an edge rotation (q and -q, too)
        base = rand + [np.array([1.0, 0.0, 0.0, 0.0])]
        for k, rel in enumerate(edges):
            q0 = base[k % len(base)]
            rows.append({qs[0]: q0, qs[1]: hamilton(q0, rel)})
        for k in range(n_random):
            rows.append({qs[0]: rand[k], qs[1]: rand[(k + 1) % n_random]})
    elif len(qs) == 1:
        rows = [{qs[0]: q} for q in edges + rand]
    n = max(len(rows), 1)
    rows = rows or [{} for _ in range(len(vecs))]
    out = []
    for k in range(max(n, len(rows))):
        row = dict(rows[k])
        for j, a in enumerate(op.inputs):
            if a.name in row:
                continue
            if a.shape == (3,):
                row[a.name] = vecs[(k + j) % len(vecs)]
            elif a.shape == (3, 3):
                row[a.name] = _matrix((edges + rand)[k % len(edges + rand)])
            elif a.shape == ():
                vals = _scalars(a.name, rng)
                row[a.name] = vals[(k + j) % len(vals)]
        out.append({key: (float(v) if np.ndim(v) == 0 else [float(x) for x in np.ravel(v)]) for key, v in row.items()})
    matrices = [a.name for a in op.inputs if a.shape == (3, 3)]
    for m in matrices:  # exact 180 deg matrices hit each branch and the ties
        for d in ([1.0, -1.0, -1.0], [-1.0, 1.0, -1.0], [-1.0, -1.0, 1.0], [1.0, 1.0, 1.0]):
            row = dict(out[0])
            row[m] = list(np.diag(d).ravel())
            out.append(row)
    return out


def _key(inputs):
    return tuple((k, tuple(v) if isinstance(v, list) else v) for k, v in sorted(inputs.items()))


@functools.cache
def _reference(name, key):
    return reference.evaluate(name, {k: (list(v) if isinstance(v, tuple) else v) for k, v in key}, True)


def expected(name, inputs):
    """(outputs, jacobians) of the spec at 60 digits, cached."""
    return _reference(name, _key(inputs))


@functools.cache
def _scale(name, key):
    return reference.error_scale(name, {k: (list(v) if isinstance(v, tuple) else v) for k, v in key})


def value_scale(name, inputs):
    return _scale(name, _key(inputs))


def normwise_error(exp, got, scale=None):
    """Error in eps of ``got`` (floats) against ``exp`` (mpf), by the one rule of
    conformance.judge (the expected values rounded once to doubles, as in the vectors);
    ``scale`` defaults to the largest finite expected magnitude."""
    got = [float(g) for g in got]
    if len(exp) != len(got):
        raise AssertionError(f"length {len(got)} != expected {len(exp)}")
    expected = [float(e) for e in exp]
    if scale is None:
        scale = max((abs(e) for e in expected if math.isfinite(e)), default=0.0)
    return judge.error_eps(got, expected, float(scale))


def flat(x):
    """A CasADi DM (or number) as a flat row-major list of floats."""
    a = np.array(x, dtype=float)
    return list(a.ravel())


def jacobian_scale(name, inputs, arg):
    """Scale of the Jacobian block d_<arg>: max(max |expected block|, S / |arg|), where
    S = the value's error scale (error_scale, else max |expected output|) and |arg| = the
    argument's norm (1 if it is 0).  A column d out / d x can only be known to (rounding
    error of out) / |x|: e.g. omega_body's d_dt = -omega/dt at q1 = -q0, where omega rounds
    to ~eps and d_dt is exactly 0, or attitude_error_dot's -2 (q.q_ref) q_ref at 180 deg."""
    outs, jacs = expected(name, inputs)
    op = spec.OPS[name]
    s = value_scale(name, inputs)
    if s is None:
        vals = [abs(x) for o in op.outputs for x in outs[o.name] if mpmath.isfinite(x)]
        s = max(vals) if vals else mpmath.mpf(0)
    v = inputs[arg]
    size = abs(v) if not isinstance(v, list) else math.sqrt(sum(x * x for x in v))
    size = size if size > 0 else 1.0
    finite = [abs(e) for e in jacs[f"d_{arg}"] if mpmath.isfinite(e)]
    return max(max(finite) if finite else mpmath.mpf(0), mpmath.mpf(s) / mpmath.mpf(size))


def jacobian_error(name, inputs, arg, exp, got):
    """Normwise error in eps of the Jacobian block d_<arg> (scale: jacobian_scale)."""
    return normwise_error(exp, got, jacobian_scale(name, inputs, arg))


def near_singular(name, inputs):
    """The op's spec field ``near_singular``: near a set where the Jacobian grows without
    bound or jumps (a branch decided by rounding), so only values are compared there."""
    pred = spec.OPS[name].near_singular
    return pred is not None and bool(pred(inputs))


def discontinuous(name, inputs):
    """The op's spec field ``discontinuous``: exactly on a set where the value jumps, so an
    evaluation that rounds differently from the spec's program (CasADi's graph) may land on
    the other side (slerp at q1 = -q0: the spec turns about x)."""
    pred = spec.OPS[name].discontinuous
    return pred is not None and bool(pred(inputs))


def ill_conditioned(name, inputs):
    """The op's condition number (spec field ``conditioning``) is finite and above half its
    tolerance: the rule the conformance vectors leave such cases out by."""
    c = reference.conditioning(name, inputs)
    return c is not None and mpmath.isfinite(c) and c > spec.OPS[name].tolerance_eps / 2


# scope of a test -> the spec's derivative_overflow scope it meets
_OVERFLOW_SCOPE = {"ad": "ad", "derivatives": "second"}


def known_issue(name, inputs, scope="values"):
    """Why (name, inputs) is a known limitation in ``scope`` ("values", "derivatives" or
    "ad": CasADi's own AD of the expression), from the op's spec fields; None if none.
    The tests assert that these still fail (strict xfail), so a fix shows up as a failure;
    test_casadi_values holds ill-conditioned values to tolerance + 2 c instead (an error
    of the function's size may or may not show)."""
    if ill_conditioned(name, inputs):
        c = reference.conditioning(name, inputs)
        return f"ill-conditioned: condition number {mpmath.nstr(c, 3)} > tolerance/2 (spec field conditioning)"
    pred = (spec.OPS[name].derivative_overflow or {}).get(_OVERFLOW_SCOPE.get(scope, ""))
    if pred is not None and pred(inputs):
        return f"{scope} derivatives exceed the double range here (spec field derivative_overflow)"
    return None


def call_args(name, inputs):
    """Positional arguments for quatspec.casadi: lists, the matrix as a 3x3 array."""
    out = []
    for a in spec.OPS[name].inputs:
        v = inputs[a.name]
        out.append(np.array(v).reshape(3, 3) if a.shape == (3, 3) else v)
    return out


def flat_graph(name, kind):
    """(x, y, J_derived): op ``name`` of one concatenated input x (matrix args row-major),
    outputs flattened row-major into y, and the spec's derived Jacobian dy/dx."""
    import casadi as ca

    import quatspec.casadi as qc

    op = spec.OPS[name]
    x = getattr(ca, kind).sym("x", sum(a.size for a in op.inputs))
    args, k = [], 0
    for a in op.inputs:
        piece = x[k : k + a.size]
        k += a.size
        args.append(ca.reshape(piece, 3, 3).T if a.shape == (3, 3) else piece)
    res = getattr(qc, name + "_with_jacobians")(*args)
    n_out = len(op.outputs)
    y = ca.vertcat(*[ca.vec(o.T) for o in res[:n_out]])
    return x, y, ca.horzcat(*res[n_out:])


def flat_inputs(name, inputs):
    return [
        v
        for a in spec.OPS[name].inputs
        for v in (inputs[a.name] if isinstance(inputs[a.name], list) else [inputs[a.name]])
    ]


def unflat_inputs(name, xs):
    out, k = {}, 0
    for a in spec.OPS[name].inputs:
        out[a.name] = xs[k] if a.shape == () else list(xs[k : k + a.size])
        k += a.size
    return out


def reference_jacobian(name, inputs):
    """The spec's full Jacobian dy/dx (rows: flat outputs; columns: flat inputs), mpf."""
    op = spec.OPS[name]
    _, jacs = reference.evaluate(name, inputs, True)
    n = op.out_size
    blocks = [(jacs[f"d_{a.name}"], a.size) for a in op.inputs]
    return [[x for blk, size in blocks for x in blk[i * size : (i + 1) * size]] for i in range(n)]
