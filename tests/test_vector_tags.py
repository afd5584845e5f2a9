"""The vector files say what a case is and what an output is (read from the files, as
quatspec-verify reads them): slerp's t outside [0, 1] is "t-outside" in every case, random
ones included; a matrix that is not a rotation is "non-unit" (the category a verdict
counts it in, and the word --exclude-tags takes); a case whose exact answer lies on a tie
of its output's convention is "tie"; and each output's "represents" kind is one of the
documented ones, on the entries that state it."""

import json
import math
from fractions import Fraction

import pytest

from conformance import judge
from conformance.catalog import documents
from conformance.schema import KIND_SHAPES, load_schema
from conformance.vector_io import VECTOR_DIR, decode, load, output_kinds, vector_dir

SETS = [vector_dir(VECTOR_DIR, p) for p in judge.PRECISIONS.values()]
SET_IDS = list(judge.PRECISIONS)
DOCUMENTS = list(documents())
KINDS = ("rotation", "unit-quaternion", "axis-angle", "rotvec", "euler")

SEQUENCES = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz")
EULER_FROM = [f"from_euler_{f}_{s}" for f in ("intrinsic", "extrinsic") for s in SEQUENCES]
EULER_TO = [f"to_euler_{f}_{s}" for f in ("intrinsic", "extrinsic") for s in SEQUENCES]
UNIT = ["negate", "conjugate", "multiply", "normalize", "inverse", "power", "slerp", "slerp_shortest"]
UNIT += ["integrate_body", "integrate_world", "integrate_euler_body", "integrate_euler_world"]
UNIT += ["integrate_rk4_body", "integrate_rk4_world", "random_uniform", "retract", "from_xyzw"]
# what each entry's outputs are (the spec entries' ``represents``); <op>_tangent as <op>
MARKED = {
    **{n: {"out": "rotation"} for n in ["from_matrix", "from_axis_angle", "from_rotvec", "from_two_vectors"]},
    **{n: {"out": "rotation"} for n in EULER_FROM},
    **{n: {"out": "unit-quaternion"} for n in UNIT},
    "to_axis_angle": {"axis": "axis-angle", "angle": "axis-angle"},
    **{n: {"out": "rotvec"} for n in ["to_rotvec", "local", "attitude_error_rotvec"]},
    **{n: {"angles": "euler"} for n in EULER_TO},
}
SLERPS = [n for n in DOCUMENTS if n.split("_tangent")[0] in ("slerp", "slerp_shortest")]


def _base(name):
    return name[: -len("_tangent")] if name.endswith("_tangent") else name


def _cases(directory, name):
    return load(name, directory)["cases"]


def _finite_nonzero(case):
    """Every input finite, and no quaternion, vector or matrix input all zero."""
    for v in case["inputs"].values():
        vals = [decode(x) for x in v] if isinstance(v, list) else [decode(v)]
        if not all(math.isfinite(x) for x in vals) or (isinstance(v, list) and not any(vals)):
            return False
    return True


# ------------------------------------------------------------------------- kinds
def test_the_kinds_are_the_documented_ones_everywhere():
    import spec.registry

    enum = load_schema()["$defs"]["output"]["properties"]["represents"]["enum"]
    assert tuple(enum) == KINDS == tuple(spec.registry.REPRESENTS_KINDS) == tuple(KIND_SHAPES)


@pytest.mark.parametrize("directory", SETS, ids=SET_IDS)
def test_every_header_states_the_kinds_of_its_entry(directory):
    for name in DOCUMENTS:
        doc = json.loads((directory / f"{name}.json").read_text().split("\n")[0][: -len(',"cases":[')] + "}")
        kinds = output_kinds(doc)
        assert set(kinds.values()) <= set(KINDS), name
        assert kinds == MARKED.get(_base(name), {}), name
        # absent (not null) where the entry states none
        assert all(o.get("represents", "absent") in KINDS + ("absent",) for o in doc["outputs"]), name


# ---------------------------------------------------------------------- t-outside
@pytest.mark.parametrize("directory", SETS, ids=SET_IDS)
@pytest.mark.parametrize("name", SLERPS)
def test_slerp_t_outside_0_1_is_tagged_in_every_case(directory, name):
    cases = _cases(directory, name)
    outside = [c for c in cases if not 0 <= decode(c["inputs"]["t"]) <= 1]
    assert [c["id"] for c in outside if "t-outside" not in c["tags"]] == []
    assert [c["id"] for c in cases if "t-outside" in c["tags"] and c not in outside] == []
    assert any("random" in c["tags"] for c in outside)  # random cases included
    if _base(name) == name:
        assert len(outside) > 150


def test_power_exponent_is_not_an_interpolation_parameter():
    """power's t is an exponent: only its bad-input values beyond [0, 1] are "t-outside"
    (as before), not its random and edge cases."""
    cases = _cases(VECTOR_DIR, "power")
    assert all("bad-input" in c["tags"] for c in cases if "t-outside" in c["tags"])
    assert any(not 0 <= decode(c["inputs"]["t"]) <= 1 and "t-outside" not in c["tags"] for c in cases)


# ----------------------------------------------------------------------- non-unit
@pytest.mark.parametrize("directory", SETS, ids=SET_IDS)
def test_from_matrix_non_unit_category_is_tagged_non_unit(directory):
    cases = _cases(directory, "from_matrix")
    non_unit = [c for c in cases if judge.category(c["tags"]) == "non-unit"]
    assert non_unit and all("non-unit" in c["tags"] for c in non_unit)
    assert all("non-unit" in c["tags"] for c in cases if "non-rotation" in c["tags"])


def test_non_rotation_is_always_non_unit():
    for name in DOCUMENTS:
        for c in _cases(VECTOR_DIR, name):
            assert "non-rotation" not in c["tags"] or "non-unit" in c["tags"], (name, c["id"])


# ---------------------------------------------------------------------------- ties
def _rotation_docs():
    return [n for n in DOCUMENTS if "rotation" in MARKED.get(_base(n), {}).values()]


@pytest.mark.parametrize("directory", SETS, ids=SET_IDS)
def test_rotation_outputs_at_w_0_are_ties(directory):
    """A "rotation" output with expected w = 0: -q satisfies w >= 0 as well."""
    ties = 0
    for name in _rotation_docs():
        for c in _cases(directory, name):
            w = decode(c["expected"]["out"][0])
            at_tie = w == 0 and _finite_nonzero(c)
            assert at_tie == ("tie" in c["tags"]), (name, c["id"])
            ties += at_tie
    assert ties >= 8


def _hamilton_w(q, p):
    return q[0] * p[0] + q[1] * p[1] + q[2] * p[2] + q[3] * p[3]  # w of q* (x) p


@pytest.mark.parametrize("directory", SETS, ids=SET_IDS)
@pytest.mark.parametrize(
    "name,pair",
    [
        ("to_axis_angle", None),
        ("to_rotvec", None),
        ("to_rotvec_tangent", None),
        ("local", ("q", "p")),
        ("local_tangent", ("q", "p")),
        ("attitude_error_rotvec", ("q_ref", "q")),
    ],
)
def test_angle_pi_exactly_is_a_tie(directory, name, pair):
    """to_axis_angle, to_rotvec and the log-like entries at an angle of exactly pi: the w of
    the rotation (the input's, or of q* (x) p) exactly 0 (+0 or -0).  (Not the range-defect
    cases: there the expected value is what the double range makes of the spec's program,
    e.g. a w of q* (x) p that underflows to 0, which is a tie the exact w is not.)"""
    tagged = 0
    for c in _cases(directory, name):
        if not _finite_nonzero(c):
            assert "tie" not in c["tags"], c["id"]
            continue
        if "range-defect" in c["tags"]:
            continue
        if pair is None:
            w = Fraction(decode(c["inputs"]["q"][0]))
        else:
            a, b = ([Fraction(decode(x)) for x in c["inputs"][k]] for k in pair)
            w = _hamilton_w(a, b)
        assert (w == 0) == ("tie" in c["tags"]), c["id"]
        tagged += w == 0
    assert tagged >= 1


def _gimbal_lock(name, q):
    """Exact gimbal lock of to_euler_<frame>_<seq> at q (spec/euler.py): in the product form
    q_A(b1) (x) q_B(b2) (x) q_C(b3), with P = (w, x_A), Q = (x_B, eps x_k), proper
    sequences lock where P = 0 or Q = 0, Tait-Bryan ones where P + Q = 0 or P - Q = 0."""
    _, _, frame, seq = name.split("_")
    axes = seq if frame == "intrinsic" else seq[::-1]
    a, b, c = axes
    k = ({"x", "y", "z"} - {a, b}).pop()
    eps = 1 if a + b + k in ("xyz", "yzx", "zxy") else -1
    comp = dict(zip("wxyz", q))
    p, r = (comp["w"], comp[a]), (comp[b], eps * comp[k])
    if a == c:
        u, v = p, r
    else:
        u, v = (p[0] + r[0], p[1] + r[1]), (p[0] - r[0], p[1] - r[1])
    return u == (0, 0) or v == (0, 0)


@pytest.mark.parametrize("directory", SETS, ids=SET_IDS)
def test_euler_exact_gimbal_lock_is_a_tie(directory):
    locks = 0
    for name in EULER_TO:
        for c in _cases(directory, name):
            q = [Fraction(decode(x)) for x in c["inputs"]["q"]] if _finite_nonzero(c) else None
            lock = q is not None and _gimbal_lock(name, q)
            assert lock == ("tie" in c["tags"]), (name, c["id"])
            if lock:
                assert decode(c["expected"]["angles"][2]) == 0, (name, c["id"])  # the convention: a2 = 0
            locks += lock
    assert locks >= 24 * 4


def test_ties_only_where_an_output_states_a_kind():
    for name in DOCUMENTS:
        if not MARKED.get(_base(name)) or _base(name) in UNIT:
            assert all("tie" not in c["tags"] for c in _cases(VECTOR_DIR, name)), name
