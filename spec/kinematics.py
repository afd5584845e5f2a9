"""Quaternion kinematics: derivatives, angular velocity and integrators (seed section 6)."""

import sympy as sp

from . import relabeling
from .functions import exp_pure
from .registry import Q, S, V, op
from .vocabulary import Norm, conj, hamilton, im, let, magnitude, pow2_rescale, quat


def _pure(w):
    return quat(0, w)


def _qdot_body(q, omega):
    return hamilton(q, _pure(omega)) / 2


def _normalized(q):
    q = let(q)
    return q / let(magnitude(*q))


def _rescaled(q):
    """2^k q with an exact power of two bringing a subnormal or 1e+-300 q near norm 1: the
    normalized integrators are invariant under scaling q (the step is linear in q), and
    the step must not be computed in gradual underflow (only ~44 bits at 1e-310)."""
    return let(pow2_rescale(list(q)) * q)


def _rk4(f, q, dt):
    # classical RK4 with omega held constant over the step
    k1 = let(f(q))
    k2 = let(f(q + dt / 2 * k1))
    k3 = let(f(q + dt / 2 * k2))
    k4 = let(f(q + dt * k3))
    return q + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


SMOOTH = "none: polynomial, defined and smooth everywhere"
OMEGA_SING = "dt = 0 gives inf/NaN (IEEE division); smooth elsewhere"
INTEG_SING = "q = 0 gives NaN (normalization of zero); smooth elsewhere"
ANGLE_CONDITIONING = lambda q, omega, dt: Norm(*omega) * sp.Abs(dt) / 2

# A world-frame entry is its body-frame twin in the mirror (spec.relabeling): for a pure w,
# conj(q (x) w) = conj(w) (x) conj(q) = (-w) (x) conj(q), so q solves the world-frame
# equation qdot = 1/2 w (x) q exactly when conj(q) solves the body-frame one with -w, and each
# step (Euler, RK4, exponential) maps the same way.  Conjugating and negating are exact.
CONJUGATE = ((0, 1), (1, -1), (2, -1), (3, -1))
NEGATED = ((0, -1), (1, -1), (2, -1))


def _world(body: str) -> relabeling.Relabeling:
    """The world-frame entry of body-frame entry ``body``: conj(body(conj(q), -omega, ...))."""
    return relabeling.Relabeling(body, inputs=(("q", CONJUGATE), ("omega", NEGATED)), outputs=(("out", CONJUGATE),))


@op(
    doc="qdot = 1/2 q (x) (0, omega) for body-frame angular velocity omega (rad/s).",
    eq="16",
    formula=r"\dot{\mathbf q} = \tfrac12\,\mathbf q \otimes \bar{\boldsymbol\omega}",
    inputs={"q": Q, "omega": V},
    outputs={"out": Q},
    tol=4,
    singular=SMOOTH,
    finite_domain={"values": (), "jacobians": ()},
)
def qdot_body(q, omega):
    return _qdot_body(q, omega)


relabeling.register(
    _world("qdot_body"),
    name="qdot_world",
    doc="qdot = 1/2 (0, omega) (x) q for world-frame angular velocity omega (rad/s).",
    eq="17",
    formula=r"\dot{\mathbf q} = \tfrac12\,\bar{\boldsymbol\omega} \otimes \mathbf q",
    tol=4,
    singular=SMOOTH,
    finite_domain={"values": (), "jacobians": ()},
)


@op(
    doc="Body-frame omega ~ 2 Im(q0* (x) q1) / dt from two samples dt apart (errors against 2|q0||q1|/|dt|).",
    eq="18",
    formula=r"\boldsymbol\omega = \frac{2}{\Delta t}\operatorname{Im}(\mathbf q_0^* \otimes \mathbf q_1)",
    inputs={"q0": Q, "q1": Q, "dt": S},
    outputs={"out": V},
    tol=4,
    singular=OMEGA_SING,
    error_scale=lambda q0, q1, dt: 2 * Norm(*q0) * Norm(*q1) / sp.Abs(dt),
)
def omega_body(q0, q1, dt):
    return 2 * im(hamilton(conj(q0), q1)) / dt


@op(
    doc="World-frame omega ~ 2 Im(q1 (x) q0*) / dt from two samples dt apart (errors against 2|q0||q1|/|dt|).",
    eq="19",
    formula=r"\boldsymbol\omega = \frac{2}{\Delta t}\operatorname{Im}(\mathbf q_1 \otimes \mathbf q_0^*)",
    inputs={"q0": Q, "q1": Q, "dt": S},
    outputs={"out": V},
    tol=4,
    singular=OMEGA_SING,
    error_scale=lambda q0, q1, dt: 2 * Norm(*q0) * Norm(*q1) / sp.Abs(dt),
)
def omega_world(q0, q1, dt):
    return 2 * im(hamilton(q1, conj(q0))) / dt


@op(
    doc="Exponential-map step q (x) exp((0, omega dt/2)) for body-frame omega; exact for constant omega, keeps |q|.",
    eq="20",
    formula=r"\mathrm{out} = \mathbf q \otimes \exp\left(\overline{\boldsymbol\omega\,\Delta t/2}\right)",
    inputs={"q": Q, "omega": V, "dt": S},
    outputs={"out": Q},
    represents={"out": "unit-quaternion"},
    tol=8,
    singular="none: smooth everywhere (series for small |omega dt|)",
    # the rotation angle |omega dt|/2 is known to its own size in eps
    conditioning=ANGLE_CONDITIONING,
    tangent_jacobians=True,
)
def integrate_body(q, omega, dt):
    return hamilton(q, exp_pure(omega * dt / 2))


# not a relabeling of integrate_body: its tangent Jacobians are derived from its own
# program, whose products the group's chain rule differentiates (spec.tangent_program); through
# conjugations the derivation would read omega where the exact d_q is the identity (a NaN omega
# would make d_q NaN)
@op(
    doc="Exponential-map step exp((0, omega dt/2)) (x) q for world-frame omega; exact for constant omega, keeps |q|.",
    eq="20",
    formula=r"\mathrm{out} = \exp\left(\overline{\boldsymbol\omega\,\Delta t/2}\right) \otimes \mathbf q",
    inputs={"q": Q, "omega": V, "dt": S},
    outputs={"out": Q},
    represents={"out": "unit-quaternion"},
    tol=8,
    singular="none: smooth everywhere (series for small |omega dt|)",
    # the rotation angle |omega dt|/2 is known to its own size in eps
    conditioning=ANGLE_CONDITIONING,
    tangent_jacobians=True,
)
def integrate_world(q, omega, dt):
    return hamilton(exp_pure(omega * dt / 2), q)


@op(
    doc="Explicit Euler step q + dt qdot_body(q, omega), then normalized (unit output).",
    eq="16",
    formula=r"\mathbf q_1 = \mathbf q + \Delta t\,\tfrac12\,\mathbf q \otimes \bar{\boldsymbol\omega}, \quad \mathrm{out} = \mathbf q_1 / \|\mathbf q_1\|",
    inputs={"q": Q, "omega": V, "dt": S},
    outputs={"out": Q},
    represents={"out": "unit-quaternion"},
    tol=8,
    singular=INTEG_SING,
)
def integrate_euler_body(q, omega, dt):
    q = _rescaled(q)
    return _normalized(q + dt * _qdot_body(q, omega))


relabeling.register(
    _world("integrate_euler_body"),
    name="integrate_euler_world",
    doc="Explicit Euler step q + dt qdot_world(q, omega), then normalized (unit output).",
    eq="17",
    formula=r"\mathbf q_1 = \mathbf q + \Delta t\,\tfrac12\,\bar{\boldsymbol\omega} \otimes \mathbf q, \quad \mathrm{out} = \mathbf q_1 / \|\mathbf q_1\|",
    represents={"out": "unit-quaternion"},
    tol=8,
    singular=INTEG_SING,
)


@op(
    doc="Classical RK4 step of qdot_body with omega constant over the step, then normalized.",
    eq="16",
    formula=r"f(\mathbf x) = \tfrac12\,\mathbf x \otimes \bar{\boldsymbol\omega}; \ k_1 = f(\mathbf q),\ k_2 = f(\mathbf q + \tfrac{\Delta t}{2}k_1),\ k_3 = f(\mathbf q + \tfrac{\Delta t}{2}k_2),\ k_4 = f(\mathbf q + \Delta t\,k_3); \ \mathbf q_1 = \mathbf q + \tfrac{\Delta t}{6}(k_1 + 2k_2 + 2k_3 + k_4),\ \mathrm{out} = \mathbf q_1 / \|\mathbf q_1\|",
    inputs={"q": Q, "omega": V, "dt": S},
    outputs={"out": Q},
    represents={"out": "unit-quaternion"},
    tol=8,
    singular=INTEG_SING,
)
def integrate_rk4_body(q, omega, dt):
    q = _rescaled(q)
    return _normalized(_rk4(lambda x: _qdot_body(x, omega), q, dt))


relabeling.register(
    _world("integrate_rk4_body"),
    name="integrate_rk4_world",
    doc="Classical RK4 step of qdot_world with omega constant over the step, then normalized.",
    eq="17",
    formula=r"f(\mathbf x) = \tfrac12\,\bar{\boldsymbol\omega} \otimes \mathbf x; \ k_1 = f(\mathbf q),\ k_2 = f(\mathbf q + \tfrac{\Delta t}{2}k_1),\ k_3 = f(\mathbf q + \tfrac{\Delta t}{2}k_2),\ k_4 = f(\mathbf q + \Delta t\,k_3); \ \mathbf q_1 = \mathbf q + \tfrac{\Delta t}{6}(k_1 + 2k_2 + 2k_3 + k_4),\ \mathrm{out} = \mathbf q_1 / \|\mathbf q_1\|",
    represents={"out": "unit-quaternion"},
    tol=8,
    singular=INTEG_SING,
)
