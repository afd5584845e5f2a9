"""Printing helpers shared by every target: exact constants, one naming scheme, the common
printer mixin (the arithmetic every target prints the same way), the flat form of the
lowered functions for targets without branches, and templates."""

from __future__ import annotations

import hashlib
import math
from fractions import Fraction
from pathlib import Path

import numpy as np
import sympy as sp

from spec.derivation import quotient
from spec.vocabulary import FLOAT32, FLOAT64, let_name

from .evaluation_order import term_order
from .ir import Function, alias, memo, walk
from .schedule import Branch, RangeCheck, Stmt


def _exact(value) -> Fraction:
    return Fraction(int(value.p), int(value.q)) if isinstance(value, sp.Rational) else Fraction(str(sp.N(value, 60)))


def literal(value, scalar="float64") -> str:
    """The correctly rounded ``scalar`` of an exact constant, printed so it round-trips."""
    exact = _exact(value)
    # round the exact value once, to the target's format (never through a double first)
    f = float(exact) if scalar == "float64" else _round_to_float32(exact)
    if not math.isfinite(f):  # a constant the format cannot hold: a spec constant not derived from it
        raise ValueError(f"constant {value} is beyond the range of {scalar}")
    text = repr(f) if scalar == "float64" else _float32_text(f)
    if scalar == "float64":
        return text if ("." in text or "e" in text or "n" in text) else text + ".0"
    return text


def _round_to_float32(x: Fraction) -> float:
    """Round-to-nearest-even of the exact rational x to float32 (not through a double)."""
    import math

    if x == 0:
        return 0.0
    sign = -1.0 if x < 0 else 1.0
    x = abs(x)
    e = math.floor(math.log2(x.numerator) - math.log2(x.denominator))
    while Fraction(2) ** e > x:
        e -= 1
    while Fraction(2) ** (e + 1) <= x:
        e += 1
    e = max(e, -126)
    ulp = Fraction(2) ** (e - 23)
    q, r = divmod(x, ulp)
    if r * 2 > ulp or (r * 2 == ulp and q % 2 == 1):
        q += 1
    if q * ulp > (2 - Fraction(1, 2**23)) * Fraction(2) ** 127:
        return sign * math.inf
    return sign * float(q * ulp)


def _float32_text(f: float) -> str:
    """Shortest decimal that reads back as the float32 ``f``, with the C ``f`` suffix."""
    for digits in range(1, 18):
        text = f"{f:.{digits}g}"
        with np.errstate(over="ignore"):  # a short decimal may round above float max
            back = float(np.float32(text))
        if back == f:
            break
    if "e" in text and abs(f) < 2**24 and f == int(f):  # an integer: 40.0f, not 4e+01f
        text = str(int(f))
    if "." not in text and "e" not in text and "n" not in text:
        text += ".0"
    return text + "f"


# the largest finite number of each format: spec.vocabulary.not_nan tests x <= max or x >= -max
FORMAT_MAX = {"float64": FLOAT64.max_value, "float32": FLOAT32.max_value}


def power_of_two(value) -> int | None:
    """k where the exact constant ``value`` is 2^k, else None."""
    x = abs(_exact(value))
    n, d = x.numerator, x.denominator
    if n & (n - 1) == 0 and d == 1:
        return n.bit_length() - 1
    if n == 1 and d & (d - 1) == 0:
        return 1 - d.bit_length()
    return None


def _bound(r, m):
    """(x, 1) where the relation ``r`` is x <= m, (x, -1) where it is x >= -m, else None."""
    if not isinstance(r, (sp.LessThan, sp.GreaterThan)):
        return None
    lo, hi = (r.lhs, r.rhs) if isinstance(r, sp.LessThan) else (r.rhs, r.lhs)
    if hi == m and not lo.is_Number:
        return lo, 1
    if lo == -m and not hi.is_Number:
        return hi, -1
    return None


def not_nan_tests(terms, scalar) -> list:
    """The disjunction of ``terms`` with each pair x <= max, x >= -max (spec.vocabulary.not_nan:
    true unless x is NaN) as one ("not nan", x), where the first of the two stood."""
    m = FORMAT_MAX[scalar]
    bounds = [_bound(t, m) for t in terms]
    sides: dict = {}
    for b in bounds:
        if b is not None:
            sides.setdefault(b[0], set()).add(b[1])
    out, done = [], set()
    for t, b in zip(terms, bounds):
        if b is None or len(sides[b[0]]) < 2:
            out.append(t)
        elif b[0] not in done:
            done.add(b[0])
            out.append(("not nan", b[0]))
    return out


def doc_lines(op):
    """The text every target puts in front of an operation (same words everywhere)."""
    ins = ", ".join(f"{a.name}{list(a.shape) if a.shape else ''}" for a in op.inputs)
    outs = ", ".join(f"{a.name}{list(a.shape) if a.shape else ''}" for a in op.outputs)
    if op.origin is None:  # quatspec's own entry
        where = f"spec/{op.group}.py), " + (f"docs/math.md eq. {op.eq}" if op.eq else "beyond docs/math.md")
    else:  # a user's (its file by name only: the text does not depend on where it lies)
        where = Path(op.origin).name + ")" + (f", docs/math.md eq. {op.eq}" if op.eq else "")
    return [
        op.doc,
        f"Spec entry `{op.name}` ({where}; inputs {ins} -> outputs {outs}.",
        f"Singular points: {op.singular}.",
        f"Tolerance: {op.tolerance_eps:g} eps normwise against the spec at 60 digits.",
    ]


def fingerprint(functions) -> str:
    """A digest of every lowered function: the C batch library and the NumPy package that
    loads it carry it, so a library built from another spec is never used."""
    h = hashlib.sha256()
    for f in functions:
        h.update(memo(f, ("fingerprint",), lambda f=f: _fingerprint_text(f)))
    return h.hexdigest()[:16]


def _fingerprint_text(f) -> bytes:
    parts = [f.name]
    for it in walk(f.body + (f.value_body or [])):
        if isinstance(it, Stmt):
            parts.append(f"{it.sym}={it.expr};")
        else:
            # a label of its own, not the class name: renaming a class changes no program
            parts.append(f"{'Branch' if isinstance(it, Branch) else 'Check'}({it.cond});")
    parts += [str(f.stores), str(f.jacobian_stores)]
    return "".join(parts).encode()


def is_copy(it) -> bool:
    """Whether ``it`` declares a name for the value of another (``a = b``).  The lowering
    keeps such a statement where its name sets the order of a sum's terms (ir.alias, and
    schedule.tidy); it is never printed: every read of its name prints the other's
    (:func:`copies`, ``TargetPrinter.same``)."""
    return isinstance(it, Stmt) and it.declare and isinstance(it.expr, sp.Symbol)


def _declared(items):
    """(name, expression) of each declaration of ``items``: statements and branches (walked),
    or the flat form's ("let", sym, expr) triples; each name is declared once."""
    for it in items:
        if isinstance(it, tuple):
            if it[0] == "let":
                yield it[1], it[2]
        elif isinstance(it, Stmt) and it.declare:
            yield it.sym, it.expr


def copies(items) -> dict:
    """copy -> the name it copies (through chains of copies), for the copies of ``items``
    (as :func:`_declared`)."""
    out: dict = {}
    for sym, e in _declared(items):
        if isinstance(e, sp.Symbol):
            out[sym] = out.get(e, e)
    return out


def negations(items) -> dict:
    """truth value -> its definition, for those of ``items`` (as :func:`_declared`) defined as
    a negation: "not t" with t = not b prints as b (TargetPrinter._negated)."""
    return {sym: e for sym, e in _declared(items) if isinstance(e, sp.Not)}


def temporary(sym, n: int) -> str:
    """The printed name of the ``n``-th temporary: ``t<n>``, and the name of the spec's let it
    is where it has one (``t12_half_angle``: spec.vocabulary.let_name)."""
    name = let_name(sym)
    return f"t{n}_{name}" if name else f"t{n}"


def names(function: Function) -> dict:
    """One naming scheme for a function's temporaries: t0, t1, ... in order of definition,
    with the spec's let names (:func:`temporary`; inputs keep their spec names, q_0 ...); a
    copy has none of its own (:func:`copies`)."""
    table: dict = {}
    for it in walk((function.value_body or []) + function.body):
        if isinstance(it, Branch):
            for s in it.selects:
                table.setdefault(s.sym, temporary(s.sym, len(table)))
        elif isinstance(it, Stmt) and not is_copy(it):
            table.setdefault(it.sym, temporary(it.sym, len(table)))
    return table


class TargetPrinter:
    """What every target's printer does the same way (mixed in before the SymPy printer).

    Exact constants, the function's temporaries by :func:`names`, small integer powers as
    products, negative powers as successive quotients (see :func:`quotient`), Norm as nested
    hypot, log1p and plain relations.  A target sets the function names below and prints its
    own select (Piecewise) and logic.  Sums and products are printed by SymPy's code printer
    in its canonical order, so every target associates them the same way.
    """

    SQRT = "sqrt"
    POW = "pow"
    HYPOT = "hypot"
    LOG1P = "log1p"
    FABS = "fabs"
    SCALAR = "float64"
    MAX: str | None = None  # the format's largest finite number by name (None: as a decimal literal)
    NOT_NAN = IS_NAN = "{}"  # "x is not NaN", "x is NaN" with x printed in place of {}
    table: dict = {}
    same: dict = {}  # copy -> what it copies (copies()): a copy prints as the name it copies
    defs: dict = {}  # truth value -> its definition, where that is a negation (negations())

    def _print_Symbol(self, e):
        e = self.same.get(e, e)
        return self.table.get(e, e.name)

    def _print_Rational(self, e):
        return self._constant(e)

    _print_Integer = _print_Float = _print_Rational

    def _print_Pi(self, e):
        return literal(sp.pi, self.SCALAR)

    def _constant(self, e) -> str:
        """literal(), except that a constant a decimal can only give in exponent form says
        what it is: the format's largest number (MAX), or a power of two (_power_of_two:
        2^256 is the spec's rescaling bound, 1.157920892373162e+77 does not say so)."""
        text = literal(e, self.SCALAR)
        if "e" not in text:
            return text
        sign = "-" if e < 0 else ""
        if self.MAX and abs(_exact(e)) == FORMAT_MAX[self.SCALAR]:
            return sign + self.MAX
        k = power_of_two(e)
        return text if k is None else sign + self._power_of_two(k)

    def _power_of_two(self, k: int) -> str:
        """2^k (Python's spelling: 2.0**k is exact and folded when the code is compiled)."""
        return f"2.0**{k}"

    def _print_Or(self, e):
        parts = [
            self.NOT_NAN.format(self._print(t[1])) if isinstance(t, tuple) else self._print(t)
            for t in not_nan_tests(e.args, self.SCALAR)
        ]
        return parts[0] if len(parts) == 1 else self._or(parts)

    def _or(self, parts: list) -> str:
        """The disjunction of the printed ``parts`` (each target's own)."""
        raise NotImplementedError

    def _negated(self, x):
        """What the name ``x`` is the negation of, or None."""
        d = self.defs.get(self.same.get(x, x))
        return None if d is None else d.args[0]

    def _print_Not(self, e):
        (x,) = e.args
        if isinstance(self._negated(x), sp.Symbol):  # not t, t = not b: b
            return self._print(self._negated(x))
        if isinstance(x, sp.Or):
            tests = not_nan_tests(x.args, self.SCALAR)
            if len(tests) == 1 and isinstance(tests[0], tuple):
                return self.IS_NAN.format(self._print(tests[0][1]))
        return self._not(self._print(x))

    def _not(self, text: str) -> str:
        """The negation of the printed ``text`` (each target's own)."""
        raise NotImplementedError

    def _print_Pow(self, e, rational=False):
        base, ex = e.args
        b = self.parenthesize(base, 100)  # always parenthesize compound bases
        if ex == sp.Rational(1, 2):
            return f"{self.SQRT}({self._print(base)})"
        if ex == -sp.Rational(1, 2):
            return f"({self._print(sp.Integer(1))}/{self.SQRT}({self._print(base)}))"
        if ex.is_Integer and 1 <= ex <= 4:
            return "(" + "*".join([b] * int(ex)) + ")"
        if ex.is_Integer and -4 <= ex <= -1:
            # 1/b/b, as quotient() prints a/b^2 (a/b/b): a factor known to be 1 inside a
            # branch arm (an indicator of the flat form, decided there) then leaves the
            # rounding as it was, so a target that branches and one that selects agree
            return f"({self._print(sp.Integer(1))}" + "".join(f"/{b}" for _ in range(int(-ex))) + ")"
        return f"{self.POW}({self._print(base)}, {self._print(ex)})"

    def _as_ordered_terms(self, expr, order=None):
        """:func:`term_order` (every target prints the same order, so they all associate
        the same way)."""
        if not expr.is_Add or order not in (None, self.order):
            return super()._as_ordered_terms(expr, order=order)
        return term_order(expr)

    def _print_Mul(self, e):
        if not e.free_symbols:  # a constant such as pi/2: its correctly rounded value
            return self._constant(e)
        split = quotient(e)
        if split is None:
            return super()._print_Mul(e)
        num, dens = split
        return "(" + self.parenthesize(num, 50) + "".join("/" + self.parenthesize(d, 100) for d in dens) + ")"

    def _print_Norm(self, e):
        a = [self._print(x) for x in e.args]
        h = self.HYPOT
        if len(a) == 2:
            return f"{h}({a[0]}, {a[1]})"
        if len(a) == 3:
            return f"{h}({h}({a[0]}, {a[1]}), {a[2]})"
        return f"{h}({h}({a[0]}, {a[1]}), {h}({a[2]}, {a[3]}))"

    def _print_log1p(self, e):
        return f"{self.LOG1P}({self._print(e.args[0])})"

    def _print_Relational(self, e):
        return f"({self._print(e.lhs)} {e.rel_op} {self._print(e.rhs)})"

    def _print_Abs(self, e):
        return f"{self.FABS}({self._print(e.args[0])})"

    def definitions(self) -> list:
        """Statements that what was printed since the last call reads and that no statement
        of the function defines (none here; the CasADi printer's shared negations):
        :func:`flat_lines` places them before the line that asked for them."""
        return []


LICENSE_ID = "MIT"  # the project's license (LICENSE, pyproject.toml); every generated file says so
_COMMENT = {"c": ("/* ", " */"), "#": ("# ", ""), "html": ("<!-- ", " -->")}


def license_line(style: str) -> str:
    """The SPDX line that opens every generated file, in the file's comment syntax:
    ``"c"`` (C), ``"#"`` (Python, Make) or ``"html"`` (Markdown).  Templates call it as their
    first line, ``{{ license_line("c") }}``, so the license is stated in one place."""
    start, end = _COMMENT[style]
    return f"{start}SPDX-License-Identifier: {LICENSE_ID}{end}"


def template_env(target_dir):
    """The Jinja2 environment of a target folder's ``templates/`` (with :func:`license_line`)."""
    from pathlib import Path

    import jinja2

    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(Path(target_dir) / "templates"),
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.globals["license_line"] = license_line
    return env


def runtime_files(target_dir, out_dir) -> dict:
    """A target folder's hand-written runtime modules (``runtime/*.py``, ordinary linted
    Python), copied verbatim into ``generated/<out_dir>/`` under a one-line header."""
    from pathlib import Path

    folder = Path(target_dir) / "runtime"
    source = folder.resolve().relative_to(Path(__file__).resolve().parent.parent)
    files = {}
    for path in sorted(folder.glob("*.py")):
        if path.name == "__init__.py":
            continue
        header = license_line("#") + "\n"
        header += f"# GENERATED by quatspec's generator, a copy of {source.as_posix()}/{path.name}; DO NOT EDIT.\n"
        files[f"{out_dir}/{path.name}"] = header + path.read_text()
    return files


def by_group(ops) -> dict:
    """Spec entries by spec module (group), in catalog order."""
    groups: dict = {}
    for op in ops:
        groups.setdefault(op.group, []).append(op)
    return groups


# ------------------------------------------------------------- the flat form (no branches)
def flatten(items, path=sp.true):
    """The items as flat assignments for targets that evaluate every arm (NumPy, CasADi):
    [("let", sym, expr) | ("check", path, cond) | ("note", None, why)].  A branch's arms are emitted one after the
    other, each select variable assigned per arm under a fresh name and then merged with a
    select on the branch condition; a check inside an arm applies where ``path`` (the
    conjunction of the enclosing conditions) holds."""
    out: list = []
    _flatten(items, path, out, {}, iter(range(10**9)))
    return out


def _flatten(items, path, out, renamed, fresh):
    for it in items:
        if isinstance(it, Branch):
            cond = sp.sympify(it.cond).xreplace(renamed)
            if it.note:
                out.append(("note", None, it.note))
            arms = []
            for side, body in ((True, it.then), (False, it.other)):
                inner = dict(renamed)
                for s in it.selects:
                    inner[s.sym] = alias(s.sym, f"arm{next(fresh)}")
                _flatten(body, sp.And(path, cond if side else sp.Not(cond)), out, inner, fresh)
                arms.append(inner)
            for s in it.selects:
                a, b = arms[0][s.sym], arms[1][s.sym]
                out.append(("let", renamed.get(s.sym, s.sym), sp.Piecewise((a, cond), (b, True))))
        elif isinstance(it, RangeCheck):
            out.append(("check", path, sp.sympify(it.cond).xreplace(renamed)))
        else:
            target = renamed.get(it.sym, it.sym) if not it.declare else it.sym
            out.append(("let", target, sp.sympify(it.expr).xreplace(renamed)))
    return out


def flat_names(flat, inputs) -> dict:
    """t0, t1, ... for the flat form's assignments, in order, with the spec's let names
    (:func:`temporary`; none for a copy: copies())."""
    table: dict = {}
    for kind, sym, e in flat:
        if kind == "let" and sym not in table and not isinstance(e, sp.Symbol):
            table[sym] = temporary(sym, len(table))
    return table


def flat_lines(f, printer, element, check_name="ok"):
    """Python statements of ``f``'s flat form: the used components of each array input
    unpacked as ``name = <element(arg name, index text)>``, every assignment, and the
    conjunction of its checks (where each applies) as ``check_name`` (True if none)."""
    flat = flatten(f.every_arm_body)  # every arm is evaluated: keep every guard
    printer.table = flat_names(flat, f.inputs)
    printer.same, printer.defs = copies(flat), negations(flat)
    used = f.used_inputs()
    lines = []
    for a, syms in f.inputs:
        if a.shape == ():
            printer.table[syms[0]] = a.name
            continue
        for i, s in enumerate(syms):
            if s in used:
                printer.table[s] = s.name
                idx = str(i) if len(a.shape) == 1 else f"{i // a.shape[1]}, {i % a.shape[1]}"
                lines.append(f"{s.name} = {element(a.name, idx)}")
    conds = []
    for kind, x, e in flat:
        if kind == "let":
            if x in printer.same:  # a copy: its reads print what it copies
                continue
            text = printer.doprint(e)
            lines += printer.definitions()
            lines.append(f"{printer.table[x]} = {text}")
        elif kind == "note":
            lines.append(f"# {e}")
        else:  # where the path to it holds, the check must
            conds.append(sp.Or(sp.Not(x), e) if x is not sp.true else e)
    if conds:
        text = printer.doprint(sp.And(*conds))
        lines += printer.definitions()
        lines.append(f"{check_name} = {text}")
    return lines, conds != []


def flat_results(f, printer, dims=lambda shape: shape):
    """(name, dims, printed flat items) of every output, then every d_<arg>."""
    out = []
    for r in f.results:
        if r.group is None:
            items = [printer.doprint(e) for name, _, e in f.stores if name == r.name]
        else:
            items = [printer.doprint(e) for name, g, ents in f.jacobian_stores if name == r.name for e in ents]
        out.append((r.name, dims(r.shape), items))
    return out


SCALAR_LAST = (1, 2, 3, 0)  # (w, x, y, z)[SCALAR_LAST] = (x, y, z, w)


def scalar_last_layout(f) -> list | None:
    """For ``scalar_first=False``: per result of ``f``, the permutations of its last two
    axes (None: kept) that put its quaternions in (x, y, z, w) order: a quaternion output's
    components, an ambient Jacobian's rows of a quaternion output and columns of a quaternion
    input (tangent-space rows and columns are not quaternion components); None for an entry
    whose arguments are in a fixed order (``layout_fixed``)."""
    op = f.op
    if op.layout_fixed:
        return None
    rows: list = []
    for a in op.outputs:
        idx = list(range(len(rows), len(rows) + a.size))
        rows += [idx[i] for i in SCALAR_LAST] if a.shape == (4,) else idx
    row_perm = tuple(rows) if rows != sorted(rows) else None
    out: list = []
    for r in f.results:
        if r.group is None:
            out.append((None, SCALAR_LAST if r.shape == (4,) else None))
        elif f.kind == "tangent":
            out.append((None, None))
        else:
            out.append((row_perm, SCALAR_LAST if op.inputs[r.group].shape == (4,) else None))
    return out
