"""How many cases a conformance check of one op must judge at least: more than 50 for an
op with a program of its own; for a relabeling (spec.relabeling: another op's program in
another basis, checked on every case of its base) the cases its vectors keep, at least
conformance.cases.RELABELING_SAMPLE."""

import spec
from conformance.cases import RELABELING_SAMPLE


def at_least(name: str) -> int:
    """The fewest cases a check of the vectors ``name`` (an op, or ``<op>_tangent``) judges."""
    op = spec.OPS.get(name.removesuffix("_tangent"))
    return RELABELING_SAMPLE if op is not None and op.relabeling is not None else 51


def in_range_floor(name: str, total: int) -> float:
    """How many of an op's ``total`` judged cases must be in a target's range (passed, not
    out of range): most of them, but of a relabeling's, which keeps its NaN and infinite
    inputs and singular points whatever a target covers, at least half its sample."""
    if at_least(name) == RELABELING_SAMPLE:
        return min(0.5 * total, RELABELING_SAMPLE / 2)
    return 0.5 * total
