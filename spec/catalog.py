"""Every quatspec entry as a function on SymPy values, for writing your own entries.

    import spec.catalog as qs

    @op(doc="...", inputs={"q": Q, "v": V}, outputs={"r": V}, tol=8)
    def my_entry(q, v):
        return qs.rotate(qs.normalize(q), v)

``qs.<name>`` is the :class:`spec.registry.Op` of quatspec's entry ``name`` (spec.OPS); calling
it builds the entry's own program into the entry being built (see ``Op.__call__``): its
lets, guards, where() branches and range assumptions, for the build being made, so the
composite keeps every safe branch of its parts.  Arguments are SymPy expressions (scalars)
or Matrices / lists of the declared shapes; one output comes back as is, several as a tuple.
"""

from __future__ import annotations

import difflib

from . import OPS
from .registry import Op

globals().update(OPS)

__all__ = list(OPS)


def __getattr__(name: str) -> Op:
    if name.startswith("__"):
        raise AttributeError(name)
    near = difflib.get_close_matches(name, list(OPS), n=3)
    hint = f"; did you mean {', '.join(near)}?" if near else f"; the entries: {', '.join(OPS)}"
    raise AttributeError(f"spec.catalog has no entry {name!r}{hint}")


def __dir__() -> list:
    return sorted(set(globals()) | set(OPS))
