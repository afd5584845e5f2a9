"""Every vector file (float64 and float32 sets) satisfies conformance/vectors.schema.json
(checked by our own validator for the subset it uses, no dependency), case ids are unique
within a file and the file is named after its op (and the set holds the JSON alone: the
text mirrors are made at build time, tests/test_vector_mirrors.py); the validator does
reject bad files, and the hex-float mirror holds the same doubles."""

import copy
import json

import pytest

import spec
from conformance import judge, schema
from conformance.catalog import documents
from conformance.errors import VectorFileError
from conformance.mirror import mirror_text
from conformance.vector_io import VECTOR_DIR, load, load_header, op_names, vector_dir

SCHEMA = schema.load_schema()
SETS = [vector_dir(VECTOR_DIR, p) for p in judge.PRECISIONS.values()]
# the documents: every spec entry and, after it, its <op>_tangent where it has one
DOCUMENTS = list(documents())


def test_schema_is_draft_2020_12_and_uses_only_supported_keywords():
    assert SCHEMA["$schema"] == "https://json-schema.org/draft/2020-12/schema"

    def walk(s):
        if isinstance(s, dict):
            for k, v in s.items():
                if k in ("properties", "$defs"):
                    for sub in v.values():
                        walk(sub)
                elif k in ("items", "additionalProperties"):
                    walk(v)
                elif k == "anyOf":
                    for sub in v:
                        walk(sub)
                else:
                    assert k in schema.KEYWORDS, k

    walk(SCHEMA)


@pytest.mark.parametrize("directory", SETS, ids=[d.name for d in SETS])
@pytest.mark.parametrize("name", DOCUMENTS)
def test_vector_file_matches_schema(directory, name):
    assert schema.check_file(directory / f"{name}.json", SCHEMA) == []


@pytest.mark.parametrize("precision", list(judge.PRECISIONS.values()), ids=list(judge.PRECISIONS))
def test_every_vector_file_is_a_spec_op(precision):
    d = vector_dir(VECTOR_DIR, precision)
    assert op_names(d) == DOCUMENTS  # index.json, in catalog order
    assert sorted(p.stem for p in d.glob("*.json") if p.name != "index.json") == sorted(DOCUMENTS)
    assert not list(d.glob("*.txt"))  # one form checked in: the mirrors are made from it
    assert set(DOCUMENTS) == set(spec.OPS) | set(spec.TANGENT_OPS)
    for name in DOCUMENTS:
        assert load_header(name, d)["precision"] == precision.name


def test_float32_set_is_the_float64_set_rounded():
    """Same case ids; float32 inputs are the float64 ones rounded to float (or the case is
    out of range, with its reason); never an out-of-range case in the float64 set."""
    for name in ("multiply", "log", "slerp", "from_matrix"):
        d64, d32 = load(name), load(name, vector_dir(VECTOR_DIR, "float32"))
        assert [c["id"] for c in d64["cases"]] == [c["id"] for c in d32["cases"]]
        assert not any(judge.OUT_OF_RANGE_TAG in c["tags"] for c in d64["cases"])
        oor = 0
        for a, b in zip(d64["cases"], d32["cases"]):
            if judge.OUT_OF_RANGE_TAG in b["tags"]:
                oor += 1
                assert "not representable" in b["out_of_range"] or "beyond" in b["out_of_range"]
                continue
            for k, v in a["inputs"].items():
                vals = v if isinstance(v, list) else [v]
                got = b["inputs"][k] if isinstance(v, list) else [b["inputs"][k]]
                want = [judge.FLOAT32.round(float(x)) if not isinstance(x, str) else x for x in vals]
                assert got == want, (name, a["id"], k)
        assert 0 < oor < len(d32["cases"]) / 4, (name, oor)


def _doc():
    return json.loads((VECTOR_DIR / "slerp.json").read_text())


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda d: d.pop("tolerance_eps"), "missing required field 'tolerance_eps'"),
        (lambda d: d["cases"][3].pop("expected"), "case 'random-3': (top level): missing required field 'expected'"),
        (lambda d: d["cases"][2]["expected"]["out"].pop(), "case 'random-2': expected['out'] has 3 values"),
        (lambda d: d["cases"][1]["inputs"].update(t="one"), "case 'random-1': ['inputs']['t']"),
        (lambda d: d["cases"][0].update(extra=1), "unexpected field 'extra'"),
        (lambda d: d.update(format="quatspec-vectors/0"), "must be 'quatspec-vectors/1'"),
        (lambda d: d["cases"][4]["jacobians"]["d_t"].append(0.0), "case 'random-4': jacobians['d_t'] has 5 values"),
        (lambda d: d["cases"][6].update(id="random-5"), "case 'random-5': the id is used by an earlier case"),
        (lambda d: d["cases"][6]["tags"].insert(1, "two words"), "case 'random-6': ['tags'][1]"),
        (lambda d: d.update(precision="float16"), "['precision']: must be one of"),
    ],
)
def test_validator_rejects(mutate, message):
    d = _doc()
    mutate(d)
    errs = schema.check_doc(d, SCHEMA)
    assert errs and message in errs[0], errs


def test_tangent_documents_have_tangent_jacobian_shapes():
    """slerp_shortest_tangent: 3 rows (the output's tangent), 3 columns per quaternion input,
    1 for t; the ambient shapes [4, 4] are refused there, and a tangent shape without the
    function field is refused too."""
    d = json.loads((VECTOR_DIR / "slerp_shortest_tangent.json").read_text())
    assert d["function"] == "slerp_shortest_with_tangent_jacobians"
    assert [j["shape"] for j in d["jacobians"]] == [[3, 3], [3, 3], [3, 1]]
    assert schema.check_doc(copy.deepcopy(d), SCHEMA) == []
    ambient = copy.deepcopy(d)
    ambient["jacobians"][0]["shape"] = [4, 4]
    errs = schema.check_doc(ambient, SCHEMA)
    assert errs and "jacobian d_q0 should have shape [3, 3], has [4, 4]" in errs[0], errs
    unnamed = copy.deepcopy(d)
    unnamed.pop("function")
    errs = schema.check_doc(unnamed, SCHEMA)
    assert errs and "jacobian d_q0 should have shape [4, 4], has [3, 3]" in errs[0], errs


def test_validator_checks_the_op_against_the_file_name(tmp_path):
    (tmp_path / "log.json").write_text((VECTOR_DIR / "slerp.json").read_text())
    errs = schema.check_file(tmp_path / "log.json", SCHEMA)
    assert errs and "is for operation 'slerp', not 'log'" in errs[0]
    with pytest.raises(VectorFileError, match="is for operation 'slerp', not 'log'"):
        load("log", tmp_path)


def test_validator_rejects_unsupported_schema_keyword():
    bad = copy.deepcopy(SCHEMA)
    bad["properties"]["op"]["maxLength"] = 3
    with pytest.raises(schema.SchemaError):
        schema.validate(_doc(), bad)


def test_load_names_file_and_case(tmp_path):
    d = _doc()
    d["cases"][5]["scales"] = {}
    (tmp_path / "slerp.json").write_text(json.dumps(d))
    with pytest.raises(VectorFileError) as e:
        load("slerp", tmp_path, validate=True)
    assert str(tmp_path / "slerp.json") in str(e.value) and "random-5" in str(e.value)
    load("slerp", tmp_path)  # not validated unless asked: the shipped set is checked here, once


def test_load_header_is_the_document_without_cases():
    full = load("to_axis_angle")
    head = load_header("to_axis_angle")
    assert head == {k: v for k, v in full.items() if k != "cases"}


def test_mirror_is_exact():
    """The hex-float mirror holds the same doubles (and tags) as the JSON, bit for bit."""
    d = _doc()
    lines = mirror_text(d).splitlines()
    i = lines.index("case random-7")
    c = d["cases"][7]
    assert lines[i + 1] == f"tags {len(c['tags'])} " + " ".join(c["tags"])
    ins = [float.fromhex(x) for x in lines[i + 2].split()[1:]]
    assert ins == c["inputs"]["q0"] + c["inputs"]["q1"] + [c["inputs"]["t"]]
    assert [float.fromhex(x) for x in lines[i + 3].split()[1:]] == c["expected"]["out"]
    assert lines[2] == "precision float64"
    d32 = load("slerp", vector_dir(VECTOR_DIR, "float32"))
    assert mirror_text(d32).splitlines()[2] == "precision float32"
