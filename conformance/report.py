"""`python -m conformance.report`: every generated target against the vector set.

The targets and their checks (the columns) come from generated/targets.json: one row per
operation, one column per check, each cell cases passed/total and the worst error in eps
of the target's precision (value / Jacobian).  The "c-runner" column is the standalone C
runner (conformance/c_runner/), which checks the C library from the .txt mirrors with no
Python in its loop; "c" is the same library through ctypes.  Cases out of a target's range
(its precision, or its declared ordinary range) are counted apart, never as passed.
Exits 1 if any case of any target fails, 2 on a usage error or a missing build.
"""

from __future__ import annotations

import argparse
import sys
import time

from . import targets
from .errors import ConformanceError
from .vector_io import load, op_names


def cell(r) -> str:
    if not r.provided:
        return "not provided"
    jac = "-" if r.worst_jacobian is None else f"{r.worst_jacobian:.2f}"
    judged = r.total - r.all.out_of_range
    val = "-" if r.worst_value is None else f"{r.worst_value:.2f}"
    text = f"{r.passed}/{judged} {val}/{jac}"
    if r.jacobians_not_checked:
        text += f" ({r.jacobians_not_checked} jac n/c)"
    if r.all.out_of_range:
        text += f" ({r.all.out_of_range} out of range)"
    return text if r.ok else "FAIL " + text


def table(names, tolerances, results_by_check) -> str:
    head = ["op", "tol"] + list(results_by_check)
    rows = []
    for i, name in enumerate(names):
        rows.append([name, f"{tolerances[name]:g}"] + [cell(rs[i]) for rs in results_by_check.values()])
    widths = [max(len(str(x)) for x in col) for col in zip(head, *rows)]
    fmt = lambda r: "| " + " | ".join(str(x).ljust(w) for x, w in zip(r, widths)) + " |"
    return "\n".join([fmt(head), "|" + "|".join("-" * (w + 2) for w in widths) + "|"] + [fmt(r) for r in rows])


def main(argv=None) -> int:
    try:
        all_checks = targets.checks()
    except ConformanceError as exc:
        print(f"report: {exc}", file=sys.stderr)
        return 2
    ap = argparse.ArgumentParser(prog="python -m conformance.report", description=__doc__)
    ap.add_argument(
        "--target", action="append", choices=[c.id for c in all_checks], help="only these checks (default: all)"
    )
    args = ap.parse_args(argv)
    chosen = [c for c in all_checks if not args.target or c.id in args.target]
    try:
        names = op_names()
        tolerances = {n: load(n)["tolerance_eps"] for n in names}
        results = {}
        for k, c in enumerate(chosen, 1):
            started = time.perf_counter()
            results[c.id] = targets.run(c, names)
            # progress on stderr, one line per target, so that stdout stays the table
            print(
                f"  check [{k}/{len(chosen)}] {c.id:12s} {len(names)} ops, {time.perf_counter() - started:5.1f} s",
                file=sys.stderr,
                flush=True,
            )
    except ConformanceError as exc:
        print(f"report: {exc}", file=sys.stderr)
        return 2
    print("Conformance of the generated targets (cases passed/judged, worst error in eps value/Jacobian):\n")
    print(table(names, tolerances, results))
    scalars = {c.id: c.precision.name for c in chosen if c.precision.name != "float64"}
    if scalars:
        print(
            "\nJudged at their own precision (eps of that format): " + ", ".join(f"{k} {v}" for k, v in scalars.items())
        )
    bad = [(t, r) for t, rs in results.items() for r in rs if not r.ok]
    for t, r in bad[:10]:
        if not r.failures:
            print(f"\n{t}: {r.op} not provided")
            continue
        f = r.worst_failures(1)[0]
        print(f"\n{t}: {r.op} fails at case {f.case!r} ({f.what}): {f.error:.3g} eps")
        if f.expected or f.got:
            print(f"  expected {f.expected}\n  got      {f.got}")
    checks_passed = sum(r.passed for rs in results.values() for r in rs)
    checks_judged = sum(r.total - r.all.out_of_range for rs in results.values() for r in rs)
    print(f"\n{'FAILED' if bad else 'all targets conform'}: {checks_passed} of {checks_judged} case checks passed")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
