"""The error a malformed spec entry raises, and where in a user's file it came from.

Every part of the spec raises it (the registry on a bad declaration, the derivation on a
build that returns the wrong shapes, the generator's validation), so it sits below them all
and knows an entry only by its ``name`` and ``where``.
"""

from __future__ import annotations


class SpecError(ValueError):
    """A malformed spec entry; the message names the entry (``op``: its name, or the entry
    itself: an object with ``name`` and ``where``, such as spec.registry.Op) and, for an
    entry of a user's spec module, its file and line first."""

    def __init__(self, op, what):
        name = op if isinstance(op, str) else op.name
        where = None if isinstance(op, str) else op.where
        super().__init__(f"{where + ': ' if where else ''}spec entry {name!r}: {what}")


def line_in(exc: BaseException, filename: str) -> int | None:
    """The last line of file ``filename`` in the traceback of ``exc`` (None if it is not there)."""
    line = None
    tb = exc.__traceback__
    while tb is not None:
        if tb.tb_frame.f_code.co_filename == filename:
            line = tb.tb_lineno
        tb = tb.tb_next
    return line
