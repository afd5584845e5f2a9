"""The registry: spec entries (:class:`Op`), the :func:`op` decorator that declares them,
and where they go, quatspec's catalog (:data:`REGISTRY`, spec.OPS) or a user module's own.

An :class:`Op` holds what an entry declares (doc, shapes, tolerance, facts about its
numerics) and its function; it builds its programs with spec.vocabulary's builder and
derives their Jacobians with spec.derivation and spec.tangent_program, caching each per
build.  The catalog's order is the order of spec.GROUPS (:func:`arrange`), not the order
in which Python happens to import the group modules.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from dataclasses import dataclass, field

import sympy as sp

from .derivation import JacobianProgram, Program, differentiate
from .errors import SpecError, line_in
from .tangent_program import stated_program, tangent_program
from .vocabulary import DEFAULT_BUILD, Build, Builder, active_builder, building, inputs_in_range, let

# the shapes of an entry's arguments: a quaternion, a 3-vector, a scalar, a 3 x 3 matrix
Q = (4,)
V = (3,)
S = ()
M = (3, 3)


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
            builder = Builder(build)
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
                builder.assumptions[:0] = inputs_in_range(self.symbols(), build.fmt)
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
        with building(builder):
            try:
                return fn(*self.symbols())
            except SpecError:
                raise
            except Exception as exc:
                if self.origin is None:
                    raise
                raise SpecError(self, f"{failed}: {_user_frame(exc, self.origin)}") from exc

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
        """Values and every d_<arg>, derived symbolically by the forward-mode chain rule
        (:func:`spec.derivation.differentiate`)."""
        key = ("jac", build)
        if key not in self._cache:
            self._cache[key] = differentiate(self.program(build))
        return self._cache[key]

    def tangent_program(self, build: Build = DEFAULT_BUILD, derived: bool = False):
        """Values and the tangent-space Jacobians for unit-quaternion inputs (right
        perturbations, spec.tangent_program): for the ordinary build of an entry with a
        ``tangent_form``, the stated form (:func:`spec.tangent_program.stated_program`);
        otherwise, or with ``derived``, derived from :meth:`jacobian_program`."""
        stated = self.tangent_form is not None and build.range == "ordinary" and not derived
        key = ("tangent", build, stated)
        if key not in self._cache:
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
        builder = active_builder()
        before = len(builder.assumptions) if builder else 0
        res = self.build(*values)
        if builder is not None and len(builder.assumptions) > before:
            # as in program(): the entry's ordinary program holds only for finite arguments
            # in range, here the caller's intermediate values
            fmt = builder.build.fmt
            builder.assumptions[before:before] = [c for c in inputs_in_range(values, fmt) if c is not sp.true]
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


def _user_frame(exc: BaseException, origin: str) -> str:
    """``exc`` as one line, with the line of the user's file it was raised from."""
    line = line_in(exc, origin)
    text = str(exc).splitlines()[0] if str(exc) else ""
    at = f" (line {line})" if line else ""
    return f"{type(exc).__name__}: {text}{at}"


# quatspec's own entries (spec.OPS), in catalog order.  A user's spec module never adds to
# it: its entries go to a registry of their own (see _registry_for), so that they reach
# neither quatspec's generated output nor its vectors.
REGISTRY: dict[str, Op] = {}
# the registries of user spec modules by module name (entries of a module imported as a
# plain Python module); spec.user.load() collects a module's entries through loading()
USER_REGISTRIES: dict[str, dict[str, Op]] = {}
_LOADING: list = []  # (group, origin file, registry) of the user modules being loaded


@contextlib.contextmanager
def loading(group: str, origin: str, registry: dict):
    """While the block runs the user's spec file ``origin``, the entries its functions
    define register in ``registry`` under ``group`` (spec.user.load), not in a registry
    of their module name."""
    _LOADING.append((group, origin, registry))
    try:
        yield registry
    finally:
        _LOADING.pop()


def arrange(groups) -> None:
    """Put :data:`REGISTRY` in catalog order: the groups in the order of ``groups`` (spec.GROUPS),
    each group's entries in the order its module defines them.  Entries register as their
    modules are imported, and one group's module importing another's would register that
    one first: the catalog follows the list, whatever the imports do.  An entry of a group
    the list does not name is an error (its module would otherwise be imported by chance)."""
    index = {group: i for i, group in enumerate(groups)}
    for entry in REGISTRY.values():
        if entry.group not in index:
            raise SpecError(entry, f"its group {entry.group!r} (spec/{entry.group}.py) is not in spec.GROUPS")
    ordered = sorted(REGISTRY.values(), key=lambda entry: index[entry.group])  # stable: file order kept
    REGISTRY.clear()
    REGISTRY.update((entry.name, entry) for entry in ordered)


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
