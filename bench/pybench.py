"""Python: the generated NumPy package against rowan, scipy.spatial.transform and
numpy-quaternion on batches of 10^6 (best of 7), ns per element."""

from __future__ import annotations

import time

import numpy as np

N = 10**6
N_HEAVY = 10**5  # slerp_shortest_with_jacobians: ~1500 NumPy temporaries, ~3 GB at 10^6
# best of 7: with 3, a run where every call waited on the allocator could decide a row
# (numpy-quaternion's multiply measured 11 ns in one bench run, 3.5 to 4.8 ns in others)
REPEATS = 7
OPS = ["multiply", "rotate", "to_matrix", "log", "exp", "slerp_shortest"]
ANCHORS = ["rowan", "scipy", "numpy-quaternion"]


def _data(n, seed=5):
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    p = rng.normal(size=(n, 4))
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    v = rng.uniform(-1, 1, size=(n, 3))
    r = rng.normal(size=(n, 3))
    r *= (0.5 * np.pi * rng.random(n) / np.linalg.norm(r, axis=1))[:, None]  # half-angle <= pi/2
    pure = np.concatenate([np.zeros((n, 1)), r], axis=1)
    t = rng.random(n)
    return dict(q=q, p=p, v=v, pure=pure, t=t)


def best(fn, repeats=REPEATS):
    fn()  # warm-up (imports, allocator)
    out = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        out = min(out, time.perf_counter() - t0)
    return out


def _quatspec(d):
    import quatspec as qs

    calls = {
        "multiply": lambda: qs.multiply(d["q"], d["p"]),
        "rotate": lambda: qs.rotate(d["q"], d["v"]),
        "to_matrix": lambda: qs.to_matrix(d["q"]),
        "log": lambda: qs.log(d["q"]),
        "exp": lambda: qs.exp(d["pure"]),
        "slerp_shortest": lambda: qs.slerp_shortest(d["q"], d["p"], d["t"]),
    }
    jac = {
        "multiply": lambda: qs.multiply_with_jacobians(d["q"], d["p"]),
        "rotate": lambda: qs.rotate_with_jacobians(d["q"], d["v"]),
        "to_matrix": lambda: qs.to_matrix_with_jacobians(d["q"]),
        "log": lambda: qs.log_with_jacobians(d["q"]),
        "exp": lambda: qs.exp_with_jacobians(d["pure"]),
        "slerp_shortest": lambda: qs.slerp_shortest_with_jacobians(d["q"], d["p"], d["t"]),
    }
    return calls, jac


def _rowan(d):
    import rowan

    return {
        "multiply": lambda: rowan.multiply(d["q"], d["p"]),
        "rotate": lambda: rowan.rotate(d["q"], d["v"]),
        "to_matrix": lambda: rowan.to_matrix(d["q"]),
        "log": lambda: rowan.log(d["q"]),
        "exp": lambda: rowan.exp(d["pure"]),
        "slerp_shortest": lambda: rowan.interpolate.slerp(d["q"], d["p"], d["t"], ensure_shortest=True),
    }


def _scipy(d):
    from scipy.spatial.transform import Rotation as R

    # From raw wxyz arrays and back, as a user holding arrays pays it; log/exp of a unit
    # quaternion through the rotation vector (log q = rotvec/2).  No elementwise slerp.
    return {
        "multiply": lambda: (R.from_quat(d["q"], scalar_first=True) * R.from_quat(d["p"], scalar_first=True)).as_quat(
            scalar_first=True
        ),
        "rotate": lambda: R.from_quat(d["q"], scalar_first=True).apply(d["v"]),
        "to_matrix": lambda: R.from_quat(d["q"], scalar_first=True).as_matrix(),
        "log": lambda: 0.5 * R.from_quat(d["q"], scalar_first=True).as_rotvec(),
        "exp": lambda: R.from_rotvec(2.0 * d["pure"][:, 1:]).as_quat(scalar_first=True),
    }


def _npq(d):
    import quaternion as npq

    q, _p = npq.as_quat_array(d["q"]), npq.as_quat_array(d["p"])
    pure = npq.as_quat_array(d["pure"])
    # as_quat_array / as_float_array are views: the conversions cost nothing.
    return {
        "multiply": lambda: npq.as_float_array(npq.as_quat_array(d["q"]) * npq.as_quat_array(d["p"])),
        "rotate": lambda: npq.as_vector_part(q * npq.from_vector_part(d["v"]) * q.conjugate()),
        "to_matrix": lambda: npq.as_rotation_matrix(q),
        "log": lambda: npq.as_float_array(np.log(q)),
        "exp": lambda: npq.as_float_array(np.exp(pure)),
        # slerp_evaluate takes a scalar t only: no elementwise slerp to compare
    }


def run(log=print) -> dict:
    d = _data(N)
    small = _data(N_HEAVY)
    qs_calls, qs_jac = _quatspec(d)
    _, qs_jac_small = _quatspec(small)
    from quatspec import _native

    lib = _native.library()
    res: dict[str, dict] = {op: {} for op in OPS}
    log(
        f"  Python: quatspec ({'compiled batch kernels' if lib else 'pure NumPy'}), {len(OPS)} ops and Jacobians at N = {N}"
    )
    for op in OPS:
        res[op]["quatspec"] = 1e9 * best(qs_calls[op]) / N
        with _native.using(None):
            res[op]["quatspec_pure"] = 1e9 * best(qs_calls[op]) / N
        if op == "slerp_shortest":
            res[op]["quatspec_jac"] = 1e9 * best(qs_jac_small[op]) / N_HEAVY
            res[op]["jac_n"] = N_HEAVY
        else:
            res[op]["quatspec_jac"] = 1e9 * best(qs_jac[op]) / N
            res[op]["jac_n"] = N
    missing = {}
    for name, maker in (("rowan", _rowan), ("scipy", _scipy), ("numpy-quaternion", _npq)):
        try:
            calls = maker(d)
        except ImportError as exc:
            missing[name] = str(exc)
            continue
        log(f"  Python: {name}")
        for op, fn in calls.items():
            try:
                res[op][name] = 1e9 * best(fn) / N
            except Exception as exc:  # an anchor's API drifting must not sink the run
                missing[f"{name}.{op}"] = f"{type(exc).__name__}: {exc}"
    # memory floor: read two (N,4) arrays, write one
    out = np.empty_like(d["q"])
    floor = 1e9 * best(lambda: np.add(d["q"], d["p"], out=out)) / N
    import os

    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    path = (
        f"compiled batch kernels (`{os.path.relpath(lib._name, root)}`)"
        if lib
        else "pure NumPy (no matching libquatspec.so found)"
    )
    return {"n": N, "repeats": REPEATS, "rows": res, "missing": missing, "floor_ns": floor, "path": path}
