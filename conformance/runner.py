"""Check one implementation against the vector set.

An *adapter* is a function ``adapter(doc, cases) -> results`` taking an operation's vector
document and a list of its cases (inputs decoded to floats) and returning, per case,
``(outputs, jacobians)`` as {name: flat list of floats}; it may return None for an
operation it does not provide, and leave out Jacobians it does not compute.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import spec

from .compare import error_eps
from .vectors import decode, load


@dataclass
class OpResult:
    op: str
    provided: bool = True
    total: int = 0
    passed: int = 0
    worst_value: float = 0.0
    worst_jacobian: float | None = None
    jacobians_not_checked: int = 0
    out_of_range: int = 0
    failures: list = field(default_factory=list)  # (case id, what, error, expected, got)

    @property
    def ok(self) -> bool:
        return self.provided and self.passed == self.total


def decoded_inputs(case):
    return {k: ([decode(x) for x in v] if isinstance(v, list) else decode(v)) for k, v in case["inputs"].items()}


def check_op(adapter, name, directory=None, with_jacobians=True, covers="full") -> OpResult:
    """``covers``: the input range the implementation declares ("ordinary": the cases
    tagged full-range are out of its range, counted in ``out_of_range``, never passed)."""
    doc = load(name) if directory is None else load(name, directory)
    cases = doc["cases"]
    out_of_range = 0
    if covers == "ordinary":
        kept = [c for c in cases if "full-range" not in c["tags"]]
        out_of_range = len(cases) - len(kept)
        cases = kept
    tol = doc["tolerance_eps"]
    results = adapter(doc, [decoded_inputs(c) for c in cases])
    res = OpResult(name, out_of_range=out_of_range)
    if results is None:
        res.provided = False
        return res
    for case, (outs, jacs) in zip(cases, results):
        res.total += 1
        ok = True
        exp_flat = [decode(x) for o in doc["outputs"] for x in case["expected"][o["name"]]]
        got_flat = [float(x) for o in doc["outputs"] for x in outs[o["name"]]]
        err = error_eps(got_flat, exp_flat, decode(case["scales"]["value"]))
        res.worst_value = max(res.worst_value, err)
        if err > tol:
            ok = False
            res.failures.append((case["id"], "value", err, exp_flat, got_flat))
        if with_jacobians and jacs:
            if case.get("jacobians") is None:
                res.jacobians_not_checked += 1
            else:
                for j in doc["jacobians"]:
                    key = j["name"]
                    if key not in jacs:
                        continue
                    exp_j = [decode(x) for x in case["jacobians"][key]]
                    # an adapter may return None for an entry it cannot state (CasADi's
                    # structural zeros at non-finite inputs): that entry is not compared
                    pairs = [(g, x) for g, x in zip(jacs[key], exp_j) if g is not None]
                    got_j, exp_j = [float(g) for g, _ in pairs], [x for _, x in pairs]
                    if "bad-input" in case["tags"]:
                        # Loosened, for Jacobians at bad inputs only: where an exact entry is
                        # not representable, whether the printed derivative gives inf or NaN
                        # depends on the order of its overflowing products (inf * 0), which
                        # common-subexpression elimination may change; so there any
                        # non-finite value matches a non-finite expected one.  Values, and
                        # every finite entry, are still compared exactly as elsewhere.
                        got_j = [x if not (math.isfinite(g) or math.isfinite(x)) else g for g, x in zip(got_j, exp_j)]
                    e = error_eps(got_j, exp_j, decode(case["scales"][key]))
                    res.worst_jacobian = max(res.worst_jacobian or 0.0, e)
                    if e > tol:
                        ok = False
                        res.failures.append((case["id"], key, e, exp_j, list(jacs[key])))
        res.passed += ok
    return res


def check_all(adapter, names=None, **kw):
    return [check_op(adapter, n, **kw) for n in (names or spec.OPS)]
