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
    return best_interleaved({"fn": fn}, repeats)["fn"]


def best_interleaved(fns: dict, repeats=REPEATS) -> dict:
    """Seconds per call of each of ``fns`` (name -> callable, each called once already: the
    warm-up), best of ``repeats`` rounds that call each once in turn.  What one call leaves
    behind (a trimmed heap, 10^6-row temporaries) changes what the next pays to allocate its
    output, by up to 2x at 10^6 rows (a multiply timed after the Jacobians took 7.7 ns a row,
    before them 4.1): in rounds, every variant of an op meets the same states."""
    out = dict.fromkeys(fns, float("inf"))
    for _ in range(repeats):
        for name, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            out[name] = min(out[name], time.perf_counter() - t0)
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
    missing = {}
    anchors = {}
    for name, maker in (("rowan", _rowan), ("scipy", _scipy), ("numpy-quaternion", _npq)):
        try:
            anchors[name] = maker(d)
        except ImportError as exc:
            missing[name] = str(exc)
    log(f"  Python: against {', '.join(anchors) or 'no anchor'}, each op's variants timed in the same rounds")

    def pure(fn):
        def call():
            with _native.using(None):
                fn()

        return call

    for op in OPS:
        fns = {"quatspec": qs_calls[op], "quatspec_pure": pure(qs_calls[op])}
        fns.update({name: calls[op] for name, calls in anchors.items() if op in calls})
        per_row = dict.fromkeys(fns, N)
        if op == "slerp_shortest":
            fns["quatspec_jac"], per_row["quatspec_jac"] = qs_jac_small[op], N_HEAVY
        else:
            fns["quatspec_jac"], per_row["quatspec_jac"] = qs_jac[op], N
        res[op]["jac_n"] = per_row["quatspec_jac"]
        for name, fn in list(fns.items()):  # warm-up (imports, allocator)
            if name not in anchors:
                fn()
                continue
            try:  # an anchor's API drifting must not sink the run
                fn()
            except Exception as exc:
                missing[f"{name}.{op}"] = f"{type(exc).__name__}: {exc}"
                del fns[name]
        for name, seconds in best_interleaved(fns).items():
            res[op][name] = 1e9 * seconds / per_row[name]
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
