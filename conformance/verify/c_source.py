"""`--c-source FILE.c`: a C file with quatspec's signatures, compiled and run in a worker.

The file is compiled with ``-include quatspec.h -include quatspecf.h``: headers verify
writes from the vector files' shapes, the same prototypes as generated/c/quatspec.h
(``qs_<op>``, double) and the float target's (``qsf_<op>``, float), so a function defined
with another signature is a compile error naming it.  The library then runs in verify's
worker process (conformance.verify.worker): a crash or a hang is reported with its op and
case, never taking verify down.
"""

from __future__ import annotations

import os
import shlex
import subprocess
import tempfile
from pathlib import Path

from ..errors import VerifyError
from ..libraries.base import worker_command, worker_env
from ..process import ProcessImplementation
from ..shapes import size
from ..vector_io import load_header, op_names

PREFIXES = {"double": "qs_", "float": "qsf_"}
HEADERS = {"double": "quatspec.h", "float": "quatspecf.h"}


def prototypes(header: dict, scalar: str, prefix: str | None = None) -> list:
    """The value and _with_jacobians prototypes of one op, as generated/c/quatspec.h
    writes them (scalars by value, arrays as T name[n], scalar outputs by pointer), with
    the functions' ``prefix`` (default qs_ for double, qsf_ for float); for a document of
    one function (``function``: <op>_with_tangent_jacobians), that function's alone."""
    prefix = prefix or PREFIXES[scalar]
    ins = [
        f"{scalar} {a['name']}" if not a["shape"] else f"const {scalar} {a['name']}[{size(a['shape'])}]"
        for a in header["inputs"]
    ]
    outs = [
        f"{scalar} *{o['name']}" if not o["shape"] else f"{scalar} {o['name']}[{size(o['shape'])}]"
        for o in header["outputs"]
    ]
    jacs = [f"{scalar} *d_{a['name']}" for a in header["inputs"]]
    if "function" in header:
        return [f"void {prefix}{header['function']}({', '.join(ins + outs + jacs)});"]
    op = header["op"]
    return [
        f"void {prefix}{op}({', '.join(ins + outs)});",
        f"void {prefix}{op}_with_jacobians({', '.join(ins + outs + jacs)});",
    ]


def header_text(directory, scalar: str, prefix: str | None = None) -> str:
    guard = f"QUATSPEC_VERIFY_{scalar.upper()}_PROTOTYPES_H"
    lines = [
        f"/* {HEADERS[scalar]}: the {scalar} prototypes of every op, written by quatspec's verify from the",
        " * vector files; a definition with another signature is a compile error. */",
        f"#ifndef {guard}",
        f"#define {guard}",
    ]
    for name in op_names(directory):
        lines += prototypes(load_header(name, directory), scalar, prefix)
    return "\n".join(lines + [f"#endif /* {guard} */", ""])


def _first_error(stderr: str) -> str:
    lines = stderr.strip().splitlines()
    return next((ln.strip() for ln in lines if "error" in ln), lines[0].strip() if lines else "?")


class CSource:
    """Compile ``source`` into a shared library; ``implementation()`` runs it isolated.

    ``prefix``: the functions' prefix (a generated standalone package's, e.g. my_), for the
    precision's scalar type; default qs_ (double) and, at float32, qsf_ (float) too.  The
    source's own folder is on the include path (a generated file includes its header)."""

    def __init__(self, source, directory, precision="float64", cflags=(), cc=None, timeout=10.0, prefix=None):
        self.source = Path(source)
        if not self.source.is_file():
            raise VerifyError(f"{self.source}: no such C source file")
        if prefix is not None and not (prefix.replace("_", "a").isidentifier()):
            raise VerifyError(f"--prefix {prefix!r} is not the start of a C identifier")
        self._dir = tempfile.TemporaryDirectory(prefix="quatspec-verify-")
        d = Path(self._dir.name)
        own = "float" if precision == "float32" else "double"
        for scalar, name in HEADERS.items():
            (d / name).write_text(header_text(directory, scalar, prefix if scalar == own else None))
        self.library = d / "libimpl.so"
        cc = cc or os.environ.get("CC", "cc")
        cmd = [cc, "-std=c99", "-O2", "-fPIC", "-shared", f"-I{d}", f"-I{self.source.resolve().parent}"]
        cmd += ["-include", str(d / HEADERS["double"]), "-include", str(d / HEADERS["float"])]
        cmd += [*cflags, str(self.source), "-o", str(self.library), "-lm"]
        self.command = shlex.join(cmd)
        try:
            p = subprocess.run(cmd, capture_output=True, text=True)
        except FileNotFoundError:
            raise VerifyError(f"{self.source}: C compiler {cc!r} not found (install gcc or clang, or set CC)") from None
        if p.returncode != 0:
            raise VerifyError(f"{self.source}: does not compile: {_first_error(p.stderr)}")
        if prefix is not None:
            self.prefixes = [f"{prefix}:{own}"]
        else:
            scalars = ["float", "double"] if precision == "float32" else ["double"]
            self.prefixes = [f"{PREFIXES[s]}:{s}" for s in scalars]
        self.timeout = timeout

    def implementation(self):
        args = ["c-library", str(self.library)] + [x for p in self.prefixes for x in ("--prefix", p)]
        abi = " or ".join(f"{p.split(':')[0]}<op>[_with_jacobians] ({p.split(':')[1]})" for p in self.prefixes)
        return ProcessImplementation(
            worker_command(*args),
            name=str(self.source),
            timeout=self.timeout,
            per_op=False,
            conventions={"abi": f"C: {abi}, as in generated/c/quatspec.h", "compiled": self.command},
            env=worker_env(),
        )

    def close(self):
        self._dir.cleanup()
