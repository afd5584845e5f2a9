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
    outside_contract: int = 0
    jacobians_not_checked: int = 0
    worst_value: float | None = None
    worst_jacobian: float | None = None

    def add(self, v: judge.CaseVerdict):
        self.total += 1
        if v.status == "out-of-range":
            self.out_of_range += 1
            return
        if v.status == judge.OUTSIDE_CONTRACT:
            self.outside_contract += 1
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
    outside_contract: list = field(default_factory=list)  # CaseVerdict of every case outside the contract
    contract: str = ""  # the library's terms for this op that differ from quatspec's (a sentence)
    diagnosis: str | None = None  # the convention difference its failures match (conformance.diagnose)

    @property
    def judged(self) -> int:
        """Cases judged: neither out of range nor outside the contract."""
        return self.all.total - self.all.out_of_range - self.all.outside_contract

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
    def no_case(self) -> bool:
        """Provided, but no case was judged (a tag filter or the contract left none): no
        verdict, never a pass."""
        return self.provided and self.judged == 0

    @property
    def status(self) -> str:
        if not self.provided:
            return "not provided"
        if self.no_case:
            return "no case"
        return "pass" if self.ok else "fail"

    def worst_failures(self, n=None) -> list:
        """The failing cases: ordinary ones first, then non-unit, then bad-input, each
        largest error first (so an ordinary defect is never hidden behind infinities)."""
        order = {c: i for i, c in enumerate(judge.CATEGORIES)}
        key = lambda v: (order[v.category], -(math.inf if math.isnan(v.error) else v.error))
        return sorted(self.failures, key=key)[:n]

    def defect(self) -> judge.CaseVerdict | None:
        """The failing ordinary case furthest beyond rounding, if one is more than
        judge.DEFECT_FACTOR times what rounding explains (its ``excess``: the error over the
        tolerance plus the case's condition number, or the error of a unit output's norm),
        else None.  A case whose excess cannot be told (no Jacobian in the vectors, near a
        singular set) is never called a defect; nor is a refused case (an error answer):
        the implementation said it does not compute it."""
        bad = [
            v
            for v in self.failures
            if v.category == "ordinary"
            and v.what != "error"
            and v.excess is not None
            and v.excess > judge.DEFECT_FACTOR
        ]
        return max(bad, key=lambda v: v.excess) if bad else None

    def explained(self) -> list:
        """The failing ordinary cases within what rounding explains (excess known and at most
        judge.DEFECT_FACTOR): ill-conditioned cases, not defects."""
        return [
            v
            for v in self.failures
            if v.category == "ordinary" and v.excess is not None and v.excess <= judge.DEFECT_FACTOR
        ]


def _validated(doc, answer, where, jacobians, terms=None):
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
                n = size(j["shape"]) if terms is None else terms.jacobian_size(doc, j["name"])
                jacs[j["name"]] = as_floats(
                    block, where, f"jacobian {j['name']!r}", n, unstated=(None, judge.NONFINITE)
                )
    return outs, jacs


def check_doc(
    impl,
    doc: dict,
    covers: str = "full",
    with_jacobians: bool = True,
    select: Callable | None = None,
    contract=None,
) -> OpResult:
    """Judge ``impl`` on the cases of vector document ``doc`` (those ``select(case)``
    keeps, default all) at the document's precision, within ``contract``
    (conformance.contract.Contract: the library's documented terms; None: quatspec's own).
    Cases out of range or outside the contract are never sent."""
    cases = [c for c in doc["cases"] if select is None or select(c)]
    res = OpResult(doc["op"], doc["tolerance_eps"], judge.precision_of(doc).name)
    terms = contract.terms(doc["op"]) if contract is not None else None
    if terms is not None and not terms.literal:
        from .contract import Contract

        res.contract = Contract(terms).describe()
    verdicts: list = [None] * len(cases)
    sent = []
    for i, c in enumerate(cases):
        reason, status = judge.out_of_range(c, covers), "out-of-range"
        if reason is None and terms is not None:
            reason, status = terms.outside(doc, c), judge.OUTSIDE_CONTRACT
        if reason is None:
            sent.append(i)
        else:
            cat = judge.category(c["tags"])
            verdicts[i] = judge.CaseVerdict(c["id"], list(c["tags"]), cat, status, decoded_inputs(c), reason=reason)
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
        outs, jacs = _validated(doc, answer, where, with_jacobians, terms)
        res.jacobians_provided |= bool(jacs)
        verdicts[i] = judge.judge_case(doc, c, outs, jacs, covers, terms)
    for v in verdicts:
        res.all.add(v)
        res.by_category[v.category].add(v)
        if v.status == "fail":
            res.failures.append(v)
        elif v.status == "out-of-range":
            res.out_of_range.append(v)
        elif v.status == judge.OUTSIDE_CONTRACT:
            res.outside_contract.append(v)
    return res


def check_op(
    impl, name: str, directory=VECTOR_DIR, validate: bool = False, precision: judge.Precision = judge.FLOAT64, **kw
) -> OpResult:
    """check_doc on the vectors of operation ``name`` at ``precision`` (the set for it
    under ``directory``, the float64 set's directory)."""
    return check_doc(impl, load(name, vector_dir(directory, precision), validate), **kw)
