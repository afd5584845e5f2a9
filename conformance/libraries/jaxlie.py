"""jaxlie: jaxlie.SO3 (wxyz parameters) in JAX at float64, with Jacobians.

jaxlie's own Jacobians are tangent-space ones; quatspec's are d out / d in of the flat
parameters, which JAX's forward-mode AD (``jax.jacfwd``) gives for the very function the
adapter calls, so jaxlie's Jacobians are checked too."""

from __future__ import annotations

import numpy as np

from ..contract import contract
from .base import PythonLibrary


class Jaxlie(PythonLibrary):
    title = "jaxlie"
    module = "jaxlie"
    distribution = "jaxlie"
    conventions = {
        "order": "wxyz (same: SO3(wxyz=q))",
        "product": "Hamilton (same)",
        "precision": "jax_enable_x64 (float64)",
        "jacobians": "jax.jacfwd of each mapped function: d out / d in, as quatspec's layout",
    }
    notes = {
        "multiply": "SO3(wxyz=q) @ SO3(wxyz=p)",
        "inverse": "SO3(wxyz=q).inverse() (the conjugate: assumes unit q)",
        "normalize": "SO3(wxyz=q).normalize()",
        "rotate": "SO3(wxyz=q).apply(v)",
        "to_matrix": "SO3(wxyz=q).as_matrix()",
        "from_matrix": "SO3.from_matrix(R) (either sign: compared up to q ~ -q, its Jacobian with it)",
        "from_rotvec": "SO3.exp(r)",
        "to_rotvec": "SO3(wxyz=q).log()",
        "integrate_body": "SO3(wxyz=q) @ SO3.exp(omega dt): body frame",
        "integrate_world": "SO3.exp(omega dt) @ SO3(wxyz=q): world frame",
    }

    # jaxlie's SO3 holds a unit quaternion (its docs: "wxyz: internal parameters, (w, x, y,
    # z) quaternion", every method assumes unit norm: inverse() is the conjugate); from_matrix
    # returns either sign; log() of a quaternion with w < 0 is taken of -q (|r| <= pi) but
    # the docs state no range; nothing on NaN or inf.  Its Jacobians here are jax.jacfwd of
    # formulas that hold on the unit sphere only: compared on its tangent (inputs "unit").
    contract = contract(
        "jaxlie.SO3 documentation",
        inputs="unit",
        nonfinite="undefined",
        sign="either",
        angles="any",
        ops={"normalize": {"inputs": "any"}},
    )

    # why each DEFECT verify finds is one (docs/verify-findings.md)
    findings = {
        "to_rotvec": "jax.jacfwd of SO3.log at an angle of pi (w = 6e-62) gives d r / d w = 0, where the exact "
        "derivative of 2 atan2(|v|, w) v/|v| is -2 along v: its safe branch near w = 0 cuts the dependence on w",
    }

    def functions(self):
        import jax

        jax.config.update("jax_enable_x64", True)
        import jax.numpy as jnp
        import jaxlie

        SO3 = jaxlie.SO3
        mapped = {
            "multiply": (lambda q, p: (SO3(wxyz=q) @ SO3(wxyz=p)).wxyz, ("q", "p")),
            "inverse": (lambda q: SO3(wxyz=q).inverse().wxyz, ("q",)),
            "normalize": (lambda q: SO3(wxyz=q).normalize().wxyz, ("q",)),
            "rotate": (lambda q, v: SO3(wxyz=q).apply(v), ("q", "v")),
            "to_matrix": (lambda q: SO3(wxyz=q).as_matrix(), ("q",)),
            "from_matrix": (lambda R: SO3.from_matrix(R.reshape(3, 3)).wxyz, ("R",)),
            "from_rotvec": (lambda r: SO3.exp(r).wxyz, ("r",)),
            "to_rotvec": (lambda q: SO3(wxyz=q).log(), ("q",)),
            "integrate_body": (lambda q, omega, dt: (SO3(wxyz=q) @ SO3.exp(omega * dt)).wxyz, ("q", "omega", "dt")),
            "integrate_world": (lambda q, omega, dt: (SO3.exp(omega * dt) @ SO3(wxyz=q)).wxyz, ("q", "omega", "dt")),
        }

        def op(name, f, args):
            value = jax.jit(f)
            jac = jax.jit(jax.jacfwd(f, argnums=tuple(range(len(args)))))

            def call(c):
                xs = [jnp.asarray(c[a], dtype=jnp.float64) for a in args]
                out = np.asarray(value(*xs))
                ds = jac(*xs)
                res = {f"d_{a}": np.asarray(d).reshape(out.size, -1) for a, d in zip(args, ds)}
                return {"out": out, **res}

            return call

        return {name: op(name, f, args) for name, (f, args) in mapped.items()}, {}


ADAPTER = Jaxlie
