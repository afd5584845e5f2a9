"""Bounded differential fuzz: random bytes -> doubles (NaN, inf, subnormals included) ->
the generated C (ctypes, one call) and the NumPy target's pure-NumPy code (its compiled path
would be the C again); they must give the same NaN/inf pattern everywhere and agree within
the op's tolerance (normwise, against the larger output) on finite outputs.  Both run the
same printed program, so any difference is a target bug.

  python -m fuzz.differential [--seconds 20] [--seed 0]
"""

import argparse
import math
import random
import struct
import sys
import time

import numpy as np

import quatspec
import spec
from conformance.adapters import CLibrary
from quatspec import _native

EPS = 2.0**-52


def random_double(rng):
    r = rng.random()
    if r < 0.5:  # arbitrary bit patterns: NaN payloads, inf, subnormals, huge
        return struct.unpack("<d", rng.getrandbits(64).to_bytes(8, "little"))[0]
    if r < 0.6:
        return rng.choice([0.0, -0.0, math.inf, -math.inf, math.nan, 5e-324, 1e300, -1e-300])
    return rng.gauss(0, 1)


def classes(xs):
    return ["nan" if math.isnan(x) else ("+inf" if x == math.inf else "-inf" if x == -math.inf else "f") for x in xs]


def run(seconds, seed, out=print, ops=None):
    """Random calls for ``seconds`` (over the ``ops`` named, default every op); the number of
    mismatches."""
    rng = random.Random(seed)
    lib = CLibrary()
    ops = [spec.OPS[name] for name in ops] if ops else list(spec.OPS.values())
    t_end = time.perf_counter() + seconds
    n = bad = 0
    while time.perf_counter() < t_end:
        op = rng.choice(ops)
        doc = {
            "op": op.name,
            "inputs": [{"name": a.name, "shape": list(a.shape)} for a in op.inputs],
            "outputs": [{"name": a.name, "shape": list(a.shape)} for a in op.outputs],
        }
        inputs = {
            a.name: (random_double(rng) if a.shape == () else [random_double(rng) for _ in range(a.size)])
            for a in op.inputs
        }
        c_out, _ = lib.call(doc, inputs, with_jacobians=False)
        c_flat = [x for a in op.outputs for x in c_out[a.name]]
        args = [np.array(inputs[a.name], dtype=np.float64).reshape(a.shape) for a in op.inputs]
        with _native.using(None):  # the pure-NumPy code, whatever library is built
            res = getattr(quatspec, op.name)(*args)
        res = res if isinstance(res, tuple) else (res,)
        np_flat = [float(x) for r in res for x in np.asarray(r).reshape(-1)]
        n += 1
        flat_in = [x for a in op.inputs for x in ([inputs[a.name]] if a.shape == () else inputs[a.name])]
        if any(math.isfinite(x) and abs(x) > 1e15 for x in flat_in):
            # Loosened: sin/cos of arguments beyond ~1e15 rad are ill-conditioned (the
            # argument's rounding decides the sign), and NumPy's SIMD sin/cos and libm's
            # differ there (even cos(1e300) = 0 vs tiny, so inf * cos is NaN vs inf); only
            # the finite/non-finite mask must agree.
            mask = lambda xs: [math.isfinite(x) for x in xs]
            if mask(c_flat) != mask(np_flat):
                bad += 1
                if bad <= 10:
                    out(f"MISMATCH {op.name} at {inputs}: C {c_flat} NumPy {np_flat}")
            continue
        ok = classes(c_flat) == classes(np_flat)
        if ok:
            fin = [(a, b) for a, b in zip(c_flat, np_flat) if math.isfinite(a)]
            scale = max([abs(a) for a, _ in fin] + [2.0**-1022])
            tol = max(op.tolerance_eps, 1) * 2  # two implementations, each within tol of the spec
            ok = all(abs(a - b) <= tol * EPS * scale for a, b in fin)
        if not ok:
            bad += 1
            if bad <= 10:
                out(f"MISMATCH {op.name} at {inputs}: C {c_flat} NumPy {np_flat}")
    out(f"differential fuzz: {n} random calls over {len(ops)} ops in {seconds:g} s, {bad} mismatches")
    return bad


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=20)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    return 1 if run(a.seconds, a.seed) else 0


if __name__ == "__main__":
    sys.exit(main())
