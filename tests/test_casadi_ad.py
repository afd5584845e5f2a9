"""The spec's derived Jacobians (d_<arg> outputs) against CasADi's own AD of the same
expression (``casadi.jacobian``), SX and MX graphs, at every op's edge and random inputs.

Both sides are double computations of the same derivative, so they must agree to a few
eps normwise: |J_ad - J_derived| <= AD_TOL eps * scale, with the block scale rule of
_casadi_cases.jacobian_error (max |J| of the block, or the value's error scale / |arg|).
"""

import _casadi_cases as C
import casadi as ca
import mpmath
import numpy as np
import pytest

# Both Jacobians are evaluated from the same rounded intermediates but in different
# association orders (AD multiplies partials backwards, the spec forwards), so they differ
# by rounding only.  Few eps for most ops; composed ops (power, slerp: op tolerance 16)
# near their ill-conditioned sets (power at q = -(1e-8 rotation): 11.6 eps measured) get
# their own tolerance, as the derived Jacobian does in test_casadi_values.
AD_TOL = 8


def _tol(op):
    return max(AD_TOL, op.tolerance_eps)


@pytest.mark.parametrize("kind", ["SX", "MX"])
@pytest.mark.parametrize("name", list(C.spec.OPS))
def test_derived_jacobian_matches_casadi_ad(name, kind):
    op = C.spec.OPS[name]
    x, y, jd = C.flat_graph(name, kind)
    f = ca.Function("f", [x], [jd, ca.jacobian(y, x)])
    checked, failures = 0, []
    for inputs in C.cases(name):
        if (
            C.known_issue(name, inputs)
            or C.known_issue(name, inputs, "ad")
            or C.near_singular(name, inputs)
            or C.discontinuous(name, inputs)
        ):
            continue
        checked += 1
        derived, ad = (np.array(m) for m in f(C.flat_inputs(name, inputs)))
        k = 0
        for a in op.inputs:
            d = derived[:, k : k + a.size].ravel()
            g = ad[:, k : k + a.size].ravel()
            k += a.size
            err = C.jacobian_error(name, inputs, a.name, [mpmath.mpf(v) for v in d], g)
            if not err <= _tol(op):
                failures.append(f"d_{a.name}: {err:.3g} eps at {inputs}")
    assert checked >= 10
    assert not failures, "\n".join(failures[:8])
