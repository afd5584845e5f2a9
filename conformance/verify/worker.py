"""`python -m conformance.verify.worker`: verify's child process.  It serves one
implementation over the stdin/stdout protocol of docs/verify.md, one answer line per
request, flushed at once, so that verify (the parent) survives its crashes and hangs and
knows the case each happened at.

  python -m conformance.verify.worker c-library LIB.so [--prefix PREFIX:SCALAR]...
        a compiled C file (verify --c-source); prefixes tried in order, e.g. qsf_:float
  python -m conformance.verify.worker library NAME
        a shipped Python-library adapter (conformance.libraries)
  python -m conformance.verify.worker numpy-package PKG
  python -m conformance.verify.worker casadi-package PKG [--graph SX|MX]
        a generated NumPy or CasADi package (a folder, or an importable name), e.g. the
        standalone package `python -m generator --spec FILE` writes

The first request of each op carries its vector header (inputs, outputs, Jacobian shapes);
a request with a "claim" field runs that documented function of a library instead.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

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


class GeneratedPackage:
    """A generated NumPy package (its NumPy kernels) or CasADi package, by the loaders the
    conformance runners use for quatspec's own (conformance.adapters)."""

    def __init__(self, kind, target, graph="SX"):
        from ..adapters import CasadiPackage, NumpyPackage

        module = importable(target)
        self.impl = NumpyPackage(module, path="pure") if kind == "numpy-package" else CasadiPackage(module, graph)

    def run(self, doc, inputs, jacobians=True, claim=None):
        return None if claim else self.impl.run(doc, inputs, jacobians)


def importable(target: str) -> str:
    """The module name of ``target``, a package folder (its top package's parent goes on
    sys.path) or already an importable name."""
    path = Path(target)
    if not path.is_dir():
        return target
    path = path.resolve()
    top = path
    while (top.parent / "__init__.py").is_file():
        top = top.parent
    sys.path.insert(0, str(top.parent))
    return ".".join(path.relative_to(top.parent).parts)


def _implementation(args):
    if args.kind == "c-library":
        prefixes = [tuple(p.split(":", 1)) for p in args.prefix or ["qs_:double"]]
        return CFile(args.target, prefixes)
    if args.kind in ("numpy-package", "casadi-package"):
        return GeneratedPackage(args.kind, args.target, args.graph)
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
    ap.add_argument("kind", choices=["c-library", "library", "numpy-package", "casadi-package"])
    ap.add_argument("target", help="the shared library, or the shipped adapter's name")
    ap.add_argument("--prefix", action="append", help="PREFIX:SCALAR of the C functions (c-library)")
    ap.add_argument("--graph", choices=["SX", "MX"], default="SX", help="casadi-package: the symbols")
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
