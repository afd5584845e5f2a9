"""A quatspec Function through casadi.Function.generate, compiled with cc, called via
ctypes, must reproduce the Function's numeric values (and the spec's, within tolerance)."""

import ctypes
import shutil
import subprocess

import _casadi_cases as C
import casadi as ca
import numpy as np
import pytest

import quatspec.casadi as qc

OPS = ["multiply", "log", "slerp", "attitude_error_rotvec"]


def _renamed(f):
    """The same SX graph as ``f``, named qs_<name>: the C symbol `log` would clash with libm."""
    args = f.sx_in()
    return ca.Function("qs_" + f.name(), args, f.call(args), f.name_in(), f.name_out())


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    cc = shutil.which("cc")
    if cc is None:
        pytest.fail("no C compiler `cc` on PATH")  # a missing compiler is not a pass
    d = tmp_path_factory.mktemp("cgen")
    cg = ca.CodeGenerator("qs_casadi_gen.c", {"with_header": False})
    for name in OPS:
        cg.add(_renamed(qc.function(name)))
        cg.add(_renamed(qc.function(name + "_with_jacobians")))
    cg.generate(str(d) + "/")
    so = d / "libqs_casadi_gen.so"
    subprocess.run(
        [cc, "-O2", "-fPIC", "-shared", str(d / "qs_casadi_gen.c"), "-o", str(so), "-lm"],
        check=True,
        capture_output=True,
    )
    return ctypes.CDLL(str(so))


def _call(lib, f, args):
    """Call the generated C of casadi.Function ``f`` with numeric ``args``."""
    name = "qs_" + f.name()
    sz_arg, sz_res, sz_iw, sz_w = (ctypes.c_longlong() for _ in range(4))
    getattr(lib, name + "_work")(ctypes.byref(sz_arg), ctypes.byref(sz_res), ctypes.byref(sz_iw), ctypes.byref(sz_w))
    dbl_p = ctypes.POINTER(ctypes.c_double)
    ins = [np.ascontiguousarray(np.array(ca.DM(a)).T.ravel(), dtype=float) for a in args]  # column-major
    outs = [np.zeros(f.size_out(i)[0] * f.size_out(i)[1]) for i in range(f.n_out())]
    arg = (dbl_p * max(sz_arg.value, len(ins)))(*[a.ctypes.data_as(dbl_p) for a in ins])
    res = (dbl_p * max(sz_res.value, len(outs)))(*[o.ctypes.data_as(dbl_p) for o in outs])
    iw = (ctypes.c_longlong * max(sz_iw.value, 1))()
    w = (ctypes.c_double * max(sz_w.value, 1))()
    rc = getattr(lib, name)(arg, res, iw, w, 0)
    assert rc == 0
    return [o.reshape(f.size_out(i)[1], f.size_out(i)[0]).T for i, o in enumerate(outs)]


@pytest.mark.parametrize("name", OPS)
def test_generated_c_matches(library, name):
    op = C.spec.OPS[name]
    for suffix in ("", "_with_jacobians"):
        f = qc.function(name + suffix)
        for inputs in C.cases(name)[:8]:
            if C.known_issue(name, inputs) or C.discontinuous(name, inputs):
                continue
            args = C.call_args(name, inputs)
            got = _call(library, f, args)
            want = f(*args)
            want = want if isinstance(want, tuple) else (want,)
            for g, w in zip(got, want):
                np.testing.assert_allclose(
                    g, np.array(w), rtol=4 * C.EPS, atol=4 * C.EPS * max(1, np.abs(np.array(w)).max())
                )
            outs, _ = C.expected(name, inputs)
            exp = [x for o in op.outputs for x in outs[o.name]]
            vals = [x for g in got[: len(op.outputs)] for x in g.ravel()]
            assert C.normwise_error(exp, vals, C.value_scale(name, inputs)) <= op.tolerance_eps
