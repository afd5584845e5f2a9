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


def quotient(e: sp.Mul):
    """Split a product into (numerator, [divisor, ...]) when it has negative integer powers,
    else None: how a program's a * b^-2 is evaluated in floating point, a / b / b, never
    a * (1 / (b * b)).

    The product of divisors underflows or overflows long before the quotients do (e.g. at
    b = 1e-300), so every target prints a quotient this way and the vectors' reference
    evaluation (conformance/reference.py) follows the same rule: the expected value is what
    a correct evaluation of the program in the format gives.
    """
    num, dens = [], []
    for f in e.args:
        if f.is_Pow and f.exp.is_Integer and f.exp < 0 and not f.base.is_Number:
            dens.extend([f.base] * int(-f.exp))
        else:
            num.append(f)
    if not dens:
        return None
    return sp.Mul(*num), dens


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
    conditioning: Callable | None = None
    near_singular: Callable | None = None
    discontinuous: Callable | None = None
    rounding_decided: Callable | None = None
    finite_domain: dict | None = None
    derivative_overflow: dict | None = None
    formula: str | None = None  # LaTeX of what the entry computes (docs/reference/)
    input_roles: dict | None = None  # {input name: role name} (conformance.inputs.NAMED_ROLES)
    tangent_jacobians: bool = False  # also <op>_with_tangent_jacobians (spec.tangent_program)
    # the values and tangent Jacobians stated in closed form (the ordinary build of
    # <op>_with_tangent_jacobians; verified against the derived ones, generator.validate)
    tangent_form: Callable | None = None
    layout_fixed: bool = False  # its quaternions are in the order its name says (no scalar_first)
    # {output name: kind}: what an output *is*, so that a checker can compare the answers the
    # entry's contract makes equivalent as equal (REPRESENTS_KINDS says what each kind means;
    # the conformance vectors carry it on each output of their header).  Read by conformance
    # only: the generator derives and prints nothing from it.
    represents: dict | None = None
    # (frame, sequence) of an entry whose angles are Euler angles ("intrinsic", "zyx"): about
    # which axes, in which order, its "euler" output or input turns; read by conformance only
    # (to compare equivalent Euler triples, the other solution and the splits at gimbal lock)
    euler_sequence: tuple | None = None
    # this entry is another entry (its base) with input and output components permuted and
    # negated (spec.relabeling.Relabeling): its program is the base's on the relabeled
    # inputs, and targets print it as a call of the base's function
    relabeling: object | None = None
    # a user's spec module (spec.user): the file and line of the entry; None for quatspec's own
    origin: str | None = None
    line: int | None = None
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def where(self) -> str | None:
        """ "file:line" of a user's entry (what its errors start with), None for quatspec's own."""
        if self.origin is None:
            return None
        return f"{self.origin}:{self.line}" if self.line else self.origin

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
    def program(self, build: Build = DEFAULT_BUILD) -> Program:
        """The entry as straight-line code: bindings (from :func:`let`) then outputs, for
        ``build`` (format and range; the default is the full float64 program)."""
        key = ("program", build)
        if key not in self._cache:
            builder = _Builder(build)
            res = self.run(self.build, builder, "building it failed")
            if not isinstance(res, tuple):
                res = (res,)
            if len(res) != len(self.outputs):
                raise SpecError(self, f"build returned {len(res)} outputs, declared {len(self.outputs)}")
            flat = self.flat_outputs(res)
            if builder.assumptions:
                # an ordinary program is only ever trusted on finite inputs in range: an inf or
                # NaN may pass its other checks (a series branch with w = inf) where its IEEE
                # results would differ from the full program's
                builder.assumptions[:0] = _inputs_in_range(self.symbols(), build.fmt)
            self._cache[key] = Program(
                self.flat_symbols(),
                builder.bindings,
                flat,
                builder.assumptions,
                builder.notes,
                builder.products,
                builder.waists,
            )
        return self._cache[key]

    def run(self, fn, builder, failed: str):
        """``fn`` of the entry's input symbols, built into ``builder``.  An error of a user's
        entry names its file and line (``failed``: what it was doing); quatspec's own entries
        keep the plain traceback."""
        _ACTIVE.append(builder)
        try:
            return fn(*self.symbols())
        except SpecError:
            raise
        except Exception as exc:
            if self.origin is None:
                raise
            raise SpecError(self, f"{failed}: {_user_frame(exc, self.origin)}") from exc
        finally:
            _ACTIVE.pop()

    def flat_outputs(self, res, what: str = "") -> list:
        """The entry's outputs among ``res`` (one per declared output, in order) as one flat
        list, each checked against its declared shape (``what`` starts the error)."""
        flat = []
        for arg, r in zip(self.outputs, res):
            items = list(r) if isinstance(r, sp.MatrixBase) else [sp.sympify(r)]
            if len(items) != arg.size:
                raise SpecError(self, f"{what}output {arg.name!r} has {len(items)} entries, declared shape {arg.shape}")
            flat.extend(items)
        return flat

    @property
    def out_size(self) -> int:
        return sum(a.size for a in self.outputs)

    def jacobian_program(self, build: Build = DEFAULT_BUILD) -> JacobianProgram:
        """Values and every d_<arg>, derived symbolically by forward-mode chain rule.

        Each binding t = e(s...) gets tangent bindings dt/dx_j = sum_s de/ds ds/dx_j, so
        expression size stays linear in the program (composed entries such as slerp would
        otherwise swell exponentially).
        """
        key = ("jac", build)
        if key not in self._cache:
            self._cache[key] = _differentiate(self.program(build))
        return self._cache[key]

    def tangent_program(self, build: Build = DEFAULT_BUILD, derived: bool = False):
        """Values and the tangent-space Jacobians for unit-quaternion inputs (right
        perturbations, spec.tangent_program): for the ordinary build of an entry with a
        ``tangent_form``, the stated form (:func:`spec.tangent_program.stated_program`);
        otherwise, or with ``derived``, derived from :meth:`jacobian_program`."""
        stated = self.tangent_form is not None and build.range == "ordinary" and not derived
        key = ("tangent", build, stated)
        if key not in self._cache:
            from .tangent_program import stated_program, tangent_program

            self._cache[key] = stated_program(self, build) if stated else tangent_program(self, build)
        return self._cache[key]

    # ---- composition -----------------------------------------------------------
    def __call__(self, *args, **kwargs):
        """The entry's outputs at ``args`` (SymPy expressions, Matrices or lists of the
        declared shapes), built into the entry being built: its lets, guards, where()
        branches and range assumptions become the caller's, for the caller's build (format
        and range), and its outputs are named values of the caller's program, so a
        composite is as exact as its parts.  One output is returned as
        is (a scalar expression or a Matrix), several as a tuple.  ``spec.catalog`` offers
        every quatspec entry this way."""
        values = self._bind(args, kwargs)
        builder = _ACTIVE[-1] if _ACTIVE else None
        before = len(builder.assumptions) if builder else 0
        res = self.build(*values)
        if builder is not None and len(builder.assumptions) > before:
            # as in program(): the entry's ordinary program holds only for finite arguments
            # in range, here the caller's intermediate values
            fmt = builder.build.fmt
            builder.assumptions[before:before] = [c for c in _inputs_in_range(values, fmt) if c is not sp.true]
        res = res if isinstance(res, tuple) else (res,)
        if len(res) != len(self.outputs):
            raise SpecError(self, f"build returned {len(res)} outputs, declared {len(self.outputs)}")
        # each output named, as the entry's own program computes it (rounded once, then
        # used): otherwise SymPy merges it into the caller's expressions, e.g. (q/n)(q/n)
        # into q^2/n^2, which underflows for tiny q where the entry itself is exact
        out = tuple(let(_shaped(f"{self.name}: output {a.name!r}", a, r)) for a, r in zip(self.outputs, res))
        return out[0] if len(out) == 1 else out

    def _bind(self, args, kwargs) -> list:
        names = [a.name for a in self.inputs]
        call = f"{self.name}({', '.join(names)})"
        if len(args) > len(names):
            raise TypeError(f"{call}: takes {len(names)} arguments, got {len(args)}")
        given = dict(zip(names, args))
        for k, v in kwargs.items():
            if k not in names:
                raise TypeError(f"{call}: no argument {k!r}")
            if k in given:
                raise TypeError(f"{call}: argument {k!r} given twice")
            given[k] = v
        missing = [n for n in names if n not in given]
        if missing:
            raise TypeError(f"{call}: missing argument(s) {', '.join(map(repr, missing))}")
        return [_shaped(f"{call}: argument {a.name!r}", a, given[a.name]) for a in self.inputs]


def _describe_shape(shape) -> str:
    if shape == ():
        return "a scalar"
    if len(shape) == 1:
        return f"a {shape[0]}-vector"
    return f"a {'x'.join(map(str, shape))} matrix"


def _shaped(what, arg: Arg, value):
    """``value`` as the SymPy form an entry's build takes for ``arg``: an expression for a
    scalar, an n x 1 Matrix for an (n,) vector (a 1 x n row or a flat list is accepted),
    an r x c Matrix for a matrix (nested lists accepted); else TypeError naming ``what``."""
    try:
        if arg.shape == ():
            if isinstance(value, (sp.MatrixBase, list, tuple)):
                raise TypeError
            return sp.sympify(value, strict=True)
        m = sp.Matrix(value)
    except (TypeError, ValueError, sp.SympifyError):
        raise TypeError(f"{what} must be {_describe_shape(arg.shape)}, got {type(value).__name__}") from None
    rows = arg.shape[0]
    cols = arg.shape[1] if len(arg.shape) == 2 else 1
    if len(arg.shape) == 1 and m.shape == (1, rows):
        m = m.T
    if m.shape != (rows, cols):
        raise TypeError(f"{what} must be {_describe_shape(arg.shape)}, got a {m.rows}x{m.cols} Matrix")
    return m


def line_in(exc: BaseException, filename: str) -> int | None:
    """The last line of file ``filename`` in the traceback of ``exc`` (None if it is not there)."""
    line = None
    tb = exc.__traceback__
    while tb is not None:
        if tb.tb_frame.f_code.co_filename == filename:
            line = tb.tb_lineno
        tb = tb.tb_next
    return line


def _user_frame(exc: BaseException, origin: str) -> str:
    """``exc`` as one line, with the line of the user's file it was raised from."""
    line = line_in(exc, origin)
    text = str(exc).splitlines()[0] if str(exc) else ""
    at = f" (line {line})" if line else ""
    return f"{type(exc).__name__}: {text}{at}"


@dataclass
class Program:
    """Straight-line code: ``bindings`` are (symbol, expr) in evaluation order.

    ``assumptions`` (ordinary build only): boolean expressions over inputs and bindings;
    the program computes the entry wherever all of them hold (and the full program is the
    fallback elsewhere).  The full build has none.
    """

    inputs: list  # per input argument, its flat list of symbols
    bindings: list
    outputs: list
    assumptions: list = field(default_factory=list)
    notes: dict = field(default_factory=dict)  # branch condition -> why it exists
    products: list = field(default_factory=list)  # (result, q, p): entries of each hamilton(q, p)
    waists: set = field(default_factory=set)  # bound symbols differentiated through (see waist)


@dataclass
class JacobianProgram:
    inputs: list
    bindings: list
    outputs: list
    jacobians: list  # per input argument: rows (out_size) of entries (arg size)
    assumptions: list = field(default_factory=list)
    n_value_bindings: int = 0  # bindings[:n] are the value program's, in its order


def _inputs_in_range(symbols, fmt):
    """Every input finite and within the ordinary range: |x|^2 <= 2^(2L) for each array
    input (an inf or NaN component makes it fail), |x| <= 2^L for each scalar."""
    lim = sp.Integer(2) ** ordinary_exponent(fmt)
    out = []
    for x in symbols:
        if isinstance(x, sp.MatrixBase):
            out.append(sum((e * e for e in x), sp.Integer(0)) <= lim**2)
        else:
            out.append(sp.Abs(x) <= lim)
    return out


class _Builder:
    def __init__(self, build):
        self.build = build
        self.bindings = []
        self.assumptions = []
        self.notes = {}  # condition -> why (see where)
        self.products = []  # (result, q, p) of every hamilton(q, p): spec.tangent_program's chain rule
        self.waists = set()  # see waist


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


# a binding with more selects than this inside it is differentiated as a whole (arm by arm
# would make 2^k copies of it); the spec names its selects (let), so few bindings have two
ARM_SPLIT_LIMIT = 3


def _selects(expr) -> list:
    """The selects (Piecewise) of expr that are not inside another one, outermost first."""
    found: list = []

    def visit(e):
        if isinstance(e, sp.Piecewise):
            if e not in found:
                found.append(e)
            return
        for a in e.args:
            visit(a)

    visit(expr)
    return found


def chain_rule(expr, tangent: dict, known) -> dict:
    """{column j: d expr / d column j}, with tangent[s][j] the derivatives of the symbols
    ``known`` that expr reads (missing: 0).  A select is differentiated arm by arm,
    where(c, a, b)' = where(c, a', b') (the condition is piecewise constant), rather than by
    SymPy's rule, which gives [c] a' + [not c] b' with 0/1 indicators: that form needs both
    arms' derivatives wherever either is taken, and 0 * inf = NaN from the arm not taken; the
    arm-wise one lets each branch compute only its own derivative work."""
    expr = sp.sympify(expr)
    selects = _selects(expr)
    if selects and len(selects) <= ARM_SPLIT_LIMIT:
        first = selects[0]
        arms = [(chain_rule(expr.xreplace({first: a}), tangent, known), c) for a, c in first.args]
        cols = sorted(set().union(*[d.keys() for d, _ in arms]))
        out = {j: sp.Piecewise(*[(d.get(j, sp.Integer(0)), c) for d, c in arms]) for j in cols}
        return {j: v for j, v in out.items() if v != 0}
    d: dict = {}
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


def _differentiate(prog: Program) -> JacobianProgram:
    xs = [x for arg in prog.inputs for x in arg]
    bindings = list(prog.bindings)
    # tangent[s][j] = d s / d column j for inputs and bound symbols (missing = 0); the
    # columns are the inputs, then one per component of a waist (after the inputs')
    tangent = {x: {j: sp.Integer(1)} for j, x in enumerate(xs)}
    known = set(xs)
    through: dict = {}  # waist column -> d waist / d (columns before it)

    def total(expr):
        return chain_rule(expr, tangent, known)

    def bound(sym, d, tag="d"):
        out = {}
        for j, v in d.items():
            if v.is_Atom:
                out[j] = v
            else:
                ds = sp.Symbol(f"{sym.name}_{tag}{j}", real=True)
                bindings.append((ds, v))
                out[j] = ds
        return out

    def composed(d):
        """d in the input columns alone: an earlier waist's column through its own row."""
        out: dict = {}
        for j, v in d.items():
            for i, u in through[j].items() if j in through else ((j, sp.Integer(1)),):
                out[i] = out.get(i, sp.Integer(0)) + v * u
        return out

    for sym, expr in prog.bindings:
        known.add(sym)
        tangent[sym] = bound(sym, total(expr))
        if sym in prog.waists:
            # a waist after another (slerp's a and b, scalars of r) is composed here, once,
            # rather than once per output row that reads it
            row = tangent[sym]
            if any(j in through for j in row):
                row = bound(sym, composed(row), "D")
            column = len(xs) + len(through)
            through[column] = row
            tangent[sym] = {column: sp.Integer(1)}
    rows = [total(e) for e in prog.outputs]
    for column in sorted(through, reverse=True):
        for r in rows:
            c = r.pop(column, None)
            if c is not None:
                for j, v in through[column].items():
                    r[j] = r.get(j, sp.Integer(0)) + c * v
    jacobians = []
    start = 0
    for arg in prog.inputs:
        idx = range(start, start + len(arg))
        jacobians.append([[r.get(j, sp.Integer(0)) for j in idx] for r in rows])
        start += len(arg)
    return JacobianProgram(prog.inputs, bindings, prog.outputs, jacobians, list(prog.assumptions), len(prog.bindings))


class SpecError(ValueError):
    """A malformed spec entry; the message names the entry (``op``: its name, or the
    :class:`Op`) and, for an entry of a user's spec module, its file and line first."""

    def __init__(self, op, what):
        name = op.name if isinstance(op, Op) else op
        where = op.where if isinstance(op, Op) else None
        super().__init__(f"{where + ': ' if where else ''}spec entry {name!r}: {what}")


# quatspec's own entries (spec.OPS), in catalog order.  A user's spec module never adds to
# it: its entries go to a registry of their own (see _registry_for), so that they reach
# neither quatspec's generated output nor its vectors.
REGISTRY: dict[str, Op] = {}
# the registries of user spec modules by module name (entries of a module imported as a
# plain Python module); spec.user.load() collects a module's entries through _LOADING
USER_REGISTRIES: dict[str, dict[str, Op]] = {}
_LOADING: list = []  # (group, origin file, registry) of the user modules being loaded


def is_own_module(module_name: str) -> bool:
    """True for the modules of quatspec's spec package (whose entries are spec.OPS)."""
    return module_name == __package__ or module_name.startswith(__package__ + ".")


def _registry_for(fn):
    """(registry, group, origin file) for an entry defined by function ``fn``."""
    if is_own_module(fn.__module__):
        return REGISTRY, fn.__module__.rsplit(".", 1)[-1], None
    origin = fn.__code__.co_filename
    if _LOADING and _LOADING[-1][1] == origin:
        group, _, registry = _LOADING[-1]
        return registry, group, origin
    group = fn.__module__.rsplit(".", 1)[-1]
    return USER_REGISTRIES.setdefault(fn.__module__, {}), group, origin


_REQUIRED = object()  # eq and singular: required of quatspec's own entries, optional for users'
UNSTATED = "not stated"  # the singular behaviour of a user entry that does not state it


FINITE_DOMAIN_KEYS = ("values", "jacobians")
# The kinds of output an entry's ``represents`` may state (the same words in
# conformance/vectors.schema.json), with the shape each needs and, in words, the answers
# its contract makes equivalent:
REPRESENTS_KINDS = {
    # a unit quaternion whose sign is a convention of the entry: q and -q are the same
    # rotation, quatspec picks one by a documented rule (w >= 0, or the literal formula);
    # where the rule ties (w = 0) either sign is right
    "rotation": (4,),
    # a quaternion that is unit whenever the quaternion inputs are unit, its sign fixed by
    # the inputs (multiply, slerp, integrate_*): -q is another answer
    "unit-quaternion": (4,),
    # the (axis, angle) pair, both outputs in that order: (axis, angle) ~ (-axis, -angle) ~
    # (axis, angle + 2 k pi); quatspec keeps the angle in [0, pi] (at pi either axis)
    "axis-angle": None,
    # a rotation vector whose norm the entry keeps within [0, pi]: r ~ r - 2 pi r/|r|, and at
    # |r| = pi, r ~ -r
    "rotvec": (3,),
    # the three angles of an Euler sequence, in the entry's ranges (a0, a2 in (-pi, pi], a1
    # in [-pi/2, pi/2] or [0, pi]); at gimbal lock only a0 + a2 or a0 - a2 is defined and
    # quatspec sets a2 = 0
    "euler": (3,),
}
DERIVATIVE_SCOPES = ("ad", "second")


def op(
    *,
    doc=None,
    eq=_REQUIRED,
    inputs,
    outputs,
    tol,
    singular=_REQUIRED,
    error_scale=None,
    conditioning=None,
    near_singular=None,
    discontinuous=None,
    rounding_decided=None,
    finite_domain=None,
    derivative_overflow=None,
    name=None,
    formula=None,
    input_roles=None,
    tangent_jacobians=False,
    tangent_form=None,
    layout_fixed=False,
    represents=None,
    euler_sequence=None,
    relabeling=None,
):
    """Register a spec entry.

    ``doc``: one line: ordering, unit-norm assumption, off-sphere and small-angle behaviour.
    ``eq``: the seed equation number (or None for entries beyond the seed).
    ``inputs``/``outputs``: ``{"name": shape}`` in order.  ``tol``: tolerance in eps.
    ``singular``: how the entry behaves at its singular points.
    ``eq`` and ``singular`` are required of quatspec's own entries (spec/) and optional for
    the entries of a user's spec module (spec.user), which register in a registry of their
    own, never in spec.OPS.
    ``error_scale``: optional function of the input symbols giving the scale that errors
    are measured against (default: the largest output component).
    ``name``: the entry's name when the function's own name would shadow a helper.

    Facts about the entry's numerics that the conformance cases, the fuzz harness and the
    tests read (each optional; None = nothing to declare):

    ``conditioning``: function of the input symbols (like ``error_scale``) giving the
    entry's relative condition number: how many eps the result moves when an input, or an
    intermediate every implementation must form, is off by one eps (e.g. |t log q| for
    q^t, whose factor |q|^t = exp(t ln|q|)).  No implementation can be more accurate than
    that, so the conformance vectors keep only cases where it is at most half the
    tolerance; where it is not finite (NaN, inf or zero inputs) the result is an IEEE
    special, not a rounded value, and the case stays.
    ``near_singular``: predicate on the float inputs ({name: float or flat list}) true
    within a small distance of the singular set, where the Jacobian grows without bound and
    is known only to about eps times its size: values are checked there, the Jacobian is
    not (cases tagged "near-singular").
    ``discontinuous``: predicate on the float inputs true exactly on a set where the value
    jumps (a branch decided by an exact equality): there any evaluation that rounds
    differently from the spec's program lands on the other side; tests that evaluate the
    entry by another route (e.g. CasADi's graph) leave these inputs out.
    ``rounding_decided``: predicate ``(inputs, eps)`` true where, at a precision of that
    eps, rounding decides which side of a jump the value lands on (a sign that cancels to
    within a few eps, not exactly zero): the vector set of that precision reports the case
    out of range.  ``near_singular`` predicates may take ``eps`` too (default: double's).
    ``finite_domain``: where every result is finite for finite, moderate inputs (each
    component 0 or of magnitude in [1e-100, 1e100]): ``{"values": names, "jacobians":
    names}``, each a tuple of input names that must not be all zero (``()``: everywhere);
    a missing key claims nothing.  The fuzz harness checks these claims.
    ``derivative_overflow``: where derivatives formed from the entry's *expression* exceed
    the double range although its derived Jacobian does not: ``{"ad": predicate}`` for
    automatic differentiation of the value expression, ``{"second": predicate}`` for second
    derivatives (Hessians); predicates on the float inputs as for ``near_singular``.
    ``formula``: LaTeX of what the entry computes, in the notation of docs/math.md, for the
    reference pages (the program itself is written for accuracy, not for reading).
    ``input_roles``: ``{input name: role name}`` for an argument whose conformance values
    are not the ones its shape and name give (conformance.inputs.NAMED_ROLES), e.g. the
    quaternion of to_euler, which also needs the gimbal locks of its sequence.
    ``tangent_jacobians``: the entry also has ``<op>_with_tangent_jacobians``, for unit
    quaternion inputs, with Jacobians in the tangent space (:meth:`Op.tangent_program`).
    ``tangent_form``: the values and tangent Jacobians of ``<op>_with_tangent_jacobians``
    stated in closed form (the Lie-group identities, e.g. d to_rotvec(q (x) Exp(d))/dd =
    J_r^-1(r)): a function of the input symbols, written in this vocabulary (let, where,
    guard, assume, ...), returning the entry's outputs followed by one Jacobian per input
    (Matrices of the shapes :func:`spec.tangent_program.tangent_shapes` gives), valid for
    every finite unit-quaternion input of the ordinary range, the identity and tiny angles
    included.  It is the ordinary build of the tangent function (constants from
    ``current_build().fmt``); the full-range fallback stays the derived one.  Never trusted:
    generation compares it with the derived tangent program at 60 digits
    (generator.validate) and fails naming the entry where they differ.
    ``layout_fixed``: the entry's (4,) arguments are stored in the order its name says
    (to_xyzw, from_xyzw), so its Python functions take no ``scalar_first`` option.
    ``represents``: ``{output name: kind}``, what an output is, so that a checker compares
    the answers the entry's contract makes equivalent as equal (:data:`REPRESENTS_KINDS`):
    "rotation" (a unit quaternion whose sign is the entry's convention: q ~ -q, e.g.
    from_matrix's w >= 0), "unit-quaternion" (unit for unit quaternion inputs, its sign fixed
    by them), "axis-angle" (both outputs of an (axis, angle) pair), "rotvec" (a rotation
    vector with |r| <= pi), "euler" (three Euler angles).  State it only where it holds for
    every unit input.  The conformance vectors carry it; the generator ignores it.
    ``relabeling``: the entry is another, earlier entry with its components relabeled
    (:class:`spec.relabeling.Relabeling`, whose ``register`` passes it): the decorated
    function is its ``build``.
    """

    def deco(fn):
        registry, group, origin = _registry_for(fn)
        own = registry is REGISTRY
        entry = Op(
            name=name or fn.__name__,
            doc=doc,
            eq=None if eq is _REQUIRED else eq,
            inputs=tuple(Arg(n, tuple(s)) for n, s in inputs.items()),
            outputs=tuple(Arg(n, tuple(s)) for n, s in outputs.items()),
            tolerance_eps=tol,
            singular=UNSTATED if singular is _REQUIRED and not own else singular,
            build=fn,
            group=group,
            error_scale=error_scale,
            conditioning=conditioning,
            near_singular=near_singular,
            discontinuous=discontinuous,
            rounding_decided=rounding_decided,
            finite_domain=finite_domain,
            derivative_overflow=derivative_overflow,
            formula=formula,
            input_roles=input_roles,
            tangent_jacobians=tangent_jacobians,
            tangent_form=tangent_form,
            layout_fixed=layout_fixed,
            represents=dict(represents) if represents is not None else None,
            euler_sequence=tuple(euler_sequence) if euler_sequence is not None else None,
            relabeling=relabeling,
            origin=origin,
            line=fn.__code__.co_firstlineno if origin else None,
        )
        if own:
            for what, given in (("eq", eq), ("singular", singular)):
                if given is _REQUIRED:
                    raise SpecError(entry, f"{what}= is required of quatspec's own entries")
        for what, text in (("doc", doc), ("singular", entry.singular)):
            if not isinstance(text, str) or not text.strip() or "\n" in text.strip():
                raise SpecError(entry, f"{what} must be one non-empty line")
        names = {a.name for a in entry.inputs}
        for arg in entry.inputs + entry.outputs:
            if not arg.name.isidentifier() or not all(isinstance(d, int) and d > 0 for d in arg.shape):
                raise SpecError(entry, f"argument {arg.name!r}: a name and a shape of positive sizes, got {arg.shape}")
        for key, args in (finite_domain or {}).items():
            if key not in FINITE_DOMAIN_KEYS or not set(args) <= names:
                raise SpecError(entry, f"finite_domain[{key!r}] = {args!r}: keys {FINITE_DOMAIN_KEYS}, input names")
        if not set(derivative_overflow or {}) <= set(DERIVATIVE_SCOPES):
            raise SpecError(entry, f"derivative_overflow scopes must be among {DERIVATIVE_SCOPES}")
        if not set(input_roles or {}) <= names:
            raise SpecError(entry, f"input_roles {input_roles!r}: keys must be input names")
        if represents is not None:
            _check_represents(entry, represents)
        if tangent_form is not None and not tangent_jacobians:
            raise SpecError(entry, "tangent_form= states <op>_with_tangent_jacobians: it needs tangent_jacobians=True")
        if entry.name in registry:
            raise SpecError(entry, "defined twice")
        registry[entry.name] = entry
        return fn

    return deco


def _check_represents(entry, represents):
    """``represents`` names outputs, each with a kind of REPRESENTS_KINDS and its shape; an
    "axis-angle" pair is a (3,) axis followed by a scalar angle."""
    shapes = {a.name: a.shape for a in entry.outputs}
    if not isinstance(represents, dict) or not set(represents) <= set(shapes):
        raise SpecError(entry, f"represents {represents!r}: {{output name: kind}}")
    for name, kind in represents.items():
        if kind not in REPRESENTS_KINDS:
            raise SpecError(entry, f"represents[{name!r}] = {kind!r}: one of {', '.join(REPRESENTS_KINDS)}")
        want = REPRESENTS_KINDS[kind]
        if want is not None and shapes[name] != want:
            raise SpecError(entry, f"represents[{name!r}] = {kind!r} needs shape {want}, the output has {shapes[name]}")
    pair = [n for n in shapes if represents.get(n) == "axis-angle"]
    if pair and [shapes[n] for n in pair] != [(3,), ()]:
        raise SpecError(entry, f"represents: 'axis-angle' is an axis (3,) then an angle (), got {pair}")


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
