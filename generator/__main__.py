"""`python -m generator`: regenerate every target from the spec.

python -m generator              write generated/ (what `make generate` runs)
python -m generator --check      regenerate into memory; exit 1 with a diff if stale
python -m generator --out DIR    write somewhere else
"""

from __future__ import annotations

import argparse
import difflib
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def build_all(log=print):
    import spec

    from .install import install_files
    from .lower import lower
    from .target import discover, targets_json, targets_mk
    from .validate import validate

    t0 = time.perf_counter()
    targets = discover()
    names = ", ".join(t.name for t in targets)
    ops = list(spec.OPS.values())
    lowered = {}
    for i, op in enumerate(ops, 1):
        t = time.perf_counter()
        validate(op)
        for jac in (False, True):
            lowered[(op.name, jac)] = lower(op, jac)
        counts = f"{lowered[(op.name, False)].count_ops()}/{lowered[(op.name, True)].count_ops('jacobians')}"
        log(
            f"  [{i:2d}/{len(ops)}] {op.name:24s} derived + CSE {time.perf_counter() - t:5.2f} s, {counts:>9s} ops"
            f" (value/with Jacobians) -> {names}"
        )
    files = {"targets.json": targets_json(targets), "targets.mk": targets_mk(targets)}
    files.update(install_files(targets))
    for k, target in enumerate(targets, 1):
        t = time.perf_counter()
        rendered = target.render(ops, lowered, spec.CONVENTIONS)
        files.update(rendered)
        log(
            f"  [{k}/{len(targets)}] target {target.name:7s} {len(ops)} ops into {len(rendered)} files,"
            f" {time.perf_counter() - t:5.2f} s"
        )
    log(f"generated {len(files)} files in {time.perf_counter() - t0:.1f} s")
    return files


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m generator", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--out", type=Path, default=ROOT / "generated")
    ap.add_argument("--check", action="store_true", help="fail with a diff if OUT is stale")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)
    from spec import SpecError

    try:
        files = build_all(log=(lambda *_: None) if args.quiet else print)
    except SpecError as exc:
        print(f"generator: {exc}", file=sys.stderr)
        return 2
    if args.check:
        stale = []
        for rel, text in sorted(files.items()):
            path = args.out / rel
            old = path.read_text() if path.exists() else ""
            if old != text:
                stale.append(rel)
                sys.stdout.writelines(
                    difflib.unified_diff(old.splitlines(True), text.splitlines(True), f"a/{rel}", f"b/{rel}", n=2)
                )
        if stale:
            print(f"\ngenerated/ is stale in {len(stale)} file(s): run `make generate`", file=sys.stderr)
            return 1
        print("generated/ is current")
        return 0
    for rel, text in files.items():
        path = args.out / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        if not path.exists() or path.read_text() != text:
            path.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
