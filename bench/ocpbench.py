"""The optimal-control comparison: a 40-step minimum-effort 180 deg slew in
casadi.Opti + IPOPT (Euler's equations, exp-map step, terminal attitude residual; the
shape of examples/attitude_opti.py), written three ways in the same run:

- quatspec: `quatspec.casadi.integrate_body` and `attitude_error_vec`, called on Opti's MX
  variables as users write it (each call is one MX node calling a cached SX Function);
- liecasadi: `SO3(q) + SO3Tangent(omega dt)` (its right-plus, q (x) exp(omega dt)) and the
  vector part of `SO3(q_goal).inverse() * SO3(q)`, in liecasadi's xyzw storage;
- hand-written: theta = sqrt(|omega dt|^2 + 1e-30), q (x) (cos(theta/2), sin(theta/2)/theta
  omega dt) and the vector part of q_goal* (x) q.

Same dynamics, bounds, initial guess (the geodesic at constant rate, computed in NumPy) and
IPOPT options for all three, solved with Opti's default (MX functions) and with
`expand=True` (MX expanded to SX before solving).  Per variant and configuration: IPOPT's
iterations, the wall time of `opti.solve()` (it builds the solver and its derivative
functions, then runs IPOPT; best of REPEATS fresh problems, the variants interleaved), the
time IPOPT spent in function evaluations (sum of the `t_wall_nlp_*` / `t_proc_nlp_*` stats),
and the SX instructions of one step and of the residual built from SX symbols.
"""

from __future__ import annotations

import math
import time

import numpy as np

N_STEPS = 40
HORIZON = 10.0  # s
INERTIA = np.diag([1.0, 2.0, 3.0])
TAU_MAX = 0.5
AXIS = np.array([1.0, 2.0, 3.0]) / math.sqrt(14.0)
REPEATS = 9  # 5 let the expand=True solve-time ratio range over 1.15-1.53 between bench runs
VARIANTS = ("quatspec", "liecasadi", "hand-written")
CONFIGS = {"MX (default)": False, "expand=True": True}
IPOPT = {"print_level": 0, "sb": "yes"}
EVAL_STATS = ("nlp_f", "nlp_g", "nlp_grad", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l")


def _hamilton(ca, a, b):
    """a (x) b, scalar first (the hand-written variant)."""
    aw, av, bw, bv = a[0], a[1:4], b[0], b[1:4]
    return ca.vertcat(aw * bw - ca.dot(av, bv), aw * bv + bw * av + ca.cross(av, bv))


def _quatspec(ca):
    import quatspec.casadi as qc

    def step(q, w, dt):
        return qc.integrate_body(q, w, dt)

    def residual(q, q_goal):
        return qc.attitude_error_vec(q, q_goal)

    return step, residual, lambda q: q  # storage: wxyz


def _liecasadi(ca):
    from liecasadi import SO3, SO3Tangent

    def step(q, w, dt):
        return (SO3(xyzw=q) + SO3Tangent(w * dt)).as_quat().coeffs()

    def residual(q, q_goal):
        return (SO3(xyzw=q_goal).inverse() * SO3(xyzw=q)).as_quat().coeffs()[:3]

    return step, residual, lambda q: np.concatenate([q[1:], q[:1]])  # storage: xyzw


def _hand_written(ca):
    def step(q, w, dt):
        v = w * dt
        theta = ca.sqrt(ca.sumsqr(v) + 1e-30)
        e = ca.vertcat(ca.cos(theta / 2), ca.sin(theta / 2) / theta * v)
        return _hamilton(ca, q, e)

    def residual(q, q_goal):
        conj = ca.vertcat(q_goal[0], -q_goal[1:4])
        return _hamilton(ca, conj, q)[1:4]

    return step, residual, lambda q: q


MAKERS = {"quatspec": _quatspec, "liecasadi": _liecasadi, "hand-written": _hand_written}


def geodesic(k: int, n: int = N_STEPS) -> np.ndarray:
    """wxyz quaternion of the rotation by pi k/n about AXIS (the initial guess)."""
    h = 0.5 * math.pi * k / n
    return np.concatenate([[math.cos(h)], math.sin(h) * AXIS])


def build(ca, variant: str, expand: bool):
    step, residual, store = MAKERS[variant](ca)
    dt = HORIZON / N_STEPS
    J, J_inv = ca.DM(INERTIA), ca.DM(np.linalg.inv(INERTIA))
    q_start, q_goal = store(geodesic(0)), store(geodesic(N_STEPS))
    opti = ca.Opti()
    Q = opti.variable(4, N_STEPS + 1)
    W = opti.variable(3, N_STEPS + 1)
    U = opti.variable(3, N_STEPS)
    opti.subject_to(Q[:, 0] == q_start)
    opti.subject_to(W[:, 0] == 0)
    effort = 0
    for k in range(N_STEPS):
        w, u = W[:, k], U[:, k]
        w_dot = J_inv @ (u - ca.cross(w, J @ w))  # Euler's equations
        opti.subject_to(Q[:, k + 1] == step(Q[:, k], w, dt))
        opti.subject_to(W[:, k + 1] == w + dt * w_dot)
        opti.subject_to(opti.bounded(-TAU_MAX, u, TAU_MAX))
        effort += dt * ca.sumsqr(u)
    opti.subject_to(residual(Q[:, N_STEPS], ca.DM(q_goal)) == 0)
    opti.subject_to(W[:, N_STEPS] == 0)
    opti.minimize(effort)
    for k in range(N_STEPS + 1):
        opti.set_initial(Q[:, k], store(geodesic(k)))
        opti.set_initial(W[:, k], math.pi / HORIZON * AXIS)
    opti.solver("ipopt", {"print_time": False, "expand": expand}, dict(IPOPT))
    return opti


def eval_seconds(stats: dict, clock: str = "wall") -> float:
    """Time IPOPT spent in CasADi's function evaluations: the sum of t_<clock>_nlp_* stats."""
    return sum(float(stats.get(f"t_{clock}_{k}", 0.0)) for k in EVAL_STATS)


def solve_once(ca, variant: str, expand: bool) -> dict:
    t0 = time.perf_counter()
    opti = build(ca, variant, expand)
    t1 = time.perf_counter()
    sol = opti.solve()
    t2 = time.perf_counter()
    st = sol.stats()
    return {
        "build_s": t1 - t0,
        "solve_s": t2 - t1,
        "eval_wall_s": eval_seconds(st, "wall"),
        "eval_proc_s": eval_seconds(st, "proc"),
        "iterations": int(st["iter_count"]),
        "status": st["return_status"],
        "objective": float(sol.value(opti.f)),
    }


def step_instructions(ca, variant: str) -> dict:
    """SX instructions of one step (q, omega, dt all symbols) and of the residual (q, q_goal)."""
    step, residual, _ = MAKERS[variant](ca)
    q, w, dt, g = ca.SX.sym("q", 4), ca.SX.sym("w", 3), ca.SX.sym("dt"), ca.SX.sym("g", 4)
    return {
        "step": ca.Function("step", [q, w, dt], [step(q, w, dt)]).n_instructions(),
        "residual": ca.Function("res", [q, g], [residual(q, g)]).n_instructions(),
    }


def best_of(runs: list[dict]) -> dict:
    """Per field the best (smallest) time over the runs; iterations, status and objective of the first."""
    out = dict(runs[0])
    for k in ("build_s", "solve_s", "eval_wall_s", "eval_proc_s"):
        out[k] = min(r[k] for r in runs)
    out["runs"] = len(runs)
    return out


def run(log=print, repeats: int = REPEATS) -> dict:
    try:
        import casadi as ca
    except ImportError:
        return {"error": "casadi not installed"}
    res: dict = {"n_steps": N_STEPS, "repeats": repeats, "configs": {}, "instructions": {}, "missing": {}}
    available = []
    for v in VARIANTS:
        try:
            MAKERS[v](ca)
            available.append(v)
        except ImportError as exc:
            res["missing"][v] = str(exc)
    for v in available:
        res["instructions"][v] = step_instructions(ca, v)
    for cname, expand in CONFIGS.items():
        log(f"  OCP ({cname}): {', '.join(available)}, best of {repeats}")
        per: dict = {}
        for _ in range(repeats):  # interleaved, so that machine load hits every variant alike
            for v in available:
                per.setdefault(v, []).append(solve_once(ca, v, expand))
        res["configs"][cname] = {v: best_of(runs) for v, runs in per.items()}
    return res
