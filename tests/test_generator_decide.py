"""generator.schedule: inside a branch, what its condition decides.

A branch on a named condition k (k = x >= y) knows k in each arm, and with it k's
definition: a guard may test the comparison itself inside a compound condition (a guard
on Or(series side, x >= y) where the branch tests k), and it is decided in the arm too
instead of being tested again.  Deciding it took 2 to 9 operations out of to_rotvec,
local, the Euler conversions, the Lie Jacobians and slerp_shortest's tangent form."""

import sympy as sp

from generator.schedule import Branch, Stmt, schedule

x, y = sp.symbols("x y", real=True)


def test_a_branch_on_a_named_condition_decides_a_guard_that_holds_the_comparison():
    """g is guarded on Or(small, x >= y) and read only where k = (x >= y) is false; with
    small known false (an enclosing branch), g is its argument y in that arm, not a re-test
    of x >= y (generator.schedule._closure)."""
    small, k, g, r = sp.symbols("small k g r")
    items = [
        Stmt(k, x >= y),
        Stmt(g, sp.Piecewise((0, sp.Or(small, x >= y)), (y, True))),
        Stmt(r, sp.Piecewise((sp.sin(x), k), (sp.acos(g), True))),
    ]
    out = schedule(items, {r}, known={small: False})
    (branch,) = [it for it in out if isinstance(it, Branch)]
    assert branch.cond == k
    guard = {it.sym: it.expr for it in branch.other if isinstance(it, Stmt)}
    assert guard.get(g) == y, branch.other
