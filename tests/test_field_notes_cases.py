"""Edge cases of FIELD-NOTES.md that are properties rather than single vectors: composition
order, associativity and drift, body vs world rates, large steps, slerp endpoints and the
uniformity of random rotations; on both paths of the NumPy target and on the C."""

import math

import numpy as np
import pytest
from conftest import NUMPY_PATHS, numpy_path

import quatspec as qs
import spec
from conformance import adapters

EPS = 2.0**-52
RZ90 = np.array([math.cos(math.pi / 4), 0, 0, math.sin(math.pi / 4)])
RX90 = np.array([math.cos(math.pi / 4), math.sin(math.pi / 4), 0, 0])


class CTarget:
    """The C library with the NumPy package's calling convention, for one case at a time."""

    def __init__(self, path):
        self.lib = adapters.CLibrary(path)

    def __getattr__(self, name):
        if name not in spec.OPS:  # an AttributeError, so hasattr() and introspection work
            raise AttributeError(name)
        op = spec.OPS[name]
        doc = {
            "op": name,
            "inputs": [{"name": a.name, "shape": list(a.shape)} for a in op.inputs],
            "outputs": [{"name": a.name, "shape": list(a.shape)} for a in op.outputs],
        }

        def call(*args):
            inputs = {
                a.name: (float(v) if a.shape == () else [float(x) for x in np.ravel(v)])
                for a, v in zip(op.inputs, args)
            }
            outs, _ = self.lib.call(doc, inputs, with_jacobians=False)
            res = [np.array(outs[a.name]).reshape(a.shape) for a in op.outputs]
            return res[0] if len(res) == 1 else tuple(res)

        return call


@pytest.fixture(params=NUMPY_PATHS + ["c"])
def target(request, c_library):
    """The NumPy package on each of its paths (compiled kernels, pure NumPy), and the C."""
    if request.param == "c":
        yield CTarget(c_library)
        return
    with numpy_path(request.param, c_library):
        yield qs


def test_composition_order(target):
    # multiply(q, p) applies p first: Rz90 (x) Rx90 takes y to z (x first: y -> z, then z stays)
    out = target.rotate(target.multiply(RZ90, RX90), np.array([0.0, 1.0, 0.0]))
    np.testing.assert_allclose(out, [0, 0, 1], atol=4 * EPS)
    R = target.to_matrix(target.multiply(RZ90, RX90))
    np.testing.assert_allclose(R @ np.array([0, 1, 0]), [0, 0, 1], atol=4 * EPS)


def test_associativity_and_drift(target):
    rng = np.random.default_rng(7)
    a, b, c = qs.random(3, rng)
    lhs = target.multiply(target.multiply(a, b), c)
    rhs = target.multiply(a, target.multiply(b, c))
    assert np.max(np.abs(lhs - rhs)) < 8 * EPS
    q = np.array([1.0, 0, 0, 0])
    for p in qs.random(1000, rng):
        q = target.multiply(q, p)
    assert abs(np.linalg.norm(q) - 1) < 1000 * 2 * EPS  # rounding drift only, ~sqrt(n) eps typical
    assert abs(np.linalg.norm(target.normalize(q)) - 1) <= 2 * EPS


def test_body_and_world_rates_agree(target):
    rng = np.random.default_rng(8)
    for q, w in zip(qs.random(50, rng), rng.normal(size=(50, 3))):
        w_world = target.rotate(q, w)
        np.testing.assert_allclose(target.qdot_body(q, w), target.qdot_world(q, w_world), atol=8 * EPS)
        for dt in (0.01, 1.0, 3.0):  # |w| dt up to > pi
            np.testing.assert_allclose(
                target.integrate_body(q, w, dt),
                target.integrate_world(q, w_world, dt),
                atol=16 * EPS * max(1, np.linalg.norm(w) * dt),
            )


def test_zero_rate_and_big_steps(target):
    q = qs.random((), 9)
    np.testing.assert_array_equal(target.integrate_body(q, np.zeros(3), 0.5), q)
    w = np.array([0.0, 0.0, 4.0])  # |w| dt = 4 > pi: the exact map rotates by 4 rad
    out = target.integrate_body(np.array([1.0, 0, 0, 0]), w, 1.0)
    np.testing.assert_allclose(out, [math.cos(2.0), 0, 0, math.sin(2.0)], atol=2 * EPS)
    # omega_body inverts integrate_body (exactly, for steps below pi)
    q1 = target.integrate_body(q, np.array([0.3, -0.2, 0.1]), 0.1)
    r = target.to_rotvec(target.multiply(target.conjugate(q), q1))
    np.testing.assert_allclose(r / 0.1, [0.3, -0.2, 0.1], atol=64 * EPS / 0.1)


@pytest.mark.parametrize("op", ["slerp", "slerp_shortest"])
def test_slerp_endpoints(target, op):
    rng = np.random.default_rng(10)
    for q0, q1 in zip(qs.random(30, rng), qs.random(30, rng)):
        if op == "slerp_shortest" and q0 @ q1 < 0:
            q1 = -q1
        np.testing.assert_allclose(getattr(target, op)(q0, q1, 0.0), q0, atol=4 * EPS)
        np.testing.assert_allclose(getattr(target, op)(q0, q1, 1.0), q1, atol=16 * EPS)
        mid = getattr(target, op)(q0, q1, 0.5)
        d = qs.distance_intrinsic
        assert abs(d(q0, mid) - d(mid, q1)) < 64 * EPS


def test_random_rotations_are_uniform():
    """Kolmogorov-Smirnov on the rotation angle (density (1 - cos a)/pi on [0, pi] for the
    Haar measure) and on the first axis component (uniform on [-1, 1]), fixed seed."""
    n = 20000
    q = qs.random(n, 12345)
    axis, angle = qs.to_axis_angle(q)
    a = np.sort(angle)
    cdf = (a - np.sin(a)) / np.pi
    emp = np.arange(1, n + 1) / n
    d_angle = np.max(np.maximum(emp - cdf, cdf - (emp - 1 / n)))
    x = np.sort(axis[:, 0])
    cdf_x = (x + 1) / 2
    d_axis = np.max(np.maximum(emp - cdf_x, cdf_x - (emp - 1 / n)))
    crit = 1.63 / math.sqrt(n)  # 1 % level
    assert d_angle < crit and d_axis < crit, (d_angle, d_axis, crit)
    assert np.allclose(np.linalg.norm(q, axis=-1), 1, atol=4 * EPS)
    # and the sampler is not a constant: a biased generator fails the same statistic
    biased = qs.random_uniform(np.full(n, 0.5), np.linspace(0, 1, n), np.linspace(0, 1, n))
    b = np.sort(qs.to_axis_angle(biased)[1])
    assert np.max(np.abs(emp - (b - np.sin(b)) / np.pi)) > crit
