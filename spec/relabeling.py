"""Entries that are another entry read in another basis: a relabeling of its components.

Some entries are one program with a parameter that only permutes and negates components:
``to_euler_intrinsic_zyx`` is ``to_euler_intrinsic_xyz`` of the quaternion with its vector
components reordered and one of them negated; ``integrate_rk4_world`` is the conjugate of
``integrate_rk4_body`` of the conjugate quaternion and -omega; ``left_jacobian(r)`` is
``right_jacobian(-r)``.  Reordering and negating are exact in floating point, so such an
entry is written once: as its *base* entry and a :class:`Relabeling` saying, for each input,
which component of the entry's argument (with which sign) each component of the base's
argument is, and for each output, which component of the base's output (with which sign)
each of the entry's components is.

The entry's program (what its vectors are computed from) is the base's program on the
relabeled inputs, built by :meth:`Relabeling.build`; a target prints the entry as a call of
the base's function, and its Jacobians are the base's with rows and columns relabeled the
same way, which is exact too: d out_i / d x_j = s_i s_k d base_out[r_i] / d y_k for the one
base component y_k = s_k x_j.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from . import registry
from .errors import SpecError

# a component map: per component (flat, row-major) of the argument it describes, the index
# of the component it is taken from and the sign it is taken with
ComponentMap = tuple[tuple[int, int], ...]


@dataclass(frozen=True)
class Relabeling:
    """The entry is entry ``base`` with its arguments relabeled.

    ``inputs``: ``((input name, map), ...)``: base component k of that input is
    ``sign * x[index]`` for ``(index, sign) = map[k]`` of the entry's argument x.
    ``outputs``: ``((output name, map), ...)``: the entry's component i of that output is
    ``sign * base_out[index]``.  An argument not listed is passed unchanged.  The entry has
    the base's arguments (names and shapes, in order).
    ``singular_tags``: the conformance case tags (conformance.inputs) of the entry's own
    singular points, where the relabeling decides which side of a lock or a cut an output
    lands on: its vectors keep every such case and a sample of the others, the base's keep
    every case (conformance.cases).
    """

    base: str
    inputs: tuple = ()
    outputs: tuple = ()
    singular_tags: tuple = ()

    def base_op(self):
        return registry.REGISTRY[self.base]

    def input_map(self, name: str, size: int) -> ComponentMap:
        """Per base component of input ``name``: (entry component, sign)."""
        return dict(self.inputs).get(name, tuple((i, 1) for i in range(size)))

    def output_map(self, name: str, size: int) -> ComponentMap:
        """Per entry component of output ``name``: (base component, sign)."""
        return dict(self.outputs).get(name, tuple((i, 1) for i in range(size)))

    def input_inverse(self, name: str, size: int) -> ComponentMap:
        """Per entry component j of input ``name``: (the base component k that reads it, its
        sign): what a Jacobian's column j is taken from."""
        return inverse(self.input_map(name, size))

    def build(self, *args):
        """The entry's outputs: the base entry of the relabeled arguments, relabeled."""
        base = self.base_op()
        mapped = []
        for a, x in zip(base.inputs, args):
            flat = list(x) if isinstance(x, sp.MatrixBase) else [x]
            comps = [sign * flat[j] for j, sign in self.input_map(a.name, a.size)]
            mapped.append(_shaped(a.shape, comps))
        res = base(*mapped)
        res = res if isinstance(res, tuple) else (res,)
        out = []
        for a, r in zip(base.outputs, res):
            flat = list(r) if isinstance(r, sp.MatrixBase) else [r]
            comps = [sign * flat[i] for i, sign in self.output_map(a.name, a.size)]
            out.append(_shaped(a.shape, comps))
        return out[0] if len(out) == 1 else tuple(out)


def inverse(m: ComponentMap) -> ComponentMap:
    """The signed permutation undoing ``m``: component j of the result is (k, sign) where
    ``m[k] = (j, sign)`` (a sign is its own inverse)."""
    undo = {j: (k, sign) for k, (j, sign) in enumerate(m)}
    return tuple(undo[j] for j in range(len(m)))


def _shaped(shape, comps):
    """Flat components as the value of an argument of ``shape``: a scalar, an n x 1 Matrix
    or an r x c one."""
    if shape == ():
        return comps[0]
    return sp.Matrix(shape[0], shape[1] if len(shape) == 2 else 1, comps)


def _is_signed_permutation(m, size) -> bool:
    return len(m) == size and sorted(j for j, _ in m) == list(range(size)) and all(sign in (1, -1) for _, sign in m)


def register(relabeling: Relabeling, *, name: str, **entry):
    """Register entry ``name`` as ``relabeling`` of its base (an entry registered before it),
    with the other fields of :func:`spec.registry.op` (its inputs and outputs are the base's)."""
    base = registry.REGISTRY.get(relabeling.base)
    if base is None:
        raise SpecError(name, f"relabeling of {relabeling.base!r}: the base must be registered first")
    if base.relabeling is not None:
        raise SpecError(name, f"relabeling of {relabeling.base!r}, itself a relabeling: name its base")
    for what, args, maps in (("input", base.inputs, relabeling.inputs), ("output", base.outputs, relabeling.outputs)):
        sizes = {a.name: a.size for a in args}
        for arg, m in maps:
            if arg not in sizes or not _is_signed_permutation(m, sizes[arg]):
                raise SpecError(name, f"{what} {arg!r}: a signed permutation of the base's {what} components")
    if entry.get("tangent_jacobians"):
        # the tangent program is derived from the entry's own program, differentiating its
        # products by the group's chain rule; through the relabeling's conjugations it would
        # read arguments the exact tangent Jacobian does not depend on (NaN for NaN ones)
        raise SpecError(name, "a relabeling has no tangent Jacobians of its own: define the entry directly")
    inputs = {a.name: a.shape for a in base.inputs}
    outputs = {a.name: a.shape for a in base.outputs}

    def build(*args):
        return relabeling.build(*args)

    build.__module__ = _caller_module()
    build.__qualname__ = build.__name__ = name
    registry.op(name=name, inputs=inputs, outputs=outputs, relabeling=relabeling, **entry)(build)


def _caller_module() -> str:
    """The module of the spec file calling :func:`register` (its entry's group)."""
    import sys

    frame = sys._getframe(2)
    return frame.f_globals["__name__"]
