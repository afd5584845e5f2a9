"""Non-finite and degenerate inputs for every spec entry (defined behaviour on bad input).

Each argument, by its role (conformance.inputs), gets its bad values while every other
argument keeps its ordinary value, so a case isolates one bad argument.  Tags (one or more
per case, after "bad-input"):

  nan-inf          a NaN or +-inf component
  zero             the zero quaternion / vector / matrix, +0 and -0
  subnormal        components below 2^-1022 (down to 5e-324)
  huge             magnitudes 1e+300 and 1e-300
  dt=0             dt = +0 and -0 (omega_* divide by it)
  t-outside        t outside [0, 1] (extrapolation)
  r-outside        random_uniform's r1, r2, r3 outside [0, 1]
  non-rotation     from_matrix of a matrix that is not a rotation, with det<=0,
                   non-orthogonal or NaN as further tags

Expected values are the spec's (conformance.reference evaluates it at 60 digits under the
IEEE 754 rules of conformance.ieee); this module only chooses inputs.  Which of them an
entry keeps (its conditioning) is decided with the other cases, in conformance.cases.
"""

from __future__ import annotations

from .inputs import NAN, ORDINARY_P, ORDINARY_Q, QUATERNION, role

BAD_TAGS = ("nan-inf", "zero", "subnormal", "huge", "dt=0", "t-outside", "r-outside", "non-rotation")


def _ordinary(op):
    """Every argument's ordinary value; the two quaternions of a two-quaternion entry differ."""
    out = {}
    quats = iter([ORDINARY_Q, ORDINARY_P])
    for a in op.inputs:
        r = role(a)
        out[a.name] = (
            list(next(quats)) if r is QUATERNION else (list(r.ordinary) if isinstance(r.ordinary, list) else r.ordinary)
        )
    return out


def _bad_values(arg, ordinary):
    r = role(arg)
    return r.bad(ordinary[arg.name]) if r is QUATERNION else r.bad()


def bad_cases(op):
    """(tags, id, inputs) for every bad value of every argument of ``op``, deterministic."""
    out = []
    for a in op.inputs:
        for tags, cid, v in _bad_values(a, _ordinary(op)):
            inputs = _ordinary(op)
            inputs[a.name] = v
            out.append((["bad-input"] + tags, f"bad:{a.name}={cid}", inputs))
    quats = [a for a in op.inputs if role(a) is QUATERNION]
    if len(quats) == 2:
        # both arguments bad at once
        for tags, cid, v in ((["zero"], "both zero", [0.0] * 4), (["nan-inf"], "both nan", [NAN] * 4)):
            inputs = _ordinary(op)
            inputs[quats[0].name] = list(v)
            inputs[quats[1].name] = list(v)
            out.append((["bad-input"] + tags, f"bad:{cid}", inputs))
        if any(a.name == "dt" for a in op.inputs):
            # dt = 0 with an exactly zero difference of the samples (q1 = q0): 0 / 0 is
            # NaN where the other dt = 0 cases give inf
            for dt in (0.0, -0.0):
                inputs = _ordinary(op)
                inputs[quats[1].name] = list(inputs[quats[0].name])
                inputs["dt"] = dt
                out.append((["bad-input", "dt=0"], f"bad:{quats[1].name}={quats[0].name},dt={dt!r}", inputs))
    return out
