"""One generic loader per check kind of generated/targets.json (generator/target.py):

  c-abi          :class:`CLibrary`      a shared library through ctypes (library, prefix, scalar)
  c-runner       :func:`c_runner_results`  the standalone C runner, which judges by itself (exe)
  python-numpy   :class:`NumpyPackage`  the NumPy package, compiled or pure path (module, path)
  python-casadi  :class:`CasadiPackage` the CasADi package's Functions evaluated numerically
                                        (module, graph)
  cmd            :class:`Program`       a program speaking quatspec-verify's --cmd protocol
                                        (exe): the Rust crate's conformance runner

Each but c-runner is an Implementation (conformance.implementation), so
a new target of an existing kind needs no code here: conformance.targets builds the
loader from the target's description.
"""

from __future__ import annotations

import ctypes
import importlib
import math
import subprocess
from pathlib import Path

import numpy as np

from . import judge
from .errors import ConformanceError
from .implementation import Answer, nan_list
from .mirror import write_mirrors
from .process import ProcessImplementation
from .shapes import size
from .vector_io import VECTOR_DIR

ROOT = Path(__file__).resolve().parent.parent
C_LIBRARY = ROOT / "build" / "c" / "libquatspec.so"
C_RUNNER = ROOT / "build" / "c" / "qs_conformance"
_CTYPES = {"double": ctypes.c_double, "float": ctypes.c_float}


def _shape(entry):
    return tuple(entry["shape"])


class CLibrary:
    """A C library with quatspec's signatures (``<prefix><op>`` and
    ``<prefix><op>_with_jacobians`` as in generated/c/quatspec.h, in ``scalar`` = "double"
    or "float"), through ctypes.  An op whose symbols are absent is not provided; an op with
    only the value function is checked without Jacobians."""

    def __init__(self, library=C_LIBRARY, prefix="qs_", scalar="double", name=None):
        self.path = Path(library)
        if not self.path.exists():
            raise ConformanceError(f"{self.path}: not built; run `make build`")
        if scalar not in _CTYPES:
            raise ConformanceError(f"{self.path}: scalar must be one of {sorted(_CTYPES)}, not {scalar!r}")
        try:
            self.lib = ctypes.CDLL(str(self.path))
        except OSError as exc:
            raise ConformanceError(f"{self.path}: cannot load ({exc})") from None
        self.prefix, self.scalar = prefix, scalar
        self.name = name or str(self.path)
        self.conventions = {"abi": f"C: {prefix}<op>[_with_jacobians] with {scalar} arguments"}
        self.notes: dict = {}

    def functions(self, op, jacobians=True, function=None):
        """(function, computes Jacobians) for op, or (None, False); ``function`` (a vector
        document's, e.g. <op>_with_tangent_jacobians) computes both, its Jacobians optional."""
        if function is not None:
            f = getattr(self.lib, f"{self.prefix}{function}", None)
            fj = f if jacobians else None
        else:
            fj = getattr(self.lib, f"{self.prefix}{op}_with_jacobians", None) if jacobians else None
            f = fj or getattr(self.lib, f"{self.prefix}{op}", None)
        if f is not None:
            f.restype = None
        return f, fj is not None

    def call(self, doc, inputs, with_jacobians=True, fn=None):
        """One call: (outputs, jacobians) as {name: flat list of floats}."""
        T = _CTYPES[self.scalar]
        if fn is None:
            fn, with_jacobians = self.functions(doc["op"], with_jacobians, doc.get("function"))
            if fn is None:
                raise ConformanceError(f"{self.path}: no function {self.prefix}{doc.get('function', doc['op'])}")
        args, outs, jacs = [], {}, {}
        for a in doc["inputs"]:
            v = inputs[a["name"]]
            args.append(T(v) if not a["shape"] else (T * len(v))(*v))
        for o in doc["outputs"]:
            n = size(o["shape"])
            outs[o["name"]] = buf = (T * n)(*nan_list(n))
            args.append(buf)
        if with_jacobians:
            for j in doc["jacobians"]:
                n = size(j["shape"])
                jacs[j["name"]] = buf = (T * n)(*nan_list(n))
                args.append(buf)
        elif "function" in doc:  # no Jacobian requested: NULL pointers
            args += [None] * len(doc["jacobians"])
        fn(*args)
        return {k: list(v) for k, v in outs.items()}, {k: list(v) for k, v in jacs.items()}

    def run(self, doc, inputs, jacobians=True):
        fn, with_jacobians = self.functions(doc["op"], jacobians, doc.get("function"))
        if fn is None:
            return None
        return [Answer(*self.call(doc, c, with_jacobians, fn)) for c in inputs]

    def close(self):
        pass


def _batch(doc, inputs):
    return [
        np.array([c[a["name"]] for c in inputs], dtype=np.float64).reshape((len(inputs),) + _shape(a))
        for a in doc["inputs"]
    ]


class NumpyPackage:
    """The generated NumPy package (``module``), through ``path`` "native" (its compiled
    batch kernels: ``library``, or the library the package finds itself) or "pure" (the
    pure-NumPy code, as with QUATSPEC_PURE_NUMPY=1)."""

    def __init__(self, module="quatspec", path="native", library=None):
        self.mod = importlib.import_module(module)
        self.native = importlib.import_module(module + "._native")
        self.name = f"{module} ({path})"
        self.conventions, self.notes = {}, {}
        if path == "pure":
            self.lib = None
        elif path == "native":
            self.lib = self.native.load(library) if library is not None else self.native.library()
            if self.lib is None:
                where = library or "the package's search path (QUATSPEC_LIBRARY, build/c/libquatspec.so)"
                raise ConformanceError(
                    f"{module}: no compiled batch kernels for this package in {where}; run `make build`"
                )
        else:
            raise ConformanceError(f"{module}: path must be native or pure, not {path!r}")

    def run(self, doc, inputs, jacobians=True):
        fn = getattr(self.mod, doc.get("function", doc["op"] + "_with_jacobians"), None)
        if fn is None:
            return None
        with self.native.using(self.lib):
            res = fn(*_batch(doc, inputs))
        res = res if isinstance(res, tuple) else (res,)
        names = [o["name"] for o in doc["outputs"]] + [j["name"] for j in doc["jacobians"]]
        n_out = len(doc["outputs"])
        out = []
        for i in range(len(inputs)):
            flat = [np.asarray(r)[i].reshape(-1).tolist() for r in res]
            out.append(Answer(dict(zip(names[:n_out], flat[:n_out])), dict(zip(names[n_out:], flat[n_out:]))))
        return out

    def close(self):
        pass


class CasadiPackage:
    """The generated CasADi package's prebuilt Functions (``graph`` SX or MX), evaluated
    numerically over the whole batch at once with ``Function.map``.

    One adapter property is declared here, not in the vectors: CasADi folds ``0 * x`` to 0
    and ``if_else(c, 0, x)`` to a select while it builds a graph, where IEEE arithmetic
    gives NaN for x = inf or NaN.  So at non-finite inputs a Jacobian entry of 0 is not a
    statement about the spec (left unstated: None), and a non-finite entry only states
    that it is not finite (judge.NONFINITE): a folded-away inf * 0 turns an expected NaN
    into inf (power's d_t at w = -inf).  Values, and every entry at finite inputs, are
    compared as for every other implementation."""

    def __init__(self, module="quatspec.casadi", graph="SX"):
        self.qc = importlib.import_module(module)
        self.graph = graph
        self.name = f"{module} ({graph})"
        self.conventions, self.notes = {}, {}

    def run(self, doc, inputs, jacobians=True):
        name = doc.get("function", doc["op"] + "_with_jacobians")
        if not hasattr(self.qc, name):
            return None
        f = self.qc.function(name, kind=self.graph).map(len(inputs))
        args = []
        for a, vals in zip(doc["inputs"], _batch(doc, inputs)):
            shape = _shape(a)
            if shape == (3, 3):
                args.append(np.hstack(list(vals)))
            elif shape == ():
                args.append(vals.reshape(1, -1))
            else:
                args.append(vals.T)
        res = f(*args)
        res = res if isinstance(res, (list, tuple)) else [res]
        names = [o["name"] for o in doc["outputs"]] + [j["name"] for j in doc["jacobians"]]
        shapes = [_shape(o) for o in doc["outputs"]] + [tuple(j["shape"]) for j in doc["jacobians"]]
        out = [Answer({}, {}) for _ in inputs]
        finite = [all(np.all(np.isfinite(c[a["name"]])) for a in doc["inputs"]) for c in inputs]
        for n, shape, r in zip(names, shapes, res):
            r = np.array(r)
            cols = shape[1] if len(shape) == 2 else 1
            for i in range(len(inputs)):
                vals = r[:, i * cols : (i + 1) * cols].reshape(-1).tolist()  # row-major flattening of the block
                if n.startswith("d_"):
                    if not finite[i]:
                        vals = [None if v == 0 else (v if math.isfinite(v) else judge.NONFINITE) for v in vals]
                    out[i].jacobians[n] = vals
                else:
                    out[i].outputs[n] = vals
        return out

    def close(self):
        pass


class Program(ProcessImplementation):
    """A target's conformance program (``exe``) behind the protocol of ``quatspec-verify
    --cmd`` (docs/verify.md), the way verify checks any implementation.  One process
    serves the whole run: the program answers each request on its own flushed line, so
    the requests of an op need not end its input (a crash or a hang is still pinned to its
    case: conformance.process)."""

    def __init__(self, exe, name=None, timeout=30.0):
        exe = Path(exe)
        if not exe.exists():
            raise ConformanceError(f"{exe}: not built; run `make build`")
        super().__init__([str(exe)], name=name or exe.name, timeout=timeout, per_op=False)

    def run(self, doc, inputs, jacobians=True):
        """The answers with the protocol's "nan", "inf", "-inf" as floats, as every other
        loader's (a malformed value is left for the judge's validation to name)."""
        answers = super().run(doc, inputs, jacobians)
        if answers is None:
            return None
        for a in answers:
            if a.error is None:
                a.outputs = {k: _numbers(v) for k, v in (a.outputs or {}).items()}
                a.jacobians = {k: _numbers(v) for k, v in (a.jacobians or {}).items()}
        return answers


def _numbers(values):
    """A protocol answer's block with its non-finite strings as floats."""
    if not isinstance(values, list):
        return values
    return [float(x) if isinstance(x, str) and x in ("nan", "inf", "-inf") else x for x in values]


def c_runner_results(exe=C_RUNNER, names=None, directory=VECTOR_DIR, covers="full", tolerances=None):
    """Run the standalone C runner (conformance/c_runner) and read its --machine lines into
    {op: OpResult}; the runner does all the judging itself, in C, from the text mirrors of
    the vector files in ``directory`` (made from the JSON here if missing or stale)."""
    from .runner import OpResult

    exe = Path(exe)
    if not exe.exists():
        raise ConformanceError(f"{exe}: not built; run `make build`")
    text = write_mirrors(directory, names)
    cmd = [str(exe), "--machine", "--dir", str(text), "--covers", covers]
    for n in names or []:
        cmd += ["--op", n]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode not in (0, 1):
        raise ConformanceError(f"{exe}: {p.stderr.strip() or f'exit status {p.returncode}'}")
    results = {}
    for line in p.stdout.splitlines():
        f = line.split(" ", 8)
        if f[0] != "result" or len(f) != 9:
            raise ConformanceError(f"{exe}: unexpected output line {line!r}")
        r = OpResult(f[1], (tolerances or {}).get(f[1], math.nan))
        r.all.passed, r.all.total, r.all.out_of_range = int(f[2]), int(f[3]), int(f[4])
        r.all.failed = r.all.total - r.all.passed - r.all.out_of_range
        r.all.worst_value = None if f[5] == "-" else float.fromhex(f[5])
        r.all.worst_jacobian = None if f[6] == "-" else float.fromhex(f[6])
        r.all.jacobians_not_checked = int(f[7])
        r.jacobians_provided = True
        if f[8] != "-":
            r.failures.append(
                judge.CaseVerdict(f[8], [], "ordinary", "fail", what="value or Jacobian (run the C runner for details)")
            )
        results[r.op] = r
    return results


# the loader of each check kind a target may declare (generator/target.py's CHECK_KINDS, but
# c-runner, a process conformance/targets.py runs): the kinds are written in both places,
# since conformance/ never imports generator/, and tests/test_targets_conform.py checks they agree
LOADERS = {"c-abi": CLibrary, "python-numpy": NumpyPackage, "python-casadi": CasadiPackage, "cmd": Program}
