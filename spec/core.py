"""The vocabulary every spec entry is written in.

A spec entry is a plain Python function of SymPy symbols decorated with :func:`op`.
It may use arithmetic, ``sqrt``, ``sin``/``cos``/``atan2``/``asin``, ``exp``/``log``/
``log1p``, :class:`Norm` and the single branching construct :func:`where` (with its
safe-argument companion :func:`guard`).  Nothing here knows about any target language.

Why one branching construct: every target evaluates *both* sides of a branch somewhere
(NumPy's ``np.where``, CasADi's ``if_else`` and its derivatives, C after common-subexpression
elimination hoists shared terms).  So every side must be finite for every input: the side
that is not wanted is fed a harmless *safe argument* through :func:`guard`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import sympy as sp


# --------------------------------------------------------------------------- primitives
class Norm(sp.Function):
    """Euclidean norm of its arguments, evaluated without overflow or underflow.

    Targets render it with ``hypot`` (correctly scaled for 1e+-300 and subnormals); the
    derivative is ``arg_i / Norm``, which is singular only where every argument is zero,
    so specs use it on guarded arguments.
    """

    nargs = (2, 3, 4)
    is_real = True

    def fdiff(self, argindex=1):
        return self.args[argindex - 1] / self

    def _eval_is_nonnegative(self):
        return True

    def _eval_evalf(self, prec):
        return sp.sqrt(sum(a**2 for a in self.args))._eval_evalf(prec)


def log1p(x):
    """log(1 + x), accurate for small x (rendered as the target's log1p)."""
    from sympy.codegen.cfunctions import log1p as _log1p

    return _log1p(x)


def where(cond, if_true, if_false):
    """The one branching construct: ``if_true`` where ``cond`` holds, else ``if_false``.

    Both sides are evaluated by some targets, so both must be finite everywhere: feed the
    side that is not wanted a safe argument with :func:`guard`.  Works elementwise on
    matrices.
    """
    if isinstance(if_true, sp.MatrixBase) or isinstance(if_false, sp.MatrixBase):
        a = sp.Matrix(if_true)
        b = sp.Matrix(if_false)
        return sp.Matrix(a.rows, a.cols, [where(cond, a[i], b[i]) for i in range(len(a))])
    if cond is sp.true:
        return if_true
    if cond is sp.false:
        return if_false
    return sp.Piecewise((if_true, cond), (if_false, True))


def guard(x, usable, safe):
    """Safe argument: ``x`` where ``usable`` holds, otherwise the harmless value ``safe``.

    Used on the inputs of the branch that is *not* taken where ``usable`` fails, so that
    no target ever computes inf/NaN there, not even in a derivative.  Written as "safe
    where not usable, else x" so that a NaN input, for which every comparison is false,
    passes through as NaN instead of being replaced by the safe value.  The result is
    named (:func:`let`): otherwise SymPy differentiates f(guard(x)) branch by branch into
    where(usable, f'(x), 0), and f'(x) is the unguarded, possibly infinite, derivative.
    """
    return let(where(sp.Not(usable), safe, x))


def pow2_rescale(xs):
    """An exact power-of-two factor c that brings max|xs| near 1 when it is below 2^-500
    or above 2^500 (else c = 1); scale-invariant formulas evaluate on c*xs so that neither
    they nor their derivatives under- or overflow."""
    big = sp.Or(*[sp.Abs(x) > sp.Integer(2) ** 500 for x in xs])
    tiny = sp.And(*[sp.Abs(x) < sp.Rational(1, 2**500) for x in xs], sp.Not(all_zero(*xs)))
    return let(where(tiny, sp.Integer(2) ** 600, where(big, sp.Rational(1, 2**600), 1)))


def all_zero(*xs):
    """True exactly when every argument is (signed) zero; never underflows."""
    return sp.And(*[sp.Eq(x, 0) for x in xs])


# ------------------------------------------------------------------------ spec entries
@dataclass(frozen=True)
class Arg:
    """A named input or output: shape () is a scalar, (n,) a vector, (3, 3) a matrix."""

    name: str
    shape: tuple

    @property
    def size(self) -> int:
        n = 1
        for s in self.shape:
            n *= s
        return n


@dataclass
class Op:
    """One spec entry.  ``build`` maps input symbols to a tuple of output expressions."""

    name: str
    doc: str
    eq: str | None
    inputs: tuple
    outputs: tuple
    tolerance_eps: float
    singular: str
    build: Callable
    group: str
    error_scale: Callable | None = None
    formula: str | None = None  # LaTeX of what the entry computes (docs/reference/)
    _cache: dict = field(default_factory=dict, repr=False)

    # ---- symbols -------------------------------------------------------------
    def symbols(self):
        """One SymPy symbol (or Matrix of symbols) per input, named ``<arg>_<i>``."""
        out = []
        for a in self.inputs:
            if a.shape == ():
                out.append(sp.Symbol(a.name, real=True))
            else:
                flat = [sp.Symbol(f"{a.name}_{i}", real=True) for i in range(a.size)]
                rows = a.shape[0]
                cols = a.shape[1] if len(a.shape) == 2 else 1
                out.append(sp.Matrix(rows, cols, flat))
        return out

    def flat_symbols(self):
        """Per input, the flat list of its scalar symbols (row-major)."""
        return [list(s) if isinstance(s, sp.MatrixBase) else [s] for s in self.symbols()]

    # ---- expressions ---------------------------------------------------------
    def program(self) -> Program:
        """The entry as straight-line code: bindings (from :func:`let`) then outputs."""
        if "program" not in self._cache:
            builder = _Builder()
            _ACTIVE.append(builder)
            try:
                res = self.build(*self.symbols())
            finally:
                _ACTIVE.pop()
            if not isinstance(res, tuple):
                res = (res,)
            if len(res) != len(self.outputs):
                raise SpecError(self.name, f"build returned {len(res)} outputs, declared {len(self.outputs)}")
            flat = []
            for arg, r in zip(self.outputs, res):
                items = list(r) if isinstance(r, sp.MatrixBase) else [sp.sympify(r)]
                if len(items) != arg.size:
                    raise SpecError(
                        self.name, f"output {arg.name!r} has {len(items)} entries, declared shape {arg.shape}"
                    )
                flat.extend(items)
            self._cache["program"] = Program(self.flat_symbols(), builder.bindings, flat)
        return self._cache["program"]

    def outputs_flat(self):
        """Flat list of output expressions (bindings left as symbols)."""
        return self.program().outputs

    @property
    def out_size(self) -> int:
        return sum(a.size for a in self.outputs)

    def jacobian_program(self) -> JacobianProgram:
        """Values and every d_<arg>, derived symbolically by forward-mode chain rule.

        Each binding t = e(s...) gets tangent bindings dt/dx_j = sum_s de/ds ds/dx_j, so
        expression size stays linear in the program (composed entries such as slerp would
        otherwise swell exponentially).
        """
        if "jac" not in self._cache:
            self._cache["jac"] = _differentiate(self.program())
        return self._cache["jac"]


@dataclass
class Program:
    """Straight-line code: ``bindings`` are (symbol, expr) in evaluation order."""

    inputs: list  # per input argument, its flat list of symbols
    bindings: list
    outputs: list


@dataclass
class JacobianProgram:
    inputs: list
    bindings: list
    outputs: list
    jacobians: list  # per input argument: rows (out_size) of entries (arg size)


class _Builder:
    def __init__(self):
        self.bindings = []


_ACTIVE: list = []


def let(x):
    """Name an intermediate value so later steps (and derivatives) refer to it by symbol.

    Outside an entry being built it is the identity, so helpers stay usable on their own.
    """
    if isinstance(x, sp.MatrixBase):
        return sp.Matrix(x.rows, x.cols, [let(e) for e in x])
    e = sp.sympify(x)
    if not _ACTIVE or e.is_Atom:
        return e
    b = _ACTIVE[-1]
    sym = sp.Symbol(f"_t{len(b.bindings)}", real=True)
    b.bindings.append((sym, e))
    return sym


def _differentiate(prog: Program) -> JacobianProgram:
    xs = [x for arg in prog.inputs for x in arg]
    bindings = list(prog.bindings)
    # tangent[s][j] = d s / d xs[j] for inputs and bound symbols (missing = 0)
    tangent = {x: {j: sp.Integer(1)} for j, x in enumerate(xs)}
    known = set(xs)

    def total(expr):
        d = {}
        for s in sorted(expr.free_symbols & known, key=lambda x: x.name):
            ts = tangent.get(s)
            if not ts:
                continue
            de = sp.diff(expr, s)
            if de == 0:
                continue
            for j, dsj in ts.items():
                d[j] = d.get(j, sp.Integer(0)) + de * dsj
        return {j: d[j] for j in sorted(d) if d[j] != 0}

    for sym, expr in prog.bindings:
        known.add(sym)
        d = total(expr)
        tangent[sym] = {}
        for j, v in d.items():
            if v.is_Atom:
                tangent[sym][j] = v
            else:
                ds = sp.Symbol(f"{sym.name}_d{j}", real=True)
                bindings.append((ds, v))
                tangent[sym][j] = ds
    rows = [total(e) for e in prog.outputs]
    jacobians = []
    start = 0
    for arg in prog.inputs:
        idx = range(start, start + len(arg))
        jacobians.append([[r.get(j, sp.Integer(0)) for j in idx] for r in rows])
        start += len(arg)
    return JacobianProgram(prog.inputs, bindings, prog.outputs, jacobians)


class SpecError(ValueError):
    """A malformed spec entry; the message names the entry."""

    def __init__(self, op, what):
        super().__init__(f"spec entry {op!r}: {what}")


REGISTRY: dict[str, Op] = {}


def op(*, doc, eq, inputs, outputs, tol, singular, error_scale=None, name=None, formula=None):
    """Register a spec entry.

    ``doc``: one line: ordering, unit-norm assumption, off-sphere and small-angle behaviour.
    ``eq``: the seed equation number (or None for entries beyond the seed).
    ``inputs``/``outputs``: ``{"name": shape}`` in order.  ``tol``: tolerance in eps.
    ``singular``: how the entry behaves at its singular points.
    ``error_scale``: optional function of the input symbols giving the scale that errors
    are measured against (default: the largest output component).
    ``name``: the entry's name when the function's own name would shadow a helper.
    ``formula``: LaTeX of what the entry computes, in the notation of docs/math.md, for the
    reference pages (the program itself is written for accuracy, not for reading).
    """

    def deco(fn):
        group = fn.__module__.rsplit(".", 1)[-1]
        entry = Op(
            name=name or fn.__name__,
            doc=doc,
            eq=eq,
            inputs=tuple(Arg(n, tuple(s)) for n, s in inputs.items()),
            outputs=tuple(Arg(n, tuple(s)) for n, s in outputs.items()),
            tolerance_eps=tol,
            singular=singular,
            build=fn,
            group=group,
            error_scale=error_scale,
            formula=formula,
        )
        for what, text in (("doc", doc), ("singular", singular)):
            if not text or "\n" in text.strip():
                raise SpecError(entry.name, f"{what} must be one non-empty line")
        if entry.name in REGISTRY:
            raise SpecError(entry.name, "defined twice")
        REGISTRY[entry.name] = entry
        return fn

    return deco


# ------------------------------------------------------------- quaternion algebra helpers
Q = (4,)
V = (3,)
S = ()
M = (3, 3)


def vec3(*xs):
    return sp.Matrix(xs)


def quat(w, v):
    return sp.Matrix([w, v[0], v[1], v[2]])


def dot(a, b):
    return sum((a[i] * b[i] for i in range(len(a))), sp.Integer(0))


def cross(a, b):
    return sp.Matrix([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def hamilton(q, p):
    """Hamilton product q (x) p, seed eq. 14, scalar first.

    The vector part is grouped as (qw pv + pw qv) + qv x pv, each group named, so that
    q (x) p* with p = +-q gives an exactly zero vector part in floating point too (slerp of
    antipodal inputs then takes the documented branch, not a rounding-noise axis).
    """
    qw, qv = q[0], sp.Matrix(q[1:])
    pw, pv = p[0], sp.Matrix(p[1:])
    lin = let(qw * pv + pw * qv)
    rot = let(cross(qv, pv))
    return quat(qw * pw - dot(qv, pv), lin + rot)


def conj(q):
    return sp.Matrix([q[0], -q[1], -q[2], -q[3]])


def im(q):
    return sp.Matrix(q[1:4])


E1 = sp.Matrix([1, 0, 0])
