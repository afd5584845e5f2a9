"""`python -m generator`: regenerate every target from the spec, or make a standalone package.

quatspec's own catalog:
  python -m generator              write generated/ and docs/reference/ (what `make generate` runs)
  python -m generator --check      regenerate into memory; exit 1 with a diff if either is stale
  python -m generator --out DIR    write the code somewhere else (the reference pages go to
                                   DIR/../docs/reference unless --docs says where)

A standalone package (docs/your-own-functions.md): your own entries, or a subset of quatspec's
  python -m generator --spec my_residuals.py --prefix my_ --target c --target numpy
                      --target casadi --out DIR
      DIR/c/<name>.{h,c} (C99, libm only: <prefix><entry>, <prefix><entry>_with_jacobians),
      DIR/python/<name>/ (NumPy) and DIR/python/<name>/casadi/ (CasADi); <name> is the
      spec file's stem (or --name).  Every target when no --target is given.
  python -m generator --op rotate --op multiply --prefix fw_ --target c --out DIR
      quatspec's own entries, the same way (package name "quatspec" unless --name); with
      --spec, --op picks entries of the file, or of quatspec's catalog where the file has none.
  --scalar double|float  the C functions' type (float: lowered for float32, as quatspec's
                         c_float target; default prefix qsf_ for quatspec's entries)
  --check                exit 1 with a diff if DIR is not what would be written

Every entry is validated and lowered once per version of its source: the results are cached
under build/cache/generator/ (--cache DIR, $QUATSPEC_GENERATOR_CACHE; --no-cache or "off"
disables it); the entries it does not hold are lowered in one worker process per core
($QUATSPEC_GENERATOR_JOBS=N for N, 1 for none).  Exit status: 0 done (or current), 1 stale
(--check), 2 a malformed entry or a usage error (one line on stderr naming the entry and
its file).
"""

from __future__ import annotations

import argparse
import difflib
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def build_all(log=print, cache=None):
    """({path under generated/: text}, {path under docs/reference/: text})."""
    import spec
    from spec.vocabulary import FLOAT32, FLOAT64

    from .cache import Cache, run_key
    from .catalog import lower_catalog
    from .formatting import formatted
    from .install import install_files
    from .reference_docs import reference_pages
    from .target import discover, targets_json, targets_mk

    cache = cache or Cache(None)
    t0 = time.perf_counter()
    targets = discover()
    names = ", ".join(t.name for t in targets)
    ops = list(spec.OPS.values())
    formats = {"float64": FLOAT64, "float32": FLOAT32}
    scalars = list(dict.fromkeys(t.scalar for t in targets))  # one lowering per format a target computes in

    def compute():
        catalogs = {}
        for scalar in scalars:
            log(f"{len(ops)} entries for {scalar}:")
            catalogs[scalar] = lower_catalog(ops, formats[scalar], cache, log, f" -> {names}")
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
        cache.keep_printed()
        return {"files": files, "docs": docs}

    if cache.directory is None:
        result = compute()
    else:
        keys = [cache.key(op, formats[scalar]) for scalar in scalars for op in ops]
        key = run_key(keys, repr(spec.CONVENTIONS), repr(spec.GROUPS), scalars)
        before = len(cache.misses) + len(cache.hits)
        result = cache.outputs("quatspec", key, compute)
        if len(cache.misses) + len(cache.hits) == before:
            log("  nothing changed since the last run (spec/, generator/, version): the cached output")
    files, docs = result["files"], result["docs"]
    from . import inputs

    files = {**files, inputs.RECORD: inputs.record()}  # what they were made from, for `make`
    log(f"generated {len(files)} files and {len(docs)} reference pages in {time.perf_counter() - t0:.1f} s")
    return files, docs


def _parser():
    ap = argparse.ArgumentParser(
        prog="python -m generator", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--out", type=Path, default=None, help="where to write (default generated/; required with --spec/--op)"
    )
    ap.add_argument("--docs", type=Path, default=None, help="where the reference pages go (quatspec's catalog)")
    ap.add_argument("--check", action="store_true", help="fail with a diff if OUT is stale")
    ap.add_argument(
        "--current",
        action="store_true",
        help="exit 0 if generated/ records the digest of what it is generated from as it is now "
        "(generated/inputs.sha256), 1 otherwise: no generation (what `make` asks on a fresh clone)",
    )
    ap.add_argument("--quiet", action="store_true")
    ap.add_argument("--spec", type=Path, help="a spec module of your own entries (spec.user)")
    ap.add_argument("--op", action="append", help="only this entry (repeatable)")
    ap.add_argument("--name", help="the package name (default: the --spec file's stem, or quatspec)")
    ap.add_argument("--prefix", help="the C functions' prefix (default: <name>_, or qs_ / qsf_ for quatspec)")
    ap.add_argument("--target", action="append", help="c, numpy or casadi (repeatable; default: every one)")
    ap.add_argument("--scalar", default="double", help="the C functions' type: double (default) or float")
    ap.add_argument("--cache", type=Path, help="the cache folder (default build/cache/generator)")
    ap.add_argument("--no-cache", action="store_true", help="derive and lower every entry afresh")
    return ap


def _package(args, cache, log):
    """{path under OUT: text} of the standalone package the arguments ask for."""
    import spec.user

    from .package import Request, UsageError, build, command_of, default_prefix, select
    from .target import discover

    module = spec.user.load(args.spec) if args.spec else None
    ops = select(module, args.op)
    name = args.name or (module.name if module is not None else "quatspec")
    prefix = args.prefix if args.prefix is not None else default_prefix(name, args.scalar)
    targets = discover()
    chosen = tuple(dict.fromkeys(args.target or [t.name for t in targets if t.package is not None]))
    if args.out is None:
        raise UsageError("--out DIR is required with --spec or --op (the package is written there)")
    if module is not None and name == module.path.stem and any(t != "c" for t in chosen):
        # Python puts the script's (or the current) folder first on sys.path: run from the
        # spec file's folder, `import tilt` finds tilt.py (which needs SymPy), not the package
        print(
            f"generator: warning: the Python package {name!r} has the name of its spec file "
            f"{module.path.name}: Python run from {module.path.parent} imports that file instead of "
            f"the package; run it from another folder, or name the package apart (--name {name}_gen)",
            file=sys.stderr,
        )
    label = module.label if module is not None else None
    picks_quatspec = any(op.origin is None for op in ops)
    source = " and ".join(s for s in (label, "spec/" if picks_quatspec else None) if s)
    req = Request(
        ops=tuple(ops),
        name=name,
        prefix=prefix,
        targets=chosen,
        scalar=args.scalar,
        source=source,
        command=command_of(label, args.op, prefix, chosen, args.scalar),
        module=module,
    )
    t0 = time.perf_counter()
    files = build(req, targets, cache, log)
    log(f"generated {len(files)} files of package {name} ({len(ops)} entries) in {time.perf_counter() - t0:.1f} s")
    return files


def _stale(outputs) -> list:
    stale = []
    for out, texts, label in outputs:
        for rel, text in sorted(texts.items()):
            path = out / rel
            old = path.read_text() if path.exists() else ""
            if old != text:
                stale.append(label + rel)
                a, b = f"a/{label}{rel}", f"b/{label}{rel}"
                sys.stdout.writelines(difflib.unified_diff(old.splitlines(True), text.splitlines(True), a, b, n=2))
    return stale


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    if args.current:
        from . import inputs

        return 0 if inputs.current(args.out or ROOT / "generated") else 1
    from spec import SpecError

    from .cache import Cache, directory_from
    from .package import UsageError

    log = (lambda *_: None) if args.quiet else print
    cache = Cache(directory_from(args.cache, args.no_cache))
    standalone = args.spec is not None or args.op is not None
    try:
        if standalone:
            outputs = [(args.out, _package(args, cache, log), "")]
        else:
            for option in ("name", "prefix", "target"):
                if getattr(args, option) is not None:
                    raise UsageError(f"--{option} makes a standalone package: give --spec FILE or --op NAME too")
            if args.scalar != "double":
                raise UsageError("--scalar is for a standalone package (--spec or --op)")
            out = args.out or ROOT / "generated"
            files, docs = build_all(log=log, cache=cache)
            docs_dir = args.docs or out.resolve().parent / "docs" / "reference"
            outputs = [(out, files, "generated/"), (docs_dir, docs, "docs/reference/")]
    except (SpecError, UsageError) as exc:
        print(f"generator: {exc}", file=sys.stderr)
        return 2
    if args.check:
        stale = _stale(outputs)
        if stale:
            fix = "run `make generate`" if not standalone else "run the command again without --check"
            print(f"\nstale: {len(stale)} file(s) ({', '.join(stale[:5])}...): {fix}", file=sys.stderr)
            return 1
        print("generated/ and docs/reference/ are current" if not standalone else f"{args.out} is current")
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
