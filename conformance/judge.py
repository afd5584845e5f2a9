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

For another library (``python -m conformance.verify``) two things more, never for
quatspec's own targets, whose contract is the spec itself:

4. Within its contract (conformance.contract.Terms): a case outside it is not judged
   ("outside-contract"); the value is compared with every equivalent form of the expected
   one the contract allows (q ~ -q, axis-angle and rotation-vector forms, ties), the
   closest counting, at that form's own scale; Jacobians in the library's frame.
5. How far beyond rounding a failure is (``excess``): its error over the tolerance plus the
   case's condition number (:func:`condition_numbers`, from the vectors' exact Jacobians),
   or, for an output that is unit for unit inputs, the error of its norm.  An ordinary case
   more than DEFECT_FACTOR times beyond is a defect (conformance.runner.OpResult.defect).
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass, field

from .shapes import flat, size
from .vector_io import decode, decoded_inputs

FULL_RANGE_TAG = "full-range"
OUT_OF_RANGE_TAG = "out-of-range"
COVERS = ("full", "ordinary")
CATEGORIES = ("ordinary", "non-unit", "bad-input")
# A DEFECT: an ordinary case whose error is more than this many times what rounding
# explains, i.e. the op's tolerance plus the case's condition number (excess() below).  The
# margin is wide: 9.4e4 eps at 1e-3 rad (a cut-off series) is 1e4 times it, a library with
# the usual few-ulp formulas stays far below it.
DEFECT_FACTOR = 1e3
OUTSIDE_CONTRACT = "outside-contract"
# output kinds (the vector header's "represents") that are unit quaternions for unit inputs
ROTATION_KINDS = ("rotation", "unit-quaternion")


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
    """One case judged: ``status`` pass / fail / out-of-range / outside-contract."""

    case: str
    tags: list
    category: str
    status: str
    inputs: dict = field(default_factory=dict)
    value_error: float | None = None
    jacobian_errors: dict = field(default_factory=dict)  # d_<arg> -> error
    jacobians: str = "not provided"  # checked / not checked (vectors) / not provided / not compared (form)
    what: str = ""  # the worst failing check: "value", "d_<arg>" or "error" (refused)
    error: float = 0.0  # its error (the largest of the failing checks)
    expected: list = field(default_factory=list)  # of that check
    got: object = None  # of that check (a list, or the refusal message)
    reason: str = ""  # why out of range, or outside the contract
    form: int = 0  # which equivalent form of the expected values matched (0: as the vectors state it)
    # how far beyond rounding a failure is (conformance.judge.excess): the error divided by
    # what rounding of the inputs explains; None where that cannot be told
    excess: float | None = None
    conditioning: float | None = None  # the case's condition number (eps of error per eps of input rounding)
    judged_by: str = ""  # how excess was found: "conditioning" or "unit norm"

    @property
    def passed(self) -> bool:
        return self.status == "pass"


def refused(case, message: str) -> CaseVerdict:
    """The implementation refused the case (raised, or answered an error): a failure."""
    exp = [decode(x) for vals in case["expected"].values() for x in vals]
    v = CaseVerdict(case["id"], list(case["tags"]), category(case["tags"]), "fail", decoded_inputs(case))
    v.what, v.error, v.expected, v.got = "error", math.inf, exp, f"error: {message}"
    return v


def _flat_expected(doc, form) -> list:
    """The outputs of one form concatenated; None entries (an axis left free) stay None."""
    out = []
    for o in doc["outputs"]:
        vals = form[o["name"]]
        out += [None] * size(o["shape"]) if vals is None else list(vals)
    return out


def _masked_error(got, exp, scale, precision) -> float:
    """error_eps over the entries the form states (None: not compared)."""
    keep = [i for i, e in enumerate(exp) if e is not None]
    return error_eps([got[i] for i in keep], [exp[i] for i in keep], scale, precision)


def condition_numbers(doc, case) -> list | None:
    """Per output entry i, sum over inputs j of |d out_i / d in_j| |in_j| / scale: the error
    (in eps of the case's scale, per eps of relative rounding of every input component)
    that rounding of the inputs alone produces, to first order.  From the vectors' exact
    Jacobians; None where the case has none (near-singular cases) or they are not finite."""
    jac = case.get("jacobians")
    if jac is None:
        return None
    scale = decode(case["scales"]["value"])
    if not (math.isfinite(scale) and scale > 0):
        return None
    n_out = sum(size(o["shape"]) for o in doc["outputs"])
    cond = [0.0] * n_out
    for a in doc["inputs"]:
        block = jac.get(f"d_{a['name']}")
        x = case["inputs"][a["name"]]
        x = [decode(v) for v in flat(x)]
        if block is None:
            return None
        vals = [decode(v) for v in block]
        if not all(math.isfinite(v) for v in vals) or not all(math.isfinite(v) for v in x):
            return None
        n_in = len(x)
        if len(vals) != n_out * n_in:  # tangent-space columns: not the inputs' components
            return None
        for i in range(n_out):
            cond[i] += math.fsum(abs(vals[i * n_in + j]) * abs(x[j]) for j in range(n_in)) / scale
    return cond


def excess(got, exp, tol, precision, cond, scale) -> float:
    """How many times a value error exceeds what rounding explains: the largest over the
    entries of |got - expected| / (scale eps) / (tol + condition number of that entry),
    tol at least 1.  Well above DEFECT_FACTOR no rounding of the inputs (each component
    moved by its own ulp) nor of the computation (tol) gives it."""
    scale = scale if scale >= precision.tiny else precision.tiny
    worst = 0.0
    for i, (g, e) in enumerate(zip(got, exp)):
        if e is None:
            continue
        err = error_eps([g], [e], scale, precision)
        if err == 0:
            continue
        r = err / (max(tol, 1) + cond[i])
        if not r <= worst:
            worst = r if not math.isnan(r) else math.inf
    return worst


def _norm_excess(doc, got, exp, tol, precision) -> float | None:
    """For outputs that are unit quaternions (or a unit axis) whenever the inputs are unit:
    | |got| - |expected| | in eps, over tol + 1.  The output's norm does not depend on how
    ill-conditioned its direction is, so no rounding explains a zero or non-unit answer
    (slerp(q, -q, 1/2) = 0)."""
    worst, i, any_unit = 0.0, 0, False
    for o in doc["outputs"]:
        n = size(o["shape"])
        kind = o.get("represents")
        if kind in ROTATION_KINDS or (kind == "axis-angle" and n == 3):
            g, e = got[i : i + n], exp[i : i + n]
            if all(x is not None for x in e) and all(math.isfinite(x) for x in e):
                any_unit = True
                if not all(math.isfinite(x) for x in g):
                    return math.inf
                dn = abs(math.sqrt(math.fsum(x * x for x in g)) - math.sqrt(math.fsum(x * x for x in e)))
                worst = max(worst, dn / precision.eps / (max(tol, 1) + 1))
        i += n
    return worst if any_unit else None


def unit_quaternions(args) -> bool:
    """Every quaternion among ``args`` ((shape, flat values) pairs) finite and unit to
    rounding (| |q|^2 - 1 | <= 1e-12); the other arguments may be anything.  The vector build
    keeps a tangent function's cases to these (conformance.cases); the judge trusts a unit
    output's norm on them."""
    for shape, q in args:
        if tuple(shape) == (4,):
            if not all(math.isfinite(c) for c in q) or abs(math.fsum(c * c for c in q) - 1) > 1e-12:
                return False
    return True


def _unit_inputs(doc, case) -> bool:
    return unit_quaternions((a["shape"], [decode(x) for x in flat(case["inputs"][a["name"]])]) for a in doc["inputs"])


def judge_case(doc, case, outputs, jacobians=None, covers: str = "full", terms=None) -> CaseVerdict:
    """Judge one case of ``doc`` (a vector document): ``outputs`` {name: flat list of
    floats} (every output of the op), ``jacobians`` {d_<arg>: flat list of floats, None or
    NONFINITE entries} (any subset; None or {} for none).  ``terms``
    (conformance.contract.Terms): the library's contract for the op: cases outside it are
    not judged ("outside-contract"), equivalent forms of the answer are equal, Jacobians are
    compared in its frame; None: quatspec's own contract (every case as it stands)."""
    tol = doc["tolerance_eps"]
    precision = precision_of(doc)
    v = CaseVerdict(case["id"], list(case["tags"]), category(case["tags"]), "pass", decoded_inputs(case))
    reason = out_of_range(case, covers)
    if reason is not None:
        v.status, v.reason = "out-of-range", reason
        return v
    if terms is not None:
        why = terms.outside(doc, case)
        if why is not None:
            v.status, v.reason = OUTSIDE_CONTRACT, why
            return v
    stated = {o["name"]: [decode(x) for x in case["expected"][o["name"]]] for o in doc["outputs"]}
    got = [g for o in doc["outputs"] for g in outputs[o["name"]]]
    scale = decode(case["scales"]["value"])
    answer = {o["name"]: list(outputs[o["name"]]) for o in doc["outputs"]}
    forms = [(stated, 1)] if terms is None else terms.equivalents(doc, case, stated, tol, answer)
    scales = [scale if s is not None else _form_scale(scale, _flat_expected(doc, f)) for f, s in forms]
    errors = [_masked_error(got, _flat_expected(doc, f), sc, precision) for (f, _), sc in zip(forms, scales)]
    best = min(range(len(forms)), key=lambda k: (errors[k] if not math.isnan(errors[k]) else math.inf, k))
    form, sign = forms[best]
    exp = _flat_expected(doc, form)
    v.value_error, v.form = errors[best], best
    checks = [("value", v.value_error, exp, got)]
    if jacobians:
        if case["jacobians"] is None:
            v.jacobians = "not checked"
        elif sign is None or (terms is not None and "tie" in case["tags"]):
            # the answer matched a form the Jacobians are not mapped to, or sits on a tie of a
            # convention, where each side of it has its own derivative
            v.jacobians = "not compared"
        else:
            v.jacobians = "checked"
            view = terms.jacobian_view(doc, case, form) if terms is not None else None
            for j in doc["jacobians"]:
                key = j["name"]
                if jacobians.get(key) is None:
                    continue
                exp_j = [decode(x) for x in case["jacobians"][key]]
                if sign < 0:  # the answer matched -y: its derivative is -dy (in a tangent frame too)
                    exp_j = [-x for x in exp_j]
                if view is not None:
                    exp_j = view.expected(key, exp_j)
                    if exp_j is None:
                        continue
                if len(exp_j) != len(jacobians[key]):
                    raise ValueError(f"{key}: {len(jacobians[key])} values, the library's frame has {len(exp_j)}")
                got_j = view.got(key, list(jacobians[key])) if view is not None else list(jacobians[key])
                err = error_eps(got_j, exp_j, decode(case["scales"][key]), precision)
                v.jacobian_errors[key] = err
                checks.append((key, err, exp_j, got_j))
    failing = [c for c in checks if not c[1] <= tol]
    if failing:
        worst = max(failing, key=lambda c: c[1] if not math.isnan(c[1]) else math.inf)
        v.status = "fail"
        v.what, v.error, v.expected, v.got = worst[0], worst[1], worst[2], worst[3]
        _measure_excess(v, doc, case, got, exp, tol, precision, scales[best])
    return v


def _form_scale(stated: float, values: list) -> float:
    """The scale of an equivalent form that is not a sign flip (r - 2 pi r/|r|, 2 pi - angle):
    its own largest entry where that exceeds the stated scale; errors of that form are
    measured against the value it has (the stated scale may be 1e-10 where the form is 2 pi)."""
    finite = [abs(x) for x in values if x is not None and math.isfinite(x)]
    return max([stated] + finite) if math.isfinite(stated) else stated


def _measure_excess(v, doc, case, got, exp, tol, precision, scale):
    """v.excess: how far beyond rounding the failure is, and how that was told (``scale``:
    the matched form's; the condition numbers are relative to the stated scale)."""
    cond = condition_numbers(doc, case)
    stated = decode(case["scales"]["value"])
    if cond is not None and scale > stated > 0:
        cond = [c * stated / scale for c in cond]
    if cond is not None:
        v.conditioning = max(cond) if cond else 0.0
        if v.what == "value":
            v.excess, v.judged_by = excess(got, exp, tol, precision, cond, scale), "conditioning"
        else:  # a Jacobian: its own error over tol + the value's condition number (no second derivatives here)
            v.excess, v.judged_by = v.error / (max(tol, 1) + v.conditioning), "conditioning"
    if v.what == "value" and _unit_inputs(doc, case):
        n = _norm_excess(doc, got, exp, tol, precision)
        if n is not None and (v.excess is None or n > v.excess):
            v.excess, v.judged_by = n, "unit norm"
