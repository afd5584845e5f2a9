"""Reading and writing the vector files (conformance/vectors/<op>.json and index.json).

File format (see conformance/vectors.schema.json): one JSON file per operation; numbers
are shortest round-trip decimal doubles, non-finite values the strings "nan", "inf",
"-inf".  Each case has the scale its errors are measured against ("scales", in the same
units as the values).  An output of the header may say what it is ("represents": rotation,
unit-quaternion, axis-angle, rotvec or euler; :func:`output_kinds`), so that a checker can
compare the answers the entry's contract makes equivalent (q and -q of a rotation) as equal.  ``index.json`` lists the operations in catalog order.  The set for
float64 is conformance/vectors/, the set for float32 (inputs rounded to float) is its
subdirectory float32/ (:func:`vector_dir`).  This module
needs neither the spec nor the oracle, so checking against existing vectors works from
the files alone.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from .errors import VectorFileError

__all__ = [
    "VECTOR_DIR",
    "VectorFileError",
    "decode",
    "decoded_inputs",
    "dumps",
    "encode",
    "load",
    "op_names",
    "output_kinds",
]

VECTOR_DIR = Path(__file__).resolve().parent / "vectors"
FORMAT = "quatspec-vectors/1"
INDEX = "index.json"
INDEX_FORMAT = "quatspec-vector-index/1"


def encode(x):
    """A double for JSON: a number that round-trips, or "nan"/"inf"/"-inf"."""
    f = float(x)
    if math.isnan(f):
        return "nan"
    if math.isinf(f):
        return "inf" if f > 0 else "-inf"
    return f


def decode(x) -> float:
    if isinstance(x, str):
        if x in ("nan", "inf", "-inf"):
            return float(x)
        raise ValueError(f"not a number: {x!r}")
    return float(x)


def decoded_inputs(case) -> dict:
    """A case's inputs as {name: float or list of floats}."""
    return {k: ([decode(x) for x in v] if isinstance(v, list) else decode(v)) for k, v in case["inputs"].items()}


def output_kinds(doc) -> dict:
    """{output name: kind} of a vector document (or its header): the "represents" of its
    outputs (vectors.schema.json), for the outputs that state one."""
    return {o["name"]: o["represents"] for o in doc.get("outputs", []) if "represents" in o}


def dumps(doc) -> str:
    """One case per line: stable, diff-friendly, still plain JSON."""
    head = {k: v for k, v in doc.items() if k != "cases"}
    lines = [json.dumps(head, separators=(",", ":"))[:-1] + ',"cases":[']
    lines += [json.dumps(c, separators=(",", ":")) + "," for c in doc["cases"]]
    if doc["cases"]:
        lines[-1] = lines[-1][:-1]
    lines.append("]}")
    return "\n".join(lines) + "\n"


def vector_dir(directory: Path = VECTOR_DIR, precision=None) -> Path:
    """The vector set for a precision (a judge.Precision or its name): ``directory`` itself
    for float64, its subdirectory ``float32`` for float32."""
    name = getattr(precision, "name", precision) or "float64"
    return Path(directory) if name == "float64" else Path(directory) / name


def index_text(names, built_from=None) -> str:
    """index.json: the operations in catalog order and, for quatspec's own set, what it was
    built from (``built_from``: digests of its sources and of its files, written by
    conformance.vectors and checked by ``python -m conformance.vectors --check --sample``)."""
    doc: dict = {"format": INDEX_FORMAT, "ops": list(names)}
    if built_from is not None:
        doc["built_from"] = built_from
    return json.dumps(doc, indent=1) + "\n"


def op_names(directory: Path = VECTOR_DIR) -> list:
    """The operations of a vector directory: in catalog order from its index.json, else
    every <op>.json in name order."""
    directory = Path(directory)
    index = directory / INDEX
    if index.is_file():
        try:
            doc = json.loads(index.read_text())
            names = doc["ops"]
            if doc.get("format") != INDEX_FORMAT or not all(isinstance(n, str) for n in names):
                raise ValueError
        except (OSError, ValueError, KeyError, TypeError):
            raise VectorFileError(f"{index}: not a {INDEX_FORMAT} index") from None
        return list(names)
    if not directory.is_dir():
        raise VectorFileError(f"{directory}: no such vector directory")
    return sorted(p.stem for p in directory.glob("*.json"))


def load(name: str, directory: Path = VECTOR_DIR, validate: bool = False) -> dict:
    """One operation's vectors, with a one-line error naming the file (and case) on bad
    input: missing, not JSON, for another operation, or (with ``validate``) not matching
    vectors.schema.json and its shapes."""
    path = Path(directory) / f"{name}.json"
    try:
        doc = json.loads(path.read_text())
    except FileNotFoundError:
        raise VectorFileError(f"{path}: no vectors for operation {name!r}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise VectorFileError(f"{path}: cannot read ({exc})") from None
    except json.JSONDecodeError as exc:
        raise VectorFileError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    if not isinstance(doc, dict):
        raise VectorFileError(f"{path}: not a vector document (a JSON object)")
    if doc.get("op") != name:
        raise VectorFileError(f"{path}: the file is for operation {doc.get('op')!r}, not {name!r}")
    if validate:
        from .schema import check_doc

        errs = check_doc(doc)
        if errs:
            raise VectorFileError(f"{path}: {errs[0]}")
    return doc


def load_header(name: str, directory: Path = VECTOR_DIR) -> dict:
    """An operation's vector document without its cases (read from the file's first line,
    which ``dumps`` writes as the header; the whole file if that fails)."""
    path = Path(directory) / f"{name}.json"
    try:
        with open(path) as f:
            first = f.readline()
        tail = ',"cases":[\n'
        if first.endswith(tail):
            head = json.loads(first[: -len(tail)] + "}")
            if head.get("op") == name and "outputs" in head:
                return head
    except (OSError, ValueError):
        pass
    doc = load(name, directory)
    return {k: v for k, v in doc.items() if k != "cases"}
