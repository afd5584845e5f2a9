"""pyquaternion: pyquaternion.Quaternion (w, x, y, z), Hamilton product."""

from __future__ import annotations

import numpy as np

from ..claims import Claim
from ..contract import contract
from .base import PythonLibrary


class PyQuaternion(PythonLibrary):
    title = "pyquaternion"
    module = "pyquaternion"
    distribution = "pyquaternion"
    conventions = {"order": "wxyz (same)", "product": "Hamilton (same)", "jacobians": "none"}
    notes = {
        "power": "q ** t (polar decomposition)",
        "rotate": "q.rotate(v) (q v q*)",
        "to_matrix": "q.rotation_matrix (normalizes q)",
        "from_matrix": "Quaternion(matrix=R) (refuses non-orthogonal R; either sign: compared up to q ~ -q)",
        "from_axis_angle": "Quaternion(axis=axis, angle=angle) (normalizes the axis)",
        "to_axis_angle": "(q.axis, q.angle)",
        "slerp_shortest": "Quaternion.slerp(q0, q1, t); it flips q0 where quatspec flips q1, so its result is negated where q0 . q1 < 0",
        "distance_euclidean": "Quaternion.absolute_distance(q, p) = min(|q - p|, |q + p|) (no normalization)",
        "distance_intrinsic": "not provided: Quaternion.distance is documented as the geodesic on the hypersphere, where q and -q are pi apart, not a distance of rotations",
        "qdot_body": "q.derivative(omega) = 1/2 q omega: body frame (its docstring says rates about the global axes)",
        "integrate_body": "q.integrate(omega, dt): q (x) exp(omega dt / 2), body frame, then normalized (its docstring says global axes)",
    }
    # pyquaternion's docstrings: rotate, rotation_matrix, axis, angle, slerp and integrate
    # "implicitly normalise" the quaternion; angle is "within the range (-pi:pi) with the
    # direction of rotation indicated by the sign"; slerp's amount is "between 0 and 1" (and
    # clipped); Quaternion(matrix=R) requires an orthogonal R; nothing on NaN or inf
    contract = contract(
        "pyquaternion docstrings (Quaternion.rotate, .angle, .slerp, .integrate, __init__(matrix=))",
        nonfinite="undefined",
        sign="either",
        ops={
            **{op: {"inputs": "normalizes"} for op in ("rotate", "to_matrix", "integrate_body")},
            "to_axis_angle": {"inputs": "normalizes", "angles": "any"},
            "slerp_shortest": {"inputs": "normalizes", "t": (0, 1)},
            "from_matrix": {"inputs": "unit"},
            "distance_euclidean": {"inputs": "unit"},
        },
    )
    # why each DEFECT verify finds is one (docs/verify-findings.md), from pyquaternion 0.9.9's source
    findings = {
        "log": "Quaternion.log returns (log|q|, 0, 0, 0) when |v| is below its tolerance (1e-17): log(-1) = 0 "
        "instead of pi about an axis, and every rotation of angle below ~2e-17 loses its vector part",
        "power": "q ** t goes through the polar decomposition with an undefined axis at |v| = 0: (-1) ** t is NaN",
        "to_axis_angle": "Quaternion.axis returns (0, 0, 0) when |v| < 1e-17 (its docstring documents that only "
        "for a null rotation): a 1e-300 rotation gets a zero, non-unit axis",
    }
    claims = [
        Claim(
            "pyquaternion.Quaternion.derivative",
            "frame of the rate vector",
            "world",
            "docstring: rotation rates about the global x, y and z axes",
            {"world": "qdot_world", "body": "qdot_body"},
        ),
        Claim(
            "pyquaternion.Quaternion.integrate",
            "frame of the rate vector",
            "world",
            "docstring: rotation rates about the global x, y and z axes",
            {"world": "integrate_world", "body": "integrate_body"},
        ),
    ]

    def functions(self):
        from pyquaternion import Quaternion as Q

        def q(v):
            return Q(np.asarray(v, dtype=float))

        def to_axis_angle(c):
            x = q(c["q"])
            return {"axis": x.axis, "angle": x.angle}

        def slerp(c):
            out = Q.slerp(q(c["q0"]), q(c["q1"]), c["t"]).elements
            return {"out": -out if np.dot(c["q0"], c["q1"]) < 0 else out}

        def integrate(c):
            x = q(c["q"])
            x.integrate(c["omega"], c["dt"])
            return {"out": x.elements}

        derivative = lambda c: {"out": q(c["q"]).derivative(c["omega"]).elements}
        ops = {
            "conjugate": lambda c: {"out": q(c["q"]).conjugate.elements},
            "inverse": lambda c: {"out": q(c["q"]).inverse.elements},
            "norm": lambda c: {"out": q(c["q"]).norm},
            "normalize": lambda c: {"out": q(c["q"]).normalised.elements},
            "multiply": lambda c: {"out": (q(c["q"]) * q(c["p"])).elements},
            "add": lambda c: {"out": (q(c["q"]) + q(c["p"])).elements},
            "sub": lambda c: {"out": (q(c["q"]) - q(c["p"])).elements},
            "scale": lambda c: {"out": (q(c["q"]) * c["s"]).elements},
            "negate": lambda c: {"out": (-q(c["q"])).elements},
            "exp": lambda c: {"out": Q.exp(q(c["q"])).elements},
            "log": lambda c: {"out": Q.log(q(c["q"])).elements},
            "power": lambda c: {"out": (q(c["q"]) ** c["t"]).elements},
            "rotate": lambda c: {"out": q(c["q"]).rotate(np.asarray(c["v"], dtype=float))},
            "to_matrix": lambda c: {"out": q(c["q"]).rotation_matrix},
            "from_matrix": lambda c: {"out": Q(matrix=np.reshape(c["R"], (3, 3))).elements},
            "from_axis_angle": lambda c: {"out": Q(axis=c["axis"], angle=c["angle"]).elements},
            "to_axis_angle": to_axis_angle,
            "slerp_shortest": slerp,
            "distance_euclidean": lambda c: {"out": Q.absolute_distance(q(c["q"]), q(c["p"]))},
            "qdot_body": derivative,
            "integrate_body": integrate,
        }
        claims = {"pyquaternion.Quaternion.derivative": derivative, "pyquaternion.Quaternion.integrate": integrate}
        return ops, claims


ADAPTER = PyQuaternion
