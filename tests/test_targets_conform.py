"""Every generated target against the vector set: values and Jacobians of every operation
on every case, within the operation's tolerance in eps (normwise, see conformance/compare.py)."""

import pytest

import spec
from conformance import adapters
from conformance.runner import check_op

OPS = list(spec.OPS)


@pytest.fixture(scope="module", params=["native", "pure"])
def numpy_adapter(request, c_library):
    """Both paths of the NumPy package: its compiled batch kernels (from the checked-in C)
    and the pure-NumPy fallback."""
    return adapters.numpy_adapter(request.param, c_library)


@pytest.fixture(scope="module")
def c_adapter(c_library):
    return adapters.c_adapter(c_library)


def _assert_conforms(result):
    assert result.provided, f"{result.op}: not provided"
    assert result.total > 50, f"{result.op}: only {result.total} cases"
    msgs = [
        f"{cid} {what}: {err:.3g} eps\n  expected {exp}\n  got      {got}"
        for cid, what, err, exp, got in result.failures[:5]
    ]
    assert result.passed == result.total, f"{result.op}: {result.total - result.passed} cases fail\n" + "\n".join(msgs)
    assert result.worst_jacobian is not None, f"{result.op}: no Jacobian was compared"


@pytest.mark.parametrize("name", OPS)
def test_numpy_conforms(numpy_adapter, name):
    _assert_conforms(check_op(numpy_adapter, name))


@pytest.mark.parametrize("name", OPS)
def test_c_conforms(c_adapter, name):
    _assert_conforms(check_op(c_adapter, name))


@pytest.fixture(scope="module", params=["SX", "MX"])
def casadi_adapter(request):
    return request.param, adapters.casadi_adapter(request.param)


@pytest.mark.parametrize("name", OPS)
def test_casadi_numeric_evaluation_conforms(casadi_adapter, name):
    # the CasADi target declares the ordinary range (generated/targets.json)
    _assert_conforms(check_op(casadi_adapter[1], name, covers="ordinary"))


def test_comparison_can_fail(numpy_adapter):
    """The check is not vacuous: a result one part in 10^13 off fails it."""

    def perturbed(doc, cases):
        res = numpy_adapter(doc, cases)
        for outs, _ in res:
            for k in outs:
                outs[k] = [x * (1 + 1e-13) + 1e-300 for x in outs[k]]
        return res

    r = check_op(perturbed, "multiply", with_jacobians=False)
    assert r.passed < r.total
