"""Attitude-error residuals for optimal control: q and -q (the same rotation) alike.

Each compares q with a reference q_ref through the error rotation e = q_ref* (x) q (seed
eqs. 8 and 14), reusing the algebra and the rotation-vector helpers of the catalog.
"""

import sympy as sp

from .functions import near_sign_change
from .registry import Q, S, V, op
from .rotation import to_rotvec
from .vocabulary import Norm, conj, dot, hamilton, im, let, where


def _error(q, q_ref):
    """e = q_ref* (x) q: the rotation taking q_ref to q, expressed in q_ref's body frame."""
    return let(hamilton(conj(q_ref), q))


@op(
    doc="1 - (q . q_ref)^2 = sin^2(angle/2) for unit inputs; polynomial, the same for q and -q (and q_ref and -q_ref).",
    eq="24",
    formula=r"\mathrm{out} = 1 - (\mathbf q \cdot \mathbf q_{\mathrm{ref}})^2",
    inputs={"q": Q, "q_ref": Q},
    outputs={"out": S},
    tol=8,
    singular="none: polynomial, smooth everywhere (cancels for nearby rotations: errors against |q|^2 |q_ref|^2)",
    error_scale=lambda q, q_ref: dot(q, q) * dot(q_ref, q_ref),
)
def attitude_error_dot(q, q_ref):
    d = let(dot(q, q_ref))
    return 1 - d * d


@op(
    doc="sign(w_e) Im(e) for e = q_ref* (x) q, sign(0) = +1: sin(angle/2) axis for unit inputs, the same for q and -q.",
    eq="14",
    formula=r"\mathrm{out} = \operatorname{sign}(e_w)\operatorname{Im}\mathbf e, \quad \mathbf e = \mathbf q_{\mathrm{ref}}^* \otimes \mathbf q,\ \operatorname{sign}(0) = 1",
    inputs={"q": Q, "q_ref": Q},
    outputs={"out": V},
    tol=4,
    singular="jumps to its negative where e is 180 deg (w_e = 0); smooth elsewhere (errors against |q| |q_ref|)",
    error_scale=lambda q, q_ref: Norm(*q) * Norm(*q_ref),
    finite_domain={"values": (), "jacobians": ()},
    rounding_decided=lambda x, eps: near_sign_change(x["q"], x["q_ref"], 64 * eps),
)
def attitude_error_vec(q, q_ref):
    e = _error(q, q_ref)
    return where(e[0] < 0, -1, 1, why="w_e < 0: -e, the same rotation") * im(e)


@op(
    doc="Rotation vector of e = q_ref* (x) q with |r| <= pi (to_rotvec of e), the same for q and -q; exact at q = q_ref.",
    eq="11",
    formula=r"\mathrm{out} = \operatorname{to\_rotvec}(\mathbf e), \quad \mathbf e = \mathbf q_{\mathrm{ref}}^* \otimes \mathbf q",
    inputs={"q": Q, "q_ref": Q},
    outputs={"out": V},
    represents={"out": "rotvec"},
    tol=8,
    singular="flips to -r across 180 deg (w_e = 0); q or q_ref = 0 gives r = 0 (errors against 2 rad: e cancels for nearby rotations, r is scale-free)",
    error_scale=lambda q, q_ref: sp.Integer(2),
    rounding_decided=lambda x, eps: near_sign_change(x["q"], x["q_ref"], 64 * eps),
)
def attitude_error_rotvec(q, q_ref):
    return to_rotvec(_error(q, q_ref))
