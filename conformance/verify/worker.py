"""`python -m conformance.verify.worker`: verify's child process.  It serves one
implementation over the stdin/stdout protocol of docs/verify.md, one answer line per
request, flushed at once, so that verify (the parent) survives its crashes and hangs and
knows the case each happened at.

  python -m conformance.verify.worker c-library LIB.so [--prefix PREFIX:SCALAR]...
        a compiled C file (verify --c-source); prefixes tried in order, e.g. qsf_:float
  python -m conformance.verify.worker library NAME
        a shipped Python-library adapter (conformance.libraries)

The first request of each op carries its vector header (inputs, outputs, Jacobian shapes);
a request with a "claim" field runs that documented function of a library instead.
"""

from __future__ import annotations

import argparse
import json
import sys

from ..adapters import CLibrary
from ..vector_io import decode


class CFile:
    """A compiled C file: the first prefix whose functions exist serves the op."""

    def __init__(self, library, prefixes):
        self.libs = [CLibrary(library, prefix, scalar) for prefix, scalar in prefixes]

    def run(self, doc, inputs, jacobians=True, claim=None):
        for lib in self.libs:
            res = lib.run(doc, inputs, jacobians)
            if res is not None:
                return res
        return None


def _implementation(args):
    if args.kind == "c-library":
        prefixes = [tuple(p.split(":", 1)) for p in args.prefix or ["qs_:double"]]
        return CFile(args.target, prefixes)
    from .. import libraries

    return libraries.adapter(args.target)()


def _decoded(inputs):
    return {k: ([decode(x) for x in v] if isinstance(v, list) else decode(v)) for k, v in inputs.items()}


def serve(impl, lines, write):
    headers: dict = {}
    for line in lines:
        if not line.strip():
            continue
        req = json.loads(line)
        op = req["op"]
        if "header" in req:
            headers[op] = {**req["header"], "op": op}
        if op not in headers:
            write({"error": f"no header was sent for op {op!r}"})
            continue
        res = impl.run(headers[op], [_decoded(req["inputs"])], bool(req.get("jacobians", True)), claim=req.get("claim"))
        if res is None:
            write({"not_provided": True})
        elif res[0].error is not None:
            write({"error": res[0].error})
        else:
            write({"outputs": res[0].outputs, "jacobians": res[0].jacobians})


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m conformance.verify.worker")
    ap.add_argument("kind", choices=["c-library", "library"])
    ap.add_argument("target", help="the shared library, or the shipped adapter's name")
    ap.add_argument("--prefix", action="append", help="PREFIX:SCALAR of the C functions (c-library)")
    args = ap.parse_args(argv)
    impl = _implementation(args)
    out = sys.stdout

    def write(obj):
        out.write(json.dumps(obj) + "\n")
        out.flush()  # one line per case, at once: a crash is pinned to its case

    serve(impl, sys.stdin, write)
    return 0


if __name__ == "__main__":
    sys.exit(main())
