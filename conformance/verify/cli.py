"""`python -m conformance.verify` (or `quatspec-verify`): check any quaternion
implementation against the quatspec vectors.

  --adapter NAME        a shipped adapter: rowan, scipy, numpy-quaternion, pyquaternion,
                        transforms3d, pytransform3d, jaxlie, eigen
  --cmd "PROGRAM ..."   any program speaking the stdin/stdout protocol (docs/verify.md)
  --c-source FILE.c     a C file implementing qs_<op> (double) or, with --precision
                        float32, qsf_<op> (float) signatures; --prefix P for P<op>
                        (a generated standalone package: python -m generator --spec)
  --python-module PKG   a NumPy package of the generated kind (a folder or an importable
                        name: DIR/python/my_residuals), its NumPy kernels
  --casadi-module PKG   a CasADi package of the generated kind (DIR/python/my_residuals/casadi),
                        its Functions built from --graph SX (default) or MX symbols; checked
                        on the ordinary range the CasADi target declares (generated/targets.json)
  --report FILE.md      the Markdown report of every shipped adapter

Options: --op NAME (repeatable), --precision float64|float32, --tags T,... and
--exclude-tags T,... (cases with any of these tags only / left out), --show N (largest
errors printed per failing op, default 5; all are in --json), --json FILE, --no-jacobians,
--vectors DIR, --timeout S (per case, default 10), --cflags "..." (for --c-source).
--vectors DIR checks against another vector set, e.g. the one `python -m conformance.vectors
--spec FILE --out DIR` computes for your own entries (docs/your-own-functions.md).

Expected values come only from the vector files (the spec evaluated at 60 digits).  Every
implementation runs in a child process.  Exit status: 0 every provided op passes, 1 some
op fails, 2 a usage error, malformed input (a vector file or an answer), or an
implementation that does not build, crashes, hangs or exits nonzero: one line naming the
file or implementation, the op and the case.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
from pathlib import Path

from .. import claims as claim_checks
from .. import judge, libraries, runner
from ..errors import ConformanceError, VerifyError
from ..libraries.base import worker_command, worker_env
from ..process import ProcessImplementation
from ..vector_io import VECTOR_DIR, load, op_names, vector_dir
from . import render
from .c_source import CSource

STRING_OPTIONS = ("--cflags", "--cmd")  # their values may start with "-" ("-I x")
# the range a generated CasADi package is exact on: what the CasADi target declares
# (generator/targets/casadi, "covers" in generated/targets.json; a test checks they agree),
# stated here so that verify needs no generated/ folder
CASADI_COVERS = "ordinary"


def _joined(argv):
    """["--cflags", "-I x"] -> ["--cflags=-I x"]: argparse would take "-I x" for an option."""
    out, i = [], 0
    while i < len(argv):
        if argv[i] in STRING_OPTIONS and i + 1 < len(argv):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise VerifyError(f"{message} (see --help)")


def _seconds(text):
    """A --timeout: a positive finite number of seconds (0 or less would count every case as
    a hang before it could answer)."""
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not 0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got {text!r}")
    return value


def parser():
    ap = _Parser(
        prog="python -m conformance.verify", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--adapter", help="a shipped adapter: " + ", ".join(libraries.ADAPTERS))
    ap.add_argument("--cmd", help="a program speaking the stdin/stdout protocol (shell-quoted)")
    ap.add_argument("--c-source", help="a C file implementing qs_<op> (or qsf_<op>) signatures")
    ap.add_argument("--cflags", default="", help="extra compiler flags for --c-source (shell-quoted)")
    ap.add_argument("--prefix", help="the --c-source functions' prefix (default qs_, at float32 also qsf_)")
    ap.add_argument("--python-module", help="a generated NumPy package (a folder or an importable name)")
    ap.add_argument("--casadi-module", help="a generated CasADi package (a folder or an importable name)")
    ap.add_argument("--graph", choices=["SX", "MX"], default="SX", help="--casadi-module: the symbols (default SX)")
    ap.add_argument("--op", action="append", help="only this operation (repeatable)")
    ap.add_argument("--precision", choices=sorted(judge.PRECISIONS), default="float64", help="default float64")
    ap.add_argument("--tags", action="append", help="only cases with any of these tags (comma-separated)")
    ap.add_argument("--exclude-tags", action="append", help="leave out cases with any of these tags")
    ap.add_argument("--vectors", type=Path, help="vector directory (default: the shipped set); validated")
    ap.add_argument("--json", type=Path, help="also write the result as JSON to this file (before the table)")
    ap.add_argument("--no-jacobians", action="store_true", help="do not ask for or check Jacobians")
    ap.add_argument("--show", type=int, default=5, help="largest errors printed per failing op (default 5)")
    ap.add_argument("--timeout", type=_seconds, default=10.0, help="seconds per case before it counts as a hang (> 0)")
    ap.add_argument("--report", type=Path, help="write the Markdown report of every shipped adapter to this file")
    return ap


def _tag_set(values):
    return {t.strip() for v in values or [] for t in v.split(",") if t.strip()}


def make_implementation(args, directory):
    chosen = [x for x in (args.adapter, args.cmd, args.c_source, args.python_module, args.casadi_module) if x]
    if len(chosen) != 1:
        raise VerifyError(
            "give exactly one of --adapter NAME, --cmd PROGRAM, --c-source FILE.c, --python-module PKG,"
            " --casadi-module PKG (see --help)"
        )
    if args.prefix is not None and not args.c_source:
        raise VerifyError("--prefix is for --c-source")
    if args.python_module or args.casadi_module:
        if args.precision != "float64":
            raise VerifyError("the generated NumPy and CasADi packages compute in float64: use --precision float64")
        if args.python_module:
            argv = worker_command("numpy-package", args.python_module)
            name = f"{args.python_module} (NumPy)"
        else:
            argv = worker_command("casadi-package", args.casadi_module, "--graph", args.graph)
            name = f"{args.casadi_module} (CasADi {args.graph})"
        return ProcessImplementation(argv, name=name, timeout=args.timeout, per_op=False, env=worker_env()), None
    if args.adapter:
        if args.adapter not in libraries.ADAPTERS:
            raise VerifyError(f"unknown adapter {args.adapter!r}; shipped: {', '.join(libraries.ADAPTERS)}")
        adapter = libraries.adapter(args.adapter)
        adapter.require()
        return adapter.implementation(args.adapter, args.timeout), None
    if args.cmd:
        try:
            argv = shlex.split(args.cmd)
        except ValueError as exc:
            raise VerifyError(f"--cmd {args.cmd!r}: {exc}") from None
        if not argv:
            raise VerifyError("--cmd is empty")
        return ProcessImplementation(argv, timeout=args.timeout, per_op=True), None
    try:
        cflags = shlex.split(args.cflags)
    except ValueError as exc:
        raise VerifyError(f"--cflags {args.cflags!r}: {exc}") from None
    built = CSource(args.c_source, directory, args.precision, cflags, timeout=args.timeout, prefix=args.prefix)
    return built.implementation(), built


class _Progress:
    """One line per op on a terminal (stderr), overwritten; nothing otherwise."""

    def __init__(self, total):
        self.on = sys.stderr.isatty()
        self.total = total

    def __call__(self, i, what):
        if self.on:
            sys.stderr.write(f"\r\033[K[{i}/{self.total}] {what}")
            sys.stderr.flush()

    def done(self):
        if self.on:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()


def _verify(args):
    directory = args.vectors or VECTOR_DIR
    validate = args.vectors is not None  # the shipped set is validated by the tests, not on every run
    precision = judge.PRECISIONS[args.precision]
    pdir = vector_dir(directory, precision)
    names = op_names(pdir)
    if args.op:
        unknown = [n for n in args.op if n not in names]
        if unknown:
            raise VerifyError(f"unknown operation(s): {', '.join(unknown)} (the vectors have {', '.join(names)})")
        names = [n for n in names if n in args.op]
    wanted, excluded = _tag_set(args.tags), _tag_set(args.exclude_tags)

    def select(case):
        tags = set(case["tags"])
        return (not wanted or bool(tags & wanted)) and not tags & excluded

    impl, built = make_implementation(args, pdir)
    covers = CASADI_COVERS if args.casadi_module else "full"
    progress = _Progress(len(names))
    results, claims = [], []
    try:
        for i, name in enumerate(names, 1):
            progress(i, name)
            doc = load(name, pdir, validate)
            results.append(runner.check_doc(impl, doc, covers, with_jacobians=not args.no_jacobians, select=select))
        if getattr(impl, "claims", None):  # the adapter's documented conventions, always checked
            claims = claim_checks.check(impl, impl.claims, pdir, progress=lambda what: progress(len(names), what))
        impl.close()
    except BaseException:
        getattr(impl, "abort", impl.close)()
        raise
    finally:
        progress.done()
        if built is not None:
            built.close()
    if not any(r.provided for r in results):
        raise VerifyError(f"{impl.name}: provides none of the {len(results)} operation(s) checked")
    return impl, precision, results, claims


def _print_results(impl, precision, results, claims, show):
    exp = "2^-52" if precision.bits == 64 else "2^-23"
    print(
        f"{impl.name}: conformance against the quatspec vectors, {precision.name} (errors in eps = {exp} of each case's scale)\n"
    )
    print(render.table(results))
    failing = [r for r in results if r.provided and not r.ok]
    if failing:
        print()
        for r in failing:
            print(render.summary(r))
        if show > 0:
            for r in failing:
                print("\n" + render.largest(r, show))
    if claims:
        print("\nDocumented conventions, checked as claims:")
        for c in claims:
            print("  " + c.sentence())
    s = render.counts(results)
    defects = sum(r.defect() is not None for r in results)
    oor = sum(r.all.out_of_range for r in results)
    print(
        f"\n{s['pass']} pass, {s['fail']} fail ({defects} with a defect), {s['not provided']} not provided"
        + (f"; {oor} cases out of range for {precision.name}" if oor else "")
    )


def _report(args):
    from .report import markdown_report

    text = markdown_report(args.op, args.vectors or VECTOR_DIR, timeout=args.timeout)
    args.report.parent.mkdir(parents=True, exist_ok=True)
    args.report.write_text(text)
    print(f"wrote {args.report}")
    return 0


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    code = 2
    try:
        args = parser().parse_args(_joined(argv))
        if args.report:
            return _report(args)
        impl, precision, results, claims = _verify(args)
        code = 1 if any(r.provided and not r.ok for r in results) else 0
        if args.json:
            args.json.parent.mkdir(parents=True, exist_ok=True)
            args.json.write_text(json.dumps(render.to_json(impl, precision, results, claims), indent=1) + "\n")
        _print_results(impl, precision, results, claims, args.show)
        sys.stdout.flush()
        return code
    except ConformanceError as exc:
        print(f"verify: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # the reader (e.g. `| head`) went away: the verdict stands, the rest is not printed
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return code
    except KeyboardInterrupt:
        print("verify: interrupted", file=sys.stderr)
        return 130
