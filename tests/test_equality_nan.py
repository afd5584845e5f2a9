"""NaN reaches every output that depends on it, in every target; q^0 is the identity.

The NaN sweep (conformance.bad_input_cases.nan_sweep_cases, also in the vectors): a NaN in
each input component in turn at six base points.  Which outputs depend on the NaN
component is read from the spec's program itself, structurally and along the path that
input takes: the program is evaluated in doubles with, beside every value, the set of
input components it depends on; a where() takes its condition's set and the chosen
side's.  An output depends on a component when that component appears in its expression
or in a branch condition leading to it on that input's path (so ``power(q, 0)``, whose
path is the explicit q^0 = 1, depends on no component of q).  C, NumPy (both paths) and
the full-range build are checked against the full program (a NaN input fails every range
check of the ordinary one); CasADi, which runs the ordinary program, against that.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
import sympy as sp
from _equality import (
    OPS,
    VALUE,
    casadi_args,
    casadi_dm_row,
    casadi_rows,
    describe_row,
    rows,
)
from conftest import NUMPY_PATHS, numpy_path
from sympy.codegen.cfunctions import log1p
from sympy.logic.boolalg import ITE

import quatspec
import quatspec.casadi as qc
import spec
from conformance.bad_input_cases import nan_sweep_cases
from conformance.ranges import beyond_ordinary
from conformance.vector_io import decoded_inputs, load
from spec.vocabulary import Build, Norm

_UNARY = {sp.sin: np.sin, sp.cos: np.cos, sp.exp: np.exp, sp.log: np.log, sp.atan: np.arctan, log1p: np.log1p}
_RELATIONS = {
    sp.StrictLessThan: np.less,
    sp.LessThan: np.less_equal,
    sp.StrictGreaterThan: np.greater,
    sp.GreaterThan: np.greater_equal,
    sp.Equality: np.equal,
    sp.Unequality: np.not_equal,
}


def _apply(e, vals):
    if isinstance(e, sp.Add):
        return functools.reduce(np.add, vals)
    if isinstance(e, sp.Mul):
        return functools.reduce(np.multiply, vals)
    if isinstance(e, sp.Pow):
        return np.sqrt(vals[0]) if e.exp == sp.S.Half else np.power(vals[0], vals[1])
    if isinstance(e, sp.Abs):
        return np.abs(vals[0])
    if isinstance(e, Norm):
        return functools.reduce(np.hypot, vals)
    if isinstance(e, sp.atan2):
        return np.arctan2(vals[0], vals[1])
    if e.func in _UNARY:
        return _UNARY[e.func](vals[0])
    if type(e) in _RELATIONS:
        return _RELATIONS[type(e)](vals[0], vals[1])
    if isinstance(e, sp.And):
        return np.logical_and.reduce(vals)
    if isinstance(e, sp.Or):
        return np.logical_or.reduce(vals)
    if isinstance(e, sp.Not):
        return ~vals[0]
    raise NotImplementedError(f"dependence trace: no rule for {type(e).__name__}")


def dependence(prog, values):
    """Evaluate spec program ``prog`` on the rows of ``values`` (n, number of input
    components, in prog.inputs' order): per row and output, a bit mask of the input
    components it depends on along that row's path."""
    syms = [s for arg in prog.inputs for s in arg]
    n = values.shape[0]
    none = np.zeros(n, dtype=np.uint64)
    env = {s: (values[:, j], np.full(n, np.uint64(1) << np.uint64(j))) for j, s in enumerate(syms)}

    def ev(e):
        if e in env:
            return env[e]
        if e.is_Number or e is sp.pi:
            r = (np.full(n, float(e)), none)
        elif e is sp.true or e is sp.false:
            r = (np.full(n, bool(e)), none)
        elif isinstance(e, (sp.Piecewise, ITE)):
            if isinstance(e, ITE):
                c, a, b = e.args
            else:
                assert len(e.args) == 2 and e.args[1].cond is sp.true, e
                (a, c), (b, _) = e.args
            (cv, cd), (av, ad), (bv, bd) = ev(c), ev(a), ev(b)
            r = (np.where(cv, av, bv), cd | np.where(cv, ad, bd))
        else:
            args = [ev(a) for a in e.args]
            with np.errstate(all="ignore"):
                r = (_apply(e, [v for v, _ in args]), functools.reduce(np.bitwise_or, [d for _, d in args], none))
        env[e] = r
        return r

    for s, e in prog.bindings:
        env[s] = ev(e)
    return np.stack([ev(sp.sympify(o))[1] for o in prog.outputs], axis=1)


@functools.cache
def sweep(name):
    """(cases, inputs as arrays, per build "full"/"ordinary" the (n, outputs) mask of the
    outputs that depend on the NaN component)."""
    op = spec.OPS[name]
    cases = nan_sweep_cases(op)
    n = len(cases)
    ins = [np.array([c[2][a.name] for c in cases], dtype=np.float64).reshape((n,) + a.shape) for a in op.inputs]
    flat = rows(ins, n)
    nan_at = np.argmax(np.isnan(flat), axis=1).astype(np.uint64)
    assert (np.isnan(flat).sum(axis=1) == 1).all()
    expect = {}
    ordinary = op.program(Build(range="ordinary"))
    for build, prog in (("full", op.program(Build()) if ordinary.assumptions else ordinary), ("ordinary", ordinary)):
        deps = dependence(prog, flat)
        expect[build] = ((deps >> nan_at[:, None]) & np.uint64(1)).astype(bool)
    return cases, ins, expect


def _results(target, name, op, ins, rows_driver, c_library):
    n = len(ins[0])
    if target == "c":
        return rows_driver.run(op, VALUE, ins).values(n)
    if target == "c-with_jacobians":  # no Jacobian requested
        return rows_driver.run(op, 0, ins).values(n)
    if target in NUMPY_PATHS:
        with numpy_path(target, c_library):
            res = getattr(quatspec, name)(*ins)
        return rows(res if isinstance(res, tuple) else (res,), n)
    if target in ("casadi-SX", "casadi-MX"):
        f = qc.function(name, target.split("-")[1]).map(n)
        return casadi_rows(f(*casadi_args(op, ins)), n, [a.shape for a in op.outputs])
    assert target == "casadi-DM"
    return np.stack([casadi_dm_row(qc, name, op, ins, i) for i in range(n)])


TARGETS = ["c", "c-with_jacobians", *NUMPY_PATHS, "casadi-SX", "casadi-MX", "casadi-DM"]
DM_BASES = ("generic", "v=0")  # the DM expression style: one call per case, two base points


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("name", OPS)
def test_nan_reaches_every_dependent_output(name, target, rows_driver, c_library):
    op = spec.OPS[name]
    cases, ins, expect = sweep(name)
    want = expect["ordinary" if target.startswith("casadi") else "full"]
    if target == "casadi-DM":
        keep = np.array([any(c[1].startswith(f"nan-sweep:{b}:") for b in DM_BASES) for c in cases])
        ins, want, cases = [x[keep] for x in ins], want[keep], [c for c, k in zip(cases, keep) if k]
    assert want.any(), "no output depends on any NaN of the sweep: the dependence trace is wrong"
    got = _results(target, name, op, ins, rows_driver, c_library)
    lost = want & ~np.isnan(got)
    if lost.any():
        i = int(np.flatnonzero(lost.any(axis=1))[0])
        outs = [k for k in range(op.out_size) if lost[i, k]]
        pytest.fail(
            f"{target}: the NaN is lost in {int(lost.any(axis=1).sum())} of {len(cases)} sweep cases; first {cases[i][1]}"
            f", output entries {outs} depend on it: " + describe_row(op, ins, i, got=got)
        )


def test_the_sweep_is_in_the_vectors():
    """Every NaN-sweep case's inputs are those of a case of the op's vectors (regenerated
    with `make vectors` after a change of conformance/bad_input_cases.py)."""

    def key(x):
        return repr(sorted((k, [repr(v) for v in (x[k] if isinstance(x[k], list) else [x[k]])]) for k in x))

    missing = []
    for name in OPS:
        have = {key(decoded_inputs(c)) for c in load(name)["cases"]}
        missing += [f"{name}: {cid}" for _, cid, x in nan_sweep_cases(spec.OPS[name]) if key(x) not in have]
    assert not missing, f"{len(missing)} sweep cases are not in the vectors (run `make vectors`): {missing[:5]}"


# -------------------------------------------------------------------- q^0 = 1 for every q
NAN, INF = math.nan, math.inf
ANY_Q = [
    [0.0, 0.0, 0.0, 0.0],
    [-0.0, -0.0, -0.0, -0.0],
    [INF, 0.0, 0.0, 0.0],
    [-INF, 0.0, 0.0, 0.0],
    [0.0, -INF, 0.0, 0.0],
    [INF, INF, INF, INF],
    [NAN, 0.0, 0.0, 0.0],
    [0.5, NAN, 0.0, 0.0],
    [NAN] * 4,
    [INF, NAN, 0.0, 0.0],
    [1e300, 1e300, 0.0, 0.0],
    [5e-324, 0.0, 0.0, 0.0],
    [1e-300, -1e-300, 0.0, 2e-300],
    [-2.0, 0.0, 0.0, 0.0],
    [-1.0, 0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0, 0.0],
    [0.3, 0.4, -0.5, 0.1],
    [-0.3, 0.4, -0.5, 0.1],
    [0.0, 0.6, -0.8, 0.0],
]
FINITE_Q = [q for q in ANY_Q if all(math.isfinite(x) for x in q)]
IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])


def _q0_cases():
    """(op, inputs {name: list of rows}, expected rows): power(q, +-0), power_quat(q, +-0),
    slerp and slerp_shortest(q0, q1, +-0) = q0 (finite q0, any q1)."""
    out = []
    n = len(ANY_Q)
    for z in (0.0, -0.0):
        out.append(("power", {"q": ANY_Q, "t": [z] * n}, [IDENTITY] * n))
        out.append(("power_quat", {"q": ANY_Q, "p": [[z] * 4] * n}, [IDENTITY] * n))
        for name in ("slerp", "slerp_shortest"):
            pairs = [(q0, q1) for q0 in FINITE_Q[::3] for q1 in ANY_Q]
            m = len(pairs)
            inputs = {"q0": [p[0] for p in pairs], "q1": [p[1] for p in pairs], "t": [z] * m}
            out.append((name, inputs, [np.array(p[0]) for p in pairs]))
    return out


@pytest.mark.parametrize("target", TARGETS[:-1])
def test_power_zero_is_the_identity(target, rows_driver, c_library):
    """q^0 = (1, 0, 0, 0) for every q, 0, inf and NaN included (IEEE pow(x, 0) = 1), and so
    power_quat(q, 0) = 1 and slerp(q0, q1, 0) = (q1 q0*)^0 q0 = q0 whatever q1 is.  Compared
    by value (+0 == -0: the zero parts carry the signs of 0 * v).  CasADi covers the ordinary
    range only (generated/targets.json): there, the rows inside it."""
    checked = 0
    for name, inputs, expected in _q0_cases():
        op = spec.OPS[name]
        n = len(expected)
        ins = [np.array(inputs[a.name], dtype=np.float64).reshape((n,) + a.shape) for a in op.inputs]
        want = np.stack(expected)
        keep = np.ones(n, dtype=bool)
        if target.startswith("casadi"):
            keep = np.array([not beyond_ordinary(name, {k: v[i] for k, v in inputs.items()}) for i in range(n)])
        got = _results(target, name, op, [x[keep] for x in ins], rows_driver, c_library)
        bad = ~(got == want[keep]).all(axis=1)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            pytest.fail(
                f"{target} {name}: not {want[keep][i].tolist()}: "
                + describe_row(op, [x[keep] for x in ins], i, got=got)
            )
        checked += int(keep.sum())
    assert checked >= 2 * len(FINITE_Q)
