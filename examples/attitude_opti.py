"""Rigid-body reorientation by 180 deg about a generic axis with casadi.Opti + IPOPT.

Written only with quatspec.casadi: the exp-map integrator `integrate_body` (keeps |q| = 1
exactly, so no norm constraint is needed), `attitude_error_vec` as the terminal residual
(q and -q alike), `slerp` for the initial guess and `attitude_error_rotvec` to report.

    python examples/attitude_opti.py [N]
"""

from __future__ import annotations

import math
import sys

import casadi as ca
import numpy as np

import quatspec.casadi as qc

INERTIA = np.diag([1.0, 2.0, 3.0])  # kg m^2, body frame
TAU_MAX = 0.5  # N m, per axis


def solve(N=40, T=10.0, print_level=0):
    """Minimum-effort reorientation from the identity to 180 deg about (1, 2, 3)/sqrt(14).

    Returns a dict with IPOPT's status, the iteration count, the final attitude error
    angle (rad), the final |omega| and the (4, N+1) quaternion trajectory.
    """
    axis = np.array([1.0, 2.0, 3.0]) / math.sqrt(14.0)
    q_start = ca.DM([1.0, 0.0, 0.0, 0.0])
    q_goal = qc.from_axis_angle(axis, math.pi)
    dt = T / N
    J = ca.DM(INERTIA)
    J_inv = ca.DM(np.linalg.inv(INERTIA))

    opti = ca.Opti()
    Q = opti.variable(4, N + 1)
    W = opti.variable(3, N + 1)
    U = opti.variable(3, N)
    opti.subject_to(Q[:, 0] == q_start)
    opti.subject_to(W[:, 0] == 0)
    effort = 0
    for k in range(N):
        w, u = W[:, k], U[:, k]
        w_dot = J_inv @ (u - ca.cross(w, J @ w))  # Euler's equations
        opti.subject_to(Q[:, k + 1] == qc.integrate_body(Q[:, k], w, dt))
        opti.subject_to(W[:, k + 1] == w + dt * w_dot)
        opti.subject_to(opti.bounded(-TAU_MAX, u, TAU_MAX))
        effort += dt * ca.sumsqr(u)
    opti.subject_to(qc.attitude_error_vec(Q[:, N], q_goal) == 0)
    opti.subject_to(W[:, N] == 0)
    opti.minimize(effort)

    for k in range(N + 1):  # initial guess: the geodesic, at constant rate
        opti.set_initial(Q[:, k], qc.slerp(q_start, q_goal, k / N))
        opti.set_initial(W[:, k], math.pi / T * axis)
    opti.solver("ipopt", {"print_time": False}, {"print_level": print_level, "sb": "yes"})
    sol = opti.solve()
    q_final = sol.value(Q[:, N])
    err = qc.attitude_error_rotvec(q_final, q_goal)
    stats = sol.stats()
    return {
        "status": stats["return_status"],
        "iterations": stats["iter_count"],
        "final_error_rad": float(ca.norm_2(err)),
        "final_omega": float(np.linalg.norm(sol.value(W[:, N]))),
        "q": np.array(sol.value(Q)),
        "omega": np.array(sol.value(W)),
        "dt": dt,
        "max_torque": float(np.max(np.abs(sol.value(U)))),
    }


if __name__ == "__main__":
    res = solve(int(sys.argv[1]) if len(sys.argv) > 1 else 40, print_level=5)
    print(
        f"{res['status']} after {res['iterations']} iterations; final attitude error "
        f"{res['final_error_rad']:.3e} rad, |omega_N| = {res['final_omega']:.3e} rad/s, "
        f"max |torque| = {res['max_torque']:.3f} N m"
    )
