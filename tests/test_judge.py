"""conformance.judge, the one rule every checker uses (runner.c mirrors it), on synthetic
data: block errors, non-finite classes, unstated entries, out-of-range cases (tag and
declared range), categories, defects, float32 documents, refused cases."""

import math

import pytest

from conformance import judge
from conformance.implementation import Answer
from conformance.runner import check_doc

EPS = 2.0**-52


def doc(tol=4.0, precision="float64", cases=()):
    return {
        "op": "toy",
        "precision": precision,
        "tolerance_eps": tol,
        "inputs": [{"name": "x", "shape": [2]}],
        "outputs": [{"name": "out", "shape": [2]}],
        "jacobians": [{"name": "d_x", "shape": [2, 2]}],
        "cases": list(cases),
    }


def case(cid="c", tags=(), expected=(1.0, 0.5), jac=(1.0, 0.0, 0.0, 1.0), scale=1.0):
    return {
        "id": cid,
        "tags": list(tags),
        "inputs": {"x": [1.0, 0.5]},
        "expected": {"out": [judge_encode(e) for e in expected]},
        "jacobians": None if jac is None else {"d_x": list(jac)},
        "scales": {"value": scale, "d_x": 1.0},
    }


def judge_encode(x):
    return x if math.isfinite(x) else ("nan" if math.isnan(x) else ("inf" if x > 0 else "-inf"))


def test_error_is_max_abs_difference_over_scale_in_eps():
    assert judge.error_eps([1.0 + 4 * EPS, 0.5], [1.0, 0.5], 1.0) == 4.0
    assert judge.error_eps([1.0, 0.5 + 2 * EPS], [1.0, 0.5], 2.0) == 1.0
    assert judge.error_eps([2e-320], [0.0], 0.0) == pytest.approx(2e-320 / 2.0**-1022 / EPS)  # scale >= tiny


def test_nonfinite_values_must_match_in_class():
    assert judge.error_eps([math.nan, 1.0], [math.nan, 1.0], 1.0) == 0.0
    assert judge.error_eps([math.inf], [math.nan], 1.0) == math.inf
    assert judge.error_eps([-math.inf], [math.inf], 1.0) == math.inf
    assert judge.error_eps([1e308], [math.inf], 1.0) == math.inf
    assert judge.error_eps([1.7e308], [-1.7e308], 1.0) > 1e300  # the difference overflows: halves


def test_unstated_and_nonfinite_only_entries_are_the_implementations_declarations():
    assert judge.error_eps([None, 1.0], [5.0, 1.0], 1.0) == 0.0  # not compared
    assert judge.error_eps([judge.NONFINITE], [math.nan], 1.0) == 0.0
    assert judge.error_eps([judge.NONFINITE], [-math.inf], 1.0) == 0.0
    assert judge.error_eps([judge.NONFINITE], [0.0], 1.0) == math.inf  # a finite expected value


def test_case_passes_within_tolerance_and_fails_beyond():
    d = doc()
    ok = judge.judge_case(d, case(), {"out": [1.0 + 4 * EPS, 0.5]}, {"d_x": [1.0, 0.0, 0.0, 1.0]})
    assert ok.passed and ok.value_error == 4.0 and ok.jacobians == "checked"
    bad = judge.judge_case(d, case(), {"out": [1.0, 0.5]}, {"d_x": [1.0, 0.0, 0.0, 1.0 + 5 * EPS]})
    assert bad.status == "fail" and bad.what == "d_x" and bad.error == 5.0
    nan = judge.judge_case(d, case(), {"out": [math.nan, 0.5]})
    assert nan.status == "fail" and nan.error == math.inf


def test_unchecked_jacobians_are_counted_not_passed():
    v = judge.judge_case(doc(), case(jac=None), {"out": [1.0, 0.5]}, {"d_x": [9.0] * 4})
    assert v.passed and v.jacobians == "not checked" and v.jacobian_errors == {}


def test_out_of_range_by_tag_and_by_declared_range():
    oor = case(tags=[judge.OUT_OF_RANGE_TAG])
    oor["out_of_range"] = "input x has 1e-310, not representable in float32"
    v = judge.judge_case(doc(), oor, {"out": [99.0, 99.0]})
    assert v.status == "out-of-range" and "1e-310" in v.reason
    full = case(tags=[judge.FULL_RANGE_TAG])
    assert judge.judge_case(doc(), full, {"out": [99.0, 99.0]}, covers="full").status == "fail"
    assert judge.judge_case(doc(), full, {"out": [99.0, 99.0]}, covers="ordinary").status == "out-of-range"


class Echo:
    """A synthetic implementation: the expected values, perturbed by rel * eps, rounded by
    ``rounding`` (e.g. to float32)."""

    name = "echo"
    conventions: dict = {}
    notes: dict = {}

    def __init__(self, rel=0.0, rounding=float):
        self.rel, self.rounding = rel, rounding
        self.asked: list = []

    def run(self, d, inputs, jacobians):
        self.asked += [c["id"] for c in d["cases"]]
        out = []
        for c in d["cases"]:
            e = [float(x) for x in c["expected"]["out"]]
            out.append(Answer({"out": [self.rounding(x * (1 + self.rel * EPS)) for x in e]}))
        return out

    def close(self):
        pass


def test_runner_never_sends_out_of_range_cases_and_counts_them_apart():
    cs = [case("a"), case("b", tags=[judge.FULL_RANGE_TAG]), case("c", tags=["bad-input", judge.OUT_OF_RANGE_TAG])]
    impl = Echo()
    r = check_doc(impl, doc(cases=cs), covers="ordinary")
    assert impl.asked == ["a"] and r.passed == 1 and r.all.out_of_range == 2 and r.ok
    assert r.by_category["bad-input"].out_of_range == 1
    impl = Echo()
    r = check_doc(impl, doc(cases=cs), covers="full")
    assert impl.asked == ["a", "b"] and r.passed == 2 and r.all.out_of_range == 1


def test_float32_documents_are_judged_in_float_eps():
    """A float32-rounding implementation fails a float64 document by ~1e8 eps and passes
    the float32 one (within one float eps); a perturbation of 3 float eps fails tolerance 2."""
    x = 1.0 / 3.0
    f32 = judge.FLOAT32.round
    d64 = doc(tol=2.0, cases=[case(expected=(x, 0.5), jac=None)])
    d32 = doc(tol=2.0, precision="float32", cases=[case(expected=(x, 0.5), jac=None)])
    r64 = check_doc(Echo(rounding=f32), d64)
    r32 = check_doc(Echo(rounding=f32), d32)
    assert not r64.ok and r64.worst_value > 1e6
    assert r32.ok and r32.worst_value <= 0.5
    d32_one = doc(tol=2.0, precision="float32", cases=[case(expected=(1.0, 0.5), jac=None)])
    worse = check_doc(Echo(rel=3 * 2.0**29, rounding=float), d32_one)  # 3 float eps = 3 * 2^29 double eps
    assert not worse.ok and worse.worst_value == pytest.approx(3.0, rel=1e-6)


def test_categories_and_defects():
    assert judge.category(["random"]) == "ordinary"
    assert judge.category(["non-unit", "small-angle"]) == "non-unit"
    assert judge.category(["matrix", "non-rotation"]) == "non-unit"
    assert judge.category(["bad-input", "zero"]) == "bad-input"
    cs = [case("o"), case("b", tags=["bad-input", "zero"])]
    far = check_doc(Echo(rel=1e8), doc(cases=cs))  # 1e8 eps on ordinary cases: a defect
    assert far.defect() is not None and far.defect().case == "o"
    near = check_doc(Echo(rel=10), doc(cases=cs))  # 10 eps: fails, not a defect
    assert not near.ok and near.defect() is None
    assert near.by_category["ordinary"].failed == 1 and near.by_category["bad-input"].failed == 1


def test_refused_cases_fail_with_their_message():
    class Refuses(Echo):
        def run(self, d, inputs, jacobians):
            return [Answer(error="no") for _ in d["cases"]]

    r = check_doc(Refuses(), doc(cases=[case()]))
    assert not r.ok and r.failures[0].what == "error" and r.failures[0].got == "error: no"


def test_float32_rounding_and_representability():
    p = judge.FLOAT32
    assert p.round(0.1) != 0.1 and p.round(p.round(0.1)) == p.round(0.1)
    assert p.round(1e39) == math.inf and p.round(-1e39) == -math.inf
    assert p.represents(0.1) and p.represents(2.0**-140) and p.represents(math.nan)
    assert not p.represents(1e-310) and not p.represents(1e300) and not p.represents(1e-40)
    assert all(judge.FLOAT64.represents(x) for x in (5e-324, 1e300, 0.1))
