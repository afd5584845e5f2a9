"""Two-lane rendering of a straight-line C function (GCC/Clang vector extensions).

Eigen computes a quaternion product in SSE2 packets: two components per instruction.  The
generated scalar code cannot match that instruction count (16 products and 12 sums, each
one instruction plus register copies), so a straight-line double function is also printed
in two lanes, behind the ``QS__V2D`` feature test of quatspec.c (``<PREFIX>_V2D`` and
``<prefix>_v2d``... in a package of another prefix), with the scalar code as
the fallback.

The lanes compute exactly the scalar code's operations: the two outputs of a pair
(``out[2k]``, ``out[2k + 1]``) are parsed from the printed scalar text (the evaluation
order C gives it) into trees, and a vector operation is made only of two scalar operations
of the same kind whose operands pair up the same way, recursively.  The only rewrites are
ones IEEE 754 makes exact: a + b = b + a and a b = b a; x - y = x + (-y); -(x y) = (-x) y
and -(x + y) = (-x) + (-y) (rounding to nearest is symmetric), so a lane whose sum is a
difference multiplies its operand by -1.  Each lane therefore rounds as the scalar code
does, and both builds give the same bits, a NaN's sign and payload aside (x86 takes those
from whichever operand the compiler puts first; tests/test_c_vector.py compares them).

What pairs up is decided by an estimated instruction count: a pair is packed only where
that is cheaper than its two scalar outputs.  The spec's Hamilton product is grouped so
that its components pair up (spec.vocabulary.hamilton).
"""

from __future__ import annotations

import re
from functools import cache

_TOKEN = re.compile(
    r"\s*(?:(?P<num>\d+\.\d*(?:e[+-]?\d+)?|\d+e[+-]?\d+)|(?P<id>[A-Za-z_]\w*(?:\[\d+\])?)|(?P<op>[-+*/(),]))"
)
_INPUT = re.compile(r"^const double (\w+) = (\w+)\[(\d+)\];$")
_STMT = re.compile(r"^const double (\w+) = (.*);$")
_STORE = re.compile(r"^(\w+)\[(\d+)\] = (.*);$")


class Unsupported(Exception):
    """The function has a line this renderer does not pack: it keeps its scalar code."""


def _tokens(text):
    pos, out = 0, []
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m or m.end() == pos:
            if text[pos:].strip() == "":
                break
            raise Unsupported(text[pos:])
        pos = m.end()
        out.append(m.group("num") or m.group("id") or m.group("op"))
    return out


class _Parser:
    """C expressions of the printer's output: + - * / (left to right), unary minus,
    parentheses, calls; names of earlier statements stand for their trees."""

    def __init__(self, tokens, env, opaque):
        self.t, self.k, self.env, self.opaque = tokens, 0, env, opaque

    def peek(self):
        return self.t[self.k] if self.k < len(self.t) else None

    def take(self, want=None):
        tok = self.peek()
        if tok is None or (want is not None and tok != want):
            raise Unsupported(f"expected {want!r}")
        self.k += 1
        return tok

    def expr(self):
        node = self.term()
        while self.peek() in ("+", "-"):
            node = (self.take(), node, self.term())
        return node

    def term(self):
        node = self.unary()
        while self.peek() in ("*", "/"):
            node = (self.take(), node, self.unary())
        return node

    def unary(self):
        if self.peek() == "-":
            self.take()
            return ("neg", self.unary())
        return self.primary()

    def primary(self):
        tok = self.take()
        if tok == "(":
            node = self.expr()
            self.take(")")
            return node
        if re.match(r"\d", tok):
            return ("num", tok)
        if self.peek() == "(":  # a call: a scalar operation of its own
            self.take("(")
            args = [self.expr()]
            while self.peek() == ",":
                self.take(",")
                args.append(self.expr())
            self.take(")")
            return ("call", tok, *args)
        if tok in self.env:
            return self.env[tok]
        if self.opaque:  # a value the function computed before: a scalar at hand
            return ("var", tok)
        raise Unsupported(tok)


def _parse(text, env, opaque=False):
    p = _Parser(_tokens(text), env, opaque)
    node = p.expr()
    if p.peek() is not None:
        raise Unsupported(text)
    return node


# -- cost model: instructions, roughly (x86-64 SSE2 at -O2) --------------------------------
#
# An option is (vector, vector operations, scalar nodes it needs): the scalar nodes are a
# set, so a value shared by several lanes or outputs (a broadcast t, a scalar output that
# reads it too) is counted once.


def _scalar_nodes(node, seen):
    """Add the operation nodes and input loads of ``node`` to ``seen`` (shared ones once)."""
    if node[0] in ("num", "var") or node in seen:
        return
    seen.add(node)
    for child in node[1:]:
        if isinstance(child, tuple):
            _scalar_nodes(child, seen)


@cache
def _scalars(node) -> frozenset:
    seen: set = set()
    _scalar_nodes(node, seen)
    return frozenset(seen)


def _cost(option) -> int:
    vec, vectors, scalars = option
    return sum(v[0] != "const" for v in vectors) + len(scalars)


NONE: frozenset = frozenset()


def _option(vec, *parts, scalars=NONE):
    """An option for ``vec``: its vector nodes are its own and its operands'."""
    vectors = frozenset({vec}).union(*(p[1] for p in parts))
    return vec, vectors, scalars.union(*(p[2] for p in parts))


def _sign(option, signs):
    """``option`` with its lanes multiplied by ``signs`` (+-1 each; exact)."""
    if signs == (1, 1):
        return option
    if signs == (-1, -1):
        return _option(("vneg", option[0]), option)
    return _option(("vsign", option[0], signs), option)


@cache
def _pack(a, b):
    """The cheapest option whose vector's two lanes compute trees ``a`` and ``b`` exactly."""
    return min(_options(a, b, _pack), key=_cost)


@cache
def _deep(a, b):
    """The cheapest option that puts ``a`` and ``b`` together only where their operations
    differ (the deepest packing): dearer than :func:`_pack` on its own where its operands
    are shared with another pair's, which is when it pays."""
    options = _options(a, b, _deep)
    vector = [o for o in options if o[0][0] != "pair"]
    return min(vector or options, key=_cost)


def _options(a, b, pack) -> list:
    """The ways to compute trees ``a`` and ``b`` in two lanes, operands by ``pack``."""
    options = [_option(("pair", a, b), scalars=_scalars(a) | _scalars(b))]
    if a == b:
        options.append(_option(("bcast", a), scalars=_scalars(a)))
    if a[0] == "in" and b[0] == "in" and a[1] == b[1]:
        if b[2] == a[2] + 1:
            options.append(_option(("load", a[1], a[2])))
        elif a[2] == b[2] + 1:
            load = _option(("load", b[1], b[2]))
            options.append(_option(("swap", load[0]), load))
    if a[0] == "num" and b[0] == "num":
        options.append(_option(("const", a[1], b[1])))
    if a[0] == "neg" or b[0] == "neg":
        x, sx = (a[1], -1) if a[0] == "neg" else (a, 1)
        y, sy = (b[1], -1) if b[0] == "neg" else (b, 1)
        options.append(_sign(pack(x, y), (sx, sy)))
    if a[0] == b[0] and a[0] in ("*", "/"):
        pairings = [((a[1], b[1]), (a[2], b[2]))]
        if a[0] == "*":
            pairings.append(((a[1], b[2]), (a[2], b[1])))
        for (l0, l1), (r0, r1) in pairings:
            left, right = pack(l0, l1), pack(r0, r1)
            options.append(_option((a[0], left[0], right[0]), left, right))
    if a[0] in ("+", "-") and b[0] in ("+", "-"):
        sa = 1 if a[0] == "+" else -1
        sb = 1 if b[0] == "+" else -1
        # each sum as two signed terms; b's may pair up in either order (a + b = b + a)
        for (l1, s1), (r1, t1) in (((b[1], 1), (b[2], sb)), ((b[2], sb), (b[1], 1))):
            options.append(_sum(pack(a[1], l1), (1, s1), pack(a[2], r1), (sa, t1)))
    return options


def _sum(left, ls, right, rs):
    """ls*left + rs*right with the fewest sign operations."""
    neg = (-1, -1)
    if ls == (1, 1) and rs == neg:
        return _option(("-", left[0], right[0]), left, right)
    if ls == neg and rs == (1, 1):
        return _option(("-", right[0], left[0]), left, right)
    if ls == neg and rs == neg:
        return _sign(_sum(left, (1, 1), right, (1, 1)), neg)
    left, right = _sign(left, ls), _sign(right, rs)
    return _option(("+", left[0], right[0]), left, right)


# -- rendering ---------------------------------------------------------------------------


class _Emitter:
    def __init__(self, ctype, prefix, runtime):
        self.ctype, self.prefix = ctype, prefix
        self.v2d, self.load2, self.swap = f"{runtime}v2d", f"{runtime}load2", f"{runtime.upper()}SWAP"
        self.lines: list = []
        self.names: dict = {}
        self.signs: set = set()  # the sign constants used so far

    def scalar(self, node) -> str:
        kind = node[0]
        if kind in ("num", "var"):
            return node[1]
        if node in self.names:
            return self.names[node]
        if kind == "in":
            text = f"{node[1]}[{node[2]}]"
        elif kind == "neg":
            text = f"-{self.scalar(node[1])}"
        elif kind == "call":
            text = f"{node[1]}({', '.join(self.scalar(x) for x in node[2:])})"
        else:
            text = f"{self.scalar(node[1])} {kind} {self.scalar(node[2])}"
        return self._declare(node, self.ctype, "s", text)

    def _declare(self, node, ctype, kind, text) -> str:
        """A new ``const`` local for ``node``, computed by ``text``."""
        name = f"{self.prefix}{kind}{len(self.names)}"
        self.lines.append(f"const {ctype} {name} = {text};")
        self.names[node] = name
        return name

    def vector(self, v) -> str:
        if v in self.names:
            return self.names[v]
        kind = v[0]
        if kind == "+" and v[2][0] == "vsign" and v[2] not in self.names:
            # l + s r = l - (-s) r, the same in every lane, NaN included; a sign constant
            # that is used again makes clang keep it in a register (one more instruction),
            # two different ones it reads from memory where they are used
            signs = v[2][2]
            if signs in self.signs and (-signs[0], -signs[1]) not in self.signs:
                other = ("-", v[1], ("vsign", v[2][1], (-signs[0], -signs[1])))
                self.names[v] = self.vector(other)
                return self.names[v]
        if kind == "vsign":
            self.signs.add(v[2])
        if kind == "load":
            text = f"{self.load2}({v[1]} + {v[2]})"
        elif kind == "swap":
            x = self.vector(v[1])
            text = f"{self.swap}({x})"
        elif kind == "pair":
            text = f"({self.v2d}){{{self.scalar(v[1])}, {self.scalar(v[2])}}}"
        elif kind == "bcast":
            s = self.scalar(v[1])
            text = f"({self.v2d}){{{s}, {s}}}"
        elif kind == "const":
            text = f"({self.v2d}){{{v[1]}, {v[2]}}}"
        elif kind == "vneg":
            text = f"-{self.vector(v[1])}"
        elif kind == "vsign":
            s0, s1 = v[2]
            text = f"{self.vector(v[1])} * ({self.v2d}){{{float(s0)!r}, {float(s1)!r}}}"
        else:
            text = f"{self.vector(v[1])} {kind} {self.vector(v[2])}"
        return self._declare(v, self.v2d, "v", text)


def _chosen(combo) -> dict:
    return {place: o for place, o in combo if o is not None}


def two_lane_body(lines: list, ctype: str, runtime: str, opaque: bool = False, prefix: str = "") -> list | None:
    """The two-lane version of a straight-line function's printed scalar ``lines`` (input
    loads, ``const`` statements, stores), or None where there is nothing to gain or a line
    is not of that form.  With ``opaque``, ``lines`` are a part of a function: a name they
    do not define is a scalar computed before them (an input loaded, a statement).  The
    names it declares start with ``prefix`` (one per part of a function); ``runtime`` is
    the prefix of the vector type and helpers (quatspec.c's ``qs__``)."""
    if ctype != "double":
        return None
    try:
        return _two_lanes(lines, runtime, opaque, _Emitter(ctype, prefix, runtime))
    finally:  # the memos are per function: trees of another function never meet these
        _pack.cache_clear()
        _deep.cache_clear()
        _scalars.cache_clear()


def _two_lanes(lines, runtime, opaque, em) -> list | None:
    env: dict = {}
    stores: list = []
    try:
        for line in lines:
            if m := _INPUT.match(line):
                env[m.group(1)] = ("in", m.group(2), int(m.group(3)))
            elif m := _STMT.match(line):
                env[m.group(1)] = _parse(m.group(2), env, opaque)
            elif m := _STORE.match(line):
                stores.append((m.group(1), int(m.group(2)), _parse(m.group(3), env, opaque)))
            else:
                return None
    except Unsupported:
        return None
    by_place = {(arr, i): tree for arr, i, tree in stores}
    if len(by_place) != len(stores) or sum(len(_scalars(t)) for t in by_place.values()) > 400:
        return None
    # a pair is packed where the whole function's estimated count goes down
    pairs = [(arr, i) for arr, i, _ in stores if i % 2 == 0 and (arr, i + 1) in by_place]

    def total(chosen):
        vectors, scalars, stores_ = set(), set(), 0
        for place, tree in by_place.items():
            if place in chosen:
                vectors |= chosen[place][1]
                scalars |= chosen[place][2]
                stores_ += 1
            elif (place[0], place[1] - 1) not in chosen:
                scalars |= _scalars(tree)
                stores_ += 1
        return _cost((None, vectors, scalars)) + stores_

    # per pair: scalar, its cheapest option, or its cheapest vector one; every combination
    # where there are few pairs (packing one may pay only with its neighbour's operands)
    choices = {}
    for place in pairs:
        a, b = by_place[place], by_place[(place[0], place[1] + 1)]
        cheapest, deepest = _pack(a, b), _deep(a, b)
        choices[place] = [None, cheapest] + ([deepest] if deepest != cheapest else [])
    if len(pairs) <= 5:
        combos: list = [[]]
        for place in pairs:
            combos = [c + [(place, o)] for c in combos for o in choices[place]]
    else:  # greedy, pair by pair
        chosen: list = []
        for place in pairs:
            chosen = min(([*chosen, (place, o)] for o in choices[place]), key=lambda c: total(_chosen(c)))
        combos = [chosen]
    best = min(combos, key=lambda c: (total(_chosen(c)), sum(o is not None for _, o in c)))
    packed = _chosen(best)
    plan = []
    for arr, i, tree in stores:
        if (arr, i) in packed:
            plan.append(("pair", arr, i, packed[(arr, i)][0]))
        elif (arr, i - 1) not in packed:
            plan.append(("one", arr, i, tree))
    if not packed:  # no operation pays in two lanes; a value function's stores still may
        return None if opaque else _paired_stores(lines, pairs, runtime)
    results = []
    for kind, arr, i, x in plan:  # every value first: the outputs may alias the inputs
        results.append((kind, arr, i, em.vector(x) if kind == "pair" else em.scalar(x)))
    out = em.lines
    for kind, arr, i, name in results:
        out.append(f"{runtime}store2({arr} + {i}, {name});" if kind == "pair" else f"{arr}[{i}] = {name};")
    return out


# a value function that computes nothing two at a time still stores its outputs two at a
# time where it has at least this many pairs (see _paired_stores)
PAIRED_STORES_MIN = 2


def _paired_stores(lines, pairs, runtime):
    """The scalar ``lines`` as they are, with ``out[2k]`` and ``out[2k + 1]`` stored by one
    instruction, or None where there are fewer than PAIRED_STORES_MIN pairs.

    Where no operation pays in two lanes but a function stores many outputs, its time waits
    on the stores: to_matrix's nine scalar stores made gcc's to_matrix 1.1x Eigen's time (the
    same instruction count, but Eigen's code stores its matrix in pairs); in pairs it is
    0.95x, with the same count (gcc 12 and clang 14 -O2, bench/c/harness.c).  rotate's one
    pair cost gcc an instruction and clang 6% time: hence the minimum.  The values are the
    scalar code's, bit for bit.  Every input was read into a local before the first store,
    so the stores may come in any order; the single ones first, for gcc then needs no
    register copy to build the pairs (one fewer instruction in to_matrix)."""
    if len(pairs) < PAIRED_STORES_MIN:
        return None
    body, stores = [], {}
    for line in lines:
        if m := _STORE.match(line):
            stores[(m.group(1), int(m.group(2)))] = m.group(3)
        else:
            body.append(line)
    paired = set(pairs) | {(arr, i + 1) for arr, i in pairs}
    singles = [f"{arr}[{i}] = {e};" for (arr, i), e in stores.items() if (arr, i) not in paired]
    doubles = [
        f"{runtime}store2({arr} + {i}, ({runtime}v2d){{{stores[(arr, i)]}, {stores[(arr, i + 1)]}}});"
        for arr, i in pairs
    ]
    return body + singles + doubles
