"""One line when an op's failures look like a known convention difference, not numerics.

An adapter that maps a convention wrongly fails an op on nearly every case, by O(1): a
component order xyzw read as wxyz, the factors of a product swapped, a passive rotation
(q* v q) for an active one, degrees for radians.  For an op that fails most of its ordinary
cases, :func:`diagnose` asks the implementation again, on a sample of those cases, with the
inputs (and quaternion outputs) mapped through each such difference; if the failures go away
under one of them, that is the likely cause, said in one line.  What is tried is read from
the op's argument shapes and names in the vector header, never from the op's name.
"""

from __future__ import annotations

import math

from .implementation import Answer
from .vector_io import encode

SAMPLE = 24  # failing ordinary cases asked again per difference tried
DEGREES = 180 / math.pi


def _xyzw(q):  # wxyz -> xyzw
    return [q[1], q[2], q[3], q[0]]


def _wxyz(q):  # xyzw -> wxyz
    return [q[3], q[0], q[1], q[2]]


def _conj(q):
    return [q[0], -q[1], -q[2], -q[3]]


def _differences(doc):
    """(what it looks like, inputs map {name: f(values)} or a swap, outputs map) per
    difference that applies to this op's arguments."""
    quats = [a["name"] for a in doc["inputs"] if tuple(a["shape"]) == (4,)]
    quat_out = [o["name"] for o in doc["outputs"] if tuple(o["shape"]) == (4,)]
    out = []
    if quats:
        # the library reads our wxyz as xyzw: sending it xyzw (and reading its quaternions back) fixes it
        out.append(
            (
                "the quaternion component order looks permuted (xyzw where quatspec has wxyz, scalar first)",
                {n: _xyzw for n in quats},
                {n: _wxyz for n in quat_out},
            )
        )
        out.append(
            (
                "the quaternion component order looks permuted (wxyz read as xyzw, scalar last)",
                {n: _wxyz for n in quats},
                {n: _xyzw for n in quat_out},
            )
        )
    if len(quats) == 2:
        out.append(
            (f"the product looks reversed ({quats[1]} (x) {quats[0]} for {quats[0]} (x) {quats[1]})", "swap", {})
        )
    if len(quats) == 1 and not quat_out:
        out.append(
            (
                "the rotation looks passive (q* v q, the inverse rotation) where quatspec's is active",
                {quats[0]: _conj},
                {},
            )
        )
    angles = [a["name"] for a in doc["inputs"] if a["name"] in ("angle", "angles")]
    if angles:
        out.append(("the angles look taken in degrees where quatspec's are radians", {n: _deg for n in angles}, {}))
    return out


def _deg(x):
    return [v * DEGREES for v in x] if isinstance(x, list) else x * DEGREES


class _Mapped:
    """The implementation asked through one difference."""

    def __init__(self, impl, doc, inputs_map, outputs_map):
        self.impl, self.doc, self.inputs_map, self.outputs_map = impl, doc, inputs_map, outputs_map
        self.name = impl.name

    def _map_inputs(self, ins):
        if self.inputs_map == "swap":
            a, b = [x["name"] for x in self.doc["inputs"] if tuple(x["shape"]) == (4,)]
            return {**ins, a: ins[b], b: ins[a]}
        return {k: (self.inputs_map[k](v) if k in self.inputs_map else v) for k, v in ins.items()}

    def run(self, doc, inputs, jacobians=False):
        mapped = [self._map_inputs(c) for c in inputs]
        cases = [
            {**c, "inputs": {k: ([encode(x) for x in v] if isinstance(v, list) else encode(v)) for k, v in m.items()}}
            for c, m in zip(doc["cases"], mapped)
        ]
        answers = self.impl.run({**doc, "cases": cases}, mapped, False)
        if answers is None:
            return None
        out = []
        for a in answers:
            if a.error is not None or not isinstance(a.outputs, dict):
                out.append(a)
                continue
            outs = {k: (self.outputs_map[k](list(v)) if k in self.outputs_map else v) for k, v in a.outputs.items()}
            out.append(Answer(outs, {}))
        return out


# The spec names the two members of a frame family <x>_body and <x>_world (qdot, omega,
# integrate, ...): the same program with the angular velocity in the other frame.
FRAMES = ("_body", "_world")


def _frame_twin(op: str) -> str | None:
    for here, there in (FRAMES, FRAMES[::-1]):
        if op.endswith(here):
            return op[: -len(here)] + there
    return None


def _other_frame(impl, doc, contract, load) -> str | None:
    """Whether the op computes its frame twin: the twin's ordinary cases, asked under this
    op's name, pass."""
    from . import runner

    twin = _frame_twin(doc["op"])
    if twin is None or load is None:
        return None
    try:
        other = load(twin)
    except Exception:  # noqa: BLE001 - no twin in this vector set
        return None
    cases = [c for c in other["cases"] if "bad-input" not in c["tags"] and "non-unit" not in c["tags"]][:SAMPLE]
    res = runner.check_doc(impl, {**other, "op": doc["op"], "cases": cases}, with_jacobians=False, contract=contract)
    if res.provided and res.judged and res.passed >= 0.9 * res.judged:
        frame = twin.rsplit("_", 1)[1]
        return (
            f"{doc['op']}: the angular velocity looks taken in the {frame} frame: {res.passed} of {res.judged} "
            f"ordinary cases of {twin} pass under this name"
        )
    return None


def diagnose(impl, doc, result, contract=None, load=None) -> str | None:
    """One line naming the convention difference the op's failures match, or None.
    ``load(op)``: the vector document of another op (for the frame twin)."""
    from . import runner

    ordinary = result.by_category["ordinary"]
    judged = ordinary.total - ordinary.out_of_range - ordinary.outside_contract
    failing = [v.case for v in result.failures if v.category == "ordinary" and v.what != "error"]
    if judged == 0 or len(failing) < max(3, judged // 2):
        return None
    ids = set(failing[:SAMPLE])
    sample = {**doc, "cases": [c for c in doc["cases"] if c["id"] in ids]}
    for what, inputs_map, outputs_map in _differences(doc):
        try:
            res = runner.check_doc(
                _Mapped(impl, doc, inputs_map, outputs_map), sample, with_jacobians=False, contract=contract
            )
        except Exception:  # noqa: BLE001 - a probe that goes wrong diagnoses nothing
            continue
        if res.provided and res.judged and res.passed >= 0.9 * res.judged:
            return f"{doc['op']}: {what}: {res.passed} of {res.judged} failing ordinary cases pass that way"
    return _other_frame(impl, doc, contract, load)
