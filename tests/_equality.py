"""Shared machinery of the equality tests, tests/test_equality_*.py (not a test module).

Inputs: for every op, seeded random rows (unit and non-unit, tiny angles and near pi, and
magnitudes from 1e-300 to 1e300 so that both the ordinary and the full-range programs run)
followed by the inputs of every case of its conformance vectors (edge cases, bad inputs,
NaN/inf, subnormals).  Comparisons are of bit patterns: +0 and -0 differ, any NaN matches
any NaN (payloads aside).

The C is driven through tests/c/rows_driver.c (a whole batch per ctypes call, with any
subset of the Jacobians requested), built against the session's C library or, "traced",
with a counter on every libm function that IEEE 754 does not round correctly.
"""

from __future__ import annotations

import ctypes
import functools
import math
import random
import sys
import zlib
from dataclasses import dataclass
from pathlib import Path

import _cbuild
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "generated" / "python"))

import quatspec  # noqa: E402,F401  (the package under test, from generated/python)
import spec  # noqa: E402
from conformance import vector_io  # noqa: E402
from conformance.inputs import QUATERNION, role  # noqa: E402

EPS = 2.0**-52
TINY = 2.0**-1022
N_RANDOM = 3000
OPS = list(spec.OPS)
VALUE = -1  # driver mode: the value function (else a bit mask of requested Jacobians)


# ------------------------------------------------------------------------------ inputs
def _magnitudes(rs, n):
    """Per row a factor: 1 (40%), 10^U(-2, 2), 10^U(-45, 45) (across the ordinary range's
    bounds 2^+-128) or 10^U(-300, 300) (the full range), 20% each."""
    kind = rs.choice(4, size=n, p=[0.4, 0.2, 0.2, 0.2])
    exponent = np.select(
        [kind == 0, kind == 1, kind == 2],
        [np.zeros(n), rs.uniform(-2, 2, n), rs.uniform(-45, 45, n)],
        rs.uniform(-300, 300, n),
    )
    return 10.0**exponent


def random_inputs(op, n, seed):
    """n random rows per input of ``op`` (arrays of shape (n, *arg.shape)): each argument's
    own random values (conformance.inputs roles), quaternions also at tiny angles and near
    pi and of either sign, every argument scaled by its own magnitude factor, and in a tenth
    of the rows every component by its own."""
    rng = random.Random(seed)
    rs = np.random.default_rng(seed)
    out = []
    for a in op.inputs:
        r = role(a)
        x = np.array([r.random(rng) for _ in range(n)], dtype=np.float64).reshape((n,) + a.shape)
        if r is QUATERNION:
            kind = rs.integers(0, 3, n)[:, None]
            half = 10.0 ** rs.uniform(-20, 0, n)[:, None] / 2
            axis = rs.normal(size=(n, 3))
            axis /= np.linalg.norm(axis, axis=1, keepdims=True)
            small = np.hstack([np.cos(half), np.sin(half) * axis])
            near_pi = np.hstack([np.sin(half), np.cos(half) * axis])
            x = np.where(kind == 1, small, np.where(kind == 2, near_pi, x))
            x = x * np.where(rs.random(n) < 0.5, -1.0, 1.0)[:, None]
        factor = np.broadcast_to(_magnitudes(rs, n).reshape((n,) + (1,) * len(a.shape)), x.shape).copy()
        # and a tenth of the rows with every component at its own magnitude (1e-200 next to 1)
        mixed = rs.random(n) < 0.1
        factor[mixed] = 10.0 ** rs.uniform(-200, 200, (int(mixed.sum()),) + a.shape)
        out.append(x * factor)
    return out


def vector_inputs(op):
    """The inputs of every case of ``op``'s conformance vectors, in file order."""
    cases = [vector_io.decoded_inputs(c) for c in vector_io.load(op.name)["cases"]]
    return [np.array([c[a.name] for c in cases], dtype=np.float64).reshape((len(cases),) + a.shape) for a in op.inputs]


@functools.cache
def inputs_for(name):
    """Random rows (seeded by the op's name), then every vector case's inputs."""
    op = spec.OPS[name]
    rand = random_inputs(op, N_RANDOM, zlib.crc32(name.encode()))
    return [np.concatenate([r, v]) for r, v in zip(rand, vector_inputs(op))]


def row_inputs(op, ins, i) -> dict:
    """Row i of ``ins`` as {name: float or flat list} (the vectors' form)."""
    return {a.name: (x[i].reshape(-1).tolist() if a.shape else float(x[i])) for a, x in zip(op.inputs, ins)}


# ------------------------------------------------------------------------- comparisons
def rows(blocks, n):
    """Results (arrays with n leading rows) side by side as one (n, k) float64 array."""
    return np.concatenate([np.asarray(b, dtype=np.float64).reshape(n, -1) for b in blocks], axis=1)


def same_bits(a, b):
    """Per row: every entry has the same bit pattern, or both are NaN."""
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
    eq = (a.view(np.uint64) == b.view(np.uint64)) | (np.isnan(a) & np.isnan(b))
    return eq.all(axis=1)


def describe_row(op, ins, i, **results) -> str:
    """One row's inputs and the given results, with every entry in hex (bits visible)."""
    hexed = {k: [float(x).hex() for x in v[i]] for k, v in results.items()}
    return f"{op.name} at {row_inputs(op, ins, i)}: " + "; ".join(f"{k} = {v}" for k, v in hexed.items())


def assert_same_bits(op, ins, want, got, what, mask=None):
    """Every row (of ``mask``, if given) of ``got`` has ``want``'s bits; else the first
    differing row, and how many differ."""
    bad = ~same_bits(want, got)
    if mask is not None:
        bad &= mask
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise AssertionError(
            f"{what}: {int(bad.sum())} of {len(bad)} rows differ; first " + describe_row(op, ins, i, want=want, got=got)
        )


def jacobian_shapes(op):
    return [(op.out_size, a.size) for a in op.inputs]


def output_blocks(op, jacobians):
    """(name, number of entries) of each block: the outputs together, then each d_<arg>."""
    blocks = [("value", op.out_size)]
    if jacobians:
        blocks += [(f"d_{a.name}", op.out_size * a.size) for a in op.inputs]
    return blocks


# ---------------------------------------------------------------------------- C driver
STRICT = _cbuild.STRICT  # the project's warning flags, written once
DRIVER = ROOT / "tests" / "c" / "rows_driver.c"
GEN_C = _cbuild.GEN_C


def build_rows_driver(out: Path, library: Path | None = None) -> Path:
    """The driver as a shared library at ``out``: linked to the C ``library`` (a
    libquatspec.so built from generated/c), or, without one, traced (quatspec.c compiled
    into it with its libm calls counted; -O0, the counts are what the source evaluates)."""
    out.parent.mkdir(parents=True, exist_ok=True)
    cmd = ["cc", *STRICT, "-I", str(GEN_C), "-fPIC", "-shared", str(DRIVER), str(GEN_C / "quatspec_dispatch.c")]
    if library is None:
        cmd += ["-O0", "-DQS_ROWS_TRACE_LIBM"]
    else:
        lib = Path(library)
        cmd += ["-O2", f"-L{lib.parent}", f"-l:{lib.name}", f"-Wl,-rpath,{lib.parent}"]
    _cbuild.run(cmd + ["-o", str(out), "-lm"], check=True)
    return out


def library_drivers(out: Path, sources, variant_flags) -> tuple:
    """(rows driver of the C library built from ``sources`` as it is, rows driver of it
    built with ``variant_flags``, the library's flags plus some defines): two builds that
    must give the same bits."""
    flags = [tuple(_cbuild.library_flags()), tuple(variant_flags)]
    libs = [_cbuild.shared("cc", f, sources) for f in flags]
    return tuple(
        RowsDriver(build_rows_driver(out / n / "librows.so", lib)) for n, lib in zip(("as-built", "variant"), libs)
    )


_P = ctypes.POINTER(ctypes.c_double)


def _pointers(arrays):
    return (_P * max(len(arrays), 1))(*[a.ctypes.data_as(_P) for a in arrays])


@dataclass
class Run:
    outputs: list  # per output, (n, size) array
    jacobians: list  # per input, (n, out_size * size) array (NaN where not requested)
    calls: np.ndarray | None  # traced build: (n, len(traced)) libm calls per row

    def values(self, n, jacobians=False):
        return rows(self.outputs + (self.jacobians if jacobians else []), n)


class RowsDriver:
    def __init__(self, path: Path):
        self.lib = ctypes.CDLL(str(path))
        self.lib.qs_rows_run.restype = ctypes.c_int
        self.lib.qs_rows_libm.restype = ctypes.c_int
        self.lib.qs_rows_traced.restype = ctypes.c_char_p
        names = self.lib.qs_rows_traced().decode()
        self.traced = names.split(",") if names else []

    def run(self, op, mode, ins, alias=None) -> Run:
        """``op`` over the rows of ``ins``: mode VALUE, or with_jacobians requesting d_<arg
        i> where bit i of mode is set.  ``alias`` (input i, output j of its size): output j
        is written over input i's own array."""
        n = len(ins[0])
        outs = [np.full((n, a.size), np.nan) for a in op.outputs]
        jacs = [np.full((n, op.out_size * a.size), np.nan) for a in op.inputs]
        flat = [np.ascontiguousarray(x, dtype=np.float64).reshape(n, -1) for x in ins]
        calls = np.zeros((n, len(self.traced)), dtype=np.uint64) if self.traced else None
        cp = calls.ctypes.data_as(ctypes.POINTER(ctypes.c_ulong)) if calls is not None else None
        i, j = alias if alias is not None else (-1, -1)
        args = (op.name.encode(), mode, n, _pointers(flat), _pointers(outs), _pointers(jacs), cp, i, j)
        rc = self.lib.qs_rows_run(*args)
        assert rc == 0, f"the dispatch table has no entry {op.name!r}"
        return Run(outs, jacs, calls)

    def libm(self, name, *args):
        """glibc's ``name`` (C spelling) elementwise over broadcast arrays."""
        arrays = np.broadcast_arrays(*[np.asarray(a, dtype=np.float64) for a in args])
        flat = [np.ascontiguousarray(a).reshape(-1) for a in arrays]
        out = np.empty(flat[0].size)
        y = flat[1] if len(flat) > 1 else flat[0]
        rc = self.lib.qs_rows_libm(
            name.encode(), out.size, flat[0].ctypes.data_as(_P), y.ctypes.data_as(_P), out.ctypes.data_as(_P)
        )
        assert rc == 0, f"rows_driver.c has no libm function {name!r}"
        return out.reshape(arrays[0].shape)


def all_jacobians(op) -> int:
    return (1 << len(op.inputs)) - 1


# ----------------------------------------------------------------------------- CasADi
def casadi_args(op, ins):
    """Batch arguments of ``casadi.Function.map``: one column (block) per row."""
    out = []
    for a, x in zip(op.inputs, ins):
        if len(a.shape) == 2:
            out.append(np.hstack(list(x)))
        elif a.shape == ():
            out.append(x.reshape(1, -1))
        else:
            out.append(x.T)
    return out


def casadi_rows(res, n, shapes):
    """A mapped Function's results as (n, k) rows (each block flattened row-major)."""
    res = res if isinstance(res, (list, tuple)) else [res]
    blocks = []
    for shape, r in zip(shapes, res):
        r = np.array(r)
        cols = shape[1] if len(shape) == 2 else 1
        blocks.append(np.stack([r[:, i * cols : (i + 1) * cols].reshape(-1) for i in range(n)]))
    return np.concatenate(blocks, axis=1)


def casadi_dm_row(qc, name, op, ins, i):
    """``qc.<name>`` called on DM arguments of row i (the expression style, numerically)."""
    import casadi as ca

    args = []
    for a, x in zip(op.inputs, ins):
        args.append(ca.DM(float(x[i])) if a.shape == () else ca.DM(x[i] if len(a.shape) == 2 else x[i].tolist()))
    res = getattr(qc, name)(*args)
    res = res if isinstance(res, tuple) else (res,)
    return np.concatenate([np.array(r, dtype=np.float64).reshape(-1) for r in res])


def spread(n, k):
    """k row indices spread evenly over range(n) (all of them if n <= k)."""
    return np.unique(np.linspace(0, n - 1, min(n, k)).round().astype(int))


def normwise_error(a, b):
    """Per row, max |a - b| / max(max |a|, tiny) / eps over the finite entries, infinite
    where the two differ in class (NaN, +inf, -inf, finite); the judge's rule with a's
    largest entry as the scale."""
    cls = lambda x: np.where(np.isnan(x), 0, np.where(np.isinf(x), np.sign(x) * 2, 1))  # noqa: E731
    fa, fb = np.where(np.isfinite(a), a, 0.0), np.where(np.isfinite(b), b, 0.0)
    scale = np.maximum(np.abs(fa).max(axis=1, initial=0.0), TINY)
    with np.errstate(over="ignore", invalid="ignore"):
        err = np.abs(fa / 2 - fb / 2).max(axis=1, initial=0.0) * 2 / scale / EPS
    err[(cls(a) != cls(b)).any(axis=1)] = math.inf
    return err
