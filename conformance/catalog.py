"""Which spec entries the conformance tools work on: quatspec's catalog (spec.OPS), or the
entries of a user's spec module (``python -m conformance.vectors --spec FILE``, spec.user).

Everything that evaluates an entry by name (conformance.reference, conformance.ranges, the
vector build) looks it up here; :func:`use` switches the set, and the compiled programs
cached per entry are cached per set (:func:`generation`), so a user's entry named like one
of quatspec's is never confused with it.
"""

from __future__ import annotations

from pathlib import Path

import spec

from .errors import ConformanceError

_active: dict | None = None
_generation = 0


def documents() -> dict:
    """quatspec's vector documents, {name: entry} in catalog order: each entry of spec.OPS,
    followed by ``<op>_tangent`` (spec.TANGENT_OPS: its <op>_with_tangent_jacobians) where
    it has one, the order of the generated dispatch tables and so of every runner's report."""
    out: dict = {}
    for name, op in spec.OPS.items():
        out[name] = op
        if f"{name}_tangent" in spec.TANGENT_OPS:
            out[f"{name}_tangent"] = spec.TANGENT_OPS[f"{name}_tangent"]
    return out


def entries() -> dict:
    """{name: spec entry} of the set in use (quatspec's documents unless :func:`use` chose another)."""
    return _active if _active is not None else documents()


def entry(name: str):
    ops = entries()
    if name not in ops:
        raise ConformanceError(f"no spec entry {name!r} (the entries: {', '.join(ops)})")
    return ops[name]


def generation() -> int:
    """A number that changes whenever :func:`use` changes the set (a cache key)."""
    return _generation


def use(ops: dict | None):
    """Work on ``ops`` ({name: entry}) from now on; None: quatspec's catalog again."""
    global _active, _generation
    _active = dict(ops) if ops is not None else None
    _generation += 1


def use_spec(path: Path, names=None) -> dict:
    """Work on the entries of the spec file ``path`` (all, or those in ``names``: each the
    file's entry of that name, else quatspec's, as the generator picks them) and return them."""
    import spec.user

    module = spec.user.load(path)
    if not names:
        chosen = dict(module.ops)
    else:
        unknown = [n for n in names if n not in module.ops and n not in spec.OPS]
        if unknown:
            raise ConformanceError(f"{path}: no entry {', '.join(unknown)} (the file has {', '.join(module.ops)})")
        chosen = {n: module.ops.get(n) or spec.OPS[n] for n in dict.fromkeys(names)}
    use(chosen)
    return chosen
