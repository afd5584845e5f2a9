"""examples/attitude_fit.py: Gauss-Newton on the tangent space with retract and
rotate_with_tangent_jacobians, checked against the truth and Davenport's q-method; its
Jacobian is the chain of the ambient Jacobians of rotate and retract."""

import sys
from pathlib import Path

import numpy as np
import pytest

import quatspec as qs

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import attitude_fit  # noqa: E402

EPS = 2.0**-52


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_noise_free_fit_recovers_the_true_attitude(seed):
    q_true, body, world = attitude_fit.simulate(noise=0.0, seed=seed)
    q, iterations, cost = attitude_fit.fit(body, world)
    assert iterations < 50  # converged (the step fell below 1e-15), not stopped
    assert np.linalg.norm(qs.local(q_true, q)) < 16 * EPS
    assert abs(np.linalg.norm(q) - 1) < 8 * EPS  # retract keeps q unit
    assert cost < 1e-28


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_noisy_fit_is_the_least_squares_optimum(seed):
    q_true, body, world = attitude_fit.simulate(noise=1e-2, seed=seed)
    q, _, cost = attitude_fit.fit(body, world)
    ref = attitude_fit.davenport(body, world)
    assert np.linalg.norm(qs.local(ref, q)) < 1e-12
    assert 0 < np.linalg.norm(qs.local(q_true, q)) < 0.05  # near the truth, not at it
    # a perturbed attitude costs more: q is a minimum
    worse = qs.retract(q, np.array([1e-4, -2e-4, 1e-4]))
    assert np.sum((qs.rotate(worse, body) - world) ** 2) > cost


def test_fit_from_an_almost_opposite_start():
    q_true, body, world = attitude_fit.simulate(noise=0.0, seed=4)
    start = qs.multiply(q_true, qs.from_axis_angle(np.array([0.0, 0.6, 0.8]), 3.1))
    q, iterations, _ = attitude_fit.fit(body, world, q0=start)
    assert iterations < 50
    assert np.linalg.norm(qs.local(q_true, q)) < 16 * EPS


def test_the_tangent_jacobian_is_the_chain_of_the_ambient_ones():
    # d rotate(q (x) Exp(d), v)/d d at d = 0 = d rotate/d q (3x4) times d retract/d d (4x3)
    q_true, body, _ = attitude_fit.simulate(seed=5)
    _, J, _ = qs.rotate_with_tangent_jacobians(q_true, body)
    _, d_rotate_dq, _ = qs.rotate_with_jacobians(q_true, body)
    _, _, d_retract_dd = qs.retract_with_jacobians(q_true, np.zeros(3))
    np.testing.assert_allclose(J, d_rotate_dq @ d_retract_dd, rtol=0, atol=8 * EPS)


def test_example_runs(capsys):
    attitude_fit.main()
    out = capsys.readouterr().out
    assert out.count("Gauss-Newton steps") == 2
