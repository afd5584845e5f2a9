"""A library's documented contract, and what it changes in the judging.

quatspec's own targets are judged on every case, literally: their contract is the spec.  A
library checked by ``quatspec-verify`` promises less, and says so in its documentation:
scipy normalizes every quaternion and refuses t outside [0, 1]; Eigen assumes unit
quaternions; pytransform3d returns either sign of a rotation; jaxlie differentiates a
formula that assumes unit inputs.  Judging such a library on what it never promised cries
wolf, so an adapter states its library's contract (:class:`Contract`, or the same as JSON
for ``--cmd``/``--c-source`` programs: ``--contract FILE.json``) and verify then

* reports cases outside the contract as *outside contract* (:meth:`Terms.outside`), never
  as FAIL or DEFECT, and counts them apart;
* compares equivalent answers as equal (:meth:`Terms.equivalents`): a rotation and its
  negation where the library does not fix the sign (and everywhere the sign rule ties,
  w = 0), (axis, angle) and (-axis, -angle) or angle + 2 k pi, a rotation vector r and
  r - 2 pi r/|r|, the values an output of that kind takes for the same rotation;
* compares Jacobians in the frame the library documents (:meth:`Terms.jacobian_view`):
  ambient d out / d in (quatspec's), the same on the unit sphere's tangent only (a library
  that assumes unit quaternions differentiates a formula that agrees with quatspec's only
  there: the radial direction is outside its contract), or right / left tangent
  coordinates (3 columns per quaternion input, 3 rows per rotation output).

What an output *is* comes from the vector header (``outputs[i]["represents"]``, the spec
entry's ``represents`` field): "rotation" (a unit quaternion whose sign is a convention),
"unit-quaternion" (unit for unit inputs, its sign fixed by them), "axis-angle", "rotvec",
"euler".  Equivalent forms and changes of Jacobian frame are computed from the expected values at
50 digits (decimal) and rounded once, so the comparison adds no rounding of its own.

The JSON form (docs/verify.md "Contracts")::

    {"inputs": "unit", "t": [0, 1], "nonfinite": "raises", "sign": "either",
     "angles": "any", "jacobians": "ambient",
     "ops": {"slerp_shortest": {"t": [0, 1]}}}
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, fields, replace
from decimal import Decimal, localcontext
from pathlib import Path

from .errors import VerifyError
from .judge import ROTATION_KINDS
from .shapes import flat, size
from .vector_io import decode

# the values each term takes; the first is quatspec's own (the spec's contract)
CHOICES = {
    # "any": every input, non-unit quaternions and non-rotation matrices included (quatspec);
    # "unit": the library assumes unit quaternions and rotation matrices; "normalizes": it
    # normalizes every quaternion first (the same rotation, another value for non-unit input)
    "inputs": ("any", "unit", "normalizes"),
    # "propagates": NaN and inf give the IEEE results the vectors state (quatspec);
    # "raises": the library refuses them; "undefined": it documents nothing for them
    "nonfinite": ("propagates", "raises", "undefined"),
    # "as-quatspec": quatspec's sign rule for rotations (w >= 0, or the literal formula);
    # "either": the library returns either sign of a rotation
    "sign": ("as-quatspec", "either"),
    # axis-angle and rotation vectors: "as-quatspec" (angle in [0, pi], |r| <= pi) or
    # "any" (any angle, either axis: the same rotation)
    "angles": ("as-quatspec", "any"),
    # "ambient": d out_flat / d in_flat (quatspec's layout); "right" / "left": tangent
    # coordinates, q (x) Exp(d) / Exp(d) (x) q at quaternion inputs and rotation outputs
    "jacobians": ("ambient", "right", "left"),
}
KINDS = ("rotation", "unit-quaternion", "axis-angle", "rotvec", "euler")
TWO_PI = Decimal("6.28318530717958647692528676655900576839433879875021164194988918461563281257241799725606965")


@dataclass(frozen=True)
class Terms:
    """The contract for one op (see the module docstring; the defaults are quatspec's)."""

    inputs: str = "any"
    t: tuple | None = None  # the range of an interpolation parameter t; None: every t
    nonfinite: str = "propagates"
    sign: str = "as-quatspec"
    angles: str = "as-quatspec"
    jacobians: str = "ambient"
    # the library documents that it treats a quaternion whose vector part is shorter than
    # this as the identity (transforms3d's identity_thresh): such inputs are outside it
    identity_below: float | None = None

    def __post_init__(self):
        for name, allowed in CHOICES.items():
            if getattr(self, name) not in allowed:
                raise VerifyError(f"contract: {name} must be one of {', '.join(allowed)}, not {getattr(self, name)!r}")
        if self.t is not None:
            if len(self.t) != 2 or not all(isinstance(x, (int, float)) for x in self.t) or not self.t[0] <= self.t[1]:
                raise VerifyError(f"contract: t must be a range [lo, hi] with lo <= hi, not {self.t!r}")
            object.__setattr__(self, "t", (float(self.t[0]), float(self.t[1])))

    @property
    def literal(self) -> bool:
        """Quatspec's own contract: every case judged as it stands."""
        return self == Terms()

    # ------------------------------------------------------------------ outside
    def outside(self, doc, case) -> str | None:
        """Why ``case`` is outside this contract, or None."""
        tags = set(case["tags"])
        if self.inputs != "any" and tags & {"non-unit", "non-rotation"}:
            return (
                f"non-unit input: the library {'normalizes' if self.inputs == 'normalizes' else 'assumes unit'} inputs"
            )
        if self.inputs != "any" and "bad-input" in tags and tags & {"zero", "subnormal", "huge"}:
            return "a zero, subnormal or huge input is not unit: the library assumes unit inputs"
        if self.nonfinite != "propagates" and "nan-inf" in tags:
            return f"non-finite input: the library {'refuses' if self.nonfinite == 'raises' else 'documents nothing for'} NaN and inf"
        if self.identity_below is not None:
            for a in doc["inputs"]:
                if tuple(a["shape"]) == (4,):
                    v = [decode(x) for x in case["inputs"][a["name"]][1:]]
                    n = math.hypot(*v) if all(math.isfinite(x) for x in v) else math.inf
                    if 0 < n < self.identity_below:
                        return (
                            f"|v| = {n:.3g} is below the {self.identity_below:g} the library documents as the identity"
                        )
        if self.t is not None and "t" in case["inputs"]:
            t = decode(case["inputs"]["t"])
            if not self.t[0] <= t <= self.t[1]:
                return f"t = {t!r} is outside the library's range [{self.t[0]:g}, {self.t[1]:g}]"
        return None

    # ------------------------------------------------------------- equivalents
    def equivalents(self, doc, case, expected: dict, tolerance: float, answer: dict | None = None) -> list:
        """Every form of the expected outputs ({name: list of floats}) that the contract
        makes the same answer, ``expected`` first, each with the sign its Jacobians take
        (+1, or -1 for a negated rotation; None: the Jacobians of that form are not
        compared, they would need the derivative of the map between the forms)."""
        forms: list[tuple[dict, int | None]] = [(expected, 1)]
        scale = decode(case["scales"]["value"])
        slack = tolerance * 2.0**-52 * max(scale, 0.0)  # a tie up to the op's own rounding
        by_kind: dict = {}
        for o in doc["outputs"]:
            by_kind.setdefault(o.get("represents"), []).append(o["name"])
        for name in by_kind.get("rotation", []):
            q = expected[name]
            if self.sign == "either" or (math.isfinite(q[0]) and abs(q[0]) <= slack):
                forms += [({**e, name: [-x for x in e[name]]}, None if s is None else -s) for e, s in forms]
        pair = by_kind.get("axis-angle", [])
        if len(pair) == 2:
            axis_name, angle_name = pair
            for e, _ in list(forms):
                forms += [(alt, None) for alt in _axis_angle_forms(e, axis_name, angle_name, self.angles, slack)]
        for name in by_kind.get("rotvec", []):
            for e, _ in list(forms):
                got = (answer or {}).get(name)
                forms += [({**e, name: r}, None) for r in _rotvec_forms(e[name], self.angles, slack, got)]
        for o in doc["outputs"]:
            if o.get("represents") != "euler":
                continue
            name = o["name"]
            got = (answer or {}).get(name)
            axes = o.get("euler")
            for e, s in list(forms):
                triples = [(e[name], s)]
                if axes and self.angles == "any":  # the other solution: the same rotation (its b1 turns
                    triples.append((_euler_other(e[name], axes), None))  # the other way: Jacobians not mapped)
                if axes and got and "tie" in case["tags"]:  # at an exact lock only a sum is fixed
                    split = _euler_split(e[name], got, axes)
                    if split is not None:
                        triples.append((split, None))
                for t, ts in triples:
                    wrapped = _euler_wrapped(t, got, self.angles)
                    if t is not e[name]:
                        forms.append(({**e, name: t}, ts))
                    if wrapped is not None:
                        forms.append(({**e, name: wrapped}, ts))
        return forms

    # ---------------------------------------------------------------- jacobians
    def jacobian_size(self, doc, name: str) -> int:
        """How many values the library's Jacobian block ``name`` (d_<arg>) has."""
        if self.jacobians == "ambient" or "function" in doc:  # as the vector file states it
            return size(next(j["shape"] for j in doc["jacobians"] if j["name"] == name))
        rows, cols = _JacobianView(doc, None, None, self.jacobians, False).shape(name)
        return rows * cols

    def jacobian_view(self, doc, case, expected_outputs: dict):
        """How the library's Jacobians relate to the vectors': a function (name, expected
        flat Jacobian) -> the expected block in the library's frame (a flat list), and the
        shape the library's block has; or None when compared as they stand."""
        project = self.inputs != "any"
        if (self.jacobians == "ambient" and not project) or "function" in doc:
            return None  # ambient as stated; a tangent document's Jacobians are already tangent
        return _JacobianView(doc, case, expected_outputs, self.jacobians, project)


@dataclass(frozen=True)
class Contract:
    """The terms for every op, with overrides for some (``ops``: {op: Terms})."""

    default: Terms = field(default_factory=Terms)
    ops: dict = field(default_factory=dict)
    source: str = ""  # where the library documents it (a short note, for the report)

    def terms(self, op: str) -> Terms:
        return self.ops.get(op, self.default)

    @property
    def literal(self) -> bool:
        return self.default.literal and all(t.literal for t in self.ops.values())

    def to_json(self) -> dict:
        out = _terms_json(self.default)
        if self.ops:
            out["ops"] = {k: _terms_json(v, self.default) for k, v in self.ops.items()}
        if self.source:
            out["source"] = self.source
        return out

    def describe(self) -> str:
        """One line for the report: the terms that differ from quatspec's."""
        parts = [f"{k} {v}" for k, v in _terms_json(self.default, Terms()).items()]
        for op, t in self.ops.items():
            diff = _terms_json(t, self.default)
            if diff:
                parts.append(f"{op}: " + ", ".join(f"{k} {v}" for k, v in diff.items()))
        return "; ".join(parts) if parts else "quatspec's own (every case judged as it stands)"


def contract(source: str = "", ops: dict | None = None, **default) -> Contract:
    """Contract(default=Terms(**default), ops={op: Terms(**(default | override))})."""
    base = Terms(**default)
    return Contract(base, {op: replace(base, **o) for op, o in (ops or {}).items()}, source)


QUATSPEC = Contract()


def _terms_json(t: Terms, base: Terms | None = None) -> dict:
    """The terms of ``t`` that differ from ``base`` (quatspec's by default), as JSON."""
    base = base or Terms()
    out = {}
    for f in fields(Terms):
        v = getattr(t, f.name)
        if v != getattr(base, f.name):
            out[f.name] = list(v) if isinstance(v, tuple) else v
    return out


def from_json(obj, where: str = "contract") -> Contract:
    """A :class:`Contract` from its JSON form (a dict), with one-line errors."""
    if not isinstance(obj, dict):
        raise VerifyError(f"{where}: expected a JSON object, got {type(obj).__name__}")
    known = {f.name for f in fields(Terms)} | {"ops", "source"}
    unknown = sorted(set(obj) - known)
    if unknown:
        raise VerifyError(f"{where}: unknown term(s) {', '.join(unknown)} (known: {', '.join(sorted(known))})")
    ops = obj.get("ops") or {}
    if not isinstance(ops, dict) or not all(isinstance(v, dict) for v in ops.values()):
        raise VerifyError(f"{where}: ops must map op names to objects of terms")
    for op, terms in ops.items():
        bad = sorted(set(terms) - {f.name for f in fields(Terms)})
        if bad:
            raise VerifyError(f"{where}: ops.{op}: unknown term(s) {', '.join(bad)}")
    default = {k: (tuple(v) if k == "t" and v is not None else v) for k, v in obj.items() if k not in ("ops", "source")}
    over = {op: {k: (tuple(v) if k == "t" and v is not None else v) for k, v in t.items()} for op, t in ops.items()}
    try:
        return contract(str(obj.get("source", "")), over, **default)
    except TypeError as exc:
        raise VerifyError(f"{where}: {exc}") from None


def load(text_or_path: str) -> Contract:
    """``--contract``: a JSON file, or the JSON itself."""
    text = text_or_path
    where = "--contract"
    if not text_or_path.lstrip().startswith("{"):
        path = Path(text_or_path)
        if not path.is_file():
            raise VerifyError(f"--contract {text_or_path}: no such file (give a JSON file or the JSON itself)")
        text, where = path.read_text(), str(path)
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as exc:
        raise VerifyError(f"{where}: not JSON ({exc.msg}, line {exc.lineno})") from None
    return from_json(obj, where)


# ------------------------------------------------------------------ equivalent forms
def _round(x: Decimal) -> float:
    return float(x)


def _axis_angle_forms(e: dict, axis_name: str, angle_name: str, angles: str, slack: float) -> list:
    """(axis, angle) of the same rotation: (-axis, -angle), (-axis, 2 pi - angle),
    (axis, angle - 2 pi) where the library takes any angle; (-axis, angle) at a tie
    (angle = pi within rounding); any axis at angle 0 (the axis is then free)."""
    axis, angle = e[axis_name], e[angle_name][0]
    if not (math.isfinite(angle) and all(math.isfinite(a) for a in axis)):
        return []
    neg = [-a for a in axis]
    out = []
    with localcontext() as ctx:
        ctx.prec = 50
        if angles == "any":
            out.append({**e, axis_name: neg, angle_name: [-angle]})
            out.append({**e, axis_name: neg, angle_name: [_round(TWO_PI - Decimal(angle))]})
            out.append({**e, axis_name: axis, angle_name: [_round(Decimal(angle) - TWO_PI)]})
        if abs(angle - math.pi) <= slack + 2.0**-52 * math.pi:
            out.append({**e, axis_name: neg})
    if angle == 0:
        out.append({**e, axis_name: None})  # None: the axis is not compared
    return out


def _rotvec_forms(r: list, angles: str, slack: float, got: list | None = None) -> list:
    """Rotation vectors of the same rotation: r - 2 pi r/|r| (norm 2 pi - |r|) where the
    library's |r| may reach 2 pi, and -r at a tie (|r| = pi within rounding); for r = 0 (the
    identity), 2 pi along the direction the library answered, its other name."""
    if not all(math.isfinite(x) for x in r):
        return []
    if not any(r):
        if angles != "any" or not got or not all(math.isfinite(x) for x in got) or not any(got):
            return []
        with localcontext() as ctx:
            ctx.prec = 50
            g = [Decimal(x) for x in got]
            n = sum((x * x for x in g), Decimal(0)).sqrt()
            return [[_round(TWO_PI * x / n) for x in g]]
    with localcontext() as ctx:
        ctx.prec = 50
        d = [Decimal(x) for x in r]
        n = sum((x * x for x in d), Decimal(0)).sqrt()
        out = []
        if angles == "any":
            out.append([_round(x - TWO_PI * x / n) for x in d])
        if abs(float(n) - math.pi) <= slack + 2.0**-52 * math.pi:
            out.append([-x for x in r])
    return out


def _product_order(angles, axes):
    """(angles, axes) in the order of the product q = q_A(b0) (x) q_B(b1) (x) q_C(b2): as
    given for intrinsic angles, reversed for extrinsic ones."""
    seq = axes["sequence"]
    if axes["frame"] == "intrinsic":
        return list(angles), seq
    return list(angles)[::-1], seq[::-1]


def _euler_other(angles: list, axes: dict) -> list:
    """The other Euler triple of the same rotation: (b0 + pi, -b1, b2 + pi) for a proper
    sequence (A = C), (b0 + pi, pi - b1, b2 + pi) for Tait-Bryan, in product order; at 50
    digits, rounded once (the 2 pi wraps that bring it near the library's come after)."""
    b, seq = _product_order(angles, axes)
    if not all(math.isfinite(x) for x in b):
        return list(angles)
    with localcontext() as ctx:
        ctx.prec = 50
        half = TWO_PI / 2
        d = [Decimal(x) for x in b]
        mid = -d[1] if seq[0] == seq[2] else half - d[1]
        out = [_round(d[0] + half), _round(mid), _round(d[2] + half)]
    return out if axes["frame"] == "intrinsic" else out[::-1]


def _elementary(axis: str, angle: float):
    c, s = math.cos(angle / 2), math.sin(angle / 2)
    return (c, s if axis == "x" else 0.0, s if axis == "y" else 0.0, s if axis == "z" else 0.0)


def _compose(b, seq):
    q = (1.0, 0.0, 0.0, 0.0)
    for axis, angle in zip(seq, b):
        q = _qmul(q, _elementary(axis, angle))
    return q


def _euler_split(angles: list, got: list, axes: dict) -> list | None:
    """At an exact gimbal lock only b0 + s b2 is fixed (s = +1 or -1 by the sequence and the
    lock): the split of it that the library chose, (b0 + s (b2 - g2), b1, g2) in product
    order.  Which s holds is decided by composing both in floating point (a choice between
    two structures, not a measurement); the angle itself is computed at 50 digits."""
    b, seq = _product_order(angles, axes)
    g, _ = _product_order(got, axes)
    if not all(math.isfinite(x) for x in b + g):
        return None
    target = _compose(b, seq)
    for s in (1, -1):
        with localcontext() as ctx:
            ctx.prec = 50
            first = _round(Decimal(b[0]) + s * (Decimal(b[2]) - Decimal(g[2])))
        split = [first, b[1], g[2]]
        if abs(abs(sum(x * y for x, y in zip(_compose(split, seq), target))) - 1) < 1e-9:
            return split if axes["frame"] == "intrinsic" else split[::-1]
    return None


def _euler_wrapped(angles: list, got: list | None, free: str) -> list | None:
    """Each Euler angle moved by the multiple of 2 pi that brings it nearest the library's
    (the same rotation, whatever the range): where the library's range is free ("any"), or
    at +-pi, the end of quatspec's range (-pi, pi], where -pi and pi tie.  Computed at 50
    digits and rounded once; its Jacobian is the same (a constant shift)."""
    if not got or not all(math.isfinite(x) for x in list(angles) + list(got)):
        return None
    out, moved = [], False
    with localcontext() as ctx:
        ctx.prec = 50
        for e, g in zip(angles, got):
            k = round((g - e) / (2 * math.pi))
            at_end = abs(abs(e) - math.pi) <= 4 * 2.0**-52 * math.pi
            if k != 0 and (free == "any" or (at_end and abs(k) == 1)):
                out.append(_round(Decimal(e) + k * TWO_PI))
                moved = True
            else:
                out.append(e)
    return out if moved else None


# ------------------------------------------------------------------ Jacobian frames
def _qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return (
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
    )


_E = [(0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1)]


# digits for the changes of frame: a product of two doubles has at most 32 significant
# digits, so products and the few sums of them here are exact, or within 1e-60, before the
# one rounding back to double
EXACT_DIGITS = 60


class _JacobianView:
    """Expected Jacobians in a library's frame, computed at 60 digits (exact for these
    products of doubles) from the vectors' ambient ones and rounded once.

    At a quaternion input q: "right" columns are d/d delta of q (x) Exp(delta) = the
    ambient columns times E = 1/2 [q (x) e_i] (4 x 3), "left" ones 1/2 [e_i (x) q]; where
    the library assumes unit inputs ("ambient" with inputs unit), the ambient block times
    the projection I - q q^T / |q|^2 onto the sphere's tangent (the radial direction is
    outside its contract).  At a rotation output y: "right" rows are 2 Im(y* (x) dy),
    "left" rows 2 Im(dy (x) y*) (3 x 4 times the ambient rows)."""

    def __init__(self, doc, case, expected_outputs, frame, project):
        self.frame, self.project = frame, project
        self.inputs = {a["name"]: a for a in doc["inputs"]}
        self.case_inputs = case["inputs"] if case is not None else {}
        self.rows = []  # per output: (name, size, rotation value (or True without a case) or None)
        for o in doc["outputs"]:
            n = size(o["shape"])
            rot = o.get("represents") in ROTATION_KINDS and frame != "ambient"
            value = (expected_outputs[o["name"]] if expected_outputs is not None else True) if rot else None
            self.rows.append((o["name"], n, value))

    def _quaternion_input(self, arg):
        a = self.inputs[arg]
        return tuple(a["shape"]) == (4,)

    def shape(self, jac_name: str) -> tuple:
        arg = jac_name[2:]
        n_in = self._n_in(arg)
        cols = 3 if self.frame != "ambient" and self._quaternion_input(arg) else n_in
        rows = sum(3 if y is not None else n for _, n, y in self.rows)
        return rows, cols

    def expected(self, jac_name: str, flat: list) -> list | None:
        with localcontext() as ctx:
            ctx.prec = EXACT_DIGITS
            return self._expected(jac_name, flat)

    def _expected(self, jac_name: str, flat: list) -> list | None:
        """The expected block in the library's frame, or None where the vectors' block is
        not finite (a non-finite entry has no image under the change of frame)."""
        arg = jac_name[2:]
        if not all(math.isfinite(x) for x in flat) or not self._finite_input(arg):
            return None
        n_in = self._n_in(arg)
        J = [[Decimal(flat[i * n_in + j]) for j in range(n_in)] for i in range(len(flat) // n_in)]
        if self.project and self._matrix_input(arg):
            J = _matmul(J, self._so3_projection(arg))
        if self._quaternion_input(arg):
            q = [Decimal(decode(x)) for x in self.case_inputs[arg]]
            if self.frame == "ambient":
                n2 = sum(x * x for x in q)
                if n2 != 0:
                    P = [[(1 if i == j else 0) - q[i] * q[j] / n2 for j in range(4)] for i in range(4)]
                    J = _matmul(J, P)
            else:
                cols = [
                    [c / 2 for c in (_qmul(q, e) if self.frame == "right" else _qmul(e, q))]
                    for e in [tuple(Decimal(v) for v in e) for e in _E]
                ]
                E = [[cols[j][i] for j in range(3)] for i in range(4)]  # 4 x 3
                J = _matmul(J, E)
        out_rows, i = [], 0
        for _, n, y in self.rows:
            block = J[i : i + n]
            i += n
            if y is None:
                out_rows += block
                continue
            yq = [Decimal(v) for v in y]
            yc = (yq[0], -yq[1], -yq[2], -yq[3])
            T = []
            for k in range(3):  # row k of 2 Im(y* (x) dy) (right) or 2 Im(dy (x) y*) (left), over dy = e_m
                row = []
                for m in range(4):
                    unit = tuple(Decimal(1 if m == j else 0) for j in range(4))
                    prod = _qmul(yc, unit) if self.frame == "right" else _qmul(unit, yc)
                    row.append(2 * prod[k + 1])
                T.append(row)
            out_rows += _matmul(T, block)
        return [float(x) for row in out_rows for x in row]

    def got(self, jac_name: str, flat: list) -> list:
        with localcontext() as ctx:
            ctx.prec = EXACT_DIGITS
            return self._got(jac_name, flat)

    def _got(self, jac_name: str, flat: list) -> list:
        """The library's block as compared: projected onto the sphere's tangent like the
        expected one where the library assumes unit inputs (its radial derivative is outside
        its contract); as given in a tangent frame."""
        arg = jac_name[2:]
        if self.frame != "ambient" or not (self._quaternion_input(arg) or self._matrix_input(arg)):
            return flat
        if not self._finite_input(arg):
            return flat
        stated = [x for x in flat if isinstance(x, float)]
        if len(stated) != len(flat) or not all(math.isfinite(x) for x in flat):
            return flat  # unstated or non-finite entries: compared as they stand
        n_in = self._n_in(arg)
        J = [[Decimal(flat[i * n_in + j]) for j in range(n_in)] for i in range(len(flat) // n_in)]
        if self._matrix_input(arg):
            return [float(x) for row in _matmul(J, self._so3_projection(arg)) for x in row]
        q = [Decimal(decode(x)) for x in self.case_inputs[arg]]
        n2 = sum(x * x for x in q)
        if n2 == 0:
            return flat
        P = [[(1 if i == j else 0) - q[i] * q[j] / n2 for j in range(4)] for i in range(4)]
        return [float(x) for row in _matmul(J, P) for x in row]

    def _finite_input(self, arg) -> bool:
        x = self.case_inputs.get(arg)
        return x is not None and all(math.isfinite(decode(v)) for v in flat(x))

    def _matrix_input(self, arg) -> bool:
        return tuple(self.inputs[arg]["shape"]) == (3, 3)

    def _so3_projection(self, arg):
        """9 x 9: dR -> R skew(R^T dR), the projection onto the tangent of the rotations at R
        (a library that takes rotation matrices only differentiates along it)."""
        R = [Decimal(decode(x)) for x in self.case_inputs[arg]]
        Rm = [[R[3 * i + j] for j in range(3)] for i in range(3)]
        cols = []
        for k in range(9):
            E = [[Decimal(1 if 3 * i + j == k else 0) for j in range(3)] for i in range(3)]
            A = _matmul([[Rm[j][i] for j in range(3)] for i in range(3)], E)  # R^T E
            S = [[(A[i][j] - A[j][i]) / 2 for j in range(3)] for i in range(3)]
            P = _matmul(Rm, S)
            cols.append([P[i][j] for i in range(3) for j in range(3)])
        return [[cols[k][m] for k in range(9)] for m in range(9)]

    def _n_in(self, arg) -> int:
        return size(self.inputs[arg]["shape"])


def _matmul(A, B):
    return [
        [sum((A[i][k] * B[k][j] for k in range(len(B))), Decimal(0)) for j in range(len(B[0]))] for i in range(len(A))
    ]
