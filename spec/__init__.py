"""quatspec's single source of truth: every quaternion operation as a SymPy expression.

``spec.OPS`` maps each operation name to its :class:`spec.registry.Op` entry, in the
order of ``spec.GROUPS``.
``spec.CONVENTIONS`` is the machine-readable convention table.  Nothing in this package
knows about any target language; ``generator/`` reads it, never the other way round.
"""

import importlib

from .errors import SpecError
from .registry import REGISTRY, Arg, M, Op, Q, S, V, arrange, op
from .tangent_program import tangent_entries
from .vocabulary import Norm, all_zero, conj, cross, dot, guard, hamilton, im, let, magnitude, quat, vec3, where

# The groups of the catalog, in its order, with their titles: each is the module spec/<group>.py.
# This list, not the order Python imports the modules in, is the order of spec.OPS (arrange),
# and so of everything generated from it; a module that defines entries must be listed.
GROUPS = {
    "algebra": "Quaternion algebra (seed sections 2, 4 and eq. 14)",
    "exp_log": "Exponential, logarithm and powers (seed eqs. 10-13)",
    "interpolation": "Interpolation (seed section 7)",
    "kinematics": "Derivatives, angular velocity and integration (seed section 6)",
    "metrics": "Distances between rotations (seed section 8)",
    "rotation": "Rotating vectors and converting between representations",
    "sampling": "Uniform random rotations (seed section 9)",
    "attitude_error": "Attitude-error residuals for optimal control (seed eqs. 8, 14, 11, 24)",
    "tangent": "Tangent space: Lie Jacobians, retract and local (right perturbations)",
    "euler": "Euler angles: 12 sequences, intrinsic and extrinsic",
    "layout": "Storage order: scalar-last (x, y, z, w) conversions",
}

for _group in GROUPS:  # each registers its entries
    importlib.import_module(f"{__name__}.{_group}")
del _group
arrange(GROUPS)

OPS = REGISTRY
# <op>_with_tangent_jacobians as entries of their own ("<op>_tangent"), for the vector set
TANGENT_OPS = tangent_entries(OPS)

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
    "tangent": (
        "right perturbations (Sola et al., 'A micro Lie theory'): Exp(d) = from_rotvec(d), "
        "retract(q, d) = q (x) Exp(d), local(q, p) = to_rotvec(q* (x) p) with |local| <= pi; "
        "Exp(r + dr) = Exp(r) (x) Exp(J_r(r) dr) to first order (right_jacobian). The left variants "
        "perturb in the world frame: Exp(d) (x) q, Exp(r + dr) = Exp(J_l(r) dr) (x) Exp(r), "
        "J_l(r) = J_r(-r) = J_r(r)^T = R(r) J_r(r); a left perturbation d_l equals the right one R(q)^T d_l"
    ),
    "euler_angles": (
        "from_euler_<frame>_<seq>(angles): angles[i] (radians) about axis seq[i]; intrinsic (moving axes): "
        "q = q_seq0(a0) (x) q_seq1(a1) (x) q_seq2(a2); extrinsic (fixed axes): q = q_seq2(a2) (x) q_seq1(a1) "
        "(x) q_seq0(a0); to_euler: a0, a2 in (-pi, pi], a1 in [-pi/2, pi/2] (Tait-Bryan) or [0, pi] (proper); "
        "at exact gimbal lock a2 = 0 (as scipy)"
    ),
}

# with the vocabulary of a user's spec module (spec.user): `from spec import op, Q, V, S, where, guard`
__all__ = [
    "OPS",
    "TANGENT_OPS",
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
