"""The CasADi printer negates each named condition once (generator/targets/casadi:
Printer._select, negations): CasADi's if_else(c, a, b) adds a new !c node per call unless c
is itself a negation, so selects read <name>_not instead of making their own."""

import pytest

ca = pytest.importorskip("casadi")
qc = pytest.importorskip("quatspec.casadi")

from generator.targets.casadi import negations  # noqa: E402


def _ops(f):
    names = {getattr(ca, n): n for n in dir(ca) if n.startswith("OP_")}
    return [names[f.instruction_id(k)] for k in range(f.n_instructions())]


def test_one_negation_per_named_condition():
    # integrate_body's exp map has one named condition (|w dt/2|^2 below the series
    # threshold) read by three selects: the guard of sqrt, cos and sin(a)/a
    q, w, dt = ca.SX.sym("q", 4), ca.SX.sym("w", 3), ca.SX.sym("dt")
    f = ca.Function("step", [q, w, dt], [qc.integrate_body(q, w, dt)])
    ops = _ops(f)
    assert ops.count("OP_IF_ELSE_ZERO") == 6
    assert ops.count("OP_NOT") == 1


def test_negated_conditions_follow_their_definition():
    body = ["t0 = ca.lt(q_0, 1.0)", "t1 = ca.if_else(t0_not, q_1, 0.0)"]
    assert negations(body, {"t0"}) == [body[0], "t0_not = ca.logic_not(t0)", body[1]]
    with pytest.raises(AssertionError, match="t7"):
        negations(body, {"t0", "t7"})
