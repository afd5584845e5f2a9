"""examples/attitude_opti.py: a 180 deg reorientation solved by IPOPT through quatspec.casadi."""
import math
import sys
import time

import numpy as np
import pytest

import _casadi_cases as C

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


@pytest.mark.xfail(strict=True, reason="spec bug on this branch's base (d995eef): the exp series "
                   "sums cosh/sinh, so integrate_body is not unit-norm; fixed on main in 8cba5c8")
def test_exp_map_steps_keep_unit_norm():
    q = attitude_opti.solve(N=20)["q"]
    assert np.max(np.abs(np.linalg.norm(q, axis=0) - 1)) < 1e-12
