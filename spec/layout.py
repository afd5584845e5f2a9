"""Storage order: quaternions stored scalar last, (x, y, z, w), as scipy (by default), ROS
messages, Eigen's coefficients and Sophus keep them.  The spec is scalar first everywhere
else; these two permutations convert at the boundary (the Python packages also take
``scalar_first=False`` on every operation)."""

import sympy as sp

from .registry import Q, op

EXACT = "none: a permutation, exact everywhere"


@op(
    doc="The scalar-first quaternion (w, x, y, z) stored scalar last: (x, y, z, w); exact.",
    eq=None,
    formula=r"\mathrm{out} = (q_x,\ q_y,\ q_z,\ q_w)",
    inputs={"q": Q},
    outputs={"out": Q},
    tol=0,
    singular=EXACT,
    finite_domain={"values": (), "jacobians": ()},
    layout_fixed=True,
)
def to_xyzw(q):
    return sp.Matrix([q[1], q[2], q[3], q[0]])


@op(
    doc="A quaternion stored scalar last, q = (x, y, z, w), in the spec's scalar-first order (w, x, y, z); exact.",
    eq=None,
    formula=r"\mathrm{out} = (q_3,\ q_0,\ q_1,\ q_2) \quad \text{for}\ \mathbf q = (x, y, z, w)",
    inputs={"q": Q},
    outputs={"out": Q},
    represents={"out": "unit-quaternion"},
    tol=0,
    singular=EXACT,
    finite_domain={"values": (), "jacobians": ()},
    layout_fixed=True,
)
def from_xyzw(q):
    return sp.Matrix([q[3], q[0], q[1], q[2]])
