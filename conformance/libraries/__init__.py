"""Shipped adapters for other quaternion libraries, each with its convention mapping.

Each adapter maps quatspec's conventions (scalar-first wxyz, Hamilton product, active
rotation, body/world angular velocity, half-angle distances, literal vs shortest slerp)
onto the library's and calls the library's own public function for the op; ops the
library has no function for are "not provided".  The mapping changes only conventions
(component order, frame, full vs half angle, the sign of from_matrix's result), never
numerics: whatever the library computes is what is compared with the vectors.  An
adapter may also declare :class:`conformance.claims.Claim` s: conventions its
library's documentation states, which verify checks against what the code does.

Python libraries run in verify's worker process (conformance.verify.worker), never in
verify itself; Eigen is a C++ program speaking the same protocol.
"""

from __future__ import annotations

import importlib

# name -> module of conformance.libraries defining ADAPTER (a PythonLibrary subclass, or
# a function (timeout) -> Implementation for programs)
ADAPTERS = {
    "rowan": "rowan",
    "scipy": "scipy_rotation",
    "numpy-quaternion": "numpy_quaternion",
    "pyquaternion": "pyquaternion",
    "transforms3d": "transforms3d",
    "pytransform3d": "pytransform3d",
    "jaxlie": "jaxlie",
    "eigen": "eigen",
}


def adapter(name):
    """The ADAPTER of shipped adapter ``name`` (KeyError if there is none)."""
    return importlib.import_module(f"{__name__}.{ADAPTERS[name]}").ADAPTER
