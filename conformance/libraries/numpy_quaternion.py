"""numpy-quaternion: quaternion.quaternion (wxyz), NumPy ufuncs."""

from __future__ import annotations

import numpy as np

from ..contract import contract
from .base import PythonLibrary


class NumpyQuaternion(PythonLibrary):
    title = "numpy-quaternion"
    module = "quaternion"
    distribution = "numpy-quaternion"
    conventions = {"order": "wxyz (same)", "product": "Hamilton (same)", "jacobians": "none"}
    notes = {
        "norm": "abs(q) (numpy-quaternion's q.norm() is the squared norm)",
        "power": "q ** t",
        "power_quat": "q ** p",
        "slerp": "not provided: slerp_evaluate, its only slerp, takes the shortest path (slerp_shortest)",
        "slerp_shortest": "quaternion.slerp_evaluate(q0, q1, t)",
        "distance_euclidean": "quaternion.rotation_chordal_distance",
        "distance_intrinsic": "quaternion.rotation_intrinsic_distance / 2 (it gives the full angle)",
        "from_matrix": "quaternion.from_rotation_matrix (either sign: compared up to q ~ -q)",
        "to_matrix": "quaternion.as_rotation_matrix (normalizes q)",
    }

    # numpy-quaternion's docstrings: as_rotation_matrix and from_rotation_matrix normalize
    # ("need not be normalized"); rotation_*_distance are distances between rotors (q ~ -q);
    # slerp_evaluate interpolates "along the geodesic between two rotors"; nothing on NaN/inf
    contract = contract(
        "numpy-quaternion docstrings (quaternion.as_rotation_matrix, rotation_*_distance, slerp_evaluate)",
        nonfinite="undefined",
        sign="either",
        angles="any",
        ops={
            "to_matrix": {"inputs": "normalizes"},
            "from_matrix": {"inputs": "unit"},
            "to_rotvec": {"inputs": "normalizes"},
            "distance_euclidean": {"inputs": "unit"},
            "distance_intrinsic": {"inputs": "unit"},
            "slerp_shortest": {"inputs": "unit"},
        },
    )

    # why each DEFECT verify finds is one (docs/verify-findings.md), from numpy-quaternion's source
    findings = {
        "log": "np.log of a quaternion near -1 with a tiny vector part (|v| below its epsilon test) returns "
        "(log|q|, pi, 0, 0): pi about x whatever the axis of v, where the exact log is pi about v/|v|",
        "power": "q ** t is exp(t log q) with that log: near -1 the axis is replaced by x",
        "power_quat": "q ** p is exp(log(q) p) with that log: near -1 the axis is replaced by x",
        "to_rotvec": "as_rotation_vector is 2 log(q) with that log: near -1 it answers 2 pi about x whatever the "
        "axis of v (the identity rotation, where the exact one turns by 1e-15 about -v/|v|), and at |v| = 1e-300 "
        "a non-finite vector",
    }

    def functions(self):
        import quaternion as nq

        def Q(v):
            return nq.quaternion(*v)

        def arr(q):
            return nq.as_float_array(q)

        ops = {
            "negate": lambda c: {"out": arr(-Q(c["q"]))},
            "add": lambda c: {"out": arr(Q(c["q"]) + Q(c["p"]))},
            "sub": lambda c: {"out": arr(Q(c["q"]) - Q(c["p"]))},
            "scale": lambda c: {"out": arr(Q(c["q"]) * c["s"])},
            "conjugate": lambda c: {"out": arr(Q(c["q"]).conjugate())},
            "norm": lambda c: {"out": abs(Q(c["q"]))},
            "multiply": lambda c: {"out": arr(Q(c["q"]) * Q(c["p"]))},
            "normalize": lambda c: {"out": arr(Q(c["q"]).normalized())},
            "inverse": lambda c: {"out": arr(Q(c["q"]).inverse())},
            "exp": lambda c: {"out": arr(np.exp(Q(c["q"])))},
            "log": lambda c: {"out": arr(np.log(Q(c["q"])))},
            "power": lambda c: {"out": arr(Q(c["q"]) ** c["t"])},
            "power_quat": lambda c: {"out": arr(Q(c["q"]) ** Q(c["p"]))},
            "slerp_shortest": lambda c: {"out": arr(nq.slerp_evaluate(Q(c["q0"]), Q(c["q1"]), c["t"]))},
            "rotate": lambda c: {"out": nq.rotate_vectors(Q(c["q"]), np.asarray(c["v"]))},
            "to_matrix": lambda c: {"out": nq.as_rotation_matrix(Q(c["q"]))},
            "from_matrix": lambda c: {"out": arr(nq.from_rotation_matrix(np.reshape(c["R"], (3, 3))))},
            "from_rotvec": lambda c: {"out": arr(nq.from_rotation_vector(np.asarray(c["r"])))},
            "to_rotvec": lambda c: {"out": nq.as_rotation_vector(Q(c["q"]))},
            "distance_euclidean": lambda c: {"out": nq.rotation_chordal_distance(Q(c["q"]), Q(c["p"]))},
            "distance_intrinsic": lambda c: {"out": nq.rotation_intrinsic_distance(Q(c["q"]), Q(c["p"])) / 2},
        }
        return ops, {}


ADAPTER = NumpyQuaternion
