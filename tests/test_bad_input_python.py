"""Bad input, Python API: bad arguments raise errors naming the op, the argument and the
expected shape; integers are accepted; float32 in gives float64 out; no NumPy warning at
any edge input (pytest runs with warnings as errors)."""

import warnings

import numpy as np
import pytest

import quatspec
import spec
from conformance.bad_input_cases import bad_cases

OPS = list(spec.OPS.values())

pytestmark = pytest.mark.usefixtures("both_numpy_paths")  # compiled kernels and pure NumPy


def _good(op, batch=()):
    out = []
    for a in op.inputs:
        shape = batch + a.shape
        if a.shape == (4,):
            v = np.broadcast_to([0.9, 0.1, -0.3, 0.2], shape)
        elif a.shape == (3, 3):
            v = np.broadcast_to(np.eye(3), shape)
        elif a.shape == (3,):
            v = np.broadcast_to([0.3, -0.5, 0.8], shape)
        else:
            v = np.full(shape, 0.3)
        out.append(np.array(v, dtype=np.float64))
    return out


def _expected_shape_text(a):
    return "a scalar" if a.shape == () else "(..., " + ", ".join(map(str, a.shape)) + ")"


@pytest.mark.parametrize("op", OPS, ids=lambda o: o.name)
def test_wrong_shape_names_op_argument_and_shape(op):
    fn = getattr(quatspec, op.name)
    for i, a in enumerate(op.inputs):
        if a.shape == ():
            continue
        args = _good(op)
        args[i] = np.zeros(a.shape[:-1] + (a.shape[-1] + 1,))
        with pytest.raises(ValueError) as exc:
            fn(*args)
        msg = str(exc.value)
        assert op.name in msg and repr(a.name) in msg and _expected_shape_text(a) in msg, msg


@pytest.mark.parametrize("op", OPS, ids=lambda o: o.name)
def test_rejected_kinds_raise_type_error(op):
    fn = getattr(quatspec, op.name)
    a = op.inputs[0]
    n = a.size
    bad_values = {
        "string": "abcd",
        "complex": np.zeros(a.shape, dtype=complex),
        "object": np.array([None] * n, dtype=object).reshape(a.shape) if a.shape else np.array(None, dtype=object),
        "bool": np.zeros(a.shape, dtype=bool),
        "string array": np.array(["1"] * n).reshape(a.shape) if a.shape else np.array("1"),
    }
    for what, v in bad_values.items():
        args = _good(op)
        args[0] = v
        with pytest.raises(TypeError) as exc:
            fn(*args)
        assert op.name in str(exc.value) and repr(a.name) in str(exc.value), (what, str(exc.value))


def test_ragged_list_raises_value_error():
    with pytest.raises(ValueError, match=r"multiply: argument 'q' must be shape \(\.\.\., 4\), got a ragged sequence"):
        quatspec.multiply([[1, 0, 0, 0], [1, 0]], [1, 0, 0, 0])


def test_batch_shapes_that_do_not_broadcast():
    with pytest.raises(ValueError, match="multiply: leading"):
        quatspec.multiply(np.zeros((2, 4)), np.zeros((3, 4)))


def test_integers_accepted_and_float64_out():
    out = quatspec.multiply([1, 0, 0, 0], np.array([0, 1, 0, 0], dtype=np.int32))
    assert out.dtype == np.float64 and out.tolist() == [0.0, 1.0, 0.0, 0.0]
    assert quatspec.scale([1, 2, 3, 4], 2).tolist() == [2.0, 4.0, 6.0, 8.0]


def test_float32_in_float64_out():
    q = np.array([0.9, 0.1, -0.3, 0.2], dtype=np.float32)
    out = quatspec.normalize(q)
    assert out.dtype == np.float64
    # computed from the float32 values converted exactly to float64
    ref = quatspec.normalize(q.astype(np.float64))
    assert np.array_equal(out, ref)


@pytest.mark.parametrize("op", OPS, ids=lambda o: o.name)
def test_no_numpy_warning_at_any_bad_input(op):
    """Every bad-input case of the vector set, batched, with and without Jacobians."""
    cases = bad_cases(op)
    args = [
        np.array([c[2][a.name] for c in cases], dtype=np.float64).reshape((len(cases),) + a.shape) for a in op.inputs
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with np.errstate(all="raise"):  # errstate inside the generated code must win
            getattr(quatspec, op.name)(*args)
            getattr(quatspec, op.name + "_with_jacobians")(*args)


def _extremes(dtype):
    """The values of ``dtype`` most likely to make a conversion to float64 complain."""
    dt = np.dtype(dtype)
    if dt.kind in "iu":
        info = np.iinfo(dt)
        return np.array([info.min, info.max, 0, 1, -1 if dt.kind == "i" else 2], dtype=dt)
    info = np.finfo(dt)
    vals = [info.max, info.min, info.smallest_subnormal, -info.tiny, np.nan, np.inf, -np.inf, -0.0]
    if dt.itemsize > 8:  # long double: beyond float64's range both ways
        vals += [np.longdouble("1e400"), np.longdouble("-1e400"), np.longdouble("1e-400")]
    return np.array(vals, dtype=dt)


REAL_DTYPES: list[type] = [np.int8, np.int16, np.int32, np.int64, np.uint8, np.uint16, np.uint32, np.uint64]
REAL_DTYPES += [np.float16, np.float32, np.float64, np.longdouble]


@pytest.mark.parametrize("byteorder", ["native", "swapped"])
@pytest.mark.parametrize("dtype", REAL_DTYPES, ids=lambda d: np.dtype(d).name)
def test_no_numpy_warning_for_any_real_dtype(dtype, byteorder):
    """Every op, with and without Jacobians, at each dtype's extremes (float128 1e400
    overflows float64, 1e-400 underflows; uint64 max rounds up): IEEE results, no warning."""
    vals = _extremes(dtype)
    if byteorder == "swapped":
        vals = vals.astype(vals.dtype.newbyteorder())
    for op in OPS:
        args = []
        for a in op.inputs:
            reps = -(-a.size // len(vals))
            args.append(np.tile(vals, (len(vals), reps))[:, : a.size].reshape((len(vals),) + a.shape))
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            with np.errstate(all="raise"):  # errstate inside the package must win
                getattr(quatspec, op.name)(*args)
                getattr(quatspec, op.name + "_with_jacobians")(*args)


def test_doc_states_dtype_policy():
    import quatspec._validate as v

    assert "float64" in v.__doc__ and "float32" in v.__doc__
