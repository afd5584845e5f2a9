"""quatspec.casadi values and derived Jacobians against the spec at 60 digits.

Every op, at edge and random inputs, evaluated three ways: the expression code on DM
numbers, and the cached SX and MX Functions (values-only and *_with_jacobians variants).
Values must be within the op's tolerance_eps (normwise, see _casadi_cases); the derived
Jacobians d_<arg> within the same tolerance (block scale rule in jacobian_error).
"""

import _casadi_cases as C
import casadi as ca
import numpy as np
import pytest

import quatspec.casadi as qc

OPS = list(C.spec.OPS)


def _evaluations(name, inputs):
    """(label, outputs, jacobians) for every way of evaluating op ``name``."""
    args = C.call_args(name, inputs)
    n_out = len(C.spec.OPS[name].outputs)
    res = []
    v = getattr(qc, name)(*args)
    vj = getattr(qc, name + "_with_jacobians")(*args)
    v = v if isinstance(v, tuple) else (v,)
    assert all(isinstance(x, ca.DM) for x in v + vj), "numeric arguments must give DM results"
    res.append(("DM", v, None))
    res.append(("DM_with_jacobians", vj[:n_out], vj[n_out:]))
    for kind in ("SX", "MX"):
        f = qc.function(name, kind)
        g = qc.function(name + "_with_jacobians", kind)
        r = f(*args)
        rj = g(*args)
        res.append((kind, r if isinstance(r, tuple) else (r,), None))
        res.append((kind + "_with_jacobians", rj[:n_out], rj[n_out:]))
    return res


def _check(name, inputs):
    """List of (what, error in eps, tolerance) that exceed the tolerance."""
    op = C.spec.OPS[name]
    outs, jacs = C.expected(name, inputs)
    exp = [x for o in op.outputs for x in outs[o.name]]
    scale = C.value_scale(name, inputs)
    bad = []
    for label, vals, jac in _evaluations(name, inputs):
        for o, v in zip(op.outputs, vals):
            assert v.shape == ((1, 1) if o.shape == () else (o.shape + (1,))[:2]), (label, o.name, v.shape)
        err = C.normwise_error(exp, [x for v in vals for x in C.flat(v)], scale)
        if not err <= op.tolerance_eps:
            bad.append((f"{label} values", err, op.tolerance_eps))
        if jac is None or C.near_singular(name, inputs):
            continue
        for a, d in zip(op.inputs, jac):
            assert d.shape == (op.out_size, a.size), (label, a.name, d.shape)
            err = C.jacobian_error(name, inputs, a.name, jacs[f"d_{a.name}"], C.flat(d))
            if not err <= op.tolerance_eps:
                bad.append((f"{label} d_{a.name}", err, op.tolerance_eps))
    return bad


@pytest.mark.parametrize("name", OPS)
def test_values_and_jacobians(name):
    checked = 0
    failures = []
    for inputs in C.cases(name):
        if C.known_issue(name, inputs) or C.discontinuous(name, inputs):
            continue
        checked += 1
        for what, err, tol in _check(name, inputs):
            failures.append(f"{what}: {err:.3g} eps > {tol:g} at {inputs}")
    assert checked >= 10
    assert not failures, "\n".join(failures[:10])


KNOWN = [(name, inputs) for name in OPS for inputs in C.cases(name) if C.known_issue(name, inputs)]


@pytest.mark.parametrize("name,inputs", KNOWN, ids=[f"{n}-{k}" for k, (n, _) in enumerate(KNOWN)])
def test_known_spec_issues_still_fail(name, inputs):
    """Spec numerics problems (reported upstream): strict xfail, so a fix turns this red.

    Except where the issue is the function's own conditioning: an error up to about c eps
    (c the spec's condition number, above half the tolerance) is then the function's, and
    it need not show (r = (4, 0, 0): |r| is exact, and the inverse Lie Jacobians, c = 2.9,
    come out within 4 eps); there the errors must stay within tolerance + 2 c, so that a
    regression is still caught."""
    bad = _check(name, inputs)
    if C.ill_conditioned(name, inputs):
        limit = C.spec.OPS[name].tolerance_eps + 2 * float(C.reference.conditioning(name, inputs))
        worse = [(what, err) for what, err, _ in bad if not err <= limit]
        assert not worse, (C.known_issue(name, inputs), f"limit {limit:.3g} eps", worse[:3])
        return
    if bad:
        pytest.xfail(C.known_issue(name, inputs) + f" ({bad[0][0]}: {bad[0][1]:.3g} eps)")
    pytest.fail(
        "known spec issue no longer reproduces: the spec field (conditioning or derivative_overflow) no longer holds there"
    )


def test_slerp_antipodal_is_the_documented_singular_set():
    """At q1 = -q0 exactly the value is discontinuous (spec: 'rotates about x'): check
    that the CasADi result is still a unit quaternion (a valid rotation), not NaN."""
    for inputs in C.cases("slerp"):
        if C.discontinuous("slerp", inputs):
            out = np.array(C.flat(qc.function("slerp")(*C.call_args("slerp", inputs))))
            assert np.all(np.isfinite(out)) and abs(np.linalg.norm(out) - 1) < 1e-15
            break
    else:
        pytest.fail("no antipodal slerp case generated")


def test_points_left_out_are_outside_the_declared_range():
    """The CasADi target declares the ordinary range (generated/targets.json); the points the
    CasADi tests leave out are exactly those its range checks reject (tiny vector parts at
    w < 0, 1e-300 directions, huge or zero norms), and the ordinary ones are all kept."""
    import math

    from conformance.ranges import beyond_ordinary

    assert C.declared_range() == "ordinary"
    left_out = {name: C.out_of_range_cases(name) for name in OPS}
    assert sum(map(len, left_out.values())) > 0
    for name, points in left_out.items():
        for inputs in points:
            assert beyond_ordinary(name, inputs), (name, inputs)
        for inputs in C.cases(name):
            assert not beyond_ordinary(name, inputs), (name, inputs)
            assert all(math.isfinite(x) for v in inputs.values() for x in (v if isinstance(v, list) else [v]))
