"""The vocabulary every spec entry is written in.

A spec entry is a plain Python function of SymPy symbols (decorated with
:func:`spec.registry.op`).
It may use arithmetic, ``sqrt``, ``sin``/``cos``/``atan2``/``asin``, ``exp``/``log``/
``log1p``, :class:`Norm` and the single branching construct :func:`where` (with its
safe-argument companion :func:`guard`).  Nothing here knows about any target language.

Why one branching construct: every target evaluates *both* sides of a branch somewhere
(NumPy's ``np.where``, CasADi's ``if_else`` and its derivatives, C after common-subexpression
elimination hoists shared terms).  So every side must be finite for every input: the side
that is not wanted is fed a harmless *safe argument* through :func:`guard`.

Also here: the formats and builds a program is made for (:class:`Format`, :class:`Build`),
the quaternion helpers (:func:`quat`, :func:`hamilton`, ...), and the :class:`Builder`, the
state an entry is built into (its bindings, range assumptions, branch notes, products and
waists), which the primitives record into while an entry is being built (:func:`building`)
and which the derivation (spec.derivation, spec.tangent_program) then reads.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass

import sympy as sp


# ------------------------------------------------------------------ what a program is built for
@dataclass(frozen=True)
class Format:
    """A binary floating-point format: p significand bits, normal exponents [emin, emax].

    Every constant that depends on the arithmetic (series lengths, rescaling thresholds and
    factors, the ordinary range) is derived from these three numbers, so a float32 program
    is made by the same spec as the float64 one.
    """

    name: str
    p: int
    emin: int
    emax: int

    @property
    def eps(self):
        """Machine epsilon 2^(1-p) (the spacing of the format at 1)."""
        return sp.Rational(1, 2 ** (self.p - 1))

    def round(self, value):
        """``value`` (an exact constant) rounded to nearest in this format, as a Rational."""
        import mpmath

        text = str(sp.N(value, 60))
        with mpmath.workprec(self.p):
            r = mpmath.mpf(text)  # a decimal string is rounded once, to p bits
        if not r:
            return sp.Integer(0)
        man, exp = r.man_exp  # |r| = man 2^exp
        return sp.sign(r) * sp.Integer(man) * sp.Integer(2) ** exp

    def split(self, value):
        """(hi, lo): ``value`` as a sum of two constants of this format, hi + lo exact to
        ~2p bits, so that ``hi + (lo + t)`` adds ``value`` to a small ``t`` with one rounding
        instead of the two of ``round(value) + t`` (the way libm's atan2 adds pi)."""
        hi = self.round(value)
        return hi, self.round(value - hi)

    @property
    def max_value(self):
        """The largest finite number, (2 - 2^(1-p)) 2^emax."""
        return (2 - self.eps) * sp.Integer(2) ** self.emax

    @property
    def subnormal_exp(self) -> int:
        """Exponent of the smallest subnormal, 2^(emin - p + 1)."""
        return self.emin - self.p + 1


FLOAT64 = Format("float64", 53, -1022, 1023)
FLOAT32 = Format("float32", 24, -126, 127)

# "full": every input, with the power-of-two rescaling and overflow-safe norms that keep
# 1e-300, subnormal and 1e+300 inputs exact.  "ordinary": the same program where those are
# not needed (every rescaling factor is 1, every norm's square is in range), written
# without them; its `assumptions` say where it is valid (see Program.assumptions).
RANGES = ("full", "ordinary")


@dataclass(frozen=True)
class Build:
    fmt: Format = FLOAT64
    range: str = "full"

    def __post_init__(self):
        if self.range not in RANGES:
            raise ValueError(f"Build.range must be one of {RANGES}, got {self.range!r}")


DEFAULT_BUILD = Build()


# ---------------------------------------------------------- the state an entry is built into
class Builder:
    """What building one entry's program (for ``build``) records: ``bindings`` ((symbol,
    expression) from :func:`let`, in evaluation order), ``assumptions`` (:func:`assume`),
    ``notes`` (branch condition -> why, from :func:`where`), ``products`` ((result, q, p) of
    every :func:`hamilton`: spec.tangent_program's chain rule) and ``waists`` (:func:`waist`).
    The registry makes one per program (spec.registry.Op.program) and turns it into a
    spec.derivation.Program."""

    def __init__(self, build):
        self.build = build
        self.bindings = []
        self.assumptions = []
        self.notes = {}  # condition -> why (see where)
        self.products = []  # (result, q, p) of every hamilton(q, p): spec.tangent_program's chain rule
        self.waists = set()  # see waist


_ACTIVE: list = []  # the builders of the entries being built, innermost last


@contextlib.contextmanager
def building(builder: Builder):
    """While the block runs, the primitives (let, where, assume, hamilton, ...) record into
    ``builder``: the entry whose function the block calls is built into it."""
    _ACTIVE.append(builder)
    try:
        yield builder
    finally:
        _ACTIVE.pop()


def active_builder() -> Builder | None:
    """The builder of the entry being built (innermost), None outside an entry: an entry
    called inside another (spec.registry.Op.__call__) builds into its caller's."""
    return _ACTIVE[-1] if _ACTIVE else None


def let(x, name: str | None = None):
    """Name an intermediate value so later steps (and derivatives) refer to it by symbol.

    ``name`` (an identifier, e.g. "half_angle") is what the generated code calls the value,
    beside its number: the symbol is ``_t<n>!<name>!`` (:func:`let_name` reads it back), and
    "!" sorts below every character of a name, so the symbol sorts where ``_t<n>`` does
    (SymPy orders a sum's terms by symbol name: the name changes no rounding).  A Matrix's
    entries are named ``<name>_<i>``.  Outside an entry being built it is the identity, so
    helpers stay usable on their own.
    """
    if name is not None and not name.isidentifier():
        raise ValueError(f"let: name must be an identifier, got {name!r}")
    if isinstance(x, sp.MatrixBase):
        names = [None if name is None else f"{name}_{i}" for i in range(len(x))]
        return sp.Matrix(x.rows, x.cols, [let(e, n) for e, n in zip(x, names)])
    e = sp.sympify(x)
    if not _ACTIVE or e.is_Atom:
        return e
    b = _ACTIVE[-1]
    sym = sp.Symbol(f"_t{len(b.bindings)}" + (f"{LET_NAME}{name}{LET_NAME}" if name else ""), real=True)
    b.bindings.append((sym, e))
    return sym


# between a binding's number and its name: sorts below every character of a name (let)
LET_NAME = "!"


def let_name(sym) -> str | None:
    """The name a binding was given (:func:`let`), also through the generator's aliases of
    it (``<binding>!~arm3``, generator.ir.alias); None for an unnamed one or any other symbol,
    such as one the derivation makes of it (``<binding>_d0``: a derivative is not the value
    the name says)."""
    parts = sym.name.split(LET_NAME)
    if len(parts) < 3 or not parts[0].startswith("_t") or not parts[1].isidentifier() or parts[2]:
        return None
    return parts[1]


def identifier(sym) -> str:
    """A Python identifier for ``sym`` (a named binding's "!" is not one): "!" as "__",
    which no other symbol's name has."""
    return sym.name.replace(LET_NAME, "__")


def current_build() -> Build:
    """The build of the entry being built (DEFAULT_BUILD outside an entry)."""
    return _ACTIVE[-1].build if _ACTIVE else DEFAULT_BUILD


def assume(cond):
    """Record that the program being built is only valid where ``cond`` holds (ordinary
    build); the generator tests the conjunction of all of them and falls back to the full
    program elsewhere.  Outside an entry, or where ``cond`` is trivially true, nothing."""
    cond = sp.sympify(cond)
    if _ACTIVE and cond is not sp.true:
        _ACTIVE[-1].assumptions.append(cond)


def ordinary_exponent(fmt: Format) -> int:
    """L for the ordinary range [2^-L, 2^L] of magnitudes: small enough that every formula of
    the spec (degree up to 6 in one argument: cubes of norms, squared products) neither
    under- nor overflows there with no rescaling (double: L = 128, float: L = 16)."""
    return (fmt.emax + 1) // 8


def inputs_in_range(symbols, fmt):
    """Every input finite and within the ordinary range: |x|^2 <= 2^(2L) for each array
    input (an inf or NaN component makes it fail), |x| <= 2^L for each scalar; what an
    ordinary program assumes of its inputs (or of an entry's arguments inside another)
    before its own assumptions (spec.registry.Op.program, spec.tangent_program)."""
    lim = sp.Integer(2) ** ordinary_exponent(fmt)
    out = []
    for x in symbols:
        if isinstance(x, sp.MatrixBase):
            out.append(sum((e * e for e in x), sp.Integer(0)) <= lim**2)
        else:
            out.append(sp.Abs(x) <= lim)
    return out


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


def magnitude(*xs):
    """|xs|: :class:`Norm` (hypot-scaled) in the full build; in the ordinary build the plain
    ``sqrt`` of the sum of squares, valid (and as accurate: ~1 ulp either way) where that sum
    is within the ordinary range, which is assumed (see :func:`assume`)."""
    if current_build().range == "full":
        return Norm(*xs)
    return magnitude_of_square(let(sum((x * x for x in xs), sp.Integer(0))))


def magnitude_of_square(n2):
    """sqrt(n2) for a sum of squares n2 the caller has already formed (ordinary build only):
    as :func:`magnitude`, with n2 assumed within the ordinary range."""
    lim = sp.Integer(2) ** (2 * ordinary_exponent(current_build().fmt))
    assume(sp.And(n2 >= 1 / lim, n2 <= lim))
    return sp.sqrt(n2)


def log1p(x):
    """log(1 + x), accurate for small x (rendered as the target's log1p)."""
    from sympy.codegen.cfunctions import log1p as _log1p

    return _log1p(x)


def functions() -> frozenset:
    """The elementary functions an entry's expressions may call, as SymPy classes: the
    generator's validation accepts these (and :func:`where`'s Piecewise) and no other, its
    scheduling treats them as calls, and every target renders each one."""
    from sympy.codegen.cfunctions import log1p as _log1p

    return frozenset({sp.sin, sp.cos, sp.exp, sp.log, sp.atan2, sp.asin, sp.acos, sp.atan, sp.Abs, Norm, _log1p})


def where(cond, if_true, if_false, why=None):
    """The one branching construct: ``if_true`` where ``cond`` holds, else ``if_false``.

    Both sides are evaluated by some targets, so both must be finite everywhere: feed the
    side that is not wanted a safe argument with :func:`guard`.  Works elementwise on
    matrices.  ``why`` says in a few words which singular set or range the branch handles;
    targets print it as a comment at the branch.
    """
    if why and _ACTIVE and cond is not sp.true and cond is not sp.false:
        _ACTIVE[-1].notes.setdefault(sp.sympify(cond), why)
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
    """An exact power-of-two factor c that brings max|xs| near 1 when it is tiny or huge
    (else c = 1); scale-invariant formulas evaluate on c*xs so that neither they nor their
    derivatives under- or overflow.  Thresholds and factors come from the format: for
    float64, |x| < 2^-500 (then c = 2^787) or > 2^500 (c = 2^-762).  In the ordinary build
    c = 1, assuming every |x| lies in the ordinary range (or all are zero)."""
    fmt = current_build().fmt
    if current_build().range == "ordinary":
        lim = sp.Integer(2) ** ordinary_exponent(fmt)
        inside = sp.And(*[sp.Abs(x) <= lim for x in xs], sp.Or(*[sp.Abs(x) >= 1 / lim for x in xs]))
        assume(sp.Or(inside, all_zero(*xs)))
        return sp.Integer(1)
    L, s_tiny, s_big = rescale_exponents(fmt)
    big = sp.Or(*[sp.Abs(x) > sp.Integer(2) ** L for x in xs])
    tiny = sp.And(*[sp.Abs(x) < sp.Rational(1, 2**L) for x in xs], sp.Not(all_zero(*xs)))
    return let(where(tiny, sp.Integer(2) ** s_tiny, where(big, sp.Rational(1, 2**s_big), 1)))


def rescale_exponents(fmt: Format):
    """(L, S_tiny, S_big) of :func:`pow2_rescale`: magnitudes below 2^-L are multiplied by
    2^S_tiny and above 2^L by 2^-S_big, each factor centring the range it maps near 1, so
    that squares of the scaled values are normal numbers with full precision."""
    L = (fmt.emax + 1) // 2 - 12
    s_tiny = (L - fmt.subnormal_exp) // 2
    s_big = (L + fmt.emax + 1) // 2
    # the scaled ranges [2^(m+S), 2^(S-L)] and [2^(L-S), 2^(emax+1-S)]: squares stay normal
    for lo, hi in ((fmt.subnormal_exp + s_tiny, s_tiny - L), (L - s_big, fmt.emax + 1 - s_big)):
        assert 2 * lo >= fmt.emin + fmt.p and 2 * hi <= fmt.emax - 4, (fmt, lo, hi)
    return L, s_tiny, s_big


def finite(x):
    """|x| is at most the format's largest number: false for +-inf and NaN (written as a
    comparison with a number, which SymPy cannot fold away for a real symbol)."""
    return sp.Abs(x) <= current_build().fmt.max_value


def not_nan(x):
    """x is a number (any finite value or +-inf): x <= max or x >= -max, which only a NaN
    fails.  Not x == x, which SymPy folds to true; nor |x| <= max or |x| > max, which SymPy
    also folds to true (complementary relations of one expression)."""
    m = current_build().fmt.max_value
    return sp.Or(x <= m, x >= -m)


def ordinary_case(cond):
    """A condition that holds throughout the ordinary range (for example "|q|^2 neither
    under- nor overflows"): ``cond`` itself in the full build; in the ordinary build true,
    and assumed (see :func:`assume`), so that where() keeps only the ordinary side."""
    if current_build().range == "ordinary":
        assume(cond)
        return sp.true
    return cond


def all_zero(*xs):
    """True exactly when every argument is (signed) zero; never underflows."""
    return sp.And(*[sp.Eq(x, 0) for x in xs])


def waist(x):
    """Name ``x`` as :func:`let` does, and differentiate through it: the forward mode
    carries derivatives with respect to x's own components past this point, and the
    Jacobians are composed with dx/d(inputs) at the outputs (the chain rule, applied in
    another order).  Fewer directions where x has fewer components than the inputs it
    depends on: slerp's r = q1 (x) q0* has 4 and depends on 8, so the power r^t after it is
    differentiated in 5 directions (r and t) instead of 9.  A waist that depends on an
    earlier one is composed with it at once (slerp_shortest's scalars a and b of r)."""
    y = let(x)
    if _ACTIVE:
        _ACTIVE[-1].waists.update(e for e in (y if isinstance(y, sp.MatrixBase) else [y]) if not e.is_Number)
    return y


# ------------------------------------------------------------- quaternion algebra helpers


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

    Grouped as out = a + s d, s = (-1, +1, -1, +1), each group named:
    a = (q0 p0 - q3 p3, q0 p1 - q3 p2, q0 p2 + q3 p1, q0 p3 + q3 p0) and
    d = (q1 p1 + q2 p2, q1 p0 + q2 p3, q1 p3 - q2 p0, q1 p2 - q2 p1).
    Every term of a component is one q_i times one p_j, and within a pair of components
    (0, 1) or (2, 3) the same q_i meets p's pair or its swap: a target may compute two
    components in one two-lane operation with the same roundings as one at a time.  The
    grouping keeps what the older one gave: for
    p = +-q* (or q* (x) p with p = +-q) each vector component is x - x or (x - x) + (y - y)
    in floating point, so it is exactly zero (slerp of antipodal inputs then takes the
    documented branch, not a rounding-noise axis).
    """
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    p0, p1, p2, p3 = p[0], p[1], p[2], p[3]
    a = let(sp.Matrix([q0 * p0 - q3 * p3, q0 * p1 - q3 * p2, q0 * p2 + q3 * p1, q0 * p3 + q3 * p0]))
    d = let(sp.Matrix([q1 * p1 + q2 * p2, q1 * p0 + q2 * p3, q1 * p3 - q2 * p0, q1 * p2 - q2 * p1]))
    out = quat(a[0] - d[0], sp.Matrix([a[1] + d[1], a[2] - d[2], a[3] + d[3]]))
    if _ACTIVE:  # the tangent program differentiates a product by the group's chain rule
        _ACTIVE[-1].products.append((tuple(out), tuple(q), tuple(p)))
    return out


def conj(q):
    return sp.Matrix([q[0], -q[1], -q[2], -q[3]])


def im(q):
    return sp.Matrix(q[1:4])


E1 = sp.Matrix([1, 0, 0])
