"""jaxlie: jaxlie.SO3 (wxyz parameters) in JAX at float64, with Jacobians.

jaxlie's own Jacobians are tangent-space ones; quatspec's are d out / d in of the flat
parameters, which JAX's forward-mode AD (``jax.jacfwd``) gives for the very function the
adapter calls, so jaxlie's Jacobians are checked too."""

from __future__ import annotations

import numpy as np

from .base import PythonLibrary, canonical

# ops whose quatspec result is the sign with w >= 0 (jaxlie returns either sign)
CANONICAL_SIGN = ("from_matrix",)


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
        "from_matrix": "SO3.from_matrix(R), then the sign with w >= 0",
        "from_rotvec": "SO3.exp(r)",
        "to_rotvec": "SO3(wxyz=q).log()",
        "integrate_body": "SO3(wxyz=q) @ SO3.exp(omega dt): body frame",
        "integrate_world": "SO3.exp(omega dt) @ SO3(wxyz=q): world frame",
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
            canonical_sign = name in CANONICAL_SIGN
            value = jax.jit(f)
            jac = jax.jit(jax.jacfwd(f, argnums=tuple(range(len(args)))))

            def call(c):
                xs = [jnp.asarray(c[a], dtype=jnp.float64) for a in args]
                out = np.asarray(value(*xs))
                ds = jac(*xs)
                res = {f"d_{a}": np.asarray(d).reshape(out.size, -1) for a, d in zip(args, ds)}
                if canonical_sign and out[0] < 0:  # the sign choice is a convention: flip its derivative too
                    return {"out": canonical(out), **{k: -v for k, v in res.items()}}
                return {"out": out, **res}

            return call

        return {name: op(name, f, args) for name, (f, args) in mapped.items()}, {}


ADAPTER = Jaxlie
