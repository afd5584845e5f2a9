"""Uniform random rotations (seed section 9)."""

import sympy as sp

from .registry import Q, op


@op(
    doc="Shoemake's uniform unit quaternion from r1, r2, r3 in [0, 1), components in the seed's order (w, x, y, z).",
    eq="26",
    formula=r"\mathrm{out} = \left(\sqrt{1 - r_1}\sin 2\pi r_2,\ \sqrt{1 - r_1}\cos 2\pi r_2,\ \sqrt{r_1}\sin 2\pi r_3,\ \sqrt{r_1}\cos 2\pi r_3\right)",
    inputs={"r1": (), "r2": (), "r3": ()},
    outputs={"out": Q},
    represents={"out": "unit-quaternion"},
    tol=8,
    singular="d/dr1 is unbounded at r1 = 0 and r1 = 1 (sqrt); r1 outside [0, 1] gives NaN",
)
def random_uniform(r1, r2, r3):
    a = sp.sqrt(1 - r1)
    b = sp.sqrt(r1)
    t2 = 2 * sp.pi * r2
    t3 = 2 * sp.pi * r3
    return sp.Matrix([a * sp.sin(t2), a * sp.cos(t2), b * sp.sin(t3), b * sp.cos(t3)])
