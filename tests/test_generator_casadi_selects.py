"""The CasADi printer negates each named condition once (generator/targets/casadi:
Printer._select, definitions): CasADi's if_else(c, a, b) adds a new !c node per call unless
c is itself a negation, so selects read <name>_not instead of making their own."""

import casadi as ca
import sympy as sp

import quatspec.casadi as qc
from generator.targets.casadi import Printer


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


def test_a_negation_is_defined_once_before_its_first_reader():
    printer = Printer()
    c = sp.Symbol("c")
    a, b = printer.doprint(sp.Piecewise((1, c), (2, True))), printer.doprint(sp.Piecewise((3, sp.Not(c)), (4, True)))
    assert (a, b) == ("ca.if_else(c_not, 2.0, 1.0)", "ca.if_else(c_not, 3.0, 4.0)")
    assert printer.definitions() == ["c_not = ca.logic_not(c)"] and printer.definitions() == []
