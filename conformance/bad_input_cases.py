"""Non-finite and degenerate inputs for every spec entry (defined behaviour on bad input).

Each argument, by its role (conformance.inputs), gets its bad values while every other
argument keeps its ordinary value, so a case isolates one bad argument.  Tags (one or more
per case, after "bad-input"):

  nan-inf          a NaN or +-inf component
  zero             the zero quaternion / vector / matrix, +0 and -0
  subnormal        components below 2^-1022 (down to 5e-324)
  huge             magnitudes 1e+300 and 1e-300
  dt=0             dt = +0 and -0 (omega_* divide by it)
  t-outside        t outside [0, 1] (extrapolation); an interpolation parameter (slerp's
                   t, conformance.inputs NAMED_ROLES["interpolation"]) carries it in
                   every case where it is not in [0, 1], random ones and NaN included
  r-outside        random_uniform's r1, r2, r3 outside [0, 1]
  non-rotation     from_matrix of a matrix that is not a rotation, with det<=0,
                   non-orthogonal or NaN as further tags, and always "non-unit" (the
                   category, and the word --exclude-tags takes, of every non-unit input)
  nan-sweep        (with nan-inf) a NaN in one input component at a time, at each base
                   point of NAN_SWEEP_BASES: every output that depends on that component
                   must be NaN (tests/test_equality_nan.py says which outputs do)

Expected values are the spec's (conformance.reference evaluates it at 60 digits under the
IEEE 754 rules of conformance.ieee); this module only chooses inputs.  Which of them an
entry keeps (its conditioning) is decided with the other cases, in conformance.cases.
"""

from __future__ import annotations

from .inputs import (
    AXES,
    MATRIX,
    NAN,
    ORDINARY_P,
    ORDINARY_Q,
    ORDINARY_V,
    QUATERNION,
    matrix_of,
    neg,
    quat_axis_angle,
    role,
    scaled,
    scaled_axis,
)

BAD_TAGS = ("nan-inf", "zero", "subnormal", "huge", "dt=0", "t-outside", "r-outside", "non-rotation", "nan-sweep")

# The NaN sweep's base points: (first quaternion, second quaternion, vector) of each; a
# matrix is the rotation matrix of the first quaternion, a scalar keeps its ordinary value.
# The rotations where the spec branches: generic, identity, a tiny angle, near pi, w < 0,
# and v = 0 off the unit sphere (w < 0 for the first, the negative real axis of log).  The
# vector near pi is not along the quaternion's axis: there the outputs a NaN leaves finite
# (qdot's v x omega part) would be pure cancellation, measured against their own size.
NAN_SWEEP_BASES = {
    "generic": (ORDINARY_Q, ORDINARY_P, ORDINARY_V),
    "identity": ([1.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
    "angle=1e-8": (
        quat_axis_angle(AXES["generic"], 1e-8),
        quat_axis_angle(AXES["(1,1,1)/sqrt3"], 1e-8),
        scaled(ORDINARY_V, 1e-8),
    ),
    "near-pi": (
        quat_axis_angle(AXES["generic"], "pi-1e-6"),
        quat_axis_angle(AXES["(1,1,1)/sqrt3"], "pi-1e-6"),
        scaled_axis(AXES["(0.6,-0.8,0)"], "pi-1e-6"),
    ),
    "w<0": (neg(ORDINARY_Q), neg(ORDINARY_P), neg(ORDINARY_V)),
    "v=0": ([-0.5, 0.0, 0.0, 0.0], [2.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
}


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


def _sweep_base(op, base):
    """Every argument's value at NaN-sweep base point ``base``."""
    q0, q1, v = NAN_SWEEP_BASES[base]
    quats = iter([q0, q1])
    out = {}
    for a in op.inputs:
        r = role(a)
        if r is QUATERNION:
            out[a.name] = list(next(quats))
        elif r is MATRIX:
            out[a.name] = matrix_of(q0)
        elif a.shape == (3,):
            out[a.name] = list(v)
        else:
            out[a.name] = r.ordinary
    return out


def nan_sweep_cases(op):
    """(tags, id, inputs): a NaN in each input component in turn, at every base point of
    NAN_SWEEP_BASES (a case repeating an earlier one's inputs is left out)."""
    out = []
    seen = set()
    for base in NAN_SWEEP_BASES:
        for a in op.inputs:
            for i in range(a.size):
                inputs = _sweep_base(op, base)
                if a.shape == ():
                    inputs[a.name] = NAN
                    where = a.name
                else:
                    inputs[a.name][i] = NAN
                    where = f"{a.name}[{i}]"
                key = repr(sorted(inputs.items()))
                if key not in seen:
                    seen.add(key)
                    out.append((["bad-input", "nan-inf", "nan-sweep"], f"nan-sweep:{base}:{where}=nan", inputs))
    return out


def bad_cases(op):
    """(tags, id, inputs) for every bad value of every argument of ``op`` and the NaN sweep,
    deterministic."""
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
    return out + nan_sweep_cases(op)
