"""A ``--cmd`` program for tests/test_verify_verdicts.py: scipy.spatial.transform.Rotation,
mapped to quatspec's conventions (scalar first), with no fixing of its numerics.

Its contract (scipy_contract.json, from scipy's documentation and what it does): every
quaternion is normalized (``Rotation.from_quat``; a zero norm raises); ``Slerp`` refuses
times outside [0, 1]; the sign of a returned quaternion is either (``as_quat`` is not
canonical by default; ``from_matrix`` and ``Slerp`` return either); NaN and inf are not
documented (a NaN quaternion raises as "zero norm", an inf one gives NaN, a NaN rotation
vector gives NaN, ``from_matrix`` does not return on a non-finite matrix).  Usage:
``python scipy_rotation.py`` (the protocol of docs/verify.md on stdin/stdout).
"""

from __future__ import annotations

import sys

import numpy as np
from protocol import Refuse, serve
from scipy.spatial.transform import Rotation, Slerp


def rq(q):
    return Rotation.from_quat(q, scalar_first=True)


def quat(rot):
    return rot.as_quat(scalar_first=True)


def from_matrix(R):
    if not np.all(np.isfinite(R)):  # scipy's orthogonalization never returns on NaN/inf
        raise Refuse("scipy's from_matrix does not return on a non-finite matrix")
    return quat(Rotation.from_matrix(R))


def slerp(q0, q1, t):
    return quat(Slerp([0.0, 1.0], Rotation.from_quat([q0, q1], scalar_first=True))([t]))[0]


OPS = {
    "multiply": lambda c: {"out": quat(rq(c["q"]) * rq(c["p"]))},
    "rotate": lambda c: {"out": rq(c["q"]).apply(c["v"])},
    "to_matrix": lambda c: {"out": rq(c["q"]).as_matrix()},
    "from_matrix": lambda c: {"out": from_matrix(c["R"])},
    "to_rotvec": lambda c: {"out": rq(c["q"]).as_rotvec()},
    "from_rotvec": lambda c: {"out": quat(Rotation.from_rotvec(c["r"]))},
    "slerp_shortest": lambda c: {"out": slerp(c["q0"], c["q1"], c["t"])},
}


def _handler(f):
    """A protocol handler of an op that returns outputs only (scipy has no Jacobians)."""
    return lambda ins, jac, header: (f(ins), None)


def main():
    serve({op: _handler(f) for op, f in OPS.items()})


if __name__ == "__main__":
    sys.exit(main())
