"""One algebra: the C and the pure-NumPy code compute the same arithmetic, bit for bit.

Every op, its value function and its with_jacobians function (every Jacobian requested),
over the equality inputs (tests/_equality.py):

1. Same arithmetic: the pure-NumPy kernels run with glibc's libm in place of NumPy's own
   functions (np.sin, np.arctan2, ... swapped for the call) give the C's bits on every row.
   This holds every operation, association and factoring the two printers emit to each
   other, on every path, libm calls included.
2. Correctly rounded paths: where the C evaluates no libm function but sqrt and fabs (which
   IEEE 754 rounds correctly) on its path for a row, counted by the traced driver, the real
   pure NumPy gives the C's bits.
3. libm paths: elsewhere NumPy's SIMD libm may differ from glibc's by an ulp; the difference
   (normwise per block, scale the C's largest entry) stays within the op's tolerance
   wherever the op is well conditioned (the vectors' rule: conditioning <= tol/2, and
   near-singular rows' Jacobians aside), and the measured maximum is printed.

Paths: NumPy checks the ordinary program's range assumptions on every element (flat form),
C only those on the branch it takes, so a row may fall back to the full-range program in
NumPy and not in C.  Such a row is matched against NumPy's ordinary program (its kernel's
first result), it must lie beyond the ordinary range by conformance.ranges, and it is
counted, not hidden.
"""

from __future__ import annotations

import functools
import importlib
import math
import re
import types
from dataclasses import dataclass

import numpy as np
import pytest
from _equality import (
    GEN_C,
    OPS,
    ROOT,
    VALUE,
    all_jacobians,
    assert_same_bits,
    casadi_dm_row,
    describe_row,
    inputs_for,
    normwise_error,
    output_blocks,
    row_inputs,
    rows,
    same_bits,
    spread,
)
from conftest import numpy_path

import quatspec
import quatspec.casadi as qc
import spec
from conformance import reference
from conformance.ranges import beyond_ordinary

# NumPy's names of the libm functions the NumPy printer uses -> the C library's names
NUMPY_LIBM = {
    "sin": "sin",
    "cos": "cos",
    "tan": "tan",
    "exp": "exp",
    "log": "log",
    "log1p": "log1p",
    "arctan": "atan",
    "arctan2": "atan2",
    "arcsin": "asin",
    "arccos": "acos",
    "hypot": "hypot",
    "power": "pow",
}
# what the printers emit besides: correctly rounded (sqrt, fabs), selects, NaN tests (no
# rounding: spec.vocabulary.not_nan) and bookkeeping
NUMPY_EXACT = {"sqrt", "abs", "where", "isnan", "finfo", "errstate", "broadcast_to", "asarray", "float64"}
C_EXACT = {"sqrt", "fabs", "isnan"}


def _glibc_numpy(driver):
    """A stand-in for the numpy module whose libm functions are glibc's (the C's)."""
    proxy = types.ModuleType("numpy_with_glibc_libm")
    proxy.__getattr__ = lambda name: getattr(np, name)  # PEP 562: the rest is numpy's
    for np_name, c_name in NUMPY_LIBM.items():
        setattr(proxy, np_name, functools.partial(driver.libm, c_name))
    return proxy


@dataclass
class Computed:
    ins: list
    n: int
    c: np.ndarray  # the C library's results (values, then every Jacobian)
    libm_calls: np.ndarray  # per row, the libm calls on the C's path (traced build)
    numpy: np.ndarray  # quatspec.<name> on the pure-NumPy path
    ok: np.ndarray  # per row, NumPy's range checks passed (its ordinary program stands)
    ordinary: dict  # "numpy" / "glibc": NumPy's ordinary program (kernel before the fallback)
    full: dict  # "numpy" / "glibc": NumPy's full-range program


def _kernels(op, jac, ins, n):
    """(ordinary results, ok, full results) of the pure-NumPy kernels of ``op``."""
    mod = importlib.import_module(f"quatspec.{op.group}")
    name = op.name + ("_with_jacobians" if jac else "")
    res, ok = getattr(mod, "_" + name)((n,), *ins)
    ordinary = rows(res, n)
    ok = np.broadcast_to(ok, (n,)).copy()
    full = getattr(mod, f"_{op.name}__full", None)
    if full is None:
        return ordinary, ok, ordinary
    fres, _ = full((n,), *ins)
    return ordinary, ok, rows(fres if jac else fres[: len(op.outputs)], n)


@functools.cache
def _compute(name, jac, rows_driver, traced_driver, c_library) -> Computed:
    op = spec.OPS[name]
    ins = inputs_for(name)
    n = len(ins[0])
    mode = all_jacobians(op) if jac else VALUE
    c = rows_driver.run(op, mode, ins).values(n, jac)
    traced = traced_driver.run(op, mode, ins)
    assert_same_bits(op, ins, c, traced.values(n, jac), f"{name}: the traced driver (-O0) vs the C library (-O2)")
    with numpy_path("numpy-pure", c_library):
        res = getattr(quatspec, name + ("_with_jacobians" if jac else ""))(*ins)
    numpy = rows(res if isinstance(res, tuple) else (res,), n)
    mod = importlib.import_module(f"quatspec.{op.group}")
    ordinary, ok, full = {}, None, {}
    with np.errstate(all="ignore"):
        ordinary["numpy"], ok, full["numpy"] = _kernels(op, jac, ins, n)
        vars(mod)["np"] = _glibc_numpy(rows_driver)  # the kernels' global numpy, for this call
        try:
            ordinary["glibc"], _, full["glibc"] = _kernels(op, jac, ins, n)
        finally:
            vars(mod)["np"] = np
    return Computed(ins, n, c, traced.calls.sum(axis=1), numpy, ok, ordinary, full)


def _paths(op, got: Computed, libm: str, mask):
    """Per row whether C matches NumPy's program on the same path, and the rows where
    NumPy fell back to the full program while the C ran the ordinary one."""
    on_ordinary = same_bits(got.c, got.ordinary[libm])
    on_full = same_bits(got.c, got.full[libm])
    matches = np.where(got.ok, on_ordinary, on_full | on_ordinary)
    only_numpy_fell_back = mask & ~got.ok & on_ordinary & ~on_full
    for i in np.flatnonzero(only_numpy_fell_back)[:20]:
        assert beyond_ordinary(op.name, row_inputs(op, got.ins, i)), (
            "NumPy fell back where conformance.ranges says the input is in the ordinary range: "
            + describe_row(op, got.ins, i, c=got.c, numpy=got.numpy)
        )
    return matches, only_numpy_fell_back


@pytest.mark.parametrize("jac", [False, True], ids=["value", "with_jacobians"])
@pytest.mark.parametrize("name", OPS)
def test_c_and_numpy_print_the_same_arithmetic(name, jac, rows_driver, traced_driver, c_library):
    """Check 1: NumPy's kernels with glibc's libm give the C's bits on every row."""
    op = spec.OPS[name]
    got = _compute(name, jac, rows_driver, traced_driver, c_library)
    matches, diverged = _paths(op, got, "glibc", np.ones(got.n, dtype=bool))
    if not matches.all():
        i = int(np.flatnonzero(~matches)[0])
        want = got.ordinary["glibc"] if got.ok[i] else got.full["glibc"]
        pytest.fail(
            f"{int((~matches).sum())} of {got.n} rows: NumPy (with glibc's libm) is not the C's arithmetic; first "
            + describe_row(op, got.ins, i, c=got.c, numpy=want)
        )
    print(
        f"{name} ({'with_jacobians' if jac else 'value'}): {got.n} rows bit for bit; {int((~got.ok).sum())}"
        f" on NumPy's full-range fallback, {int(diverged.sum())} of them on C's ordinary program"
    )


@pytest.mark.parametrize("jac", [False, True], ids=["value", "with_jacobians"])
@pytest.mark.parametrize("name", OPS)
def test_correctly_rounded_paths_give_numpys_bits(name, jac, rows_driver, traced_driver, c_library):
    """Check 2: rows whose C path calls no libm function (but sqrt, fabs): real NumPy's bits."""
    op = spec.OPS[name]
    got = _compute(name, jac, rows_driver, traced_driver, c_library)
    exact = got.libm_calls == 0
    matches, diverged = _paths(op, got, "numpy", exact)
    bad = exact & ~matches
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        pytest.fail(
            f"{int(bad.sum())} of {int(exact.sum())} correctly rounded rows differ between C and pure NumPy; first "
            + describe_row(op, got.ins, i, c=got.c, numpy=got.numpy)
        )
    # the bits of the final result too (rows where both ran the same program)
    assert_same_bits(op, got.ins, got.c, got.numpy, f"{name}: C vs quatspec (pure)", exact & ~diverged)
    print(
        f"{name} ({'with_jacobians' if jac else 'value'}): {int(exact.sum())} of {got.n} rows correctly rounded"
        f" on C's path, all bit for bit ({int(diverged.sum())} on different programs)"
    )


@pytest.mark.parametrize("jac", [False, True], ids=["value", "with_jacobians"])
@pytest.mark.parametrize("name", OPS)
def test_libm_differences_stay_within_tolerance(name, jac, rows_driver, traced_driver, c_library):
    """Check 3: rows whose C path calls libm: C vs real pure NumPy within the tolerance."""
    op = spec.OPS[name]
    got = _compute(name, jac, rows_driver, traced_driver, c_library)
    libm = got.libm_calls > 0
    tol = op.tolerance_eps
    report, k = [], 0
    for block, size in output_blocks(op, jac):
        err = normwise_error(got.c[:, k : k + size], got.numpy[:, k : k + size])
        k += size
        err[~libm] = 0.0
        over, excused = np.flatnonzero(err > tol), 0
        for i in over:
            x = row_inputs(op, got.ins, i)
            cond = reference.conditioning(name, x)
            ill = cond is not None and math.isfinite(float(cond)) and float(cond) > tol / 2
            singular = block != "value" and op.near_singular is not None and op.near_singular(x)
            assert ill or singular, (
                f"{block}: C and NumPy differ by {err[i]:.3g} eps > {tol:g} at a well-conditioned row; "
                + describe_row(op, got.ins, i, c=got.c, numpy=got.numpy)
            )
            excused += 1
            err[i] = 0.0
        differ = int((libm & ~same_bits(got.c[:, k - size : k], got.numpy[:, k - size : k])).sum())
        report.append(f"{block} max {err.max(initial=0.0):.3g} eps ({differ} rows differ, {excused} ill-conditioned)")
    print(f"{name} ({'with_jacobians' if jac else 'value'}): {int(libm.sum())} libm rows; " + "; ".join(report))


@pytest.mark.parametrize("name", OPS)
def test_casadi_prints_the_same_arithmetic(name, rows_driver):
    """The CasADi printer: DM evaluation of the ordinary program gives the C's bits where the
    C runs it too (NumPy's range checks pass), but for the sign of zeros, which CasADi's
    if_else does not keep (if_else(c, -0.0, x) is +0.0)."""
    op = spec.OPS[name]
    full = inputs_for(name)
    ins = [x[spread(len(full[0]), 16)] for x in full]
    n = len(ins[0])
    for jac in (False, True):
        fn = name + ("_with_jacobians" if jac else "")
        c = rows_driver.run(op, all_jacobians(op) if jac else VALUE, ins).values(n, jac)
        dm = np.stack([casadi_dm_row(qc, fn, op, ins, i) for i in range(n)])
        with np.errstate(all="ignore"):
            _, ok, _ = _kernels(op, jac, ins, n)
        unsigned = lambda x: np.where(x == 0, 0.0, x)  # noqa: E731
        assert_same_bits(op, ins, unsigned(c), unsigned(dm), f"C vs casadi DM {fn} (zeros unsigned)", ok)


def test_every_libm_function_is_traced_and_swapped(traced_driver):
    """Every function the generated C calls is sqrt, fabs or counted by the traced driver,
    and every NumPy function the generated NumPy calls is exact or swapped for glibc's in
    check 1: otherwise a libm call would pass for correctly rounded."""
    c_src = re.sub(r"/\*.*?\*/", "", (GEN_C / "quatspec.c").read_text(), flags=re.S)  # code, not comments
    # qs__sqrt is sqrt: libm's, or SSE2's instruction where clang would call libm's (lanes.inc.j2)
    c_src = c_src.replace("qs__sqrt(", "sqrt(")
    # qs__sincos is glibc's sincos, or sin and cos: the traced driver builds the latter
    # (QUATSPEC_NO_SINCOS) and counts them; test_c_sincos checks that both give the same bits
    c_src = re.sub(r"^extern void sincos\(.*$|^#define qs__sincos sincos$", "", c_src, flags=re.M)
    c_calls = set(re.findall(r"\b([a-z][a-z0-9_]*)\(", c_src)) - {"if", "defined", "sizeof", "return"}
    pragmas_and_vectors = {"optimize", "exceptions", "fp_contract", "vector_size", "memcpy"}
    c_calls = {f for f in c_calls if not f.startswith("qs_") and f not in pragmas_and_vectors}
    assert c_calls >= {"sqrt", "atan"}, c_calls  # the scan sees the calls
    assert c_calls <= C_EXACT | set(traced_driver.traced), c_calls - C_EXACT - set(traced_driver.traced)
    np_calls = set()
    for group in {op.group for op in spec.OPS.values()}:  # the printed kernels, not the runtime
        path = ROOT / "generated" / "python" / "quatspec" / f"{group}.py"
        np_calls |= set(re.findall(r"\bnp\.([a-z][a-z0-9_]*)\(", path.read_text()))
    assert np_calls >= {"sqrt", "where", "arctan"}, np_calls
    assert np_calls <= NUMPY_EXACT | set(NUMPY_LIBM), np_calls - NUMPY_EXACT - set(NUMPY_LIBM)
    assert set(NUMPY_LIBM.values()) <= set(traced_driver.traced)
