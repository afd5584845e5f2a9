"""A --cmd program over quatspec's NumPy kernels with one convention mapped wrongly
(tests/test_verify_diagnose.py): --variant xyzw (reads wxyz as xyzw), reversed (p (x) q),
passive (q* v q), degrees (from_axis_angle's angle taken in degrees), world (qdot_body
computed in the world frame)."""

import argparse
import json
import math
import sys

import numpy as np

import quatspec as qs

ap = argparse.ArgumentParser()
ap.add_argument("--variant", required=True)
variant = ap.parse_args().variant


def to_xyzw(q):
    return np.array([q[1], q[2], q[3], q[0]])


def to_wxyz(q):
    return np.array([q[3], q[0], q[1], q[2]])


def answer(op, x):
    if op == "multiply":
        if variant == "xyzw":  # the library takes xyzw; the adapter hands it wxyz as it is
            return to_wxyz(qs.multiply(to_xyzw(x["q"]), to_xyzw(x["p"])))
        if variant == "reversed":
            return qs.multiply(x["p"], x["q"])
        return qs.multiply(x["q"], x["p"])
    if op == "rotate":
        return qs.rotate(qs.conjugate(x["q"]) if variant == "passive" else x["q"], x["v"])
    if op == "from_axis_angle":
        angle = x["angle"] * math.pi / 180 if variant == "degrees" else x["angle"]
        return qs.from_axis_angle(x["axis"], angle)
    if op == "qdot_body":
        return (qs.qdot_world if variant == "world" else qs.qdot_body)(x["q"], x["omega"])
    return None


for line in sys.stdin:
    req = json.loads(line)
    x = {k: (np.array([float(t) for t in v]) if isinstance(v, list) else float(v)) for k, v in req["inputs"].items()}
    with np.errstate(all="ignore"):
        out = answer(req["op"], x)
    if out is None:
        print(json.dumps({"not_provided": True}), flush=True)
    else:
        print(json.dumps({"outputs": {"out": [float(v) for v in np.ravel(out)]}}), flush=True)
