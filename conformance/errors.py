"""The errors every conformance tool reports as one line (exit status 2 in the CLIs)."""

from __future__ import annotations


class ConformanceError(Exception):
    """A user-facing error: one line naming the file or implementation, the op and the case."""


class VectorFileError(ConformanceError, ValueError):
    """A vector file that is missing, not JSON, or not in the format."""


class MalformedAnswer(ConformanceError):
    """An implementation's answer that is not what the vectors ask for (a missing output,
    the wrong number of values, something that is not a number)."""


class VerifyError(ConformanceError):
    """A usage error of ``python -m conformance.verify``, or an implementation that
    crashed, hung or failed to build."""
