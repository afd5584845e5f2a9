"""The one judging rule: how far a result is from the vectors, and whether a case passes.

Used by every Python checker (conformance.runner for the generated targets and for
``python -m conformance.verify``, the tests) and mirrored line for line by the standalone C
runner (conformance/c_runner/runner.c).  A vector document is for one precision, named in
its header (``precision``): float64 (eps = 2^-52; the set conformance/vectors/) or
float32 (eps = 2^-23; the set conformance/vectors/float32/, whose inputs are the float64
set's rounded to float and whose expected values are the spec at 60 digits at those
rounded inputs, so an implementation and its judge see the same input).  The rule, for one
case of an operation with tolerance ``tol`` (in eps of that precision), for an
implementation that covers the "full" or only the "ordinary" range:

1. Out of range (neither passed nor failed): a case tagged "out-of-range" (the vector
   build found an input, expected value or Jacobian entry the precision does not
   represent; the reason is the case's ``out_of_range`` field), or a case tagged
   "full-range" when the implementation covers only the ordinary range.
2. Error of a block (the outputs concatenated, or one Jacobian d_<arg>) against its
   expected values with the case's scale s (``scales`` in the vector file):
       s' = s if s >= tiny else tiny         (tiny = 2^-1022, or 2^-126 at float32; NaN -> tiny)
       error = max over entries of |got - expected| / s' / eps
   where an entry whose expected or got value is not finite must be matched exactly in
   class (NaN by NaN, +inf by +inf, -inf by -inf), else the error is infinite; a
   difference that overflows is computed as |got/2 - expected/2| / s' / eps * 2.
   An implementation may leave a Jacobian entry unstated (None: not compared) or state
   only that it is not finite (:data:`NONFINITE`: matches a NaN or +-inf expected value):
   both are the implementation's own declarations (CasADi's loader at non-finite inputs),
   never relaxations of the vectors.
3. The case passes when the value error and every compared Jacobian error are <= tol
   (a NaN error fails).  Cases whose Jacobians the vectors leave unchecked
   (``jacobians`` null) are counted "jacobians not checked", never as passed Jacobians.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass, field

from .vector_io import decode, decoded_inputs

FULL_RANGE_TAG = "full-range"
OUT_OF_RANGE_TAG = "out-of-range"
COVERS = ("full", "ordinary")
CATEGORIES = ("ordinary", "non-unit", "bad-input")
DEFECT_FACTOR = 1e6  # an error this many times the tolerance is far beyond rounding: a defect


class _NonFinite:
    """An entry the implementation states only as "not finite" (its class unknown)."""

    def __repr__(self):
        return "NONFINITE"


NONFINITE = _NonFinite()


def _round_float32(x: float) -> float:
    try:
        return struct.unpack("f", struct.pack("f", x))[0]
    except OverflowError:  # finite, rounds beyond FLT_MAX
        return math.copysign(math.inf, x)


@dataclass(frozen=True)
class Precision:
    """The floating-point format an implementation computes in."""

    name: str
    eps: float  # one ulp of 1.0
    tiny: float  # smallest normal number: the least scale an error is measured against
    max: float  # largest finite number
    bits: int

    def round(self, x: float) -> float:
        """The nearest value of this precision, as a Python float."""
        return x if self.bits == 64 else _round_float32(x)

    def represents(self, x: float) -> bool:
        """Whether the precision holds the double x to its own precision: x is non-finite,
        zero, one of its values, or of a magnitude in [tiny, max] (what the vector build
        puts out of range otherwise)."""
        if not math.isfinite(x) or x == 0 or self.round(x) == x:
            return True
        return self.tiny <= abs(x) <= self.max


FLOAT64 = Precision("float64", 2.0**-52, 2.0**-1022, 1.7976931348623157e308, 64)
FLOAT32 = Precision("float32", 2.0**-23, 2.0**-126, 3.4028234663852886e38, 32)
PRECISIONS = {p.name: p for p in (FLOAT64, FLOAT32)}


def precision_of(doc) -> Precision:
    """The precision a vector document is for (its header; float64 if absent)."""
    name = doc.get("precision", "float64")
    if name not in PRECISIONS:
        raise ValueError(f"vectors for {doc.get('op')!r}: unknown precision {name!r}")
    return PRECISIONS[name]


def category(tags) -> str:
    """ordinary (finite, unit or near-unit inputs), non-unit (non-unit quaternions,
    matrices that are not rotations) or bad-input (NaN, inf, zero, subnormal, huge)."""
    if "bad-input" in tags:
        return "bad-input"
    if "non-unit" in tags or "non-rotation" in tags:
        return "non-unit"
    return "ordinary"


def _class(x: float) -> str:
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "+inf" if x > 0 else "-inf"
    return "finite"


def error_eps(got, expected, scale: float, precision: Precision = FLOAT64) -> float:
    """Rule 2: the error of one block, in eps of ``precision``."""
    if len(got) != len(expected):
        raise ValueError(f"length mismatch: got {len(got)} values, expected {len(expected)}")
    if not scale >= precision.tiny:
        scale = precision.tiny
    worst = 0.0
    for g, e in zip(got, expected):
        if g is None:
            continue
        if g is NONFINITE:
            if math.isfinite(e):
                return math.inf
            continue
        cg, ce = _class(g), _class(e)
        if cg != "finite" or ce != "finite":
            if cg != ce:
                return math.inf
            continue
        d = abs(g - e)
        err = abs(g / 2 - e / 2) / scale / precision.eps * 2 if math.isinf(d) else d / scale / precision.eps
        if err > worst:
            worst = err
    return worst


def out_of_range(case, covers: str = "full") -> str | None:
    """Rule 1: why the case is out of range for the implementation, or None."""
    if OUT_OF_RANGE_TAG in case["tags"]:
        return case.get("out_of_range", f"tagged {OUT_OF_RANGE_TAG}")
    if covers == "ordinary" and FULL_RANGE_TAG in case["tags"]:
        return f"tagged {FULL_RANGE_TAG}: the implementation covers the ordinary range only"
    return None


@dataclass
class CaseVerdict:
    """One case judged: ``status`` pass / fail / out-of-range."""

    case: str
    tags: list
    category: str
    status: str
    inputs: dict = field(default_factory=dict)
    value_error: float | None = None
    jacobian_errors: dict = field(default_factory=dict)  # d_<arg> -> error
    jacobians: str = "not provided"  # checked / not checked (vectors) / not provided
    what: str = ""  # the worst failing check: "value", "d_<arg>" or "error" (refused)
    error: float = 0.0  # its error (the largest of the failing checks)
    expected: list = field(default_factory=list)  # of that check
    got: object = None  # of that check (a list, or the refusal message)
    reason: str = ""  # why out of range

    @property
    def passed(self) -> bool:
        return self.status == "pass"


def refused(case, message: str) -> CaseVerdict:
    """The implementation refused the case (raised, or answered an error): a failure."""
    exp = [decode(x) for vals in case["expected"].values() for x in vals]
    v = CaseVerdict(case["id"], list(case["tags"]), category(case["tags"]), "fail", decoded_inputs(case))
    v.what, v.error, v.expected, v.got = "error", math.inf, exp, f"error: {message}"
    return v


def judge_case(doc, case, outputs, jacobians=None, covers: str = "full") -> CaseVerdict:
    """Judge one case of ``doc`` (a vector document): ``outputs`` {name: flat list of
    floats} (every output of the op), ``jacobians`` {d_<arg>: flat list of floats, None or
    NONFINITE entries} (any subset; None or {} for none)."""
    tol = doc["tolerance_eps"]
    precision = precision_of(doc)
    v = CaseVerdict(case["id"], list(case["tags"]), category(case["tags"]), "pass", decoded_inputs(case))
    reason = out_of_range(case, covers)
    if reason is not None:
        v.status, v.reason = "out-of-range", reason
        return v
    exp = [decode(x) for o in doc["outputs"] for x in case["expected"][o["name"]]]
    got = [g for o in doc["outputs"] for g in outputs[o["name"]]]
    v.value_error = error_eps(got, exp, decode(case["scales"]["value"]), precision)
    checks = [("value", v.value_error, exp, got)]
    if jacobians:
        if case["jacobians"] is None:
            v.jacobians = "not checked"
        else:
            v.jacobians = "checked"
            for j in doc["jacobians"]:
                key = j["name"]
                if jacobians.get(key) is None:
                    continue
                exp_j = [decode(x) for x in case["jacobians"][key]]
                err = error_eps(jacobians[key], exp_j, decode(case["scales"][key]), precision)
                v.jacobian_errors[key] = err
                checks.append((key, err, exp_j, list(jacobians[key])))
    failing = [c for c in checks if not c[1] <= tol]
    if failing:
        worst = max(failing, key=lambda c: c[1] if not math.isnan(c[1]) else math.inf)
        v.status = "fail"
        v.what, v.error, v.expected, v.got = worst[0], worst[1], worst[2], worst[3]
    return v
