"""One value program: ``<op>`` and the value part of ``<op>_with_jacobians`` give the same
bits for every input, in every target and call style.

The lowering shares the value statements between the two functions (generator/lower.py);
these tests hold every printed form to it, over the equality inputs (tests/_equality.py:
random rows at every magnitude, then every conformance vector case's inputs, bad ones
included):

- C: ``qs_<op>`` against ``qs_<op>_with_jacobians`` with no Jacobian requested (all NULL),
  every Jacobian, and each single one (any d_<arg> may be NULL);
- NumPy, compiled kernels and pure NumPy: ``quatspec.<op>`` against the first results of
  ``quatspec.<op>_with_jacobians``;
- CasADi: the SX and MX Functions evaluated numerically (``Function.map`` over all rows),
  and the expression style on DM numbers (a sample of rows: one call per row).
"""

import numpy as np
import pytest
from _equality import (
    OPS,
    VALUE,
    all_jacobians,
    assert_same_bits,
    casadi_args,
    casadi_dm_row,
    casadi_rows,
    inputs_for,
    rows,
    spread,
)
from conftest import NUMPY_PATHS, numpy_path

import quatspec
import quatspec.casadi as qc
import spec

N_DM = 16  # rows per op for the DM expression style (about 2 ms per call)


def _modes(op):
    """with_jacobians requests: none, every one, and each alone (if there are several)."""
    single = [1 << i for i in range(len(op.inputs))] if len(op.inputs) > 1 else []
    return [0, all_jacobians(op)] + single


def _requested(op, mode):
    names = [f"d_{a.name}" for i, a in enumerate(op.inputs) if (mode >> i) & 1]
    return ", ".join(names) or "no Jacobian (every d_<arg> NULL)"


@pytest.mark.parametrize("name", OPS)
def test_c_with_jacobians_computes_the_value_program(name, rows_driver):
    op = spec.OPS[name]
    ins = inputs_for(name)
    n = len(ins[0])
    want = rows_driver.run(op, VALUE, ins).values(n)
    for mode in _modes(op):
        got = rows_driver.run(op, mode, ins).values(n)
        assert_same_bits(op, ins, want, got, f"qs_{name} vs qs_{name}_with_jacobians requesting {_requested(op, mode)}")


def _aliases(name):
    """(input, output) index pairs of one size: the output may be written over the input."""
    op = spec.OPS[name]
    return [
        (i, j)
        for i, a in enumerate(op.inputs)
        for j, o in enumerate(op.outputs)
        if a.shape != () and a.shape == o.shape
    ]


@pytest.mark.parametrize("name", [n for n in OPS if _aliases(n)])
def test_c_output_may_be_an_input_array(name, rows_driver):
    """quatspec.h: outputs may alias inputs.  Every output of an input's shape, passed as that
    input's own array (op(q, p, q)), gives the bits of separate arrays, from the value
    function and from with_jacobians with every Jacobian requested (whose stores come first)."""
    op = spec.OPS[name]
    ins = inputs_for(name)
    n = len(ins[0])
    for mode in (VALUE, all_jacobians(op)):
        want = rows_driver.run(op, mode, ins).values(n, jacobians=mode != VALUE)
        for i, j in _aliases(name):
            got = rows_driver.run(op, mode, ins, alias=(i, j)).values(n, jacobians=mode != VALUE)
            call = f"qs_{name}" + ("" if mode == VALUE else "_with_jacobians")
            assert_same_bits(op, ins, want, got, f"{call} with {op.outputs[j].name} = {op.inputs[i].name}")


@pytest.mark.parametrize("path", NUMPY_PATHS)
@pytest.mark.parametrize("name", OPS)
def test_numpy_with_jacobians_computes_the_value_program(name, path, c_library):
    op = spec.OPS[name]
    ins = inputs_for(name)
    n = len(ins[0])
    with numpy_path(path, c_library):
        value = getattr(quatspec, name)(*ins)
        with_jac = getattr(quatspec, name + "_with_jacobians")(*ins)
    want = rows(value if isinstance(value, tuple) else (value,), n)
    got = rows(with_jac[: len(op.outputs)], n)
    assert_same_bits(op, ins, want, got, f"{path}: quatspec.{name} vs quatspec.{name}_with_jacobians")


@pytest.mark.parametrize("kind", ["SX", "MX"])
@pytest.mark.parametrize("name", OPS)
def test_casadi_functions_compute_the_value_program(name, kind):
    op = spec.OPS[name]
    ins = inputs_for(name)
    n = len(ins[0])
    shapes = [a.shape for a in op.outputs]
    want = casadi_rows(qc.function(name, kind).map(n)(*casadi_args(op, ins)), n, shapes)
    res = qc.function(name + "_with_jacobians", kind).map(n)(*casadi_args(op, ins))
    got = casadi_rows(res[: len(op.outputs)], n, shapes)
    assert_same_bits(op, ins, want, got, f"casadi {kind} Function {name} vs {name}_with_jacobians")


@pytest.mark.parametrize("name", OPS)
def test_casadi_dm_expressions_compute_the_value_program(name):
    op = spec.OPS[name]
    full = inputs_for(name)
    ins = [x[spread(len(full[0]), N_DM)] for x in full]
    n = len(ins[0])
    want = np.stack([casadi_dm_row(qc, name, op, ins, i) for i in range(n)])
    got = np.stack([casadi_dm_row(qc, name + "_with_jacobians", op, ins, i)[: op.out_size] for i in range(n)])
    assert_same_bits(op, ins, want, got, f"casadi DM quatspec.casadi.{name} vs {name}_with_jacobians")
