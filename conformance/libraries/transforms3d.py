"""transforms3d.quaternions: wxyz NumPy arrays, module functions."""

from __future__ import annotations

import numpy as np

from ..contract import contract
from .base import PythonLibrary

# every Euler entry: (frame, sequence)
EULER = [
    (frame, a + b + c)
    for frame in ("intrinsic", "extrinsic")
    for a in "xyz"
    for b in "xyz"
    for c in "xyz"
    if a != b and b != c
]


class Transforms3d(PythonLibrary):
    title = "transforms3d"
    module = "transforms3d"
    distribution = "transforms3d"
    conventions = {"order": "wxyz (same)", "product": "Hamilton (same)", "jacobians": "none"}
    notes = {
        "rotate": "rotate_vector(v, q) (assumes unit q)",
        "to_matrix": "quat2mat(q) (normalizes q)",
        "from_matrix": "mat2quat(R) (Bar-Itzhack: nearest rotation; either sign: compared up to q ~ -q)",
        "from_axis_angle": "axangle2quat(axis, angle) (normalizes the axis)",
        "to_axis_angle": "quat2axangle(q)",
        "power": "qpow(q, t)",
        "from_euler_<frame>_<seq>": "transforms3d.euler.euler2quat(*angles, axes='r<seq>' (intrinsic) or 's<seq>' (extrinsic))",
        "to_euler_<frame>_<seq>": "transforms3d.euler.quat2euler(q, axes=...) (through the rotation matrix)",
    }

    # transforms3d's docstrings: quat2mat and quat2axangle "allow quaternions that have not
    # been normalized" (quat2axangle: angle 2 acos(w/|q|), in [0, 2 pi]; NaN angle for a
    # non-finite quaternion); mat2quat takes a rotation matrix (the nearest one, Bar-Itzhack);
    # rotate_vector assumes a unit quaternion; nothing else on NaN or inf
    contract = contract(
        "transforms3d.quaternions docstrings",
        nonfinite="undefined",
        sign="either",
        ops={
            "to_matrix": {"inputs": "normalizes"},
            # quat2axangle: "identity_thresh: threshold below which the norm of the vector part
            # ... is deemed to be 0"; its default is 3 eps
            "to_axis_angle": {"inputs": "normalizes", "angles": "any", "identity_below": 3 * 2.0**-52},
            "from_matrix": {"inputs": "unit"},
            "rotate": {"inputs": "unit"},
            # quat2euler goes through quat2mat ("allows quaternions that have not been
            # normalized") and mat2euler, whose ranges are not quatspec's (its proper
            # sequences take the other solution, its rotating frames put 0 first at a lock)
            **{f"to_euler_{frame}_{seq}": {"inputs": "normalizes", "angles": "any"} for frame, seq in EULER},
        },
    )

    # why each DEFECT verify finds is one (docs/verify-findings.md), from transforms3d 0.4's source
    findings = {
        "exp": "qexp(q) of a real quaternion (v = 0) returns (1, 0, 0, 0) whatever w: qexp(-1) = 1, not 1/e "
        "(it drops the factor e^w when |v| = 0)",
        "log": "qlog(q) of a real quaternion returns (1, 0, 0, 0) (not (log w, 0, 0, 0)): qlog(1) = 1, not 0",
        "power": "qpow goes through the same real-quaternion branch: (-1)^t is 1",
        "to_axis_angle": "quat2axangle takes the angle as 2 acos(w/|q|): near the identity (angle 2e-8) acos "
        "of a number within 1e-16 of 1 keeps a few digits only",
        **{
            f"to_euler_{frame}_{seq}": "quat2euler goes through the rotation matrix (quat2mat, then mat2euler): "
            "the middle angle of a proper sequence is atan2 of a sum of squares of matrix entries, which at a "
            "rotation of 1e-15 are below rounding, and mat2euler treats a middle angle below 4 eps as 0 (its "
            "_EPS4): the angles of a small rotation keep an absolute accuracy of ~1e-16 only, 0 at 1e-300"
            for frame, seq in EULER
            if seq[0] == seq[2]
        },
    }

    def functions(self):
        import transforms3d.quaternions as tq

        def to_axis_angle(c):
            axis, angle = tq.quat2axangle(np.asarray(c["q"]))
            return {"axis": axis, "angle": angle}

        ops = {
            "multiply": lambda c: {"out": tq.qmult(c["q"], c["p"])},
            "conjugate": lambda c: {"out": tq.qconjugate(c["q"])},
            "inverse": lambda c: {"out": tq.qinverse(c["q"])},
            "norm": lambda c: {"out": tq.qnorm(c["q"])},
            "exp": lambda c: {"out": tq.qexp(c["q"])},
            "log": lambda c: {"out": tq.qlog(c["q"])},
            "power": lambda c: {"out": tq.qpow(c["q"], c["t"])},
            "rotate": lambda c: {"out": tq.rotate_vector(c["v"], c["q"])},
            "to_matrix": lambda c: {"out": tq.quat2mat(c["q"])},
            "from_matrix": lambda c: {"out": tq.mat2quat(np.reshape(c["R"], (3, 3)))},
            "from_axis_angle": lambda c: {"out": tq.axangle2quat(c["axis"], c["angle"])},
            "to_axis_angle": to_axis_angle,
        }
        import transforms3d.euler as te

        for frame, seq in EULER:
            axes = ("r" if frame == "intrinsic" else "s") + seq  # r: rotating (moving) axes, s: static
            ops[f"from_euler_{frame}_{seq}"] = lambda c, a=axes: {"out": te.euler2quat(*c["angles"], axes=a)}
            ops[f"to_euler_{frame}_{seq}"] = lambda c, a=axes: {"angles": te.quat2euler(c["q"], axes=a)}
        return ops, {}


ADAPTER = Transforms3d
