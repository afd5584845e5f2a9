"""transforms3d.quaternions: wxyz NumPy arrays, module functions."""

from __future__ import annotations

import numpy as np

from ..contract import contract
from .base import PythonLibrary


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
        return ops, {}


ADAPTER = Transforms3d
