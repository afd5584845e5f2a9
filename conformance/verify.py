"""`python -m conformance.verify`: check any quaternion implementation against the vectors.

  python -m conformance.verify --adapter rowan            a shipped adapter (rowan, scipy,
                                                          numpy-quaternion, eigen)
  python -m conformance.verify --cmd "python3 mine.py"    any program speaking the stdin
                                                          protocol (docs/verify.md)
  python -m conformance.verify --c-source mine.c          a C file implementing qs_<op>
  python -m conformance.verify --report docs/conformance-report.md
                                                          Markdown report of every shipped adapter

Options: --op NAME (repeatable), --json FILE (machine-readable result), --no-jacobians,
--vectors DIR, --show N (failing case ids listed per op).  Expected values come only from
the vector files (the spec evaluated at 60 digits).  Exit status: 0 every provided op
passes, 1 some op fails, 2 a usage error or malformed input (vector file or adapter
output), reported as one line naming the file or adapter, the op and the case.
"""

from __future__ import annotations

import argparse
import ctypes
import json
import math
import os
import shlex
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from .compare import error_eps
from .vectors import VECTOR_DIR, VectorFileError, decode, encode, load

ROOT = Path(__file__).resolve().parent.parent


class VerifyError(Exception):
    """A malformed vector file or adapter output, or a usage error: one line, exit 2."""


# ----------------------------------------------------------------------------- results
@dataclass
class CaseFailure:
    case: str
    tags: list
    what: str  # "value", "d_<arg>", "error" (the implementation raised or answered an error)
    error_eps: float
    inputs: dict
    expected: object
    got: object


@dataclass
class OpVerdict:
    op: str
    tolerance_eps: float
    status: str = "not provided"  # pass / fail / not provided
    total: int = 0
    passed: int = 0
    worst_value: float | None = None
    worst_jacobian: float | None = None
    jacobians_not_checked: int = 0
    jacobians_provided: bool = False
    failures: list = field(default_factory=list)  # CaseFailure, one per failing case (first check that failed)

    def to_json(self, show=None):
        first = self.failures[0] if self.failures else None
        return {
            "op": self.op,
            "status": self.status,
            "tolerance_eps": self.tolerance_eps,
            "passed": self.passed,
            "total": self.total,
            "worst_value_eps": _num(self.worst_value),
            "worst_jacobian_eps": _num(self.worst_jacobian),
            "jacobians_provided": self.jacobians_provided,
            "jacobians_not_checked": self.jacobians_not_checked,
            "failing_cases": [
                {"case": f.case, "what": f.what, "error_eps": _num(f.error_eps), "tags": f.tags}
                for f in self.failures[:show]
            ],
            "first_failure": None
            if first is None
            else {
                "case": first.case,
                "tags": first.tags,
                "what": first.what,
                "error_eps": _num(first.error_eps),
                "inputs": _enc(first.inputs),
                "expected": _enc(first.expected),
                "got": _enc(first.got),
            },
        }


def _num(x):
    return None if x is None else encode(x)


def _enc(x):
    if isinstance(x, dict):
        return {k: _enc(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_enc(v) for v in x]
    if isinstance(x, float):
        return encode(x)
    return x


# ------------------------------------------------------------------- implementation API
class Implementation:
    """What verify checks.  ``run(doc, cases)`` gets an op's vector document and its cases'
    inputs ({name: float or list of floats}) and returns None (op not provided) or one
    result per case: ``("ok", outputs, jacobians)`` with {name: flat list} (jacobians may be
    {} or leave some out) or ``("error", message)`` when the implementation refused the case.
    ``conventions`` describes the mapping applied (for the report)."""

    name = "implementation"
    conventions: dict = {}
    notes: dict = {}  # op -> how it is mapped

    def run(self, doc, cases):  # pragma: no cover - interface
        raise NotImplementedError

    def close(self):
        pass


def _flatten_inputs(case):
    return {k: ([decode(x) for x in v] if isinstance(v, list) else decode(v)) for k, v in case["inputs"].items()}


def _as_floats(values, where, name, n):
    """Flat list of n floats from an adapter's answer, or a one-line VerifyError."""
    if isinstance(values, (int, float)) and not isinstance(values, bool):
        values = [values]
    try:
        values = list(values)
    except TypeError:
        raise VerifyError(f"{where}: {name} is not a list of numbers ({type(values).__name__})") from None
    if len(values) != n:
        raise VerifyError(f"{where}: {name} has {len(values)} values, expected {n}")
    out = []
    for x in values:
        if isinstance(x, str) and x.lower() in ("nan", "inf", "-inf", "+inf", "infinity", "-infinity"):
            out.append(float(x))
        elif isinstance(x, (int, float)) and not isinstance(x, bool):
            out.append(float(x))
        else:
            try:
                out.append(float(x))  # numpy scalars
            except (TypeError, ValueError):
                raise VerifyError(f"{where}: {name} contains {x!r}, not a number") from None
    return out


def _size(shape):
    n = 1
    for d in shape:
        n *= d
    return n


def check_op(impl, name, directory=VECTOR_DIR, with_jacobians=True) -> OpVerdict:
    try:
        doc = load(name, directory)
    except VectorFileError as exc:
        raise VerifyError(str(exc)) from None
    verdict = OpVerdict(name, doc["tolerance_eps"])
    cases = doc["cases"]
    results = impl.run(doc, [_flatten_inputs(c) for c in cases])
    if results is None:
        return verdict
    results = list(results)
    src = f"{impl.name}: {name}"
    if len(results) != len(cases):
        raise VerifyError(f"{src}: answered {len(results)} cases, the vectors have {len(cases)}")
    tol = doc["tolerance_eps"]
    out_names = [(o["name"], _size(o["shape"])) for o in doc["outputs"]]
    verdict.worst_value = 0.0
    for case, res in zip(cases, results):
        where = f"{src}, case {case['id']!r}"
        verdict.total += 1
        inputs = _flatten_inputs(case)
        exp_flat = [decode(x) for n, _ in out_names for x in case["expected"][n]]
        if not isinstance(res, tuple) or not res or res[0] not in ("ok", "error"):
            raise VerifyError(f"{where}: adapter result is not ('ok', outputs, jacobians) or ('error', message)")
        if res[0] == "error":
            verdict.failures.append(
                CaseFailure(case["id"], case["tags"], "error", math.inf, inputs, exp_flat, f"error: {res[1]}")
            )
            continue
        _, outs, jacs = res
        if not isinstance(outs, dict):
            raise VerifyError(f"{where}: outputs is not an object")
        got_flat = []
        for n, size in out_names:
            if n not in outs:
                raise VerifyError(f"{where}: output {n!r} missing")
            got_flat += _as_floats(outs[n], where, f"output {n!r}", size)
        failure = None
        err = error_eps(got_flat, exp_flat, decode(case["scales"]["value"]))
        verdict.worst_value = max(verdict.worst_value, err)
        if not err <= tol:
            failure = CaseFailure(case["id"], case["tags"], "value", err, inputs, exp_flat, got_flat)
        jacs = jacs or {}
        if not isinstance(jacs, dict):
            raise VerifyError(f"{where}: jacobians is not an object")
        if with_jacobians and jacs:
            verdict.jacobians_provided = True
            if case.get("jacobians") is None:
                verdict.jacobians_not_checked += 1
            else:
                for j in doc["jacobians"]:
                    key = j["name"]
                    if key not in jacs or jacs[key] is None:
                        continue
                    got_j = _as_floats(jacs[key], where, f"jacobian {key!r}", _size(j["shape"]))
                    exp_j = [decode(x) for x in case["jacobians"][key]]
                    e = error_eps(got_j, exp_j, decode(case["scales"][key]))
                    verdict.worst_jacobian = max(verdict.worst_jacobian or 0.0, e)
                    if not e <= tol and failure is None:
                        failure = CaseFailure(case["id"], case["tags"], key, e, inputs, exp_j, got_j)
        if failure is None:
            verdict.passed += 1
        else:
            verdict.failures.append(failure)
    verdict.status = "pass" if verdict.passed == verdict.total else "fail"
    return verdict


def verify(impl, names=None, directory=VECTOR_DIR, with_jacobians=True):
    import spec

    names = names or list(spec.OPS)
    unknown = [n for n in names if n not in spec.OPS]
    if unknown:
        raise VerifyError(f"unknown operation(s): {', '.join(unknown)}")
    return [check_op(impl, n, directory, with_jacobians) for n in names]


# ------------------------------------------------------------------ stdin/stdout protocol
class ProcessImplementation(Implementation):
    """A program speaking the line-oriented JSON protocol (docs/verify.md).

    Request, one line:  {"op": "log", "case": "random-0", "inputs": {"q": [w, x, y, z]}, "jacobians": true}
    Response, one line: {"outputs": {"out": [...]}, "jacobians": {"d_q": [...]}}   (jacobians optional)
                    or  {"not_provided": true}      (the program does not implement this op)
                    or  {"error": "message"}        (it refuses this case; counts as a failure)
    Non-finite numbers may be written as the strings "nan", "inf", "-inf" (or NaN/Infinity).
    All of an op's requests are written before its responses are read, so the program must
    answer each line in order and flush (or just exit at end of input)."""

    def __init__(self, argv, name=None, timeout=300, with_jacobians=True, conventions=None, notes=None):
        self.argv = list(argv)
        self.name = name or " ".join(self.argv)
        self.timeout = timeout
        self.with_jacobians = with_jacobians
        self.conventions = conventions or {"protocol": "line-oriented JSON over stdin/stdout"}
        self.notes = notes or {}

    def run(self, doc, cases):
        op = doc["op"]
        ids = [c["id"] for c in doc["cases"]]
        lines = [
            json.dumps(
                {"op": op, "case": cid, "inputs": _enc(c), "jacobians": self.with_jacobians}, separators=(",", ":")
            )
            for cid, c in zip(ids, cases)
        ]
        try:
            p = subprocess.run(
                self.argv, input="\n".join(lines) + "\n", capture_output=True, text=True, timeout=self.timeout
            )
        except FileNotFoundError:
            raise VerifyError(f"{self.name}: cannot run {self.argv[0]!r} (not found)") from None
        except subprocess.TimeoutExpired:
            raise VerifyError(f"{self.name}: {op}: no answer within {self.timeout} s") from None
        out = p.stdout.splitlines()
        if p.returncode != 0 and len(out) < len(cases):
            tail = (p.stderr.strip().splitlines() or [f"exit status {p.returncode}"])[-1]
            where = ids[len(out)] if len(out) < len(ids) else "-"
            raise VerifyError(f"{self.name}: {op}, case {where!r}: the program failed ({tail})")
        if len(out) != len(cases):
            where = ids[len(out)] if len(out) < len(ids) else ids[-1]
            raise VerifyError(
                f"{self.name}: {op}: answered {len(out)} lines for {len(cases)} requests "
                f"(first unanswered or extra at case {where!r})"
            )
        results = []
        not_provided = 0
        for cid, line in zip(ids, out):
            where = f"{self.name}: {op}, case {cid!r}"
            try:
                r = json.loads(line)
            except json.JSONDecodeError as exc:
                raise VerifyError(f"{where}: response is not JSON ({exc.msg}): {line[:60]!r}") from None
            if not isinstance(r, dict):
                raise VerifyError(f"{where}: response is not a JSON object: {line[:60]!r}")
            if r.get("not_provided"):
                not_provided += 1
                results.append(("error", "not provided for this case"))
            elif "error" in r:
                results.append(("error", str(r["error"])))
            elif "outputs" in r:
                results.append(("ok", r["outputs"], r.get("jacobians") or {}))
            else:
                raise VerifyError(f"{where}: response has none of outputs, error, not_provided: {line[:60]!r}")
        if not_provided == len(cases):
            return None
        return results


# ---------------------------------------------------------------------------- C ABI
class CImplementation(Implementation):
    """A C file implementing any of quatspec's signatures (generated/c/quatspec.h):
    ``void qs_<op>(inputs..., outputs...)`` and optionally
    ``void qs_<op>_with_jacobians(inputs..., outputs..., double *d_<arg>...)``.
    Compiled into a shared library and called through ctypes; an op whose symbols are
    absent is "not provided"."""

    def __init__(self, source, cc=None, cflags=(), with_jacobians=True, name=None):
        self.source = Path(source)
        self.name = name or str(source)
        self.with_jacobians = with_jacobians
        self.conventions = {"abi": "C: qs_<op>[_with_jacobians] as in generated/c/quatspec.h"}
        self.notes = {}
        if not self.source.exists():
            raise VerifyError(f"{self.source}: no such C source file")
        self._dir = tempfile.TemporaryDirectory(prefix="quatspec-verify-")
        lib = Path(self._dir.name) / "libimpl.so"
        cc = cc or os.environ.get("CC", "cc")
        cmd = [cc, "-std=c99", "-O2", "-fPIC", "-shared", *cflags, str(self.source), "-o", str(lib), "-lm"]
        try:
            p = subprocess.run(cmd, capture_output=True, text=True)
        except FileNotFoundError:
            raise VerifyError(f"{self.source}: C compiler {cc!r} not found (install gcc or clang, or set CC)") from None
        if p.returncode != 0:
            first = next((ln for ln in p.stderr.splitlines() if "error" in ln), p.stderr.strip()[:200])
            raise VerifyError(f"{self.source}: does not compile: {first}")
        self.lib = ctypes.CDLL(str(lib))

    def run(self, doc, cases):
        op = doc["op"]
        jac_fn = getattr(self.lib, f"qs_{op}_with_jacobians", None) if self.with_jacobians else None
        fn = jac_fn or getattr(self.lib, f"qs_{op}", None)
        if fn is None:
            return None
        fn.restype = None
        out_size = sum(_size(o["shape"]) for o in doc["outputs"])
        results = []
        for c in cases:
            args, outs, jacs = [], {}, {}
            for a in doc["inputs"]:
                v = c[a["name"]]
                args.append(ctypes.c_double(v) if not a["shape"] else (ctypes.c_double * len(v))(*v))
            for o in doc["outputs"]:
                buf = (ctypes.c_double * _size(o["shape"]))(*([math.nan] * _size(o["shape"])))
                outs[o["name"]] = buf
                args.append(buf)
            if jac_fn is not None:
                for a in doc["inputs"]:
                    n = out_size * _size(a["shape"])
                    buf = (ctypes.c_double * n)(*([math.nan] * n))
                    jacs[f"d_{a['name']}"] = buf
                    args.append(buf)
            fn(*args)
            results.append(("ok", {k: list(v) for k, v in outs.items()}, {k: list(v) for k, v in jacs.items()}))
        return results

    def close(self):
        self._dir.cleanup()


# ------------------------------------------------------------------------- rendering
def _fmt(x):
    if x is None:
        return "-"
    return "inf" if x == math.inf else (f"{x:.2f}" if x < 1000 else f"{x:.3g}")


def table(verdicts) -> str:
    head = ["op", "tol", "status", "passed/total", "worst value eps", "worst jac eps", "first failing case"]
    rows = []
    for v in verdicts:
        first = v.failures[0] if v.failures else None
        rows.append(
            [
                v.op,
                f"{v.tolerance_eps:g}",
                v.status,
                f"{v.passed}/{v.total}" if v.total else "-",
                _fmt(v.worst_value),
                _fmt(v.worst_jacobian) if v.jacobians_provided else "-",
                "" if first is None else f"{first.case} ({first.what})",
            ]
        )
    widths = [max(len(str(x)) for x in col) for col in zip(head, *rows)]

    def fmt(r):
        return "  ".join(str(x).ljust(w) for x, w in zip(r, widths)).rstrip()

    return "\n".join([fmt(head), fmt(["-" * w for w in widths])] + [fmt(r) for r in rows])


def _short(vals):
    if isinstance(vals, str):
        return vals
    return "[" + ", ".join(repr(float(x)) for x in vals) + "]"


def details(verdicts, limit=10) -> str:
    lines = []
    for v in [v for v in verdicts if v.failures][:limit]:
        f = v.failures[0]
        ins = ", ".join(f"{k}={_short(val) if isinstance(val, list) else repr(val)}" for k, val in f.inputs.items())
        lines.append(
            f"{v.op}: {len(v.failures)} failing case(s); first {f.case!r} [{', '.join(f.tags)}] "
            f"({f.what}, {_fmt(f.error_eps)} eps)\n  inputs   {ins}\n  expected {_short(f.expected)}\n"
            f"  got      {_short(f.got)}"
        )
    return "\n".join(lines)


def to_json(impl, verdicts, show=None) -> dict:
    return {
        "format": "quatspec-verify/1",
        "implementation": impl.name,
        "conventions": impl.conventions,
        "notes": impl.notes,
        "summary": {s: sum(v.status == s for v in verdicts) for s in ("pass", "fail", "not provided")},
        "ops": [v.to_json(show) for v in verdicts],
    }


# ------------------------------------------------------------------------------- CLI
def make_implementation(args):
    from . import libadapters

    chosen = [x for x in (args.adapter, args.cmd, args.c_source) if x]
    if len(chosen) != 1:
        raise VerifyError("give exactly one of --adapter NAME, --cmd PROGRAM, --c-source FILE.c")
    if args.adapter:
        return libadapters.get(args.adapter, with_jacobians=not args.no_jacobians)
    if args.cmd:
        return ProcessImplementation(shlex.split(args.cmd), with_jacobians=not args.no_jacobians)
    return CImplementation(args.c_source, cflags=shlex.split(args.cflags or ""), with_jacobians=not args.no_jacobians)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m conformance.verify", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--adapter", help="a shipped adapter: rowan, scipy, numpy-quaternion, eigen")
    ap.add_argument("--cmd", help="a program speaking the stdin/stdout protocol (shell-quoted)")
    ap.add_argument("--c-source", help="a C file implementing qs_<op> signatures")
    ap.add_argument("--cflags", help="extra compiler flags for --c-source")
    ap.add_argument("--op", action="append", help="only this operation (repeatable)")
    ap.add_argument("--vectors", type=Path, default=VECTOR_DIR, help="vector directory (default: the checked-in set)")
    ap.add_argument("--json", type=Path, help="also write the result as JSON to this file")
    ap.add_argument("--no-jacobians", action="store_true", help="do not ask for or check Jacobians")
    ap.add_argument("--show", type=int, default=20, help="failing case ids listed per op in --json (default 20)")
    ap.add_argument("--report", type=Path, help="write the Markdown report of every shipped adapter to this file")
    args = ap.parse_args(argv)
    try:
        if args.report:
            from . import libadapters

            text = libadapters.markdown_report(args.op, args.vectors)
            args.report.parent.mkdir(parents=True, exist_ok=True)
            args.report.write_text(text)
            print(f"wrote {args.report}")
            return 0
        impl = make_implementation(args)
        try:
            verdicts = verify(impl, args.op, args.vectors, with_jacobians=not args.no_jacobians)
        finally:
            impl.close()
    except VerifyError as exc:
        print(f"verify: {exc}", file=sys.stderr)
        return 2
    except VectorFileError as exc:
        print(f"verify: {exc}", file=sys.stderr)
        return 2
    print(f"{impl.name}: conformance against the quatspec vectors (errors in eps = 2^-52 of the case's scale)\n")
    print(table(verdicts))
    d = details(verdicts)
    if d:
        print("\n" + d)
    s = {k: sum(v.status == k for v in verdicts) for k in ("pass", "fail", "not provided")}
    print(f"\n{s['pass']} pass, {s['fail']} fail, {s['not provided']} not provided")
    if args.json:
        args.json.write_text(json.dumps(to_json(impl, verdicts, args.show), indent=1) + "\n")
    return 1 if s["fail"] else 0


if __name__ == "__main__":
    sys.exit(main())
