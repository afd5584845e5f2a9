"""The functions of an entry that relabels another (spec.relabeling): calls of the base's.

An entry with a ``relabeling`` whose base is lowered in the same catalog is not lowered
itself: each function of its base (value, with Jacobians, the full-range fallback) gets a
twin that passes the relabeled arguments to it and relabels its results.  Signed
permutations are exact, so the twin returns what the entry's own program would (its
vectors are computed from that program) at the cost of one call, and the family's code is
printed once.  (A relabeling has no tangent-space functions: spec.relabeling.register.)
An entry lowered without its base (a standalone package of that entry alone) is lowered as
any other, from its program.
"""

from __future__ import annotations

from typing import Any

from .ir import Function

RELABELED_KINDS = ("value", "jacobians")  # a base's tangent-space functions have no twin


def renamed(name: str, base: str, entry: str) -> str:
    """A base function's name (``<base>...``) as the entry's (``<entry>...``)."""
    assert name.startswith(base), (name, base)
    return entry + name[len(base) :]


def relabeled_functions(op, base_functions: list) -> list:
    """The twins of ``base_functions`` (the base entry's lowered functions) for entry
    ``op``, of the kinds :data:`RELABELED_KINDS`."""
    base = op.relabeling.base
    inputs = list(zip(op.inputs, op.flat_symbols()))
    out = []
    for f in base_functions:
        if f.kind not in RELABELED_KINDS:
            continue
        out.append(
            Function(
                name=renamed(f.name, base, op.name),
                op=op,
                kind=f.kind,
                build=f.build,
                inputs=inputs,
                results=list(f.results),
                body=[],
                stores=[],
                jacobian_stores=[],
                value_body=[] if f.value_body is not None else None,
                fallback=renamed(f.fallback, base, op.name) if f.fallback else None,
                internal=f.internal,
                relabeled=(f, op.relabeling),
            )
        )
    return out


def twin(f: Function) -> tuple[Function, Any]:
    """(the base's function, the spec.relabeling.Relabeling) of twin ``f``."""
    assert f.relabeled is not None, f"{f.name} is not a relabeling's function"
    return f.relabeled


def jacobian_sources(f: Function, result) -> list:
    """For the Jacobian ``result`` (d_<arg>) of twin ``f``, per entry (row-major): (the
    flat index of the base's entry it is, its sign)."""
    _, relabeling = twin(f)
    op: Any = f.op
    arg = op.inputs[result.group]
    columns = relabeling.input_inverse(arg.name, arg.size)
    rows = output_sources(f)
    return [(r * arg.size + k, s_out * s_in) for r, s_out in rows for k, s_in in columns]


def output_sources(f: Function) -> list:
    """For each flat output component of twin ``f`` (all outputs, in order): (the flat index
    of the base's output component it is, its sign)."""
    _, relabeling = twin(f)
    op: Any = f.op
    out, offset = [], 0
    for a in op.outputs:
        out += [(offset + i, sign) for i, sign in relabeling.output_map(a.name, a.size)]
        offset += a.size
    return out


def result_sources(f: Function, result) -> list:
    """For each entry (row-major) of twin ``f``'s ``result`` (an output, or a Jacobian
    d_<arg>): (the index of the entry of the base's result of that name it is, its sign);
    the base's results have the twin's names and shapes."""
    if result.group is not None:
        return jacobian_sources(f, result)
    offset = 0
    for r in f.results:
        if r.name == result.name:
            return [(j - offset, sign) for j, sign in output_sources(f)[offset : offset + r.size]]
        offset += r.size if r.group is None else 0
    raise KeyError(result.name)


def unchanged(components: list) -> bool:
    """The components (index, sign) read each index in order with a plus sign: a result
    or argument the relabeling passes as it is."""
    return components == [(i, 1) for i in range(len(components))]


def input_components(f: Function, arg) -> list:
    """Per component of the base's input ``arg``: (the twin's component it reads, its sign)."""
    _, relabeling = twin(f)
    return list(relabeling.input_map(arg.name, arg.size))
