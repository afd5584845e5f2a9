"""Low-level quaternion algebra (seed sections 2 and 4, plus eq. 14)."""

import sympy as sp

from .registry import Q, S, V, op
from .vocabulary import Norm, conj, current_build, dot, guard, hamilton, im, let, magnitude, ordinary_case, quat, where

EXACT = "none: polynomial in its inputs, defined and smooth everywhere"


@op(
    doc="Promote v = (x, y, z) to the pure quaternion (0, x, y, z).",
    eq="3",
    formula=r"\mathrm{out} = \bar{\mathbf v} = (0,\ v_x,\ v_y,\ v_z)",
    inputs={"v": V},
    outputs={"out": Q},
    tol=0,
    singular=EXACT,
    finite_domain={"values": (), "jacobians": ()},
)
def pure(v):
    return quat(0, v)


@op(
    doc="Vector (imaginary) part (x, y, z) of q = (w, x, y, z).",
    eq="4",
    formula=r"\mathrm{out} = \operatorname{Im}\mathbf q = (q_x,\ q_y,\ q_z)",
    inputs={"q": Q},
    outputs={"out": V},
    tol=0,
    singular=EXACT,
    finite_domain={"values": (), "jacobians": ()},
)
def vec(q):
    return im(q)


@op(
    doc="-q, the same rotation as q for unit q.",
    eq="6",
    formula=r"\mathrm{out} = -\mathbf q = (-q_w,\ -q_x,\ -q_y,\ -q_z)",
    inputs={"q": Q},
    outputs={"out": Q},
    represents={"out": "unit-quaternion"},
    tol=0,
    singular=EXACT,
    finite_domain={"values": (), "jacobians": ()},
)
def negate(q):
    return -q


@op(
    doc="Componentwise q + p (any quaternions).",
    eq="7",
    formula=r"\mathrm{out} = \mathbf q + \mathbf p",
    inputs={"q": Q, "p": Q},
    outputs={"out": Q},
    tol=1,
    singular=EXACT,
    finite_domain={"values": (), "jacobians": ()},
)
def add(q, p):
    return q + p


@op(
    doc="Componentwise q - p (any quaternions).",
    eq="7",
    formula=r"\mathrm{out} = \mathbf q - \mathbf p",
    inputs={"q": Q, "p": Q},
    outputs={"out": Q},
    tol=1,
    singular=EXACT,
    finite_domain={"values": (), "jacobians": ()},
)
def sub(q, p):
    return q - p


@op(
    doc="s * q for a real scalar s (division is scale by 1/s).",
    eq="7",
    formula=r"\mathrm{out} = s\,\mathbf q",
    inputs={"q": Q, "s": S},
    outputs={"out": Q},
    tol=1,
    singular=EXACT,
    finite_domain={"values": (), "jacobians": ()},
)
def scale(q, s):
    return s * q


@op(
    doc="Conjugate (w, -x, -y, -z); the inverse for unit q.",
    eq="8",
    formula=r"\mathrm{out} = \mathbf q^* = (q_w,\ -q_x,\ -q_y,\ -q_z)",
    inputs={"q": Q},
    outputs={"out": Q},
    represents={"out": "unit-quaternion"},
    tol=0,
    singular=EXACT,
    finite_domain={"values": (), "jacobians": ()},
)
def conjugate(q):
    return conj(q)


@op(
    doc="|q| = sqrt(w^2 + x^2 + y^2 + z^2), scaled so it neither overflows nor underflows.",
    eq="9",
    formula=r"\mathrm{out} = \|\mathbf q\| = \sqrt{q_w^2 + q_x^2 + q_y^2 + q_z^2}",
    inputs={"q": Q},
    outputs={"out": S},
    tol=2,
    singular="value defined everywhere; Jacobian q/|q| is undefined at q = 0 (NaN there)",
    finite_domain={"values": ()},
)
def norm(q):
    return magnitude(*q)


@op(
    doc="Euclidean dot product q . p of two quaternions (errors measured against |q||p|).",
    eq="24",
    formula=r"\mathrm{out} = \mathbf q \cdot \mathbf p = q_w p_w + q_x p_x + q_y p_y + q_z p_z",
    inputs={"q": Q, "p": Q},
    outputs={"out": S},
    tol=4,
    singular=EXACT,
    error_scale=lambda q, p: Norm(*q) * Norm(*p),
    finite_domain={"values": (), "jacobians": ()},
    name="dot",
)
def dot_product(q, p):
    return dot(q, p)


@op(
    doc="Hamilton product q (x) p, scalar first: applies p first, then q.",
    eq="14",
    formula=r"\mathrm{out} = \mathbf q \otimes \mathbf p = \begin{pmatrix} q_w p_w - \vec q \cdot \vec p \\ q_w \vec p + p_w \vec q + \vec q \times \vec p \end{pmatrix}",
    inputs={"q": Q, "p": Q},
    outputs={"out": Q},
    represents={"out": "unit-quaternion"},
    tol=4,
    singular=EXACT,
    finite_domain={"values": (), "jacobians": ()},
    tangent_jacobians=True,
)
def multiply(q, p):
    return hamilton(q, p)


@op(
    doc="q / |q| (unit quaternion along q); the zero quaternion gives NaN.",
    eq=None,
    formula=r"\mathrm{out} = \hat{\mathbf q} = \mathbf q / \|\mathbf q\|",
    inputs={"q": Q},
    outputs={"out": Q},
    represents={"out": "unit-quaternion"},
    tol=4,
    singular="undefined at q = 0: every output is NaN (0/0)",
    finite_domain={"values": ("q",)},
)
def normalize(q):
    n = let(magnitude(*q))
    return q / n


@op(
    doc="Multiplicative inverse q* / |q|^2 of any nonzero q (equals conjugate for unit q).",
    eq=None,
    formula=r"\mathrm{out} = \mathbf q^{-1} = \mathbf q^* / \|\mathbf q\|^2",
    inputs={"q": Q},
    outputs={"out": Q},
    represents={"out": "unit-quaternion"},
    tol=4,
    singular="undefined at q = 0: every output is NaN (0/0)",
    tangent_jacobians=True,
)
def inverse(q):
    n2 = let(dot(q, q))
    # q*/|q|^2 with one rounding in |q|^2 where it neither under- nor overflows; through
    # the (hypot-scaled) norm twice elsewhere
    lim = sp.Integer(2) ** ((current_build().fmt.emax + 1) * 7 // 8)  # float64: 2^896
    in_range = ordinary_case(sp.And(n2 > 1 / lim, n2 < lim))
    n = let(magnitude(*guard(q, sp.Not(in_range), sp.Matrix([1, 0, 0, 0]))))
    return where(in_range, conj(q) / guard(n2, in_range, 1), conj(q) / n / n, why="|q|^2 in range: one rounding")
