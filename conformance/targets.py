"""The generated targets and their conformance checks, read from generated/targets.json
(written by the generator from each target's description; conformance/ never imports the
generator).

Each target has a ``scalar`` (float64 or float32: the precision it is judged at), a
``covers`` ("full", or "ordinary": cases tagged full-range are out of range for it) and
``checks``, each a column of the conformance report with a ``kind`` that has one generic
loader in conformance.adapters.  A new target of an existing kind needs no code here.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from . import adapters, judge
from .errors import ConformanceError
from .runner import OpResult, check_op
from .vector_io import VECTOR_DIR, load, op_names, vector_dir

TARGETS_JSON = adapters.ROOT / "generated" / "targets.json"


@dataclass(frozen=True)
class Check:
    """One conformance column: check ``id`` of ``target``, loaded by ``kind`` with ``params``."""

    id: str
    kind: str
    target: str
    precision: judge.Precision
    covers: str
    params: dict = field(default_factory=dict)


def checks(path: Path = TARGETS_JSON) -> list[Check]:
    """Every check of every target, in the order of the file."""
    try:
        doc = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ConformanceError(f"{path}: cannot read the target descriptions ({exc}); run `make generate`") from None
    out = []
    for t in doc["targets"]:
        if t["scalar"] not in judge.PRECISIONS:
            raise ConformanceError(
                f"{path}: target {t['name']}: scalar {t['scalar']!r} is not one of {sorted(judge.PRECISIONS)}"
            )
        if t["covers"] not in judge.COVERS:
            raise ConformanceError(f"{path}: target {t['name']}: covers {t['covers']!r} is not one of {judge.COVERS}")
        for c in t["checks"]:
            if c["kind"] not in adapters.LOADERS and c["kind"] != "c-runner":
                raise ConformanceError(f"{path}: check {c['id']!r} has a kind no loader knows: {c['kind']!r}")
            out.append(
                Check(c["id"], c["kind"], t["name"], judge.PRECISIONS[t["scalar"]], t["covers"], dict(c["params"]))
            )
    return out


def _resolve(params):
    """Paths in params are relative to the repository root."""
    out = dict(params)
    for key in ("library", "exe"):
        if key in out:
            out[key] = adapters.ROOT / out[key]
    return out


def implementation(check: Check, **overrides):
    """The Implementation of a check of kind c-abi, python-numpy, python-casadi or cmd;
    ``overrides`` replace params (e.g. library= a freshly built one in the tests)."""
    return adapters.LOADERS[check.kind](**{**_resolve(check.params), **overrides})


def run(check: Check, names=None, directory: Path = VECTOR_DIR, **overrides) -> list[OpResult]:
    """The check's OpResult for every op (``names``, default every op of the vectors)."""
    names = names or op_names(directory)
    if check.kind == "c-runner":
        exe = overrides.get("exe", _resolve(check.params)["exe"])
        tols = {n: load(n, directory)["tolerance_eps"] for n in names}
        by_op = adapters.c_runner_results(exe, names, vector_dir(directory, check.precision), check.covers, tols)
        missing = [n for n in names if n not in by_op]
        if missing:
            raise ConformanceError(f"{check.id}: no result for {', '.join(missing)} (stale build? run `make build`)")
        return [by_op[n] for n in names]
    impl = implementation(check, **overrides)
    try:
        return [check_op(impl, n, directory, precision=check.precision, covers=check.covers) for n in names]
    finally:
        impl.close()
