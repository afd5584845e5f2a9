"""Two entries of an attitude estimator and controller, written on quatspec's entries.

Generate them as C, NumPy and CasADi with their Jacobians, compute their conformance
vectors and check all three (docs/your-own-functions.md):

    python -m generator --spec examples/user_spec/my_residuals.py --prefix my_ --out build/my_residuals
    python -m conformance.vectors --spec examples/user_spec/my_residuals.py --out build/my_residuals/vectors
    python -m generator --spec examples/user_spec/my_residuals.py --prefix myf_ --target c --scalar float \
        --out build/my_residuals/float
"""

import sympy as sp

import spec.catalog as qs
from spec import Norm, Q, V, op

# gravity in the world frame (z up), m/s^2: what an accelerometer at rest measures, rotated
G_WORLD = sp.Matrix([0, 0, sp.Rational(980665, 100000)])


@op(
    doc="Accelerometer residual R(q/|q|)^T g - f_body: the specific force a body-frame accelerometer at rest should read (g = 9.80665 m/s^2 along world z), minus what it read.",
    inputs={"q": Q, "f_body": V},
    outputs={"r": V},
    tol=8,
    singular="q = 0: NaN (no rotation)",
    # the two terms cancel near the solution: errors against their sizes, not the residual's
    error_scale=lambda q, f_body: G_WORLD[2] + Norm(*f_body),
)
def gravity_residual(q, f_body):
    return qs.rotate(qs.conjugate(qs.normalize(q)), G_WORLD) - f_body


@op(
    doc="Attitude-control error of q against q_ref: the rotation vector of e = q_ref* (x) q (|e_att| <= pi, q and -q alike) and the body-rate error omega - R(e)^T omega_ref.",
    inputs={"q": Q, "q_ref": Q, "omega": V, "omega_ref": V},
    outputs={"e_att": V, "e_rate": V},
    tol=8,
    singular="e_att flips across 180 deg (as attitude_error_rotvec); q or q_ref = 0: e_rate NaN",
    # radians and radians per second side by side: errors against 2 rad and the rates' sizes
    error_scale=lambda q, q_ref, omega, omega_ref: 2 + Norm(*omega) + Norm(*omega_ref),
    # e_att is attitude_error_rotvec's: where rounding at a precision decides the side of its
    # 180 deg flip, so it does here (the float32 vectors report those cases out of range)
    rounding_decided=qs.attitude_error_rotvec.rounding_decided,
)
def attitude_control_error(q, q_ref, omega, omega_ref):
    e = qs.normalize(qs.multiply(qs.conjugate(q_ref), q))
    return qs.attitude_error_rotvec(q, q_ref), omega - qs.rotate(qs.conjugate(e), omega_ref)
