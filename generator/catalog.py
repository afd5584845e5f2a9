"""Validating and lowering a list of spec entries, through the cache (generator.cache).

The entries the cache does not hold are lowered first, in worker processes (one per core,
$QUATSPEC_GENERATOR_JOBS to say how many; 1: in this process), since each entry's lowering
is independent SymPy work: a cold run of quatspec's catalog is minutes on one core.  A
worker returns the pickled functions, as the cache stores them; an entry a worker could
not lower is lowered again here, so that its error is raised as it would be without
workers."""

from __future__ import annotations

import os
import time

from spec.errors import SpecError

from .cache import Cache, attached, detached
from .lower import lower_entry
from .relabel import relabeled_functions
from .validate import validate

JOBS = "QUATSPEC_GENERATOR_JOBS"


def lower_catalog(ops, fmt, cache: Cache, log=lambda *_: None, into: str = "") -> dict:
    """{entry name: its lowered functions} of ``ops`` for format ``fmt``, each validated
    first (a malformed entry raises SpecError naming it, and its file for a user's entry)."""
    names = {op.name for op in ops}
    twins = {op.name for op in ops if op.relabeling is not None and op.relabeling.base in names}
    ahead = _lowered_ahead([op for op in ops if op.name not in twins and not cache.has(op, fmt)], fmt)
    catalog: dict = {}
    for i, op in enumerate(ops, 1):
        t = time.perf_counter()
        if op.name in twins:
            # a relabeling of an entry lowered here: calls of the base's functions
            catalog[op.name] = relabeled_functions(op, catalog[op.relabeling.base])
            log(f"  [{i:2d}/{len(ops)}] {op.name:24s} relabels {op.relabeling.base}{into}")
            continue
        hits = len(cache.hits)
        done = ahead.pop(op.name, None)
        compute = (lambda op=op: _validated_and_lowered(op, fmt)) if done is None else (lambda done=done: done[0])
        catalog[op.name] = cache.lowered(op, fmt, compute)
        seconds = time.perf_counter() - t if done is None else done[1]  # (a worker's: its own time)
        took = f"  [{i:2d}/{len(ops)}] {op.name:24s} {{}} {seconds:5.2f} s"
        if len(cache.hits) > hits:  # (counting the operations would cost what the cache saved)
            log(took.format("from the cache   ") + into)
        else:
            counts = "/".join(str(f.count_ops()) for f in catalog[op.name])
            log(took.format("derived + lowered") + f", {counts:>13s} ops (value/with Jacobians/full range){into}")
    return catalog


def _jobs() -> int:
    return max(1, int(os.environ.get(JOBS) or os.cpu_count() or 1))


_AHEAD: tuple = ()  # (entries, format) a worker lowers, by index (a forked worker inherits it)


def _lowered_ahead(ops, fmt) -> dict:
    """{entry name: (its lowered functions, seconds)} of ``ops``, lowered by worker
    processes; {} where one process would do (one core, one entry, no fork)."""
    import multiprocessing

    jobs = min(_jobs(), len(ops))
    if jobs < 2 or "fork" not in multiprocessing.get_all_start_methods():
        return {}
    global _AHEAD
    _AHEAD = (ops, fmt)
    try:
        with multiprocessing.get_context("fork").Pool(jobs) as pool:
            results = pool.map(_lower_one, range(len(ops)), chunksize=1)
    finally:
        _AHEAD = ()
    return {op.name: (attached(r[0], op), r[1]) for op, r in zip(ops, results) if r is not None}


def _lower_one(i):
    """In a worker: entry ``i`` of _AHEAD lowered, pickled without its entry (None if it
    raised: lowered again in the parent, which raises the error)."""
    ops, fmt = _AHEAD
    t = time.perf_counter()
    try:
        functions = _validated_and_lowered(ops[i], fmt)
    except Exception:
        return None
    return detached(functions), time.perf_counter() - t


_VALIDATED: dict = {}  # id -> entry: validated in this process (once, whatever the formats)


def _validated_and_lowered(op, fmt):
    if _VALIDATED.get(id(op)) is not op:
        validate(op)
        _VALIDATED[id(op)] = op
    try:
        return lower_entry(op, fmt)
    except SpecError:
        raise
    except Exception as exc:
        if op.origin is None:  # quatspec's own entries: the plain traceback
            raise
        raise SpecError(op, f"lowering failed: {type(exc).__name__}: {exc}") from exc
