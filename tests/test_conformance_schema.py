"""Every vector file satisfies conformance/vectors.schema.json (checked by our own validator
for the subset it uses, no dependency), and the validator does reject bad files."""

import copy
import json

import pytest

import spec
from conformance import schema
from conformance.vectors import VECTOR_DIR, load, mirror_text

SCHEMA = schema.load_schema()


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


@pytest.mark.parametrize("name", list(spec.OPS))
def test_vector_file_matches_schema(name):
    errs = schema.check_file(VECTOR_DIR / f"{name}.json", SCHEMA)
    assert errs == []


def test_every_vector_file_is_a_spec_op():
    assert sorted(p.stem for p in VECTOR_DIR.glob("*.json")) == sorted(spec.OPS)
    assert sorted(p.stem for p in VECTOR_DIR.glob("*.txt")) == sorted(spec.OPS)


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
    ],
)
def test_validator_rejects(mutate, message):
    d = _doc()
    mutate(d)
    errs = schema.check_doc(d, SCHEMA)
    assert errs and message in errs[0], errs


def test_validator_rejects_unsupported_schema_keyword():
    bad = copy.deepcopy(SCHEMA)
    bad["properties"]["op"]["maxLength"] = 3
    with pytest.raises(schema.SchemaError):
        schema.validate(_doc(), bad)


def test_load_names_file_and_case(tmp_path):
    d = _doc()
    d["cases"][5]["scales"] = {}
    (tmp_path / "slerp.json").write_text(json.dumps(d))
    with pytest.raises(SystemExit) as e:
        load("slerp", tmp_path)
    assert str(tmp_path / "slerp.json") in str(e.value) and "random-5" in str(e.value)


def test_mirror_is_exact():
    """The hex-float mirror holds the same doubles as the JSON, bit for bit."""
    d = _doc()
    lines = mirror_text(d).splitlines()
    i = lines.index("case random-7")
    ins = [float.fromhex(x) for x in lines[i + 1].split()[1:]]
    c = d["cases"][7]
    assert ins == c["inputs"]["q0"] + c["inputs"]["q1"] + [c["inputs"]["t"]]
    assert [float.fromhex(x) for x in lines[i + 2].split()[1:]] == c["expected"]["out"]
    assert mirror_text(d) == (VECTOR_DIR / "slerp.txt").read_text()
