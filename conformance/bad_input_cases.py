"""Non-finite and degenerate inputs for every spec entry (issue 6: defined behaviour on bad
input).  Called from one place in :func:`conformance.cases.cases_for`.

Each argument, by its role, gets the bad values below while every other argument keeps a
fixed ordinary value, so a case isolates one bad argument.  Tags (one or more per case):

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
IEEE 754 rules R1-R9 documented there); this module only chooses inputs.
"""

from __future__ import annotations

import math

from .cases import AXES, matrix_of, quat_axis_angle

NAN, INF = math.nan, math.inf
BAD_TAGS = ("nan-inf", "zero", "subnormal", "huge", "dt=0", "t-outside", "r-outside", "non-rotation")

# Ordinary values for the arguments that are not the bad one.
_Q = quat_axis_angle(AXES["generic"], 0.7)
_P = quat_axis_angle(AXES["(1,1,1)/sqrt3"], 1.9)
_V = [0.3, -0.5, 0.8]
_R = matrix_of(_Q)
_SCALARS = {"t": 0.3, "dt": 0.1, "s": 2.0, "angle": 0.7, "r1": 0.3, "r2": 0.6, "r3": 0.8}

# Entries with a factor |q|^t = exp(t ln|q|) (see cases.POWER_LIKE): at |q| = 1e+-300 or
# 5e-324 its condition number |t ln|q|| is about 700 t, beyond any double implementation
# at 16 eps, so they get no magnitude (huge/subnormal) quaternions; zero, NaN and inf stay.
POWER_LIKE = ("power", "power_quat", "slerp", "slerp_shortest")


def _scaled(q, s):
    return [c * s for c in q]


def quat_values(base=_Q):
    """(tags, id, q) bad quaternions; the scaled ones point along ``base`` (the argument's
    ordinary value, so a scaled q is never a rotation near the other argument: two
    nearby rotations of very different norms are a documented accuracy limit of the
    distances, not a bad input)."""
    return [
        (["nan-inf"], "w=nan", [NAN, _Q[1], _Q[2], _Q[3]]),
        (["nan-inf"], "x=nan", [_Q[0], NAN, _Q[2], _Q[3]]),
        (["nan-inf"], "all nan", [NAN, NAN, NAN, NAN]),
        (["nan-inf"], "w=+inf", [INF, 0.0, 0.0, 0.0]),
        (["nan-inf"], "w=-inf", [-INF, 0.0, 0.0, 0.0]),
        (["nan-inf"], "y=+inf", [_Q[0], _Q[1], INF, _Q[3]]),
        (["nan-inf"], "z=-inf,w=+inf", [INF, 0.0, 0.0, -INF]),
        (["nan-inf"], "x=inf,y=nan", [0.5, INF, NAN, 0.0]),
        (["zero"], "zero", [0.0, 0.0, 0.0, 0.0]),
        (["zero"], "-zero", [-0.0, -0.0, -0.0, -0.0]),
        (["subnormal"], "w=5e-324", [5e-324, 0.0, 0.0, 0.0]),
        (["subnormal"], "y=-5e-324", [0.0, 0.0, -5e-324, 0.0]),
        (["subnormal"], "generic*1e-310", _scaled(base, 1e-310)),
        (["huge"], "generic*1e300", _scaled(base, 1e300)),
        (["huge"], "generic*1e-300", _scaled(base, 1e-300)),
        (["huge"], "w=1e300,v=1", [1e300, 1.0, -1.0, 0.5]),
    ]


def vec_values():
    return [
        (["nan-inf"], "x=nan", [NAN, _V[1], _V[2]]),
        (["nan-inf"], "all nan", [NAN, NAN, NAN]),
        (["nan-inf"], "x=+inf", [INF, 0.0, 0.0]),
        (["nan-inf"], "y=-inf", [0.1, -INF, 0.2]),
        (["zero"], "zero", [0.0, 0.0, 0.0]),
        (["zero"], "-zero", [-0.0, -0.0, -0.0]),
        (["subnormal"], "x=5e-324", [5e-324, 0.0, 0.0]),
        (["subnormal"], "generic*1e-310", _scaled(_V, 1e-310)),
        (["huge"], "generic*1e300", _scaled(_V, 1e300)),
        (["huge"], "generic*1e-300", _scaled(_V, 1e-300)),
    ]


def matrix_values():
    shear = [1.0, 0.5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    with_nan = list(_R)
    with_nan[4] = NAN
    with_inf = list(_R)
    with_inf[0] = INF
    return [
        (["nan-inf", "non-rotation", "NaN"], "R[1,1]=nan", with_nan),
        (["nan-inf", "non-rotation", "NaN"], "all nan", [NAN] * 9),
        (["nan-inf", "non-rotation"], "R[0,0]=inf", with_inf),
        (["zero", "non-rotation", "det<=0"], "zero", [0.0] * 9),
        (["zero", "non-rotation", "det<=0"], "-zero", [-0.0] * 9),
        (["non-rotation", "det<=0"], "det=0 (rank 2)", [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]),
        (["non-rotation", "det<=0"], "-R (det=-1)", [-r for r in _R]),
        (["non-rotation", "det<=0"], "reflection x", [-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]),
        (["non-rotation", "non-orthogonal"], "shear", shear),
        (["non-rotation", "non-orthogonal"], "R*(1+1e-8)", _scaled(_R, 1 + 1e-8)),
        (["non-rotation", "non-orthogonal"], "diag(1,2,3)", [1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 3.0]),
        (["non-rotation", "non-orthogonal", "subnormal"], "R*1e-310", _scaled(_R, 1e-310)),
        (["non-rotation", "non-orthogonal", "huge"], "R*1e300", _scaled(_R, 1e300)),
        (["non-rotation", "non-orthogonal", "huge"], "R*1e-300", _scaled(_R, 1e-300)),
    ]


def scalar_values(name):
    common = [(["nan-inf"], "nan", NAN), (["nan-inf"], "+inf", INF), (["nan-inf"], "-inf", -INF)]
    if name == "t":
        return common + [(["t-outside"], f"t={t:g}", t) for t in (-1.0, 2.0, 10.0, -3.5)] + [(["zero"], "t=-0", -0.0)]
    if name == "dt":
        return common + [
            (["dt=0"], "dt=+0", 0.0),
            (["dt=0"], "dt=-0", -0.0),
            (["subnormal"], "dt=5e-324", 5e-324),
            (["huge"], "dt=1e300", 1e300),
            (["huge"], "dt=1e-300", 1e-300),
        ]
    if name in ("r1", "r2", "r3"):
        return common + [(["r-outside"], f"{name}={r:g}", r) for r in (-0.5, 1.5)] + [(["zero"], f"{name}=-0", -0.0)]
    return common + [
        (["zero"], "-0", -0.0),
        (["subnormal"], "5e-324", 5e-324),
        (["huge"], "1e300", 1e300),
        (["huge"], "1e-300", 1e-300),
    ]


def _values(arg, ordinary):
    if arg.shape == (4,):
        return quat_values(ordinary[arg.name])
    if arg.shape == (3,):
        return vec_values()
    if arg.shape == (3, 3):
        return matrix_values()
    return scalar_values(arg.name)


def _ordinary(op):
    out = {}
    quats = iter([_Q, _P])
    for a in op.inputs:
        if a.shape == (4,):
            out[a.name] = list(next(quats))
        elif a.shape == (3,):
            out[a.name] = list(_V)
        elif a.shape == (3, 3):
            out[a.name] = list(_R)
        else:
            out[a.name] = _SCALARS.get(a.name, 0.7)
    return out


# Entries whose output goes through sin/cos of an angle proportional to a vector or scalar
# argument: at |angle| ~ 1e300 the condition number |angle cot angle| ~ 1e300, so the
# rounding of that argument alone decides the result (any answer of unit norm is as good);
# those huge arguments are left out of the vector set, the fuzz and property tests check
# finiteness and unit norm there instead.
ILL_CONDITIONED_HUGE = {
    "exp": ("q",),
    "integrate_body": ("omega", "dt"),
    "integrate_world": ("omega", "dt"),
    "from_rotvec": ("r",),
    "from_axis_angle": ("angle",),
    # issue 14: the tangent-space Jacobians and retract take sin/cos of |r| (|d|) as well
    "right_jacobian": ("r",),
    "right_jacobian_inverse": ("r",),
    "left_jacobian": ("r",),
    "left_jacobian_inverse": ("r",),
    "retract": ("d",),
}


def _ill_conditioned(op, arg, tags, cid):
    return arg.name in ILL_CONDITIONED_HUGE.get(op.name, ()) and "huge" in tags and "1e300" in cid


def bad_cases(op):
    """(tags, id, inputs) for every bad value of every argument of ``op``, deterministic."""
    out = []
    for a in op.inputs:
        for tags, cid, v in _values(a, _ordinary(op)):
            if op.name in POWER_LIKE and a.shape == (4,) and ("huge" in tags or "subnormal" in tags):
                continue
            if _ill_conditioned(op, a, tags, cid):
                continue
            inputs = _ordinary(op)
            inputs[a.name] = v
            out.append((["bad-input"] + tags, f"bad:{a.name}={cid}", inputs))
    # two-quaternion entries: both arguments bad at once
    quats = [a for a in op.inputs if a.shape == (4,)]
    if len(quats) == 2:
        for tags, cid, v in ((["zero"], "both zero", [0.0] * 4), (["nan-inf"], "both nan", [NAN] * 4)):
            inputs = _ordinary(op)
            inputs[quats[0].name] = list(v)
            inputs[quats[1].name] = list(v)
            out.append((["bad-input"] + tags, f"bad:{cid}", inputs))
    if op.name.startswith("omega_"):
        # dt = 0 with an exactly zero numerator (q1 = q0): 0 / 0 is NaN, not inf
        for dt in (0.0, -0.0):
            inputs = _ordinary(op)
            inputs["q1"] = list(inputs["q0"])
            inputs["dt"] = dt
            out.append((["bad-input", "dt=0"], f"bad:q1=q0,dt={dt!r}", inputs))
    return out
