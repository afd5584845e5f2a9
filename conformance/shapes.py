"""Sizes of the argument shapes in vector files: () is a scalar, (n,) a vector, (3, 3) a matrix."""

from __future__ import annotations


def size(shape) -> int:
    """Number of doubles of an argument of this shape (1 for a scalar)."""
    n = 1
    for d in shape:
        n *= d
    return n


def flat(value) -> list:
    """An input value (a number or a flat list) as a flat list."""
    return list(value) if isinstance(value, (list, tuple)) else [value]
