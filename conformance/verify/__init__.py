"""`python -m conformance.verify` / `quatspec-verify`: check any quaternion implementation
against the quatspec vectors (docs/verify.md).  Needs only the vector files, NumPy and
the Python standard library: neither the spec (SymPy) nor the generator.

  cli       arguments, the run, exit codes
  worker    verify's own child: a compiled C file or a shipped Python library
  c_source  compiling --c-source files against the prototypes of every op
  render    the table, summaries, largest errors, JSON
  report    the Markdown report of every shipped adapter (docs/conformance-report.md)

with conformance.process (the stdin/stdout protocol in a child process: timeouts,
crashes), conformance.claims (documented conventions checked against what the code does)
and conformance.libraries (the shipped adapters).
"""

from .cli import main

__all__ = ["main"]
