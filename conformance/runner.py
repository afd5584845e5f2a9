"""Check one implementation against the vector set, one operation at a time.

``check_op(impl, name)`` sends every case of the op in the vector set of a precision
(float64: conformance/vectors/, float32: conformance/vectors/float32/) to an
:class:`conformance.implementation.Implementation`, judges each answer with
conformance.judge and returns an :class:`OpResult`: counts and worst errors in total and
per category (ordinary / non-unit / bad-input), every failing case, and the cases out of
range for the precision or the implementation's declared range (never sent).  The generated targets'
report, ``python -m conformance.verify`` and the tests all use it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from . import judge
from .errors import MalformedAnswer
from .implementation import Answer, as_floats
from .shapes import size
from .vector_io import VECTOR_DIR, decoded_inputs, load, vector_dir


@dataclass
class Tally:
    """Counts and worst errors (eps) of a set of cases."""

    total: int = 0
    passed: int = 0
    failed: int = 0
    out_of_range: int = 0
    jacobians_not_checked: int = 0
    worst_value: float | None = None
    worst_jacobian: float | None = None

    def add(self, v: judge.CaseVerdict):
        self.total += 1
        if v.status == "out-of-range":
            self.out_of_range += 1
            return
        self.passed += v.passed
        self.failed += not v.passed
        self.jacobians_not_checked += v.jacobians == "not checked"
        err = math.inf if v.what == "error" else v.value_error
        if err is not None:
            self.worst_value = _worse(self.worst_value, err)
        for e in v.jacobian_errors.values():
            self.worst_jacobian = _worse(self.worst_jacobian, e)


def _worse(a, b):
    if a is None:
        return b
    if math.isnan(b):
        return math.inf if not math.isnan(a) else a
    return max(a, b)


@dataclass
class OpResult:
    op: str
    tolerance_eps: float
    precision: str = "float64"
    provided: bool = True
    all: Tally = field(default_factory=Tally)
    by_category: dict = field(default_factory=lambda: {c: Tally() for c in judge.CATEGORIES})
    jacobians_provided: bool = False
    failures: list = field(default_factory=list)  # CaseVerdict of every failing case, in file order
    out_of_range: list = field(default_factory=list)  # CaseVerdict of every case out of range

    @property
    def total(self):
        return self.all.total

    @property
    def passed(self):
        return self.all.passed

    @property
    def worst_value(self):
        return self.all.worst_value

    @property
    def worst_jacobian(self):
        return self.all.worst_jacobian

    @property
    def jacobians_not_checked(self):
        return self.all.jacobians_not_checked

    @property
    def ok(self) -> bool:
        """Provided and no case fails (out-of-range cases neither pass nor fail)."""
        return self.provided and self.all.failed == 0

    @property
    def status(self) -> str:
        return "not provided" if not self.provided else ("pass" if self.ok else "fail")

    def worst_failures(self, n=None) -> list:
        """The failing cases: ordinary ones first, then non-unit, then bad-input, each
        largest error first (so an ordinary defect is never hidden behind infinities)."""
        order = {c: i for i, c in enumerate(judge.CATEGORIES)}
        key = lambda v: (order[v.category], -(math.inf if math.isnan(v.error) else v.error))
        return sorted(self.failures, key=key)[:n]

    def defect(self) -> judge.CaseVerdict | None:
        """The worst failing ordinary case whose answer is far beyond rounding (more than
        judge.DEFECT_FACTOR times the tolerance off), else None.  A refused case (an
        error answer) is a failure, not a defect: the implementation said it does not
        compute it."""
        bound = judge.DEFECT_FACTOR * max(self.tolerance_eps, 1)
        bad = [
            v for v in self.worst_failures() if v.category == "ordinary" and v.what != "error" and not v.error <= bound
        ]
        return bad[0] if bad else None


def _validated(doc, answer, where, jacobians):
    """(outputs, jacobians) of an answer, checked against the op's shapes."""
    if not isinstance(answer, Answer):
        raise MalformedAnswer(f"{where}: the adapter's result is not an Answer")
    if not isinstance(answer.outputs, dict):
        raise MalformedAnswer(f"{where}: outputs is not an object")
    outs = {}
    for o in doc["outputs"]:
        if o["name"] not in answer.outputs:
            raise MalformedAnswer(f"{where}: output {o['name']!r} missing")
        outs[o["name"]] = as_floats(answer.outputs[o["name"]], where, f"output {o['name']!r}", size(o["shape"]))
    jacs = {}
    if jacobians:
        if not isinstance(answer.jacobians or {}, dict):
            raise MalformedAnswer(f"{where}: jacobians is not an object")
        for j in doc["jacobians"]:
            block = (answer.jacobians or {}).get(j["name"])
            if block is not None:
                jacs[j["name"]] = as_floats(
                    block, where, f"jacobian {j['name']!r}", size(j["shape"]), unstated=(None, judge.NONFINITE)
                )
    return outs, jacs


def check_doc(
    impl, doc: dict, covers: str = "full", with_jacobians: bool = True, select: Callable | None = None
) -> OpResult:
    """Judge ``impl`` on the cases of vector document ``doc`` (those ``select(case)``
    keeps, default all) at the document's precision."""
    cases = [c for c in doc["cases"] if select is None or select(c)]
    res = OpResult(doc["op"], doc["tolerance_eps"], judge.precision_of(doc).name)
    verdicts: list = [None] * len(cases)
    sent = []
    for i, c in enumerate(cases):
        reason = judge.out_of_range(c, covers)
        if reason is None:
            sent.append(i)
        else:
            cat = judge.category(c["tags"])
            verdicts[i] = judge.CaseVerdict(
                c["id"], list(c["tags"]), cat, "out-of-range", decoded_inputs(c), reason=reason
            )
    asked = {**doc, "cases": [cases[i] for i in sent]}  # the document of exactly the cases asked
    answers = impl.run(asked, [decoded_inputs(c) for c in asked["cases"]], with_jacobians) if sent else []
    if answers is None:
        res.provided = False
        return res
    answers = list(answers)
    if len(answers) != len(sent):
        raise MalformedAnswer(f"{impl.name}: {doc['op']}: answered {len(answers)} cases, {len(sent)} were asked")
    for i, answer in zip(sent, answers):
        c = cases[i]
        where = f"{impl.name}: {doc['op']}, case {c['id']!r}"
        if isinstance(answer, Answer) and answer.error is not None:
            verdicts[i] = judge.refused(c, answer.error)
            continue
        outs, jacs = _validated(doc, answer, where, with_jacobians)
        res.jacobians_provided |= bool(jacs)
        verdicts[i] = judge.judge_case(doc, c, outs, jacs, covers)
    for v in verdicts:
        res.all.add(v)
        res.by_category[v.category].add(v)
        if v.status == "fail":
            res.failures.append(v)
        elif v.status == "out-of-range":
            res.out_of_range.append(v)
    return res


def check_op(
    impl, name: str, directory=VECTOR_DIR, validate: bool = False, precision: judge.Precision = judge.FLOAT64, **kw
) -> OpResult:
    """check_doc on the vectors of operation ``name`` at ``precision`` (the set for it
    under ``directory``, the float64 set's directory)."""
    return check_doc(impl, load(name, vector_dir(directory, precision), validate), **kw)
