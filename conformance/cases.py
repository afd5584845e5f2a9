"""Every case of every spec entry: seeded random ones, the edge cases of FIELD-NOTES.md and
the bad inputs (conformance.bad_input_cases), each with tags saying why it is there.

Inputs come from the arguments' roles (conformance.inputs).  What an entry does with them
is read from its spec entry, never from its name:
  ``conditioning``   cases where it exceeds half the tolerance are left out (no double
                     implementation can meet the tolerance there);
  ``near_singular``  cases where it holds are tagged "near-singular": the value is
                     checked, the Jacobian is not (never counted as passed).
"""

from __future__ import annotations

import math
import random
import zlib
from dataclasses import dataclass

import mpmath

from . import reference
from .bad_input_cases import bad_cases
from .errors import ConformanceError
from .inputs import role

N_RANDOM = 50
POOL_SHAPES = ((4,), (3,), (3, 3), ())  # the shapes conformance.inputs has values for


@dataclass
class Case:
    id: str
    tags: list
    inputs: dict  # name -> float or list of floats (flat, row-major)

    @property
    def jacobian_checked(self) -> bool:
        return "near-singular" not in self.tags


def well_conditioned(op, inputs) -> bool:
    """False where the entry's condition number (spec field ``conditioning``) is finite and
    above half its tolerance.  A non-finite one (NaN, inf or zero inputs) means the result
    is an IEEE special, not a rounded value: those cases stay."""
    c = reference.conditioning(op.name, inputs)
    return c is None or not mpmath.isfinite(c) or c <= op.tolerance_eps / 2


def _unit_quaternions(op, inputs) -> bool:
    """Every quaternion input finite and unit to rounding (| |q|^2 - 1 | <= 1e-12): the
    inputs a tangent function is defined for (its other arguments may be anything)."""
    for a in op.inputs:
        if tuple(a.shape) == (4,):
            q = inputs[a.name]
            if not all(math.isfinite(c) for c in q) or abs(math.fsum(c * c for c in q) - 1) > 1e-12:
                return False
    return True


def cases_for(op) -> list[Case]:
    """Every case for spec entry ``op``: random ones, then edge ones, then bad inputs
    (deterministic: the random generator is seeded by the entry's name)."""
    for a in op.inputs:
        if a.shape not in POOL_SHAPES:
            where = f"{op.where}: " if op.where else ""
            raise ConformanceError(
                f"{where}spec entry {op.name!r}: input {a.name!r} has shape {a.shape}, for which there is no input"
                " pool (conformance/inputs.py: quaternions (4,), vectors (3,), 3x3 matrices and scalars ())"
            )
    rng = random.Random(zlib.crc32(op.name.encode()))
    roles = {a.name: role(a, op) for a in op.inputs}
    cases = []
    for i in range(N_RANDOM):
        cases.append(Case(f"random-{i}", ["random"], {a.name: roles[a.name].random(rng) for a in op.inputs}))
    seen = set()

    def add(tags, cid, inputs):
        key = repr(sorted(inputs.items()))
        if key in seen or not well_conditioned(op, inputs):
            return
        seen.add(key)
        if op.near_singular is not None and op.near_singular(inputs):
            tags = tags + ["near-singular"]
        cases.append(Case(cid, sorted(set(tags)), inputs))

    # two arguments of a role with joint values (two quaternions, two directions)
    paired = [a for a in op.inputs if roles[a.name].pairs is not None]
    if len(paired) == 2 and roles[paired[0].name] is roles[paired[1].name]:
        a0, a1 = paired
        rest = [a for a in op.inputs if a not in paired]
        pairs = roles[a0.name].pairs
        assert pairs is not None
        for tags, cid, x0, x1 in pairs():
            if not rest:
                add(tags, cid, {a0.name: x0, a1.name: x1})
            for a in rest:
                for t2, c2, v in roles[a.name].edges():
                    base = {r.name: roles[r.name].random(rng) for r in rest}
                    base[a.name] = v
                    # (the argument is named where several share the role's edge ids)
                    edge = f"{a.name}={c2}" if len(rest) > 1 else c2
                    add(tags + t2, f"{cid};{edge}", {a0.name: x0, a1.name: x1, **base})
    # each argument's edge values with the other arguments random
    for a in op.inputs:
        for tags, cid, v in roles[a.name].edges():
            inputs = {b.name: roles[b.name].random(rng) for b in op.inputs}
            inputs[a.name] = v
            add(tags, f"{a.name}={cid}", inputs)
    for tags, cid, inputs in bad_cases(op):
        add(tags, cid, inputs)
    if getattr(op, "unit_quaternion_inputs", False):  # spec.tangent_program.TangentEntry
        cases = [c for c in cases if _unit_quaternions(op, c.inputs)]
    ids = [c.id for c in cases]
    if len(set(ids)) != len(ids):
        dup = sorted({i for i in ids if ids.count(i) > 1})
        raise ValueError(f"{op.name}: case ids used twice: {dup[:5]}")
    return cases
