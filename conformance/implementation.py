"""What every checker checks: an :class:`Implementation` of (some of) the spec's operations.

The generated targets (conformance.adapters, one loader per check kind of
generated/targets.json), other libraries (conformance.libraries) and programs or C files
given to ``python -m conformance.verify`` all implement it; conformance.runner judges them
with the one rule of conformance.judge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

from .errors import MalformedAnswer


@dataclass
class Answer:
    """One case's result: ``outputs`` {name: flat list of floats} (every output of the op)
    and ``jacobians`` {d_<arg>: flat list} (any subset, entries may be None or
    judge.NONFINITE), or ``error``: the implementation refused the case (a failure)."""

    outputs: dict | None = None
    jacobians: dict = field(default_factory=dict)
    error: str | None = None


@runtime_checkable
class Implementation(Protocol):
    """``run(doc, inputs, jacobians)`` gets an op's vector document (its header, and as
    ``cases`` exactly the cases asked, in order), those cases' inputs ({name: float or flat
    list of floats}) and whether Jacobians are wanted, and returns None (the op is not
    provided) or one :class:`Answer` per case, in order.  ``conventions`` and ``notes``
    describe the convention mapping applied (for reports); ``close()`` frees resources."""

    name: str
    conventions: dict
    notes: dict

    def run(self, doc: dict, inputs: list, jacobians: bool) -> list | None: ...

    def close(self) -> None: ...


_NONFINITE_SPELLINGS = ("nan", "inf", "-inf", "+inf", "infinity", "-infinity", "+infinity")


def as_floats(values, where: str, what: str, n: int, unstated=()) -> list:
    """Exactly n floats from an answer, or a one-line MalformedAnswer.  Accepts a number
    for a one-element block, numbers (NumPy scalars included) and the strings "nan",
    "inf", "-inf"; the objects in ``unstated`` (None, judge.NONFINITE for Jacobian
    entries) pass through as they are."""
    if isinstance(values, (int, float)) and not isinstance(values, bool):
        values = [values]
    if isinstance(values, (str, bytes, dict)):
        raise MalformedAnswer(f"{where}: {what} is not a list of numbers ({type(values).__name__})")
    try:
        values = list(values)
    except TypeError:
        raise MalformedAnswer(f"{where}: {what} is not a list of numbers ({type(values).__name__})") from None
    if len(values) != n:
        raise MalformedAnswer(f"{where}: {what} has {len(values)} values, expected {n}")
    out = []
    for x in values:
        if isinstance(x, float) or any(x is u for u in unstated):
            out.append(x)
        elif isinstance(x, str) and x.lower() in _NONFINITE_SPELLINGS:
            out.append(float(x))
        elif isinstance(x, bool) or isinstance(x, str):
            raise MalformedAnswer(f"{where}: {what} contains {x!r}, not a number")
        else:
            try:
                out.append(float(x))  # ints and NumPy scalars
            except (TypeError, ValueError):
                raise MalformedAnswer(f"{where}: {what} contains {x!r}, not a number") from None
    return out


def nan_list(n: int) -> list:
    return [math.nan] * n
