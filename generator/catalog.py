"""Validating and lowering a list of spec entries, through the cache (generator.cache)."""

from __future__ import annotations

import time

from spec.core import SpecError

from .cache import Cache
from .lower import lower_entry
from .validate import validate


def lower_catalog(ops, fmt, cache: Cache, log=lambda *_: None, into: str = "") -> dict:
    """{entry name: its lowered functions} of ``ops`` for format ``fmt``, each validated
    first (a malformed entry raises SpecError naming it, and its file for a user's entry)."""
    catalog = {}
    for i, op in enumerate(ops, 1):
        t = time.perf_counter()
        hits = len(cache.hits)
        catalog[op.name] = cache.lowered(op, fmt, lambda op=op: _validated_and_lowered(op, fmt))
        took = f"  [{i:2d}/{len(ops)}] {op.name:24s} {{}} {time.perf_counter() - t:5.2f} s"
        if len(cache.hits) > hits:  # (counting the operations would cost what the cache saved)
            log(took.format("from the cache   ") + into)
        else:
            counts = "/".join(str(f.count_ops()) for f in catalog[op.name])
            log(took.format("derived + lowered") + f", {counts:>13s} ops (value/with Jacobians/full range){into}")
    return catalog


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
