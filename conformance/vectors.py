"""The conformance vector set: every case of every spec entry with its expected outputs and
Jacobians, computed from the spec at 60 digits and rounded once to the nearest double.

  python -m conformance.vectors            rewrite conformance/vectors/ (JSON, index)
                                           and conformance/vectors/float32/
  python -m conformance.vectors --check    fail (exit 1) if the checked-in set is stale
                                           (every case computed again, ~2 min: `make vectors-check`)
  python -m conformance.vectors --check --sample
                                           the same question in seconds (what the test suite
                                           asks): the digests in index.json against the
                                           sources and the files, and a sample of every op's
                                           cases computed again (see "What the set is built from")
  python -m conformance.vectors --mirror   only write the hex-float text mirrors of the .json
                                           files, into build/vectors-text/ (`make vectors-text`;
                                           with --out DIR: beside DIR's JSON)
  python -m conformance.vectors --spec my_residuals.py --out DIR
                                           the vectors of a user's spec module (spec.user) in
                                           DIR, from the same input pools and at the same 60
                                           digits (docs/your-own-functions.md); --op NAME
                                           picks entries (the file's, else quatspec's)

The files: <op>.json (format in conformance/vector_io.py and vectors.schema.json) and
index.json, the operations in catalog order; once for float64 (conformance/vectors/) and
once for float32 (conformance/vectors/float32/: the same cases with their inputs rounded
to float and the expected values of the spec at those inputs, see conformance/judge.py).
The hex-float mirror <op>.txt the standalone C runner reads is not one of them: it is
made from the JSON at build time (conformance/mirror.py).  Each case carries the scale
its errors are measured against ("scales"), so every judge (conformance/judge.py,
runner.c) computes error = max|got - expected| / (eps scale) and compares it with the
op's tolerance in eps.

What the set is built from: quatspec's index.json records ``built_from``, the SHA-256 of
the sources the vectors are computed from (:func:`sources`: every module of spec/ and
conformance/ that this module reaches, function-local imports included) and of the files
written (every vector file but that index).  ``--check --sample`` then answers "is the
set stale?" without computing all of it: the sources digest says nothing they are made
from changed since they were written, the files digest that no file changed since (any
byte of any vector or float32 file), and a sample of every op's cases computed
again (:func:`sample`: the first case of every kind, i.e. of every tag set, and every
``SAMPLE_EVERY``-th case; header, case ids and order in full) says the files are what these
sources give in this environment (mpmath and SymPy are not in the digest: the sample is
what checks them).  The full ``--check`` computes every case, as the writer does.
"""

from __future__ import annotations

import argparse
import ast
import hashlib
import json
import math
import multiprocessing
import os
import sys
import time
from collections import Counter
from collections.abc import Iterable
from pathlib import Path

import mpmath

from . import catalog, judge, reference
from .cases import cases_for, convention_tie, represents
from .errors import ConformanceError
from .mirror import write_mirrors
from .ranges import beyond_ordinary
from .vector_io import FORMAT, INDEX, VECTOR_DIR, decode, dumps, encode, index_text, vector_dir

ROOT = Path(__file__).resolve().parent.parent

TINY = 2.0**-1022  # the smallest scale a case gets (a subnormal result counts its spacing)
RANGE_DEFECTS: list = []  # (op, case id, "value" | "jacobian", findings): lost to the double range


def _finite(x) -> bool:
    return not (mpmath.isnan(x) or mpmath.isinf(x))


def jacobian_scale(expected, value_scale, arg_values, custom=False):
    """Scale for d out / d arg: its largest entry, but at least |out| / max(|arg|, 1),
    the size a derivative has when out is known to |out| eps (e.g. d slerp/dt at q0 = q1 is
    log(q1 q0*), exactly tiny but only known to eps).  For entries with their own
    ``error_scale`` (omega_* in 1/dt) the argument's own size is used: scale / |arg|."""
    big = max((abs(mpmath.mpf(e)) for e in expected if _finite(mpmath.mpf(e))), default=mpmath.mpf(0))
    size = max((abs(mpmath.mpf(a)) for a in arg_values), default=mpmath.mpf(0))
    if value_scale is None or not _finite(size):
        return big
    if custom:
        return big if size == 0 else max(big, mpmath.mpf(value_scale) / size)
    return max(big, mpmath.mpf(value_scale) / max(size, 1))


def _not_checked_reason(jac_range_defect, subnormal):
    if jac_range_defect:
        return (
            "the spec's printed Jacobian over- or underflows here while the exact one is "
            "representable (spec numerics defect, see conformance.reference OVERFLOW_FINDINGS)"
        )
    if subnormal:
        return "derivative at a subnormal input: 0 or NaN (inf * 0) depends on evaluation order"
    return "near the entry's singular set (see tags)"


def _entry(op, cid, tags, inputs, jacobian_checked, tiny) -> dict:
    """One case of a vector document: the spec at ``inputs`` (60 digits), with scales."""
    before = len(reference.OVERFLOW_FINDINGS)
    outs, jacs = reference.evaluate(op.name, inputs, with_jacobians=True)
    found = reference.OVERFLOW_FINDINGS[before:]
    value_defect = any(i < op.out_size for _, _, i, _, _ in found)
    jac_range_defect = bool(found) and not value_defect
    tags = list(tags)
    if beyond_ordinary(op.name, inputs):  # a target that covers the ordinary range skips it
        tags = sorted(set(tags) | {"full-range"})
    if convention_tie(op, inputs, outs, jacs):  # the exact answer is where the convention chooses
        tags = sorted(set(tags) | {"tie"})
    if found:
        # The spec's printed program loses a representable result to the double range
        # here: a spec numerics defect.  The expected value stays what the printed
        # program gives under IEEE 754 (what every target must give); the case is
        # tagged "range-defect" and listed by the vector build.  A Jacobian-only defect
        # leaves the Jacobian unchecked ("jac n/c", never passed).
        tags = sorted(set(tags) | {"range-defect"})
        RANGE_DEFECTS.append((op.name, cid, "value" if value_defect else "jacobian", len(found)))
    custom = reference.error_scale(op.name, inputs)
    flat = [x for a in op.outputs for x in outs[a.name]]
    finite = [abs(x) for x in flat if _finite(x)]
    value_scale = custom if custom is not None else max(finite, default=mpmath.mpf(0))
    scales = {"value": encode(max(value_scale, tiny))}
    entry: dict = {
        "id": cid,
        "tags": tags,
        "inputs": {k: ([encode(x) for x in v] if isinstance(v, list) else encode(v)) for k, v in inputs.items()},
        "expected": {k: [encode(x) for x in v] for k, v in outs.items()},
    }
    # Derivatives at subnormal inputs divide by |q|^3 ~ 1e-970 (inf) and multiply by
    # exact zeros: whether an entry is 0 or NaN there depends on the order of those
    # products, which common-subexpression elimination changes; not checked.
    subnormal = "bad-input" in tags and "subnormal" in tags
    if jacobian_checked and not jac_range_defect and not subnormal:
        entry["jacobians"] = {k: [encode(x) for x in v] for k, v in jacs.items()}
        for a in op.inputs:
            key = f"d_{a.name}"
            v = inputs[a.name]
            js = jacobian_scale(jacs[key], value_scale, [v] if a.shape == () else v, custom is not None)
            scales[key] = encode(max(js, tiny))
    else:
        entry["jacobians"] = None
        entry["jacobians_not_checked"] = _not_checked_reason(jac_range_defect, subnormal)
    entry["scales"] = scales
    return entry


def _euler(op) -> dict:
    """The axes of an "euler" output: {"euler": {"frame": ..., "sequence": ...}} (the spec
    entry's euler_sequence, or its base entry's for a tangent document)."""
    seq = getattr(op, "euler_sequence", None) or getattr(getattr(op, "base", None), "euler_sequence", None)
    return {"euler": {"frame": seq[0], "sequence": seq[1]}} if seq else {}


def _header(op, precision) -> dict:
    kinds = represents(op)
    return {
        "format": FORMAT,
        "op": op.name,
        "precision": precision.name,
        "doc": op.doc,
        "seed_equation": op.eq,
        "singular": op.singular,
        "tolerance_eps": op.tolerance_eps,
        "eps": precision.eps,
        "digits": reference.DIGITS,
        "inputs": [{"name": a.name, "shape": list(a.shape)} for a in op.inputs],
        # with what an output is ("represents": spec.registry.REPRESENTS_KINDS) where the entry says
        "outputs": [
            {
                "name": a.name,
                "shape": list(a.shape),
                **({"represents": kinds[a.name]} if a.name in kinds else {}),
                **(_euler(op) if kinds.get(a.name) == "euler" else {}),
            }
            for a in op.outputs
        ],
        "jacobians": [
            {"name": f"d_{a.name}", "shape": list(shape)}
            for a, shape in zip(op.inputs, getattr(op, "jacobian_shapes", [(op.out_size, a.size) for a in op.inputs]))
        ],
        # the function that computes the case when it is not <op>_with_jacobians
        **({"function": op.function} if hasattr(op, "function") else {}),
    }


def _out_of_range(entry, reason):
    entry = dict(entry, tags=sorted(set(entry["tags"]) | {judge.OUT_OF_RANGE_TAG}))
    entry["out_of_range"] = reason
    return entry


def _near_singular(op, inputs, eps) -> bool:
    """The entry's near_singular predicate at precision ``eps`` (predicates written for
    double only take the inputs)."""
    import inspect

    if len(inspect.signature(op.near_singular).parameters) > 1:
        return bool(op.near_singular(inputs, eps))
    return bool(op.near_singular(inputs))


def _float32_entry(op, c, entry64) -> dict:
    """The case for a float32 implementation: its inputs rounded to float and the spec at
    those rounded inputs; out of range if an input is not held to float's precision
    (judge.Precision.represents), or an expected value or Jacobian entry exceeds FLT_MAX."""
    p = judge.FLOAT32
    for name, v in c.inputs.items():
        bad = [x for x in (v if isinstance(v, list) else [v]) if not p.represents(x)]
        if bad:
            return _out_of_range(entry64, f"input {name} has {bad[0]!r}, not representable in float32")
    rounded = {k: ([p.round(x) for x in v] if isinstance(v, list) else p.round(v)) for k, v in c.inputs.items()}
    if op.rounding_decided is not None and op.rounding_decided(rounded, p.eps):
        return _out_of_range(
            entry64,
            f"at {p.name} precision rounding decides which side of a jump the value takes (spec field rounding_decided)",
        )
    # what is near-singular depends on the precision: where the Jacobian jumps within rounding
    near = op.near_singular is not None and _near_singular(op, rounded, p.eps)
    if rounded == c.inputs and not (near and entry64["jacobians"] is not None):
        entry = dict(entry64, scales={k: encode(max(decode(x), p.tiny)) for k, x in entry64["scales"].items()})
    else:
        tags = sorted(set(entry64["tags"]) | ({"near-singular"} if near else set()))
        entry = _entry(op, c.id, tags, rounded, entry64["jacobians"] is not None and not near, p.tiny)
    for what in ("expected", "jacobians"):
        for name, vals in (entry[what] or {}).items():
            big = [x for x in map(decode, vals) if math.isfinite(x) and abs(x) > p.max]
            if big:
                return _out_of_range(entry, f"{what} {name} has {big[0]!r}, beyond float32's range")
    return entry


def build_op(op, precisions=(judge.FLOAT64,)) -> dict:
    """{precision name: vector document} of spec entry ``op``."""
    cases = cases_for(op)
    entries = [_entry(op, c.id, c.tags, c.inputs, c.jacobian_checked, TINY) for c in cases]
    docs = {}
    for precision in precisions:
        if precision is judge.FLOAT64:
            docs[precision.name] = {**_header(op, precision), "cases": entries}
        else:
            docs[precision.name] = {
                **_header(op, precision),
                "cases": [_float32_entry(op, c, e) for c, e in zip(cases, entries)],
            }
    return docs


PRECISIONS = (judge.FLOAT64, judge.FLOAT32)


def _build_one(name):
    """(name, {precision: JSON text}, range defects, seconds) of one op (a pool task)."""
    start, t = len(RANGE_DEFECTS), time.perf_counter()
    docs = build_op(catalog.entry(name), PRECISIONS)
    return name, {p: dumps(d) for p, d in docs.items()}, RANGE_DEFECTS[start:], time.perf_counter() - t


def build_all(names=None, log=print, jobs=None) -> dict:
    """{path relative to conformance/vectors: text} of the JSON files of every precision
    (every op, or those in ``names``), built by ``jobs`` processes (default: one per CPU;
    the ops are independent and each is seeded by its name, so the result is the same);
    the ops are those of conformance.catalog (quatspec's documents, or a user's spec module)."""
    todo = [n for n in catalog.entries() if not names or n in names]
    jobs = max(1, min(len(todo), jobs or os.cpu_count() or 1))
    out = {}
    results: Iterable
    if jobs == 1:
        results = map(_build_one, todo)
        pool = None
    else:
        pool = multiprocessing.get_context("fork").Pool(jobs)
        results = pool.imap(_build_one, todo)
    try:
        for name, texts, defects, seconds in results:
            if pool is not None:
                RANGE_DEFECTS.extend(defects)
            for pname, text in texts.items():
                out[_relative(pname, f"{name}.json")] = text
            log(f"  vectors {name:24s} {seconds:5.1f} s")
    finally:
        if pool is not None:
            pool.close()
            pool.join()
    return out


def _relative(precision_name, file_name) -> str:
    return str(vector_dir(Path("."), precision_name) / file_name)


# ------------------------------------------------------------ what the set is built from
def _module_file(dotted: str) -> Path | None:
    """The file of module ``dotted`` in this source tree (spec, conformance), else None."""
    base = ROOT.joinpath(*dotted.split("."))
    for path in (base.with_suffix(".py"), base / "__init__.py"):
        if path.is_file():
            return path
    return None


def _imports(path: Path) -> set:
    """The dotted names of every module ``path`` imports, anywhere in the file (function
    bodies too), with their parent packages (importing a.b runs a/__init__.py)."""
    package = list(path.relative_to(ROOT).with_suffix("").parts[:-1])
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            mod = ".".join(base + ([node.module] if node.module else []))
            names.add(mod)
            names |= {f"{mod}.{a.name}" for a in node.names}  # "from . import cases" imports a module
    return {".".join(n.split(".")[:k]) for n in names for k in range(1, n.count(".") + 2)}


def sources() -> list[Path]:
    """The files the vector set is computed from: this module, every module of the spec's
    group list (spec.GROUPS: spec/__init__.py imports them by name, which no import
    statement shows) and every module of this source tree they reach (spec/, the rest of
    conformance/), in path order."""
    import spec

    groups = [_module_file(f"spec.{g}") for g in spec.GROUPS]
    todo, seen = [Path(__file__).resolve(), *(g for g in groups if g is not None)], set()
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        todo += [f for f in map(_module_file, _imports(path)) if f is not None]
    return sorted(seen)


def _digest(items) -> str:
    """SHA-256 of (name, bytes) pairs, each framed by its name and length."""
    h = hashlib.sha256()
    for name, data in sorted(items):
        h.update(f"{name}\n{len(data)}\n".encode())
        h.update(data)
    return h.hexdigest()


def sources_digest() -> str:
    return _digest((p.relative_to(ROOT).as_posix(), p.read_bytes()) for p in sources())


def _set_names(everything) -> list:
    """Every file of quatspec's vector set, relative to its directory, but the float64
    index (which records the digests)."""
    names = [_relative(p.name, f"{n}.json") for p in PRECISIONS for n in everything]
    return names + [_relative(p.name, INDEX) for p in PRECISIONS if p is not judge.FLOAT64]


def files_digest(files: dict) -> str:
    """SHA-256 of the set's files ({relative name: text}, the float64 index left out)."""
    return _digest((n, t.encode()) for n, t in files.items() if n != _relative(judge.FLOAT64.name, INDEX))


def _with_built_from(files: dict, out: Path, everything) -> dict:
    """``files`` and the float64 index recording what the set is built from; the digest of
    the files covers the whole set (files not in ``files``, when only some ops were built,
    as they are in ``out``)."""
    whole = {n: files[n] if n in files else _read(out / n) for n in _set_names(everything)}
    built_from = {"sources": sources_digest(), "vectors": files_digest(whole)}
    return {**files, _relative(judge.FLOAT64.name, INDEX): index_text(everything, built_from)}


def _read(path: Path) -> str:
    try:
        return path.read_text()
    except FileNotFoundError:
        return ""


SAMPLE_EVERY = 16


def sample(op, cases) -> list[int]:
    """The indices of the cases ``--check --sample`` computes again: the first case of every
    kind (its tags, and whether it lies beyond the ordinary range), so every random,
    edge, paired, near-singular and bad-input class of every op is computed, and every
    ``SAMPLE_EVERY``-th case besides."""
    seen, chosen = set(), []
    for i, c in enumerate(cases):
        kind = (tuple(c.tags), beyond_ordinary(op.name, c.inputs))
        if kind not in seen or i % SAMPLE_EVERY == 0:
            seen.add(kind)
            chosen.append(i)
    return chosen


_DECODER = json.JSONDecoder()


def _case_id(line: str):
    """The id of a case line as ``dumps`` writes it (the entry's first key), else None."""
    if not line.startswith('{"id":'):
        return None
    try:
        cid, _ = _DECODER.raw_decode(line, 6)
    except ValueError:
        return None
    return cid if isinstance(cid, str) else None


def _check_sample_one(task):
    """(name, problems, cases computed, cases) of one op: its files of every precision
    against a fresh header, the full list of case ids and the sampled cases (a pool task)."""
    name, directory = task
    op = catalog.entry(name)
    cases = cases_for(op)
    chosen = sample(op, cases)
    entries64 = {
        i: _entry(op, cases[i].id, cases[i].tags, cases[i].inputs, cases[i].jacobian_checked, TINY) for i in chosen
    }
    problems = []
    for p in PRECISIONS:
        rel = _relative(p.name, f"{name}.json")
        lines = _read(vector_dir(directory, p.name) / f"{name}.json").split("\n")
        if lines[0] != dumps({**_header(op, p), "cases": []}).split("\n")[0]:
            problems.append(f"{rel}: the header")
            continue
        if len(lines) != len(cases) + 3 or lines[-2:] != ["]}", ""]:
            problems.append(f"{rel}: {len(lines) - 3} cases, the spec gives {len(cases)}")
            continue
        ids = [_case_id(line) for line in lines[1:-2]]
        if ids != [c.id for c in cases]:
            problems.append(f"{rel}: the case ids or their order")
            continue
        for i in chosen:
            e = entries64[i] if p is judge.FLOAT64 else _float32_entry(op, cases[i], entries64[i])
            if lines[i + 1] != json.dumps(e, separators=(",", ":")) + ("," if i < len(cases) - 1 else ""):
                problems.append(f"{rel}: case {cases[i].id}")
    return name, problems, len(chosen), len(cases)


def check_sample(directory: Path = VECTOR_DIR, names=None, jobs=None, log=print) -> list:
    """What is stale in quatspec's vector set in ``directory`` (an empty list: nothing),
    judged by the digests in its index.json and a sample of every op (or of ``names``)
    computed again; see the module docstring."""
    everything = list(catalog.entries())
    problems = []
    try:
        index = json.loads((directory / INDEX).read_text())
    except (OSError, ValueError):
        index = {}
    built_from = index.get("built_from") or {}
    if index.get("ops") != everything:
        problems.append(f"{INDEX}: not the catalog's operations in catalog order")
    if built_from.get("sources") != sources_digest():
        problems.append(
            f"{INDEX}: the vectors were built from other sources (spec/ or conformance/ changed since they were written)"
        )
    whole = {n: _read(directory / n) for n in _set_names(everything)}
    if built_from.get("vectors") != files_digest(whole):
        changed = [n for n, t in whole.items() if not t]
        problems.append(
            f"{INDEX}: the vector files are not those written with it"
            + (f" (missing: {', '.join(changed[:5])})" if changed else " (a file was changed or replaced since)")
        )
    todo = [(n, directory) for n in everything if not names or n in names]
    jobs = max(1, min(len(todo), jobs or os.cpu_count() or 1))
    computed = total = 0
    with multiprocessing.get_context("fork").Pool(jobs) as pool:
        for _, found, k, n in pool.imap(_check_sample_one, todo):
            problems += found
            computed, total = computed + k, total + n
    log(f"  sampled {computed} of {total} cases of {len(todo)} ops (each in float64 and float32)")
    return problems


def _report_range_defects():
    if RANGE_DEFECTS:
        by_op = Counter((name, kind) for name, _, kind, _ in RANGE_DEFECTS)
        print(
            f"vectors: {len(RANGE_DEFECTS)} case(s) tagged range-defect, float64 and float32 sets (the"
            " spec's printed program loses a representable result to the double range):",
            file=sys.stderr,
        )
        for (name, kind), n in sorted(by_op.items()):
            print(f"  {name}: {n} case(s), {kind}", file=sys.stderr)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m conformance.vectors", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--check", action="store_true", help="fail if the checked-in vectors are stale")
    ap.add_argument(
        "--sample",
        action="store_true",
        help="with --check: the digests in index.json and a sample of every op's cases instead of every case",
    )
    ap.add_argument("--op", action="append", help="only this operation (repeatable)")
    ap.add_argument(
        "--mirror", action="store_true", help="only write the text mirrors of the .json files (build/vectors-text/)"
    )
    ap.add_argument("--jobs", type=int, help="processes building the ops (default: one per CPU)")
    ap.add_argument("--spec", type=Path, help="the entries of this spec module (spec.user) instead of quatspec's")
    ap.add_argument("--out", type=Path, help="where the vectors go (default conformance/vectors; required with --spec)")
    args = ap.parse_args(argv)
    from spec import SpecError

    try:
        if args.spec is not None:
            if args.out is None:
                raise ConformanceError("--out DIR is required with --spec (the vectors are written there)")
            catalog.use_spec(args.spec, args.op)
            op_filter = None  # every entry chosen
        else:
            op_filter = args.op
        out = args.out or VECTOR_DIR
        everything = list(catalog.entries())
        names = [n for n in everything if not op_filter or n in op_filter]
        if args.sample:
            if not args.check or args.spec is not None or args.mirror:
                raise ConformanceError("--sample goes with --check, on quatspec's own set")
            stale = check_sample(out, op_filter, jobs=args.jobs)
            if stale:
                print(f"conformance vectors are stale: {'; '.join(stale[:20])}; run `make vectors`", file=sys.stderr)
                return 1
            print("conformance vectors are current (digests in index.json, and a sample computed again)")
            return 0
        if args.mirror:
            if args.check:
                raise ConformanceError("--mirror writes the mirrors from the JSON as it is: nothing to check")
            # every mirror rewritten (make calls this when a JSON file or the mirror's code changed)
            dirs = [write_mirrors(vector_dir(out, p), names, force=True) for p in PRECISIONS]
            print(f"wrote the text mirrors of {len(names)} operations (float64 and float32) to {dirs[0]}")
            return 0
        files = build_all(op_filter, jobs=args.jobs)
        _report_range_defects()
    except (SpecError, ConformanceError) as exc:
        print(f"vectors: {exc}", file=sys.stderr)
        return 2
    for p in PRECISIONS:
        files[_relative(p.name, INDEX)] = index_text(everything)
    if args.spec is None:  # quatspec's own set records what it is built from
        files = _with_built_from(files, out, everything)
    if args.check:
        stale = [n for n, text in files.items() if not (out / n).exists() or (out / n).read_text() != text]
        if stale:
            fix = "run `make vectors`" if args.spec is None else "run the command again without --check"
            print(f"conformance vectors are stale: {', '.join(stale)}; {fix}", file=sys.stderr)
            return 1
        print("conformance vectors are current")
        return 0
    for n, text in files.items():
        (out / n).parent.mkdir(parents=True, exist_ok=True)
        (out / n).write_text(text)
    print(f"wrote {len(files)} vector files (JSON and {INDEX}, float64 and float32) to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
