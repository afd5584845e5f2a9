"""`python -m conformance.report`: every generated target against the vector set.

The targets and their checks (the columns) come from generated/targets.json: one row per
operation, one column per check, each cell cases passed/total and the worst error in eps
of the target's precision (value / Jacobian).  The "c-runner" column is the standalone C
runner (conformance/c_runner/), which checks the C library from the hex-float text
mirrors of the vectors (made from the JSON into build/vectors-text/) with no Python in
its loop; "c" is the same library through ctypes.  Cases out of a target's range (its
precision, or its declared ordinary range) are counted apart, never as passed.
Exits 1 if any case of any target fails, 2 on a usage error or a missing build.

With ``--table FILE`` (how `make` runs it) the report goes to FILE and stdout gets a summary
a person reads at a glance: per target its cases passed/judged and worst errors, the verdict
line, and where the table is; the progress is one line on stderr.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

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


def worst(results, attr):
    """(the largest error of ``attr`` over the ops, its op), or None when no op has one."""
    found = [(getattr(r, attr), r.op) for r in results if getattr(r, attr) is not None]
    return max(found, key=lambda e: math.inf if math.isnan(e[0]) else e[0]) if found else None


def verdict(results) -> tuple[bool, str]:
    """(any case failed, the last line: the verdict and the case checks passed)."""
    bad = any(not r.ok for rs in results.values() for r in rs)
    passed = sum(r.passed for rs in results.values() for r in rs)
    judged = sum(r.total - r.all.out_of_range for rs in results.values() for r in rs)
    return bad, f"{'FAILED' if bad else 'all targets conform'}: {passed} of {judged} case checks passed"


def full_report(names, tolerances, results, chosen) -> str:
    """The table, each failing op's worst case (the first 10) and the verdict line."""
    out = ["Conformance of the generated targets (cases passed/judged, worst error in eps value/Jacobian):\n"]
    out.append(table(names, tolerances, results))
    scalars = {c.id: c.precision.name for c in chosen if c.precision.name != "float64"}
    if scalars:
        out.append(
            "\nJudged at their own precision (eps of that format): " + ", ".join(f"{k} {v}" for k, v in scalars.items())
        )
    bad = [(t, r) for t, rs in results.items() for r in rs if not r.ok]
    for t, r in bad[:10]:
        if not r.failures:
            out.append(f"\n{t}: {r.op} not provided")
            continue
        f = r.worst_failures(1)[0]
        out.append(f"\n{t}: {r.op} fails at case {f.case!r} ({f.what}): {f.error:.3g} eps")
        if f.expected or f.got:
            out.append(f"  expected {f.expected}\n  got      {f.got}")
    out.append("\n" + verdict(results)[1])
    return "\n".join(out)


def summary(results, chosen, table_path) -> str:
    """A few lines from the same results as the table: per target (column) its cases
    passed/judged and worst errors with their ops, a failing target's failing ops and worst
    case, the verdict line and where the full table is."""
    precision = {c.id: c.precision.name for c in chosen}
    rows, failures = [], []
    for t, rs in results.items():
        passed = sum(r.passed for r in rs)
        judged = sum(r.total - r.all.out_of_range for r in rs)
        row = [t, f"{passed}/{judged}"]
        for label, attr in (("value", "worst_value"), ("Jacobian", "worst_jacobian")):
            w = worst(rs, attr)
            row.append("" if w is None else f"{label} {w[0]:.2f} ({w[1]})")
        extra = [f"{precision[t]} eps"] if precision[t] != "float64" else []
        failing = [r for r in rs if not r.ok]
        if failing:
            more = f" and {len(failing) - 4} more" if len(failing) > 4 else ""
            extra.append("FAIL: " + ", ".join(r.op for r in failing[:4]) + more)
            with_case = next((r for r in failing if r.failures), None)
            if with_case is None:
                failures.append(f"  {t}: {failing[0].op} not provided")
            else:
                f = with_case.worst_failures(1)[0]
                failures.append(f"  {t}: {with_case.op} fails worst at case {f.case!r} ({f.what}): {f.error:.3g} eps")
        rows.append(row + ["; ".join(extra)])
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["Conformance per target: cases passed/judged, worst error in eps (its op):"]
    lines += ["  " + "  ".join(x.ljust(w) for x, w in zip(r, widths)).rstrip() for r in rows]
    lines += failures
    lines.append(verdict(results)[1])
    lines.append(f"full table: {table_path}")
    return "\n".join(lines)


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
    ap.add_argument(
        "--table",
        type=Path,
        metavar="FILE",
        help="write the report to FILE and print a summary instead (progress: one line on stderr)",
    )
    args = ap.parse_args(argv)
    chosen = [c for c in all_checks if not args.target or c.id in args.target]
    one_line = args.table is not None
    started_all = time.perf_counter()
    try:
        names = op_names()
        tolerances = {n: load(n)["tolerance_eps"] for n in names}
        results = {}
        if one_line:
            print(
                f"check: {len(chosen)} target{'s' * (len(chosen) != 1)} x {len(names)} ops:",
                end="",
                file=sys.stderr,
                flush=True,
            )
        for k, c in enumerate(chosen, 1):
            started = time.perf_counter()
            results[c.id] = targets.run(c, names)
            # progress on stderr, so that stdout stays the table (or the summary)
            took = time.perf_counter() - started
            if one_line:
                print(f"{',' if k > 1 else ''} {c.id} {took:.1f} s", end="", file=sys.stderr, flush=True)
            else:
                print(
                    f"  check [{k}/{len(chosen)}] {c.id:12s} {len(names)} ops, {took:5.1f} s",
                    file=sys.stderr,
                    flush=True,
                )
    except ConformanceError as exc:
        if one_line:
            print(file=sys.stderr)
        print(f"report: {exc}", file=sys.stderr)
        return 2
    text = full_report(names, tolerances, results, chosen)
    bad, _ = verdict(results)
    if not one_line:
        print(text)
        return 1 if bad else 0
    print(f" ({time.perf_counter() - started_all:.0f} s)", file=sys.stderr, flush=True)
    args.table.parent.mkdir(parents=True, exist_ok=True)
    new = args.table.with_name(args.table.name + ".new")
    new.write_text(text + "\n")
    os.replace(new, args.table)
    print(summary(results, chosen, args.table))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
