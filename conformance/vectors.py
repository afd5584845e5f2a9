"""The conformance vector set: every case of every spec entry with its expected outputs and
Jacobians, computed from the spec at 60 digits and rounded once to the nearest double.

  python -m conformance.vectors            rewrite conformance/vectors/*.json
  python -m conformance.vectors --check    fail (exit 1) if the checked-in set is stale
  python -m conformance.vectors --mirror   only rewrite the .txt mirrors from the .json files

Beside each <op>.json sits <op>.txt, the same vectors as plain lines with C99 hex floats
(exact, read with strtod) for the standalone C runner, conformance/c_runner/; its format
is described in ``mirror_text``.  It is derived from the JSON text alone, so both stay in
step and --check checks both.

File format (see conformance/vectors.schema.json): one JSON file per operation; numbers
are shortest round-trip decimal doubles, non-finite values the strings "nan", "inf",
"-inf".  Each case has the scale its errors are measured against ("scales", in the same
units as the values), so every runner computes error = max|got - expected| / (eps scale)
with eps = 2^-52 and compares it with the operation's tolerance in eps.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import mpmath

HERE = Path(__file__).resolve().parent
VECTOR_DIR = HERE / "vectors"
FORMAT = "quatspec-vectors/1"
RANGE_DEFECTS: list = []  # (op, case id, entries): Jacobians lost to the double range


def encode(x):
    """A double for JSON: a number that round-trips, or "nan"/"inf"/"-inf"."""
    f = float(x)
    if math.isnan(f):
        return "nan"
    if math.isinf(f):
        return "inf" if f > 0 else "-inf"
    return f


def decode(x):
    if isinstance(x, str):
        if x in ("nan", "inf", "-inf"):
            return float(x)
        raise ValueError(f"not a number: {x!r}")
    return float(x)


def build_op(op) -> dict:
    from . import compare, reference
    from .cases import cases_for
    from .ranges import beyond_ordinary

    cases = []
    for c in cases_for(op):
        before = len(reference.OVERFLOW_FINDINGS)
        outs, jacs = reference.evaluate(op.name, c.inputs, with_jacobians=True)
        found = reference.OVERFLOW_FINDINGS[before:]
        value_defect = any(i < op.out_size for _, _, i, _, _ in found)
        jac_range_defect = bool(found) and not value_defect
        tags = list(c.tags)
        if beyond_ordinary(op.name, c.inputs):  # a target covering the ordinary range skips it
            tags = sorted(set(tags) | {"full-range"})
        if found:
            # The spec's printed program loses a representable result to the double range
            # here (reference OVERFLOW_CHECK): a spec numerics defect.  The expected value
            # stays what the printed program gives under IEEE 754 (what every target must
            # give); the case is tagged "range-defect" and listed by the vector build.  A
            # Jacobian-only defect leaves the Jacobian unchecked ("jac n/c", never passed).
            tags = sorted(set(tags) | {"range-defect"})
            RANGE_DEFECTS.append((op.name, c.id, "value" if value_defect else "jacobian", len(found)))
        custom = reference.error_scale(op.name, c.inputs)
        flat = [x for a in op.outputs for x in outs[a.name]]
        finite = [abs(x) for x in flat if not (mpmath.isnan(x) or mpmath.isinf(x))]
        value_scale = custom if custom is not None else max(finite, default=mpmath.mpf(0))
        scales = {"value": encode(max(value_scale, compare.TINY))}
        entry: dict = {
            "id": c.id,
            "tags": tags,
            "inputs": {k: ([encode(x) for x in v] if isinstance(v, list) else encode(v)) for k, v in c.inputs.items()},
            "expected": {k: [encode(x) for x in v] for k, v in outs.items()},
        }
        # Derivatives at subnormal inputs divide by |q|^3 ~ 1e-970 (inf) and multiply by
        # exact zeros: whether an entry is 0 or NaN there depends on the order of those
        # products, which common-subexpression elimination changes; not checked.
        subnormal = "bad-input" in c.tags and "subnormal" in c.tags
        if c.jacobian_checked and not jac_range_defect and not subnormal:
            entry["jacobians"] = {k: [encode(x) for x in v] for k, v in jacs.items()}
            for a in op.inputs:
                key = f"d_{a.name}"
                v = c.inputs[a.name]
                s = compare.jacobian_scale(jacs[key], value_scale, [v] if a.shape == () else v, custom is not None)
                scales[key] = encode(max(s, compare.TINY))
        else:
            entry["jacobians"] = None
            entry["jacobians_not_checked"] = (
                "the spec's printed Jacobian over- or underflows here while the exact one is "
                "representable (spec numerics defect, see conformance.reference OVERFLOW_CHECK)"
                if jac_range_defect
                else "derivative at a subnormal input: 0 or NaN (inf * 0) depends on evaluation order"
                if subnormal
                else "near the entry's singular set (see tags)"
            )
        entry["scales"] = scales
        cases.append(entry)
    return {
        "format": FORMAT,
        "op": op.name,
        "doc": op.doc,
        "seed_equation": op.eq,
        "singular": op.singular,
        "tolerance_eps": op.tolerance_eps,
        "eps": 2.0**-52,
        "digits": reference.DIGITS,
        "inputs": [{"name": a.name, "shape": list(a.shape)} for a in op.inputs],
        "outputs": [{"name": a.name, "shape": list(a.shape)} for a in op.outputs],
        "jacobians": [{"name": f"d_{a.name}", "shape": [op.out_size, a.size]} for a in op.inputs],
        "cases": cases,
    }


def dumps(doc) -> str:
    """One case per line: stable, diff-friendly, still plain JSON."""
    head = {k: v for k, v in doc.items() if k != "cases"}
    lines = [json.dumps(head, separators=(",", ":"))[:-1] + ',"cases":[']
    lines += [json.dumps(c, separators=(",", ":")) + "," for c in doc["cases"]]
    if doc["cases"]:
        lines[-1] = lines[-1][:-1]
    lines.append("]}")
    return "\n".join(lines) + "\n"


MIRROR_FORMAT = "quatspec-vectors-txt/1"


def _hex(x) -> str:
    f = decode(x)
    return f.hex() if math.isfinite(f) else repr(f)  # nan, inf, -inf: strtod reads them too


def mirror_text(doc) -> str:
    """The line-oriented mirror of one vector document (what conformance/c_runner reads).

    Line by line, fields separated by single spaces, every double in C99 hex (%a):

      quatspec-vectors-txt/1
      op <name>
      tolerance_eps <hex>
      inputs <n> <name> <size> ...        (size 0 marks a scalar argument)
      outputs <n> <name> <size> ...
      cases <count>
      case <id>                           (the id is the rest of the line, spaces included)
      in <all inputs, concatenated in header order>
      out <all expected outputs, concatenated>
      scale <value scale>
      jac <d_arg name> <scale> <values...>   (one line per input; absent if not checked)
      nojac                                  (instead of the jac lines when not checked)
      end
    """

    def ident(t):
        if "\n" in t or "\r" in t:
            raise ValueError(f"case id {t!r} has a line break")
        return t

    def row(vals):
        return " ".join(_hex(x) for x in vals)

    lines = [MIRROR_FORMAT, f"op {doc['op']}", f"tolerance_eps {_hex(doc['tolerance_eps'])}"]
    for key in ("inputs", "outputs"):
        parts = [f"{a['name']} {_size(a['shape']) if a['shape'] else 0}" for a in doc[key]]
        lines.append(f"{key} {len(doc[key])} " + " ".join(parts))
    lines.append(f"cases {len(doc['cases'])}")
    for c in doc["cases"]:
        lines.append(f"case {ident(c['id'])}")
        ins = []
        for a in doc["inputs"]:
            v = c["inputs"][a["name"]]
            ins += v if isinstance(v, list) else [v]
        lines.append("in " + row(ins))
        lines.append("out " + row(x for o in doc["outputs"] for x in c["expected"][o["name"]]))
        lines.append("scale " + _hex(c["scales"]["value"]))
        if c["jacobians"] is None:
            lines.append("nojac")
        else:
            for a in doc["inputs"]:
                k = f"d_{a['name']}"
                lines.append(f"jac {k} {_hex(c['scales'][k])} " + row(c["jacobians"][k]))
        lines.append("end")
    return "\n".join(lines) + "\n"


def _size(shape):
    n = 1
    for d in shape:
        n *= d
    return n


def with_mirrors(files):
    """{name.json: text} -> the same plus {name.txt: mirror}."""
    out = dict(files)
    for n, text in files.items():
        out[n[:-5] + ".txt"] = mirror_text(json.loads(text))
    return out


def build_all(names=None, log=print):
    import spec

    out = {}
    for name, op in spec.OPS.items():
        if names and name not in names:
            continue
        t = time.perf_counter()
        out[f"{name}.json"] = dumps(build_op(op))
        log(f"  vectors {name:24s} {time.perf_counter() - t:5.1f} s")
    return out


class VectorFileError(SystemExit):
    """A vector file that is missing, not JSON, or not in the format: one line naming it."""


def load(name: str, directory: Path = VECTOR_DIR, validate: bool = True) -> dict:
    """Load one operation's vectors, with a one-line error naming the file (and case) on bad
    input: not JSON, or (with ``validate``) not matching vectors.schema.json and its shapes."""
    path = Path(directory) / f"{name}.json"
    try:
        doc = json.loads(path.read_text())
    except FileNotFoundError:
        raise VectorFileError(f"{path}: no vectors for operation {name!r}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise VectorFileError(f"{path}: cannot read ({exc})") from None
    except json.JSONDecodeError as exc:
        raise VectorFileError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    if validate:
        from .schema import check_doc

        errs = check_doc(doc)
        if errs:
            raise VectorFileError(f"{path}: {errs[0]}")
    return doc


def _report_range_defects():
    if RANGE_DEFECTS:
        from collections import Counter

        by_op = Counter((name, kind) for name, _, kind, _ in RANGE_DEFECTS)
        print(
            f"vectors: {len(RANGE_DEFECTS)} case(s) tagged range-defect (the spec's printed program"
            " loses a representable result to the double range):",
            file=sys.stderr,
        )
        for (name, kind), n in sorted(by_op.items()):
            print(f"  {name}: {n} case(s), {kind}", file=sys.stderr)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m conformance.vectors", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--check", action="store_true", help="fail if the checked-in vectors are stale")
    ap.add_argument("--op", action="append", help="only this operation (repeatable)")
    ap.add_argument("--mirror", action="store_true", help="only rewrite the .txt mirrors of the .json files")
    args = ap.parse_args(argv)
    if args.mirror:
        import spec

        names = [n for n in spec.OPS if not args.op or n in args.op]
        files = with_mirrors({f"{n}.json": (VECTOR_DIR / f"{n}.json").read_text() for n in names})
        files = {n: t for n, t in files.items() if n.endswith(".txt")}
    else:
        files = with_mirrors(build_all(args.op))
        _report_range_defects()
    if args.check:
        stale = [
            n for n, text in files.items() if not (VECTOR_DIR / n).exists() or (VECTOR_DIR / n).read_text() != text
        ]
        if stale:
            print(f"conformance vectors are stale: {', '.join(stale)}; run `make vectors`", file=sys.stderr)
            return 1
        print("conformance vectors are current")
        return 0
    VECTOR_DIR.mkdir(exist_ok=True)
    for n, text in files.items():
        (VECTOR_DIR / n).write_text(text)
    print(f"wrote {len(files)} vector files (JSON and .txt mirrors) to {VECTOR_DIR}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
