"""verify's verdicts on small adapters: no false DEFECT, and every planted bug a DEFECT.

Each adapter is a ``--cmd`` program of tests/verify_programs/ over a correct reference
(quatspec's own NumPy kernels, ``quat.py --variant NAME``; scipy's Rotation,
``scipy_rotation.py``):

* a library that is right within its documented contract (another sign of a rotation, at
  the w = 0 tie or everywhere; other forms of an axis-angle or a rotation vector; refusals
  outside the contract; Jacobians on the unit sphere's tangent; backward-stable distances
  that do not normalize) must not be called defective, and where the contract is what
  makes it right, the same program without the contract must fail;
* one planted bug per variant (literal slerp for slerp_shortest, log through acos,
  from_matrix from the trace, a passive rotate, multiply in float32, a cut-off exp series)
  must be a DEFECT on its op and on no other op the program provides.

Each verify run asks only for the few ops it needs; results are JSON (``--json``).
"""

import json
import math
import shlex
import subprocess
import sys
from functools import cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
VECTORS = ROOT / "conformance" / "vectors"
PROGRAMS = Path(__file__).resolve().parent / "verify_programs"
QUAT = PROGRAMS / "quat.py"
SCIPY = PROGRAMS / "scipy_rotation.py"
SCIPY_CONTRACT = PROGRAMS / "scipy_contract.json"
PY = sys.executable
DEFECT_FACTOR = 1000  # docs/verify.md: a DEFECT is more than 1000 x what rounding explains
PLANTED_OPS = ["multiply", "log", "slerp_shortest", "from_matrix", "rotate", "exp"]


def verify(*args, timeout=300):
    return subprocess.run(
        [PY, "-m", "conformance.verify", *map(str, args)], cwd=ROOT, capture_output=True, text=True, timeout=timeout
    )


def program(variant=None):
    """The --cmd string of quat.py --variant NAME, or of the scipy program (None)."""
    return shlex.join([PY, str(QUAT), "--variant", variant]) if variant else shlex.join([PY, str(SCIPY)])


class Run:
    """One verify run: the process, the JSON document and its ops by name."""

    def __init__(self, proc, doc):
        self.proc, self.doc = proc, doc
        self.ops = {o["op"]: o for o in doc["ops"]}

    def __getitem__(self, op):
        return self.ops[op]

    def why(self, op, n=4) -> str:
        """What verify printed about ``op`` (its table row and summary line) and its
        largest failures, for an assertion message."""
        lines = [ln for ln in self.proc.stdout.splitlines() if ln.startswith(op + " ") or ln.startswith(op + ":")]
        r = self.ops[op]
        worst = [
            f"  {f['case']!r} [{f['category']}] {f['what']} {f['error_eps']} eps, excess {f['excess']}, "
            f"conditioning {f['conditioning']}, judged by {f['judged_by']}"
            for f in r["failing_cases"][:n]
        ]
        head = f"{op}: status {r['status']}, defect {r['defect']}, outside contract {r.get('outside_contract')}"
        return "\n".join([head, *lines, *worst])


def run(tmp_path, cmd, ops, *extra, contract=None, tag="result") -> Run:
    """verify --cmd CMD --op ... [--contract JSON-or-file] EXTRA --json FILE (exit 0 or 1)."""
    out = tmp_path / f"{tag}-{len(list(tmp_path.iterdir()))}.json"
    args = ["--cmd", cmd, *[x for op in ops for x in ("--op", op)], *extra, "--show", "0", "--json", out]
    if contract is not None:
        args += ["--contract", contract if isinstance(contract, (str, Path)) else json.dumps(contract)]
    p = verify(*args)
    assert "Traceback" not in p.stderr, p.stderr
    assert p.returncode in (0, 1), (p.returncode, p.stdout[-2000:], p.stderr[-2000:])
    return Run(p, json.loads(out.read_text()))


@cache
def vector_cases(op) -> tuple:
    doc = json.loads((VECTORS / f"{op}.json").read_text())
    return tuple(doc["cases"])


def num(x):
    """A number of the JSON result (non-finite ones are the strings "nan", "inf", "-inf")."""
    return None if x is None else float(x)


def beyond_rounding(f) -> bool:
    """A failing case whose excess is known and more than DEFECT_FACTOR."""
    return f["excess"] is not None and num(f["excess"]) > DEFECT_FACTOR


def floats(v):
    return [float(x) for x in v] if isinstance(v, list) else float(v)


def failing(r, category=None) -> dict:
    return {f["case"]: f for f in r["failing_cases"] if category is None or f["category"] == category}


def outside_ids(r) -> set:
    return {c["case"] for c in r.get("outside_contract_cases", [])}


def assert_status(res: Run, op, status):
    assert res[op]["status"] == status, res.why(op)


def assert_not_defect(res: Run, op):
    r = res[op]
    assert r["defect"] is False, res.why(op)
    assert not any(beyond_rounding(f) for f in r["failing_cases"] if f["category"] == "ordinary"), res.why(op)


# ------------------------------------------------------------------------- the baseline
def test_reference_program_passes(tmp_path):
    """The planted set with no bug: quatspec's own kernels pass every op (so a DEFECT of a
    variant below is its bug, nothing else)."""
    res = run(tmp_path, program("clean"), PLANTED_OPS)
    for op in PLANTED_OPS:
        assert_status(res, op, "pass")
        assert res[op]["jacobians_provided"], op
    assert res.doc["summary"]["defect"] == 0


# ----------------------------------------------------------------------- planted bugs
PLANTED = [
    ("slerp-literal", "slerp_shortest"),
    ("log-acos", "log"),
    ("from-matrix-trace", "from_matrix"),
    ("rotate-passive", "rotate"),
    ("multiply-float32", "multiply"),
    ("exp-cutoff", "exp"),
]


@pytest.mark.parametrize("variant, buggy", PLANTED, ids=[v for v, _ in PLANTED])
def test_planted_bug_is_a_defect_on_its_op_only(tmp_path, variant, buggy):
    res = run(tmp_path, program(variant), PLANTED_OPS)
    r = res[buggy]
    assert r["status"] == "fail" and r["defect"] is True, res.why(buggy)
    assert f"{buggy}: DEFECT" in res.proc.stdout, res.why(buggy)
    beyond = [f for f in r["failing_cases"] if f["category"] == "ordinary" and beyond_rounding(f)]
    assert beyond, res.why(buggy)
    for op in PLANTED_OPS:
        if op != buggy:
            assert_not_defect(res, op)
            assert_status(res, op, "pass")
    assert res.doc["summary"]["defect"] == 1


def test_cut_off_series_at_1e_3_rad_is_a_defect_by_its_value(tmp_path):
    """exp's series cut after the second order below |v| = 1e-2 is ~9.4e4 eps off at a
    rotation of 1e-3 rad (|v| = 5e-4), a well-conditioned case: far beyond rounding by
    the value alone (the program returns no Jacobians)."""
    res = run(tmp_path, program("exp-cutoff"), ["exp"])
    r = res["exp"]
    assert r["defect"] is True and not r["jacobians_provided"], res.why("exp")
    at = [
        c["id"]
        for c in vector_cases("exp")
        if "bad-input" not in c["tags"]
        and "non-unit" not in c["tags"]
        and 1e-4 <= math.hypot(*floats(c["inputs"]["q"])[1:]) < 1e-2
    ]
    assert at, "no exp case with 1e-4 <= |v| < 1e-2"
    fails = failing(r)
    for cid in at:
        assert cid in fails, (cid, res.why("exp"))
        f = fails[cid]
        assert f["what"] == "value" and 1e4 <= num(f["error_eps"]) <= 1e6, f
        assert beyond_rounding(f), (f, res.why("exp"))
        assert f["judged_by"] in ("conditioning", "unit norm"), f


# ------------------------------------------------ 1. from_matrix: the sign of a rotation
def test_from_matrix_minus_q_at_180_deg_is_a_tie(tmp_path):
    """-q where w = 0 (exactly 180 deg): quatspec's sign rule ties there, so -q is as right
    as q with no contract at all."""
    flipped = [c["id"] for c in vector_cases("from_matrix") if abs(floats(c["expected"]["out"])[0]) <= 1e-15]
    assert len(flipped) >= 4
    res = run(tmp_path, program("from-matrix-tie"), ["from_matrix"])
    assert not set(flipped) & set(failing(res["from_matrix"])), res.why("from_matrix")
    assert_not_defect(res, "from_matrix")
    assert_status(res, "from_matrix", "pass")


def test_from_matrix_either_sign_passes_with_sign_either(tmp_path):
    res = run(tmp_path, program("from-matrix-either"), ["from_matrix"], contract={"sign": "either"})
    assert_not_defect(res, "from_matrix")
    assert_status(res, "from_matrix", "pass")


def test_from_matrix_either_sign_fails_without_the_contract(tmp_path):
    res = run(tmp_path, program("from-matrix-either"), ["from_matrix"])
    assert_status(res, "from_matrix", "fail")  # FAIL or DEFECT: -q is not quatspec's sign
    assert failing(res["from_matrix"], "ordinary"), res.why("from_matrix")


# ------------------------------------------------------- 2. axis-angle, rotation vectors
AXIS_ANGLE_OPS = ["to_axis_angle", "to_rotvec"]


def test_other_axis_angle_and_rotvec_forms_pass_with_angles_any(tmp_path):
    """to_axis_angle with angle in [0, 2 pi) ((-axis, 2 pi - angle) where w < 0) and the
    axis turned to x >= 0 ((-axis, -angle)); to_rotvec with |r| up to 2 pi (r - 2 pi r/|r|
    where w < 0): the same rotations."""
    res = run(tmp_path, program("angles-any"), AXIS_ANGLE_OPS, contract={"angles": "any"})
    for op in AXIS_ANGLE_OPS:
        assert_not_defect(res, op)
        assert_status(res, op, "pass")


def test_other_axis_angle_forms_fail_without_the_contract(tmp_path):
    res = run(tmp_path, program("angles-any"), AXIS_ANGLE_OPS)
    for op in AXIS_ANGLE_OPS:
        assert_status(res, op, "fail")


# --------------------------------------------------- 3. from_axis_angle: angle wrapped
def test_from_axis_angle_wrapped_into_minus_pi_pi_passes_with_sign_either(tmp_path):
    """The angle wrapped into [-pi, pi) first: angle = pi gives the quaternion of -axis
    (-q but for w's rounding), angles beyond pi give -q."""
    at_pi = [c["id"] for c in vector_cases("from_axis_angle") if floats(c["inputs"]["angle"]) == math.pi]
    assert at_pi
    res = run(tmp_path, program("axis-angle-wrap"), ["from_axis_angle"], contract={"sign": "either"})
    assert not set(at_pi) & set(failing(res["from_axis_angle"])), res.why("from_axis_angle")
    assert_not_defect(res, "from_axis_angle")
    assert_status(res, "from_axis_angle", "pass")
    plain = run(tmp_path, program("axis-angle-wrap"), ["from_axis_angle"])
    assert_status(plain, "from_axis_angle", "fail")  # the contract is what makes -q right


# ------------------------------------------ 4., 5. distances of unnormalized unit inputs
def _apart(op):
    return [c["id"] for c in vector_cases(op) if c["id"].startswith("apart=1e-15")]


@pytest.mark.parametrize(
    "variant, op", [("distance-raw", "distance_euclidean"), ("distance-atan2", "distance_intrinsic")]
)
def test_unnormalized_distance_at_1e_15_apart_is_not_a_defect(tmp_path, variant, op):
    """min(|q-p|, |q+p|) and 2 atan2(min, max) of the inputs as given (unit to rounding
    only): backward stable; 1e-15 apart their error is what rounding of the inputs
    explains (the normalized distance is that ill-conditioned there)."""
    apart = _apart(op)
    assert len(apart) >= 2
    res = run(tmp_path, program(variant), [op])
    r = res[op]
    assert_not_defect(res, op)
    fails = failing(r)
    assert not set(apart) & outside_ids(r)
    for cid in apart:
        if cid in fails:
            f = fails[cid]
            assert f["excess"] is not None and num(f["excess"]) <= DEFECT_FACTOR, (f, res.why(op))
            assert f["judged_by"] == "conditioning", f
    assert r["categories"]["ordinary"]["failed"] <= len(apart), res.why(op)


# ------------------------------------------------------------ 6. a scipy-like contract
SCIPY_LIKE = {"inputs": "normalizes", "t": [0, 1], "nonfinite": "raises"}
SCIPY_LIKE_OPS = ["slerp_shortest", "normalize", "multiply"]


def _outside_scipy_like(c) -> bool:
    tags = set(c["tags"])
    if tags & {"non-unit", "non-rotation", "nan-inf"}:
        return True
    if "bad-input" in tags and tags & {"zero", "subnormal", "huge"}:
        return True
    return "t" in c["inputs"] and not 0 <= floats(c["inputs"]["t"]) <= 1


def _has_nan(c) -> bool:
    return any(x == "nan" for v in c["inputs"].values() for x in (v if isinstance(v, list) else [v]))


def test_scipy_like_contract_passes_and_counts_the_rest_apart(tmp_path):
    """Normalizes every quaternion, refuses t outside [0, 1] and NaN/inf (answers an
    error): within that contract slerp_shortest, normalize and multiply pass; the non-unit,
    t-outside and NaN cases are outside the contract, neither failed nor passed."""
    res = run(tmp_path, program("scipy-like"), SCIPY_LIKE_OPS, contract=SCIPY_LIKE)
    for op in SCIPY_LIKE_OPS:
        r = res[op]
        assert_not_defect(res, op)
        assert_status(res, op, "pass")
        want = {c["id"] for c in vector_cases(op) if _outside_scipy_like(c)}
        assert want <= outside_ids(r), (sorted(want - outside_ids(r))[:5], res.why(op))
        assert r["outside_contract"] == len(outside_ids(r)) >= len(want)
        nonunit = r["categories"]["non-unit"]
        assert nonunit["outside_contract"] == nonunit["total"] > 0, (nonunit, res.why(op))
        assert r["categories"]["bad-input"]["outside_contract"] > 0
        nonunit_ids = [c["id"] for c in vector_cases(op) if "non-unit" in c["tags"]]
        nan_ids = [c["id"] for c in vector_cases(op) if _has_nan(c)]
        for ids in (nonunit_ids, nan_ids):
            assert ids and set(ids) <= outside_ids(r), (op, sorted(set(ids) - outside_ids(r))[:3])
    t_out = [c["id"] for c in vector_cases("slerp_shortest") if "t-outside" in c["tags"]]
    assert t_out and set(t_out) <= outside_ids(res["slerp_shortest"])


def test_scipy_like_refusals_fail_without_the_contract(tmp_path):
    res = run(tmp_path, program("scipy-like"), SCIPY_LIKE_OPS)
    for op in SCIPY_LIKE_OPS:
        assert_status(res, op, "fail")
        assert res[op]["outside_contract"] == 0
    refused = [f for f in res["slerp_shortest"]["failing_cases"] if f["what"] == "error"]
    assert refused and all(f["excess"] is None for f in refused)  # a refusal is a failure, never a defect


# ------------------------------------------------------------------ 7. tag selections
def test_exclude_non_unit_leaves_no_non_unit_case(tmp_path):
    """from_matrix's non-unit category (matrices that are not rotations) is what
    --exclude-tags non-unit leaves out."""
    assert any(
        set(c["tags"]) & {"non-unit", "non-rotation"} and "bad-input" not in c["tags"]
        for c in vector_cases("from_matrix")
    )
    res = run(tmp_path, program("clean"), ["from_matrix"], "--exclude-tags", "non-unit")
    cat = res["from_matrix"]["categories"]["non-unit"]
    assert cat["total"] == 0, (cat, res.why("from_matrix"))
    assert all(f["category"] != "non-unit" for f in res["from_matrix"]["failing_cases"])


def test_tags_matching_no_case_of_an_op_is_no_case(tmp_path):
    """--tags det=-1: from_matrix has such cases, multiply none: multiply is "no case",
    never "pass"."""
    assert not any("det=-1" in c["tags"] for c in vector_cases("multiply"))
    assert any("det=-1" in c["tags"] for c in vector_cases("from_matrix"))
    res = run(tmp_path, program("clean"), ["multiply", "from_matrix"], "--tags", "det=-1")
    assert_status(res, "multiply", "no case")
    assert res["multiply"]["defect"] is False
    assert res["from_matrix"]["status"] != "no case" and res["from_matrix"]["total"] > 0
    assert res.doc["summary"].get("no case") == 1 and res.doc["summary"]["pass"] <= 1


# ---------------------------------------------------- 8. Jacobians on the sphere's tangent
TANGENT_OPS = ["multiply", "rotate"]


def test_tangent_jacobians_pass_with_unit_inputs(tmp_path):
    """jaxlie-like: d_q = J (I - q q^T), the ambient Jacobian on the unit sphere's tangent;
    a library that assumes unit inputs differentiates a formula that agrees there only."""
    res = run(tmp_path, program("tangent-jacobians"), TANGENT_OPS, contract={"inputs": "unit"})
    for op in TANGENT_OPS:
        assert_not_defect(res, op)
        assert_status(res, op, "pass")
        assert res[op]["jacobians_provided"]
        assert res[op]["categories"]["non-unit"]["outside_contract"] == res[op]["categories"]["non-unit"]["total"]


def test_tangent_jacobians_fail_on_d_q_without_the_contract(tmp_path):
    res = run(tmp_path, program("tangent-jacobians"), TANGENT_OPS)
    for op in TANGENT_OPS:
        assert_status(res, op, "fail")
        ordinary = failing(res[op], "ordinary")
        assert ordinary and all(f["what"] == "d_q" for f in ordinary.values()), res.why(op)


# ------------------------------------------------------------------ scipy, as it is
SCIPY_OPS = ["multiply", "rotate", "to_matrix", "from_matrix", "to_rotvec", "from_rotvec", "slerp_shortest"]


def test_scipy_within_its_contract_has_no_defect(tmp_path):
    """scipy.spatial.transform.Rotation, mapped to scalar first and nothing else fixed,
    judged within its documented contract (tests/verify_programs/scipy_contract.json:
    normalizes, t in [0, 1], either sign, NaN/inf undocumented): no op is a DEFECT."""
    contract = json.loads(SCIPY_CONTRACT.read_text())
    assert contract["inputs"] == "normalizes" and contract["sign"] == "either"
    res = run(tmp_path, program(), SCIPY_OPS, contract=SCIPY_CONTRACT)
    for op in SCIPY_OPS:
        assert res[op]["status"] in ("pass", "fail"), res.why(op)
        assert_not_defect(res, op)
    assert res.doc["summary"]["defect"] == 0
    for op in ("multiply", "rotate", "to_matrix", "to_rotvec", "slerp_shortest"):
        assert res[op]["categories"]["non-unit"]["outside_contract"] == res[op]["categories"]["non-unit"]["total"] > 0
    assert {c["id"] for c in vector_cases("slerp_shortest") if "t-outside" in c["tags"]} <= outside_ids(
        res["slerp_shortest"]
    )
