"""Regenerate the docs' spec-derived sections (conventions, operations, conformance).

  python -m tools.readme            rewrite the marked sections (docs/operations.md, docs/conformance.md)
  python -m tools.readme --check    exit 1 if the conventions/operations sections are stale

Sections sit between `<!-- BEGIN name -->` and `<!-- END name -->` markers.  The conformance
section is the output of `python -m conformance.report` (it needs `make build`).  They live
in docs/, not in the README, which stays a short landing page that links to them.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OPERATIONS = ROOT / "docs" / "operations.md"
CONFORMANCE = ROOT / "docs" / "conformance.md"


def conventions() -> str:
    import spec

    rows = ["| convention | value |", "|---|---|"]
    rows += [f"| {k} | {v} |" for k, v in spec.CONVENTIONS.items()]
    return "\n".join(rows)


def operations() -> str:
    import spec

    out = []
    for group, title in spec.GROUPS.items():
        ops = [op for op in spec.OPS.values() if op.group == group]
        if not ops:
            continue
        out.append(f"**{title}** (`spec/{group}.py`)\n")
        out.append("| op | seed eq. | inputs -> outputs | tol (eps) | what it computes |")
        out.append("|---|---|---|---|---|")
        for op in ops:
            sig = ", ".join(f"{a.name}{list(a.shape) if a.shape else ''}" for a in op.inputs)
            res = ", ".join(f"{a.name}{list(a.shape) if a.shape else ''}" for a in op.outputs)
            out.append(
                f"| `{op.name}` | {op.eq or '-'} | {sig} -> {res} | {op.tolerance_eps:g} | {op.doc.replace('|', '/')} |"
            )
        out.append("")
    return "\n".join(out).rstrip()


def conformance() -> str:
    from conformance import report

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        report.main([])
    return "```\n" + buf.getvalue().rstrip() + "\n```"


SECTIONS = {"conventions": conventions, "operations": operations, "conformance": conformance}
# the file each section is written into
FILES = {"conventions": OPERATIONS, "operations": OPERATIONS, "conformance": CONFORMANCE}


def replace(text: str, name: str, body: str) -> str:
    pat = re.compile(rf"(<!-- BEGIN {name} -->\n)(?:.*?\n)?(<!-- END {name} -->)", re.S)
    if not pat.search(text):
        raise SystemExit(f"{FILES[name].relative_to(ROOT)}: no section markers for {name!r}")
    return pat.sub(lambda m: m.group(1) + body + "\n" + m.group(2), text)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.readme")
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args(argv)
    names = ["conventions", "operations"] if args.check else list(SECTIONS)
    stale = []
    for path in dict.fromkeys(FILES[n] for n in names):
        text = path.read_text()
        new = text
        for n in names:
            if FILES[n] == path:
                new = replace(new, n, SECTIONS[n]())
        if new != text:
            stale.append(str(path.relative_to(ROOT)))
            if not args.check:
                path.write_text(new)
    if args.check and stale:
        print(f"{', '.join(stale)}: generated sections are stale: run `python -m tools.readme`", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
