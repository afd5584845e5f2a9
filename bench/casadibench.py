"""CasADi: SX instruction counts of quatspec.casadi against liecasadi, op by op, and
CasADi's own AD Jacobian of each value (what IPOPT differentiates)."""

from __future__ import annotations

import importlib
import importlib.util
from dataclasses import dataclass


@dataclass(frozen=True)
class Pair:
    label: str  # row label in the report
    quatspec: str  # quatspec.casadi operation
    liecasadi: str | None  # key of liecasadi_exprs, None: no counterpart


# The issue-9 goals are judged on the rows whose label is a quatspec op name; the
# "(vs ...)" rows set the op beside the liecasadi function that computes the same quantity
# (liecasadi's log is a rotation vector, its exp takes one).
PAIRS = (
    Pair("multiply", "multiply", "multiply"),
    Pair("rotate", "rotate", "rotate"),
    Pair("to_matrix", "to_matrix", "to_matrix"),
    Pair("log", "log", "log"),
    Pair("to_rotvec (vs SO3.log)", "to_rotvec", "log"),
    Pair("exp", "exp", "exp"),
    Pair("from_rotvec (vs SO3Tangent.exp)", "from_rotvec", "exp"),
    Pair("integrate_body", "integrate_body", "integrate_body"),
    Pair("attitude_error_vec", "attitude_error_vec", "attitude_error_vec"),
    Pair("slerp_shortest", "slerp_shortest", None),
)
GOAL_OPS = ("multiply", "rotate", "to_matrix", "log", "exp", "integrate_body")


def _counts(ca, ins, out):
    """(value, AD Jacobian of the value with respect to every input) SX instructions."""
    f = ca.Function("f", ins, [out])
    jac = ca.jacobian(out, ca.vertcat(*[ca.vec(x) for x in ins]))
    return f.n_instructions(), ca.Function("j", ins, [jac]).n_instructions()


def liecasadi_exprs(ca):
    """key -> (SX inputs, liecasadi expression of them); liecasadi stores xyzw."""
    from liecasadi import SO3, SO3Tangent

    q, p, v, dt = ca.SX.sym("q", 4), ca.SX.sym("p", 4), ca.SX.sym("v", 3), ca.SX.sym("dt")
    return {
        "multiply": ([q, p], lambda: (SO3(xyzw=q) * SO3(xyzw=p)).as_quat().coeffs()),
        "rotate": ([q, v], lambda: SO3(xyzw=q).act(v)),
        "to_matrix": ([q], lambda: ca.vec(SO3(xyzw=q).as_matrix())),
        "log": ([q], lambda: SO3(xyzw=q).log().vec),
        "exp": ([v], lambda: SO3Tangent(v).exp().as_quat().coeffs()),
        # right-plus: q (x) exp(omega dt), the body-frame step (as in bench/ocpbench.py)
        "integrate_body": ([q, v, dt], lambda: (SO3(xyzw=q) + SO3Tangent(v * dt)).as_quat().coeffs()),
        "attitude_error_vec": ([q, p], lambda: (SO3(xyzw=p).inverse() * SO3(xyzw=q)).as_quat().coeffs()[:3]),
        # liecasadi's slerp(q, p, n) returns n samples: no elementwise t to compare
    }


def liecasadi_counts(ca) -> dict:
    out: dict[str, object] = {}
    for key, (ins, make) in liecasadi_exprs(ca).items():
        try:
            out[key] = _counts(ca, ins, make())
        except Exception as exc:  # an anchor's API drifting must not sink the run
            out[key] = f"{type(exc).__name__}: {exc}"[:80]
    return out


def quatspec_counts(ca) -> dict | None:
    """op -> (value, CasADi AD Jacobian, spec `_with_jacobians`) SX instructions; None without the target."""
    if importlib.util.find_spec("quatspec.casadi") is None:
        return None
    qc = importlib.import_module("quatspec.casadi")
    out: dict[str, object] = {}
    for op in sorted({p.quatspec for p in PAIRS}):
        try:
            f = qc.function(op)
            ins = [ca.SX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
            val = ca.vertcat(*[ca.vec(o) for o in f.call(ins)])
            _, ad = _counts(ca, ins, val)
            out[op] = (f.n_instructions(), ad, qc.function(op + "_with_jacobians").n_instructions())
        except Exception as exc:
            out[op] = f"{type(exc).__name__}: {exc}"[:80]
    return out


def run(log=print) -> dict:
    try:
        import casadi as ca
    except ImportError:
        return {"error": "casadi not installed"}
    log("  CasADi: liecasadi and quatspec.casadi SX instruction counts")
    try:
        lie: dict = liecasadi_counts(ca)
    except ImportError as exc:
        lie = {"error": str(exc)}
    return {"liecasadi": lie, "quatspec": quatspec_counts(ca)}
