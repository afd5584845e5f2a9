"""The stdin/stdout protocol of docs/verify.md, shared by the programs of this folder.

``serve(handlers)``: one JSON request per line on stdin, one JSON answer per line on
stdout, flushed.  ``handlers`` maps an op name to ``f(inputs, jacobians, header) -> (outputs,
jacobians or None)`` with inputs decoded to floats / float arrays (shaped as the op's
header says), ``jacobians`` whether they are asked, ``header`` the op's header; an op without a handler answers ``{"not_provided": true}``, a handler that
raises :class:`Refuse` (or any exception) answers ``{"error": ...}``.
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np


class Refuse(Exception):
    """The implementation refuses the case (answered {"error": ...})."""


def decode(x):
    if isinstance(x, str):
        return float(x)  # "nan", "inf", "-inf"
    return float(x)


def encode(x: float):
    x = float(x)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return x  # json writes repr(float): round-trip


def flat(a) -> list:
    return [encode(v) for v in np.asarray(a, dtype=float).ravel()]


def _inputs(header, raw):
    out = {}
    for spec in header["inputs"]:
        v = raw[spec["name"]]
        if spec["shape"]:
            out[spec["name"]] = np.array([decode(x) for x in v], dtype=float).reshape(spec["shape"])
        else:
            out[spec["name"]] = decode(v[0] if isinstance(v, list) else v)
    return out


def serve(handlers: dict) -> None:
    headers: dict = {}
    for line in sys.stdin:
        if not line.strip():
            continue
        req = json.loads(line)
        op = req["op"]
        if "header" in req:
            headers[op] = req["header"]
        answer: dict
        if op not in handlers:
            answer = {"not_provided": True}
        else:
            header = headers[op]
            try:
                outs, jacs = handlers[op](_inputs(header, req["inputs"]), bool(req.get("jacobians")), header)
                answer = {"outputs": {k: flat(v) for k, v in outs.items()}}
                if jacs:
                    answer["jacobians"] = {k: flat(v) for k, v in jacs.items()}
            except Exception as exc:  # noqa: BLE001 - a refusal, answered as the protocol says
                answer = {"error": f"{type(exc).__name__}: {exc}"}
        sys.stdout.write(json.dumps(answer) + "\n")
        sys.stdout.flush()
