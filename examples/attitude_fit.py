"""Attitude from vector measurements by Gauss-Newton on the tangent space, in NumPy.

Given directions v_i in the body frame (star-tracker or magnetometer models) and their
measurements y_i in the world frame, find the rotation q minimizing
sum_i |rotate(q, v_i) - y_i|^2 (Wahba's problem).  Each step perturbs q on the right,
q <- retract(q, d) = q (x) Exp(d), so the unknown is the 3-vector d and q stays a unit
quaternion without any constraint.  The 3x3 Jacobian of each residual with respect to d is
exactly what rotate_with_tangent_jacobians gives for q: d rotate(q (x) Exp(d), v) / d d at
d = 0 (it is -R(q) [v]x, derived from the spec and simplified for unit q).

    python examples/attitude_fit.py
"""

from __future__ import annotations

import numpy as np

import quatspec as qs

IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])


def fit(body, world, q0=IDENTITY, max_iterations=50, step_tol=1e-15):
    """Gauss-Newton fit of q with rotate(q, body[i]) ~ world[i]; returns (q, iterations, cost)."""
    body, world = np.asarray(body, float), np.asarray(world, float)
    q = np.asarray(q0, float)
    iterations = 0
    while iterations < max_iterations:
        iterations += 1
        predicted, J, _ = qs.rotate_with_tangent_jacobians(q, body)  # (n, 3), (n, 3, 3): d residual_i / d d
        r = predicted - world
        H = np.einsum("nki,nkj->ij", J, J)
        g = np.einsum("nki,nk->i", J, r)
        d = -np.linalg.solve(H, g)
        q = qs.retract(q, d)
        if np.linalg.norm(d) < step_tol:
            break
    residual = qs.rotate(q, body) - world
    return q, iterations, float(np.sum(residual**2))


def davenport(body, world):
    """Davenport's q-method: the exact least-squares rotation as the top eigenvector of the
    4x4 matrix K built from B = sum y_i v_i^T (independent of quatspec, for comparison)."""
    B = np.einsum("ni,nj->ij", np.asarray(world, float), np.asarray(body, float))
    S = B + B.T
    z = np.array([B[1, 2] - B[2, 1], B[2, 0] - B[0, 2], B[0, 1] - B[1, 0]])
    K = np.zeros((4, 4))
    K[0, 0] = np.trace(B)
    K[0, 1:] = K[1:, 0] = z
    K[1:, 1:] = S - np.trace(B) * np.eye(3)
    vals, vecs = np.linalg.eigh(K)
    q = vecs[:, np.argmax(vals)]
    # K's eigenvector is the passive (world-to-body) convention: conjugate to get ours
    q = np.array([q[0], -q[1], -q[2], -q[3]])
    return q if q[0] >= 0 else -q


def simulate(n=12, noise=0.0, seed=1):
    """(q_true, body, world): random true attitude, body directions, noisy world measurements."""
    rng = np.random.default_rng(seed)
    q_true = qs.random((), rng)
    body = rng.normal(size=(n, 3))
    body /= np.linalg.norm(body, axis=1, keepdims=True)
    world = qs.rotate(q_true, body) + noise * rng.normal(size=(n, 3))
    return q_true, body, world


def main():
    for noise in (0.0, 1e-3):
        q_true, body, world = simulate(noise=noise)
        q, iterations, cost = fit(body, world)
        error = np.linalg.norm(qs.local(q_true, q))
        ref = davenport(body, world)
        print(
            f"noise {noise:g}: {iterations} Gauss-Newton steps, cost {cost:.3e}, "
            f"error vs truth {error:.3e} rad, vs Davenport's q-method {np.linalg.norm(qs.local(ref, q)):.3e} rad"
        )


if __name__ == "__main__":
    main()
