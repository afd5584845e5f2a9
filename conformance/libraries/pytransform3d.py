"""pytransform3d.rotations: wxyz NumPy arrays, module functions (inputs are checked and
normalized by check_quaternion)."""

from __future__ import annotations

import numpy as np

from .base import PythonLibrary, canonical


def _literal_sign(q, angle):
    """pytransform3d's quaternion (w >= 0) with the sign of quatspec's literal
    (cos(angle/2), sin(angle/2) axis): a sign convention, the same rotation."""
    q = np.asarray(q, dtype=float)
    return -q if np.cos(angle / 2) < 0 else q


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
        "from_matrix": "quaternion_from_matrix(R) (checks R is a rotation), then the sign with w >= 0",
        "from_axis_angle": "quaternion_from_axis_angle((axis, angle)); it normalizes the angle into [0, pi] (w >= 0), so the sign is flipped back where quatspec's literal cos(angle/2) < 0",
        "to_axis_angle": "axis_angle_from_quaternion(q)",
        "from_rotvec": "quaternion_from_compact_axis_angle(r); the sign flipped back where cos(|r|/2) < 0, as for from_axis_angle",
        "to_rotvec": "compact_axis_angle_from_quaternion(q)",
        "slerp": "quaternion_slerp(q0, q1, t, shortest_path=False)",
        "slerp_shortest": "quaternion_slerp(q0, q1, t, shortest_path=True)",
        "distance_intrinsic": "quaternion_dist(q, p) / 2 (it gives the full angle)",
        "integrate_world": "quaternion_integrate([omega, omega], q, dt)[1]: exp(omega dt/2) (x) q, world frame",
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
            "from_matrix": lambda c: {"out": canonical(pr.quaternion_from_matrix(np.reshape(c["R"], (3, 3))))},
            "from_axis_angle": lambda c: {
                "out": _literal_sign(pr.quaternion_from_axis_angle(list(c["axis"]) + [c["angle"]]), c["angle"])
            },
            "to_axis_angle": to_axis_angle,
            "from_rotvec": lambda c: {
                "out": _literal_sign(pr.quaternion_from_compact_axis_angle(c["r"]), float(np.linalg.norm(c["r"])))
            },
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
