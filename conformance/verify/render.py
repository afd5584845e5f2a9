"""What verify prints and writes: the table, one summary line per failing op, the largest
errors with inputs, expected and got, the claims, and the JSON result."""

from __future__ import annotations

import math

from .. import judge
from ..vector_io import encode

JSON_FORMAT = "quatspec-verify/2"


def fmt(x) -> str:
    if x is None:
        return "-"
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf"
    return f"{x:.2f}" if x < 1000 else f"{x:.3g}"


def _tally(t) -> str:
    judged = t.total - t.out_of_range - t.outside_contract
    if judged == 0:
        return "-"
    return f"{t.passed}/{judged} {fmt(t.worst_value)}"


def status(r) -> str:
    if not r.provided:
        return "not provided"
    if r.no_case:
        return "no case"
    if r.ok:
        return "pass"
    return "DEFECT" if r.defect() else "FAIL"


def table(results) -> str:
    """One row per op; the "outside contract" column only when a contract left cases out."""
    contract = any(r.all.outside_contract for r in results)
    head = ["op", "tol", "status", "ordinary", "non-unit", "bad-input", "jac eps"]
    head += ["outside contract"] * contract + ["out of range"]
    rows = []
    for r in results:
        cats = [_tally(r.by_category[c]) if r.provided else "-" for c in judge.CATEGORIES]
        jac = fmt(r.worst_jacobian) if r.jacobians_provided else "-"
        outside = [str(r.all.outside_contract or "")] * contract
        rows.append([r.op, f"{r.tolerance_eps:g}", status(r), *cats, jac, *outside, str(r.all.out_of_range or "")])
    widths = [max(len(str(x)) for x in col) for col in zip(head, *rows)]

    def line(r):
        return "  ".join(str(x).ljust(w) for x, w in zip(r, widths)).rstrip()

    return "\n".join([line(head), line(["-" * w for w in widths])] + [line(r) for r in rows])


def _beyond(f) -> str:
    """What rounding explains of a failing case, and how that was told."""
    if f.judged_by == "unit norm":
        return "its norm is off by that much, and no rounding moves a unit output off the unit sphere"
    return f"condition number {fmt(f.conditioning)}"


def summary(r) -> str:
    """One line for a failing op: DEFECT when an ordinary case is far beyond what rounding
    of its inputs explains (judge.excess), else FAIL with how much of it rounding explains."""
    f = r.defect()
    tol = r.tolerance_eps
    if f is not None:
        line = (
            f"{r.op}: DEFECT: ordinary case {f.case!r} is {fmt(f.error)} eps off ({f.what}; tolerance {tol:g}, "
            f"{_beyond(f)}): {fmt(f.excess)} x what rounding of its inputs explains, not rounding"
        )
        return line + (f"\n  hint: {r.diagnosis.split(': ', 1)[1]}" if r.diagnosis else "")
    counts = ", ".join(f"{c} {r.by_category[c].failed}" for c in judge.CATEGORIES if r.by_category[c].failed)
    worst = r.worst_failures(1)[0]
    line = (
        f"{r.op}: {len(r.failures)} of {r.judged} cases fail ({counts}); "
        f"worst {fmt(worst.error)} eps at {worst.case!r} [{worst.category}] ({worst.what}; tolerance {tol:g})"
    )
    ordinary = [v for v in r.failures if v.category == "ordinary"]
    if ordinary:
        explained = r.explained()
        if len(explained) == len(ordinary):
            worst_c = max(explained, key=lambda v: v.conditioning or 0)
            line += (
                f"; every failing ordinary case is ill-conditioned, within what rounding of its inputs explains "
                f"(condition numbers up to {fmt(worst_c.conditioning)})"
            )
        elif explained:
            line += (
                f"; {len(explained)} of the {len(ordinary)} failing ordinary cases are within what rounding explains"
            )
    return line


def values(vals, number=lambda x: repr(float(x))) -> str:
    """A failing check's numbers as a list (a refusal message as it is); a Jacobian entry
    the implementation left unstated is None, one it only said is not finite NONFINITE."""
    if isinstance(vals, str):
        return vals
    return "[" + ", ".join(number(x) if x is not None and x is not judge.NONFINITE else repr(x) for x in vals) + "]"


def largest(r, n) -> str:
    lines = [f"{r.op}: the {min(n, len(r.failures))} largest errors of {len(r.failures)} failing cases"]
    for f in r.worst_failures(n):
        ins = ", ".join(f"{k}={values(v) if isinstance(v, list) else repr(v)}" for k, v in f.inputs.items())
        lines += [
            f"  {fmt(f.error)} eps  {f.what}  case {f.case!r} [{', '.join(f.tags)}]",
            f"      inputs   {ins}",
            f"      expected {values(f.expected)}",
            f"      got      {values(f.got)}",
        ]
    return "\n".join(lines)


def _num(x):
    return None if x is None else encode(x)


def _enc(x):
    if x is judge.NONFINITE:
        return "nonfinite"
    if isinstance(x, dict):
        return {k: _enc(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_enc(v) for v in x]
    if isinstance(x, float):
        return encode(x)
    return x


def _case(f) -> dict:
    return {
        "case": f.case,
        "tags": f.tags,
        "category": f.category,
        "what": f.what,
        "error_eps": _num(f.error),
        "excess": _num(f.excess),
        "conditioning": _num(f.conditioning),
        "judged_by": f.judged_by or None,
        "inputs": _enc(f.inputs),
        "expected": _enc(f.expected),
        "got": _enc(f.got),
    }


def _tally_json(t) -> dict:
    return {
        "total": t.total,
        "passed": t.passed,
        "failed": t.failed,
        "out_of_range": t.out_of_range,
        "outside_contract": t.outside_contract,
        "worst_value_eps": _num(t.worst_value),
        "worst_jacobian_eps": _num(t.worst_jacobian),
    }


def op_json(r) -> dict:
    return {
        "op": r.op,
        "status": r.status,
        "defect": r.defect() is not None,
        "tolerance_eps": r.tolerance_eps,
        "precision": r.precision,
        "passed": r.passed,
        "total": r.total,
        "out_of_range": r.all.out_of_range,
        "worst_value_eps": _num(r.worst_value),
        "worst_jacobian_eps": _num(r.worst_jacobian),
        "jacobians_provided": r.jacobians_provided,
        "jacobians_not_checked": r.jacobians_not_checked,
        "categories": {c: _tally_json(r.by_category[c]) for c in judge.CATEGORIES},
        "failing_cases": [_case(f) for f in r.worst_failures()],
        "first_failure": _case(r.failures[0]) if r.failures else None,
        "out_of_range_cases": [{"case": v.case, "reason": v.reason} for v in r.out_of_range],
        "outside_contract": r.all.outside_contract,
        "outside_contract_cases": [{"case": v.case, "reason": v.reason} for v in r.outside_contract],
        "contract": r.contract or None,
        "diagnosis": r.diagnosis,
    }


def counts(results) -> dict:
    return {s: sum(r.status == s for r in results) for s in ("pass", "fail", "not provided", "no case")}


def to_json(impl, precision, results, claims) -> dict:
    return {
        "format": JSON_FORMAT,
        "implementation": impl.name,
        "precision": precision.name,
        "conventions": impl.conventions,
        "notes": impl.notes,
        "summary": {**counts(results), "defect": sum(r.defect() is not None for r in results)},
        "claims": [
            {
                "function": c.claim.function,
                "about": c.claim.about,
                "documented": c.claim.documented,
                "code": c.code,
                "agrees": c.agrees,
                "sentence": c.sentence(),
            }
            for c in claims
        ],
        "ops": [op_json(r) for r in results],
    }
