"""Adapters that run one generated target on a batch of cases.

Each adapter maps (op, cases) to per case: {output name: flat floats} and
{"d_<arg>": flat floats}.  The conformance report and the tests both use them.
"""
from __future__ import annotations

import ctypes
import importlib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
C_LIBRARY = ROOT / "build" / "c" / "libquatspec.so"


def _stack(op, cases):
    args = []
    for a in op.inputs:
        vals = np.array([c.inputs[a.name] for c in cases], dtype=np.float64)
        args.append(vals.reshape((len(cases),) + a.shape))
    return args


def run_numpy(op, cases, with_jacobians=True):
    import quatspec

    fn = getattr(quatspec, op.name + ("_with_jacobians" if with_jacobians else ""))
    res = fn(*_stack(op, cases))
    if not isinstance(res, tuple):
        res = (res,)
    names = [a.name for a in op.outputs] + ([f"d_{a.name}" for a in op.inputs] if with_jacobians else [])
    out = []
    for i in range(len(cases)):
        outs, jacs = {}, {}
        for n, r in zip(names, res):
            flat = np.asarray(r)[i].reshape(-1).tolist()
            (jacs if n.startswith("d_") else outs)[n] = flat
        out.append((outs, jacs))
    return out


class CLibrary:
    """The generated C library through ctypes (the tests also load sanitizer builds)."""

    def __init__(self, path=C_LIBRARY):
        self.path = Path(path)
        self.lib = ctypes.CDLL(str(self.path))

    def call(self, op, inputs, with_jacobians=True):
        name = f"qs_{op.name}" + ("_with_jacobians" if with_jacobians else "")
        fn = getattr(self.lib, name)
        fn.restype = None
        args, keep = [], []
        for a in op.inputs:
            v = inputs[a.name]
            if a.shape == ():
                args.append(ctypes.c_double(v))
            else:
                buf = (ctypes.c_double * a.size)(*v)
                keep.append(buf)
                args.append(buf)
        outs = {}
        for a in op.outputs:
            buf = (ctypes.c_double * a.size)()
            outs[a.name] = buf
            args.append(buf)
        jacs = {}
        if with_jacobians:
            for a in op.inputs:
                buf = (ctypes.c_double * (op.out_size * a.size))()
                jacs[f"d_{a.name}"] = buf
                args.append(buf)
        fn(*args)
        return {k: list(v) for k, v in outs.items()}, {k: list(v) for k, v in jacs.items()}


def run_c(op, cases, with_jacobians=True, library=None):
    lib = library or CLibrary()
    return [lib.call(op, c.inputs, with_jacobians) for c in cases]


RUNNERS = {"c": run_c, "numpy": run_numpy}
