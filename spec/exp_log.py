"""Exponential, logarithm and powers of general quaternions (seed eqs. 10-13)."""

import sympy as sp

from .functions import exp_general, finite_nonzero, log_general, power_general
from .registry import Q, S, op
from .vocabulary import Norm, all_zero, current_build, hamilton, let, quat, where


@op(
    doc="exp(q) = e^w (cos|v|, v sin|v|/|v|) for any q; series below |v|^2 = 0.1, exact at v = 0.",
    eq="10",
    formula=r"\exp(\mathbf q) = e^{q_w}\left(\cos\|\vec q\|,\ \frac{\vec q}{\|\vec q\|}\sin\|\vec q\|\right)",
    inputs={"q": Q},
    outputs={"out": Q},
    tol=8,
    singular="none: smooth everywhere (overflows to inf/NaN for w > 709)",
    # e^w and the angle |v| are known to |w| and |v| eps (|v| is a rounded hypot)
    conditioning=lambda q: Norm(*q),
)
def exp(q):
    return exp_general(q)


@op(
    doc="log(q) = (ln|q|, v/|v| atan2(|v|, w)) for any q; vector angle in [0, pi], series for small |v|/w.",
    eq="11",
    formula=r"\ln\mathbf q = \left(\ln\|\mathbf q\|,\ \frac{\vec q}{\|\vec q\|}\operatorname{atan2}(\|\vec q\|, q_w)\right)",
    inputs={"q": Q},
    outputs={"out": Q},
    tol=8,
    singular="q = 0 gives (-inf, 0, 0, 0); on the negative real axis (v = 0, w < 0) returns (ln|w|, pi, 0, 0), Jacobian unbounded as v -> 0 there",
    # automatic differentiation of the atan2(|v|, w) v/|v| branch forms 1/|v|^2
    derivative_overflow={"ad": lambda x: x["q"][0] < 0 and 0 < max(map(abs, x["q"][1:])) < 1e-154 * -x["q"][0]},
)
def log(q):
    return log_general(q)


@op(
    doc="q^t = exp(t log q) for any q and real t, in polar form; inherits log's branch (angle in [0, pi]).",
    eq="12",
    formula=r"\mathbf q^t = \exp(t \ln\mathbf q) = \|\mathbf q\|^t\left(\cos t\phi,\ \hat u \sin t\phi\right), \quad \phi = \operatorname{atan2}(\|\vec q\|, q_w),\ \hat u = \vec q / \|\vec q\|",
    inputs={"q": Q, "t": S},
    outputs={"out": Q},
    represents={"out": "unit-quaternion"},
    tol=16,
    singular="as log: q = 0 and the negative real axis; q^0 = 1 for every q (0, inf and NaN included)",
    # d q^t / dt = log(q) q^t: relative condition |t| |log q| (|t ln|q|| off the sphere)
    conditioning=lambda q, t: sp.Abs(t) * Norm(sp.log(Norm(*q)), sp.atan2(Norm(*q[1:]), q[0])),
    # the Jacobian grows like 1/|v| within 1e-6 (relative) of the negative real axis
    near_singular=lambda x: x["q"][0] < 0 and 0 < max(map(abs, x["q"][1:])) < 1e-6 * -x["q"][0],
)
def power(q, t):
    return power_general(q, t)


@op(
    doc="q^p = exp(log(q) (x) p) for any quaternions q, p (log on the left, as docs/math.md eq. 13).",
    eq="13",
    formula=r"\mathbf q^{\mathbf p} = \exp(\ln(\mathbf q) \otimes \mathbf p)",
    inputs={"q": Q, "p": Q},
    outputs={"out": Q},
    tol=16,
    singular="as log: q = 0 and the negative real axis; q^0 = 1 for every q (0, inf and NaN included)",
    # exp(log(q) (x) p): the exponent is known to |log q| |p| eps
    conditioning=lambda q, p: Norm(sp.log(Norm(*q)), sp.atan2(Norm(*q[1:]), q[0])) * Norm(*p),
)
def power_quat(q, p):
    general = exp_general(let(hamilton(log_general(q), p)))
    if current_build().range == "ordinary":
        return general  # q finite and nonzero there (log's range assumption)
    # q^0 = 1 for every q, as power(q, 0) (IEEE pow(x, 0) = 1): explicitly where ln|q| does
    # not exist (q = 0, infinite or NaN components), where log(q) (x) 0 would be NaN
    p0 = sp.And(all_zero(*p), sp.Not(finite_nonzero(q)))
    return where(p0, quat(1, sp.zeros(3, 1)), general, why="q^0 = 1 where ln|q| does not exist")
