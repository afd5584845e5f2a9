"""Every <op>_with_tangent_jacobians of the spec (spec.TANGENT_OPS) against an independent
derivative of the entry itself: its 60-digit value (conformance.reference, the entry's own
program, not the tangent program) at perturbed inputs, q (x) Exp(h e_j) for a quaternion
input (Exp in mpmath, seed eq. 20) and x + h e_j otherwise, read through the output's right
tangent Log(y^-1 (x) y(h)) (mpmath) for a quaternion output, differentiated by a central
difference of step 1e-25 at 60 digits (error ~1e-35), at random points and at the singular
points (the identity, angles 1e-300 and 1e-10, pi - 1e-6; q and -q).  The inputs are unit
to 60 digits, where the tangent program's unit-norm simplification is exact; so the two
agree far below any double rounding.  No generated target is involved (they are checked
against the vectors, conformance/vectors/<op>_tangent.json, by tests/test_targets_conform.py)."""

import random

import mpmath
import pytest
from _seed_math import qmul

import spec
from conformance import reference
from generator.validate import _mp_function, _tangent_results, check_tangent_form, validate
from spec.errors import SpecError
from spec.tangent_program import is_quaternion, tangent_shapes
from spec.vocabulary import FLOAT32, FLOAT64, Build

H = mpmath.mpf("1e-25")
AGREE = mpmath.mpf("1e-20")
RNG = random.Random(1414)
ENTRIES = sorted(spec.TANGENT_OPS)


def exp_axis(j, h):  # Exp(h e_j), seed eq. 20
    e = [mpmath.mpf(0)] * 4
    e[0] = mpmath.cos(h / 2)
    e[1 + j] = mpmath.sin(h / 2)
    return e


def log_rotvec(q):  # 2 atan2(|v|, w) v/|v|, the right tangent of a unit q near 1
    s = mpmath.sqrt(sum(c * c for c in q[1:]))
    if s == 0:
        return [mpmath.mpf(0)] * 3
    return [2 * mpmath.atan2(s, q[0]) * c / s for c in q[1:]]


def unit_quat():
    q = [mpmath.mpf(RNG.gauss(0, 1)) for _ in range(4)]
    n = mpmath.sqrt(sum(c * c for c in q))
    return [c / n for c in q]


def inputs_for(op):
    with mpmath.workdps(60):
        out = {}
        for a in op.inputs:
            if is_quaternion(a):
                out[a.name] = unit_quat()
            elif a.shape == ():
                out[a.name] = mpmath.mpf(RNG.uniform(0.05, 0.9))
            else:
                out[a.name] = [mpmath.mpf(RNG.gauss(0, 0.8)) for _ in range(a.size)]
        return out


def value(op, inputs):
    outs, _ = reference.evaluate(op.name, inputs)
    return [x for a in op.outputs for x in outs[a.name]]


def numeric_tangent_jacobians(op, inputs):
    """{d_<arg>: rows} by central differences of the entry's value (see the module doc)."""
    quat_out = len(op.outputs) == 1 and is_quaternion(op.outputs[0])
    y0 = value(op, inputs)
    y0_inv = [y0[0], -y0[1], -y0[2], -y0[3]] if quat_out else None

    def read(y):
        return log_rotvec(qmul(y0_inv, y)) if quat_out else y

    jacs = {}
    for a, (rows, cols) in zip(op.inputs, tangent_shapes(op)):
        columns = []
        for j in range(cols):
            sides = []
            for h in (H, -H):
                moved = dict(inputs)
                x = inputs[a.name]
                if is_quaternion(a):
                    moved[a.name] = qmul(x, exp_axis(j, h))
                elif a.shape == ():
                    moved[a.name] = x + h
                else:
                    moved[a.name] = [c + (h if i == j else 0) for i, c in enumerate(x)]
                sides.append(read(value(op, moved)))
            columns.append([(p - m) / (2 * H) for p, m in zip(*sides)])
        jacs[f"d_{a.name}"] = [[columns[j][i] for j in range(cols)] for i in range(rows)]
    return jacs


@pytest.mark.parametrize("name", ENTRIES)
def test_tangent_jacobians_match_the_derivative_of_the_entry(name):
    entry = spec.TANGENT_OPS[name]
    op = entry.base
    for _ in range(4):
        inputs = inputs_for(op)
        with mpmath.workdps(60):
            outs, jacs = reference.evaluate(name, inputs, with_jacobians=True)
            want = numeric_tangent_jacobians(op, inputs)
            got_value = [x for a in op.outputs for x in outs[a.name]]
            for g, w in zip(got_value, value(op, inputs)):  # the value is the entry's, at unit inputs
                assert abs(g - w) <= AGREE, (name, "value", g, w)
            for key, rows in want.items():
                flat = [x for row in rows for x in row]
                scale = max([abs(x) for x in flat] + [mpmath.mpf(1)])
                worst = max(abs(g - w) for g, w in zip(jacs[key], flat)) / scale
                assert worst <= AGREE, (name, key, mpmath.nstr(worst, 5), inputs)


# the singular points of the tangent functions: the identity, rotation angles 1e-300 and
# 1e-10 (series arms), pi - 1e-6 (to_rotvec's and local's flip at pi is 5e-7 away, far beyond
# the step), each with the first quaternion argument as given and negated (q and -q)
SINGULAR_ANGLES = ("0", "1e-300", "1e-10", "pi-1e-6")
AXES = ((0.3, -0.5, 0.8), (-0.6, 0.1, 0.7), (0.2, 0.9, -0.4))


def _angle(label):
    return mpmath.pi - mpmath.mpf("1e-6") if label == "pi-1e-6" else mpmath.mpf(label)


def singular_inputs(op, label, sign):
    """Every quaternion argument a rotation by the angle ``label`` (about its own axis, unit
    to 60 digits; the first one times ``sign``), every vector argument of that length (a
    rotation vector or step d = omega dt at the same angle), scalars t = 0.3 and dt = 1."""
    with mpmath.workdps(60):
        out, k, first = {}, 0, True
        t = _angle(label)
        for a in op.inputs:
            if a.shape == ():
                out[a.name] = mpmath.mpf("0.3") if a.name == "t" else mpmath.mpf(1)
                continue
            u = [mpmath.mpf(c) for c in AXES[k % len(AXES)]]
            n = mpmath.sqrt(sum(c * c for c in u))
            u = [c / n for c in u]
            k += 1
            if is_quaternion(a):
                q = [mpmath.cos(t / 2)] + [mpmath.sin(t / 2) * c for c in u]
                out[a.name] = [sign * c for c in q] if first else q
                first = False
            else:
                out[a.name] = [t * c for c in u]
        return out


@pytest.mark.parametrize("sign", [1, -1], ids=["q", "-q"])
@pytest.mark.parametrize("label", SINGULAR_ANGLES)
@pytest.mark.parametrize("name", ENTRIES)
def test_tangent_jacobians_at_the_singular_points(name, label, sign):
    """The same independent derivative at the points where the programs switch to series or
    flip sign: the tangent Jacobians are exact there, not merely finite."""
    entry = spec.TANGENT_OPS[name]
    op = entry.base
    inputs = singular_inputs(op, label, sign)
    with mpmath.workdps(60):
        _, jacs = reference.evaluate(name, inputs, with_jacobians=True)
        want = numeric_tangent_jacobians(op, inputs)
        for key, rows in want.items():
            flat = [x for row in rows for x in row]
            scale = max([abs(x) for x in flat] + [mpmath.mpf(1)])
            worst = max(abs(g - w) for g, w in zip(jacs[key], flat)) / scale
            assert worst <= AGREE, (name, label, key, mpmath.nstr(worst, 5))


def test_the_entries_with_tangent_jacobians_are_the_listed_ones():
    # multiply, inverse, rotate, retract, local, from_rotvec, to_rotvec, slerp_shortest,
    # integrate_body and integrate_world declare tangent_jacobians, and no other entry
    want = {
        "multiply",
        "inverse",
        "rotate",
        "retract",
        "local",
        "from_rotvec",
        "to_rotvec",
        "slerp_shortest",
        "integrate_body",
        "integrate_world",
    }
    assert {e.base.name for e in spec.TANGENT_OPS.values()} == want


def test_known_closed_forms_at_a_point():
    """Two textbook forms the simplification must reach, at 60 digits: multiply's d_q is
    R(p)^T and d_p the identity; inverse's d_q is -R(q) (Sola et al., "A micro Lie theory")."""
    with mpmath.workdps(60):
        q, p = unit_quat(), unit_quat()
        _, jacs = reference.evaluate("multiply_tangent", {"q": q, "p": p}, with_jacobians=True)
        R = rotation(p)
        assert max(abs(jacs["d_q"][3 * i + j] - R[j][i]) for i in range(3) for j in range(3)) < AGREE
        assert max(abs(jacs["d_p"][3 * i + j] - (i == j)) for i in range(3) for j in range(3)) < AGREE
        _, jacs = reference.evaluate("inverse_tangent", {"q": q}, with_jacobians=True)
        R = rotation(q)
        assert max(abs(jacs["d_q"][3 * i + j] + R[i][j]) for i in range(3) for j in range(3)) < AGREE


def rotation(q):  # seed eq. 5
    w, x, y, z = q
    return [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]


# ------------------------------------------------- stated tangent forms (Op.tangent_form)
STATED = sorted(name for name, e in spec.TANGENT_OPS.items() if e.base.tangent_form is not None)


def stated_evaluate(op, inputs, fmt=FLOAT64):
    """{d_<arg>: flat rows} and the flat values of the stated form (the ordinary build of
    ``fmt``, what the generated targets run for ordinary inputs) at 60 digits."""
    prog = op.tangent_program(Build(fmt, "ordinary"))
    fn = _mp_function(prog.inputs, prog.bindings, _tangent_results(prog))
    flat = [x for a in op.inputs for x in (inputs[a.name] if a.shape != () else [inputs[a.name]])]
    res = fn(*flat)
    n = op.out_size
    jacs, k = {}, n
    for a, (rows, cols) in zip(op.inputs, tangent_shapes(op)):
        jacs[f"d_{a.name}"] = res[k : k + rows * cols]
        k += rows * cols
    return res[:n], jacs


def test_the_four_entries_issue_14_counts_state_their_tangent_form():
    # to_rotvec, local, from_rotvec and slerp_shortest: the derived forms were 2-6x larger than
    # SymForce's (bench/tangentbench.py); the stated ones are the Lie identities
    assert {spec.TANGENT_OPS[n].base.name for n in STATED} >= {"to_rotvec", "local", "from_rotvec", "slerp_shortest"}


@pytest.mark.parametrize("name", STATED)
def test_stated_tangent_form_matches_the_derivative_of_the_entry(name):
    """The stated form against the same independent derivative, at random unit inputs and at
    the singular points (identity, 1e-300, 1e-10, pi - 1e-6; q and -q): its values and
    Jacobians, not only the derived program the conformance oracle evaluates."""
    op = spec.TANGENT_OPS[name].base
    points = [inputs_for(op) for _ in range(3)]
    points += [singular_inputs(op, label, sign) for label in SINGULAR_ANGLES for sign in (1, -1)]
    for inputs in points:
        with mpmath.workdps(60):
            got_value, jacs = stated_evaluate(op, inputs)
            for g, w in zip(got_value, value(op, inputs)):
                assert abs(g - w) <= AGREE, (name, "value", g, w)
            for key, rows in numeric_tangent_jacobians(op, inputs).items():
                flat = [x for row in rows for x in row]
                scale = max([abs(x) for x in flat] + [mpmath.mpf(1)])
                worst = max(abs(g - w) for g, w in zip(jacs[key], flat)) / scale
                assert worst <= AGREE, (name, key, mpmath.nstr(worst, 5), inputs)


@pytest.mark.parametrize("name", STATED)
def test_stated_tangent_form_float32_build_agrees_to_its_series_truncation(name):
    """The float32 build (its own series thresholds) against the float64 one at the singular
    points: the same function to eps32/1024, far below float32 rounding."""
    op = spec.TANGENT_OPS[name].base
    for label in SINGULAR_ANGLES:
        inputs = singular_inputs(op, label, 1)
        with mpmath.workdps(60):
            v64, j64 = stated_evaluate(op, inputs)
            v32, j32 = stated_evaluate(op, inputs, FLOAT32)
            for a, b in zip(v64 + [x for k in j64 for x in j64[k]], v32 + [x for k in j32 for x in j32[k]]):
                assert abs(a - b) <= 2.0**-33 * max(1, abs(a)), (name, label, a, b)


def test_a_wrong_tangent_form_fails_generation_naming_the_entry():
    """The check is not a formality: J_l^-1 stated for to_rotvec's J_r^-1 (a transposed
    skew part, equal at the identity) fails, and the message names the entry."""
    from spec.lie import log_unit
    from spec.registry import Op

    base = spec.OPS["to_rotvec"]

    def wrong(q):
        h, J = log_unit(q)
        return 2 * h, J.T.matrix()

    fields = {f: getattr(base, f) for f in Op.__dataclass_fields__ if f != "_cache"}
    fields["tangent_form"] = wrong
    with pytest.raises(SpecError, match="spec entry 'to_rotvec': tangent_form"):
        validate(Op(**fields))  # what generation runs on every entry before lowering it


def test_a_tangent_form_that_is_nan_somewhere_fails_the_check_naming_the_entry():
    """A NaN compares false with everything: a stated form that is NaN at a check input
    (log(0) - log(0) at the identity, exactly 0 elsewhere) must fail, not pass unseen."""
    import sympy as sp

    from spec.lie import log_unit
    from spec.registry import Op
    from spec.vocabulary import dot, let

    base = spec.OPS["to_rotvec"]

    def nan_at_identity(q):
        h, J = log_unit(q)
        v = sp.Matrix(q[1:])
        a, b = let(sp.log(dot(v, v))), let(sp.log(dot(v, v)))
        return 2 * h, J.matrix() + (a - b) * sp.ones(3, 3)

    fields = {f: getattr(base, f) for f in Op.__dataclass_fields__ if f != "_cache"}
    fields["tangent_form"] = nan_at_identity
    with pytest.raises(SpecError, match="spec entry 'to_rotvec': tangent_form .* is nan"):
        check_tangent_form(Op(**fields))
