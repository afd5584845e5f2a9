"""quatspec's single source of truth: every quaternion operation as a SymPy expression.

``spec.OPS`` maps each operation name to its :class:`spec.core.Op` entry, in catalog order.
``spec.CONVENTIONS`` is the machine-readable convention table.  Nothing in this package
knows about any target language; ``generator/`` reads it, never the other way round.
"""

# registration order is the catalog order: the import order below is deliberate
from . import algebra, exp_log, interpolation, kinematics, metrics, rotation, sampling  # noqa: F401  (registers)
from . import attitude_error  # noqa: F401  (registers; last, so the catalog order of earlier groups stays)
from .core import (
    M,
    Q,
    REGISTRY,
    S,
    V,
    Arg,
    Norm,
    Op,
    SpecError,
    all_zero,
    conj,
    cross,
    dot,
    guard,
    hamilton,
    im,
    let,
    magnitude,
    op,
    quat,
    vec3,
    where,
)

OPS = REGISTRY

GROUPS = {
    "algebra": "Quaternion algebra (seed sections 2, 4 and eq. 14)",
    "rotation": "Rotating vectors and converting between representations",
    "exp_log": "Exponential, logarithm and powers (seed eqs. 10-13)",
    "kinematics": "Derivatives, angular velocity and integration (seed section 6)",
    "interpolation": "Interpolation (seed section 7)",
    "metrics": "Distances between rotations (seed section 8)",
    "sampling": "Uniform random rotations (seed section 9)",
    "attitude_error": "Attitude-error residuals for optimal control (seed eqs. 8, 14, 11, 24)",
}

CONVENTIONS = {
    "quaternion_order": "wxyz",  # scalar first, seed eq. 2
    "product": "hamilton",  # seed eq. 14; i*j = k
    "rotation": "active",  # rotate(q, v) = q (x) v (x) q*, seed eq. 15
    "composition": "multiply(q, p) applies p first, then q",
    "vector_order": "xyz",
    "matrix_storage": "row-major",
    "angle_unit": "radian",
    "omega_frames": "body: qdot = 1/2 q (x) omega (eq. 16); world: qdot = 1/2 omega (x) q (eq. 17)",
    "jacobian_layout": "d_<arg>[i][j] = d out_flat[i] / d arg_flat[j]; outputs concatenated in order, row-major",
    "log_angle_range": "[0, pi] (atan2(|v|, w))",
    "slerp": "literal (no sign flip); slerp_shortest flips q1 when q0 . q1 < 0",
}

# with the vocabulary of a user's spec module (spec.user): `from spec import op, Q, V, S, where, guard`
__all__ = [
    "OPS",
    "GROUPS",
    "CONVENTIONS",
    "Arg",
    "Op",
    "SpecError",
    "op",
    "Q",
    "V",
    "S",
    "M",
    "where",
    "guard",
    "let",
    "magnitude",
    "Norm",
    "all_zero",
    "dot",
    "cross",
    "hamilton",
    "conj",
    "im",
    "quat",
    "vec3",
]
