"""Adapters for the generated targets (see conformance.runner for the adapter protocol)."""

from __future__ import annotations

import ctypes
import math
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
C_LIBRARY = ROOT / "build" / "c" / "libquatspec.so"


def _shape(entry):
    return tuple(entry["shape"])


def numpy_adapter(mode="native", library=C_LIBRARY):
    """The NumPy package.  ``mode`` "native": through its compiled batch kernels, loaded
    from ``library`` (a libquatspec.so built with quatspec_batch.c; it must match the
    package's fingerprint); "pure": the pure-NumPy fallback (QUATSPEC_PURE_NUMPY=1)."""
    import quatspec
    from quatspec import _native

    if mode == "pure":
        lib = None
    else:
        if not Path(library).exists():
            raise SystemExit(f"{library}: not built; run `make build`")
        lib = _native.load(library)
        if lib is None:
            raise SystemExit(f"{library}: no batch kernels for this package (stale build?); run `make build`")

    def run(doc, cases):
        fn = getattr(quatspec, doc["op"] + "_with_jacobians", None)
        if fn is None:
            return None
        args = [
            np.array([c[a["name"]] for c in cases], dtype=np.float64).reshape((len(cases),) + _shape(a))
            for a in doc["inputs"]
        ]
        with _native.using(lib):
            res = fn(*args)
        res = res if isinstance(res, tuple) else (res,)
        names = [o["name"] for o in doc["outputs"]] + [j["name"] for j in doc["jacobians"]]
        out = []
        for i in range(len(cases)):
            outs, jacs = {}, {}
            for n, r in zip(names, res):
                (jacs if n.startswith("d_") else outs)[n] = np.asarray(r)[i].reshape(-1).tolist()
            out.append((outs, jacs))
        return out

    return run


class CLibrary:
    """The generated C library through ctypes."""

    def __init__(self, path=C_LIBRARY):
        self.path = Path(path)
        if not self.path.exists():
            raise SystemExit(f"{self.path}: not built; run `make build`")
        self.lib = ctypes.CDLL(str(self.path))

    def call(self, doc, inputs, with_jacobians=True):
        name = f"qs_{doc['op']}" + ("_with_jacobians" if with_jacobians else "")
        fn = getattr(self.lib, name)
        fn.restype = None
        out_size = sum(int(np.prod(_shape(o))) for o in doc["outputs"])
        args, outs, jacs = [], {}, {}
        for a in doc["inputs"]:
            v = inputs[a["name"]]
            args.append(ctypes.c_double(v) if not a["shape"] else (ctypes.c_double * len(v))(*v))
        for o in doc["outputs"]:
            buf = (ctypes.c_double * int(np.prod(_shape(o))))()
            outs[o["name"]] = buf
            args.append(buf)
        if with_jacobians:
            for a in doc["inputs"]:
                buf = (ctypes.c_double * (out_size * int(np.prod(_shape(a)))))()
                jacs[f"d_{a['name']}"] = buf
                args.append(buf)
        fn(*args)
        return {k: list(v) for k, v in outs.items()}, {k: list(v) for k, v in jacs.items()}


def c_adapter(path=C_LIBRARY):
    lib = CLibrary(path)

    def run(doc, cases):
        if not hasattr(lib.lib, f"qs_{doc['op']}_with_jacobians"):
            return None
        return [lib.call(doc, c) for c in cases]

    return run


def casadi_adapter(kind="SX"):
    """quatspec.casadi's prebuilt Functions (``kind`` SX or MX graphs), evaluated numerically
    over the whole batch at once with ``Function.map``."""
    import quatspec.casadi as qc

    def run(doc, cases):
        name = doc["op"] + "_with_jacobians"
        if name not in qc.OPERATIONS and doc["op"] not in qc.OPERATIONS:
            return None
        f = qc.function(name, kind=kind).map(len(cases))
        args = []
        for a in doc["inputs"]:
            shape = _shape(a)
            vals = np.array([c[a["name"]] for c in cases], dtype=np.float64).reshape((len(cases),) + shape)
            if shape == (3, 3):
                args.append(np.hstack(list(vals)))
            elif shape == ():
                args.append(vals.reshape(1, -1))
            else:
                args.append(vals.T)
        res = f(*args)
        res = res if isinstance(res, (list, tuple)) else [res]
        names = [o["name"] for o in doc["outputs"]] + [j["name"] for j in doc["jacobians"]]
        shapes = [_shape(o) for o in doc["outputs"]] + [tuple(j["shape"]) for j in doc["jacobians"]]
        out = [({}, {}) for _ in cases]
        finite = [all(np.all(np.isfinite(c[a["name"]])) for a in doc["inputs"]) for c in cases]
        for n, shape, r in zip(names, shapes, res):
            r = np.array(r)
            cols = shape[1] if len(shape) == 2 else 1
            for i in range(len(cases)):
                block = r[:, i * cols : (i + 1) * cols]  # row-major flattening of the block
                vals = block.reshape(-1).tolist()
                if n.startswith("d_") and not finite[i]:
                    # CasADi folds 0*x to 0 and if_else(c, 0, x) to a select that yields 0,
                    # where IEEE gives NaN for x = inf/NaN: at non-finite inputs a zero
                    # Jacobian entry is therefore not a statement about the spec; not compared
                    vals = [None if v == 0 else v for v in vals]
                out[i][1 if n.startswith("d_") else 0][n] = vals
        return out

    return run


C_RUNNER = ROOT / "build" / "c" / "qs_conformance"


def c_runner_results(path=C_RUNNER, names=None):
    """Run the standalone C runner (conformance/c_runner) and read its --machine lines into
    OpResults; the runner does all the checking itself, in C, from the .txt mirrors."""
    import subprocess

    from .runner import OpResult

    path = Path(path)
    if not path.exists():
        raise SystemExit(f"{path}: not built; run `make c-runner`")
    cmd = [str(path), "--machine", "--dir", str(ROOT / "conformance" / "vectors")]
    for n in names or []:
        cmd += ["--op", n]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode not in (0, 1):
        raise SystemExit(f"{path}: {p.stderr.strip() or f'exit status {p.returncode}'}")
    results = {}
    for line in p.stdout.splitlines():
        f = line.split(" ", 7)
        if f[0] != "result" or len(f) != 8:
            raise SystemExit(f"{path}: unexpected output line {line!r}")
        r = OpResult(
            f[1],
            total=int(f[3]),
            passed=int(f[2]),
            worst_value=float.fromhex(f[4]),
            worst_jacobian=None if f[5] == "-" else float.fromhex(f[5]),
            jacobians_not_checked=int(f[6]),
        )
        if f[7] != "-":
            r.failures.append((f[7], "value or Jacobian (run build/c/qs_conformance for details)", math.nan, [], []))
        results[r.op] = r
    return results


GENERATED = {
    "c": c_adapter,
    "numpy": numpy_adapter,
    "numpy-pure": lambda: numpy_adapter("pure"),
    "casadi-sx": lambda: casadi_adapter("SX"),
    "casadi-mx": lambda: casadi_adapter("MX"),
}
