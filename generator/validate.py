"""Checks a spec entry before anything is printed, so that a malformed entry fails
`make generate` with one line naming the entry and what is wrong:

- the entry builds (declared shapes match what it returns; SpecError from spec.errors);
- it uses only the vocabulary every target can print (KNOWN_FUNCTIONS) and no symbol that
  is neither an input nor a named intermediate;
- every side of every where() is finite at a set of ordinary edge inputs (identity, -q,
  angle 1e-300, exactly 180 deg, a generic rotation): targets evaluate both sides, so an
  untaken side that is inf or NaN there lacks its safe argument (spec.vocabulary.guard);
- a stated tangent form (``tangent_form``, spec.tangent_program.stated_program) is never
  trusted: it must agree with the derived tangent program to 1e-30 relative at 60 digits at
  unit inputs that take every arm of its branches (:func:`check_tangent_form`).
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp
from sympy.codegen.cfunctions import log1p
from sympy.logic.boolalg import BooleanFalse, BooleanTrue

from spec.errors import SpecError
from spec.vocabulary import FLOAT32, FLOAT64, Build, Norm, functions, identifier

KNOWN_FUNCTIONS = {*functions(), sp.Piecewise}

_UNARY = {
    sp.sin: np.sin,
    sp.cos: np.cos,
    sp.exp: np.exp,
    sp.log: np.log,
    sp.asin: np.arcsin,
    sp.acos: np.arccos,
    sp.atan: np.arctan,
    sp.Abs: np.abs,
    log1p: np.log1p,
}


def _edge_quats():
    h = math.sqrt(0.5)
    return [
        np.array(q, dtype=float)
        for q in (
            [1, 0, 0, 0],
            [-1, 0, 0, 0],
            [1, 1e-300, 0, 0],
            [0, 0.6, -0.8, 0],
            [0.5, 0.5, -0.5, 0.5],
            [-h, 0, h, 0],
            [0.9, 0.3, -0.3, 0.1],
        )
    ]


def _matrix(q):
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (w * y + x * z)],
            [2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (w * x + y * z), w * w - x * x - y * y + z * z],
        ]
    )


def edge_inputs(op):
    """A few ordinary but singular-prone input sets for ``op`` (all finite, unit, dt > 0)."""
    quats = _edge_quats()
    vecs = [np.zeros(3), np.array([1e-300, 0, 0]), np.array([0.3, -0.5, 0.8]), np.array([np.pi, 0, 0])]
    sets = []
    for k in range(len(quats)):
        values = {}
        for i, a in enumerate(op.inputs):
            if a.shape == (4,):
                values[a.name] = quats[(k + 3 * i) % len(quats)]
            elif a.shape == (3,):
                values[a.name] = vecs[(k + i) % len(vecs)]
            elif a.shape == (3, 3):
                values[a.name] = _matrix(quats[k])
            elif a.shape == ():
                values[a.name] = np.float64(0.25)
            else:  # other shapes (a user's entry): ordinary values, zero in one set
                values[a.name] = np.full(a.shape, 0.0 if k == 0 else 0.25 + 0.1 * k)
        sets.append(values)
    # and q0 = q1 for every pair of quaternion inputs (zero differences)
    quat_args = [a.name for a in op.inputs if a.shape == (4,)]
    for q in quats[:4]:
        if len(quat_args) > 1:
            values = dict(sets[0])
            for n in quat_args:
                values[n] = q
            sets.append(values)
    return sets


class _Evaluator:
    """IEEE double evaluation of a straight-line program, checking every where() side."""

    def __init__(self, op, env):
        self.op = op
        self.env = env
        self.memo = {}
        self.untaken = 0  # > 0 while a side of a where() that its condition does not take is evaluated

    def check(self, expr, context):
        self.context = context
        return self.value(expr)

    def fail(self, e, val):
        # the hint names what the entry has there: an untaken where() side, or none at all
        if self.untaken:
            hint = "feed the side of where() that is not taken a safe argument (guard)"
        else:
            hint = "every output must be finite there: branch around the point with where(cond, a, b) and guard(x, ok, safe)"
        raise SpecError(
            self.op, f"{self.context}: {sp.sstr(e)[:120]} is {val} at ordinary inputs ({self.where}); {hint}"
        )

    def value(self, e):
        if e in self.memo:
            return self.memo[e]
        v = self._value(e)
        if not isinstance(v, (bool, np.bool_)) and not np.isfinite(v):
            self.fail(e, v)
        self.memo[e] = v
        return v

    def _value(self, e):
        if isinstance(e, (BooleanTrue, BooleanFalse)):
            return bool(e)
        if e.is_Symbol:
            return self.env[e]
        if e.is_Number:
            return np.float64(float(e))
        if isinstance(e, sp.NumberSymbol):
            return np.float64(float(e))
        args = e.args
        if isinstance(e, sp.Piecewise):
            conds = [bool(self.value(c)) for _, c in args]
            taken = next((i for i, c in enumerate(conds) if c), len(args) - 1)
            vals = []
            for i, (a, _) in enumerate(args):  # every side, as targets do
                self.untaken += i != taken
                try:
                    vals.append(self.value(a))
                finally:
                    self.untaken -= i != taken
            return vals[taken]
        if isinstance(e, sp.Add):
            return np.float64(sum(self.value(a) for a in args))
        if isinstance(e, sp.Mul):
            out = np.float64(1.0)
            for a in args:
                out = out * self.value(a)
            return out
        if isinstance(e, sp.Pow):
            return np.power(self.value(args[0]), self.value(args[1]))
        if isinstance(e, sp.atan2):
            return np.arctan2(self.value(args[0]), self.value(args[1]))
        if isinstance(e, Norm):
            return np.float64(math.hypot(*[float(self.value(a)) for a in args]))
        if e.func in _UNARY:
            return _UNARY[e.func](self.value(args[0]))
        if isinstance(e, sp.And):
            return all([bool(self.value(a)) for a in args])
        if isinstance(e, sp.Or):
            return any([bool(self.value(a)) for a in args])
        if isinstance(e, sp.Not):
            return not bool(self.value(args[0]))
        if isinstance(e, sp.core.relational.Relational):
            a, b = self.value(e.lhs), self.value(e.rhs)
            return bool({"<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b, "==": a == b, "!=": a != b}[e.rel_op])
        raise SpecError(self.op, f"{self.context}: uses {e.func.__name__}, which no target can print")


def _vocabulary(op, prog):
    known = {x for arg in prog.inputs for x in arg} | {s for s, _ in prog.bindings}
    exprs = [e for _, e in prog.bindings] + list(prog.outputs)
    for e in exprs:
        for f in sp.sympify(e).atoms(sp.Function):
            if f.func not in KNOWN_FUNCTIONS:
                raise SpecError(
                    op,
                    f"uses {f.func.__name__}, which no target can print "
                    f"(known: {', '.join(sorted(k.__name__ for k in KNOWN_FUNCTIONS))})",
                )
        unknown = sp.sympify(e).free_symbols - known
        if unknown:
            raise SpecError(
                op,
                f"refers to {', '.join(sorted(map(str, unknown)))}, which is neither an input nor a named intermediate",
            )


def validate(op):
    """Raise SpecError (one line, naming ``op``) if the entry is malformed."""
    programs = [("", op.jacobian_program())]  # builds the entry: shape errors surface here
    if op.tangent_form is not None:  # and its stated tangent form, on the same edge inputs
        programs.append(("tangent_form: ", op.tangent_program(Build(FLOAT64, "ordinary"))))
    for label, prog in programs:
        _vocabulary(op, prog)
        _edges_finite(op, prog, label)
    if op.tangent_form is not None:
        check_tangent_form(op)


def _edges_finite(op, prog, label):
    jac_flat = [e for jac in prog.jacobians for row in jac for e in row]
    for inputs in edge_inputs(op):
        env = {}
        for a, syms in zip(op.inputs, prog.inputs):
            for s, v in zip(syms, np.ravel(inputs[a.name])):
                env[s] = np.float64(v)
        ev = _Evaluator(op, env)
        ev.where = ", ".join(f"{k}={np.round(np.ravel(v), 4).tolist()}" for k, v in inputs.items())
        with np.errstate(all="ignore"):
            for sym, expr in prog.bindings:
                env[sym] = ev.check(expr, f"{label}intermediate {sym.name}")
                ev.memo = {}
            for i, e in enumerate(prog.outputs):
                ev.check(e, f"{label}output {i}")
            for i, e in enumerate(jac_flat):
                ev.check(e, f"{label}Jacobian entry {i}")


# ------------------------------------------------------------------ stated tangent forms
FORM_DIGITS = 60
FORM_AGREE = 1e-30  # relative to max(1, |entry|): far beyond any series' truncation kept


def _form_agree(fmt):
    """How closely the stated form of format ``fmt`` must agree: FORM_AGREE for double (the
    inputs keep every series it switches to far below its truncation); a narrower format's
    series are truncated where their first omitted term is eps/1024 of that format (for
    float32 1.2e-10, above 1e-30 at the inputs' small angles), so to twice that."""
    return FORM_AGREE if fmt == FLOAT64 else 2 * float(fmt.eps) / 1024


# rotation angles of the inputs (and of the relative rotation between two quaternion
# inputs): the identity, the series sides (1e-300: |v|^2 underflows in doubles; 1e-10), the
# closed sides from 1e-3 (where no program's series is truncated) to pi - 1e-6 and pi
# (w = 0); each quaternion also negated (w < 0).  Angles between 0.1 and 0.6 rad are left
# out: there the derived programs' own series (exact to eps/1024, not to 1e-30) are used.
FORM_ANGLES = ("0", "1e-300", "1e-10", "1e-3", "1", "2", "3", "pi-1e-6", "pi")
# scalar inputs (slerp's t): 0, inside and outside [0, 1]; t times a half angle stays out of
# the derived programs' truncated series (above 0.32 or below 0.03) for every angle above
FORM_SCALARS = ("0", "0.8", "-0.9", "1.7")


def _mp_function(prog_inputs, bindings, results):
    """The program as a Python function of mpmath numbers (printed once, as the conformance
    oracle prints the spec; written here because the generator reads the spec only)."""
    import mpmath
    from sympy.printing.pycode import MpmathPrinter

    class Printer(MpmathPrinter):
        def _print_Norm(self, e):
            return "_hypot(" + ", ".join(self._print(a) for a in e.args) + ")"

        def _print_log1p(self, e):
            return f"mpmath.log1p({self._print(e.args[0])})"

        def _print_Symbol(self, e):
            return "v" + identifier(e)

    pr = Printer({"fully_qualified_modules": True})
    args = [pr._print(x) for arg in prog_inputs for x in arg]
    lines = [f"def _f({', '.join(args)}):"]
    lines += [f"    {pr._print(sym)} = {pr._print(expr)}" for sym, expr in bindings]
    lines.append("    return [" + ", ".join(pr._print(sp.sympify(r)) for r in results) + "]")
    ns = {"mpmath": mpmath, "_hypot": lambda *a: mpmath.sqrt(sum(x * x for x in a))}
    exec("\n".join(lines), ns)  # noqa: S102 - printed from the spec's own program
    return ns["_f"]


def _tangent_results(tp):
    return list(tp.outputs) + [e for jac in tp.jacobians for row in jac for e in row]


def _conditions(tp) -> list:
    """The distinct branch conditions of a program (every where() and guard)."""
    found: dict = {}
    for e in [e for _, e in tp.bindings] + _tangent_results(tp):
        for pw in sp.sympify(e).atoms(sp.Piecewise):
            for _, c in pw.args[:-1]:
                found.setdefault(c, None)
    return list(found)


def _form_inputs(op):
    """Unit inputs for :func:`check_tangent_form`: per angle of FORM_ANGLES and sign
    pattern, the first quaternion input a pseudo-random rotation by that angle and every
    other one the first times a rotation by it (relative rotations by that angle), vectors
    of that length, scalars from FORM_SCALARS; deterministic (seeded by the entry's name)."""
    import random
    import zlib

    import mpmath

    rng = random.Random(zlib.crc32(op.name.encode()))

    def axis():
        u = [mpmath.mpf(rng.gauss(0, 1)) for _ in range(3)]
        n = mpmath.sqrt(sum(c * c for c in u))
        return [c / n for c in u]

    def rotation(angle):
        u = axis()
        return [mpmath.cos(angle / 2)] + [mpmath.sin(angle / 2) * c for c in u]

    def qmul(a, b):
        return [
            a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
            a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
            a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
            a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
        ]

    quats = [a for a in op.inputs if a.shape == (4,)]
    signs = [(1,) * len(quats)] + [tuple(-1 if i == k else 1 for i in range(len(quats))) for k in range(len(quats))]
    sets = []
    for label in FORM_ANGLES:
        angle = (
            mpmath.pi - mpmath.mpf("1e-6")
            if label == "pi-1e-6"
            else (mpmath.pi if label == "pi" else mpmath.mpf(label))
        )
        scalars = FORM_SCALARS if any(a.shape == () for a in op.inputs) else FORM_SCALARS[:1]
        for pattern in signs:
            for t in scalars:
                values, first, k = {}, None, 0
                for a in op.inputs:
                    if a.shape == (4,):
                        q = rotation(angle) if first is None else qmul(first, rotation(angle))
                        first = q if first is None else first
                        values[a.name] = [pattern[k] * c for c in q]
                        k += 1
                    elif a.shape == ():
                        values[a.name] = mpmath.mpf(t)
                    else:
                        values[a.name] = (
                            [angle * c for c in axis()]
                            if a.shape == (3,)
                            else [mpmath.mpf(rng.gauss(0, 1)) for _ in range(a.size)]
                        )
                sets.append(values)
    return sets


def check_tangent_form(op):
    """Raise SpecError naming ``op`` unless its stated tangent form (each format's ordinary
    build) equals the derived tangent program (the full build: the fallback and the
    conformance oracle) to FORM_AGREE at FORM_DIGITS, at :func:`_form_inputs`, and those
    inputs take both sides of every branch of the form."""
    import mpmath

    derived = op.tangent_program(Build(FLOAT64, "full"))
    want_f = _mp_function(derived.inputs, derived.bindings, _tangent_results(derived))
    with mpmath.workdps(FORM_DIGITS):
        inputs = _form_inputs(op)  # unit to 60 digits, where the tangent programs agree
        flat_sets = [[x for a in op.inputs for x in np.ravel(np.array(v[a.name], dtype=object))] for v in inputs]
        wants = [want_f(*flat) for flat in flat_sets]
        for fmt in (FLOAT64, FLOAT32):
            stated = op.tangent_program(Build(fmt, "ordinary"))
            got_f = _mp_function(stated.inputs, stated.bindings, _tangent_results(stated))
            conds = _conditions(stated)
            cond_f = _mp_function(stated.inputs, stated.bindings, [sp.Piecewise((1, c), (0, True)) for c in conds])
            seen = [set() for _ in conds]
            for values, flat, want in zip(inputs, flat_sets, wants):
                try:
                    got = got_f(*flat)
                except ArithmeticError as exc:  # mpmath: 1/0 raises (the float edges gave inf)
                    raise SpecError(
                        op, f"tangent_form ({fmt.name}): {type(exc).__name__} ({exc}) at {_at(values)}"
                    ) from exc
                for i, taken in enumerate(cond_f(*flat)):
                    seen[i].add(int(taken))
                for i, (g, w) in enumerate(zip(got, want)):
                    if not abs(g - w) <= _form_agree(fmt) * max(1, abs(w)):  # a NaN fails too
                        raise SpecError(
                            op,
                            f"tangent_form ({fmt.name}): result {_result_name(op, i)} is {mpmath.nstr(g, 20)}, the derived "
                            f"tangent program gives {mpmath.nstr(w, 20)} at {_at(values)}",
                        )
            for c, s in zip(conds, seen):
                if len(s) < 2:
                    raise SpecError(
                        op,
                        f"tangent_form ({fmt.name}): the check's inputs never take the "
                        f"{'false' if 1 in s else 'true'} side of where({sp.sstr(c)[:80]}); it is unverified there",
                    )


def _at(values) -> str:
    """The inputs of one check, for a message: q=['0.5', ...], t=['0.8']."""
    import mpmath

    return ", ".join(
        f"{k}={[mpmath.nstr(c, 8) for c in np.ravel(np.array(v, dtype=object))]}" for k, v in values.items()
    )


def _result_name(op, i):
    """'out[2]' or 'd_q[1][0]' for flat result i of a tangent program."""
    from spec.tangent_program import tangent_shapes

    for a in op.outputs:
        if i < a.size:
            return f"{a.name}[{i}]"
        i -= a.size
    for a, (rows, cols) in zip(op.inputs, tangent_shapes(op)):
        if i < rows * cols:
            return f"d_{a.name}[{i // cols}][{i % cols}]"
        i -= rows * cols
    return str(i)
