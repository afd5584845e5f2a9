"""CasADi: SX instruction counts of quatspec.casadi (when that target exists) against
liecasadi, and spec-derived Jacobians against CasADi's own AD of the same expression."""

from __future__ import annotations

import importlib
import importlib.util

OPS = ["multiply", "rotate", "to_matrix", "log", "exp", "slerp_shortest"]
FIELD_NOTES = {"multiply": (40, 46), "rotate": (63, 117), "to_matrix": (51, 45), "log": (27, 98), "exp": (27, 91)}


def _coeffs(x):
    for attr in ("coeffs", "as_quat"):
        if hasattr(x, attr):
            x = getattr(x, attr)()
    return getattr(x, "vec", x)


def _counts(ca, ins, out):
    f = ca.Function("f", ins, [out])
    jac = ca.jacobian(out, ca.vertcat(*ins))
    return f.n_instructions(), ca.Function("j", ins, [jac]).n_instructions()


def liecasadi_counts():
    import casadi as ca
    from liecasadi import SO3, SO3Tangent

    q, p, v = ca.SX.sym("q", 4), ca.SX.sym("p", 4), ca.SX.sym("v", 3)
    ca.SX.sym("t")
    exprs = {
        "multiply": ([q, p], lambda: _coeffs((SO3(q) * SO3(p)).as_quat())),
        "rotate": ([q, v], lambda: SO3(q).act(v)),
        "to_matrix": ([q], lambda: ca.vec(SO3(q).as_matrix())),
        "log": ([q], lambda: _coeffs(SO3(q).log())),
        "exp": ([v], lambda: _coeffs(SO3Tangent(v).exp().as_quat())),
        # liecasadi slerp(q, p, n) returns n samples: no elementwise t to compare
    }
    out = {}
    for op, (ins, make) in exprs.items():
        try:
            out[op] = _counts(ca, ins, make())
        except Exception as exc:  # API differences: record, do not fail the run
            out[op] = f"{type(exc).__name__}: {exc}"[:80]
    return out


def quatspec_counts():
    """(value, spec Jacobian or None, CasADi AD Jacobian) per op; None if no target."""
    if importlib.util.find_spec("quatspec.casadi") is None:
        return None
    import casadi as ca

    qc = importlib.import_module("quatspec.casadi")
    out = {}
    for op in OPS:
        try:
            f = qc.function(op)
            ins = [ca.SX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
            val = ca.vertcat(*[ca.vec(o) for o in f.call(ins)])
            ad = ca.Function("ad", ins, [ca.jacobian(val, ca.vertcat(*[ca.vec(x) for x in ins]))]).n_instructions()
            spec_jac = None
            try:
                fj = qc.function(op + "_with_jacobians")
                spec_jac = fj.n_instructions()
            except Exception:
                pass
            out[op] = (f.n_instructions(), spec_jac, ad)
        except Exception as exc:
            out[op] = f"{type(exc).__name__}: {exc}"[:80]
    return out


def run(log=print) -> dict:
    try:
        import casadi  # noqa: F401
    except ImportError:
        return {"error": "casadi not installed"}
    log("  CasADi: liecasadi and quatspec.casadi instruction counts")
    try:
        lie = liecasadi_counts()
    except ImportError as exc:
        lie = {"error": str(exc)}
    return {"liecasadi": lie, "quatspec": quatspec_counts()}
