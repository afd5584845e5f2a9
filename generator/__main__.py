"""`python -m generator`: regenerate every target from the spec.

python -m generator              write generated/ and docs/reference/ (what `make generate` runs)
python -m generator --check      regenerate into memory; exit 1 with a diff if either is stale
python -m generator --out DIR    write the code somewhere else (the reference pages go to
                                 DIR/../docs/reference unless --docs says where)
"""

from __future__ import annotations

import argparse
import difflib
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


_KIND_LABELS = {"value": "value", "jacobians": "with Jacobians", "tangent": "tangent"}


def build_all(log=print):
    """({path under generated/: text}, {path under docs/reference/: text})."""
    import spec
    from spec.core import FLOAT32, FLOAT64

    from .install import install_files
    from .lower import lower_entry
    from .reference_docs import reference_pages
    from .target import discover, targets_json, targets_mk
    from .validate import validate

    t0 = time.perf_counter()
    targets = discover()
    names = ", ".join(t.name for t in targets)
    ops = list(spec.OPS.values())
    formats = {"float64": FLOAT64, "float32": FLOAT32}
    catalogs: dict = {t.scalar: {} for t in targets}  # one lowering per format a target computes in
    for i, op in enumerate(ops, 1):
        t = time.perf_counter()
        validate(op)
        for scalar, catalog in catalogs.items():
            catalog[op.name] = lower_entry(op, formats[scalar])
        counts = "/".join(str(f.count_ops()) for f in catalogs.get("float64", next(iter(catalogs.values())))[op.name])
        kinds = "/".join(
            _KIND_LABELS[f.kind] + (" full range" if f.internal else "")
            for f in catalogs.get("float64", next(iter(catalogs.values())))[op.name]
        )
        log(
            f"  [{i:2d}/{len(ops)}] {op.name:24s} derived + lowered {time.perf_counter() - t:5.2f} s,"
            f" {counts:>13s} ops ({kinds}) -> {names}"
        )
    files = {"targets.json": targets_json(targets), "targets.mk": targets_mk(targets)}
    files.update(install_files(targets))
    for k, target in enumerate(targets, 1):
        t = time.perf_counter()
        rendered = target.render(catalogs[target.scalar], spec.CONVENTIONS)
        files.update(rendered)
        log(
            f"  [{k}/{len(targets)}] target {target.name:7s} {len(ops)} ops into {len(rendered)} files,"
            f" {time.perf_counter() - t:5.2f} s"
        )
    files = formatted(files)
    docs = reference_pages(ops, targets, spec.CONVENTIONS, spec.GROUPS)
    log(f"generated {len(files)} files and {len(docs)} reference pages in {time.perf_counter() - t0:.1f} s")
    return files, docs


def formatted(files: dict) -> dict:
    """The generated Python as `ruff format` writes it (line length 120, as the project's own
    code): readable, and as deterministic as the text it is given."""
    import subprocess
    import tempfile

    py = {rel: text for rel, text in files.items() if rel.endswith((".py", ".pyi"))}
    with tempfile.TemporaryDirectory() as tmp:
        for rel, text in py.items():
            path = Path(tmp) / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
        subprocess.run(
            [
                sys.executable,
                "-m",
                "ruff",
                "format",
                "--quiet",
                "--no-cache",
                "--isolated",
                "--line-length",
                "120",
                tmp,
            ],
            check=True,
        )
        return {**files, **{rel: (Path(tmp) / rel).read_text() for rel in py}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m generator", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--out", type=Path, default=ROOT / "generated")
    ap.add_argument("--docs", type=Path, default=None, help="where the reference pages go")
    ap.add_argument("--check", action="store_true", help="fail with a diff if OUT is stale")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)
    from spec import SpecError

    try:
        files, docs = build_all(log=(lambda *_: None) if args.quiet else print)
    except SpecError as exc:
        print(f"generator: {exc}", file=sys.stderr)
        return 2
    docs_dir = args.docs or args.out.resolve().parent / "docs" / "reference"
    outputs = [(args.out, files, "generated/"), (docs_dir, docs, "docs/reference/")]
    if args.check:
        stale = []
        for out, texts, label in outputs:
            for rel, text in sorted(texts.items()):
                path = out / rel
                old = path.read_text() if path.exists() else ""
                if old != text:
                    stale.append(label + rel)
                    a, b = f"a/{label}{rel}", f"b/{label}{rel}"
                    sys.stdout.writelines(difflib.unified_diff(old.splitlines(True), text.splitlines(True), a, b, n=2))
        if stale:
            print(f"\nstale: {len(stale)} file(s) ({', '.join(stale[:5])}...): run `make generate`", file=sys.stderr)
            return 1
        print("generated/ and docs/reference/ are current")
        return 0
    for out, texts, _ in outputs:
        for rel, text in texts.items():
            path = out / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            if not path.exists() or path.read_text() != text:
                path.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
