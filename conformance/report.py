"""`python -m conformance.report`: every generated target against the vector set.

Prints one row per operation and one column per target: cases passed / total and the worst
error in eps (value / Jacobian).  The "c-runner" column is the standalone C runner
(build/c/qs_conformance, conformance/c_runner/), which checks the C library from the .txt
mirrors with no Python in its loop; "c" is the same library through ctypes.  Exits 1 if any
case of any target fails.
"""

from __future__ import annotations

import argparse
import sys
import time

import spec

from . import adapters
from .runner import check_all


def table(results_by_target) -> str:
    targets = list(results_by_target)
    head = ["op", "tol"] + targets
    rows = []
    for i, name in enumerate(spec.OPS):
        row = [name, f"{spec.OPS[name].tolerance_eps:g}"]
        for t in targets:
            r = results_by_target[t][i]
            if not r.provided:
                row.append("not provided")
                continue
            jac = "-" if r.worst_jacobian is None else f"{r.worst_jacobian:.2f}"
            cell = f"{r.passed}/{r.total} {r.worst_value:.2f}/{jac}"
            if r.jacobians_not_checked:
                cell += f" ({r.jacobians_not_checked} jac n/c)"
            if not r.ok:
                cell = "FAIL " + cell
            row.append(cell)
        rows.append(row)
    widths = [max(len(str(x)) for x in col) for col in zip(head, *rows)]
    fmt = lambda r: "| " + " | ".join(str(x).ljust(w) for x, w in zip(r, widths)) + " |"
    lines = [fmt(head), "|" + "|".join("-" * (w + 2) for w in widths) + "|"] + [fmt(r) for r in rows]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m conformance.report", description=__doc__)
    ap.add_argument(
        "--target",
        action="append",
        choices=sorted(adapters.GENERATED) + ["c-runner"],
        help="only these targets (default: all)",
    )
    args = ap.parse_args(argv)
    names = args.target or list(adapters.GENERATED) + ["c-runner"]
    results = {}
    for k, t in enumerate(names, 1):
        started = time.perf_counter()
        if t == "c-runner":
            by_op = adapters.c_runner_results()
            missing = [n for n in spec.OPS if n not in by_op]
            if missing:
                raise SystemExit(f"c-runner: no result for {', '.join(missing)} (stale build? run `make build`)")
            results[t] = [by_op[n] for n in spec.OPS]
        else:
            results[t] = check_all(adapters.GENERATED[t]())
        # progress on stderr, one line per target, so a caller may keep stdout (the table)
        passed, total = sum(r.passed for r in results[t]), sum(r.total for r in results[t])
        print(
            f"  check [{k}/{len(names)}] {t:12s} {len(results[t])} ops, {passed}/{total} cases passed,"
            f" {time.perf_counter() - started:5.1f} s",
            file=sys.stderr,
            flush=True,
        )
    print("Conformance of the generated targets (cases passed/total, worst error in eps value/Jacobian):\n")
    print(table(results))
    bad = [(t, r) for t, rs in results.items() for r in rs if not r.ok]
    for t, r in bad[:10]:
        cid, what, err, exp, got = r.failures[0] if r.failures else ("-", "not provided", 0, [], [])
        print(
            f"\n{t}: {r.op} fails at case {cid!r} ({what}): {err:.3g} eps\n  expected {exp}\n  got      {got}"
            if exp or got
            else f"\n{t}: {r.op} fails at case {cid!r} ({what})"
        )
    print(
        f"\n{'FAILED' if bad else 'all targets conform'}: {sum(r.passed for rs in results.values() for r in rs)} "
        f"of {sum(r.total for rs in results.values() for r in rs)} case checks passed"
    )
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
