"""rowan: wxyz NumPy arrays, module functions (https://rowan.readthedocs.io)."""

from __future__ import annotations

import numpy as np

from ..claims import Claim
from ..contract import contract
from .base import PythonLibrary


class Rowan(PythonLibrary):
    title = "rowan"
    module = "rowan"
    distribution = "rowan"
    conventions = {"order": "wxyz (same)", "product": "Hamilton (same)", "jacobians": "none"}
    notes = {
        "qdot_body": "rowan.calculus.derivative(q, omega) = 1/2 q omega: body frame (its docstring says 1/2 v q)",
        "integrate_world": "rowan.calculus.integrate(q, omega, dt) = exp(omega dt/2) q: world frame",
        "slerp": "rowan.interpolate.slerp(q0, q1, t, ensure_shortest=False)",
        "slerp_shortest": "rowan.interpolate.slerp(q0, q1, t, ensure_shortest=True)",
        "distance_euclidean": "rowan.geometry.sym_distance (no normalization)",
        "distance_intrinsic": "rowan.geometry.sym_intrinsic_distance (half angle, as quatspec)",
        "from_matrix": "rowan.from_matrix (either sign: compared up to q ~ -q)",
        "to_matrix": "rowan.to_matrix(q) (require_unit=True: refuses non-unit q)",
    }
    # rowan's docstrings: slerp's "t in [0, 1]; values outside are assumed to be 0 or 1";
    # to_axis_angle, to_matrix, slerp, calculus.* call _validate_unit (unit quaternions only)
    # and to_axis_angle's angle is 2 arccos(w), in [0, 2 pi]; sym_distance and
    # sym_intrinsic_distance are stated "when applied to unit quaternions"; nothing is said
    # of NaN or inf
    contract = contract(
        "rowan's docstrings (interpolate.slerp, functions._validate_unit, geometry.sym_*)",
        nonfinite="undefined",
        sign="either",
        ops={
            **{op: {"inputs": "unit"} for op in ("to_matrix", "rotate", "qdot_body", "integrate_world")},
            **{op: {"inputs": "unit"} for op in ("distance_euclidean", "distance_intrinsic")},
            "to_axis_angle": {"inputs": "unit", "angles": "any"},
            "slerp": {"inputs": "unit", "t": (0, 1)},
            "slerp_shortest": {"inputs": "unit", "t": (0, 1)},
        },
    )
    # why each DEFECT verify finds is one (docs/verify-findings.md), from rowan 1.3's source
    findings = {
        "exp": "rowan.exp zeroes the vector part wherever np.isclose(|v|, 0), i.e. |v| <= 1e-8 (numpy's default "
        "atol): exp((0, 1e-8, 0, 0)) = (1, 0, 0, 0) instead of (cos 1e-8, sin 1e-8, 0, 0)",
        "log": "rowan.log takes the angle as arccos(w/|q|), which loses half the digits near the identity, and sets "
        "the vector part to 0 wherever np.isclose(|v|, 0) (|v| <= 1e-8): log(-1) = 0 and log of a rotation by "
        "2e-8 is 0",
        "power": "rowan.power is exp(t log(q)) with the log above: below |v| = 1e-8 the angle is lost, so q^t of a "
        "quaternion near -1 is (1, 0, 0, 0)",
        "slerp": "rowan.interpolate.slerp is q0 (q0* q1)^t through rowan.power: where q0* q1 is near -1 (q1 near "
        "-q0) its log is lost and the result is q0 at t = 1",
        "slerp_shortest": "the same power: for q0, q1 1e-8 apart, (q0* q1)^t is computed through arccos near 1 and "
        "the np.isclose cut-off, so the interpolant stays at q0",
        "integrate_world": "rowan.calculus.integrate is exp(omega dt / 2) q with rowan.exp: an angular step below "
        "1e-8 rad is dropped (np.isclose cut-off), so q comes back unchanged",
        "distance_intrinsic": "rowan.geometry.sym_intrinsic_distance goes through rowan.log (arccos and the "
        "np.isclose cut-off): two rotations 1e-8 apart are at distance 0",
        "to_axis_angle": "rowan.to_axis_angle takes angle = 2 arccos(w): near the identity (w = 1 - 5e-17 at angle "
        "2e-8) arccos returns 0 or loses all digits of the angle",
    }
    claims = [
        Claim(
            "rowan.calculus.derivative",
            "frame of the angular velocity v",
            "world",
            "docstring: qdot = 1/2 v q",
            {"world": "qdot_world", "body": "qdot_body"},
        ),
        Claim(
            "rowan.calculus.integrate",
            "frame of the angular velocity v",
            "world",
            "docstring: q(t + dt) = exp(1/2 v dt) q",
            {"world": "integrate_world", "body": "integrate_body"},
        ),
    ]

    def functions(self):
        import rowan as r

        def to_axis_angle(c):
            axis, angle = r.to_axis_angle(c["q"])
            return {"axis": axis, "angle": angle}

        ops = {
            "conjugate": lambda c: {"out": r.conjugate(c["q"])},
            "inverse": lambda c: {"out": r.inverse(c["q"])},
            "norm": lambda c: {"out": r.norm(c["q"])},
            "normalize": lambda c: {"out": r.normalize(c["q"])},
            "multiply": lambda c: {"out": r.multiply(c["q"], c["p"])},
            "exp": lambda c: {"out": r.exp(c["q"])},
            "log": lambda c: {"out": r.log(c["q"])},
            "power": lambda c: {"out": r.power(c["q"], c["t"])},
            "rotate": lambda c: {"out": r.rotate(c["q"], c["v"])},
            "to_matrix": lambda c: {"out": r.to_matrix(c["q"])},
            "from_matrix": lambda c: {"out": r.from_matrix(np.reshape(c["R"], (3, 3)))},
            "from_axis_angle": lambda c: {"out": r.from_axis_angle(c["axis"], c["angle"])},
            "to_axis_angle": to_axis_angle,
            "qdot_body": lambda c: {"out": r.calculus.derivative(c["q"], c["omega"])},
            "integrate_world": lambda c: {"out": r.calculus.integrate(c["q"], c["omega"], c["dt"])},
            "slerp": lambda c: {"out": r.interpolate.slerp(c["q0"], c["q1"], c["t"], ensure_shortest=False)},
            "slerp_shortest": lambda c: {"out": r.interpolate.slerp(c["q0"], c["q1"], c["t"], ensure_shortest=True)},
            "distance_euclidean": lambda c: {"out": r.geometry.sym_distance(c["q"], c["p"])},
            "distance_intrinsic": lambda c: {"out": r.geometry.sym_intrinsic_distance(c["q"], c["p"])},
        }
        claims = {
            "rowan.calculus.derivative": lambda c: {"out": r.calculus.derivative(c["q"], c["omega"])},
            "rowan.calculus.integrate": lambda c: {"out": r.calculus.integrate(c["q"], c["omega"], c["dt"])},
        }
        return ops, claims


ADAPTER = Rowan
