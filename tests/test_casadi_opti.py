"""examples/attitude_opti.py: a 180 deg reorientation solved by IPOPT through quatspec.casadi."""

import math
import sys
import time

import _casadi_cases as C
import numpy as np

sys.path.insert(0, str(C.ROOT / "examples"))
import attitude_opti  # noqa: E402


def test_reorientation_converges():
    t0 = time.perf_counter()
    res = attitude_opti.solve(N=20)
    assert time.perf_counter() - t0 < 20
    assert res["status"] == "Solve_Succeeded", res["status"]
    assert res["final_error_rad"] < 1e-9  # the terminal residual is solved to IPOPT's tol
    assert res["final_omega"] < 1e-9
    assert res["max_torque"] <= attitude_opti.TAU_MAX + 1e-8
    q = res["q"]
    # it really turned: halfway the attitude is far from both ends
    mid = q[:, q.shape[1] // 2]
    assert abs(mid[0]) < math.cos(math.radians(30) / 2)


def test_exp_map_steps_keep_unit_norm():
    """Re-propagating the solved rates with integrate_body stays unit to rounding (each step
    is an exact rotation) and reproduces the solver's trajectory to its tolerance (the
    solver's own iterates are unit only up to its constraint tolerance)."""
    import casadi as ca

    import quatspec.casadi as qc

    res = attitude_opti.solve(N=20)
    q = ca.DM([1.0, 0.0, 0.0, 0.0])
    worst_norm, worst_dev = 0.0, 0.0
    for k in range(res["q"].shape[1] - 1):
        q = qc.integrate_body(q, res["omega"][:, k], res["dt"])
        worst_norm = max(worst_norm, abs(float(ca.norm_2(q)) - 1))
        worst_dev = max(worst_dev, float(np.max(np.abs(np.array(q).ravel() - res["q"][:, k + 1]))))
    assert worst_norm < 20 * 2.0**-52
    assert worst_dev < 1e-6
