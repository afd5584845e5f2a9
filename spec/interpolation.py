"""Spherical linear interpolation (seed section 7)."""

from .core import Q, S, conj, dot, hamilton, let, op, where
from .functions import power_general


def _slerp(q0, q1, t):
    r = let(hamilton(q1, conj(q0)))
    return hamilton(power_general(r, t), q0)


@op(
    doc="Literal seed slerp (q1 (x) q0*)^t (x) q0: no sign flip, so q1 ~ -q0 takes the long way; any real t.",
    eq="21",
    formula=r"\mathrm{out} = \left(\mathbf q_1 \otimes \mathbf q_0^*\right)^t \otimes \mathbf q_0",
    inputs={"q0": Q, "q1": Q, "t": S},
    outputs={"out": Q},
    tol=16,
    singular="q1 (x) q0* on the negative real axis (q1 = -q0 exactly): rotates about x, as log does",
)
def slerp(q0, q1, t):
    return _slerp(q0, q1, t)


@op(
    doc="Shortest-path slerp: seed eq. 21 with q1 replaced by -q1 when q0 . q1 < 0; any real t.",
    eq="21",
    formula=r"\mathrm{out} = \left(\mathbf q_1' \otimes \mathbf q_0^*\right)^t \otimes \mathbf q_0, \quad \mathbf q_1' = -\mathbf q_1 \ \text{if}\ \mathbf q_0 \cdot \mathbf q_1 < 0,\ \text{else}\ \mathbf q_1",
    inputs={"q0": Q, "q1": Q, "t": S},
    outputs={"out": Q},
    tol=16,
    singular="switches branch (Jacobian jumps) where q0 . q1 changes sign",
)
def slerp_shortest(q0, q1, t):
    q1s = let(where(dot(q0, q1) < 0, -q1, q1))
    return _slerp(q0, q1s, t)
