"""A ``--cmd`` program for tests/test_verify_verdicts.py: quatspec's own (correct) NumPy
kernels, with one behaviour changed per ``--variant``.

Two kinds of variants:

* a library that is right under its documented contract (another sign of a rotation,
  another form of an axis-angle, refusals outside the contract, tangent Jacobians, a
  backward-stable formula that does not normalize): verify must not call it defective;
* a planted bug on one op of the ``planted`` set (multiply, log, slerp_shortest,
  from_matrix, rotate, exp; the others computed correctly): verify must call that op, and
  only that op, a DEFECT.

``--variant clean`` is the planted set with no bug.  Usage:
``python quat.py --variant NAME`` (the protocol of docs/verify.md on stdin/stdout).
"""

from __future__ import annotations

import argparse
import math
import os
import sys

os.environ.setdefault("QUATSPEC_PURE_NUMPY", "1")  # the pure-NumPy path: no compiled library needed

import numpy as np  # noqa: E402
from protocol import Refuse, serve  # noqa: E402

import quatspec as qs  # noqa: E402

TWO_PI_HI = 2 * math.pi
TWO_PI_LO = 2.4492935982947064e-16  # 2 pi - TWO_PI_HI, to double precision
CONJ = np.array([1.0, -1.0, -1.0, -1.0])


def reference(op, ins, jac, header, fn=None):
    """quatspec's ``op`` (or ``fn``, a spec entry of the same inputs and outputs) on the
    header's inputs: ({output: value}, {d_<arg>: block} or None)."""
    fn = fn or op
    args = [ins[a["name"]] for a in header["inputs"]]
    names = [o["name"] for o in header["outputs"]]
    with np.errstate(all="ignore"):
        if jac:
            res = getattr(qs, f"{fn}_with_jacobians")(*args)
            jacs = dict(zip([j["name"] for j in header["jacobians"]], res[len(names) :]))
            return dict(zip(names, res[: len(names)])), jacs
        res = getattr(qs, fn)(*args)
    return dict(zip(names, res if len(names) > 1 else (res,))), None


def ref(op):
    return lambda ins, jac, header: reference(op, ins, jac, header)


def _finite(*arrays) -> bool:
    return all(np.all(np.isfinite(np.asarray(a, dtype=float))) for a in arrays)


def _negated(outs, jacs, name="out"):
    outs = {**outs, name: -np.asarray(outs[name], dtype=float)}
    if jacs:
        jacs = {k: -np.asarray(v, dtype=float) for k, v in jacs.items()}
    return outs, jacs


# ----------------------------------------------------------- right under their contract
def from_matrix_tie(ins, jac, header):
    """-q where w = 0 within rounding (180 deg): the sign rule ties there."""
    outs, jacs = reference("from_matrix", ins, jac, header)
    q = np.asarray(outs["out"], dtype=float)
    if _finite(q) and abs(q[0]) <= 1e-15:
        return _negated(outs, jacs)
    return outs, jacs


def from_matrix_either(ins, jac, header):
    """Either sign: the largest component made positive (Shepperd's method without the
    w >= 0 rule), as many libraries do."""
    outs, jacs = reference("from_matrix", ins, jac, header)
    q = np.asarray(outs["out"], dtype=float)
    if _finite(q) and q[int(np.argmax(np.abs(q)))] < 0:
        return _negated(outs, jacs)
    return outs, jacs


def to_axis_angle_any(ins, jac, header):
    """angle = 2 atan2(|v|, w) in [0, 2 pi) (so (-axis, 2 pi - angle) where w < 0), and
    the axis made to point to x >= 0 ((-axis, -angle))."""
    outs, jacs = reference("to_axis_angle", ins, jac, header)
    q = ins["q"]
    axis, angle = np.asarray(outs["axis"], dtype=float), float(outs["angle"])
    if not _finite(q, axis, angle):
        return outs, jacs
    sign = 1.0
    if q[0] < 0 and angle > 0:
        axis, angle, sign = -axis, (TWO_PI_HI - angle) + TWO_PI_LO, -sign
    if axis[0] < 0:
        axis, angle, sign = -axis, -angle, -sign
    if jacs:
        jacs = {k: sign * np.asarray(v, dtype=float) for k, v in jacs.items()}
    return {"axis": axis, "angle": angle}, jacs


def to_rotvec_any(ins, jac, header):
    """|r| in [0, 2 pi): r - 2 pi r/|r| where w < 0."""
    outs, jacs = reference("to_rotvec", ins, jac, header)
    q, r = ins["q"], np.asarray(outs["out"], dtype=float)
    n = float(np.linalg.norm(r))
    if not (_finite(q, r) and q[0] < 0 and n > 0):
        return outs, jacs
    f = ((n - TWO_PI_HI) - TWO_PI_LO) / n
    if jacs:
        d = f * np.eye(3) + (2 * math.pi / n**3) * np.outer(r, r)
        jacs = {k: d @ np.asarray(v, dtype=float) for k, v in jacs.items()}
    return {"out": f * r}, jacs


def from_axis_angle_wrap(ins, jac, header):
    """The angle wrapped into [-pi, pi) first: angle = pi becomes -pi (the quaternion of
    -axis), any angle beyond pi gives -q."""
    a = ins["angle"]
    if math.isfinite(a) and abs(a) <= 8 * math.pi:
        while a >= math.pi:
            a -= TWO_PI_HI
        while a < -math.pi:
            a += TWO_PI_HI
    return reference("from_axis_angle", {**ins, "angle": a}, jac, header)


def distance_euclidean_raw(ins, jac, header):
    """min(|q - p|, |q + p|) of the inputs as given (not normalized); no Jacobians."""
    q, p = ins["q"], ins["p"]
    return {"out": min(math.hypot(*(q - p)), math.hypot(*(q + p)))}, None


def distance_intrinsic_atan2(ins, jac, header):
    """2 atan2(min(|q-p|, |q+p|), max(...)) of the inputs as given: backward stable, not
    normalized; no Jacobians."""
    q, p = ins["q"], ins["p"]
    a, b = math.hypot(*(q - p)), math.hypot(*(q + p))
    return {"out": 2 * math.atan2(min(a, b), max(a, b))}, None


def _normalized(q):
    """q/|q| and its Jacobian; refuses what scipy refuses (zero norm, NaN)."""
    n2 = float(q @ q)
    if not (0 < n2 < math.inf):
        raise Refuse("zero (or overflowing) norm quaternion")
    n = math.sqrt(n2)
    u = q / n
    return u, (np.eye(4) - np.outer(u, u)) / n


def scipy_like(op):
    """Normalizes every quaternion input first, refuses non-finite inputs and t outside
    [0, 1]: scipy's documented contract."""

    def handler(ins, jac, header):
        for name, v in ins.items():
            if not _finite(v):
                raise Refuse(f"{name}: NaN or inf")
        if "t" in ins and not 0 <= ins["t"] <= 1:
            raise Refuse("Interpolation times must be within the range [0.0, 1.0]")
        quats = {a["name"] for a in header["inputs"] if a["shape"] == [4]}
        unit, dnorm = dict(ins), {}
        for name in quats:
            unit[name], dnorm[name] = _normalized(ins[name])
        outs, jacs = reference(op, unit, jac, header)
        if jacs:
            jacs = {k: (np.asarray(v, dtype=float) @ dnorm[k[2:]] if k[2:] in dnorm else v) for k, v in jacs.items()}
        return outs, jacs

    return handler


def tangent(op):
    """jaxlie-like: d_q is the ambient Jacobian on the unit sphere's tangent, J (I - q q^T)."""

    def handler(ins, jac, header):
        outs, jacs = reference(op, ins, jac, header)
        if jacs:
            q = ins["q"]
            jacs = {**jacs, "d_q": np.asarray(jacs["d_q"], dtype=float) @ (np.eye(4) - np.outer(q, q))}
        return outs, jacs

    return handler


# --------------------------------------------------------------------- planted bugs
def slerp_literal(ins, jac, header):
    """slerp_shortest without the sign flip: the literal slerp."""
    return reference("slerp_shortest", ins, jac, header, fn="slerp")


def log_acos(ins, jac, header):
    """log with the half angle acos(w/|q|) (clipped), axis v/|v|: loses half the digits
    near w = +-1; no Jacobians."""
    q = ins["q"]
    with np.errstate(all="ignore"):
        n = float(np.linalg.norm(q))
        v = q[1:]
        nv = float(np.linalg.norm(v))
        theta = float(np.arccos(np.clip(q[0] / n, -1.0, 1.0)))
        axis = v / nv if nv > 0 else np.zeros(3)
        return {"out": np.concatenate([[np.log(n)], theta * axis])}, None


def from_matrix_trace(ins, jac, header):
    """from_matrix from the trace alone: w = sqrt(1 + trace)/2, v from the skew part over
    4 w (no branch for w near 0); no Jacobians."""
    R = ins["R"]
    with np.errstate(all="ignore"):
        w = np.sqrt(1.0 + R[0, 0] + R[1, 1] + R[2, 2]) / 2
        v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / (4 * w)
        return {"out": np.concatenate([[w], v])}, None


def rotate_passive(ins, jac, header):
    """q* v q instead of q v q*."""
    outs, jacs = reference("rotate", {**ins, "q": ins["q"] * CONJ}, jac, header)
    if jacs:
        jacs = {**jacs, "d_q": np.asarray(jacs["d_q"], dtype=float) * CONJ}
    return outs, jacs


def multiply_float32(ins, jac, header):
    """The Hamilton product computed in float32 (inputs, arithmetic and Jacobians)."""
    a, b = ins["q"].astype(np.float32), ins["p"].astype(np.float32)
    with np.errstate(all="ignore"):
        out = np.array(
            [
                a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
                a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
                a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
                a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
            ],
            dtype=np.float32,
        )
    jacs = None
    if jac:
        _, exact = reference("multiply", ins, jac, header)
        jacs = {k: np.asarray(v, dtype=np.float32) for k, v in exact.items()}
    return {"out": out.astype(float)}, jacs


def exp_cutoff(ins, jac, header):
    """exp with its series cut after the second order below |v| < 1e-2:
    e^w (1 - |v|^2/2, v), i.e. cos|v| ~ 1 - |v|^2/2 and sin|v| ~ |v| (error |v|^3/6, 9.4e4
    eps at |v| = 5e-4, a rotation of 1e-3 rad); no Jacobians, so the value alone is judged."""
    q = ins["q"]
    v = q[1:]
    nv = float(np.linalg.norm(v))
    if not (_finite(q) and nv < 1e-2):
        return reference("exp", ins, False, header)
    return {"out": math.exp(q[0]) * np.concatenate([[1 - nv * nv / 2], v])}, None


# ------------------------------------------------------------------------ variants
PLANTED_OPS = ("multiply", "log", "slerp_shortest", "from_matrix", "rotate", "exp")
PLANTED = {
    "clean": {},
    "slerp-literal": {"slerp_shortest": slerp_literal},
    "log-acos": {"log": log_acos},
    "from-matrix-trace": {"from_matrix": from_matrix_trace},
    "rotate-passive": {"rotate": rotate_passive},
    "multiply-float32": {"multiply": multiply_float32},
    "exp-cutoff": {"exp": exp_cutoff},
}
CONTRACT = {
    "from-matrix-tie": {"from_matrix": from_matrix_tie},
    "from-matrix-either": {"from_matrix": from_matrix_either},
    "angles-any": {"to_axis_angle": to_axis_angle_any, "to_rotvec": to_rotvec_any},
    "axis-angle-wrap": {"from_axis_angle": from_axis_angle_wrap},
    "distance-raw": {"distance_euclidean": distance_euclidean_raw},
    "distance-atan2": {"distance_intrinsic": distance_intrinsic_atan2},
    "scipy-like": {op: scipy_like(op) for op in ("slerp_shortest", "normalize", "multiply")},
    "tangent-jacobians": {op: tangent(op) for op in ("multiply", "rotate")},
}


def handlers(variant: str) -> dict:
    if variant in PLANTED:
        return {**{op: ref(op) for op in PLANTED_OPS}, **PLANTED[variant]}
    return CONTRACT[variant]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variant", required=True, choices=sorted({**PLANTED, **CONTRACT}))
    serve(handlers(ap.parse_args(argv).variant))


if __name__ == "__main__":
    sys.exit(main())
