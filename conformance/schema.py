"""Validate vector files against conformance/vectors.schema.json without a dependency.

``validate(instance, schema)`` implements exactly the subset of JSON Schema 2020-12 that
the schema file uses (type, const, enum, pattern, minimum, minLength, minItems, maxItems,
items, properties, required, additionalProperties, anyOf, local $ref into $defs, and the
annotations $schema/$id/title/description); any other keyword in the schema is an error,
so the schema cannot silently grow past what is checked.  ``check_doc`` adds what JSON
Schema cannot express: every array's length agrees with the shapes in the file header,
an output's ``represents`` kind fits its shape (:data:`KIND_SHAPES`), case ids are unique
within the file, and (``check_file``) the file is named after its op.
Errors are one line each and name the case.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

from .shapes import size

SCHEMA_PATH = Path(__file__).resolve().parent / "vectors.schema.json"
# the shape an output of each ``represents`` kind has (spec.registry.REPRESENTS_KINDS; the
# schema's enum lists the same words); "axis-angle" is a pair: an axis [3], then an angle []
KIND_SHAPES = {"rotation": [4], "unit-quaternion": [4], "axis-angle": None, "rotvec": [3], "euler": [3]}
ANNOTATIONS = {"$schema", "$id", "title", "description", "$defs"}
KEYWORDS = ANNOTATIONS | {
    "type",
    "const",
    "enum",
    "pattern",
    "minimum",
    "minLength",
    "minItems",
    "maxItems",
    "items",
    "properties",
    "required",
    "additionalProperties",
    "anyOf",
    "$ref",
}


class SchemaError(ValueError):
    pass


def _is_type(x, t):
    if t == "object":
        return isinstance(x, dict)
    if t == "array":
        return isinstance(x, list)
    if t == "string":
        return isinstance(x, str)
    if t == "null":
        return x is None
    if t == "boolean":
        return isinstance(x, bool)
    if t == "number":
        return isinstance(x, (int, float)) and not isinstance(x, bool)
    if t == "integer":
        return (isinstance(x, int) and not isinstance(x, bool)) or (isinstance(x, float) and x.is_integer())
    raise SchemaError(f"schema uses unsupported type {t!r}")


def _where(path):
    return "".join(f"[{p!r}]" if isinstance(p, str) else f"[{p}]" for p in path) or "(top level)"


def _errors(x, s, root, path):
    """First error (message) of x against schema s, or None."""
    unknown = set(s) - KEYWORDS
    if unknown:
        raise SchemaError(f"schema keyword(s) not supported by conformance/schema.py: {sorted(unknown)}")
    if "$ref" in s:
        ref = s["$ref"]
        if not ref.startswith("#/$defs/"):
            raise SchemaError(f"only local #/$defs/ references are supported, not {ref!r}")
        e = _errors(x, root["$defs"][ref[len("#/$defs/") :]], root, path)
        if e:
            return e
    if "type" in s:
        types = s["type"] if isinstance(s["type"], list) else [s["type"]]
        if not any(_is_type(x, t) for t in types):
            return f"{_where(path)}: expected {'/'.join(types)}, got {type(x).__name__} {_short(x)}"
    if "const" in s and not _equal(x, s["const"]):
        return f"{_where(path)}: must be {s['const']!r}, got {_short(x)}"
    if "enum" in s and not any(_equal(x, v) for v in s["enum"]):
        return f"{_where(path)}: must be one of {s['enum']!r}, got {_short(x)}"
    if "anyOf" in s:
        errs = [_errors(x, sub, root, path) for sub in s["anyOf"]]
        if all(errs):
            return min(errs, key=len)
    if isinstance(x, str):
        if "pattern" in s and not re.search(s["pattern"], x):
            return f"{_where(path)}: {x!r} does not match {s['pattern']!r}"
        if "minLength" in s and len(x) < s["minLength"]:
            return f"{_where(path)}: string shorter than {s['minLength']}"
    if _is_type(x, "number") and "minimum" in s and not x >= s["minimum"]:
        return f"{_where(path)}: {x!r} is below the minimum {s['minimum']}"
    if isinstance(x, list):
        if "minItems" in s and len(x) < s["minItems"]:
            return f"{_where(path)}: needs at least {s['minItems']} items, has {len(x)}"
        if "maxItems" in s and len(x) > s["maxItems"]:
            return f"{_where(path)}: allows at most {s['maxItems']} items, has {len(x)}"
        if "items" in s:
            for i, item in enumerate(x):
                e = _errors(item, s["items"], root, path + [i])
                if e:
                    return e
    if isinstance(x, dict):
        for k in s.get("required", []):
            if k not in x:
                return f"{_where(path)}: missing required field {k!r}"
        props = s.get("properties", {})
        for k, v in x.items():
            if k in props:
                sub = props[k]
            elif "additionalProperties" in s:
                sub = s["additionalProperties"]
                if sub is False:
                    return f"{_where(path)}: unexpected field {k!r}"
                if sub is True:
                    continue
            else:
                continue
            e = _errors(v, sub, root, path + [k])
            if e:
                return e
    return None


def _equal(a, b):
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    num = (int, float)
    if isinstance(a, num) and isinstance(b, num):
        return a == b
    return type(a) is type(b) and a == b


def _short(x):
    t = json.dumps(x) if not isinstance(x, float) or math.isfinite(x) else repr(x)
    return t if len(t) <= 40 else t[:37] + "..."


def load_schema(path=SCHEMA_PATH):
    return json.loads(Path(path).read_text())


def validate(instance, schema=None):
    """None if ``instance`` satisfies the schema, else the first error as one line."""
    schema = load_schema() if schema is None else schema
    return _errors(instance, schema, schema, [])


def check_doc(doc, schema=None, op=None):
    """Schema errors, then shape errors, of one vector document: a list of one-line messages
    ("case 'random-0': expected['out'] has 3 values, the header says 4").  Empty if valid.
    ``op``: the operation the file must be for (its file name)."""
    schema = load_schema() if schema is None else schema
    if op is not None and isinstance(doc, dict) and doc.get("op") != op:
        return [f"the file is for operation {doc.get('op')!r}, not {op!r}"]
    # validate the header first, then each case, so an error names its case
    head = dict(doc) if isinstance(doc, dict) else doc
    if isinstance(head, dict) and isinstance(head.get("cases"), list):
        head = {**head, "cases": head["cases"][:0] or [None]}
        cases = doc["cases"]
    else:
        cases = []
    head_schema = {**schema, "properties": {**schema["properties"], "cases": {"type": "array"}}}
    e = _errors(head, head_schema, schema, [])
    if e:
        return [e]
    errs = []
    if not cases:
        return ["'cases' is empty"]
    eps = {"float64": 2.0**-52, "float32": 2.0**-23}[doc["precision"]]
    if doc["eps"] != eps:
        return [f"header: eps is {doc['eps']!r}, {doc['precision']} has {eps!r}"]
    case_schema = schema["$defs"]["case"]
    ins = {a["name"]: a["shape"] for a in doc["inputs"]}
    outs = {a["name"]: a["shape"] for a in doc["outputs"]}
    jacs = {j["name"]: j["shape"] for j in doc["jacobians"]}
    out_size = sum(size(s) for s in outs.values())
    # a document of <op>_with_tangent_jacobians: a quaternion's tangent has 3 dimensions, as
    # a single quaternion output's rows and a quaternion input's columns
    tangent = doc.get("function", "").endswith("_with_tangent_jacobians")
    quat_out = tangent and list(outs.values()) == [[4]]
    errs += _kind_errors(doc["outputs"])
    for a in doc["inputs"]:
        cols = 3 if tangent and a["shape"] == [4] else size(a["shape"])
        want = [3 if quat_out else out_size, cols]
        if jacs.get(f"d_{a['name']}") != want:
            errs.append(f"header: jacobian d_{a['name']} should have shape {want}, has {jacs.get('d_' + a['name'])}")
    seen: set = set()
    for i, c in enumerate(cases):
        cid = c.get("id", f"#{i}") if isinstance(c, dict) else f"#{i}"
        e = _errors(c, case_schema, schema, [])
        if e:
            errs.append(f"case {cid!r}: {e}")
            continue
        if cid in seen:
            errs.append(f"case {cid!r}: the id is used by an earlier case (ids must be unique within the file)")
            break
        seen.add(cid)
        for field, shapes in (("inputs", ins), ("expected", outs)):
            got = c[field]
            for name, shape in shapes.items():
                if name not in got:
                    errs.append(f"case {cid!r}: {field} is missing {name!r}")
                    continue
                v = got[name]
                if shape == [] and field == "inputs":
                    if isinstance(v, list):
                        errs.append(f"case {cid!r}: {field}[{name!r}] is a list, the header says a scalar")
                    continue
                n = len(v) if isinstance(v, list) else None
                if n != size(shape):
                    errs.append(
                        f"case {cid!r}: {field}[{name!r}] has {n if n is not None else 'a scalar, not'} "
                        f"values, the header says {size(shape)}"
                    )
            extra = set(got) - set(shapes)
            if extra:
                errs.append(f"case {cid!r}: {field} has unknown name(s) {sorted(extra)}")
        if c["jacobians"] is not None:
            for name, shape in jacs.items():
                v = c["jacobians"].get(name)
                if v is None:
                    errs.append(f"case {cid!r}: jacobians is missing {name!r}")
                elif len(v) != size(shape):
                    errs.append(f"case {cid!r}: jacobians[{name!r}] has {len(v)} values, the header says {size(shape)}")
                if name not in c["scales"]:
                    errs.append(f"case {cid!r}: scales is missing {name!r}")
        elif "jacobians_not_checked" not in c:
            errs.append(f"case {cid!r}: jacobians is null without a jacobians_not_checked reason")
        if errs:
            break
    return errs


def _kind_errors(outputs) -> list:
    """An output's ``represents`` kind against its shape (the schema has checked the word)."""
    errs = []
    for o in outputs:
        kind = o.get("represents")
        want = KIND_SHAPES.get(kind)
        if kind is not None and want is not None and o["shape"] != want:
            errs.append(f"header: output {o['name']!r} represents {kind!r}, which has shape {want}, not {o['shape']}")
    pair = [o["shape"] for o in outputs if o.get("represents") == "axis-angle"]
    if pair and pair != [[3], []]:
        errs.append(f"header: the 'axis-angle' outputs must be an axis [3] then an angle [], got shapes {pair}")
    return errs


def check_file(path, schema=None):
    """One-line errors for one vector file (bad JSON included), each prefixed by the file."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError) as exc:
        return [f"{path}: cannot read ({exc})"]
    except json.JSONDecodeError as exc:
        return [f"{path}: not valid JSON ({exc.msg} at line {exc.lineno} column {exc.colno})"]
    return [f"{path}: {e}" for e in check_doc(doc, schema, op=path.stem)]
