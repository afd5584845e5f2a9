"""conformance.contract and the judging within a contract (conformance.judge): cases
outside a library's documented contract are not judged, equivalent answers are equal, the
change of Jacobian frame is exact, and a DEFECT needs an error far beyond what rounding of
the inputs explains (the case's condition number from the vectors' Jacobians)."""

import math

import pytest

from conformance import contract, judge
from conformance.errors import VerifyError
from conformance.runner import check_doc

QUAT_OUT = {"name": "out", "shape": [4], "represents": "rotation"}


def doc(outputs=(QUAT_OUT,), inputs=({"name": "q", "shape": [4]},), jac=True, tol=4.0, cases=()):
    return {
        "op": "toy",
        "precision": "float64",
        "tolerance_eps": tol,
        "inputs": list(inputs),
        "outputs": list(outputs),
        "jacobians": [{"name": f"d_{a['name']}", "shape": [4, 4]} for a in inputs] if jac else [],
        "cases": list(cases),
    }


def case(cid="c", q=(0.6, 0.8, 0.0, 0.0), expected=None, tags=("random",), jac=None, t=None):
    ins = {"q": list(q)}
    if t is not None:
        ins["t"] = t
    exp = list(expected if expected is not None else q)
    return {
        "id": cid,
        "tags": list(tags),
        "inputs": ins,
        "expected": {"out": exp},
        "jacobians": {"d_q": list(jac)} if jac is not None else None,
        "scales": {"value": max(abs(x) for x in exp), "d_q": 1.0},
    }


class Fixed:
    """Answers every case with ``answer(inputs)``."""

    name = "fixed"
    conventions: dict = {}
    notes: dict = {}

    def __init__(self, answer, jacobians=None):
        self.answer, self.jacobians = answer, jacobians

    def run(self, d, inputs, jacobians=True):
        from conformance.implementation import Answer

        out = []
        for c in inputs:
            jac = {"d_q": self.jacobians(c)} if self.jacobians and jacobians else {}
            out.append(Answer({"out": list(self.answer(c))}, jac))
        return out

    def close(self):
        pass


def test_negated_rotation_is_equal_only_where_the_contract_frees_the_sign():
    d = doc(cases=[case()])
    negated = Fixed(lambda c: [-x for x in c["q"]])
    assert not check_doc(negated, d).ok
    assert check_doc(negated, d, contract=contract.contract(sign="either")).ok


def test_a_tie_at_w_zero_is_equal_whatever_the_contract():
    d = doc(cases=[case(q=(0.0, 0.6, 0.8, 0.0), tags=("tie",))])
    negated = Fixed(lambda c: [-x for x in c["q"]])
    # a library judged by verify: at w = 0 both signs satisfy a w >= 0 rule
    assert check_doc(negated, d, contract=contract.QUATSPEC).ok
    # quatspec's own targets (no contract) are the spec: its tie-break rule is exact
    assert not check_doc(negated, d).ok


def test_cases_outside_the_contract_are_counted_apart_never_failed():
    cs = [
        case("unit"),
        case("big", q=(2.0, 0.0, 0.0, 0.0), tags=("non-unit",)),
        case("nan", q=(math.nan, 0.0, 0.0, 0.0), expected=(math.nan,) * 4, tags=("bad-input", "nan-inf")),
        case("t-out", t=1.5, tags=("t-outside",)),
    ]
    wrong = Fixed(lambda c: [0.0, 0.0, 0.0, 0.0] if c["q"][0] != 0.6 or c.get("t") == 1.5 else c["q"])
    r = check_doc(wrong, doc(cases=cs), contract=contract.contract(inputs="unit", nonfinite="raises", t=(0, 1)))
    assert r.ok and r.passed == 1 and r.all.outside_contract == 3 and r.status == "pass"
    assert {v.case for v in r.outside_contract} == {"big", "nan", "t-out"}
    assert not check_doc(wrong, doc(cases=cs)).ok  # without the contract all three fail


def test_no_case_is_no_verdict():
    r = check_doc(Fixed(lambda c: c["q"]), doc(cases=[case()]), select=lambda c: False)
    assert r.status == "no case" and r.no_case


def test_axis_angle_forms():
    d = doc(
        outputs=(
            {"name": "axis", "shape": [3], "represents": "axis-angle"},
            {"name": "angle", "shape": [], "represents": "axis-angle"},
        ),
        jac=False,
    )
    c = {
        "id": "c",
        "tags": [],
        "inputs": {"q": [0.8, 0.6, 0.0, 0.0]},
        "expected": {"axis": [1.0, 0.0, 0.0], "angle": [1.2870022175865685]},
        "jacobians": None,
        "scales": {"value": 1.2870022175865685},
    }
    d["cases"] = [c]
    ranged = Fixed(lambda x: None)
    from conformance.implementation import Answer

    class AxisAngle(Fixed):
        def __init__(self, axis, angle):
            self.axis, self.angle = axis, angle

        def run(self, dd, inputs, jacobians=True):
            return [Answer({"axis": self.axis, "angle": [self.angle]}, {}) for _ in inputs]

    two_pi_minus = 2 * math.pi - 1.2870022175865685
    for lib in (AxisAngle([-1.0, 0.0, 0.0], -1.2870022175865685), AxisAngle([-1.0, 0.0, 0.0], two_pi_minus)):
        assert not check_doc(lib, d).ok
        assert check_doc(lib, d, contract=contract.contract(angles="any")).ok
    assert ranged  # the helper class is built


def test_rotvec_form_with_norm_up_to_two_pi():
    d = doc(outputs=({"name": "out", "shape": [3], "represents": "rotvec"},), jac=False)
    r = [1.0, 2.0, 2.0]  # |r| = 3
    c = {"id": "c", "tags": [], "inputs": {"q": [0.1, 0.5, 0.5, 0.7]}, "expected": {"out": r}, "jacobians": None}
    c["scales"] = {"value": 2.0}
    d["cases"] = [c]
    other = [x - 2 * math.pi * x / 3 for x in r]
    assert not check_doc(Fixed(lambda x: other), d).ok
    assert check_doc(Fixed(lambda x: other), d, contract=contract.contract(angles="any")).ok


def test_right_tangent_of_the_identity_map_is_the_identity():
    """y = q: the ambient Jacobian I (4 x 4) is, in right tangent coordinates at input and
    output, 2 Im(q* (x) 1/2 q (x) e_i) = e_i: the 3 x 3 identity, exactly."""
    q = (0.5, 0.5, -0.5, 0.5)
    eye = [1.0 if i == j else 0.0 for i in range(4) for j in range(4)]
    d = doc(cases=[case(q=q, jac=eye)])
    view = contract.Terms(jacobians="right").jacobian_view(d, d["cases"][0], {"out": list(q)})
    assert view.shape("d_q") == (3, 3)
    assert view.expected("d_q", eye) == [1.0 if i == j else 0.0 for i in range(3) for j in range(3)]
    lib = Fixed(lambda c: c["q"], jacobians=lambda c: [1.0 if i == j else 0.0 for i in range(3) for j in range(3)])
    r = check_doc(lib, d, contract=contract.contract(jacobians="right"))
    assert r.ok and r.jacobians_provided


def test_unit_inputs_compare_jacobians_on_the_tangent_only():
    q = (0.6, 0.8, 0.0, 0.0)
    eye = [1.0 if i == j else 0.0 for i in range(4) for j in range(4)]
    d = doc(cases=[case(q=q, jac=eye)])
    radial = [eye[k] + q[k // 4] * q[k % 4] for k in range(16)]  # I + q q^T: differs only radially
    lib = Fixed(lambda c: c["q"], jacobians=lambda c: radial)
    assert not check_doc(lib, d).ok
    assert check_doc(lib, d, contract=contract.contract(inputs="unit")).ok


def test_defect_needs_an_error_beyond_the_condition_number():
    """The same 1e6 eps error is a defect on a well-conditioned case (condition 1) and not
    on an ill-conditioned one (its Jacobian amplifies input rounding 1e9 times)."""
    q = (1.0, 0.0, 0.0, 0.0)
    well = case("well", q=q, expected=q, jac=[1.0 if i == j else 0.0 for i in range(4) for j in range(4)])
    ill = case("ill", q=q, expected=q, jac=[1e9 if i == j else 0.0 for i in range(4) for j in range(4)])
    off = Fixed(lambda c: [c["q"][0] + 1e6 * 2.0**-52] + list(c["q"][1:]))
    assert check_doc(off, doc(outputs=({"name": "out", "shape": [4]},), cases=[well])).defect() is not None
    r = check_doc(off, doc(outputs=({"name": "out", "shape": [4]},), cases=[ill]))
    assert not r.ok and r.defect() is None and r.explained()[0].conditioning == pytest.approx(1e9)


def test_a_zero_answer_for_a_unit_output_is_a_defect_whatever_the_conditioning():
    q = (1.0, 0.0, 0.0, 0.0)
    ill = case("ill", q=q, expected=q, jac=[1e20 if i == j else 0.0 for i in range(4) for j in range(4)])
    r = check_doc(
        Fixed(lambda c: [0.0] * 4),
        doc(outputs=({"name": "out", "shape": [4], "represents": "unit-quaternion"},), cases=[ill]),
    )
    f = r.defect()
    assert f is not None and f.judged_by == "unit norm"


def test_contract_json_round_trip_and_errors():
    c = contract.from_json({"inputs": "unit", "t": [0, 1], "ops": {"log": {"angles": "any"}}})
    assert c.terms("slerp").t == (0.0, 1.0) and c.terms("log").angles == "any" and c.terms("log").inputs == "unit"
    assert contract.from_json(c.to_json()) == c
    for bad, needle in (
        ({"inputs": "sometimes"}, "inputs must be one of"),
        ({"frame": "x"}, "unknown term"),
        ({"t": [1, 0]}, "t must be a range"),
        ({"ops": {"log": {"colour": 1}}}, "ops.log: unknown term"),
    ):
        with pytest.raises(VerifyError, match=needle):
            contract.from_json(bad)
    assert judge.DEFECT_FACTOR == 1e3


def _euler_doc(op):
    import json
    from pathlib import Path

    return json.loads((Path(__file__).resolve().parent.parent / "conformance" / "vectors" / f"{op}.json").read_text())


@pytest.mark.parametrize("op", ["to_euler_intrinsic_zyx", "to_euler_extrinsic_zxz"])
def test_euler_other_solution_and_lock_split_are_the_same_rotation(op):
    """The other Euler triple of a rotation, and at an exact gimbal lock another split of the
    fixed sum, pass where the contract frees the angles (the split at a tie always); each
    library answer here is first checked to be the same rotation through quatspec's own
    from_euler."""
    import numpy as np

    import quatspec

    d = _euler_doc(op)
    from_euler = getattr(quatspec, op.replace("to_", "from_"))
    seq = d["outputs"][0]["euler"]
    proper = seq["sequence"][0] == seq["sequence"][2]

    def other(a):
        b = a if seq["frame"] == "intrinsic" else a[::-1]
        b = [b[0] + math.pi, -b[1] if proper else math.pi - b[1], b[2] + math.pi]
        return b if seq["frame"] == "intrinsic" else b[::-1]

    def same_rotation(c, a):
        q = np.array([float(x) for x in c["inputs"]["q"]])
        return abs(abs(float(np.dot(from_euler(np.array(a)), q / np.linalg.norm(q)))) - 1) < 1e-12

    ordinary = [c for c in d["cases"] if c["tags"] == ["random"]][:20]
    for c in ordinary:
        assert same_rotation(c, other(c["expected"]["angles"]))
    lib = Fixed(lambda x: None)
    lib.run = lambda dd, inputs, jacobians=True: [
        __import__("conformance.implementation").implementation.Answer({"angles": other(c["expected"]["angles"])}, {})
        for c in dd["cases"]
    ]
    assert not check_doc(lib, {**d, "cases": ordinary}).ok
    assert check_doc(lib, {**d, "cases": ordinary}, contract=contract.contract(angles="any")).ok
    ties = [c for c in d["cases"] if "tie" in c["tags"] and "bad-input" not in c["tags"]][:6]
    assert ties
    for c in ties:  # find a split with the free angle at 0.3 that is the same rotation
        e = c["expected"]["angles"]
        splits = [[e[0] + s * (e[2] - 0.3), e[1], 0.3] for s in (1, -1)] + [
            [0.3, e[1], e[2] + s * (e[0] - 0.3)] for s in (1, -1)
        ]
        good = [a for a in splits if same_rotation(c, a)]
        assert good, c["id"]
        answer = good[0]
        lib.run = lambda dd, inputs, jacobians=True, a=answer: [
            __import__("conformance.implementation").implementation.Answer({"angles": a}, {})
        ]
        r = check_doc(lib, {**d, "cases": [c]}, contract=contract.QUATSPEC)
        assert r.ok, (c["id"], r.failures[0].got, r.failures[0].expected)
