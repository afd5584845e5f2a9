"""`quatspec-verify` (or `python -m conformance.verify`): check any quaternion
implementation against the quatspec vectors.  The options are in ``parser()`` (and
``--help``), everything else in docs/verify.md; the run is ``_verify``.
"""

from __future__ import annotations

import argparse
import difflib
import json
import os
import shlex
import sys
import time
from pathlib import Path

from .. import claims as claim_checks
from .. import judge, libraries, runner
from ..diagnose import diagnose
from ..errors import ConformanceError, VerifyError
from ..libraries.base import worker_command, worker_env
from ..process import MAX_INCIDENTS, ProcessImplementation, describe
from ..vector_io import VECTOR_DIR, load, op_names, vector_dir
from . import junit, render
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


DESCRIPTION = """\
Check a quaternion implementation, in any language, against the quatspec conformance
vectors (every spec entry evaluated at 60 digits and rounded once).  Give exactly one
implementation: a shipped adapter, a program speaking the stdin/stdout protocol, a C
file, or a generated NumPy or CasADi package."""

EPILOG = """\
exit status: 0 every op the implementation provides passes; 1 some op fails (a case that
crashes or hangs is a failing case, named on stderr, and the run goes on); 2 a usage
error, a malformed vector file or answer, or an implementation that does not build or
provides none of the ops asked (one line on stderr naming the file or implementation,
the op and the case).  The protocol, the C ABI and the rules: docs/verify.md."""


def parser():
    ap = _Parser(
        prog="quatspec-verify",
        description=DESCRIPTION,
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    what = ap.add_argument_group("the implementation (exactly one)")
    what.add_argument("--adapter", metavar="NAME", help="a shipped adapter: " + ", ".join(libraries.ADAPTERS))
    what.add_argument(
        "--cmd", metavar="PROGRAM", help="a program speaking the stdin/stdout protocol (shell-quoted, one string)"
    )
    what.add_argument(
        "--c-source", metavar="FILE.c", help="a C file defining qs_<op> (double) or, at float32, qsf_<op> functions"
    )
    what.add_argument(
        "--python-module", metavar="PKG", help="a generated NumPy package (a folder or an importable name)"
    )
    what.add_argument(
        "--casadi-module",
        metavar="PKG",
        help="a generated CasADi package (a folder or an importable name), on the ordinary range",
    )
    what.add_argument(
        "--report", metavar="FILE.md", type=Path, help="instead: the Markdown report of every shipped adapter"
    )
    what.add_argument(
        "--findings",
        metavar="FILE.md",
        type=Path,
        help="with --report: also every DEFECT of every shipped adapter with its evidence (docs/verify-findings.md)",
    )
    how = ap.add_argument_group("what is checked")
    how.add_argument("--op", metavar="NAME", action="append", help="only this operation (repeatable)")
    how.add_argument("--list-ops", action="store_true", help="print the operations of the vector set and exit")
    how.add_argument("--precision", choices=sorted(judge.PRECISIONS), default="float64", help="default float64")
    how.add_argument(
        "--tags",
        metavar="T,...",
        action="append",
        help="only cases with any of these tags (comma-separated; repeatable)",
    )
    how.add_argument("--exclude-tags", metavar="T,...", action="append", help="leave out cases with any of these tags")
    how.add_argument("--no-jacobians", action="store_true", help="do not ask for or check Jacobians")
    how.add_argument(
        "--contract",
        metavar="JSON",
        help="the library's documented contract: a JSON file or the JSON itself (docs/verify.md, Contracts); "
        "cases outside it are not judged, equivalent answers are equal (a shipped adapter brings its own)",
    )
    how.add_argument("--vectors", metavar="DIR", type=Path, help="another vector directory (validated)")
    run = ap.add_argument_group("running it")
    run.add_argument(
        "--timeout",
        metavar="S",
        type=_seconds,
        default=10.0,
        help="seconds a case may take before it counts as hung (default 10)",
    )
    run.add_argument("--cflags", metavar="FLAGS", default="", help="extra compiler flags for C files (shell-quoted)")
    run.add_argument("--prefix", metavar="P", help="the C functions are P<op> (default qs_, at float32 also qsf_)")
    run.add_argument("--graph", choices=["SX", "MX"], default="SX", help="the CasADi package's symbols (default SX)")
    out = ap.add_argument_group("output")
    out.add_argument(
        "--show", metavar="N", type=int, default=5, help="largest errors printed per failing op (default 5)"
    )
    out.add_argument("--json", metavar="FILE", type=Path, help="the result as JSON, written before the table")
    out.add_argument(
        "--junit", metavar="FILE", type=Path, help="the result as JUnit XML (one test per op), written before the table"
    )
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


def contract_of(args, impl):
    """The contract verify judges within: --contract, else the shipped adapter's own, else
    quatspec's (every case as it stands)."""
    from .. import contract as contracts

    if getattr(args, "contract", None):
        return contracts.load(args.contract)
    return getattr(impl, "contract", None) or contracts.QUATSPEC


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


def _unknown_ops(unknown, names) -> str:
    """unknown operation 'mulitply' (did you mean 'multiply'?); --list-ops lists the N operations"""
    parts = []
    for n in unknown:
        close = difflib.get_close_matches(n, names, n=1)
        parts.append(f"{n!r}" + (f" (did you mean {close[0]!r}?)" if close else ""))
    what = "operation" if len(unknown) == 1 else "operations"
    return f"unknown {what} {', '.join(parts)}; --list-ops lists the {len(names)} operations"


def _asked(doc, case, select, covers, contract) -> bool:
    """Whether the run sends this case (as runner.check_doc decides: selected, in range, and
    inside the library's contract)."""
    terms = contract.terms(doc["op"])
    return select(case) and judge.out_of_range(case, covers) is None and terms.outside(doc, case) is None


def _verify(args):
    directory = args.vectors or VECTOR_DIR
    validate = args.vectors is not None  # the shipped set is validated by the tests, not on every run
    precision = judge.PRECISIONS[args.precision]
    pdir = vector_dir(directory, precision)
    names = op_names(pdir)
    if args.op:
        unknown = [n for n in dict.fromkeys(args.op) if n not in names]
        if unknown:
            raise VerifyError(_unknown_ops(unknown, names))
        names = [n for n in names if n in args.op]
    wanted, excluded = _tag_set(args.tags), _tag_set(args.exclude_tags)

    def select(case):
        tags = set(case["tags"])
        return (not wanted or bool(tags & wanted)) and not tags & excluded

    impl, built = make_implementation(args, pdir)
    contract = contract_of(args, impl)
    covers = CASADI_COVERS if args.casadi_module else "full"
    jacobians = not args.no_jacobians
    progress = _Progress(len(names))
    results, claims = [], []
    seconds: dict = {}  # op -> seconds its run took (for --junit)
    try:
        docs = [load(name, pdir, validate) for name in names]
        prepare = getattr(impl, "prepare", None)
        if prepare is not None:  # a program run once per op: asked once which ops it provides
            progress(0, "asking which operations it provides")
            # the probe sends each op's first case that the run will ask, and only that one
            firsts = [next((c for c in d["cases"] if _asked(d, c, select, covers, contract)), None) for d in docs]
            prepare([{**d, "cases": [c] if c else []} for d, c in zip(docs, firsts)], jacobians=jacobians)
        for i, doc in enumerate(docs, 1):
            progress(i, doc["op"])
            start = time.monotonic()
            results.append(
                runner.check_doc(impl, doc, covers, with_jacobians=jacobians, select=select, contract=contract)
            )
            seconds[doc["op"]] = time.monotonic() - start
            r = results[-1]
            if r.provided and not r.ok and r.defect() is not None:  # a convention difference, not numerics?
                r.diagnosis = diagnose(impl, doc, r, contract, lambda op: load(op, pdir, validate))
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
    return impl, precision, results, claims, seconds


def incident_lines(impl) -> list:
    """(op, line): one line per case that crashed or hung, and per op given up after
    MAX_INCIDENTS of them (ProcessImplementation.incidents and .not_run), grouped by op;
    (None, line) for an implementation given up for the rest of the run."""
    by_op: dict = {}
    for op, case, kind, message in getattr(impl, "incidents", ()):
        by_op.setdefault(op, []).append(f"{impl.name}: {op}, case {case!r}: {describe(kind, message)}")
    for op, n in getattr(impl, "not_run", ()):
        by_op.setdefault(op, []).append(
            f"{impl.name}: {op}: the remaining {n} case(s) not run after {MAX_INCIDENTS} crashes or hangs (they fail)"
        )
    out = [(op, line) for op, lines in by_op.items() for line in lines]
    gave_up = getattr(impl, "gave_up", None)
    if gave_up:
        out.append(
            (
                None,
                f"{impl.name}: crashed or hung in {MAX_INCIDENTS} operations before answering any request"
                f" (the last: {gave_up}); not started again, every later case fails (not run)",
            )
        )
    return out


def _print_results(impl, precision, results, claims, show):
    for _, line in incident_lines(impl):  # on stderr, like the errors of kind 2
        print(f"verify: {line}", file=sys.stderr)
    sys.stderr.flush()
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
    from .report import markdown_findings, markdown_report, run_all

    directory = args.vectors or VECTOR_DIR
    ran = run_all(args.op, directory, timeout=args.timeout)
    written = [(args.report, markdown_report(args.op, directory, timeout=args.timeout, ran=ran))]
    if args.findings:
        written.append((args.findings, markdown_findings(ran)))
    for path, text in written:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        print(f"wrote {path}")
    return 0


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    code = 2
    try:
        args = parser().parse_args(_joined(argv))
        if args.report:
            return _report(args)
        if args.list_ops:
            print("\n".join(op_names(vector_dir(args.vectors or VECTOR_DIR, judge.PRECISIONS[args.precision]))))
            return 0
        impl, precision, results, claims, seconds = _verify(args)
        failed = any(r.provided and not r.ok for r in results) or getattr(impl, "incidents", None)
        code = 1 if failed else 0
        if args.json:
            args.json.parent.mkdir(parents=True, exist_ok=True)
            args.json.write_text(json.dumps(render.to_json(impl, precision, results, claims), indent=1) + "\n")
        if args.junit:
            args.junit.parent.mkdir(parents=True, exist_ok=True)
            junit.write(args.junit, impl.name, precision, results, args.show, seconds, incident_lines(impl))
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
