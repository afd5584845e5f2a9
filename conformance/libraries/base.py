"""The base of the Python-library adapters: a table of functions, run one case at a time."""

from __future__ import annotations

import importlib.metadata
import importlib.util
import warnings

import numpy as np

from ..contract import QUATSPEC, Contract
from ..errors import VerifyError
from ..implementation import Answer
from ..process import ProcessImplementation


class PythonLibrary:
    """A Python library behind quatspec's op names.

    Class attributes (read without importing the library): ``title``, ``module`` (what to
    import), ``distribution`` (its package-index name, for the version and the install
    hint), ``conventions`` and ``notes`` (the mapping, for the report), ``claims``
    (conventions its documentation states, checked by verify).  ``functions()`` imports
    the library and returns ({op: f(inputs) -> {output: values}}, {claim function name:
    f(inputs) -> {output: values}}).  An exception in f is the library refusing the case
    (a failure, with its message); keys d_<arg> of its result are Jacobians."""

    title = "library"
    module = ""
    distribution = ""
    conventions: dict = {}
    notes: dict = {}
    claims: list = []
    # what the library documents (conformance.contract): cases outside it are not judged,
    # equivalent answers are equal; quatspec's own contract until an adapter says otherwise
    contract: Contract = QUATSPEC

    @classmethod
    def installed(cls) -> bool:
        # the top-level package only: find_spec of "scipy.spatial.transform" imports its
        # parents, half a second spent in verify itself rather than in its worker
        return importlib.util.find_spec(cls.module.split(".")[0]) is not None

    @classmethod
    def version(cls) -> str:
        try:
            return importlib.metadata.version(cls.distribution)
        except importlib.metadata.PackageNotFoundError:
            return "?"

    @classmethod
    def require(cls):
        if not cls.installed():
            raise VerifyError(f"{cls.distribution} is not installed: pip install {cls.distribution} (or `make setup`)")

    @classmethod
    def display_name(cls) -> str:
        return f"{cls.title} {cls.version()}"

    @classmethod
    def implementation(cls, key, timeout):
        """The library isolated in a worker process (what verify runs)."""
        return isolated(cls, key, timeout)

    def __init__(self):
        self.require()
        self.ops, self.claim_functions = self.functions()
        self.name = self.display_name()

    def functions(self):  # pragma: no cover - every adapter defines it
        raise NotImplementedError

    def run(self, doc, inputs, jacobians=True, claim=None):
        fn = self.claim_functions.get(claim) if claim else self.ops.get(doc["op"])
        if fn is None:
            return None
        results = []
        for c in inputs:
            try:
                with warnings.catch_warnings(), np.errstate(all="ignore"):
                    warnings.simplefilter("ignore")
                    out = fn(c)
                flat = {k: np.asarray(v, dtype=float).reshape(-1).tolist() for k, v in out.items()}
                results.append(
                    Answer(
                        {k: v for k, v in flat.items() if not k.startswith("d_")},
                        {k: v for k, v in flat.items() if k.startswith("d_")} if jacobians else {},
                    )
                )
            except Exception as exc:  # the library rejects this input
                first = str(exc).splitlines()[0] if str(exc) else ""
                results.append(Answer(error=f"{type(exc).__name__}: {first}"))
        return results

    def close(self):
        pass


# "conformance" or "quatspec.conformance": the package this module is part of
_CONFORMANCE = __package__.rsplit(".", 1)[0]


def worker_command(*args) -> list:
    """argv of verify's worker process (conformance.verify.worker) with ``args``.  The module
    is named from this package's own name: ``conformance`` in the repository,
    ``quatspec.conformance`` in the installed wheel."""
    import sys

    return [sys.executable, "-m", f"{_CONFORMANCE}.verify.worker", *args]


def worker_env() -> dict:
    """The environment of a worker: this conformance package first on its path."""
    import os
    from pathlib import Path

    # the folder holding this package's top-level package (the repository, or site-packages
    # for quatspec.conformance): never the quatspec package's own folder, whose subpackage
    # `casadi` would shadow CasADi itself
    here = str(Path(__file__).resolve().parents[len(__package__.split("."))])
    path = os.environ.get("PYTHONPATH", "")
    return {**os.environ, "PYTHONPATH": here + (os.pathsep + path if path else "")}


def isolated(cls, key, timeout):
    """A shipped Python library run in a worker process (crashes and hangs are caught)."""
    cls.require()
    impl = ProcessImplementation(
        worker_command("library", key),
        name=cls.display_name(),
        timeout=timeout,
        per_op=False,
        conventions=cls.conventions,
        notes=cls.notes,
        claims=cls.claims,
        env=worker_env(),
    )
    impl.contract = cls.contract
    return impl
