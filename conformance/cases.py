"""Every case of every spec entry: seeded random ones, the edge cases of FIELD-NOTES.md and
the bad inputs (conformance.bad_input_cases), each with tags saying why it is there.

Inputs come from the arguments' roles (conformance.inputs).  What an entry does with them
is read from its spec entry, never from its name:
  ``conditioning``   cases where it exceeds half the tolerance are left out (no double
                     implementation can meet the tolerance there);
  ``near_singular``  cases where it holds are tagged "near-singular": the value is
                     checked, the Jacobian is not (never counted as passed);
  ``input_roles``    an argument's role may tag its values in every case, random ones
                     included (conformance.inputs Role.value_tags: slerp's t outside
                     [0, 1] is "t-outside");
  ``represents``     a case whose exact answer lies on a tie of the convention of such an
                     output is tagged "tie" (:func:`convention_tie`, from the expected
                     values, by conformance.vectors, which computes them).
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
from .judge import unit_quaternions
from .shapes import flat

N_RANDOM = 50
# A relabeling (spec.relabeling) runs its base's program, which keeps every case: its own
# vectors keep the cases at its singular points (the tags its Relabeling names: where the
# relabeling decides the side of a lock or of a cut at +-pi) and this many of the rest,
# evenly spread over them (random, edge and bad inputs alike)
RELABELING_SAMPLE = 24
# ... and, whatever a relabeling's singular points, its NaN and infinite inputs (the NaN
# sweep of conformance.bad_input_cases and the bad inputs it coincides with): every op's
# documented IEEE behaviour is in its own vectors, where an implementation of that op (not
# a relabeling in its own code) is checked on it
ALWAYS_KEPT = ("nan-sweep", "nan-inf")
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

    def value_tags(inputs):
        """The tags the arguments' roles give their values (Role.value_tags: "t-outside")."""
        return [t for a in op.inputs for t in roles[a.name].tags_of(inputs[a.name])]

    for i in range(N_RANDOM):
        inputs = {a.name: roles[a.name].random(rng) for a in op.inputs}
        extra = value_tags(inputs)
        cases.append(Case(f"random-{i}", ["random"] + sorted(set(extra) - {"random"}), inputs))
    seen = set()

    def add(tags, cid, inputs):
        key = repr(sorted(inputs.items()))
        if key in seen or not well_conditioned(op, inputs):
            return
        seen.add(key)
        if op.near_singular is not None and op.near_singular(inputs):
            tags = tags + ["near-singular"]
        cases.append(Case(cid, sorted(set(tags) | set(value_tags(inputs))), inputs))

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
        cases = [c for c in cases if unit_quaternions((a.shape, flat(c.inputs[a.name])) for a in op.inputs)]
    if getattr(op, "relabeling", None) is not None:
        cases = relabeling_cases(op.relabeling.singular_tags, cases)
    ids = [c.id for c in cases]
    if len(set(ids)) != len(ids):
        dup = sorted({i for i in ids if ids.count(i) > 1})
        raise ValueError(f"{op.name}: case ids used twice: {dup[:5]}")
    return cases


def relabeling_cases(singular_tags, cases: list) -> list:
    """The cases a relabeling keeps (see RELABELING_SAMPLE), in their order."""
    kept_tags = set(singular_tags) | set(ALWAYS_KEPT)
    at_singular = [c for c in cases if set(c.tags) & kept_tags]
    rest = [c for c in cases if not set(c.tags) & kept_tags]
    step = max(1, len(rest) // RELABELING_SAMPLE)
    kept = {id(c) for c in at_singular + rest[::step][:RELABELING_SAMPLE]}
    return [c for c in cases if id(c) in kept]


# ------------------------------------------------------------------------------ ties
# A tie is a case whose exact answer lies exactly where the convention of an output's kind
# (the spec entry's ``represents``) chooses between equally right answers, read from the
# expected values: a "rotation" with w = 0 (q and -q both satisfy w >= 0); an "axis-angle"
# or "rotvec" at an angle of exactly pi ((-axis, pi) and -r are the same rotation within
# the range [0, pi]); "euler" angles at an exact gimbal lock (the spec sets a2 = 0 there:
# a2 is exactly 0 and does not move with the input, its Jacobian row is exactly 0, where
# elsewhere a2 = arg(...) does).  Only for finite inputs none of which (a quaternion, vector
# or matrix) is all zero: there is no rotation to choose for.
TIE_DIGITS = 700  # tells apart pi - 2 w/|v| from pi for any two doubles w, v (ratio >= 3e-632)


def represents(op) -> dict:
    """{output name: kind} of a spec entry (spec.registry.Op ``represents``; an
    <op>_with_tangent_jacobians document has its base entry's), {} where it states none."""
    own = getattr(op, "represents", None)
    if own is None and getattr(op, "base", None) is not None:
        own = getattr(op.base, "represents", None)
    return dict(own or {})


def _on_tie(op, kinds, outs, jacs, digits) -> bool:
    """Whether values ``outs`` (mpf, at ``digits``) lie on a tie of an output's kind (to
    within that precision); ``jacs``: the Jacobians (for "euler")."""
    slack = mpmath.mpf(10) ** -(digits - 10)
    pi = +mpmath.pi
    sizes = [(a.name, a.size) for a in op.outputs]
    n_out = sum(n for _, n in sizes)
    start = {}
    k = 0
    for name, n in sizes:
        start[name] = k
        k += n

    def at(x, value):
        return mpmath.isfinite(x) and abs(x - value) <= slack * max(abs(value), 1)

    for name, kind in kinds.items():
        v = outs[name]
        if not all(mpmath.isfinite(x) for x in v):
            continue
        if kind == "rotation" and v[0] == 0:
            return True
        if kind == "rotvec" and at(mpmath.sqrt(sum(x * x for x in v)), pi):
            return True
        if kind == "axis-angle" and len(v) == 1 and at(v[0], pi):
            return True
        if kind == "euler" and v[2] == 0 and any(at(v[1], m) for m in (0, pi / 2, -pi / 2, pi)):
            row = start[name] + 2
            cols = [(jac, len(jac) // n_out) for jac in jacs.values()]
            if cols and all(x == 0 for jac, m in cols for x in jac[row * m : (row + 1) * m]):
                return True
    return False


def convention_tie(op, inputs, outs, jacs) -> bool:
    """Whether the case at ``inputs`` with expected values ``outs`` and Jacobians ``jacs``
    (conformance.reference.evaluate, at its DIGITS) lies on a tie of an output's kind: on
    the tie at the reference's precision, and still on it at TIE_DIGITS (an input w of
    1e-61 next to |v| = 1 is pi - 2e-61 away from the tie, which 60 digits cannot see)."""
    kinds = {k: v for k, v in represents(op).items() if k in outs}
    if not kinds:
        return False
    for a in op.inputs:
        v = inputs[a.name]
        vals = v if isinstance(v, list) else [v]
        if not all(math.isfinite(x) for x in vals) or (a.shape != () and not any(vals)):
            return False
    with mpmath.workdps(reference.DIGITS):
        if not _on_tie(op, kinds, outs, jacs, reference.DIGITS):
            return False
    findings = len(reference.OVERFLOW_FINDINGS)
    digits = reference.DIGITS
    try:
        reference.DIGITS = TIE_DIGITS  # the one evaluation of this case at more digits
        exact, _ = reference.evaluate(op.name, inputs)
        with mpmath.workdps(TIE_DIGITS):
            return _on_tie(op, kinds, exact, jacs, TIE_DIGITS)
    finally:
        reference.DIGITS = digits
        del reference.OVERFLOW_FINDINGS[findings:]  # (already reported by the first evaluation)
