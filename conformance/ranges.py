"""Which cases lie outside an op's ordinary range (tag ``full-range``).

Every op's ordinary program (spec.vocabulary.Build range "ordinary": no power-of-two rescaling,
plain sqrt norms) states where it is valid as range assumptions; outside them a target runs
the full program instead, and a target that declares it covers the ordinary range only
(generated/targets.json, ``covers``) is not checked there.  This module evaluates those
assumptions at a case's inputs in IEEE double arithmetic, the arithmetic every target uses
to decide, straight from the spec.
"""

from __future__ import annotations

import functools

import numpy as np
import sympy as sp

from spec.vocabulary import Build

from . import catalog


def _program(name):
    return _program_in(catalog.generation(), name)


@functools.cache
def _program_in(generation, name):
    op = catalog.entry(name)  # quatspec's entry, or a user's (conformance.catalog)
    prog = op.program(Build(range="ordinary"))
    if not prog.assumptions:
        return None
    syms = [x for arg in prog.inputs for x in arg]
    steps = [
        (s, sp.lambdify(syms + [b for b, _ in prog.bindings[:k]], e, "numpy")) for k, (s, e) in enumerate(prog.bindings)
    ]
    everything = syms + [b for b, _ in prog.bindings]
    checks = [sp.lambdify(everything, a, "numpy") for a in prog.assumptions]
    return op, steps, checks


def beyond_ordinary(name, inputs) -> bool:
    """True where op ``name``'s ordinary program would fall back to the full one."""
    got = _program(name)
    if got is None:
        return False
    op, steps, checks = got
    args = []
    for a in op.inputs:
        v = inputs[a.name]
        args += [np.float64(x) for x in (v if isinstance(v, list) else [v])]
    with np.errstate(all="ignore"):
        for _, f in steps:
            args.append(np.float64(f(*args)))
        return not all(bool(c(*args)) for c in checks)
