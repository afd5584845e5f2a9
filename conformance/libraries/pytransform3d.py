"""pytransform3d.rotations: wxyz NumPy arrays, module functions (inputs are checked and
normalized by check_quaternion)."""

from __future__ import annotations

import numpy as np

from ..contract import contract
from .base import PythonLibrary


class PyTransform3d(PythonLibrary):
    title = "pytransform3d"
    module = "pytransform3d"
    distribution = "pytransform3d"
    conventions = {
        "order": "wxyz (same)",
        "product": "Hamilton (same)",
        "inputs": "check_quaternion normalizes every quaternion",
        "jacobians": "none",
    }
    notes = {
        "multiply": "concatenate_quaternions(q, p)",
        "conjugate": "q_conj(q)",
        "rotate": "q_prod_vector(q, v)",
        "to_matrix": "matrix_from_quaternion(q)",
        "from_matrix": "quaternion_from_matrix(R) (checks R is a rotation; either sign: compared up to q ~ -q)",
        "from_axis_angle": "quaternion_from_axis_angle((axis, angle)); it normalizes the angle into [0, pi] (w >= 0): compared up to q ~ -q",
        "to_axis_angle": "axis_angle_from_quaternion(q)",
        "from_rotvec": "quaternion_from_compact_axis_angle(r) (w >= 0: compared up to q ~ -q)",
        "to_rotvec": "compact_axis_angle_from_quaternion(q)",
        "slerp": "quaternion_slerp(q0, q1, t, shortest_path=False)",
        "slerp_shortest": "quaternion_slerp(q0, q1, t, shortest_path=True)",
        "distance_intrinsic": "quaternion_dist(q, p) / 2 (it gives the full angle)",
        "integrate_world": "quaternion_integrate([omega, omega], q, dt)[1]: exp(omega dt/2) (x) q, world frame",
    }

    # pytransform3d's docstrings: every quaternion goes through check_quaternion, which
    # normalizes it; quaternion_slerp's t is "float in [0, 1]"; quaternion_from_axis_angle
    # and quaternion_from_compact_axis_angle normalize the angle into [0, pi] (w >= 0: the
    # other sign of quatspec's literal cos(angle/2) where that is negative); axis angles are
    # in [0, pi]; quaternion_from_matrix checks that R is a rotation; nothing on NaN or inf
    contract = contract(
        "pytransform3d.rotations docstrings (check_quaternion, quaternion_slerp, quaternion_from_axis_angle)",
        inputs="normalizes",
        nonfinite="undefined",
        sign="either",
        ops={"slerp": {"t": (0, 1)}, "slerp_shortest": {"t": (0, 1)}, "from_matrix": {"inputs": "unit"}},
    )

    # why each DEFECT verify finds is one (docs/verify-findings.md), from pytransform3d 3.18's source
    findings = {
        "slerp": "quaternion_slerp(q, -q, 0.5) returns the zero quaternion: its formula divides sin((1-t) w) q0 + "
        "sin(t w) q1 by sin(w) with w = pi, and the two terms cancel; no unit quaternion is 0",
        "distance_intrinsic": "quaternion_dist takes the angle through arccos of the dot product: at q . p = "
        "-1 + 2e-16 (rotations 2e-8 apart) arccos keeps only half the digits",
        "to_axis_angle": "axis_angle_from_quaternion returns (1, 0, 0, 0) wherever |v| < eps "
        "(np.finfo(float).eps): a rotation by 1e-300 about a generic axis gets axis x and angle 0",
        "to_rotvec": "compact_axis_angle_from_quaternion goes through that cut-off: a rotation by 1e-300 gives 0",
    }

    def functions(self):
        import pytransform3d.rotations as pr

        def to_axis_angle(c):
            a = pr.axis_angle_from_quaternion(c["q"])
            return {"axis": a[:3], "angle": a[3]}

        ops = {
            "multiply": lambda c: {"out": pr.concatenate_quaternions(c["q"], c["p"])},
            "conjugate": lambda c: {"out": pr.q_conj(c["q"])},
            "rotate": lambda c: {"out": pr.q_prod_vector(c["q"], c["v"])},
            "to_matrix": lambda c: {"out": pr.matrix_from_quaternion(c["q"])},
            "from_matrix": lambda c: {"out": pr.quaternion_from_matrix(np.reshape(c["R"], (3, 3)))},
            "from_axis_angle": lambda c: {"out": pr.quaternion_from_axis_angle(list(c["axis"]) + [c["angle"]])},
            "to_axis_angle": to_axis_angle,
            "from_rotvec": lambda c: {"out": pr.quaternion_from_compact_axis_angle(c["r"])},
            "to_rotvec": lambda c: {"out": pr.compact_axis_angle_from_quaternion(c["q"])},
            "slerp": lambda c: {"out": pr.quaternion_slerp(c["q0"], c["q1"], c["t"], shortest_path=False)},
            "slerp_shortest": lambda c: {"out": pr.quaternion_slerp(c["q0"], c["q1"], c["t"], shortest_path=True)},
            "distance_intrinsic": lambda c: {"out": pr.quaternion_dist(c["q"], c["p"]) / 2},
            "integrate_world": lambda c: {
                "out": pr.quaternion_integrate(np.array([c["omega"], c["omega"]]), c["q"], c["dt"])[1]
            },
        }
        return ops, {}


ADAPTER = PyTransform3d
