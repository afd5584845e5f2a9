"""scipy.spatial.transform.Rotation (xyzw storage; mapped with scalar_first=True)."""

from __future__ import annotations

import numpy as np

from ..contract import contract
from .base import PythonLibrary


def _finite_matrix(R):
    """scipy's from_matrix does not return on a matrix with inf/NaN entries (its
    orthogonalization never converges): such a case is refused, i.e. counted as failed."""
    R = np.reshape(R, (3, 3))
    if not np.all(np.isfinite(R)):
        raise ValueError("scipy adapter: not called with a non-finite matrix (scipy does not return)")
    return R


class Scipy(PythonLibrary):
    title = "scipy"
    module = "scipy.spatial.transform"
    distribution = "scipy"
    conventions = {
        "order": "xyzw in scipy; mapped with scalar_first=True",
        "product": "Hamilton (same)",
        "inputs": "Rotation.from_quat normalizes every quaternion",
        "jacobians": "none",
    }
    notes = {
        "multiply": "(R(q) * R(p)).as_quat(): composition applies p first, as quatspec",
        "inverse": "R(q).inv()",
        "normalize": "R.from_quat(q).as_quat() (normalizes)",
        "from_matrix": "Rotation.from_matrix (either sign: compared up to q ~ -q)",
        "from_axis_angle": "Rotation.from_rotvec(angle * axis)",
        "to_axis_angle": "as_rotvec(): angle = |r| (scaled, so it does not underflow at 1e-300), axis = r/|r| ((1,0,0) at 0)",
        "slerp_shortest": "scipy.spatial.transform.Slerp over times [0, 1] (shortest path; refuses t outside [0, 1])",
        "distance_intrinsic": "(R(q).inv() * R(p)).magnitude() / 2 (scipy gives the full angle)",
        "integrate_body": "R(q) * Rotation.from_rotvec(omega dt): body frame",
        "integrate_world": "Rotation.from_rotvec(omega dt) * R(q): world frame",
        "from_euler_<frame>_<seq>": "Rotation.from_euler(SEQ or seq, angles): upper case intrinsic, lower case extrinsic",
        "to_euler_<frame>_<seq>": "as_euler(SEQ or seq): at gimbal lock scipy sets the third angle to 0, as quatspec",
    }

    # scipy's documentation: from_quat normalizes every quaternion and refuses a zero one
    # (a NaN one too, as having "zero norm"); Slerp refuses times outside its key times
    # [0, 1]; as_rotvec and magnitude() give angles in [0, pi]; as_quat returns either sign
    # unless canonical=True; from_matrix of a non-finite matrix does not return (its
    # orthogonalization never converges), so NaN and inf are outside what it computes
    contract = contract(
        "scipy.spatial.transform.Rotation and Slerp documentation",
        inputs="normalizes",
        nonfinite="raises",
        sign="either",
        ops={"slerp_shortest": {"t": (0, 1)}},
    )

    # why each DEFECT verify finds is one (docs/verify-findings.md), from scipy 1.17's source
    # (spatial/transform/_rotation_xp.py, _get_angles)
    findings = {
        f"to_euler_{frame}_{seq}": "Rotation.as_euler (Bernardes and Viollet's method) works on sums and "
        "differences of quaternion components (a, b, c, d), which cancel for a small rotation with w < 0 (q near "
        "-1): its angles then keep an absolute accuracy of ~1e-16 only (4.4e-16 for an angle of 3.0e-16); and it "
        "treats a middle angle within 1e-7 of its lock (eps = 1e-7 in _get_angles) as locked, setting the third "
        "angle to 0, a rotation up to 1e-7 rad away"
        for frame in ("intrinsic", "extrinsic")
        for seq in [a + b + c for a in "xyz" for b in "xyz" for c in "xyz" if a != b and b != c]
    }

    @classmethod
    def display_name(cls):
        return f"scipy {cls.version()} (spatial.transform.Rotation)"

    def functions(self):
        from scipy.spatial.transform import Rotation as R
        from scipy.spatial.transform import Slerp

        def rq(q):
            return R.from_quat(q, scalar_first=True)

        def quat(rot):
            return rot.as_quat(scalar_first=True)

        def slerp(c):
            s = Slerp([0.0, 1.0], R.from_quat([c["q0"], c["q1"]], scalar_first=True))
            return {"out": quat(s([c["t"]]))}

        def to_axis_angle(c):
            rv = rq(c["q"]).as_rotvec()
            m = float(np.max(np.abs(rv)))
            a = m * float(np.linalg.norm(rv / m)) if m > 0 else 0.0  # scaled: norm(rv) underflows at 1e-300
            return {"axis": rv / a if a > 0 else [1.0, 0.0, 0.0], "angle": a}

        ops = {
            "multiply": lambda c: {"out": quat(rq(c["q"]) * rq(c["p"]))},
            "inverse": lambda c: {"out": quat(rq(c["q"]).inv())},
            "normalize": lambda c: {"out": quat(rq(c["q"]))},
            "rotate": lambda c: {"out": rq(c["q"]).apply(c["v"])},
            "to_matrix": lambda c: {"out": rq(c["q"]).as_matrix()},
            "from_matrix": lambda c: {"out": quat(R.from_matrix(_finite_matrix(c["R"])))},
            "from_rotvec": lambda c: {"out": quat(R.from_rotvec(c["r"]))},
            "to_rotvec": lambda c: {"out": rq(c["q"]).as_rotvec()},
            "from_axis_angle": lambda c: {"out": quat(R.from_rotvec(np.asarray(c["axis"]) * c["angle"]))},
            "to_axis_angle": to_axis_angle,
            "slerp_shortest": slerp,
            "distance_intrinsic": lambda c: {"out": (rq(c["q"]).inv() * rq(c["p"])).magnitude() / 2},
            "integrate_body": lambda c: {"out": quat(rq(c["q"]) * R.from_rotvec(np.asarray(c["omega"]) * c["dt"]))},
            "integrate_world": lambda c: {"out": quat(R.from_rotvec(np.asarray(c["omega"]) * c["dt"]) * rq(c["q"]))},
        }
        ops.update(_euler_ops(R, quat))
        return ops, {}


ADAPTER = Scipy


EULER_SEQUENCES = [a + b + c for a in "xyz" for b in "xyz" for c in "xyz" if a != b and b != c]


def _euler_ops(R, quat) -> dict:
    """from_euler_<frame>_<seq> / to_euler_<frame>_<seq>: scipy's upper-case sequences are
    intrinsic, lower-case extrinsic, the angles in the order of the sequence, as quatspec's."""
    ops = {}
    for seq in EULER_SEQUENCES:
        for frame, spelled in (("intrinsic", seq.upper()), ("extrinsic", seq)):
            ops[f"from_euler_{frame}_{seq}"] = lambda c, s=spelled: {"out": quat(R.from_euler(s, c["angles"]))}
            ops[f"to_euler_{frame}_{seq}"] = lambda c, s=spelled: {
                "angles": R.from_quat(c["q"], scalar_first=True).as_euler(s)
            }
    return ops
